//! The output types every result is written with: one transform object and one covariance
//! object, the same keys in results.json, in every `--json` output and in the report's input.
//!
//! A transform (`a_from_b`) is written as
//! `{parent, child, units, matrix, rotvec, translation, quaternion_wxyz, covariance}`: the 4×4
//! row-major `matrix` (translation in `units`), the rotation vector (rad), the translation, the
//! unit quaternion `[w, x, y, z]` (w ≥ 0) and the covariance (`null` when none is known). Every
//! number is checked finite when the object is built: serde_json would write NaN as `null`.

use nalgebra::{Matrix3, Matrix4, Matrix6, Vector3};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::geometry::{Se3, quaternion, so3};
use crate::io::units::LengthUnit;
use crate::uncertainty::{Region95, frame_regions_95, frame_sigmas};

/// A rigid transform `parent_from_child` with its optional covariance (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct TransformOut {
    /// The frame the transform maps into (`a` of `a_from_b`).
    pub parent: String,
    /// The frame the transform maps from (`b` of `a_from_b`).
    pub child: String,
    /// The length unit of `matrix`, `translation` and the covariance's translation part.
    pub units: LengthUnit,
    /// The 4×4 homogeneous matrix, row-major.
    pub matrix: [[f64; 4]; 4],
    /// The rotation vector θ·axis (rad).
    pub rotvec: [f64; 3],
    /// The translation (`units`).
    pub translation: [f64; 3],
    /// The unit quaternion `[w, x, y, z]`, w ≥ 0.
    pub quaternion_wxyz: [f64; 4],
    /// Its covariance, `null` when none is known.
    pub covariance: Option<CovarianceOut>,
}

/// The convention of [`CovarianceOut::values`] for a length unit.
pub fn covariance_convention(unit: LengthUnit) -> String {
    format!("left perturbation T = exp(δ)·T̂, δ = (ω [rad], v [{unit}]), in the parent frame")
}

/// The comment of [`CovarianceOut::region_95`].
pub const REGION_95_COMMENT: &str = "95 % ellipsoids (χ²₃ = 7.81) of the rotation (deg) and of the translation, parent frame: semi-axes largest first, each with its unit direction";

/// The 6×6 covariance of a transform on the left perturbation `T = exp(δ)·T̂`,
/// `δ = (ω [rad], v [unit])` in the parent frame, with per-axis standard deviations and 95 %
/// regions of the rotation and of the translation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct CovarianceOut {
    /// How `values` is to be read.
    pub convention: String,
    /// The 6×6 matrix, row-major, `(ω, v)` order.
    pub values: [[f64; 6]; 6],
    /// 1σ of the rotation about the parent's x, y, z (deg).
    pub std_rotation_deg: [f64; 3],
    /// 1σ of the translation along the parent's x, y, z (`units` of the transform).
    pub std_translation: [f64; 3],
    /// The 95 % ellipsoids.
    pub region_95: Regions95Out,
}

/// The 95 % ellipsoids of a transform's rotation (deg) and translation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Regions95Out {
    /// What the two ellipsoids are.
    pub comment: String,
    /// Of the rotation error (deg).
    pub rotation_deg: EllipsoidOut,
    /// Of the translation error (`units` of the transform).
    pub translation: EllipsoidOut,
}

/// An ellipsoid: semi-axes largest first, each with its unit direction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct EllipsoidOut {
    /// Semi-axis lengths, largest first.
    pub semi_axes: [f64; 3],
    /// Unit directions, one per semi-axis.
    pub directions: [[f64; 3]; 3],
}

/// Fail with a degenerate-data error naming `what` if any value is not finite.
pub fn check_finite<'a>(what: &str, values: impl IntoIterator<Item = &'a f64>) -> Result<()> {
    if values.into_iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(Error::degenerate(
            what,
            "it has a non-finite value (NaN or ∞); nothing is written",
        ))
    }
}

fn v3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

