//! Station planning on a simulated UR5e cell (camera on the flange, chessboard on the table):
//! every planned station is feasible by an independent check (forward kinematics, projection
//! of the corners, limits), the plan's predicted σ of X is below that of random feasible plans,
//! a seed gives the same plan, and a Monte Carlo of the plan's stations (corner and joint
//! noise, PnP, nonlinear AX=XB) has the spread of X the plan predicts.

use handeye::camera::board_pose;
use handeye::geometry::{Se3, so3};
use handeye::io::{LengthUnit, ReadOptions};
use handeye::motion::pairs_file::parse_pose_pairs;
use handeye::motion::{AxxbMethod, AxxbOptions, PosePair, PoseSet, Setup, solve_axxb_unchecked};
use handeye::plan::design::random_subset;
use handeye::plan::output::{PlanOut, plan_files};
use handeye::plan::{
    Feasibility, Plan, PlanCell, PlanNoise, PlanOptions, PlanSources, Station, feasible_candidates, plan, plan_document,
};
use handeye::robot::KinematicAccuracy;
use handeye::robot::parse_joint_table;
use handeye::sim::Gaussian;
use handeye::uncertainty::{PoseErrors, frame_sigmas};
use nalgebra::{DMatrix, Matrix6, Point3, Vector3};

#[path = "common/plan_cell.rs"]
mod plan_cell;
use plan_cell::cell;

fn options(stations: usize, seed: u64) -> PlanOptions {
    PlanOptions {
        stations,
        seed,
        candidates: 300,
        random_plans: 50,
        noise: PlanNoise {
            corner_sigma_px: 0.1,
            joint_sigma_deg: 0.005,
        },
        ..PlanOptions::default()
    }
}

/// The error of X in one trial: rotation (rad) and translation (mm).
type XError = (Vector3<f64>, Vector3<f64>);

fn angle_between(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}

/// The station's feasibility from its joints alone: limits, forward kinematics, every corner
/// and the board's corners (outer squares included) in the image with the margin, the tilt.
fn assert_feasible(cell: &PlanCell, limits: &Feasibility, s: &Station) {
    for (q, j) in s.joints.iter().zip(&cell.robot.joints) {
        let (lo, hi) = j.limits.unwrap();
        assert!(*q >= lo && *q <= hi, "joint {q} outside [{lo}, {hi}]");
    }
    let a = *cell.robot.forward(&s.joints).unwrap().se3();
    let a_side = match cell.setup {
        Setup::EyeInHand => a,
        Setup::EyeToHand => a.inverse(),
    };
    let c = cell.hand_eye.inverse() * a_side.inverse() * cell.target;
    let (w, h) = cell.camera.image_size.unwrap();
    let m = limits.margin_px;
    let square = 30.0;
    // Corners (i·30, j·30) for i < 8, j < 6, and the outline one square beyond.
    let mut points: Vec<Point3<f64>> = (0..6)
        .flat_map(|j| (0..8).map(move |i| Point3::new(i as f64 * square, j as f64 * square, 0.0)))
        .collect();
    for k in 0..=8 {
        let x = -square + k as f64 * 270.0 / 8.0;
        let y = -square + k as f64 * 210.0 / 8.0;
        points.extend([
            Point3::new(x, -square, 0.0),
            Point3::new(x, 180.0, 0.0),
            Point3::new(-square, y, 0.0),
            Point3::new(240.0, y, 0.0),
        ]);
    }
    for p in &points {
        let uv = cell
            .camera
            .project(&c.transform_point(p))
            .expect("in front of the camera");
        assert!(
            uv.x >= m && uv.y >= m && uv.x <= w as f64 - 1.0 - m && uv.y <= h as f64 - 1.0 - m,
            "{p} projects to {uv} outside the image with its margin"
        );
    }
    let centre = c.transform_point(&Point3::new(105.0, 75.0, 0.0)).coords;
    let tilt = angle_between(&(c.rotation * Vector3::z()), &centre);
    assert!(tilt < limits.max_tilt_deg.to_radians(), "tilt {}°", tilt.to_degrees());
    assert!((centre.norm() - s.distance_mm).abs() < 1e-6);
}

