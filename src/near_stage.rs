//! The near-field stage as `cosim run --stage near` runs it: meshes, the run
//! with progress on a terminal (quiet otherwise), the run file, snapshots and
//! a log.

use crate::config_file::LoadedConfig;
use crate::runfile::RunFile;
use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use near_field::coupling_surface::{CouplingSample, CouplingSurface};
use near_field::model::Body;
use near_field::run::{build_meshes, Progress, RunObserver};
use near_field::solver::Solver;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};

/// Something else that wants every coupling sample (the live stream).
pub trait CouplingSink {
    /// Called once, before the first sample, with the surfaces.
    fn begin(&mut self, surfaces: &[CouplingSurface], medium: Medium) -> anyhow::Result<()>;
    /// One sample of surface `k`.
    fn sample(&mut self, k: usize, time: f64, s: &CouplingSample) -> anyhow::Result<()>;
    /// The run ended (`complete` or not).
    fn end(&mut self, complete: bool, reason: &str) -> anyhow::Result<()>;
}

/// Linear medium just outside the coupling surfaces.
#[derive(Clone, Copy, Debug)]
pub struct Medium {
    /// Lame lambda, Pa.
    pub lambda: f64,
    /// Shear modulus, Pa.
    pub mu: f64,
    /// Density, kg/m^3.
    pub rho: f64,
}

/// The elastic medium of the coupling region: the heap's Lame constants as
/// its waves see them ([`near_field::config::TargetConfig::heap_lame`]: in
/// discrete mode the P-wave and shear moduli from the heap's measured P and S
/// speeds, the same numbers as the outer continuum's), and its density. A
/// validated config always has them (validation asks for
/// `target.continuum_stiffness` where the heap's speeds were not measured).
pub fn coupling_medium(c: &near_field::config::NearFieldConfig) -> Medium {
    let t = &c.target;
    let [lambda, mu] = t.heap_lame(c.contact.penalty_factor).unwrap_or_else(|| {
        panic!(
            "contact.penalty_factor {}: no measured heap moduli (validate the config first: it asks for target.continuum_stiffness)",
            c.contact.penalty_factor
        )
    });
    Medium {
        lambda,
        mu,
        rho: t.density,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use near_field::config::TargetMode;

    /// The coupling medium's constants are the heap's measured ones: at the
    /// default penalty 5.5 the heap's P and S speeds are 0.8545 and 0.890 of
    /// the continuum's (`near_field::outer_continuum::MEASURED_P_RATIO`,
    /// `MEASURED_S_RATIO`, from `near_field/tests/verify_waves.rs`), so with
    /// K = G = 10 MPa: mu = 0.890^2 x 10 MPa = 7.921 MPa and lambda + 2 mu =
    /// 0.8545^2 x 23.33 MPa = 17.04 MPa, lambda = 1.196 MPa (the issue's
    /// "1.20 MPa measured"), k = lambda / (lambda + 2 mu) = 0.0702.
    #[test]
    fn coupling_medium_is_the_heaps_measured_one() {
        let c = crate::config_file::load(None).unwrap().config;
        let m = coupling_medium(&c);
        let (k, g) = (10.0e6, 10.0e6);
        let mu = 0.890_f64.powi(2) * g;
        let p_mod = 0.8545_f64.powi(2) * (k + 4.0 / 3.0 * g);
        assert!((m.mu - mu).abs() < 1e-9 * mu, "{} vs {mu}", m.mu);
        assert!(
            (m.lambda - (p_mod - 2.0 * mu)).abs() < 1e-6 * p_mod,
            "{} vs {}",
            m.lambda,
            p_mod - 2.0 * mu
        );
        assert!((m.lambda - 1.196e6).abs() < 2e3, "{}", m.lambda);
        let kf = m.lambda / (m.lambda + 2.0 * m.mu);
        assert!((kf - 0.0702).abs() < 5e-4, "{kf}");
        // The outer continuum's factors give the same P-wave and shear moduli.
        let mut far = c.clone();
        far.target.continuum_beyond = Some(0.3);
        let [g_k, g_g] = far.target.outer_moduli(far.contact.penalty_factor).unwrap();
        assert!((g_k * k + 4.0 / 3.0 * g_g * g - (m.lambda + 2.0 * m.mu)).abs() < 1e-6 * p_mod);
        assert!((g_g * g - m.mu).abs() < 1e-9 * mu);
        // Continuum mode: the material's own constants.
        let mut cm = c;
        cm.target.mode = TargetMode::Continuum;
        let m = coupling_medium(&cm);
        assert!((m.mu - g).abs() < 1e-9 && (m.lambda - (k - 2.0 / 3.0 * g)).abs() < 1e-6);
    }
}

struct Observer<'a> {
    file: RunFile,
    sink: Option<&'a mut dyn CouplingSink>,
    bar: Option<ProgressBar>,
    log: std::fs::File,
    tty: bool,
    out: PathBuf,
    snaps: Vec<(f64, String)>,
    sink_failed: Option<String>,
    begun: bool,
    medium: Medium,
}

