//! Contact: broad phase, penalty forces with friction, and the bookkeeping
//! that keeps the stick history across broad-phase rebuilds.

pub mod broad_phase;
pub mod penalty;

pub use broad_phase::{overlapping_pairs, Aabb};
pub use penalty::{
    contact_stage, contact_stage_list, ContactSums, CurrentNodes, NodeView, SLOTS_PER_SIDE,
};

use crate::config::{ContactConfig, TargetMode};
use crate::model::{Body, Model};
use std::collections::HashMap;

/// Fast elements (the impactor) get a search buffer of this many steps of
/// their motion, so that the broad phase is rebuilt about every
/// `FAST_BUFFER_STEPS / 2` steps at the most.
pub const FAST_BUFFER_STEPS: f64 = 300.0;

/// Chunk size of the contact loops (fixed: reductions independent of threads).
pub const CHUNK: usize = 1024;

/// Contact parameters (see [`penalty`] for their meaning).
#[derive(Clone, Copy, Debug)]
pub struct ContactParams {
    /// Normal penalty factor, dimensionless.
    pub penalty_factor: f64,
    /// Stick penalty over normal penalty.
    pub tangential_ratio: f64,
    /// Coulomb coefficient.
    pub friction: f64,
    /// Search buffer as a fraction of the element size.
    pub buffer: f64,
}

/// The contact state.
#[derive(Clone, Debug)]
pub struct ContactState {
    /// Parameters.
    pub params: ContactParams,
    /// Per element, bit `l` set when its face opposite vertex `l` is exterior
    /// (can touch another body or element).
    pub exterior: Vec<u8>,
    /// Per element, bit `l` set when its face opposite vertex `l` lies on a
    /// symmetry plane. A point can sit on such a face (impactor nodes on the
    /// planes slide along them) and cannot leave through it.
    pub mirror: Vec<u8>,
    /// Candidate pairs `(a, b)`, `a < b`, sorted.
    pub pairs: Vec<(u32, u32)>,
    /// Per pair, bit `s` set when slot `s` (a face quadrature point, 0-11 of
    /// A's faces in B, 12-23 of B's faces in A) can come into contact before
    /// the next rebuild (it lies within the search buffers of the other
    /// element); other slots are not tested.
    pub live: Vec<u32>,
    /// Stick force history per pair and slot, N.
    pub tangential: Vec<[[f64; 3]; 2 * SLOTS_PER_SIDE]>,
    /// Forces of the last evaluation per pair and slot (0-3 on A's vertices, 4-7 on B's), N.
    pub forces: Vec<[[f64; 3]; 8]>,
    /// Per element, its pairs (CSR start).
    pub elem_pair_start: Vec<u32>,
    /// CSR entries `8 * pair + slot offset of this element's side (0 or 4)`.
    pub elem_pair_entries: Vec<u32>,
    /// Node positions at the last rebuild, m.
    pub x_build: Vec<[f64; 3]>,
    /// Per node, half the smallest search buffer of its elements, m.
    pub half_buffer: Vec<f64>,
    /// Number of rebuilds so far.
    pub rebuilds: usize,
    /// Per pair of the last rebuild, its index before that rebuild
    /// (`u32::MAX` for a new pair): per-pair state kept elsewhere follows it.
    pub prev_index: Vec<u32>,
    /// Which element pairs are excluded (same continuous body).
    pub mode: TargetMode,
}

/// May elements `a` and `b` be in contact?
fn may_touch(model: &Model, a: usize, b: usize) -> bool {
    let (ba, bb) = (model.elems.body[a], model.elems.body[b]);
    match (ba, bb) {
        (Body::Impactor, Body::Impactor) => false,
        (Body::Target, Body::Target) => model.mode == TargetMode::Discrete,
        _ => true,
    }
}

