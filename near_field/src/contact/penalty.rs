//! Narrow phase and forces: a distributed penalty between element faces,
//! integrated at face quadrature points, with Coulomb friction and an
//! elastic stick.
//!
//! For a candidate pair of elements (A, B), each exterior face of A carries
//! three quadrature points (barycentric (2/3, 1/6, 1/6) and permutations,
//! weight area/3; exact for the quadratic penalty energy of two flat faces).
//! A point `q` strictly inside B (all barycentric coordinates of B positive)
//! is pushed out through B's nearest exit face (distance
//! `d = lambda_j / |grad N_j|`, outward normal `n = -grad N_j / |grad N_j|`),
//! with the force `k_n a d n` shared by A's face vertices with the point's
//! weights and the opposite force shared by B's face vertices with the
//! weights of the projection of `q`. `a = (area/3) max(0, -n_F . n)` is the
//! point's area projected on the contact plane (only faces of A that face
//! B's face carry load). The same is done with B's faces against A, each
//! pass at half weight, so a flat face-to-face overlap `delta` gives the
//! traction `k_n delta`. This is the point-quadrature form of Munjiza's
//! distributed contact force. Points in the interior of faces are used, not
//! the vertices: in the initial heap the vertices of neighbouring elements
//! coincide and a vertex pushed into a neighbour leaves the neighbour's
//! vertex cone, so vertex tests miss face-to-face penetration.
//!
//! Penalty (per unit area): `k_n = p_f * min(M_A / h_A, M_B / h_B)`, with `M`
//! the current P-wave modulus (tangent bulk modulus + 4/3 G) and `h` the
//! smallest altitude. Scaling with the current tangent keeps the penetration a
//! fixed fraction (`eps / p_f`) of the element size also where crushing
//! stiffens the material, and scaling with `1/h` keeps the softening uniform
//! on a graded mesh: in 1-D, elements of size h in series with such springs
//! have the modulus `M p_f / (1 + p_f)`, so the heap's wave speed is
//! `c sqrt(p_f / (1 + p_f))`. The tetrahedral heap is softer than this
//! estimate (measured by the discrete column test, `tests/verify_waves.rs`:
//! 0.57 c at p_f = 1, 0.76 c at 3, 0.845 c at 5.5, 0.90 c at 10, 0.96 c at
//! 30). The paper's heap (133-138 m/s against 162 m/s for the continuum,
//! 0.82-0.85 c) is matched by p_f = 5.5, the default (137.6 m/s). That is
//! the elastic material's heap: with the studies' strength line (Y = 1.5 P
//! from zero cohesion) the weak wave's shear is capped and the same heap
//! carries it at 127.9 m/s (`verify_waves.rs`,
//! `strength_capped_wave_speed_matches_the_jump_conditions`).
//!
//! Normal law: `t = k_n d` (the default) or the incremental law with memory
//! of [`super::normal_law`] (`contact.normal_law`), which cannot create
//! energy when the penalty changes under load.
//!
//! Tangential: the stick force is incremented by `-k_t a v_t dt` (rotated
//! into the current tangent plane first) and capped at `mu f_n` (slip); the
//! work lost in slip is accumulated as friction dissipation.

use super::bead_sphere::sphere_side;
use super::normal_law::NormalHistory;
pub(super) use super::slot_response::{clear_slot, projected_area, slot_response};
use super::slot_response::{forget_face_history, PointKind};
use super::{ContactParams, ContactState};
use crate::model::{Body, Model};
use crate::tet_geometry::{dot, TetShape, FACE_VERTICES};
use ranks::FixedSum;
use rayon::prelude::*;

/// Barycentric tolerance for points on a mirror (symmetry-plane) face.
pub const MIRROR_TOLERANCE: f64 = 1e-9;

/// Quadrature points per face.
pub const POINTS_PER_FACE: usize = 3;

/// Contact slots per side of a pair: 4 faces x 3 points.
pub const SLOTS_PER_SIDE: usize = 4 * POINTS_PER_FACE;

