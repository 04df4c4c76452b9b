//! Corner files: detections written by `handeye detect --json` (or by any tool in that format),
//! read back instead of detecting again.
//!
//! ```json
//! {"board": "chessboard:8x6:30mm",
//!  "images": [{"path": "images/c1.png", "found": true, "complete": true, "width": 640, "height": 480,
//!              "corners": [[u, v], …], "labels": [[col, row], …]}]}
//! ```
//! `corners` are pixel positions (origin at the centre of the top-left pixel, as OpenCV), row-major
//! from corner (0, 0) for a complete board; `labels` (each corner's column and row) is required for
//! a partial board and optional otherwise; on a ChArUco board `ids` (each corner's ChArUco id,
//! `row·cols + col`) may replace `labels`. Images are keyed by `path`; a relative path is relative
//! to the corner file's folder. `found: false` records an image without a board (`reason` says
//! why). Other keys of `detect --json` (`sharpness_px`, `noise_sigma`, `ambiguous`,
//! `corner_count`) are read when present.
//!
//! The format for users: `docs/formats.md#corner-files`.

use std::path::{Component, Path, PathBuf};

use nalgebra::Point2;
use serde_json::Value;

use crate::board::detect::{BoardDetection, DetectStatus};
use crate::board::label::BoardCorner;
use crate::board::output::{CornerFileOut, ImageDetectionOut};
use crate::board::spec::BoardSpec;
use crate::error::InputError;

/// `path` without `.` components and with `a/../` removed (lexically: the files need not exist).
pub fn normalize(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir if out.file_name().is_some() => {
                out.pop();
            }
            other => out.push(other.as_os_str()),
        }
    }
    out
}

/// One image's JSON in a corner file (the per-image document of `detect --json`):
/// [`ImageDetectionOut`] serialized.
pub fn detection_json(d: &BoardDetection) -> Value {
    serde_json::to_value(ImageDetectionOut::new(d)).expect("a detection serializes")
}

/// A corner file's document: `{"board": SPEC, "images": [...]}` ([`CornerFileOut`] serialized).
pub fn corner_file_json(board: &BoardSpec, detections: &[BoardDetection]) -> Value {
    serde_json::to_value(CornerFileOut::new(board, detections)).expect("a corner file serializes")
}

/// The detection of each of `paths`: the corner file's entry where `known` has the path (both
/// [`normalize`]d; the entry takes the path as given), else `detect`'s result for it, matched by
/// path (`detect` gets only the paths `known` lacks, and is not called when there are none).
/// Returns, aligned with `paths`, the detection and whether it came from the corner file, or
/// `None` where `detect` returned nothing for the path.
pub fn known_or_detected(
    paths: &[PathBuf],
    known: &[BoardDetection],
    detect: &dyn Fn(&[PathBuf]) -> Vec<BoardDetection>,
) -> Vec<Option<(BoardDetection, bool)>> {
    let keys: Vec<PathBuf> = paths.iter().map(|p| normalize(p)).collect();
    let entry = |k: &PathBuf| known.iter().find(|d| &d.path == k);
    let missing: Vec<PathBuf> = paths
        .iter()
        .zip(&keys)
        .filter(|(_, k)| entry(k).is_none())
        .map(|(p, _)| p.clone())
        .collect();
    let detected = if missing.is_empty() {
        Vec::new()
    } else {
        detect(&missing)
    };
    paths
        .iter()
        .zip(&keys)
        .map(|(p, k)| match entry(k) {
            Some(d) => Some((
                BoardDetection {
                    path: p.clone(),
                    ..d.clone()
                },
                true,
            )),
            None => detected.iter().find(|d| &d.path == p).map(|d| (d.clone(), false)),
        })
        .collect()
}

/// Read a corner file for `board`: one [`BoardDetection`] per image, its `path` resolved against
/// the file's folder and [`normalize`]d. Refuses another board, an image listed twice, and
/// corners that do not fit the board.
pub fn read_corner_file(path: &Path, board: &BoardSpec) -> Result<Vec<BoardDetection>, InputError> {
    let text = crate::io::document::read_text(path)?;
    parse_corner_file(&text, path, board)
}

