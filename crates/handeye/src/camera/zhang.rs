//! Zhang's closed-form calibration from views of a planar board (Z. Zhang, *A flexible new
//! technique for camera calibration*, PAMI 2000), the start of [`crate::camera::calibrate`].
//!
//! 1. A homography `H_i` (board plane → pixels) per view, normalized DLT.
//! 2. `B = K⁻ᵀK⁻¹` from `h₁ᵀBh₂ = 0`, `h₁ᵀBh₁ = h₂ᵀBh₂` of every view, with zero skew imposed
//!    (`B₁₂ = 0`, as OpenCV's model has no skew), on pixel coordinates scaled to the image size
//!    for conditioning; `K` from `B` by Zhang's formulas (appendix B).
//! 3. Where that fails (near-degenerate views: `B` not positive definite), OpenCV's fallback:
//!    principal point at the image centre and `fx, fy` by linear least squares.
//! 4. `camera_from_board_i` from `λ·K⁻¹H_i = [r₁ r₂ t]`, `r₃ = r₁ × r₂`, projected onto SO(3).
//! 5. Radial distortion `k1, k2` by linear least squares on the residuals of the distortion-free
//!    model (Zhang §3.3).

use nalgebra::{DMatrix, DVector, Matrix3, Point2, Point3, Rotation3, Vector3};

use crate::camera::model::{CameraModel, DistortionModel};
use crate::error::{Error, Result};
use crate::geometry::Se3;
use crate::geometry::homography::fit_homography;

/// One view of a planar board: board points (z = 0, mm) and their images (px), matched by index.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarView {
    /// Board-frame points, `z = 0`.
    pub object: Vec<Point3<f64>>,
    /// Their pixel positions.
    pub image: Vec<Point2<f64>>,
}

/// The closed-form estimate: camera (k1, k2 only) and one `camera_from_board` per view.
#[derive(Debug, Clone, PartialEq)]
pub struct ZhangEstimate {
    /// Intrinsics and the initial radial distortion.
    pub camera: CameraModel,
    /// `camera_from_board` of every view, in view order.
    pub poses: Vec<Se3>,
    /// `true` if Zhang's solution failed and the principal point was put at the image centre.
    pub used_centre_fallback: bool,
}

/// Homography of one view, board (x, y) in mm to pixels.
pub fn view_homography(view: &PlanarView) -> Option<Matrix3<f64>> {
    let from: Vec<Point2<f64>> = view.object.iter().map(|p| Point2::new(p.x, p.y)).collect();
    fit_homography(&from, &view.image)
}

/// Zhang's closed form (see the module documentation). Needs at least 3 views.
pub fn zhang(views: &[PlanarView], image_size: (u32, u32)) -> Result<ZhangEstimate> {
    if views.len() < 3 {
        return Err(Error::degenerate(
            "the intrinsics",
            format!("{} usable views; at least 3 are needed", views.len()),
        ));
    }
    let mut hs = Vec::with_capacity(views.len());
    for (i, v) in views.iter().enumerate() {
        hs.push(view_homography(v).ok_or_else(|| {
            Error::degenerate(
                "the intrinsics",
                format!("view {i} has no valid homography (collinear points?)"),
            )
        })?);
    }
    // Scale pixels to about unit range: N = [1/s 0 −w/2s; 0 1/s −h/2s; 0 0 1].
    let (w, h) = (image_size.0 as f64, image_size.1 as f64);
    let s = (w + h) / 2.0;
    let n = Matrix3::new(
        1.0 / s,
        0.0,
        -w / (2.0 * s),
        0.0,
        1.0 / s,
        -h / (2.0 * s),
        0.0,
        0.0,
        1.0,
    );
    let n_inv = n
        .try_inverse()
        .ok_or_else(|| Error::degenerate("the intrinsics", "the image size is zero"))?;
    let hn: Vec<Matrix3<f64>> = hs
        .iter()
        .map(|h| {
            let m = n * h;
            m / m.norm()
        })
        .collect();
    let (k, used_centre_fallback) = match zhang_k(&hn) {
        Some(k) => (n_inv * k, false),
        None => (
            n_inv
                * centre_fallback(&hn).ok_or_else(|| {
                    Error::degenerate(
                        "the intrinsics",
                        "the views do not determine the focal length (all boards parallel to the image?)",
                    )
                })?,
            true,
        ),
    };
    let mut camera = CameraModel::pinhole(k[(0, 0)], k[(1, 1)], k[(0, 2)], k[(1, 2)]);
    camera.model = DistortionModel::Standard;
    camera.image_size = Some(image_size);
    camera
        .validate()
        .map_err(|e| Error::degenerate("the intrinsics", format!("the closed form gave {}", e.message)))?;
    let poses: Vec<Se3> = hs
        .iter()
        .map(|h| pose_from_homography(&camera.camera_matrix(), h))
        .collect::<Option<_>>()
        .ok_or_else(|| Error::degenerate("the board poses", "a homography does not give a pose"))?;
    let (k1, k2) = radial_init(&camera, views, &poses).unwrap_or((0.0, 0.0));
    camera.distortion[0] = k1;
    camera.distortion[1] = k2;
    Ok(ZhangEstimate {
        camera,
        poses,
        used_centre_fallback,
    })
}

