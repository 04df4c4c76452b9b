//! Pose pairs: what the AX=XB and AX=YB solvers work on.
//!
//! A **station** is one robot pose with the camera's view of the target at that pose: the pair
//! (`base_from_flange_i`, `camera_from_target_i`), keyed by its id. Two setups:
//!
//! * **eye-in-hand** (camera on the flange, target fixed): `X = flange_from_camera`, and
//!   `base_from_flange_i · X · camera_from_target_i = base_from_target` is the same for every i;
//! * **eye-to-hand** (camera fixed, target on the flange): `X = base_from_camera`, and
//!   `flange_from_base_i · X · camera_from_target_i = flange_from_target` is the same for every i.
//!
//! Both are `Â_i · X · C_i = Y` with `Â_i` the robot side ([`PoseSet::robot_side`]) and
//! `C_i = camera_from_target_i`. A **motion** between stations i and j is
//! `A = Â_i⁻¹·Â_j`, `B = C_i·C_j⁻¹`, and then `A·X = X·B` (AX=XB); the AX=YB form is
//! `Â_i·X = Y·C_i⁻¹`. Every pair of stations gives a motion, not only consecutive ones, up to
//! [`ALL_MOTIONS_UP_TO`] stations; a longer log uses a bounded set of them ([`PoseSet::motions`]).

use std::fmt;
use std::str::FromStr;

use crate::error::{Error, InputError};
use crate::geometry::average::Deviation;
use crate::geometry::{Mean, MeanMethod, Se3, mean, so3};
use crate::io::LengthUnit;
use crate::io::transform_file::MAX_LENGTH_MM;
use crate::uncertainty::PoseErrors;
use nalgebra::Matrix6;

/// Where the camera is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Setup {
    /// Camera on the flange, target fixed in the cell: solves `flange_from_camera`.
    EyeInHand,
    /// Camera fixed in the cell, target on the flange: solves `base_from_camera`.
    EyeToHand,
}

impl Setup {
    /// The name used in files: `eye_in_hand` or `eye_to_hand`.
    pub fn name(self) -> &'static str {
        match self {
            Setup::EyeInHand => "eye_in_hand",
            Setup::EyeToHand => "eye_to_hand",
        }
    }

    /// The frames `(parent, child)` of the hand-eye transform X.
    pub fn x_frames(self) -> (&'static str, &'static str) {
        match self {
            Setup::EyeInHand => ("flange", "camera"),
            Setup::EyeToHand => ("base", "camera"),
        }
    }

    /// The frames `(parent, child)` of the constant transform Y (the target's pose).
    pub fn y_frames(self) -> (&'static str, &'static str) {
        match self {
            Setup::EyeInHand => ("base", "target"),
            Setup::EyeToHand => ("flange", "target"),
        }
    }

    /// `parent_from_child` name of X.
    pub fn x_name(self) -> String {
        let (p, c) = self.x_frames();
        format!("{p}_from_{c}")
    }

    /// `parent_from_child` name of Y.
    pub fn y_name(self) -> String {
        let (p, c) = self.y_frames();
        format!("{p}_from_{c}")
    }

    /// The frame in which the robot motions `A` rotate (for messages about unobservable axes).
    pub fn motion_frame(self) -> &'static str {
        match self {
            Setup::EyeInHand => "flange",
            Setup::EyeToHand => "base",
        }
    }
}

impl fmt::Display for Setup {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Setup {
    type Err = InputError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().replace('-', "_").as_str() {
            "eye_in_hand" | "eyeinhand" | "moving_camera" => Ok(Setup::EyeInHand),
            "eye_to_hand" | "eyetohand" | "eye_on_base" | "stationary_camera" => Ok(Setup::EyeToHand),
            _ => Err(InputError::new(format!("unknown setup `{s}`")).help(
                "write `eye_in_hand` (camera on the flange, target fixed) or `eye_to_hand` (camera fixed, target on the flange)",
            )),
        }
    }
}