impl EllipsoidOut {
    fn of(r: &Region95, scale: f64) -> Self {
        Self {
            semi_axes: v3(&(r.semi_axes * scale)),
            directions: [0, 1, 2].map(|k| v3(&r.directions.column(k).into_owned())),
        }
    }
}

impl CovarianceOut {
    /// The covariance `c` (translation part in mm) of `se3_mm`, written in `unit`; refuses a
    /// non-finite element, naming `what`.
    pub fn new(what: &str, c: &Matrix6<f64>, se3_mm: &Se3, unit: LengthUnit) -> Result<Self> {
        check_finite(what, c.iter())?;
        let s = 1.0 / unit.in_mm();
        let f = |i: usize| if i < 3 { 1.0 } else { s };
        let (rot, trans) = frame_sigmas(c, se3_mm);
        let (region_r, region_t) = frame_regions_95(c, se3_mm);
        let out = Self {
            convention: covariance_convention(unit),
            values: std::array::from_fn(|i| std::array::from_fn(|j| c[(i, j)] * f(i) * f(j))),
            std_rotation_deg: v3(&rot.map(f64::to_degrees)),
            std_translation: v3(&(trans * s)),
            region_95: Regions95Out {
                comment: REGION_95_COMMENT.to_string(),
                rotation_deg: EllipsoidOut::of(&region_r, 1f64.to_degrees()),
                translation: EllipsoidOut::of(&region_t, s),
            },
        };
        check_finite(what, out.numbers().iter())?;
        Ok(out)
    }

    fn numbers(&self) -> Vec<f64> {
        let r = &self.region_95;
        let mut n: Vec<f64> = self.values.iter().flatten().copied().collect();
        n.extend(self.std_rotation_deg.iter().chain(&self.std_translation));
        for e in [&r.rotation_deg, &r.translation] {
            n.extend(e.semi_axes.iter().chain(e.directions.iter().flatten()));
        }
        n
    }

    /// The 6×6 matrix with its translation part in millimetres (`unit` is the transform's).
    pub fn matrix_mm(&self, unit: LengthUnit) -> Matrix6<f64> {
        let f = |i: usize| if i < 3 { 1.0 } else { unit.in_mm() };
        Matrix6::from_fn(|i, j| self.values[i][j] * f(i) * f(j))
    }
}

impl TransformOut {
    /// `parent_from_child` (translation in mm), written in `unit`, without a covariance;
    /// refuses a non-finite element.
    pub fn new(parent: &str, child: &str, se3_mm: &Se3, unit: LengthUnit) -> Result<Self> {
        let what = format!("{parent}_from_{child}");
        let t = se3_mm.scale_translation(1.0 / unit.in_mm());
        let m = t.to_matrix();
        let rotvec = so3::log(&t.rotation);
        let q = quaternion::wxyz_from_rotation(&t.rotation);
        check_finite(&what, m.iter().chain(rotvec.iter()).chain(q.iter()))?;
        Ok(Self {
            parent: parent.to_string(),
            child: child.to_string(),
            units: unit,
            matrix: std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)])),
            rotvec: v3(&rotvec),
            translation: v3(&t.translation),
            quaternion_wxyz: q,
            covariance: None,
        })
    }

    /// As [`TransformOut::new`], with the covariance `c` (translation part in mm) if any.
    pub fn with_covariance(
        parent: &str,
        child: &str,
        se3_mm: &Se3,
        c: Option<&Matrix6<f64>>,
        unit: LengthUnit,
    ) -> Result<Self> {
        let mut t = Self::new(parent, child, se3_mm, unit)?;
        if let Some(c) = c {
            t.covariance = Some(CovarianceOut::new(
                &format!("the covariance of {parent}_from_{child}"),
                c,
                se3_mm,
                unit,
            )?);
        }
        Ok(t)
    }

    /// `parent_from_child` in millimetres (from `matrix`, as written).
    pub fn se3_mm(&self) -> Se3 {
        let m = Matrix4::from_fn(|r, c| self.matrix[r][c]);
        Se3::from_matrix_unchecked(&m).scale_translation(self.units.in_mm())
    }

    /// The covariance with its translation part in millimetres.
    pub fn covariance_mm(&self) -> Option<Matrix6<f64>> {
        self.covariance.as_ref().map(|c| c.matrix_mm(self.units))
    }

    /// The key set every transform object has, in order.
    pub const KEYS: [&'static str; 8] = [
        "parent",
        "child",
        "units",
        "matrix",
        "rotvec",
        "translation",
        "quaternion_wxyz",
        "covariance",
    ];
}