impl RunObserver for Observer<'_> {
    fn begin(&mut self, surfaces: &[CouplingSurface]) -> Result<(), String> {
        self.begun = true;
        let m = self.medium;
        self.file
            .begin_coupling(surfaces, m.lambda, m.mu, m.rho)
            .map_err(|e| format!("{e:#}"))?;
        if let Some(sk) = self.sink.as_mut() {
            if let Err(e) = sk.begin(surfaces, m) {
                let msg = format!("far field handshake failed: {e:#}");
                self.sink_failed = Some(msg.clone());
                self.log(&msg);
            }
        }
        Ok(())
    }

    fn coupling_sample(
        &mut self,
        surface: usize,
        time: f64,
        sample: &CouplingSample,
    ) -> Result<(), String> {
        self.file
            .append_coupling(surface, time, sample)
            .map_err(|e| format!("{e:#}"))?;
        if self.sink_failed.is_none() {
            if let Some(s) = self.sink.as_mut() {
                if let Err(e) = s.sample(surface, time, sample) {
                    let msg = format!("{e:#}");
                    self.log(&format!(
                        "far field stream failed ({msg}); the near field goes on and records everything: replay with `cosim run --stage far --replay {}/run.h5`",
                        self.out.display()
                    ));
                    self.sink_failed = Some(msg);
                }
            }
        }
        Ok(())
    }

    fn snapshot(&mut self, time: f64, solver: &Solver) -> Result<(), String> {
        let k = self.snaps.len();
        let p = crate::vtu::write_snapshot(&self.out, k, solver).map_err(|e| e.to_string())?;
        let name = p
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default();
        self.snaps.push((time, name));
        crate::vtu::write_collection(&self.out, &self.snaps).map_err(|e| e.to_string())
    }

    fn progress(&mut self, p: &Progress) {
        if let Some(b) = &self.bar {
            b.set_position((p.time / p.end * 1000.0) as u64);
            b.set_message(format!(
                "t = {:.3} ms  dt = {:.2e} s  {:.2e} element-steps/s  ETA {:.0} s",
                p.time * 1e3,
                p.dt,
                p.element_steps_per_s,
                p.eta_s
            ));
        }
    }

    fn log(&mut self, line: &str) {
        let _ = writeln!(self.log, "{line}");
        if self.tty {
            match &self.bar {
                Some(b) => b.println(line),
                None => eprintln!("{line}"),
            }
        }
    }
}

/// What a finished near-field run gives back besides its run file.
#[derive(Debug)]
pub struct NearOutcome {
    /// The run file.
    pub path: PathBuf,
    /// Sensor series (displacements from the pre-impact state).
    pub sensors: Vec<near_field::sensors::SensorSeries>,
    /// Peak pressure per target element.
    pub peak: near_field::run::PeakRecord,
    /// Summary figures.
    pub stats: near_field::run::RunStats,
}

