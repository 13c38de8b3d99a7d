//! The near-field configuration: every parameter with its unit, defaults that
//! say why, and validation that names the offending key.
//!
//! The TOML layout mirrors these structs (`[mesh]`, `[target]`, `[contact]`,
//! `[impactor]`, `[gravity]`, `[boundary]`, `[time]`, `[output]`,
//! `[coupling]`, `[[sensor]]`). Unknown keys are rejected by serde
//! (`deny_unknown_fields`) so a typo is an error, not a silent default.

pub(crate) mod error;

pub use error::{outside_sector, ConfigError};

use serde::{Deserialize, Serialize};

/// Whole near-field configuration.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct NearFieldConfig {
    /// Target geometry and mesh.
    pub mesh: MeshConfig,
    /// Target material (porous EOS, strength, viscosity) and element mode.
    pub target: TargetConfig,
    /// Contact between discrete elements and with the impactor.
    pub contact: ContactConfig,
    /// The impactor.
    pub impactor: ImpactorConfig,
    /// Gravity and its preload.
    pub gravity: GravityConfig,
    /// Tank walls.
    pub boundary: BoundaryConfig,
    /// Time stepping.
    pub time: TimeConfig,
    /// Output sampling and snapshots.
    pub output: OutputConfig,
    /// Coupling surfaces for the far field.
    pub coupling: CouplingConfig,
    /// Buried sensors (accelerometers).
    #[serde(default, rename = "sensor")]
    pub sensors: Vec<SensorConfig>,
}

/// Where the target mesh comes from.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum MeshSource {
    /// The built-in graded sector generator.
    Generated,
    /// A Gmsh MSH 4.1 file (`mesh.file`).
    Gmsh,
}

/// Target geometry and mesh resolution.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MeshConfig {
    /// `generated` (built-in graded sector) or `gmsh` (read `file`).
    pub source: MeshSource,
    /// Gmsh MSH 4.1 file, relative to the config file's folder (only with `source = "gmsh"`).
    #[serde(default)]
    pub file: Option<String>,
    /// Sector radius, m (the paper: 0.9 m of the 1 m tank).
    pub radius: f64,
    /// Target depth, m (0.9 m).
    pub depth: f64,
    /// Sector angle, degrees (30: a vertical impact is axisymmetric, so a
    /// 30 degree wedge with two symmetry planes stands for the whole tank).
    pub angle_deg: f64,
    /// Edge length at the impact point, m.
    pub h_min: f64,
    /// Largest edge length, m.
    pub h_max: f64,
    /// Growth of edge length with distance from the impact point, m per m.
    pub growth: f64,
    /// Outer zone, m from the impact point: beyond it the edge length grows
    /// again from its value there by `growth`, up to `h_far` (measurements
    /// inside, a cheaper mesh outside). 0 (the default): `h_max` everywhere.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub fine_radius: f64,
    /// Largest edge length beyond `fine_radius`, m (>= `h_max`).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub h_far: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// Element mode of the target.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum TargetMode {
    /// The paper's FDEM heap: every tet has its own four nodes and interacts
    /// with its neighbours only through frictional contact.
    Discrete,
    /// Plain continuum FEM: neighbours share nodes (verification, fast outer continuum).
    Continuum,
}

