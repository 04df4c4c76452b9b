//! The `--json` of `axxb`, `axyb`, `verify`, `detect`, `intrinsics`, `board-pose` and `simulate` is the
//! serialization of its library type: each output deserializes into the type (unknown fields
//! refused) and serializes back to the same document, key for key and number for number.

mod common;
use common::shared_data;

use std::path::Path;

use handeye::board::output::CornerFileOut;
use handeye::camera::output::{BoardPosesOut, IntrinsicsOut};
use handeye::motion::output::{MethodOut, MotionCalibrationOut, VerificationOut};
use handeye::sim::output::{MonteCarloOut, SimulatedOut};
use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::Value;

fn ex(path: &str) -> String {
    common::example(path)
}

fn json(args: &[&str]) -> Value {
    common::json_stdout(args)
}

/// `doc` read strictly as `T`, and `T` written back is `doc`.
fn typed<T: Serialize + DeserializeOwned>(what: &str, doc: &Value) -> T {
    let t: T = serde_json::from_value(doc.clone()).unwrap_or_else(|e| panic!("{what}: not its type: {e}"));
    let back = serde_json::to_value(&t).expect("serialize");
    assert!(
        &back == doc,
        "{what}: the type writes another document:\n{back}\nvs\n{doc}"
    );
    t
}

#[test]
fn a_field_the_type_does_not_know_is_refused() {
    let mut doc = json(&["axxb", "--pairs", &ex("axxb/pairs.json"), "--json"]);
    doc["checks"]["extra"] = Value::from(1);
    assert!(serde_json::from_value::<MotionCalibrationOut>(doc).is_err());
}

#[test]
fn axxb_and_axyb_write_their_library_type() {
    let pairs = ex("axxb/pairs.json");
    let one: MotionCalibrationOut = typed("axxb", &json(&["axxb", "--pairs", &pairs, "--json"]));
    assert_eq!(one.result_method, "nonlinear");
    assert!(
        one.x().is_some_and(|x| x.covariance.is_some()),
        "X carries its covariance"
    );
    assert!(one.methods.is_none());
    let metres: MotionCalibrationOut = typed(
        "axxb park m",
        &json(&[
            "axxb",
            "--pairs",
            &ex("axxb/pairs.csv"),
            "--method",
            "park",
            "--units",
            "m",
            "--json",
        ]),
    );
    assert_eq!(metres.units.name(), "m");
    for command in ["axxb", "axyb"] {
        let all: MotionCalibrationOut = typed(
            command,
            &json(&[command, "--pairs", &pairs, "--method", "all", "--json"]),
        );
        assert_eq!(all.method, "all");
        let methods = all.methods.expect("every method");
        assert!(methods.len() >= 3, "{command}: {methods:?}");
        assert!(methods.values().all(|m| matches!(m, MethodOut::Solved(_))));
        assert!(all.disagreement.is_some());
    }
}

#[test]
fn simulate_writes_its_library_types() {
    let study: MonteCarloOut = typed(
        "simulate --trials",
        &json(&["simulate", "--trials", "1", "--stations", "2", "--json"]),
    );
    let two = study
        .settings
        .iter()
        .find(|s| s.configurations == 2 && s.route == "axxb");
    assert!(
        two.is_some_and(|s| s.solved == 0 && s.rotation_deg.is_none()),
        "{two:?}"
    );
    let dir = tempfile::tempdir().expect("tmp");
    let out = dir.path().join("cell");
    let folder: SimulatedOut = typed(
        "simulate --out",
        &json(&[
            "simulate",
            "--out",
            &out.to_string_lossy(),
            "--corners",
            "0.1",
            "--json",
        ]),
    );
    assert!(folder.files.iter().any(|f| f == "project.toml"), "{:?}", folder.files);
}

fn s(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

#[test]
fn the_image_commands_write_their_library_types() {
    let Some(dir) = shared_data("opencv-left") else { return };
    let images: Vec<String> = [1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14]
        .iter()
        .map(|i| s(&dir.join(format!("left{i:02}.jpg"))))
        .collect();
    let board = ["--board", "chessboard:9x6:30mm"];
    let mut args = vec!["detect", "--json"];
    args.extend(board);
    args.extend(images[..2].iter().map(String::as_str));
    let corners: CornerFileOut = typed("detect", &json(&args));
    assert_eq!(corners.images.len(), 2);
    let tmp = tempfile::tempdir().expect("tmp");
    let camera = s(&tmp.path().join("camera.json"));
    let mut args = vec!["intrinsics", "--json", "--out", &camera];
    args.extend(board);
    args.extend(images.iter().map(String::as_str));
    let intrinsics: IntrinsicsOut = typed("intrinsics", &json(&args));
    assert_eq!(intrinsics.per_view.len(), 13);
    let mut args = vec!["board-pose", "--json", "--camera", &camera];
    args.extend(board);
    args.extend(images[..2].iter().map(String::as_str));
    let poses: BoardPosesOut = typed("board-pose", &json(&args));
    assert!(poses.images.iter().all(|i| i.camera_from_board.is_some()));
}

#[test]
fn verify_writes_its_library_type() {
    let args = [
        "verify",
        "--static",
        &ex("axxb/static_flange_from_camera.json"),
        "--pairs",
        &ex("axxb/pairs.json"),
        "--json",
    ];
    let v: VerificationOut = typed("verify", &json(&args));
    assert_eq!(
        (v.traditional.parent.as_str(), v.traditional.child.as_str()),
        ("flange", "camera")
    );
    // The example's static result is the truth to 1 µm; the AX=XB result is within a few mm.
    assert!(
        v.static_minus_traditional.rotation_deg < 0.5,
        "{:?}",
        v.static_minus_traditional
    );
    assert!(
        v.static_minus_traditional.translation_norm < 0.01,
        "{:?}",
        v.static_minus_traditional
    );
    assert!(v.consistent && v.residuals.pairs.len() >= 10);
}
