//! The explicit central-difference integrator as a pipeline of named stages,
//! each taking the state by `&mut` and timed:
//!
//! 1. `nodes`: `v(n+1/2) = v(n-1/2) + dt a(n)` (mass-proportional damping
//!    during relaxation), roller constraints, the rigid impactor, then
//!    `x(n+1) = x(n) + dt v(n+1/2)`; NaN detection.
//! 2. `elements`: stress update and internal forces at `x(n+1)` (first:
//!    contact needs the current shapes and moduli).
//! 3. `broad_phase`: rebuilt only when a node has moved half its buffer.
//! 4. `contact`: penalty and friction forces.
//! 5. `gather`: nodal forces summed in a fixed order (element forces,
//!    contact, gravity, dashpots), so results are bitwise identical for any
//!    thread count; energies at the integer step.
//!
//! The step is `dt = safety * min_e dt_e` from the current tangent stiffness,
//! bulk viscosity and contact penalty of every element (see
//! [`crate::element_stage`]); the limiting element is kept for the stability
//! line.

pub mod multi_rate;

use crate::config::ImpactorModel;
use crate::contact::{contact_stage, ContactState};
use crate::element_stage::{element_stage, stable_step, StableStep, CHUNK};
use crate::energy::EnergyLedger;
use crate::model::{Body, Model};
use ranks::FixedSum;
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// Wall time spent in each stage.
#[derive(Clone, Copy, Debug, Default)]
pub struct StageTimers {
    /// Node update.
    pub nodes: Duration,
    /// Broad phase rebuilds.
    pub broad_phase: Duration,
    /// Element stress and forces.
    pub elements: Duration,
    /// Contact forces.
    pub contact: Duration,
    /// Force gather and energies.
    pub gather: Duration,
}

impl StageTimers {
    /// Total of all stages.
    pub fn total(&self) -> Duration {
        self.nodes + self.broad_phase + self.elements + self.contact + self.gather
    }
}

/// A run that blew up.
#[derive(Debug, Clone, PartialEq)]
pub struct BlowUp {
    /// Step number.
    pub step: u64,
    /// Simulated time, s.
    pub time: f64,
    /// Element involved.
    pub element: usize,
    /// Its centroid, m.
    pub position: [f64; 3],
    /// What happened.
    pub what: String,
}

impl std::fmt::Display for BlowUp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "blow-up at step {} (t = {:.6e} s) in element {} at ({:.4}, {:.4}, {:.4}) m: {}",
            self.step,
            self.time,
            self.element,
            self.position[0],
            self.position[1],
            self.position[2],
            self.what
        )
    }
}

/// The total force on node `n` for the next kick, N: its element and
/// contact loads ([`node_load`]), gravity (unless the impactor is held and
/// `n` is its node) and a released wall's held load. The contact force's
/// work over the last step (trapezoidal, displacement `dt_prev v`) is added
/// to `work`, and `fcon_prev` becomes this evaluation's contact force.
#[inline]
pub(crate) fn gather_node(
    m: &Model,
    c: &ContactState,
    n: usize,
    g: [f64; 3],
    frozen: bool,
    dt_prev: f64,
    fcon_prev: &mut [f64; 3],
    work: &mut FixedSum,
) -> [f64; 3] {
    let (mut acc, con) = node_load(m, c, n);
    let v = m.nodes.v[n];
    for d in 0..3 {
        work.add(0.5 * (con[d] + fcon_prev[d]) * v[d] * dt_prev);
    }
    *fcon_prev = con;
    if !(frozen && n >= m.impactor.first_node) {
        let mass = m.nodes.mass[n];
        for d in 0..3 {
            acc[d] += mass * g[d];
        }
    }
    // A released absorbing wall's static reaction (its work is the
    // boundary's, with the dashpots').
    let hw = m.held_force(n);
    for d in 0..3 {
        acc[d] += hw[d];
    }
    acc
}

