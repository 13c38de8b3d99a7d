//! `cosim diagnose`: the command line of the workflow.

use super::channel_checks;
use super::effects;
use super::forward::Forward;
use super::observed;
use super::observed_features::ObservedFeatures;
use super::report;
use super::workflow;
use crate::config_file;
use anyhow::{bail, Context};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `cosim diagnose`.
#[derive(clap::Args, Debug)]
pub struct DiagnoseArgs {
    /// Print the catalog of effects as JSON and exit.
    #[arg(long)]
    pub list_effects: bool,
    /// Observed data: a MiniSEED or SAC file, a folder of them, or a run file (run.h5).
    #[arg(long)]
    pub observed: Option<PathBuf>,
    /// Published measurements (features) as observed data: a TOML file (format in
    /// `diagnose::observed_features`), alone or beside --observed.
    #[arg(long)]
    pub observed_features: Option<PathBuf>,
    /// Station file (TOML, see `cosim synth`); default: stations.toml beside the data.
    #[arg(long)]
    pub stations: Option<PathBuf>,
    /// Noise standard deviation in the data's physical units (needed for a run file; overrides the pre-event estimate).
    #[arg(long)]
    pub noise_level: Option<f64>,
    /// The model config (TOML); the embedded tank case (`examples/avgr_pumice/cosim.toml`) when absent.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Output folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Most rounds (effects named); 0 compares the model as given and fits
    /// nothing.
    #[arg(long, default_value_t = 3)]
    pub max_rounds: usize,
    /// Model error, as a fraction of the data's envelope, added in quadrature
    /// to the noise (the solver's own reproducibility: local against global
    /// time stepping differ by 0.2-0.8 % relative L2; see the module doc of
    /// `diagnose::compare`).
    #[arg(long, default_value_t = 0.01)]
    pub model_error: f64,
    /// Prior standard deviation of each channel's gain, a fraction: every
    /// channel's model is scaled by a fitted gain with this prior (see
    /// `diagnose::gains`); 0 fixes the gains at 1.
    #[arg(long, default_value_t = super::gains::DEFAULT_GAIN_SIGMA)]
    pub gain_sigma: f64,
    /// Estimate the model's resolution error from a run on a target mesh
    /// this many times coarser (edge lengths), added to the model error (see
    /// `diagnose::weights`); 0 turns it off.
    #[arg(long, default_value_t = super::weights::DEFAULT_RESOLUTION_FACTOR)]
    pub resolution_check: f64,
    /// Convergence order assumed in scaling the resolution difference to the
    /// model's error (1/(F^p - 1)).
    #[arg(long, default_value_t = 1.0)]
    pub resolution_order: f64,
    /// Cache of forward runs (default OUT/runs); runs are keyed by their config.
    #[arg(long)]
    pub cache: Option<PathBuf>,
}