/// Target material: porous EOS, strength, bulk viscosity.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TargetConfig {
    /// `discrete` (the paper's) or `continuum`.
    pub mode: TargetMode,
    /// Bulk density, kg/m^3 (pumice sand: 880).
    pub density: f64,
    /// Elastic bulk modulus K_el, Pa.
    pub k_el: f64,
    /// Shear modulus G, Pa (the paper: G = K_el).
    pub shear_modulus: f64,
    /// Elastic limit P_el (onset of pore crush), Pa.
    pub p_el: f64,
    /// Pore-crush modulus K_trans of the paper's equation 1, Pa.
    pub k_trans: f64,
    /// Exponent m of equation 1, dimensionless.
    pub m: f64,
    /// Full-compaction volumetric strain (= porosity 0.62), dimensionless.
    pub eps_fc: f64,
    /// Slope of the fully crushed branch, Pa.
    pub k_fc: f64,
    /// Unloading / reloading bulk modulus of crushed material, Pa (default
    /// K_el; an element that never passed P_el unloads on K_el whatever this
    /// says). A crush cycle recovers about `K_trans / k_unload` of its work
    /// (`material::porous_eos`): 0.79 at K_el for Table 1's run 1, 0.16 at
    /// 50 MPa. Compacted sand unloads stiffer than it loads; the paper does
    /// not give the slope (`examples/paper_table1/README.md`, "A dissipative
    /// unloading").
    pub k_unload: f64,
    /// Unloading rule below the largest strain reached: `constant` (slope
    /// `k_unload`, the rule of docs/physics.md section 3 taken literally) or `stiffening` (slope
    /// `max(k_unload, loading tangent at eps_max)`). With `constant`, an
    /// element crushed past the strain where the crush curve is steeper than
    /// K_el (eps ~ 0.045, 350 kPa for the paper's parameters) unloads along a
    /// line above the virgin curve and springs back beyond its original
    /// volume, creating energy from nothing in the crater region; `stiffening`
    /// (what every shipped config sets; the key has no fallback) unloads
    /// crushed material at its compacted stiffness.
    pub unloading: Unloading,
    /// Objective stress rate: `jaumann` or `hughes_winget`.
    pub stress_rate: StressRate,
    /// Cohesion S_c, Pa (0 for sand).
    pub s_c: f64,
    /// Saturated strength S_max, Pa.
    pub s_max: f64,
    /// Pressure at which the strength saturates, P_Smax, Pa.
    pub p_smax: f64,
    /// Linear bulk-viscosity coefficient (von Neumann-Richtmyer), dimensionless.
    pub viscosity_linear: f64,
    /// Quadratic bulk-viscosity coefficient, dimensionless.
    pub viscosity_quadratic: f64,
    /// Elements whose volume ratio V/V0 falls below this (or that invert) are
    /// eroded: they stop carrying stress, their nodes keep mass and momentum.
    pub erosion_volume_ratio: f64,
    /// Optional, dimensionless; 0 = off when absent (the embedded default
    /// uses 2). Target elements whose largest principal stretch
    /// (from the deformation gradient against the initial shape) exceeds
    /// this are eroded like squeezed ones. Sand carries no tension: an
    /// element pulled apart (the bead drags two of its nodes down the axis)
    /// carries no stress, yet its sliver shape sets a stable step of 1e-9 s
    /// (measured: an element under the impact point stretched from 3 mm to
    /// 5 cm in 0.1 ms, limiting the whole run). Geometric-strain erosion is
    /// the usual hydrocode remedy for such cells; valid values are > 1.
    #[serde(default)]
    pub erosion_stretch: f64,
    /// Optional. What the four nodes of an eroded target element do:
    /// `"free"` (when absent: they keep mass and momentum and fly on
    /// without touching anything) or `"contact"` (each is a contact point
    /// pushed out of the active elements it enters, with the penalty and
    /// friction of the pair and a share of the element's initial face
    /// area). Eroding the elements the bead drags along frees nodes moving
    /// at its speed: measured on a 3 mm mesh with `erosion_stretch = 2`,
    /// 5.9 J of a 10.9 J impact left the heap in 19 free elements, so
    /// `"contact"` is what keeps the momentum in the target.
    #[serde(default)]
    pub eroded_nodes: ErodedNodes,
    /// Optional. With `eroded_nodes = "contact"`: the coefficient of
    /// restitution `e` of an eroded node's contacts, in (0, 1] (when
    /// absent: 1, elastic springs as every other contact; the embedded
    /// default and the studies' configs: 0.1). An eroded element is
    /// material crushed past full compaction or torn apart; erosion removes
    /// its strain energy, and its nodes stand for loose powder, which does
    /// not bounce. With `e < 1` a node's contact loses energy as
    /// `debris_dissipation` says (a spring-dashpot by default), booked as
    /// `debris_dissipated`. The paper does not model debris; 0.1 is a
    /// choice (crushed powder is nearly inelastic); between 0.03 and 0.3
    /// the bead's largest depth on the embedded default moves by 0.1 cm and
    /// M0 by 4 % (measured, [`crate::contact::debris_law`]), the cost by a
    /// factor 2.7.
    /// With 1 the debris the bead drove into the crater floor sprang back
    /// and threw the bead out (69 m/s on the tank case cut to 0.45 m, with
    /// `contact.bead_surface = "sphere"`). Used with the incremental normal
    /// law only.
    #[serde(default = "default_debris_restitution")]
    pub debris_restitution: f64,
    /// Optional. How a debris contact with `debris_restitution < 1` loses
    /// its energy: `"dashpot"` (when absent; a spring-dashpot of the damping
    /// ratio that gives the restitution) or `"hysteretic"` (a bilinear
    /// spring that unloads `1 / e^2` times as steeply as it loads). See
    /// [`crate::contact::debris_law`] for the two and why the dashpot is
    /// the default. Not written when it is the default.
    #[serde(default, skip_serializing_if = "DebrisDissipation::is_default")]
    pub debris_dissipation: DebrisDissipation,
    /// Optional. The deviatoric stress of a target element while its pores
    /// collapse (its strain passes the largest reached so far beyond the
    /// elastic limit, i.e. it is on the crush curve and loading):
    /// `"strength"` (the default: the strength line caps it there as
    /// everywhere, docs/physics.md section 3) or `"relaxed"` (it is set to zero:
    /// a grain skeleton that is collapsing carries no shear; it builds up
    /// again elastically, under the strength line, once the element stops
    /// crushing). The paper leaves this open. What decides it: with the
    /// strength at full use a plane compaction wave moves sqrt(1 + 2 s / 3)
    /// times faster than without shear (s the strength slope; 1.41x at
    /// s = 1.5), and the paper's Table 1 plastic velocities lie near the
    /// shear-free speeds (`cosim study table1`, "The plastic wave against
    /// the jump conditions").
    #[serde(default, skip_serializing_if = "CrushShear::is_default")]
    pub crush_shear: CrushShear,
    /// Optional, m: the fast outer continuum. Target elements whose initial
    /// centroid lies farther than this from the impact point share their
    /// nodes (a continuum: no contact pairs among them, one node per mesh
    /// vertex), the others stay the discrete heap; the two meet through the
    /// ordinary contact of their faces ([`crate::outer_continuum`]). Only with
    /// `mode = "discrete"`. Place it where the peak pressure has fallen
    /// below the elastic limit (the run logs the outer continuum's largest peak
    /// pressure). Default: absent, every element discrete (the paper's
    /// model; results bitwise those without the key).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub continuum_beyond: Option<f64>,
    /// Optional, dimensionless: `[g_M, g_G]`, the outer continuum's P-wave
    /// modulus and shear modulus over its material's, so that its wave
    /// speeds (`sqrt(g_M)` and `sqrt(g_G)` times the continuum's) are the
    /// heap's. Default: the heap's measured values at
    /// `contact.penalty_factor` ([`crate::outer_continuum::heap_moduli_ratio`];
    /// `[0.730, 0.792]` at 5.5). Each in (0, 1], and `g_M (K + 4/3 G) > 4/3
    /// g_G G` (a positive bulk factor). Used by the outer continuum
    /// (`continuum_beyond`) and, in discrete mode, for the linear medium of
    /// the coupling surfaces (`TargetConfig::heap_lame`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub continuum_stiffness: Option<[f64; 2]>,
    /// Optional: the outer continuum's material after first contact (only with
    /// `continuum_beyond`). `"heap"` (the default: the heap's porous EOS,
    /// elastic limit, crush curve and strength line, at the heap's speeds) or
    /// `"elastic"`: from first contact on, each far element responds to the
    /// impact linearly about its relaxed (preloaded) state, with the heap's
    /// measured elastic moduli: no crushing, no strength cap, no bulk
    /// viscosity, tension increments allowed. The paper's heap has no linear
    /// range at all (its strength line from zero cohesion caps the shear of
    /// an elastic P wave, whose `sqrt(3 J2) / p = 2 G / K = 2` exceeds the
    /// slope 1.5, and under gravity the heap below 0.23 m sits on its crush
    /// curve), while sand responds elastically to strains below about 1e-5
    /// (the linear cyclic threshold shear strain of sands, Vucetic 1994, J.
    /// Geotech. Eng. 120, 2208-2228); `"elastic"` puts that small-strain
    /// elasticity beyond the radius, so that coupling surfaces there lie in
    /// a linear medium (see [`crate::outer_continuum`], "An elastic far
    /// region"). The gravity preload is the same for both.
    #[serde(default, skip_serializing_if = "ContinuumMaterial::is_default")]
    pub continuum_material: ContinuumMaterial,
    /// Optional, dimensionless exponent `n` of the depth-dependent stiffness
    /// from confinement: every target element's pressure-strain curve and
    /// shear modulus are multiplied by `f = (1 + d / z_ref)^n`, `d` the depth
    /// of its initial centroid (see [`crate::model`], "Depth-dependent
    /// stiffness"). Default 0 = absent (the paper's model has uniform
    /// moduli; the results are then bitwise those without the key). Valid
    /// 0..2; physical 0..0.6: Hertz-Mindlin contact theory gives 1/3,
    /// granular media are measured at 0.25-0.5.
    #[serde(default)]
    pub depth_stiffness_exponent: f64,
    /// Optional, m: the depth `z_ref` at which the lithostatic stress
    /// `rho g z_ref` equals the reference stress of the calibrated moduli
    /// (`f = ((sigma_v + sigma_ref) / sigma_ref)^n` with `sigma_v = rho g d`,
    /// `sigma_ref = rho g z_ref`). Default 0.1 m: the calibrated moduli hold
    /// at the surface, and the shallow sensors (2-5 cm deep) stay within
    /// ~15 % of them at n = 1/3 while the 21-60 cm ones see the confinement.
    /// Only used when `depth_stiffness_exponent > 0`.
    #[serde(default = "default_depth_stiffness_reference")]
    pub depth_stiffness_reference: f64,
    /// Optional, dimensionless: intrinsic attenuation 1/Q, constant over
    /// `attenuation_band`, by standard linear solids with memory variables
    /// ([`crate::material::Attenuation`]). Default 0 = no attenuation (the
    /// paper's model has none besides crushing, friction and the bulk
    /// viscosity; nothing is allocated and the results are bitwise those
    /// without the key). Valid 0..0.5 (Q >= 2; the memory-variable model is
    /// meant for Q of ~5 and more, dry sands measure Q ~ 10-50).
    #[serde(default)]
    pub inverse_q: f64,
    /// Optional, Hz: `[f_min, f_max]`, the band over which 1/Q is held
    /// constant. Default `[300, 30000]`: the lab signals' band, pulses of
    /// ~0.1-1 ms (1-10 kHz) with their spread, two decades. Only used when
    /// `inverse_q > 0`.
    #[serde(default = "default_attenuation_band")]
    pub attenuation_band: [f64; 2],
    /// Optional: number of standard linear solids (memory variables, six
    /// stress components each per element). Default 3: one per decade keeps
    /// the ripple of 1/Q over the default band to a few percent; 1..5.
    #[serde(default = "default_attenuation_mechanisms")]
    pub attenuation_mechanisms: usize,
}