/// The boundary's loads on the nodes `mine` accepts: each absorbing
/// dashpot's force (Lysmer: normal and tangential impedances times the
/// node's velocity, over its share of the wall's area) added to `f`, in the
/// dashpots' order, and into `wd` the work over the last step of those
/// forces and of the held loads (a released wall's reaction, the preload's
/// residual).
pub(crate) fn boundary_loads(
    m: &Model,
    mine: &dyn Fn(usize) -> bool,
    dt_prev: f64,
    f: &mut [[f64; 3]],
    wd: &mut FixedSum,
) {
    for (n, hw) in m.held_load.iter().enumerate().filter(|(n, _)| mine(*n)) {
        let v = m.nodes.v[n];
        wd.add(-(hw[0] * v[0] + hw[1] * v[1] + hw[2] * v[2]) * dt_prev);
    }
    for dp in &m.dashpots {
        for n in dp.nodes.iter().map(|&n| n as usize).filter(|&n| mine(n)) {
            let v = m.nodes.v[n];
            let vn = v[0] * dp.n[0] + v[1] * dp.n[1] + v[2] * dp.n[2];
            let mut fd = [0.0; 3];
            for d in 0..3 {
                let vt = v[d] - vn * dp.n[d];
                fd[d] = -dp.area3 * (dp.zp * vn * dp.n[d] + dp.zs * vt);
            }
            for d in 0..3 {
                f[n][d] += fd[d];
            }
            wd.add(-(fd[0] * v[0] + fd[1] * v[1] + fd[2] * v[2]) * dt_prev);
        }
    }
}

/// What the node stage of the global step reads besides a node's own
/// position and velocity.
pub(crate) struct NodeStep<'a> {
    pub(crate) f: &'a [[f64; 3]],
    pub(crate) inertia: &'a [f64],
    pub(crate) mass: &'a [f64],
    pub(crate) cons: &'a [crate::model::Constraint],
    pub(crate) cstart: &'a [u32],
    pub(crate) first_imp: usize,
    pub(crate) frozen: bool,
    pub(crate) rigid: bool,
    pub(crate) vz: f64,
    pub(crate) alpha: f64,
    pub(crate) dt: f64,
    pub(crate) dt_avg: f64,
    pub(crate) g: [f64; 3],
}

impl NodeStep<'_> {
    /// Kick and drift node `n` (`v(n+1/2) = v(n-1/2) + dt a(n)`, the rigid
    /// impactor, `x += dt v`, rollers), adding its gravity work to `gw`;
    /// false when its velocity is not finite.
    #[inline]
    pub(crate) fn advance(
        &self,
        n: usize,
        v: &mut [f64; 3],
        x: &mut [f64; 3],
        gw: &mut FixedSum,
    ) -> bool {
        let (frozen, rigid, first_imp, dt, dt_avg, alpha, g) = (
            self.frozen,
            self.rigid,
            self.first_imp,
            self.dt,
            self.dt_avg,
            self.alpha,
            self.g,
        );
        if n >= first_imp && (frozen || rigid) {
            *v = if frozen {
                [0.0; 3]
            } else {
                [0.0, 0.0, self.vz]
            };
        } else {
            let f = self.f[n];
            let mi = self.inertia[n];
            for d in 0..3 {
                let a = f[d] / mi;
                v[d] = if alpha > 0.0 {
                    ((1.0 - 0.5 * alpha * dt_avg) * v[d] + dt_avg * a)
                        / (1.0 + 0.5 * alpha * dt_avg)
                } else {
                    v[d] + dt_avg * a
                };
            }
        }
        let finite = v[0].is_finite() && v[1].is_finite() && v[2].is_finite();
        let mass = self.mass[n];
        for d in 0..3 {
            x[d] += dt * v[d];
            if !(frozen && n >= first_imp) {
                gw.add(mass * g[d] * dt * v[d]);
            }
        }
        // Roller constraints (after the update: remove the normal components).
        if !(n >= first_imp && rigid) {
            for c in &self.cons[self.cstart[n] as usize..self.cstart[n + 1] as usize] {
                let vn = v[0] * c.n[0] + v[1] * c.n[1] + v[2] * c.n[2];
                for d in 0..3 {
                    v[d] -= vn * c.n[d];
                    x[d] -= dt * vn * c.n[d];
                }
            }
        }
        finite
    }
}

