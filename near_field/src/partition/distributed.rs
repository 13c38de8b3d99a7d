//! The global step on several ranks: each rank kicks and drifts the nodes
//! it owns, evaluates the elements it needs and the pairs it owns, and
//! exchanges the halo ([`super::exchange`]); the trajectory is the single
//! process's bit for bit, whatever the rank count.
//!
//! Every rank holds the whole model (replicated arrays, as built by every
//! rank from the same config) and updates its share of it; the rest goes
//! stale until [`super::state_sync::synchronise`] brings it up to date. A
//! step, in the single process's order ([`crate::solver::Solver::step`]):
//!
//! 1. the rigid bead's velocity from the sum of its nodes' forces, on the
//!    rank owning the bead (indivisible), sent to all;
//! 2. kick and drift of the owned nodes ([`crate::solver::NodeStep`]);
//!    ghost nodes received;
//! 3. the element stage on the evaluated elements;
//! 4. the broad phase, when any rank's node has moved half its buffer: the
//!    whole state synchronised, the same update on every rank, the halo
//!    plan rebuilt on the new pairs (the element partition stays);
//! 5. the contact stage on every pair whose first element is owned (the
//!    pairs without live slots too, as the single process evaluates them);
//!    owned pair sides sent where they load nodes;
//! 6. the gather of the owned nodes' forces ([`crate::solver::gather_node`]),
//!    dashpots on owned nodes;
//! 7. the next step: the smallest stable step over all ranks (exact).
//!
//! Energies are each rank's share summed in fixed point ([`FixedSum`]), the shares
//! merged exactly ([`Ranks::all_fixed_sum`]) and rounded once, as the single
//! process rounds its own fixed-point sums: the same bits whatever the rank count.
//! Counts are integers.
//!
//! For the free run only (no relaxation damping, bead not held): the
//! gravity preload is done before, identically on every rank.

use super::exchange::{exchange_nodes, exchange_pair_forces};
use super::halo::HaloPlan;
use super::sfc_cuts::Partition;
use super::state_sync::synchronise;
use crate::config::ImpactorModel;
use crate::contact::{contact_stage_list, CurrentNodes};
use crate::element_stage::element_stage_list;
use crate::solver::{boundary_loads, gather_node, BlowUp, NodeStep, Solver};
use ranks::{FixedSum, RankError, Ranks};
use std::time::Instant;

/// Why a distributed step stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StepError {
    /// An exchange failed (a peer stopped, plans disagree).
    #[error(transparent)]
    Rank(#[from] RankError),
    /// The model blew up (on some rank; every rank reports it).
    #[error("{0}")]
    BlowUp(BlowUp),
}

/// Wall time of each stage of the distributed step on this rank, s.
#[derive(Clone, Copy, Debug, Default)]
pub struct DistributedTimers {
    /// Kick and drift of the owned nodes.
    pub nodes: f64,
    /// Element stage on the evaluated elements.
    pub elements: f64,
    /// Broad-phase updates: the synchronisation, the update, the new plan.
    pub broad_phase: f64,
    /// Of which the new plans.
    pub replan: f64,
    /// Contact stage on the owned pairs.
    pub contact: f64,
    /// Gather of the owned nodes' forces.
    pub gather: f64,
    /// The halo exchanges and the small gathers (waiting for peers included).
    pub exchange: f64,
    /// Broad-phase updates done.
    pub refreshes: u64,
}

/// One rank's share of a distributed global step.
#[derive(Clone, Debug)]
pub struct Distributed {
    /// Which rank owns which element (fixed for the run).
    pub partition: Partition,
    /// Ghosts and exchange lists for the current pairs.
    pub plan: HaloPlan,
    /// Pairs whose first element this rank owns, live or not (sorted).
    pub pairs: Vec<u32>,
    /// Per node: owned by this rank.
    owned: Vec<bool>,
    /// Stage timers.
    pub timers: DistributedTimers,
    /// Per pair, the stored energy of its last evaluation (the contact
    /// stage's output; kept to be reused, not read).
    pair_elastic: Vec<f64>,
}

impl Distributed {
    /// The share of rank `rank` under `partition` of solver `s`'s model.
    /// Every rank must call this with the same solver state.
    pub fn new(rank: usize, partition: Partition, s: &Solver) -> Distributed {
        let mut d = Distributed {
            partition,
            plan: HaloPlan {
                ranks: Vec::new(),
                node_owner: Vec::new(),
                pair_owner: Vec::new(),
            },
            pairs: Vec::new(),
            owned: Vec::new(),
            timers: DistributedTimers::default(),
            pair_elastic: Vec::new(),
        };
        d.replan(rank, s);
        d
    }

