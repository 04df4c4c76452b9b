//! A run's results against a simulated cell's `ground_truth.json`: the error of every estimate.
//!
//! Only files connect the two: the truth is read from the folder's `ground_truth.json`, the
//! estimates are what [`crate::project::run`] computed from the folder's other files.

use std::path::Path;

use serde_json::Value;

use crate::error::{InputError, Result};
use crate::geometry::{Se3, so3};
use crate::io::{LengthUnit, ReadOptions, parse_transform_value};
use crate::project::{RunResult, Verification};

/// The error of one estimate against the truth.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct TruthError {
    /// What was estimated (`static (chordal mean)`, `c2 camera_from_board`, …).
    pub what: String,
    /// Rotation between estimate and truth, degrees.
    pub rotation_deg: f64,
    /// Distance between the translations, mm.
    pub translation_mm: f64,
}

/// Every estimate's error.
#[derive(Debug, Clone, PartialEq)]
pub struct TruthReport {
    /// The static result (the project's mean).
    pub static_result: TruthError,
    /// The other means, each configuration's flange_from_camera, AX=XB.
    pub hand_eye: Vec<TruthError>,
    /// The intermediate transforms.
    pub intermediate: Vec<TruthError>,
    /// Intrinsics: `(name, estimate − truth)` for fx, fy, cx, cy (px).
    pub intrinsics: Vec<(String, f64)>,
}

/// What `demo --json` writes: the folder, its results.json and every estimate's error.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct DemoOut {
    /// The simulated folder.
    pub directory: String,
    /// Its results.json.
    pub results: crate::project::RunResults,
    /// Every estimate against the truth.
    pub errors_against_truth: TruthOut,
}

/// [`TruthReport`] as written.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct TruthOut {
    /// The static result.
    #[serde(rename = "static")]
    pub static_result: TruthError,
    /// The other means, each configuration's flange_from_camera, AX=XB.
    pub hand_eye: Vec<TruthError>,
    /// The intermediate transforms.
    pub intermediate: Vec<TruthError>,
    /// Intrinsics: estimate − truth (px) by name.
    pub intrinsics_px: std::collections::BTreeMap<String, f64>,
}

impl From<&TruthReport> for TruthOut {
    fn from(t: &TruthReport) -> Self {
        Self {
            static_result: t.static_result.clone(),
            hand_eye: t.hand_eye.clone(),
            intermediate: t.intermediate.clone(),
            intrinsics_px: t.intrinsics.iter().cloned().collect(),
        }
    }
}

fn transform(v: &Value, item: &str, path: &Path) -> Result<Se3> {
    Ok(
        parse_transform_value(v, item, LengthUnit::Millimetre, &ReadOptions::default())
            .map_err(|e| e.file(path))?
            .se3,
    )
}

fn error(what: impl Into<String>, estimate: &Se3, truth: &Se3) -> TruthError {
    TruthError {
        what: what.into(),
        rotation_deg: so3::angle_between(&estimate.rotation, &truth.rotation).to_degrees(),
        translation_mm: (estimate.translation - truth.translation).norm(),
    }
}

/// Compare a run with the ground truth file of the simulated folder it ran on.
pub fn compare_with_truth(result: &RunResult, ground_truth: &Path) -> Result<TruthReport> {
    let text = crate::io::document::read_text(ground_truth)?;
    let truth: Value = crate::io::document::parse_json_strict(&text)
        .map_err(|e| InputError::new(format!("not a ground truth file: {e}")).file(ground_truth))?;
    let get = |key: &str| transform(&truth[key], key, ground_truth);
    let fc = get("flange_from_camera")?;
    let s = &result.static_result;
    let static_result = error(format!("static ({} mean)", s.method), &s.mean.mean, &fc);
    let mut hand_eye = vec![
        error("static (rodrigues mean, eq. 13)", &s.rodrigues.mean, &fc),
        error("static (geodesic mean)", &s.geodesic.mean, &fc),
    ];
    for c in &result.configurations {
        hand_eye.push(error(
            format!("{} alone (eq. 4)", c.name),
            c.flange_from_camera.transform.se3(),
            &fc,
        ));
    }
    if let Verification::Solved { solution, .. } = &result.verification {
        hand_eye.push(error(format!("AX=XB ({})", solution.method), &solution.x, &fc));
    }
    let mut intermediate = vec![
        error(
            "tracker_from_world",
            result.world.tracker_from_world.transform.se3(),
            &get("tracker_from_world")?,
        ),
        error(
            "tracker_from_board",
            result.board_in_world.tracker_from_board.transform.se3(),
            &get("tracker_from_board")?,
        ),
    ];
    if let Some(r) = &result.flange.reference {
        intermediate.push(error(
            "reference tracker_from_flange (probed)",
            r.transform.se3(),
            &get("reference_tracker_from_flange")?,
        ));
    }
    for c in &result.configurations {
        let t = &truth["configurations"][&c.name];
        let item = format!("configurations.{}", c.name);
        intermediate.push(error(
            format!("{} camera_from_board", c.name),
            &c.board_pose.camera_from_board,
            &transform(&t["camera_from_board"], &item, ground_truth)?,
        ));
        intermediate.push(error(
            format!("{} tracker_from_flange", c.name),
            c.tracker_from_flange.transform.se3(),
            &transform(&t["tracker_from_flange"], &item, ground_truth)?,
        ));
        if let Some(b) = &c.base_from_flange {
            intermediate.push(error(
                format!("{} base_from_flange (nominal model)", c.name),
                b,
                &transform(&t["base_from_flange"], &item, ground_truth)?,
            ));
        }
    }
    let k = &truth["camera"]["camera_matrix"];
    let number = |v: &Value| {
        v.as_f64()
            .ok_or_else(|| InputError::new("camera_matrix is not numeric").file(ground_truth))
    };
    let cam = &result.camera.camera;
    let intrinsics = vec![
        ("fx".to_string(), cam.fx - number(&k[0][0])?),
        ("fy".to_string(), cam.fy - number(&k[1][1])?),
        ("cx".to_string(), cam.cx - number(&k[0][2])?),
        ("cy".to_string(), cam.cy - number(&k[1][2])?),
    ];
    Ok(TruthReport {
        static_result,
        hand_eye,
        intermediate,
        intrinsics,
    })
}
