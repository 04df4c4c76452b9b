//! Split-half cross-validation of the intrinsics' σ (issue #18): on simulated cells (exact
//! Gaussian corner noise, the model right) the RMS z is about 1; on real images
//! (`../shared/data`) it shows how much the noise-only σ leave out, and the view-clustered σ
//! account for it.

mod common;

use std::path::Path;

use handeye::camera::clustered::SmallSample;
use handeye::camera::crossval::{
    CrossValidationOptions, CrossValidationOut, cross_validate, cross_validate_calibration,
};
use handeye::camera::{CalibrationOptions, CovarianceModel, ImageCalibration, PlanarView};

fn options(covariance: CovarianceModel) -> CalibrationOptions {
    CalibrationOptions {
        covariance,
        ..CalibrationOptions::default()
    }
}

/// Our detection and calibration of the images of `dir` of size `size`.
fn detected(dir: &Path, board: &str, size: (u32, u32)) -> ImageCalibration {
    common::detected_calibration(dir, board, size, &CalibrationOptions::default())
}

fn halvings(n: usize, seed: u64) -> CrossValidationOptions {
    CrossValidationOptions {
        halvings: n,
        seed,
        ..CrossValidationOptions::default()
    }
}

fn rms_z(cv: &CrossValidationOut, name: &str) -> f64 {
    cv.parameters.iter().find(|p| p.name == name).unwrap().rms_z
}

fn print(label: &str, cv: &CrossValidationOut) {
    let z: Vec<String> = cv
        .parameters
        .iter()
        .map(|p| format!("{} {:.2} ({:.0} %)", p.name, p.rms_z, 100.0 * p.fraction_over_2))
        .collect();
    eprintln!(
        "{label} [{}]: {}; projection median {:.3} px, max {:.2} px; {}",
        cv.covariance,
        z.join(", "),
        cv.projection_difference.median_px,
        cv.projection_difference.max_px,
        cv.verdict.text
    );
}

fn simulated(seed: u64, sigma_px: f64) -> (Vec<PlanarView>, Vec<String>) {
    common::simulated_intrinsics_views(seed, sigma_px)
}

const PARAMETERS: [&str; 4] = ["fx", "fy", "cx", "cy"];

/// RMS of `fx, fy, cx, cy`'s `z` pooled over several cross-validations (equal halvings each).
fn pooled(cvs: &[CrossValidationOut]) -> Vec<(&'static str, f64)> {
    PARAMETERS
        .iter()
        .map(|&name| {
            let mean_sq = cvs.iter().map(|cv| rms_z(cv, name).powi(2)).sum::<f64>() / cvs.len() as f64;
            (name, mean_sq.sqrt())
        })
        .collect()
}

/// Simulated cells (the paper's preset, seeds 21–28, 16 views, 0.2 px of Gaussian noise, 25
/// halvings of 8 + 8 views each): the RMS z pooled over the 8 cells is within 0.8–1.2 for both
/// the Gaussian and the view-clustered σ. One cell's 25 halvings reuse the same 16 views, so
/// its RMS z alone scatters widely (0.6–1.8 measured for either σ): the check pools cells.
#[test]
fn simulated_cells_pass_cross_validation() {
    for kind in [CovarianceModel::Gaussian, CovarianceModel::default()] {
        let cvs: Vec<CrossValidationOut> = (21..=28)
            .map(|seed| {
                let (views, names) = simulated(seed, 0.2);
                let cv = cross_validate(&views, &names, (640, 480), &options(kind), &halvings(25, seed)).unwrap();
                print(&format!("simulated seed {seed}"), &cv);
                assert_eq!(cv.halves.len(), 25);
                assert!(cv.halves.iter().all(|h| h.first.len() == 8 && h.second.len() == 8));
                cv
            })
            .collect();
        for (name, rms) in pooled(&cvs) {
            eprintln!("simulated, pooled [{}]: {name} {rms:.2}", kind.name());
            assert!((0.8..=1.2).contains(&rms), "{}: RMS z of {name} {rms:.2}", kind.name());
        }
    }
}

/// Real images, our detection: the Gaussian (noise-only) σ fail split-half cross-validation
/// (RMS z above 2 for the worst of fx, fy, cx, cy), the default view-clustered σ pass it (RMS z
/// at most 1.3 for each), over 25 halvings.
fn check_real(label: &str, cal: &ImageCalibration) {
    let gaussian = cross_validate_calibration(cal, &options(CovarianceModel::Gaussian), &halvings(25, 7)).unwrap();
    print(label, &gaussian);
    assert!(!gaussian.verdict.explained);
    assert!(gaussian.verdict.understated_by > 2.0, "{}", gaussian.verdict.text);
    let clustered = cross_validate_calibration(cal, &CalibrationOptions::default(), &halvings(25, 7)).unwrap();
    print(label, &clustered);
    assert_eq!(clustered.covariance, "view_clustered");
    for name in PARAMETERS {
        let z = rms_z(&clustered, name);
        assert!(z <= 1.3, "{label}: RMS z of {name} {z:.2}");
    }
    assert!(clustered.verdict.explained, "{}", clustered.verdict.text);
    for kind in [SmallSample::Cr1, SmallSample::Cr2] {
        let cv =
            cross_validate_calibration(cal, &options(CovarianceModel::ViewClustered(kind)), &halvings(25, 7)).unwrap();
        print(label, &cv);
    }
    // The projection difference is the same whichever σ: it does not depend on them.
    assert_eq!(gaussian.projection_difference, clustered.projection_difference);
    let d = &clustered.projection_difference;
    assert_eq!(d.rms_px.len(), d.columns * d.rows);
    assert!(d.median_px > 0.0 && d.median_px <= d.max_px);
}

#[test]
fn opencv_left_cross_validation() {
    let Some(dir) = common::shared_data("opencv-left") else {
        return;
    };
    let cal = detected(&dir, "chessboard:9x6:30mm", (640, 480));
    assert_eq!(cal.paths.len(), 13);
    check_real("opencv-left", &cal);
}

/// The 15 images of 1280 × 720 in which the board is found.
#[test]
fn udacity_cross_validation() {
    let Some(dir) = common::shared_data("udacity-camera-cal") else {
        return;
    };
    let cal = detected(&dir, "chessboard:9x6:1", (1280, 720));
    assert_eq!(cal.paths.len(), 15);
    check_real("udacity", &cal);
}

/// Too few views, or no halving, are refused as bad input naming the option.
#[test]
fn refuses_too_few_views() {
    let (views, names) = simulated(21, 0.2);
    let e = cross_validate(
        &views[..5],
        &names[..5],
        (640, 480),
        &CalibrationOptions::default(),
        &halvings(3, 1),
    )
    .unwrap_err();
    assert_eq!(e.exit_code(), 2);
    assert!(e.to_string().contains("at least 6"), "{e}");
    let e = cross_validate(
        &views,
        &names,
        (640, 480),
        &CalibrationOptions::default(),
        &halvings(0, 1),
    )
    .unwrap_err();
    assert_eq!(e.exit_code(), 2);
}
