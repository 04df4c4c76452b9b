//! The `--json` of fit, frame, register, average, compare, invert, convert, fk, static and
//! paper is the serialization of its library type: each is read strictly into the type (read,
//! written again, and compared with what was printed, so an unknown or missing key fails), on
//! the files in `examples/`. And a value that would overflow never comes out as `null`.

mod common;
use common::handeye;

use handeye::io::estimates::{AverageOut, CompareOut, ConvertedOut, EstimateOut};
use handeye::io::output::StaticChainOut;
use handeye::measure::output::{BlockOut, FitOut, FlangeOut, FrameOut, RegistrationOut};
use handeye::paper::output::PaperOut;
use handeye::robot::output::ForwardOut;
use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::Value;

fn ex(path: &str) -> String {
    common::example(path)
}

fn stdout(args: &[&str]) -> Value {
    common::json_stdout(args)
}

/// The printed document read into `T`; `T` written again is the printed document.
fn typed<T: Serialize + DeserializeOwned>(args: &[&str]) -> T {
    let printed = stdout(args);
    let t: T = serde_json::from_value(printed.clone()).unwrap_or_else(|e| panic!("handeye {args:?}: {e}"));
    let again = serde_json::to_value(&t).expect("serialize");
    assert_eq!(
        again, printed,
        "handeye {args:?}: the type does not hold exactly what was printed"
    );
    t
}

fn measure(f: &str) -> String {
    ex(&format!("measure/{f}"))
}

fn paper(f: &str) -> String {
    ex(&format!("paper/{f}"))
}

#[test]
fn fits_are_fit_out() {
    let ring = measure("flange.csv#cylinder");
    for (shape, file) in [
        ("sphere", measure("ball.txt")),
        ("plane", measure("block.csv#primary")),
        ("cylinder", ring.clone()),
        ("circle", ring.clone()),
        ("cone", ring),
    ] {
        let f: FitOut = typed(&["fit", shape, &file, "--json"]);
        assert_eq!(f.file, file);
        assert_eq!(f.report.residuals.len(), f.report.points);
    }
    let f: FitOut = typed(&[
        "fit",
        "plane",
        &measure("block.csv#primary"),
        "--robust",
        "--sigma",
        "0.05",
        "--json",
    ]);
    assert!(f.report.parameter_covariance.is_some());
}

#[test]
fn frames_are_frame_out() {
    let (p, s, t) = (
        measure("block.csv#primary"),
        measure("block.csv#secondary"),
        measure("block.csv#tertiary"),
    );
    let b: FrameOut<BlockOut> = typed(&[
        "frame",
        "block",
        "--primary",
        &p,
        "--secondary",
        &s,
        "--tertiary",
        &t,
        "--sigma",
        "0.05",
        "--json",
    ]);
    assert_eq!(b.frame.name(), "tracker_from_world");
    assert!(b.frame.0.covariance.is_some() && b.sigma == Some(0.05));
    let (face, cyl, pin) = (
        measure("flange.csv#face"),
        measure("flange.csv#cylinder"),
        measure("flange.csv#pin"),
    );
    let f: FrameOut<FlangeOut> = typed(&[
        "frame",
        "flange",
        "--face",
        &face,
        "--cylinder",
        &cyl,
        "--x-ref",
        &pin,
        "--json",
    ]);
    assert_eq!(f.frame.name(), "tracker_from_flange");
    assert!(f.details.x_ref.hole.is_some());
    let r: FrameOut<RegistrationOut> = typed(&[
        "frame",
        "board",
        "--board",
        &measure("board.yaml"),
        "--points",
        &measure("board_probed.csv"),
        "--json",
    ]);
    assert_eq!(r.frame.name(), "tracker_from_board");
    let r: FrameOut<RegistrationOut> = typed(&[
        "register",
        "--reference",
        &measure("markers_flange.csv"),
        "--measured",
        &measure("markers_measured.txt"),
        "--parent",
        "optical",
        "--child",
        "flange",
        "--json",
    ]);
    assert_eq!(r.frame.name(), "optical_from_flange");
    assert!(!r.details.residuals.is_empty());
}

