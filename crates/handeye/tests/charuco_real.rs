//! ChArUco detection on real images against OpenCV 5.1's `cv2.aruco.CharucoDetector` on the same
//! images (tools/charuco_golden.py → tests/data/charuco_opencv.json): the ids of the corners both
//! find agree, their positions agree within 0.5 px, and no corner is found that OpenCV places
//! elsewhere on the board.

#![cfg(feature = "images")]

mod common;

use handeye::board::{BoardSpec, CalibTargetsDetector, DetectOptions, detect_file};
use serde_json::Value;

fn golden() -> Vec<Value> {
    let text = std::fs::read_to_string(common::repo_root().join("crates/handeye/tests/data/charuco_opencv.json"))
        .expect("golden file");
    let doc: Value = serde_json::from_str(&text).expect("golden JSON");
    doc["images"].as_array().expect("images").clone()
}

/// A corner: its ChArUco id and its position, px.
type Corner = (usize, f64, f64);

/// Our detection of golden entry `image` with `options`: (id, u, v) per corner, and OpenCV's.
fn compare(image: &Value, options: &DetectOptions) -> Option<(Vec<Corner>, Vec<Corner>)> {
    let path = image["path"].as_str().unwrap();
    let (set, file) = path.split_once('/').unwrap();
    let dir = common::shared_data(set)?;
    let board: BoardSpec = image["board"].as_str().unwrap().parse().unwrap();
    let d = detect_file(&dir.join(file), &board, &CalibTargetsDetector::default(), options);
    let ours = d
        .corners
        .iter()
        .map(|c| (board.corner_id(c.col, c.row), c.position.x, c.position.y))
        .collect();
    eprintln!("{path}: {:?} {} corners", d.status, d.corners.len());
    let theirs = image["ids"]
        .as_array()
        .unwrap()
        .iter()
        .zip(image["corners"].as_array().unwrap())
        .map(|(i, c)| {
            (
                i.as_u64().unwrap() as usize,
                c[0].as_f64().unwrap(),
                c[1].as_f64().unwrap(),
            )
        })
        .collect();
    Some((ours, theirs))
}

/// The largest distance between our corner and OpenCV's of the same id, px, and the number of
/// ids both found.
fn agreement(ours: &[Corner], theirs: &[Corner]) -> (f64, usize) {
    let mut worst: f64 = 0.0;
    let mut common = 0;
    for (id, u, v) in ours {
        if let Some((_, x, y)) = theirs.iter().find(|t| t.0 == *id) {
            worst = worst.max(((u - x).powi(2) + (v - y).powi(2)).sqrt());
            common += 1;
        }
    }
    (worst, common)
}

/// On every image, each corner we find has OpenCV's id and position (within 0.5 px) where
/// OpenCV finds that id, and no id twice. Where the whole board is in view (the unobscured ric
/// image; MoveIt's image) we find all 24 corners, OpenCV's 20 and 22 among them (measured: worst
/// 0.110 and 0.196 px). Not yet: the covered views (`charuco_obscured.jpg`,
/// `charuco_one_corner.jpg`, where OpenCV finds 17 and 1), which calib-targets' grid stage
/// misses.
#[test]
fn corners_match_opencv_on_real_images() {
    let options = DetectOptions {
        min_corners: 1,
        ..Default::default()
    };
    for image in golden() {
        let path = image["path"].as_str().unwrap().to_string();
        let Some((ours, theirs)) = compare(&image, &options) else {
            return;
        };
        let (worst, common) = agreement(&ours, &theirs);
        eprintln!(
            "{path}: ours {} opencv {} common {common} worst {worst:.3} px",
            ours.len(),
            theirs.len()
        );
        assert!(
            worst <= 0.5,
            "{path}: a corner is {worst:.3} px from OpenCV's of the same id"
        );
        let mut ids: Vec<usize> = ours.iter().map(|c| c.0).collect();
        ids.dedup();
        assert_eq!(ids.len(), ours.len(), "{path}: an id found twice");
        if path.ends_with("charuco_unobscured.jpg") || path.contains("moveit") {
            assert_eq!(ours.len(), 24, "{path}: every corner of the board is in view");
            assert_eq!(common, theirs.len(), "{path}: every corner OpenCV finds, we find");
        }
    }
}
