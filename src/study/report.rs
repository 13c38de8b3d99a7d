//! What every study writes: a check list against the paper (markdown), a
//! provenance record, and files written whole (to a `.partial` name first,
//! renamed when complete, so an interrupted study never leaves a file that
//! looks finished).

use crate::config_file::LoadedConfig;
use anyhow::Context;
use serde::Serialize;
use sha2::{Digest, Sha256};
use std::path::Path;

/// One point of comparison with the paper.
#[derive(Clone, Debug, Serialize)]
pub struct Check {
    /// What is compared.
    pub what: String,
    /// The paper's statement or value and the acceptance criterion.
    pub target: String,
    /// Ours.
    pub measured: String,
    /// Met or not.
    pub pass: bool,
    /// Why, if known.
    pub note: String,
}

impl Check {
    /// A check.
    pub fn new(what: &str, target: &str, measured: String, pass: bool, note: &str) -> Check {
        Check {
            what: what.into(),
            target: target.into(),
            measured,
            pass,
            note: note.into(),
        }
    }
}

/// The checks as a markdown table.
pub fn checks_md(checks: &[Check]) -> String {
    let mut s =
        String::from("| | what | paper / criterion | ours | note |\n|---|---|---|---|---|\n");
    for c in checks {
        s += &format!(
            "| {} | {} | {} | {} | {} |\n",
            if c.pass {
                "matches"
            } else {
                "**does not match**"
            },
            c.what,
            c.target,
            c.measured,
            c.note
        );
    }
    let n = checks.iter().filter(|c| c.pass).count();
    s += &format!("\n{n} of {} points match.\n", checks.len());
    s
}

/// A report's title line (and the cut-down warning with `--quick`).
pub fn title(what: &str, quick: bool) -> String {
    format!(
        "# {what}{}\n\n",
        if quick {
            " (quick: coarse mesh, short time; qualitative only)"
        } else {
            ""
        }
    )
}

/// The runs of a study as a markdown table.
pub fn runs_md(results: &[super::variant::VariantResult]) -> String {
    let mut s = String::from(
        "| run | what | elements | wall s | element updates | largest energy error | run file |\n|---|---|---|---|---|---|---|\n",
    );
    for r in results {
        s += &format!(
            "| {} | {} | {} | {:.0} | {:.2e} | {:.1e} | `{}`{} |\n",
            r.name,
            r.label,
            r.stats.n_elements,
            r.stats.wall_s,
            r.stats.element_updates as f64,
            r.stats.max_energy_error,
            r.run_file.display(),
            if r.reused {
                " (read back with `--reuse`)"
            } else {
                ""
            }
        );
    }
    s
}

/// The closing sections every study report has: its runs, the point-by-point
/// checks and the list of figures (`figures`: markdown list items).
pub fn report_tail(
    results: &[super::variant::VariantResult],
    checks: &[Check],
    figures: &str,
) -> String {
    format!(
        "\n## Runs\n\n{}\n## Point by point\n\n{}\n## Figures\n\n{figures}",
        runs_md(results),
        checks_md(checks)
    )
}

/// Provenance of a study's outputs.
#[derive(Clone, Debug, Serialize)]
pub struct Provenance {
    /// The command.
    pub generated_by: String,
    /// Program version.
    pub cosim_version: String,
    /// UTC time.
    pub created: String,
    /// Where the base config came from.
    pub base_config: String,
    /// SHA-256 of the resolved base config.
    pub base_config_sha256: String,
    /// Cut-down (coarse, short) version.
    pub quick: bool,
    /// Threads the runs used (results do not depend on it).
    pub threads: usize,
}

/// The provenance record of a study.
pub fn provenance(study: &str, base: &LoadedConfig, quick: bool) -> Provenance {
    let mut h = Sha256::new();
    h.update(base.resolved_toml.as_bytes());
    let hex: String = h.finalize().iter().map(|b| format!("{b:02x}")).collect();
    Provenance {
        generated_by: format!("cosim study {study}{}", if quick { " --quick" } else { "" }),
        cosim_version: env!("CARGO_PKG_VERSION").into(),
        created: crate::runfile::now_iso(),
        base_config: base.origin.clone(),
        base_config_sha256: hex,
        quick,
        threads: rayon::current_num_threads(),
    }
}

/// Write `bytes` to `path` whole ([`crate::atomic_file::write_atomic`]: to
/// a `.partial` name, flushed, then renamed).
pub fn write_whole(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    Ok(crate::atomic_file::write_atomic(path, bytes)?)
}

/// Write a value as pretty JSON, whole.
pub fn write_json<T: Serialize>(path: &Path, v: &T) -> anyhow::Result<()> {
    let s = serde_json::to_string_pretty(v).context("serialising JSON")?;
    write_whole(path, s.as_bytes())
}

/// Format with `digits` significant digits.
pub fn sig(v: f64, digits: usize) -> String {
    if !v.is_finite() {
        return "-".into();
    }
    if v == 0.0 {
        return "0".into();
    }
    let e = v.abs().log10().floor() as i32;
    let dec = (digits as i32 - 1 - e).max(0) as usize;
    format!("{v:.dec$}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sig_rounds_to_significant_digits() {
        assert_eq!(sig(134.56, 3), "135");
        assert_eq!(sig(5.1449, 3), "5.14");
        assert_eq!(sig(0.0123456, 2), "0.012");
        assert_eq!(sig(f64::NAN, 3), "-");
    }

    #[test]
    fn whole_files_leave_no_partial() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("a.json");
        write_json(&p, &[1, 2]).unwrap();
        assert!(p.exists());
        let names: Vec<_> = std::fs::read_dir(d.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["a.json"], "a partial file is left");
    }
}
