//! Two streams with their own clocks (issue 13 item 4, `motion::calibrate_streams`) against
//! exact synthetic truth: 40 s at 125 Hz (robot) and 30 Hz (camera, 10 % of the frames dropped),
//! the camera's clock 37 ms behind, camera noise 0.2 mm / 0.01°.

mod common;

use common::gauss3;
use handeye::Error;
use handeye::geometry::{Se3, so3};
use handeye::io::LengthUnit;
use handeye::motion::{
    AxxbMethod, CalibrateOptions, PoseStream, Selection, Setup, StreamOptions, Streams, calibrate_streams,
};
use nalgebra::{Vector3, Vector6};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const OFFSET: f64 = 0.037;

/// The flange pose at robot time `t`: turns about spread axes at varying speeds.
fn trajectory(t: f64, motion: Motion) -> Se3 {
    let w = match motion {
        Motion::Varied => Vector3::new(
            0.5 * (0.7 * t).sin() + 0.2 * (1.9 * t).sin(),
            0.4 * (0.5 * t + 1.0).sin() + 0.15 * (2.3 * t).sin(),
            0.6 * (0.3 * t + 2.0).sin() + 0.2 * (1.3 * t).sin(),
        ),
        Motion::ConstantSpeed => Vector3::new(0.2, -0.1, 0.3) * t,
        Motion::AtRest => {
            return Se3::from_rotvec_translation(&Vector3::new(0.2, -0.1, 0.3), &Vector3::new(500.0, 0.0, 400.0));
        }
    };
    let p = Vector3::new(
        500.0 + 150.0 * (0.4 * t).sin(),
        150.0 * (0.6 * t + 0.5).sin(),
        400.0 + 100.0 * (0.8 * t + 1.0).sin(),
    );
    Se3::from_rotvec_translation(&w, &p)
}

#[derive(Clone, Copy)]
enum Motion {
    Varied,
    ConstantSpeed,
    AtRest,
}

fn perturb(rng: &mut ChaCha8Rng, r: f64, t: f64) -> Se3 {
    Se3::exp(&Vector6::from_iterator(
        gauss3(rng, r).iter().chain(gauss3(rng, t).iter()).copied(),
    ))
}

/// The robot and camera streams and the truth X (eye-in-hand).
fn streams(seed: u64, motion: Motion) -> (PoseStream, PoseStream, Se3) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let x = Se3::from_rotvec_translation(&Vector3::new(0.1, -0.2, 1.5), &Vector3::new(50.0, -30.0, 80.0));
    let y = Se3::from_rotvec_translation(&Vector3::new(3.0, 0.1, 0.2), &Vector3::new(600.0, 100.0, 50.0));
    let rt: Vec<f64> = (0..=5000).map(|k| k as f64 / 125.0).collect();
    let robot = PoseStream::new(
        rt.clone(),
        rt.iter().map(|&t| trajectory(t, motion)).collect(),
        LengthUnit::Millimetre,
    )
    .unwrap();
    let (mut ct, mut cp) = (Vec::new(), Vec::new());
    for k in 0..1165 {
        // Camera time τ on the camera's clock; robot time τ + OFFSET.
        let tau = 0.6 + k as f64 / 30.0;
        if rng.random::<f64>() < 0.1 {
            continue;
        }
        let a = trajectory(tau + OFFSET, motion);
        ct.push(tau);
        cp.push(x.inverse() * a.inverse() * y * perturb(&mut rng, 0.01f64.to_radians(), 0.2));
    }
    let camera = PoseStream::new(ct, cp, LengthUnit::Millimetre).unwrap();
    (robot, camera, x)
}

fn errors(estimate: &Se3, truth: &Se3) -> (f64, f64) {
    (
        so3::angle_between(&estimate.rotation, &truth.rotation).to_degrees(),
        (estimate.translation - truth.translation).norm(),
    )
}

#[test]
fn the_clock_offset_and_x_are_recovered_from_two_streams() {
    let (robot, camera, x) = streams(1, Motion::Varied);
    let s = Streams {
        robot: &robot,
        camera: &camera,
        setup: Setup::EyeInHand,
        unit: LengthUnit::Millimetre,
    };
    let nonlinear = Selection::One(AxxbMethod::Nonlinear);
    let options = CalibrateOptions::default();
    let cal = calibrate_streams(s, nonlinear, &options, &StreamOptions::default()).unwrap();
    let offset = cal.clock_offset_s.expect("the offset is reported");
    let (er, et) = errors(&cal.solution.x, &x);
    let known = StreamOptions {
        known_offset_s: Some(OFFSET),
        ..StreamOptions::default()
    };
    let reference = calibrate_streams(s, nonlinear, &options, &known).unwrap();
    let (kr, kt) = errors(&reference.solution.x, &x);
    eprintln!(
        "offset {:.4} ± {:.4} ms (truth {} ms); X off by {er:.4}° / {et:.3} mm, with the offset known {kr:.4}° / {kt:.3} mm",
        1e3 * offset.value,
        1e3 * offset.std,
        1e3 * OFFSET
    );
    assert!((offset.value - OFFSET).abs() < 1e-3, "{offset:?}");
    assert!(
        offset.std > 0.0 && (offset.value - OFFSET).abs() < 5.0 * offset.std.max(1e-5),
        "{offset:?}"
    );
    assert!(er < 0.05 && et < 0.5, "{er}° / {et} mm");
    assert!(
        er <= 1.1 * kr && et <= 1.1 * kt,
        "{er}° / {et} mm against {kr}° / {kt} mm"
    );
    assert!(cal.consistent() && cal.solution.covariance.is_some());
}

#[test]
fn a_robot_at_rest_or_at_constant_speed_is_refused() {
    for motion in [Motion::ConstantSpeed, Motion::AtRest] {
        let (robot, camera, _) = streams(2, motion);
        let s = Streams {
            robot: &robot,
            camera: &camera,
            setup: Setup::EyeInHand,
            unit: LengthUnit::Millimetre,
        };
        let e = calibrate_streams(
            s,
            Selection::One(AxxbMethod::Nonlinear),
            &CalibrateOptions::default(),
            &StreamOptions::default(),
        )
        .unwrap_err();
        assert!(matches!(e, Error::Degenerate { .. }), "{e}");
        assert!(
            e.to_string()
                .contains("clock offset between the streams is not determined"),
            "{e}"
        );
    }
}

#[test]
fn camera_times_outside_the_robot_stream_are_refused() {
    let (robot, camera, _) = streams(3, Motion::Varied);
    let late: Vec<f64> = camera.t.iter().map(|t| t + 2.0).collect();
    let camera = PoseStream::new(late, camera.poses.clone(), LengthUnit::Millimetre).unwrap();
    let s = Streams {
        robot: &robot,
        camera: &camera,
        setup: Setup::EyeInHand,
        unit: LengthUnit::Millimetre,
    };
    let e = calibrate_streams(
        s,
        Selection::One(AxxbMethod::Nonlinear),
        &CalibrateOptions::default(),
        &StreamOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(e, Error::Input(_)), "{e}");
    assert!(e.to_string().contains("outside the robot stream"), "{e}");
}
