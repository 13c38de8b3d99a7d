//! The state of the local time stepping: levels, per-item times and
//! impulses, and how levels are assigned, graded and kept up with the broad
//! phase.

use super::LevelLists;
use crate::element_stage::stable_step;
use crate::model::Model;
use crate::solver::Solver;
use rayon::prelude::*;

/// Most levels (so `2^15` is the largest ratio of steps).
pub const MAX_LEVELS: usize = 16;

/// A level's step may grow to this multiple of `safety * dt_e` inside a
/// cycle before the cycle is cut short (levels are assigned with a factor up
/// to 2 of margin, so this lets most elements finish their cycle).
pub const LEVEL_SLACK: f64 = 1.5;

/// Grade the levels across touching contact pairs (see `relevel`).
pub const GRADE_CONTACT: bool = true;

/// Grade across every candidate contact pair, not only those touching.
///
/// The candidates are what the broad phase's search buffers reach, so with
/// this the levels, and therefore the discretization, depend on those
/// buffers (deterministic, and the same for any thread count); how much,
/// measured, is in `docs/local_stepping.md` ("Grading and the search
/// buffers").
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
    /// Contact pair evaluations per pair level (the faster partner's).
    pub pair_updates_by_level: [u64; MAX_LEVELS],
    /// Pairs due within the cycle with no live slot (free slots of the
    /// candidate list, or pairs that cannot touch before the next
    /// broad-phase update), skipped: their forces are zero.
    pub idle_pairs_skipped: u64,
}

/// State of the local time stepping.
#[derive(Clone, Debug)]
pub struct MultiRate {
    /// Highest level allowed (`time.max_level`).
    pub max_level: usize,
    /// Hold eroded elements at the base step (`time.eroded_base_step`).
    pub eroded_base_step: bool,
    /// Levels only ever drop (`time.levels_never_climb`).
    pub levels_never_climb: bool,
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
    /// The part of the impulse from evaluations at the node's own due time
    /// that belongs to the drift after it (the node's own half step, with
    /// `impulse_adj`), N s.
    pub impulse_fwd: Vec<[f64; 3]>,
    /// `impulse_fwd` of the node's last kick, N s (for the contact work).
    pub impulse_fwd_prev: Vec<[f64; 3]>,
    /// Forward-half adjustment gathered at the node's own due time, N s:
    /// per pair evaluated then, `(d_node / 2 - w_fwd) f`, so that the node
    /// carries every force's impulse forward over its own half step
    /// `d_node / 2` (as its element and gravity do), not the pair's.
    pub impulse_adj: Vec<[f64; 3]>,
    /// `impulse_adj` of the node's last kick, taken back at its next kick
    /// (the pair's later evaluations cover that time themselves), N s.
    pub impulse_adj_prev: Vec<[f64; 3]>,
    /// Scratch: per listed pair, the time since its previous evaluation, s.
    pub(super) scratch: Vec<f64>,
    /// Scratch of [`MultiRate::relevel`]: the previous element levels (kept
    /// so that a relevel allocates nothing once the sizes have settled).
    level_scratch: Vec<u8>,
    /// Scratch of [`MultiRate::relevel`]: the element pairs graded across.
    touching_scratch: Vec<(usize, usize)>,
    /// Position of each node at its last evaluation, m.
    pub x_eval: Vec<[f64; 3]>,
    /// Time of each node's last evaluation, s.
    pub node_t_eval: Vec<f64>,
    /// Mean velocity of each node since its previous evaluation, m/s
    /// (what the element stage reads).
    pub v_eff: Vec<[f64; 3]>,
    /// Scratch: the items due at a substep.
    pub(super) due: Vec<u32>,
    /// Nodes the kicks found beyond half their search buffer since the last
    /// broad-phase update (the candidates of the next one).
    pub(super) moved: Vec<u32>,
    /// Pairs of target elements that share a vertex in the initial heap.
    pub vertex_neighbours: Vec<(u32, u32)>,
    /// Per node, its dashpots (CSR start).
    pub dashpot_start: Vec<u32>,
    /// CSR entries: dashpot indices.
    pub dashpot_entries: Vec<u32>,
    /// Counters.
    pub stats: MultiRateStats,
}

