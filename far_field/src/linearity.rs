//! The linearity check of the coupling surface (is it in the region that stays
//! elastic?).
//!
//! The surface records tractions, not the full stress, so the mean pressure is not
//! known there. The compressive normal stress -T.nu is used in its place: for an
//! outgoing P wave it exceeds the pressure by (lambda + 2 mu) / K, so the check errs
//! on the safe side. "Well below" the elastic limit is a margin factor: linear
//! when the peak is at most `margin` times the limit (default 0.5, because the
//! elastic branch of the EOS ends at P_el and a steepening wave approaches it from
//! below).
//!
//! The recorded tractions are the perturbation from the pre-impact state (the
//! near field removes the relaxed state's). With a prestress (`Prestress`: the
//! lithostatic state of a heap under gravity, `sigma_v = rho g depth`, `sigma_h
//! = K0 sigma_v`) each face is judged against what is left of its elastic range
//! at its depth:
//! - pressure: the increment `-T.nu` may use `margin` of the headroom
//!   `P_el - p0` above the lithostatic mean pressure `p0 = sigma_v (1 + 2 K0) /
//!   3`. Where `p0 >= P_el` the heap was crushed by its own weight, and any
//!   compressive increment crushes it further: no elastic headroom is left.
//! - shear (with a strength line, `StrengthLine`: `Y(p) = S_c + (S_max - S_c)
//!   p / P_Smax`, capped at `S_max`): the shear traction increment may use
//!   `margin` of what the strength at the face's lowest pressure (`p0` plus
//!   its most tensile increment) leaves above the prestress's own shear
//!   traction on the face.
//!
//! Without a prestress both limits are the constant ones: `margin P_el` and,
//! with a strength line, `margin Y(0 + the most tensile increment)`; with
//! `yield_strength` alone, `margin` times that constant.
//!
//! A surface inside an elastic outer continuum (`ElasticRegion`: the near
//! field's outer continuum responds linearly from first contact on) is linear by
//! the model, so it passes. What the model assumes there is reported beside
//! the checks, as a premise with its figure ([`LinearityCheck::strain_premise`]):
//! that the strains are small enough for sand to respond elastically, the
//! largest normal strain increment `|T.nu| / M` and engineering shear strain
//! `|T_t| / mu` on any face against `strain_limit` (default 1e-5, the linear
//! cyclic threshold shear strain of sands: Vucetic 1994, J. Geotech. Eng.
//! 120, 2208-2228; below it the shear modulus of sand has not yet begun to
//! fall). It is not a check of the source (the source is the model's, and
//! the model is linear there) but of how far real sand would follow the
//! model. A surface that is not wholly beyond the region's radius plus its
//! interface layer (one element: the layer meets the heap through contact)
//! is judged as a heap surface.

use crate::error::{FarFieldError, Result};
use serde::{Deserialize, Serialize};

/// What a failed check does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum OnFailure {
    /// Report a warning and go on.
    Warn,
    /// Stop with an error.
    Error,
}

/// The pressure-dependent strength line of the heap (the paper's strength
/// equation: `Y = S_c + (S_max - S_c) P / P_Smax`, capped at `S_max`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StrengthLine {
    /// Cohesion S_c, Pa.
    pub s_c: f64,
    /// Saturated strength S_max, Pa.
    pub s_max: f64,
    /// Pressure at which the strength saturates, P_Smax, Pa.
    pub p_smax: f64,
}

impl StrengthLine {
    /// The strength at pressure `p` (Pa; no strength in tension beyond the
    /// cohesion's own zero).
    pub fn at(&self, p: f64) -> f64 {
        if self.p_smax <= 0.0 {
            return self.s_max;
        }
        let p = p.clamp(0.0, self.p_smax);
        (self.s_c + (self.s_max - self.s_c) * p / self.p_smax).max(0.0)
    }
}

/// The lithostatic prestress of a heap under gravity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Prestress {
    /// Bulk density, kg/m^3.
    pub rho: f64,
    /// Gravity, m/s^2.
    pub g: f64,
    /// Lateral earth-pressure coefficient K0 = sigma_h / sigma_v.
    pub k0: f64,
}

impl Prestress {
    /// The prestress's principal stresses (compressive positive) at height
    /// `z` (m, z = 0 the surface): `(sigma_h, sigma_v)`, Pa.
    pub fn principal(&self, z: f64) -> (f64, f64) {
        let sv = self.rho * self.g * (-z).max(0.0);
        (self.k0 * sv, sv)
    }

    /// The lithostatic mean pressure at height `z`, Pa.
    pub fn pressure(&self, z: f64) -> f64 {
        let (sh, sv) = self.principal(z);
        (2.0 * sh + sv) / 3.0
    }

