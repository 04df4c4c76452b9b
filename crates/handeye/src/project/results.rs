//! `results.json`: every stage's result of a run as one typed document, [`RunResults`].
//!
//! Every key named `a_from_b` holds the one transform object of [`crate::io::output`]
//! (`parent`, `child`, `units`, `matrix`, `rotvec`, `translation`, `quaternion_wxyz`,
//! `covariance`); a covariance is the 6×6 covariance of the left perturbation `T = exp(δ)·T̂`,
//! `δ = (ω [rad], v [mm])` in the parent frame, with per-axis standard deviations and 95 %
//! regions, or `null` where none is known. What a stage measured beside a transform (RMS,
//! residuals, sources) is in sibling fields. Lengths in mm. Paths are as written in the project
//! (relative to it), so that the document does not depend on where the folder is. No timings:
//! the same inputs give the same bytes. The document's JSON Schema is generated from these
//! types ([`results_schema`], checked in as `schema/results.schema.json`).

use std::collections::BTreeMap;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::camera::crossval::CrossValidationOut;
use crate::io::{CovarianceOut, LengthUnit, TransformOut};

/// The comment at the top of every results.json.
pub const COMMENT: &str =
    "handeye run: every stage of the static method (Wang, Ping, Xu & Li) from the project's files; lengths mm";

/// A whole run's results (results.json).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RunResults {
    /// What the document is.
    pub comment: String,
    /// The project file's name.
    pub project: String,
    /// The project's name, if it has one.
    pub name: Option<String>,
    /// The length unit of every length in the document.
    pub units: LengthUnit,
    /// The board, as in the project (`cols x rows x square`).
    pub board: String,
    /// The static method's result: the mean over the configurations.
    #[serde(rename = "static")]
    pub static_result: StaticOut,
    /// The χ² test of the configurations' spread against their predicted covariances:
    /// `consistent: false` only in a run that accepted inconsistent data.
    pub consistency: ConsistencyOut,
    /// The AX=XB verification.
    pub axxb: AxxbOut,
    /// Each configuration's stages.
    pub configurations: Vec<ConfigurationOut>,
    /// Configurations and intrinsics images left out (`--skip-bad`).
    pub skipped: Vec<SkippedOut>,
    /// The labelling check of a symmetric board.
    pub labelling: LabellingOut,
    /// The camera stage.
    pub camera: CameraOut,
    /// The world (block) stage.
    pub world: WorldOut,
    /// The board's placement in the world.
    pub board_in_world: BoardInWorldOut,
    /// The flange frame stage.
    pub flange: FlangeOut,
    /// Things the user should know.
    pub warnings: Vec<String>,
}

/// The χ² test of the configurations' spread against their predicted covariances
/// (`project::stages::consistency`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ConsistencyOut {
    /// `false` only when the test ran and failed (the run accepted inconsistent data).
    pub consistent: bool,
    /// The statistic `χ² = δᵀ·C⁺·δ`, when the test ran.
    pub chi2: Option<f64>,
    /// Its degrees of freedom (the rank of `C`), 0 when the test did not run.
    pub dof: usize,
    /// The 99.9 % quantile of `χ²(dof)`, when the test ran.
    pub limit: Option<f64>,
    /// Why the test did not run (one configuration, no covariance).
    pub untested: Option<String>,
    /// Per configuration, in the configurations' order.
    pub configurations: Vec<DisagreementOut>,
}

/// One configuration's distance from the mean against its predicted σ.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct DisagreementOut {
    /// The configuration.
    pub configuration: String,
    /// Its rotation from the mean, degrees.
    pub rotation_deg: f64,
    /// Its translation from the mean, in the document's unit.
    pub translation: f64,
    /// Predicted 1σ of the rotation from the mean, degrees.
    pub predicted_rotation_deg: f64,
    /// Predicted 1σ of the translation from the mean, in the document's unit.
    pub predicted_translation: f64,
    /// Its own χ² (`δ_iᵀ·C_ii⁺·δ_i`).
    pub chi2: f64,
}

