//! Split-half cross-validation of X's covariance ([`cross_validate_pairs`], issue 18 item 4): on
//! simulated cells whose noise is the model's the z have an RMS near 1; on the real pose sets of
//! `../shared/data` the numbers are those of docs/uncertainty.md.

mod common;

use common::gauss3;
use handeye::geometry::Se3;
use handeye::io::LengthUnit;
use handeye::motion::crossval::{Equation, PairsCrossValidationOptions, PairsCrossValidationOut, cross_validate_pairs};
use handeye::motion::pairs_file::{import_aubo, import_moveit};
use handeye::motion::{CalibrateOptions, PosePair, PoseSet, Setup};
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

/// `n` eye-in-hand stations with the nonlinear model's noise: the board pose turned about the
/// target origin (0.05°) and shifted (0.3 mm), the flange turned about the flange (0.02°) and
/// shifted (0.1 mm).
fn cell(seed: u64, n: usize) -> PoseSet {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let x = Se3::from_rotvec_translation(&random_rotvec(&mut rng, 3.1), &gauss3(&mut rng, 80.0));
    let y = Se3::from_rotvec_translation(&random_rotvec(&mut rng, 3.1), &gauss3(&mut rng, 500.0));
    let pairs = (0..n)
        .map(|i| {
            let robot = Se3::from_rotvec_translation(&random_rotvec(&mut rng, 0.8), &gauss3(&mut rng, 200.0))
                * Se3::from_rotvec_translation(&Vector3::zeros(), &Vector3::new(500.0, 0.0, 400.0));
            let camera = x.inverse() * robot.inverse() * y * perturb(&mut rng, 0.05f64.to_radians(), 0.3);
            PosePair::new(
                format!("p{i:02}"),
                robot * perturb(&mut rng, 0.02f64.to_radians(), 0.1),
                camera,
            )
        })
        .collect();
    PoseSet::new(Setup::EyeInHand, LengthUnit::Millimetre, pairs).unwrap()
}

fn show(name: &str, cv: &PairsCrossValidationOut) {
    let z: Vec<String> = cv
        .components
        .iter()
        .map(|c| format!("{} {:.2}", c.name, c.rms_z))
        .collect();
    eprintln!(
        "{name}: RMS z {} | m {:.2} | halves apart {:.3}° {:.3} | {}",
        z.join(", "),
        cv.rms_mahalanobis,
        cv.median_rotation_deg,
        cv.median_translation,
        cv.verdict.text
    );
}

fn run(set: &PoseSet, equation: Equation, halvings: usize) -> PairsCrossValidationOut {
    let cv = PairsCrossValidationOptions { halvings, seed: 1 };
    cross_validate_pairs(set, equation, &CalibrateOptions::default(), &cv, LengthUnit::Millimetre)
        .expect("cross-validation")
}

#[test]
fn simulated_cells_with_the_models_noise_give_rms_z_near_1() {
    let mut pooled = vec![Vec::new(); 6];
    let mut m = Vec::new();
    for seed in 3..11 {
        let cv = run(&cell(seed, 40), Equation::Axxb, 10);
        show(&format!("simulated seed {seed}"), &cv);
        assert_eq!(cv.halves.len(), 10);
        for h in &cv.halves {
            assert_eq!(h.first.len() + h.second.len(), 40);
            assert!(h.first.iter().all(|id| !h.second.contains(id)));
        }
        for (k, c) in cv.components.iter().enumerate() {
            pooled[k].push(c.rms_z * c.rms_z);
        }
        m.push(cv.rms_mahalanobis.powi(2));
    }
    let rms = |squares: &[f64]| (squares.iter().sum::<f64>() / squares.len() as f64).sqrt();
    // 8 cells of 10 halvings: the six-dof RMS is tight, a single component's is not.
    let m = rms(&m);
    eprintln!("pooled RMS Mahalanobis z {m:.3}");
    assert!((0.85..=1.15).contains(&m), "RMS Mahalanobis z {m:.3}");
    for (k, squares) in pooled.iter().enumerate() {
        let r = rms(squares);
        eprintln!("pooled component {k}: RMS z {r:.2}");
        assert!((0.7..=1.3).contains(&r), "component {k}: RMS z {r:.2}");
    }
}

#[test]
fn too_few_stations_are_refused_naming_the_option() {
    let e = cross_validate_pairs(
        &cell(1, 7),
        Equation::Axxb,
        &CalibrateOptions::default(),
        &PairsCrossValidationOptions::default(),
        LengthUnit::Millimetre,
    )
    .unwrap_err();
    assert_eq!(e.exit_code(), 2);
    assert!(e.to_string().contains("at least 8"), "{e}");
}

#[test]
fn real_pose_sets() {
    if let Some(dir) = common::shared_data("moveit-pose-samples") {
        let file = import_moveit(&dir.join("pose_samples.json"), Setup::EyeToHand).expect("import");
        // Seen: 0.80 for both, the halves 0.027° / 1.1 mm apart.
        for (name, equation) in [("moveit axxb", Equation::Axxb), ("moveit axyb", Equation::Axyb)] {
            let cv = run(&file.set, equation, 10);
            show(name, &cv);
            assert!(
                cv.verdict.explained && (0.5..1.1).contains(&cv.rms_mahalanobis),
                "{name}"
            );
        }
    }
    if let Some(dir) = common::shared_data("camodocal-example") {
        let file = common::camodocal(&dir);
        let e = cross_validate_pairs(
            &file.set,
            Equation::Axxb,
            &CalibrateOptions::default(),
            &PairsCrossValidationOptions::default(),
            LengthUnit::Millimetre,
        )
        .unwrap_err();
        eprintln!("camodocal axxb: {e}");
        // Halves of 21 of its noisy stations leave X's translation at ±10 mm: refused, named.
        assert_eq!(e.exit_code(), 1);
        assert!(e.to_string().contains("cross-validation halving"), "{e}");
    }
    if let Some(dir) = common::shared_data("visp-franka-eye-in-hand") {
        // 8 stations: halves of 4 do not determine X's translation.
        let e = cross_validate_pairs(
            &common::visp_set(&dir),
            Equation::Axxb,
            &CalibrateOptions::default(),
            &PairsCrossValidationOptions::default(),
            LengthUnit::Millimetre,
        )
        .unwrap_err();
        eprintln!("visp axxb: {e}");
        assert_eq!(e.exit_code(), 1);
        assert!(e.to_string().contains("is not determined"), "{e}");
    }
    if let Some(dir) = common::shared_data("fishros-aubo") {
        let file = import_aubo(&dir.join("base_aubo_i5_data.csv"), Setup::EyeInHand).expect("import");
        // Seen: 1.11, the halves 0.51° / 4.0 mm apart.
        let cv = run(&file.set, Equation::Axxb, 10);
        show("aubo i5 axxb", &cv);
        assert!(cv.verdict.explained && (0.8..1.5).contains(&cv.rms_mahalanobis));
    }
}