    /// The magnitude of the prestress's shear traction on a face of unit
    /// normal `n` at height `z`, Pa: `(sigma_v - sigma_h) |n_z| sqrt(1 - n_z^2)`.
    pub fn shear_traction(&self, z: f64, n: [f64; 3]) -> f64 {
        let (sh, sv) = self.principal(z);
        let nz = n[2].clamp(-1.0, 1.0);
        (sv - sh).abs() * nz.abs() * (1.0 - nz * nz).max(0.0).sqrt()
    }

    /// K0 of a heap relaxed under its own weight: the elastic at-rest value
    /// `nu / (1 - nu)`, raised to where the strength line caps the
    /// deviatoric stress (`sigma_v - sigma_h = Y(p)`) if the elastic value
    /// would exceed it (cohesionless line of slope `k = S_max / P_Smax`:
    /// `K0 = (3 - k) / (3 + 2 k)`, 0.25 for the default slope 1.5).
    pub fn relaxed_k0(poisson: f64, strength: Option<&StrengthLine>) -> f64 {
        let elastic = poisson / (1.0 - poisson);
        match strength {
            Some(s) if s.p_smax > 0.0 => {
                let k = (s.s_max - s.s_c).max(0.0) / s.p_smax;
                let capped = ((3.0 - k) / (3.0 + 2.0 * k)).clamp(0.0, 1.0);
                elastic.max(capped)
            }
            _ => elastic,
        }
    }
}

/// An elastic outer continuum: beyond `radius` the near field's medium responds
/// linearly (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ElasticRegion {
    /// Its inner radius, m.
    pub radius: f64,
    /// Distance beyond `radius` a surface must keep, m (the interface layer).
    pub interface: f64,
    /// Its P-wave modulus `lambda + 2 mu`, Pa.
    pub p_modulus: f64,
    /// Its shear modulus, Pa.
    pub shear_modulus: f64,
    /// The largest strain increment taken as elastic (dimensionless).
    pub strain_limit: f64,
}

impl ElasticRegion {
    /// The default strain limit: the linear cyclic threshold shear strain
    /// of sands (Vucetic 1994).
    pub const SAND_LINEAR_THRESHOLD: f64 = 1.0e-5;
}

/// The check's settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LinearityCheck {
    /// Elastic limit of the EOS, P_el, Pa (the paper's final model: 1 kPa).
    pub p_el: f64,
    /// A constant yield strength for the shear check, Pa; `None` skips it
    /// unless `strength` is given.
    pub yield_strength: Option<f64>,
    /// The pressure-dependent strength line for the shear check (takes the
    /// place of `yield_strength`).
    pub strength: Option<StrengthLine>,
    /// The prestress the recorded tractions are perturbations from.
    pub prestress: Option<Prestress>,
    /// Linear when peak <= margin * limit (default 0.5).
    pub margin: f64,
    /// Warning or error.
    pub on_failure: OnFailure,
    /// An elastic outer continuum, whose surfaces are judged by their strains.
    #[serde(default)]
    pub elastic_region: Option<ElasticRegion>,
}

impl Default for LinearityCheck {
    fn default() -> Self {
        Self {
            p_el: 1.0e3,
            yield_strength: None,
            strength: None,
            prestress: None,
            margin: 0.5,
            on_failure: OnFailure::Warn,
            elastic_region: None,
        }
    }
}

/// The extremes one face saw.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct FacePeaks {
    /// Height of the face's centroid, m.
    pub z: f64,
    /// Its unit outward normal.
    pub normal: [f64; 3],
    /// Largest compressive normal stress increment -T.nu, Pa, and its time, s.
    pub peak_pressure: f64,
    /// Time of `peak_pressure`, s.
    pub peak_pressure_time: f64,
    /// Most tensile normal stress increment (the smallest -T.nu), Pa.
    pub min_pressure: f64,
    /// Largest shear traction increment, Pa.
    pub peak_shear: f64,
    /// Time of `peak_shear`, s.
    pub peak_shear_time: f64,
}

/// Peaks of the tractions recorded on a surface.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct LinearityReport {
    /// Peak compressive normal stress -T.nu, Pa (the pressure estimate).
    pub peak_pressure: f64,
    /// Time of that peak, s.
    pub peak_pressure_time: f64,
    /// Face of that peak (index into the given faces).
    pub peak_pressure_face: usize,
    /// Peak shear traction, Pa.
    pub peak_shear: f64,
    /// Per face, its extremes (empty for a report made without face
    /// positions).
    #[serde(default)]
    pub faces: Vec<FacePeaks>,
}

