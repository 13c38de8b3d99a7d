//! What a configuration error is, the checks of single values the
//! validation (`crate::config_validation`) is built from, and the test of a
//! point against the sector. Depends on the config types only.

use super::MeshConfig;

/// A configuration error naming the key and what is valid.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigError {
    /// Dotted key, e.g. `target.k_el`.
    pub key: String,
    /// What is wrong and what would be valid.
    pub message: String,
}

impl std::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "config key `{}`: {}", self.key, self.message)
    }
}

impl std::error::Error for ConfigError {}

pub(crate) fn err(key: &str, message: impl Into<String>) -> ConfigError {
    ConfigError {
        key: key.to_string(),
        message: message.into(),
    }
}

pub(crate) fn positive(key: &str, v: f64, unit: &str) -> Result<(), ConfigError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(err(
            key,
            format!("must be a positive number of {unit}, got {v}"),
        ))
    }
}

pub(crate) fn non_negative(key: &str, v: f64, unit: &str) -> Result<(), ConfigError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(err(key, format!("must be >= 0 {unit}, got {v}")))
    }
}

/// An edge length no larger than half the sector's smaller extent.
pub(crate) fn at_most_half_the_domain(
    key: &str,
    h: f64,
    m: &MeshConfig,
) -> Result<(), ConfigError> {
    let half = 0.5 * m.radius.min(m.depth);
    if h > half {
        return Err(err(
            key,
            format!("must be at most half the domain size ({half} m), got {h}"),
        ));
    }
    Ok(())
}

/// Why a point is outside the target sector, if it is (with a small tolerance
/// so that points on the symmetry planes and the axis are accepted).
pub fn outside_sector(p: [f64; 3], m: &MeshConfig) -> Option<String> {
    if !p.iter().all(|c| c.is_finite()) {
        return Some("the coordinates must be finite numbers".to_string());
    }
    let tol = 1e-9 * m.radius.max(m.depth);
    let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
    if p[2] > tol {
        return Some(format!("z = {} is above the surface z = 0", p[2]));
    }
    if p[2] < -m.depth - tol {
        return Some(format!("z = {} is below the bottom z = -{}", p[2], m.depth));
    }
    if r > m.radius + tol {
        return Some(format!("r = {r} is beyond the wall r = {}", m.radius));
    }
    if r > tol {
        let theta = p[1].atan2(p[0]).to_degrees();
        if theta < -1e-6 || theta > m.angle_deg + 1e-6 {
            return Some(format!(
                "azimuth {theta} deg is outside the sector [0, {}] deg",
                m.angle_deg
            ));
        }
    }
    None
}