/// One station: a robot pose and the camera's view of the target there. Lengths in mm.
#[derive(Debug, Clone, PartialEq)]
pub struct PosePair {
    /// The pair's id (image name, pose number): results and checks name pairs by it.
    pub id: String,
    /// The flange pose in the robot base (forward kinematics, or the controller's pose).
    pub base_from_flange: Se3,
    /// The target pose in the camera (board pose from PnP, marker pose).
    pub camera_from_target: Se3,
    /// Covariance of `camera_from_target` where it is known (a board pose from detection, or
    /// given in the pairs file): 6×6 on the left perturbation `C = exp(δ)·Ĉ`, `δ = (ω, v)` in the
    /// camera frame, rad² and mm². `nonlinear` weighs the station with it
    /// ([`crate::motion::nonlinear`]).
    pub camera_covariance: Option<Matrix6<f64>>,
}

impl PosePair {
    /// A pair without a covariance.
    pub fn new(id: impl Into<String>, base_from_flange: Se3, camera_from_target: Se3) -> Self {
        Self {
            id: id.into(),
            base_from_flange,
            camera_from_target,
            camera_covariance: None,
        }
    }
}

/// A set of stations with their setup and the unit results are reported in.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseSet {
    /// Eye-in-hand or eye-to-hand.
    pub setup: Setup,
    /// The unit the input was written in (results are reported in it). Inside, lengths are mm.
    pub unit: LengthUnit,
    /// The stations, keyed by id.
    pub pairs: Vec<PosePair>,
    /// The robot's flange pose errors, correlated across stations, when a kinematic model and
    /// its accuracy are known (one entry per pair, in the order of [`PoseSet::pairs`]): the
    /// `nonlinear` solution's covariance then includes them ([`crate::motion::nonlinear`]).
    pub robot_errors: Option<PoseErrors>,
    /// The camera's pose errors (`camera_from_target_i`, left, camera frame), correlated across
    /// stations through the intrinsics they share, when the board poses' covariances and the
    /// intrinsics' covariance are known (one entry per pair, in order): with
    /// [`PoseSet::robot_errors`] the `nonlinear` covariance is then the stated model's.
    pub camera_errors: Option<PoseErrors>,
}

/// The relative motion between stations `i` and `j`: `A·X = X·B`. Made by [`Motion::new`],
/// which computes the two rotation angles once; a rotation of `a` or `b` changed afterwards
/// leaves [`Motion::angle_a`]/[`Motion::angle_b`] stale (make a new motion instead).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    /// Index of the first station in [`PoseSet::pairs`].
    pub i: usize,
    /// Index of the second station.
    pub j: usize,
    /// Robot motion `Â_i⁻¹·Â_j` (in the flange frame for eye-in-hand, the base frame for eye-to-hand).
    pub a: Se3,
    /// Camera motion `C_i·C_j⁻¹` (in the camera frame).
    pub b: Se3,
    /// `|log R_A|` and `|log R_B|`, rad, computed once: the checks and every closed form read them.
    angles: (f64, f64),
}

impl Motion {
    /// The motion of stations `i` and `j` with robot motion `a` and camera motion `b`.
    pub fn new(i: usize, j: usize, a: Se3, b: Se3) -> Self {
        let angles = (so3::angle(&a.rotation), so3::angle(&b.rotation));
        Self { i, j, a, b, angles }
    }

    /// The same motion with both translations multiplied by `f` (the rotations, and so the
    /// angles, unchanged).
    pub fn with_translations_scaled(&self, f: f64) -> Self {
        Self {
            a: self.a.scale_translation(f),
            b: self.b.scale_translation(f),
            ..*self
        }
    }

    /// Rotation angle of the robot motion, rad.
    pub fn angle_a(&self) -> f64 {
        self.angles.0
    }

    /// Rotation angle of the camera motion, rad.
    pub fn angle_b(&self) -> f64 {
        self.angles.1
    }
}

