//! What `fit`, `frame block|flange|board` and `register` write: fitted shapes with their
//! residuals, and frames from probe points as the transform object ([`TransformOut`]) with what
//! was measured beside it. Lengths are in the output's `units`; directions are unit vectors.

use std::fmt;

use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use schemars::JsonSchema;
use serde::de::{self, IgnoredAny, MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::io::output::{TransformOut, list3};
use crate::io::units::LengthUnit;
use crate::measure::fit::{Fit, ParameterCovariance, is_length_parameter};
use crate::measure::points::PointSet;

/// Whether σ was given or estimated from the residuals.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum SigmaSource {
    /// Given by the user.
    Given,
    /// Estimated from the residuals.
    Estimated,
}

impl SigmaSource {
    /// `Given` if `given`.
    pub fn of(given: bool) -> Self {
        if given { Self::Given } else { Self::Estimated }
    }

    /// `given` or `estimated`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Given => "given",
            Self::Estimated => "estimated",
        }
    }
}

/// The covariance of a shape's parameters (not of a transform, hence `values`, not the
/// covariance object): lengths in the output's unit, unit-vector components unitless.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ParameterCovarianceOut {
    /// Parameter names, in the order of the rows (`normal_x`, …, `radius`).
    pub parameters: Vec<String>,
    /// The covariance, row-major.
    pub values: Vec<Vec<f64>>,
    /// The residual standard deviation used (the output's unit).
    pub sigma: f64,
    /// Whether `sigma` was given or estimated.
    pub sigma_source: SigmaSource,
    /// Degrees of freedom (residuals minus free parameters).
    pub dof: usize,
}

impl ParameterCovarianceOut {
    /// `c` (lengths in mm) with its lengths in `unit`.
    pub fn new(c: &ParameterCovariance, unit: LengthUnit) -> Self {
        let c = c.in_unit(unit.in_mm(), is_length_parameter);
        Self {
            parameters: c.parameters.iter().map(|p| p.to_string()).collect(),
            values: (0..c.matrix.nrows())
                .map(|i| (0..c.matrix.ncols()).map(|j| c.matrix[(i, j)]).collect())
                .collect(),
            sigma: c.sigma,
            sigma_source: SigmaSource::of(c.sigma_given),
            dof: c.dof,
        }
    }

    fn index(&self, name: &str) -> Option<usize> {
        self.parameters.iter().position(|p| p == name)
    }

    /// Standard deviation of a named parameter (its unit).
    pub fn std_dev(&self, name: &str) -> Option<f64> {
        let i = self.index(name)?;
        Some(self.values[i][i].max(0.0).sqrt())
    }

    /// The 3×3 block of three consecutive parameters starting at `first` (e.g. `center_x`).
    pub fn block3(&self, first: &str) -> Option<Matrix3<f64>> {
        let i = self.index(first)?;
        (i + 3 <= self.values.len()).then(|| Matrix3::from_fn(|r, c| self.values[i + r][i + c]))
    }

    /// √ of the largest eigenvalue of [`Self::block3`]: the worst 1σ of a point, or the worst
    /// tilt (rad) of a unit vector.
    pub fn worst_std_dev(&self, first: &str) -> Option<f64> {
        let b = self.block3(first)?;
        Some(SymmetricEigen::new(b).eigenvalues.max().max(0.0).sqrt())
    }
}

/// A point rejected as an outlier.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RejectedPointOut {
    /// Its index in the file's points (0-based).
    pub index: usize,
    /// Its line in the file (1-based).
    pub line: usize,
    /// Its id, if the file has ids.
    pub id: Option<String>,
    /// Its signed residual.
    pub residual: f64,
}

/// What every fit reports besides its parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FitReportOut {
    /// Number of points given.
    pub points: usize,
    /// Number of points used (not rejected).
    pub used: usize,
    /// RMS of the residuals of the points used.
    pub rms: f64,
    /// Largest absolute residual of the points used.
    pub max_residual: f64,
    /// Covariance of the shape's parameters, `null` when there is no redundancy and no σ.
    pub parameter_covariance: Option<ParameterCovarianceOut>,
    /// Every point's signed residual, in file order (rejected points too).
    pub residuals: Vec<f64>,
    /// The points rejected as outliers.
    pub rejected: Vec<RejectedPointOut>,
}

