//! One cycle of the local time stepping: kick and drift of the due nodes,
//! evaluation of the due elements and pairs, demotion, and the
//! synchronisation at the cycle's end.

use super::lagged_nodes::LaggedNodes;
use super::state::kick_impulse;
use super::{MultiRate, HARD_LIMIT, LEVEL_SLACK, MAX_LEVELS};
use crate::contact::contact_stage_list;
use crate::disjoint::DisjointSlice;
use crate::element_stage::{element_stage_list, stable_step, CHUNK};
use crate::solver::{BlowUp, Solver};
use rayon::prelude::*;
use std::time::Instant;

/// The level due at substep `k` of a cycle of `2^top` substeps.
#[inline]
fn due_level(k: u64, top: usize) -> usize {
    if k == 0 {
        top
    } else {
        (k.trailing_zeros() as usize).min(top)
    }
}

/// Sums returned by a kick-drift pass.
#[derive(Clone, Default)]
struct KickSums {
    gravity: f64,
    contact: f64,
    dashpot: f64,
    bad: usize,
    rebuild: bool,
    /// Nodes now beyond half their search buffer (in node order per chunk):
    /// the broad phase's candidates for its next incremental update.
    moved: Vec<u32>,
}

/// Kick and drift the nodes of levels `0..=l`.
fn kick_drift(s: &mut Solver, mr: &mut MultiRate, l: usize) -> KickSums {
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
            // The sum of `kick_impulse`, in this order (the bead's velocity
            // bitwise as before).
            pz += dt_avg * fz + mr.impulse[n][2] + mr.impulse_adj[n][2] - mr.impulse_adj_prev[n][2];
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
    let held_load = &m.held_load;
    let held_force = |n: usize| held_load.get(n).copied().unwrap_or([0.0; 3]);
    let (dstart, dent, node_level) = (&mr.dashpot_start, &mr.dashpot_entries, &mr.node_level);
    let xs = DisjointSlice::new(&mut nodes.x);
    let vs = DisjointSlice::new(&mut nodes.v);
    let js = DisjointSlice::new(&mut mr.impulse);
    let jf = DisjointSlice::new(&mut mr.impulse_fwd);
    let jp = DisjointSlice::new(&mut mr.impulse_fwd_prev);
    let ja = DisjointSlice::new(&mut mr.impulse_adj);
    let jap = DisjointSlice::new(&mut mr.impulse_adj_prev);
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
                let (x, v, j, jfwd, jprev, dprev, jadj, jadj_prev) = unsafe {
                    (
                        xs.get(n),
                        vs.get(n),
                        js.get(n),
                        jf.get(n),
                        jp.get(n),
                        dtp.get(n),
                        ja.get(n),
                        jap.get(n),
                    )
                };
                // The contact impulse this kick applies
                // (`MultiRate::kick_impulse`).
                let japp = kick_impulse(j, jadj, jadj_prev);
                let dnew = level_dt[node_level[n] as usize];
                let dt_avg = 0.5 * (*dprev + dnew);
                // Contact work over the drift just ended (velocity v): the
                // forward half of the last kick's own-time impulse and all
                // of this one's but its forward half.
                for d in 0..3 {
                    out.contact -= (jprev[d] + japp[d] - jfwd[d]) * v[d];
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
                    // The load held since launch (a released wall's reaction,
                    // the preload's residual).
                    let hw = held_force(n);
                    out.dashpot -= (hw[0] * v[0] + hw[1] * v[1] + hw[2] * v[2]) * *dprev;
                    for d in 0..3 {
                        f[d] += hw[d];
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
                    // Every force on the node, the contact impulses from
                    // faster partners included, acts at its own kicks: it
                    // drifts on a straight path in between (no response to
                    // those impulses before its kick; module docs).
                    for d in 0..3 {
                        v[d] += (dt_avg * f[d] + japp[d]) / mi;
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
                *jadj_prev = *jadj;
                *jadj = [0.0; 3];
                *j = [0.0; 3];
                *dprev = dnew;
                if check_rebuild {
                    let dx = crate::tet_geometry::sub(*x, x_build[n]);
                    if crate::tet_geometry::dot(dx, dx) > half[n] * half[n] {
                        out.rebuild = true;
                        out.moved.push(nu);
                    }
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
        mr.moved.extend_from_slice(&p.moved);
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
    // evaluation.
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
    let mut splits = 0;
    // The elements of a group (the impactor, the outer continuum) share one
    // level: a violation moves the whole group.
    let groups = m.level_groups();
    let group_of = |e: usize| groups.iter().position(|r| r.contains(&e));
    let mut work: Vec<usize> = Vec::new();
    let mut hit = vec![false; groups.len()];
    for &e in violated {
        let e = e as usize;
        match group_of(e) {
            Some(g) => hit[g] = true,
            None => work.push(e),
        }
    }
    for (g, r) in groups.iter().enumerate() {
        if hit[g] {
            work.extend(r.clone());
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
    let group_level: Vec<Option<u8>> = groups
        .iter()
        .enumerate()
        .map(|(g, r)| {
            if hit[g] {
                r.clone().map(|e| target(mr, e)).min()
            } else {
                None
            }
        })
        .collect();
    for &e in &work {
        let to = match group_of(e).and_then(|g| group_level[g]) {
            Some(l) => l,
            None => target(mr, e),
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
    // A pair with no live slot (a free slot of the candidate list, or one
    // that cannot touch before the next broad-phase update) has zero forces
    // (`contact::penalty` clears them with the mask): nothing to evaluate
    // or scatter.
    let due = list.len();
    let live = &s.contact.live;
    list.retain(|&p| live[p as usize] != 0);
    mr.stats.idle_pairs_skipped += (due - list.len()) as u64;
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
    let view = LaggedNodes::new(&s.model, &mr.node_level, lag);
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
    s.energy.debris_dissipated += cs.plastic;
    s.contact_points = cs.active_points;
    mr.scatter_impulses(s, list, l);
    for &p in list {
        mr.pair_t_eval[p as usize] = t;
        mr.stats.pair_updates_by_level[mr.pair_level[p as usize] as usize] += 1;
    }
    mr.stats.pair_updates += list.len() as u64;
    mr.due = list.to_vec();
}

fn rebuild_contact(s: &mut Solver, mr: &mut MultiRate, t: f64, full_scan: bool) {
    let t0 = Instant::now();
    // How far behind its stored (next-due) position each node is read now.
    let k = ((t - mr.t_start) / mr.dt0).round() as u64;
    let mut lag = [0.0; MAX_LEVELS];
    for (l, g) in lag.iter_mut().enumerate() {
        let p = 1u64 << l;
        *g = (k.div_ceil(p) * p - k) as f64 * mr.dt0;
    }
    // The broad phase reads each node's lag (`lag[level] |v|`) for the
    // elements it boxes only, and looks for dirty elements among the nodes
    // the kicks found beyond their buffers since its last update (positions
    // change in the kicks only), unless `full_scan`.
    let moved = std::mem::take(&mut mr.moved);
    let candidates = (!full_scan).then_some(&moved[..]);
    s.contact
        .refresh_lagged(&s.model, mr.dt0, Some((&lag, &mr.node_level)), candidates);
    mr.moved = moved;
    mr.moved.clear();
    s.contact.mark_against_impactor(&mut s.model);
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
        let ks = kick_drift(s, mr, l);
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
            rebuild_contact(s, mr, t1, false);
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
    if rebuild {
        rebuild_contact(s, mr, ts, false);
    } else if s.contact.needs_rebuild(&s.model) {
        // Not found by the kicks (a safety net): scan every element.
        rebuild_contact(s, mr, ts, true);
    }
    let t0 = Instant::now();
    // Every live pair at ts (all nodes are there: no lag); as in
    // `evaluate_pairs`, a pair with no live slot has zero forces.
    let np = s.contact.pairs.len() as u32;
    let live = &s.contact.live;
    let all: Vec<u32> = (0..np).filter(|&p| live[p as usize] != 0).collect();
    mr.stats.idle_pairs_skipped += (np as usize - all.len()) as u64;
    mr.scratch.clear();
    mr.scratch
        .extend(all.iter().map(|&p| ts - mr.pair_t_eval[p as usize]));
    // No node is behind (k is a multiple of every level's step).
    let view = LaggedNodes::new(&s.model, &mr.node_level, [0.0; MAX_LEVELS]);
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
    s.energy.debris_dissipated += cs.plastic;
    s.energy.contact_stored = cs.elastic;
    s.contact_points = cs.active_points;
    mr.stats.pair_updates += all.len() as u64;
    for &p in &all {
        mr.stats.pair_updates_by_level[mr.pair_level[p as usize] as usize] += 1;
    }
    s.timers.contact += t0.elapsed();
    let t0 = Instant::now();
    gather_forces(s);
    let hs = &mut s.model.nodes.half_step;
    hs.resize(mr.node_dt_prev.len(), 0.0);
    for (h, d) in hs.iter_mut().zip(&mr.node_dt_prev) {
        *h = 0.5 * d;
    }
    // Kinetic energy at the synchronised time, each node with its own
    // last drift.
    let nd = &s.model.nodes;
    s.energy.kinetic = s.model.kinetic_energy(&|n| nd.half_step[n]);
    s.timers.gather += t0.elapsed();
    let t0 = Instant::now();
    mr.scatter_impulses(s, &all, MAX_LEVELS);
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
            let hw = m.held_force(n);
            let mut acc = [
                mass * g[0] + hw[0],
                mass * g[1] + hw[1],
                mass * g[2] + hw[2],
            ];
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