/// Barycentric weights (on the face's three vertices) of the quadrature points.
pub const FACE_POINTS: [[f64; 3]; POINTS_PER_FACE] = [
    [2.0 / 3.0, 1.0 / 6.0, 1.0 / 6.0],
    [1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0],
    [1.0 / 6.0, 1.0 / 6.0, 2.0 / 3.0],
];

/// Energies of the contact stage: within a pair summed point by point, over
/// pairs in fixed point ([`FixedSum`]), so that the totals are the same whatever
/// the thread count or the share of the pairs a rank evaluates.
#[derive(Clone, Debug, Default)]
pub struct ContactSums {
    /// Stored elastic energy of the penalty springs (normal and stick), J.
    pub elastic: f64,
    /// Friction dissipated in this step, J.
    pub friction: f64,
    /// Energy lost in eroded nodes' contacts (their dashpot or hysteretic
    /// unloading, `target.debris_restitution`), J.
    pub plastic: f64,
    /// Active contact points (quadrature points in contact).
    pub active_points: usize,
    /// `elastic`, `friction` and `plastic` over the pairs, before rounding.
    pub exact: [FixedSum; 3],
}

impl ContactSums {
    /// Add one pair's sums (its points summed in their order) exactly.
    #[inline]
    pub fn absorb(&mut self, pair: &ContactSums) {
        self.exact[0].add(pair.elastic);
        self.exact[1].add(pair.friction);
        self.exact[2].add(pair.plastic);
        self.active_points += pair.active_points;
    }

    /// Add one point's result: its stored energy, friction and plastic loss
    /// (J), and whether it is in contact.
    #[inline]
    pub(super) fn add_point(&mut self, elastic: f64, friction: f64, plastic: f64, act: bool) {
        self.elastic += elastic;
        self.friction += friction;
        self.plastic += plastic;
        self.active_points += act as usize;
    }
}

/// Where the contact stage reads node positions and velocities: the
/// current arrays for the global step; under local time stepping, nodes of
/// slower levels are read on their straight path at the evaluation time
/// (see [`crate::multi_rate`]).
pub trait NodeView: Sync {
    /// Position of node `n` at the evaluation time, m.
    fn x(&self, n: usize) -> [f64; 3];
    /// Velocity of node `n`, m/s.
    fn v(&self, n: usize) -> [f64; 3];
    /// Both at once (a view that derives them from the same node data reads
    /// it once).
    #[inline]
    fn xv(&self, n: usize) -> ([f64; 3], [f64; 3]) {
        (self.x(n), self.v(n))
    }
}

/// The node arrays as they are (every node at the evaluation time).
pub struct CurrentNodes<'a> {
    /// Positions, m.
    pub x: &'a [[f64; 3]],
    /// Velocities, m/s.
    pub v: &'a [[f64; 3]],
}

impl NodeView for CurrentNodes<'_> {
    #[inline]
    fn x(&self, n: usize) -> [f64; 3] {
        self.x[n]
    }
    #[inline]
    fn v(&self, n: usize) -> [f64; 3] {
        self.v[n]
    }
}

/// The element a pass tests points against: its shape, its four nodes as
/// read through the view once per pair, the lengths of its shape gradients
/// (`|grad N_k|`, the inverse distances to its faces per unit barycentric
/// coordinate) and the faces a point can leave through.
struct DestTet<'a> {
    shape: &'a TetShape,
    x: &'a [[f64; 3]],
    v: &'a [[f64; 3]],
    grad_len: [f64; 4],
    exits: u8,
    mirror: u8,
}

impl<'a> DestTet<'a> {
    fn new(
        shape: &'a TetShape,
        x: &'a [[f64; 3]],
        v: &'a [[f64; 3]],
        exits: u8,
        mirror: u8,
    ) -> Self {
        let grad_len = shape.grad.map(|g| dot(g, g).sqrt());
        DestTet {
            shape,
            x,
            v,
            grad_len,
            exits,
            mirror,
        }
    }
}

/// The eight nodes of a pair (0-3 A's, 4-7 B's) read through the view once:
/// every quadrature point of the pair uses them (under local stepping a
/// read is a path extrapolation with the gathered impulses, not a load).
pub(super) struct PairNodes {
    x: [[f64; 3]; 8],
    v: [[f64; 3]; 8],
}

