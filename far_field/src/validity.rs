//! Is an equivalent source valid by its own checks?
//!
//! Three checks, each with the figure it was judged on:
//! - **linearity**: the chosen coupling surface and every surface outside it
//!   (those its radius invariance was judged against) pass the linearity
//!   check ([`crate::linearity`]): the medium there stayed elastic, so the
//!   representation theorem with the linear medium's Green's functions holds.
//! - **radius invariance**: the chosen surface's source agrees with at least
//!   [`MIN_AGREEING_SURFACES`] - 1 surfaces outside it within the tolerance
//!   ([`crate::invariance`]). One surface alone cannot show that it is far
//!   enough out, so a single surface fails this check.
//! - **valid band**: the band in which the point source holds is not empty
//!   ([`crate::band`]).
//!
//! A source that fails any of them is still written by the far stage (for
//! inspection, with `valid = 0` and the failed checks), but the commands
//! that hand it to other tools (export, scaling) refuse it unless told to
//! take it anyway, and then say so in what they write.

use crate::band::ValidBand;
use crate::invariance::Invariance;
use serde::{Deserialize, Serialize};

/// Surfaces that must agree, the chosen one included.
pub const MIN_AGREEING_SURFACES: usize = 2;

/// One check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SourceCheck {
    /// `linearity`, `radius invariance` or `valid band`.
    pub name: String,
    /// Passed?
    pub passed: bool,
    /// What it was judged on, with the figures.
    pub detail: String,
}

impl SourceCheck {
    /// The small-strain premise of a surface in an elastic outer continuum: its
    /// largest strain increments (`normal`, `shear`) against the strain
    /// below which sand is linear (`limit`; [`crate::linearity`]).
    pub fn small_strain(normal: f64, shear: f64, limit: f64) -> Self {
        let worst = normal.max(shear);
        let holds = worst <= limit;
        SourceCheck {
            name: "small strain".into(),
            passed: holds,
            detail: format!(
                "the surface lies in the elastic outer continuum, linear by the model; its strain increments reach {normal:.2e} (normal) and {shear:.2e} (shear), {} the linear threshold {limit:.0e} of sand (Vucetic 1994), {}",
                if holds { "below" } else { "above" },
                if holds {
                    "so real sand would respond elastically there too".to_string()
                } else {
                    format!(
                        "so real sand would have begun to soften there ({:.1}x the threshold): the elastic outer continuum is an idealization at these strains",
                        worst / limit
                    )
                }
            ),
        }
    }
}

/// All checks of a source.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SourceValidity {
    /// The checks, in the order of the module docs.
    pub checks: Vec<SourceCheck>,
    /// What the model assumes where the checks pass by construction (the
    /// small strains of an elastic outer continuum), with its figure: reported,
    /// not counted in [`SourceValidity::valid`] (`passed` = the premise
    /// holds).
    #[serde(default)]
    pub premises: Vec<SourceCheck>,
}

impl SourceValidity {
    /// Judge a source. `inv` compares the surfaces (names innermost first);
    /// `linearity_failures(name)` gives the linearity messages of a surface
    /// (empty when it passed); `band` is the chosen surface's band.
    pub fn assess(
        inv: &Invariance,
        linearity_failures: impl Fn(&str) -> Vec<String>,
        band: &ValidBand,
    ) -> Self {
        let used = &inv.names[inv.chosen.min(inv.names.len())..];
        let failed: Vec<String> = used.iter().flat_map(|n| linearity_failures(n)).collect();
        let linearity = SourceCheck {
            name: "linearity".into(),
            passed: failed.is_empty() && !used.is_empty(),
            detail: if failed.is_empty() {
                format!("surfaces {} stayed in the linear region", used.join(", "))
            } else {
                failed.join("; ")
            },
        };
        let n = inv.names.len();
        let agreeing = if inv.converged && n > 0 {
            n - inv.chosen
        } else {
            1
        };
        let invariance = SourceCheck {
            name: "radius invariance".into(),
            passed: n >= MIN_AGREEING_SURFACES
                && inv.converged
                && agreeing >= MIN_AGREEING_SURFACES,
            detail: if n < MIN_AGREEING_SURFACES {
                format!(
                    "{n} coupling surface(s): at least {MIN_AGREEING_SURFACES} are needed to show the source does not depend on the radius"
                )
            } else {
                format!(
                    "spreads {} at radii {} m against tolerance {}: {} surface(s) agree from {} outward",
                    inv.spread
                        .iter()
                        .map(|s| format!("{s:.3}"))
                        .collect::<Vec<_>>()
                        .join(", "),
                    inv.radii
                        .iter()
                        .map(|r| format!("{r:.3}"))
                        .collect::<Vec<_>>()
                        .join(", "),
                    inv.tolerance,
                    if inv.converged { agreeing } else { 0 },
                    inv.names.get(inv.chosen).map_or("-", |s| s.as_str())
                )
            },
        };
        let band_check = SourceCheck {
            name: "valid band".into(),
            passed: !band.is_empty(),
            detail: band.describe(),
        };
        Self {
            checks: vec![linearity, invariance, band_check],
            premises: Vec::new(),
        }
    }

