//! `cosim study`: the paper's studies (docs/physics.md section 4), each a set of
//! near-field runs measured the paper's way, compared point by point with
//! the paper, with PNG figures and a `report.md`:
//!
//! - `table1`: the eight runs of Table 1 ([`table1`]);
//! - `transition`: peak pressure against distance for three elastic limits
//!   and the break in its slope (Figure 2, [`transition`]);
//! - `yield`: the saturation pressure of the strength from 1e6 to 1e3 Pa
//!   ([`yield_strength`]);
//! - `gravity`: the calibrated model with and without gravity (Figures 3
//!   and 4, [`gravity`]).
//!
//! Every run is a complete run file under `DIR/runs/NAME/`. `--quick` cuts a
//! study to a coarse mesh and a short time (for CI: the qualitative
//! relations only).

pub mod figures;
pub mod gravity;
pub mod layout;
pub mod line_measures;
pub mod peak_decay;
pub mod picks;
pub mod report;
pub mod reuse;
pub mod table1;
pub mod table1_report;
pub mod transition;
pub mod two_waves;
pub mod variant;
pub mod yield_strength;

use crate::config_file::{self, LoadedConfig};
use near_field::config::NearFieldConfig;
use std::path::PathBuf;

/// Options every study takes.
#[derive(clap::Args, Debug, Clone)]
pub struct CommonArgs {
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// Base config (TOML); the study's embedded one (in `examples/paper_*`) when absent.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Cut-down version: coarse mesh, short time (checks the qualitative relations only).
    #[arg(long)]
    pub quick: bool,
    /// Measure again from the complete run files already in `OUT/runs` whose
    /// config is the one the study would run (the others are run).
    #[arg(long)]
    pub reuse: bool,
    /// Change a key of the base config, `SECTION.KEY=VALUE` (repeatable;
    /// VALUE as in TOML, a bare word is a string), e.g.
    /// `--set target.crush_shear=relaxed`. The runs' configs and the
    /// report's provenance record it.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

impl CommonArgs {
    /// Whether a `--set` names `key` (`SECTION.KEY`).
    pub fn sets(&self, key: &str) -> bool {
        self.set
            .iter()
            .any(|s| s.split_once('=').is_some_and(|(k, _)| k.trim() == key))
    }
}

/// The studies.
#[derive(clap::Subcommand, Debug)]
pub enum StudyCmd {
    /// Table 1: eight runs varying K_trans and m (no gravity).
    Table1(table1::Table1Args),
    /// Figure 2: the elastic-plastic transition for three values of P_el.
    Transition(transition::TransitionArgs),
    /// The strength's saturation pressure P_Smax from 1e6 down to 1e3 Pa.
    Yield(yield_strength::YieldArgs),
    /// Figures 3 and 4: the calibrated model with and without gravity.
    Gravity(gravity::GravityArgs),
}

/// Run a study.
pub fn run(cmd: StudyCmd) -> anyhow::Result<()> {
    match cmd {
        StudyCmd::Table1(a) => table1::run(a),
        StudyCmd::Transition(a) => transition::run(a),
        StudyCmd::Yield(a) => yield_strength::run(a),
        StudyCmd::Gravity(a) => gravity::run(a),
    }
}

/// The base config of a study: `--config`, or the embedded text, with the
/// `--set` changes.
pub fn base_config(c: &CommonArgs, embedded: &str, name: &str) -> anyhow::Result<LoadedConfig> {
    use anyhow::Context;
    let (text, origin, dir) = match &c.config {
        Some(p) => (
            std::fs::read_to_string(p)
                .with_context(|| format!("cannot read config file {}", p.display()))?,
            p.display().to_string(),
            p.parent()
                .map(std::path::Path::to_path_buf)
                .unwrap_or_else(|| PathBuf::from(".")),
        ),
        None => (
            embedded.to_string(),
            format!("<embedded {name}>"),
            PathBuf::from("."),
        ),
    };
    if c.set.is_empty() {
        return config_file::parse(&text, &origin, &dir);
    }
    let text = apply_sets(&text, &c.set, &origin)?;
    let origin = format!("{origin} with --set {}", c.set.join(" --set "));
    config_file::parse(&text, &origin, &dir)
}

/// The config text with `SECTION.KEY=VALUE` changes. An unknown section is
/// an error here; an unknown key in a known section is refused by the
/// config's own check, which names it.
pub fn apply_sets(text: &str, sets: &[String], origin: &str) -> anyhow::Result<String> {
    use anyhow::anyhow;
    let mut doc: toml::Table = toml::from_str(text).map_err(|e| anyhow!("{origin}: {e}"))?;
    for s in sets {
        let (key, val) = s.split_once('=').ok_or_else(|| {
            anyhow!("--set {s:?}: expected SECTION.KEY=VALUE, e.g. target.crush_shear=relaxed")
        })?;
        let (section, name) = key.trim().split_once('.').ok_or_else(|| {
            anyhow!("--set {s:?}: the key must name its section, e.g. target.crush_shear")
        })?;
        let value = toml::from_str::<toml::Table>(&format!("v = {}", val.trim()))
            .ok()
            .and_then(|mut t| t.remove("v"))
            .unwrap_or_else(|| toml::Value::String(val.trim().to_string()));
        let table = doc
            .get_mut(section)
            .and_then(toml::Value::as_table_mut)
            .ok_or_else(|| anyhow!("--set {s:?}: {origin} has no [{section}] section"))?;
        table.insert(name.to_string(), value);
    }
    toml::to_string(&doc).map_err(|e| anyhow!("--set: {e}"))
}

/// The base of the parametric studies (Table 1, transition, yield): the
/// config (`--config` or `examples/paper_table1/cosim.toml`), cut down with
/// `--quick` to 2 ms, without gravity (the paper's section 3.1).
pub fn parametric_base(c: &CommonArgs) -> anyhow::Result<(LoadedConfig, NearFieldConfig)> {
    let base = base_config(c, table1::EMBEDDED, "examples/paper_table1/cosim.toml")?;
    let mut cfg = base.config.clone();
    if c.quick {
        make_quick(&mut cfg, 2.0e-3, c);
    }
    cfg.gravity.enabled = false;
    Ok((base, cfg))
}

/// The cut-down mesh and time of `--quick`: 8 mm at the impact growing by
/// 0.1 m/m to 5 cm on a 0.4 m sector (no outer zone), ending at `end` s.
/// A key the command line sets itself (`--set mesh.depth=0.8`) keeps its
/// value: a cut-down mesh can so be run deeper or longer, as the CI check
/// of Figure 2a's break on the vertical axis needs (`tests/study_quick.rs`).
pub fn make_quick(cfg: &mut NearFieldConfig, end: f64, c: &CommonArgs) {
    let m = &mut cfg.mesh;
    let cuts: [(&str, &mut f64, f64); 6] = [
        ("mesh.h_min", &mut m.h_min, 0.008),
        ("mesh.growth", &mut m.growth, 0.1),
        ("mesh.h_max", &mut m.h_max, 0.05),
        ("mesh.fine_radius", &mut m.fine_radius, 0.0),
        ("mesh.h_far", &mut m.h_far, 0.0),
        ("time.end", &mut cfg.time.end, end),
    ];
    for (key, v, quick) in cuts {
        if !c.sets(key) {
            *v = quick;
        }
    }
    for (key, v) in [("mesh.radius", &mut m.radius), ("mesh.depth", &mut m.depth)] {
        if !c.sets(key) {
            *v = v.min(0.4);
        }
    }
    cfg.impactor.h = cfg.impactor.h.max(2.0e-3);
    cfg.output.snapshots.clear();
    cfg.coupling.radii.retain(|&r| r < 0.35);
    let mesh = cfg.mesh.clone();
    cfg.sensors
        .retain(|s| near_field::config::outside_sector(s.position, &mesh).is_none());
}

/// Create the output folder.
pub fn create_out(c: &CommonArgs) -> anyhow::Result<()> {
    use anyhow::Context;
    std::fs::create_dir_all(&c.out).with_context(|| format!("cannot create {}", c.out.display()))
}

/// A config text parsed and validated as a study reads it (for the tests
/// of the embedded bases).
#[cfg(test)]
pub(crate) fn parse_text(text: &str) -> NearFieldConfig {
    config_file::parse(text, "test", std::path::Path::new("."))
        .unwrap()
        .config
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sets_change_keys_and_bad_ones_are_named() {
        let base = table1::EMBEDDED;
        let sets = vec![
            "target.crush_shear=relaxed".to_string(),
            "target.p_el = 1e4".to_string(),
        ];
        let text = apply_sets(base, &sets, "base").unwrap();
        let cfg = parse_text(&text);
        assert_eq!(
            cfg.target.crush_shear,
            near_field::config::CrushShear::Relaxed
        );
        assert_eq!(cfg.target.p_el, 1e4);
        let e = apply_sets(base, &["nosuch.key=1".into()], "base").unwrap_err();
        assert!(e.to_string().contains("[nosuch]"), "{e}");
        let e = apply_sets(base, &["p_el=1".into()], "base").unwrap_err();
        assert!(e.to_string().contains("section"), "{e}");
        let text = apply_sets(base, &["target.k_ell=1".into()], "base").unwrap();
        let e = config_file::parse(&text, "t", std::path::Path::new(".")).unwrap_err();
        assert!(e.to_string().contains("k_ell"), "{e}");
    }

    #[test]
    fn quick_cuts_the_mesh_and_time_but_keeps_what_the_command_line_sets() {
        let c = |sets: &[&str]| CommonArgs {
            out: PathBuf::from("o"),
            config: None,
            quick: true,
            reuse: false,
            set: sets.iter().map(|s| s.to_string()).collect(),
        };
        let mut cut = parse_text(table1::EMBEDDED);
        make_quick(&mut cut, 2.0e-3, &c(&[]));
        assert_eq!(cut.time.end, 2.0e-3);
        assert_eq!(
            (cut.mesh.h_min, cut.mesh.depth, cut.mesh.radius),
            (0.008, 0.4, 0.4)
        );
        let c2 = c(&["time.end=4.5e-3", "mesh.depth = 0.7", "target.p_el=1e4"]);
        let text = apply_sets(table1::EMBEDDED, &c2.set, "base").unwrap();
        let mut kept = parse_text(&text);
        make_quick(&mut kept, 2.0e-3, &c2);
        assert_eq!(kept.time.end, 4.5e-3);
        assert_eq!(kept.mesh.depth, 0.7);
        assert_eq!((kept.mesh.h_min, kept.mesh.radius), (0.008, 0.4));
    }
}