impl PoseSet {
    /// A set, refusing duplicate or empty ids and non-finite values.
    pub fn new(setup: Setup, unit: LengthUnit, pairs: Vec<PosePair>) -> Result<Self, InputError> {
        if pairs.len() > MAX_PAIRS {
            return Err(
                InputError::new(format!("{} pose pairs given; the limit is {MAX_PAIRS}", pairs.len()))
                    .help("use a subset of the log (every k-th pose): a few hundred well-spread stations determine X"),
            );
        }
        let mut seen = std::collections::HashSet::with_capacity(pairs.len());
        for (k, p) in pairs.iter().enumerate() {
            if p.id.trim().is_empty() {
                return Err(InputError::new("a pair has an empty id")
                    .item(format!("pairs[{k}]"))
                    .help("give every pair a unique id (image name, pose number)"));
            }
            if !seen.insert(p.id.as_str()) {
                return Err(InputError::new(format!("the id `{}` is used twice", p.id))
                    .item(format!("pairs[{k}]"))
                    .help("pairs are matched by id: give each pair a unique id"));
            }
            let finite = |t: &Se3| t.to_matrix().iter().all(|v| v.is_finite());
            if !finite(&p.base_from_flange) || !finite(&p.camera_from_target) {
                return Err(
                    InputError::new("a transform has a non-finite element").item(format!("pairs[{k}] ({})", p.id))
                );
            }
            for (name, t) in [
                ("base_from_flange", &p.base_from_flange),
                ("camera_from_target", &p.camera_from_target),
            ] {
                if t.translation.amax() > MAX_LENGTH_MM {
                    return Err(InputError::new(format!(
                        "the {name} translation ({:.3e} mm) is beyond the limit of ±{MAX_LENGTH_MM:e} mm",
                        t.translation.amax()
                    ))
                    .item(format!("pairs[{k}] ({})", p.id))
                    .help("check the file's units and columns"));
                }
            }
            if let Some(c) = &p.camera_covariance {
                let symmetric = (c - c.transpose()).abs().max() <= 1e-9 * c.abs().max();
                let positive = c.iter().all(|v| v.is_finite()) && symmetric && c.cholesky().is_some();
                if !positive {
                    return Err(InputError::new(
                        "the camera_from_target covariance is not a finite symmetric positive-definite 6×6 matrix",
                    )
                    .item(format!("pairs[{k}] ({})", p.id)));
                }
            }
        }
        Ok(Self {
            setup,
            unit,
            pairs,
            robot_errors: None,
            camera_errors: None,
        })
    }

    /// The same set with the robot's pose errors (one entry per pair, in order); refused when
    /// the count differs.
    pub fn with_robot_errors(mut self, errors: PoseErrors) -> Result<Self, InputError> {
        self.check_count(&errors, "robot")?;
        self.robot_errors = Some(errors);
        Ok(self)
    }

    /// The same set with the camera's pose errors (one entry per pair, in order); refused when
    /// the count differs.
    pub fn with_camera_errors(mut self, errors: PoseErrors) -> Result<Self, InputError> {
        self.check_count(&errors, "camera")?;
        self.camera_errors = Some(errors);
        Ok(self)
    }

    fn check_count(&self, errors: &PoseErrors, side: &str) -> Result<(), InputError> {
        if errors.stations.len() != self.pairs.len() {
            return Err(InputError::new(format!(
                "{} {side} pose errors for {} pairs",
                errors.stations.len(),
                self.pairs.len()
            )));
        }
        Ok(())
    }

    /// The robot side `Â_i` of `Â_i·X·C_i = Y`: `base_from_flange_i` (eye-in-hand) or
    /// `flange_from_base_i` (eye-to-hand).
    pub fn robot_side(&self, i: usize) -> Se3 {
        match self.setup {
            Setup::EyeInHand => self.pairs[i].base_from_flange,
            Setup::EyeToHand => self.pairs[i].base_from_flange.inverse(),
        }
    }

    /// `C_i = camera_from_target_i`.
    pub fn camera_side(&self, i: usize) -> Se3 {
        self.pairs[i].camera_from_target
    }

    /// The stations with the given indices only (ids kept).
    pub fn subset(&self, indices: &[usize]) -> PoseSet {
        PoseSet {
            setup: self.setup,
            unit: self.unit,
            pairs: indices.iter().map(|&i| self.pairs[i].clone()).collect(),
            robot_errors: self.robot_errors.as_ref().map(|e| e.subset(indices)),
            camera_errors: self.camera_errors.as_ref().map(|e| e.subset(indices)),
        }
    }