/// Run `cosim diagnose`.
pub fn run(a: DiagnoseArgs) -> anyhow::Result<()> {
    if a.list_effects {
        // A closed pipe (`| head`) is not an error worth a panic.
        use std::io::Write;
        let _ = writeln!(std::io::stdout(), "{}", effects::catalog_json());
        return Ok(());
    }
    let Some(out) = &a.out else {
        bail!("cosim diagnose needs --out DIR and --observed PATH or --observed-features F (or --list-effects)");
    };
    if a.observed.is_none() && a.observed_features.is_none() {
        bail!("cosim diagnose needs --observed PATH (waveforms) or --observed-features F (published measurements), or both");
    }
    let t0 = Instant::now();
    let stations = a.stations.clone().or_else(|| {
        let obs_path = a.observed.as_ref()?;
        let dir = if obs_path.is_dir() {
            obs_path.clone()
        } else {
            obs_path.parent().map(PathBuf::from).unwrap_or_default()
        };
        let p = dir.join("stations.toml");
        p.is_file().then_some(p)
    });
    if !(a.model_error >= 0.0 && a.model_error < 1.0) {
        bail!(
            "--model-error {} must be a fraction in [0, 1)",
            a.model_error
        );
    }
    if !(a.gain_sigma >= 0.0 && a.gain_sigma < 1.0) {
        bail!(
            "--gain-sigma {} must be a fraction in [0, 1) (0 fixes every gain at 1)",
            a.gain_sigma
        );
    }
    if !(a.resolution_check == 0.0 || (a.resolution_check >= 1.2 && a.resolution_check <= 3.0)) {
        bail!(
            "--resolution-check {} must be 0 (off) or a coarsening factor in [1.2, 3]",
            a.resolution_check
        );
    }
    if !(a.resolution_order > 0.0 && a.resolution_order <= 4.0) {
        bail!(
            "--resolution-order {} must be in (0, 4]",
            a.resolution_order
        );
    }
    let features = a
        .observed_features
        .as_deref()
        .map(ObservedFeatures::load)
        .transpose()?;
    let obs = match (&a.observed, features) {
        (Some(p), f) => {
            let o = observed::load(p, stations.as_deref(), a.noise_level)?;
            match f {
                Some(f) => o.with_features(f)?,
                None => o,
            }
        }
        (None, Some(f)) => observed::Observed::features_only(f),
        (None, None) => unreachable!("checked above"),
    };
    if obs.usable().count() == 0 && obs.features.is_none() {
        let why: Vec<String> = obs
            .channels
            .iter()
            .map(|c| format!("{}: {}", c.id, c.flags.join("; ")))
            .collect();
        bail!(
            "observed data {}: no usable channel ({})",
            obs.source,
            why.join(", ")
        );
    }
    let base = config_file::load_tank(a.config.as_deref())?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let cache = a.cache.clone().unwrap_or_else(|| out.join("runs"));
    std::fs::create_dir_all(&cache)
        .with_context(|| format!("cannot create {}", cache.display()))?;
    let cache = std::fs::canonicalize(&cache).unwrap_or(cache);
    // Dead and reversed channels, against the model as given.
    // The model-as-given run is kept in memory and reused by the workflow.
    let first = Forward::remembering(&base, &obs, &cache);
    let m0 = first.run(&super::forward::base_values(&base.config))?;
    let checks = channel_checks::check(&obs, &m0);
    let obs = channel_checks::apply(&obs, &checks);
    if obs.usable().count() == 0 && obs.features.is_none() {
        bail!(
            "observed data {}: every channel is dead against the model (see the flags)",
            obs.source
        );
    }
    let fwd = first.rebind(&obs);
    let tty = std::io::stderr().is_terminal();
    let start = Instant::now();
    let say = |s: &str| {
        if tty {
            let l = fwd.log.borrow();
            eprintln!(
                "[{:>6.1} s, {} runs] {s}",
                start.elapsed().as_secs_f64(),
                l.computed + l.cached
            );
        }
    };
    for c in obs.channels.iter().filter(|c| !c.usable()) {
        eprintln!("flagged {}: {}", c.id, c.flags.join("; "));
    }
    for c in obs.channels.iter().filter(|c| !c.notes.is_empty()) {
        eprintln!("corrected {}: {}", c.id, c.notes.join("; "));
    }
    let settings = workflow::Settings {
        max_rounds: a.max_rounds,
        eps: a.model_error,
        gain_sigma: a.gain_sigma,
        resolution_factor: (a.resolution_check > 0.0).then_some(a.resolution_check),
        resolution_order: a.resolution_order,
    };
    let d = workflow::diagnose(&fwd, &settings, &say)?;
    let command = std::env::args().collect::<Vec<_>>().join(" ");
    report::write_all(out, &fwd, &d, &checks, &command)?;
    let named: Vec<String> = d
        .rounds
        .iter()
        .flat_map(|r| r.named.iter().chain(r.also_named.iter()))
        .map(|n| format!("{} = {:.4} +- {:.4}", n.effect, n.value, n.sigma))
        .collect();
    let log = fwd.log.borrow();
    eprintln!(
        "diagnose: {}; reduced chi-square {:.3} -> {:.3}; {}; {} forward runs ({} cached), {:.0} s; wrote {}",
        if named.is_empty() { "no effect named".to_string() } else { format!("named {}", named.join(", ")) },
        d.before.reduced(),
        d.after.reduced(),
        d.stop,
        log.computed + log.cached,
        log.cached,
        t0.elapsed().as_secs_f64(),
        out.display()
    );
    Ok(())
}