/// The mean over configurations (paper eq. 4) and the means beside it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct StaticOut {
    /// The rotation-averaging method of the result.
    pub method: String,
    /// The result, with its covariance (errors shared by the configurations counted once).
    pub flange_from_camera: TransformOut,
    /// How far the configurations are from the mean.
    pub spread: SpreadOut,
    /// Each error source's share of the result's covariance.
    pub uncertainty_budget: BudgetOut,
    /// Each configuration's estimate.
    pub configurations: Vec<NamedEstimateOut>,
    /// The paper's Rodrigues mean (eq. 13), beside the result.
    pub rodrigues: OtherMeanOut,
    /// The geodesic (Karcher) mean, beside the result.
    pub geodesic: OtherMeanOut,
}

/// The spread of the configurations' estimates about the mean.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SpreadOut {
    /// RMS rotation from the mean, deg.
    pub rms_rotation_deg: f64,
    /// RMS distance from the mean, mm.
    pub rms_translation: f64,
    /// One per configuration.
    pub configurations: Vec<DeviationOut>,
}

/// One configuration's (or station's) distance from a result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct DeviationOut {
    /// The configuration.
    pub configuration: String,
    /// Rotation angle, deg.
    pub rotation_deg: f64,
    /// Distance, mm.
    pub translation: f64,
}

/// The error budget of the static result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct BudgetOut {
    /// What the contributions are.
    pub comment: String,
    /// Largest first.
    pub contributions: Vec<ContributionOut>,
    /// Inputs without an uncertainty, taken as exact.
    pub omitted: Vec<String>,
}

/// One error source's share of the result's 1σ.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ContributionOut {
    /// The source.
    pub source: String,
    /// 1σ rotation about the flange's x, y, z, deg.
    pub std_rotation_deg: [f64; 3],
    /// 1σ translation along x, y, z, mm.
    pub std_translation: [f64; 3],
}

/// One configuration's estimate of `flange_from_camera`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct NamedEstimateOut {
    /// The configuration.
    pub name: String,
    /// Its estimate, with its covariance.
    pub flange_from_camera: TransformOut,
}

/// Another mean beside the result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct OtherMeanOut {
    /// The mean.
    pub flange_from_camera: TransformOut,
    /// Its rotation from the result, deg.
    pub rotation_from_result_deg: f64,
    /// Its distance from the result, mm.
    pub translation_from_result: f64,
}

/// The AX=XB verification: absent, refused (with the reason, never a number) or solved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "status", rename_all = "lowercase")]
pub enum AxxbOut {
    /// No robot data (or too few configurations with it).
    Absent {
        /// Why.
        reason: String,
    },
    /// The checks refused the data.
    Refused {
        /// Why.
        reason: String,
    },
    /// Solved.
    Solved(Box<AxxbSolvedOut>),
}

/// A solved AX=XB verification.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct AxxbSolvedOut {
    /// The solver that gave the result.
    pub method: String,
    /// X, with its covariance where the solver gives one.
    pub flange_from_camera: TransformOut,
    /// Y, the board's pose in the robot base.
    pub base_from_board: TransformOut,
    /// Residuals of the stations against Y.
    pub residuals: ResidualsOut,
    /// The motion checks.
    pub checks: ChecksOut,
    /// static − traditional (the paper's Table II).
    pub static_minus_traditional: DifferenceOut,
    /// The test of the stated robot and camera errors, if both are stated.
    pub stated_errors: Option<StatedErrorsOut>,
    /// A labelling warning when the two results disagree.
    pub warning: Option<String>,
}

/// RMS residuals and one per configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ResidualsOut {
    /// RMS rotation residual, deg.
    pub rms_rotation_deg: f64,
    /// RMS translation residual, mm.
    pub rms_translation: f64,
    /// One per configuration.
    pub configurations: Vec<DeviationOut>,
}

/// What the motion checks found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ChecksOut {
    /// Stations.
    pub stations: usize,
    /// Motions (pairs of stations).
    pub motions: usize,
    /// Motions that rotate.
    pub rotating_motions: usize,
    /// Independent rotating motions.
    pub independent_rotating_motions: usize,
    /// RMS angle of the rotation axes from their common axis, deg.
    pub axis_spread_deg: f64,
    /// Things the user should know.
    pub warnings: Vec<String>,
}

/// The difference of two transforms (`compare(b, a)`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct DifferenceOut {
    /// Rotation angle between them, deg.
    pub rotation_deg: f64,
    /// The relative rotation vector, rad.
    pub relative_rotvec: [f64; 3],
    /// Translation difference, mm.
    pub translation_diff: [f64; 3],
    /// Its length, mm.
    pub translation_norm: f64,
}

