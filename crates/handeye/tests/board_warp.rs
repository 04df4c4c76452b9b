//! A board that is not flat (issue #18, item 3): the deflection estimated with the intrinsics
//! (`intrinsics --board-warp`, [`handeye::camera::warp`]) and compared by cross-validation
//! (`--model auto --board-warp`). On simulated cells whose board is flat the flat model is kept
//! and the deflection is within 3σ of 0; on the real images of `../shared/data` the held-out
//! views show the boards are not flat. (Recovery of an exact deflection is tested in
//! `camera::calibrate`.)

mod common;

use handeye::camera::crossval::CrossValidationOptions;
use handeye::camera::select::{Selection, select_model, select_model_for};
use handeye::camera::{CalibrationOptions, DistortionModel, ImageCalibration, calibrate};

const PINHOLE: [DistortionModel; 1] = [DistortionModel::Standard];

fn warp_options() -> CalibrationOptions {
    CalibrationOptions {
        board_warp: true,
        ..CalibrationOptions::default()
    }
}

fn halvings() -> CrossValidationOptions {
    CrossValidationOptions {
        halvings: 10,
        seed: 1,
        ..CrossValidationOptions::default()
    }
}

fn row<'a>(s: &'a Selection, label: &str) -> &'a handeye::camera::select::CandidateOut {
    s.out.candidates.iter().find(|c| c.model == label).unwrap()
}

#[test]
fn a_flat_board_keeps_the_flat_model() {
    for seed in [21, 22, 23] {
        let (views, names) = common::simulated_intrinsics_views(seed, 0.2);
        let cal = calibrate(&views, (640, 480), &warp_options()).unwrap();
        let w = cal.board_warp.unwrap().deflection_mm;
        let s = cal.board_warp_std_dev.unwrap();
        eprintln!("seed {seed}: deflection {w:?} ± {s:?} mm");
        for i in 0..2 {
            assert!(w[i].abs() < 3.0 * s[i], "seed {seed}: w[{i}] {} ± {}", w[i], s[i]);
        }
        let selection = select_model(&views, &names, (640, 480), &warp_options(), &halvings(), &PINHOLE).unwrap();
        let t = row(&selection, "pinhole + board_warp").t;
        eprintln!(
            "seed {seed}: chosen {}, t of the deflected board {t:?}",
            selection.out.chosen
        );
        assert_eq!(selection.out.chosen, "pinhole", "seed {seed}");
        assert!(selection.calibration.board_warp.is_none());
    }
}

/// The real boards: the flat pinhole model predicts held-out views significantly worse than
/// the same model with the board's deflection (paired t > 2 over 10 halvings), so `auto`
/// keeps the deflection, and it is more than 3σ from 0 along one axis.
fn check_real(label: &str, cal: &ImageCalibration) {
    let selection = select_model_for(cal, &warp_options(), &halvings(), &PINHOLE).unwrap();
    let flat = row(&selection, "pinhole");
    let warped = row(&selection, "pinhole + board_warp");
    eprintln!(
        "{label}: held-out {:?} px flat, {:?} px deflected; t {:?}",
        flat.cv_rms_px, warped.cv_rms_px, flat.t
    );
    assert_eq!(selection.out.chosen, "pinhole + board_warp", "{label}");
    assert!(flat.t.unwrap() > 2.0, "{label}: t {:?}", flat.t);
    let w = selection.calibration.board_warp.unwrap().deflection_mm;
    let s = selection.calibration.board_warp_std_dev.unwrap();
    eprintln!("{label}: deflection {w:?} ± {s:?} mm");
    assert!((0..2).any(|i| w[i].abs() > 3.0 * s[i]), "{label}: {w:?} ± {s:?}");
}

#[test]
fn the_opencv_left_board_is_not_flat() {
    let Some(dir) = common::shared_data("opencv-left") else {
        return;
    };
    let cal = common::detected_calibration(&dir, "chessboard:9x6:30mm", (640, 480), &warp_options());
    assert_eq!(cal.paths.len(), 13);
    check_real("opencv-left", &cal);
}

#[test]
fn the_udacity_board_is_not_flat() {
    let Some(dir) = common::shared_data("udacity-camera-cal") else {
        return;
    };
    let cal = common::detected_calibration(&dir, "chessboard:9x6:30mm", (1280, 720), &warp_options());
    assert_eq!(cal.paths.len(), 15);
    check_real("udacity", &cal);
}