impl PairNodes {
    fn read<V: NodeView>(model: &Model, view: &V, a: usize, b: usize) -> Self {
        let (na, nb) = (model.elems.nodes[a], model.elems.nodes[b]);
        let mut x = [[0.0; 3]; 8];
        let mut v = [[0.0; 3]; 8];
        for m in 0..4 {
            (x[m], v[m]) = view.xv(na[m] as usize);
            (x[4 + m], v[4 + m]) = view.xv(nb[m] as usize);
        }
        PairNodes { x, v }
    }

    /// Positions and velocities of the source's and the destination's
    /// vertices for pass `side`.
    #[allow(clippy::type_complexity)]
    pub(super) fn side(
        &self,
        side: usize,
    ) -> ((&[[f64; 3]], &[[f64; 3]]), (&[[f64; 3]], &[[f64; 3]])) {
        let (a, b) = if side == 0 { (0, 4) } else { (4, 0) };
        (
            (&self.x[a..a + 4], &self.v[a..a + 4]),
            (&self.x[b..b + 4], &self.v[b..b + 4]),
        )
    }
}

/// Position of quadrature point `k` of face `f` of an element with
/// vertices at `x` (with the vertex velocities, the point's velocity).
#[inline]
pub fn face_point_position(x: &[[f64; 3]], f: usize, k: usize) -> [f64; 3] {
    let fv = FACE_VERTICES[f];
    let w = FACE_POINTS[k];
    let mut q = [0.0; 3];
    for m in 0..3 {
        let xm = x[fv[m]];
        for c in 0..3 {
            q[c] += w[m] * xm[c];
        }
    }
    q
}

/// The force `fq` (N) on quadrature point `k` of face `f`, shared by the
/// face's three vertices of `out` with the point's weights (the transpose
/// of [`face_point_position`]).
#[inline]
pub(super) fn spread_to_face(out: &mut [[f64; 3]], f: usize, k: usize, fq: [f64; 3]) {
    let fv = FACE_VERTICES[f];
    let w = FACE_POINTS[k];
    for m in 0..3 {
        for c in 0..3 {
            out[fv[m]][c] += w[m] * fq[c];
        }
    }
}

/// Outward unit normal and area of face `f` of `sh`: area = 3 V |grad N_f|,
/// normal = -grad N_f / |grad N_f|.
#[inline]
pub(super) fn face_normal_area(sh: &TetShape, f: usize) -> ([f64; 3], f64) {
    let g = sh.grad[f];
    let gl = dot(g, g).sqrt();
    ([-g[0] / gl, -g[1] / gl, -g[2] / gl], 3.0 * sh.volume * gl)
}