/// Run the near field; returns the run file's path and what it recorded. A
/// blow-up is reported as an error after the run file has been closed and
/// marked incomplete.
pub fn run_near(
    cfg: &LoadedConfig,
    out: &Path,
    sink: Option<&mut dyn CouplingSink>,
) -> anyhow::Result<NearOutcome> {
    run_near_on(cfg, out, sink, &mut ranks::Solo)
}

/// [`run_near`] as rank 0 of `ranks` (the others run
/// [`run_near_follower`]): the near field stepped on all of them, the run
/// file and everything else written here.
pub fn run_near_on(
    cfg: &LoadedConfig,
    out: &Path,
    sink: Option<&mut dyn CouplingSink>,
    ranks: &mut dyn ranks::Ranks,
) -> anyhow::Result<NearOutcome> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let c = &cfg.config;
    let tty = std::io::stderr().is_terminal();
    let say = |s: &str| {
        if tty {
            eprintln!("{s}");
        }
    };
    let meshes = build_meshes(c, &cfg.dir).map_err(|e| anyhow::anyhow!("{}: {e}", cfg.origin))?;
    let q = &meshes.target_quality;
    let mesh_line = format!(
        "mesh: {} target tets ({} nodes), edges {:.2e}-{:.2e} m, worst quality {:.3} (mean {:.3}); impactor {} tets",
        q.n_tets, q.n_nodes, q.edge_min, q.edge_max, q.worst_quality, q.mean_quality, meshes.impactor_quality.n_tets
    );
    say(&mesh_line);
    let file = RunFile::create(out, &cfg.resolved_toml)?;
    let log = std::fs::File::create(out.join("near.log")).context("creating near.log")?;
    let medium = coupling_medium(c);
    let bar = if tty {
        let b = ProgressBar::new(1000);
        b.set_style(
            ProgressStyle::with_template("near field [{bar:30}] {percent:>3}% {msg}")
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        Some(b)
    } else {
        None
    };
    let mut obs = Observer {
        file,
        sink,
        bar,
        log,
        tty,
        out: out.to_path_buf(),
        snaps: Vec::new(),
        sink_failed: None,
        begun: false,
        medium,
    };
    obs.log(&mesh_line);
    let mut states = crate::preload_files::PreloadFiles::new(&c.gravity.state_dir);
    let result = near_field::run::run_on(c, &meshes, &mut states, &mut obs, ranks);
    let begun = obs.begun;
    let out_run = match result {
        Ok(r) => r,
        Err(e) => {
            if let Some(b) = &obs.bar {
                b.abandon();
            }
            let msg = format!("{e}");
            if let Some(sk) = obs.sink.as_mut() {
                let _ = sk.end(false, &msg);
            }
            let _ = obs.file.finish(false, &msg);
            anyhow::bail!("{}: {msg}", cfg.origin);
        }
    };
    if let Some(b) = &obs.bar {
        b.finish_and_clear();
    }
    let reason = match &out_run.blow_up {
        Some(b) => b.to_string(),
        None => "reached time.end".to_string(),
    };
    let complete = out_run.complete;
    if let Some(sk) = obs.sink.as_mut() {
        if obs.sink_failed.is_none() {
            if let Err(e) = sk.end(complete, &reason) {
                obs.sink_failed = Some(format!("{e:#}"));
            }
        }
    }
    let sink_failed = obs.sink_failed.clone();
    let s = &out_run.stats;
    let summary = format!(
        "near field: {} elements, {} steps, dt {:.3e}..{:.3e} s, wall {:.1} s, {:.3e} element-steps/s, max energy error {:.2e}, eroded {}, rebuilds {}",
        s.n_elements, s.steps, s.dt_min, s.dt_max, s.wall_s, s.element_steps_per_s, s.max_energy_error, s.eroded, s.rebuilds
    );
    obs.log(&summary);
    let outcome_line = s.outcome.to_string();
    obs.log(&outcome_line);
    let mut summary = format!("{summary}\n{outcome_line}");
    if let Some(w) = preload_warning(&s.preload, &c.gravity) {
        obs.log(&w);
        summary.push('\n');
        summary.push_str(&w);
    }
    if s.outer_elements > 0 {
        obs.log(&format!(
            "outer continuum: {} elements share nodes (target.continuum_beyond), largest peak pressure there {:.3e} Pa (P_el {:.3e} Pa)",
            s.outer_elements, s.outer_peak_pressure, c.target.p_el
        ));
    }
    let mut file = obs.file;
    if !begun {
        file.begin_coupling(&out_run.surfaces, medium.lambda, medium.mu, medium.rho)?;
    }
    let m = &out_run.solver.model;
    let material: Vec<u8> = m
        .elems
        .body
        .iter()
        .map(|b| (*b == Body::Impactor) as u8)
        .collect();
    file.write_mesh(&m.nodes.x0, &m.elems.nodes, &material)?;
    file.write_sensors(&out_run.sensors)?;
    file.write_peak(&out_run.peak)?;
    file.write_energy(&out_run.energy)?;
    file.write_stats(&out_run.stats)?;
    file.root_f64("impactor_mass", m.impactor.sphere_mass)?;
    file.root_f64("impactor_velocity", c.impactor.velocity)?;
    file.root_f64("sector_angle_deg", c.mesh.angle_deg)?;
    let o = &out_run.stats.outcome;
    for (key, value) in [
        ("bead_depth", o.bead_depth),
        ("crater_depth", o.crater_depth),
        ("crater_radius", o.crater_radius),
        ("beta", o.beta),
        ("ejecta_share", o.ejecta_share),
    ] {
        file.root_f64(key, value)?;
    }
    let path = file.finish(complete, &reason)?;
    if !tty {
        // Quiet when not on a terminal: one summary line.
        eprintln!("{summary}");
    } else {
        eprintln!("{summary}\nwrote {}", path.display());
    }
    if let Some(b) = &out_run.blow_up {
        anyhow::bail!(
            "the near field stopped early: {b} (the run file is marked incomplete: {})",
            path.display()
        );
    }
    if let Some(e) = sink_failed {
        anyhow::bail!("the near field finished but the far-field stream failed: {e}; replay with `cosim run --stage far --replay {}`", path.display());
    }
    Ok(NearOutcome {
        path,
        sensors: out_run.sensors,
        peak: out_run.peak,
        stats: out_run.stats,
    })
}

