//! Board pose from one image with known intrinsics (PnP on a plane, OpenCV's `solvePnP`).
//!
//! 1. Start: the corners are undistorted to normalized coordinates, a homography board →
//!    normalized image is fitted and decomposed (`[r₁ r₂ t] = λ·H`).
//! 2. Levenberg–Marquardt on the pixel reprojection error over `camera_from_board`
//!    ([`crate::solve::minimize`], `T ← exp(δ)·T`, `δ = (ω, v)`).
//! 3. Covariance `σ̂²·(JᵀJ)⁻¹` of `δ` (rad, mm), `σ̂² = Σ‖r‖²/(2N − 6)`.
//! 4. The planar two-fold ambiguity: a plane seen under weak perspective has a second pose
//!    with its normal mirrored about the line of sight (the two solutions of IPPE). It is built
//!    from the first, refined the same way, and reported; the pose is flagged ambiguous when its
//!    RMS is within [`AMBIGUITY_RATIO`] of the best.

use nalgebra::{DMatrix, DVector, Matrix6, Point2, Point3, Rotation3, Unit, Vector2, Vector3, Vector6};

use crate::camera::calibrate::project_with_jacobians;
use crate::camera::model::CameraModel;
use crate::camera::zhang::pose_from_homography;
use crate::error::{Error, InputError, Result};
use crate::geometry::homography::fit_homography;
use crate::geometry::{Se3, so3};
use crate::solve::{Options, Problem, ResidualScale, minimize};

/// The second solution counts as close when its RMS is below this many times the best.
pub const AMBIGUITY_RATIO: f64 = 1.5;

/// The pose of a board in one image.
#[derive(Debug, Clone, PartialEq)]
pub struct BoardPose {
    /// `camera_from_board` (mm).
    pub camera_from_board: Se3,
    /// RMS reprojection error, px.
    pub rms_px: f64,
    /// Residual `projected − observed` of each corner, px.
    pub residuals: Vec<Vector2<f64>>,
    /// Covariance of the left tangent `(ω, v)` (rad², mm²), `None` if it cannot be formed.
    pub covariance: Option<Matrix6<f64>>,
    /// The other planar solution, if it is a distinct local minimum: pose and RMS (px).
    pub alternative: Option<(Se3, f64)>,
    /// The alternative fits almost as well ([`AMBIGUITY_RATIO`]): the pose is not certain.
    pub ambiguous: bool,
}

/// A board pose whose RMS reprojection error exceeds this (px) is warned about: with a right
/// camera file and board spec, corners reproject to a fraction of a pixel.
pub const PLAUSIBLE_RMS_PX: f64 = 5.0;

/// Printed board squares outside this range (mm) are warned about as a likely unit mistake.
pub const PLAUSIBLE_SQUARE_MM: (f64, f64) = (1.0, 1000.0);

/// A warning when a board pose reprojects worse than [`PLAUSIBLE_RMS_PX`].
pub fn reprojection_warning(pose: &BoardPose) -> Option<String> {
    (pose.rms_px > PLAUSIBLE_RMS_PX).then(|| {
        format!(
            "RMS reprojection error {:.1} px is implausibly large for a calibrated camera (above {PLAUSIBLE_RMS_PX} px): \
             check the camera file (distortion coefficients, image size) and the board spec",
            pose.rms_px
        )
    })
}

/// A warning when the board's square side is outside [`PLAUSIBLE_SQUARE_MM`] (as transform
/// files warn on implausible translations): most often metres written as millimetres.
pub fn square_size_warning(board: &crate::board::BoardSpec) -> Option<String> {
    let s = board.square_mm?;
    let (lo, hi) = PLAUSIBLE_SQUARE_MM;
    if s < lo {
        Some(format!(
            "a square of {s} mm is implausibly small for a printed board; if the side is in metres, write it \
             with its unit (chessboard:{}x{}:{s}m)",
            board.cols, board.rows
        ))
    } else if s > hi {
        Some(format!(
            "a square of {s} mm is implausibly large for a board; check the unit of the square side \
             (chessboard:{}x{}:30mm)",
            board.cols, board.rows
        ))
    } else {
        None
    }
}

impl BoardPose {
    /// Standard deviations of `(ω_x, ω_y, ω_z)` in degrees and `(v_x, v_y, v_z)` in mm.
    pub fn std_devs(&self) -> Option<(Vector3<f64>, Vector3<f64>)> {
        let c = self.covariance?;
        let s = c.diagonal().map(|v| v.max(0.0).sqrt());
        Some((
            Vector3::new(s[0], s[1], s[2]).map(f64::to_degrees),
            Vector3::new(s[3], s[4], s[5]),
        ))
    }
}

