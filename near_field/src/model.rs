//! The solver's state in plain arrays: nodes, elements, constraints, the
//! impactor. Built once from the config and the meshes.
//!
//! Layout: in `discrete` mode every target tet owns its four nodes (node
//! `4 e + a` is vertex `a` of target element `e`), except those of the far
//! region (`target.continuum_beyond`, [`crate::outer_continuum`]): they follow
//! the heap's and share one node per mesh vertex ([`Model::bonded`]); in
//! `continuum` mode target nodes are the mesh's nodes. Impactor nodes follow the target's, shared
//! between impactor elements (the bead is one continuous body). All arrays are
//! indexed by plain integers so that a partition (an MPI rank later) is the
//! same solver on a smaller mesh.
//!
//! # Depth-dependent stiffness
//!
//! With `target.depth_stiffness_exponent = n > 0` every target element gets a
//! fixed factor `f = (1 + d / z_ref)^n` ([`Elements::stiffness_scale`]), `d
//! = max(0, -z)` the depth of its centroid in the initial mesh (z up, the
//! surface at z = 0) and `z_ref = target.depth_stiffness_reference`. Since
//! the lithostatic stress is `sigma_v = rho g d`, this is `f = ((sigma_v +
//! sigma_ref) / sigma_ref)^n` with `sigma_ref = rho g z_ref`: the power law
//! of granular stiffness on confinement (Hertz-Mindlin: n = 1/3), written on
//! the initial depth so that the factor is a fixed property of the element
//! (it does not follow the dynamic pressure: that is the EOS's job).
//!
//! Where it acts (element stage): the element's whole pressure-volumetric
//! strain curve and its shear modulus are scaled by `f` (`P` and the tangent
//! `K_t` from [`crate::material::PorousEos`] times `f`; `G f` in the objective
//! stress rate). So the elastic limit `P_el f` and the crush curve stiffen
//! with confinement as well, in the same proportion, and the curve keeps its
//! shape in strain (the elastic-limit strain `P_el / K_el` and the strain at
//! full compaction do not move). Why: a confined granular packing is stiffer
//! because its contacts are loaded harder, which also raises the stress it
//! takes to start crushing them (the crush pressure grows with the
//! confinement, as a yield cap does in critical-state models); scaling the
//! whole curve is one multiplication, exact (bitwise unchanged) at `f = 1`,
//! and needs no change to the EOS's continuity or its unloading rules. The
//! alternative would scale only the elastic moduli (`K_el`, `k_unload`, `G`)
//! and leave `P_el` and the crush curve of paper equation 1 as calibrated:
//! deep material would then reach `P_el` at a smaller strain and crush
//! "earlier" in strain. The strength `Y(P)` is not scaled: it already grows
//! with the (scaled) pressure.
//!
//! Consequences, all automatic: the stable step uses `f (K_t + 4/3 G)`
//! ([`Elements::p_modulus`]); so does the contact penalty `k_n = p_f M / h`
//! (the softer partner's, so the heap keeps its calibrated ratio of wave
//! speed to the local continuum speed at every depth); the absorbing walls'
//! dashpot impedances `rho c` use the scaled speed `c sqrt(f)` of the
//! element the face belongs to; the gravity preload's damping rate uses the
//! column's speed at mid-depth, and the preload cache key includes `n` and
//! `z_ref` ([`crate::gravity_preload::preload_hash`]).
//!
//! # Intrinsic attenuation
//!
//! With `target.inverse_q > 0` target elements carry memory variables
//! ([`Elements::memory`], `n_mech` symmetric tensors each) and their
//! reference stress ([`Elements::stress_ref`]); see
//! [`crate::material::Attenuation`]. With `inverse_q = 0` both are empty and
//! the element stage does nothing extra.

use crate::config::{ImpactorModel, NearFieldConfig, TargetMode};
use crate::material::{BulkViscosity, NeoHookean, PorousEos, Strength};
use crate::mesh::TetMesh;
use crate::tet_geometry::TetShape;

/// Which body an element or node belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Body {
    /// The porous target.
    Target,
    /// The impactor.
    Impactor,
}