    /// The motions the solvers and checks use: between every pair of stations `i < j` up to
    /// [`ALL_MOTIONS_UP_TO`] stations; beyond, each station `i` with the stations `i + s` for
    /// the strides of [`motion_strides`] (fewer than [`MOTION_BUDGET`] motions up to 10 000
    /// stations, 1.5× it at [`MAX_PAIRS`]; linear in the number of stations, every station in
    /// motions of short and long spans).
    pub fn motions(&self) -> Vec<Motion> {
        let n = self.pairs.len();
        let robot: Vec<Se3> = (0..n).map(|i| self.robot_side(i)).collect();
        let camera: Vec<Se3> = (0..n).map(|i| self.camera_side(i)).collect();
        let strides = motion_strides(n);
        let mut out = Vec::with_capacity(n * strides.len());
        for i in 0..n {
            for j in strides.iter().map(|s| i + s).take_while(|&j| j < n) {
                out.push(Motion::new(
                    i,
                    j,
                    robot[i].inverse() * robot[j],
                    camera[i] * camera[j].inverse(),
                ));
            }
        }
        out
    }

    /// The constant `Y = Â_i·X·C_i` implied by each station for a given X.
    pub fn implied_y(&self, x: &Se3) -> Vec<Se3> {
        (0..self.pairs.len())
            .map(|i| self.robot_side(i) * *x * self.camera_side(i))
            .collect()
    }

    /// Y for a given X as the chordal mean of [`PoseSet::implied_y`], with each station's
    /// deviation from it (the chain-consistency residual, keyed by pair).
    pub fn consistency(&self, x: &Se3) -> Result<Consistency, Error> {
        let m = self.implied_y_mean(x)?;
        Ok(Consistency::from_deviations(self, m.mean, &m.deviations))
    }

    /// The chordal mean of [`PoseSet::implied_y`] with each station's deviation from it (what
    /// [`PoseSet::consistency`] reports, without the ids).
    pub fn implied_y_mean(&self, x: &Se3) -> Result<Mean, Error> {
        mean(&self.implied_y(x), MeanMethod::Chordal)
    }

    /// The deviation of each station's implied Y from a given Y.
    pub fn consistency_with(&self, x: &Se3, y: &Se3) -> Consistency {
        let deviations: Vec<Deviation> = self.implied_y(x).iter().map(|yi| Deviation::between(y, yi)).collect();
        Consistency::from_deviations(self, *y, &deviations)
    }
}

/// Per-station residuals of a solution: how far `Â_i·X·C_i` is from Y.
#[derive(Debug, Clone, PartialEq)]
pub struct Consistency {
    /// The constant transform Y (the target's pose in the base or in the flange).
    pub y: Se3,
    /// One residual per station, in the order of [`PoseSet::pairs`].
    pub pairs: Vec<PairResidual>,
    /// Root mean square of the rotation residuals, degrees.
    pub rms_rotation_deg: f64,
    /// Root mean square of the translation residuals, mm.
    pub rms_translation: f64,
}

/// The residual of one station.
#[derive(Debug, Clone, PartialEq)]
pub struct PairResidual {
    /// The pair's id.
    pub id: String,
    /// Angle between `Â_i·X·C_i` and Y, degrees.
    pub rotation_deg: f64,
    /// Distance between their translations, mm.
    pub translation: f64,
}

impl Consistency {
    /// From each station's deviation from `y`, in the set's order.
    fn from_deviations(set: &PoseSet, y: Se3, deviations: &[Deviation]) -> Self {
        let pairs: Vec<PairResidual> = deviations
            .iter()
            .zip(&set.pairs)
            .map(|(d, p)| PairResidual {
                id: p.id.clone(),
                rotation_deg: d.rotation_deg,
                translation: d.translation,
            })
            .collect();
        let n = pairs.len().max(1) as f64;
        let rms_rotation_deg = (pairs.iter().map(|p| p.rotation_deg.powi(2)).sum::<f64>() / n).sqrt();
        let rms_translation = (pairs.iter().map(|p| p.translation.powi(2)).sum::<f64>() / n).sqrt();
        Self {
            y,
            pairs,
            rms_rotation_deg,
            rms_translation,
        }
    }
}