/// One contact point `q` of A (a face point or an eroded node, `kind`;
/// weight `area3`) against the destination element `dst`. Adds the force on the
/// point into `out_q` and the reactions into `out_b`; returns (elastic
/// energy, friction, in contact).
#[allow(clippy::too_many_arguments)]
#[inline]
fn point_in_tet(
    dst: &DestTet,
    st: &ContactParams,
    q: [f64; 3],
    vq: [f64; 3],
    kind: PointKind,
    area3: f64,
    k_area: f64,
    ft_hist: &mut [f64; 3],
    n_hist: Option<&mut NormalHistory>,
    dt: f64,
    out_q: &mut [f64; 3],
    out_b: &mut [[f64; 3]; 4],
) -> (f64, f64, f64, bool) {
    let (sb, exits, mirror) = (dst.shape, dst.exits, dst.mirror);
    let lam = sb.barycentric(dst.x[0], q);
    // Inside: strictly inside every face but the mirror faces, on whose
    // plane a point may lie (within round-off).
    for k in 0..4 {
        let lim = if mirror & (1 << k) != 0 {
            -MIRROR_TOLERANCE
        } else {
            0.0
        };
        if lam[k] <= lim {
            clear_slot(ft_hist, n_hist);
            return (0.0, 0.0, 0.0, false);
        }
    }
    // Nearest face through which the point can leave: an exterior face of B
    // (not shared with another element of the same continuous body) that is
    // not on a symmetry plane.
    let mut j = 4;
    let mut d = f64::INFINITY;
    let mut gn = 1.0;
    for k in 0..4 {
        if exits & (1 << k) == 0 {
            continue;
        }
        let gl = dst.grad_len[k];
        let dk = lam[k] / gl;
        if dk < d {
            d = dk;
            j = k;
            gn = gl;
        }
    }
    if j == 4 {
        clear_slot(ft_hist, n_hist);
        return (0.0, 0.0, 0.0, false);
    }
    let g = sb.grad[j];
    let n = [-g[0] / gn, -g[1] / gn, -g[2] / gn];
    // Projected area: only a face of A facing B's exit face carries load.
    let a = projected_area(kind, n, area3);
    if a <= 0.0 {
        clear_slot(ft_hist, n_hist);
        return (0.0, 0.0, 0.0, false);
    }
    // Weights of the projection on face j, clamped to the triangle. The
    // unclamped barycentric coordinates of `q + d n` would make the
    // reaction the exact gradient of the depth; in the collision of
    // `tests/verify_energy.rs` the two give the same energy to four digits
    // (the projections stay inside), but unclamped weights moved the quick
    // example's local-against-global difference at V15 from 0.4 % to 1.3 %
    // (negative weights near edges), so the clamp stays.
    let mut w = [0.0; 4];
    let mut wsum = 0.0;
    for m in 0..4 {
        if m != j {
            w[m] = (lam[m] + d * dot(sb.grad[m], n)).max(0.0);
            wsum += w[m];
        }
    }
    for wm in &mut w {
        *wm /= wsum;
    }
    let mut vb = [0.0; 3];
    for m in 0..4 {
        let vm = dst.v[m];
        for c in 0..3 {
            vb[c] += w[m] * vm[c];
        }
    }
    let vr = [vq[0] - vb[0], vq[1] - vb[1], vq[2] - vb[2]];
    let (f, elastic, friction, plastic) =
        slot_response(st, n, d, a, k_area, vr, ft_hist, n_hist, dt, kind);
    for c in 0..3 {
        out_q[c] += f[c];
    }
    for m in 0..4 {
        for c in 0..3 {
            out_b[m][c] -= w[m] * f[c];
        }
    }
    (elastic, friction, plastic, true)
}

/// The pair's force outputs split for pass `side`: the source element's
/// four vertices and the destination's (0-3 are A's, 4-7 B's).
#[inline]
pub(super) fn side_outputs(
    out: &mut [[f64; 3]; 8],
    side: usize,
) -> (&mut [[f64; 3]], &mut [[f64; 3]; 4]) {
    let (lo, hi) = out.split_at_mut(4);
    let (src_out, dst_out) = if side == 0 { (lo, hi) } else { (hi, lo) };
    (src_out, dst_out.try_into().expect("4 vertices"))
}

/// The read-only part of the contact state that a pair evaluation needs.
pub(super) struct PairContext<'a, V: NodeView> {
    pub(super) model: &'a Model,
    pub(super) view: &'a V,
    pub(super) params: &'a ContactParams,
    pub(super) exterior: &'a [u8],
    pub(super) mirror: &'a [u8],
}

