//! What `axxb`/`axyb` write: the AX=XB/AX=YB workflow's outcome ([`MotionCalibration`]) as one
//! typed document, [`MotionCalibrationOut`], with the parts `verify` shares (checks, residuals,
//! the consistency test, the rejected pairs).
//!
//! X and Y are the one transform object under their `a_from_b` names (`flange_from_camera` and
//! `base_from_target` eye-in-hand, `base_from_camera` and `flange_from_target` eye-to-hand); X
//! carries its covariance. Lengths are in the document's `units`; every number is checked finite
//! by [`crate::io::checked_value`] before it is written.

use std::collections::BTreeMap;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::io::{LengthUnit, TransformOut};
use crate::motion::calibrate::{MotionCalibration, RejectedPair};
use crate::motion::checks::MotionReport;
use crate::motion::consistency::{ConsistencyTest, TestedNoise};
use crate::motion::crossval::PairsCrossValidationOut;
use crate::motion::pairs::{Consistency, PoseSet, Setup};
use crate::motion::reprojection::ReprojectionSolution;
use crate::motion::solution::{Disagreement, HandEyeSolution, ValueStd};

/// The outcome of `calibrate_axxb`/`calibrate_axyb` (`axxb --json`, `axyb --json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MotionCalibrationOut {
    /// `eye_in_hand` or `eye_to_hand`.
    pub setup: String,
    /// The method asked for (`all` for every method).
    pub method: String,
    /// The method of the reported result.
    pub result_method: String,
    /// The length unit of every length in the document.
    pub units: LengthUnit,
    /// X (eye-in-hand), with its covariance where the method gives one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flange_from_camera: Option<TransformOut>,
    /// X (eye-to-hand), with its covariance where the method gives one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_from_camera: Option<TransformOut>,
    /// Y (eye-in-hand): the target in the robot base.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_from_target: Option<TransformOut>,
    /// Y (eye-to-hand): the target on the flange.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flange_from_target: Option<TransformOut>,
    /// The residual of each pair against Y.
    pub residuals: ResidualsOut,
    /// The reprojection method's diagnostics, when it gave the result.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reprojection: Option<ReprojectionOut>,
    /// The checks on all pairs.
    pub checks: MotionChecksOut,
    /// The result passed the consistency test.
    pub consistent: bool,
    /// The χ² test of the residuals.
    pub consistency_test: ConsistencyTestOut,
    /// The pairs rejected as outliers, with their residuals against the result.
    pub rejected: Vec<RejectedOut>,
    /// With `--method all`: every method's result or error, by name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub methods: Option<BTreeMap<String, MethodOut>>,
    /// With `--method all`: how far the methods' results are apart.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub disagreement: Option<DisagreementOut>,
    /// With an unknown scale (`CalibrateOptions::estimate_scale`): `s` with its 1σ,
    /// dimensionless; the camera's translations in `units` are `s` × the given ones.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale: Option<ValueStd>,
    /// With two streams (`calibrate_streams`): what to add to the camera's times to put them
    /// on the robot's clock, s, with its 1σ.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clock_offset_s: Option<ValueStd>,
    /// With `--cross-validate` ([`crate::motion::crossval`]): does the covariance of X explain
    /// how far two halves of the stations are apart?
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cross_validation: Option<PairsCrossValidationOut>,
}

/// X and Y under their `a_from_b` names (two of the four are set, by the setup).
#[derive(Debug, Clone, Default, PartialEq)]
struct HandEyeTransforms {
    flange_from_camera: Option<TransformOut>,
    base_from_camera: Option<TransformOut>,
    base_from_target: Option<TransformOut>,
    flange_from_target: Option<TransformOut>,
}

impl HandEyeTransforms {
    /// X (with its covariance) and Y of `setup`, lengths in `unit`.
    fn new(setup: Setup, solution: &HandEyeSolution, unit: LengthUnit) -> Result<Self> {
        let (xp, xc) = setup.x_frames();
        let (yp, yc) = setup.y_frames();
        let x = TransformOut::with_covariance(xp, xc, &solution.x, solution.covariance.as_ref(), unit)?;
        let y = TransformOut::new(yp, yc, &solution.consistency.y, unit)?;
        Ok(match setup {
            Setup::EyeInHand => Self {
                flange_from_camera: Some(x),
                base_from_target: Some(y),
                ..Self::default()
            },
            Setup::EyeToHand => Self {
                base_from_camera: Some(x),
                flange_from_target: Some(y),
                ..Self::default()
            },
        })
    }
}

