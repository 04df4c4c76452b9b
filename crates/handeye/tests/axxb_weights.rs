//! The default AX=XB workflow against the closed forms on the same seeded draws, over a subset of
//! the noise regimes of `handeye::sim::regimes` (issue 13, item 3; the whole grid is printed by
//! `cargo run --release -p handeye --example axxb_regimes`, docs/accuracy.md). Asserted: on
//! every regime of the subset, the default's mean error is at most 1.25× the best closed form's,
//! in rotation and in translation; that the weighted solve with the true noise gains over
//! Park with PnP-like camera noise and not with isotropic noise; and that the default, which
//! estimates the noise, is near that solve in both; that the solve with the stated pose errors
//! agrees with it where both apply; and that with the robot's accuracy stated the default comes
//! near the true-errors solve on DH errors. Not asserted, because it does not hold: the
//! issue's target of a geometric-mean error ratio to Park's of ≤ 0.8 in translation over the
//! whole grid (docs/accuracy.md).

use handeye::motion::Setup;
use handeye::sim::regimes::{CameraNoise, Regime, RobotNoise, compare};

fn iso(rotation_deg: f64, lateral_mm: f64) -> CameraNoise {
    CameraNoise {
        rotation_deg,
        lateral_mm,
        depth_factor: 1.0,
    }
}

const PNP: CameraNoise = CameraNoise {
    rotation_deg: 0.05,
    lateral_mm: 0.2,
    depth_factor: 8.0,
};

fn regimes() -> Vec<Regime> {
    let r = |robot, camera, pairs, spread_deg, setup| Regime {
        robot,
        camera,
        pairs,
        spread_deg,
        setup,
    };
    vec![
        r(
            RobotNoise::Pose {
                rotation_deg: 0.05,
                translation_mm: 0.5,
            },
            iso(0.01, 0.3),
            20,
            45.0,
            Setup::EyeInHand,
        ),
        r(RobotNoise::Joints { sigma_deg: 0.01 }, PNP, 10, 45.0, Setup::EyeToHand),
        r(
            RobotNoise::Dh {
                length_mm: 0.5,
                angle_deg: 0.05,
            },
            iso(0.3, 6.0),
            20,
            45.0,
            Setup::EyeToHand,
        ),
        r(
            RobotNoise::Dh {
                length_mm: 0.1,
                angle_deg: 0.01,
            },
            PNP,
            20,
            10.0,
            Setup::EyeInHand,
        ),
        r(
            RobotNoise::Joints { sigma_deg: 0.002 },
            iso(0.3, 6.0),
            10,
            45.0,
            Setup::EyeInHand,
        ),
        r(
            RobotNoise::Pose {
                rotation_deg: 0.01,
                translation_mm: 0.1,
            },
            PNP,
            10,
            45.0,
            Setup::EyeToHand,
        ),
    ]
}

#[test]
fn the_default_is_never_more_than_a_quarter_worse_than_the_best_closed_form() {
    for (k, regime) in regimes().iter().enumerate() {
        let s = compare(regime, 20, 7000 + 100 * k as u64).unwrap();
        let (r, t) = s.ratio_to_best();
        println!(
            "{}: {} draws, default {:.4}° / {:.3} mm, ratio to the best closed form {r:.2} / {t:.2}",
            regime.label(),
            s.draws,
            s.default.rotation_deg,
            s.default.translation_mm
        );
        assert!(s.draws >= 18, "{}: only {} draws answered", regime.label(), s.draws);
        assert!(r <= 1.25 && t <= 1.25, "{}: {r:.2} / {t:.2}", regime.label());
    }
}

/// The weighted solve with the true noise (flange pose errors: the simulator's noise has the
/// model's shapes) on the same draws: with PnP-like camera noise it is far below Park's
/// translation error, so a weighting can gain there; with isotropic camera noise it is not, so
/// none can (docs/accuracy.md). In both the default's translation error is within 10 % of that
/// solve's (measured 2 % above it in both).
#[test]
fn the_known_noise_solve_gains_over_park_with_pnp_like_noise_only() {
    let regime = |camera| Regime {
        robot: RobotNoise::Pose {
            rotation_deg: 0.01,
            translation_mm: 0.1,
        },
        camera,
        pairs: 20,
        spread_deg: 10.0,
        setup: Setup::EyeInHand,
    };
    for (camera, range) in [(PNP, 0.3..0.6), (iso(0.01, 0.3), 0.85..1.15)] {
        let r = regime(camera);
        let s = compare(&r, 50, 9100).unwrap();
        let (or, ot) = s.oracle_ratio_to_park().unwrap();
        let (pr, pt) = s.ratio_to_park().unwrap();
        println!(
            "{}: known noise over Park {or:.2} / {ot:.2}, the default over Park {pr:.2} / {pt:.2}",
            r.label()
        );
        assert_eq!(s.draws, 50);
        assert!(range.contains(&ot), "{}: {ot:.2}", r.label());
        let oracle = &s.oracle;
        let near = s.default.translation_mm / oracle.translation_mm;
        assert!(
            near <= 1.1,
            "{}: the default's translation error {near:.2}× the known-noise solve's",
            r.label()
        );
    }
}

