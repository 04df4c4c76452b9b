//! The workflows and results of the commands that work on transforms read from files:
//! `average` (paper eq. 12–14), `compare` (Table II), `invert` and `convert`. Every result is
//! checked finite ([`check_finite_document`]) before it is returned, so a value that overflowed
//! fails (exit 1) naming its field instead of being written as `null`.

use schemars::JsonSchema;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::error::{Error, InputError, Result};
use crate::geometry::{MeanMethod, RotationFormat, Se3, compare, mean};
use crate::io::finite::check_finite_document;
use crate::io::output::{TransformOut, list3};
use crate::io::units::LengthUnit;

/// A transform read from a file, named by the argument it was read from (`FILE#name`).
#[derive(Debug, Clone, Copy)]
pub struct Estimate<'a> {
    /// The input's id.
    pub id: &'a str,
    /// The transform, translation in mm.
    pub se3_mm: &'a Se3,
}

/// The transform object of an input that may name no frames: as [`TransformOut`], with
/// `parent` and `child` left out when they are not known (empty), like the file it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct EstimateOut(pub TransformOut);

impl Serialize for EstimateOut {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        let mut v = serde_json::to_value(&self.0).map_err(serde::ser::Error::custom)?;
        if let Some(o) = v.as_object_mut() {
            o.retain(|k, val| !(matches!(k.as_str(), "parent" | "child") && val.as_str() == Some("")));
        }
        v.serialize(s)
    }
}

impl<'de> Deserialize<'de> for EstimateOut {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let mut v = serde_json::Value::deserialize(d)?;
        if let Some(o) = v.as_object_mut() {
            for k in ["parent", "child"] {
                o.entry(k).or_insert_with(|| "".into());
            }
        }
        TransformOut::deserialize(v)
            .map(EstimateOut)
            .map_err(serde::de::Error::custom)
    }
}

impl JsonSchema for EstimateOut {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "EstimateOut".into()
    }

    fn json_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
        TransformOut::json_schema(generator)
    }
}

impl EstimateOut {
    /// `se3_mm` in `unit` as `parent_from_child`, or without frames.
    pub fn new(frames: Option<(&str, &str)>, se3_mm: &Se3, unit: LengthUnit) -> Result<Self> {
        let (p, c) = frames.unwrap_or(("", ""));
        Ok(Self(TransformOut::new(p, c, se3_mm, unit)?))
    }

    /// The frames, if known.
    pub fn frames(&self) -> Option<(&str, &str)> {
        (!self.0.parent.is_empty() && !self.0.child.is_empty()).then_some((&self.0.parent, &self.0.child))
    }
}

/// One input's deviation from the mean.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct InputDeviationOut {
    /// The input's id.
    pub id: String,
    /// The rotation between it and the mean (deg).
    pub rotation_deg: f64,
    /// The distance between its translation and the mean's (`units`).
    pub translation: f64,
}

/// The spread of the inputs around the mean.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AverageSpreadOut {
    /// The length unit of the translations.
    pub units: LengthUnit,
    /// RMS of the rotation deviations (deg).
    pub rms_rotation_deg: f64,
    /// RMS of the translation deviations.
    pub rms_translation: f64,
    /// Every input's deviation, in input order.
    pub inputs: Vec<InputDeviationOut>,
}

/// What `average` writes: the mean of several estimates of one transform.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AverageOut {
    /// The rotation mean (`rodrigues`, `chordal`, `geodesic`).
    pub method: String,
    /// The mean.
    pub mean: EstimateOut,
    /// The inputs' spread around it.
    pub spread: AverageSpreadOut,
    /// Things to know about the mean (a biased Rodrigues mean, a slow iteration).
    pub warnings: Vec<String>,
}

