//! Predicted uncertainty against Monte Carlo (issue: uncertainty of every result): 200 seeded
//! cells of the paper preset, each written as files and run through the whole pipeline; the
//! per-axis RMS of the predicted σ over the per-axis RMS error, for the static method and for
//! `nonlinear` AX=XB.
#![cfg(feature = "images")]

use handeye::sim::monte_carlo::{MonteCarloOptions, SettingSummary, monte_carlo};

fn ratios(s: &SettingSummary) -> Vec<(String, f64)> {
    let pr = s.predicted_sigma_rotation_deg.expect("predicted rotation σ");
    let pt = s.predicted_sigma_translation_mm.expect("predicted translation σ");
    let mut out = Vec::new();
    for (i, axis) in ["x", "y", "z"].iter().enumerate() {
        out.push((format!("rotation {axis}"), pr[i] / s.empirical_sigma_rotation_deg[i]));
        out.push((
            format!("translation {axis}"),
            pt[i] / s.empirical_sigma_translation_mm[i],
        ));
    }
    out
}

#[test]
fn predicted_sigma_of_the_static_method_matches_monte_carlo() {
    let scratch = tempfile::tempdir().expect("tmp");
    let options = MonteCarloOptions {
        trials: 200,
        seed: 1000,
        stations: vec![3],
        scratch: Some(scratch.path().to_path_buf()),
        ..MonteCarloOptions::default()
    };
    let report = monte_carlo(&options, &|_| {}).expect("study");
    assert!(report.failed.is_empty(), "{:?}", report.failed);
    for name in ["static, mean of 3", "static, 1 configuration"] {
        let s = report.settings.iter().find(|s| s.name == name).expect(name);
        assert_eq!(s.solved, 200);
        for (what, r) in ratios(s) {
            println!("{name}: {what} predicted/empirical {r:.3}");
            // With 200 trials the empirical σ itself is uncertain by about 5 % (1σ).
            assert!(
                (0.8..=1.25).contains(&r),
                "{name}, {what}: predicted/empirical σ = {r:.3}"
            );
        }
    }
}

/// AX=XB with 3 stations (the paper's setting) and 10. The covariance is the stated model's: the
/// robot's kinematic model with its stated accuracy (`[robot] dh_length_sigma_mm` …), the board
/// poses' covariances from their corners and the calibrated intrinsics' covariance through each
/// board pose's sensitivity (shared by every station, so it does not average out as stations are
/// added).
#[test]
fn predicted_sigma_of_axxb_matches_monte_carlo_with_three_and_ten_stations() {
    let scratch = tempfile::tempdir().expect("tmp");
    let options = MonteCarloOptions {
        trials: 200,
        seed: 1,
        stations: vec![3, 10],
        scratch: Some(scratch.path().to_path_buf()),
        ..MonteCarloOptions::default()
    };
    let report = monte_carlo(&options, &|_| {}).expect("study");
    assert!(report.failed.is_empty(), "{:?}", report.failed);
    for name in ["AX=XB, 3 stations", "AX=XB, 10 stations"] {
        let s = report.settings.iter().find(|s| s.name == name).expect(name);
        assert_eq!(s.solved, 200, "{name}: {:?}", s.refusal);
        for (what, r) in ratios(s) {
            println!("{name}: {what} predicted/empirical {r:.3}");
            assert!(
                (0.8..=1.25).contains(&r),
                "{name}, {what}: predicted/empirical σ = {r:.3}"
            );
        }
    }
}