struct PoseProblem<'a> {
    camera: &'a CameraModel,
    object: &'a [Point3<f64>],
    image: &'a [Point2<f64>],
}

impl Problem for PoseProblem<'_> {
    type Params = Se3;
    fn num_params(&self) -> usize {
        6
    }
    fn num_residuals(&self) -> usize {
        2 * self.object.len()
    }
    fn residual_blocks(&self) -> Vec<usize> {
        vec![2; self.object.len()]
    }
    fn residuals(&self, t: &Se3, r: &mut DVector<f64>) {
        let c = self.camera;
        for (i, (x, obs)) in self.object.iter().zip(self.image).enumerate() {
            let (u, v) = match project_with_jacobians([c.fx, c.fy, c.cx, c.cy], &c.distortion, c.model, t, x) {
                Some((uv, _, _)) => (uv.x - obs.x, uv.y - obs.y),
                None => (f64::NAN, f64::NAN),
            };
            r[2 * i] = u;
            r[2 * i + 1] = v;
        }
    }
    fn jacobian(&self, t: &Se3, j: &mut DMatrix<f64>) {
        let c = self.camera;
        for (i, x) in self.object.iter().enumerate() {
            if let Some((_, _, jp)) = project_with_jacobians([c.fx, c.fy, c.cx, c.cy], &c.distortion, c.model, t, x) {
                j.fixed_view_mut::<2, 6>(2 * i, 0).copy_from(&jp);
            }
        }
    }
    fn retract(&self, t: &Se3, delta: &DVector<f64>) -> Se3 {
        Se3::exp(&Vector6::from_column_slice(delta.as_slice())) * *t
    }
    fn parameter_name(&self, index: usize) -> String {
        ["ω_x", "ω_y", "ω_z", "v_x", "v_y", "v_z"][index.min(5)].to_string()
    }
}

/// Refine a start pose; returns the pose, its residuals and the solution's covariance.
/// A refined pose, its residuals and its covariance.
type Refined = (Se3, Vec<Vector2<f64>>, Option<Matrix6<f64>>);

fn refine(problem: &PoseProblem<'_>, start: Se3) -> Result<Refined> {
    let solution = minimize(problem, start, &Options::default())?;
    let r = &solution.residuals;
    let residuals = (0..problem.object.len())
        .map(|i| Vector2::new(r[2 * i], r[2 * i + 1]))
        .collect();
    let covariance = solution
        .covariance(ResidualScale::Estimated)
        .ok()
        .map(|c| Matrix6::from_fn(|i, j| c.matrix[(i, j)]));
    Ok((solution.params, residuals, covariance))
}

fn rms(residuals: &[Vector2<f64>]) -> f64 {
    (residuals.iter().map(|r| r.norm_squared()).sum::<f64>() / residuals.len().max(1) as f64).sqrt()
}

/// Sensitivity of a board pose to the intrinsics: the `6 × n` matrix `S` with
/// `δ(camera_from_board) ≈ S·δk` on the left tangent `(ω, v)` (rad, mm), for the parameters
/// `k = (fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6)[..n]` (the calibration's order). By central
/// differences of the refined pose with `steps[i]` (a zero step gives a zero column: a fixed
/// parameter). `pose` is the pose refined with `camera`; `None` if a refinement fails.
pub fn pose_sensitivity(
    camera: &CameraModel,
    object: &[Point3<f64>],
    image: &[Point2<f64>],
    pose: &Se3,
    steps: &[f64],
) -> Option<DMatrix<f64>> {
    let perturbed = |i: usize, h: f64| -> CameraModel {
        let mut c = *camera;
        match i {
            0 => c.fx += h,
            1 => c.fy += h,
            2 => c.cx += h,
            3 => c.cy += h,
            k => c.distortion[k - 4] += h,
        }
        c
    };
    let mut s = DMatrix::zeros(6, steps.len());
    for (i, &h) in steps.iter().enumerate() {
        if h == 0.0 || i >= 4 + camera.distortion.len() {
            continue;
        }
        let solve = |h: f64| -> Option<Se3> {
            let c = perturbed(i, h);
            let problem = PoseProblem {
                camera: &c,
                object,
                image,
            };
            refine(&problem, *pose).ok().map(|r| r.0)
        };
        let (plus, minus) = (solve(h)?, solve(-h)?);
        let d = ((plus * pose.inverse()).log() - (minus * pose.inverse()).log()) / (2.0 * h);
        s.column_mut(i).copy_from(&d);
    }
    Some(s)
}