/// Forces of pair `(a, b)` with live mask `mask` into `out` (0-3 on A's
/// vertices, 4-7 on B's), stick histories in `tang`; `dt` is the time since
/// the pair's previous evaluation (the tangential increment is `v_t dt`).
#[inline]
fn pair_forces<V: NodeView>(
    cx: &PairContext<V>,
    (a, b): (usize, usize),
    mask: u32,
    dt: f64,
    out: &mut [[f64; 3]; 8],
    tang: &mut [[f64; 3]; 2 * SLOTS_PER_SIDE],
    mut norm: Option<&mut [NormalHistory; 2 * SLOTS_PER_SIDE]>,
    sums: &mut ContactSums,
) {
    let (model, params, exterior, mirror) = (cx.model, cx.params, cx.exterior, cx.mirror);
    let e = &model.elems;
    *out = [[0.0; 3]; 8];
    if mask == 0 {
        return;
    }
    let ka = e.p_modulus[a] / e.h[a];
    let kb = e.p_modulus[b] / e.h[b];
    let against_impactor = (e.body[a] == Body::Impactor) != (e.body[b] == Body::Impactor);
    let mut k_static = if against_impactor && params.impactor_stiffer {
        ka.max(kb)
    } else {
        ka.min(kb)
    };
    if against_impactor && params.dynamic_overlap > 0.0 {
        // The impactor's speed (recorded at the last broad-phase update):
        // it only falls as the bead is stopped, so the stiffness cannot feed
        // back on the motion it causes (with the pair's own relative speed it
        // did: launched elements stiffened their springs further).
        let v = model.impactor_speed;
        let rho = e.density0[a].min(e.density0[b]);
        // The target element's size: the overlap is kept near beta of it.
        let h = if e.body[a] == Body::Target {
            e.h[a]
        } else {
            e.h[b]
        };
        k_static = k_static.max(rho * v * v / (params.dynamic_overlap * h * params.penalty_factor));
    }
    let k_area = 0.5 * params.penalty_factor * k_static;
    let nodes = PairNodes::read(model, cx.view, a, b);
    for side in 0..2 {
        let (src, dst) = if side == 0 { (a, b) } else { (b, a) };
        let side_mask = (mask >> (side * SLOTS_PER_SIDE)) & ((1 << SLOTS_PER_SIDE) - 1);
        if side_mask == 0 {
            continue;
        }
        if let Some(bs) = &params.bead_sphere {
            if e.body[dst] == Body::Impactor && e.body[src] == Body::Target {
                // The target's points meet the bead's sphere, in the
                // representative's pairs only (`contact::bead_sphere`).
                if dst == bs.rep && e.active[dst] {
                    sphere_side(
                        cx,
                        bs,
                        &nodes,
                        src,
                        side,
                        side_mask,
                        k_area,
                        dt,
                        out,
                        tang,
                        norm.as_deref_mut(),
                        sums,
                    );
                } else {
                    for s in side * SLOTS_PER_SIDE..(side + 1) * SLOTS_PER_SIDE {
                        clear_slot(&mut tang[s], norm.as_deref_mut().map(|nh| &mut nh[s]));
                    }
                }
                continue;
            }
        }
        if e.active[dst] && !e.active[src] && params.eroded_touches(model, src) {
            eroded_node_points(
                cx,
                &nodes,
                src,
                dst,
                side,
                k_area,
                dt,
                out,
                tang,
                norm.as_deref_mut(),
                sums,
            );
            continue;
        }
        if !e.active[dst] || !e.active[src] {
            for s in side * SLOTS_PER_SIDE..(side + 1) * SLOTS_PER_SIDE {
                clear_slot(&mut tang[s], norm.as_deref_mut().map(|nh| &mut nh[s]));
            }
            continue;
        }
        let ((sx, sv), (dx, dv)) = nodes.side(side);
        let dest = DestTet::new(
            &e.shape[dst],
            dx,
            dv,
            exterior[dst] & !mirror[dst],
            mirror[dst],
        );
        let (src_out, dst_arr) = side_outputs(out, side);
        for f in 0..4 {
            if exterior[src] & (1 << f) == 0 {
                continue;
            }
            let face_slots = (side_mask >> (f * POINTS_PER_FACE)) & ((1 << POINTS_PER_FACE) - 1);
            if face_slots == 0 {
                continue;
            }
            let (nf, area) = face_normal_area(&e.shape[src], f);
            for qk in 0..POINTS_PER_FACE {
                let slot = f * POINTS_PER_FACE + qk;
                if side_mask & (1 << slot) == 0 {
                    continue;
                }
                let (q, vq) = (
                    face_point_position(sx, f, qk),
                    face_point_position(sv, f, qk),
                );
                let mut fq = [0.0; 3];
                let (el, fr, pl, act) = point_in_tet(
                    &dest,
                    params,
                    q,
                    vq,
                    PointKind::Face(nf),
                    area / POINTS_PER_FACE as f64,
                    k_area,
                    &mut tang[side * SLOTS_PER_SIDE + slot],
                    norm.as_deref_mut()
                        .map(|nh| &mut nh[side * SLOTS_PER_SIDE + slot]),
                    dt,
                    &mut fq,
                    dst_arr,
                );
                if act {
                    spread_to_face(src_out, f, qk, fq);
                }
                sums.add_point(el, fr, pl, act);
            }
        }
    }
}

