//! Rehearsing a plan (`simulate --plan`): a plan of the UR5e test cell is written by
//! `plan_files`, read back by `read_plan` and simulated by `rehearse`; AX=XB on the rehearsal's
//! pose-pairs file recovers the simulator's true X (read from its `ground_truth.json`) with the
//! spread the plan predicts. Bad plan files are refused naming the file and the field.
#![cfg(feature = "images")]

use std::path::Path;

use handeye::camera::camera_json;
use handeye::geometry::{Se3, so3};
use handeye::io::{LengthUnit, ReadOptions, TransformOut};
use handeye::motion::pairs_file::read_pose_pairs;
use handeye::motion::{AxxbMethod, AxxbOptions, Setup, solve_axxb_unchecked};
use handeye::plan::output::{PlanOut, plan_files};
use handeye::plan::rehearse::{RehearsalPairs, RehearsalTruth};
use handeye::plan::{
    PlanFile, PlanNoise, PlanOptions, PlanSources, RehearsalOptions, plan_document, read_plan, rehearse,
};
use handeye::robot::KinematicAccuracy;
use handeye::sim::Views;
use handeye::uncertainty::PoseErrors;
use nalgebra::DMatrix;

#[path = "common/plan_cell.rs"]
mod plan_cell;

/// A plan of 8 stations for the eye-in-hand test cell, written into `dir` with its camera file.
fn written_plan(dir: &Path) -> PlanOut {
    let cell = plan_cell::cell(Setup::EyeInHand);
    let camera = dir.join("camera.json");
    let text = serde_json::to_string_pretty(&camera_json(&cell.camera, None).unwrap()).unwrap();
    std::fs::write(&camera, text).unwrap();
    let options = PlanOptions {
        stations: 8,
        seed: 2,
        candidates: 300,
        random_plans: 10,
        noise: PlanNoise {
            corner_sigma_px: 0.1,
            joint_sigma_deg: 0.005,
        },
        ..PlanOptions::default()
    };
    let sources = PlanSources {
        robot: "ur5e",
        camera: &camera,
    };
    let out = plan_document(&cell, &options, &sources, LengthUnit::Millimetre).unwrap();
    plan_files(&dir.join("plan"), &out, "ur5e", &[]).unwrap();
    out
}

/// X by nonlinear AX=XB from a rehearsal's pairs file, and the true X from its ground truth.
/// With `stated`, the pairs' noise is stated as the plan assumed it (each board pose's
/// covariance, the joint σ through the robot's model); without, `nonlinear` estimates its noise
/// model from the stations (what `handeye axxb` does with the file).
fn solved_and_true(plan: &PlanFile, folder: &Path, stated: bool) -> (Se3, Se3) {
    let mut set = read_pose_pairs(&folder.join("pairs.json"), &ReadOptions::default())
        .unwrap()
        .set;
    assert!(set.pairs.iter().all(|p| p.camera_covariance.is_some()));
    if stated {
        let pairs: RehearsalPairs =
            serde_json::from_str(&std::fs::read_to_string(folder.join("pairs.json")).unwrap()).unwrap();
        let joints: Vec<Vec<f64>> = pairs
            .pairs
            .iter()
            .map(|p| p.joints.iter().map(|v| v.to_radians()).collect())
            .collect();
        let accuracy = KinematicAccuracy {
            length_sigma_mm: 0.0,
            angle_sigma: 0.0,
            joint_sigma: plan.noise.joint_sigma_deg.to_radians(),
        };
        let robot = plan.cell.robot.pose_errors(&joints, &accuracy).unwrap();
        let camera = PoseErrors {
            parameter_covariance: DMatrix::zeros(0, 0),
            stations: set
                .pairs
                .iter()
                .map(|p| (DMatrix::zeros(6, 0), p.camera_covariance.unwrap()))
                .collect(),
        };
        set = set
            .with_robot_errors(robot)
            .unwrap()
            .with_camera_errors(camera)
            .unwrap();
    }
    let x = solve_axxb_unchecked(&set, AxxbMethod::Nonlinear, &AxxbOptions::default())
        .unwrap()
        .x;
    let truth: RehearsalTruth =
        serde_json::from_str(&std::fs::read_to_string(folder.join("ground_truth.json")).unwrap()).unwrap();
    (x, truth.hand_eye.se3_mm())
}

/// RMS of the total rotation (deg) and translation (mm) errors of X over `trials` rehearsals,
/// solved with the noise stated or estimated.
fn rehearsal_rms(plan: &PlanFile, dir: &Path, trials: u64, stated: bool) -> (f64, f64) {
    let (mut sr, mut st) = (0.0, 0.0);
    for t in 0..trials {
        let folder = dir.join(format!("r{t}-{stated}"));
        let options = RehearsalOptions {
            seed: 100 + t,
            views: Views::Corners { sigma_px: 0.1 },
        };
        let r = rehearse(plan, &folder, &options).unwrap();
        assert_eq!(r.files.len(), 2);
        let (x, truth) = solved_and_true(plan, &folder, stated);
        assert!(so3::angle_between(&truth.rotation, &plan.cell.hand_eye.rotation) < 1e-12);
        // Errors in X's parent frame (flange), as the predicted σ are.
        sr += so3::log(&(x.rotation * truth.rotation.inverse())).norm_squared();
        st += (x.translation - truth.translation).norm_squared();
    }
    let n = trials as f64;
    ((sr / n).sqrt().to_degrees(), (st / n).sqrt())
}