fn default_depth_stiffness_reference() -> f64 {
    0.1
}

fn default_attenuation_band() -> [f64; 2] {
    [300.0, 30000.0]
}

fn default_attenuation_mechanisms() -> usize {
    3
}

impl TargetConfig {
    /// The depth-dependent stiffness factor `(1 + d / z_ref)^n` at depth `d`
    /// (m, positive down; negative depths count as 0). Exactly 1.0 when
    /// `depth_stiffness_exponent` is 0, so multiplying by it changes nothing.
    pub fn depth_stiffness_factor(&self, depth: f64) -> f64 {
        let n = self.depth_stiffness_exponent;
        if n == 0.0 {
            return 1.0;
        }
        (1.0 + depth.max(0.0) / self.depth_stiffness_reference).powf(n)
    }
}

/// The outer continuum's material after first contact
/// (`target.continuum_material`).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum ContinuumMaterial {
    /// The heap's EOS and strength line at the heap's speeds (the default).
    #[default]
    Heap,
    /// Linear elastic about the relaxed state, at the heap's speeds.
    Elastic,
}

impl ContinuumMaterial {
    fn is_default(&self) -> bool {
        *self == ContinuumMaterial::Heap
    }
}

/// The deviatoric stress of crushing elements (`target.crush_shear`).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum CrushShear {
    /// Capped by the strength line, as everywhere (the default).
    #[default]
    Strength,
    /// Relaxed to zero while the element crushes.
    Relaxed,
}

