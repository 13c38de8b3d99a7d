//! Incremental updates of the candidate list (`ContactState::refresh`):
//! only elements whose nodes moved beyond half their search buffer get new
//! boxes and pairs; slots of pairs that persist keep their histories. The
//! rebuild from scratch it falls back to is in the parent module.

use super::{element_planes, element_points};
use super::{
    ContactState, CurrentNodes, INCREMENTAL_FRACTION, INCREMENTAL_VISITS_PER_ELEMENT,
    SLOTS_PER_SIDE,
};
use crate::model::Model;

impl ContactState {
    /// Bring the candidate list up to date after nodes moved: elements one of
    /// whose nodes moved more than half its buffer since its last rebuild
    /// ("dirty") get new boxes and their pairs are found anew; pairs between
    /// two clean elements are kept as they are (neither can have come within
    /// reach of something new). Falls back to [`ContactState::rebuild`] when
    /// a quarter of the elements are dirty ([`INCREMENTAL_FRACTION`]) or
    /// their grid queries would visit more than
    /// [`INCREMENTAL_VISITS_PER_ELEMENT`] entries per element of the model.
    pub fn refresh(&mut self, model: &Model, dt: f64) {
        self.refresh_lagged(model, dt, None, None);
    }

    /// [`ContactState::refresh`] under local time stepping. `lag` is the
    /// time each level's nodes are read behind their stored positions and
    /// the node levels: a node's lag `lag[level] |v|` widens the boxes of
    /// its elements (computed for the boxed elements' nodes only).
    /// `candidates`, when given, holds every node that can have gone beyond
    /// half its buffer since the last update (the kicks list them): the
    /// dirty elements are looked for among their elements, not among all.
    /// Both only save work: the pairs found are those of the full scan.
    pub fn refresh_lagged(
        &mut self,
        model: &Model,
        dt: f64,
        lag: Option<(&[f64], &[u8])>,
        candidates: Option<&[u32]>,
    ) {
        let ne = model.n_elems();
        if self.x_build.len() != model.n_nodes() || self.boxes.len() != ne || self.grid.is_none() {
            self.fill_behind(model, lag, None);
            self.rebuild(model, dt);
            return;
        }
        use rayon::prelude::*;
        let e = &model.elems;
        let (x, xb, hb) = (&model.nodes.x, &self.x_build, &self.half_buffer);
        let beyond = |n: u32| {
            let d = crate::tet_geometry::sub(x[n as usize], xb[n as usize]);
            crate::tet_geometry::dot(d, d) > hb[n as usize] * hb[n as usize]
        };
        let dirty: Vec<u32> = match candidates {
            None => (0..ne as u32)
                .into_par_iter()
                .filter(|&el| e.nodes[el as usize].iter().any(|&n| beyond(n)))
                .collect(),
            Some(nodes) => {
                let mut d: Vec<u32> = nodes
                    .iter()
                    .filter(|&&n| beyond(n))
                    .flat_map(|&n| {
                        let n = n as usize;
                        model.node_elem_entries[model.node_elem_start[n] as usize
                            ..model.node_elem_start[n + 1] as usize]
                            .iter()
                            .map(|&entry| entry / 4)
                    })
                    .collect();
                d.sort_unstable();
                d.dedup();
                d
            }
        };
        if dirty.is_empty() {
            return;
        }
        // A node's build position is reset with its element, so every element
        // sharing a node with a dirty one is dirty too (the impactor, whose
        // elements share nodes, is refreshed as a whole).
        let mut is_dirty = std::mem::take(&mut self.dirty_flag);
        is_dirty.resize(ne, false);
        let mut dirty = dirty;
        for &d in &dirty {
            is_dirty[d as usize] = true;
        }
        let mut k = 0;
        while k < dirty.len() {
            let d = dirty[k] as usize;
            k += 1;
            for &n in &e.nodes[d] {
                let n = n as usize;
                for &entry in &model.node_elem_entries
                    [model.node_elem_start[n] as usize..model.node_elem_start[n + 1] as usize]
                {
                    let o = (entry / 4) as usize;
                    if !is_dirty[o] {
                        is_dirty[o] = true;
                        dirty.push(o as u32);
                    }
                }
            }
        }
        dirty.sort_unstable();
        if dirty.len() * INCREMENTAL_FRACTION > ne {
            self.fill_behind(model, lag, None);
            self.rebuild(model, dt);
            return;
        }
        self.fill_behind(model, lag, Some(&dirty));
        // New boxes for the dirty elements, registered in the grid.
        let mut grid = self.grid.take().expect("grid");
        for &d in &dirty {
            let (bx, b) = self.element_box(model, d as usize, dt);
            self.boxes[d as usize] = bx;
            self.buf[d as usize] = b;
            grid.insert(d as usize, &bx);
        }
        // Their candidate pairs, unless finding them would cost more than a
        // rebuild (the estimate visits nothing, so the choice does not
        // depend on the thread count).
        let boxes = &self.boxes;
        let visits: usize = dirty
            .par_iter()
            .map_init(Vec::new, |sb, &d| {
                self.search_boxes(model, d as usize, sb);
                sb.iter().map(|b| grid.query_cost(b, 0)).sum::<usize>()
            })
            .sum();
        if visits > ne * INCREMENTAL_VISITS_PER_ELEMENT {
            self.grid = Some(grid);
            self.fill_behind(model, lag, None);
            self.rebuild(model, dt);
            return;
        }
        let found: Vec<Vec<(u32, u32)>> = dirty
            .par_iter()
            .map(|&d| {
                let d = d as usize;
                let (mut sb, mut one, mut all) = (Vec::new(), Vec::new(), Vec::new());
                self.search_boxes(model, d, &mut sb);
                for b in &sb {
                    grid.query(d, b, 0, boxes, &mut one);
                    all.extend_from_slice(&one);
                }
                if sb.len() > 1 {
                    all.sort_unstable();
                    all.dedup();
                }
                all.into_iter()
                    .map(|j| j as usize)
                    .filter(|&j| self.can_touch(model, d, j))
                    .map(|j| (d.min(j) as u32, d.max(j) as u32))
                    .collect()
            })
            .collect();
        self.grid = Some(grid);
        let mut fresh: Vec<(u32, u32)> = found.into_iter().flatten().collect();
        fresh.sort_unstable();
        fresh.dedup();
        let view = CurrentNodes {
            x,
            v: &model.nodes.v,
        };
        // Planes and points once per element of the fresh pairs (each is in
        // several), looked up by binary search.
        let mut els: Vec<u32> = fresh.iter().flat_map(|&(a, b)| [a, b]).collect();
        els.sort_unstable();
        els.dedup();
        let geo: Vec<([[f64; 4]; 4], [[f64; 3]; SLOTS_PER_SIDE])> = els
            .par_iter()
            .map(|&el| {
                let el = el as usize;
                (element_planes(model, el), element_points(model, &view, el))
            })
            .collect();
        let at = |el: usize| {
            els.binary_search(&(el as u32))
                .expect("element of a fresh pair")
        };
        let planes = |el: usize| geo[at(el)].0;
        let points = |el: usize| geo[at(el)].1;
        let masks: Vec<u32> = fresh
            .par_iter()
            .map(|&(a, b)| self.pair_mask(model, (a as usize, b as usize), &planes, &points))
            .collect();
        // Update the list in place: the slots of the dirty elements' pairs
        // are freed (mask 0), a fresh pair that existed before takes its old
        // slot back (so its stick history and last force stay where they
        // are), other fresh pairs fill freed slots in increasing order, then
        // the end. Nothing is copied but the changed slots.
        let mut removed: Vec<((u32, u32), u32)> = Vec::new();
        for &d in &dirty {
            for &entry in &self.elem_pairs[d as usize] {
                let pi = entry / 8;
                if self.live[pi as usize] != 0 {
                    removed.push((self.pairs[pi as usize], pi));
                    self.live[pi as usize] = 0;
                }
            }
        }
        // Out of both elements' lists (the dirty ones are emptied).
        for &(p, pi) in &removed {
            for (side, el) in [p.0, p.1].into_iter().enumerate() {
                let entry = 8 * pi + 4 * side as u32;
                let list = &mut self.elem_pairs[el as usize];
                if let Some(k) = list.iter().position(|&x| x == entry) {
                    list.remove(k);
                }
            }
        }
        removed.sort_unstable();
        let mut changed: Vec<u32> = Vec::new();
        let mut reused = vec![false; removed.len()];
        let mut pending: Vec<((u32, u32), u32)> = Vec::new();
        for (q, &mq) in fresh.iter().zip(&masks) {
            if mq == 0 {
                continue;
            }
            match removed.binary_search_by(|r| r.0.cmp(q)) {
                Ok(k) => {
                    let slot = removed[k].1;
                    self.live[slot as usize] = mq;
                    reused[k] = true;
                    self.link(slot);
                }
                Err(_) => pending.push((*q, mq)),
            }
        }
        // Slots freed now: no force, no mask, no history (the slots freed
        // before are so already), then free for reuse, lowest first.
        for (r, _) in removed.iter().zip(&reused).filter(|(_, &r)| !r) {
            let f = r.1 as usize;
            self.forces[f] = [[0.0; 3]; 8];
            self.tangential[f] = [[0.0; 3]; 2 * SLOTS_PER_SIDE];
            if self.incremental() {
                self.normal[f] = [super::normal_law::NO_CONTACT; 2 * SLOTS_PER_SIDE];
            }
            self.dead.push(std::cmp::Reverse(r.1));
        }
        for (q, mq) in pending {
            let slot = match self.dead.pop() {
                Some(std::cmp::Reverse(f)) => f as usize,
                None => {
                    self.pairs.push(q);
                    self.live.push(0);
                    self.tangential.push([[0.0; 3]; 2 * SLOTS_PER_SIDE]);
                    if self.incremental() {
                        self.normal
                            .push([super::normal_law::NO_CONTACT; 2 * SLOTS_PER_SIDE]);
                    }
                    self.forces.push([[0.0; 3]; 8]);
                    self.pairs.len() - 1
                }
            };
            self.pairs[slot] = q;
            self.live[slot] = mq;
            self.tangential[slot] = [[0.0; 3]; 2 * SLOTS_PER_SIDE];
            if self.incremental() {
                self.normal[slot] = [super::normal_law::NO_CONTACT; 2 * SLOTS_PER_SIDE];
            }
            self.forces[slot] = [[0.0; 3]; 8];
            self.link(slot as u32);
            changed.push(slot as u32);
        }
        self.changed = changed;
        self.last_full = false;
        for &d in &dirty {
            is_dirty[d as usize] = false;
        }
        self.dirty_flag = is_dirty;
        // Dirty elements' nodes start a new buffer from here.
        for &d in &dirty {
            for &n in &e.nodes[d as usize] {
                self.x_build[n as usize] = x[n as usize];
            }
        }
        for &d in &dirty {
            for &n in &e.nodes[d as usize] {
                let n = n as usize;
                let s0 = model.node_elem_start[n] as usize;
                let s1 = model.node_elem_start[n + 1] as usize;
                self.half_buffer[n] = model.node_elem_entries[s0..s1]
                    .iter()
                    .map(|&k| 0.5 * self.buf[(k / 4) as usize])
                    .fold(f64::INFINITY, f64::min);
            }
        }
        self.partial_rebuilds += 1;
    }
}
