//! Multi-rate local time stepping (`time.stepping = "local"`, the default).
//!
//! Elements are grouped in power-of-two levels by their stable step: level
//! `L` steps with `dt_L = 2^L dt0`, `dt0 = safety * min_e dt_e`, and an
//! element goes to the highest level with `dt_L <= safety * dt_e`, at most
//! `time.max_level`. A cycle is `2^top` substeps of `dt0`; at substep `k`
//! the levels `L <= trailing_zeros(k)` are due. Cycles end on the sample
//! times of the sensors and coupling surfaces (a cycle is shortened, and
//! `dt0` shrunk by less than 2, to land on the next one), because observers
//! only ever see synchronised states.
//!
//! Why this is sound in the discrete (FDEM) target: every tet owns its four
//! nodes, so an element and its nodes form one unit on one level; the only
//! coupling between units is contact. A contact pair is evaluated at the
//! rate of its faster element (`min` of the two levels). Each evaluation
//! adds the impulse `f w` to an accumulator of every node of both elements,
//! with `w = (dt_before + dt_after) / 2` the pair's own central-difference
//! weight; a node applies what it has gathered at its own next kick. Pair
//! forces are equal and opposite and every impulse is applied exactly once,
//! so linear momentum is conserved exactly whatever the levels
//! (`tests/verify_local_stepping.rs`: 1.5e-13). Element forces act on the
//! element's own nodes at the element's own rate (the usual variable-step
//! central difference). The rigid impactor and all elastic-impactor
//! elements share one level (they share nodes).
//!
//! Kick and drift of a node: `v += ((dt_prev + dt_L)/2 * (f_elem + m g +
//! f_dash) + J) / m`, rollers, then `x += dt_L v` at once ("eager" drift: a
//! node's stored position is the one at its next due time).
//!
//! A slower node seen by a faster partner is read on its straight path at the
//! evaluation time, plus its response to the impulses it has gathered since
//! its last kick: `x + (t - t_next) v + (J (t - t_c) - M) / m` with `M =
//! sum f w (t_e - t_c)` the impulses' moment about the cycle start `t_c`,
//! and with velocity `v + J / m` (both projected on its rollers). At its kick
//! the node is moved by the same correction, so its trajectory is what it
//! would have been had it stepped with its partners; the element stage takes
//! its strain increment from each node's displacement since the element's
//! last evaluation (which includes that correction), not from the half-step
//! velocity.
//!
//! Levels are graded: across every candidate contact pair and every pair of
//! elements sharing a vertex in the initial heap, levels differ by one at
//! most, so an element is never hit by a much faster partner (the impactor)
//! for many of its own steps before it can answer. Without grading the bead
//! penetrated the first layers far deeper than with the global step and the
//! vertical traces were 8-10 % off; with grading over touching pairs only,
//! 3-4 %; over candidate pairs, below 1 % from 15 cm out. This makes the
//! result depend on the broad phase's candidate list (deterministic, and the
//! same for any thread count).
//!
//! Levels are rebuilt at the end of every cycle from the stable steps then.
//! If an element's stable step shrinks within a cycle (crushing, a stiffer
//! contact) so that its level's step exceeds `LEVEL_SLACK * safety * dt_e`
//! (never more than `HARD_LIMIT * dt_e`), the element is demoted at once, at
//! its own evaluation time, which is due on every finer level too: its nodes
//! kick there with the new step, its pairs follow. If it needs a step below
//! `dt0`, the base step is halved (every level one up: each item keeps its
//! step and its place on the time grid). Nothing is ever cut short or
//! stepped back: an earlier version that truncated the nodes' drifts at a
//! cycle cut applied the wrong half-kick and lost 4 % of the energy.
//!
//! Energies: the ledger is complete at the end of each cycle (the state the
//! run driver observes, like the global step's integer step): element and
//! contact work are counted at each evaluation with its own interval,
//! gravity work at each drift, dashpot and contact work at each kick.
//!
//! Only the discrete target is supported: in the continuum target nodes are
//! shared between elements of different levels and an element slower than
//! its nodes would need its force spread over their several kicks; the
//! config refuses the combination.
//!
//! Measured on the quick example (2.5 ms, 5,086 elements, no gravity):
//! 1.1e6 element updates against 2.4e7 for the global step; vertical
//! velocity within 0.2-0.8 % relative L2 of the global step from 15 cm out,
//! 3.6 % at 10 cm and 11 % at 5 cm (inside the crushed zone, where a 10 %
//! smaller global step changes the trace by 6 %); max energy error 5.2e-3
//! against 4.5e-3. On the default (gravity on, 5 ms): 1-2 % in the main
//! pulse, 3-10 % over the late coda, which the global step does not
//! reproduce at 1 % either (safety 0.45 against 0.5: 2-10 %).

use crate::contact::{contact_stage_list, NodeView};
use crate::disjoint::DisjointSlice;
use crate::element_stage::{element_stage_list, stable_step, CHUNK};
use crate::model::{Body, Model};
use crate::solver::{BlowUp, Solver};
use rayon::prelude::*;
use std::time::Instant;

/// Most levels (so `2^15` is the largest ratio of steps).
pub const MAX_LEVELS: usize = 16;

/// A level's step may grow to this multiple of `safety * dt_e` inside a
/// cycle before the cycle is cut short (levels are assigned with a factor up
/// to 2 of margin, so this lets most elements finish their cycle).
pub const LEVEL_SLACK: f64 = 1.5;

/// Grade the levels across touching contact pairs (see `relevel`).
pub const GRADE_CONTACT: bool = true;

/// Grade across every candidate contact pair, not only those touching.
pub const GRADE_CANDIDATES: bool = true;

/// An element climbs a level only if it would qualify with this fraction
/// of its stable step.
pub const PROMOTE_MARGIN: f64 = 0.8;

/// Never step an element with more than this fraction of its stable step.
pub const HARD_LIMIT: f64 = 0.95;

/// Counters of the local time stepping.
#[derive(Clone, Copy, Debug, Default)]
pub struct MultiRateStats {
    /// Cycles completed (including those cut short).
    pub cycles: u64,
    /// Elements moved to a finer level within a cycle (their step shrank).
    pub demotions: u64,
    /// Times the base step was halved within a cycle.
    pub base_splits: u64,
    /// Substeps of `dt0` taken.
    pub substeps: u64,
    /// Element evaluations.
    pub element_updates: u64,
    /// Contact pair evaluations.
    pub pair_updates: u64,
    /// Node kicks.
    pub node_updates: u64,
    /// Element evaluations per level.
    pub element_updates_by_level: [u64; MAX_LEVELS],
}