/// One method of `--method all`: its result, or why it has none.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(untagged)]
pub enum MethodOut {
    /// The method gave a result.
    Solved(Box<MethodSolvedOut>),
    /// The method failed.
    Failed {
        /// Its error.
        error: String,
    },
}

/// One method's X, Y and RMS residuals.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MethodSolvedOut {
    /// X (eye-in-hand), with its covariance where the method gives one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flange_from_camera: Option<TransformOut>,
    /// X (eye-to-hand).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_from_camera: Option<TransformOut>,
    /// Y (eye-in-hand).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_from_target: Option<TransformOut>,
    /// Y (eye-to-hand).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flange_from_target: Option<TransformOut>,
    /// RMS rotation residual, deg.
    pub rms_rotation_deg: f64,
    /// RMS translation residual, `units`.
    pub rms_translation: f64,
}

/// The residual of each pair against Y, and their RMS.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ResidualsOut {
    /// The length unit of the translations.
    pub units: LengthUnit,
    /// RMS rotation residual, deg.
    pub rms_rotation_deg: f64,
    /// RMS translation residual.
    pub rms_translation: f64,
    /// One per pair, in file order.
    pub pairs: Vec<PairResidualOut>,
}

/// One pair's residual: its implied Y against the result's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PairResidualOut {
    /// The pair.
    pub id: String,
    /// Rotation residual, deg.
    pub rotation_deg: f64,
    /// Translation residual, `units`.
    pub translation: f64,
}

/// A pair rejected as an outlier, with its residual against the result.
pub type RejectedOut = PairResidualOut;

/// The checks on the pairs ([`MotionReport`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MotionChecksOut {
    /// Stations (pairs).
    pub stations: usize,
    /// Motions (pairs of stations).
    pub motions: usize,
    /// Motions that rotate.
    pub rotating_motions: usize,
    /// Independent rotating motions.
    pub independent_rotating_motions: usize,
    /// RMS angle of the rotation axes from their common axis, deg.
    pub axis_spread_deg: f64,
    /// Robust noise of the screw angles, deg.
    pub screw_angle_noise_deg: f64,
    /// Robust noise of the screw pitches, `units`.
    pub screw_pitch_noise: f64,
    /// The predicted precision of X.
    pub predicted_std: PredictedStdOut,
    /// Pairs inconsistent with most others, worst first.
    pub flagged_pairs: Vec<String>,
    /// The five least consistent pairs, with their scores (σ).
    pub least_consistent: Vec<PairScoreOut>,
    /// Things the user should know.
    pub warnings: Vec<String>,
}

/// The predicted 1σ of X in its worst direction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PredictedStdOut {
    /// Of the rotation, deg.
    pub rotation_deg: f64,
    /// The rotation's worst axis (unit).
    pub rotation_axis: [f64; 3],
    /// Of the translation, `units`.
    pub translation: f64,
    /// The translation's worst direction (unit).
    pub translation_direction: [f64; 3],
}

/// A pair's consistency score.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PairScoreOut {
    /// The pair.
    pub id: String,
    /// Its score, σ.
    pub score: f64,
}

/// The χ² test of the residuals ([`ConsistencyTest`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ConsistencyTestOut {
    /// `χ²`.
    pub chi2: f64,
    /// `6n − 12`.
    pub dof: usize,
    /// The limit.
    pub threshold: f64,
    /// `χ² ≤ threshold`.
    pub consistent: bool,
    /// What the residuals were tested against.
    pub noise: TestedNoiseOut,
    /// The length unit of the translations.
    pub units: LengthUnit,
    /// The pairs that disagree most, worst first.
    pub worst: Vec<WorstPairOut>,
    /// The likely cause, when not consistent and it can be named.
    pub likely_cause: Option<String>,
}

/// The noise the residuals were tested against.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TestedNoiseOut {
    /// The robot's and the camera's stated errors.
    Stated,
    /// The station noise the screw invariants show (1σ).
    ScrewInvariants {
        /// Rotation, deg.
        rotation_deg: f64,
        /// Translation, `units`.
        translation: f64,
    },
}

/// A pair that disagrees, with its own χ².
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WorstPairOut {
    /// The pair.
    pub id: String,
    /// Rotation residual, deg.
    pub rotation_deg: f64,
    /// Translation residual, `units`.
    pub translation: f64,
    /// Its χ².
    pub chi2: f64,
}

/// How far the methods' results are apart.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DisagreementOut {
    /// Largest rotation between two results, deg.
    pub rotation_deg: f64,
    /// Those two methods.
    pub rotation_between: [String; 2],
    /// Largest translation distance, `units`.
    pub translation: f64,
    /// Those two methods.
    pub translation_between: [String; 2],
    /// The length unit of `translation`.
    pub units: LengthUnit,
}

