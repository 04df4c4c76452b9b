//! Stage 9, **verification**: the paper's AX=XB check (eq. 15, Table II) when the robot's poses
//! are given.

use nalgebra::DMatrix;

use crate::geometry::{Comparison, Se3, compare};
use crate::io::LengthUnit;
use crate::motion::{
    AxxbMethod, CalibrateOptions, HandEyeSolution, MotionReport, PosePair, PoseSet, Selection, Setup, calibrate_axxb,
};
use crate::project::file::{Project, RobotPose};
use crate::robot::KinematicModel;
use crate::uncertainty::PoseErrors;

use super::common::Notes;
use super::configurations::ConfigurationResult;
use super::intrinsics::CameraResult;
use super::labelling::LABELLING_DISAGREEMENT_DEG;

/// The AX=XB verification.
#[allow(clippy::large_enum_variant)] // one per run: its size does not matter
#[derive(Debug, Clone, PartialEq)]
pub enum Verification {
    /// No robot data (or fewer than 3 configurations with it).
    Absent(String),
    /// The checks refused the data: the reason, never a number.
    Refused(String),
    /// Solved.
    Solved {
        /// The AX=XB result with its residuals.
        solution: HandEyeSolution,
        /// The motion checks.
        report: MotionReport,
        /// static − traditional (the paper's Table II): `compare(traditional, static)`.
        comparison: Comparison,
        /// A warning when the two disagree by more than a labelling turn would explain, or
        /// agree only with the board's labels turned.
        labelling_warning: Option<String>,
    },
}

/// The board poses' errors `c_i = S_i·δk + p_i` (camera frame): `p_i` from each pose's
/// covariance, `δk` the intrinsics' error (its covariance from the calibration) through the
/// pose's sensitivity `S_i`. `None` when a board pose has no covariance; without the
/// intrinsics' covariance the shared part is left out.
fn camera_pose_errors(camera: &CameraResult, configurations: &[&ConfigurationResult]) -> Option<PoseErrors> {
    let shared = camera.covariance.as_ref().filter(|k| {
        configurations.iter().all(|c| {
            c.intrinsics_sensitivity
                .as_ref()
                .is_some_and(|s| s.ncols() == k.nrows())
        })
    });
    let stations = configurations
        .iter()
        .map(|c| {
            let own = c.board_pose.covariance?;
            let k = match shared {
                Some(_) => c.intrinsics_sensitivity.clone()?,
                None => DMatrix::zeros(6, 0),
            };
            Some((k, own))
        })
        .collect::<Option<Vec<_>>>()?;
    Some(PoseErrors {
        parameter_covariance: shared.cloned().unwrap_or_else(|| DMatrix::zeros(0, 0)),
        stations,
    })
}

fn verify(
    project: &Project,
    robot_model: Option<&KinematicModel>,
    camera: &CameraResult,
    configurations: &[ConfigurationResult],
    static_mean: &Se3,
) -> Verification {
    let with_robot: Vec<&ConfigurationResult> =
        configurations.iter().filter(|c| c.base_from_flange.is_some()).collect();
    if with_robot.is_empty() {
        return Verification::Absent("no robot poses are given".into());
    }
    if with_robot.len() < 3 {
        return Verification::Refused(format!(
            "{} configuration(s) with robot poses: AX=XB needs at least 3 (2 motions about different axes)",
            with_robot.len()
        ));
    }
    let pairs: Vec<PosePair> = with_robot
        .iter()
        .filter_map(|c| {
            Some(PosePair {
                id: c.name.clone(),
                base_from_flange: c.base_from_flange?,
                camera_from_target: c.board_pose.camera_from_board,
                // Not a noise component of the block-diagonal start (as for a pose-pairs file,
                // its variances come from the residuals, which include the robot's error); the
                // board pose's covariance enters the stated model as a camera error below.
                camera_covariance: None,
            })
        })
        .collect();
    let set = match pose_set(project, robot_model, camera, &with_robot, pairs) {
        Ok(s) => s,
        Err(why) => return Verification::Refused(why),
    };
    // The paper verifies with its three configurations: 3 stations give 2 independent motions,
    // which the checks accept when their axes are spread enough to determine X (the
    // observability check); otherwise the refusal says which part of X is not determined.
    // The library's AX=XB workflow; a failed consistency test is reported by the stated-errors
    // warning below rather than refused (the static run's own test is the configurations').
    let options = CalibrateOptions {
        accept_inconsistent: true,
        ..CalibrateOptions::default()
    };
    match calibrate_axxb(&set, Selection::One(AxxbMethod::Nonlinear), &options, None) {
        Err(e) => Verification::Refused(e.to_string()),
        Ok(calibration) => {
            let (solution, report) = (calibration.solution, calibration.report);
            let comparison = compare(&solution.x, static_mean);
            // AX=XB does not depend on which corner is (0, 0); the static chain does.
            let labelling_warning = (comparison.rotation_deg > LABELLING_DISAGREEMENT_DEG).then(|| {
                format!(
                    "the static and AX=XB results differ by {:.1}° in rotation: far more than measurement errors explain. \
                     Check that corner (0, 0) in the images (the corner nearest the image's top-left) is the corner \
                     world_from_board refers to, and that the robot's flange frame is the probed one",
                    comparison.rotation_deg
                )
            });
            Verification::Solved {
                solution,
                report,
                comparison,
                labelling_warning,
            }
        }
    }
}