/// Every element of each group (elements that share nodes: the impactor,
/// the heap's outer continuum) at the group's finest level.
/// Returns whether a level changed.
fn share_levels(groups: &[std::ops::Range<usize>], level: &mut [u8]) -> bool {
    let mut changed = false;
    for r in groups {
        if let Some(l) = level[r.clone()].iter().copied().min() {
            let g = &mut level[r.clone()];
            changed |= g.iter().any(|&x| x != l);
            g.fill(l);
        }
    }
    changed
}

/// Pairs of target elements that share a vertex in the reference
/// configuration (in the discrete target each tet has its own nodes; shared
/// vertices are found by their positions), sorted; pairs within the far
/// region are left out (its elements share one level).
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
    let far = m.outer_continuum();
    let mut out = Vec::new();
    for list in at.values() {
        for (k, &a) in list.iter().enumerate() {
            for &b in &list[k + 1..] {
                // Far-region elements share one level anyway.
                let both_far = far.contains(&(a as usize)) && far.contains(&(b as usize));
                if a != b && !both_far {
                    out.push((a.min(b), a.max(b)));
                }
            }
        }
    }
    out.sort_unstable();
    out.dedup();
    out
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
            eroded_base_step: false,
            levels_never_climb: false,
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
            impulse_fwd_prev: vec![[0.0; 3]; nn],
            impulse_adj: vec![[0.0; 3]; nn],
            impulse_adj_prev: vec![[0.0; 3]; nn],
            scratch: Vec::new(),
            level_scratch: Vec::new(),
            touching_scratch: Vec::new(),
            due: Vec::new(),
            moved: Vec::new(),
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
        mr.scatter_impulses(solver, &all, MAX_LEVELS);
        mr
    }

    /// What node `n`'s momentum `m v` lacks of the exactly conserved total,
    /// N s: the contact impulse it has gathered since its last kick, less
    /// the forward-half adjustment its last kick lent it (taken back at its
    /// next kick; the adjustment gathered for that kick is lent anew then).
    /// `sum m v + momentum_offset` over the nodes is conserved to round-off.
    pub fn momentum_offset(&self, n: usize) -> [f64; 3] {
        let (j, ap) = (self.impulse[n], self.impulse_adj_prev[n]);
        [0, 1, 2].map(|d| j[d] - ap[d])
    }

    /// Step of level `l`, s.
    #[inline]
    pub fn level_dt(&self, l: usize) -> f64 {
        self.dt0 * (1u64 << l) as f64
    }

    /// Halve the base step within a cycle: every level goes one up, so every
    /// item keeps its step and its place on the time grid.
    pub(super) fn split_base(&mut self) {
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
    pub(super) fn relevel(&mut self, solver: &Solver) {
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
        let eroded_base = self.eroded_base_step;
        let never_climb = self.levels_never_climb;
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
        let mut levels = std::mem::take(&mut self.level_scratch);
        levels.clear();
        levels.resize(e.dt_stable.len(), 0);
        levels.par_iter_mut().enumerate().for_each(|(i, l)| {
            let d = e.dt_stable[i];
            // An eroded element's step is its nodes' (contact springs of its
            // last modulus, the bead's included, and a kinematic limit:
            // `element_stage`), infinite when they fly free.
            let natural = if !e.active[i] && eroded_base {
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
                if natural > was && never_climb {
                    was.min(top_cap)
                } else if natural > was {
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
        self.level_scratch = old_levels;
        let groups = m.level_groups();
        share_levels(&groups, &mut self.elem_level);
        // Grading across contact: elements pressed against each other differ
        // by one level at most, so a slow element is not hit by a much
        // faster partner (the impactor) for many of its own steps before it
        // can answer (without this the impactor penetrates the target's
        // first layer far deeper than with the global step).
        if GRADE_CONTACT {
            // The heap's vertex neighbours (fixed) and the pairs in contact now
            // (the impactor, new contacts): a set that does not depend on the
            // broad phase's history.
            //
            // Not graded, with lossy debris contacts: pairs of an eroded
            // element. Its nodes are loose debris that fly apart, at the
            // level of its fastest, stiffest node; one landed on the heap
            // stays there and would pull its partners, and through the
            // grading the whole outer continuum, down to that level (what it
            // cost on the default, measured: `docs/local_stepping.md`,
            // "Debris pairs and the grading"). A debris pair still acts at
            // the finer of its two levels; the slower partner's nodes take
            // its impulses at their own kicks.
            let c = &solver.contact;
            // Only with lossy debris contacts (`target.debris_restitution`
            // < 1): elastic debris bounce off where they land, and the
            // grading of before is kept for them bitwise.
            let plastic = m.mat.debris.dissipative();
            let debris = |a: usize, b: usize| plastic && (!e.active[a] || !e.active[b]);
            let mut touching = std::mem::take(&mut self.touching_scratch);
            touching.clear();
            touching.extend(
                c.pairs
                    .iter()
                    .zip(&c.forces)
                    .zip(&c.live)
                    .filter(|((&(a, b), f), &m)| {
                        m != 0
                            && !debris(a as usize, b as usize)
                            && (GRADE_CANDIDATES
                                || f.iter().any(|v| v[0] != 0.0 || v[1] != 0.0 || v[2] != 0.0))
                    })
                    .map(|((&(a, b), _), _)| (a as usize, b as usize)),
            );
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
                // A group lowered to its finest member is graded again.
                changed |= share_levels(&groups, &mut self.elem_level);
                if !changed {
                    break;
                }
            }
            self.touching_scratch = touching;
        }
        // Node level: the finest of its elements (in the discrete target a
        // heap node has one element; the nodes of a group share its level).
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
        self.elems.rebuild(&self.elem_level);
        self.nodes.rebuild(&self.node_level);
        self.relevel_pairs(solver);
    }

    pub(super) fn relevel_pairs(&mut self, solver: &Solver) {
        let el = &self.elem_level;
        self.pair_level.clear();
        self.pair_level.extend(
            solver
                .contact
                .pairs
                .iter()
                .map(|&(a, b)| el[a as usize].min(el[b as usize])),
        );
        self.pairs.rebuild(&self.pair_level);
    }

    /// After a broad-phase update at time `t`: per-pair state follows the
    /// pairs that persist; new pairs count as evaluated one step ago. An
    /// incremental update changed only the slots it lists (O(changes)); a
    /// rebuild from scratch renumbered them all.
    pub(super) fn follow_rebuild(&mut self, solver: &Solver, t: f64) {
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
    /// evaluation: their forward half is their own half step (the
    /// difference from the pair's goes into `impulse_adj`) and is noted for
    /// the contact work.
    pub(super) fn scatter_impulses(&mut self, solver: &Solver, list: &[u32], due: usize) {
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
                    for d in 0..3 {
                        j[d] += w * g[d];
                    }
                    if (self.node_level[n] as usize) <= due {
                        // The node kicks now: its forward half is its own
                        // half step, whatever the pair's.
                        let half = 0.5 * self.level_dt(self.node_level[n] as usize);
                        let jf = &mut self.impulse_fwd[n];
                        let ja = &mut self.impulse_adj[n];
                        for d in 0..3 {
                            jf[d] += half * g[d];
                            ja[d] += (half - w_fwd) * g[d];
                        }
                    }
                }
            }
        }
    }
}

/// The contact impulse a kick applies from a node's gathered impulse `j`,
/// the adjustment `adj` lent at this kick and `adj_prev` lent at the last
/// one (`MultiRate::impulse_adj`), N s.
#[inline]
pub(super) fn kick_impulse(j: &[f64; 3], adj: &[f64; 3], adj_prev: &[f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|d| j[d] + adj[d] - adj_prev[d])
}

/// How the elements are spread over the levels now (count per level).
pub fn level_counts(mr: &MultiRate) -> Vec<usize> {
    (0..=mr.top).map(|l| mr.elems.count(l)).collect()
}