/// The RSS of the per-axis σ (rotation rad, translation mm) of a covariance of X.
fn totals(cov: &Matrix6<f64>, x: &Se3) -> (f64, f64) {
    let (r, t) = frame_sigmas(cov, x);
    (r.norm(), t.norm())
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[test]
fn planned_stations_are_feasible_and_beat_random_plans() {
    let cell = cell(Setup::EyeInHand);
    let opts = options(8, 7);
    let p = plan(&cell, &opts).unwrap();
    assert_eq!(p.stations.len(), 8);
    for s in &p.stations {
        assert_feasible(&cell, &opts.feasibility, s);
    }
    let (rot, tr) = totals(&p.covariance, &cell.hand_eye);
    let mut random_rot: Vec<f64> = p
        .random_covariances
        .iter()
        .map(|c| totals(c, &cell.hand_eye).0)
        .collect();
    let mut random_tr: Vec<f64> = p
        .random_covariances
        .iter()
        .map(|c| totals(c, &cell.hand_eye).1)
        .collect();
    assert!(random_rot.len() >= 45, "{} random plans determine X", random_rot.len());
    let (mr, mt) = (median(&mut random_rot), median(&mut random_tr));
    eprintln!(
        "plan σ {:.5}° {:.4} mm; random median {:.5}° {:.4} mm",
        rot.to_degrees(),
        tr,
        mr.to_degrees(),
        mt
    );
    assert!(
        rot < mr && tr < mt,
        "plan {rot} rad {tr} mm against random medians {mr} rad {mt} mm"
    );
    // The same seed gives the same plan; another seed another.
    assert_eq!(plan(&cell, &opts).unwrap(), p);
    let other: Plan = plan(&cell, &options(8, 8)).unwrap();
    assert_ne!(other.stations, p.stations);
}

#[test]
fn eye_to_hand_stations_are_feasible() {
    let cell = cell(Setup::EyeToHand);
    let opts = PlanOptions {
        candidates: 150,
        ..options(6, 3)
    };
    let sources = PlanSources {
        robot: "ur5e",
        camera: std::path::Path::new("camera.json"),
    };
    let out = plan_document(&cell, &opts, &sources, LengthUnit::Millimetre).unwrap();
    assert_eq!(out.stations.len(), 6);
    let p = plan(&cell, &opts).unwrap();
    for s in &p.stations {
        assert_feasible(&cell, &opts.feasibility, s);
    }
    assert!(out.predicted_sigma.rotation_total_deg > 0.0 && out.predicted_sigma.translation_total > 0.0);
    // The document round-trips.
    let text = serde_json::to_string(&out).unwrap();
    assert_eq!(serde_json::from_str::<PlanOut>(&text).unwrap(), out);
    // The files: the joint table reads back by id; the skeleton, with each station's
    // camera_from_target filled in, is a pose-pairs file from which AX=XB recovers X.
    let dir = tempfile::tempdir().unwrap();
    let written = plan_files(dir.path(), &out, "ur5e", &[]).unwrap();
    assert_eq!(written.len(), 3);
    let table = parse_joint_table(&std::fs::read_to_string(dir.path().join("joints.csv")).unwrap(), true).unwrap();
    for ((id, q), s) in table.iter().zip(&p.stations) {
        assert!(id.starts_with('s'));
        assert!(q.iter().zip(&s.joints).all(|(a, b)| (a - b).abs() < 1e-7), "{id}");
    }
    let mut pairs: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("pairs.json")).unwrap()).unwrap();
    for (pair, s) in pairs["pairs"].as_array_mut().unwrap().iter_mut().zip(&out.stations) {
        assert_eq!(pair["id"], serde_json::json!(s.id));
        pair["camera_from_target"] = serde_json::json!({"matrix": s.camera_from_target.matrix});
    }
    let set = parse_pose_pairs(&pairs, Some(dir.path()), &ReadOptions::default()).unwrap();
    assert_eq!(set.setup, Setup::EyeToHand);
    let x = solve_axxb_unchecked(&set, AxxbMethod::Nonlinear, &AxxbOptions::default())
        .unwrap()
        .x;
    assert!(so3::angle_between(&x.rotation, &cell.hand_eye.rotation) < 1e-9);
    assert!((x.translation - cell.hand_eye.translation).norm() < 1e-6);
}

#[test]
fn bad_options_are_refused_naming_the_field() {
    let cell = cell(Setup::EyeInHand);
    let cases = [
        (options(2, 1), "stations"),
        (
            PlanOptions {
                tolerance_mm: 0.0,
                ..options(8, 1)
            },
            "tolerance_mm",
        ),
        (
            PlanOptions {
                feasibility: Feasibility {
                    max_tilt_deg: 95.0,
                    ..Feasibility::default()
                },
                ..options(8, 1)
            },
            "feasibility.max_tilt_deg",
        ),
    ];
    for (o, field) in cases {
        match plan(&cell, &o) {
            Err(handeye::Error::Input(e)) => assert_eq!(e.item.as_deref(), Some(field), "{e}"),
            other => panic!("{field}: {other:?}"),
        }
    }
    let mut no_size = cell.clone();
    no_size.camera.image_size = None;
    assert!(matches!(plan(&no_size, &options(8, 1)), Err(handeye::Error::Input(_))));
}

