//! The rigid bead's exact sphere as the surface the target's contact points
//! meet (`contact.bead_surface = "sphere"`, the embedded default's).
//!
//! Why. The bead is a continuous body of tetrahedra, and a point found in
//! one of its elements is pushed out through that element's nearest exit
//! face, a face on the bead's surface ([`super::penalty`]). The elements
//! of the bead's outer layer have such a face; those inside have none. A
//! target point that gets past the outer layer (about one bead element,
//! 1.6 mm of the 3.15 mm radius on the default mesh) meets no face, is not
//! pushed back, and the bead passes over it. Measured on the tank case cut
//! to a 0.45 m sector (3 mm elements at the impact, gravity, 5 ms): from
//! 0.3 ms on, two to four nodes of intact target elements and up to ten of
//! eroded ones sat inside the bead at 0.56-0.95 of its radius with no force
//! on them, and from 2.2 to 2.9 ms the bead fell freely through the crushed
//! material (-5.68 m/s, only gravity on it) until it hit the intact floor
//! and bounced. On the 1 m domain of the embedded default it fell through
//! for 2.5 ms and left the crater at 2.3 m/s.
//!
//! What. For a rigid bead the surface is known exactly: the sphere of
//! radius `a` about the bead's centre `c` (which moves with the bead). A
//! target contact point `q` (a face quadrature point of an active element,
//! or a node of an eroded element whose nodes touch) is inside when
//! `|q - c| < a`, at the depth `d = a - |q - c|` along the outward radial
//! normal `n = (q - c) / |q - c|`: the gradient of the depth, so the
//! penalty `k d^2 / 2` is a potential whatever the depth, with no interior
//! element and no face to switch between. The normal and stick laws are
//! those of every other slot ([`super::penalty::slot_response`]), at the
//! same half weight of the two passes (the bead's own face points still
//! meet the target's elements, [`super::penalty`]: on a mesh coarser than
//! the bead, where the target's face points lie further apart than the
//! bead's diameter, they are what the bead meets). The reaction is shared
//! equally by the four nodes of one bead element; the bead is rigid, so
//! only the sum acts.
//!
//! Why the configs use it (with lossy debris). Alone, it stops the bead
//! hard (2.5 cm by 0.2 ms on the tank case cut to 0.45 m) and the debris it
//! drives into the crater floor, eroded nodes with elastic contacts, spring
//! back and throw it out at 69 m/s. With lossy debris contacts
//! (`target.debris_restitution = 0.1`, a spring-dashpot,
//! [`super::debris_law`]) the bead comes to rest in its crater: on the
//! embedded default 5.79 cm at most and 5.26 cm at 0.1 s, moving at
//! 0.03 m/s, against 6.61 cm and out of the crater at 1.35 m/s on the mesh
//! with elastic debris. A bilinear lossy spring in place of the dashpot
//! stopped the bead too but put signal ahead of the wave (Table 1 run 4's
//! elastic pick at 217 m/s against the continuum's 162 m/s); with the
//! dashpot it is 164 m/s. The code's default (the key absent) stays
//! `"mesh"`, so that configs written before keep their results; the
//! embedded default and the studies' configs set `"sphere"`.

//! One pair per target element. A point's slot history must not be lost
//! while it is inside: with the bead's elements as partners a point moving
//! through the bead would change pairs (and lose its spring's force) each
//! time it crossed from one bead element into another. So one bead element,
//! the representative, searches with a box holding the whole bead
//! (`ContactState::element_box`), and only its pairs carry the target's
//! points against the sphere; the target's points in the pairs with the
//! bead's other elements are not tested.

use super::penalty::{
    clear_slot, face_normal_area, face_point_position, node_slots, projected_area, side_outputs,
    slot_response, spread_to_face, ContactSums, NodeView, PairContext, PairNodes, POINTS_PER_FACE,
    SLOTS_PER_SIDE,
};
use super::slot_response::PointKind;
use super::ContactParams;
use super::NormalHistory;
use crate::model::Model;
use crate::tet_geometry::dot;

