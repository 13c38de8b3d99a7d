//! `cosim run`: the co-simulation.
//!
//! With both stages (the default) the far field runs as a second process of the
//! same binary (`cosim run --stage far --live RUN_ID --out DIR`, spawned from
//! `std::env::current_exe()`), fed live over the coupler by the near field in
//! this process. The far field writes `DIR/far.h5` (its own file: the near field
//! has `run.h5` open meanwhile, and HDF5 locks files); when both are done,
//! `/source` is copied from it into `DIR/run.h5`, so a live run's folder looks
//! like one whose far field was replayed. No `HDF5_USE_FILE_LOCKING` override is
//! needed: the two processes never open the same file at the same time, and the
//! child is spawned before this process opens any HDF5 or iceoryx2 file, so it
//! inherits no descriptor (a lock held by an inherited descriptor would outlive
//! this process's own close, and an inherited iceoryx2 node would hide this
//! process's death from the far field).

use crate::config_file::{self, LoadedConfig};
use crate::far_live::FAR_FILE;
use crate::live_stream::LiveSink;
use anyhow::{bail, Context};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

/// Arguments of `cosim run`.
#[derive(clap::Args, Debug)]
#[command(after_help = "\
Both stages (the default) run as two processes: the near field here, the far field as a \
child fed live over shared memory (iceoryx2). The near field records every coupling sample \
into DIR/run.h5 whatever happens to the far field: if the far field dies, the near field \
finishes and says how to replay (`cosim run --stage far --replay DIR/run.h5 --out DIR`); if \
the near field dies, the far field writes the partial source, marked incomplete, to DIR/far.h5.

To run the two stages by hand on two terminals, give both the same run id and config:
  cosim run --stage near --live myrun --config F --out DIR
  cosim run --stage far  --live myrun --config F --out DIR
The far field then writes DIR/far.h5 (with /source) and DIR/source.png.")]
pub struct RunArgs {
    /// Config file (TOML); the embedded default when absent. The live far field
    /// checks the stream's coupling interval, end time and medium against it and
    /// takes the impactor and the sector angle from it.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "runs/latest")]
    pub out: PathBuf,
    /// Run one stage only (`near`, `far`), or both (the default).
    #[arg(long, value_parser = ["near", "far", "both"], default_value = "both")]
    pub stage: String,
    /// With `--stage far`: replay the coupling data recorded in this run file.
    #[arg(long, conflicts_with = "live")]
    pub replay: Option<PathBuf>,
    /// The live stream's run id (A-Z a-z 0-9 _ - ., at most 64 characters). With
    /// `--stage far`: receive the near field of run RUN_ID live (started by hand,
    /// e.g. on another terminal, or by `cosim run`); with `--stage near`: publish
    /// the run live under RUN_ID without starting a far field; with both stages:
    /// use RUN_ID instead of a unique one (process id and time).
    #[arg(long, value_name = "RUN_ID")]
    pub live: Option<String>,
    /// Set by `cosim run` on its far-field child: exit when standard input
    /// closes before the handshake (the parent is gone).
    #[arg(long, hide = true)]
    pub exit_with_parent: bool,
    /// Step the near field on this many processes (MPI ranks) together:
    /// `cosim run` starts itself under `mpirun -n RANKS` (Open MPI's
    /// launcher, which `scripts/setup.sh` installs) and waits for it, each
    /// rank with its share of the cores (`RAYON_NUM_THREADS`, unless set).
    /// The results are the single process's bit for bit. More than one rank
    /// needs the global step (`time.stepping = "global"`); `docs/scale_out.md`
    /// says more.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub ranks: u32,
}

/// `cosim run --ranks N` (N > 1, not under a launcher already): the same
/// command under `mpirun -n N`, waited for.
fn run_under_mpirun(a: &RunArgs) -> anyhow::Result<()> {
    if a.stage == "far" {
        bail!("`--ranks` is for the near field: `--stage far` runs on one process");
    }
    let n = a.ranks as usize;
    let exe = std::env::current_exe().context("the cosim binary's path")?;
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let mut cmd = Command::new("mpirun");
    if n > cores {
        // More ranks than cores: Open MPI refuses without this.
        cmd.arg("--oversubscribe");
    }
    cmd.args(["-n", &n.to_string()]).arg(&exe).arg("run");
    if let Some(c) = &a.config {
        cmd.arg("--config").arg(c);
    }
    cmd.arg("--out").arg(&a.out).args(["--stage", &a.stage]);
    if let Some(id) = &a.live {
        cmd.args(["--live", id]);
    }
    if std::env::var_os("RAYON_NUM_THREADS").is_none() {
        cmd.env("RAYON_NUM_THREADS", (cores / n).max(1).to_string());
    }
    let status = cmd.status().with_context(|| {
        format!(
            "cannot start `mpirun -n {n}` (Open MPI's launcher: `scripts/setup.sh` installs openmpi-bin; \
             or run without `--ranks`)"
        )
    })?;
    if !status.success() {
        bail!(
            "the near field on {n} ranks failed (`mpirun -n {n}` exited with {status}); the ranks' messages are above"
        );
    }
    Ok(())
}

