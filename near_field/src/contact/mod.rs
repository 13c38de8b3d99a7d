//! Contact: broad phase, penalty forces with friction, and the bookkeeping
//! that keeps the stick history across broad-phase rebuilds.

pub mod bead_sphere;
pub mod broad_phase;
pub mod debris_law;
mod incremental_update;
pub mod normal_law;
pub mod penalty;
mod slot_response;

pub use bead_sphere::BeadSphere;
pub use broad_phase::{overlapping_pairs, Aabb, Grid};
pub use debris_law::DebrisLaw;
pub use normal_law::NormalHistory;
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

/// The fast buffer of an element is at most this many of its sizes.
pub const FAST_BUFFER_SIZES: f64 = 40.0;

/// The fast buffer of an eroded element (whose nodes touch, `target.
/// eroded_nodes = "contact"`) is at most this many of its sizes: its nodes
/// are debris near the bead, fast and at the finest level, and a wide
/// buffer multiplies their pairs (on the full-resolution case an eroded
/// element boxed at 40 sizes had up to 1,400 pairs, 11 mm of buffer). The
/// candidate pairs also grade the levels (`multi_rate::state::relevel`), so
/// the buffers are part of the discretization: the active elements keep
/// theirs.
pub const FAST_BUFFER_SIZES_ERODED: f64 = 1.0;

/// Rebuild from scratch when more than one element in this many is dirty.
pub const INCREMENTAL_FRACTION: usize = 4;

/// Rebuild from scratch when the dirty elements' grid queries would visit
/// more than this many entries (cells or boxes) per element of the model:
/// a rebuild visits a few cells per box and level and then tests the face
/// points of every candidate pair, so beyond this it is the cheaper of the
/// two.
pub const INCREMENTAL_VISITS_PER_ELEMENT: usize = 64;

/// Set slot `slot` of side `side` in a live mask.
#[inline]
fn m_bit(mask: &mut u32, side: usize, slot: usize) {
    *mask |= 1 << (side * SLOTS_PER_SIDE + slot);
}

/// Face planes of element `el` (outward unit normal and offset: the signed
/// distance of `p` is `n . p - c`), from its current shape.
pub fn element_planes(model: &Model, el: usize) -> [[f64; 4]; 4] {
    let sh = &model.elems.shape[el];
    let en = model.elems.nodes[el];
    let mut pl = [[0.0; 4]; 4];
    for k in 0..4 {
        let g = sh.grad[k];
        let gl = crate::tet_geometry::norm(g).max(1e-300);
        let n = [-g[0] / gl, -g[1] / gl, -g[2] / gl];
        let on = model.nodes.x[en[(k + 1) % 4] as usize];
        pl[k] = [n[0], n[1], n[2], crate::tet_geometry::dot(n, on)];
    }
    pl
}

/// The face quadrature points of element `el`, slot order.
pub fn element_points<V: NodeView>(
    model: &Model,
    view: &V,
    el: usize,
) -> [[f64; 3]; SLOTS_PER_SIDE] {
    // Its four nodes read once.
    let en = model.elems.nodes[el];
    let x = en.map(|n| view.x(n as usize));
    let mut q = [[0.0; 3]; SLOTS_PER_SIDE];
    for f in 0..4 {
        for qk in 0..penalty::POINTS_PER_FACE {
            q[f * penalty::POINTS_PER_FACE + qk] = penalty::face_point_position(&x, f, qk);
        }
    }
    q
}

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
    /// Impactor-target pairs take the stiffer partner's penalty.
    pub impactor_stiffer: bool,
    /// Dynamic penalty overlap fraction `beta` (0 = off).
    pub dynamic_overlap: f64,
    /// The normal law (`contact.normal_law`).
    pub normal_law: normal_law::NormalLaw,
    /// Eroded target elements' nodes are contact points
    /// (`target.eroded_nodes = "contact"`).
    pub eroded_nodes_contact: bool,
    /// How an eroded node's contacts lose energy ([`debris_law`]; the
    /// model's, elastic with the total law).
    pub debris: DebrisLaw,
    /// The rigid bead's sphere, when the target's points meet it
    /// (`contact.bead_surface`, [`bead_sphere`]); `None`: the bead's
    /// elements' faces.
    pub bead_sphere: Option<BeadSphere>,
}

