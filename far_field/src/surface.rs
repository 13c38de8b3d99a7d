//! The coupling surface: face centroids, outward normals and areas, its symmetry
//! and how it is closed, validated once at creation.
//!
//! Physics choices:
//! - Each face is flat; fields are sampled at its centroid and integrated with the
//!   one-point (midpoint) rule, exact for the geometric moments used below.
//! - A 30 degree sector (vertical impact, axisymmetric problem) is rebuilt into the
//!   full surface by `copies` rotations about the vertical axis through the source
//!   point x0. Rather than materialising the copies, surface integrals of the sector
//!   are rotated: a vector integral v becomes sum_k R_k v and a tensor integral T
//!   becomes sum_k R_k T R_k^T, which is the same sum term by term.
//! - [`Closure::Closed`]: the surface must enclose x0 on its own (full-space tests).
//!   [`Closure::FreeSurface`]: the surface lies in z <= z_free and is closed by the
//!   traction-free plane z = z_free (the half-space coupling surface of the impact).
//!   The closing disk carries no traction, so it adds nothing to the force; for the
//!   moment it is left out, which is exact with half-space Green's functions (their
//!   traction vanishes on the free surface, docs/physics.md section 5), and the disk's
//!   would-be contribution, lambda delta_pq u_z + mu (u_p delta_qz + u_q delta_pz),
//!   cancels exactly in the effective surface source M_xx - k M_zz, M_yy - k M_zz,
//!   M_xy (see `representation`).
//! - Closure is checked by the divergence theorem on the rebuilt surface: the
//!   vector area sum_f n_f A_f must vanish (its horizontal part, for the free-surface
//!   closure) and D = sum_f (x_f - x0) n_f^T A_f must equal V I with V > 0 (the
//!   enclosed volume; a negative V means inward normals); for the free-surface
//!   closure the components D_xz, D_yz that the disk would fill are not checked.
//!   Both checks are exact for flat faces, so the tolerance only absorbs round-off
//!   and small seams of a surface cut from a mesh.

use crate::error::{FarFieldError, Result};
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// How the given faces relate to the full coupling surface.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Symmetry {
    /// The faces are the whole surface.
    Full,
    /// The faces are a sector of `angle_deg` degrees about the vertical axis through
    /// x0, starting at azimuth 0; `copies` rotations by `angle_deg` rebuild the whole
    /// surface (`angle_deg * copies` must be 360).
    Sector {
        /// Opening angle of the sector, degrees.
        angle_deg: f64,
        /// Number of rotated copies that make the full surface (12 for 30 degrees).
        copies: usize,
    },
}

/// How the surface is closed around the source.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Closure {
    /// A closed surface in a full space.
    Closed,
    /// Open at the traction-free plane z = `z_free` (m), which closes it.
    FreeSurface {
        /// Height of the free surface, m (0 in the run's frame).
        z_free: f64,
    },
}

/// Tolerances of the geometry validation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ValidationOptions {
    /// Closure residuals relative to the total area (vector area) and to V (the
    /// D = V I check). Default 1e-4: flat faces close to round-off (1e-14); a
    /// single flipped face among 5000 leaves 4e-4.
    pub closure_tol: f64,
    /// A face whose normal makes more than this angle (degrees) with the direction
    /// from x0 is reported as an inconsistent normal. Default 120: a surface cut
    /// from a tetrahedral mesh is jagged, so normals may tilt well away from radial,
    /// but not point back at the source.
    pub max_normal_angle_deg: f64,
}

impl Default for ValidationOptions {
    fn default() -> Self {
        Self {
            closure_tol: 1e-4,
            max_normal_angle_deg: 120.0,
        }
    }
}

/// Closure diagnostics of the rebuilt surface.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ClosureReport {
    /// Total area of the rebuilt surface, m^2 (closing disk excluded).
    pub area: f64,
    /// Enclosed volume from the divergence theorem, m^3.
    pub volume: f64,
    /// Relative vector-area residual.
    pub vector_area_residual: f64,
    /// Relative residual of D = V I.
    pub volume_moment_residual: f64,
    /// Area of the closing free-surface disk, m^2 (0 for a closed surface).
    pub free_surface_area: f64,
    /// Mean distance of the face centroids from x0, m (the coupling radius of a sphere).
    pub mean_radius: f64,
}

/// A validated coupling surface.
#[derive(Debug, Clone)]
pub struct SurfaceGeometry {
    centroids: Vec<[f64; 3]>,
    normals: Vec<[f64; 3]>,
    areas: Vec<f64>,
    symmetry: Symmetry,
    closure: Closure,
    x0: [f64; 3],
    rotations: Vec<Matrix3<f64>>,
    report: ClosureReport,
}

fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Rotation matrix about z by `angle` radians.
pub fn rotation_z(angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

impl SurfaceGeometry {
    /// Build and validate with default tolerances; see [`Self::with_options`].
    pub fn new(
        centroids: Vec<[f64; 3]>,
        normals: Vec<[f64; 3]>,
        areas: Vec<f64>,
        symmetry: Symmetry,
        closure: Closure,
        x0: [f64; 3],
    ) -> Result<Self> {
        Self::with_options(
            centroids,
            normals,
            areas,
            symmetry,
            closure,
            x0,
            ValidationOptions::default(),
        )
    }

    /// Build and validate a surface. `centroids` (m), unit outward `normals` and
    /// `areas` (m^2) per face; `x0` (m) is the point the equivalent source sits at.
    /// Errors: mismatched lengths, non-finite values, zero-area faces, non-unit or
    /// inconsistent normals, bad symmetry, or a surface that is not closed.
    pub fn with_options(
        centroids: Vec<[f64; 3]>,
        normals: Vec<[f64; 3]>,
        areas: Vec<f64>,
        symmetry: Symmetry,
        closure: Closure,
        x0: [f64; 3],
        opts: ValidationOptions,
    ) -> Result<Self> {
        let n = centroids.len();
        if n == 0 {
            return Err(FarFieldError::Shape("no faces".into()));
        }
        if normals.len() != n || areas.len() != n {
            return Err(FarFieldError::Shape(format!(
                "{} centroids, {} normals and {} areas: need one of each per face",
                n,
                normals.len(),
                areas.len()
            )));
        }
        if !finite(&x0) {
            return Err(FarFieldError::Parameter(format!(
                "source point x0 {x0:?} is not finite"
            )));
        }
        for f in 0..n {
            if !finite(&centroids[f]) {
                return Err(FarFieldError::NotFinite {
                    what: "centroid",
                    face: f,
                    value: centroids[f].to_vec(),
                });
            }
            if !finite(&normals[f]) {
                return Err(FarFieldError::NotFinite {
                    what: "normal",
                    face: f,
                    value: normals[f].to_vec(),
                });
            }
            if !areas[f].is_finite() {
                return Err(FarFieldError::NotFinite {
                    what: "area",
                    face: f,
                    value: vec![areas[f]],
                });
            }
        }
        let mean_area = areas.iter().map(|a| a.abs()).sum::<f64>() / n as f64;
        let min_area = 1e-9 * mean_area;
        for (f, &a) in areas.iter().enumerate() {
            if a <= min_area || a <= 0.0 {
                return Err(FarFieldError::ZeroArea {
                    face: f,
                    area: a,
                    min: min_area,
                });
            }
        }
        for (f, nv) in normals.iter().enumerate() {
            let l = Vector3::from(*nv).norm();
            if (l - 1.0).abs() > 1e-6 {
                return Err(FarFieldError::NormalLength { face: f, length: l });
            }
        }
        let cos_max = opts.max_normal_angle_deg.to_radians().cos();
        let x0v = Vector3::from(x0);
        let mut bad = 0;
        let mut first = 0;
        for f in 0..n {
            let d = Vector3::from(centroids[f]) - x0v;
            let dn = d.norm();
            if dn > 0.0 && d.dot(&Vector3::from(normals[f])) < cos_max * dn {
                if bad == 0 {
                    first = f;
                }
                bad += 1;
            }
        }
        if bad > 0 {
            return Err(FarFieldError::InconsistentNormals { count: bad, first });
        }
        let rotations = match symmetry {
            Symmetry::Full => vec![Matrix3::identity()],
            Symmetry::Sector { angle_deg, copies } => {
                if copies == 0
                    || angle_deg.is_nan()
                    || angle_deg <= 0.0
                    || (angle_deg * copies as f64 - 360.0).abs() > 1e-6
                {
                    return Err(FarFieldError::Symmetry(format!(
                        "sector of {angle_deg} degrees with {copies} copies: angle times copies must be 360"
                    )));
                }
                let tol = 1e-6 + 1e-3 * angle_deg;
                for (f, c) in centroids.iter().enumerate() {
                    let (dx, dy) = (c[0] - x0[0], c[1] - x0[1]);
                    if dx.hypot(dy) < 1e-12 {
                        continue;
                    }
                    let phi = dy.atan2(dx).to_degrees();
                    if phi < -tol || phi > angle_deg + tol {
                        return Err(FarFieldError::Symmetry(format!(
                            "face {f} is at azimuth {phi:.3} degrees, outside the sector 0..{angle_deg} degrees"
                        )));
                    }
                }
                (0..copies)
                    .map(|k| rotation_z((k as f64 * angle_deg).to_radians()))
                    .collect()
            }
        };
        let mut g = Self {
            centroids,
            normals,
            areas,
            symmetry,
            closure,
            x0,
            rotations,
            report: ClosureReport {
                area: 0.0,
                volume: 0.0,
                vector_area_residual: 0.0,
                volume_moment_residual: 0.0,
                free_surface_area: 0.0,
                mean_radius: 0.0,
            },
        };
        g.report = g.check_closure(opts)?;
        Ok(g)
    }

    fn check_closure(&self, opts: ValidationOptions) -> Result<ClosureReport> {
        let x0 = Vector3::from(self.x0);
        let mut s = Vector3::zeros();
        let mut d = Matrix3::zeros();
        let mut area = 0.0;
        let mut rsum = 0.0;
        for f in 0..self.len() {
            let a = self.areas[f];
            let nv = Vector3::from(self.normals[f]);
            let r = Vector3::from(self.centroids[f]) - x0;
            s += nv * a;
            d += r * nv.transpose() * a;
            area += a;
            rsum += r.norm() * a;
        }
        let s = self.rotate_vector(&s);
        let d = self.rotate_tensor(&d);
        let copies = self.rotations.len() as f64;
        area *= copies;
        let mean_radius = rsum * copies / area;
        let (var, free_area, e) = match self.closure {
            Closure::Closed => (s.norm() / area, 0.0, d),
            Closure::FreeSurface { z_free } => {
                let tol = 1e-9 * mean_radius;
                if let Some(f) = self.centroids.iter().position(|c| c[2] > z_free + tol) {
                    return Err(FarFieldError::NotClosed(format!(
                        "face {f} is above the free surface z = {z_free} m (z = {} m); a free-surface closure needs every face at z <= z_free",
                        self.centroids[f][2]
                    )));
                }
                // The disk z = z_free (outward normal +z) closes the surface; its area
                // is -s_z and it adds A_d (xbar_disk - x0)_p to D_pz. D_zz gets
                // A_d (z_free - z0); D_xz, D_yz depend on the unknown disk centroid
                // and are set to their closed-surface values so as not to be checked.
                let free_area = -s.z;
                let mut e = d;
                e[(2, 2)] += free_area * (z_free - self.x0[2]);
                e[(0, 2)] = 0.0;
                e[(1, 2)] = 0.0;
                if free_area <= 0.0 {
                    return Err(FarFieldError::NotClosed(format!(
                        "the faces' vector area points up ({:.3e} m^2): a surface below the free surface with outward normals has a downward vector area",
                        s.z
                    )));
                }
                (s.xy().norm() / area, free_area, e)
            }
        };
        let volume = e.trace() / 3.0;
        let vmr = (e - Matrix3::identity() * volume).abs().max() / volume.abs().max(1e-300);
        if volume <= 0.0 {
            return Err(FarFieldError::NotClosed(format!(
                "the enclosed volume from the divergence theorem is {volume:.3e} m^3 (not positive): the normals point inward or the surface does not enclose x0"
            )));
        }
        if var > opts.closure_tol || vmr > opts.closure_tol {
            let what = match self.closure {
                Closure::Closed => "a closed surface",
                Closure::FreeSurface { .. } => "a surface closed by the free surface",
            };
            return Err(FarFieldError::NotClosed(format!(
                "as {what}: vector-area residual {var:.2e} and volume-moment residual {vmr:.2e} (relative; tolerance {:.1e}); a face is missing, duplicated or flipped, or the closure mode is wrong",
                opts.closure_tol
            )));
        }
        Ok(ClosureReport {
            area,
            volume,
            vector_area_residual: var,
            volume_moment_residual: vmr,
            free_surface_area: free_area,
            mean_radius,
        })
    }

    /// Number of faces given (the sector's faces for a sector surface).
    pub fn len(&self) -> usize {
        self.centroids.len()
    }

    /// True when there are no faces (never, for a validated surface).
    pub fn is_empty(&self) -> bool {
        self.centroids.is_empty()
    }

    /// Face centroids, m.
    pub fn centroids(&self) -> &[[f64; 3]] {
        &self.centroids
    }

    /// Unit outward normals.
    pub fn normals(&self) -> &[[f64; 3]] {
        &self.normals
    }

    /// Face areas, m^2.
    pub fn areas(&self) -> &[f64] {
        &self.areas
    }

    /// The symmetry.
    pub fn symmetry(&self) -> Symmetry {
        self.symmetry
    }

    /// The closure mode.
    pub fn closure(&self) -> Closure {
        self.closure
    }

    /// The source point x0, m.
    pub fn x0(&self) -> [f64; 3] {
        self.x0
    }

    /// Closure diagnostics of the rebuilt surface.
    pub fn report(&self) -> ClosureReport {
        self.report
    }

    /// The rotations that rebuild the full surface (one identity for `Full`).
    pub fn rotations(&self) -> &[Matrix3<f64>] {
        &self.rotations
    }

    /// sum_k R_k v: a vector integral over the sector turned into one over the full surface.
    pub fn rotate_vector(&self, v: &Vector3<f64>) -> Vector3<f64> {
        self.rotations.iter().map(|r| r * v).sum()
    }

    /// sum_k R_k T R_k^T: a tensor integral over the sector turned into one over the full surface.
    pub fn rotate_tensor(&self, t: &Matrix3<f64>) -> Matrix3<f64> {
        self.rotations.iter().map(|r| r * t * r.transpose()).sum()
    }
}