impl CrushShear {
    fn is_default(&self) -> bool {
        *self == CrushShear::Strength
    }
}

/// The default `target.debris_restitution`: elastic debris contacts, as
/// every other contact (see there).
pub fn default_debris_restitution() -> f64 {
    1.0
}

/// How a debris contact loses energy (`target.debris_dissipation`).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum DebrisDissipation {
    /// A linear dashpot beside the spring (the default).
    #[default]
    Dashpot,
    /// A bilinear spring, steeper when unloading.
    Hysteretic,
}

impl DebrisDissipation {
    fn is_default(&self) -> bool {
        *self == DebrisDissipation::Dashpot
    }
}

/// What the nodes of an eroded element do (`target.eroded_nodes`).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum ErodedNodes {
    /// Free masses: no contact (the default).
    #[default]
    Free,
    /// Contact points against the active elements.
    Contact,
}

/// Penalty contact with Coulomb friction.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ContactConfig {
    /// Normal penalty factor p, dimensionless: the normal penalty per unit
    /// area is k_n = p * M / h, with M = K_tangent + 4/3 G of the softer
    /// element and h its smallest altitude. In one dimension a heap of
    /// elements of size h joined by such springs has the wave speed
    /// c * sqrt(p / (1 + p)); the tetrahedral heap is softer (measured
    /// 0.845 c at p = 5.5, the calibrated default: 137.6 m/s against the
    /// paper's 133-138 m/s).
    pub penalty_factor: f64,
    /// Tangential (stick) penalty as a fraction of the normal one.
    pub tangential_ratio: f64,
    /// Coulomb friction coefficient (0.75).
    pub friction: f64,
    /// Search buffer as a fraction of the local element size; the broad phase
    /// is rebuilt when a node has moved by half of it.
    pub buffer: f64,
    /// Optional. Penalty of impactor-target pairs: `"softer"` (the default:
    /// the target element's M / h, as between target elements) or
    /// `"stiffer"` (the bead's). See [`ImpactorPenalty`].
    #[serde(default)]
    pub impactor_penalty: ImpactorPenalty,
    /// Optional, 0 = off when absent; the embedded default and the
    /// parametric studies' base use 0.1. A dynamic penalty of
    /// impactor-target pairs, dimensionless `beta`: the normal penalty of
    /// such a pair is raised to `rho v^2 / (beta h)` when that is larger,
    /// `v` the impactor's largest node speed (at the broad-phase updates,
    /// never rising again once the bead moves), `rho` the target's density,
    /// `h` the target element's size, so that the overlap under the dynamic
    /// pressure `rho v^2` stays near `beta h` instead of exceeding the
    /// element (see [`ImpactorPenalty`] for why the static penalty lets the
    /// bead tunnel). Target elements with a candidate pair with the impactor
    /// take a stable step for the stiffer springs.
    ///
    /// Use it with `normal_law = "incremental"`, which fixes the stiffness
    /// of each slot at its first contact (the early, fast contacts keep
    /// theirs while the bead slows) and cannot create energy. With the total
    /// law (measured, 7 mm default mesh, beta = 0.1) the bead stops at ~3 cm
    /// but energy errors reach 3-6e-2 over 3 ms, kinetic energy bursts (8 J
    /// of the 10.9 J impact at 2.5 ms) and base steps fall to 2e-9 s: the
    /// springs are stiffened while loaded. With the incremental law, stretch
    /// erosion and eroded nodes in contact (3 mm mesh, Table 1 run 1, no
    /// gravity) the bead is 3.9 cm deep at 0.25 ms and slower than 100 m/s,
    /// the energy error is 1.1e-2 and the base step 4-8e-8 s
    /// (`tests/verify_bead_contact.rs`, before the bead's sphere; with it and
    /// the configs' debris dashpot, 2.82 cm, 25.2 m/s and 3.3e-3).
    #[serde(default)]
    pub dynamic_overlap: f64,
    /// Optional. How a slot's penetration depth becomes a traction:
    /// `"total"` (when absent: `k d` with the current penalty and area) or
    /// `"incremental"` (the embedded default's: a spring with memory whose
    /// stiffness and area only ratchet up while in contact, so a penalty
    /// or an area that changes under load cannot create energy). See
    /// [`crate::contact::normal_law`].
    #[serde(default)]
    pub normal_law: NormalLaw,
    /// Optional. The surface the target's contact points meet on a rigid
    /// bead (`impactor.model = "rigid"`): `"mesh"` (when absent: the faces
    /// of the bead's tetrahedra; a target point past the bead's outer layer
    /// of tetrahedra meets no face there and is not pushed back) or
    /// `"sphere"` (the bead's exact sphere, the depth `a - |q - c|` along
    /// the radius). The bead's own face points meet the target's elements
    /// either way. The embedded default and the studies' configs use
    /// `"sphere"` (with lossy debris, `target.debris_restitution`); the key
    /// absent keeps `"mesh"` for configs written before. See
    /// [`crate::contact::bead_sphere`] for what each does. An elastic bead
    /// has only `"mesh"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bead_surface: Option<BeadSurface>,
}