/// The rehearsal simulates what the plan predicts: with the noise stated as the plan assumed
/// it, the spread of X over 60 rehearsals is the predicted σ (±15 %). `handeye axxb` estimates
/// the noise model (four variances) from the 8 stations instead, which costs precision: its
/// spread is larger than the prediction, by 21 % in rotation and 26 % in translation on this
/// plan (measured 2026-12-22); the bound here is 40 %.
#[test]
fn axxb_on_rehearsals_recovers_x_with_the_predicted_spread() {
    let dir = tempfile::tempdir().unwrap();
    let out = written_plan(dir.path());
    let plan = read_plan(&dir.path().join("plan/plan.json")).unwrap();
    assert_eq!(plan.stations.len(), 8);
    // The pairs skeleton names the same stations.
    let from_pairs = read_plan(&dir.path().join("plan/pairs.json")).unwrap();
    assert_eq!(from_pairs.stations, plan.stations);
    assert_eq!(from_pairs.cell, plan.cell);
    let p = &out.predicted_sigma;
    for stated in [true, false] {
        let (r, t) = rehearsal_rms(&plan, dir.path(), 60, stated);
        let (ratio_r, ratio_t) = (r / p.rotation_total_deg, t / p.translation_total);
        eprintln!(
            "rehearsals (noise {}): RMS error/predicted σ: rotation {ratio_r:.3} ({r:.5}° / {:.5}°), translation {ratio_t:.3} ({t:.4} / {:.4} mm)",
            if stated { "stated" } else { "estimated" },
            p.rotation_total_deg,
            p.translation_total
        );
        let band = if stated { 0.85..=1.15 } else { 0.85..=1.4 };
        assert!(band.contains(&ratio_r), "rotation {ratio_r}");
        assert!(band.contains(&ratio_t), "translation {ratio_t}");
    }
}

#[test]
fn a_rendered_rehearsal_is_detected_and_recovers_x() {
    let dir = tempfile::tempdir().unwrap();
    let out = written_plan(dir.path());
    let plan = read_plan(&dir.path().join("plan/plan.json")).unwrap();
    let folder = dir.path().join("rendered");
    let options = RehearsalOptions {
        seed: 7,
        views: Views::Rendered,
    };
    let r = rehearse(&plan, &folder, &options).unwrap();
    // Eight images, the pairs and the truth.
    assert_eq!(r.files.len(), 10);
    for s in &out.stations {
        assert!(folder.join(format!("images/{}.png", s.id)).is_file());
    }
    let (x, truth) = solved_and_true(&plan, &folder, false);
    let dr = so3::angle_between(&x.rotation, &truth.rotation).to_degrees();
    let dt = (x.translation - truth.translation).norm();
    let p = &out.predicted_sigma;
    eprintln!(
        "rendered rehearsal: error {dr:.5}° and {dt:.4} mm; predicted σ (0.1 px) {:.5}° and {:.4} mm",
        p.rotation_total_deg, p.translation_total
    );
    // The detector's corners are better than the 0.1 px the plan assumed: a 3σ bound.
    assert!(dr < 3.0 * p.rotation_total_deg, "{dr}°");
    assert!(dt < 3.0 * p.translation_total, "{dt} mm");
}

#[test]
fn bad_plan_files_are_refused_naming_file_and_field() {
    let dir = tempfile::tempdir().unwrap();
    written_plan(dir.path());
    let text = std::fs::read_to_string(dir.path().join("plan/plan.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    type Change = Box<dyn Fn(&mut serde_json::Value)>;
    let cases: Vec<(Change, &str)> = vec![
        (
            Box::new(|v| v["inputs"]["board"] = "chessboard:8".into()),
            "inputs.board",
        ),
        (
            Box::new(|v| v["stations"][2]["joints"] = serde_json::json!([1.0, 2.0])),
            "s03.joints",
        ),
        (
            Box::new(|v| {
                let t = TransformOut::new("base", "camera", &Se3::identity(), LengthUnit::Millimetre).unwrap();
                v["inputs"]["hand_eye"] = serde_json::to_value(t).unwrap();
            }),
            "inputs.hand_eye",
        ),
        (
            Box::new(|v| drop(v.as_object_mut().unwrap().remove("inputs"))),
            "inputs",
        ),
    ];
    for (k, (change, field)) in cases.iter().enumerate() {
        let mut bad = v.clone();
        change(&mut bad);
        let path = dir.path().join(format!("bad{k}.json"));
        std::fs::write(&path, serde_json::to_string(&bad).unwrap()).unwrap();
        let e = read_plan(&path).unwrap_err();
        let text = e.to_string();
        assert!(matches!(e, handeye::Error::Input(_)), "{text}");
        assert!(text.contains(&format!("bad{k}.json")), "{text}");
        assert!(text.contains(field), "{field}: {text}");
    }
    // A rehearsal never writes into a folder that is not empty.
    let plan = read_plan(&dir.path().join("plan/plan.json")).unwrap();
    let options = RehearsalOptions {
        seed: 1,
        views: Views::Corners { sigma_px: 0.1 },
    };
    assert!(rehearse(&plan, &dir.path().join("plan"), &options).is_err());
}
