//! Planning the static method on the UR5e cell of the planning tests: the predicted σ of the
//! chosen configurations' mean agrees with a Monte Carlo of the static chain (eq. 4, the
//! simulator's probing and marker draws, PnP on noisy corners, the mean), and the chosen set's
//! predicted σ is no worse than the median of random feasible sets of the same size.

use handeye::camera::board_pose;
use handeye::geometry::{Board, Camera, Flange, MeanMethod, Se3, Tracker, Transform, mean, so3};
use handeye::measure::{BlockOptions, FitOptions, FlangeOptions, ProbedPoint, RegisterOptions, block_frame, flange_frame, register};
use handeye::motion::Setup;
use handeye::plan::{StaticNoise, StaticPlan, StaticPlanOptions, plan_static};
use handeye::sim::{CellSpec, Gaussian, Preset, build};
use handeye::uncertainty::frame_sigmas;
use nalgebra::{Point2, Point3, Vector3};

#[path = "common/plan_cell.rs"]
mod plan_cell;
use plan_cell::cell;

fn options(configurations: Option<usize>) -> StaticPlanOptions {
    StaticPlanOptions {
        configurations,
        candidates: 60,
        random_plans: 40,
        seed: 3,
        ..StaticPlanOptions::default()
    }
}

fn named(points: &[(String, Point3<f64>)], name: &str) -> Vec<Point3<f64>> {
    points.iter().filter(|(n, _)| n == name).map(|(_, p)| *p).collect()
}

fn probed(points: &[(String, Point3<f64>)]) -> Vec<ProbedPoint> {
    points
        .iter()
        .enumerate()
        .map(|(i, (id, p))| ProbedPoint {
            position: *p,
            id: Some(id.clone()),
            label: None,
            line: i + 1,
        })
        .collect()
}

/// One trial of the static chain for the plan's views: the simulator's cell `seed` gives the
/// block and flange probing and the reference markers (its noise); each configuration's markers
/// and corners get fresh noise; eq. 4 per configuration, then the chordal mean. Returns the
/// mean's rotation error `log(R̂·Rᵀ)` (rad) and translation error (mm) against the plan's X.
fn trial(plan: &StaticPlan, noise: &StaticNoise, seed: u64) -> (Vector3<f64>, Vector3<f64>) {
    let c = cell(Setup::EyeInHand);
    let spec = CellSpec::preset(Preset::Paper).unwrap();
    let sim = build(&spec, seed).unwrap();
    let fit = FitOptions {
        sigma: Some(noise.probe_sigma_mm),
        ..FitOptions::default()
    };
    let b = &sim.block_probe.points;
    let world = block_frame(
        &named(b, "primary"),
        &named(b, "secondary"),
        &named(b, "tertiary"),
        &BlockOptions {
            fit: fit.clone(),
            ..BlockOptions::default()
        },
    )
    .unwrap();
    let f = &sim.flange_probe.points;
    let flange = flange_frame(
        &named(f, "face"),
        &named(f, "cylinder"),
        &named(f, "pin"),
        &FlangeOptions {
            fit,
            ..FlangeOptions::default()
        },
    )
    .unwrap();
    let flange_from_tracker = flange.tracker_from_flange.inverse();
    let reference: Vec<(String, Point3<f64>)> = sim
        .reference_markers
        .iter()
        .map(|(id, p)| (id.clone(), flange_from_tracker.se3().transform_point(p)))
        .collect();
    let reference = probed(&reference);
    let tracker_from_board_true = spec.tracker_from_world * sim.world_from_board;
    let tracker_from_board: Transform<Tracker, Board> =
        world.tracker_from_world * Transform::from_se3(spec.world_from_board_nominal);
    let x = c.hand_eye;
    let object = c.board.object_points().unwrap();
    let mut g = Gaussian::stream(seed, 7);
    let estimates: Vec<Se3> = plan
        .stations
        .iter()
        .map(|s| {
            let a = tracker_from_board_true * s.camera_from_target.inverse() * x.inverse();
            let measured: Vec<(String, Point3<f64>)> = spec
                .markers_in_flange
                .iter()
                .map(|(id, m)| (id.clone(), a.transform_point(m) + g.vec3(noise.marker_sigma_mm)))
                .collect();
            let options = RegisterOptions::default();
            let a_hat = register::<Tracker, Flange>(&reference, &probed(&measured), &options)
                .unwrap()
                .transform
                .transform;
            let (obj, img): (Vec<Point3<f64>>, Vec<Point2<f64>>) = s
                .corners
                .iter()
                .map(|(i, uv)| {
                    let d = Vector3::new(g.normal(), g.normal(), 0.0) * noise.corner_sigma_px;
                    (object[*i], Point2::new(uv.x + d.x, uv.y + d.y))
                })
                .unzip();
            let pose = board_pose(&c.camera, &obj, &img).unwrap();
            let c_hat: Transform<Camera, Board> = Transform::from_se3(pose.camera_from_board);
            *handeye::chain::flange_from_camera(&a_hat, &tracker_from_board, &c_hat).se3()
        })
        .collect();
    let m = mean(&estimates, MeanMethod::Chordal).unwrap().mean;
    (
        so3::log(&(m.rotation * x.rotation.inverse())),
        m.translation - x.translation,
    )
}

