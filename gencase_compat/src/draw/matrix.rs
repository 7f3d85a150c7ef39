//! Affine transformation of shape coordinates (move/scale/rotate…), post-multiplied like OpenGL:
//! a later command applies to shape coordinates *before* the earlier ones (gencase.md §8.2).

#![allow(clippy::needless_range_loop)] // index loops read like the matrix formulas

/// 3×4 affine matrix (rotation/scale part and translation column).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mat(pub [[f64; 4]; 3]);

impl Default for Mat {
    fn default() -> Self {
        Mat::identity()
    }
}

impl Mat {
    /// Identity.
    pub fn identity() -> Mat {
        Mat([
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
        ])
    }
    /// Translation.
    pub fn translation(t: [f64; 3]) -> Mat {
        let mut m = Mat::identity();
        for (a, v) in t.iter().enumerate() {
            m.0[a][3] = *v;
        }
        m
    }
    /// Scaling about the origin.
    pub fn scaling(s: [f64; 3]) -> Mat {
        let mut m = Mat::identity();
        for (a, v) in s.iter().enumerate() {
            m.0[a][a] = *v;
        }
        m
    }
    /// Right-handed rotation by `deg` degrees about the unit axis through `p`.
    pub fn rotation(deg: f64, axis: [f64; 3], p: [f64; 3]) -> Option<Mat> {
        let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
        if n == 0.0 || !n.is_finite() {
            return None;
        }
        let (x, y, z) = (axis[0] / n, axis[1] / n, axis[2] / n);
        let (s, c) = deg.to_radians().sin_cos();
        let t = 1.0 - c;
        let r = [
            [t * x * x + c, t * x * y - s * z, t * x * z + s * y],
            [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
            [t * x * z - s * y, t * y * z + s * x, t * z * z + c],
        ];
        let mut m = Mat::identity();
        for i in 0..3 {
            for j in 0..3 {
                m.0[i][j] = r[i][j];
            }
        }
        // Rotate about p: T(p)·R·T(−p).
        Some(
            Mat::translation(p)
                .mul(&m)
                .mul(&Mat::translation([-p[0], -p[1], -p[2]])),
        )
    }
    /// self · o.
    pub fn mul(&self, o: &Mat) -> Mat {
        let mut r = [[0.0; 4]; 3];
        for (i, row) in r.iter_mut().enumerate() {
            for (j, cell) in row.iter_mut().enumerate() {
                let mut v = 0.0;
                for k in 0..3 {
                    v += self.0[i][k] * o.0[k][j];
                }
                if j == 3 {
                    v += self.0[i][3];
                }
                *cell = v;
            }
        }
        Mat(r)
    }
    /// Transform a point.
    pub fn apply(&self, p: [f64; 3]) -> [f64; 3] {
        let m = &self.0;
        let mut o = [0.0; 3];
        for (i, v) in o.iter_mut().enumerate() {
            *v = m[i][0] * p[0] + m[i][1] * p[1] + m[i][2] * p[2] + m[i][3];
        }
        o
    }
    /// Whether the linear part is diagonal (axis-aligned shapes stay axis-aligned).
    pub fn is_axis_aligned(&self) -> bool {
        let m = &self.0;
        (0..3).all(|i| (0..3).all(|j| i == j || m[i][j] == 0.0))
    }
    /// Inverse (None when singular).
    pub fn inverse(&self) -> Option<Mat> {
        let m = &self.0;
        let a = |i: usize, j: usize| m[i][j];
        let det = a(0, 0) * (a(1, 1) * a(2, 2) - a(1, 2) * a(2, 1))
            - a(0, 1) * (a(1, 0) * a(2, 2) - a(1, 2) * a(2, 0))
            + a(0, 2) * (a(1, 0) * a(2, 1) - a(1, 1) * a(2, 0));
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let inv = [
            [
                (a(1, 1) * a(2, 2) - a(1, 2) * a(2, 1)) / det,
                (a(0, 2) * a(2, 1) - a(0, 1) * a(2, 2)) / det,
                (a(0, 1) * a(1, 2) - a(0, 2) * a(1, 1)) / det,
            ],
            [
                (a(1, 2) * a(2, 0) - a(1, 0) * a(2, 2)) / det,
                (a(0, 0) * a(2, 2) - a(0, 2) * a(2, 0)) / det,
                (a(0, 2) * a(1, 0) - a(0, 0) * a(1, 2)) / det,
            ],
            [
                (a(1, 0) * a(2, 1) - a(1, 1) * a(2, 0)) / det,
                (a(0, 1) * a(2, 0) - a(0, 0) * a(2, 1)) / det,
                (a(0, 0) * a(1, 1) - a(0, 1) * a(1, 0)) / det,
            ],
        ];
        let mut r = Mat::identity();
        for i in 0..3 {
            for j in 0..3 {
                r.0[i][j] = inv[i][j];
            }
            r.0[i][3] = -(inv[i][0] * m[0][3] + inv[i][1] * m[1][3] + inv[i][2] * m[2][3]);
        }
        Some(r)
    }
    /// Uniform scale factor of the linear part (cube root of |det|), for radii.
    pub fn scale_factor(&self) -> f64 {
        let m = &self.0;
        let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
        det.abs().cbrt()
    }
}