/// The reprojection method's diagnostics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ReprojectionOut {
    /// The method it starts from.
    pub start_method: String,
    /// RMS corner residual of the joint fit, px.
    pub rms_px: f64,
    /// Corner noise pooled from the single-view fits, px.
    pub corner_sigma_px: f64,
    /// The flange poses were corrected.
    pub robot_poses_corrected: bool,
    /// The exact-robot test, when it ran.
    pub robot_test: Option<RobotTestOut>,
    /// The prior σ of the flange corrections, when the poses were corrected.
    pub robot_noise: Option<RobotNoiseOut>,
    /// The length unit of the translations.
    pub units: LengthUnit,
    /// One per pair, in pair order.
    pub pairs: Vec<ReprojectionPairOut>,
}

/// The exact-robot test: `D` against its limit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RobotTestOut {
    /// `D`.
    pub statistic: f64,
    /// Degrees of freedom `6n − 12`.
    pub dof: usize,
    /// The limit `k + 3·√(2k)`.
    pub threshold: f64,
}

/// The prior σ of the flange corrections.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RobotNoiseOut {
    /// Rotation, deg.
    pub rotation_deg: f64,
    /// Translation, `units`.
    pub translation: f64,
}

/// One pair of the reprojection method.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ReprojectionPairOut {
    /// The pair.
    pub id: String,
    /// Its image.
    pub image: Option<String>,
    /// `image` (detected) or `corner_file`.
    pub corners_from: Option<String>,
    /// RMS corner residual, px.
    pub rms_px: f64,
    /// The flange pose's correction: rotation, deg.
    pub correction_rotation_deg: f64,
    /// The flange pose's correction: translation, `units`.
    pub correction_translation: f64,
}

/// Where a pair's corners came from, for [`ReprojectionOut`].
#[derive(Debug, Clone, PartialEq)]
pub struct PairImage {
    /// The pair.
    pub id: String,
    /// Its image.
    pub image: String,
    /// Read from the corner file (else detected).
    pub from_corner_file: bool,
}

impl MotionCalibrationOut {
    /// The document of `cal` on `set` (lengths in `unit`); `all` when every method ran;
    /// `images` says where each pair's corners came from (reprojection). Refuses a non-finite
    /// transform.
    pub fn new(
        set: &PoseSet,
        cal: &MotionCalibration,
        all: bool,
        images: &[PairImage],
        unit: LengthUnit,
    ) -> Result<Self> {
        let xy = HandEyeTransforms::new(set.setup, &cal.solution, unit)?;
        Ok(Self {
            setup: set.setup.name().to_string(),
            method: if all { "all".into() } else { cal.result_method.clone() },
            result_method: cal.result_method.clone(),
            units: unit,
            flange_from_camera: xy.flange_from_camera,
            base_from_camera: xy.base_from_camera,
            base_from_target: xy.base_from_target,
            flange_from_target: xy.flange_from_target,
            residuals: ResidualsOut::new(&cal.solution.consistency, unit),
            reprojection: cal
                .reprojection
                .as_ref()
                .map(|rp| ReprojectionOut::new(rp, &cal.inliers, images, unit)),
            checks: MotionChecksOut::new(&cal.report, unit),
            consistent: cal.consistent(),
            consistency_test: ConsistencyTestOut::new(&cal.test, unit),
            rejected: rejected_out(&cal.rejected, unit),
            methods: all.then(|| methods_out(set.setup, cal, unit)).transpose()?,
            disagreement: all
                .then(|| cal.disagreement.as_ref().map(|d| DisagreementOut::new(d, unit)))
                .flatten(),
            scale: cal.scale,
            clock_offset_s: cal.clock_offset_s,
            cross_validation: None,
        })
    }

    /// X as written.
    pub fn x(&self) -> Option<&TransformOut> {
        self.flange_from_camera.as_ref().or(self.base_from_camera.as_ref())
    }

    /// Apply `f` to every message of the library in the document (the likely cause, the
    /// methods' errors): a program maps option field names to its own flags with it.
    pub fn map_messages(&mut self, f: &dyn Fn(&str) -> String) {
        self.consistency_test.map_messages(f);
        for m in self.methods.iter_mut().flat_map(|m| m.values_mut()) {
            if let MethodOut::Failed { error } = m {
                *error = f(error);
            }
        }
    }
}