/// The element and contact forces on node `n`, N, summed as the gather
/// does: over the node's element entries in their fixed order
/// ([`Model::node_elem_entries`]), each element's force on the vertex plus
/// its pairs' contact forces there ([`ContactState::element_vertex_force`]);
/// also the contact part alone. A distributed run forms the same sums from
/// its own and its received data ([`crate::partition`]), so it must call
/// this too.
#[inline]
pub fn node_load(m: &Model, c: &ContactState, n: usize) -> ([f64; 3], [f64; 3]) {
    let s = m.node_elem_start[n] as usize;
    let t = m.node_elem_start[n + 1] as usize;
    let mut acc = [0.0; 3];
    let mut con = [0.0; 3];
    for &entry in &m.node_elem_entries[s..t] {
        let e = (entry / 4) as usize;
        let a = (entry % 4) as usize;
        let fe = m.elems.force[e][a];
        let fcn = c.element_vertex_force(e, a);
        for d in 0..3 {
            acc[d] += fe[d] + fcn[d];
            con[d] += fcn[d];
        }
    }
    (acc, con)
}

/// The integrator state around a model.
#[derive(Clone, Debug)]
pub struct Solver {
    /// The model.
    pub model: Model,
    /// Contact state.
    pub contact: ContactState,
    /// Simulated time, s.
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// The step that the next update uses, s.
    pub dt: f64,
    /// The step used by the last update, s.
    pub dt_prev: f64,
    /// Courant safety factor.
    pub safety: f64,
    /// Gravity vector, m/s^2.
    pub gravity: [f64; 3],
    /// Mass-proportional damping rate, 1/s (0 except in relaxation).
    pub damping: f64,
    /// Hold the impactor still (during gravity relaxation).
    pub impactor_frozen: bool,
    /// Rigid impactor's vertical velocity, m/s.
    pub impactor_vz: f64,
    /// Energies.
    pub energy: EnergyLedger,
    /// Stage timers.
    pub timers: StageTimers,
    /// The limiting element of the current step.
    pub limiting: StableStep,
    /// Elements eroded so far.
    pub eroded: usize,
    /// Active contact points at the last step.
    pub contact_points: usize,
    /// Largest step allowed, s (cap on the stable step).
    pub dt_max: f64,
    /// Contact force per node at the last evaluation, N (for the contact work).
    pub contact_force: Vec<[f64; 3]>,
    /// Local time stepping, when switched on ([`Solver::enable_local_stepping`]):
    /// then a step is one cycle of [`crate::multi_rate`].
    pub local: Option<Box<crate::multi_rate::MultiRate>>,
}

impl Solver {
    /// Wrap a model; evaluates the initial forces and the first stable step.
    pub fn new(model: Model, contact: ContactState, safety: f64, gravity: [f64; 3]) -> Solver {
        let vz = model
            .nodes
            .v
            .get(model.impactor.first_node)
            .map(|v| v[2])
            .unwrap_or(0.0);
        let mut s = Solver {
            model,
            contact,
            time: 0.0,
            step: 0,
            dt: 0.0,
            dt_prev: 0.0,
            safety,
            gravity,
            damping: 0.0,
            impactor_frozen: false,
            impactor_vz: vz,
            energy: EnergyLedger::default(),
            timers: StageTimers::default(),
            limiting: StableStep {
                dt: f64::INFINITY,
                element: 0,
            },
            eroded: 0,
            contact_points: 0,
            dt_max: f64::INFINITY,
            contact_force: Vec::new(),
            local: None,
        };
        s.contact.mark_against_impactor(&mut s.model);
        s.evaluate_forces(0.0);
        s.update_dt();
        s.energy.kinetic = s.kinetic_energy();
        s
    }

    fn update_dt(&mut self) {
        self.limiting = stable_step(&self.model);
        self.dt = (self.safety * self.limiting.dt).min(self.dt_max);
    }

