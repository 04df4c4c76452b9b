//! OpenCV 5.1's corners of `../shared/data/opencv-left` (`opencv-5.1-corners.json`) as a handeye
//! corner file, written at test time (the data is never copied into the repository). Corner i
//! of OpenCV's row-major order (x fastest) gets the label (i mod COLS, i div COLS), so board point
//! (col·s, row·s, 0) is OpenCV's object point.

use std::path::{Path, PathBuf};

use serde_json::{Value, json};

/// The corner file for the OpenCV corners in `opencv_left` (the data folder), written to `dir`.
pub fn opencv_left_corner_file(opencv_left: &Path, dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(opencv_left.join("opencv-5.1-corners.json")).expect("OpenCV's corners");
    let d: Value = serde_json::from_str(&text).expect("JSON");
    let cols = d["pattern_size_cols_rows"][0].as_u64().expect("cols");
    let (w, h) = (&d["image_size_wh"][0], &d["image_size_wh"][1]);
    let mut images: Vec<(&String, &Value)> = d["images"].as_object().expect("images").iter().collect();
    images.sort_by_key(|(name, _)| *name);
    let images: Vec<Value> = images
        .into_iter()
        .map(|(name, pts)| {
            let n = pts.as_array().expect("corners").len() as u64;
            let labels: Vec<[u64; 2]> = (0..n).map(|i| [i % cols, i / cols]).collect();
            json!({"path": name, "found": true, "complete": true, "width": w, "height": h,
                   "corners": pts, "labels": labels})
        })
        .collect();
    let doc = json!({
        "board": format!("chessboard:{cols}x{}:30mm", d["pattern_size_cols_rows"][1]),
        "source": format!("OpenCV 5.1 corners of ../shared/data/opencv-left ({})", d["detector"].as_str().unwrap_or("")),
        "images": images,
    });
    let out = dir.join("opencv_left_corners.json");
    std::fs::write(&out, serde_json::to_string_pretty(&doc).expect("JSON")).expect("write the corner file");
    out
}
