//! AX=XB with an unknown scale on the camera's translations (issue 13 item 5,
//! `CalibrateOptions::estimate_scale`) against exact synthetic truth: 25 stations, s = 0.37.

mod common;

use common::gauss3;
use handeye::Error;
use handeye::geometry::{Se3, so3};
use handeye::io::LengthUnit;
use handeye::motion::{AxxbMethod, CalibrateOptions, PosePair, PoseSet, Selection, Setup, calibrate_axxb};
use nalgebra::{Vector3, Vector6};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const S: f64 = 0.37;

fn perturb(rng: &mut ChaCha8Rng, r: f64, t: f64) -> Se3 {
    Se3::exp(&Vector6::from_iterator(
        gauss3(rng, r).iter().chain(gauss3(rng, t).iter()).copied(),
    ))
}

fn rotvec(rng: &mut ChaCha8Rng, max_angle: f64) -> Vector3<f64> {
    gauss3(rng, 1.0).normalize() * (rng.random::<f64>() * max_angle)
}

/// `n` stations with robot noise 0.01° / 0.05 mm and camera noise 0.02° / 0.2 mm (metric), the
/// camera's translations then divided by `S`. `about_camera`: every motion turns about the
/// camera's origin (no camera translation).
fn cell(seed: u64, setup: Setup, n: usize, about_camera: bool) -> (PoseSet, Se3) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let x = Se3::from_rotvec_translation(&rotvec(&mut rng, 3.1), &gauss3(&mut rng, 80.0));
    let y = Se3::from_rotvec_translation(&rotvec(&mut rng, 3.1), &gauss3(&mut rng, 500.0));
    let centre = Se3::from_rotvec_translation(&Vector3::zeros(), &Vector3::new(500.0, 0.0, 400.0));
    let pairs = (0..n)
        .map(|i| {
            let turn = Se3::from_rotvec_translation(&rotvec(&mut rng, 0.8), &Vector3::zeros());
            // The robot side Â_i with Â_i·X·C_i = Y.
            let robot = if about_camera {
                centre * turn * x.inverse()
            } else {
                Se3::from_rotvec_translation(&Vector3::zeros(), &gauss3(&mut rng, 200.0)) * turn * centre
            };
            let camera = x.inverse() * robot.inverse() * y * perturb(&mut rng, 0.02f64.to_radians(), 0.2);
            let flange = match setup {
                Setup::EyeInHand => robot,
                Setup::EyeToHand => robot.inverse(),
            } * perturb(&mut rng, 0.01f64.to_radians(), 0.05);
            PosePair::new(format!("p{i:02}"), flange, camera.scale_translation(1.0 / S))
        })
        .collect();
    (PoseSet::new(setup, LengthUnit::Millimetre, pairs).unwrap(), x)
}

fn scaled_options() -> CalibrateOptions {
    CalibrateOptions {
        estimate_scale: true,
        ..CalibrateOptions::default()
    }
}

#[test]
fn scale_and_x_are_recovered_from_25_pairs() {
    for (seed, setup) in [
        (1, Setup::EyeInHand),
        (2, Setup::EyeToHand),
        (3, Setup::EyeInHand),
        (4, Setup::EyeToHand),
    ] {
        let (set, x) = cell(seed, setup, 25, false);
        let cal = calibrate_axxb(&set, Selection::One(AxxbMethod::Nonlinear), &scaled_options(), None).unwrap();
        let s = cal.scale.expect("the scale is reported");
        let er = so3::angle_between(&cal.solution.x.rotation, &x.rotation).to_degrees();
        let et = (cal.solution.x.translation - x.translation).norm();
        eprintln!(
            "seed {seed} {setup}: s = {:.6} ± {:.6} ({:+.4} %), X off by {er:.4}° / {et:.3} mm",
            s.value,
            s.std,
            100.0 * (s.value / S - 1.0)
        );
        assert!((s.value / S - 1.0).abs() < 1e-3, "seed {seed}: s = {s:?}");
        assert!(er < 0.05 && et < 1.0, "seed {seed}: {er}° / {et} mm");
        // The reported σ of s is of the size of its error (not a hundred times smaller).
        assert!(s.std > 0.0 && (s.value - S).abs() < 5.0 * s.std, "seed {seed}: {s:?}");
        assert!(cal.consistent() && cal.solution.covariance.is_some());
    }
}

#[test]
fn without_the_option_the_scaled_camera_is_inconsistent() {
    // The same data without estimate_scale: the translations disagree by the factor 1/S.
    let (set, _) = cell(1, Setup::EyeInHand, 25, false);
    let e = calibrate_axxb(
        &set,
        Selection::One(AxxbMethod::Nonlinear),
        &CalibrateOptions::default(),
        None,
    )
    .unwrap_err();
    assert!(
        matches!(e, Error::Inconsistent { .. } | Error::Degenerate { .. }),
        "{e}"
    );
}

#[test]
fn turning_about_the_camera_origin_is_refused() {
    let (set, _) = cell(5, Setup::EyeInHand, 25, true);
    let e = calibrate_axxb(&set, Selection::One(AxxbMethod::Nonlinear), &scaled_options(), None).unwrap_err();
    assert!(matches!(e, Error::Degenerate { .. }), "{e}");
    assert!(
        e.to_string()
            .contains("scale of the camera's translations is not determined"),
        "{e}"
    );
}