impl FitReportOut {
    /// The report of `f`, fitted to the points of `set`, lengths in `unit`.
    pub fn new<S>(f: &Fit<S>, set: &PointSet, unit: LengthUnit) -> Self {
        let s = 1.0 / unit.in_mm();
        let rejected = f
            .rejected()
            .into_iter()
            .map(|i| RejectedPointOut {
                index: i,
                line: set.points[i].line,
                id: set.points[i].id.clone(),
                residual: f.residuals[i] * s,
            })
            .collect();
        Self {
            points: set.len(),
            used: f.num_used(),
            rms: f.rms * s,
            max_residual: f.max_residual * s,
            parameter_covariance: f.covariance.as_ref().map(|c| ParameterCovarianceOut::new(c, unit)),
            residuals: f.residuals.iter().map(|r| r * s).collect(),
            rejected,
        }
    }

    /// Whether the point at `index` was used.
    pub fn is_used(&self, index: usize) -> bool {
        !self.rejected.iter().any(|r| r.index == index)
    }
}

/// A fitted shape's parameters, tagged by `shape`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "shape", rename_all = "lowercase")]
pub enum ShapeOut {
    /// A plane: `point` (the centroid) and unit `normal`.
    Plane { point: [f64; 3], normal: [f64; 3] },
    /// A line: `point` (the centroid) and unit `direction`.
    Line { point: [f64; 3], direction: [f64; 3] },
    /// A sphere.
    Sphere { center: [f64; 3], radius: f64 },
    /// A circle in 3-D: its plane's RMS distance and the arc its points cover.
    Circle {
        center: [f64; 3],
        normal: [f64; 3],
        radius: f64,
        plane_rms: f64,
        arc_deg: f64,
    },
    /// A cylinder and the arc its points cover around the axis.
    Cylinder {
        axis_point: [f64; 3],
        axis_direction: [f64; 3],
        radius: f64,
        arc_deg: f64,
    },
    /// A cone: `axis_direction` towards the opening, `distance` from the axis point to the
    /// surface, `radius` at the axis point, the full apex angle and the apex.
    Cone {
        axis_point: [f64; 3],
        axis_direction: [f64; 3],
        distance: f64,
        radius: f64,
        apex_angle_deg: f64,
        apex: [f64; 3],
        arc_deg: f64,
    },
}

/// What `fit` writes: the shape, the file and unit, and the fit's report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FitOut {
    /// The shape and its parameters.
    #[serde(flatten)]
    pub shape: ShapeOut,
    /// The point file (and `#label`) as given.
    pub file: String,
    /// The length unit of the results.
    pub units: LengthUnit,
    /// Residuals, rejection and covariance.
    #[serde(flatten)]
    pub report: FitReportOut,
}

/// A plane fitted to one face: `point`, `normal` and the fit's report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FaceOut {
    /// The point file as given.
    pub file: String,
    /// The centroid of the points used.
    pub point: [f64; 3],
    /// The outward unit normal.
    pub normal: [f64; 3],
    /// Residuals, rejection and covariance.
    #[serde(flatten)]
    pub report: FitReportOut,
}

/// The angles (deg) between the block's faces and the tertiary face against y.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BlockAnglesOut {
    pub primary_secondary: f64,
    pub primary_tertiary: f64,
    pub secondary_tertiary: f64,
    /// The largest |angle − 90°|.
    pub max_deviation_from_90: f64,
    /// The tertiary face's normal against the frame's y axis.
    pub tertiary_to_y: f64,
}

/// The three faces of the block.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BlockFacesOut {
    pub primary: FaceOut,
    pub secondary: FaceOut,
    pub tertiary: FaceOut,
}