    /// Broad phase (if needed), elements, contact, gather at the current positions.
    fn evaluate_forces(&mut self, dt: f64) {
        let t0 = Instant::now();
        // Element stage first: contact needs the current shapes and moduli.
        let es = element_stage(&mut self.model, dt);
        let t1 = Instant::now();
        self.timers.elements += t1 - t0;
        self.energy.internal += es.internal_work;
        self.energy.viscous += es.viscous_work;
        self.eroded += es.eroded;
        if self.contact.needs_rebuild(&self.model) {
            self.contact.refresh(&self.model, self.dt.max(dt));
            self.contact.mark_against_impactor(&mut self.model);
        }
        let t2 = Instant::now();
        self.timers.broad_phase += t2 - t1;
        let cs = contact_stage(&self.model, &mut self.contact, dt);
        self.energy.contact_stored = cs.elastic;
        self.energy.friction_dissipated += cs.friction;
        self.energy.debris_dissipated += cs.plastic;
        self.contact_points = cs.active_points;
        let t3 = Instant::now();
        self.timers.contact += t3 - t2;
        self.gather();
        self.timers.gather += t3.elapsed();
    }

    /// Sum element, contact, gravity and dashpot forces at every node.
    fn gather(&mut self) {
        let c = &self.contact;
        let g = self.gravity;
        let frozen = self.impactor_frozen;
        let mut f = std::mem::take(&mut self.model.nodes.f);
        let mut fcon = std::mem::take(&mut self.contact_force);
        let m = &self.model;
        let nn = m.n_nodes();
        let first = fcon.len() != nn;
        if first {
            fcon = vec![[0.0; 3]; nn];
        }
        let dtp = self.dt_prev;
        let work_parts: Vec<FixedSum> = f
            .par_chunks_mut(CHUNK)
            .zip(fcon.par_chunks_mut(CHUNK))
            .enumerate()
            .map(|(ci, (fc, fk))| {
                let mut work = FixedSum::new();
                for k in 0..fc.len() {
                    let n = ci * CHUNK + k;
                    fc[k] = gather_node(m, c, n, g, frozen, dtp, &mut fk[k], &mut work);
                }
                work
            })
            .collect();
        if !first {
            let mut work = FixedSum::new();
            for w in &work_parts {
                work.merge(w);
            }
            self.energy.contact -= work.value();
        }
        self.contact_force = fcon;
        // Dashpots (few, sequential: fixed order), and the work of the held
        // loads (the walls' reactions and the preload's residual).
        let mut wd = FixedSum::new();
        boundary_loads(m, &|_| true, self.dt_prev, &mut f, &mut wd);
        self.energy.dashpot_dissipated += wd.value();
        self.model.nodes.f = f;
    }

    /// Kinetic energy at the integer step: `v(n) = v(n-1/2) + dt/2 a(n)`,
    /// with the constrained (roller) components of the increment removed, so
    /// that nodes held by a wall do not show the wall's reaction as motion.
    pub fn kinetic_energy(&self) -> f64 {
        let h = 0.5 * self.dt_prev;
        self.model.kinetic_energy(&|_| h)
    }

    /// Switch to multi-rate local time stepping from the current integer
    /// step: elements in power-of-two levels up to `max_level`, a cycle no
    /// longer than `cycle_cap` s. Not for relaxation (no damping, impactor
    /// free) and only for the discrete target (see [`crate::multi_rate`]).
    pub fn enable_local_stepping(&mut self, max_level: usize, cycle_cap: f64) {
        assert!(
            self.damping == 0.0 && !self.impactor_frozen,
            "local time stepping is for the free run, not the relaxation"
        );
        assert!(
            self.model.mode == crate::config::TargetMode::Discrete,
            "local time stepping needs the discrete target"
        );
        self.local = Some(Box::new(crate::multi_rate::MultiRate::new(
            self, max_level, cycle_cap,
        )));
    }