impl ContactConfig {
    /// Does the target meet the bead's exact sphere (`bead_surface` set to
    /// `"sphere"`, on a rigid bead)?
    pub fn bead_is_sphere(&self, impactor: &ImpactorConfig) -> bool {
        impactor.model == ImpactorModel::Rigid && self.bead_surface == Some(BeadSurface::Sphere)
    }
}

/// The surface the target's contact points meet on a rigid bead
/// (`contact.bead_surface`).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum BeadSurface {
    /// The bead's exact sphere (rigid beads only).
    Sphere,
    /// The faces of the bead's tetrahedra (the default).
    Mesh,
}

/// Which partner sets the penalty of an impactor-target contact pair.
///
/// Between target elements the softer partner's `M / h` sets the penalty:
/// that keeps the heap's wave speed calibrated (`penalty_factor`). Against
/// the bead neither choice is right on meshes whose elements at the impact
/// are not much smaller than the bead, and the paper does not say which
/// its code uses:
/// - `softer` (the default, the behaviour every calibration and test of this
///   code was made with): the impact's dynamic pressure `rho v^2` (0.85 GPa
///   at 0.98 km/s in 880 kg/m^3) needs an overlap `rho v^2 / k_n` of ~4 cm
///   for a fresh 6 mm element, more than the element, so the bead's
///   quadrature points cross elements and the bead drills down the axis:
///   measured 21 cm of penetration in 0.5 ms on a 6 mm mesh (a drag
///   e-folding length `2 m / (rho A)` would be ~2 cm), with a channel of
///   elements above 1 MPa along the axis to ~27 cm;
/// - `stiffer`: overlaps of micrometres, the bead stops within an element
///   (~3 us) and rebounds at 30-90 m/s, and the elements it hits are thrown
///   off elastically (the fully compacted state is stiff and the unloading
///   returns its energy): on the 7 mm default mesh the kinetic energy is
///   still 8.4 J of 10.9 J at 0.5 ms (0.3 J with `softer`), and the base
///   step falls to 6e-10 s. Target elements with a candidate pair with the
///   impactor take a stable step for the stiffer springs
///   ([`crate::contact::ContactState::mark_against_impactor`]).
///
/// A bead resolved by several elements (the paper's 1 mm mesh) is where the
/// two should meet; that comparison has not been run here.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum ImpactorPenalty {
    /// The softer partner's `M / h` (the target element's).
    #[default]
    Softer,
    /// The stiffer partner's (the bead's).
    Stiffer,
}

