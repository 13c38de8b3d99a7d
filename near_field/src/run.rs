//! One near-field run: meshes, model, gravity preload, the time loop with
//! sensors, coupling samples, snapshots, energy series, progress and
//! stability lines, and a clean stop with the step and element named on a
//! blow-up.

use crate::config::{MeshSource, NearFieldConfig};
use crate::contact::ContactState;
use crate::coupling_surface::{CouplingSample, CouplingSurface};
use crate::energy::EnergySeries;
use crate::gravity_preload::{preload, PreloadInfo};
use crate::mesh::{
    generate_sector, generate_sphere_wedge, quality, read_gmsh, MeshError, MeshQuality,
    SectorMeshSpec, TetMesh,
};
use crate::model::Model;
use crate::preload_store::PreloadStore;
use crate::probes::{probe_values, Locator, Probe, ProbeValues};
use crate::sensors::{Sampler, SensorSeries};
use crate::solver::{BlowUp, Solver, StageTimers};
use std::path::Path;
use std::time::Instant;

/// Errors before or during a run.
#[derive(Debug)]
pub enum NearFieldError {
    /// The mesh could not be made or read.
    Mesh(MeshError),
    /// A sensor or coupling surface could not be placed.
    Setup(String),
    /// An observer (output writer, coupler) failed.
    Observer(String),
    /// The ranks of a distributed run could not go on together (a peer
    /// stopped, their plans disagree).
    Ranks(String),
}

impl std::fmt::Display for NearFieldError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NearFieldError::Mesh(e) => write!(f, "mesh: {e}"),
            NearFieldError::Setup(s) => write!(f, "{s}"),
            NearFieldError::Observer(s) => write!(f, "output: {s}"),
            NearFieldError::Ranks(s) => write!(f, "ranks: {s}"),
        }
    }
}

impl std::error::Error for NearFieldError {}

/// Progress of a run.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    /// Simulated time, s.
    pub time: f64,
    /// End time, s.
    pub end: f64,
    /// Steps so far.
    pub steps: u64,
    /// Element-steps per wall second so far.
    pub element_steps_per_s: f64,
    /// Estimated remaining wall time, s.
    pub eta_s: f64,
    /// Current step, s.
    pub dt: f64,
}

/// What a run reports while it goes.
pub trait RunObserver {
    /// The coupling surfaces, once, before the first sample.
    fn begin(&mut self, _surfaces: &[CouplingSurface]) -> Result<(), String> {
        Ok(())
    }
    /// A coupling sample of surface `surface` at `time`.
    fn coupling_sample(
        &mut self,
        _surface: usize,
        _time: f64,
        _sample: &CouplingSample,
    ) -> Result<(), String> {
        Ok(())
    }
    /// A snapshot time was reached.
    fn snapshot(&mut self, _time: f64, _solver: &Solver) -> Result<(), String> {
        Ok(())
    }
    /// Progress (called a few times a second).
    fn progress(&mut self, _p: &Progress) {}
    /// A log line (stability lines, preload).
    fn log(&mut self, _line: &str) {}
}

/// The meshes of a run.
#[derive(Clone, Debug)]
pub struct Meshes {
    /// Target.
    pub target: TetMesh,
    /// Impactor wedge.
    pub impactor: TetMesh,
    /// Target mesh quality.
    pub target_quality: MeshQuality,
    /// Impactor mesh quality.
    pub impactor_quality: MeshQuality,
}

/// The sector spec of a config.
pub fn sector_spec(cfg: &NearFieldConfig) -> SectorMeshSpec {
    SectorMeshSpec {
        radius: cfg.mesh.radius,
        depth: cfg.mesh.depth,
        angle_deg: cfg.mesh.angle_deg,
        h_min: cfg.mesh.h_min,
        h_max: cfg.mesh.h_max,
        growth: cfg.mesh.growth,
        fine_radius: cfg.mesh.fine_radius,
        h_far: cfg.mesh.h_far,
    }
}