    /// Advance one step (one cycle under local time stepping).
    pub fn step(&mut self) -> Result<(), BlowUp> {
        if let Some(mut mr) = self.local.take() {
            let r = crate::multi_rate::step_cycle(self, &mut mr);
            self.local = Some(mr);
            return r;
        }
        let t0 = Instant::now();
        let dt = self.dt;
        let dt_avg = if self.step == 0 {
            0.5 * dt
        } else {
            0.5 * (self.dt_prev + dt)
        };
        let alpha = self.damping;
        let g = self.gravity;
        // Rigid impactor: its total force moves it along z.
        let imp = self.model.impactor.clone();
        let rigid = imp.model == ImpactorModel::Rigid;
        if rigid && imp.n_nodes > 0 {
            if self.impactor_frozen {
                self.impactor_vz = 0.0;
            } else {
                let fz: f64 = self.model.nodes.f[imp.first_node..imp.first_node + imp.n_nodes]
                    .iter()
                    .map(|f| f[2])
                    .sum();
                self.impactor_vz += dt_avg * fz / imp.mass;
            }
        }
        let m = &mut self.model;
        let nodes = &mut m.nodes;
        let ns = NodeStep {
            f: &nodes.f,
            inertia: &nodes.inertia,
            mass: &nodes.mass,
            cons: &m.constraints,
            cstart: &m.constraint_start,
            first_imp: imp.first_node,
            frozen: self.impactor_frozen,
            rigid,
            vz: self.impactor_vz,
            alpha,
            dt,
            dt_avg,
            g,
        };
        let gw_parts: Vec<(FixedSum, usize)> = nodes
            .v
            .par_chunks_mut(CHUNK)
            .zip(nodes.x.par_chunks_mut(CHUNK))
            .enumerate()
            .map(|(ci, (vc, xc))| {
                let mut gw = FixedSum::new();
                let mut bad = usize::MAX;
                for k in 0..vc.len() {
                    let n = ci * CHUNK + k;
                    if !ns.advance(n, &mut vc[k], &mut xc[k], &mut gw) && bad == usize::MAX {
                        bad = n;
                    }
                }
                (gw, bad)
            })
            .collect();
        let mut gw = FixedSum::new();
        let mut bad = usize::MAX;
        for (w, b) in gw_parts {
            gw.merge(&w);
            bad = bad.min(b);
        }
        self.energy.gravity_work += gw.value();
        if bad != usize::MAX {
            let s = self.model.node_elem_start[bad] as usize;
            let e = (self.model.node_elem_entries[s] / 4) as usize;
            return Err(self.blow_up(e, format!("velocity of node {bad} is not finite")));
        }
        self.timers.nodes += t0.elapsed();
        self.dt_prev = dt;
        self.evaluate_forces(dt);
        self.time += dt;
        self.step += 1;
        self.model.nodes.half_step_all = 0.5 * dt;
        self.energy.kinetic = self.kinetic_energy();
        self.update_dt();
        if !self.limiting.dt.is_finite() || self.limiting.dt <= 0.0 {
            let e = self
                .limiting
                .element
                .min(self.model.n_elems().saturating_sub(1));
            return Err(self.blow_up(e, format!("stable time step is {}", self.limiting.dt)));
        }
        Ok(())
    }

    /// Element evaluations so far in the time loop (all elements every step
    /// under the global step; the due levels only under local stepping).
    pub fn element_updates(&self) -> u64 {
        match &self.local {
            Some(mr) => mr.stats.element_updates,
            None => self.step * self.model.n_elems() as u64,
        }
    }

    /// Restart the clock at t = 0 from the current positions and stresses:
    /// steps, energies and the stage timers are reset and forces re-evaluated
    /// (with a zero strain increment).
    pub fn reset_clock(&mut self) {
        self.time = 0.0;
        self.step = 0;
        self.dt_prev = 0.0;
        self.energy = EnergyLedger::default();
        self.evaluate_forces(0.0);
        self.energy = EnergyLedger::default();
        self.update_dt();
        self.energy.kinetic = self.kinetic_energy();
        self.timers = StageTimers::default();
    }

