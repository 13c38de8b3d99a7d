//! The graded tetrahedral mesh of the target sector.
//!
//! Domain: `0 <= theta <= angle_deg` about the z axis, `r <= radius`,
//! `-depth <= z <= 0`; the impact point is the origin.
//!
//! Method (no external mesher):
//! 1. *Initial mesh.* The circular-sector cross-section is triangulated
//!    quasi-uniformly with spacing `INITIAL_SPACING` times the largest size
//!    (`h_max`, or `h_far` with an outer zone): concentric rings
//!    of points (ring k at radius `k dr`, with about `k dr theta / dr` arc
//!    segments), neighbouring rings joined by a triangle strip that advances
//!    along whichever ring's next point has the smaller angle. The
//!    triangulation is extruded in z into layers of prisms, and each prism is
//!    split into three tets by the global vertex index rule: the diagonal of
//!    each quad side runs from the lower-numbered vertex in the upper layer
//!    to the higher-numbered vertex in the lower layer. Neighbouring prisms
//!    therefore cut their shared quad the same way and the mesh conforms.
//! 2. *Grading.* Conforming longest-edge bisection ([`super::bisection`])
//!    until every tet's longest edge is at most `SPLIT_FACTOR * h(centroid)`,
//!    `h(d) = min(h_max, h_min + growth * d)`, d = distance from the origin;
//!    with an outer zone (`fine_radius > 0`), beyond `fine_radius` the size
//!    grows again from `h(fine_radius)` by `growth` up to `h_far`
//!    ([`SectorMeshSpec::size_at`]). The outer zone is for runs whose
//!    measurements lie within `fine_radius` (the parametric studies' sensor
//!    lines end at 40 cm): there the waves need elements no larger than their
//!    pulse, beyond it the mesh only has to carry them away.
//!    `SPLIT_FACTOR` is chosen so that the mean edge length of a tet is about
//!    h (a bisection mesh has longest edge / mean edge of about 1.3).
//!    Midpoints of edges on the outer wall are projected radially onto
//!    r = radius; midpoints on the planes stay on them (the wedge plane's
//!    midpoints are re-projected to remove rounding).
//! 3. *Smoothing* ([`super::smoothing`]): a few sweeps of quality-guarded
//!    Laplacian smoothing that move each node towards the centroid of its
//!    neighbours (boundary nodes within their surfaces) only when the worst
//!    quality of the surrounding tets improves.
//! 4. *Ordering* ([`super::space_filling`]): elements sorted along a Morton
//!    curve of their centroids, nodes numbered by first use.
//!
//! Every step is sequential or order-independent, so the same spec gives the
//! same mesh bit for bit.

use super::bisection::Refiner;
use super::error::MeshError;
use super::smoothing::smooth;
use super::space_filling::reorder_space_filling;
use super::tags;
use super::tet_mesh::{orient_positive, TetMesh};

/// Longest-edge limit of a tet, in units of the target edge length h.
pub const SPLIT_FACTOR: f64 = 1.5;
/// Spacing of the initial (unrefined) mesh, in units of h_max.
pub const INITIAL_SPACING: f64 = 0.9;
/// Largest element count the generators accept (about 6 GB of working memory;
/// 2.5 M tets take 0.36 GB).
pub const MAX_TETS: f64 = 4.0e7;