fn rms(v: &[Vector3<f64>]) -> Vector3<f64> {
    (v.iter().map(|e| e.component_mul(e)).sum::<Vector3<f64>>() / v.len() as f64).map(f64::sqrt)
}

#[test]
fn the_predicted_sigma_of_a_chosen_set_agrees_with_a_monte_carlo_of_the_static_chain() {
    let c = cell(Setup::EyeInHand);
    let o = options(Some(4));
    let plan = plan_static(&c, &o).unwrap();
    assert_eq!(plan.stations.len(), 4);
    let errors: Vec<(Vector3<f64>, Vector3<f64>)> = (0..300).map(|t| trial(&plan, &o.noise, 100 + t)).collect();
    let rot = rms(&errors.iter().map(|e| e.0).collect::<Vec<_>>());
    let tr = rms(&errors.iter().map(|e| e.1).collect::<Vec<_>>());
    let (pr, pt) = frame_sigmas(&plan.covariance, &c.hand_eye);
    let (r_ratio, t_ratio) = (rot.norm() / pr.norm(), tr.norm() / pt.norm());
    println!(
        "Monte Carlo / predicted: rotation {:.4}° / {:.4}° ({r_ratio:.3}), translation {:.4} / {:.4} mm ({t_ratio:.3})",
        rot.norm().to_degrees(),
        pr.norm().to_degrees(),
        tr.norm(),
        pt.norm()
    );
    assert!((0.75..=1.25).contains(&r_ratio), "rotation: {rot} vs predicted {pr}");
    assert!((0.75..=1.25).contains(&t_ratio), "translation: {tr} vs predicted {pt}");
    // The shared floor is part of the prediction and below it.
    let (fr, ft) = frame_sigmas(&plan.shared_covariance, &c.hand_eye);
    assert!(fr.norm() > 0.0 && fr.norm() <= pr.norm() && ft.norm() <= pt.norm());
}

#[test]
fn the_chosen_set_is_no_worse_than_the_median_random_set_and_the_count_stops_by_gain() {
    let c = cell(Setup::EyeInHand);
    let plan = plan_static(&c, &options(None)).unwrap();
    let n = plan.stations.len();
    assert!(n >= 1 && n == plan.steps.len(), "{n} configurations, {} steps", plan.steps.len());
    let total = |cov| {
        let (r, t) = frame_sigmas(cov, &c.hand_eye);
        (r.norm(), t.norm())
    };
    let (pr, pt) = total(&plan.covariance);
    let mut rr: Vec<f64> = plan.random_covariances.iter().map(|k| total(k).0).collect();
    let mut rt: Vec<f64> = plan.random_covariances.iter().map(|k| total(k).1).collect();
    rr.sort_by(f64::total_cmp);
    rt.sort_by(f64::total_cmp);
    assert_eq!(rr.len(), 40);
    assert!(pr <= rr[20] && pt <= rt[20], "plan {pr}, {pt}; median random {}, {}", rr[20], rt[20]);
    // Each greedy step lowered the σ; the stop is said.
    let dets: Vec<f64> = plan.steps.iter().map(|k| k.determinant()).collect();
    assert!(dets.windows(2).all(|w| w[1] < w[0]), "{dets:?}");
    assert!(plan.stopped.contains('%') || plan.stopped.contains("most"), "{}", plan.stopped);
}

#[test]
fn eye_to_hand_and_bad_options_are_refused() {
    let e = plan_static(&cell(Setup::EyeToHand), &options(Some(3))).unwrap_err();
    assert_eq!(e.exit_code(), 2);
    let bad = StaticPlanOptions {
        min_gain: 1.5,
        ..options(None)
    };
    let e = plan_static(&cell(Setup::EyeInHand), &bad).unwrap_err();
    assert!(e.to_string().contains("min_gain"), "{e}");
}
