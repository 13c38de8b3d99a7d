//! `cosim mpi-check`: the domain decomposition's exchanges run over MPI on
//! a real model, checked bit for bit against the single process.
//!
//! Started under `mpirun -n N`, every rank builds the same model, launches
//! the bead and takes the same global steps (each rank on the whole model:
//! the ranks do not step together yet). Then each rank keeps only what it
//! would hold in a distributed run ([`forget_unowned`]: everything else is
//! overwritten with NaN), receives its ghost nodes and the forces of the
//! pairs that load its nodes over MPI ([`exchange_nodes`],
//! [`exchange_pair_forces`]), and forms the load of every node it owns as
//! the solver's gather does ([`node_load`]). Each load must equal the
//! single process's bit for bit, and each ghost node its owner's; rank 0
//! prints the totals, and the command fails when any rank differs.

use std::path::PathBuf;

use near_field::config::Stepping;
use near_field::partition::{
    exchange_nodes, exchange_pair_forces, forget_unowned, survey, Method, StepCosts,
};
use near_field::run::{build_meshes, build_solver};
use near_field::solver::node_load;
use ranks::{MpiRanks, Ranks};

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
    for _ in 0..a.steps {
        s.step().map_err(|b| anyhow::anyhow!("rank {me}: {b}"))?;
    }
    let method = match a.method {
        CheckMethod::Curve => Method::CurveCuts,
        CheckMethod::Bisection => Method::Bisection,
    };
    let costs = StepCosts {
        element: 1.0,
        pair: 0.5,
    };
    let sv = survey(&s, size, costs, method).map_err(|e| anyhow::anyhow!("rank {me}: {e}"))?;
    let rp = &sv.plan.ranks[me];
    let reference: Vec<[f64; 3]> = rp
        .owned_nodes
        .iter()
        .map(|&n| node_load(&s.model, &s.contact, n as usize).0)
        .collect();
    let (x_ref, v_ref) = (s.model.nodes.x.clone(), s.model.nodes.v.clone());
    // Keep only this rank's share, then fill in the halo over MPI.
    let (mut m, mut c) = (s.model.clone(), s.contact.clone());
    {
        let nodes = &mut m.nodes;
        forget_unowned(
            rp,
            &sv.plan.node_owner,
            &mut nodes.x,
            &mut nodes.v,
            &mut m.elems.force,
            &mut c.forces,
        );
    }
    exchange_nodes(&mut world, rp, &mut m.nodes.x, &mut m.nodes.v)?;
    exchange_pair_forces(&mut world, rp, &mut c.forces)?;
    let same = |a: &[f64; 3], b: &[f64; 3]| a.map(f64::to_bits) == b.map(f64::to_bits);
    let mut wrong_loads = 0usize;
    for (k, &n) in rp.owned_nodes.iter().enumerate() {
        if !same(&node_load(&m, &c, n as usize).0, &reference[k]) {
            wrong_loads += 1;
        }
    }
    let wrong_ghosts = rp
        .ghost_nodes
        .iter()
        .filter(|&&n| {
            let n = n as usize;
            !same(&m.nodes.x[n], &x_ref[n]) || !same(&m.nodes.v[n], &v_ref[n])
        })
        .count();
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
            "mpi-check: {size} ranks ({}), {} nodes owned, {} ghost nodes and {} pair forces received; imbalance {:.3}, {} of {} live pairs cut",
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
    if bad.is_empty() {
        Ok(())
    } else {
        anyhow::bail!("rank {me}: the exchanged state differs from the single process's")
    }
}