/// Errors of X (rotation rad, translation mm) over `trials` simulations of the stations: the
/// corners projected exactly plus Gaussian noise, PnP, the joints plus noise, forward kinematics,
/// then nonlinear AX=XB with the board poses' covariances and the joint noise stated.
fn monte_carlo(cell: &PlanCell, stations: &[Station], noise: &PlanNoise, trials: usize, seed: u64) -> Vec<XError> {
    let mut g = Gaussian::new(seed);
    let obj = cell.board.object_points().unwrap();
    let sq = noise.joint_sigma_deg.to_radians();
    let accuracy = KinematicAccuracy {
        length_sigma_mm: 0.0,
        angle_sigma: 0.0,
        joint_sigma: sq,
    };
    (0..trials)
        .map(|_| {
            let mut pairs = Vec::new();
            let mut joints = Vec::new();
            let mut camera_errors = Vec::new();
            for (k, s) in stations.iter().enumerate() {
                let image: Vec<_> = obj
                    .iter()
                    .map(|p| {
                        let uv = cell.camera.project(&s.camera_from_target.transform_point(p)).unwrap();
                        uv + nalgebra::Vector2::new(g.normal(), g.normal()) * noise.corner_sigma_px
                    })
                    .collect();
                let pose = board_pose(&cell.camera, &obj, &image).unwrap();
                let q: Vec<f64> = s.joints.iter().map(|v| v + sq * g.normal()).collect();
                let a = *cell.robot.forward(&q).unwrap().se3();
                let cov = pose.covariance.unwrap();
                let mut pair = PosePair::new(format!("s{k}"), a, pose.camera_from_board);
                pair.camera_covariance = Some(cov);
                pairs.push(pair);
                camera_errors.push((DMatrix::zeros(6, 0), cov));
                joints.push(q);
            }
            let robot_errors = cell.robot.pose_errors(&joints, &accuracy).unwrap();
            let set = PoseSet::new(cell.setup, LengthUnit::Millimetre, pairs)
                .unwrap()
                .with_robot_errors(robot_errors)
                .unwrap()
                .with_camera_errors(PoseErrors {
                    parameter_covariance: DMatrix::zeros(0, 0),
                    stations: camera_errors,
                })
                .unwrap();
            let x = solve_axxb_unchecked(&set, AxxbMethod::Nonlinear, &AxxbOptions::default())
                .unwrap()
                .x;
            let truth = cell.hand_eye;
            (
                so3::log(&(x.rotation * truth.rotation.inverse())),
                x.translation - truth.translation,
            )
        })
        .collect()
}

#[test]
fn monte_carlo_spread_matches_the_prediction_and_the_plan_beats_random_stations() {
    let cell = cell(Setup::EyeInHand);
    let opts = options(8, 11);
    let p = plan(&cell, &opts).unwrap();
    let trials = 300;
    let errors = monte_carlo(&cell, &p.stations, &opts.noise, trials, 5);
    let rms =
        |f: &dyn Fn(&XError) -> f64| (errors.iter().map(|e| f(e).powi(2)).sum::<f64>() / errors.len() as f64).sqrt();
    let (rot_mc, tr_mc) = (rms(&|e| e.0.norm()), rms(&|e| e.1.norm()));
    let (rot_pred, tr_pred) = totals(&p.covariance, &cell.hand_eye);
    let (rr, rt) = (rot_mc / rot_pred, tr_mc / tr_pred);
    eprintln!(
        "Monte Carlo σ {:.5}° {:.4} mm, predicted {:.5}° {:.4} mm: ratios {rr:.3} {rt:.3}",
        rot_mc.to_degrees(),
        tr_mc,
        rot_pred.to_degrees(),
        tr_pred
    );
    assert!(
        (0.85..1.15).contains(&rr) && (0.85..1.15).contains(&rt),
        "ratios {rr} {rt}"
    );
    // Random feasible stations of the same number: the median error of the plan's is at most
    // 0.7 times theirs (a new random set per 30 trials).
    let candidates = feasible_candidates(&cell, &opts).unwrap();
    let mut g = Gaussian::new(21);
    let mut random_errors = Vec::new();
    for k in 0..10 {
        let picked: Vec<Station> = random_subset(&mut g, candidates.stations.len(), 8)
            .into_iter()
            .map(|i| candidates.stations[i].clone())
            .collect();
        random_errors.extend(monte_carlo(&cell, &picked, &opts.noise, 30, 100 + k));
    }
    let med = |v: &[XError], rotation: bool| {
        let mut n: Vec<f64> = v
            .iter()
            .map(|e| if rotation { e.0.norm() } else { e.1.norm() })
            .collect();
        median(&mut n)
    };
    let (pr, pt) = (med(&errors, true), med(&errors, false));
    let (qr, qt) = (med(&random_errors, true), med(&random_errors, false));
    eprintln!(
        "median error: plan {:.5}° {:.4} mm, random {:.5}° {:.4} mm",
        pr.to_degrees(),
        pt,
        qr.to_degrees(),
        qt
    );
    assert!(
        pr <= 0.7 * qr && pt <= 0.7 * qt,
        "plan {pr} {pt} against random {qr} {qt}"
    );
}