/// `camera_from_board` of one view of a planar board (z = 0 points) with known intrinsics.
pub fn board_pose(camera: &CameraModel, object: &[Point3<f64>], image: &[Point2<f64>]) -> Result<BoardPose> {
    camera.validate()?;
    if object.len() != image.len() {
        return Err(InputError::new(format!(
            "{} board points but {} image points",
            object.len(),
            image.len()
        ))
        .into());
    }
    if object.len() < 4 {
        return Err(Error::degenerate(
            "the board pose",
            format!("{} corners; at least 4 are needed", object.len()),
        ));
    }
    if object.iter().any(|p| p.z.abs() > 1e-9) {
        return Err(InputError::new("the board points must lie in the plane z = 0").into());
    }
    nearly_planar_pose(camera, object, image)
}

/// [`board_pose`] of board points that lie nearly in the plane z = 0 (a deflected board,
/// [`crate::camera::warp`]): started from the homography of their `(x, y)`, refined on the
/// points themselves.
pub(crate) fn nearly_planar_pose(
    camera: &CameraModel,
    object: &[Point3<f64>],
    image: &[Point2<f64>],
) -> Result<BoardPose> {
    let mut normalized = Vec::with_capacity(image.len());
    for uv in image {
        normalized.push(camera.undistort(uv).map(|x| Point2::new(x.x, x.y)).ok_or_else(|| {
            Error::degenerate(
                "the board pose",
                format!("the corner at ({:.1}, {:.1}) cannot be undistorted", uv.x, uv.y),
            )
        })?);
    }
    let plane: Vec<Point2<f64>> = object.iter().map(|p| Point2::new(p.x, p.y)).collect();
    let h = fit_homography(&plane, &normalized)
        .ok_or_else(|| Error::degenerate("the board pose", "the corners are collinear"))?;
    let start = pose_from_homography(&nalgebra::Matrix3::identity(), &h)
        .ok_or_else(|| Error::degenerate("the board pose", "the homography gives no pose in front of the camera"))?;
    let problem = PoseProblem { camera, object, image };
    let (pose, residuals, covariance) = refine(&problem, start)?;
    let best_rms = rms(&residuals);
    // The mirrored solution: rotate the board about its centroid so that its normal is
    // reflected about the line of sight to the centroid.
    let centroid = object.iter().map(|p| p.coords).sum::<Vector3<f64>>() / object.len() as f64;
    let c = pose.rotation * centroid + pose.translation;
    let sight = c.normalize();
    let normal = pose.rotation * Vector3::z();
    let mirrored = sight * (2.0 * normal.dot(&sight)) - normal;
    let mut alternative = None;
    if let Some(axis) = Unit::try_new(normal.cross(&mirrored), 1e-12) {
        let angle = normal.cross(&mirrored).norm().atan2(normal.dot(&mirrored));
        let turn = Rotation3::from_axis_angle(&axis, angle);
        let rotation = turn * pose.rotation;
        let second = Se3::new(rotation, c - rotation * centroid);
        if let Ok((p2, r2, _)) = refine(&problem, second) {
            let distinct = so3::angle_between(&p2.rotation, &pose.rotation) > 1e-3;
            if distinct && p2.translation.z > 0.0 {
                alternative = Some((p2, rms(&r2)));
            }
        }
    }
    // If the mirrored start found a better minimum, it is the answer.
    let (pose, residuals, covariance, alternative) = match alternative {
        Some((p2, rms2)) if rms2 < best_rms => {
            let (p2, r2, c2) = refine(&problem, p2)?;
            (p2, r2, c2, Some((pose, best_rms)))
        }
        other => (pose, residuals, covariance, other),
    };
    let rms_px = rms(&residuals);
    let ambiguous = alternative.is_some_and(|(_, r)| r <= AMBIGUITY_RATIO * rms_px.max(1e-9));
    Ok(BoardPose {
        camera_from_board: pose,
        rms_px,
        residuals,
        covariance,
        alternative,
        ambiguous,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::zhang::tests::synthetic_views;

    #[test]
    fn implausible_square_sizes_are_warned() {
        let spec = |t: &str| t.parse::<crate::board::BoardSpec>().unwrap();
        let w = square_size_warning(&spec("chessboard:9x6:0.0236")).unwrap();
        assert!(w.contains("0.0236 mm") && w.contains("chessboard:9x6:0.0236m"), "{w}");
        assert!(square_size_warning(&spec("chessboard:9x6:23.6mm")).is_none());
        assert!(square_size_warning(&spec("chessboard:9x6:0.0236m")).is_none());
        assert!(
            square_size_warning(&spec("chessboard:9x6:2360"))
                .unwrap()
                .contains("large")
        );
        assert!(square_size_warning(&spec("chessboard:9x6")).is_none());
    }

    #[test]
    fn a_longer_focal_length_moves_a_fronto_parallel_board_away() {
        // Exact: scaling fx and fy by (1 + ε) and the depth of a fronto-parallel board by (1 + ε)
        // projects every corner to the same pixel, so ∂t_z/∂fx + ∂t_z/∂fy = Z/f and nothing else
        // moves; cx moves the board sideways by Z/f per pixel.
        let f = 800.0;
        let camera = CameraModel::pinhole(f, f, 320.0, 240.0);
        let z = 700.0;
        let pose = Se3::new(Rotation3::identity(), Vector3::new(-60.0, -40.0, z));
        let object: Vec<Point3<f64>> = (0..35)
            .map(|k| Point3::new((k % 7) as f64 * 20.0, (k / 7) as f64 * 20.0, 0.0))
            .collect();
        let image: Vec<Point2<f64>> = object
            .iter()
            .map(|p| camera.project(&pose.transform_point(p)).unwrap())
            .collect();
        let s = pose_sensitivity(&camera, &object, &image, &pose, &[0.5, 0.5, 0.5, 0.5, 1e-4]).unwrap();
        let scale = s.column(0) + s.column(1);
        let expected = Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, z / f);
        assert!((&scale - expected).norm() < 1e-6, "{scale}");
        let shift = s.column(2);
        assert!(
            (shift[3] + z / f).abs() < 1e-6 && shift.rows(0, 3).norm() < 1e-9,
            "{shift}"
        );
        // A zero step is a fixed parameter: a zero column.
        let fixed = pose_sensitivity(&camera, &object, &image, &pose, &[0.0; 5]).unwrap();
        assert_eq!(fixed.norm(), 0.0);
    }

    #[test]
    fn recovers_poses_and_their_uncertainty() {
        let camera = CameraModel::pinhole(607.6, 607.6, 323.5, 243.3)
            .with_distortion(&[-0.1, 0.05, 0.0, 0.0, 0.0])
            .unwrap();
        let (views, poses) = synthetic_views(&camera, 6);
        for (v, truth) in views.iter().zip(&poses) {
            let exact = board_pose(&camera, &v.object, &v.image).unwrap();
            assert!(so3::angle_between(&exact.camera_from_board.rotation, &truth.rotation) < 1e-9);
            assert!((exact.camera_from_board.translation - truth.translation).norm() < 1e-6);
            assert!(exact.rms_px < 1e-8);
            assert!(!exact.ambiguous, "a 600 mm view of a 240 mm board is not ambiguous");
            // With 0.2 px of noise the error stays within 4σ of the predicted covariance.
            let noisy: Vec<Point2<f64>> = v
                .image
                .iter()
                .enumerate()
                .map(|(i, p)| p + Vector2::new(0.2 * (i as f64 * 1.7).sin(), 0.2 * (i as f64 * 2.3).cos()))
                .collect();
            let est = board_pose(&camera, &v.object, &noisy).unwrap();
            let err = (est.camera_from_board * truth.inverse()).log();
            let cov = est.covariance.unwrap();
            for i in 0..6 {
                assert!(
                    err[i].abs() < 4.0 * cov[(i, i)].sqrt(),
                    "component {i}: {} vs σ {}",
                    err[i],
                    cov[(i, i)].sqrt()
                );
            }
        }
    }

    #[test]
    fn a_small_far_board_is_ambiguous() {
        // 4 corners of a 30 mm square 3 m away, nearly fronto-parallel: weak perspective.
        let camera = CameraModel::pinhole(600.0, 600.0, 320.0, 240.0);
        let object: Vec<Point3<f64>> = [(0.0, 0.0), (30.0, 0.0), (0.0, 30.0), (30.0, 30.0), (15.0, 15.0)]
            .iter()
            .map(|&(x, y)| Point3::new(x, y, 0.0))
            .collect();
        let truth = Se3::from_rotvec_translation(&Vector3::new(0.25, 0.1, 0.0), &Vector3::new(10.0, 5.0, 3000.0));
        let image: Vec<Point2<f64>> = object
            .iter()
            .enumerate()
            .map(|(i, p)| {
                camera.project(&truth.transform_point(p)).unwrap()
                    + Vector2::new(0.05 * (i as f64).sin(), 0.05 * (i as f64).cos())
            })
            .collect();
        let est = board_pose(&camera, &object, &image).unwrap();
        assert!(est.ambiguous, "{:?}", est.alternative.map(|a| a.1));
        assert!(board_pose(&camera, &object[..3], &image[..3]).is_err());
    }
}
