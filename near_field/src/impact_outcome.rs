//! What the impact did, measured at the end of a run: how deep the bead
//! went, the crater's depth and radius, and the momentum given to the
//! target against the bead's (the momentum multiplication factor beta),
//! with the ejecta's share.
//!
//! Definitions (choices the paper leaves open; each is a measurement of the
//! run's final state, not a fit):
//! - Bead depth: the depth below the pre-impact surface (z = 0 at first
//!   contact) of the bead's lowest node.
//! - Crater: from the target nodes that lay on the free surface (`TOP`
//!   tag) before the impact and are still within the target's reference
//!   box (horizontally, and above its bottom: loose debris of eroded
//!   elements can fly out of the target over a long record), less the
//!   ejecta, in rings one bead radius wide around the axis; a ring's
//!   level is the median vertical
//!   displacement of its nodes (a heap vertex has one node per element that
//!   shares it, and the median is not moved by the one the bead drags
//!   down). The crater depth is the deepest ring level, or the bead's depth
//!   where the bead lies deeper (it lines the floor). The crater radius is
//!   the outer edge of the rings, counted outward from the axis, whose level
//!   lies below `RIM_FRACTION` of the depth (the innermost ring may lie
//!   higher: the bead pushes the axis nodes aside). This is the transient
//!   crater of the run's last instant, resolved to the surface mesh, not
//!   the final (collapsed) crater of an experiment.
//! - Momentum: in the vertical (the sector's symmetry keeps the horizontal
//!   ones zero), counted from the pre-impact state (the preload's reactions
//!   balance gravity there). The bead's loss `m_b (v_0 - v_end)` is what it
//!   gave the target; ejecta are target nodes above the pre-impact surface
//!   moving up faster than `sqrt(2 g a)` (enough to rise one bead radius
//!   `a` more; `EJECTA_G`), with upward momentum `p_ej`. beta is the downward momentum of
//!   the rest of the target over the bead's initial momentum,
//!   `(m_b (v_0 - v_end) + p_ej) / (m_b v_0)`; the ejecta's share is `p_ej`
//!   over that downward momentum. All in the modelled sector (the ratios
//!   are the whole impact's).

use crate::mesh::tags::TOP;
use crate::model::Model;

/// The crater's edge: where the surface is back above this fraction of the
/// crater depth.
pub const RIM_FRACTION: f64 = 0.1;

/// Gravity of the ejecta criterion, m/s^2: a node is ejecta when it is above
/// the pre-impact surface and moving up fast enough to rise one bead radius
/// more under this gravity (the lab's 9.81 m/s^2, whether or not the run has
/// gravity on: the criterion is a speed, not the run's ballistics).
pub const EJECTA_G: f64 = 9.81;

/// The bead's radius from its nodes' extent (m; 0 without a bead).
fn imp_radius(model: &Model) -> f64 {
    let imp = &model.impactor;
    if imp.n_nodes == 0 {
        return 0.0;
    }
    let r = imp.first_node..imp.first_node + imp.n_nodes;
    let (lo, hi) = model.nodes.x0[r]
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x[2]), hi.max(x[2]))
        });
    0.5 * (hi - lo)
}

/// The pre-impact positions of the target nodes, kept to measure the
/// outcome against.
#[derive(Clone, Debug, Default)]
pub struct PreImpact {
    /// Positions at first contact, m.
    pub x: Vec<[f64; 3]>,
}

impl PreImpact {
    /// Record the target's state now (at first contact).
    pub fn record(model: &Model) -> PreImpact {
        PreImpact {
            x: model.nodes.x[..model.n_target_nodes].to_vec(),
        }
    }
}

/// What the impact did (see the module docs for the definitions).
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct ImpactOutcome {
    /// Time of the measurement, s after first contact.
    pub time: f64,
    /// Depth of the bead's lowest point below the pre-impact surface at the
    /// end, m.
    pub bead_depth: f64,
    /// The largest depth the bead's lowest point reached during the run, m
    /// (the run driver tracks it; `measure` alone gives `bead_depth`).
    pub bead_depth_max: f64,
    /// The bead's vertical velocity at the end, m/s (negative: still going
    /// down).
    pub bead_velocity: f64,
    /// Crater depth, m.
    pub crater_depth: f64,
    /// Crater radius at the surface, m.
    pub crater_radius: f64,
    /// Momentum the bead gave the target, `m_b (v_0 - v_end)`, N s (sector).
    pub momentum_transferred: f64,
    /// The bead's initial momentum, N s (sector).
    pub momentum_bead: f64,
    /// Upward momentum of the ejecta, N s (sector).
    pub momentum_ejecta: f64,
    /// Momentum multiplication factor beta.
    pub beta: f64,
    /// The ejecta's share of the target's downward momentum.
    pub ejecta_share: f64,
    /// Mass of the ejecta, kg (sector).
    pub ejecta_mass: f64,
}

/// Depth of the bead's lowest node below the pre-impact surface (z = 0),
/// m; 0 without a bead.
pub fn bead_depth(model: &Model) -> f64 {
    let imp = &model.impactor;
    if imp.n_nodes == 0 {
        return 0.0;
    }
    let zmin = model.nodes.x[imp.first_node..imp.first_node + imp.n_nodes]
        .iter()
        .map(|x| x[2])
        .fold(f64::INFINITY, f64::min);
    (-zmin).max(0.0)
}

