//! Planning the static method on the UR5e cell of the planning tests: the predicted σ of the
//! chosen configurations' mean agrees with a Monte Carlo of the static chain (eq. 4, the
//! simulator's probing and marker draws, PnP on noisy corners, the mean), and the chosen set's
//! predicted σ is no worse than the median of random feasible sets of the same size.

use handeye::camera::board_pose;
use handeye::geometry::{Board, Camera, Flange, MeanMethod, Se3, Tracker, Transform, mean, so3};
use handeye::measure::{
    BlockOptions, FitOptions, FlangeOptions, ProbedPoint, RegisterOptions, block_frame, flange_frame, register,
};
use handeye::motion::Setup;
use handeye::plan::static_plan::StaticModel;
use handeye::plan::{StaticNoise, StaticPlan, StaticPlanOptions, plan_static};
use handeye::sim::{CellSpec, Gaussian, Preset, build};
use handeye::stats::median;
use handeye::uncertainty::budget::Linear;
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
/// Without `own_noise` the configurations' markers and corners are exact: only the shared
/// errors remain.
fn trial(plan: &StaticPlan, noise: &StaticNoise, seed: u64, own_noise: bool) -> (Vector3<f64>, Vector3<f64>) {
    let own = if own_noise { 1.0 } else { 0.0 };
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
                .map(|(id, m)| (id.clone(), a.transform_point(m) + g.vec3(own * noise.marker_sigma_mm)))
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
                    let d = Vector3::new(g.normal(), g.normal(), 0.0) * own * noise.corner_sigma_px;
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
    let compare = |what: &str, covariance, own_noise| {
        let errors: Vec<(Vector3<f64>, Vector3<f64>)> =
            (0..300).map(|t| trial(&plan, &o.noise, 100 + t, own_noise)).collect();
        let rot = rms(&errors.iter().map(|e| e.0).collect::<Vec<_>>());
        let tr = rms(&errors.iter().map(|e| e.1).collect::<Vec<_>>());
        let (pr, pt) = frame_sigmas(covariance, &c.hand_eye);
        let (r_ratio, t_ratio) = (rot.norm() / pr.norm(), tr.norm() / pt.norm());
        println!(
            "{what}: Monte Carlo / predicted: rotation {:.4}° / {:.4}° ({r_ratio:.3}), translation {:.4} / {:.4} mm ({t_ratio:.3})",
            rot.norm().to_degrees(),
            pr.norm().to_degrees(),
            tr.norm(),
            pt.norm()
        );
        assert!(
            (0.75..=1.25).contains(&r_ratio),
            "{what}, rotation: {rot} vs predicted {pr}"
        );
        assert!(
            (0.75..=1.25).contains(&t_ratio),
            "{what}, translation: {tr} vs predicted {pt}"
        );
        (pr.norm(), pt.norm())
    };
    let (pr, pt) = compare("the mean", &plan.covariance, true);
    // The floor: with the configurations' own markers and corners exact, what remains is the
    // shared errors' share, below the whole.
    let (fr, ft) = compare("the shared floor", &plan.shared_covariance, false);
    assert!(fr > 0.0 && fr < pr && ft < pt, "floor {fr}, {ft}; whole {pr}, {pt}");
}

#[test]
fn the_chosen_set_is_no_worse_than_the_median_random_set_and_the_count_stops_by_gain() {
    let c = cell(Setup::EyeInHand);
    let plan = plan_static(&c, &options(None)).unwrap();
    let n = plan.stations.len();
    assert!(
        n >= 1 && n == plan.steps.len(),
        "{n} configurations, {} steps",
        plan.steps.len()
    );
    let total = |cov| {
        let (r, t) = frame_sigmas(cov, &c.hand_eye);
        (r.norm(), t.norm())
    };
    let (pr, pt) = total(&plan.covariance);
    let rr: Vec<f64> = plan.random_covariances.iter().map(|k| total(k).0).collect();
    let rt: Vec<f64> = plan.random_covariances.iter().map(|k| total(k).1).collect();
    assert_eq!(rr.len(), 40);
    let (mr, mt) = (median(&rr), median(&rt));
    println!(
        "{n} configurations ({}): plan {:.4}° {pt:.4} mm, median random set {:.4}° {mt:.4} mm",
        plan.stopped,
        pr.to_degrees(),
        mr.to_degrees()
    );
    assert!(pr <= mr && pt <= mt, "plan {pr}, {pt}; median random {mr}, {mt}");
    // Each greedy step lowered the σ; the stop is said.
    let dets: Vec<f64> = plan.steps.iter().map(|k| k.determinant()).collect();
    assert!(dets.windows(2).all(|w| w[1] < w[0]), "{dets:?}");
    assert!(
        plan.stopped.contains('%') || plan.stopped.contains("most"),
        "{}",
        plan.stopped
    );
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

/// The model's covariance from sums is [`Linear::mean`]'s of the candidates' errors (the
/// pipeline's own arithmetic), and its floor is the shared sources' contributions.
#[test]
fn the_model_s_sums_are_the_budget_s_mean() {
    let c = cell(Setup::EyeInHand);
    let o = options(Some(5));
    let plan = plan_static(&c, &o).unwrap();
    let model = StaticModel::new(&c, &plan.stations, &o.noise, (o.tolerance_deg, o.tolerance_mm)).unwrap();
    for set in [vec![0], vec![1, 3], vec![4, 0, 2, 1, 3]] {
        let items: Vec<Linear> = set.iter().map(|&i| model.errors[i].clone()).collect();
        let m = Linear::mean(&items);
        let want = m.covariance(&model.sources);
        let floor: nalgebra::Matrix6<f64> = m
            .contributions(&model.sources)
            .into_iter()
            .filter(|(k, _)| *k < model.shared)
            .map(|(_, c)| c)
            .sum();
        let got = model.covariance(&set);
        assert!((got - want).norm() <= 1e-12 * want.norm(), "{set:?}: {got} vs {want}");
        let got = model.shared_covariance(&set);
        assert!(
            (got - floor).norm() <= 1e-12 * floor.norm(),
            "{set:?}: {got} vs {floor}"
        );
    }
    // The plan's covariance is its stations' (in the order chosen).
    let all: Vec<usize> = (0..5).collect();
    assert!((model.covariance(&all) - plan.covariance).norm() <= 1e-12 * plan.covariance.norm());
}