/// The row `v_ij` of Zhang's constraint `h_iᵀBh_j = v_ijᵀb`, `b = (B11, B22, B13, B23, B33)`
/// (zero skew: `B12 = 0`).
fn v(h: &Matrix3<f64>, i: usize, j: usize) -> [f64; 5] {
    let (hi, hj) = (h.column(i), h.column(j));
    [
        hi[0] * hj[0],
        hi[1] * hj[1],
        hi[2] * hj[0] + hi[0] * hj[2],
        hi[2] * hj[1] + hi[1] * hj[2],
        hi[2] * hj[2],
    ]
}

fn zhang_k(hs: &[Matrix3<f64>]) -> Option<Matrix3<f64>> {
    let mut a = DMatrix::<f64>::zeros(2 * hs.len(), 5);
    for (k, h) in hs.iter().enumerate() {
        let v12 = v(h, 0, 1);
        let v11 = v(h, 0, 0);
        let v22 = v(h, 1, 1);
        for c in 0..5 {
            a[(2 * k, c)] = v12[c];
            a[(2 * k + 1, c)] = v11[c] - v22[c];
        }
    }
    let eig = (a.transpose() * &a).symmetric_eigen();
    let b = eig.eigenvectors.column(eig.eigenvalues.imin()).into_owned();
    let b = if b[0] < 0.0 { -b } else { b };
    let (b11, b22, b13, b23, b33) = (b[0], b[1], b[2], b[3], b[4]);
    if !(b11 > 0.0 && b22 > 0.0) {
        return None;
    }
    let v0 = -b23 / b22;
    let lambda = b33 - (b13 * b13 + v0 * (-b11 * b23)) / b11;
    let alpha2 = lambda / b11;
    let beta2 = lambda / b22;
    if !(alpha2 > 0.0 && beta2 > 0.0) {
        return None;
    }
    let (alpha, beta) = (alpha2.sqrt(), beta2.sqrt());
    let u0 = -b13 * alpha2 / lambda;
    let k = Matrix3::new(alpha, 0.0, u0, 0.0, beta, v0, 0.0, 0.0, 1.0);
    k.iter().all(|x| x.is_finite()).then_some(k)
}

/// Principal point at the (normalized) image centre, `a = 1/fx²`, `b = 1/fy²` by least squares.
fn centre_fallback(hs: &[Matrix3<f64>]) -> Option<Matrix3<f64>> {
    let mut a = DMatrix::<f64>::zeros(2 * hs.len(), 2);
    let mut rhs = DVector::<f64>::zeros(2 * hs.len());
    for (k, h) in hs.iter().enumerate() {
        let (h1, h2) = (h.column(0), h.column(1));
        a[(2 * k, 0)] = h1[0] * h2[0];
        a[(2 * k, 1)] = h1[1] * h2[1];
        rhs[2 * k] = -h1[2] * h2[2];
        a[(2 * k + 1, 0)] = h1[0] * h1[0] - h2[0] * h2[0];
        a[(2 * k + 1, 1)] = h1[1] * h1[1] - h2[1] * h2[1];
        rhs[2 * k + 1] = -(h1[2] * h1[2] - h2[2] * h2[2]);
    }
    let sol = (a.transpose() * &a).try_inverse()? * a.transpose() * rhs;
    if !(sol[0] > 0.0 && sol[1] > 0.0) {
        return None;
    }
    Some(Matrix3::new(
        1.0 / sol[0].sqrt(),
        0.0,
        0.0,
        0.0,
        1.0 / sol[1].sqrt(),
        0.0,
        0.0,
        0.0,
        1.0,
    ))
}