/// Items (elements, nodes or pairs) by level: `lists[L]` holds level `L`'s
/// items; `pos[i]` is item `i`'s place in its list, so that moving an item
/// to another level is O(1). The order within a list depends only on the
/// sequence of moves, so it is the same for any thread count.
#[derive(Clone, Debug, Default)]
pub struct LevelLists {
    /// Items of each level.
    pub lists: Vec<Vec<u32>>,
    /// Place of each item in its level's list.
    pub pos: Vec<u32>,
}

impl LevelLists {
    /// Lists from `level` (one entry per item), each in increasing index.
    pub fn build(level: &[u8]) -> LevelLists {
        let mut lists = vec![Vec::new(); MAX_LEVELS];
        let mut pos = vec![0u32; level.len()];
        for (i, &l) in level.iter().enumerate() {
            let li = &mut lists[l as usize];
            pos[i] = li.len() as u32;
            li.push(i as u32);
        }
        LevelLists { lists, pos }
    }

    /// The items of levels `0..=l` into `out` (cleared first).
    pub fn due_into(&self, l: usize, out: &mut Vec<u32>) {
        out.clear();
        for li in &self.lists[..=l.min(MAX_LEVELS - 1)] {
            out.extend_from_slice(li);
        }
    }

    /// The items of levels above `l` into `out` (cleared first).
    pub fn above_into(&self, l: usize, out: &mut Vec<u32>) {
        out.clear();
        for li in self.lists.iter().skip(l + 1) {
            out.extend_from_slice(li);
        }
    }

    /// Number of items at level `l`.
    pub fn count(&self, l: usize) -> usize {
        self.lists.get(l).map(|x| x.len()).unwrap_or(0)
    }

    /// Move item `i` from level `from` to level `to`.
    pub fn relocate(&mut self, i: usize, from: usize, to: usize) {
        let p = self.pos[i] as usize;
        let li = &mut self.lists[from];
        debug_assert_eq!(li[p] as usize, i);
        li.swap_remove(p);
        if p < li.len() {
            let moved = li[p] as usize;
            self.pos[moved] = p as u32;
        }
        let lt = &mut self.lists[to];
        self.pos[i] = lt.len() as u32;
        lt.push(i as u32);
    }

    /// Every level one up (the base step was halved).
    fn shift_up(&mut self) {
        let last = self.lists.pop().unwrap_or_default();
        debug_assert!(last.is_empty());
        self.lists.insert(0, Vec::new());
    }
}

/// State of the local time stepping.
#[derive(Clone, Debug)]
pub struct MultiRate {
    /// Highest level allowed (`time.max_level`).
    pub max_level: usize,
    /// Longest cycle, s (the observers' sampling interval).
    pub cycle_cap: f64,
    /// Courant safety factor.
    pub safety: f64,
    /// Base step of this cycle, s.
    pub dt0: f64,
    /// Highest level present this cycle.
    pub top: usize,
    /// Time at the start of this cycle, s.
    pub t_start: f64,
    /// Level of each element.
    pub elem_level: Vec<u8>,
    /// Level of each node.
    pub node_level: Vec<u8>,
    /// Level of each contact pair.
    pub pair_level: Vec<u8>,
    /// Elements by level.
    pub elems: LevelLists,
    /// Nodes by level.
    pub nodes: LevelLists,
    /// Pairs by level.
    pub pairs: LevelLists,
    /// Time of each element's last evaluation, s.
    pub elem_t_eval: Vec<f64>,
    /// Time of each pair's last evaluation, s.
    pub pair_t_eval: Vec<f64>,
    /// Elastic energy of each pair's springs at its last evaluation, J.
    pub pair_elastic: Vec<f64>,
    /// Length of each node's current drift, s.
    pub node_dt_prev: Vec<f64>,
    /// Contact impulse gathered by each node since its last kick, N s.
    pub impulse: Vec<[f64; 3]>,
    /// The part of `impulse` from evaluations at the node's own due time
    /// that belongs to the drift after it (half the pair's next step), N s.
    pub impulse_fwd: Vec<[f64; 3]>,
    /// Moment of `impulse` about the cycle start, `sum f w (t_e - t_start)`,
    /// N s^2: the position correction of a node that gathered impulses from
    /// faster partners is `(J (t - t_start) - moment) / m`.
    pub impulse_moment: Vec<[f64; 3]>,
    /// `impulse_fwd` of the node's last kick, N s (for the contact work).
    pub impulse_fwd_prev: Vec<[f64; 3]>,
    /// Scratch: per listed pair, the time since its previous evaluation, s.
    scratch: Vec<f64>,
    /// Position of each node at its last evaluation, m.
    pub x_eval: Vec<[f64; 3]>,
    /// Time of each node's last evaluation, s.
    pub node_t_eval: Vec<f64>,
    /// Mean velocity of each node since its previous evaluation, m/s
    /// (what the element stage reads).
    pub v_eff: Vec<[f64; 3]>,
    /// Scratch: the items due at a substep.
    due: Vec<u32>,
    /// Pairs of target elements that share a vertex in the initial heap.
    pub vertex_neighbours: Vec<(u32, u32)>,
    /// Per node, its dashpots (CSR start).
    pub dashpot_start: Vec<u32>,
    /// CSR entries: dashpot indices.
    pub dashpot_entries: Vec<u32>,
    /// Counters.
    pub stats: MultiRateStats,
}

/// Nodes read at substep `k` of a cycle: a node of a level not due is
/// read back along its path from its next due time.
struct LaggedNodes<'a> {
    x: &'a [[f64; 3]],
    v: &'a [[f64; 3]],
    level: &'a [u8],
    /// Per level, `t - t_next` (<= 0), s.
    lag: [f64; MAX_LEVELS],
    /// Impulses gathered since each node's last kick, N s.
    impulse: &'a [[f64; 3]],
    /// Their moments about the cycle start, N s^2.
    moment: &'a [[f64; 3]],
    /// Inertial masses, kg.
    inertia: &'a [f64],
    /// Time since the cycle start, s.
    t_rel: f64,
    /// Nodes from here on move rigidly (the rigid impactor).
    rigid_from: usize,
    /// Roller constraints (the corrections keep to the planes).
    constraints: &'a [crate::model::Constraint],
    /// Per node, its constraints (CSR start).
    constraint_start: &'a [u32],
}

