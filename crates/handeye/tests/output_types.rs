//! The typed documents of the motion, camera, board and simulation commands survive a round trip
//! (serialize, deserialize, equal) and hold only finite numbers.

use std::path::PathBuf;

use handeye::io::{ReadOptions, check_finite_document};
use handeye::motion::output::{MethodOut, MotionCalibrationOut};
use handeye::motion::{AxxbMethod, CalibrateOptions, ImportFormat, Selection, calibrate_axxb, read_pose_set};
use serde::Serialize;
use serde::de::DeserializeOwned;

fn round_trip<T: Serialize + DeserializeOwned + PartialEq + std::fmt::Debug>(doc: &T) {
    check_finite_document(doc).expect("finite");
    let text = serde_json::to_string(doc).expect("serialize");
    let back: T = serde_json::from_str(&text).expect("deserialize");
    assert_eq!(&back, doc);
    assert_eq!(serde_json::to_string(&back).expect("serialize again"), text);
}

fn example(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/axxb")
        .join(name)
}

#[test]
fn an_axxb_calibration_round_trips_with_its_numbers() {
    let file = read_pose_set(
        &example("pairs.json"),
        ImportFormat::PosePairs,
        None,
        &ReadOptions::default(),
    )
    .expect("pairs");
    let set = file.set;
    let options = CalibrateOptions::default();
    for (selection, all) in [(Selection::One(AxxbMethod::Nonlinear), false), (Selection::All, true)] {
        let cal = calibrate_axxb(&set, selection, &options, None).expect("calibrate");
        let doc = MotionCalibrationOut::new(&set, &cal, all, &[], set.unit).expect("document");
        round_trip(&doc);
        // The document's X is the result's, with its covariance.
        let x = doc.x().expect("X");
        assert!((x.se3_mm().translation - cal.solution.x.translation).norm() < 1e-9);
        assert_eq!(x.covariance.is_some(), cal.solution.covariance.is_some());
        assert_eq!(doc.residuals.pairs.len(), cal.solution.consistency.pairs.len());
        assert_eq!(doc.methods.as_ref().map(|m| m.len()), all.then_some(cal.outcomes.len()));
        if let Some(MethodOut::Solved(m)) = doc.methods.as_ref().and_then(|m| m.get("tsai")) {
            assert!(m.flange_from_camera.is_some() && m.base_from_camera.is_none());
        }
    }
}

#[test]
fn map_messages_reaches_the_likely_cause_and_the_methods_errors() {
    let file = read_pose_set(
        &example("pairs.json"),
        ImportFormat::PosePairs,
        None,
        &ReadOptions::default(),
    )
    .expect("pairs");
    let cal = calibrate_axxb(&file.set, Selection::All, &CalibrateOptions::default(), None).expect("calibrate");
    let mut doc = MotionCalibrationOut::new(&file.set, &cal, true, &[], file.set.unit).expect("document");
    doc.consistency_test.likely_cause = Some("set Options::x".into());
    doc.methods.as_mut().expect("methods").insert(
        "broken".into(),
        MethodOut::Failed {
            error: "Options::x".into(),
        },
    );
    doc.map_messages(&|t: &str| t.replace("Options::x", "--x"));
    assert_eq!(doc.consistency_test.likely_cause.as_deref(), Some("set --x"));
    assert_eq!(
        doc.methods.expect("methods")["broken"],
        MethodOut::Failed { error: "--x".into() }
    );
}

#[cfg(feature = "images")]
#[test]
fn a_monte_carlo_summary_round_trips_without_nan() {
    use handeye::sim::monte_carlo::{MonteCarloOptions, RENDERED_CORNER_SIGMA_PX, monte_carlo};
    use handeye::sim::output::MonteCarloOut;
    use handeye::sim::{Preset, Views};
    let options = MonteCarloOptions {
        preset: Preset::Paper,
        trials: 1,
        seed: 1,
        views: Views::Corners {
            sigma_px: RENDERED_CORNER_SIGMA_PX,
        },
        stations: vec![2, 3],
        scratch: None,
    };
    let report = monte_carlo(&options, &|_| {}).expect("study");
    let doc = MonteCarloOut::new(&report, 0.5);
    round_trip(&doc);
    // Two stations cannot be solved: no statistics rather than NaN.
    let two = doc
        .settings
        .iter()
        .find(|s| s.route == "axxb" && s.configurations == 2)
        .expect("setting");
    assert_eq!(two.solved, 0);
    assert!(two.rotation_deg.is_none() && two.empirical_sigma_translation_mm.is_none());
    assert!(doc.static_route.as_ref().is_some_and(|s| s.rotation_deg.is_some()));
}

#[cfg(feature = "images")]
#[test]
fn a_corner_file_round_trips() {
    use handeye::board::output::CornerFileOut;
    use handeye::board::{BoardCorner, BoardDetection, BoardSpec, DetectStatus};
    let board: BoardSpec = "chessboard:3x2:10mm".parse().expect("board");
    let corners: Vec<BoardCorner> = (0..6)
        .map(|i| BoardCorner {
            col: i % 3,
            row: i / 3,
            position: nalgebra::Point2::new(100.0 + 20.0 * (i % 3) as f64, 50.0 + 20.0 * (i / 3) as f64),
            covariance: None,
        })
        .collect();
    let found = BoardDetection {
        path: "a.png".into(),
        status: DetectStatus::Found,
        width: 640,
        height: 480,
        corners: corners[..4].to_vec(),
        complete: false,
        ambiguous: false,
        sharpness_px: Some(f64::NAN),
        detected_corners: 4,
        noise_sigma: Some(1.5),
    };
    let missing = BoardDetection {
        path: "b.png".into(),
        status: DetectStatus::NotFound("no corners".into()),
        corners: Vec::new(),
        noise_sigma: None,
        ..found.clone()
    };
    let doc = CornerFileOut::new(&board, &[found, missing]);
    round_trip(&doc);
    let a = &doc.images[0];
    assert_eq!(
        a.labels.as_ref().map(Vec::len),
        Some(4),
        "a partial board has its labels"
    );
    assert_eq!(a.sharpness_px, None, "a measure that is not finite is unknown");
    assert_eq!(doc.images[1].reason.as_deref(), Some("no corners"));
}
