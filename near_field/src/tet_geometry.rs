//! Geometry of one linear tetrahedron: volume, shape-function gradients,
//! smallest altitude. Shared by the element kernel, contact and sensors.

use nalgebra::{Matrix3, Vector3};

/// Shape-function gradients and volume of a tet in its current configuration.
#[derive(Clone, Copy, Debug, Default)]
pub struct TetShape {
    /// Volume, m^3 (negative when inverted).
    pub volume: f64,
    /// Gradients of the four linear shape functions, 1/m. They sum to zero.
    /// They are also the gradients of the barycentric coordinates.
    pub grad: [[f64; 3]; 4],
}

/// Vector difference.
#[inline]
pub fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Dot product.
#[inline]
pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Cross product.
#[inline]
pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Euclidean norm.
#[inline]
pub fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

impl TetShape {
    /// Compute from the four vertex positions. Returns `None` for a degenerate
    /// (zero-volume) tet; an inverted tet has a negative volume.
    #[inline]
    pub fn new(x: &[[f64; 3]; 4]) -> Option<TetShape> {
        let e1 = sub(x[1], x[0]);
        let e2 = sub(x[2], x[0]);
        let e3 = sub(x[3], x[0]);
        // Rows of the inverse of [e1 e2 e3] are the gradients of N1..N3.
        let c23 = cross(e2, e3);
        let det = dot(e1, c23);
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let inv = 1.0 / det;
        let c31 = cross(e3, e1);
        let c12 = cross(e1, e2);
        let g1 = [c23[0] * inv, c23[1] * inv, c23[2] * inv];
        let g2 = [c31[0] * inv, c31[1] * inv, c31[2] * inv];
        let g3 = [c12[0] * inv, c12[1] * inv, c12[2] * inv];
        let g0 = [
            -(g1[0] + g2[0] + g3[0]),
            -(g1[1] + g2[1] + g3[1]),
            -(g1[2] + g2[2] + g3[2]),
        ];
        Some(TetShape {
            volume: det / 6.0,
            grad: [g0, g1, g2, g3],
        })
    }

    /// Barycentric coordinates of point `p` given vertex 0 at `x0`.
    #[inline]
    pub fn barycentric(&self, x0: [f64; 3], p: [f64; 3]) -> [f64; 4] {
        let d = sub(p, x0);
        let l1 = dot(self.grad[1], d);
        let l2 = dot(self.grad[2], d);
        let l3 = dot(self.grad[3], d);
        [1.0 - l1 - l2 - l3, l1, l2, l3]
    }

    /// Smallest altitude, m: see [`min_altitude`].
    #[inline]
    pub fn min_altitude(&self) -> f64 {
        min_altitude(&self.grad)
    }

    /// Velocity gradient L_ij = sum_a v_a,i dN_a/dx_j, 1/s.
    #[inline]
    pub fn velocity_gradient(&self, v: &[[f64; 3]; 4]) -> Matrix3<f64> {
        let mut l = Matrix3::zeros();
        for a in 0..4 {
            let va = Vector3::new(v[a][0], v[a][1], v[a][2]);
            let ga = Vector3::new(self.grad[a][0], self.grad[a][1], self.grad[a][2]);
            l += va * ga.transpose();
        }
        l
    }
}

/// Smallest altitude of a tet with shape gradients `grad`, m: 1 / max
/// |grad N_a| (the distance from a vertex to its opposite face is
/// 1 / |grad N_a|).
#[inline]
pub fn min_altitude(grad: &[[f64; 3]; 4]) -> f64 {
    let mut g2 = 0.0f64;
    for g in grad {
        g2 = g2.max(dot(*g, *g));
    }
    1.0 / g2.sqrt()
}

/// Deformation gradient `F = sum_a x_a (grad0 N_a)^T` of a tet with current
/// vertices `x` and reference shape gradients `grad0`.
#[inline]
pub fn deformation_gradient(x: &[[f64; 3]; 4], grad0: &[[f64; 3]; 4]) -> Matrix3<f64> {
    let mut f = Matrix3::<f64>::zeros();
    for a in 0..4 {
        for i in 0..3 {
            for j in 0..3 {
                f[(i, j)] += x[a][i] * grad0[a][j];
            }
        }
    }
    f
}

/// Face `j` of a tet is the face opposite vertex `j`; these are its vertices
/// in an order whose right-hand normal points out of a positively oriented tet.
pub const FACE_VERTICES: [[usize; 3]; 4] = [[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_tet_gradients_and_barycentric() {
        let x = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        let s = TetShape::new(&x).unwrap();
        assert!((s.volume - 1.0 / 6.0).abs() < 1e-15);
        assert_eq!(s.grad[1], [1.0, 0.0, 0.0]);
        let b = s.barycentric(x[0], [0.25, 0.25, 0.25]);
        for l in b {
            assert!((l - 0.25).abs() < 1e-15);
        }
        // smallest altitude: vertex 0 to face (1,2,3) at distance 1/sqrt(3)
        assert!((s.min_altitude() - 1.0 / 3f64.sqrt()).abs() < 1e-15);
        // outward normals of the face lists
        for (j, f) in FACE_VERTICES.iter().enumerate() {
            let n = cross(sub(x[f[1]], x[f[0]]), sub(x[f[2]], x[f[0]]));
            // outward: opposite to grad N_j
            assert!(dot(n, s.grad[j]) < 0.0, "face {j}");
        }
    }
}