/// `χ²` of the station residuals against the stated errors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct StatedErrorsOut {
    /// `rᵀΠr`.
    pub chi2: f64,
    /// `6n − 12`.
    pub dof: usize,
    /// Within the 99 % quantile.
    pub explained: bool,
}

/// Where corners came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum CornersFrom {
    /// Detected in the image.
    Image,
    /// Read from the project's corner file.
    CornerFile,
}

/// One configuration's stages.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ConfigurationOut {
    /// Its name.
    pub name: String,
    /// Its image, as written in the project.
    pub image: String,
    /// The board's detection.
    pub detection: DetectionOut,
    /// The board's pose, with its covariance.
    pub camera_from_board: TransformOut,
    /// How well the board pose fits.
    pub board_pose: BoardPoseFitOut,
    /// The flange's pose in the tracker, with its covariance.
    pub tracker_from_flange: TransformOut,
    /// Where the flange pose came from and how well its markers fit.
    pub flange_markers: MarkersFitOut,
    /// The static chain's estimate (eq. 4), with its covariance.
    pub flange_from_camera: TransformOut,
    /// The robot's pose, if given.
    pub robot: Option<RobotOut>,
}

/// A board detection.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct DetectionOut {
    /// Corners found.
    pub corners: usize,
    /// The labelling was ambiguous.
    pub labelling_ambiguous: bool,
    /// Edge sharpness, px.
    pub sharpness_px: Option<f64>,
    /// Corner (0, 0), px.
    pub corner_0_0_px: [f64; 2],
    /// Width and height, px.
    pub image_size: [u32; 2],
    /// Where the corners came from.
    pub corners_from: CornersFrom,
    /// The corners, px, board order.
    pub corners_px: Vec<[f64; 2]>,
    /// Each corner's ChArUco id, in the order of `corners_px` (ChArUco boards only): which
    /// corners the image saw.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub corner_ids: Option<Vec<usize>>,
}

/// The fit of a board pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct BoardPoseFitOut {
    /// RMS reprojection error, px.
    pub rms_px: f64,
    /// Residual `projected − observed` per corner, px.
    pub residuals_px: Vec<[f64; 2]>,
    /// The planar pose ambiguity.
    pub planar_ambiguity: AmbiguityOut,
}

/// The other planar solution of a board pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct AmbiguityOut {
    /// It fits almost as well: the pose is not certain.
    pub ambiguous: bool,
    /// Its RMS, px, if it is a distinct minimum.
    pub second_rms_px: Option<f64>,
}

/// Where a frame came from and how well its markers fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct MarkersFitOut {
    /// `given`, `markers`, …
    pub source: String,
    /// RMS marker residual, mm (`null`: given).
    pub rms: Option<f64>,
    /// Largest marker residual, mm.
    pub max_residual: Option<f64>,
}

/// A robot pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RobotOut {
    /// Where it came from.
    pub source: Option<String>,
    /// The flange's pose in the robot base.
    pub base_from_flange: TransformOut,
}

/// A configuration or image left out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SkippedOut {
    /// The configuration (`intrinsics` for an intrinsics image).
    pub configuration: String,
    /// The file that failed.
    pub file: String,
    /// Why.
    pub reason: String,
}

/// The labelling check of a symmetric board.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "status", rename_all = "lowercase")]
pub enum LabellingOut {
    /// The board has no symmetry.
    Unambiguous,
    /// Symmetric with one configuration: nothing to check against.
    Unchecked,
    /// Symmetric, and the configurations agree with the image-based labels.
    Consistent {
        /// Largest rotation between two configurations' estimates, deg.
        spread_deg: f64,
        /// Smallest rotation between them with one configuration's labels turned, deg.
        nearest_turned_deg: f64,
    },
}

/// A camera model: the OpenCV/ROS intrinsics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct CameraModelOut {
    /// Image width, px.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub image_width: Option<u32>,
    /// Image height, px.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub image_height: Option<u32>,
    /// `[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]`.
    pub camera_matrix: [[f64; 3]; 3],
    /// `plumb_bob`, `rational_polynomial`, … or `none`.
    pub distortion_model: String,
    /// OpenCV order: k1, k2, p1, p2, k3, k4, k5, k6.
    pub dist_coeffs: Vec<f64>,
    /// Reprojection RMS, px.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rms_px: Option<f64>,
}

