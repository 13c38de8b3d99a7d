//! Loading and checking configs: the embedded default, files with errors that
//! name the file, the key and what is valid.

use anyhow::{anyhow, Context};
use near_field::config::NearFieldConfig;
use std::path::{Path, PathBuf};

/// The embedded default config of `cosim run`, the main job: the source case
/// (`examples/source/cosim.toml`: the paper's calibrated pumice model with an
/// elastic outer continuum and absorbing walls, so that its equivalent seismic
/// source is valid by its own checks).
pub const DEFAULT_TOML: &str = include_str!("../examples/source/cosim.toml");

/// The paper's calibrated pumice case in the lab tank
/// (`examples/avgr_pumice/cosim.toml`): the default model of the
/// comparisons with measured data (`cosim diagnose`, `cosim synth`) and of
/// `cosim bench near`, whose sensors and 5 ms record are the paper's.
pub const TANK_TOML: &str = include_str!("../examples/avgr_pumice/cosim.toml");

/// A loaded config with its source text and folder.
#[derive(Clone, Debug)]
pub struct LoadedConfig {
    /// The parsed config.
    pub config: NearFieldConfig,
    /// Where it came from (`<embedded default>` or the path).
    pub origin: String,
    /// Folder against which relative paths in it are resolved.
    pub dir: PathBuf,
    /// The full config as TOML with every key (for the run file).
    pub resolved_toml: String,
}

/// Parse and validate TOML text; `origin` names it in errors.
pub fn parse(text: &str, origin: &str, dir: &Path) -> anyhow::Result<LoadedConfig> {
    let config: NearFieldConfig = toml::from_str(text).map_err(|e| anyhow!("{origin}: {e}"))?;
    config.validate().map_err(|e| anyhow!("{origin}: {e}"))?;
    let resolved_toml = toml::to_string(&config).context("serialising the config")?;
    Ok(LoadedConfig {
        config,
        origin: origin.to_string(),
        dir: dir.to_path_buf(),
        resolved_toml,
    })
}

/// Load a config file, or the embedded tank case ([`TANK_TOML`]) when
/// `path` is `None`.
pub fn load_tank(path: Option<&Path>) -> anyhow::Result<LoadedConfig> {
    match path {
        None => parse(TANK_TOML, "<embedded tank case>", Path::new(".")),
        Some(_) => load(path),
    }
}

/// Load a config file, or the embedded default when `path` is `None`.
pub fn load(path: Option<&Path>) -> anyhow::Result<LoadedConfig> {
    match path {
        None => parse(DEFAULT_TOML, "<embedded default>", Path::new(".")),
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read config file {}", p.display()))?;
            let dir = p
                .parent()
                .map(Path::to_path_buf)
                .unwrap_or_else(|| PathBuf::from("."));
            parse(&text, &p.display().to_string(), &dir)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_parses_and_validates() {
        let c = load(None).unwrap();
        assert_eq!(c.config.target.k_el, 10.0e6);
        assert_eq!(c.config.sensors.len(), 17);
        // the resolved TOML round-trips
        let again = parse(&c.resolved_toml, "resolved", Path::new(".")).unwrap();
        assert_eq!(again.config, c.config);
        let t = load_tank(None).unwrap();
        assert_eq!(t.config.sensors.len(), 15);
    }

    /// The source case is the tank case but for what makes its source valid
    /// (its header says so): the elastic outer continuum, the larger domain with
    /// absorbing walls, the record, the intervals, the levels, the surfaces
    /// and the two deeper sensors.
    #[test]
    fn the_source_case_is_the_tank_case_with_its_domain() {
        let (s, t) = (load(None).unwrap().config, load_tank(None).unwrap().config);
        let mut same = s.clone();
        same.mesh.radius = t.mesh.radius;
        same.mesh.depth = t.mesh.depth;
        same.target.continuum_beyond = None;
        same.target.continuum_material = t.target.continuum_material;
        same.boundary = t.boundary.clone();
        same.time.end = t.time.end;
        same.time.max_level = t.time.max_level;
        same.output = t.output.clone();
        same.coupling.radii = t.coupling.radii.clone();
        same.coupling.interval = t.coupling.interval;
        same.sensors.retain(|x| x.name != "H80" && x.name != "V80");
        assert_eq!(same, t);
    }
}
