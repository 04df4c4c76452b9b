//! End-to-end tests of `detect`, `intrinsics` and `board-pose` on the real images of
//! `../shared/data` (skipped with a notice where it is absent, required under CI=true).

mod common;
use common::{handeye, shared_data};

use std::path::{Path, PathBuf};

use serde_json::Value;

fn s(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

fn example(name: &str) -> String {
    s(&Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/paper")
        .join(name))
}

#[test]
fn detect_keys_results_by_path_and_reports_bad_images() {
    let Some(dir) = shared_data("visp-franka-eye-in-hand") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let bad = tmp.path().join("truncated.png");
    let bytes = std::fs::read(dir.join("franka_image-2.png")).unwrap();
    std::fs::write(&bad, &bytes[..bytes.len() / 3]).unwrap();
    let overlay = tmp.path().join("overlay");
    std::fs::create_dir(&overlay).unwrap();
    let out = handeye()
        .args([
            "detect",
            "--board",
            "chessboard:9x6",
            "--json",
            "--overlay",
            &s(&overlay),
        ])
        .arg(dir.join("franka_image-1.png"))
        .arg(&bad)
        .arg(dir.join("franka_image-3.png"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("truncated.png"), "{stderr}");
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    let images = doc["images"].as_array().unwrap();
    assert_eq!(images.len(), 3);
    assert!(images[0]["path"].as_str().unwrap().ends_with("franka_image-1.png"));
    assert_eq!(images[0]["found"], true);
    assert_eq!(images[0]["corners"].as_array().unwrap().len(), 54);
    assert_eq!(
        (images[0]["width"].as_u64(), images[0]["height"].as_u64()),
        (Some(640), Some(480))
    );
    assert_eq!(images[1]["found"], false);
    assert!(images[1]["error"].as_str().unwrap().contains("truncated.png"));
    assert!(images[2]["path"].as_str().unwrap().ends_with("franka_image-3.png"));
    assert_eq!(images[2]["found"], true);
    // Exit 2 writes nothing (docs/checks.md, "Outputs"): no overlay either.
    assert_eq!(std::fs::read_dir(&overlay).unwrap().count(), 0);
    // Without the bad image the overlays of both images are written.
    let ok = handeye()
        .args(["detect", "--board", "chessboard:9x6", "--overlay", &s(&overlay)])
        .arg(dir.join("franka_image-1.png"))
        .arg(dir.join("franka_image-3.png"))
        .output()
        .unwrap();
    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
    assert!(overlay.join("franka_image-1.png").is_file() && overlay.join("franka_image-3.png").is_file());
    // A wrong board size: a clear message, exit code 1.
    let out = handeye()
        .args(["detect", "--board", "chessboard:8x6"])
        .arg(dir.join("franka_image-1.png"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stdout).contains("does not fit the board"));
}

#[test]
fn a_truncated_jpeg_is_refused_not_decoded_half_grey() {
    let Some(dir) = shared_data("opencv-left") else { return };
    let tmp = tempfile::tempdir().unwrap();
    let cut = tmp.path().join("left01-14k.jpg");
    let bytes = std::fs::read(dir.join("left01.jpg")).unwrap();
    std::fs::write(&cut, &bytes[..14_000]).unwrap();
    let out = handeye()
        .args(["detect", "--board", "chessboard:9x6"])
        .arg(&cut)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("left01-14k.jpg") && stderr.contains("truncated"),
        "{stderr}"
    );
}

#[test]
fn intrinsics_then_board_pose_then_static() {
    let Some(dir) = shared_data("opencv-left") else { return };
    let tmp = tempfile::tempdir().unwrap();
    let camera = tmp.path().join("camera.json");
    let mut images: Vec<PathBuf> = (1..=9).map(|i| dir.join(format!("left0{i}.jpg"))).collect();
    images.extend((11..=14).map(|i| dir.join(format!("left{i}.jpg"))));
    let out = handeye()
        .args([
            "intrinsics",
            "--board",
            "chessboard:9x6:30mm",
            "--json",
            "--out",
            &s(&camera),
        ])
        .args(&images)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(doc["rms_px"].as_f64().unwrap() < 0.25);
    assert_eq!(doc["per_view"].as_array().unwrap().len(), 13);
    assert!(doc["per_view"][1]["path"].as_str().unwrap().ends_with("left02.jpg"));
    assert_eq!(doc["image_size"], serde_json::json!([640, 480]));
    assert!(doc["std_dev"]["fx"].as_f64().unwrap() > 0.0);
    // The --json output is itself a camera file, as is --out.
    let from_stdout = tmp.path().join("stdout.json");
    std::fs::write(&from_stdout, &out.stdout).unwrap();
    let poses = tmp.path().join("poses.json");
    for cam in [&camera, &from_stdout] {
        let out = handeye()
            .args([
                "board-pose",
                "--board",
                "chessboard:9x6:30mm",
                "--camera",
                &s(cam),
                "--json",
                "--out",
                &s(&poses),
            ])
            .arg(dir.join("left01.jpg"))
            .arg(dir.join("left03.jpg"))
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
        let first = &doc["images"][0];
        assert!(first["rms_px"].as_f64().unwrap() < 0.3);
        assert_eq!(first["camera_from_board"]["parent"], "camera");
        assert_eq!(
            first["camera_from_board"]["covariance"]["values"]
                .as_array()
                .unwrap()
                .len(),
            6
        );
    }
    // The poses feed `handeye static` directly.
    let out = handeye()
        .args(["static", "--tracker-from-flange", &example("tracker_from_flange.json")])
        .args(["--tracker-from-world", &example("tracker_from_world.json")])
        .args(["--world-from-board", &example("world_from_board.yaml")])
        .args(["--camera-from-board", &format!("{}#left03.jpg", s(&poses))])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn bad_camera_files_and_too_few_views_exit_2_naming_the_file() {
    let Some(dir) = shared_data("visp-franka-eye-in-hand") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let camera = tmp.path().join("camera.yaml");
    std::fs::write(
        &camera,
        "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ndistortion_coefficients: [0, 0, 0, 0, 0]\n",
    )
    .unwrap();
    let out_file = tmp.path().join("pose.json");
    let out = handeye()
        .args([
            "board-pose",
            "--board",
            "chessboard:9x6:23.6mm",
            "--camera",
            &s(&camera),
            "--out",
            &s(&out_file),
        ])
        .arg(dir.join("franka_image-1.png"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("camera.yaml") && stderr.contains("camera_matrix"),
        "{stderr}"
    );
    assert!(!out_file.exists());
    let out = handeye()
        .args(["intrinsics", "--board", "chessboard:9x6:23.6mm"])
        .arg(dir.join("franka_image-1.png"))
        .arg(dir.join("franka_image-2.png"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("at least 3"));
    // The square size is needed for intrinsics.
    let out = handeye()
        .args(["intrinsics", "--board", "chessboard:9x6"])
        .arg(dir.join("franka_image-1.png"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("square"));
}

/// `intrinsics --cross-validate K` adds the split-half cross-validation to the JSON and the text;
/// the default σ are the view-clustered ones, `--covariance gaussian` gives OpenCV's.
#[test]
fn intrinsics_cross_validates_its_sigma() {
    let Some(dir) = shared_data("opencv-left") else { return };
    let mut images: Vec<PathBuf> = (1..=9).map(|i| dir.join(format!("left0{i}.jpg"))).collect();
    images.extend((11..=14).map(|i| dir.join(format!("left{i}.jpg"))));
    let run = |extra: &[&str]| {
        let out = handeye()
            .args(["intrinsics", "--board", "chessboard:9x6:30mm"])
            .args(extra)
            .args(&images)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8(out.stdout).unwrap()
    };
    let doc: Value = serde_json::from_str(&run(&["--json", "--cross-validate=4"])).unwrap();
    assert_eq!(doc["std_dev_model"], "view_clustered");
    let cv = &doc["cross_validation"];
    assert_eq!(cv["halvings"], 4);
    assert_eq!(cv["covariance"], "view_clustered");
    assert_eq!(cv["halves"].as_array().unwrap().len(), 4);
    let names: Vec<&str> = cv["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    assert_eq!(names[..4], ["fx", "fy", "cx", "cy"]);
    assert!(cv["verdict"]["text"].as_str().unwrap().contains("σ"));
    let gaussian: Value = serde_json::from_str(&run(&["--json", "--covariance", "gaussian"])).unwrap();
    assert_eq!(gaussian["std_dev_model"], "gaussian");
    assert!(gaussian.get("cross_validation").is_none());
    assert_ne!(gaussian["std_dev"]["cx"], doc["std_dev"]["cx"]);
    let text = run(&["--cross-validate"]);
    assert!(text.contains("split-half cross-validation, 10 halvings"), "{text}");
    assert!(text.contains("projection difference"), "{text}");
}