/// `average`: the mean of `estimates` (of the transform `frames`, if known) by `method`,
/// written in `unit`. Refuses an input given twice.
pub fn average_estimates(
    estimates: &[Estimate],
    frames: Option<(&str, &str)>,
    method: MeanMethod,
    unit: LengthUnit,
) -> Result<AverageOut> {
    if let Some(dup) = (0..estimates.len()).find(|&i| estimates[..i].iter().any(|b| b.id == estimates[i].id)) {
        return Err(InputError::new(format!("{} is given twice", estimates[dup].id))
            .help("give each estimate once")
            .into());
    }
    let poses: Vec<Se3> = estimates.iter().map(|e| *e.se3_mm).collect();
    let m = mean(&poses, method)?;
    let s = 1.0 / unit.in_mm();
    let inputs = estimates
        .iter()
        .zip(&m.deviations)
        .map(|(e, d)| InputDeviationOut {
            id: e.id.to_string(),
            rotation_deg: d.rotation_deg,
            translation: d.translation * s,
        })
        .collect();
    let out = AverageOut {
        method: method.name().to_string(),
        mean: EstimateOut::new(frames, &m.mean, unit)?,
        spread: AverageSpreadOut {
            units: unit,
            rms_rotation_deg: m.rms_rotation_deg,
            rms_translation: m.rms_translation * s,
            inputs,
        },
        warnings: m.warnings,
    };
    check_finite_document(&out)?;
    Ok(out)
}

/// What `compare` writes: B − A (the paper's Table II).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CompareOut {
    /// The reference estimate's id.
    pub a: String,
    /// The compared estimate's id.
    pub b: String,
    /// The length unit of the translations.
    pub units: LengthUnit,
    /// The angle of the rotation between them (deg).
    pub rotation_deg: f64,
    /// `log(R_Aᵀ·R_B)` (rad).
    pub relative_rotvec: [f64; 3],
    /// `rotvec(B) − rotvec(A)` (rad).
    pub rotvec_diff: [f64; 3],
    /// `t_B − t_A`.
    pub translation_diff: [f64; 3],
    /// `|t_B − t_A|`.
    pub translation_norm: f64,
}

/// `compare`: `b` against `a`, lengths in `unit`.
pub fn compare_estimates(a: Estimate, b: Estimate, unit: LengthUnit) -> Result<CompareOut> {
    let c = compare(a.se3_mm, b.se3_mm);
    let s = 1.0 / unit.in_mm();
    let out = CompareOut {
        a: a.id.to_string(),
        b: b.id.to_string(),
        units: unit,
        rotation_deg: c.rotation_deg,
        relative_rotvec: list3(&c.relative_rotvec),
        rotvec_diff: list3(&c.rotvec_diff),
        translation_diff: list3(&(c.translation_diff * s)),
        translation_norm: c.translation_norm * s,
    };
    check_finite_document(&out)?;
    Ok(out)
}

/// `invert`: `child_from_parent` of the transform `parent_from_child` read (frames if known).
pub fn invert_estimate(se3_mm: &Se3, frames: Option<(&str, &str)>, unit: LengthUnit) -> Result<EstimateOut> {
    let inverse = frames.map(|(p, c)| (c, p));
    EstimateOut::new(inverse, &se3_mm.inverse(), unit)
}

/// Euler angles with their named sequence.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct EulerOut {
    /// The sequence (`xyz` extrinsic, `XYZ` intrinsic, …).
    pub sequence: String,
    /// The three angles (deg).
    pub angles_deg: Vec<f64>,
}

/// A robot vendor's pose form.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct VendorOut {
    /// The vendor's format (`kuka`, `abb`, …).
    pub format: String,
    /// The position, then the rotation values, in the vendor's order.
    pub values: Vec<f64>,
}

/// What `convert --json` writes: a transform file entry in one chosen rotation format (not the
/// result object [`TransformOut`]: it holds the requested form only). `matrix` alone, or
/// `translation` with one of `rotvec`, `quaternion_wxyz`, `quaternion_xyzw`, `euler`; or
/// `vendor` (position first).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ConvertedOut {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parent: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub child: Option<String>,
    pub units: LengthUnit,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub matrix: Option<[[f64; 4]; 4]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub translation: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotvec: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quaternion_wxyz: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quaternion_xyzw: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub euler: Option<EulerOut>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vendor: Option<VendorOut>,
}