impl ContactState {
    /// Set up contact for a model; call [`ContactState::rebuild`] before use.
    pub fn new(model: &Model, cfg: &ContactConfig) -> ContactState {
        let rigid_walls = model.dashpots.is_empty();
        let ne = model.n_elems();
        let nn = model.n_nodes();
        // Exterior faces: a face is interior when another element of the same
        // continuous body has the same three nodes.
        let mut exterior = vec![0b1111u8; ne];
        let mut faces: HashMap<[u32; 3], (usize, usize)> = HashMap::new();
        for e in 0..ne {
            let en = model.elems.nodes[e];
            for (l, f) in crate::tet_geometry::FACE_VERTICES.iter().enumerate() {
                let mut key = f.map(|k| en[k]);
                key.sort_unstable();
                if let Some(&(e2, l2)) = faces.get(&key) {
                    exterior[e] &= !(1 << l);
                    exterior[e2] &= !(1 << l2);
                } else {
                    faces.insert(key, (e, l));
                }
            }
        }
        // Faces on the symmetry planes, and on rigid walls (their nodes are held
        // on the wall plane, so a neighbour's point can sit exactly on it).
        let mut plane_tags = crate::mesh::tags::SYM_Y0 | crate::mesh::tags::SYM_WEDGE;
        if rigid_walls {
            plane_tags |= crate::mesh::tags::BOTTOM | crate::mesh::tags::OUTER;
        }
        let mut mirror = vec![0u8; ne];
        for e in 0..ne {
            let en = model.elems.nodes[e];
            for (l, f) in crate::tet_geometry::FACE_VERTICES.iter().enumerate() {
                let common = f
                    .iter()
                    .fold(0xffu8, |acc, &k| acc & model.nodes.tags[en[k] as usize]);
                if common & plane_tags != 0 {
                    mirror[e] |= 1 << l;
                }
            }
        }
        ContactState {
            params: ContactParams {
                penalty_factor: cfg.penalty_factor,
                tangential_ratio: cfg.tangential_ratio,
                friction: cfg.friction,
                buffer: cfg.buffer,
            },
            exterior,
            mirror,
            pairs: Vec::new(),
            live: Vec::new(),
            tangential: Vec::new(),
            forces: Vec::new(),
            elem_pair_start: vec![0; ne + 1],
            elem_pair_entries: Vec::new(),
            x_build: Vec::new(),
            half_buffer: vec![0.0; nn],
            rebuilds: 0,
            prev_index: Vec::new(),
            mode: model.mode,
        }
    }

    /// Does any node move more than half its buffer since the last rebuild?
    pub fn needs_rebuild(&self, model: &Model) -> bool {
        if self.x_build.len() != model.n_nodes() {
            return true;
        }
        use rayon::prelude::*;
        model
            .nodes
            .x
            .par_iter()
            .zip(self.x_build.par_iter())
            .zip(self.half_buffer.par_iter())
            .any(|((x, x0), hb)| {
                let d = crate::tet_geometry::sub(*x, *x0);
                crate::tet_geometry::dot(d, d) > hb * hb
            })
    }

