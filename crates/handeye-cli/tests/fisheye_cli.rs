//! `intrinsics --model fisheye` and `intrinsics --corners` end to end, against OpenCV 5.1's
//! `cv2.fisheye.calibrate` on the same corners (crates/handeye/tests/data/fisheye_opencv_left.json).

mod common;
#[path = "../../handeye/tests/common/opencv_corners.rs"]
mod opencv_corners;

use std::path::Path;

use common::{handeye, json_stdout};

fn data(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../handeye/tests/data")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

#[test]
fn intrinsics_fisheye_from_a_corner_file() {
    let golden: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(data("fisheye_opencv_left.json")).unwrap()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fisheye.yaml");
    let Some(left) = common::shared_data("opencv-left") else {
        return;
    };
    let corner_dir = tempfile::tempdir().unwrap();
    let corners = opencv_corners::opencv_left_corner_file(&left, corner_dir.path())
        .to_string_lossy()
        .into_owned();
    let doc = json_stdout(&[
        "intrinsics",
        "--board",
        "chessboard:9x6:30mm",
        "--corners",
        &corners,
        "--model",
        "fisheye",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(doc["distortion_model"], "equidistant");
    assert_eq!(doc["dist_coeffs"].as_array().unwrap().len(), 4);
    assert_eq!(doc["per_view"].as_array().unwrap().len(), 13);
    let rms = doc["rms_px"].as_f64().unwrap();
    assert!((rms - golden["rms_px"].as_f64().unwrap()).abs() < 1e-6, "{rms}");
    let fx = doc["camera_matrix"][0][0].as_f64().unwrap();
    assert!((fx - golden["fx"].as_f64().unwrap()).abs() < 1e-3, "{fx}");
    let yaml = std::fs::read_to_string(&out).unwrap();
    assert!(
        yaml.contains("cols: 4") && yaml.contains("distortion_model: equidistant"),
        "{yaml}"
    );
    // `--rational` stays an alias of `--model rational`.
    let run = handeye()
        .args([
            "intrinsics",
            "--board",
            "chessboard:9x6:30mm",
            "--corners",
            &corners,
            "--rational",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let rational: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(rational["distortion_model"], "rational_polynomial");
}

#[test]
fn intrinsics_refuses_conflicting_inputs() {
    let Some(left) = common::shared_data("opencv-left") else {
        return;
    };
    let corner_dir = tempfile::tempdir().unwrap();
    let corners = opencv_corners::opencv_left_corner_file(&left, corner_dir.path())
        .to_string_lossy()
        .into_owned();
    for args in [
        vec![
            "intrinsics",
            "--board",
            "chessboard:9x6:30mm",
            "--corners",
            &corners,
            "--rational",
            "--model",
            "fisheye",
        ],
        vec![
            "intrinsics",
            "--board",
            "chessboard:9x6:30mm",
            "--corners",
            &corners,
            "a.png",
        ],
        vec![
            "intrinsics",
            "--board",
            "chessboard:9x6:30mm",
            "--corners",
            &corners,
            "--model",
            "kb8",
        ],
        vec!["intrinsics", "--board", "chessboard:9x6:30mm"],
    ] {
        handeye().args(&args).assert().code(2);
    }
    // A missing corner file names itself.
    let out = handeye()
        .args([
            "intrinsics",
            "--board",
            "chessboard:9x6:30mm",
            "--corners",
            "no-such-corners.json",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no-such-corners.json"));
}