/// Node arrays (structure of arrays).
#[derive(Clone, Debug, Default)]
pub struct Nodes {
    /// Reference positions, m.
    pub x0: Vec<[f64; 3]>,
    /// Current positions, m.
    pub x: Vec<[f64; 3]>,
    /// Velocities (at the half step), m/s.
    pub v: Vec<[f64; 3]>,
    /// Total force of the last evaluation, N.
    pub f: Vec<[f64; 3]>,
    /// Lumped mass, kg (the physical mass; used for gravity).
    pub mass: Vec<f64>,
    /// Inertial mass, kg (equal to `mass` except during mass-scaled relaxation).
    pub inertia: Vec<f64>,
    /// Boundary tag bits (see [`crate::mesh::tags`]).
    pub tags: Vec<u8>,
    /// Half the last step of every node, s (global step); see `half_step`.
    pub half_step_all: f64,
    /// Per node, half its last step, s (local time stepping: each level has
    /// its own step); empty under the global step.
    pub half_step: Vec<f64>,
}

/// Element arrays (structure of arrays).
#[derive(Clone, Debug, Default)]
pub struct Elements {
    /// Node indices.
    pub nodes: Vec<[u32; 4]>,
    /// Body of each element.
    pub body: Vec<Body>,
    /// Reference volume, m^3.
    pub volume0: Vec<f64>,
    /// Reference density, kg/m^3.
    pub density0: Vec<f64>,
    /// Reference-configuration shape gradients (for the impactor's deformation gradient).
    pub grad0: Vec<[[f64; 3]; 4]>,
    /// Deviatoric Cauchy stress (xx, yy, zz, xy, yz, zx), Pa.
    pub dev: Vec<[f64; 6]>,
    /// EOS pressure, Pa (positive in compression).
    pub pressure: Vec<f64>,
    /// Bulk viscosity pressure, Pa.
    pub q: Vec<f64>,
    /// Largest volumetric strain reached (irreversible crushed state).
    pub eps_max: Vec<f64>,
    /// Largest EOS pressure reached, Pa.
    pub peak_pressure: Vec<f64>,
    /// Has this element yielded at least once.
    pub yielded: Vec<bool>,
    /// Is the element active (not eroded).
    pub active: Vec<bool>,
    /// Current smallest altitude, m.
    pub h: Vec<f64>,
    /// Current P-wave modulus from the tangent bulk modulus, Pa (for contact penalties).
    pub p_modulus: Vec<f64>,
    /// Current shape (updated by the element stage; used by contact and sensors).
    pub shape: Vec<TetShape>,
    /// Nodal forces of the element (internal), N.
    pub force: Vec<[[f64; 3]; 4]>,
    /// Stable time step of the element from its own stiffness, s.
    pub dt_stable: Vec<f64>,
    /// Depth-dependent stiffness factor `f` of each element (1.0 for the
    /// impactor and for every element when the exponent is 0), dimensionless;
    /// see the module docs.
    pub stiffness_scale: Vec<f64>,
    /// Per element, the outer continuum's strain factor `g`
    /// ([`crate::outer_continuum`]): the EOS is evaluated at `g` times the
    /// volumetric strain (its tangent times `g`); exactly 1.0 outside the
    /// outer continuum. Dimensionless.
    pub strain_scale: Vec<f64>,
    /// Per element, the outer continuum's factor `g_G` on the shear modulus
    /// ([`crate::outer_continuum`]); exactly 1.0 outside it. Dimensionless.
    pub shear_scale: Vec<f64>,
    /// Attenuation memory variables `r_k` (xx, yy, zz, xy, yz, zx), Pa:
    /// entries `n_mech * e .. n_mech * (e + 1)` belong to target element `e`.
    /// Empty without attenuation (or while it is suspended: gravity preload).
    pub memory: Vec<[f64; 6]>,
    /// Per target element, the material stress `s - P I` (tension positive,
    /// Pa) when attenuation was armed: the memory acts on the change from it.
    /// Empty without attenuation.
    pub stress_ref: Vec<[f64; 6]>,
    /// Per element, `[eps_ref, p_ref]` of an elastic far element
    /// (`target.continuum_material = "elastic"`): its scaled volumetric
    /// strain and EOS pressure (Pa) at first contact, about which it
    /// responds linearly; NaN for every other element. Empty until armed
    /// ([`Model::arm_elastic_region`]) and without an elastic outer continuum.
    pub elastic_ref: Vec<[f64; 2]>,
}