/// The rigid bead's sphere: its representative element and how to find the
/// centre from that element's first node.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BeadSphere {
    /// The representative bead element (its pairs carry the target's points).
    pub rep: usize,
    /// The sphere's radius, m (half the bead mesh's vertical extent; the
    /// mesh's surface vertices lie on the sphere).
    pub radius: f64,
    /// The centre less the position of the representative's first node, m
    /// (constant: the bead is rigid).
    pub offset: [f64; 3],
}

impl BeadSphere {
    /// The sphere of the model's bead, when it has one (a rigid bead with
    /// elements); `None` otherwise.
    pub fn of(model: &Model) -> Option<BeadSphere> {
        let imp = &model.impactor;
        if imp.model != crate::config::ImpactorModel::Rigid || imp.n_elems == 0 {
            return None;
        }
        let x0 = &model.nodes.x0[imp.first_node..imp.first_node + imp.n_nodes];
        let (lo, hi) = x0
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                (lo.min(x[2]), hi.max(x[2]))
            });
        // The bead's axis is the sector's apex edge (x = y = 0).
        let centre = [0.0, 0.0, 0.5 * (lo + hi)];
        let rep = imp.first_elem;
        let n0 = model.elems.nodes[rep][0] as usize;
        let p = model.nodes.x0[n0];
        Some(BeadSphere {
            rep,
            radius: 0.5 * (hi - lo),
            offset: [centre[0] - p[0], centre[1] - p[1], centre[2] - p[2]],
        })
    }

    /// The centre, m, from the representative's first node at `x0`.
    #[inline]
    pub fn centre(&self, x0: [f64; 3]) -> [f64; 3] {
        [
            x0[0] + self.offset[0],
            x0[1] + self.offset[1],
            x0[2] + self.offset[2],
        ]
    }

    /// Can a point at `q` reach the sphere centred at `c` within `reach`
    /// (m)?
    #[inline]
    pub fn within(&self, c: [f64; 3], q: [f64; 3], reach: f64) -> bool {
        let r = [q[0] - c[0], q[1] - c[1], q[2] - c[2]];
        dot(r, r) < (self.radius + reach) * (self.radius + reach)
    }
}

/// One target contact point `q` (velocity `vq`; a face point or an eroded
/// node, `kind`; weight `area3`, m^2) against the sphere centred at `c`
/// moving at `vc`. Returns the force on the point (the bead takes the
/// opposite), the elastic energy, the friction, the debris law's loss and
/// whether it is in contact.
#[allow(clippy::too_many_arguments)]
#[inline]
pub(super) fn point_in_sphere(
    sphere: &BeadSphere,
    st: &ContactParams,
    c: [f64; 3],
    vc: [f64; 3],
    q: [f64; 3],
    vq: [f64; 3],
    kind: PointKind,
    area3: f64,
    k_area: f64,
    ft_hist: &mut [f64; 3],
    n_hist: Option<&mut NormalHistory>,
    dt: f64,
) -> ([f64; 3], f64, f64, f64, bool) {
    let r = [q[0] - c[0], q[1] - c[1], q[2] - c[2]];
    let rl = dot(r, r).sqrt();
    if rl >= sphere.radius || rl <= 0.0 {
        clear_slot(ft_hist, n_hist);
        return ([0.0; 3], 0.0, 0.0, 0.0, false);
    }
    let n = [r[0] / rl, r[1] / rl, r[2] / rl];
    let d = sphere.radius - rl;
    // Projected area: only a face turned towards the bead carries load.
    let a = projected_area(kind, n, area3);
    if a <= 0.0 {
        clear_slot(ft_hist, n_hist);
        return ([0.0; 3], 0.0, 0.0, 0.0, false);
    }
    let vr = [vq[0] - vc[0], vq[1] - vc[1], vq[2] - vc[2]];
    let (f, elastic, friction, plastic) =
        slot_response(st, n, d, a, k_area, vr, ft_hist, n_hist, dt, kind);
    (f, elastic, friction, plastic, true)
}

/// The reaction of a target point's force `fq` (N) on the representative
/// bead element's four nodes, shared equally (the bead is rigid: only the
/// sum acts).
#[inline]
fn share_on_bead(bead: &mut [[f64; 3]; 4], fq: [f64; 3]) {
    for b in bead.iter_mut() {
        for c in 0..3 {
            b[c] -= 0.25 * fq[c];
        }
    }
}

