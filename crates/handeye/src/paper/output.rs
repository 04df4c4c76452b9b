//! What `paper --json` writes: section IV of the paper recomputed from its published numbers
//! ([`super::reproduce`]), lengths in mm.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::geometry::{Camera, Flange, Frame, Mean};
use crate::io::finite::check_finite_document;
use crate::io::output::{TransformOut, list3};
use crate::io::units::LengthUnit;

/// A mean of eq. 9–11 with the spread of the three around it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PaperMeanOut {
    /// The mean.
    pub flange_from_camera: TransformOut,
    /// RMS of the rotations' deviations from the mean (deg).
    pub rms_rotation_deg: f64,
    /// RMS of the translations' deviations from the mean (mm).
    pub rms_translation_mm: f64,
}

/// Table II: the static result (eq. 14) minus the traditional one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Table2Out {
    /// The rotation between them (deg).
    pub rotation_deg: f64,
    /// `t_static − t_traditional` (mm).
    pub translation_diff_mm: [f64; 3],
    /// Its length (mm).
    pub translation_norm_mm: f64,
    /// What is subtracted from what.
    pub note: String,
}

/// Section IV recomputed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PaperOut {
    /// Eq. 4 applied to eq. 5–8.
    pub eq9_from_eq5_to_8: TransformOut,
    /// Eq. 9 as printed minus the computed translation (mm).
    pub eq9_printed_minus_computed_translation_mm: [f64; 3],
    /// `V_i` of eq. 12 (Rodrigues vector [rad], translation [mm]) of eq. 9–11.
    pub eq12: Vec<[f64; 6]>,
    /// The paper's mean (eq. 13).
    pub eq13_rodrigues_mean: PaperMeanOut,
    /// The chordal mean of eq. 9–11.
    pub chordal_mean: PaperMeanOut,
    /// The geodesic mean of eq. 9–11.
    pub geodesic_mean: PaperMeanOut,
    /// Table II.
    pub table2: Table2Out,
}

fn flange_from_camera(se3: &crate::geometry::Se3) -> Result<TransformOut> {
    TransformOut::new(Flange::NAME, Camera::NAME, se3, LengthUnit::Millimetre)
}

fn mean_out(m: &Mean) -> Result<PaperMeanOut> {
    Ok(PaperMeanOut {
        flange_from_camera: flange_from_camera(&m.mean)?,
        rms_rotation_deg: m.rms_rotation_deg,
        rms_translation_mm: m.rms_translation,
    })
}

/// `paper --json`: [`super::reproduce`] as [`PaperOut`].
pub fn reproduce_out() -> Result<PaperOut> {
    let rep = super::reproduce()?;
    let t = &rep.table2;
    let out = PaperOut {
        eq9_from_eq5_to_8: flange_from_camera(&rep.eq9_from_inputs)?,
        eq9_printed_minus_computed_translation_mm: list3(&(-rep.eq9_check.translation_diff)),
        eq12: rep.eq12.iter().map(|v| std::array::from_fn(|i| v[i])).collect(),
        eq13_rodrigues_mean: mean_out(&rep.rodrigues)?,
        chordal_mean: mean_out(&rep.chordal)?,
        geodesic_mean: mean_out(&rep.geodesic)?,
        table2: Table2Out {
            rotation_deg: t.rotation_deg,
            translation_diff_mm: list3(&t.translation_diff),
            translation_norm_mm: t.translation_norm,
            note: "static (eq. 14) minus traditional".to_string(),
        },
    };
    check_finite_document(&out)?;
    Ok(out)
}