/// What `static` writes: the static chain's result (paper eq. 4) and the inputs it was read from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct StaticChainOut {
    /// The result.
    pub flange_from_camera: TransformOut,
    /// The board in the tracker (given, or `tracker_from_world · world_from_board`).
    pub tracker_from_board: TransformOut,
    /// Each input transform, in the order read.
    pub inputs: Vec<InputOut>,
}

/// One input transform as read from its file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct InputOut {
    /// Which input (`tracker_from_flange`, …).
    pub name: String,
    /// The file (and `#name`) as given.
    pub file: String,
    /// The file's length unit.
    pub units: LengthUnit,
    /// The rotation format it was written in.
    pub rotation_format: String,
    /// For a rotation matrix: how far it was from a rotation and how much it changed.
    pub rigidity: Option<RigidityOut>,
}

/// How far a rotation matrix was from a rotation (see [`crate::geometry::RigidityReport`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RigidityOut {
    /// `max |RᵀR − I|`.
    pub orthogonality_error: f64,
    /// `det R`.
    pub determinant: f64,
    /// The largest change of an element by the projection onto SO(3).
    pub correction: f64,
}

/// The serialization of `doc` as a JSON value, every number checked finite first (serde_json
/// would write NaN and ∞ as `null`): a degenerate-data error (exit 1) naming the first field that
/// is not finite.
pub fn checked_value<T: Serialize>(doc: &T) -> Result<serde_json::Value> {
    crate::io::finite::check_finite_document(doc)?;
    serde_json::to_value(doc).map_err(|e| Error::degenerate("the document", e.to_string()))
}

/// A 3-vector as a list.
pub fn list3(v: &Vector3<f64>) -> [f64; 3] {
    v3(v)
}

/// A 3×3 matrix as rows.
pub fn rows3(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> (Se3, Matrix6<f64>) {
        let t = Se3::from_rotvec_translation(&Vector3::new(0.1, -0.2, 0.3), &Vector3::new(10.0, 20.0, -30.0));
        let mut c = Matrix6::from_diagonal(&nalgebra::Vector6::new(1e-6, 2e-6, 3e-6, 0.01, 0.02, 0.03));
        c[(0, 4)] = 1e-5;
        c[(4, 0)] = 1e-5;
        (t, c)
    }

    #[test]
    fn round_trips_through_json_in_both_units() {
        let (t, c) = sample();
        for unit in [LengthUnit::Millimetre, LengthUnit::Metre] {
            let out = TransformOut::with_covariance("flange", "camera", &t, Some(&c), unit).unwrap();
            let text = serde_json::to_string(&out).unwrap();
            let back: TransformOut = serde_json::from_str(&text).unwrap();
            assert_eq!(back, out);
            assert!((back.se3_mm().translation - t.translation).norm() < 1e-9);
            assert!((back.covariance_mm().unwrap() - c).norm() < 1e-15);
            let v: serde_json::Value = serde_json::from_str(&text).unwrap();
            let keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
            assert_eq!(keys, TransformOut::KEYS);
        }
    }

    #[test]
    fn refuses_non_finite_values_naming_the_result() {
        let (t, mut c) = sample();
        c[(2, 2)] = f64::NAN;
        let e = TransformOut::with_covariance("flange", "camera", &t, Some(&c), LengthUnit::Millimetre).unwrap_err();
        assert!(e.to_string().contains("flange_from_camera"), "{e}");
        let mut bad = t;
        bad.translation.x = f64::INFINITY;
        assert!(TransformOut::new("a", "b", &bad, LengthUnit::Millimetre).is_err());
    }
}