impl LinearityReport {
    /// Update with one sample of tractions (Pa) at time t (s) on faces with
    /// these outward normals and centroids (m).
    pub fn update(
        &mut self,
        t: f64,
        traction: &[[f64; 3]],
        normals: &[[f64; 3]],
        centroids: &[[f64; 3]],
    ) {
        if self.faces.len() != normals.len() {
            self.faces = normals
                .iter()
                .zip(centroids.iter().chain(std::iter::repeat(&[0.0; 3])))
                .map(|(n, c)| FacePeaks {
                    z: c[2],
                    normal: *n,
                    ..Default::default()
                })
                .collect();
        }
        for (f, (tr, n)) in traction.iter().zip(normals).enumerate() {
            let tn = tr[0] * n[0] + tr[1] * n[1] + tr[2] * n[2];
            let p = -tn;
            if p > self.peak_pressure {
                self.peak_pressure = p;
                self.peak_pressure_time = t;
                self.peak_pressure_face = f;
            }
            let s = [tr[0] - tn * n[0], tr[1] - tn * n[1], tr[2] - tn * n[2]];
            let sh = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
            self.peak_shear = self.peak_shear.max(sh);
            let fp = &mut self.faces[f];
            if p > fp.peak_pressure {
                fp.peak_pressure = p;
                fp.peak_pressure_time = t;
            }
            fp.min_pressure = fp.min_pressure.min(p);
            if sh > fp.peak_shear {
                fp.peak_shear = sh;
                fp.peak_shear_time = t;
            }
        }
    }
}

impl LinearityCheck {
    /// The compressive increment face `fp` may take, Pa (module docs).
    fn pressure_limit(&self, fp: &FacePeaks) -> f64 {
        let p0 = self.prestress.map_or(0.0, |s| s.pressure(fp.z));
        self.margin * (self.p_el - p0).max(0.0)
    }

    /// The shear traction increment face `fp` may take, Pa; `None` without
    /// a shear check.
    fn shear_limit(&self, fp: &FacePeaks) -> Option<f64> {
        match (&self.strength, self.yield_strength) {
            (Some(line), _) => {
                let (p0, tau0) = self.prestress.map_or((0.0, 0.0), |s| {
                    (s.pressure(fp.z), s.shear_traction(fp.z, fp.normal))
                });
                let y = line.at(p0 + fp.min_pressure.min(0.0));
                Some(self.margin * (y - tau0).max(0.0))
            }
            (None, Some(y)) => Some(self.margin * y),
            (None, None) => None,
        }
    }

    /// As [`LinearityCheck::evaluate`] for a surface of radius `radius` (m):
    /// inside an elastic outer continuum it is linear by the model (no message),
    /// elsewhere it is judged as a heap surface.
    pub fn evaluate_at(
        &self,
        surface: &str,
        r: &LinearityReport,
        radius: f64,
    ) -> Result<Vec<String>> {
        if self.elastic_region_at(radius).is_some() {
            return Ok(Vec::new());
        }
        self.evaluate(surface, r)
    }

    /// The elastic outer continuum if a surface of radius `radius` lies in it.
    fn elastic_region_at(&self, radius: f64) -> Option<ElasticRegion> {
        self.elastic_region
            .filter(|e| radius >= e.radius + e.interface)
    }

    /// For a surface of radius `radius` in an elastic outer continuum: its
    /// largest strain increments `[normal, shear]` (module docs) and the
    /// strain limit; `None` elsewhere.
    pub fn strain_premise(&self, r: &LinearityReport, radius: f64) -> Option<([f64; 2], f64)> {
        let el = self.elastic_region_at(radius)?;
        let normal = r
            .faces
            .iter()
            .map(|f| f.peak_pressure.abs().max(f.min_pressure.abs()))
            .fold(r.peak_pressure.abs(), f64::max)
            / el.p_modulus;
        Some(([normal, r.peak_shear / el.shear_modulus], el.strain_limit))
    }