/// The oracle of the joint-angle and DH regimes (`solve_known_errors` with the draw's first-order
/// pose errors) against the one of the flange pose regimes (`solve_known_noise` with the noise
/// model's exact variances) on the same draws, where both apply: the robot's errors stated in
/// the base frame and the camera's in the camera frame must weight the stations as the noise
/// model's shapes do, in both setups. They differ only in where the shapes are linearized.
#[test]
fn the_stated_errors_oracle_matches_the_noise_model_oracle_on_flange_pose_errors() {
    use handeye::geometry::compare as compare_transforms;
    use handeye::motion::nonlinear::{solve_known_errors, solve_known_noise};
    for (camera, setup) in [(PNP, Setup::EyeInHand), (iso(0.3, 6.0), Setup::EyeToHand)] {
        let r = Regime {
            robot: RobotNoise::Pose {
                rotation_deg: 0.05,
                translation_mm: 0.5,
            },
            camera,
            pairs: 10,
            spread_deg: 45.0,
            setup,
        };
        let (mut apart, mut error) = ((0.0, 0.0), (0.0, 0.0));
        for seed in 0..20 {
            let d = r.draw(7700 + seed).unwrap();
            let y = d.set.consistency(&d.x).unwrap().y;
            let known = solve_known_noise(&d.set, d.x, y, r.true_noise().unwrap()).unwrap();
            let stated = solve_known_errors(&r.with_true_errors(&d).unwrap(), d.x, y).unwrap();
            let between = compare_transforms(&known, &stated);
            let off = compare_transforms(&d.x, &known);
            apart = (apart.0 + between.rotation_deg, apart.1 + between.translation_norm);
            error = (error.0 + off.rotation_deg, error.1 + off.translation_norm);
        }
        println!(
            "{}: the two oracles {:.5}° / {:.4} mm apart, their error {:.5}° / {:.4} mm (means of 20)",
            r.label(),
            apart.0 / 20.0,
            apart.1 / 20.0,
            error.0 / 20.0,
            error.1 / 20.0
        );
        assert!(apart.0 <= 0.02 * error.0, "{}: rotation", r.label());
        assert!(apart.1 <= 0.02 * error.1, "{}: translation", r.label());
    }
}

/// DH errors, shared by every pair, dominating a precise camera: with the robot's accuracy
/// stated (as a pairs file with `joints` and `robot_accuracy` gives it), the default's
/// generalized least squares uses their correlation and comes near the solve with the true
/// errors, which the default without it, weighting the pairs as independent, does not.
#[test]
fn a_stated_robot_accuracy_brings_the_default_near_the_true_errors_solve_on_dh_errors() {
    let r = Regime {
        robot: RobotNoise::Dh {
            length_mm: 0.5,
            angle_deg: 0.05,
        },
        camera: iso(0.01, 0.3),
        pairs: 20,
        spread_deg: 45.0,
        setup: Setup::EyeInHand,
    };
    let s = compare(&r, 30, 5300).unwrap();
    let stated = s.stated.as_ref().expect("a DH regime has the stated form");
    let (default, oracle) = (s.default.translation_mm, s.oracle.translation_mm);
    println!(
        "{}: translation error default {default:.3} mm, accuracy stated {:.3} mm, true errors {oracle:.3} mm, \
         true errors with the pairs independent {:.3} mm",
        r.label(),
        stated.translation_mm,
        s.oracle_independent.translation_mm
    );
    assert_eq!(s.draws, 30);
    // Measured: 0.680 mm stated, 0.681 mm with the true errors, 0.797 mm without.
    assert!(
        stated.translation_mm <= 1.05 * oracle,
        "stated {:.3} mm",
        stated.translation_mm
    );
    assert!(
        stated.translation_mm <= 0.9 * default,
        "stated {:.3} mm",
        stated.translation_mm
    );
}
