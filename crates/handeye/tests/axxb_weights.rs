//! The default AX=XB workflow against the closed forms on the same seeded draws, over a subset of
//! the noise regimes of `handeye::sim::regimes` (issue 13, item 3; the whole grid is printed by
//! `cargo run --release -p handeye --example axxb_regimes`, docs/accuracy.md). Asserted: on
//! every regime of the subset, the default's mean error is at most 1.25× the best closed form's,
//! in rotation and in translation; that the weighted solve with the true noise gains over
//! Park with PnP-like camera noise and not with isotropic noise; and that the default, which
//! estimates the noise, is near that solve in both. Not asserted, because it does not hold: the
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
        let oracle = s.oracle.expect("flange pose errors have the model's shapes");
        let near = s.default.translation_mm / oracle.translation_mm;
        assert!(
            near <= 1.1,
            "{}: the default's translation error {near:.2}× the known-noise solve's",
            r.label()
        );
    }
}
