//! The calibration report: one self-contained HTML file from a `results.json` document.
//!
//! [`report_html`] turns the document written by `handeye run` (see
//! [`crate::project::RunResults`]) into a page that works offline: every chart is inline SVG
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
//! * the camera: intrinsics with σ, the split-half cross-validation of the σ where the run made
//!   one (z per parameter, verdict, projection difference as a heat map over the image), RMS per view, per-view corner residual scatter, coverage of
//!   the image by the corners of all intrinsics images, thumbnails with the detected corners;
//! * the probe measurements: residuals of the fitted planes, circle and cylinder.
//!
//! ```no_run
//! let text = std::fs::read_to_string("results/results.json")?;
//! let doc = handeye::report::read_results(&text)?;
//! let html = handeye::report::report_html(&doc, &handeye::report::ReportOptions { image_root: Some(".".into()) });
//! handeye::io::write_atomic("report.html".as_ref(), html.as_bytes())?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod data;
pub mod heatmap;
pub mod html;
pub mod plot;
mod sections;
#[cfg(feature = "images")]
mod thumbs;

use std::path::PathBuf;

use crate::error::InputError;
use crate::project::results::RunResults;

/// Options of [`report_html`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReportOptions {
    /// The folder the document's image paths are relative to (the project's folder). `None`:
    /// no thumbnails.
    pub image_root: Option<PathBuf>,
}

/// The fields every results.json has, checked first so that a document of another kind is
/// refused naming the field.
const REQUIRED: [(&str, &str); 6] = [
    ("/static/flange_from_camera", "object"),
    ("/configurations", "array"),
    ("/camera", "object"),
    ("/axxb/status", "string"),
    ("/warnings", "array"),
    ("/board", "string"),
];

fn not_results(what: String) -> InputError {
    InputError::new(format!("not a results.json document: {what}"))
        .help("pass the results.json written by `handeye run` (or `handeye demo`) of this version")
}

/// The first of [`REQUIRED`] that `doc` lacks.
fn check_required(doc: &serde_json::Value) -> Result<(), InputError> {
    for (pointer, kind) in REQUIRED {
        let v = doc.pointer(pointer);
        let ok = match kind {
            "object" => v.is_some_and(serde_json::Value::is_object),
            "array" => v.is_some_and(serde_json::Value::is_array),
            _ => v.is_some_and(serde_json::Value::is_string),
        };
        if !ok {
            let field = pointer.trim_start_matches('/').replace('/', ".");
            let state = if v.is_some() { "of another type" } else { "missing" };
            return Err(not_results(format!("`{field}` is {state} (expected {kind})")).item(field));
        }
    }
    Ok(())
}

/// Read the text of a results.json document into its type: text that is not JSON is refused
/// with its line and column, a document without one of the core fields naming the field, and
/// any other mismatch with serde's message (the field that does not match).
pub fn read_results(text: &str) -> Result<RunResults, InputError> {
    let doc: serde_json::Value = serde_json::from_str(text).map_err(|e| {
        InputError::new(format!("not JSON: {e}"))
            .item(format!("line {}, column {}", e.line(), e.column()))
            .help("pass the results.json written by `handeye run` (or `handeye demo`)")
    })?;
    if !doc.is_object() {
        return Err(not_results("the top level is not a JSON object".into()));
    }
    check_required(&doc)?;
    serde_json::from_value(doc).map_err(|e| not_results(e.to_string()))
}

/// The report as one HTML document (see the module documentation).
pub fn report_html(doc: &RunResults, options: &ReportOptions) -> String {
    sections::page(doc, options)
}