/// Parse the text of a corner file for `board`, as [`read_corner_file`]; `path` names it in
/// messages and its folder resolves the images' relative paths.
pub fn parse_corner_file(text: &str, path: &Path, board: &BoardSpec) -> Result<Vec<BoardDetection>, InputError> {
    let doc: Value = crate::io::document::parse_json_strict(text).map_err(|e| {
        InputError::new(format!("not a valid JSON file: {e}"))
            .file(path)
            .help("a corner file is the output of `handeye detect --json`")
    })?;
    let err = |item: String, message: String| InputError::new(message).file(path).item(item);
    check_board(&doc, board, path)?;
    let images = doc
        .get("images")
        .and_then(Value::as_array)
        .ok_or_else(|| err("images".into(), "missing the `images` list".into()))?;
    let dir = path.parent().unwrap_or(Path::new(""));
    let mut out: Vec<BoardDetection> = Vec::with_capacity(images.len());
    for (i, v) in images.iter().enumerate() {
        let d = read_image_entry(v, &format!("images[{i}]"), dir, board).map_err(|e| e.file(path))?;
        if out.iter().any(|o| o.path == d.path) {
            let p = v.get("path").and_then(Value::as_str).unwrap_or_default();
            return Err(err(format!("images[{i}].path"), format!("`{p}` is listed twice")).help("give each image once"));
        }
        out.push(d);
    }
    Ok(out)
}

/// Refuse a corner file whose `board` (when given) has another grid than `board`.
fn check_board(doc: &Value, board: &BoardSpec, path: &Path) -> Result<(), InputError> {
    let Some(spec) = doc.get("board") else { return Ok(()) };
    let err = |message: String| InputError::new(message).file(path).item("board");
    let spec = spec
        .as_str()
        .ok_or_else(|| err("expected a board spec string".into()))?;
    let theirs: BoardSpec = spec.parse().map_err(|mut e: InputError| {
        e.item = None; // the parser names the command-line flag
        e.file(path).item("board")
    })?;
    if (theirs.cols, theirs.rows) != (board.cols, board.rows)
        || theirs.charuco_markers().is_some() != board.charuco_markers().is_some()
    {
        return Err(err(format!(
            "the corners are of the board {theirs}, the project's board is {board}"
        ))
        .help("detect again with the project's board, or correct the board spec"));
    }
    Ok(())
}

/// One entry of `images` (item `at`, e.g. `images[3]`): path, `found`, size, and for a found
/// board its corners with their labels.
fn read_image_entry(v: &Value, at: &str, dir: &Path, board: &BoardSpec) -> Result<BoardDetection, InputError> {
    let field = |k: &str| format!("{at}.{k}");
    let err = |item: String, message: String| InputError::new(message).item(item);
    let p = v
        .get("path")
        .and_then(Value::as_str)
        .ok_or_else(|| err(field("path"), "missing the image's `path`".into()))?;
    let found = v
        .get("found")
        .and_then(Value::as_bool)
        .ok_or_else(|| err(field("found"), "missing `found` (true or false)".into()))?;
    let dim = |k: &str| -> Result<u32, InputError> {
        v.get(k)
            .and_then(Value::as_u64)
            .and_then(|x| u32::try_from(x).ok())
            .filter(|x| *x > 0)
            .ok_or_else(|| {
                err(
                    field(k),
                    format!("missing or invalid `{k}` (the image's size in pixels)"),
                )
            })
    };
    let (width, height) = (dim("width")?, dim("height")?);
    let mut d = BoardDetection {
        path: normalize(&dir.join(p)),
        status: DetectStatus::Found,
        width,
        height,
        corners: Vec::new(),
        complete: false,
        ambiguous: v.get("ambiguous").and_then(Value::as_bool).unwrap_or(false),
        sharpness_px: v.get("sharpness_px").and_then(Value::as_f64),
        noise_sigma: v.get("noise_sigma").and_then(Value::as_f64),
        detected_corners: 0,
    };
    if !found {
        let why = v
            .get("reason")
            .and_then(Value::as_str)
            .unwrap_or("not found (corner file)");
        d.status = DetectStatus::NotFound(why.to_string());
        return Ok(d);
    }
    let corners = v
        .get("corners")
        .and_then(Value::as_array)
        .ok_or_else(|| err(field("corners"), "missing the `corners` list".into()))?;
    let positions = read_positions(corners, at)?;
    let labels = match v.get("ids").filter(|_| v.get("labels").is_none()) {
        Some(ids) => ids_as_labels(ids, at, board)?,
        None => read_labels(v.get("labels"), positions.len(), at, board)?,
    };
    if labels.len() != positions.len() {
        return Err(err(
            field("ids"),
            format!("{} ids for {} corners", labels.len(), positions.len()),
        ));
    }
    d.complete = labels.len() == board.cols * board.rows;
    d.detected_corners = positions.len();
    d.corners = labels
        .into_iter()
        .zip(positions)
        .map(|((col, row), position)| BoardCorner {
            col,
            row,
            position,
            covariance: None,
        })
        .collect();
    d.corners.sort_by_key(|c| (c.row, c.col));
    Ok(d)
}