/// The most pose pairs a set may hold (the readers refuse more, exit 2).
pub const MAX_PAIRS: usize = 20_000;

/// Up to this many stations every pair of stations is a motion (19,900 motions at 200).
pub const ALL_MOTIONS_UP_TO: usize = 200;

/// The number of motions a larger set stays near (see [`PoseSet::motions`]).
pub const MOTION_BUDGET: usize = 20_000;

/// The strides `s` of the motions `(i, i + s)`, increasing: `1..n` (every pair) up to
/// [`ALL_MOTIONS_UP_TO`] stations; beyond, `k = max(2, MOTION_BUDGET / n)` strides from 1 to about
/// `n / 2`, spaced quadratically (more short spans, which a drifting log pairs best, and some
/// long ones, which carry the large rotations).
pub fn motion_strides(n: usize) -> Vec<usize> {
    if n <= ALL_MOTIONS_UP_TO {
        return (1..n.max(1)).collect();
    }
    let k = (MOTION_BUDGET / n).max(2);
    let longest = (n / 2) as f64;
    let mut strides: Vec<usize> = (0..k)
        .map(|m| 1 + ((m as f64 / (k - 1) as f64).powi(2) * (longest - 1.0)).round() as usize)
        .collect();
    strides.dedup();
    strides
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn t(w: [f64; 3], p: [f64; 3]) -> Se3 {
        Se3::from_rotvec_translation(&Vector3::from(w), &Vector3::from(p))
    }

    #[test]
    fn motions_satisfy_ax_eq_xb_in_both_setups() {
        let x = t([0.1, -0.4, 1.2], [50.0, -30.0, 80.0]);
        let y = t([2.0, 0.3, -0.2], [600.0, 100.0, -50.0]);
        for setup in [Setup::EyeInHand, Setup::EyeToHand] {
            let pairs: Vec<PosePair> = (0..4)
                .map(|k| {
                    let f = k as f64;
                    let robot = t([0.3 * f, -0.2 * f, 0.5], [400.0 + 10.0 * f, 20.0 * f, 300.0]);
                    // Â X C = Y  →  C = X⁻¹ Â⁻¹ Y
                    let base_from_flange = match setup {
                        Setup::EyeInHand => robot,
                        Setup::EyeToHand => robot.inverse(),
                    };
                    PosePair {
                        id: format!("p{k}"),
                        base_from_flange,
                        camera_from_target: x.inverse() * robot.inverse() * y,
                        camera_covariance: None,
                    }
                })
                .collect();
            let set = PoseSet::new(setup, LengthUnit::Millimetre, pairs).unwrap();
            let motions = set.motions();
            assert_eq!(motions.len(), 6);
            for m in &motions {
                let lhs = (m.a * x).to_matrix();
                let rhs = (x * m.b).to_matrix();
                assert!((lhs - rhs).abs().max() < 1e-9, "{setup}");
            }
            let c = set.consistency(&x).unwrap();
            assert!(c.rms_translation < 1e-9 && c.rms_rotation_deg < 1e-9);
            assert!((c.y.translation - y.translation).norm() < 1e-9);
        }
    }

    #[test]
    fn duplicate_ids_are_refused() {
        let p = PosePair {
            id: "a".into(),
            base_from_flange: Se3::identity(),
            camera_from_target: Se3::identity(),
            camera_covariance: None,
        };
        let e = PoseSet::new(Setup::EyeInHand, LengthUnit::Millimetre, vec![p.clone(), p]).unwrap_err();
        assert!(e.message.contains("used twice"), "{e}");
        assert_eq!("eye-to-hand".parse::<Setup>().unwrap(), Setup::EyeToHand);
        assert!("eye_on_flange".parse::<Setup>().is_err());
    }
}
