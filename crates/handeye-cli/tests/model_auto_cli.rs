//! `intrinsics --model auto` on OpenCV's corners of `../shared/data/opencv-left`: the table of
//! candidates and the choice; `--model thin_prism` refused with `--format ros`.

mod common;
#[path = "../../handeye/tests/common/opencv_corners.rs"]
mod opencv_corners;

use common::{handeye, json_stdout};

#[test]
fn intrinsics_model_auto_reports_the_candidates_and_picks_the_simplest_that_fits() {
    let Some(left) = common::shared_data("opencv-left") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let corners = opencv_corners::opencv_left_corner_file(&left, dir.path())
        .to_string_lossy()
        .into_owned();
    let doc = json_stdout(&[
        "intrinsics",
        "--board",
        "chessboard:9x6:30mm",
        "--corners",
        &corners,
        "--model",
        "auto",
        "--cross-validate=6",
        "--json",
    ]);
    let s = &doc["model_selection"];
    let rows = s["candidates"].as_array().unwrap();
    let names: Vec<&str> = rows.iter().map(|r| r["model"].as_str().unwrap()).collect();
    // A 640 × 480 camera with f ≈ 536 px sees its corners 37° off the axis: no fisheye candidate.
    assert_eq!(names, ["pinhole", "rational", "thin_prism", "tilted"]);
    eprintln!("{}", serde_json::to_string_pretty(s).unwrap());
    let chosen = s["chosen"].as_str().unwrap();
    // Seen: pinhole, the only candidate whose halves (6 and 7 views of 640 × 480) can be
    // calibrated with σ: the 8-, 12- and 14-coefficient models fail on a half (rank-deficient,
    // or a corner that cannot be undistorted) and are listed as failed with the reason.
    assert_eq!(chosen, "pinhole");
    let i = names.iter().position(|n| *n == chosen).unwrap();
    assert_eq!(rows[i]["verdict"], "chosen");
    // Every simpler candidate is significantly worse than the best; the chosen one is not.
    for r in &rows[..i] {
        assert_eq!(r["verdict"], "significantly worse", "{r}");
        assert!(r["t"].as_f64().unwrap() > 2.0, "{r}");
    }
    assert!(rows[i]["t"].as_f64().is_none_or(|t| t <= 2.0));
    for r in rows {
        match (r["cv_rms_px"].as_f64(), r["rms_px"].as_f64()) {
            (Some(cv), Some(fit)) => assert!(cv > fit * 0.9, "{r}"),
            _ => assert!(r["verdict"].as_str().unwrap().starts_with("failed: "), "{r}"),
        }
    }
    // The document is the chosen model's calibration, with its cross-validation.
    let model = ::handeye::camera::DistortionModel::from_name(chosen).unwrap();
    assert_eq!(doc["distortion_model"], model.file_name());
    assert_eq!(doc["dist_coeffs"].as_array().unwrap().len(), model.len());
    assert_eq!(doc["cross_validation"]["halvings"], 6);
}

#[test]
fn thin_prism_cannot_be_written_as_ros_camera_info() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c.yaml");
    let run = handeye()
        .args([
            "intrinsics",
            "--board",
            "chessboard:9x6:30mm",
            "--corners",
            "missing.json",
            "--model",
            "thin_prism",
            "--format",
            "ros",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{err}");
    assert!(err.contains("--format") && err.contains("ROS"), "{err}");
    assert!(!out.exists());
}

/// `--board-warp`: the deflection with its σ and the extent of the board points in the JSON
/// (a 9 × 6 board of 30 mm squares spans 240 × 150 mm; on OpenCV's corners, 0.4 px RMS, seen
/// 0.57 ± 0.53 and −0.16 ± 0.11 mm), none without it; with `--model auto`
/// each candidate also with the deflection.
#[test]
fn intrinsics_board_warp_reports_the_deflection() {
    let Some(left) = common::shared_data("opencv-left") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let corners = opencv_corners::opencv_left_corner_file(&left, dir.path())
        .to_string_lossy()
        .into_owned();
    let args = [
        "intrinsics",
        "--board",
        "chessboard:9x6:30mm",
        "--corners",
        &corners,
        "--json",
    ];
    assert!(json_stdout(&args).get("board_warp").is_none());
    let doc = json_stdout(&[&args[..], &["--board-warp"]].concat());
    let w = &doc["board_warp"];
    assert_eq!(w["extent_mm"], serde_json::json!([0.0, 240.0, 0.0, 150.0]));
    for i in 0..2 {
        let (d, s) = (
            w["deflection_mm"][i].as_f64().unwrap(),
            w["std_dev_mm"][i].as_f64().unwrap(),
        );
        assert!(d.abs() < 2.0 && s > 0.0 && s < 1.0, "{w}");
    }
    let doc = json_stdout(&[&args[..], &["--board-warp", "--model", "auto", "--cross-validate=4"]].concat());
    let names: Vec<&str> = doc["model_selection"]["candidates"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["model"].as_str().unwrap())
        .collect();
    assert_eq!(&names[..2], ["pinhole", "pinhole + board_warp"]);
    let out = handeye()
        .args([&args[..5], &["--board-warp"]].concat())
        .output()
        .unwrap();
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("board deflection  w_x"));
}