/// Slots of side `side` for the four nodes of eroded element `src`: node
/// `m` uses slot `3 m`, the other slots are cleared, and a node slot still
/// holding a face point's history is cleared (`forget_face_history`).
/// Returns the node's area share, m^2: `2/3` of the element's mean initial
/// face area `3 V0 |grad N_f| / 4` (one pass at full weight where two faces
/// would each take half).
pub(super) fn node_slots(
    model: &Model,
    src: usize,
    side: usize,
    tang: &mut [[f64; 3]; 2 * SLOTS_PER_SIDE],
    mut norm: Option<&mut [NormalHistory; 2 * SLOTS_PER_SIDE]>,
) -> f64 {
    let e = &model.elems;
    let face_sum: f64 = e.grad0[src].iter().map(|g| dot(*g, *g).sqrt()).sum();
    let a_node = 2.0 / 3.0 * 0.75 * e.volume0[src] * face_sum;
    let base = side * SLOTS_PER_SIDE;
    for s in base..base + SLOTS_PER_SIDE {
        let n_hist = norm.as_deref_mut().map(|nh| &mut nh[s]);
        if !(s - base).is_multiple_of(POINTS_PER_FACE) {
            clear_slot(&mut tang[s], n_hist);
        } else {
            forget_face_history(&mut tang[s], n_hist, a_node);
        }
    }
    a_node
}

/// The four nodes of eroded element `src` as contact points against active
/// element `dst` (`target.eroded_nodes = "contact"`): node `m` uses slot
/// `3 m` of its side (the other slots are cleared), with the area share
/// `2/3` of the element's mean initial face area (one pass at full weight
/// where two faces would each take half) and no projection (a node has no
/// face). Its forces go to the node alone.
#[allow(clippy::too_many_arguments)]
fn eroded_node_points<V: NodeView>(
    cx: &PairContext<V>,
    nodes: &PairNodes,
    src: usize,
    dst: usize,
    side: usize,
    k_area: f64,
    dt: f64,
    out: &mut [[f64; 3]; 8],
    tang: &mut [[f64; 3]; 2 * SLOTS_PER_SIDE],
    mut norm: Option<&mut [NormalHistory; 2 * SLOTS_PER_SIDE]>,
    sums: &mut ContactSums,
) {
    let (model, params) = (cx.model, cx.params);
    let e = &model.elems;
    let a_node = node_slots(model, src, side, tang, norm.as_deref_mut());
    let ((sx, sv), (dx, dv)) = nodes.side(side);
    let dest = DestTet::new(
        &e.shape[dst],
        dx,
        dv,
        cx.exterior[dst] & !cx.mirror[dst],
        cx.mirror[dst],
    );
    let (src_out, dst_arr) = side_outputs(out, side);
    for m in 0..4 {
        let slot = side * SLOTS_PER_SIDE + m * POINTS_PER_FACE;
        let mut fq = [0.0; 3];
        let (el, fr, pl, act) = point_in_tet(
            &dest,
            params,
            sx[m],
            sv[m],
            PointKind::node(model, src, m),
            a_node,
            k_area,
            &mut tang[slot],
            norm.as_deref_mut().map(|nh| &mut nh[slot]),
            dt,
            &mut fq,
            dst_arr,
        );
        if act {
            for c in 0..3 {
                src_out[m][c] += fq[c];
            }
        }
        sums.add_point(el, fr, pl, act);
    }
}

