//! What the impact did, measured at the end of a run: how deep the bead
//! went, the crater's depth and radius, and the momentum given to the
//! target against the bead's (the momentum multiplication factor beta),
//! with the ejecta's share.
//!
//! Definitions (choices the paper leaves open; each is a measurement of the
//! run's final state, not a fit):
//! - Bead depth: the depth below the pre-impact surface (z = 0 at first
//!   contact) of the bead's lowest node.
//! - Crater: the cavity in the target's material now, measured on the
//!   target nodes that are not ejecta (below) and still within the target's
//!   reference box (horizontally, and above its bottom: loose debris of
//!   eroded elements can fly out of the target over a long record) and
//!   belong to an intact element (not to the loose debris of eroded ones).
//!   The depth is that of the highest such node within half a bead radius
//!   `a` of the axis (by its current position: the axis is a line of mesh
//!   vertices, so the column has nodes unless all were excavated; within
//!   `a` it would take the hole's walls), below the pre-impact surface, or
//!   the bead's depth where that column is empty. Intact material that
//!   slid back into the hole counts (an apparent crater, as measured in an
//!   experiment). The radius is the innermost current horizontal distance
//!   from the axis of the nodes that were on the free surface (`TOP` tag)
//!   before the impact and are still above `RIM_FRACTION` of the depth: the
//!   inner edge of the surface that was not excavated. Both are of the run's last instant (the transient
//!   crater when the record is short, resolved to the mesh), not the final
//!   collapsed crater of an experiment. An earlier measure followed the
//!   pre-impact surface nodes in rings around the axis; excavation carries
//!   those away (on the default run, 163 of the 165 within 5 cm of the axis
//!   were ejecta at 12 ms) and it read a radius of 0.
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

/// The crater's edge: where the surface that is left lies above this
/// fraction of the crater depth below the pre-impact surface.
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
    // Debris that has left the target's reference box is no part of the
    // crater (loose nodes of eroded elements can fly far over a long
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
    // A node of an intact (not eroded) element: loose debris of eroded
    // elements is no wall or floor.
    let intact = |n: usize| {
        model.node_elem_entries
            [model.node_elem_start[n] as usize..model.node_elem_start[n + 1] as usize]
            .iter()
            .any(|&entry| model.elems.active[(entry / 4) as usize])
    };
    let in_crater = |n: usize| !is_ejecta[n] && inside(model.nodes.x[n]) && intact(n);
    let r_now = |n: usize| {
        let x = model.nodes.x[n];
        (x[0] * x[0] + x[1] * x[1]).sqrt()
    };
    // The pre-impact surface level (z = 0 at first contact).
    let z0 = pre.x[..n_t]
        .iter()
        .enumerate()
        .filter(|(n, _)| model.nodes.tags[*n] & TOP != 0)
        .map(|(_, p)| p[2])
        .fold(f64::NEG_INFINITY, f64::max)
        .min(0.0);
    let width = radius.max(1e-6);
    let axis_top = (0..n_t)
        .filter(|&n| in_crater(n) && r_now(n) < 0.5 * width)
        .map(|n| model.nodes.x[n][2])
        .fold(f64::NEG_INFINITY, f64::max);
    let crater_depth = if axis_top.is_finite() {
        (z0 - axis_top).max(0.0)
    } else {
        bead_depth
    };
    // The inner edge of the surface that is left (0 without a crater, or
    // with no surface left).
    let crater_radius = (0..n_t)
        .filter(|&n| {
            crater_depth > 0.0
                && model.nodes.tags[n] & TOP != 0
                && in_crater(n)
                && model.nodes.x[n][2] - z0 > -RIM_FRACTION * crater_depth
        })
        .map(r_now)
        .reduce(f64::min)
        .unwrap_or(0.0);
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
