//! AX=XB and AX=YB on seeded synthetic cells with exact ground truth: every method recovers X and
//! Y to 1e-9 without noise (both setups), and with realistic noise `nonlinear` is on average at
//! least as accurate as the best closed form.

mod common;

use common::gauss3;
use handeye::geometry::{Se3, so3};
use handeye::io::LengthUnit;
use handeye::motion::{AxxbMethod, AxxbOptions, AxybMethod, PosePair, PoseSet, Setup, solve_axxb, solve_axyb};
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_rotvec(rng: &mut ChaCha8Rng, max_angle: f64) -> Vector3<f64> {
    let axis = gauss3(rng, 1.0).normalize();
    axis * (rng.random::<f64>() * max_angle)
}

/// A cell: X, Y, and `n` stations with flange orientations spread over ±`spread` rad.
/// Noise (rad, mm) is added to the robot and camera poses.
struct Cell {
    x: Se3,
    y: Se3,
    set: PoseSet,
}

fn cell(seed: u64, setup: Setup, n: usize, noise: Option<(f64, f64, f64, f64)>) -> Cell {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let x = Se3::from_rotvec_translation(&random_rotvec(&mut rng, 3.1), &gauss3(&mut rng, 80.0));
    let y = Se3::from_rotvec_translation(&random_rotvec(&mut rng, 3.1), &gauss3(&mut rng, 500.0));
    let pairs = (0..n)
        .map(|k| {
            // The robot side Â_k, then C_k = X⁻¹·Â_k⁻¹·Y exactly.
            let robot = Se3::from_rotvec_translation(&random_rotvec(&mut rng, 0.8), &gauss3(&mut rng, 200.0))
                * Se3::from_rotvec_translation(&Vector3::zeros(), &Vector3::new(500.0, 0.0, 400.0));
            let mut camera = x.inverse() * robot.inverse() * y;
            let mut base_from_flange = match setup {
                Setup::EyeInHand => robot,
                Setup::EyeToHand => robot.inverse(),
            };
            if let Some((rr, rt, cr, ct)) = noise {
                // Errors about the flange (robot) and about the target (pose estimation): right
                // perturbations T·exp(δ).
                base_from_flange = base_from_flange
                    * Se3::exp(&nalgebra::Vector6::from_iterator(
                        gauss3(&mut rng, rr).iter().chain(gauss3(&mut rng, rt).iter()).copied(),
                    ));
                camera = camera
                    * Se3::exp(&nalgebra::Vector6::from_iterator(
                        gauss3(&mut rng, cr).iter().chain(gauss3(&mut rng, ct).iter()).copied(),
                    ));
            }
            PosePair {
                id: format!("station-{k:02}"),
                base_from_flange,
                camera_from_target: camera,
                camera_covariance: None,
            }
        })
        .collect();
    Cell {
        x,
        y,
        set: PoseSet::new(setup, LengthUnit::Millimetre, pairs).expect("valid synthetic set"),
    }
}

fn errors(estimate: &Se3, truth: &Se3) -> (f64, f64) {
    (
        so3::angle_between(&estimate.rotation, &truth.rotation),
        (estimate.translation - truth.translation).norm(),
    )
}

#[test]
fn noise_free_every_method_recovers_x_and_y_to_1e9() {
    let options = AxxbOptions::default();
    for seed in 0..6 {
        for setup in [Setup::EyeInHand, Setup::EyeToHand] {
            let c = cell(seed, setup, 12, None);
            for method in AxxbMethod::ALL {
                let (s, _) = solve_axxb(&c.set, method, &options)
                    .unwrap_or_else(|e| panic!("seed {seed} {setup} {method}: {e}"));
                let (er, et) = errors(&s.x, &c.x);
                assert!(
                    er < 1e-9 && et < 1e-9,
                    "seed {seed} {setup} {method}: X off by {er:e} rad, {et:e} mm"
                );
                let (yr, yt) = errors(&s.consistency.y, &c.y);
                assert!(
                    yr < 1e-9 && yt < 1e-9,
                    "seed {seed} {setup} {method}: Y off by {yr:e} rad, {yt:e} mm"
                );
            }
            for method in AxybMethod::ALL {
                let (s, _) = solve_axyb(&c.set, method, &options)
                    .unwrap_or_else(|e| panic!("seed {seed} {setup} {method}: {e}"));
                let (er, et) = errors(&s.x, &c.x);
                let (yr, yt) = errors(&s.consistency.y, &c.y);
                assert!(
                    er < 1e-9 && et < 1e-9,
                    "seed {seed} {setup} {method}: X off by {er:e} rad, {et:e} mm"
                );
                assert!(
                    yr < 1e-9 && yt < 1e-9,
                    "seed {seed} {setup} {method}: Y off by {yr:e} rad, {yt:e} mm"
                );
            }
        }
    }
}

#[test]
fn with_noise_nonlinear_is_at_least_as_accurate_as_the_best_closed_form() {
    // Robot: 0.02° and 0.1 mm; camera: 0.1° and 0.5 mm (a board at ~0.6 m).
    let noise = (0.02f64.to_radians(), 0.1, 0.1f64.to_radians(), 0.5);
    let options = AxxbOptions::default();
    let trials = 20;
    let mut sums = vec![(0.0, 0.0); AxxbMethod::ALL.len()];
    for seed in 0..trials {
        let c = cell(1000 + seed, Setup::EyeInHand, 15, Some(noise));
        for (k, method) in AxxbMethod::ALL.into_iter().enumerate() {
            let (s, _) = solve_axxb(&c.set, method, &options).unwrap_or_else(|e| panic!("{method}: {e}"));
            let (er, et) = errors(&s.x, &c.x);
            sums[k].0 += er.to_degrees() / trials as f64;
            sums[k].1 += et / trials as f64;
        }
    }
    for (m, (r, t)) in AxxbMethod::ALL.iter().zip(&sums) {
        eprintln!("{m:>10}: mean error {r:.4}°, {t:.3} mm");
    }
    let nl = sums[5];
    let best_r = sums[..5].iter().map(|s| s.0).fold(f64::INFINITY, f64::min);
    let best_t = sums[..5].iter().map(|s| s.1).fold(f64::INFINITY, f64::min);
    assert!(
        nl.0 <= best_r * 1.0001,
        "rotation: nonlinear {:.5}° vs best closed form {best_r:.5}°",
        nl.0
    );
    assert!(
        nl.1 <= best_t * 1.0001,
        "translation: nonlinear {:.4} mm vs best closed form {best_t:.4} mm",
        nl.1
    );
}