/// Make (or read) the meshes. `config_dir` resolves a relative Gmsh path.
pub fn build_meshes(cfg: &NearFieldConfig, config_dir: &Path) -> Result<Meshes, NearFieldError> {
    let spec = sector_spec(cfg);
    let target = match cfg.mesh.source {
        MeshSource::Generated => generate_sector(&spec).map_err(NearFieldError::Mesh)?,
        MeshSource::Gmsh => {
            let f = cfg.mesh.file.as_deref().unwrap_or_default();
            read_gmsh(&config_dir.join(f), &spec).map_err(NearFieldError::Mesh)?
        }
    };
    let r = cfg.impactor.radius;
    let impactor = generate_sphere_wedge(r, cfg.mesh.angle_deg, cfg.impactor.h, [0.0, 0.0, r])
        .map_err(NearFieldError::Mesh)?;
    let target_quality = quality(&target);
    let impactor_quality = quality(&impactor);
    Ok(Meshes {
        target,
        impactor,
        target_quality,
        impactor_quality,
    })
}

/// Peak pressure per target element.
#[derive(Clone, Debug, Default)]
pub struct PeakRecord {
    /// Reference centroid, m.
    pub centroid: Vec<[f64; 3]>,
    /// Distance of the centroid from the impact point, m.
    pub distance: Vec<f64>,
    /// Largest EOS pressure reached, Pa (the total: under gravity it
    /// includes the lithostatic pressure of the relaxed heap).
    pub pressure: Vec<f64>,
    /// Volumetric strain the element crushed by after first contact (growth
    /// of its largest volumetric strain beyond the relaxed heap's; 0 where
    /// it stayed on its elastic or unloading branch). Empty for records
    /// written before it existed.
    pub crush_strain: Vec<f64>,
    /// Did the element's deviatoric stress reach the strength line after
    /// first contact (shear yielding, a radial return). Empty for records
    /// written before it existed.
    pub yielded: Vec<bool>,
}

/// What the time loop records: sensor series, samplers, the energy series.
struct Recording {
    sensors: Vec<SensorSeries>,
    sensor_sampler: Sampler,
    coupling_samplers: Vec<Sampler>,
    energy: EnergySeries,
    energy_next: f64,
}

/// Summary figures of a run.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct RunStats {
    /// Elements (target + impactor).
    pub n_elements: usize,
    /// Nodes.
    pub n_nodes: usize,
    /// Steps.
    pub steps: u64,
    /// First step, s.
    pub dt_first: f64,
    /// Smallest step, s.
    pub dt_min: f64,
    /// Largest step, s.
    pub dt_max: f64,
    /// Wall time of the time loop, s.
    pub wall_s: f64,
    /// Element-steps per second.
    pub element_steps_per_s: f64,
    /// Largest relative energy error seen.
    pub max_energy_error: f64,
    /// Eroded elements.
    pub eroded: usize,
    /// Broad-phase rebuilds from scratch.
    pub rebuilds: usize,
    /// Incremental broad-phase updates (only the elements that moved).
    pub partial_rebuilds: usize,
    /// Seconds in each stage.
    pub stage_seconds: std::collections::BTreeMap<String, f64>,
    /// `local` or `global`.
    pub stepping: String,
    /// Element evaluations done in the time loop.
    pub element_updates: u64,
    /// Local stepping: substeps of the base step, cycles, cycles cut short.
    pub substeps: u64,
    /// Local stepping: cycles completed.
    pub cycles: u64,
    /// Local stepping: elements moved to a finer level within a cycle.
    pub demotions: u64,
    /// Local stepping: base step halvings within a cycle.
    pub base_splits: u64,
    /// Local stepping: contact pair evaluations.
    pub pair_updates: u64,
    /// Local stepping: element evaluations per level.
    pub element_updates_by_level: Vec<u64>,
    /// Local stepping: contact pair evaluations per pair level (the faster
    /// partner's level).
    #[serde(default)]
    pub pair_updates_by_level: Vec<u64>,
    /// Local stepping: pairs due within the cycle with no live slot,
    /// skipped (not in `pair_updates`).
    #[serde(default)]
    pub idle_pairs_skipped: u64,
    /// Elements of the heap's outer continuum (`target.continuum_beyond`; 0
    /// without it).
    #[serde(default)]
    pub outer_elements: usize,
    /// Largest peak pressure in the outer continuum, Pa (see
    /// [`crate::outer_continuum::outer_peak_pressure`]).
    #[serde(default)]
    pub outer_peak_pressure: f64,
    /// Preload.
    pub preload: PreloadInfo,
    /// What the impact did, at the end of the run (bead and crater depth,
    /// crater radius, beta; [`crate::impact_outcome`]).
    #[serde(default)]
    pub outcome: crate::impact_outcome::ImpactOutcome,
    /// How the near field was shared among ranks (absent on one process).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ranks: Option<RankStats>,
}

