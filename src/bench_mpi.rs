//! `cosim bench mpi`: the domain decomposition of a model for 2-64 ranks,
//! planned on the real mesh, with the halo each rank would exchange per
//! cycle against the element data it would work through in that cycle.
//!
//! What it does: builds the config's model (no gravity preload: the
//! partition depends on the mesh, the levels and the contact pairs, which
//! the preload barely moves), launches the bead and steps a few cycles so
//! that the bead is in contact and the levels are the impact's, times one
//! element stage and one contact stage on a copy of the state (the relative
//! price of an element and a pair evaluation, [`StepCosts`]), then for each
//! rank count cuts the element order ([`near_field::partition`]), checks the
//! halo plan's invariants against the single-process pair list and models
//! the traffic per cycle. Then the strong scaling: the ranks stepping
//! together under `mpirun` on a smaller model with the global step (`cosim
//! mpi-check`, 1 and 2 ranks of one thread each, the best of a few rounds).
//! Local stepping does not run on several ranks yet.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use near_field::config::Stepping;
use near_field::contact::contact_stage;
use near_field::element_stage::element_stage;
use near_field::partition::{survey, Method, StepCosts, Survey};
use near_field::run::{build_meshes, build_solver};
use serde::Serialize;

/// Arguments of `cosim bench mpi`.
#[derive(clap::Args, Debug)]
pub struct BenchMpiArgs {
    /// The model to partition (a near-field config file).
    #[arg(long, default_value = "examples/full_resolution/cosim.toml")]
    pub config: PathBuf,
    /// Rank counts, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "2,4,8,16,32,64")]
    pub ranks: Vec<usize>,
    /// Cycles (steps under the global step) to run after the launch before
    /// the survey.
    #[arg(long, default_value_t = 3)]
    pub cycles: usize,
    /// Also write the results as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// The strong-scaling model: the ranks step together on it under
    /// `mpirun` (`cosim mpi-check`), 1 and 2 ranks, global step.
    #[arg(long, default_value = "examples/avgr_pumice/quick.toml")]
    pub scaling_config: PathBuf,
    /// Global steps of each scaling run (0 skips the scaling runs).
    #[arg(long, default_value_t = 200)]
    pub scaling_steps: usize,
    /// Rounds of the scaling runs (1 and 2 ranks alternating; the best of
    /// each is kept: the least disturbed on a shared machine).
    #[arg(long, default_value_t = 3)]
    pub scaling_rounds: usize,
}