/// Merge per-chunk sums of pairs ([`ContactSums::absorb`]) and round.
fn add_sums(parts: Vec<ContactSums>) -> ContactSums {
    let mut s = ContactSums::default();
    for p in parts {
        for k in 0..3 {
            s.exact[k].merge(&p.exact[k]);
        }
        s.active_points += p.active_points;
    }
    s.elastic = s.exact[0].value();
    s.friction = s.exact[1].value();
    s.plastic = s.exact[2].value();
    s
}

/// The contact stage: forces of every candidate pair into `st.forces`, all
/// nodes read at the current time.
pub fn contact_stage(model: &Model, st: &mut ContactState, dt: f64) -> ContactSums {
    let view = CurrentNodes {
        x: &model.nodes.x,
        v: &model.nodes.v,
    };
    let ContactState {
        params,
        exterior,
        mirror,
        pairs,
        live,
        tangential,
        normal,
        forces,
        ..
    } = st;
    if pairs.is_empty() {
        return ContactSums::default();
    }
    // Normal histories exist with the incremental law only.
    let has_normal = !normal.is_empty();
    let normal = crate::disjoint::DisjointSlice::new(normal);
    let cx = PairContext {
        model,
        view: &view,
        params,
        exterior,
        mirror,
    };
    let (pairs, live) = (&pairs[..], &live[..]);
    let parts: Vec<ContactSums> = forces
        .par_chunks_mut(super::CHUNK)
        .zip(tangential.par_chunks_mut(super::CHUNK))
        .enumerate()
        .map(|(ci, (forces, tang))| {
            let mut sums = ContactSums::default();
            for k in 0..forces.len() {
                let pi = ci * super::CHUNK + k;
                let ab = (pairs[pi].0 as usize, pairs[pi].1 as usize);
                // SAFETY: chunk `ci` owns pairs ci*CHUNK.., one thread each.
                let nh = has_normal.then(|| unsafe { normal.get(pi) });
                let mut one = ContactSums::default();
                pair_forces(
                    &cx,
                    ab,
                    live[pi],
                    dt,
                    &mut forces[k],
                    &mut tang[k],
                    nh,
                    &mut one,
                );
                sums.absorb(&one);
            }
            sums
        })
        .collect();
    add_sums(parts)
}

/// The contact stage on the listed pairs only (no repeats), nodes read
/// through `view`; `dt_of(pair)` is the time since that pair's previous
/// evaluation. Per-pair elastic energies go into `elastic` (indexed by
/// pair), so that the stored energy of pairs not evaluated is still known.
pub fn contact_stage_list<V: NodeView>(
    model: &Model,
    st: &mut ContactState,
    view: &V,
    list: &[u32],
    dt_of: &(dyn Fn(usize) -> f64 + Sync),
    elastic: &mut [f64],
) -> ContactSums {
    let ContactState {
        params,
        exterior,
        mirror,
        pairs,
        live,
        tangential,
        normal,
        forces,
        ..
    } = st;
    let has_normal = !normal.is_empty();
    let normal = crate::disjoint::DisjointSlice::new(normal);
    let cx = PairContext {
        model,
        view,
        params,
        exterior,
        mirror,
    };
    let (pairs, live) = (&pairs[..], &live[..]);
    let forces = crate::disjoint::DisjointSlice::new(forces);
    let tangential = crate::disjoint::DisjointSlice::new(tangential);
    let elastic = crate::disjoint::DisjointSlice::new(elastic);
    let parts: Vec<ContactSums> = list
        .par_chunks(super::CHUNK)
        .map(|chunk| {
            let mut sums = ContactSums::default();
            for &p in chunk {
                let pi = p as usize;
                let ab = (pairs[pi].0 as usize, pairs[pi].1 as usize);
                // SAFETY: the list has no repeats, so each pair's entries are
                // written by one thread only.
                let (out, tang, el) =
                    unsafe { (forces.get(pi), tangential.get(pi), elastic.get(pi)) };
                // SAFETY: as above.
                let nh = has_normal.then(|| unsafe { normal.get(pi) });
                let mut one = ContactSums::default();
                pair_forces(&cx, ab, live[pi], dt_of(pi), out, tang, nh, &mut one);
                *el = one.elastic;
                sums.absorb(&one);
            }
            sums
        })
        .collect();
    add_sums(parts)
}