    /// Did every check pass?
    pub fn valid(&self) -> bool {
        self.checks.iter().all(|c| c.passed)
    }

    /// The failed checks, one line each (`name: detail`).
    pub fn failures(&self) -> Vec<String> {
        self.checks
            .iter()
            .filter(|c| !c.passed)
            .map(|c| format!("{}: {}", c.name, c.detail))
            .collect()
    }

    /// Every check, one line each (`name: passed|FAILED: detail`), then the
    /// premises (`premise name: holds|exceeded: detail`).
    pub fn describe(&self) -> String {
        self.checks
            .iter()
            .map(|c| {
                format!(
                    "{}: {}: {}",
                    c.name,
                    if c.passed { "passed" } else { "FAILED" },
                    c.detail
                )
            })
            .chain(self.premises.iter().map(|c| {
                format!(
                    "premise {}: {}: {}",
                    c.name,
                    if c.passed { "holds" } else { "exceeded" },
                    c.detail
                )
            }))
            .collect::<Vec<_>>()
            .join("\n")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inv(spread: Vec<f64>, chosen: usize, converged: bool) -> Invariance {
        let n = spread.len();
        Invariance {
            names: (0..n).map(|i| format!("r{i}")).collect(),
            radii: (0..n).map(|i| 0.1 * (i + 1) as f64).collect(),
            spread,
            chosen,
            converged,
            tolerance: 0.05,
        }
    }

    fn band(empty: bool) -> ValidBand {
        ValidBand {
            low_hz: if empty { 200.0 } else { 0.0 },
            high_hz: 80.0,
            settled: !empty,
            record_s: 5e-3,
            radius: 0.2,
            shear_speed: 100.0,
        }
    }

    #[test]
    fn every_check_must_pass() {
        let ok = SourceValidity::assess(
            &inv(vec![0.2, 0.01, 0.0], 1, true),
            |_| vec![],
            &band(false),
        );
        assert!(ok.valid(), "{}", ok.describe());
        // A non-linear surface among those used.
        let v = SourceValidity::assess(
            &inv(vec![0.2, 0.01, 0.0], 1, true),
            |n| {
                if n == "r2" {
                    vec!["peak pressure 7e3 Pa".into()]
                } else {
                    vec![]
                }
            },
            &band(false),
        );
        assert!(
            !v.valid() && v.failures()[0].contains("7e3"),
            "{:?}",
            v.failures()
        );
        // A non-linear surface inside the chosen one does not count.
        let v = SourceValidity::assess(
            &inv(vec![0.2, 0.01, 0.0], 1, true),
            |n| if n == "r0" { vec!["x".into()] } else { vec![] },
            &band(false),
        );
        assert!(v.valid());
        // No agreement, one surface, an empty band.
        let v = SourceValidity::assess(
            &inv(vec![0.6, 0.3, 0.0], 2, false),
            |_| vec![],
            &band(false),
        );
        assert!(!v.valid() && v.failures()[0].starts_with("radius invariance"));
        let v = SourceValidity::assess(&inv(vec![0.0], 0, true), |_| vec![], &band(false));
        assert!(!v.valid() && v.failures()[0].contains("at least 2"));
        let v = SourceValidity::assess(&inv(vec![0.01, 0.0], 0, true), |_| vec![], &band(true));
        assert_eq!(v.failures().len(), 1);
        assert!(v.failures()[0].starts_with("valid band: no valid band"));
    }
}