/// The launcher's variables that say a process is a rank of an MPI job,
/// `(size, rank)`, in the order they are read: Open MPI's, then the PMI ones
/// of MPICH-style launchers.
const LAUNCHER_RANK_VARS: [(&str, &str); 2] = [
    ("OMPI_COMM_WORLD_SIZE", "OMPI_COMM_WORLD_RANK"),
    ("PMI_SIZE", "PMI_RANK"),
];

/// The rank and size of this process's MPI job from the launcher's
/// environment, when started by `mpirun` with more than one rank.
fn mpi_job() -> Option<(usize, usize)> {
    let get = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<usize>().ok());
    let size = LAUNCHER_RANK_VARS.iter().find_map(|(k, _)| get(k))?;
    let rank = LAUNCHER_RANK_VARS.iter().find_map(|(_, k)| get(k))?;
    (size > 1).then_some((rank, size))
}

/// This process's place in the MPI job.
fn mpi_ranks() -> anyhow::Result<ranks::MpiRanks> {
    ranks::MpiRanks::init().ok_or_else(|| anyhow::anyhow!("MPI was initialised already"))
}

/// Run.
pub fn run(a: RunArgs) -> anyhow::Result<()> {
    let job = mpi_job();
    if a.ranks > 1 && job.is_none() {
        return run_under_mpirun(&a);
    }
    if let Some((rank, size)) = job {
        if a.ranks > 1 && a.ranks as usize != size {
            bail!(
                "`--ranks {}` under a launcher that started {size} ranks: leave `--ranks` out under mpirun",
                a.ranks
            );
        }
        if a.stage == "far" {
            bail!("`--stage far` runs on one process: start it without mpirun");
        }
        if rank > 0 {
            let cfg = config_file::load(a.config.as_deref())?;
            let mut world = mpi_ranks()?;
            return crate::near_stage::run_near_follower(&cfg, &mut world);
        }
    }
    match a.stage.as_str() {
        "far" => match (&a.replay, &a.live) {
            (Some(r), _) => crate::far_stage::run_replay(r, &a.out),
            (None, Some(id)) => {
                let cfg = config_file::load(a.config.as_deref())?;
                crate::far_live::run_live(id, &a.out, &cfg, a.exit_with_parent)
            }
            (None, None) => bail!(
                "`--stage far` needs `--replay RUN.h5` (a recorded run) or `--live RUN_ID` (a near field streaming now)"
            ),
        },
        "near" => {
            if a.replay.is_some() {
                bail!("`--replay` is for `--stage far`");
            }
            let cfg = config_file::load(a.config.as_deref())?;
            match &a.live {
                Some(id) => {
                    let mut sink = live_sink(id, &cfg, HAND_STARTED_WAIT)?;
                    let config = a
                        .config
                        .as_ref()
                        .map(|c| format!(" --config {}", c.display()))
                        .unwrap_or_default();
                    eprintln!(
                        "near field: streaming live as run {id:?}; start the far field (within {} min of the handshake, after the preload) with `cosim run --stage far --live {id}{config} --out DIR`",
                        HAND_STARTED_WAIT.as_secs() / 60
                    );
                    near_on_ranks(&cfg, &a.out, Some(&mut sink))?;
                }
                None => {
                    near_on_ranks(&cfg, &a.out, None)?;
                }
            }
            Ok(())
        }
        _ => {
            if a.replay.is_some() {
                bail!("`--replay` is for `--stage far`");
            }
            let cfg = config_file::load(a.config.as_deref())?;
            let id = a.live.clone().unwrap_or_else(unique_run_id);
            run_both(&cfg, a.config.as_deref(), &a.out, &id)
        }
    }
}

/// The near field here, on the ranks of the MPI job when there is one (this
/// process is then rank 0).
fn near_on_ranks(
    cfg: &LoadedConfig,
    out: &Path,
    sink: Option<&mut dyn crate::near_stage::CouplingSink>,
) -> anyhow::Result<crate::near_stage::NearOutcome> {
    match mpi_job() {
        Some(_) => crate::near_stage::run_near_on(cfg, out, sink, &mut mpi_ranks()?),
        None => crate::near_stage::run_near(cfg, out, sink),
    }
}

/// A unique run id: process id and the time in microseconds.
fn unique_run_id() -> String {
    let us = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_micros())
        .unwrap_or(0);
    format!("cosim-{}-{us}", std::process::id())
}

