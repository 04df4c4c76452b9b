//! The results of the motion-based solvers: [`HandEyeSolution`] (AX=XB), [`AxybSolution`]
//! (AX=YB), the station noise the nonlinear refinement estimates, and how far the results of
//! several methods are apart.

use crate::geometry::{Se3, so3};
use crate::motion::pairs::Consistency;

/// A hand-eye result with its per-pair residuals.
#[derive(Debug, Clone, PartialEq)]
pub struct HandEyeSolution {
    /// The method that produced it.
    pub method: String,
    /// X (`flange_from_camera` or `base_from_camera`), mm.
    pub x: Se3,
    /// Y and the residual of every station against it.
    pub consistency: Consistency,
    /// Covariance of X on the left perturbation `exp(δ)·X`, `δ = (ω, v)` (rad², mm²), where the
    /// method gives one (`nonlinear`, `reprojection`).
    pub covariance: Option<nalgebra::Matrix6<f64>>,
    /// The station noise the refinement estimated (`nonlinear`).
    pub noise: Option<StationNoise>,
}

/// An AX=YB result: X, Y, and the per-station residuals against that Y.
#[derive(Debug, Clone, PartialEq)]
pub struct AxybSolution {
    /// The method.
    pub method: String,
    /// X, mm.
    pub x: Se3,
    /// Y (its translation in mm) with the residual of every station against it.
    pub consistency: Consistency,
    /// Covariance of X on the left perturbation `exp(δ)·X` (rad², mm²), for `nonlinear`.
    pub covariance: Option<nalgebra::Matrix6<f64>>,
    /// The station noise the refinement estimated (`nonlinear`).
    pub noise: Option<StationNoise>,
}

/// The estimated noise of the stations (1σ per axis), the result of the variance estimation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StationNoise {
    /// Rotation of the target's pose about the target origin, rad.
    pub target_rotation: f64,
    /// Rotation of the robot's flange pose about the flange, rad.
    pub flange_rotation: f64,
    /// Isotropic position noise, mm.
    pub translation: f64,
    /// Position noise along the camera's optical axis (camera z), on top of the isotropic one, mm.
    pub depth: f64,
    /// Factor on the given board-pose standard deviations (`None`: the pairs carry no
    /// covariance, or not all of them do).
    pub pose_covariance_scale: Option<f64>,
    /// Residual degrees of freedom `6n − 12`.
    pub dof: usize,
    /// `Σ e_iᵀ Σ_i⁻¹ e_i` at the solution (about `dof` when the model fits).
    pub chi2: f64,
    /// With both the robot's and the camera's errors stated: whether the residuals are
    /// consistent with them.
    pub stated: Option<StatedErrors>,
    /// With the robot's errors stated and the camera's not: X and Y of the weighted solve that
    /// takes the pairs as independent, before the correlated one. Its residuals are the ones
    /// the consistency test uses ([`crate::motion::consistency`]).
    pub independent: Option<(Se3, Se3)>,
}

impl StationNoise {
    /// The variances in the order of the noise model's components (target rotation, flange
    /// rotation, translation, depth, then the pose-covariance factor where there is one).
    pub fn variances(&self) -> Vec<f64> {
        let mut v = vec![
            self.target_rotation.powi(2),
            self.flange_rotation.powi(2),
            self.translation.powi(2),
            self.depth.powi(2),
        ];
        v.extend(self.pose_covariance_scale.map(|s| s * s));
        v
    }
}

/// The test of the stated robot and camera errors against the station residuals: `χ² = rᵀΠr`
/// (`Π` the residual projector of the generalized least squares with the stated covariance),
/// `dof = 6n − 12`, explained when `χ²` is within the 99 % quantile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StatedErrors {
    /// `rᵀΠr`.
    pub chi2: f64,
    /// `6n − 12`.
    pub dof: usize,
    /// `χ² ≤ χ²_0.99(dof)`: the covariance is the stated model's; otherwise the variances of
    /// the unexplained part were estimated on top of it.
    pub explained: bool,
}

/// The largest difference between the solutions of several methods: `(rotation_deg,
/// translation_mm, method_a, method_b)` for the pair of methods farthest apart in rotation, and
/// the one farthest apart in translation.
pub fn largest_disagreement(solutions: &[(String, Se3)]) -> Option<Disagreement> {
    let mut best: Option<Disagreement> = None;
    for (i, (na, a)) in solutions.iter().enumerate() {
        for (nb, b) in &solutions[i + 1..] {
            let rot = so3::angle_between(&a.rotation, &b.rotation).to_degrees();
            let tr = (a.translation - b.translation).norm();
            let d = best.get_or_insert_with(|| Disagreement {
                rotation_deg: rot,
                rotation_between: (na.clone(), nb.clone()),
                translation: tr,
                translation_between: (na.clone(), nb.clone()),
            });
            if rot > d.rotation_deg {
                d.rotation_deg = rot;
                d.rotation_between = (na.clone(), nb.clone());
            }
            if tr > d.translation {
                d.translation = tr;
                d.translation_between = (na.clone(), nb.clone());
            }
        }
    }
    best
}

/// How far apart the results of different methods are.
#[derive(Debug, Clone, PartialEq)]
pub struct Disagreement {
    /// Largest rotation between two methods' results, degrees.
    pub rotation_deg: f64,
    /// The two methods.
    pub rotation_between: (String, String),
    /// Largest translation distance, mm.
    pub translation: f64,
    /// The two methods.
    pub translation_between: (String, String),
}

/// An estimated quantity with its standard deviation (1σ, same unit), e.g. the scale of the
/// camera's translations or a clock offset.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ValueStd {
    /// The estimate.
    pub value: f64,
    /// Its standard deviation.
    pub std: f64,
}