    /// Set the impactor moving down at `speed`, shifted vertically so that its
    /// lowest point touches the highest target node within its radius (the
    /// free surface after relaxation): t = 0 is first contact.
    pub fn launch_impactor(&mut self, speed: f64, radius: f64) {
        // The start of the impact run: the attenuation acts on the change
        // from the stresses now (the preloaded state).
        self.model.arm_attenuation();
        self.model.arm_elastic_region();
        // Absorbing walls held for the preload let go, keeping their static
        // reaction (the forces are those of the relaxed state).
        self.model.release_walls();
        // The relaxation's residual held, so that the preloaded state is an
        // exact equilibrium (`preload_balance`).
        if self.gravity != [0.0; 3] {
            self.model.hold_preload_balance();
        }
        let imp = self.model.impactor.clone();
        if imp.n_nodes == 0 {
            return;
        }
        let range = imp.first_node..imp.first_node + imp.n_nodes;
        let zmin = self.model.nodes.x[range.clone()]
            .iter()
            .map(|x| x[2])
            .fold(f64::INFINITY, f64::min);
        let mut ztop = f64::NEG_INFINITY;
        for x in &self.model.nodes.x[..self.model.n_target_nodes] {
            if x[0] * x[0] + x[1] * x[1] <= radius * radius {
                ztop = ztop.max(x[2]);
            }
        }
        if !ztop.is_finite() {
            ztop = 0.0;
        }
        let shift = ztop - zmin;
        for n in range {
            self.model.nodes.x[n][2] += shift;
            self.model.nodes.x0[n][2] += shift;
            self.model.nodes.v[n] = [0.0, 0.0, -speed];
        }
        self.impactor_vz = -speed;
        self.contact.x_build.clear();
        self.reset_clock();
    }

    /// Stop when the energy balance is violated: `|total - e0| / scale` above
    /// `limit` means the scheme has gone unstable even if every number is
    /// still finite (the step shrinks as the velocities explode, so NaN may
    /// never come). The element named is the one of the fastest node.
    pub fn check_energy(&self, e0: f64, limit: f64) -> Result<(), BlowUp> {
        let en = &self.energy;
        let err = en.relative_error(e0).abs();
        if err <= limit || self.step < 10 {
            return Ok(());
        }
        let (fastest, _) = self
            .model
            .nodes
            .v
            .iter()
            .enumerate()
            .map(|(n, v)| (n, crate::tet_geometry::norm(*v)))
            .fold((0, -1.0), |a, b| if b.1 > a.1 { b } else { a });
        let s0 = self.model.node_elem_start[fastest] as usize;
        let e = (self.model.node_elem_entries[s0] / 4) as usize;
        Err(self.blow_up(
            e,
            format!(
                "energy balance violated: total {:.4e} J against {:.4e} J at the start (relative error {err:.2e} > {limit}); fastest node {fastest}",
                en.total(),
                e0
            ),
        ))
    }

    /// Describe a blow-up at element `e`.
    pub fn blow_up(&self, e: usize, what: String) -> BlowUp {
        let en = self.model.elems.nodes[e];
        let mut c = [0.0; 3];
        for &n in &en {
            for d in 0..3 {
                c[d] += 0.25 * self.model.nodes.x0[n as usize][d];
            }
        }
        BlowUp {
            step: self.step,
            time: self.time,
            element: e,
            position: c,
            what,
        }
    }

    /// One stability line: step, time, dt and its limiting element, energies.
    pub fn stability_line(&self, e0: f64) -> String {
        let en = &self.energy;
        let err = en.relative_error(e0);
        let le = self.limiting.element;
        let body = match self.model.elems.body.get(le) {
            Some(Body::Impactor) => "impactor",
            _ => "target",
        };
        let live_pairs = self.contact.live.iter().filter(|&&m| m != 0).count();
        let local = match &self.local {
            Some(mr) => format!(
                "  substeps = {}  element updates = {}  levels = {:?}",
                mr.stats.substeps,
                mr.stats.element_updates,
                crate::multi_rate::level_counts(mr)
            ),
            None => String::new(),
        };
        format!(
            "step {:>8}  t = {:.4e} s  dt = {:.3e} s (element {le}, {body})  KE = {:.4e} J  energy error = {:+.2e}  contacts = {}/{} slots in {} pairs  rebuilds = {}+{}  eroded = {}  impactor vz = {:.1} m/s{local}",
            self.step, self.time, self.dt, en.kinetic, err, self.contact_points,
            self.contact.live.iter().map(|m| m.count_ones() as usize).sum::<usize>(),
            live_pairs, self.contact.rebuilds, self.contact.partial_rebuilds, self.eroded, self.impactor_vz
        )
    }
}