/// A rank other than 0 of a distributed near field: it steps its share with
/// the others and writes nothing (rank 0 writes the run).
pub fn run_near_follower(cfg: &LoadedConfig, ranks: &mut dyn ranks::Ranks) -> anyhow::Result<()> {
    struct Quiet;
    impl near_field::run::RunObserver for Quiet {}
    let c = &cfg.config;
    let meshes = build_meshes(c, &cfg.dir).map_err(|e| anyhow::anyhow!("{}: {e}", cfg.origin))?;
    let mut states = crate::preload_files::PreloadFiles::new(&c.gravity.state_dir);
    let me = ranks.rank();
    near_field::run::run_on(c, &meshes, &mut states, &mut Quiet, ranks)
        .map_err(|e| anyhow::anyhow!("{} (rank {me}): {e}", cfg.origin))?;
    Ok(())
}

/// The warning a run whose gravity preload stopped at `gravity.relax_max_steps`
/// before it converged gives (on the terminal, in `near.log`); `None` when the
/// preload converged or there was none. The run goes on: its file records
/// `stats.preload.converged = false` and the KE ratio reached.
fn preload_warning(
    p: &near_field::gravity_preload::PreloadInfo,
    g: &near_field::config::GravityConfig,
) -> Option<String> {
    if !p.enabled || p.converged {
        return None;
    }
    Some(format!(
        "warning: the gravity preload did not converge: KE/peak {:.2e} after {} steps{} against \
         gravity.relax_tolerance = {:.1e}, so the impact started from a heap still in motion; raise \
         gravity.relax_max_steps (now {})",
        p.ke_ratio,
        p.steps,
        if p.from_cache { " (relaxed state loaded from the cache)" } else { "" },
        g.relax_tolerance,
        g.relax_max_steps
    ))
}