/// `convert`: `se3_mm` (of `frames`, if known) in `format`, lengths in `unit`.
pub fn convert_estimate(
    se3_mm: &Se3,
    frames: Option<(&str, &str)>,
    unit: LengthUnit,
    format: RotationFormat,
) -> Result<ConvertedOut> {
    let t = TransformOut::new("", "", se3_mm, unit)?;
    let values = format.values(&se3_mm.rotation);
    let mut out = ConvertedOut {
        parent: frames.map(|f| f.0.to_string()),
        child: frames.map(|f| f.1.to_string()),
        units: unit,
        translation: Some(t.translation),
        ..ConvertedOut::default()
    };
    match format {
        RotationFormat::Matrix => (out.matrix, out.translation) = (Some(t.matrix), None),
        RotationFormat::Rotvec => out.rotvec = Some(values),
        RotationFormat::Quaternion(order) if order.field_name() == "quaternion_xyzw" => {
            out.quaternion_xyzw = Some(values)
        }
        RotationFormat::Quaternion(_) => out.quaternion_wxyz = Some(values),
        RotationFormat::EulerDeg(seq) => {
            out.euler = Some(EulerOut {
                sequence: seq.name().to_string(),
                angles_deg: values,
            })
        }
        RotationFormat::Vendor(v) => {
            let mut all = list3(&(se3_mm.translation / unit.in_mm())).to_vec();
            all.extend(values);
            out.translation = None;
            out.vendor = Some(VendorOut {
                format: v.name().to_string(),
                values: all,
            });
        }
    }
    check_finite_document(&out)?;
    Ok(out)
}

/// `Error` for a missing frame pair where a file must say what it holds.
pub fn frames_needed(what: &str) -> Error {
    InputError::new(format!(
        "the inputs name no frames, so {what} could not say what it holds"
    ))
    .help("add \"parent\" and \"child\" to the input files")
    .into()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn at(x: f64) -> Se3 {
        Se3::from_rotvec_translation(&Vector3::new(0.1, 0.0, 0.0), &Vector3::new(x, 0.0, 0.0))
    }

    #[test]
    fn an_overflowing_result_fails_naming_its_field() {
        let (a, b) = (at(1.7e308), at(-1.7e308));
        let e = compare_estimates(
            Estimate { id: "a", se3_mm: &a },
            Estimate { id: "b", se3_mm: &b },
            LengthUnit::Millimetre,
        )
        .unwrap_err();
        assert!(e.to_string().contains("translation_diff[0]"), "{e}");
        let e = average_estimates(
            &[Estimate { id: "a", se3_mm: &a }, Estimate { id: "c", se3_mm: &a }],
            Some(("f", "c")),
            MeanMethod::Chordal,
            LengthUnit::Millimetre,
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("f_from_c") || e.to_string().contains("spread"),
            "{e}"
        );
    }

    #[test]
    fn outputs_round_trip() {
        let (a, b) = (at(10.0), at(-20.0));
        let (ea, eb) = (Estimate { id: "a", se3_mm: &a }, Estimate { id: "b", se3_mm: &b });
        let avg = average_estimates(&[ea, eb], None, MeanMethod::Geodesic, LengthUnit::Metre).unwrap();
        let text = serde_json::to_string(&avg).unwrap();
        assert!(!text.contains("parent"), "{text}");
        assert_eq!(serde_json::from_str::<AverageOut>(&text).unwrap(), avg);
        let cmp = compare_estimates(ea, eb, LengthUnit::Millimetre).unwrap();
        assert_eq!(
            serde_json::from_str::<CompareOut>(&serde_json::to_string(&cmp).unwrap()).unwrap(),
            cmp
        );
        let conv = convert_estimate(&a, Some(("p", "c")), LengthUnit::Metre, RotationFormat::Rotvec).unwrap();
        assert_eq!(
            serde_json::from_str::<ConvertedOut>(&serde_json::to_string(&conv).unwrap()).unwrap(),
            conv
        );
        let inv = invert_estimate(&a, Some(("p", "c")), LengthUnit::Millimetre).unwrap();
        assert_eq!(inv.frames(), Some(("c", "p")));
        assert_eq!(
            serde_json::from_str::<EstimateOut>(&serde_json::to_string(&inv).unwrap()).unwrap(),
            inv
        );
    }
}