/// The stations with robot poses as a pose set, with the robot's stated errors (joint angles
/// through a model) and the board poses' errors; `Err` with the reason it is refused.
fn pose_set(
    project: &Project,
    robot_model: Option<&KinematicModel>,
    camera: &CameraResult,
    with_robot: &[&ConfigurationResult],
    pairs: Vec<PosePair>,
) -> Result<PoseSet, String> {
    let mut set = match PoseSet::new(Setup::EyeInHand, LengthUnit::Millimetre, pairs) {
        Ok(s) => s,
        Err(e) => return Err(e.to_string()),
    };
    // Robot poses from joint angles through a model: the model's stated accuracy gives the
    // flange pose errors, correlated across configurations, for the covariance.
    if let (Some(model), Some(spec)) = (robot_model, &project.robot) {
        let joints: Option<Vec<Vec<f64>>> = with_robot
            .iter()
            .map(|c| {
                let s = project.configurations.iter().find(|s| s.name == c.name)?;
                match &s.robot {
                    Some(RobotPose::Joints(q, _)) => Some(q.clone()),
                    _ => None,
                }
            })
            .collect();
        if let Some(errors) = joints.and_then(|q| model.pose_errors(&q, &spec.accuracy).ok()) {
            set = match set.with_robot_errors(errors) {
                Ok(s) => s,
                Err(e) => return Err(e.to_string()),
            };
        }
    }
    // The camera side: each board pose's covariance from its corners, and the intrinsics' error
    // through each pose's sensitivity (shared by every station), as in the static chain.
    if let Some(errors) = camera_pose_errors(camera, with_robot) {
        set = match set.with_camera_errors(errors) {
            Ok(s) => s,
            Err(e) => return Err(e.to_string()),
        };
    }
    Ok(set)
}

/// The verification of the static mean `static_mean` by AX=XB, with warnings when its σ cannot
/// include the intrinsics' error or the stations disagree more than their stated errors.
pub fn verification(
    project: &Project,
    robot_model: Option<&KinematicModel>,
    camera: &CameraResult,
    configurations: &[ConfigurationResult],
    static_mean: &Se3,
    notes: &mut Notes,
) -> Verification {
    let verification = verify(project, robot_model, camera, configurations, static_mean);
    if let Verification::Solved { solution, .. } = &verification
        && solution.noise.and_then(|n| n.stated).is_some()
        && camera.covariance.is_none()
    {
        notes.warnings.push(format!(
            "AX=XB: the intrinsics ({}) have no covariance, so the AX=XB σ leaves out their error, which every \
             station shares; calibrate from images in the project to include it",
            camera.source
        ));
    }
    if let Verification::Solved { solution, .. } = &verification
        && let Some(check) = solution.noise.and_then(|n| n.stated)
        && !check.explained
    {
        notes.warnings.push(format!(
            "AX=XB: the stations disagree more than the robot's stated accuracy and the board poses' errors explain \
             (χ² = {:.1} for {} degrees of freedom, 99 % limit {:.1}); its σ includes the excess, estimated from the \
             residuals. Check [robot] dh_length_sigma_mm, dh_angle_sigma_deg and joint_sigma_deg, and that each \
             robot pose belongs to its image",
            check.chi2,
            check.dof,
            crate::motion::nonlinear::chi2_quantile_99(check.dof)
        ));
    }
    verification
}
