//! Sensor lines of the studies: sensors every `step` metres along a ray from
//! the impact point.
//!
//! The paper measures along lines of sensors "placed every 1 cm" without
//! saying where. Its named sensors are on the vertical below the impact point
//! and on a shallow radial line. In the 30 degree sector the vertical is the
//! apex edge, where both symmetry planes meet: every node there is held by
//! two rollers and the elements are the sector's thinnest slivers, so the
//! pressure recorded exactly on it is not representative of the shell at
//! that range, and the bead, no larger than the elements, drills down it
//! (see `ImpactorPenalty` in `near_field/src/config.rs`): on the default
//! mesh (Table 1 run 1, K_trans 7.9 MPa, no gravity) the peak pressure at
//! 20 cm is 57 kPa on the axis against 5.65 kPa on the 30 degree line (the
//! paper: 5.15 kPa). The studies
//! therefore measure along a ray in the sector's mid-plane at a polar angle
//! from the vertical (`--line-polar-deg`, default [`DEFAULT_LINE_POLAR_DEG`]
//! = 30 degrees: clear of the apex slivers, still a line "below" the
//! impact); range is the distance from the impact point. The
//! axis itself is recorded too (the `Z` line) and reported beside it.

use near_field::config::SensorConfig;

/// Polar angle of the measuring ray from the downward vertical, degrees.
pub const DEFAULT_LINE_POLAR_DEG: f64 = 30.0;

/// A ray of sensors.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Ray {
    /// Name prefix of its sensors.
    pub prefix: String,
    /// Angle from the downward vertical, degrees (90 = horizontal).
    pub polar_deg: f64,
    /// Azimuth from the x axis, degrees (15 = the sector's mid-plane).
    pub azimuth_deg: f64,
    /// Ranges of the sensors, m.
    pub ranges: Vec<f64>,
}

impl Ray {
    /// Sensors every `step` m from `from` to `to` (inclusive) along a ray
    /// from the impact point at `polar_deg` from the vertical in the
    /// mid-plane of a sector of `angle_deg`.
    pub fn from_impact(
        prefix: &str,
        polar_deg: f64,
        angle_deg: f64,
        from: f64,
        to: f64,
        step: f64,
    ) -> Ray {
        let n = ((to - from) / step + 1e-9).floor() as usize + 1;
        Ray {
            prefix: prefix.to_string(),
            polar_deg,
            azimuth_deg: 0.5 * angle_deg,
            ranges: (0..n).map(|k| from + k as f64 * step).collect(),
        }
    }

    /// Sensor name at range index `k` (range in mm).
    pub fn name(&self, k: usize) -> String {
        format!(
            "{}{:03}",
            self.prefix,
            (self.ranges[k] * 1000.0).round() as i64
        )
    }

    /// Position of the sensor at range index `k`, m.
    pub fn position(&self, k: usize) -> [f64; 3] {
        let (t, p) = (self.polar_deg.to_radians(), self.azimuth_deg.to_radians());
        let r = self.ranges[k];
        [r * t.sin() * p.cos(), r * t.sin() * p.sin(), -r * t.cos()]
    }

    /// The sensors of the ray.
    pub fn sensors(&self) -> Vec<SensorConfig> {
        (0..self.ranges.len())
            .map(|k| SensorConfig {
                name: self.name(k),
                position: self.position(k),
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ray_positions_are_at_their_range() {
        let r = Ray::from_impact("L", 20.0, 30.0, 0.02, 0.40, 0.01);
        assert_eq!(r.ranges.len(), 39);
        assert_eq!(r.name(18), "L200");
        let p = r.position(18);
        let d = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        assert!((d - 0.20).abs() < 1e-12);
        // In the mid-plane (azimuth 15 degrees), below the surface.
        assert!((p[1].atan2(p[0]).to_degrees() - 15.0).abs() < 1e-9);
        assert!(p[2] < 0.0);
    }
}
