//! `cosim bench near`: throughput of the near-field solver, next to a memory
//! bandwidth kernel measured in the same run.
//!
//! Measured (each the best of a few rounds, the least disturbed on a shared
//! machine):
//! - the element stage alone (stress update and forces), discrete and
//!   continuum target, on 1 and on all threads;
//! - a whole global step without contact (continuum target, no impactor) and
//!   with contact (discrete target, the bead at its impact speed): element
//!   steps per second, contact pair evaluations per second;
//! - bytes each element-step must move (the arrays the element stage reads
//!   and writes, counted from the types), and a triad kernel
//!   `a = b + s c` over arrays far larger than the caches, so that the
//!   element stage's throughput is also given as a fraction of what the
//!   memory system allows;
//! - time per step against element count, with the fitted power-law slope;
//! - the embedded tank case (or the quick example with `--quick`) with the
//!   global step and with local time stepping: wall time, speed-up, energy
//!   error, and the relative L2 difference of the sensor traces.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use near_field::config::{NearFieldConfig, Stepping, TargetMode};
use near_field::element_stage::element_stage;
use near_field::run::{build_meshes, build_solver, run as run_near, Meshes, RunObserver};
use near_field::solver::Solver;
use serde::Serialize;

/// Arguments of `cosim bench near`.
#[derive(clap::Args, Debug)]
pub struct BenchNearArgs {
    /// A short run (small meshes, the quick example cut to 1 ms; about a minute).
    #[arg(long)]
    pub quick: bool,
    /// Also write the results as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Largest element count of the scaling series.
    #[arg(long)]
    pub max_elements: Option<usize>,
    /// Skip the global-against-local runs of the example.
    #[arg(long)]
    pub no_runs: bool,
}

#[derive(Debug, Serialize)]
struct KernelRow {
    case: String,
    elements: usize,
    threads: usize,
    element_steps_per_s: f64,
    /// Contact pair evaluations per second (0 without contact).
    pairs_per_s: f64,
    /// Bytes per element-step of the element stage.
    bytes_per_element_step: f64,
    /// Element stage bandwidth over the triad bandwidth.
    fraction_of_bandwidth: f64,
}

#[derive(Debug, Serialize)]
struct ScalingRow {
    elements: usize,
    seconds_per_step: f64,
}

#[derive(Debug, Serialize)]
struct RunRow {
    stepping: String,
    wall_s: f64,
    element_updates: u64,
    steps: u64,
    max_energy_error: f64,
    stage_seconds: std::collections::BTreeMap<String, f64>,
}

#[derive(Debug, Serialize)]
struct Report {
    threads: usize,
    triad_gb_per_s_1_thread: f64,
    triad_gb_per_s: f64,
    kernels: Vec<KernelRow>,
    thread_speedup_element_stage: f64,
    thread_speedup_step_with_contact: f64,
    scaling: Vec<ScalingRow>,
    scaling_slope: f64,
    runs: Vec<RunRow>,
    local_speedup: Option<f64>,
    /// Per sensor: relative L2 difference of the vertical velocity, local
    /// against global.
    sensor_rel_l2: Vec<(String, f64)>,
}

struct Quiet;
impl RunObserver for Quiet {}

/// Best GB/s of the triad `a = b + s c` over `n` doubles per array.
fn triad(n: usize, rounds: usize) -> f64 {
    use rayon::prelude::*;
    let b = vec![1.0f64; n];
    let c = vec![2.0f64; n];
    let mut a = vec![0.0f64; n];
    let mut best = 0.0f64;
    for r in 0..rounds {
        let s = 0.5 + r as f64 * 1e-3;
        let t = Instant::now();
        a.par_chunks_mut(1 << 16)
            .zip(b.par_chunks(1 << 16))
            .zip(c.par_chunks(1 << 16))
            .for_each(|((a, b), c)| {
                for i in 0..a.len() {
                    a[i] = b[i] + s * c[i];
                }
            });
        let dt = t.elapsed().as_secs_f64();
        // Read b and c, write a (plus the write-allocate read of a).
        best = best.max(4.0 * 8.0 * n as f64 / dt / 1e9);
    }
    std::hint::black_box(&a);
    best
}