/// How long `--stage near --live` waits at its handshake for a far field that a
/// user starts by hand (the coupler's default, 60 s, is for the child that
/// `cosim run` starts itself, which is waiting already).
const HAND_STARTED_WAIT: Duration = Duration::from_secs(600);

/// The live sink for run `id` with the config's coupling interval and end time;
/// it waits up to `connect` for a far field at the handshake.
fn live_sink(id: &str, cfg: &LoadedConfig, connect: Duration) -> anyhow::Result<LiveSink> {
    LiveSink::create(
        id,
        cfg.config.coupling.interval,
        cfg.config.time.end,
        coupler::Options {
            connect_timeout: connect,
            ..coupler::Options::default()
        },
    )
}

/// Both stages: the far field as a child process on the live stream, the near
/// field here. Fails if either stage failed, naming both.
fn run_both(cfg: &LoadedConfig, config: Option<&Path>, out: &Path, id: &str) -> anyhow::Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let far = out.join(FAR_FILE);
    if far.exists() {
        std::fs::remove_file(&far)
            .with_context(|| format!("cannot remove the old {}", far.display()))?;
    }
    let exe = std::env::current_exe().context("cannot find the cosim executable")?;
    let mut cmd = Command::new(exe);
    cmd.args([
        "run",
        "--stage",
        "far",
        "--live",
        id,
        "--exit-with-parent",
        "--out",
    ])
    .arg(out);
    if let Some(c) = config {
        let abs = std::fs::canonicalize(c)
            .with_context(|| format!("cannot find config file {}", c.display()))?;
        cmd.arg("--config").arg(abs);
    }
    // Under mpirun (this is rank 0) the child is no rank of the job: it must
    // not read the launcher's rank variables as its own.
    for (size, rank) in LAUNCHER_RANK_VARS {
        cmd.env_remove(size).env_remove(rank);
    }
    // Its stdin is a pipe from here: it closes when this process ends, however.
    cmd.stdin(Stdio::piped());
    let mut child = cmd.spawn().context("cannot start the far-field process")?;
    let mut sink = match live_sink(id, cfg, coupler::Options::default().connect_timeout) {
        Ok(s) => s,
        Err(e) => {
            // No stream: stop the child (ours, by its handle) and fall back to
            // the near field followed by a replay of its recording.
            let _ = child.kill();
            let _ = child.wait();
            eprintln!(
                "warning: {e:#}; running the near field alone, then the far field on its recording"
            );
            let path = near_on_ranks(cfg, out, None)?.path;
            return crate::far_stage::run_replay(&path, out);
        }
    };
    let near = near_on_ranks(cfg, out, Some(&mut sink));
    // Release the services and tell a child still waiting for the handshake
    // that none will come.
    drop(sink);
    drop(child.stdin.take());
    let status = child.wait().context("waiting for the far-field process")?;
    let run = out.join("run.h5");
    // The child wrote far.h5 (whole, or partial and marked incomplete): put its
    // /source into the run file, now that both processes have closed theirs.
    let merged = if far.exists() && run.exists() {
        Some(copy_source(&far, &run))
    } else {
        None
    };
    match (near, status.success()) {
        (Ok(_), true) => {
            match merged {
                Some(Ok(())) => {}
                Some(Err(e)) => return Err(e),
                None => bail!(
                    "the far field ended without writing {}; replay with `cosim run --stage far --replay {} --out {}`",
                    far.display(),
                    run.display(),
                    out.display()
                ),
            }
            Ok(())
        }
        (Ok(_), false) => bail!(
            "the far-field process failed ({status}); the near field's run file is complete: replay with `cosim run --stage far --replay {} --out {}`",
            run.display(),
            out.display()
        ),
        (Err(e), ok) => {
            let far_note = if ok {
                "the far-field process finished".to_string()
            } else {
                format!("the far-field process failed too ({status})")
            };
            Err(anyhow::anyhow!("{e:#}; {far_note}"))
        }
    }
}

/// Copy `/source` of `far` into `run` (replacing one that is there).
fn copy_source(far: &Path, run: &Path) -> anyhow::Result<()> {
    let src = hdf5::File::open(far).with_context(|| format!("cannot open {}", far.display()))?;
    let g = src
        .group("source")
        .with_context(|| format!("{}: no /source", far.display()))?;
    let dst =
        hdf5::File::open_rw(run).with_context(|| format!("cannot write {}", run.display()))?;
    if dst.member_names()?.iter().any(|n| n == "source") {
        dst.unlink("source")?;
    }
    g.copy_to(&dst, "source").with_context(|| {
        format!(
            "copying /source from {} into {}",
            far.display(),
            run.display()
        )
    })?;
    Ok(())
}