/// The `corners` list `[[u, v], …]` of entry `at`: two finite numbers each (px).
fn read_positions(corners: &[Value], at: &str) -> Result<Vec<Point2<f64>>, InputError> {
    let mut positions = Vec::with_capacity(corners.len());
    for (k, c) in corners.iter().enumerate() {
        let xy = c
            .as_array()
            .filter(|a| a.len() == 2)
            .and_then(|a| Some([a[0].as_f64()?, a[1].as_f64()?]))
            .filter(|a| a.iter().all(|x| x.is_finite()))
            .ok_or_else(|| InputError::new("expected [u, v], two finite numbers").item(format!("{at}.corners[{k}]")))?;
        positions.push(Point2::new(xy[0], xy[1]));
    }
    Ok(positions)
}

/// The `[col, row]` of each ChArUco id of entry `at` (`id % cols`, `id / cols`), as labels.
fn ids_as_labels(ids: &Value, at: &str, board: &BoardSpec) -> Result<Vec<(usize, usize)>, InputError> {
    let list = ids
        .as_array()
        .ok_or_else(|| InputError::new("expected a list of corner ids").item(format!("{at}.ids")))?;
    let n = board.corner_count();
    let labels: Vec<Value> = list
        .iter()
        .enumerate()
        .map(|(k, id)| match id.as_u64().map(|i| i as usize).filter(|i| *i < n) {
            Some(i) => Ok(Value::from(vec![i % board.cols, i / board.cols])),
            None => Err(InputError::new(format!("expected a corner id below {n}")).item(format!("{at}.ids[{k}]"))),
        })
        .collect::<Result<_, _>>()?;
    read_labels(Some(&Value::from(labels)), list.len(), at, board)
}