/// How a run on several ranks shared the work.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct RankStats {
    /// Ranks.
    pub count: usize,
    /// The cutter (`"recursive bisection"`).
    pub method: String,
    /// The plan's load imbalance: the largest rank's estimated cost over the
    /// mean (1 is perfect).
    pub planned_imbalance: f64,
    /// The measured one: the largest rank's busy time (every stage but the
    /// halo exchanges) over the mean.
    pub measured_imbalance: f64,
    /// Per rank: elements owned.
    pub owned_elements: Vec<usize>,
    /// Per rank: ghost nodes received each step (under the plan at the end
    /// of the run; it changes with the contact pairs).
    pub ghost_nodes: Vec<usize>,
    /// Per rank: busy time, s.
    pub busy_s: Vec<f64>,
    /// Per rank: time in the halo exchanges and small gathers (waiting for
    /// peers included), s.
    pub exchange_s: Vec<f64>,
}

/// Everything a run produced (besides what went to the observer).
#[derive(Clone, Debug)]
pub struct RunOutput {
    /// Sensor series.
    pub sensors: Vec<SensorSeries>,
    /// Energy series.
    pub energy: EnergySeries,
    /// Peak pressures.
    pub peak: PeakRecord,
    /// Coupling surfaces (geometry).
    pub surfaces: Vec<CouplingSurface>,
    /// Figures.
    pub stats: RunStats,
    /// Did it reach the end time.
    pub complete: bool,
    /// The blow-up, if any.
    pub blow_up: Option<BlowUp>,
    /// The final solver state (for the mesh and snapshots).
    pub solver: Solver,
}

/// The longest cycle of the local time stepping, s: observers only see
/// synchronised states, so a cycle is no longer than their sampling
/// intervals (sensors, coupling surfaces, energies).
pub fn cycle_cap(cfg: &NearFieldConfig) -> f64 {
    cfg.output
        .sensor_interval
        .min(cfg.coupling.interval)
        .min(cfg.output.energy_interval)
}

/// Build the model and solver for a config and meshes (no preload).
pub fn build_solver(cfg: &NearFieldConfig, meshes: &Meshes) -> Solver {
    let model = Model::build(cfg, &meshes.target, &meshes.impactor);
    let contact = ContactState::new(&model, &cfg.contact);
    let g = if cfg.gravity.enabled {
        [0.0, 0.0, -cfg.gravity.g]
    } else {
        [0.0; 3]
    };
    Solver::new(model, contact, cfg.time.safety, g)
}

fn timers_map(t: &StageTimers) -> std::collections::BTreeMap<String, f64> {
    let mut m = std::collections::BTreeMap::new();
    m.insert("nodes".into(), t.nodes.as_secs_f64());
    m.insert("broad_phase".into(), t.broad_phase.as_secs_f64());
    m.insert("elements".into(), t.elements.as_secs_f64());
    m.insert("contact".into(), t.contact.as_secs_f64());
    m.insert("gather".into(), t.gather.as_secs_f64());
    m
}

/// Run the near field to `cfg.time.end`; a gravity preload is taken from
/// `store` when it holds this target's relaxed state, and kept there when
/// it is relaxed anew.
pub fn run(
    cfg: &NearFieldConfig,
    meshes: &Meshes,
    store: &mut dyn PreloadStore,
    obs: &mut dyn RunObserver,
) -> Result<RunOutput, NearFieldError> {
    run_on(cfg, meshes, store, obs, &mut ranks::Solo)
}

