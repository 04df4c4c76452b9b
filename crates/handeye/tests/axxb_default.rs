//! The default AX=XB workflow ([`calibrate_axxb`]) against exact synthetic truth: right by
//! default with gross outliers, and never a silent wrong answer (issue 13, items 1–2).

mod common;

use common::gauss3;
use handeye::Error;
use handeye::geometry::{Se3, so3};
use handeye::io::LengthUnit;
use handeye::motion::{
    AxxbMethod, AxybMethod, CalibrateOptions, PosePair, PoseSet, Selection, Setup, calibrate_axxb, calibrate_axyb,
};
use nalgebra::{Vector3, Vector6};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_rotvec(rng: &mut ChaCha8Rng, max_angle: f64) -> Vector3<f64> {
    gauss3(rng, 1.0).normalize() * (rng.random::<f64>() * max_angle)
}

fn perturb(rng: &mut ChaCha8Rng, r: f64, t: f64) -> Se3 {
    Se3::exp(&Vector6::from_iterator(
        gauss3(rng, r).iter().chain(gauss3(rng, t).iter()).copied(),
    ))
}

/// `n` noisy stations (robot 0.02° / 0.1 mm, camera 0.05° / 0.3 mm) of which `outliers` are
/// gross: every other one paired with another station's image, the rest with the board pose
/// turned half a turn about its normal (a flipped detection). Returns the set and the truth X.
fn cell(seed: u64, setup: Setup, n: usize, outliers: usize) -> (PoseSet, Se3, Vec<String>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let x = Se3::from_rotvec_translation(&random_rotvec(&mut rng, 3.1), &gauss3(&mut rng, 80.0));
    let y = Se3::from_rotvec_translation(&random_rotvec(&mut rng, 3.1), &gauss3(&mut rng, 500.0));
    let mut robots = Vec::new();
    let mut cameras = Vec::new();
    for _ in 0..n {
        let robot = Se3::from_rotvec_translation(&random_rotvec(&mut rng, 0.8), &gauss3(&mut rng, 200.0))
            * Se3::from_rotvec_translation(&Vector3::zeros(), &Vector3::new(500.0, 0.0, 400.0));
        cameras.push(x.inverse() * robot.inverse() * y * perturb(&mut rng, 0.05f64.to_radians(), 0.3));
        let flange = match setup {
            Setup::EyeInHand => robot,
            Setup::EyeToHand => robot.inverse(),
        };
        robots.push(flange * perturb(&mut rng, 0.02f64.to_radians(), 0.1));
    }
    // Outliers at spread positions.
    let mut bad = Vec::new();
    let original = cameras.clone();
    for k in 0..outliers {
        let i = (k * n) / outliers + 1;
        let i = i.min(n - 1);
        cameras[i] = if k % 2 == 0 {
            original[(i + n / 2) % n]
        } else {
            cameras[i] * Se3::from_rotvec_translation(&Vector3::new(0.0, 0.0, std::f64::consts::PI), &Vector3::zeros())
        };
        bad.push(format!("p{i:02}"));
    }
    let pairs = (0..n)
        .map(|i| PosePair::new(format!("p{i:02}"), robots[i], cameras[i]))
        .collect();
    (PoseSet::new(setup, LengthUnit::Millimetre, pairs).unwrap(), x, bad)
}

fn errors(estimate: &Se3, truth: &Se3) -> (f64, f64) {
    (
        so3::angle_between(&estimate.rotation, &truth.rotation).to_degrees(),
        (estimate.translation - truth.translation).norm(),
    )
}

#[test]
fn the_default_rejects_14_to_20_percent_gross_outliers() {
    let mut worst = (0.0f64, 0.0f64);
    for (seed, n, outliers) in [
        (1, 20, 3),
        (2, 20, 4),
        (3, 25, 4),
        (4, 30, 5),
        (5, 30, 6),
        (6, 40, 6),
        (7, 40, 8),
    ] {
        for setup in [Setup::EyeInHand, Setup::EyeToHand] {
            let (set, x, bad) = cell(seed, setup, n, outliers);
            let cal = calibrate_axxb(
                &set,
                Selection::One(AxxbMethod::Nonlinear),
                &CalibrateOptions::default(),
                None,
            )
            .unwrap_or_else(|e| panic!("seed {seed} {setup} n {n}: {e}"));
            let (er, et) = errors(&cal.solution.x, &x);
            worst = (worst.0.max(er), worst.1.max(et));
            assert!(
                er < 0.2 && et < 6.0,
                "seed {seed} {setup} n {n}: {er:.3}° / {et:.2} mm from the truth"
            );
            let rejected: Vec<&str> = cal.rejected.iter().map(|p| p.id.as_str()).collect();
            for b in &bad {
                assert!(
                    rejected.contains(&b.as_str()),
                    "seed {seed} {setup}: {b} not rejected ({rejected:?})"
                );
            }
            assert!(cal.consistent() && cal.solution.covariance.is_some());
            // The rejected outliers are named with their residuals against the result.
            for p in cal.rejected.iter().filter(|p| bad.contains(&p.id)) {
                assert!(p.rotation_deg > 1.0 || p.translation_mm > 10.0, "{p:?}");
            }
        }
    }
    eprintln!("worst error with the default: {:.3}° / {:.2} mm", worst.0, worst.1);
}

