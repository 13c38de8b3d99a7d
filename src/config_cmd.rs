//! `cosim config default|check`.

use crate::config_file;

/// Config subcommands.
#[derive(clap::Subcommand, Debug)]
pub enum ConfigCmd {
    /// Print the embedded default config (every key, with units in comments).
    Default,
    /// Validate a config file.
    Check {
        /// The TOML file to check.
        file: std::path::PathBuf,
    },
}

/// Dispatch.
pub fn run(c: ConfigCmd) -> anyhow::Result<()> {
    match c {
        ConfigCmd::Default => {
            print!("{}", config_file::DEFAULT_TOML);
            Ok(())
        }
        ConfigCmd::Check { file } => {
            let c = config_file::load(Some(&file))?;
            let far = match c.config.target.continuum_beyond {
                Some(r) => format!(" with an outer continuum beyond {r} m"),
                None => String::new(),
            };
            println!(
                "{}: ok ({} sensors, {} coupling surfaces, mode {:?}{far}, end {} s)",
                c.origin,
                c.config.sensors.len(),
                c.config.coupling.radii.len(),
                c.config.target.mode,
                c.config.time.end
            );
            Ok(())
        }
    }
}