/// Every method's outcome, by name.
fn methods_out(setup: Setup, cal: &MotionCalibration, unit: LengthUnit) -> Result<BTreeMap<String, MethodOut>> {
    let mut methods = BTreeMap::new();
    for (name, outcome) in &cal.outcomes {
        let m = match outcome {
            Ok(s) => {
                let xy = HandEyeTransforms::new(setup, s, unit)?;
                MethodOut::Solved(Box::new(MethodSolvedOut {
                    flange_from_camera: xy.flange_from_camera,
                    base_from_camera: xy.base_from_camera,
                    base_from_target: xy.base_from_target,
                    flange_from_target: xy.flange_from_target,
                    rms_rotation_deg: s.consistency.rms_rotation_deg,
                    rms_translation: s.consistency.rms_translation / unit.in_mm(),
                }))
            }
            Err(e) => MethodOut::Failed { error: e.to_string() },
        };
        methods.insert(name.clone(), m);
    }
    Ok(methods)
}

impl ResidualsOut {
    /// The residuals `c` (mm) in `unit`.
    pub fn new(c: &Consistency, unit: LengthUnit) -> Self {
        let s = 1.0 / unit.in_mm();
        Self {
            units: unit,
            rms_rotation_deg: c.rms_rotation_deg,
            rms_translation: c.rms_translation * s,
            pairs: c
                .pairs
                .iter()
                .map(|p| PairResidualOut {
                    id: p.id.clone(),
                    rotation_deg: p.rotation_deg,
                    translation: p.translation * s,
                })
                .collect(),
        }
    }
}

/// The rejected pairs (mm) in `unit`.
pub fn rejected_out(rejected: &[RejectedPair], unit: LengthUnit) -> Vec<RejectedOut> {
    rejected
        .iter()
        .map(|p| PairResidualOut {
            id: p.id.clone(),
            rotation_deg: p.rotation_deg,
            translation: p.translation_mm / unit.in_mm(),
        })
        .collect()
}