/// The camera stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct CameraOut {
    /// `images` or `file`.
    pub source: String,
    /// The model used.
    pub camera: CameraModelOut,
    /// Reprojection RMS, px.
    pub rms_px: Option<f64>,
    /// 1σ of each parameter (`fx`, `cx`, `k1`, …), where the calibration has a covariance.
    pub std_dev: Option<BTreeMap<String, f64>>,
    /// The split-half cross-validation of `std_dev` (`[camera] cross_validate` or `run
    /// --cross-validate`): the document `intrinsics --json` writes under the same key.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cross_validation: Option<CrossValidationOut>,
    /// The intrinsics images.
    pub views: Vec<ViewOut>,
}

/// One intrinsics image.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ViewOut {
    /// The image, as written in the project.
    pub image: String,
    /// RMS reprojection error, px.
    pub rms_px: f64,
    /// Flagged as an outlier view.
    pub outlier: bool,
    /// Where the corners came from.
    pub corners_from: CornersFrom,
    /// The corners, px.
    pub corners_px: Vec<[f64; 2]>,
    /// Each corner's ChArUco id, in the order of `corners_px` (ChArUco boards only): which
    /// corners the image saw.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub corner_ids: Option<Vec<usize>>,
    /// Residual `projected − observed` per corner, px.
    pub residuals_px: Vec<[f64; 2]>,
}

/// The residuals of one fitted shape.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FitOut {
    /// What was fitted.
    pub name: String,
    /// `plane`, `circle` or `cylinder`.
    pub shape: String,
    /// Signed residual of every probed point, mm.
    pub residuals: Vec<f64>,
    /// `false` for a point rejected as an outlier.
    pub inliers: Vec<bool>,
}

/// Angles between the block's faces, deg.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FaceAnglesOut {
    /// Primary–secondary.
    pub primary_secondary: f64,
    /// Primary–tertiary.
    pub primary_tertiary: f64,
    /// Secondary–tertiary.
    pub secondary_tertiary: f64,
}

/// The world (block) stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct WorldOut {
    /// Where it came from.
    pub source: String,
    /// The block's frame in the tracker, with its covariance.
    pub tracker_from_world: TransformOut,
    /// RMS residual of the fits, mm.
    pub rms: Option<f64>,
    /// Largest residual, mm.
    pub max_residual: Option<f64>,
    /// Angles between the faces.
    pub face_angles_deg: Option<FaceAnglesOut>,
    /// The fitted faces.
    pub fits: Vec<FitOut>,
}

/// The board's placement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct BoardInWorldOut {
    /// Where it came from.
    pub source: String,
    /// The board in the block's frame, if placed on it.
    pub world_from_board: Option<TransformOut>,
    /// The board in the tracker, with its covariance.
    pub tracker_from_board: TransformOut,
    /// RMS residual, mm.
    pub rms: Option<f64>,
    /// Largest residual, mm.
    pub max_residual: Option<f64>,
}

/// A marker's position in the flange frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct MarkerOut {
    /// Its id (`#k` when the file has none).
    pub id: String,
    /// Position, mm.
    pub position: [f64; 3],
}

/// The flange frame stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FlangeOut {
    /// Where it came from.
    pub source: String,
    /// The flange in the reference configuration, if measured there.
    pub reference_tracker_from_flange: Option<TransformOut>,
    /// RMS residual, mm.
    pub rms: Option<f64>,
    /// Largest residual, mm.
    pub max_residual: Option<f64>,
    /// The markers in the flange frame.
    pub markers_in_flange: Vec<MarkerOut>,
    /// The covariance of the flange frame's construction, in the flange frame.
    pub frame_covariance_in_flange: Option<CovarianceOut>,
    /// The fitted face, circle and cylinder.
    pub fits: Vec<FitOut>,
}

impl RunResults {
    /// Read a results.json document; `Err` is serde's message (the field and, for text, the
    /// line and column).
    pub fn from_json_str(text: &str) -> Result<Self, serde_json::Error> {
        serde_json::from_str(text)
    }
}

/// The JSON Schema (draft 2020-12) of results.json, generated from [`RunResults`].
pub fn results_schema() -> serde_json::Value {
    let schema = schemars::schema_for!(RunResults);
    serde_json::to_value(schema).expect("a schema serializes")
}

#[cfg(feature = "images")]
mod build;
#[cfg(feature = "images")]
pub use build::{results, results_json};