/// The target element `src`'s contact points (its face points, or its
/// nodes when eroded and touching) against the bead's sphere, pass `side`
/// of a pair with the representative bead element
/// ([`super::bead_sphere`]).
#[allow(clippy::too_many_arguments)]
pub(super) fn sphere_side<V: NodeView>(
    cx: &PairContext<V>,
    bs: &BeadSphere,
    nodes: &PairNodes,
    src: usize,
    side: usize,
    side_mask: u32,
    k_area: f64,
    dt: f64,
    out: &mut [[f64; 3]; 8],
    tang: &mut [[f64; 3]; 2 * SLOTS_PER_SIDE],
    mut norm: Option<&mut [NormalHistory; 2 * SLOTS_PER_SIDE]>,
    sums: &mut ContactSums,
) {
    let (model, params) = (cx.model, cx.params);
    let e = &model.elems;
    let ((sx, sv), (dx, dv)) = nodes.side(side);
    let (c, vc) = (bs.centre(dx[0]), dv[0]);
    let (src_out, dst_arr) = side_outputs(out, side);
    let base = side * SLOTS_PER_SIDE;
    if e.active[src] {
        for f in 0..4 {
            let (nf, area) = face_normal_area(&e.shape[src], f);
            for qk in 0..POINTS_PER_FACE {
                let slot = f * POINTS_PER_FACE + qk;
                if cx.exterior[src] & (1 << f) == 0 || side_mask & (1 << slot) == 0 {
                    continue;
                }
                let (q, vq) = (
                    face_point_position(sx, f, qk),
                    face_point_position(sv, f, qk),
                );
                let (fq, el, fr, pl, act) = point_in_sphere(
                    bs,
                    params,
                    c,
                    vc,
                    q,
                    vq,
                    PointKind::Face(nf),
                    area / POINTS_PER_FACE as f64,
                    k_area,
                    &mut tang[base + slot],
                    norm.as_deref_mut().map(|nh| &mut nh[base + slot]),
                    dt,
                );
                if act {
                    spread_to_face(src_out, f, qk, fq);
                    share_on_bead(dst_arr, fq);
                }
                sums.add_point(el, fr, pl, act);
            }
        }
        return;
    }
    if !params.eroded_touches(model, src) {
        for s in base..base + SLOTS_PER_SIDE {
            clear_slot(&mut tang[s], norm.as_deref_mut().map(|nh| &mut nh[s]));
        }
        return;
    }
    // An eroded element's nodes (`penalty::node_slots`).
    let a_node = node_slots(model, src, side, tang, norm.as_deref_mut());
    for m in 0..4 {
        let slot = base + m * POINTS_PER_FACE;
        let (fq, el, fr, pl, act) = point_in_sphere(
            bs,
            params,
            c,
            vc,
            sx[m],
            sv[m],
            PointKind::node(model, src, m),
            a_node,
            k_area,
            &mut tang[slot],
            norm.as_deref_mut().map(|nh| &mut nh[slot]),
            dt,
        );
        if act {
            for c in 0..3 {
                src_out[m][c] += fq[c];
            }
            share_on_bead(dst_arr, fq);
        }
        sums.add_point(el, fr, pl, act);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::debris_law::DebrisLaw;
    use crate::contact::normal_law::{NormalLaw, NO_CONTACT};

    fn params() -> ContactParams {
        ContactParams {
            penalty_factor: 5.5,
            tangential_ratio: 1.0,
            friction: 0.0,
            buffer: 0.05,
            impactor_stiffer: false,
            dynamic_overlap: 0.0,
            normal_law: NormalLaw::Incremental,
            eroded_nodes_contact: true,
            debris: DebrisLaw::Elastic,
            bead_sphere: None,
        }
    }

    fn sphere() -> BeadSphere {
        BeadSphere {
            rep: 0,
            radius: 3.15e-3,
            offset: [0.0; 3],
        }
    }

    /// A frictionless point driven on a closed path that enters the
    /// sphere, moves about inside it (in depth and around it) and leaves:
    /// the work the contact force did on it over the path is zero to the
    /// accuracy of the trapezoid rule (1e-6 of the largest stored energy,
    /// with steps of 1e-3 of the radius), and inside, the force is `k a d`
    /// along the radius. Reference: the force is the gradient of the
    /// potential `k a d^2 / 2`, `d = a_s - |q - c|` (a conservative field:
    /// the work over a closed path vanishes).
    #[test]
    fn the_sphere_is_a_potential() {
        let (bs, st) = (sphere(), params());
        let c = [0.0, 0.0, 0.01];
        let (k, area) = (1e10, 1e-6);
        // Outside, in to 0.6 of the radius along a spiral, out again.
        let path = |s: f64| {
            let r = bs.radius * (1.2 - 0.6 * (std::f64::consts::PI * s).sin());
            let th = 0.3 + 2.0 * s;
            let ph = 1.0 + 1.5 * s * s;
            [
                c[0] + r * th.sin() * ph.cos(),
                c[1] + r * th.sin() * ph.sin(),
                c[2] + r * th.cos(),
            ]
        };
        let (mut ft, mut nh) = ([0.0; 3], NO_CONTACT);
        let n = 20_000;
        let dt = 1e-6;
        let (mut work, mut emax) = (0.0f64, 0.0f64);
        let mut q_prev = path(0.0);
        let mut f_prev = [0.0; 3];
        for i in 1..=n {
            let q = path(i as f64 / n as f64);
            let vq = [0, 1, 2].map(|d| (q[d] - q_prev[d]) / dt);
            let (f, e, fr, pl, _) = point_in_sphere(
                &bs,
                &st,
                c,
                [0.0; 3],
                q,
                vq,
                PointKind::Node { mass: 1e-6 },
                area,
                k,
                &mut ft,
                Some(&mut nh),
                dt,
            );
            assert_eq!((fr, pl), (0.0, 0.0));
            let dq = [0, 1, 2].map(|d| q[d] - q_prev[d]);
            work += 0.5 * (0..3).map(|d| (f[d] + f_prev[d]) * dq[d]).sum::<f64>();
            emax = emax.max(e);
            let r = [0, 1, 2].map(|d| q[d] - c[d]);
            let rl = dot(r, r).sqrt();
            if rl < bs.radius {
                let depth = bs.radius - rl;
                for d in 0..3 {
                    let expect = k * area * depth * r[d] / rl;
                    assert!(
                        (f[d] - expect).abs() <= 1e-9 * k * area * bs.radius,
                        "step {i}: force {f:?}, expected k a d along the radius"
                    );
                }
            }
            q_prev = q;
            f_prev = f;
        }
        assert!(emax > 0.0, "the path never entered the sphere");
        assert!(
            work.abs() < 1e-6 * emax,
            "net work {work:e} J over a closed path (largest stored {emax:e} J)"
        );
    }

    /// A debris node of mass `m` dropped radially on the resting bead with
    /// the dashpot of restitution `e` (`contact::debris_law`) leaves at `e`
    /// times its impact speed, and the energy it lost is what the law
    /// booked. Reference: the clamped spring-dashpot's closed form
    /// (`debris_law::restitution_of_damping_ratio`, checked there against a
    /// direct integration); here the contact is integrated as the solver
    /// does, a kick-drift step at 1/2000 of the contact's period
    /// (`omega dt` = 0.3 %). The booked loss takes the velocity at the start
    /// of each step, a first-order error (measured: 2.0 % of the initial
    /// energy at 1/400 of the period, 1.0 % at 1/800, at `e = 0.1`);
    /// tolerance 1 % on both the rebound and the balance.
    #[test]
    fn a_debris_node_rebounds_with_its_restitution() {
        use crate::config::DebrisDissipation;
        let bs = sphere();
        for e in [0.8, 0.3, 0.1] {
            let mut st = params();
            st.debris = DebrisLaw::new(DebrisDissipation::Dashpot, e);
            let (m, k, area): (f64, f64, f64) = (2e-7, 1e12, 1e-6);
            let omega = (k * area / m).sqrt();
            let dt = 2.0 * std::f64::consts::PI / omega / 2000.0;
            let v0 = 3.0;
            let mut q = [0.0, 0.0, -bs.radius - 1e-9];
            let mut v = [0.0, 0.0, v0];
            let (mut ft, mut nh) = ([0.0; 3], NO_CONTACT);
            let (mut lost, mut touched) = (0.0, false);
            for _ in 0..100_000 {
                let (f, _, _, pl, act) = point_in_sphere(
                    &bs,
                    &st,
                    [0.0; 3],
                    [0.0; 3],
                    q,
                    v,
                    PointKind::Node { mass: m },
                    area,
                    k,
                    &mut ft,
                    Some(&mut nh),
                    dt,
                );
                lost += pl;
                touched |= act;
                for d in 0..3 {
                    v[d] += f[d] / m * dt;
                    q[d] += v[d] * dt;
                }
                if touched && !act && v[2] < 0.0 {
                    break;
                }
            }
            let ratio = -v[2] / v0;
            assert!((ratio - e).abs() < 0.01 * e, "e {e}: rebound {ratio}");
            let (e0, e1) = (0.5 * m * v0 * v0, 0.5 * m * v[2] * v[2]);
            assert!(
                (e0 - e1 - lost).abs() < 0.01 * e0,
                "e {e}: lost {} of {e0:e} J, booked {lost:e} J",
                e0 - e1
            );
        }
    }

    /// A face turned away from the bead carries no load; a point on the
    /// sphere's centre or outside it is not in contact and its history is
    /// cleared. Reference: the definitions in the module docs.
    #[test]
    fn only_points_inside_and_faces_towards_the_bead_touch() {
        let (bs, st) = (sphere(), params());
        let c = [0.0; 3];
        let q = [0.0, 0.0, -0.5 * bs.radius];
        let mut ft = [1.0, 0.0, 0.0];
        let mut nh = [1.0, 2.0, 3.0, 4.0];
        // Outside: cleared.
        let out = point_in_sphere(
            &bs,
            &st,
            c,
            [0.0; 3],
            [0.0, 0.0, -2.0 * bs.radius],
            [0.0; 3],
            PointKind::Node { mass: 1e-6 },
            1e-6,
            1e10,
            &mut ft,
            Some(&mut nh),
            1e-9,
        );
        assert!(!out.4 && ft == [0.0; 3] && nh == NO_CONTACT);
        // A face below the bead whose outward normal points down (away).
        let away = point_in_sphere(
            &bs,
            &st,
            c,
            [0.0; 3],
            q,
            [0.0; 3],
            PointKind::Face([0.0, 0.0, -1.0]),
            1e-6,
            1e10,
            &mut ft,
            Some(&mut nh),
            1e-9,
        );
        assert!(!away.4 && away.0 == [0.0; 3]);
        // The same face turned up, towards the bead: pushed down (outwards).
        let mut nh = NO_CONTACT;
        let towards = point_in_sphere(
            &bs,
            &st,
            c,
            [0.0, 0.0, -1.0],
            q,
            [0.0; 3],
            PointKind::Face([0.0, 0.0, 1.0]),
            1e-6,
            1e10,
            &mut ft,
            Some(&mut nh),
            1e-3,
        );
        assert!(towards.4 && towards.0[2] < 0.0, "{towards:?}");
    }

    /// What `BeadSphere::of` reads the sphere from: a generated bead
    /// (`generate_sphere_wedge`, centre on the axis) spans exactly its
    /// diameter in z, so half the extent is the radius and the middle the
    /// centre.
    #[test]
    fn a_generated_bead_spans_its_diameter() {
        let r = 3.15e-3;
        let bead = crate::mesh::generate_sphere_wedge(r, 30.0, 1.6e-3, [0.0, 0.0, r]).unwrap();
        let ext = bead
            .nodes
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                (lo.min(x[2]), hi.max(x[2]))
            });
        assert!(
            (ext.0).abs() < 1e-12 && (ext.1 - 2.0 * r).abs() < 1e-12,
            "{ext:?}"
        );
    }
}