    /// Apply the check to a report for the surface named `surface`: Ok(messages)
    /// with one warning per failed limit when `on_failure` is `Warn` (empty when
    /// linear), or an error when it is `Error` and a limit failed.
    pub fn evaluate(&self, surface: &str, r: &LinearityReport) -> Result<Vec<String>> {
        let mut msgs = Vec::new();
        if r.faces.is_empty() {
            // A report without face positions: the constant limits.
            let lim = self.margin * self.p_el;
            if r.peak_pressure > lim {
                msgs.push(format!(
                    "surface {surface}: peak pressure {:.4e} Pa (face {}, t = {:.4e} s) exceeds {} x P_el = {:.4e} Pa: the surface is not in the linear region; use a larger coupling radius",
                    r.peak_pressure, r.peak_pressure_face, r.peak_pressure_time, self.margin, lim
                ));
            }
            if let Some(y) = self.yield_strength {
                if r.peak_shear > self.margin * y {
                    msgs.push(format!(
                        "surface {surface}: peak shear traction {:.4e} Pa exceeds {} x yield strength = {:.4e} Pa",
                        r.peak_shear,
                        self.margin,
                        self.margin * y
                    ));
                }
            }
        } else {
            // The face that overshoots its own limit the most, per check.
            let worst_p = r
                .faces
                .iter()
                .enumerate()
                .map(|(i, fp)| (i, fp.peak_pressure - self.pressure_limit(fp)))
                .max_by(|a, b| a.1.total_cmp(&b.1));
            if let Some((i, over)) = worst_p {
                if over > 0.0 {
                    let fp = &r.faces[i];
                    let p0 = self.prestress.map_or(0.0, |s| s.pressure(fp.z));
                    msgs.push(format!(
                        "surface {surface}: peak pressure {:.4e} Pa (face {i} at z = {:.3} m, t = {:.4e} s) exceeds {} x (P_el {:.4e} - lithostatic {:.4e}) = {:.4e} Pa: the surface is not in the linear region; use a larger coupling radius",
                        fp.peak_pressure, fp.z, fp.peak_pressure_time, self.margin, self.p_el, p0, self.pressure_limit(fp)
                    ));
                }
            }
            let worst_s = r
                .faces
                .iter()
                .enumerate()
                .filter_map(|(i, fp)| self.shear_limit(fp).map(|l| (i, fp.peak_shear - l, l)))
                .max_by(|a, b| a.1.total_cmp(&b.1));
            if let Some((i, over, lim)) = worst_s {
                if over > 0.0 {
                    let fp = &r.faces[i];
                    msgs.push(format!(
                        "surface {surface}: peak shear traction {:.4e} Pa (face {i} at z = {:.3} m, t = {:.4e} s) exceeds {} x the strength left above the prestress there = {lim:.4e} Pa",
                        fp.peak_shear, fp.z, fp.peak_shear_time, self.margin
                    ));
                }
            }
        }
        if !msgs.is_empty() && self.on_failure == OnFailure::Error {
            return Err(FarFieldError::NotLinear(msgs.join("; ")));
        }
        Ok(msgs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One horizontal face facing down at depth `depth` (m) that saw the
    /// traction increment `t` (Pa) once.
    fn face_report(depth: f64, t: [f64; 3]) -> LinearityReport {
        let mut r = LinearityReport::default();
        r.update(0.0, &[t], &[[0.0, 0.0, -1.0]], &[[0.0, 0.0, -depth]]);
        r
    }

    fn check(prestress: bool) -> LinearityCheck {
        let strength = StrengthLine {
            s_c: 0.0,
            s_max: 1.5e6,
            p_smax: 1.0e6,
        };
        LinearityCheck {
            strength: Some(strength),
            prestress: prestress.then_some(Prestress {
                rho: 880.0,
                g: 9.81,
                k0: Prestress::relaxed_k0(0.125, Some(&strength)),
            }),
            ..Default::default()
        }
    }

    #[test]
    fn relaxed_k0_is_capped_by_the_strength_line() {
        // K = G: nu = 0.125, elastic K0 = 0.143; the slope 1.5 line caps
        // sigma_v - sigma_h at 1.5 p, i.e. K0 = (3 - 1.5) / (3 + 3) = 0.25.
        let s = StrengthLine {
            s_c: 0.0,
            s_max: 1.5e6,
            p_smax: 1.0e6,
        };
        let k0 = Prestress::relaxed_k0(0.125, Some(&s));
        assert!((k0 - 0.25).abs() < 1e-12, "{k0}");
        // At that K0 the lithostatic state is on the strength line.
        let ps = Prestress {
            rho: 880.0,
            g: 9.81,
            k0,
        };
        let (sh, sv) = ps.principal(-0.1);
        assert!(((sv - sh) - s.at(ps.pressure(-0.1))).abs() < 1e-9 * sv);
        assert!((Prestress::relaxed_k0(0.125, None) - 0.125 / 0.875).abs() < 1e-15);
    }

    #[test]
    fn without_prestress_the_limit_is_half_p_el() {
        // Reference: the constant limit margin * P_el = 500 Pa.
        let c = check(false);
        let compressive = |p: f64| [0.0, 0.0, p]; // -T.nu = p for nu = -z
        assert!(c
            .evaluate("s", &face_report(0.3, compressive(490.0)))
            .unwrap()
            .is_empty());
        let w = c
            .evaluate("s", &face_report(0.3, compressive(510.0)))
            .unwrap();
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].contains("peak pressure"), "{w:?}");
    }

