//! `cosim mpi-check`: the domain decomposition's exchanges run over MPI on
//! a real model, checked bit for bit against the single process.
//!
//! Started under `mpirun -n N`, every rank builds the same model, launches
//! the bead and takes the same global steps (each rank on the whole model:
//! the ranks do not step together yet). Then each rank keeps only what it
//! would hold in a distributed run (everything else is
//! overwritten with NaN), receives its ghost nodes and the forces of the
//! pairs that load its nodes over MPI, and forms the load of every node it
//! owns as the solver's gather does ([`halo_check`]). Each load must equal the
//! single process's bit for bit, and each ghost node its owner's.
//!
//! Then the ranks step together ([`Distributed`]): from the same launch, the
//! same number of global steps, each rank its share, the halo over MPI;
//! after a [`Distributed::synchronise`] every rank's whole model (positions,
//! velocities, pressures, the next step) must be the single process's bit
//! for bit. Rank 0 prints the totals and the wall time of both runs, and
//! the command fails when any rank differs.

use std::path::PathBuf;

use near_field::config::Stepping;
use near_field::partition::{halo_check, partition_for, survey, Distributed, Method, StepCosts};
use near_field::run::{build_meshes, build_solver};
use ranks::{MpiRanks, Ranks};
use std::time::Instant;

/// How the check cuts the model.
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum CheckMethod {
    /// Contiguous ranges of the space-filling-curve order.
    Curve,
    /// Recursive coordinate bisection.
    Bisection,
}

/// Arguments of `cosim mpi-check`.
#[derive(clap::Args, Debug)]
pub struct MpiCheckArgs {
    /// The model (a near-field config file; gravity is switched off).
    #[arg(long, default_value = "examples/avgr_pumice/quick.toml")]
    pub config: PathBuf,
    /// Steps after the launch before the check (global step).
    #[arg(long, default_value_t = 40)]
    pub steps: usize,
    /// How the elements are cut.
    #[arg(long, value_enum, default_value_t = CheckMethod::Bisection)]
    pub method: CheckMethod,
}

/// Run the check on the ranks of this MPI job.
pub fn run(a: MpiCheckArgs) -> anyhow::Result<()> {
    let mut world =
        MpiRanks::init().ok_or_else(|| anyhow::anyhow!("MPI was initialised already"))?;
    let (me, size) = (world.rank(), world.size());
    let loaded = crate::config_file::load(Some(&a.config))?;
    let mut cfg = loaded.config;
    cfg.gravity.enabled = false;
    cfg.time.stepping = Stepping::Global;
    let meshes = build_meshes(&cfg, &loaded.dir)
        .map_err(|e| anyhow::anyhow!("{}: {e}", a.config.display()))?;
    let mut s = build_solver(&cfg, &meshes);
    s.launch_impactor(cfg.impactor.velocity, cfg.impactor.radius);
    let start = s.clone();
    let t0 = Instant::now();
    for _ in 0..a.steps {
        s.step().map_err(|b| anyhow::anyhow!("rank {me}: {b}"))?;
    }
    let single_s = t0.elapsed().as_secs_f64();
    let method = match a.method {
        CheckMethod::Curve => Method::CurveCuts,
        CheckMethod::Bisection => Method::Bisection,
    };
    let costs = StepCosts::measured_default();
    let sv = survey(&s, size, costs, method).map_err(|e| anyhow::anyhow!("rank {me}: {e}"))?;
    let rp = &sv.plan.ranks[me];
    let (wrong_loads, wrong_ghosts) = halo_check(&mut world, &sv.plan, &s, false)?;
    let same = |a: &[f64; 3], b: &[f64; 3]| a.map(f64::to_bits) == b.map(f64::to_bits);
    let mine = [
        rp.owned_nodes.len() as f64,
        wrong_loads as f64,
        rp.ghost_nodes.len() as f64,
        wrong_ghosts as f64,
        rp.pairs_in.len() as f64,
    ];
    let all = world.all_gather(&mine)?;
    let total = |i: usize| all.iter().map(|v| v[i]).sum::<f64>() as usize;
    let bad: Vec<usize> = (0..size)
        .filter(|&r| all[r][1] > 0.0 || all[r][3] > 0.0)
        .collect();
    if me == 0 {
        println!(
            "mpi-check: {size} ranks ({}), {} nodes owned, {} ghost nodes and {} pair sides received; imbalance {:.3}, {} of {} live pairs cut",
            method.name(),
            total(0),
            total(2),
            total(4),
            sv.partition.imbalance(),
            sv.cut_pairs,
            sv.live_pairs
        );
        if bad.is_empty() {
            println!("mpi-check: every owned node's load and every ghost node is bitwise the single process's");
        } else {
            println!(
                "mpi-check: {} node loads and {} ghost nodes differ from the single process's, on ranks {bad:?}",
                total(1),
                total(3)
            );
        }
    }
    if !bad.is_empty() {
        anyhow::bail!("rank {me}: the exchanged state differs from the single process's");
    }
    // The ranks stepping together from the same launch.
    let part = partition_for(&start, size, costs, method)
        .map_err(|e| anyhow::anyhow!("rank {me}: {e}"))?;
    let mut d_s = start.clone();
    let mut d = Distributed::new(me, part, &d_s);
    let t0 = Instant::now();
    for _ in 0..a.steps {
        d.step(&mut world, &mut d_s)?;
    }
    let dist_s = t0.elapsed().as_secs_f64();
    let tm = d.timers;
    if me == 0 {
        println!(
            "mpi-check: rank 0's stages: nodes {:.3} s, elements {:.3} s, broad phase {:.3} s ({} updates, new plans {:.3} s), contact {:.3} s, halo {:.3} s, gather {:.3} s",
            tm.nodes, tm.elements, tm.broad_phase, tm.refreshes, tm.replan, tm.contact, tm.exchange, tm.gather
        );
    }
    d.synchronise(&mut world, &mut d_s)?;
    let differ =
        |x: &[[f64; 3]], y: &[[f64; 3]]| x.iter().zip(y).filter(|(p, q)| !same(p, q)).count();
    let wrong = differ(&d_s.model.nodes.x, &s.model.nodes.x)
        + differ(&d_s.model.nodes.v, &s.model.nodes.v)
        + d_s
            .model
            .elems
            .pressure
            .iter()
            .zip(&s.model.elems.pressure)
            .filter(|(p, q)| p.to_bits() != q.to_bits())
            .count()
        + (d_s.dt.to_bits() != s.dt.to_bits()) as usize;
    let all = world.all_gather(&[wrong as f64, dist_s])?;
    let wrong_ranks: Vec<usize> = (0..size).filter(|&r| all[r][0] > 0.0).collect();
    let slowest = all.iter().map(|v| v[1]).fold(0.0, f64::max);
    if me == 0 {
        if wrong_ranks.is_empty() {
            println!(
                "mpi-check: {} distributed steps: every rank's model is bitwise the single process's ({:.3} s on {size} ranks, {:.3} s on one process)",
                a.steps, slowest, single_s
            );
        } else {
            println!("mpi-check: {} distributed steps: ranks {wrong_ranks:?} differ from the single process", a.steps);
        }
    }
    if wrong_ranks.is_empty() {
        Ok(())
    } else {
        anyhow::bail!("rank {me}: the distributed steps differ from the single process's")
    }
}