/// `camera_from_board` from a homography board (mm) → pixels and `K` (distortion ignored):
/// `[r₁ r₂ t] = λ·K⁻¹H`, `λ = 1/‖K⁻¹h₁‖` with the sign that puts the board in front.
pub fn pose_from_homography(k: &Matrix3<f64>, h: &Matrix3<f64>) -> Option<Se3> {
    let m = k.try_inverse()? * h;
    let (c1, c2, c3) = (
        m.column(0).into_owned(),
        m.column(1).into_owned(),
        m.column(2).into_owned(),
    );
    let scale = 2.0 / (c1.norm() + c2.norm());
    let sign = if c3.z < 0.0 { -1.0 } else { 1.0 };
    let (r1, r2, t) = (c1 * scale * sign, c2 * scale * sign, c3 * scale * sign);
    let r3 = r1.cross(&r2);
    let r = Matrix3::from_columns(&[r1, r2, r3]);
    let se3 = Se3::new(nearest_rotation(&r)?, t);
    (t.iter().all(|x| x.is_finite()) && t.z > 0.0).then_some(se3)
}

/// The rotation nearest to `m` in the Frobenius norm (SVD, `U·diag(1, 1, det(UVᵀ))·Vᵀ`).
pub fn nearest_rotation(m: &Matrix3<f64>) -> Option<Rotation3<f64>> {
    let svd = m.svd(true, true);
    let (u, vt) = (svd.u?, svd.v_t?);
    let d = (u * vt).determinant().signum();
    let r = u * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * vt;
    r.iter()
        .all(|x| x.is_finite())
        .then(|| Rotation3::from_matrix_unchecked(r))
}