/// A roller constraint: the velocity component along `n` is removed.
#[derive(Clone, Copy, Debug)]
pub struct Constraint {
    /// Node.
    pub node: u32,
    /// Unit normal (orthonormal set per node).
    pub n: [f64; 3],
}

/// A Lysmer dashpot on a boundary face: traction -rho (c_p v_n n + c_s v_t).
#[derive(Clone, Copy, Debug)]
pub struct Dashpot {
    /// Nodes of the face.
    pub nodes: [u32; 3],
    /// Outward unit normal.
    pub n: [f64; 3],
    /// Face area / 3 (tributary area per node), m^2.
    pub area3: f64,
    /// rho c_p, Pa s/m.
    pub zp: f64,
    /// rho c_s, Pa s/m.
    pub zs: f64,
}

/// Material constants of the target and impactor.
#[derive(Clone, Copy, Debug)]
pub struct MaterialSet {
    /// Porous EOS of the target.
    pub eos: PorousEos,
    /// Strength of the target.
    pub strength: Strength,
    /// Target shear modulus, Pa.
    pub shear: f64,
    /// Bulk viscosity.
    pub viscosity: BulkViscosity,
    /// Impactor elasticity.
    pub impactor: NeoHookean,
    /// Erosion threshold on V/V0.
    pub erosion_volume_ratio: f64,
    /// Erosion threshold on the largest principal stretch (0 = off).
    pub erosion_stretch: f64,
    /// Eroded target elements' nodes are contact points
    /// (`target.eroded_nodes = "contact"`).
    pub eroded_nodes_contact: bool,
    /// How an eroded node's contacts lose energy
    /// (`target.debris_restitution`, `target.debris_dissipation`); elastic
    /// with the total normal law. The contact, the eroded elements' step and
    /// the level grading all read it here.
    pub debris: crate::contact::debris_law::DebrisLaw,
    /// Unloading rule of the EOS.
    pub unloading: crate::material::Unloading,
    /// Objective stress rate.
    pub stress_rate: crate::material::StressRate,
    /// Crushing elements carry no deviatoric stress
    /// (`target.crush_shear = "relaxed"`).
    pub crush_shear_relaxed: bool,
    /// Factor on the stable step of target elements for their contact
    /// springs: `1 / sqrt(1 + 2 p_f)`. A node of mass `rho V / 4` held by a
    /// penalty spring `k_n A / 3` with `k_n = p_f M / h` on each side has the
    /// frequency `sqrt(2 p_f) c / h` on top of the element's own `c / h`.
    pub contact_dt_factor: f64,
    /// The contact penalty factor `p_f` (for the stable step of target
    /// elements against the impactor's stiffer penalty).
    pub penalty_factor: f64,
    /// Dynamic penalty overlap fraction (0 = off), see
    /// [`crate::config::ContactConfig::dynamic_overlap`].
    pub dynamic_overlap: f64,
    /// Intrinsic attenuation of the target (`None` when `inverse_q` is 0).
    pub attenuation: Option<crate::material::Attenuation>,
}

/// The impactor's rigid-body bookkeeping.
#[derive(Clone, Debug)]
pub struct Impactor {
    /// Its nodes are `first_node..first_node + n_nodes`.
    pub first_node: usize,
    /// Number of impactor nodes.
    pub n_nodes: usize,
    /// Its elements are `first_elem..first_elem + n_elems`.
    pub first_elem: usize,
    /// Number of impactor elements.
    pub n_elems: usize,
    /// Rigid or elastic.
    pub model: ImpactorModel,
    /// Mass of the modelled wedge, kg.
    pub mass: f64,
    /// Mass of the whole sphere, kg.
    pub sphere_mass: f64,
    /// Initial speed, m/s (downward).
    pub speed: f64,
}