/// Parameters of the graded sector mesh.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SectorMeshSpec {
    /// Sector radius (m).
    pub radius: f64,
    /// Target depth (m); the target fills -depth <= z <= 0.
    pub depth: f64,
    /// Sector angle (degrees), in (0, 180].
    pub angle_deg: f64,
    /// Target edge length at the impact point (m).
    pub h_min: f64,
    /// Largest target edge length (m).
    pub h_max: f64,
    /// Growth of the target edge length with distance d from the origin
    /// (dimensionless): h(d) = min(h_max, h_min + growth * d).
    pub growth: f64,
    /// Outer zone (m): beyond this distance from the origin the edge length
    /// grows again, from its value here by `growth`, up to `h_far`. 0 (the
    /// default): no outer zone, `h_max` caps the size everywhere.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub fine_radius: f64,
    /// Largest edge length in the outer zone (m), at least `h_max`; used
    /// only with `fine_radius > 0`.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub h_far: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl SectorMeshSpec {
    /// Target edge length (m) at point `p` (m).
    pub fn size_at(&self, p: &[f64; 3]) -> f64 {
        let d = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        let inner = |d: f64| (self.h_min + self.growth * d).min(self.h_max);
        if self.fine_radius > 0.0 && d > self.fine_radius {
            (inner(self.fine_radius) + self.growth * (d - self.fine_radius)).min(self.h_far)
        } else {
            inner(d)
        }
    }

    /// The largest edge length the size function reaches (m).
    pub fn largest_size(&self) -> f64 {
        if self.fine_radius > 0.0 {
            self.h_max.max(self.h_far)
        } else {
            self.h_max
        }
    }

    /// Exact volume of the sector (m^3).
    pub fn exact_volume(&self) -> f64 {
        self.angle_deg / 360.0 * std::f64::consts::PI * self.radius * self.radius * self.depth
    }

    /// Checks the parameters, naming the first invalid one.
    pub fn check(&self) -> Result<(), MeshError> {
        let bad = |field, value, expected: &str| {
            Err(MeshError::InvalidSpec {
                field,
                value,
                expected: expected.to_string(),
            })
        };
        let pos = |v: f64| v.is_finite() && v > 0.0;
        if !pos(self.radius) {
            return bad("radius", self.radius, "must be a positive length (m)");
        }
        if !pos(self.depth) {
            return bad("depth", self.depth, "must be a positive length (m)");
        }
        if !(self.angle_deg.is_finite() && self.angle_deg > 0.0 && self.angle_deg <= 180.0) {
            return bad("angle_deg", self.angle_deg, "must be in (0, 180] degrees");
        }
        if !pos(self.h_min) {
            return bad("h_min", self.h_min, "must be a positive length (m)");
        }
        if !(pos(self.h_max) && self.h_max >= self.h_min) {
            return bad("h_max", self.h_max, "must be a length (m) >= h_min");
        }
        if !(self.growth.is_finite() && self.growth >= 0.0) {
            return bad("growth", self.growth, "must be >= 0 (dimensionless)");
        }
        if !(self.fine_radius.is_finite() && self.fine_radius >= 0.0) {
            return bad(
                "fine_radius",
                self.fine_radius,
                "must be 0 (no outer zone) or a positive length (m)",
            );
        }
        if self.fine_radius > 0.0 && !(self.h_far.is_finite() && self.h_far >= self.h_max) {
            return bad(
                "h_far",
                self.h_far,
                "must be a length (m) >= h_max when fine_radius is set",
            );
        }
        Ok(())
    }

    /// Rough element count of the generated mesh: the integral of
    /// 1 / (C h^3) over the sector, with C = 0.07 the mean tet volume of a
    /// bisection mesh in units of h^3 (measured).
    pub fn estimated_tets(&self) -> f64 {
        let n = 128;
        let theta = self.angle_deg.to_radians();
        let (dr, dz) = (self.radius / n as f64, self.depth / n as f64);
        let mut sum = 0.0;
        for i in 0..n {
            let r = (i as f64 + 0.5) * dr;
            for j in 0..n {
                let z = -(j as f64 + 0.5) * dz;
                let h = self.size_at(&[r, 0.0, z]).min(self.radius).min(self.depth);
                sum += theta * r * dr * dz / (0.07 * h * h * h);
            }
        }
        sum
    }

    /// Moves `p` onto the boundary surfaces named by `tag`.
    pub fn project(&self, p: &mut [f64; 3], tag: u8) {
        let (s, c) = self.angle_deg.to_radians().sin_cos();
        let outer = tag & tags::OUTER != 0;
        let y0 = tag & tags::SYM_Y0 != 0;
        let wedge = tag & tags::SYM_WEDGE != 0;
        if y0 && wedge {
            p[0] = 0.0;
            p[1] = 0.0;
        } else if y0 {
            p[1] = 0.0;
            if outer {
                p[0] = self.radius;
            }
        } else if wedge {
            let t = if outer {
                self.radius
            } else {
                p[0] * c + p[1] * s
            };
            p[0] = t * c;
            p[1] = t * s;
        } else if outer {
            let r = p[0].hypot(p[1]);
            if r > 0.0 {
                p[0] *= self.radius / r;
                p[1] *= self.radius / r;
            }
        }
        if tag & tags::TOP != 0 {
            p[2] = 0.0;
        }
        if tag & tags::BOTTOM != 0 {
            p[2] = -self.depth;
        }
    }
}