/// [`run`] on the ranks of `ranks`, each rank calling it with the same
/// config and meshes ([`crate::partition::Distributed`]: the global step
/// only; local stepping on several ranks is refused). Every rank steps its
/// share; before each observation the observed nodes and elements (the
/// sensors' and coupling surfaces' elements and nodes, the bead's nodes)
/// are brought up to date on every rank, before a snapshot and at the end
/// the whole model, so every rank observes, and returns, the single
/// process's run (energies: to the last bits, see the module docs of
/// [`crate::partition::distributed`]). Only rank 0's observer should
/// write.
pub fn run_on(
    cfg: &NearFieldConfig,
    meshes: &Meshes,
    store: &mut dyn PreloadStore,
    obs: &mut dyn RunObserver,
    ranks: &mut dyn ranks::Ranks,
) -> Result<RunOutput, NearFieldError> {
    if ranks.size() > 1 && cfg.time.stepping == crate::config::Stepping::Local {
        return Err(NearFieldError::Setup(format!(
            "time.stepping = \"local\" does not run on several ranks yet ({} ranks asked): run on one \
             rank, or set time.stepping = \"global\"",
            ranks.size()
        )));
    }
    let mut solver = build_solver(cfg, meshes);
    // Preload under gravity (impactor held still), then launch.
    let pre = match preload(&mut solver, cfg, store, |l| obs.log(l)) {
        Ok(p) => p,
        Err(b) => {
            return Err(NearFieldError::Setup(format!(
                "gravity preload failed: {b}"
            )));
        }
    };
    solver.launch_impactor(cfg.impactor.velocity, cfg.impactor.radius);
    let pre_impact = crate::impact_outcome::PreImpact::record(&solver.model);
    let eps_max_at_contact = solver.model.elems.eps_max.clone();
    if cfg.time.stepping == crate::config::Stepping::Local {
        solver.enable_local_stepping(cfg.time.max_level, cycle_cap(cfg));
        if let Some(mr) = solver.local.as_mut() {
            mr.eroded_base_step = cfg.time.eroded_base_step;
            mr.levels_never_climb = cfg.time.levels_never_climb;
        }
    }
    let locator = Locator::new(&solver.model);
    // Sensors.
    let mut sensors = Vec::new();
    let mut sensor_probes: Vec<Probe> = Vec::new();
    for s in &cfg.sensors {
        let p = locator.locate(&solver.model, s.position).ok_or_else(|| {
            NearFieldError::Setup(format!(
                "sensor {:?} at {:?} is not inside the target mesh",
                s.name, s.position
            ))
        })?;
        sensor_probes.push(p);
        sensors.push(SensorSeries {
            name: s.name.clone(),
            position: s.position,
            probe: Some(p),
            ..Default::default()
        });
    }
    // Coupling surfaces.
    let spec = sector_spec(cfg);
    let mut surfaces = Vec::new();
    for &r in &cfg.coupling.radii {
        let size = cfg.coupling.face_size_factor * spec.size_at(&[r, 0.0, 0.0]);
        surfaces.push(
            CouplingSurface::new(&solver.model, &locator, r, size)
                .map_err(NearFieldError::Setup)?,
        );
    }
    obs.begin(&surfaces).map_err(NearFieldError::Observer)?;
    let surface_probes: Vec<Vec<Probe>> = surfaces.iter().map(|s| s.probes.clone()).collect();
    // The pre-impact equilibrium (the gravity preload) is the reference: the
    // coupling data are the perturbation from it (traction and displacement
    // of the relaxed state removed: a static prestress radiates nothing, and
    // left in, it would put a constant offset into the equivalent moment),
    // and sensor displacements are counted from it. Without gravity the
    // reference is zero.
    let sensor_base: Vec<ProbeValues> = sensor_probes
        .iter()
        .map(|p| probe_values(&solver.model, p))
        .collect();
    let surface_base: Vec<Vec<ProbeValues>> = surface_probes
        .iter()
        .map(|ps| ps.iter().map(|p| probe_values(&solver.model, p)).collect())
        .collect();
    let mut dist = None;
    let (mut obs_nodes, mut obs_elems) = (Vec::new(), Vec::new());
    if ranks.size() > 1 {
        use crate::partition::{partition_for, Distributed, Method, StepCosts};
        let part = partition_for(
            &solver,
            ranks.size(),
            StepCosts::measured_default(),
            Method::Bisection,
        )
        .map_err(NearFieldError::Setup)?;
        let d = Distributed::new(ranks.rank(), part, &solver);
        for p in sensor_probes.iter().chain(surface_probes.iter().flatten()) {
            obs_elems.push(p.element);
            obs_nodes.extend_from_slice(&solver.model.elems.nodes[p.element as usize]);
        }
        let imp = &solver.model.impactor;
        obs_nodes.extend((imp.first_node..imp.first_node + imp.n_nodes).map(|n| n as u32));
        for v in [&mut obs_nodes, &mut obs_elems] {
            v.sort_unstable();
            v.dedup();
        }
        obs.log(&format!(
            "distributed over {} ranks (recursive bisection): load imbalance {:.3} (largest rank's cost over the mean), this rank owns {} elements, {} ghost nodes; {} observed nodes kept up to date",
            ranks.size(),
            d.partition.imbalance(),
            d.plan.ranks[ranks.rank()].owned_elems.len(),
            d.plan.ranks[ranks.rank()].ghost_nodes.len(),
            obs_nodes.len()
        ));
        dist = Some(d);
    }
    let mut rec = Recording {
        sensors,
        sensor_sampler: Sampler::new(cfg.output.sensor_interval),
        coupling_samplers: surfaces
            .iter()
            .map(|_| Sampler::new(cfg.coupling.interval))
            .collect(),
        energy: EnergySeries::default(),
        energy_next: 0.0,
    };
    let mut snapshots: Vec<f64> = cfg.output.snapshots.clone();
    snapshots.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    let mut snap_i = 0;
    let e0 = solver.energy.total();
    let mut stats = RunStats {
        n_elements: solver.model.n_elems(),
        n_nodes: solver.model.n_nodes(),
        dt_first: solver.dt,
        dt_min: f64::INFINITY,
        preload: pre,
        ..Default::default()
    };
    let t_wall = Instant::now();
    let mut last_progress = Instant::now();
    let mut blow_up = None;
    let end = cfg.time.end;
    let mut next_line_time = 0.02 * end;
    let observe = |solver: &Solver,
                   rec: &mut Recording,
                   obs: &mut dyn RunObserver|
     -> Result<(), NearFieldError> {
        let t = solver.time;
        let sensors = &mut rec.sensors;
        rec.sensor_sampler
            .offer(t, &sensor_probes, &solver.model, |ts, vals| {
                for ((s, v), b) in sensors.iter_mut().zip(vals).zip(&sensor_base) {
                    let mut v = *v;
                    for d in 0..3 {
                        v.disp[d] -= b.disp[d];
                    }
                    s.push(ts, &v);
                }
            });
        // The samples due since the last observation, handed over in time
        // order and, at one time, in surface order (the observer's frames
        // hold every surface of one time): an observation can cover more
        // than one sample time, and then each surface's sampler emits
        // several in a row.
        let mut due: Vec<(f64, usize, CouplingSample)> = Vec::new();
        for (k, smp) in rec.coupling_samplers.iter_mut().enumerate() {
            smp.offer(t, &surface_probes[k], &solver.model, |ts, vals| {
                let pert: Vec<ProbeValues> = vals
                    .iter()
                    .zip(&surface_base[k])
                    .map(|(v, b)| v.perturbation(b))
                    .collect();
                due.push((ts, k, surfaces[k].sample(&pert)));
            });
        }
        due.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for (ts, k, sample) in &due {
            obs.coupling_sample(*k, *ts, sample)
                .map_err(NearFieldError::Observer)?;
        }
        if t >= rec.energy_next - 1e-15 {
            rec.energy.time.push(t);
            rec.energy.values.push(solver.energy);
            rec.energy_next += cfg.output.energy_interval;
        }
        Ok(())
    };
    observe(&solver, &mut rec, obs)?;
    let mut bead_depth_max = 0.0f64;
    while solver.time < end - 1e-15 * end {
        // Do not step past the end by more than needed: the samplers
        // interpolate, so the last step may overshoot `end` slightly.
        let stepped = match dist.as_mut() {
            None => solver.step(),
            Some(d) => match d.step(ranks, &mut solver) {
                Ok(()) => d
                    .synchronise_subset(ranks, &mut solver, &obs_nodes, &obs_elems)
                    .map_err(|e| NearFieldError::Ranks(e.to_string()))
                    .map(|_| Ok(()))?,
                Err(crate::partition::StepError::BlowUp(b)) => Err(b),
                Err(crate::partition::StepError::Rank(e)) => {
                    return Err(NearFieldError::Ranks(e.to_string()))
                }
            },
        };
        if let Err(b) = stepped.and_then(|_| solver.check_energy(e0, cfg.time.energy_error_limit)) {
            obs.log(&format!("STOPPED: {b}"));
            blow_up = Some(b);
            break;
        }
        stats.dt_min = stats.dt_min.min(solver.dt_prev);
        stats.dt_max = stats.dt_max.max(solver.dt_prev);
        bead_depth_max = bead_depth_max.max(crate::impact_outcome::bead_depth(&solver.model));
        let err = solver.energy.relative_error(e0).abs();
        if solver.step > 10 {
            stats.max_energy_error = stats.max_energy_error.max(err);
        }
        observe(&solver, &mut rec, obs)?;
        while snap_i < snapshots.len() && snapshots[snap_i] <= solver.time {
            if let Some(d) = &dist {
                d.synchronise(ranks, &mut solver)
                    .map_err(|e| NearFieldError::Ranks(e.to_string()))?;
            }
            obs.snapshot(solver.time, &solver)
                .map_err(NearFieldError::Observer)?;
            snap_i += 1;
        }
        // A stability line every `stability_every` steps, and at least every
        // 2 % of the simulated time (a local-stepping step is a whole cycle),
        // with the wall time since the start of the time loop.
        if solver.step.is_multiple_of(cfg.time.stability_every as u64)
            || solver.time >= next_line_time
        {
            obs.log(&format!(
                "{}  wall = {:.1} s",
                solver.stability_line(e0),
                t_wall.elapsed().as_secs_f64()
            ));
            next_line_time = solver.time + 0.02 * end;
        }
        if last_progress.elapsed().as_secs_f64() > 0.25 {
            last_progress = Instant::now();
            let wall = t_wall.elapsed().as_secs_f64();
            let rate = solver.time / wall.max(1e-9);
            obs.progress(&Progress {
                time: solver.time,
                end,
                steps: solver.step,
                element_steps_per_s: solver.element_updates() as f64 / wall.max(1e-9),
                eta_s: (end - solver.time) / rate.max(1e-300),
                dt: solver.dt,
            });
        }
    }
    let wall = t_wall.elapsed().as_secs_f64();
    if let Some(d) = &dist {
        d.synchronise(ranks, &mut solver)
            .map_err(|e| NearFieldError::Ranks(e.to_string()))?;
        let t = &d.timers;
        let busy = t.nodes + t.elements + t.broad_phase + t.contact + t.gather;
        let all = ranks
            .all_gather(&[busy, t.exchange])
            .map_err(|e| NearFieldError::Ranks(e.to_string()))?;
        let busy_s: Vec<f64> = all.iter().map(|v| v[0]).collect();
        let mean = busy_s.iter().sum::<f64>() / busy_s.len() as f64;
        let max = busy_s.iter().cloned().fold(0.0, f64::max);
        stats.ranks = Some(RankStats {
            count: ranks.size(),
            method: "recursive bisection".into(),
            planned_imbalance: d.partition.imbalance(),
            measured_imbalance: if mean > 0.0 { max / mean } else { 1.0 },
            owned_elements: d.plan.ranks.iter().map(|r| r.owned_elems.len()).collect(),
            ghost_nodes: d.plan.ranks.iter().map(|r| r.ghost_nodes.len()).collect(),
            busy_s,
            exchange_s: all.iter().map(|v| v[1]).collect(),
        });
        if let Some(r) = &stats.ranks {
            obs.log(&format!(
                "ranks: measured load imbalance {:.3} (planned {:.3}); busy {} s, halo {} s per rank",
                r.measured_imbalance,
                r.planned_imbalance,
                r.busy_s.iter().map(|v| format!("{v:.2}")).collect::<Vec<_>>().join(", "),
                r.exchange_s.iter().map(|v| format!("{v:.2}")).collect::<Vec<_>>().join(", ")
            ));
        }
    }
    stats.steps = solver.step;
    stats.wall_s = wall;
    stats.element_updates = solver.element_updates();
    stats.element_steps_per_s = stats.element_updates as f64 / wall.max(1e-9);
    stats.stepping = match &solver.local {
        Some(mr) => {
            stats.substeps = mr.stats.substeps;
            stats.cycles = mr.stats.cycles;
            stats.demotions = mr.stats.demotions;
            stats.base_splits = mr.stats.base_splits;
            stats.pair_updates = mr.stats.pair_updates;
            let used = |c: &[u64]| c[..=c.iter().rposition(|&c| c > 0).unwrap_or(0)].to_vec();
            stats.element_updates_by_level = used(&mr.stats.element_updates_by_level);
            stats.pair_updates_by_level = used(&mr.stats.pair_updates_by_level);
            stats.idle_pairs_skipped = mr.stats.idle_pairs_skipped;
            "local".into()
        }
        None => "global".into(),
    };
    stats.eroded = solver.eroded;
    stats.outer_elements = solver.model.outer_continuum().len();
    stats.outer_peak_pressure = crate::outer_continuum::outer_peak_pressure(&solver.model);
    stats.rebuilds = solver.contact.rebuilds;
    stats.partial_rebuilds = solver.contact.partial_rebuilds;
    stats.stage_seconds = match &dist {
        None => timers_map(&solver.timers),
        Some(d) => {
            let t = &d.timers;
            let mut m = std::collections::BTreeMap::new();
            for (k, v) in [
                ("nodes", t.nodes),
                ("broad_phase", t.broad_phase),
                ("elements", t.elements),
                ("contact", t.contact),
                ("gather", t.gather),
                ("halo", t.exchange),
            ] {
                m.insert(k.to_string(), v);
            }
            m
        }
    };
    stats.outcome = crate::impact_outcome::measure(
        &solver.model,
        &pre_impact,
        solver.time,
        cfg.impactor.velocity,
    );
    stats.outcome.bead_depth_max = bead_depth_max.max(stats.outcome.bead_depth);
    let Recording {
        sensors,
        mut energy,
        ..
    } = rec;
    // The last energy sample at the end.
    if energy.time.last().copied() != Some(solver.time) {
        energy.time.push(solver.time);
        energy.values.push(solver.energy);
    }
    let m = &solver.model;
    let mut peak = PeakRecord::default();
    for e in 0..m.n_target_elems {
        let mut c = [0.0; 3];
        for &n in &m.elems.nodes[e] {
            for d in 0..3 {
                c[d] += 0.25 * m.nodes.x0[n as usize][d];
            }
        }
        peak.distance
            .push((c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt());
        peak.centroid.push(c);
        peak.pressure.push(m.elems.peak_pressure[e]);
        // Crushing: growth of the largest volumetric strain beyond both its
        // value at first contact and the elastic limit (below it the EOS is
        // reversible; the largest strain is tracked there too).
        let from = eps_max_at_contact[e].max(m.mat.eos.eps_el());
        peak.crush_strain.push((m.elems.eps_max[e] - from).max(0.0));
        peak.yielded.push(m.elems.yielded[e]);
    }
    let complete = blow_up.is_none();
    Ok(RunOutput {
        sensors,
        energy,
        peak,
        surfaces,
        stats,
        complete,
        blow_up,
        solver,
    })
}