/// Bytes the element stage moves per element-step
/// ([`near_field::element_stage::bytes_per_element_step`]).
fn element_stage_bytes() -> f64 {
    near_field::element_stage::bytes_per_element_step() as f64
}

/// A config whose generated sector has about `n` target elements.
fn sized_config(base: &NearFieldConfig, n: usize, mode: TargetMode) -> NearFieldConfig {
    let mut c = base.clone();
    c.target.mode = mode;
    c.gravity.enabled = false;
    c.time.stepping = Stepping::Global;
    c.mesh.radius = 0.2;
    c.mesh.depth = 0.2;
    c.mesh.growth = 0.0;
    // A uniform sector mesh has about 13 tets per h^3 (measured on the
    // generator; the counts printed are the actual ones).
    let vol = c.mesh.angle_deg.to_radians() / 2.0 * c.mesh.radius.powi(2) * c.mesh.depth;
    let h = (13.0 * vol / n as f64).cbrt();
    c.mesh.h_min = h;
    c.mesh.h_max = h;
    c
}

fn solver_for(cfg: &NearFieldConfig) -> anyhow::Result<(Solver, Meshes)> {
    let meshes = build_meshes(cfg, std::path::Path::new("."))
        .map_err(|e| anyhow::anyhow!("bench mesh: {e}"))?;
    let mut s = build_solver(cfg, &meshes);
    s.launch_impactor(cfg.impactor.velocity, cfg.impactor.radius);
    Ok((s, meshes))
}

fn with_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool")
        .install(f)
}

/// Element stage alone: element-steps per second (best of `rounds`).
fn element_stage_rate(s: &mut Solver, reps: usize, rounds: usize) -> f64 {
    let ne = s.model.n_elems() as f64;
    let dt = s.dt;
    let mut best = 0.0f64;
    for _ in 0..rounds {
        let t = Instant::now();
        for _ in 0..reps {
            std::hint::black_box(element_stage(&mut s.model, dt));
        }
        best = best.max(ne * reps as f64 / t.elapsed().as_secs_f64());
    }
    best
}

/// Whole steps: (element-steps/s, pair evaluations/s, s per step).
fn step_rate(s: &mut Solver, steps: usize) -> anyhow::Result<(f64, f64, f64)> {
    let ne = s.model.n_elems() as f64;
    let t = Instant::now();
    let mut pair_evals = 0.0;
    for _ in 0..steps {
        s.step().map_err(|b| anyhow::anyhow!("bench step: {b}"))?;
        pair_evals += s.contact.pairs.len() as f64;
    }
    let w = t.elapsed().as_secs_f64();
    Ok((ne * steps as f64 / w, pair_evals / w, w / steps as f64))
}

fn fit_slope(rows: &[ScalingRow]) -> f64 {
    let pts: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| ((r.elements as f64).ln(), r.seconds_per_step.ln()))
        .collect();
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}

/// Relative L2 of the vertical velocity of each sensor, `a` against `b`.
fn sensor_differences(
    a: &near_field::run::RunOutput,
    b: &near_field::run::RunOutput,
) -> Vec<(String, f64)> {
    a.sensors
        .iter()
        .zip(&b.sensors)
        .map(|(x, y)| {
            let n = x.vel.len().min(y.vel.len());
            let (mut d, mut r) = (0.0, 0.0);
            for i in 0..n {
                d += (x.vel[i][2] - y.vel[i][2]).powi(2);
                r += y.vel[i][2].powi(2);
            }
            (x.name.clone(), (d / r.max(1e-300)).sqrt())
        })
        .collect()
}