/// Measure the outcome of the impact in `model` at time `time` against the
/// pre-impact state `pre`; `v0` is the bead's launch speed (m/s).
pub fn measure(model: &Model, pre: &PreImpact, time: f64, v0: f64) -> ImpactOutcome {
    let imp = &model.impactor;
    let n_t = model.n_target_nodes.min(pre.x.len());
    // The bead's velocity: its nodes' mass-weighted mean (a rigid bead's
    // nodes all move with it).
    let range = imp.first_node..imp.first_node + imp.n_nodes;
    let (pz, mz) = range.fold((0.0, 0.0), |(p, m), n| {
        let mn = model.nodes.mass[n];
        (p + mn * model.nodes.v[n][2], m + mn)
    });
    let bead_vz = if mz > 0.0 { pz / mz } else { 0.0 };
    let bead_depth = bead_depth(model);
    let radius = imp_radius(model);
    // Ejecta: above the pre-impact surface and moving up fast enough to
    // rise a bead radius more (not the surface's elastic motion).
    let v_min = (2.0 * EJECTA_G * radius).sqrt();
    let (mut p_ej, mut m_ej) = (0.0, 0.0);
    let mut is_ejecta = vec![false; n_t];
    for n in 0..n_t {
        let (x, v) = (model.nodes.x[n], model.nodes.v[n]);
        if x[2] > 0.0 && v[2] > v_min {
            is_ejecta[n] = true;
            p_ej += model.nodes.mass[n] * v[2];
            m_ej += model.nodes.mass[n];
        }
    }
    // The crater profile: the pre-impact surface nodes in rings of the
    // bead's radius around the axis, each ring's level the median of its
    // nodes' vertical displacement (a heap vertex has one node per element
    // that shares it; the median is not moved by the one a bead drags down).
    let width = radius.max(1e-6);
    // Debris that has left the target's reference box is no part of the
    // surface (loose nodes of eroded elements can fly far over a long
    // record).
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in &pre.x[..n_t] {
        for d in 0..3 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    // Within the box's horizontal extent and above its bottom (the surface
    // may heave above its top).
    let inside = |x: [f64; 3]| (0..2).all(|d| x[d] >= lo[d] && x[d] <= hi[d]) && x[2] >= lo[2];
    let mut rings: Vec<Vec<f64>> = Vec::new();
    for n in 0..n_t {
        if model.nodes.tags[n] & TOP == 0 || is_ejecta[n] || !inside(model.nodes.x[n]) {
            continue;
        }
        let p = pre.x[n];
        let k = ((p[0] * p[0] + p[1] * p[1]).sqrt() / width) as usize;
        if k >= rings.len() {
            rings.resize(k + 1, Vec::new());
        }
        rings[k].push(model.nodes.x[n][2] - p[2]);
    }
    let level: Vec<Option<f64>> = rings
        .iter_mut()
        .map(|v| {
            (!v.is_empty()).then(|| {
                v.sort_by(f64::total_cmp);
                v[v.len() / 2]
            })
        })
        .collect();
    let deepest = level.iter().flatten().fold(0.0f64, |a, &z| a.min(z));
    let crater_depth = (-deepest).max(bead_depth);
    // The radius: the outer edge of the rings, counted from the axis, that
    // lie below `RIM_FRACTION` of the depth (empty rings skipped).
    let mut crater_radius = 0.0;
    for (k, l) in level.iter().enumerate() {
        match l {
            Some(z) if *z < -RIM_FRACTION * crater_depth => crater_radius = (k + 1) as f64 * width,
            Some(_) if k > 0 => break,
            _ => {}
        }
    }
    let m_b = imp.mass;
    let momentum_bead = m_b * v0;
    let momentum_transferred = m_b * (v0 + bead_vz);
    let down = momentum_transferred + p_ej;
    ImpactOutcome {
        time,
        bead_depth,
        bead_depth_max: bead_depth,
        bead_velocity: bead_vz,
        crater_depth,
        crater_radius,
        momentum_transferred,
        momentum_bead,
        momentum_ejecta: p_ej,
        beta: if momentum_bead > 0.0 {
            down / momentum_bead
        } else {
            0.0
        },
        ejecta_share: if down > 0.0 { p_ej / down } else { 0.0 },
        ejecta_mass: m_ej,
    }
}

impl std::fmt::Display for ImpactOutcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "impact at {:.2e} s: bead {:.2} cm deep (at most {:.2}) moving at {:+.2} m/s; crater {:.2} cm deep, {:.2} cm in radius; beta {:.3} (momentum to the target {:.3e} N s of the bead's {:.3e}, ejecta {:.3e} N s = {:.1} % of the target's, {:.3e} kg in the sector)",
            self.time,
            100.0 * self.bead_depth,
            100.0 * self.bead_depth_max,
            self.bead_velocity,
            100.0 * self.crater_depth,
            100.0 * self.crater_radius,
            self.beta,
            self.momentum_transferred,
            self.momentum_bead,
            self.momentum_ejecta,
            100.0 * self.ejecta_share,
            self.ejecta_mass
        )
    }
}