    #[test]
    fn the_prestress_takes_its_share_of_the_elastic_range() {
        // At 20 cm the lithostatic mean pressure is 880 * 9.81 * 0.2 * 1.5 / 3
        // = 863 Pa, so 0.5 * (1000 - 863) = 68 Pa are left; at 40 cm it is
        // above P_el and nothing is.
        let c = check(true);
        let p0 = 880.0 * 9.81 * 0.2 * (1.0 + 2.0 * 0.25) / 3.0;
        let lim = 0.5 * (1.0e3 - p0);
        let r = |d, p| face_report(d, [0.0, 0.0, p]);
        assert!(c.evaluate("s", &r(0.2, 0.9 * lim)).unwrap().is_empty());
        assert_eq!(c.evaluate("s", &r(0.2, 1.1 * lim)).unwrap().len(), 1);
        assert_eq!(c.evaluate("s", &r(0.4, 1.0)).unwrap().len(), 1);
        // The same increment passes the constant check.
        assert!(check(false)
            .evaluate("s", &r(0.2, 1.1 * lim))
            .unwrap()
            .is_empty());
    }

    #[test]
    fn an_elastic_region_is_linear_by_the_model_with_its_strain_premise() {
        // M = 17 MPa, mu = 8 MPa: 1e-5 of strain is 170 Pa normal, 80 Pa
        // shear. A surface at 0.5 m beyond a region from 0.3 m (interface
        // 0.06 m) passes where the heap check (prestress at 0.5 m above
        // P_el) fails it, and reports its strains: 200 Pa is 1.176e-5.
        let mut c = check(true);
        c.elastic_region = Some(ElasticRegion {
            radius: 0.3,
            interface: 0.06,
            p_modulus: 17.0e6,
            shear_modulus: 8.0e6,
            strain_limit: ElasticRegion::SAND_LINEAR_THRESHOLD,
        });
        let r = |p: f64, s: f64| face_report(0.5, [s, 0.0, p]);
        assert!(c.evaluate_at("s", &r(200.0, 0.0), 0.5).unwrap().is_empty());
        assert!(!c.evaluate("s", &r(200.0, 0.0)).unwrap().is_empty());
        let ([n, sh], lim) = c.strain_premise(&r(200.0, 90.0), 0.5).unwrap();
        assert!((n - 200.0 / 17.0e6).abs() < 1e-15 && (sh - 90.0 / 8.0e6).abs() < 1e-15);
        assert_eq!(lim, 1e-5);
        // Tension counts as much as compression.
        let ([n, _], _) = c.strain_premise(&r(-200.0, 0.0), 0.5).unwrap();
        assert!((n - 200.0 / 17.0e6).abs() < 1e-15);
        // Within the interface layer: a heap surface again.
        assert!(!c.evaluate_at("s", &r(150.0, 0.0), 0.33).unwrap().is_empty());
        assert!(c.strain_premise(&r(150.0, 0.0), 0.33).is_none());
    }

    #[test]
    fn the_shear_limit_follows_the_pressure() {
        // A horizontal face carries no prestress shear; the strength at 5 cm
        // is 1.5 * p0 = 1.5 * 880 * 9.81 * 0.05 * 0.5 = 324 Pa, so 162 Pa of
        // shear increment are allowed; a tensile increment lowers it.
        let c = check(true);
        let p0 = 880.0 * 9.81 * 0.05 * 0.5;
        let lim = 0.5 * 1.5 * p0;
        let shear = |s: f64, p: f64| face_report(0.05, [s, 0.0, p]);
        assert!(c.evaluate("s", &shear(0.9 * lim, 0.0)).unwrap().is_empty());
        let w = c.evaluate("s", &shear(1.1 * lim, 0.0)).unwrap();
        assert!(w.iter().any(|m| m.contains("shear")), "{w:?}");
        // 100 Pa of tension at the same face: strength 1.5 (p0 - 100).
        let w = c.evaluate("s", &shear(0.9 * lim, -100.0)).unwrap();
        assert!(w.iter().any(|m| m.contains("shear")), "{w:?}");
        // An error when asked for one.
        let e = LinearityCheck {
            on_failure: OnFailure::Error,
            ..c
        };
        assert!(e.evaluate("s", &shear(1.1 * lim, 0.0)).is_err());
    }
}