/// The whole model state.
#[derive(Clone, Debug)]
pub struct Model {
    /// Nodes.
    pub nodes: Nodes,
    /// Elements.
    pub elems: Elements,
    /// Number of target elements (they come first).
    pub n_target_elems: usize,
    /// Number of target nodes (they come first).
    pub n_target_nodes: usize,
    /// Roller constraints, sorted by node.
    pub constraints: Vec<Constraint>,
    /// Per node, its constraints are `constraints[constraint_start[n]..constraint_start[n + 1]]`.
    pub constraint_start: Vec<u32>,
    /// Absorbing dashpots (acting once the walls are released).
    pub dashpots: Vec<Dashpot>,
    /// The dashpots of absorbing walls that are still held rigid (the
    /// gravity preload); moved to `dashpots` by [`Model::release_walls`].
    pub held_dashpots: Vec<Dashpot>,
    /// Per node, the constant load held since launch, N: the static reaction
    /// a released absorbing wall keeps ([`crate::walls`]) and, under gravity,
    /// the preload's residual ([`crate::preload_balance`]); empty before the
    /// launch and when neither applies.
    pub held_load: Vec<[f64; 3]>,
    /// The roller directions of absorbing walls still held rigid (also in
    /// `constraints` until released).
    pub held_walls: Vec<Constraint>,
    /// The constraints once the held walls are released (empty when none
    /// are held).
    pub unheld_constraints: Vec<Constraint>,
    /// Material constants.
    pub mat: MaterialSet,
    /// The impactor.
    pub impactor: Impactor,
    /// Target mode.
    pub mode: TargetMode,
    /// The target elements that share nodes with their neighbours and form
    /// no contact pairs among themselves: every target element in the
    /// continuum target, the outer continuum ([`crate::outer_continuum`]) in the
    /// discrete one (empty without `target.continuum_beyond`). Always the
    /// last target elements.
    pub bonded: std::ops::Range<usize>,
    /// The outer continuum turns linear elastic at first contact
    /// (`target.continuum_material = "elastic"`; [`Model::arm_elastic_region`]).
    pub elastic_outer_continuum: bool,
    /// For each node, the (element, local vertex) entries that load it, in a
    /// fixed order (CSR): the gather of element forces is deterministic.
    pub node_elem_start: Vec<u32>,
    /// CSR entries `4 * element + local vertex`.
    pub node_elem_entries: Vec<u32>,
    /// Sector angle, rad.
    pub angle: f64,
    /// Per element: a target element with a candidate contact pair with the
    /// impactor (set after each broad-phase update by
    /// [`crate::contact::ContactState::mark_against_impactor`]); its stable
    /// step allows for the impactor's stiffer penalty.
    pub against_impactor: Vec<bool>,
    /// Per element, the stiffest normal-law slot it has against the
    /// impactor (per unit area, Pa/m; incremental law with the dynamic
    /// penalty only, else zeros): set with `against_impactor`.
    pub impactor_slot_stiffness: Vec<f64>,
    /// Largest `M / h` of the impactor's elements at the last broad-phase
    /// update, Pa/m (the penalty scale of impactor-target pairs).
    pub impactor_stiffness: f64,
    /// The dynamic penalty's speed scale, m/s: the impactor's largest node
    /// speed at the broad-phase updates, never rising again once it has
    /// moved (0 before).
    pub impactor_speed: f64,
}

