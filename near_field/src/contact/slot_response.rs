//! The response of one contact slot: how a point at depth `d` under a
//! surface of outward normal `n` becomes a force, the normal law of the slot
//! ([`super::normal_law`], with the losses of eroded nodes' contacts,
//! [`super::debris_law`]) and the Coulomb stick-slip, shared by the points against an
//! element's faces ([`super::penalty`]) and against the bead's sphere
//! ([`super::bead_sphere`]); and the bookkeeping of a slot's histories.

use super::debris_law::DebrisLaw;
use super::normal_law::{hysteretic_force, stored_energy_unloading, NormalHistory, NO_CONTACT};
use super::ContactParams;
use crate::model::Model;
use crate::tet_geometry::dot;

/// What a contact point is.
#[derive(Clone, Copy, Debug)]
pub(super) enum PointKind {
    /// A quadrature point of an active element's face of outward normal
    /// `0` (unit).
    Face([f64; 3]),
    /// A node of an eroded element, of lumped mass `mass` (kg): loose
    /// powder, its contacts lossy by [`super::debris_law`].
    Node {
        /// The node's lumped mass, kg.
        mass: f64,
    },
}

impl PointKind {
    /// Node `m` of eroded element `el`, with its lumped mass.
    #[inline]
    pub(super) fn node(model: &Model, el: usize, m: usize) -> Self {
        PointKind::Node {
            mass: model.nodes.mass[model.elems.nodes[el][m] as usize],
        }
    }
}

/// The load-bearing share of a contact point of weight `area3` (m^2)
/// against a surface of outward normal `n`: a face point of outward normal
/// `nf` carries `area3 max(0, -nf . n)` (only a face turned towards the
/// surface carries load); a node of an eroded element (no face) carries its
/// whole share.
#[inline]
pub(super) fn projected_area(kind: PointKind, n: [f64; 3], area3: f64) -> f64 {
    match kind {
        PointKind::Face(nf) => area3 * (-dot(nf, n)).max(0.0),
        PointKind::Node { .. } => area3,
    }
}

/// The force on a contact point at depth `d` (m, > 0) along the outward
/// normal `n` of the surface it is pushed out through, with projected area
/// `a` (m^2, > 0), penalty `k_area` (Pa/m), velocity `vr` (m/s) relative to
/// that surface and the slot's histories: the normal force (the slot's
/// normal law) and the Coulomb stick-slip force; a node of an eroded
/// element (`kind`) loses energy by the params' [`DebrisLaw`]. Returns
/// (force on the point, N; elastic energy stored in the slot, J; friction
/// dissipated, J; energy the debris law took, J).
#[allow(clippy::too_many_arguments)]
#[inline]
pub(super) fn slot_response(
    st: &ContactParams,
    n: [f64; 3],
    d: f64,
    a: f64,
    k_area: f64,
    vr: [f64; 3],
    ft_hist: &mut [f64; 3],
    mut n_hist: Option<&mut NormalHistory>,
    dt: f64,
    kind: PointKind,
) -> ([f64; 3], f64, f64, f64) {
    let k = k_area * a;
    let mut lost = 0.0;
    let vn = dot(vr, n);
    let law = match kind {
        PointKind::Node { .. } => st.debris,
        PointKind::Face(_) => DebrisLaw::Elastic,
    };
    let unload = law.unload();
    // Normal force; a fresh incremental slot counts only the depth the point
    // can have reached in the time since the last evaluation (`-vn dt`,
    // `n` outward), not an overlap it was found in.
    let (mut fn_mag, k_slot) = match n_hist.as_deref_mut() {
        Some(h) => {
            let (f, l) = hysteretic_force(h, k_area, a, d, (-vn).max(0.0) * dt, unload);
            lost = l;
            (f, h[2] * h[3])
        }
        None => (k * d, k),
    };
    // The debris dashpot beside the spring (never pulling); it takes
    // `(f_s - f) v_n` per unit time.
    if let (DebrisLaw::Dashpot { damping_ratio }, PointKind::Node { mass }) = (law, kind) {
        let c = 2.0 * damping_ratio * (k_slot * mass).sqrt();
        let damped = (fn_mag - c * vn).max(0.0);
        lost += (fn_mag - damped) * vn * dt;
        fn_mag = damped;
    }
    let vt = [vr[0] - vn * n[0], vr[1] - vn * n[1], vr[2] - vn * n[2]];
    // Rotate the stick force into the current tangent plane, keeping its size.
    let old = dot(*ft_hist, *ft_hist).sqrt();
    let fh = *ft_hist;
    let fhn = dot(fh, n);
    let mut ft = [fh[0] - fhn * n[0], fh[1] - fhn * n[1], fh[2] - fhn * n[2]];
    let lt = dot(ft, ft).sqrt();
    if lt > 0.0 {
        let s = old / lt;
        ft = [ft[0] * s, ft[1] * s, ft[2] * s];
    }
    // The stick spring follows the slot's normal spring (its ratcheted
    // stiffness and area with the incremental law).
    let kt = st.tangential_ratio * k_slot;
    for c in 0..3 {
        ft[c] -= kt * vt[c] * dt;
    }
    let mut friction = 0.0;
    let fmax = st.friction * fn_mag;
    let ftl = dot(ft, ft).sqrt();
    if kt == 0.0 {
        ft = [0.0; 3];
    } else if ftl > fmax {
        friction = (ftl - fmax) / kt * fmax;
        let s = if ftl > 0.0 { fmax / ftl } else { 0.0 };
        ft = [ft[0] * s, ft[1] * s, ft[2] * s];
    }
    *ft_hist = ft;
    let f = [
        fn_mag * n[0] + ft[0],
        fn_mag * n[1] + ft[1],
        fn_mag * n[2] + ft[2],
    ];
    let mut elastic = match n_hist {
        Some(h) => stored_energy_unloading(h, unload),
        None => 0.5 * k * d * d,
    };
    if kt > 0.0 {
        elastic += 0.5 * dot(ft, ft) / kt;
    }
    (f, elastic, friction, lost)
}

/// Before slot `3 m` of an eroded element serves its node `m` (area share
/// `a_node`, m^2): a history left by the face point that used the slot
/// while the element was active is cleared. Carried over, its traction and
/// depth would act at once at the node's depth, a force jump with no work
/// done on it. A node slot's ratcheted area is `a_node` exactly; a face
/// point's is at most a third of its face, which is less than `a_node`
/// (two thirds of the mean face area: a tetrahedron's face is smaller than
/// the sum of the other three), so the area tells them apart. A guard: on
/// the tank case it changed nothing (a freshly eroded element searches
/// with new boxes, so its pairs, and their slots, are new). With the total
/// law there is no normal history, and nothing is cleared.
#[inline]
pub(super) fn forget_face_history(
    ft_hist: &mut [f64; 3],
    n_hist: Option<&mut NormalHistory>,
    a_node: f64,
) {
    if let Some(h) = n_hist {
        if h[3] != 0.0 && h[3] < a_node {
            *h = NO_CONTACT;
            *ft_hist = [0.0; 3];
        }
    }
}

/// A slot out of contact: no stick force, no normal-law history.
#[inline]
pub(super) fn clear_slot(ft_hist: &mut [f64; 3], n_hist: Option<&mut NormalHistory>) {
    *ft_hist = [0.0; 3];
    if let Some(h) = n_hist {
        *h = NO_CONTACT;
    }
}