/// The `[col, row]` label of each of `count` corners of entry `at`: from `labels`, each within the
/// board and given once, or, without `labels`, row-major for a complete board (refused otherwise).
fn read_labels(
    labels: Option<&Value>,
    count: usize,
    at: &str,
    board: &BoardSpec,
) -> Result<Vec<(usize, usize)>, InputError> {
    let n = board.cols * board.rows;
    let err = |item: String, message: String| InputError::new(message).item(item);
    let Some(l) = labels else {
        if count == n {
            return Ok((0..n).map(|k| (k % board.cols, k / board.cols)).collect());
        }
        return Err(err(
            format!("{at}.corners"),
            format!("{count} corners without `labels`; the board {board} has {n}"),
        )
        .help("a partial board needs `labels` ([col, row] of each corner)"));
    };
    let l = l
        .as_array()
        .ok_or_else(|| err(format!("{at}.labels"), "expected a list of [col, row]".into()))?;
    let mut out = Vec::with_capacity(l.len());
    for (k, c) in l.iter().enumerate() {
        let cr = c
            .as_array()
            .filter(|a| a.len() == 2)
            .and_then(|a| Some((a[0].as_u64()? as usize, a[1].as_u64()? as usize)))
            .filter(|(c, r)| *c < board.cols && *r < board.rows)
            .ok_or_else(|| {
                err(
                    format!("{at}.labels[{k}]"),
                    format!("expected [col, row] within the {}×{} corners", board.cols, board.rows),
                )
            })?;
        if out.contains(&cr) {
            return Err(err(
                format!("{at}.labels[{k}]"),
                format!("corner {cr:?} is listed twice"),
            ));
        }
        out.push(cr);
    }
    if out.len() != count {
        return Err(err(
            format!("{at}.labels"),
            format!("{} labels for {count} corners", out.len()),
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn board() -> BoardSpec {
        "chessboard:3x2:10mm".parse().expect("board")
    }

    fn write(dir: &Path, text: &str) -> PathBuf {
        let p = dir.join("corners.json");
        std::fs::write(&p, text).expect("write");
        p
    }

    #[test]
    fn round_trip_keyed_by_resolved_path() {
        let dir = tempfile::tempdir().expect("tmp");
        let corners: Vec<BoardCorner> = (0..6)
            .map(|k| BoardCorner {
                col: k % 3,
                row: k / 3,
                position: Point2::new(10.0 + k as f64 * 1.25, 20.0 - k as f64 * 0.5),
                covariance: None,
            })
            .collect();
        let d = BoardDetection {
            path: "./images/../images/a.png".into(),
            status: DetectStatus::Found,
            width: 640,
            height: 480,
            corners,
            complete: true,
            ambiguous: false,
            sharpness_px: Some(1.5),
            noise_sigma: Some(2.0),
            detected_corners: 6,
        };
        let missing = BoardDetection {
            path: "b.png".into(),
            status: DetectStatus::NotFound("too dark".into()),
            corners: Vec::new(),
            complete: false,
            ..d.clone()
        };
        let text = corner_file_json(&board(), &[d.clone(), missing]).to_string();
        let p = write(dir.path(), &text);
        let back = read_corner_file(&p, &board()).expect("read");
        assert_eq!(back[0].path, dir.path().join("images/a.png"));
        assert_eq!(back[0].corners, d.corners);
        assert!(back[0].complete && back[0].found());
        assert_eq!(back[0].sharpness_px, Some(1.5));
        assert_eq!(back[1].status, DetectStatus::NotFound("too dark".into()));
    }

    #[test]
    fn partial_boards_need_labels_and_bad_files_name_the_item() {
        let dir = tempfile::tempdir().expect("tmp");
        let cases = [
            (
                r#"{"board": "chessboard:4x2:10mm", "images": []}"#,
                "board",
                "project's board",
            ),
            (
                r#"{"images": [{"path": "a.png", "found": true, "width": 640, "height": 480, "corners": [[1, 2]]}]}"#,
                "images[0].corners",
                "without `labels`",
            ),
            (
                r#"{"images": [{"path": "a.png", "found": true, "width": 640, "height": 480, "corners": [[1, 2]], "labels": [[3, 0]]}]}"#,
                "images[0].labels[0]",
                "within",
            ),
            (
                r#"{"images": [{"path": "a.png", "found": true, "height": 480, "corners": []}]}"#,
                "images[0].width",
                "size",
            ),
            (
                r#"{"images": [{"path": "a.png", "found": false, "width": 1, "height": 1}, {"path": "./a.png", "found": false, "width": 1, "height": 1}]}"#,
                "images[1].path",
                "twice",
            ),
            (
                r#"{"images": [{"path": "a.png", "found": true, "width": 640, "height": 480, "corners": [[1, "x"]]}]}"#,
                "images[0].corners[0]",
                "finite",
            ),
        ];
        for (text, item, needle) in cases {
            let p = write(dir.path(), text);
            let e = read_corner_file(&p, &board()).expect_err(text);
            assert_eq!(e.item.as_deref(), Some(item), "{text}: {e}");
            assert!(e.message.contains(needle), "{text}: {e}");
            assert_eq!(e.file.as_deref(), Some(p.as_path()));
        }
        // A partial board with labels is read, sorted row-major.
        let p = write(
            dir.path(),
            r#"{"images": [{"path": "a.png", "found": true, "width": 640, "height": 480, "corners": [[5, 6], [1, 2]], "labels": [[1, 1], [0, 0]]}]}"#,
        );
        let d = &read_corner_file(&p, &board()).expect("partial")[0];
        assert!(!d.complete);
        assert_eq!(
            (d.corners[0].col, d.corners[0].row, d.corners[0].position.x),
            (0, 0, 1.0)
        );
    }
}