    /// Rebuild the candidate list; `dt` is the current step (fast elements,
    /// the impactor, get a buffer of at least [`FAST_BUFFER_STEPS`] steps of their motion so that
    /// rebuilds stay rare). Stick histories of pairs that persist are kept.
    pub fn rebuild(&mut self, model: &Model, dt: f64) {
        let ne = model.n_elems();
        let nn = model.n_nodes();
        let e = &model.elems;
        let x = &model.nodes.x;
        let v = &model.nodes.v;
        let mut boxes = Vec::with_capacity(ne);
        let mut buf = vec![0.0f64; ne];
        for el in 0..ne {
            let en = e.nodes[el];
            let mut lo = [f64::INFINITY; 3];
            let mut hi = [f64::NEG_INFINITY; 3];
            let mut vmax = 0.0f64;
            for &n in &en {
                let p = x[n as usize];
                for c in 0..3 {
                    lo[c] = lo[c].min(p[c]);
                    hi[c] = hi[c].max(p[c]);
                }
                vmax = vmax.max(crate::tet_geometry::norm(v[n as usize]));
            }
            let b = (self.params.buffer * e.h[el])
                .max((FAST_BUFFER_STEPS * dt * vmax).min(40.0 * e.h[el]));
            buf[el] = b;
            for c in 0..3 {
                lo[c] -= 0.5 * b;
                hi[c] += 0.5 * b;
            }
            boxes.push(Aabb { lo, hi });
        }
        let candidates = overlapping_pairs(&boxes, |a, b| {
            may_touch(model, a, b) && (e.active[a] || e.active[b])
        });
        // Keep only the slots whose node can reach the other element before
        // the next rebuild: nodes and elements each move less than half
        // their buffer, so a node whose distance from the other element
        // exceeds the sum of the two buffers stays outside. The largest
        // signed distance to the face planes is a lower bound of the
        // distance to a convex tet, so the test is conservative.
        use rayon::prelude::*;
        // Per element once: its face planes (outward unit normal and offset,
        // signed distance `n . p - c`) and its face quadrature points.
        let view = CurrentNodes { x, v };
        let planes: Vec<[[f64; 4]; 4]> = (0..ne)
            .into_par_iter()
            .map(|el| {
                let sh = &e.shape[el];
                let en = e.nodes[el];
                let mut pl = [[0.0; 4]; 4];
                for k in 0..4 {
                    let g = sh.grad[k];
                    let gl = crate::tet_geometry::norm(g).max(1e-300);
                    let n = [-g[0] / gl, -g[1] / gl, -g[2] / gl];
                    let on = x[en[(k + 1) % 4] as usize];
                    pl[k] = [n[0], n[1], n[2], crate::tet_geometry::dot(n, on)];
                }
                pl
            })
            .collect();
        let points: Vec<[[f64; 3]; SLOTS_PER_SIDE]> = (0..ne)
            .into_par_iter()
            .map(|el| {
                let mut q = [[0.0; 3]; SLOTS_PER_SIDE];
                for f in 0..4 {
                    for qk in 0..penalty::POINTS_PER_FACE {
                        q[f * penalty::POINTS_PER_FACE + qk] =
                            penalty::face_point(model, &view, el, f, qk).0;
                    }
                }
                q
            })
            .collect();
        let exterior = &self.exterior;
        let masks: Vec<u32> = candidates
            .par_iter()
            .map(|&(a, b)| {
                let (a, b) = (a as usize, b as usize);
                let reach = buf[a] + buf[b];
                let mut m = 0u32;
                for (side, (src, dst)) in [(a, b), (b, a)].into_iter().enumerate() {
                    if !e.active[dst] {
                        continue;
                    }
                    let pl = &planes[dst];
                    for f in 0..4 {
                        if exterior[src] & (1 << f) == 0 {
                            continue;
                        }
                        for qk in 0..penalty::POINTS_PER_FACE {
                            let slot = f * penalty::POINTS_PER_FACE + qk;
                            let q = points[src][slot];
                            // The largest signed distance to the face planes
                            // bounds the distance to the (convex) tet below.
                            let mut d = f64::NEG_INFINITY;
                            for p in pl {
                                d = d.max(p[0] * q[0] + p[1] * q[1] + p[2] * q[2] - p[3]);
                            }
                            if d <= reach {
                                m |= 1 << (side * SLOTS_PER_SIDE + slot);
                            }
                        }
                    }
                }
                m
            })
            .collect();
        let mut new_pairs = Vec::with_capacity(candidates.len());
        let mut live = Vec::with_capacity(candidates.len());
        for (p, m) in candidates.into_iter().zip(masks) {
            if m != 0 {
                new_pairs.push(p);
                live.push(m);
            }
        }
        // Keep stick histories of persisting pairs (both lists are sorted).
        let mut tang = vec![[[0.0; 3]; 2 * SLOTS_PER_SIDE]; new_pairs.len()];
        let mut prev_index = vec![u32::MAX; new_pairs.len()];
        let mut j = 0;
        for (i, p) in new_pairs.iter().enumerate() {
            while j < self.pairs.len() && self.pairs[j] < *p {
                j += 1;
            }
            if j < self.pairs.len() && self.pairs[j] == *p {
                tang[i] = self.tangential[j];
                prev_index[i] = j as u32;
            }
        }
        // Element -> pair CSR.
        let mut start = vec![0u32; ne + 1];
        for &(a, b) in &new_pairs {
            start[a as usize + 1] += 1;
            start[b as usize + 1] += 1;
        }
        for i in 0..ne {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut entries = vec![0u32; start[ne] as usize];
        for (pi, &(a, b)) in new_pairs.iter().enumerate() {
            entries[fill[a as usize] as usize] = (8 * pi) as u32;
            fill[a as usize] += 1;
            entries[fill[b as usize] as usize] = (8 * pi + 4) as u32;
            fill[b as usize] += 1;
        }
        let mut half = vec![f64::INFINITY; nn];
        for el in 0..ne {
            for &n in &e.nodes[el] {
                half[n as usize] = half[n as usize].min(0.5 * buf[el]);
            }
        }
        self.forces = vec![[[0.0; 3]; 8]; new_pairs.len()];
        self.pairs = new_pairs;
        self.live = live;
        self.tangential = tang;
        self.prev_index = prev_index;
        self.elem_pair_start = start;
        self.elem_pair_entries = entries;
        self.x_build = x.clone();
        self.half_buffer = half;
        self.rebuilds += 1;
    }

    /// Contact force on local vertex `a` of element `el`, summed over its pairs
    /// in a fixed order.
    #[inline]
    pub fn element_vertex_force(&self, el: usize, a: usize) -> [f64; 3] {
        let s = self.elem_pair_start[el] as usize;
        let t = self.elem_pair_start[el + 1] as usize;
        let mut f = [0.0; 3];
        for &entry in &self.elem_pair_entries[s..t] {
            let pi = (entry / 8) as usize;
            let off = (entry % 8) as usize;
            let g = self.forces[pi][off + a];
            f[0] += g[0];
            f[1] += g[1];
            f[2] += g[2];
        }
        f
    }
}