/// Impactor model.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum ImpactorModel {
    /// Rigid body (moves along z only, by symmetry).
    Rigid,
    /// Neo-Hookean elastic tets (Munjiza's finite-strain elasticity).
    Elastic,
}

/// The impactor (a 30 degree wedge of a Pyrex sphere).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ImpactorConfig {
    /// `rigid` or `elastic`.
    pub model: ImpactorModel,
    /// Sphere radius, m (6.3 mm diameter bead).
    pub radius: f64,
    /// Impact speed, m/s (downward).
    pub velocity: f64,
    /// Density, kg/m^3 (Pyrex 2230).
    pub density: f64,
    /// Young's modulus, Pa (Pyrex 64 GPa).
    pub young: f64,
    /// Poisson's ratio (Pyrex 0.2).
    pub poisson: f64,
    /// Edge length of the impactor mesh, m.
    pub h: f64,
}

/// Gravity and its preload by damped relaxation.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GravityConfig {
    /// Gravity on or off.
    pub enabled: bool,
    /// Gravitational acceleration, m/s^2.
    pub g: f64,
    /// Relaxation stops when the kinetic energy has fallen below this
    /// fraction of its peak during relaxation, dimensionless.
    pub relax_tolerance: f64,
    /// Hard cap on relaxation steps.
    pub relax_max_steps: usize,
    /// Folder of relaxed-state files (keyed by a hash of the target config),
    /// relative to the working directory. Read by the application, which
    /// keeps the states there (`cosim::preload_files`); the solver hands its
    /// states to whatever `preload_store::PreloadStore` it is given.
    pub state_dir: String,
}