impl LaggedNodes<'_> {
    #[inline]
    fn project(&self, n: usize, mut a: [f64; 3]) -> [f64; 3] {
        let (c0, c1) = (
            self.constraint_start[n] as usize,
            self.constraint_start[n + 1] as usize,
        );
        for c in &self.constraints[c0..c1] {
            let an = a[0] * c.n[0] + a[1] * c.n[1] + a[2] * c.n[2];
            for d in 0..3 {
                a[d] -= an * c.n[d];
            }
        }
        a
    }
}

impl NodeView for LaggedNodes<'_> {
    /// On its straight path, plus the response to the impulses it has
    /// gathered since its last kick (what it would have moved had it
    /// stepped with its faster partners; applied to it at its next kick).
    #[inline]
    fn x(&self, n: usize) -> [f64; 3] {
        let s = self.lag[self.level[n] as usize];
        let (x, v) = (self.x[n], self.v[n]);
        let mut p = [x[0] + s * v[0], x[1] + s * v[1], x[2] + s * v[2]];
        if n < self.rigid_from {
            let (j, mo, mi) = (self.impulse[n], self.moment[n], self.inertia[n]);
            let c = self.project(n, [0, 1, 2].map(|d| (j[d] * self.t_rel - mo[d]) / mi));
            for d in 0..3 {
                p[d] += c[d];
            }
        }
        p
    }
    #[inline]
    fn v(&self, n: usize) -> [f64; 3] {
        let v = self.v[n];
        if n < self.rigid_from {
            let (j, mi) = (self.impulse[n], self.inertia[n]);
            let dv = self.project(n, [j[0] / mi, j[1] / mi, j[2] / mi]);
            [v[0] + dv[0], v[1] + dv[1], v[2] + dv[2]]
        } else {
            v
        }
    }
}