/// Wall time of `steps` distributed global steps on `ranks` ranks (one
/// thread each), from `cosim mpi-check` under `mpirun`, s.
fn scaling_run(config: &std::path::Path, steps: usize, ranks: usize) -> anyhow::Result<f64> {
    let exe = std::env::current_exe().context("the cosim binary's path")?;
    let out = std::process::Command::new("mpirun")
        .args(["--oversubscribe", "-n", &ranks.to_string()])
        .arg(&exe)
        .args(["mpi-check", "--steps", &steps.to_string(), "--config"])
        .arg(config)
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .env("RAYON_NUM_THREADS", "1")
        .output()
        .context("run mpirun (Open MPI's launcher; scripts/setup.sh installs openmpi-bin)")?;
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    if !out.status.success() {
        anyhow::bail!(
            "mpirun -n {ranks} cosim mpi-check failed: {text}{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    // "... ({t} s on {n} ranks, ..."
    let key = format!(" s on {ranks} ranks");
    let line = text
        .lines()
        .find(|l| l.contains("distributed steps: every rank") && l.contains(&key))
        .ok_or_else(|| anyhow::anyhow!("mpi-check printed no timing: {text}"))?;
    let before = &line[..line.find(&key).unwrap()];
    let t = before.rsplit('(').next().unwrap_or("").trim();
    t.parse::<f64>()
        .with_context(|| format!("read the time in: {line}"))
}

#[derive(Debug, Serialize)]
struct Row {
    method: &'static str,
    ranks: usize,
    imbalance: f64,
    cut_pairs: usize,
    live_pairs: usize,
    max_ghost_elements: usize,
    max_ghost_nodes: usize,
    max_peers: usize,
    halo_bytes_per_cycle: f64,
    node_halo_fraction: f64,
    element_bytes_per_cycle: f64,
    halo_ratio: f64,
    worst_rank_ratio: f64,
    redundant_fraction: f64,
}

#[derive(Debug, Serialize)]
struct Report {
    config: String,
    elements: usize,
    nodes: usize,
    stepping: String,
    top_level: usize,
    simulated_time_s: f64,
    element_seconds: f64,
    pair_seconds: f64,
    rows: Vec<Row>,
    strong_scaling: Option<Scaling>,
}

#[derive(Debug, Serialize)]
struct Scaling {
    config: String,
    steps: usize,
    one_rank_s: f64,
    two_ranks_s: f64,
    speedup: f64,
}

fn row(method: Method, ranks: usize, sv: &Survey) -> Row {
    let t = &sv.traffic;
    Row {
        method: method.name(),
        ranks,
        imbalance: sv.partition.imbalance(),
        cut_pairs: sv.cut_pairs,
        live_pairs: sv.live_pairs,
        max_ghost_elements: t.iter().map(|r| r.ghost_elements).max().unwrap_or(0),
        max_ghost_nodes: t.iter().map(|r| r.ghost_nodes).max().unwrap_or(0),
        max_peers: t.iter().map(|r| r.peers).max().unwrap_or(0),
        halo_bytes_per_cycle: t.iter().map(|r| r.halo_bytes).sum(),
        node_halo_fraction: t.iter().map(|r| r.node_halo_bytes).sum::<f64>()
            / t.iter()
                .map(|r| r.halo_bytes)
                .sum::<f64>()
                .max(f64::MIN_POSITIVE),
        element_bytes_per_cycle: t.iter().map(|r| r.element_bytes).sum(),
        halo_ratio: sv.halo_ratio(),
        worst_rank_ratio: sv.worst_rank_ratio(),
        redundant_fraction: sv.redundant_fraction(),
    }
}

/// Best wall time of `f` over `rounds` calls, s.
fn best_of(rounds: usize, mut f: impl FnMut()) -> f64 {
    (0..rounds)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Run the benchmark.
pub fn run(a: BenchMpiArgs) -> anyhow::Result<()> {
    let loaded = crate::config_file::load(Some(&a.config))?;
    let mut cfg = loaded.config;
    cfg.gravity.enabled = false;
    let t0 = Instant::now();
    let meshes = build_meshes(&cfg, &loaded.dir)
        .map_err(|e| anyhow::anyhow!("{}: {e}", a.config.display()))?;
    let mut s = build_solver(&cfg, &meshes);
    s.launch_impactor(cfg.impactor.velocity, cfg.impactor.radius);
    if cfg.time.stepping == Stepping::Local {
        s.enable_local_stepping(cfg.time.max_level, near_field::run::cycle_cap(&cfg));
    }
    for _ in 0..a.cycles {
        s.step()
            .map_err(|b| anyhow::anyhow!("{}: {b}", a.config.display()))?;
    }
    let top = s.local.as_ref().map(|m| m.top).unwrap_or(0);
    println!(
        "cosim bench mpi: {} ({} elements, {} nodes, {} stepping, top level {top}), set up and {} cycles in {:.1} s, at t = {:.3e} s",
        a.config.display(),
        s.model.n_elems(),
        s.model.n_nodes(),
        if s.local.is_some() { "local" } else { "global" },
        a.cycles,
        t0.elapsed().as_secs_f64(),
        s.time
    );
    // The prices of an element and a pair evaluation, on a copy of the state.
    let (mut m2, mut c2) = (s.model.clone(), s.contact.clone());
    let dt = s.dt;
    let ne = m2.n_elems();
    let t_elem = best_of(3, || {
        element_stage(&mut m2, dt);
    }) / ne as f64;
    let live = s.contact.live.iter().filter(|&&l| l != 0).count().max(1);
    let t_pair = best_of(3, || {
        contact_stage(&m2, &mut c2, dt);
    }) / live as f64;
    drop((m2, c2));
    println!(
        "measured prices: {:.1} ns an element evaluation, {:.1} ns a pair evaluation ({} live pairs)",
        t_elem * 1e9,
        t_pair * 1e9,
        live
    );
    let costs = StepCosts {
        element: t_elem,
        pair: t_pair,
    };
    println!(
        "{:>9} {:>5} {:>9} {:>9} {:>8} {:>9} {:>6} {:>11} {:>6} {:>11} {:>7} {:>7} {:>9}",
        "method",
        "ranks",
        "imbalance",
        "cut pairs",
        "ghost el",
        "ghost nd",
        "peers",
        "halo MB/cy",
        "nodes",
        "elem MB/cy",
        "ratio",
        "worst",
        "redundant"
    );
    let mut rows = Vec::new();
    for (method, &r) in [Method::CurveCuts, Method::Bisection]
        .into_iter()
        .flat_map(|m| a.ranks.iter().map(move |r| (m, r)))
    {
        let sv = survey(&s, r, costs, method)
            .map_err(|e| anyhow::anyhow!("{} {r} ranks: {e}", method.name()))?;
        let w = row(method, r, &sv);
        println!(
            "{:>9} {:>5} {:>9.3} {:>9} {:>8} {:>9} {:>6} {:>11.3} {:>5.0}% {:>11.3} {:>6.1}% {:>6.1}% {:>8.1}%",
            w.method,
            r,
            w.imbalance,
            w.cut_pairs,
            w.max_ghost_elements,
            w.max_ghost_nodes,
            w.max_peers,
            w.halo_bytes_per_cycle / 1e6,
            100.0 * w.node_halo_fraction,
            w.element_bytes_per_cycle / 1e6,
            100.0 * w.halo_ratio,
            100.0 * w.worst_rank_ratio,
            100.0 * w.redundant_fraction
        );
        rows.push(w);
    }
    for w in rows.iter().filter(|w| w.ranks == 64) {
        println!(
            "halo traffic at 64 ranks ({}): {:.1} % of the element data per cycle (all ranks), {:.1} % on the worst rank (target: under 10 %)",
            w.method,
            100.0 * w.halo_ratio,
            100.0 * w.worst_rank_ratio
        );
    }
    let mut strong = None;
    if a.scaling_steps > 0 {
        let (mut t1, mut t2) = (f64::INFINITY, f64::INFINITY);
        for _ in 0..a.scaling_rounds {
            t1 = t1.min(scaling_run(&a.scaling_config, a.scaling_steps, 1)?);
            t2 = t2.min(scaling_run(&a.scaling_config, a.scaling_steps, 2)?);
        }
        println!(
            "strong scaling, {} global steps of {} (best of {}): 1 rank {t1:.3} s, 2 ranks {t2:.3} s, speed-up {:.2}",
            a.scaling_steps,
            a.scaling_config.display(),
            a.scaling_rounds,
            t1 / t2
        );
        strong = Some(Scaling {
            config: a.scaling_config.display().to_string(),
            steps: a.scaling_steps,
            one_rank_s: t1,
            two_ranks_s: t2,
            speedup: t1 / t2,
        });
    }
    if let Some(p) = &a.json {
        let rep = Report {
            config: a.config.display().to_string(),
            elements: s.model.n_elems(),
            nodes: s.model.n_nodes(),
            stepping: if s.local.is_some() { "local" } else { "global" }.into(),
            top_level: top,
            simulated_time_s: s.time,
            element_seconds: t_elem,
            pair_seconds: t_pair,
            rows,
            strong_scaling: strong,
        };
        let text = serde_json::to_string_pretty(&rep)?;
        crate::atomic_file::write_atomic(p, text.as_bytes())
            .with_context(|| format!("write {}", p.display()))?;
    }
    Ok(())
}