/// What `frame block` measured beside tracker_from_world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct BlockOut {
    /// RMS of the residuals of all faces.
    pub rms: f64,
    /// Largest absolute residual of all faces.
    pub max_residual: f64,
    /// The angles between the faces.
    pub angles_deg: BlockAnglesOut,
    /// Each face's fit.
    pub faces: BlockFacesOut,
}

/// The flange circle: the cylinder points projected into the face plane.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct CircleFitOut {
    /// The point file as given.
    pub file: String,
    pub center: [f64; 3],
    pub normal: [f64; 3],
    pub radius: f64,
    /// The arc the points cover around the centre.
    pub arc_deg: f64,
    /// Residuals, rejection and covariance.
    #[serde(flatten)]
    pub report: FitReportOut,
}

/// The x-reference: one point, or the centre of a pin hole fitted as a circle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct XRefOut {
    /// The point file as given.
    pub file: String,
    /// The x-reference point.
    pub point: [f64; 3],
    /// Its distance from the flange axis.
    pub distance_from_axis: f64,
    /// For a pin hole: its radius.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hole_radius: Option<f64>,
    /// For a pin hole: its circle fit's report.
    #[serde(flatten)]
    pub hole: Option<FitReportOut>,
}

/// The 3-D cylinder fit of the flange, a check of the face's perpendicularity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(untagged)]
pub enum CylinderCheckOut {
    /// The cylinder was fitted.
    Fitted {
        axis_point: [f64; 3],
        axis_direction: [f64; 3],
        radius: f64,
        rms: f64,
        max_residual: f64,
        /// The axis against the face normal (deg).
        axis_to_normal_deg: Option<f64>,
        /// 1σ of the axis direction (deg), if known.
        axis_direction_std_deg: Option<f64>,
    },
    /// It could not be fitted (the frame does not need it).
    Failed { error: String },
}

/// What `frame flange` measured beside tracker_from_flange.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FlangeOut {
    /// RMS of the residuals of all fits.
    pub rms: f64,
    /// Largest absolute residual of all fits.
    pub max_residual: f64,
    /// The end face's plane.
    pub face: FaceOut,
    /// The circle of the cylinder points in the face plane.
    pub circle: CircleFitOut,
    /// The x-reference.
    pub x_ref: XRefOut,
    /// The 3-D cylinder check.
    pub cylinder: CylinderCheckOut,
}

/// How registered points were paired.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum MatchingOut {
    /// By their ids.
    Id,
    /// By the distances between them.
    Distance,
}

/// One registered pair's residual.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PairResidualOut {
    /// The reference point's id (`#n` for the n-th when it has none).
    pub reference: String,
    /// The line of the measured point.
    pub measured_line: usize,
    /// measured − transformed reference, in the parent frame.
    pub residual: [f64; 3],
    /// Its length.
    pub distance: f64,
}

/// What `frame board` and `register` measured beside the registered transform.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RegistrationOut {
    /// RMS of the distances.
    pub rms: f64,
    /// Largest distance.
    pub max_residual: f64,
    /// How the points were paired.
    pub matching: MatchingOut,
    /// The best-fitting scale between the two point sets (1 when their units agree).
    pub scale: f64,
    /// Every pair's residual.
    pub residuals: Vec<PairResidualOut>,
    /// The unit policy's warning when the scale is off 1 by more than 0.1 % (but not by more
    /// than 1 %, which is refused): [`crate::measure::check_scale`].
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}

/// A frame measured from probe points: the transform object under its name `parent_from_child`,
/// the unit, σ (when known) and what was measured beside it (`details`, flattened).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FrameOut<D> {
    /// The frame, written under the key `parent_from_child`.
    #[serde(flatten)]
    pub frame: NamedTransform,
    /// The length unit of the results.
    pub units: LengthUnit,
    /// The points' standard deviation (per coordinate) the covariance was computed with.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma: Option<f64>,
    /// Whether `sigma` was given or estimated.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma_source: Option<SigmaSource>,
    /// What was measured beside the frame.
    #[serde(flatten)]
    pub details: D,
}