/// Generates the graded, conforming, positively oriented mesh of the sector
/// (see the module docs for the method).
pub fn generate_sector(spec: &SectorMeshSpec) -> Result<TetMesh, MeshError> {
    spec.check()?;
    let estimate = spec.estimated_tets();
    if estimate > MAX_TETS {
        return Err(MeshError::TooManyElements {
            estimate,
            limit: MAX_TETS,
        });
    }
    let spacing = (INITIAL_SPACING * spec.largest_size())
        .min(spec.radius)
        .min(spec.depth);
    let (nodes, node_tags, tets) = initial_mesh(spec, spacing);
    let mut refiner = Refiner::new(nodes, node_tags, tets, |p: &mut [f64; 3], t: u8| {
        spec.project(p, t)
    });
    refiner.refine(|c| spec.size_at(c), SPLIT_FACTOR);
    let (nodes, node_tags, tets) = refiner.into_parts();
    if nodes.len() > u32::MAX as usize {
        return Err(MeshError::IndexOverflow {
            what: "nodes",
            count: nodes.len(),
        });
    }
    let mut mesh = TetMesh {
        nodes,
        tets,
        node_tags,
    };
    smooth(&mut mesh, |p: &mut [f64; 3], t: u8| spec.project(p, t));
    reorder_space_filling(&mut mesh);
    Ok(mesh)
}

/// The 2-D ring triangulation of the sector cross-section: points (x, y),
/// their tags and triangles.
fn ring_triangulation(
    spec: &SectorMeshSpec,
    spacing: f64,
) -> (Vec<[f64; 2]>, Vec<u8>, Vec<[u32; 3]>) {
    let theta = spec.angle_deg.to_radians();
    let (s, c) = theta.sin_cos();
    let n_rings = ((spec.radius / spacing - 1e-9).ceil() as usize).max(1);
    let dr = spec.radius / n_rings as f64;
    let mut pts = vec![[0.0, 0.0]];
    let mut tg = vec![tags::SYM_Y0 | tags::SYM_WEDGE];
    let mut tris = Vec::new();
    // (first point index, number of segments) of the previous ring.
    let mut prev = (0u32, 0usize);
    for k in 1..=n_rings {
        let r = if k == n_rings {
            spec.radius
        } else {
            k as f64 * dr
        };
        let m = ((r * theta / dr).round() as usize).max(1);
        let start = pts.len() as u32;
        for j in 0..=m {
            let p = if j == 0 {
                [r, 0.0]
            } else if j == m {
                [r * c, r * s]
            } else {
                let phi = theta * j as f64 / m as f64;
                [r * phi.cos(), r * phi.sin()]
            };
            let mut t = 0;
            if j == 0 {
                t |= tags::SYM_Y0;
            }
            if j == m {
                t |= tags::SYM_WEDGE;
            }
            if k == n_rings {
                t |= tags::OUTER;
            }
            pts.push(p);
            tg.push(t);
        }
        let (ps, pm) = prev;
        if pm == 0 {
            for j in 0..m as u32 {
                tris.push([0, start + j, start + j + 1]);
            }
        } else {
            let (mut i, mut j) = (0usize, 0usize);
            while i < pm || j < m {
                // Advance on the outer ring if its next angle is not larger.
                let outer = i == pm || (j < m && (j + 1) * pm <= (i + 1) * m);
                let a = ps + i as u32;
                let b = start + j as u32;
                if outer {
                    tris.push([a, b, b + 1]);
                    j += 1;
                } else {
                    tris.push([a, b, a + 1]);
                    i += 1;
                }
            }
        }
        prev = (start, m);
    }
    (pts, tg, tris)
}

/// The initial conforming prism-split mesh.
fn initial_mesh(spec: &SectorMeshSpec, spacing: f64) -> (Vec<[f64; 3]>, Vec<u8>, Vec<[u32; 4]>) {
    let (pts, tg, tris) = ring_triangulation(spec, spacing);
    let n2 = pts.len() as u32;
    let n_layers = ((spec.depth / spacing - 1e-9).ceil() as usize).max(1);
    let mut nodes = Vec::with_capacity(pts.len() * (n_layers + 1));
    let mut node_tags = Vec::with_capacity(nodes.capacity());
    for l in 0..=n_layers {
        let z = if l == n_layers {
            -spec.depth
        } else {
            -spec.depth * l as f64 / n_layers as f64
        };
        let mut layer_tag = 0;
        if l == 0 {
            layer_tag |= tags::TOP;
        }
        if l == n_layers {
            layer_tag |= tags::BOTTOM;
        }
        for (p, t) in pts.iter().zip(&tg) {
            nodes.push([p[0], p[1], z]);
            node_tags.push(t | layer_tag);
        }
    }
    let mut tets = Vec::with_capacity(tris.len() * n_layers * 3);
    for l in 0..n_layers as u32 {
        let (up, lo) = (l * n2, (l + 1) * n2);
        for tri in &tris {
            let mut v = *tri;
            v.sort_unstable();
            let [a, b, c] = v;
            for mut t in [
                [a + up, b + up, c + up, c + lo],
                [a + up, b + up, b + lo, c + lo],
                [a + up, a + lo, b + lo, c + lo],
            ] {
                orient_positive(&nodes, &mut t);
                tets.push(t);
            }
        }
    }
    (nodes, node_tags, tets)
}