    fn replan(&mut self, rank: usize, s: &Solver) {
        let m = &s.model;
        let live: Vec<bool> = s.contact.live.iter().map(|&l| l != 0).collect();
        self.plan = HaloPlan::build(
            &self.partition,
            &m.elems.nodes,
            m.n_nodes(),
            &s.contact.pairs,
            &live,
        );
        self.pairs = s
            .contact
            .pairs
            .iter()
            .enumerate()
            .filter(|(_, &(a, _))| self.partition.owner[a as usize] as usize == rank)
            .map(|(p, _)| p as u32)
            .collect();
        self.owned = self
            .plan
            .node_owner
            .iter()
            .map(|&o| o as usize == rank)
            .collect();
    }

    /// Advance `s` by one global step, this rank's share of it.
    pub fn step(&mut self, ranks: &mut dyn Ranks, s: &mut Solver) -> Result<(), StepError> {
        assert!(
            s.damping == 0.0 && !s.impactor_frozen && s.local.is_none(),
            "the distributed step is the free run's global step"
        );
        let me = ranks.rank();
        let dt = s.dt;
        let dt_avg = if s.step == 0 {
            0.5 * dt
        } else {
            0.5 * (s.dt_prev + dt)
        };
        let g = s.gravity;
        let imp = s.model.impactor.clone();
        let rigid = imp.model == ImpactorModel::Rigid;
        let mut clock = Instant::now();
        let mut lap = || {
            let t = clock.elapsed().as_secs_f64();
            clock = Instant::now();
            t
        };
        // 1. The bead's velocity, from its owner.
        if rigid && imp.n_nodes > 0 {
            let owner = self.plan.node_owner[imp.first_node] as usize;
            let mine = if owner == me {
                let fz: f64 = s.model.nodes.f[imp.first_node..imp.first_node + imp.n_nodes]
                    .iter()
                    .map(|f| f[2])
                    .sum();
                s.impactor_vz + dt_avg * fz / imp.mass
            } else {
                f64::NAN
            };
            s.impactor_vz = ranks.all_gather(&[mine])?[owner][0];
        }
        // 2. Owned nodes.
        let rp = &self.plan.ranks[me];
        let bad = {
            let m = &mut s.model;
            let nodes = &mut m.nodes;
            let ns = NodeStep {
                f: &nodes.f,
                inertia: &nodes.inertia,
                mass: &nodes.mass,
                cons: &m.constraints,
                cstart: &m.constraint_start,
                first_imp: imp.first_node,
                frozen: false,
                rigid,
                vz: s.impactor_vz,
                alpha: 0.0,
                dt,
                dt_avg,
                g,
            };
            let mut gw = FixedSum::new();
            let mut bad = usize::MAX;
            for &n in &rp.owned_nodes {
                let n = n as usize;
                if !ns.advance(n, &mut nodes.v[n], &mut nodes.x[n], &mut gw) && bad == usize::MAX {
                    bad = n;
                }
            }
            s.energy.gravity_work += ranks.all_fixed_sum(&gw)?.value();
            bad
        };
        let bad = ranks.all_min(bad as f64)?;
        if bad < usize::MAX as f64 {
            let n = bad as usize;
            let e = (s.model.node_elem_entries[s.model.node_elem_start[n] as usize] / 4) as usize;
            return Err(StepError::BlowUp(
                s.blow_up(e, format!("velocity of node {n} is not finite")),
            ));
        }
        self.timers.nodes += lap();
        exchange_nodes(ranks, rp, &mut s.model.nodes.x, &mut s.model.nodes.v)?;
        self.timers.exchange += lap();
        s.dt_prev = dt;
        // 3. Elements.
        let es = element_stage_list(&mut s.model, &rp.evaluated, &|_| dt, None);
        s.energy.internal += ranks.all_fixed_sum(&es.internal_exact)?.value();
        s.energy.viscous += ranks.all_fixed_sum(&es.viscous_exact)?.value();
        s.eroded += ranks
            .all_gather(&[es.eroded as f64])?
            .iter()
            .map(|v| v[0] as usize)
            .sum::<usize>();
        self.timers.elements += lap();
        // 4. Broad phase.
        let moved = {
            let c = &s.contact;
            let x = &s.model.nodes.x;
            c.x_build.len() != x.len()
                || rp.owned_nodes.iter().any(|&n| {
                    let n = n as usize;
                    let d = crate::tet_geometry::sub(x[n], c.x_build[n]);
                    crate::tet_geometry::dot(d, d) > c.half_buffer[n] * c.half_buffer[n]
                })
        };
        if ranks.all_any(moved)? {
            synchronise(ranks, &self.plan, &mut s.model)?;
            s.contact.refresh(&s.model, s.dt.max(dt));
            s.contact.mark_against_impactor(&mut s.model);
            let t = Instant::now();
            self.replan(me, s);
            self.timers.replan += t.elapsed().as_secs_f64();
            self.timers.refreshes += 1;
        }
        self.timers.broad_phase += lap();
        let rp = &self.plan.ranks[me];
        // 5. Contact.
        let cs = {
            let view = CurrentNodes {
                x: &s.model.nodes.x,
                v: &s.model.nodes.v,
            };
            self.pair_elastic.resize(s.contact.pairs.len(), 0.0);
            contact_stage_list(
                &s.model,
                &mut s.contact,
                &view,
                &self.pairs,
                &|_| dt,
                &mut self.pair_elastic,
            )
        };
        s.energy.contact_stored = ranks.all_fixed_sum(&cs.exact[0])?.value();
        s.energy.friction_dissipated += ranks.all_fixed_sum(&cs.exact[1])?.value();
        s.energy.debris_dissipated += ranks.all_fixed_sum(&cs.exact[2])?.value();
        s.contact_points = ranks
            .all_gather(&[cs.active_points as f64])?
            .iter()
            .map(|v| v[0] as usize)
            .sum();
        self.timers.contact += lap();
        exchange_pair_forces(ranks, rp, &mut s.contact.forces)?;
        self.timers.exchange += lap();
        // 6. Gather on the owned nodes.
        let nn = s.model.n_nodes();
        let first = s.contact_force.len() != nn;
        if first {
            s.contact_force = vec![[0.0; 3]; nn];
        }
        let mut work = FixedSum::new();
        let mut wd = FixedSum::new();
        {
            let mut f = std::mem::take(&mut s.model.nodes.f);
            let m = &s.model;
            for &n in &rp.owned_nodes {
                let n = n as usize;
                f[n] = gather_node(
                    m,
                    &s.contact,
                    n,
                    g,
                    false,
                    s.dt_prev,
                    &mut s.contact_force[n],
                    &mut work,
                );
            }
            let owned = &self.owned;
            boundary_loads(m, &|n| owned[n], s.dt_prev, &mut f, &mut wd);
            s.model.nodes.f = f;
        }
        let work = ranks.all_fixed_sum(&work)?.value();
        if !first {
            s.energy.contact -= work;
        }
        s.energy.dashpot_dissipated += ranks.all_fixed_sum(&wd)?.value();
        // 7. Time and the next step.
        s.time += dt;
        s.step += 1;
        s.model.nodes.half_step_all = 0.5 * dt;
        let h = 0.5 * s.dt_prev;
        let mut ke = FixedSum::new();
        for &n in &rp.owned_nodes {
            ke.add(s.model.node_kinetic_energy(n as usize, h));
        }
        s.energy.kinetic = ranks.all_fixed_sum(&ke)?.value();
        let (mut dmin, mut emin) = (f64::INFINITY, usize::MAX);
        for &e in &rp.evaluated {
            let d = s.model.elems.dt_stable[e as usize];
            if (d, e as usize) < (dmin, emin) {
                (dmin, emin) = (d, e as usize);
            }
        }
        let all = ranks.all_gather(&[dmin, emin as f64])?;
        let (dt_all, el) =
            all.iter()
                .map(|v| (v[0], v[1]))
                .fold((f64::INFINITY, f64::MAX), |a, b| {
                    if (b.0, b.1) < a {
                        b
                    } else {
                        a
                    }
                });
        s.limiting.dt = dt_all;
        s.limiting.element = if el < usize::MAX as f64 {
            el as usize
        } else {
            0
        };
        s.dt = (s.safety * s.limiting.dt).min(s.dt_max);
        self.timers.gather += lap();
        if !s.limiting.dt.is_finite() || s.limiting.dt <= 0.0 {
            let e = s.limiting.element.min(s.model.n_elems().saturating_sub(1));
            return Err(StepError::BlowUp(
                s.blow_up(e, format!("stable time step is {}", s.limiting.dt)),
            ));
        }
        Ok(())
    }

    /// Bring every rank's whole model up to date (before observers read it).
    pub fn synchronise(&self, ranks: &mut dyn Ranks, s: &mut Solver) -> Result<(), RankError> {
        synchronise(ranks, &self.plan, &mut s.model)
    }

    /// Bring the listed nodes and elements up to date on every rank.
    pub fn synchronise_subset(
        &self,
        ranks: &mut dyn Ranks,
        s: &mut Solver,
        nodes: &[u32],
        elems: &[u32],
    ) -> Result<(), RankError> {
        super::state_sync::synchronise_subset(
            ranks,
            &self.plan,
            &self.partition.owner,
            &mut s.model,
            nodes,
            elems,
        )
    }
}
