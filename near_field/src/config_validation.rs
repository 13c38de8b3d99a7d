//! Validation of the near-field configuration: every value checked, the
//! error naming the first offending key and what would be valid.
//!
//! It lives outside `config` because some limits are the solver's own
//! (`multi_rate::MAX_LEVELS`, the attenuation's mechanisms, the heap's
//! stable Courant factor, the measured penalty range of the outer continuum):
//! `config` itself imports nothing from the solver.

use crate::config::error::{at_most_half_the_domain, err, non_negative, positive};
use crate::config::{
    outside_sector, ConfigError, ContinuumMaterial, MeshSource, NearFieldConfig, Stepping,
    TargetMode,
};

impl NearFieldConfig {
    /// Check every value; the error names the first offending key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let m = &self.mesh;
        positive("mesh.radius", m.radius, "m")?;
        positive("mesh.depth", m.depth, "m")?;
        if !(m.angle_deg > 0.0 && m.angle_deg <= 180.0) {
            return Err(err(
                "mesh.angle_deg",
                format!("must be in (0, 180] degrees, got {}", m.angle_deg),
            ));
        }
        positive("mesh.h_min", m.h_min, "m")?;
        positive("mesh.h_max", m.h_max, "m")?;
        non_negative("mesh.growth", m.growth, "m/m")?;
        if m.h_max < m.h_min {
            return Err(err(
                "mesh.h_max",
                format!("must be >= mesh.h_min ({}), got {}", m.h_min, m.h_max),
            ));
        }
        non_negative("mesh.fine_radius", m.fine_radius, "m (0: no outer zone)")?;
        if m.fine_radius > 0.0 {
            if m.h_far.is_nan() || m.h_far < m.h_max {
                return Err(err(
                    "mesh.h_far",
                    format!(
                        "with mesh.fine_radius set, must be >= mesh.h_max ({} m), got {}",
                        m.h_max, m.h_far
                    ),
                ));
            }
            at_most_half_the_domain("mesh.h_far", m.h_far, m)?;
        } else if m.h_far != 0.0 {
            return Err(err(
                "mesh.h_far",
                format!(
                    "is used only with mesh.fine_radius > 0 (the outer zone); got h_far = {} without it",
                    m.h_far
                ),
            ));
        }
        at_most_half_the_domain("mesh.h_max", m.h_max, m)?;
        if m.source == MeshSource::Gmsh && m.file.is_none() {
            return Err(err(
                "mesh.file",
                "required when mesh.source = \"gmsh\" (a Gmsh MSH 4.1 file)",
            ));
        }
        let t = &self.target;
        positive("target.density", t.density, "kg/m^3")?;
        positive("target.k_el", t.k_el, "Pa")?;
        positive("target.shear_modulus", t.shear_modulus, "Pa")?;
        positive("target.p_el", t.p_el, "Pa")?;
        positive("target.k_trans", t.k_trans, "Pa")?;
        positive("target.m", t.m, "(dimensionless)")?;
        if !(t.eps_fc > 0.0 && t.eps_fc < 1.0) {
            return Err(err(
                "target.eps_fc",
                format!("must be in (0, 1) (the porosity), got {}", t.eps_fc),
            ));
        }
        if t.p_el / t.k_el >= t.eps_fc {
            return Err(err(
                "target.p_el",
                format!(
                    "P_el / K_el = {} must be below eps_fc = {}",
                    t.p_el / t.k_el,
                    t.eps_fc
                ),
            ));
        }
        positive("target.k_fc", t.k_fc, "Pa")?;
        positive("target.k_unload", t.k_unload, "Pa")?;
        non_negative("target.s_c", t.s_c, "Pa")?;
        non_negative("target.s_max", t.s_max, "Pa")?;
        positive("target.p_smax", t.p_smax, "Pa")?;
        if t.s_max < t.s_c {
            return Err(err(
                "target.s_max",
                format!("must be >= target.s_c ({}), got {}", t.s_c, t.s_max),
            ));
        }
        non_negative("target.viscosity_linear", t.viscosity_linear, "")?;
        non_negative("target.viscosity_quadratic", t.viscosity_quadratic, "")?;
        if !(0.0..1.0).contains(&t.erosion_volume_ratio) {
            return Err(err(
                "target.erosion_volume_ratio",
                format!("must be in [0, 1), got {}", t.erosion_volume_ratio),
            ));
        }
        if t.erosion_stretch != 0.0 && !(t.erosion_stretch.is_finite() && t.erosion_stretch > 1.0) {
            return Err(err(
                "target.erosion_stretch",
                format!(
                    "must be 0 (off) or a stretch > 1 (e.g. 2: eroded when pulled to twice its length), got {}",
                    t.erosion_stretch
                ),
            ));
        }
        let n = t.depth_stiffness_exponent;
        if !(n.is_finite() && (0.0..=2.0).contains(&n)) {
            return Err(err(
                "target.depth_stiffness_exponent",
                format!(
                    "must be in [0, 2] (dimensionless; 0 = off, Hertz-Mindlin 1/3, granular media 0.25-0.5), got {n}"
                ),
            ));
        }
        positive(
            "target.depth_stiffness_reference",
            t.depth_stiffness_reference,
            "m",
        )?;
        if let Some(r) = t.continuum_beyond {
            if t.mode != TargetMode::Discrete {
                return Err(err(
                    "target.continuum_beyond",
                    "is the outer continuum of the discrete heap: it needs target.mode = \"discrete\" (the continuum target has no heap to join)".to_string(),
                ));
            }
            if !(r.is_finite() && r >= 0.0) {
                return Err(err(
                    "target.continuum_beyond",
                    format!("must be a distance >= 0 in m from the impact point, got {r}"),
                ));
            }
        }
        if t.continuum_material == ContinuumMaterial::Elastic && t.continuum_beyond.is_none() {
            return Err(err(
                "target.continuum_material",
                "\"elastic\" acts on the outer continuum only: set target.continuum_beyond = R (m) too, or use \"heap\"".to_string(),
            ));
        }
        if let Some(f) = t.continuum_stiffness {
            if t.mode == TargetMode::Continuum {
                return Err(err(
                    "target.continuum_stiffness",
                    "gives the discrete heap's moduli over its elements' (for the outer continuum and the coupling medium); in target.mode = \"continuum\" the moduli are the material's: remove the key".to_string(),
                ));
            }
            if !f.iter().all(|g| g.is_finite() && *g > 0.0 && *g <= 1.0) {
                return Err(err(
                    "target.continuum_stiffness",
                    format!("must be [g_M, g_G], each in (0, 1] (the outer continuum's P and shear moduli over the element material's; the heap is softer), got {f:?}"),
                ));
            }
        } else if t.mode == TargetMode::Discrete
            && (t.continuum_beyond.is_some() || !self.coupling.radii.is_empty())
            && crate::outer_continuum::heap_moduli_ratio(self.contact.penalty_factor).is_none()
        {
            return Err(err(
                "target.continuum_stiffness",
                format!(
                    "the heap's wave speeds are measured for contact.penalty_factor {}..{} only, got {}: give target.continuum_stiffness = [g_M, g_G], the heap's (c / c_continuum)^2 for P and S at that penalty",
                    crate::outer_continuum::MEASURED_PENALTY[0],
                    crate::outer_continuum::MEASURED_PENALTY[crate::outer_continuum::MEASURED_PENALTY.len() - 1],
                    self.contact.penalty_factor
                ),
            ));
        }
        if let Some([g_k, _]) = t.outer_moduli(self.contact.penalty_factor) {
            if g_k <= 0.0 {
                return Err(err(
                    "target.continuum_stiffness",
                    format!("gives the outer continuum a bulk factor {g_k} <= 0 (g_M (K + 4/3 G) must exceed 4/3 g_G G)"),
                ));
            }
        }
        let q = t.inverse_q;
        if !(q.is_finite() && (0.0..=0.5).contains(&q)) {
            return Err(err(
                "target.inverse_q",
                format!("must be in [0, 0.5] (1/Q, dimensionless; 0 = off), got {q}"),
            ));
        }
        let [f1, f2] = t.attenuation_band;
        if !(f1.is_finite() && f2.is_finite() && f1 > 0.0 && f2 > f1) {
            return Err(err(
                "target.attenuation_band",
                format!(
                    "must be [f_min, f_max] Hz with 0 < f_min < f_max, got {:?}",
                    t.attenuation_band
                ),
            ));
        }
        if !(1..=crate::material::MAX_MECHANISMS).contains(&t.attenuation_mechanisms) {
            return Err(err(
                "target.attenuation_mechanisms",
                format!(
                    "must be 1 to {}, got {}",
                    crate::material::MAX_MECHANISMS,
                    t.attenuation_mechanisms
                ),
            ));
        }
        if q > 0.0 {
            crate::material::Attenuation::fit(q, t.attenuation_band, t.attenuation_mechanisms)
                .map_err(|m| err("target.inverse_q", m))?;
        }
        let c = &self.contact;
        positive(
            "contact.penalty_factor",
            c.penalty_factor,
            "(dimensionless)",
        )?;
        non_negative("contact.tangential_ratio", c.tangential_ratio, "")?;
        non_negative("contact.friction", c.friction, "")?;
        if !(c.buffer > 0.0 && c.buffer <= 1.0) {
            return Err(err(
                "contact.buffer",
                format!(
                    "must be in (0, 1] (fraction of the element size), got {}",
                    c.buffer
                ),
            ));
        }
        if !(t.debris_restitution > 0.0 && t.debris_restitution <= 1.0) {
            return Err(err(
                "target.debris_restitution",
                format!(
                    "must be in (0, 1] (1: elastic debris contacts), got {}",
                    t.debris_restitution
                ),
            ));
        }
        let i = &self.impactor;
        if self.contact.bead_surface == Some(crate::config::BeadSurface::Sphere)
            && i.model != crate::config::ImpactorModel::Rigid
        {
            return Err(err(
                "contact.bead_surface",
                "\"sphere\" needs impactor.model = \"rigid\" (an elastic bead deforms); use \"mesh\" or leave it out",
            ));
        }
        positive("impactor.radius", i.radius, "m")?;
        non_negative("impactor.velocity", i.velocity, "m/s")?;
        positive("impactor.density", i.density, "kg/m^3")?;
        positive("impactor.young", i.young, "Pa")?;
        if !(i.poisson > -1.0 && i.poisson < 0.5) {
            return Err(err(
                "impactor.poisson",
                format!("must be in (-1, 0.5), got {}", i.poisson),
            ));
        }
        positive("impactor.h", i.h, "m")?;
        if i.h > i.radius {
            return Err(err(
                "impactor.h",
                format!(
                    "must be at most the impactor radius ({} m), got {}",
                    i.radius, i.h
                ),
            ));
        }
        let g = &self.gravity;
        non_negative("gravity.g", g.g, "m/s^2")?;
        if !(g.relax_tolerance > 0.0 && g.relax_tolerance < 1.0) {
            return Err(err(
                "gravity.relax_tolerance",
                format!("must be in (0, 1), got {}", g.relax_tolerance),
            ));
        }
        if g.relax_max_steps == 0 {
            return Err(err("gravity.relax_max_steps", "must be at least 1"));
        }
        let tm = &self.time;
        positive("time.end", tm.end, "s")?;
        if tm.max_level > crate::multi_rate::MAX_LEVELS - 1 {
            return Err(err(
                "time.max_level",
                format!(
                    "must be at most {}, got {}",
                    crate::multi_rate::MAX_LEVELS - 1,
                    tm.max_level
                ),
            ));
        }
        if tm.stepping == Stepping::Local && self.target.mode == TargetMode::Continuum {
            return Err(err(
                "time.stepping",
                "\"local\" needs target.mode = \"discrete\" (continuum nodes are shared between levels); use stepping = \"global\" with the continuum target".to_string(),
            ));
        }
        if !(tm.safety > 0.0 && tm.safety < 1.0) {
            return Err(err(
                "time.safety",
                format!("must be in (0, 1), got {}", tm.safety),
            ));
        }
        let heap_limit = crate::element_stage::largest_stable_safety(self.contact.tangential_ratio);
        if tm.safety >= heap_limit {
            return Err(err(
                "time.safety",
                format!(
                    "must be below 1 / sqrt(1 + contact.tangential_ratio) = {heap_limit:.3} with contact.tangential_ratio = {} (the stick springs stiffen the contact beyond the stable step's estimate; see element_stage::largest_stable_safety), got {}",
                    self.contact.tangential_ratio, tm.safety
                ),
            ));
        }
        if !(tm.energy_error_limit > 0.0 && tm.energy_error_limit.is_finite()) {
            return Err(err(
                "time.energy_error_limit",
                format!("must be a positive number, got {}", tm.energy_error_limit),
            ));
        }
        if tm.stability_every == 0 {
            return Err(err("time.stability_every", "must be at least 1"));
        }
        let o = &self.output;
        positive("output.sensor_interval", o.sensor_interval, "s")?;
        positive("output.energy_interval", o.energy_interval, "s")?;
        for (k, s) in o.snapshots.iter().enumerate() {
            if !(s.is_finite() && *s >= 0.0 && *s <= tm.end) {
                return Err(err(
                    &format!("output.snapshots[{k}]"),
                    format!("must be in [0, time.end = {}] s, got {s}", tm.end),
                ));
            }
        }
        let cp = &self.coupling;
        positive("coupling.interval", cp.interval, "s")?;
        positive("coupling.face_size_factor", cp.face_size_factor, "")?;
        for (k, r) in cp.radii.iter().enumerate() {
            let key = format!("coupling.radii[{k}]");
            positive(&key, *r, "m")?;
            if *r >= m.radius.min(m.depth) {
                return Err(err(
                    &key,
                    format!(
                        "must be inside the domain (< {} m), got {r}",
                        m.radius.min(m.depth)
                    ),
                ));
            }
            if *r <= 2.0 * i.radius {
                return Err(err(
                    &key,
                    format!(
                        "must lie well outside the impactor (> {} m), got {r}",
                        2.0 * i.radius
                    ),
                ));
            }
        }
        let mut names = std::collections::BTreeSet::new();
        for (k, s) in self.sensors.iter().enumerate() {
            let key = format!("sensor[{k}]");
            if s.name.is_empty()
                || !s
                    .name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
            {
                return Err(err(
                    &format!("{key}.name"),
                    format!(
                        "must be a non-empty ASCII name (letters, digits, _ or -), got {:?}",
                        s.name
                    ),
                ));
            }
            if !names.insert(s.name.clone()) {
                return Err(err(
                    &format!("{key}.name"),
                    format!("duplicate sensor name {:?}", s.name),
                ));
            }
            if let Some(why) = outside_sector(s.position, m) {
                return Err(err(
                    &format!("{key}.position"),
                    format!("{:?} is outside the target: {why}", s.position),
                ));
            }
        }
        Ok(())
    }
}