#[test]
fn without_rejection_the_outliers_fail_the_consistency_test() {
    let (set, x, bad) = cell(4, Setup::EyeInHand, 30, 5);
    let off = CalibrateOptions {
        reject_outliers: false,
        ..CalibrateOptions::default()
    };
    let e = calibrate_axxb(&set, Selection::One(AxxbMethod::Park), &off, None).unwrap_err();
    let Error::Inconsistent { disagreement, .. } = &e else {
        panic!("{e}")
    };
    assert!(bad.iter().any(|b| disagreement.contains(b.as_str())), "{disagreement}");
    assert!(
        disagreement.contains("CalibrateOptions::accept_inconsistent"),
        "{disagreement}"
    );
    // Accepted on request, flagged; and Park without rejection is far off (issue 13: 1.6–8°).
    let accept = CalibrateOptions {
        accept_inconsistent: true,
        ..off
    };
    let cal = calibrate_axxb(&set, Selection::One(AxxbMethod::Park), &accept, None).unwrap();
    assert!(!cal.consistent() && !cal.rejection_ran);
    let (er, et) = errors(&cal.solution.x, &x);
    assert!(er > 0.5 || et > 20.0, "{er}° / {et} mm");
}

#[test]
fn eye_to_hand_pairs_labelled_eye_in_hand_exit_1_naming_setup() {
    let (mut set, _, _) = cell(11, Setup::EyeToHand, 20, 0);
    set.setup = Setup::EyeInHand;
    let e = calibrate_axxb(
        &set,
        Selection::One(AxxbMethod::Nonlinear),
        &CalibrateOptions::default(),
        None,
    )
    .unwrap_err();
    assert_eq!(e.exit_code(), 1);
    let Error::Inconsistent { likely_cause, .. } = &e else {
        panic!("{e}")
    };
    let cause = likely_cause.as_deref().unwrap_or_default();
    assert!(cause.contains("eye_to_hand") && cause.contains("`setup`"), "{e}");
}

#[test]
fn axyb_gets_the_same_default() {
    let (set, x, bad) = cell(3, Setup::EyeToHand, 25, 4);
    let cal = calibrate_axyb(
        &set,
        Selection::One(AxybMethod::Nonlinear),
        &CalibrateOptions::default(),
        None,
    )
    .unwrap();
    let (er, et) = errors(&cal.solution.x, &x);
    assert!(er < 0.2 && et < 6.0, "{er:.3}° / {et:.2} mm");
    for b in &bad {
        assert!(cal.rejected.iter().any(|p| &p.id == b), "{b}: {:?}", cal.rejected);
    }
}

/// A long log (600 stations, 30 gross outliers): the motions are the bounded subset of
/// `PoseSet::motions` (linear in the stations, every station in some), and the default still
/// rejects the outliers and lands on the truth.
#[test]
fn a_long_log_uses_a_bounded_set_of_motions_and_stays_accurate() {
    let (set, x, bad) = cell(11, Setup::EyeInHand, 600, 30);
    let motions = set.motions();
    assert!(
        motions.len() <= handeye::motion::MOTION_BUDGET,
        "{} motions",
        motions.len()
    );
    let mut seen = vec![0usize; 600];
    for m in &motions {
        seen[m.i] += 1;
        seen[m.j] += 1;
    }
    assert!(seen.iter().all(|&k| k >= 10), "a station in fewer than 10 motions");
    let cal = calibrate_axxb(
        &set,
        Selection::One(AxxbMethod::Nonlinear),
        &CalibrateOptions::default(),
        None,
    )
    .unwrap();
    let (er, et) = errors(&cal.solution.x, &x);
    assert!(er < 0.05 && et < 1.0, "{er:.4}° / {et:.3} mm from the truth");
    let rejected: Vec<&str> = cal.rejected.iter().map(|p| p.id.as_str()).collect();
    assert!(bad.iter().all(|b| rejected.contains(&b.as_str())), "{rejected:?}");
    assert!(cal.consistent());
}

#[test]
fn more_pairs_than_the_limit_are_refused() {
    let n = handeye::motion::MAX_PAIRS + 1;
    let pairs = (0..n)
        .map(|i| PosePair::new(format!("p{i}"), Se3::identity(), Se3::identity()))
        .collect();
    let e = PoseSet::new(Setup::EyeInHand, LengthUnit::Millimetre, pairs)
        .unwrap_err()
        .to_string();
    assert!(e.contains("the limit is 20000") && e.contains("subset"), "{e}");
}