/// Wall treatment.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum WallKind {
    /// Rigid frictionless walls (normal velocity zero): reflects waves.
    Rigid,
    /// Lysmer-Kuhlmeyer dashpots: absorbs normally incident P and S waves.
    Absorbing,
}

/// Tank walls (bottom and outer wall); symmetry planes are always rollers.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BoundaryConfig {
    /// `rigid` or `absorbing`.
    pub walls: WallKind,
}

/// Time stepping.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TimeConfig {
    /// Simulated time after first contact, s.
    pub end: f64,
    /// Courant safety factor on the stable step, dimensionless: below 1 and
    /// below `1 / sqrt(1 + contact.tangential_ratio)` (0.707 at the default
    /// stick; see `element_stage::largest_stable_safety`).
    pub safety: f64,
    /// A stability line is printed every this many steps.
    pub stability_every: usize,
    /// The run stops as unstable when the relative energy error exceeds
    /// this (optional; default 0.5: a healthy run stays below 1e-2).
    #[serde(default = "default_energy_error_limit")]
    pub energy_error_limit: f64,
    /// `local` (multi-rate: elements step in power-of-two levels of their
    /// own stable step, see `multi_rate`) or `global` (one step for all, the
    /// smallest; for comparison). Optional, default `local`; `local` needs
    /// `target.mode = "discrete"`.
    #[serde(default = "default_stepping")]
    pub stepping: Stepping,
    /// Highest level of the local stepping: the largest element step is at
    /// most `2^max_level` times the smallest (optional, default 8, at most 15).
    #[serde(default = "default_max_level")]
    pub max_level: usize,
    /// Optional: local stepping holds eroded elements (and so their nodes
    /// and pairs) at the base step, as before they stepped at their nodes'
    /// own stable step ([`crate::multi_rate`]). Default false.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub eroded_base_step: bool,
    /// Optional: under local stepping an element's level only ever drops
    /// (an element once stepped finer keeps that step to the end). Off by
    /// default: it costs 26 % more element updates on the quick example and
    /// 70 % on the main job, and brings the shallow sensors several times
    /// closer to the converged global step (H10 0.95 % against 3.3 %
    /// relative L2 on the quick example; `docs/local_stepping.md`).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub levels_never_climb: bool,
}

/// Time stepping scheme.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Stepping {
    /// Multi-rate local time stepping.
    Local,
    /// One global step.
    Global,
}

fn default_stepping() -> Stepping {
    Stepping::Local
}

fn default_max_level() -> usize {
    8
}

fn default_energy_error_limit() -> f64 {
    0.5
}

/// Output sampling.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OutputConfig {
    /// Sensor sampling interval, s (the experiment: 1e-5 s).
    pub sensor_interval: f64,
    /// Energy sampling interval, s.
    pub energy_interval: f64,
    /// Times of ParaView snapshots (VTU), s.
    #[serde(default)]
    pub snapshots: Vec<f64>,
}

/// Coupling surfaces: spherical wedges around the impact point.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CouplingConfig {
    /// Radii of the coupling surfaces, m.
    pub radii: Vec<f64>,
    /// Sampling interval of the coupling data, s.
    pub interval: f64,
    /// Face size of the coupling surfaces as a fraction of the local mesh size.
    pub face_size_factor: f64,
}

/// One buried sensor.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SensorConfig {
    /// Name (becomes the station code downstream).
    pub name: String,
    /// Position, m (z up, impact point at the origin).
    pub position: [f64; 3],
}

/// Slope of the unloading / reloading line below `eps_max` (see `crate::material::porous_eos`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Unloading {
    /// Slope `k_unload` (default `= K_el`, docs/physics.md section 3).
    #[default]
    Constant,
    /// Slope `max(k_unload, loading tangent at eps_max)`: never above the virgin curve.
    Stiffening,
}

/// Choice of objective stress rate for the deviatoric update.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StressRate {
    /// Forward-Euler Jaumann rate (second-order objective).
    #[default]
    Jaumann,
    /// Hughes-Winget exact (Cayley) rotation (incrementally objective).
    HughesWinget,
}

/// Which law turns a slot's depth into a traction (`contact.normal_law`).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum NormalLaw {
    /// `t = k d` with the current penalty (the default).
    #[default]
    Total,
    /// `dt = k_h dd`, `k_h` the largest penalty seen in this contact.
    Incremental,
}