/// Run the benchmark.
pub fn run(a: BenchNearArgs) -> anyhow::Result<()> {
    let threads = rayon::current_num_threads();
    let base = crate::config_file::load_tank(None)?.config;
    let quick = a.quick;
    println!(
        "cosim bench near{} on {threads} threads",
        if quick { " --quick" } else { "" }
    );
    // Memory bandwidth: 3 arrays of 32M doubles (768 MB) or 8M with --quick.
    let n_triad = if quick { 8 << 20 } else { 32 << 20 };
    let bw1 = with_threads(1, || triad(n_triad, 5));
    let bw = triad(n_triad, 5);
    println!("triad bandwidth: {bw1:.1} GB/s on 1 thread, {bw:.1} GB/s on {threads}");
    let bytes = element_stage_bytes();
    let n_kernel = if quick { 20_000 } else { 100_000 };
    let reps = 20;
    let mut kernels = Vec::new();
    let mut es_rates = [0.0; 2];
    for mode in [TargetMode::Discrete, TargetMode::Continuum] {
        let cfg = sized_config(&base, n_kernel, mode);
        for (ti, t) in [1, threads].into_iter().enumerate() {
            let rate = with_threads(t, || -> anyhow::Result<f64> {
                let (mut s, _) = solver_for(&cfg)?;
                Ok(element_stage_rate(&mut s, reps, 3))
            })?;
            let bwt = if t == 1 { bw1 } else { bw };
            let frac = rate * bytes / 1e9 / bwt;
            if mode == TargetMode::Discrete {
                es_rates[ti] = rate;
            }
            println!(
                "element stage, {mode:?}, {} threads: {:.3e} element-steps/s, {bytes:.0} B each, {:.2} of the triad bandwidth",
                t, rate, frac
            );
            kernels.push(KernelRow {
                case: format!("element_stage_{mode:?}").to_lowercase(),
                elements: cfg_elements(&cfg)?,
                threads: t,
                element_steps_per_s: rate,
                pairs_per_s: 0.0,
                bytes_per_element_step: bytes,
                fraction_of_bandwidth: frac,
            });
            if threads == 1 {
                break;
            }
        }
    }
    // Whole steps.
    let steps = if quick { 20 } else { 40 };
    let mut step_rates = [0.0; 2];
    for (label, mode, contact) in [
        ("step_continuum_no_contact", TargetMode::Continuum, false),
        ("step_discrete_contact", TargetMode::Discrete, true),
    ] {
        let mut cfg = sized_config(&base, n_kernel, mode);
        if !contact {
            // No impactor: the continuum target alone has no contact pairs.
            cfg.impactor.velocity = 0.0;
        }
        for (ti, t) in [1, threads].into_iter().enumerate() {
            let (rate, prate, _) = with_threads(t, || -> anyhow::Result<(f64, f64, f64)> {
                let (mut s, _) = solver_for(&cfg)?;
                step_rate(&mut s, 3)?;
                step_rate(&mut s, steps)
            })?;
            if contact {
                step_rates[ti] = rate;
            }
            println!(
                "{label}, {t} threads: {rate:.3e} element-steps/s, {prate:.3e} contact pairs/s"
            );
            kernels.push(KernelRow {
                case: label.into(),
                elements: cfg_elements(&cfg)?,
                threads: t,
                element_steps_per_s: rate,
                pairs_per_s: prate,
                bytes_per_element_step: bytes,
                fraction_of_bandwidth: rate * bytes / 1e9 / if t == 1 { bw1 } else { bw },
            });
            if threads == 1 {
                break;
            }
        }
    }
    let sp_es = es_rates[1] / es_rates[0].max(1e-300);
    let sp_step = step_rates[1] / step_rates[0].max(1e-300);
    println!(
        "{threads} threads over 1: element stage {sp_es:.2}x, step with contact {sp_step:.2}x"
    );
    // Scaling: discrete target with contact, whole steps.
    let max_n = a
        .max_elements
        .unwrap_or(if quick { 100_000 } else { 300_000 });
    let mut sizes = vec![10_000usize];
    while *sizes.last().unwrap_or(&max_n) * 3 <= max_n {
        let last = *sizes.last().unwrap_or(&max_n);
        sizes.push(last * 3);
    }
    if *sizes.last().unwrap_or(&0) < max_n {
        sizes.push(max_n);
    }
    let mut scaling = Vec::new();
    for &n in &sizes {
        let cfg = sized_config(&base, n, TargetMode::Discrete);
        let (mut s, _) = solver_for(&cfg)?;
        let ne = s.model.n_elems();
        step_rate(&mut s, 2)?;
        let k = (2_000_000 / ne).clamp(3, 20);
        let (_, _, sps) = step_rate(&mut s, k)?;
        println!("scaling: {ne} elements, {sps:.4e} s per step");
        scaling.push(ScalingRow {
            elements: ne,
            seconds_per_step: sps,
        });
    }
    let slope = fit_slope(&scaling);
    println!("scaling: time per step ~ N^{slope:.3}");
    // Global against local on the example.
    let mut runs = Vec::new();
    let mut local_speedup = None;
    let mut diffs = Vec::new();
    if !a.no_runs {
        let mut cfg = if quick {
            let text = include_str!("../examples/avgr_pumice/quick.toml");
            let mut c: NearFieldConfig = toml::from_str(text).context("quick.toml")?;
            c.time.end = 1.0e-3;
            c
        } else {
            base.clone()
        };
        let mut outs = Vec::new();
        for stepping in [Stepping::Global, Stepping::Local] {
            cfg.time.stepping = stepping;
            let meshes = build_meshes(&cfg, std::path::Path::new("."))
                .map_err(|e| anyhow::anyhow!("{e}"))?;
            let t = Instant::now();
            let mut states = crate::preload_files::PreloadFiles::new(&cfg.gravity.state_dir);
            let out = run_near(&cfg, &meshes, &mut states, &mut Quiet)
                .map_err(|e| anyhow::anyhow!("{e}"))?;
            let wall = t.elapsed().as_secs_f64();
            println!(
                "example run, {stepping:?} step: time loop {:.1} s ({:.1} s in all), {} element updates, max energy error {:.2e}",
                out.stats.wall_s, wall, out.stats.element_updates, out.stats.max_energy_error
            );
            runs.push(RunRow {
                stepping: format!("{stepping:?}").to_lowercase(),
                wall_s: out.stats.wall_s,
                element_updates: out.stats.element_updates,
                steps: out.stats.steps,
                max_energy_error: out.stats.max_energy_error,
                stage_seconds: out.stats.stage_seconds.clone(),
            });
            outs.push(out);
        }
        let sp = runs[0].wall_s / runs[1].wall_s.max(1e-9);
        local_speedup = Some(sp);
        diffs = sensor_differences(&outs[1], &outs[0]);
        println!("local time stepping: {sp:.2}x faster than the global step");
        let peak = |s: &near_field::sensors::SensorSeries| {
            s.vel.iter().map(|v| v[2].abs()).fold(0.0, f64::max)
        };
        let largest = outs[0].sensors.iter().map(peak).fold(0.0, f64::max);
        for ((n, d), s) in diffs.iter().zip(&outs[0].sensors) {
            let note = if peak(s) < 0.01 * largest {
                " (pulse not arrived: below 1 % of the largest peak)"
            } else {
                ""
            };
            println!("  sensor {n}: vertical velocity relative L2 (local vs global) {d:.4}{note}");
        }
    }
    let report = Report {
        threads,
        triad_gb_per_s_1_thread: bw1,
        triad_gb_per_s: bw,
        kernels,
        thread_speedup_element_stage: sp_es,
        thread_speedup_step_with_contact: sp_step,
        scaling,
        scaling_slope: slope,
        runs,
        local_speedup,
        sensor_rel_l2: diffs,
    };
    if let Some(p) = &a.json {
        crate::study::report::write_json(p, &report)?;
        println!("wrote {}", p.display());
    }
    Ok(())
}

fn cfg_elements(cfg: &NearFieldConfig) -> anyhow::Result<usize> {
    let spec = near_field::run::sector_spec(cfg);
    Ok(near_field::mesh::generate_sector(&spec)
        .map_err(|e| anyhow::anyhow!("{e}"))?
        .tets
        .len())
}
