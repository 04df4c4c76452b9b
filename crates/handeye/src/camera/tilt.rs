//! OpenCV's tilted sensor (`CALIB_TILTED_MODEL`): the image plane turned by `τx` about x, then
//! `τy` about y, and the distorted point `(x', y')` projected onto it along the optical axis.
//!
//! ```text
//! R(τx, τy) = Ry(τy)·Rx(τx),  Rx = [1 0 0; 0 cos τx sin τx; 0 −sin τx cos τx],
//!                             Ry = [cos τy 0 −sin τy; 0 1 0; sin τy 0 cos τy]
//! M = [R₂₂ 0 −R₀₂; 0 R₂₂ −R₁₂; 0 0 1]·R
//! s·(x'', y'', 1) = M·(x', y', 1)
//! ```
//!
//! as OpenCV documents for `initUndistortRectifyMap` and `projectPoints` (R₀₂ is row 0,
//! column 2). `M` is the identity at `τ = 0`.

use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};

/// The tilt matrix `M` and its derivatives `∂M/∂τx`, `∂M/∂τy`.
pub struct Tilt {
    m: Matrix3<f64>,
    dm: [Matrix3<f64>; 2],
}

/// `[A₂₂ 0 −A₀₂; 0 A₂₂ −A₁₂; 0 0 c]`: the projection onto the tilted plane for `A = R`, `c = 1`,
/// and its derivative for `A = ∂R/∂τ`, `c = 0`.
fn projection(a: &Matrix3<f64>, c: f64) -> Matrix3<f64> {
    Matrix3::new(a[(2, 2)], 0.0, -a[(0, 2)], 0.0, a[(2, 2)], -a[(1, 2)], 0.0, 0.0, c)
}

impl Tilt {
    /// The tilt of angles `τx`, `τy` (rad).
    pub fn new(tau_x: f64, tau_y: f64) -> Self {
        let (sx, cx) = tau_x.sin_cos();
        let (sy, cy) = tau_y.sin_cos();
        let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, cx, sx, 0.0, -sx, cx);
        let drx = Matrix3::new(0.0, 0.0, 0.0, 0.0, -sx, cx, 0.0, -cx, -sx);
        let ry = Matrix3::new(cy, 0.0, -sy, 0.0, 1.0, 0.0, sy, 0.0, cy);
        let dry = Matrix3::new(-sy, 0.0, -cy, 0.0, 0.0, 0.0, cy, 0.0, -sy);
        let r = ry * rx;
        let p = projection(&r, 1.0);
        let dm = [ry * drx, dry * rx].map(|dr| projection(&dr, 0.0) * r + p * dr);
        Self { m: p * r, dm }
    }

    /// `(x'', y'')` of `d = (x', y')`, `∂(x'', y'')/∂(x', y')` and `∂(x'', y'')/∂(τx, τy)`.
    pub fn apply(&self, d: &Vector2<f64>) -> (Vector2<f64>, Matrix2<f64>, Matrix2<f64>) {
        let h = Vector3::new(d.x, d.y, 1.0);
        let q = self.m * h;
        let out = Vector2::new(q.x / q.z, q.y / q.z);
        let dehomogenize = |dq: Vector3<f64>| (dq.xy() - out * dq.z) / q.z;
        let jd = Matrix2::from_columns(&[
            dehomogenize(self.m.column(0).into()),
            dehomogenize(self.m.column(1).into()),
        ]);
        let jt = Matrix2::from_columns(&[dehomogenize(self.dm[0] * h), dehomogenize(self.dm[1] * h)]);
        (out, jd, jt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identity_at_zero_and_jacobians_match_finite_differences() {
        let d = Vector2::new(0.31, -0.22);
        let (out, jd, _) = Tilt::new(0.0, 0.0).apply(&d);
        assert_eq!(out, d);
        assert_eq!(jd, Matrix2::identity());
        let (tx, ty, h) = (0.03, -0.05, 1e-7);
        let (_, jd, jt) = Tilt::new(tx, ty).apply(&d);
        let at = |tx: f64, ty: f64, d: Vector2<f64>| Tilt::new(tx, ty).apply(&d).0;
        for (i, e) in [Vector2::x(), Vector2::y()].into_iter().enumerate() {
            let fd = (at(tx, ty, d + e * h) - at(tx, ty, d - e * h)) / (2.0 * h);
            assert!((fd - jd.column(i)).norm() < 1e-8, "∂/∂d column {i}");
            let fd = (at(tx + e.x * h, ty + e.y * h, d) - at(tx - e.x * h, ty - e.y * h, d)) / (2.0 * h);
            assert!((fd - jt.column(i)).norm() < 1e-8, "∂/∂τ column {i}");
        }
        // A tilt moves an off-axis point: it is not the identity.
        assert!((at(tx, ty, d) - d).norm() > 1e-3);
    }
}