/// A transform written under its name `parent_from_child` (one entry of a map).
#[derive(Debug, Clone, PartialEq)]
pub struct NamedTransform(pub TransformOut);

impl NamedTransform {
    /// `parent_from_child`.
    pub fn name(&self) -> String {
        format!("{}_from_{}", self.0.parent, self.0.child)
    }
}

impl Serialize for NamedTransform {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(1))?;
        map.serialize_entry(&self.name(), &self.0)?;
        map.end()
    }
}

/// Takes the one entry whose key has `_from_`, ignoring the others (the sibling fields).
struct NamedVisitor;

impl<'de> Visitor<'de> for NamedVisitor {
    type Value = NamedTransform;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("an object with one transform named parent_from_child")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<NamedTransform, A::Error> {
        let mut found: Option<(String, TransformOut)> = None;
        while let Some(key) = map.next_key::<String>()? {
            if !key.contains("_from_") {
                map.next_value::<IgnoredAny>()?;
            } else if found.is_some() {
                return Err(de::Error::custom(format!("a second transform `{key}`")));
            } else {
                found = Some((key, map.next_value()?));
            }
        }
        let (key, t) = found.ok_or_else(|| de::Error::custom("no transform named parent_from_child"))?;
        let named = NamedTransform(t);
        if named.name() != key {
            return Err(de::Error::custom(format!("`{key}` holds {}, not {key}", named.name())));
        }
        Ok(named)
    }
}

impl<'de> Deserialize<'de> for NamedTransform {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_map(NamedVisitor)
    }
}

impl JsonSchema for NamedTransform {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "NamedTransform".into()
    }

    fn json_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
        let t = generator.subschema_for::<TransformOut>();
        schemars::json_schema!({
            "type": "object",
            "description": "The transform object under its name parent_from_child.",
            "patternProperties": {"^[^_]+(_[^_]+)*_from_[^_]+(_[^_]+)*$": t},
        })
    }
}

/// A 3-vector of lengths (mm) in `unit`.
pub fn length3(v: &Vector3<f64>, unit: LengthUnit) -> [f64; 3] {
    list3(&(v / unit.in_mm()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Se3;

    fn frame() -> FrameOut<RegistrationOut> {
        let t = Se3::from_rotvec_translation(&Vector3::new(0.1, 0.2, 0.3), &Vector3::new(1.0, 2.0, 3.0));
        FrameOut {
            frame: NamedTransform(TransformOut::new("tracker", "flange", &t, LengthUnit::Millimetre).unwrap()),
            units: LengthUnit::Millimetre,
            sigma: Some(0.05),
            sigma_source: Some(SigmaSource::Given),
            details: RegistrationOut {
                rms: 0.1,
                max_residual: 0.2,
                matching: MatchingOut::Distance,
                scale: 1.0,
                residuals: vec![PairResidualOut {
                    reference: "a".into(),
                    measured_line: 3,
                    residual: [0.1, 0.0, 0.0],
                    distance: 0.1,
                }],
                warnings: vec!["the best-fitting scale … is 1.002000, not 1".into()],
            },
        }
    }

    #[test]
    fn a_frame_round_trips_under_its_name() {
        let f = frame();
        let text = serde_json::to_string(&f).unwrap();
        assert!(
            text.starts_with(r#"{"tracker_from_flange":{"parent":"tracker""#),
            "{text}"
        );
        let back: FrameOut<RegistrationOut> = serde_json::from_str(&text).unwrap();
        assert_eq!(back, f);
    }

    #[test]
    fn a_frame_under_the_wrong_name_is_refused() {
        let text = serde_json::to_string(&frame())
            .unwrap()
            .replace("tracker_from_flange", "tracker_from_world");
        let e = serde_json::from_str::<FrameOut<RegistrationOut>>(&text).unwrap_err();
        assert!(e.to_string().contains("tracker_from_world"), "{e}");
    }
}