/// Is a tet with initial centroid `c` (m) in the outer continuum of radius `r`
/// (`target.continuum_beyond`; [`crate::outer_continuum`])?
#[inline]
pub fn in_outer_continuum(c: [f64; 3], r: f64) -> bool {
    (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt() > r
}

impl Model {
    /// Velocity of node `n` at the integer step, `v(n - 1/2) + dt/2 a(n)`,
    /// with the roller components of the increment removed: what a sensor
    /// reads (the stored velocity is the half-step one, late by `dt/2`,
    /// which under local time stepping is up to half a cycle).
    pub fn velocity_now(&self, n: usize) -> [f64; 3] {
        let nd = &self.nodes;
        let h = nd.half_step.get(n).copied().unwrap_or(nd.half_step_all);
        self.velocity_after(n, h)
    }

    /// `v(n - 1/2) + h a(n)` of node `n`, roller components of the increment
    /// removed (the rigid impactor's nodes as they are).
    pub fn velocity_after(&self, n: usize, h: f64) -> [f64; 3] {
        let nd = &self.nodes;
        let v = nd.v[n];
        if n >= self.impactor.first_node && self.impactor.model == ImpactorModel::Rigid {
            return v;
        }
        let mi = nd.inertia[n];
        let f = nd.f[n];
        let dv = self.without_constrained(n, [h * f[0] / mi, h * f[1] / mi, h * f[2] / mi]);
        [v[0] + dv[0], v[1] + dv[1], v[2] + dv[2]]
    }

    /// `a` with the components along node `n`'s roller normals removed
    /// (the directions its constraints hold still).
    #[inline]
    pub fn without_constrained(&self, n: usize, mut a: [f64; 3]) -> [f64; 3] {
        for c in &self.constraints
            [self.constraint_start[n] as usize..self.constraint_start[n + 1] as usize]
        {
            let an = a[0] * c.n[0] + a[1] * c.n[1] + a[2] * c.n[2];
            for d in 0..3 {
                a[d] -= an * c.n[d];
            }
        }
        a
    }

    /// Acceleration of node `n` from its current force, m/s^2: `f / m` with
    /// the roller components removed, so that a node on a symmetry plane or
    /// a rigid wall reports the acceleration it has, not the wall's reaction
    /// (a node on the sector's axis, held by both planes, only accelerates
    /// along z).
    pub fn acceleration(&self, n: usize) -> [f64; 3] {
        let (f, m) = (self.nodes.f[n], self.nodes.inertia[n]);
        self.without_constrained(n, [f[0] / m, f[1] / m, f[2] / m])
    }

    /// Kinetic energy of node `n` with its velocity `h` after its stored
    /// one ([`Model::velocity_after`]), J.
    #[inline]
    pub fn node_kinetic_energy(&self, n: usize, h: f64) -> f64 {
        let w = self.velocity_after(n, h);
        0.5 * self.nodes.mass[n] * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
    }

    /// Kinetic energy from every node's velocity after `half_step(n)` of its
    /// acceleration ([`Model::velocity_after`]), summed in fixed point
    /// ([`ranks::FixedSum`]: the same for any thread or rank count).
    pub fn kinetic_energy(&self, half_step: &(dyn Fn(usize) -> f64 + Sync)) -> f64 {
        use rayon::prelude::*;
        const CHUNK: usize = crate::disjoint::CHUNK;
        let nn = self.n_nodes();
        let parts: Vec<ranks::FixedSum> = (0..nn.div_ceil(CHUNK))
            .into_par_iter()
            .map(|ci| {
                let mut s = ranks::FixedSum::new();
                for n in ci * CHUNK..((ci + 1) * CHUNK).min(nn) {
                    s.add(self.node_kinetic_energy(n, half_step(n)));
                }
                s
            })
            .collect();
        let mut total = ranks::FixedSum::new();
        for p in &parts {
            total.merge(p);
        }
        total.value()
    }

    /// The heap's outer continuum ([`crate::outer_continuum`]): [`Model::bonded`]
    /// in the discrete target, empty in the continuum target (where every
    /// target element is bonded and there is no heap).
    pub fn outer_continuum(&self) -> std::ops::Range<usize> {
        match self.mode {
            TargetMode::Discrete => self.bonded.clone(),
            TargetMode::Continuum => 0..0,
        }
    }

    /// The sets of elements that share nodes among themselves and so must
    /// step together under local time stepping: the impactor's elements, and
    /// the heap's outer continuum.
    pub fn level_groups(&self) -> Vec<std::ops::Range<usize>> {
        let mut g = Vec::new();
        let imp = &self.impactor;
        if imp.n_elems > 0 {
            g.push(imp.first_elem..imp.first_elem + imp.n_elems);
        }
        let far = self.outer_continuum();
        if !far.is_empty() {
            g.push(far);
        }
        g
    }

    /// Build the model from a config and the two meshes (target, impactor).
    /// The impactor mesh is given in its initial position (touching z = 0).
    pub fn build(cfg: &NearFieldConfig, target: &TetMesh, impactor: &TetMesh) -> Model {
        let t = &cfg.target;
        let eos = t.eos();
        let strength = t.strength();
        let imp_mat = NeoHookean {
            young: cfg.impactor.young,
            poisson: cfg.impactor.poisson,
            density: cfg.impactor.density,
        };
        let mat = MaterialSet {
            eos,
            strength,
            shear: t.shear_modulus,
            viscosity: BulkViscosity {
                c_lin: t.viscosity_linear,
                c_quad: t.viscosity_quadratic,
            },
            impactor: imp_mat,
            erosion_volume_ratio: t.erosion_volume_ratio,
            erosion_stretch: t.erosion_stretch,
            eroded_nodes_contact: t.eroded_nodes == crate::config::ErodedNodes::Contact,
            // The total normal law has no history for either loss to act on.
            debris: if cfg.contact.normal_law == crate::config::NormalLaw::Incremental {
                crate::contact::debris_law::DebrisLaw::new(
                    t.debris_dissipation,
                    t.debris_restitution,
                )
            } else {
                crate::contact::debris_law::DebrisLaw::Elastic
            },
            unloading: t.unloading,
            stress_rate: t.stress_rate,
            crush_shear_relaxed: t.crush_shear == crate::config::CrushShear::Relaxed,
            contact_dt_factor: 1.0 / (1.0 + 2.0 * cfg.contact.penalty_factor).sqrt(),
            penalty_factor: cfg.contact.penalty_factor,
            dynamic_overlap: cfg.contact.dynamic_overlap,
            attenuation: t.attenuation(),
        };
        let mut nodes = Nodes::default();
        let mut elems = Elements::default();
        let mode = t.mode;
        // Target nodes and elements: owned by each tet in the heap, shared
        // in the continuum and in the heap's outer continuum (which follows the
        // near elements).
        let far_radius = match mode {
            TargetMode::Discrete => t.continuum_beyond,
            TargetMode::Continuum => None,
        };
        let is_far = |e: &usize| match far_radius {
            Some(r) => in_outer_continuum(target.centroid(*e), r),
            None => false,
        };
        if mode == TargetMode::Continuum {
            // The mesh's nodes as they are.
            nodes.x0.extend_from_slice(&target.nodes);
            nodes.tags.extend_from_slice(&target.node_tags);
            for tet in &target.tets {
                elems.nodes.push(*tet);
                elems.body.push(Body::Target);
            }
        }
        let heap = (0..target.tets.len()).filter(|e| mode == TargetMode::Discrete && !is_far(e));
        for tet in heap.map(|e| &target.tets[e]) {
            let base = nodes.x0.len() as u32;
            for &n in tet {
                nodes.x0.push(target.nodes[n as usize]);
                nodes.tags.push(target.node_tags[n as usize]);
            }
            elems.nodes.push([base, base + 1, base + 2, base + 3]);
            elems.body.push(Body::Target);
        }
        let first_bonded = match mode {
            TargetMode::Continuum => 0,
            TargetMode::Discrete => elems.nodes.len(),
        };
        let mut shared = vec![u32::MAX; target.nodes.len()];
        for tet in (0..target.tets.len())
            .filter(is_far)
            .map(|e| &target.tets[e])
        {
            let en = tet.map(|n| {
                let s = &mut shared[n as usize];
                if *s == u32::MAX {
                    *s = nodes.x0.len() as u32;
                    nodes.x0.push(target.nodes[n as usize]);
                    nodes.tags.push(target.node_tags[n as usize]);
                }
                *s
            });
            elems.nodes.push(en);
            elems.body.push(Body::Target);
        }
        let n_target_elems = elems.nodes.len();
        let n_target_nodes = nodes.x0.len();
        // Impactor.
        let first_node = nodes.x0.len();
        nodes.x0.extend_from_slice(&impactor.nodes);
        nodes.tags.extend_from_slice(&impactor.node_tags);
        let first_elem = elems.nodes.len();
        for tet in &impactor.tets {
            let n = tet.map(|k| k + first_node as u32);
            elems.nodes.push(n);
            elems.body.push(Body::Impactor);
        }
        let nn = nodes.x0.len();
        let ne = elems.nodes.len();
        nodes.x = nodes.x0.clone();
        nodes.v = vec![[0.0; 3]; nn];
        nodes.f = vec![[0.0; 3]; nn];
        nodes.mass = vec![0.0; nn];
        elems.volume0 = vec![0.0; ne];
        elems.density0 = vec![0.0; ne];
        elems.grad0 = vec![[[0.0; 3]; 4]; ne];
        elems.shape = vec![TetShape::default(); ne];
        for e in 0..ne {
            let x = elems.nodes[e].map(|n| nodes.x0[n as usize]);
            let s = TetShape::new(&x).expect("mesh validated: no degenerate tet");
            let rho = match elems.body[e] {
                Body::Target => t.density,
                Body::Impactor => cfg.impactor.density,
            };
            elems.volume0[e] = s.volume;
            elems.density0[e] = rho;
            elems.grad0[e] = s.grad;
            elems.shape[e] = s;
            for &n in &elems.nodes[e] {
                nodes.mass[n as usize] += rho * s.volume / 4.0;
            }
        }
        nodes.inertia = nodes.mass.clone();
        elems.dev = vec![[0.0; 6]; ne];
        elems.pressure = vec![0.0; ne];
        elems.q = vec![0.0; ne];
        elems.eps_max = vec![0.0; ne];
        elems.peak_pressure = vec![0.0; ne];
        elems.yielded = vec![false; ne];
        elems.active = vec![true; ne];
        elems.h = elems.shape.iter().map(|s| s.min_altitude()).collect();
        // Depth factor from the initial centroid (exactly 1.0 when off).
        elems.stiffness_scale = (0..ne)
            .map(|e| match elems.body[e] {
                Body::Target => {
                    let mut z = 0.0;
                    for &n in &elems.nodes[e] {
                        z += 0.25 * nodes.x0[n as usize][2];
                    }
                    t.depth_stiffness_factor(-z)
                }
                Body::Impactor => 1.0,
            })
            .collect();
        // The outer continuum's factors on the EOS strain and on G
        // (`outer_continuum`; exactly 1.0 elsewhere).
        let [g_k, g_g] = match mode {
            TargetMode::Discrete if t.continuum_beyond.is_some() => t
                .outer_moduli(cfg.contact.penalty_factor)
                .expect("validated: an outer continuum has its moduli"),
            _ => [1.0, 1.0],
        };
        let far =
            |e: usize| mode == TargetMode::Discrete && (first_bonded..n_target_elems).contains(&e);
        elems.strain_scale = (0..ne).map(|e| if far(e) { g_k } else { 1.0 }).collect();
        elems.shear_scale = (0..ne).map(|e| if far(e) { g_g } else { 1.0 }).collect();
        elems.p_modulus = (0..ne)
            .map(|e| match elems.body[e] {
                Body::Target => {
                    (t.k_el * elems.strain_scale[e]
                        + 4.0 / 3.0 * t.shear_modulus * elems.shear_scale[e])
                        * elems.stiffness_scale[e]
                }
                Body::Impactor => {
                    let (l, mu) = imp_mat.lame();
                    l + 2.0 * mu
                }
            })
            .collect();
        elems.force = vec![[[0.0; 3]; 4]; ne];
        elems.dt_stable = vec![f64::INFINITY; ne];
        // Impactor initial velocity.
        let speed = cfg.impactor.velocity;
        for n in first_node..nn {
            nodes.v[n] = [0.0, 0.0, -speed];
        }
        let imp_mass: f64 = nodes.mass[first_node..].iter().sum();
        let sphere_mass =
            cfg.impactor.density * 4.0 / 3.0 * std::f64::consts::PI * cfg.impactor.radius.powi(3);
        // Node -> element CSR.
        let mut count = vec![0u32; nn + 1];
        for en in &elems.nodes {
            for &n in en {
                count[n as usize + 1] += 1;
            }
        }
        for i in 0..nn {
            count[i + 1] += count[i];
        }
        let mut fill = count.clone();
        let mut entries = vec![0u32; count[nn] as usize];
        for (e, en) in elems.nodes.iter().enumerate() {
            for (a, &n) in en.iter().enumerate() {
                entries[fill[n as usize] as usize] = (4 * e + a) as u32;
                fill[n as usize] += 1;
            }
        }
        let angle = cfg.mesh.angle_deg.to_radians();
        let mut model = Model {
            nodes,
            elems,
            n_target_elems,
            n_target_nodes,
            constraints: Vec::new(),
            constraint_start: Vec::new(),
            dashpots: Vec::new(),
            held_dashpots: Vec::new(),
            held_load: Vec::new(),
            held_walls: Vec::new(),
            unheld_constraints: Vec::new(),
            mat,
            impactor: Impactor {
                first_node,
                n_nodes: nn - first_node,
                first_elem,
                n_elems: ne - first_elem,
                model: cfg.impactor.model,
                mass: imp_mass,
                sphere_mass,
                speed,
            },
            mode,
            bonded: first_bonded..n_target_elems,
            elastic_outer_continuum: mode == TargetMode::Discrete
                && t.continuum_beyond.is_some()
                && t.continuum_material == crate::config::ContinuumMaterial::Elastic,
            node_elem_start: count,
            node_elem_entries: entries,
            angle,
            against_impactor: vec![false; ne],
            impactor_slot_stiffness: vec![0.0; ne],
            impactor_stiffness: 0.0,
            impactor_speed: 0.0,
        };
        model.build_boundaries(cfg.boundary.walls, t.density);
        if !cfg.gravity.enabled {
            // No static load for absorbing walls to hold: dashpots from the
            // start (the forces are all zero yet).
            model.release_walls();
        }
        model.arm_attenuation();
        model
    }

    /// Start (or restart) the intrinsic attenuation from the current state:
    /// every target element's reference stress becomes its material stress
    /// now (`s - P I`, the bulk viscosity left out) and its memory variables
    /// are zeroed. Called when the model is built (stress-free), at the end
    /// of the gravity preload and when the impactor is launched (the start of
    /// the impact run), so a preloaded state stays in equilibrium and only
    /// the waves relax. Nothing without attenuation.
    pub fn arm_attenuation(&mut self) {
        let Some(a) = self.mat.attenuation else {
            return;
        };
        let nt = self.n_target_elems;
        let e = &mut self.elems;
        e.memory.clear();
        e.memory.resize(a.n * nt, [0.0; 6]);
        e.stress_ref.clear();
        e.stress_ref.extend((0..nt).map(|k| {
            let (d, p) = (e.dev[k], e.pressure[k]);
            [d[0] - p, d[1] - p, d[2] - p, d[3], d[4], d[5]]
        }));
    }

    /// Start the elastic outer continuum (`target.continuum_material =
    /// "elastic"`) from the current state: every far element's scaled
    /// volumetric strain and EOS pressure now become the reference it
    /// responds to linearly from here on. Called when the impactor is
    /// launched, so the gravity preload is the heap's own. Nothing without
    /// an elastic outer continuum.
    pub fn arm_elastic_region(&mut self) {
        if !self.elastic_outer_continuum {
            return;
        }
        let far = self.outer_continuum();
        let e = &mut self.elems;
        e.elastic_ref = (0..e.nodes.len())
            .map(|k| {
                if far.contains(&k) && e.body[k] == Body::Target {
                    let eps = (1.0 - e.shape[k].volume / e.volume0[k]) * e.strain_scale[k];
                    [eps, e.pressure[k]]
                } else {
                    [f64::NAN; 2]
                }
            })
            .collect();
    }

    /// Switch the attenuation off until the next [`Model::arm_attenuation`]
    /// (the gravity preload relaxes to the elastic equilibrium, which must
    /// not depend on Q): the memory is dropped.
    pub fn suspend_attenuation(&mut self) {
        self.elems.memory = Vec::new();
        self.elems.stress_ref = Vec::new();
    }

    /// Sum of the memory variables of element `e` (what attenuation takes
    /// off its material stress), Pa; zero without attenuation.
    pub fn memory_stress(&self, e: usize) -> [f64; 6] {
        match self.mat.attenuation {
            Some(a) if e < self.n_target_elems && !self.elems.memory.is_empty() => {
                crate::material::memory_sum(&self.elems.memory[a.n * e..a.n * (e + 1)])
            }
            _ => [0.0; 6],
        }
    }

    /// Number of nodes.
    pub fn n_nodes(&self) -> usize {
        self.nodes.x.len()
    }

    /// Number of elements.
    pub fn n_elems(&self) -> usize {
        self.elems.nodes.len()
    }
}