impl ContactParams {
    /// Does element `el`, eroded, touch through its nodes? A target
    /// element with `target.eroded_nodes = "contact"`; otherwise an eroded
    /// element carries no contact at all ([`penalty`]).
    #[inline]
    pub fn eroded_touches(&self, model: &Model, el: usize) -> bool {
        self.eroded_nodes_contact && model.elems.body[el] == Body::Target
    }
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
    /// Candidate pairs `(a, b)`, `a < b`: sorted after a rebuild from
    /// scratch; incremental updates reuse freed slots (`live` 0 marks a free
    /// slot, whose `(a, b)` is stale).
    pub pairs: Vec<(u32, u32)>,
    /// Per pair, bit `s` set when slot `s` (a face quadrature point, 0-11 of
    /// A's faces in B, 12-23 of B's faces in A) can come into contact before
    /// the next rebuild (it lies within the search buffers of the other
    /// element); other slots are not tested.
    pub live: Vec<u32>,
    /// Stick force history per pair and slot, N.
    pub tangential: Vec<[[f64; 3]; 2 * SLOTS_PER_SIDE]>,
    /// Normal-law history per pair and slot ([`normal_law::NormalHistory`]),
    /// kept beside `tangential` with the incremental law; empty with the
    /// total law.
    pub normal: Vec<[normal_law::NormalHistory; 2 * SLOTS_PER_SIDE]>,
    /// Forces of the last evaluation per pair and slot (0-3 on A's vertices, 4-7 on B's), N.
    pub forces: Vec<[[f64; 3]; 8]>,
    /// Per element, its live pairs: entries `8 * pair + offset of this
    /// element's side (0 or 4)`, in a fixed order (the order of the updates).
    pub elem_pairs: Vec<Vec<u32>>,
    /// Node positions at the last rebuild, m.
    pub x_build: Vec<[f64; 3]>,
    /// Per node, half the smallest search buffer of its elements, m.
    pub half_buffer: Vec<f64>,
    /// Number of rebuilds from scratch so far.
    pub rebuilds: usize,
    /// Number of incremental updates so far.
    pub partial_rebuilds: usize,
    /// Search box of each element at its last (re)build.
    pub boxes: Vec<Aabb>,
    /// Search buffer of each element, m.
    pub buf: Vec<f64>,
    /// Per node, how far short of its stored position the contact stage may
    /// read it before its next move, m (local time stepping: nodes are
    /// stored at their next due time); empty means zero. Set before a
    /// refresh.
    pub behind: Vec<f64>,
    /// Target elements flagged by the last `mark_against_impactor`.
    pub marked: Vec<u32>,
    /// The broad-phase grid of the last rebuild (boxes re-inserted since).
    pub grid: Option<broad_phase::Grid>,
    /// Slots given to a new pair by the last incremental update (all others
    /// kept their pair and index).
    pub changed: Vec<u32>,
    /// Was the last update a rebuild from scratch (then `prev_index` maps
    /// the slots) rather than an incremental one (then `changed` lists them)?
    pub last_full: bool,
    /// Scratch: per element, dirty in the current update.
    dirty_flag: Vec<bool>,
    /// Free slots of the pair arrays (mask 0, zero forces and histories),
    /// reused by later updates lowest first.
    pub dead: std::collections::BinaryHeap<std::cmp::Reverse<u32>>,
    /// Per pair of the last rebuild, its index before that rebuild
    /// (`u32::MAX` for a new pair): per-pair state kept elsewhere follows it.
    pub prev_index: Vec<u32>,
    /// Which element pairs are excluded (same continuous body).
    pub mode: TargetMode,
}

/// Per-pair data after a rebuild from scratch: new pair `i` takes
/// `old[prev_index[i]]`, or `fresh` when it is new (`u32::MAX`).
fn carry_over<T: Copy + Send + Sync>(prev_index: &[u32], old: &[T], fresh: T) -> Vec<T> {
    use rayon::prelude::*;
    prev_index
        .par_iter()
        .map(|&j| {
            if j == u32::MAX {
                fresh
            } else {
                old[j as usize]
            }
        })
        .collect()
}