fn v3(v: &nalgebra::Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

impl MotionChecksOut {
    /// The report's numbers, lengths in `unit`.
    pub fn new(report: &MotionReport, unit: LengthUnit) -> Self {
        let s = 1.0 / unit.in_mm();
        let o = &report.observability;
        Self {
            stations: report.stations,
            motions: report.motions,
            rotating_motions: report.rotating_motions,
            independent_rotating_motions: report.independent_rotating_motions,
            axis_spread_deg: report.axis_spread_deg,
            screw_angle_noise_deg: report.angle_noise_deg,
            screw_pitch_noise: report.pitch_noise_mm * s,
            predicted_std: PredictedStdOut {
                rotation_deg: o.std_rotation_deg.0,
                rotation_axis: v3(&o.std_rotation_deg.1),
                translation: o.std_translation_mm.0 * s,
                translation_direction: v3(&o.std_translation_mm.1),
            },
            flagged_pairs: report.flagged_ids().into_iter().map(String::from).collect(),
            least_consistent: report
                .ranking
                .iter()
                .take(5)
                .map(|p| PairScoreOut {
                    id: p.id.clone(),
                    score: p.score,
                })
                .collect(),
            warnings: report.warnings.clone(),
        }
    }
}

impl ConsistencyTestOut {
    /// The test, lengths in `unit`.
    pub fn new(t: &ConsistencyTest, unit: LengthUnit) -> Self {
        let s = 1.0 / unit.in_mm();
        Self {
            chi2: t.chi2,
            dof: t.dof,
            threshold: t.threshold,
            consistent: t.consistent,
            noise: match t.noise {
                TestedNoise::Stated => TestedNoiseOut::Stated,
                TestedNoise::ScrewInvariants {
                    rotation_deg,
                    translation_mm,
                } => TestedNoiseOut::ScrewInvariants {
                    rotation_deg,
                    translation: translation_mm * s,
                },
            },
            units: unit,
            worst: t
                .worst
                .iter()
                .map(|p| WorstPairOut {
                    id: p.id.clone(),
                    rotation_deg: p.rotation_deg,
                    translation: p.translation_mm * s,
                    chi2: p.chi2,
                })
                .collect(),
            likely_cause: t.likely_cause.clone(),
        }
    }

    /// Apply `f` to the likely cause (see [`MotionCalibrationOut::map_messages`]).
    pub fn map_messages(&mut self, f: &dyn Fn(&str) -> String) {
        self.likely_cause = self.likely_cause.as_deref().map(f);
    }
}

impl DisagreementOut {
    /// The disagreement (mm) in `unit`.
    pub fn new(d: &Disagreement, unit: LengthUnit) -> Self {
        Self {
            rotation_deg: d.rotation_deg,
            rotation_between: [d.rotation_between.0.clone(), d.rotation_between.1.clone()],
            translation: d.translation / unit.in_mm(),
            translation_between: [d.translation_between.0.clone(), d.translation_between.1.clone()],
            units: unit,
        }
    }
}

impl ReprojectionOut {
    /// The diagnostics of `rp` on the pairs `set` it was computed from; `images` by pair id.
    pub fn new(rp: &ReprojectionSolution, set: &PoseSet, images: &[PairImage], unit: LengthUnit) -> Self {
        let s = 1.0 / unit.in_mm();
        let pairs = set
            .pairs
            .iter()
            .zip(rp.view_rms_px.iter().zip(&rp.corrections))
            .map(|(p, (rms, (cr, ct)))| {
                let image = images.iter().find(|c| c.id == p.id);
                ReprojectionPairOut {
                    id: p.id.clone(),
                    image: image.map(|c| c.image.clone()),
                    corners_from: image.map(|c| if c.from_corner_file { "corner_file" } else { "image" }.into()),
                    rms_px: *rms,
                    correction_rotation_deg: *cr,
                    correction_translation: ct * s,
                }
            })
            .collect();
        Self {
            start_method: "nonlinear".into(),
            rms_px: rp.rms_px,
            corner_sigma_px: rp.corner_sigma_px,
            robot_poses_corrected: rp.robot_noise.is_some(),
            robot_test: rp.robot_test_with_limit().map(|(d, k, t)| RobotTestOut {
                statistic: d,
                dof: k,
                threshold: t,
            }),
            robot_noise: rp.robot_noise.map(|(r, t)| RobotNoiseOut {
                rotation_deg: r.to_degrees(),
                translation: t * s,
            }),
            units: unit,
            pairs,
        }
    }
}

/// The paper's verification (`verify --json`, eq. 15, Table II): the AX=XB result (the
/// traditional one) next to the static result, their difference, and the AX=XB workflow's
/// checks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct VerificationOut {
    /// The AX=XB method of the traditional result.
    pub method: String,
    /// The length unit of every length in the document.
    pub units: LengthUnit,
    /// `flange_from_camera` by AX=XB.
    pub traditional: TransformOut,
    /// `flange_from_camera` by the static method (as read).
    #[serde(rename = "static")]
    pub static_: TransformOut,
    /// Static − traditional (Table II).
    pub static_minus_traditional: DifferenceOut,
    /// The residual of each pair against Y.
    pub residuals: ResidualsOut,
    /// The checks on all pairs.
    pub checks: MotionChecksOut,
    /// The traditional result passed the consistency test.
    pub consistent: bool,
    /// The χ² test of the residuals.
    pub consistency_test: ConsistencyTestOut,
    /// The pairs rejected as outliers, with their residuals against the result.
    pub rejected: Vec<RejectedOut>,
}

/// `b − a` of two estimates of one transform.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DifferenceOut {
    /// The angle of the rotation between them, degrees.
    pub rotation_deg: f64,
    /// `log(R_aᵀ R_b)` (rad).
    pub relative_rotvec: [f64; 3],
    /// `t_b − t_a`, in `units`.
    pub translation_diff: [f64; 3],
    /// `|t_b − t_a|`, in `units`.
    pub translation_norm: f64,
}

impl VerificationOut {
    /// The document of a verification (`static_x` as read, mm inside), lengths in `unit`.
    pub fn new(
        v: &crate::motion::calibrate::Verification,
        method: crate::motion::AxxbMethod,
        static_x: &crate::geometry::Se3,
        unit: LengthUnit,
    ) -> Result<Self> {
        let (cal, c) = (&v.calibration, &v.comparison);
        let k = 1.0 / unit.in_mm();
        let td = c.translation_diff * k;
        Ok(Self {
            method: method.name().to_string(),
            units: unit,
            traditional: TransformOut::new("flange", "camera", &cal.solution.x, unit)?,
            static_: TransformOut::new("flange", "camera", static_x, unit)?,
            static_minus_traditional: DifferenceOut {
                rotation_deg: c.rotation_deg,
                relative_rotvec: c.relative_rotvec.into(),
                translation_diff: td.into(),
                translation_norm: c.translation_norm * k,
            },
            residuals: ResidualsOut::new(&cal.solution.consistency, unit),
            checks: MotionChecksOut::new(&cal.report, unit),
            consistent: cal.consistent(),
            consistency_test: ConsistencyTestOut::new(&cal.test, unit),
            rejected: rejected_out(&cal.rejected, unit),
        })
    }
}
