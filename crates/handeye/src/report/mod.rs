//! The calibration report: one self-contained HTML file from a `results.json` document.
//!
//! [`report_html`] turns the document written by `handeye run` (see
//! [`crate::project::results_json`]) into a page that works offline: every chart is inline SVG
//! drawn with plotters' SVG backend, thumbnails are inline `data:` PNGs, and there are no scripts,
//! fonts or style sheets from anywhere else. It shows what the document has and says so where it
//! has nothing (an estimate without covariance, corners read from a corner file, a run without
//! robot poses):
//!
//! * the result, `flange_from_camera`, with its σ;
//! * every warning, in words;
//! * static against AX=XB as the paper's Table II, with σ where the document has covariances;
//! * each configuration's estimate and the mean, with 95 % uncertainty ellipses;
//! * a 3-D view (top, front, side) of the tracker, block (world), board, flange and camera frames;
//! * the camera: intrinsics with σ, RMS per view, per-view corner residual scatter, coverage of
//!   the image by the corners of all intrinsics images, thumbnails with the detected corners;
//! * the probe measurements: residuals of the fitted planes, circle and cylinder.
//!
//! ```no_run
//! let doc: serde_json::Value = serde_json::from_str(&std::fs::read_to_string("results/results.json")?)?;
//! let html = handeye::report::report_html(&doc, &handeye::report::ReportOptions { image_root: Some(".".into()) })?;
//! handeye::io::write_atomic("report.html".as_ref(), html.as_bytes())?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod data;
pub mod html;
pub mod plot;
mod sections;
#[cfg(feature = "images")]
mod thumbs;

use std::path::PathBuf;

use serde_json::Value;

use crate::error::InputError;

/// Options of [`report_html`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReportOptions {
    /// The folder the document's image paths are relative to (the project's folder). `None`:
    /// no thumbnails.
    pub image_root: Option<PathBuf>,
}

/// The fields every results.json has (the JSON Schema in `schema/results.schema.json` requires
/// them too).
const REQUIRED: [(&str, &str); 6] = [
    ("/static/flange_from_camera", "object"),
    ("/configurations", "array"),
    ("/camera", "object"),
    ("/axxb/status", "string"),
    ("/warnings", "array"),
    ("/board", "string"),
];

/// Check that `doc` looks like a results.json document, naming the first missing field.
pub fn check_document(doc: &Value) -> Result<(), InputError> {
    if !doc.is_object() {
        return Err(
            InputError::new("not a results.json document: the top level is not a JSON object")
                .help("pass the results.json written by `handeye run`"),
        );
    }
    for (pointer, kind) in REQUIRED {
        let v = doc.pointer(pointer);
        let ok = match kind {
            "object" => v.is_some_and(Value::is_object),
            "array" => v.is_some_and(Value::is_array),
            _ => v.is_some_and(Value::is_string),
        };
        if !ok {
            let field = pointer.trim_start_matches('/').replace('/', ".");
            return Err(InputError::new(format!(
                "not a results.json document: `{field}` is {} (expected {kind})",
                if v.is_some() { "of another type" } else { "missing" }
            ))
            .item(field)
            .help("pass the results.json written by `handeye run` (or `handeye demo`)"));
        }
    }
    if data::se3(&doc["static"]["flange_from_camera"]).is_none() {
        return Err(
            InputError::new("not a results.json document: `static.flange_from_camera` has no transform")
                .item("static.flange_from_camera")
                .help("pass the results.json written by `handeye run`"),
        );
    }
    Ok(())
}

/// The report as one HTML document (see the module documentation).
pub fn report_html(doc: &Value, options: &ReportOptions) -> Result<String, InputError> {
    check_document(doc)?;
    Ok(sections::page(doc, options))
}