/// Pairs of target elements that share a vertex in the reference
/// configuration (in the discrete target each tet has its own nodes; shared
/// vertices are found by their positions), sorted.
fn vertex_neighbours(m: &Model) -> Vec<(u32, u32)> {
    use std::collections::HashMap;
    let mut at: HashMap<[u64; 3], Vec<u32>> = HashMap::new();
    for e in 0..m.n_target_elems {
        for &n in &m.elems.nodes[e] {
            at.entry(m.nodes.x0[n as usize].map(f64::to_bits))
                .or_default()
                .push(e as u32);
        }
    }
    let mut out = Vec::new();
    for list in at.values() {
        for (k, &a) in list.iter().enumerate() {
            for &b in &list[k + 1..] {
                if a != b {
                    out.push((a.min(b), a.max(b)));
                }
            }
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

/// First node of the rigid impactor (`usize::MAX` when it is elastic).
fn rigid_from(m: &Model) -> usize {
    if m.impactor.model == crate::config::ImpactorModel::Rigid {
        m.impactor.first_node
    } else {
        usize::MAX
    }
}

/// The level due at substep `k` of a cycle of `2^top` substeps.
#[inline]
fn due_level(k: u64, top: usize) -> usize {
    if k == 0 {
        top
    } else {
        (k.trailing_zeros() as usize).min(top)
    }
}

impl MultiRate {
    /// Switch a solver that sits at an integer step (forces evaluated at
    /// `solver.time`) to local time stepping.
    pub fn new(solver: &Solver, max_level: usize, cycle_cap: f64) -> MultiRate {
        let m = &solver.model;
        let (ne, nn) = (m.n_elems(), m.n_nodes());
        let mut dstart = vec![0u32; nn + 1];
        for dp in &m.dashpots {
            for &n in &dp.nodes {
                dstart[n as usize + 1] += 1;
            }
        }
        for i in 0..nn {
            dstart[i + 1] += dstart[i];
        }
        let mut fill = dstart.clone();
        let mut dentries = vec![0u32; dstart[nn] as usize];
        for (di, dp) in m.dashpots.iter().enumerate() {
            for &n in &dp.nodes {
                dentries[fill[n as usize] as usize] = di as u32;
                fill[n as usize] += 1;
            }
        }
        let np = solver.contact.pairs.len();
        let mut mr = MultiRate {
            max_level: max_level.min(MAX_LEVELS - 1),
            cycle_cap,
            safety: solver.safety,
            dt0: solver.dt,
            top: 0,
            t_start: solver.time,
            elem_level: Vec::new(),
            node_level: vec![0; nn],
            pair_level: vec![0; np],
            elems: LevelLists::default(),
            nodes: LevelLists::default(),
            pairs: LevelLists::default(),
            elem_t_eval: vec![solver.time; ne],
            pair_t_eval: vec![solver.time; np],
            pair_elastic: vec![0.0; np],
            node_dt_prev: vec![solver.dt_prev; nn],
            impulse: vec![[0.0; 3]; nn],
            impulse_fwd: vec![[0.0; 3]; nn],
            impulse_moment: vec![[0.0; 3]; nn],
            impulse_fwd_prev: vec![[0.0; 3]; nn],
            scratch: Vec::new(),
            due: Vec::new(),
            x_eval: solver.model.nodes.x.clone(),
            node_t_eval: vec![solver.time; nn],
            v_eff: solver.model.nodes.v.clone(),
            vertex_neighbours: vertex_neighbours(m),
            dashpot_start: dstart,
            dashpot_entries: dentries,
            stats: MultiRateStats::default(),
        };
        mr.relevel(solver);
        // The pair forces of the solver's last evaluation are this time's.
        let all: Vec<u32> = (0..np as u32).collect();
        mr.scratch = vec![0.0; np];
        mr.scatter_impulses(solver, &all, MAX_LEVELS, 0.0);
        mr
    }

    /// Step of level `l`, s.
    #[inline]
    pub fn level_dt(&self, l: usize) -> f64 {
        self.dt0 * (1u64 << l) as f64
    }

    /// Halve the base step within a cycle: every level goes one up, so every
    /// item keeps its step and its place on the time grid.
    fn split_base(&mut self) {
        self.dt0 *= 0.5;
        for l in self
            .elem_level
            .iter_mut()
            .chain(self.node_level.iter_mut())
            .chain(self.pair_level.iter_mut())
        {
            *l += 1;
        }
        self.elems.shift_up();
        self.nodes.shift_up();
        self.pairs.shift_up();
        self.top += 1;
        self.stats.base_splits += 1;
    }

    /// New base step and levels from the elements' current stable steps.
    fn relevel(&mut self, solver: &Solver) {
        let m = &solver.model;
        let lim = stable_step(m);
        let natural = if lim.dt.is_finite() {
            self.safety * lim.dt
        } else {
            f64::INFINITY
        };
        let natural = natural.min(solver.dt_max);
        let t = solver.time;
        let old_dt0 = self.dt0;
        let mut top_cap = self.max_level;
        let dt0 = if self.cycle_cap.is_finite() {
            // The base step is the sample interval over a power of two, and
            // changes only when the stable step crosses one (each change of
            // the steps makes the impulses of pairs on other levels and the
            // kicks of their nodes cover slightly different intervals: under
            // the gravity prestress that is noise). Growing is allowed only
            // where the time is a multiple of the larger step, so cycles keep
            // ending on the sample times.
            let c = self.cycle_cap;
            let q = (c / natural).log2().ceil().max(0.0);
            let mut d = c / q.exp2();
            if d > old_dt0 {
                let k = t / d;
                if (k - k.round()).abs() > 1e-6 {
                    d = old_dt0;
                }
            }
            let k = ((t / d).round() as u64) % (c / d).round().max(1.0) as u64;
            let rem = (c / d).round() as u64 - k;
            top_cap = top_cap.min((63 - rem.leading_zeros()) as usize);
            d
        } else {
            natural
        };
        if solver.dt_max.is_finite() && dt0 < solver.dt_max {
            top_cap = top_cap.min((solver.dt_max / dt0).log2().floor() as usize);
        }
        self.dt0 = dt0;
        let safety = self.safety;
        let e = &m.elems;
        // Hysteresis: an element climbs one level per cycle at most, and only
        // when its stable step leaves a margin (its level's step changes,
        // with the same noise as above); it drops at once when it must.
        let old_levels = std::mem::take(&mut self.elem_level);
        let fresh = old_levels.len() != e.dt_stable.len();
        let shift = if fresh {
            0.0
        } else {
            (old_dt0 / dt0).log2().round()
        };
        let mut levels = vec![0u8; e.dt_stable.len()];
        levels.par_iter_mut().enumerate().for_each(|(i, l)| {
            let d = e.dt_stable[i];
            let natural = if !e.active[i] {
                // Eroded: its nodes still touch, possibly fast; keep them fine.
                0
            } else if d.is_finite() {
                ((safety * d / dt0).log2().floor().max(0.0) as usize).min(top_cap)
            } else {
                top_cap
            };
            *l = if fresh {
                natural
            } else {
                let was = (old_levels[i] as f64 + shift).max(0.0) as usize;
                if natural > was {
                    let margin = ((PROMOTE_MARGIN * safety * d / dt0).log2().floor().max(0.0)
                        as usize)
                        .min(top_cap);
                    if margin > was {
                        was + 1
                    } else {
                        was.min(top_cap)
                    }
                } else {
                    natural
                }
            } as u8;
        });
        self.elem_level = levels;
        let imp = &m.impactor;
        if imp.n_elems > 0 {
            let r = imp.first_elem..imp.first_elem + imp.n_elems;
            let l = self.elem_level[r.clone()]
                .iter()
                .copied()
                .min()
                .unwrap_or(0);
            for x in &mut self.elem_level[r] {
                *x = l;
            }
        }
        // Grading across contact: elements pressed against each other differ
        // by one level at most, so a slow element is not hit by a much
        // faster partner (the impactor) for many of its own steps before it
        // can answer (without this the impactor penetrates the target's
        // first layer far deeper than with the global step).
        if GRADE_CONTACT {
            // The heap's vertex neighbours (fixed) and the pairs in contact now
            // (the impactor, new contacts): a set that does not depend on the
            // broad phase's history.
            let c = &solver.contact;
            let mut touching: Vec<(usize, usize)> = c
                .pairs
                .iter()
                .zip(&c.forces)
                .zip(&c.live)
                .filter(|((_, f), &m)| {
                    m != 0
                        && (GRADE_CANDIDATES
                            || f.iter().any(|v| v[0] != 0.0 || v[1] != 0.0 || v[2] != 0.0))
                })
                .map(|((&(a, b), _), _)| (a as usize, b as usize))
                .collect();
            touching.extend(
                self.vertex_neighbours
                    .iter()
                    .map(|&(a, b)| (a as usize, b as usize)),
            );
            for _ in 0..MAX_LEVELS {
                let mut changed = false;
                for &(a, b) in &touching {
                    let (la, lb) = (self.elem_level[a], self.elem_level[b]);
                    if la > lb + 1 {
                        self.elem_level[a] = lb + 1;
                        changed = true;
                    } else if lb > la + 1 {
                        self.elem_level[b] = la + 1;
                        changed = true;
                    }
                }
                if !changed {
                    break;
                }
            }
            if imp.n_elems > 0 {
                let r = imp.first_elem..imp.first_elem + imp.n_elems;
                let l = self.elem_level[r.clone()]
                    .iter()
                    .copied()
                    .min()
                    .unwrap_or(0);
                for x in &mut self.elem_level[r] {
                    *x = l;
                }
            }
        }
        // Node level: the finest of its elements (in the discrete target a
        // node has one element; impactor nodes share the impactor's level).
        let (ns, ent) = (&m.node_elem_start, &m.node_elem_entries);
        let el = &self.elem_level;
        self.node_level
            .par_iter_mut()
            .enumerate()
            .for_each(|(n, l)| {
                *l = ent[ns[n] as usize..ns[n + 1] as usize]
                    .iter()
                    .map(|&x| el[(x / 4) as usize])
                    .min()
                    .unwrap_or(0);
            });
        self.top = self.elem_level.iter().copied().max().unwrap_or(0) as usize;
        self.elems = LevelLists::build(&self.elem_level);
        self.nodes = LevelLists::build(&self.node_level);
        self.relevel_pairs(solver);
    }

    fn relevel_pairs(&mut self, solver: &Solver) {
        let el = &self.elem_level;
        self.pair_level = solver
            .contact
            .pairs
            .iter()
            .map(|&(a, b)| el[a as usize].min(el[b as usize]))
            .collect();
        self.pairs = LevelLists::build(&self.pair_level);
    }

    /// After a broad-phase update at time `t`: per-pair state follows the
    /// pairs that persist; new pairs count as evaluated one step ago. An
    /// incremental update changed only the slots it lists (O(changes)); a
    /// rebuild from scratch renumbered them all.
    fn follow_rebuild(&mut self, solver: &Solver, t: f64) {
        let c = &solver.contact;
        let np = c.pairs.len();
        if c.last_full {
            let mut t_eval = vec![0.0; np];
            let mut elastic = vec![0.0; np];
            self.relevel_pairs(solver);
            for (i, &j) in c.prev_index.iter().enumerate() {
                if j != u32::MAX {
                    t_eval[i] = self.pair_t_eval[j as usize];
                    elastic[i] = self.pair_elastic[j as usize];
                } else {
                    t_eval[i] = t - self.level_dt(self.pair_level[i] as usize);
                }
            }
            self.pair_t_eval = t_eval;
            self.pair_elastic = elastic;
            return;
        }
        let el = &self.elem_level;
        for &slot in &c.changed {
            let s = slot as usize;
            let (a, b) = c.pairs[s];
            let l = el[a as usize].min(el[b as usize]);
            if s >= self.pair_level.len() {
                // Appended slots come in increasing order.
                debug_assert_eq!(s, self.pair_level.len());
                self.pair_level.push(l);
                self.pair_t_eval.push(0.0);
                self.pair_elastic.push(0.0);
                self.pairs
                    .pos
                    .push(self.pairs.lists[l as usize].len() as u32);
                self.pairs.lists[l as usize].push(slot);
            } else {
                let from = self.pair_level[s];
                self.pair_level[s] = l;
                self.pairs.relocate(s, from as usize, l as usize);
            }
            self.pair_t_eval[s] = t - self.level_dt(l as usize);
            self.pair_elastic[s] = 0.0;
        }
    }

    /// Add `f w` of the listed pairs to their nodes' impulses (fixed order);
    /// `self.scratch[i]` is the time from pair `list[i]`'s previous
    /// evaluation, and nodes of levels `<= due` kick right after this
    /// evaluation (their forward half is noted for the contact work).
    fn scatter_impulses(&mut self, solver: &Solver, list: &[u32], due: usize, t_rel: f64) {
        let c = &solver.contact;
        let en = &solver.model.elems.nodes;
        for (i, &p) in list.iter().enumerate() {
            let pi = p as usize;
            let w_back = 0.5 * self.scratch[i];
            let w_fwd = 0.5 * self.level_dt(self.pair_level[pi] as usize);
            let w = w_back + w_fwd;
            let (a, b) = c.pairs[pi];
            let f = &c.forces[pi];
            for (side, el) in [a, b].into_iter().enumerate() {
                for k in 0..4 {
                    let n = en[el as usize][k] as usize;
                    let g = f[4 * side + k];
                    let j = &mut self.impulse[n];
                    let mo = &mut self.impulse_moment[n];
                    for d in 0..3 {
                        j[d] += w * g[d];
                        mo[d] += w * g[d] * t_rel;
                    }
                    if (self.node_level[n] as usize) <= due {
                        let jf = &mut self.impulse_fwd[n];
                        for d in 0..3 {
                            jf[d] += w_fwd * g[d];
                        }
                    }
                }
            }
        }
    }
}

/// Sums returned by a kick-drift pass.
#[derive(Clone, Copy, Default)]
struct KickSums {
    gravity: f64,
    contact: f64,
    dashpot: f64,
    bad: usize,
    rebuild: bool,
}

/// Kick and drift the nodes of levels `0..=l`.
fn kick_drift(s: &mut Solver, mr: &mut MultiRate, l: usize, t_now: f64) -> KickSums {
    let m = &mut s.model;
    let g = s.gravity;
    let imp = m.impactor.clone();
    let rigid = imp.model == crate::config::ImpactorModel::Rigid;
    let mut list = std::mem::take(&mut mr.due);
    mr.nodes.due_into(l, &mut list);
    let mut level_dt = [0.0; MAX_LEVELS];
    for (k, d) in level_dt.iter_mut().enumerate() {
        *d = mr.level_dt(k);
    }
    let imp_due = imp.n_nodes > 0 && (mr.node_level[imp.first_node] as usize) <= l;
    // Rigid impactor: its total force (elements, gravity, contact impulses)
    // moves it along z.
    if rigid && imp_due {
        let mut pz = 0.0;
        for n in imp.first_node..imp.first_node + imp.n_nodes {
            let dt_avg = 0.5 * (mr.node_dt_prev[n] + level_dt[mr.node_level[n] as usize]);
            let mut fz = m.nodes.mass[n] * g[2];
            for &x in &m.node_elem_entries
                [m.node_elem_start[n] as usize..m.node_elem_start[n + 1] as usize]
            {
                fz += m.elems.force[(x / 4) as usize][(x % 4) as usize][2];
            }
            pz += dt_avg * fz + mr.impulse[n][2];
        }
        s.impactor_vz += pz / imp.mass;
    }
    let vz = s.impactor_vz;
    let (x_build, half) = (&s.contact.x_build, &s.contact.half_buffer);
    let check_rebuild = x_build.len() == m.nodes.x.len();
    let nodes = &mut m.nodes;
    let (mass, inertia) = (&nodes.mass, &nodes.inertia);
    let (force, ns, ent) = (&m.elems.force, &m.node_elem_start, &m.node_elem_entries);
    let (cons, cstart, dashpots) = (&m.constraints, &m.constraint_start, &m.dashpots);
    let (dstart, dent, node_level) = (&mr.dashpot_start, &mr.dashpot_entries, &mr.node_level);
    let xs = DisjointSlice::new(&mut nodes.x);
    let vs = DisjointSlice::new(&mut nodes.v);
    let js = DisjointSlice::new(&mut mr.impulse);
    let jf = DisjointSlice::new(&mut mr.impulse_fwd);
    let jp = DisjointSlice::new(&mut mr.impulse_fwd_prev);
    let jm = DisjointSlice::new(&mut mr.impulse_moment);
    let t_rel = t_now - mr.t_start;
    let dtp = DisjointSlice::new(&mut mr.node_dt_prev);
    let parts: Vec<KickSums> = list
        .par_chunks(CHUNK)
        .map(|chunk| {
            let mut out = KickSums {
                bad: usize::MAX,
                ..Default::default()
            };
            for &nu in chunk {
                let n = nu as usize;
                // SAFETY: the node list has no repeats.
                let (x, v, j, jfwd, jprev, dprev, jmo) = unsafe {
                    (
                        xs.get(n),
                        vs.get(n),
                        js.get(n),
                        jf.get(n),
                        jp.get(n),
                        dtp.get(n),
                        jm.get(n),
                    )
                };
                let dnew = level_dt[node_level[n] as usize];
                let dt_avg = 0.5 * (*dprev + dnew);
                // Contact work over the drift just ended (velocity v): the
                // forward half of the last kick's own-time impulse and all
                // of this one's but its forward half.
                for d in 0..3 {
                    out.contact -= (jprev[d] + j[d] - jfwd[d]) * v[d];
                }
                if n >= imp.first_node && rigid {
                    *v = [0.0, 0.0, vz];
                } else {
                    let mut f = [mass[n] * g[0], mass[n] * g[1], mass[n] * g[2]];
                    for &e in &ent[ns[n] as usize..ns[n + 1] as usize] {
                        let fe = force[(e / 4) as usize][(e % 4) as usize];
                        for d in 0..3 {
                            f[d] += fe[d];
                        }
                    }
                    for &di in &dent[dstart[n] as usize..dstart[n + 1] as usize] {
                        let dp = &dashpots[di as usize];
                        let vn = v[0] * dp.n[0] + v[1] * dp.n[1] + v[2] * dp.n[2];
                        let mut fd = [0.0; 3];
                        for d in 0..3 {
                            let vt = v[d] - vn * dp.n[d];
                            fd[d] = -dp.area3 * (dp.zp * vn * dp.n[d] + dp.zs * vt);
                        }
                        out.dashpot -= (fd[0] * v[0] + fd[1] * v[1] + fd[2] * v[2]) * *dprev;
                        for d in 0..3 {
                            f[d] += fd[d];
                        }
                    }
                    let mi = inertia[n];
                    // Where the impulses from faster partners would have
                    // moved it by now (zero when all came at this time).
                    let mut corr = [0.0; 3];
                    for d in 0..3 {
                        corr[d] = (j[d] * t_rel - jmo[d]) / mi;
                        v[d] += (dt_avg * f[d] + j[d]) / mi;
                    }
                    for c in &cons[cstart[n] as usize..cstart[n + 1] as usize] {
                        let cn = corr[0] * c.n[0] + corr[1] * c.n[1] + corr[2] * c.n[2];
                        for d in 0..3 {
                            corr[d] -= cn * c.n[d];
                        }
                    }
                    for d in 0..3 {
                        x[d] += corr[d];
                    }
                    for c in &cons[cstart[n] as usize..cstart[n + 1] as usize] {
                        let vn = v[0] * c.n[0] + v[1] * c.n[1] + v[2] * c.n[2];
                        for d in 0..3 {
                            v[d] -= vn * c.n[d];
                        }
                    }
                }
                if !(v[0].is_finite() && v[1].is_finite() && v[2].is_finite()) {
                    out.bad = out.bad.min(n);
                }
                for d in 0..3 {
                    x[d] += dnew * v[d];
                    out.gravity += mass[n] * g[d] * dnew * v[d];
                }
                *jprev = *jfwd;
                *jfwd = [0.0; 3];
                *j = [0.0; 3];
                *jmo = [0.0; 3];
                *dprev = dnew;
                if check_rebuild && !out.rebuild {
                    let dx = crate::tet_geometry::sub(*x, x_build[n]);
                    out.rebuild = crate::tet_geometry::dot(dx, dx) > half[n] * half[n];
                }
            }
            out
        })
        .collect();
    let mut sum = KickSums {
        bad: usize::MAX,
        rebuild: !check_rebuild,
        ..Default::default()
    };
    for p in parts {
        sum.gravity += p.gravity;
        sum.contact += p.contact;
        sum.dashpot += p.dashpot;
        sum.bad = sum.bad.min(p.bad);
        sum.rebuild |= p.rebuild;
    }
    mr.stats.node_updates += list.len() as u64;
    mr.due = list;
    sum
}

/// Evaluate the listed elements at time `t`; the elements whose level's
/// step now exceeds their stable step's limit go into `violated`.
fn evaluate_elements(
    s: &mut Solver,
    mr: &mut MultiRate,
    list: &[u32],
    l: usize,
    t: f64,
    violated: &mut Vec<u32>,
) {
    // The strain increment from each node's displacement since its last
    // evaluation (kicks may have moved a node by more than its drift: the
    // response to impulses from faster partners).
    let mut nodes = std::mem::take(&mut mr.due);
    mr.nodes.due_into(l, &mut nodes);
    {
        let x = &s.model.nodes.x;
        let v = &s.model.nodes.v;
        let ve = DisjointSlice::new(&mut mr.v_eff);
        let xe = DisjointSlice::new(&mut mr.x_eval);
        let te = DisjointSlice::new(&mut mr.node_t_eval);
        nodes.par_chunks(CHUNK).for_each(|c| {
            for &n in c {
                let n = n as usize;
                // SAFETY: the node list has no repeats.
                let (ve, xe, te) = unsafe { (ve.get(n), xe.get(n), te.get(n)) };
                let dt = t - *te;
                *ve = if dt > 0.0 {
                    [0, 1, 2].map(|d| (x[n][d] - xe[d]) / dt)
                } else {
                    v[n]
                };
                *xe = x[n];
                *te = t;
            }
        });
    }
    mr.due = nodes;
    let t_eval = &mr.elem_t_eval;
    let es = element_stage_list(&mut s.model, list, &|e| t - t_eval[e], Some(&mr.v_eff));
    s.energy.internal += es.internal_work;
    s.energy.viscous += es.viscous_work;
    s.eroded += es.eroded;
    let e = &s.model.elems;
    let lim = (LEVEL_SLACK * mr.safety).min(HARD_LIMIT);
    violated.clear();
    for &el in list {
        let el = el as usize;
        mr.elem_t_eval[el] = t;
        let l = mr.elem_level[el] as usize;
        mr.stats.element_updates_by_level[l] += 1;
        if mr.level_dt(l) > lim * e.dt_stable[el] {
            violated.push(el as u32);
        }
    }
    mr.stats.element_updates += list.len() as u64;
}

/// Move the elements of `violated` (just evaluated, so due now) to the level
/// their stable step allows, with their nodes and pairs; halves the base
/// step (all levels one up) as often as the finest needs. Returns how many
/// times the base step was halved.
fn demote(s: &Solver, mr: &mut MultiRate, violated: &[u32]) -> u32 {
    let m = &s.model;
    let imp = &m.impactor;
    let mut splits = 0;
    // The impactor's elements share one level.
    let mut work: Vec<usize> = Vec::new();
    for &e in violated {
        let e = e as usize;
        if m.elems.body[e] == Body::Impactor {
            work.extend(imp.first_elem..imp.first_elem + imp.n_elems);
        } else {
            work.push(e);
        }
    }
    work.sort_unstable();
    work.dedup();
    let want_of = |mr: &MultiRate, e: usize| -> i64 {
        let d = m.elems.dt_stable[e];
        if !d.is_finite() {
            return mr.elem_level[e] as i64;
        }
        (mr.safety * d / mr.dt0).log2().floor() as i64
    };
    let mut finest = i64::MAX;
    for &e in &work {
        finest = finest.min(want_of(mr, e));
    }
    while finest < 0 && mr.top + 1 < MAX_LEVELS {
        mr.split_base();
        splits += 1;
        finest += 1;
    }
    let target = |mr: &MultiRate, e: usize| -> u8 {
        let w = want_of(mr, e).max(0);
        (w as u8).min(mr.elem_level[e])
    };
    let imp_level = if work.iter().any(|&e| m.elems.body[e] == Body::Impactor) {
        work.iter()
            .filter(|&&e| m.elems.body[e] == Body::Impactor)
            .map(|&e| target(mr, e))
            .min()
    } else {
        None
    };
    for &e in &work {
        let to = match (m.elems.body[e], imp_level) {
            (Body::Impactor, Some(l)) => l,
            _ => target(mr, e),
        };
        let from = mr.elem_level[e];
        if to >= from {
            continue;
        }
        mr.elem_level[e] = to;
        mr.elems.relocate(e, from as usize, to as usize);
        for &n in &m.elems.nodes[e] {
            let n = n as usize;
            let nf = mr.node_level[n];
            if to < nf {
                mr.node_level[n] = to;
                mr.nodes.relocate(n, nf as usize, to as usize);
            }
        }
        let c = &s.contact;
        for &entry in &c.elem_pairs[e] {
            let pi = (entry / 8) as usize;
            let pf = mr.pair_level[pi];
            if to < pf {
                mr.pair_level[pi] = to;
                mr.pairs.relocate(pi, pf as usize, to as usize);
            }
        }
    }
    splits
}

/// Evaluate the pairs of levels `0..=l` at substep `k` (time `t`) and
/// scatter their impulses.
fn evaluate_pairs(s: &mut Solver, mr: &mut MultiRate, l: usize, k: u64, t: f64) {
    let mut list = std::mem::take(&mut mr.due);
    mr.pairs.due_into(l, &mut list);
    let list = &list[..];
    let mut lag = [0.0; MAX_LEVELS];
    for (l, g) in lag.iter_mut().enumerate() {
        let p = 1u64 << l;
        let next = k.div_ceil(p) * p;
        *g = -((next - k) as f64) * mr.dt0;
    }
    mr.scratch.clear();
    mr.scratch
        .extend(list.iter().map(|&p| t - mr.pair_t_eval[p as usize]));
    let view = LaggedNodes {
        x: &s.model.nodes.x,
        v: &s.model.nodes.v,
        level: &mr.node_level,
        lag,
        impulse: &mr.impulse,
        moment: &mr.impulse_moment,
        inertia: &s.model.nodes.inertia,
        t_rel: t - mr.t_start,
        rigid_from: rigid_from(&s.model),
        constraints: &s.model.constraints,
        constraint_start: &s.model.constraint_start,
    };
    let t_eval = &mr.pair_t_eval;
    let cs = contact_stage_list(
        &s.model,
        &mut s.contact,
        &view,
        list,
        &|p| t - t_eval[p],
        &mut mr.pair_elastic,
    );
    s.energy.friction_dissipated += cs.friction;
    s.contact_points = cs.active_points;
    mr.scatter_impulses(s, list, l, t - mr.t_start);
    for &p in list {
        mr.pair_t_eval[p as usize] = t;
    }
    mr.stats.pair_updates += list.len() as u64;
    mr.due = list.to_vec();
}

fn rebuild_contact(s: &mut Solver, mr: &mut MultiRate, t: f64) {
    let t0 = Instant::now();
    // How far behind its stored (next-due) position each node is read now.
    let k = ((t - mr.t_start) / mr.dt0).round() as u64;
    let mut lag = [0.0; MAX_LEVELS];
    for (l, g) in lag.iter_mut().enumerate() {
        let p = 1u64 << l;
        *g = (k.div_ceil(p) * p - k) as f64 * mr.dt0;
    }
    let mut behind = std::mem::take(&mut s.contact.behind);
    behind.resize(s.model.n_nodes(), 0.0);
    {
        let (v, lv) = (&s.model.nodes.v, &mr.node_level);
        behind.par_iter_mut().enumerate().for_each(|(n, b)| {
            *b = lag[lv[n] as usize] * crate::tet_geometry::norm(v[n]);
        });
    }
    s.contact.behind = behind;
    s.contact.refresh(&s.model, mr.dt0);
    mr.follow_rebuild(s, t);
    s.timers.broad_phase += t0.elapsed();
}

/// Advance one cycle. On return every node is at `s.time`, every element
/// and pair evaluated there, and the energies are those of that time.
pub fn step_cycle(s: &mut Solver, mr: &mut MultiRate) -> Result<(), BlowUp> {
    let mut n = 1u64 << mr.top;
    let mut rebuild = false;
    let mut k = 0u64;
    let mut due = Vec::new();
    let mut violated = Vec::new();
    loop {
        let l = due_level(k, mr.top);
        let t0 = Instant::now();
        let ks = kick_drift(s, mr, l, mr.t_start + k as f64 * mr.dt0);
        s.timers.nodes += t0.elapsed();
        s.energy.gravity_work += ks.gravity;
        s.energy.contact += ks.contact;
        s.energy.dashpot_dissipated += ks.dashpot;
        rebuild |= ks.rebuild;
        mr.stats.substeps += 1;
        if ks.bad != usize::MAX {
            s.time = mr.t_start + k as f64 * mr.dt0;
            let e0 = s.model.node_elem_start[ks.bad] as usize;
            let e = (s.model.node_elem_entries[e0] / 4) as usize;
            return Err(s.blow_up(e, format!("velocity of node {} is not finite", ks.bad)));
        }
        k += 1;
        if k == n {
            break;
        }
        let l1 = due_level(k, mr.top);
        let t1 = mr.t_start + k as f64 * mr.dt0;
        let t0 = Instant::now();
        mr.elems.due_into(l1, &mut due);
        evaluate_elements(s, mr, &due, l1, t1, &mut violated);
        if !violated.is_empty() {
            let splits = demote(s, mr, &violated);
            mr.stats.demotions += violated.len() as u64;
            k <<= splits;
            n <<= splits;
        }
        s.timers.elements += t0.elapsed();
        if rebuild {
            rebuild_contact(s, mr, t1);
            rebuild = false;
        }
        let t0 = Instant::now();
        let l1 = due_level(k, mr.top);
        evaluate_pairs(s, mr, l1, k, t1);
        s.timers.contact += t0.elapsed();
    }
    sync(s, mr, k, rebuild, &mut due)
}

/// The end of a cycle (substep `k`, every node due): evaluate every element
/// and pair, relevel and complete the energies.
fn sync(
    s: &mut Solver,
    mr: &mut MultiRate,
    k: u64,
    rebuild: bool,
    due: &mut Vec<u32>,
) -> Result<(), BlowUp> {
    let ts = mr.t_start + k as f64 * mr.dt0;
    let t0 = Instant::now();
    mr.elems.due_into(MAX_LEVELS, due);
    let mut violated = Vec::new();
    evaluate_elements(s, mr, due, MAX_LEVELS, ts, &mut violated);
    s.timers.elements += t0.elapsed();
    let dt_used = mr.dt0;
    s.time = ts;
    mr.relevel(s);
    if rebuild || s.contact.needs_rebuild(&s.model) {
        rebuild_contact(s, mr, ts);
    }
    let t0 = Instant::now();
    // Every pair at ts (all nodes are there: no lag).
    let np = s.contact.pairs.len() as u32;
    let all: Vec<u32> = (0..np).collect();
    mr.scratch.clear();
    mr.scratch.extend(mr.pair_t_eval.iter().map(|&t| ts - t));
    // (Every node has just been kicked... not yet: impulses since the last
    // kicks are in the view as for any evaluation.)
    let view = LaggedNodes {
        x: &s.model.nodes.x,
        v: &s.model.nodes.v,
        level: &mr.node_level,
        lag: [0.0; MAX_LEVELS],
        impulse: &mr.impulse,
        moment: &mr.impulse_moment,
        inertia: &s.model.nodes.inertia,
        t_rel: ts - mr.t_start,
        rigid_from: rigid_from(&s.model),
        constraints: &s.model.constraints,
        constraint_start: &s.model.constraint_start,
    };
    let t_eval = &mr.pair_t_eval;
    let cs = contact_stage_list(
        &s.model,
        &mut s.contact,
        &view,
        &all,
        &|p| ts - t_eval[p],
        &mut mr.pair_elastic,
    );
    s.energy.friction_dissipated += cs.friction;
    s.energy.contact_stored = cs.elastic;
    s.contact_points = cs.active_points;
    mr.stats.pair_updates += np as u64;
    s.timers.contact += t0.elapsed();
    let t0 = Instant::now();
    gather_forces(s);
    let hs = &mut s.model.nodes.half_step;
    hs.resize(mr.node_dt_prev.len(), 0.0);
    for (h, d) in hs.iter_mut().zip(&mr.node_dt_prev) {
        *h = 0.5 * d;
    }
    s.energy.kinetic = kinetic_energy(s);
    s.timers.gather += t0.elapsed();
    let t0 = Instant::now();
    // Moments about the new cycle start.
    let shift = ts - mr.t_start;
    for (mo, j) in mr.impulse_moment.iter_mut().zip(&mr.impulse) {
        for d in 0..3 {
            mo[d] -= j[d] * shift;
        }
    }
    mr.scatter_impulses(s, &all, MAX_LEVELS, 0.0);
    for t in &mut mr.pair_t_eval {
        *t = ts;
    }
    s.timers.contact += t0.elapsed();
    mr.t_start = ts;
    mr.stats.cycles += 1;
    s.step += 1;
    s.dt_prev = dt_used;
    s.dt = mr.dt0;
    s.limiting = stable_step(&s.model);
    if !s.limiting.dt.is_finite() || s.limiting.dt <= 0.0 {
        let e = s.limiting.element.min(s.model.n_elems().saturating_sub(1));
        return Err(s.blow_up(e, format!("stable time step is {}", s.limiting.dt)));
    }
    Ok(())
}

/// Total nodal force at a synchronised time (elements, contact, gravity,
/// dashpots) into `nodes.f`, for the kinetic energy and the observers.
fn gather_forces(s: &mut Solver) {
    let mut f = std::mem::take(&mut s.model.nodes.f);
    let m = &s.model;
    let c = &s.contact;
    let g = s.gravity;
    f.par_chunks_mut(CHUNK).enumerate().for_each(|(ci, fc)| {
        for (k, out) in fc.iter_mut().enumerate() {
            let n = ci * CHUNK + k;
            let mass = m.nodes.mass[n];
            let mut acc = [mass * g[0], mass * g[1], mass * g[2]];
            for &e in &m.node_elem_entries
                [m.node_elem_start[n] as usize..m.node_elem_start[n + 1] as usize]
            {
                let (el, a) = ((e / 4) as usize, (e % 4) as usize);
                let fe = m.elems.force[el][a];
                let fcn = c.element_vertex_force(el, a);
                for d in 0..3 {
                    acc[d] += fe[d] + fcn[d];
                }
            }
            *out = acc;
        }
    });
    for dp in &m.dashpots {
        for &n in &dp.nodes {
            let v = m.nodes.v[n as usize];
            let vn = v[0] * dp.n[0] + v[1] * dp.n[1] + v[2] * dp.n[2];
            for d in 0..3 {
                let vt = v[d] - vn * dp.n[d];
                f[n as usize][d] -= dp.area3 * (dp.zp * vn * dp.n[d] + dp.zs * vt);
            }
        }
    }
    s.model.nodes.f = f;
}

/// Kinetic energy at the synchronised time from every node's integer-step
/// velocity (each with its own last drift; see [`Model::velocity_now`]).
fn kinetic_energy(s: &Solver) -> f64 {
    let m = &s.model;
    let parts: Vec<f64> = (0..m.n_nodes())
        .collect::<Vec<_>>()
        .par_chunks(CHUNK)
        .map(|c| {
            c.iter()
                .map(|&n| {
                    let w = m.velocity_now(n);
                    0.5 * m.nodes.mass[n] * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
                })
                .sum::<f64>()
        })
        .collect();
    parts.iter().sum()
}

/// How the elements are spread over the levels now (count per level).
pub fn level_counts(mr: &MultiRate) -> Vec<usize> {
    (0..=mr.top).map(|l| mr.elems.count(l)).collect()
}

/// Is element `e` of the target (for reports)?
pub fn is_target(model: &Model, e: usize) -> bool {
    model.elems.body[e] == Body::Target
}