#[test]
fn transform_commands_are_their_types() {
    let a: AverageOut = typed(&["average", &paper("estimates.json"), "--json"]);
    assert_eq!(a.mean.frames(), Some(("flange", "camera")));
    let c: CompareOut = typed(&[
        "compare",
        &paper("table2.json#static"),
        &paper("table2.json#traditional"),
        "--json",
    ]);
    assert!(c.translation_norm > 0.0);
    let i: EstimateOut = typed(&["invert", &paper("tracker_from_flange.json"), "--json"]);
    assert_eq!(i.frames(), Some(("flange", "tracker")));
    for to in ["matrix", "rotvec", "quaternion_xyzw", "euler:ZYX", "kuka"] {
        let v: ConvertedOut = typed(&["convert", &paper("tracker_from_flange.json"), "--to", to, "--json"]);
        assert_eq!(v.parent.as_deref(), Some("tracker"));
    }
    let f: ForwardOut = typed(&[
        "fk",
        "--robot",
        "ur5e",
        "--joints",
        &ex("axxb/ur5e_joints.csv"),
        "--degrees",
        "--json",
    ]);
    assert!(!f.transforms.is_empty() && f.transforms[0].transform.parent == "base");
    let p: PaperOut = typed(&["paper", "--json"]);
    assert_eq!(p.eq12.len(), 3);
    let s: StaticChainOut = typed(&[
        "static",
        "--tracker-from-flange",
        &paper("tracker_from_flange.json"),
        "--tracker-from-world",
        &paper("tracker_from_world.json"),
        "--world-from-board",
        &paper("world_from_board.yaml"),
        "--camera-from-board",
        &paper("camera_from_board.json"),
        "--json",
    ]);
    assert_eq!(s.inputs.len(), 4);
}

#[test]
fn frameless_inputs_give_a_transform_without_frames() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("t.json");
    std::fs::write(&f, r#"{"translation": [1, 2, 3], "rotvec": [0.1, 0.2, 0.3]}"#).unwrap();
    let i: EstimateOut = typed(&["invert", f.to_str().unwrap(), "--json"]);
    assert_eq!(i.frames(), None);
    let v = stdout(&["invert", f.to_str().unwrap(), "--json"]);
    assert!(v.get("parent").is_none() && v.get("matrix").is_some(), "{v}");
}

#[test]
fn huge_translations_never_print_null() {
    // The readers refuse lengths beyond ±1e7 mm (exit 2, naming the field): ±1.7e308 never
    // reaches a result, so neither `null` nor `inf` can be printed.
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, x: &str| {
        let p = dir.path().join(name);
        std::fs::write(
            &p,
            format!(r#"{{"parent": "a", "child": "b", "translation": [{x}, 0, 0], "rotvec": [0, 0, 0]}}"#),
        )
        .unwrap();
        p.to_string_lossy().into_owned()
    };
    let (big, small) = (write("big.json", "1.7e308"), write("small.json", "-1.7e308"));
    for args in [
        vec!["compare", &big, &small, "--json"],
        vec!["average", &big, &small, "--json"],
    ] {
        let out = handeye().args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            out.stdout.is_empty(),
            "{args:?} printed {}",
            String::from_utf8_lossy(&out.stdout)
        );
        assert!(
            err.contains("big.json") && err.contains("translation"),
            "{args:?}: {err}"
        );
    }
    // The largest accepted translations (1e7 mm) stay finite through compare and average.
    let (a, b) = (write("a.json", "1e7"), write("b.json", "-1e7"));
    let c: CompareOut = typed(&["compare", &a, &b, "--json"]);
    assert_eq!(c.translation_norm, 2e7);
    let m: AverageOut = typed(&["average", &a, &b, "--json"]);
    assert_eq!(m.mean.0.translation, [0.0, 0.0, 0.0]);
}