fn radial_init(camera: &CameraModel, views: &[PlanarView], poses: &[Se3]) -> Option<(f64, f64)> {
    let total: usize = views.iter().map(|v| v.image.len()).sum();
    let mut a = DMatrix::<f64>::zeros(2 * total, 2);
    let mut rhs = DVector::<f64>::zeros(2 * total);
    let mut row = 0;
    for (view, pose) in views.iter().zip(poses) {
        for (x, uv) in view.object.iter().zip(&view.image) {
            let p: Vector3<f64> = pose.rotation * x.coords + pose.translation;
            if p.z <= 0.0 {
                continue;
            }
            let (xn, yn) = (p.x / p.z, p.y / p.z);
            let r2 = xn * xn + yn * yn;
            let (du, dv) = (camera.fx * xn, camera.fy * yn);
            a[(row, 0)] = du * r2;
            a[(row, 1)] = du * r2 * r2;
            rhs[row] = uv.x - (du + camera.cx);
            a[(row + 1, 0)] = dv * r2;
            a[(row + 1, 1)] = dv * r2 * r2;
            rhs[row + 1] = uv.y - (dv + camera.cy);
            row += 2;
        }
    }
    let sol = (a.transpose() * &a).try_inverse()? * a.transpose() * rhs;
    (sol.iter().all(|x| x.is_finite()) && sol[0].abs() < 10.0 && sol[1].abs() < 100.0).then(|| (sol[0], sol[1]))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::geometry::so3;

    /// Synthetic views of a 9×6, 30 mm board seen by `camera` from a spread of poses.
    pub(crate) fn synthetic_views(camera: &CameraModel, n: usize) -> (Vec<PlanarView>, Vec<Se3>) {
        let object: Vec<Point3<f64>> = (0..6)
            .flat_map(|r| (0..9).map(move |c| Point3::new(c as f64 * 30.0, r as f64 * 30.0, 0.0)))
            .collect();
        let mut views = Vec::new();
        let mut poses = Vec::new();
        for i in 0..n {
            let a = i as f64;
            let rot = Vector3::new(0.35 * (a * 1.3).sin(), 0.4 * (a * 0.7).cos(), 0.3 * (a * 2.1).sin());
            let r = so3::exp(&rot);
            // Board centre 600 mm in front, a little off axis.
            let centre = Vector3::new(
                30.0 * (a * 0.9).sin(),
                20.0 * (a * 1.7).cos(),
                600.0 + 40.0 * (a * 0.5).sin(),
            );
            let t = centre - r * Vector3::new(120.0, 75.0, 0.0);
            let pose = Se3::new(r, t);
            let image = object
                .iter()
                .map(|p| camera.project(&pose.transform_point(p)).unwrap())
                .collect();
            views.push(PlanarView {
                object: object.clone(),
                image,
            });
            poses.push(pose);
        }
        (views, poses)
    }

    #[test]
    fn closed_form_is_exact_without_distortion() {
        let camera = CameraModel::pinhole(540.0, 538.0, 330.0, 245.0);
        let (views, poses) = synthetic_views(&camera, 8);
        let est = zhang(&views, (640, 480)).unwrap();
        assert!(!est.used_centre_fallback);
        let c = est.camera;
        for (a, b) in [(c.fx, 540.0), (c.fy, 538.0), (c.cx, 330.0), (c.cy, 245.0)] {
            assert!((a - b).abs() < 1e-6, "{a} vs {b}");
        }
        assert!(c.distortion[0].abs() < 1e-8 && c.distortion[1].abs() < 1e-8);
        for (p, q) in est.poses.iter().zip(&poses) {
            assert!(so3::angle_between(&p.rotation, &q.rotation) < 1e-8);
            assert!((p.translation - q.translation).norm() < 1e-5);
        }
    }

    #[test]
    fn centre_fallback_recovers_the_focal_lengths() {
        // Principal point at the image centre, as the fallback assumes.
        let camera = CameraModel::pinhole(700.0, 690.0, 320.0, 240.0);
        let (views, _) = synthetic_views(&camera, 5);
        let (w, h) = (640.0, 480.0);
        let s = (w + h) / 2.0;
        let n = Matrix3::new(
            1.0 / s,
            0.0,
            -w / (2.0 * s),
            0.0,
            1.0 / s,
            -h / (2.0 * s),
            0.0,
            0.0,
            1.0,
        );
        let hs: Vec<Matrix3<f64>> = views.iter().map(|v| n * view_homography(v).unwrap()).collect();
        let k = n.try_inverse().unwrap() * centre_fallback(&hs).unwrap();
        assert!(
            (k[(0, 0)] - 700.0).abs() < 1e-6 && (k[(1, 1)] - 690.0).abs() < 1e-6,
            "{k}"
        );
        assert!((k[(0, 2)] - 320.0).abs() < 1e-9 && (k[(1, 2)] - 240.0).abs() < 1e-9);
    }

    #[test]
    fn closed_form_is_close_with_distortion_and_refuses_two_views() {
        let camera = CameraModel::pinhole(536.0, 536.0, 342.0, 235.0)
            .with_distortion(&[-0.26, -0.05, 0.0, 0.0, 0.25])
            .unwrap();
        let (views, _) = synthetic_views(&camera, 13);
        let est = zhang(&views, (640, 480)).unwrap();
        assert!((est.camera.fx - 536.0).abs() < 25.0, "{:?}", est.camera);
        // The radial initialization lowers the reprojection error of the closed form.
        let rms = |camera: &CameraModel| {
            let mut sum = 0.0;
            for (v, pose) in views.iter().zip(&est.poses) {
                for (x, uv) in v.object.iter().zip(&v.image) {
                    sum += (camera.project(&pose.transform_point(x)).unwrap() - uv).norm_squared();
                }
            }
            sum.sqrt()
        };
        let mut undistorted = est.camera;
        undistorted.distortion = [0.0; crate::camera::model::MAX_COEFFICIENTS];
        assert!(rms(&est.camera) < rms(&undistorted), "{:?}", est.camera.distortion);
        assert!(zhang(&views[..2], (640, 480)).is_err());
    }
}