/// May elements `a` and `b` be in contact?
fn may_touch(model: &Model, a: usize, b: usize) -> bool {
    let (ba, bb) = (model.elems.body[a], model.elems.body[b]);
    match (ba, bb) {
        (Body::Impactor, Body::Impactor) => false,
        // Elements that share nodes (the continuum target, the heap's far
        // region) form no pairs among themselves.
        (Body::Target, Body::Target) => !(model.bonded.contains(&a) && model.bonded.contains(&b)),
        _ => true,
    }
}

impl ContactState {
    /// Can elements `a` and `b` exert contact forces on each other now?
    /// Bodies that may touch ([`may_touch`]), at least one active, and an
    /// eroded one only where its nodes are contact points
    /// ([`ContactParams::eroded_touches`]).
    fn can_touch(&self, model: &Model, a: usize, b: usize) -> bool {
        let e = &model.elems;
        let ok = |el: usize| e.active[el] || self.params.eroded_touches(model, el);
        may_touch(model, a, b) && (e.active[a] || e.active[b]) && ok(a) && ok(b)
    }

    /// The boxes element `el` searches with, into `out`: its box, or, for
    /// an eroded element whose nodes touch, a box per node (the node and half
    /// the element's buffer each way). Such an element's nodes are free
    /// debris, often centimetres apart, and its nodes are all it touches
    /// with: its whole box would find hundreds of pairs that cannot touch.
    fn search_boxes(&self, model: &Model, el: usize, out: &mut Vec<Aabb>) {
        out.clear();
        let e = &model.elems;
        if e.active[el] {
            out.push(self.boxes[el]);
            return;
        }
        if !self.params.eroded_touches(model, el) {
            return;
        }
        let h = 0.5 * self.buf[el];
        for &n in &e.nodes[el] {
            let p = model.nodes.x[n as usize];
            out.push(Aabb {
                lo: [p[0] - h, p[1] - h, p[2] - h],
                hi: [p[0] + h, p[1] + h, p[2] + h],
            });
        }
    }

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
                impactor_stiffer: cfg.impactor_penalty == crate::config::ImpactorPenalty::Stiffer,
                dynamic_overlap: cfg.dynamic_overlap,
                normal_law: cfg.normal_law,
                eroded_nodes_contact: model.mat.eroded_nodes_contact,
                debris: model.mat.debris,
                bead_sphere: if cfg.bead_surface == Some(crate::config::BeadSurface::Sphere) {
                    BeadSphere::of(model)
                } else {
                    None
                },
            },
            exterior,
            mirror,
            pairs: Vec::new(),
            live: Vec::new(),
            tangential: Vec::new(),
            normal: Vec::new(),
            forces: Vec::new(),
            elem_pairs: vec![Vec::new(); ne],
            changed: Vec::new(),
            last_full: true,
            dirty_flag: vec![false; ne],
            x_build: Vec::new(),
            half_buffer: vec![0.0; nn],
            rebuilds: 0,
            partial_rebuilds: 0,
            boxes: Vec::new(),
            buf: Vec::new(),
            grid: None,
            behind: Vec::new(),
            marked: Vec::new(),
            prev_index: Vec::new(),
            dead: Default::default(),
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

    /// The search box of element `el` and its buffer, m: a fraction of its
    /// size, or [`FAST_BUFFER_STEPS`] steps of `dt` of its fastest node (at
    /// most [`FAST_BUFFER_SIZES`], or [`FAST_BUFFER_SIZES_ERODED`] when
    /// eroded) for fast elements such as the impactor, so that their updates
    /// stay rare.
    fn element_box(&self, model: &Model, el: usize, dt: f64) -> (Aabb, f64) {
        let e = &model.elems;
        let (x, v) = (&model.nodes.x, &model.nodes.v);
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        let mut vmax = 0.0f64;
        for &n in &e.nodes[el] {
            let p = x[n as usize];
            for c in 0..3 {
                lo[c] = lo[c].min(p[c]);
                hi[c] = hi[c].max(p[c]);
            }
            vmax = vmax.max(crate::tet_geometry::norm(v[n as usize]));
        }
        if let Some(bs) = self.params.bead_sphere.filter(|bs| bs.rep == el) {
            // The representative searches for the whole bead: its pairs
            // carry the target's points against the sphere.
            let c = bs.centre(x[e.nodes[el][0] as usize]);
            for k in 0..3 {
                lo[k] = lo[k].min(c[k] - bs.radius);
                hi[k] = hi[k].max(c[k] + bs.radius);
            }
        }
        let cap = if e.active[el] {
            FAST_BUFFER_SIZES
        } else {
            FAST_BUFFER_SIZES_ERODED
        };
        let mut b =
            (self.params.buffer * e.h[el]).max((FAST_BUFFER_STEPS * dt * vmax).min(cap * e.h[el]));
        if !self.behind.is_empty() {
            // The contact reads a node up to `behind` short of its stored
            // position (local time stepping): its ball must hold both.
            let lag = e.nodes[el]
                .iter()
                .map(|&n| self.behind[n as usize])
                .fold(0.0, f64::max);
            b += 2.0 * lag;
        }
        for c in 0..3 {
            lo[c] -= 0.5 * b;
            hi[c] += 0.5 * b;
        }
        (Aabb { lo, hi }, b)
    }

    /// Live-slot mask of pair `(a, b)`: the slots whose face point (or, for
    /// an eroded source whose nodes touch, whose node) can reach the other
    /// element before the next rebuild. Nodes and elements each
    /// move less than half their buffer from where they were at their last
    /// rebuild (at most a whole buffer from now), so a point whose distance
    /// from the other element exceeds the sum of the two buffers stays
    /// outside. The largest signed distance to the face planes is a lower
    /// bound of the distance to a convex tet, so the test is conservative.
    fn pair_mask(
        &self,
        model: &Model,
        (a, b): (usize, usize),
        planes: &dyn Fn(usize) -> [[f64; 4]; 4],
        points: &dyn Fn(usize) -> [[f64; 3]; SLOTS_PER_SIDE],
    ) -> u32 {
        let e = &model.elems;
        let reach = self.buf[a] + self.buf[b];
        let mut m_out = 0u32;
        for (side, (src, dst)) in [(a, b), (b, a)].into_iter().enumerate() {
            if !e.active[dst] {
                continue;
            }
            // Against the bead's sphere (`bead_sphere`): the target's points
            // in the representative's pairs only.
            let sphere = match self.params.bead_sphere {
                Some(bs) if e.body[dst] == Body::Impactor && e.body[src] == Body::Target => {
                    if dst != bs.rep {
                        continue;
                    }
                    Some((bs, bs.centre(model.nodes.x[e.nodes[dst][0] as usize])))
                }
                _ => None,
            };
            let pl = planes(dst);
            let within = |q: [f64; 3]| match sphere {
                Some((bs, c)) => bs.within(c, q, reach),
                None => !pl
                    .iter()
                    .any(|p| p[0] * q[0] + p[1] * q[1] + p[2] * q[2] - p[3] > reach),
            };
            if !e.active[src] {
                // An eroded source touches only through its nodes, and only
                // with `eroded_nodes = "contact"` (penalty::pair_forces):
                // node `m` is slot `3 m`, whatever its faces.
                if self.params.eroded_touches(model, src) {
                    for (m, &n) in e.nodes[src].iter().enumerate() {
                        if within(model.nodes.x[n as usize]) {
                            m_bit(&mut m_out, side, m * penalty::POINTS_PER_FACE);
                        }
                    }
                }
                continue;
            }
            let pts = points(src);
            for f in 0..4 {
                if self.exterior[src] & (1 << f) == 0 {
                    continue;
                }
                for qk in 0..penalty::POINTS_PER_FACE {
                    let slot = f * penalty::POINTS_PER_FACE + qk;
                    // The largest plane distance is within reach exactly when
                    // every one is (`within` stops at the first beyond it).
                    if within(pts[slot]) {
                        m_bit(&mut m_out, side, slot);
                    }
                }
            }
        }
        m_out
    }

    /// Flag the target elements that have a candidate pair with an impactor
    /// element (`Model::against_impactor`) and record the impactor's
    /// largest `M / h` (`Model::impactor_stiffness`, with the stiffer rule)
    /// and its largest node speed (`Model::impactor_speed`, with the dynamic
    /// penalty), when either raises the penalty of impactor-target pairs;
    /// call after every broad-phase update. O(marked) to clear, O(impactor
    /// pairs) to set.
    pub fn mark_against_impactor(&mut self, model: &mut Model) {
        let stiffer = self.params.impactor_stiffer;
        let dynamic = self.params.dynamic_overlap > 0.0;
        if !stiffer && !dynamic {
            // Never set: nothing to clear.
            return;
        }
        // Clear the previous marks only (not O(elements)).
        let slot_k = dynamic && self.incremental();
        for &el in &self.marked {
            model.against_impactor[el as usize] = false;
            model.impactor_slot_stiffness[el as usize] = 0.0;
        }
        self.marked.clear();
        let (mut kmax, mut vmax) = (0.0f64, 0.0f64);
        let first = model.impactor.first_elem;
        for el in first..first + model.impactor.n_elems {
            kmax = kmax.max(model.elems.p_modulus[el] / model.elems.h[el].max(1e-300));
            for &n in &model.elems.nodes[el] {
                vmax = vmax.max(crate::tet_geometry::norm(model.nodes.v[n as usize]));
            }
            for &entry in &self.elem_pairs[el] {
                let pi = (entry / 8) as usize;
                let (a, b) = self.pairs[pi];
                let other = if a as usize == el { b } else { a } as usize;
                if model.elems.body[other] == Body::Target {
                    if !model.against_impactor[other] {
                        self.marked.push(other as u32);
                    }
                    model.against_impactor[other] = true;
                    if slot_k {
                        // The stiffest ratcheted slot of the pair (per unit
                        // area, Pa/m): its springs keep the stiffness of
                        // their first contact while the bead slows.
                        let k = self.normal[pi].iter().fold(0.0f64, |m, h| m.max(h[2]));
                        let s = &mut model.impactor_slot_stiffness[other];
                        *s = s.max(k);
                    }
                }
            }
        }
        model.impactor_stiffness = if stiffer { kmax } else { 0.0 };
        // The dynamic penalty's speed only ever falls once the bead moves: a
        // stiffness that rose again with a rebound would push the bead out
        // harder than it came in (measured: energy gained, elements thrown).
        model.impactor_speed = if !dynamic {
            0.0
        } else if model.impactor_speed > 0.0 {
            model.impactor_speed.min(vmax)
        } else {
            vmax
        };
    }

    /// Rebuild the candidate list from scratch; `dt` is the current step
    /// (see `ContactState::element_box`). Stick histories of pairs that
    /// persist are kept.
    pub fn rebuild(&mut self, model: &Model, dt: f64) {
        use rayon::prelude::*;
        let ne = model.n_elems();
        let nn = model.n_nodes();
        let e = &model.elems;
        let x = &model.nodes.x;
        let (boxes, buf): (Vec<Aabb>, Vec<f64>) = (0..ne)
            .into_par_iter()
            .map(|el| self.element_box(model, el, dt))
            .unzip();
        let (candidates, grid) = overlapping_pairs(&boxes, |a, b| self.can_touch(model, a, b));
        self.boxes = boxes;
        self.buf = buf;
        self.grid = Some(grid);
        // Per element once: its face planes and its face quadrature points.
        let view = CurrentNodes {
            x,
            v: &model.nodes.v,
        };
        let planes: Vec<[[f64; 4]; 4]> = (0..ne)
            .into_par_iter()
            .map(|el| element_planes(model, el))
            .collect();
        let points: Vec<[[f64; 3]; SLOTS_PER_SIDE]> = (0..ne)
            .into_par_iter()
            .map(|el| element_points(model, &view, el))
            .collect();
        let masks: Vec<u32> = candidates
            .par_iter()
            .map(|&(a, b)| {
                self.pair_mask(model, (a as usize, b as usize), &|el| planes[el], &|el| {
                    points[el]
                })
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
        let mut half = vec![f64::INFINITY; nn];
        for el in 0..ne {
            for &n in &e.nodes[el] {
                half[n as usize] = half[n as usize].min(0.5 * self.buf[el]);
            }
        }
        self.x_build = x.clone();
        self.half_buffer = half;
        self.install(ne, new_pairs, live);
        self.rebuilds += 1;
    }

    /// Take `pairs` (sorted) with their live masks as the candidate list:
    /// stick histories and last forces of pairs that persist are kept (new
    /// pairs start from zero), and the element -> pair CSR is rebuilt.
    fn install(&mut self, ne: usize, new_pairs: Vec<(u32, u32)>, live: Vec<u32>) {
        use rayon::prelude::*;
        // The old list is not sorted after in-place updates: index its live
        // pairs.
        let mut old: Vec<((u32, u32), u32)> = self
            .pairs
            .iter()
            .zip(&self.live)
            .enumerate()
            .filter(|(_, (_, &m))| m != 0)
            .map(|(i, (&p, _))| (p, i as u32))
            .collect();
        old.par_sort_unstable();
        let prev_index: Vec<u32> = new_pairs
            .par_iter()
            .map(|p| {
                old.binary_search_by(|o| o.0.cmp(p))
                    .map(|k| old[k].1)
                    .unwrap_or(u32::MAX)
            })
            .collect();
        self.tangential = carry_over(
            &prev_index,
            &self.tangential,
            [[0.0; 3]; 2 * SLOTS_PER_SIDE],
        );
        self.forces = carry_over(&prev_index, &self.forces, [[0.0; 3]; 8]);
        if self.incremental() {
            self.normal = carry_over(
                &prev_index,
                &self.normal,
                [normal_law::NO_CONTACT; 2 * SLOTS_PER_SIDE],
            );
        }
        self.pairs = new_pairs;
        self.live = live;
        self.prev_index = prev_index;
        self.dead.clear();
        self.last_full = true;
        self.changed.clear();
        self.build_csr(ne);
    }

    /// Set `behind` (how far short of its stored position the contact may
    /// read a node, m) from the lag of its level and its speed, for the
    /// nodes of `elems` (all nodes when `None`); nothing without a lag
    /// (global stepping: `behind` stays empty).
    fn fill_behind(&mut self, model: &Model, lag: Option<(&[f64], &[u8])>, elems: Option<&[u32]>) {
        let Some((lag, level)) = lag else {
            return;
        };
        use rayon::prelude::*;
        let v = &model.nodes.v;
        let of = |n: usize| lag[level[n] as usize] * crate::tet_geometry::norm(v[n]);
        self.behind.resize(model.n_nodes(), 0.0);
        match elems {
            None => self
                .behind
                .par_iter_mut()
                .enumerate()
                .for_each(|(n, b)| *b = of(n)),
            Some(list) => {
                for &el in list {
                    for &n in &model.elems.nodes[el as usize] {
                        self.behind[n as usize] = of(n as usize);
                    }
                }
            }
        }
    }

    /// Is the normal law the incremental one (with per-slot histories)?
    pub fn incremental(&self) -> bool {
        self.params.normal_law == normal_law::NormalLaw::Incremental
    }

    /// Enter live pair `slot` in its two elements' lists.
    fn link(&mut self, slot: u32) {
        let (a, b) = self.pairs[slot as usize];
        self.elem_pairs[a as usize].push(8 * slot);
        self.elem_pairs[b as usize].push(8 * slot + 4);
    }

    /// Every element's list of live pairs, from scratch (slot order).
    fn build_csr(&mut self, ne: usize) {
        for l in &mut self.elem_pairs {
            l.clear();
        }
        self.elem_pairs.resize(ne, Vec::new());
        for pi in 0..self.pairs.len() {
            if self.live[pi] != 0 {
                self.link(pi as u32);
            }
        }
    }

    /// Contact force on local vertex `a` of element `el`, summed over its pairs
    /// in a fixed order.
    #[inline]
    pub fn element_vertex_force(&self, el: usize, a: usize) -> [f64; 3] {
        let mut f = [0.0; 3];
        for &entry in &self.elem_pairs[el] {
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
