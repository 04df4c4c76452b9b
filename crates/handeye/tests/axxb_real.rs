//! AX=XB and AX=YB on real data from `../shared/data` (see its README), against published
//! results: ViSP's Franka Panda eye-in-hand calibration, MoveIt Calibration's 50 eye-to-hand
//! samples, camodocal's noisy pairs and the fishros/AUBO Euler CSVs; and a Monte Carlo replica of
//! the ViSP cell with known truth, comparing `nonlinear` with ViSP's cost.

mod common;

use handeye::geometry::{Se3, so3};
use handeye::io::LengthUnit;
use handeye::motion::pairs_file::{import_aubo, import_moveit, read_visp_pose_vector};
use handeye::motion::solve_axxb_unchecked;
use handeye::motion::solve_axyb_unchecked;
use handeye::motion::{
    AxxbMethod, AxxbOptions, AxybMethod, PosePair, PoseSet, Setup, StationNoise, check_motions, solve_axxb,
};
use nalgebra::Vector3;

fn deviation(estimate: &Se3, reference: &Se3) -> (f64, f64) {
    (
        so3::angle_between(&estimate.rotation, &reference.rotation).to_degrees(),
        (estimate.translation - reference.translation).norm(),
    )
}

/// ViSP's published eMc (flange_from_camera), from the ViSP tutorial:
/// t = (0.05771519632, −0.03392488515, −0.04227690244) m, θu in rad.
fn visp_published() -> Se3 {
    Se3::from_rotvec_translation(
        &Vector3::new(0.001783530191, 0.009173747947, 1.581782359),
        &Vector3::new(57.71519632, -33.92488515, -42.27690244),
    )
}

#[test]
fn visp_franka_eye_in_hand_matches_the_published_flange_from_camera() {
    let Some(dir) = common::shared_data("visp-franka-eye-in-hand") else {
        return;
    };
    let set = common::visp_set(&dir);
    let published = visp_published();
    let options = AxxbOptions::default();
    for method in AxxbMethod::ALL {
        let (s, _) = solve_axxb(&set, method, &options).unwrap_or_else(|e| panic!("{method}: {e}"));
        let (r, t) = deviation(&s.x, &published);
        eprintln!("visp {method:>10}: {r:.4}° {t:.3} mm from ViSP's published eMc");
        match method {
            AxxbMethod::Park | AxxbMethod::Horaud | AxxbMethod::Daniilidis => {
                assert!(r < 0.1 && t < 1.0, "{method}: {r:.4}°, {t:.3} mm")
            }
            // Tsai and Andreff are not in the acceptance list; they must still be close.
            AxxbMethod::Tsai | AxxbMethod::Andreff => assert!(r < 0.3 && t < 2.0, "{method}: {r:.4}°, {t:.3} mm"),
            // Seen: 0.072° / 1.15 mm. The published eMc is the minimum of ViSP's cost, not the
            // truth, and the two costs weigh the depth noise of these data differently: see
            // `visp_published_result_is_the_minimum_of_visps_own_cost`. 1.9 mm is the replica's
            // 95th percentile of the distance between the two estimators.
            AxxbMethod::Nonlinear => assert!(r < 0.1 && t < 1.9, "{method}: {r:.4}°, {t:.3} mm"),
        }
    }
    // ViSP's own cost on the same board poses reproduces ViSP's number (seen: 0.0012° / 0.008 mm),
    // so the published eMc is that cost's minimum and these board poses are ViSP's to that level.
    let park = solve_axxb_unchecked(&set, AxxbMethod::Park, &options).expect("park");
    let (r, t) = deviation(&visp_vvs(&set, park.x), &published);
    eprintln!("visp  ViSP's VVS cost: {r:.4}° {t:.3} mm");
    assert!(r < 0.005 && t < 0.02, "ViSP's cost: {r:.4}°, {t:.3} mm");
}

/// ViSP's hand-eye refinement (`vpHandEyeCalibration::calibrationVVS`), implemented here as an
/// independent reference: over every pair of stations `i < j`, `A = F_j⁻¹·F_i` (robot) and
/// `B = C_j·C_i⁻¹` (camera, `C = camera_from_target`), the residuals
/// `R_X·θu(B) − θu(A)` (rad) and `(R_A − I)·t_X − R_X·t_B + t_A` (metres), unweighted, summed in
/// squares and minimized over X from `x0`.
fn visp_vvs(set: &PoseSet, x0: Se3) -> Se3 {
    use handeye::solve::{self, Options, Problem};
    use nalgebra::{DVector, Matrix3, Vector6};
    struct Vvs(Vec<(Se3, Se3)>);
    impl Problem for Vvs {
        type Params = Se3;
        fn num_params(&self) -> usize {
            6
        }
        fn num_residuals(&self) -> usize {
            6 * self.0.len()
        }
        fn residuals(&self, x: &Se3, r: &mut DVector<f64>) {
            let t = x.translation * 1e-3;
            for (k, (a, b)) in self.0.iter().enumerate() {
                let rr = x.rotation * so3::log(&b.rotation) - so3::log(&a.rotation);
                let tt = (a.rotation.matrix() - Matrix3::identity()) * t - x.rotation * b.translation + a.translation;
                r.fixed_rows_mut::<3>(6 * k).copy_from(&rr);
                r.fixed_rows_mut::<3>(6 * k + 3).copy_from(&tt);
            }
        }
        fn retract(&self, x: &Se3, d: &DVector<f64>) -> Se3 {
            *x * Se3::exp(&Vector6::from_column_slice(d.as_slice()))
        }
    }
    let f: Vec<Se3> = set.pairs.iter().map(|p| p.base_from_flange).collect();
    let c: Vec<Se3> = set.pairs.iter().map(|p| p.camera_from_target).collect();
    let mut motions = Vec::new();
    for i in 0..f.len() {
        for j in i + 1..f.len() {
            let a = f[j].inverse() * f[i];
            let b = c[j] * c[i].inverse();
            motions.push((a.scale_translation(1e-3), b.scale_translation(1e-3)));
        }
    }
    solve::minimize(&Vvs(motions), x0, &Options::default())
        .expect("ViSP's cost")
        .params
}

/// The board poses from our own detection (calib-targets with the SaddlePoint refiner) and
/// board-pose fit with ViSP's intrinsics (`franka_camera.xml`), with their covariances.
fn visp_set_own_detection(dir: &std::path::Path) -> PoseSet {
    use handeye::board::{BoardSpec, CalibTargetsDetector, DetectOptions, detect_files};
    use handeye::camera::board_pose;
    let camera = handeye::camera::read_camera_file(&dir.join("franka_camera.xml"))
        .expect("camera")
        .camera;
    let spec: BoardSpec = "chessboard:9x6:23.6mm".parse().expect("board");
    let object = spec.object_points().expect("points");
    let paths: Vec<_> = (1..=8).map(|n| dir.join(format!("franka_image-{n}.png"))).collect();
    let found = detect_files(
        &paths,
        &spec,
        &CalibTargetsDetector::default(),
        &DetectOptions::default(),
        &|_| {},
    );
    let pairs = found
        .iter()
        .enumerate()
        .map(|(k, d)| {
            let n = k + 1;
            let pose = board_pose(&camera, &object, &d.points()).expect("board pose");
            PosePair {
                id: n.to_string(),
                base_from_flange: read_visp_pose_vector(&dir.join(format!("franka_pose_rPe_{n}.yaml")))
                    .expect("pose vector"),
                camera_from_target: pose.camera_from_board,
                camera_covariance: pose.covariance,
            }
        })
        .collect();
    PoseSet::new(Setup::EyeInHand, LengthUnit::Metre, pairs).expect("valid")
}

#[test]
fn visp_published_result_is_the_minimum_of_visps_own_cost() {
    let Some(dir) = common::shared_data("visp-franka-eye-in-hand") else {
        return;
    };
    let published = visp_published();
    let mut set = visp_set_own_detection(&dir);
    let options = AxxbOptions::default();
    for method in [AxxbMethod::Park, AxxbMethod::Horaud, AxxbMethod::Daniilidis] {
        let (s, _) = solve_axxb(&set, method, &options).unwrap_or_else(|e| panic!("{method}: {e}"));
        let (r, t) = deviation(&s.x, &published);
        eprintln!("visp (own detection) {method:>10}: {r:.4}° {t:.3} mm");
        assert!(r < 0.1 && t < 1.0, "{method}: {r:.4}°, {t:.3} mm");
    }
    // 1. ViSP's own cost on our board poses lands on ViSP's number (seen: 0.006° / 0.10 mm): our
    //    detection and board poses are not what separates us from the published value.
    let park = solve_axxb_unchecked(&set, AxxbMethod::Park, &options).expect("park");
    let (r, t) = deviation(&visp_vvs(&set, park.x), &published);
    eprintln!("visp (own detection) ViSP's VVS cost: {r:.4}° {t:.3} mm");
    assert!(r < 0.02 && t < 0.15, "ViSP's cost: {r:.4}°, {t:.3} mm");
    // 2. `nonlinear` minimizes a different cost: station residuals weighted by the noise estimated
    //    from the data (ViSP's weighs 1 rad against 1 m, and counts each station in 7 motions).
    //    Seen: 0.067° / 1.10 mm from the published value (0.069° / 1.13 mm from ViSP's cost on
    //    the same poses). The stations disagree by about 0.3° / 3 mm: the estimated noise is
    //    target rotation 0.17°, flange rotation 0.25°, isotropic translation 1.6 mm and 4.5 mm
    //    more along the camera's optical axis (`visp_real_data_show_a_depth_noise_component`: a
    //    depth component that large arises from isotropic noise in about 1 % of replicas). So X
    //    is determined only to σ ≈ 0.12–0.23° / 0.8–2.2 mm (the covariance below; the 2.2 mm
    //    along the axis the stations see least), and the published value lies well inside it
    //    (Mahalanobis² 1.48). `visp_cell_replica_nonlinear_is_at_least_as_accurate_as_visps_cost`
    //    replicates this cell with that noise and known truth: over 3000 draws RMS error
    //    nonlinear 0.287° / 2.51 mm, ViSP's cost 0.298° / 2.64 mm; the two estimates lie a median
    //    0.066° / 0.78 mm apart (p95 0.24° / 1.85 mm), and the real data's distance is an
    //    ordinary draw (48 % and 25 % of the draws farther apart). So the distance from ViSP's
    //    estimate is the distance between two estimators that weigh the depth noise differently,
    //    the better of them nonlinear; 0.05° is below its median, not a target an estimator can
    //    be built for. Bounds: 0.1° and the replica's p95 of 1.9 mm, and the published value
    //    inside the 95 % region of the covariance.
    for p in &mut set.pairs {
        p.camera_covariance = None;
    }
    let s = solve_axxb_unchecked(&set, AxxbMethod::Nonlinear, &options).expect("nonlinear");
    let (r, t) = deviation(&s.x, &published);
    let covariance = s.covariance.expect("covariance");
    let e = (published * s.x.inverse()).log();
    let m2 = (e.transpose() * covariance.try_inverse().expect("invertible") * e)[(0, 0)];
    let sigma: Vec<f64> = (0..6).map(|i| covariance[(i, i)].sqrt()).collect();
    eprintln!(
        "visp (own detection) nonlinear: {r:.4}° {t:.3} mm, Mahalanobis² of the published value {m2:.2}; \
         σ rotation {:.3?}°, translation {:.2?} mm",
        sigma[..3].iter().map(|v| v.to_degrees()).collect::<Vec<_>>(),
        &sigma[3..]
    );
    assert!(r < 0.1 && t < 1.9, "nonlinear: {r:.4}°, {t:.3} mm");
    // χ²₆ at 95 %: 12.59.
    assert!(m2 < 12.59, "{m2}");
}

#[test]
fn moveit_eye_to_hand_every_method_within_1_5_mm_and_0_35_degrees() {
    let Some(dir) = common::shared_data("moveit-pose-samples") else {
        return;
    };
    let file = import_moveit(&dir.join("pose_samples.json"), Setup::EyeToHand).expect("import");
    assert_eq!(file.set.pairs.len(), 50);
    // handeye_solver_test.cpp: t = (0.659, −0.249, 0.830) m, Euler (0.230, −2.540, 1.950) rad
    // with R = Rx(a)·Ry(b)·Rz(c) (Eigen eulerAngles(0, 1, 2)), rounded to 3 decimals.
    let r = so3::axis_rotation(0, 0.230) * so3::axis_rotation(1, -2.540) * so3::axis_rotation(2, 1.950);
    let published = Se3::new(r, Vector3::new(659.0, -249.0, 830.0));
    let options = AxxbOptions::default();
    check_motions(&file.set, &options.checks).expect("the samples determine X");
    for method in AxxbMethod::ALL {
        let s = solve_axxb_unchecked(&file.set, method, &options).unwrap_or_else(|e| panic!("{method}: {e}"));
        let (r, t) = deviation(&s.x, &published);
        eprintln!("moveit {method:>10}: {r:.4}° {t:.3} mm");
        assert!(r < 0.35 && t < 1.5, "{method}: {r:.4}°, {t:.3} mm");
    }
    for method in AxybMethod::ALL {
        let s = solve_axyb_unchecked(&file.set, method, &options).unwrap_or_else(|e| panic!("{method}: {e}"));
        let (r, t) = deviation(&s.x, &published);
        eprintln!("moveit {method:>10}: {r:.4}° {t:.3} mm");
        assert!(r < 0.35 && t < 1.5, "{method}: {r:.4}°, {t:.3} mm");
    }
}

#[test]
fn camodocal_solves_with_every_method_and_names_the_worst_pairs() {
    let Some(dir) = common::shared_data("camodocal-example") else {
        return;
    };
    let file = common::camodocal(&dir);
    assert_eq!(file.set.pairs.len(), 42);
    let options = AxxbOptions::default();
    let report = check_motions(&file.set, &options.checks).expect("determined");
    // The screw-invariant check names the station inconsistent with most others.
    let flagged = report.flagged_ids();
    eprintln!("camodocal: flagged {flagged:?}, ranking {:?}", &report.ranking[..5]);
    assert!(!flagged.is_empty(), "no pair flagged");
    let mut residual_rank = Vec::new();
    for method in AxxbMethod::ALL {
        let s = solve_axxb_unchecked(&file.set, method, &options).unwrap_or_else(|e| panic!("{method}: {e}"));
        assert!(s.x.to_matrix().iter().all(|v| v.is_finite()));
        if method == AxxbMethod::Park {
            let mut by: Vec<_> = s.consistency.pairs.iter().collect();
            by.sort_by(|a, b| b.rotation_deg.total_cmp(&a.rotation_deg));
            residual_rank = by.iter().map(|p| p.id.clone()).collect();
        }
    }
    for method in AxybMethod::ALL {
        let s = solve_axyb_unchecked(&file.set, method, &options).unwrap_or_else(|e| panic!("{method}: {e}"));
        assert!(s.x.to_matrix().iter().all(|v| v.is_finite()));
    }
    // Independent cross-check: the pair flagged before solving is among the five largest
    // rotation residuals after solving.
    assert!(
        residual_rank[..5].iter().any(|id| id == flagged[0]),
        "{flagged:?} vs {:?}",
        &residual_rank[..5]
    );
    // And the methods agree with each other (OpenCV's Park, Horaud and Daniilidis agree too).
    let park = solve_axxb_unchecked(&file.set, AxxbMethod::Park, &options).expect("park");
    let horaud = solve_axxb_unchecked(&file.set, AxxbMethod::Horaud, &options).expect("horaud");
    let (r, t) = deviation(&park.consistency.y, &horaud.consistency.y);
    assert!(r < 0.5 && t < 5.0, "park vs horaud flange_from_target: {r}°, {t} mm");
}

#[test]
fn fishros_aubo_csvs_import_and_the_three_pair_file_is_refused() {
    let Some(dir) = common::shared_data("fishros-aubo") else {
        return;
    };
    let options = AxxbOptions::default();
    let three = import_aubo(&dir.join("base_hand_on_eye_test_data.csv"), Setup::EyeInHand).expect("import");
    assert_eq!(three.set.pairs.len(), 3);
    // The first hand pose: R = Rz(107.82°)·Ry(0.236°)·Rx(177.28°), metres → mm.
    let p = &three.set.pairs[0].base_from_flange;
    let r = so3::axis_rotation(2, 107.82169371956397f64.to_radians())
        * so3::axis_rotation(1, 0.23589536602025146f64.to_radians())
        * so3::axis_rotation(0, 177.27956424635218f64.to_radians());
    assert!(so3::angle_between(&p.rotation, &r) < 1e-12);
    assert!((p.translation - Vector3::new(0.36945715011716274, -883.9821223981196, 552.3193840441242)).norm() < 1e-9);
    let e = solve_axxb(&three.set, AxxbMethod::Park, &options).unwrap_err();
    assert_eq!(e.exit_code(), 1);
    // Two independent motions whose axes are 4° apart: the translation along their common axis is
    // predicted to ±600 mm, which the observability check refuses, naming the part.
    let msg = e.to_string();
    assert!(
        msg.contains("the translation of flange_from_camera is not determined"),
        "{msg}"
    );
    assert!(msg.contains("spread 4.0°"), "{msg}");
    let i5 = import_aubo(&dir.join("base_aubo_i5_data.csv"), Setup::EyeInHand).expect("import");
    assert_eq!(i5.set.pairs.len(), 32);
    let (s, _) = solve_axxb(&i5.set, AxxbMethod::Park, &options).expect("i5 solves");
    // OpenCV 5.1's Park on the same file: t = (0.04491, 0.08646, −0.02042) m.
    let t_opencv = Vector3::new(44.91224100262602, 86.45787076455441, -20.424174148029);
    assert!((s.x.translation - t_opencv).norm() < 3.0, "{:?}", s.x.translation);
}

/// Root mean square.
fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
}

/// The `q`-quantile (nearest rank) of `v`.
fn quantile(v: &[f64], q: f64) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s[((q * s.len() as f64).ceil() as usize).clamp(1, s.len()) - 1]
}

/// The fraction of `v` above `limit`.
fn share(v: &[f64], limit: f64) -> f64 {
    v.iter().filter(|&&d| d > limit).count() as f64 / v.len() as f64
}

/// The real ViSP stations (our own detection, without the board-pose covariances), the
/// `nonlinear` fit to them and Park's X.
fn visp_real_fit(dir: &std::path::Path) -> (PoseSet, handeye::motion::HandEyeSolution, Se3) {
    let mut real = visp_set_own_detection(dir);
    for p in &mut real.pairs {
        p.camera_covariance = None;
    }
    let options = AxxbOptions::default();
    let fit = solve_axxb_unchecked(&real, AxxbMethod::Nonlinear, &options).expect("nonlinear");
    let park = solve_axxb_unchecked(&real, AxxbMethod::Park, &options).expect("park").x;
    (real, fit, park)
}

/// One draw of the replica, solved: `nonlinear`'s and ViSP's cost's X, and the depth
/// component `nonlinear` estimated.
struct ReplicaDraw {
    nonlinear: Se3,
    visp: Se3,
    depth: f64,
}

/// A Monte Carlo replica of the ViSP cell with known truth: the 8 real robot poses, X = ViSP's
/// published eMc, Y = `y`, exact `camera_from_target = X⁻¹·A⁻¹·Y`, and each station perturbed
/// component by component as `nonlinear` models the noise: the target's pose turned about the
/// target origin, the flange's pose turned about the flange, an isotropic translation and a
/// translation along the camera's optical axis (`noise`'s σ). Each draw is solved by
/// `nonlinear` and by ViSP's VVS cost (from Park's start).
fn visp_replica(real: &PoseSet, y: Se3, noise: &StationNoise, draws: usize, seed: u64) -> Vec<ReplicaDraw> {
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    let x = visp_published();
    let options = AxxbOptions::default();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let turn = |w: Vector3<f64>| Se3::new(so3::exp(&w), Vector3::zeros());
    (0..draws)
        .map(|_| {
            let pairs = real
                .pairs
                .iter()
                .map(|p| {
                    let a = p.base_from_flange;
                    let c = x.inverse() * a.inverse() * y;
                    let base_from_flange = a * turn(common::gauss3(&mut rng, noise.flange_rotation));
                    let mut camera_from_target = c * turn(common::gauss3(&mut rng, noise.target_rotation));
                    camera_from_target.translation += common::gauss3(&mut rng, noise.translation);
                    camera_from_target.translation.z += noise.depth * common::gauss(&mut rng);
                    PosePair {
                        base_from_flange,
                        camera_from_target,
                        ..p.clone()
                    }
                })
                .collect();
            let set = PoseSet::new(Setup::EyeInHand, LengthUnit::Metre, pairs).expect("valid");
            let nl = solve_axxb_unchecked(&set, AxxbMethod::Nonlinear, &options).expect("nonlinear");
            let park = solve_axxb_unchecked(&set, AxxbMethod::Park, &options).expect("park").x;
            ReplicaDraw {
                nonlinear: nl.x,
                visp: visp_vvs(&set, park),
                depth: nl.noise.expect("station noise").depth,
            }
        })
        .collect()
}

/// The replica with the noise `nonlinear` estimates on the real data: its error against the
/// truth and ViSP's cost's, and the distance between the two.
#[test]
fn visp_cell_replica_nonlinear_is_at_least_as_accurate_as_visps_cost() {
    let Some(dir) = common::shared_data("visp-franka-eye-in-hand") else {
        return;
    };
    let (real, fit, park) = visp_real_fit(&dir);
    let noise = fit.noise.expect("station noise");
    eprintln!(
        "visp replica: noise target rotation {:.4}°, flange rotation {:.4}°, translation {:.3} mm, depth {:.3} mm",
        noise.target_rotation.to_degrees(),
        noise.flange_rotation.to_degrees(),
        noise.translation,
        noise.depth
    );
    // On the real data: the distance between the two estimators (nonlinear against ViSP's cost on
    // the same board poses), to place among the replica's.
    let (real_r, real_t) = deviation(&fit.x, &visp_vvs(&real, park));
    let x = visp_published();
    let draws = visp_replica(&real, fit.consistency.y, &noise, 200, 5);
    let errors =
        |f: fn(&ReplicaDraw) -> &Se3| -> (Vec<f64>, Vec<f64>) { draws.iter().map(|d| deviation(f(d), &x)).unzip() };
    let (nl_r, nl_t) = errors(|d| &d.nonlinear);
    let (vv_r, vv_t) = errors(|d| &d.visp);
    let (d_r, d_t): (Vec<f64>, Vec<f64>) = draws.iter().map(|d| deviation(&d.nonlinear, &d.visp)).unzip();
    eprintln!(
        "visp replica ({} draws): RMS error nonlinear {:.4}° {:.3} mm, ViSP's cost {:.4}° {:.3} mm",
        draws.len(),
        rms(&nl_r),
        rms(&nl_t),
        rms(&vv_r),
        rms(&vv_t)
    );
    eprintln!(
        "visp replica: nonlinear to ViSP's cost median {:.4}° {:.3} mm, p95 {:.4}° {:.3} mm",
        quantile(&d_r, 0.5),
        quantile(&d_t, 0.5),
        quantile(&d_r, 0.95),
        quantile(&d_t, 0.95)
    );
    eprintln!(
        "visp replica: real data nonlinear to ViSP's cost {real_r:.4}° {real_t:.3} mm; replica draws farther apart: \
         {:.0} % in rotation, {:.0} % in translation; farther than 0.05°: {:.0} %",
        100.0 * share(&d_r, real_r),
        100.0 * share(&d_t, real_t),
        100.0 * share(&d_r, 0.05)
    );
    // 1. At least as accurate. Measured with 3000 draws (a development run with more draws): RMS
    //    error nonlinear 0.287° / 2.51 mm, ViSP's cost 0.298° / 2.64 mm: nonlinear 4 % and 5 %
    //    better (ΔMSE −0.0069 ± 0.0010 deg², −0.65 ± 0.07 mm²), because it weighs the depth noise
    //    the data show and ViSP's cost does not. Asserted: (a) nonlinear no worse, its mean
    //    squared error at most 2 standard errors of the paired difference above ViSP's cost's
    //    (one-sided, ~98 %); (b) the ratio of the RMS errors within 0.97–1.15: over seeds the
    //    200-draw ratio scatters by about 2 % (1 s.e.), so the bounds are 3 s.e. or more from the measured 1.04–1.05.
    for (what, a, b) in [("rotation", &nl_r, &vv_r), ("translation", &nl_t, &vv_t)] {
        let d: Vec<f64> = a.iter().zip(b.iter()).map(|(p, q)| p * p - q * q).collect();
        let mean = d.iter().sum::<f64>() / d.len() as f64;
        let sd = (d.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (d.len() - 1) as f64).sqrt();
        let se = sd / (d.len() as f64).sqrt();
        eprintln!("visp replica: {what} MSE nonlinear − ViSP's cost {mean:.5} ± {se:.5} (1 s.e.)");
        assert!(
            mean <= 2.0 * se,
            "{what}: nonlinear worse than ViSP's cost, ΔMSE {mean} ± {se}"
        );
        let ratio = rms(b) / rms(a);
        assert!(
            (0.97..1.15).contains(&ratio),
            "{what}: RMS error ViSP's cost / nonlinear {ratio:.3}: not the measured 5 % gain, update the comments"
        );
    }
    // 2. The error of either estimator is several times the 0.05°: measured 5.7 times;
    //    the RMS of 200 draws is uncertain by about 5 % (1σ), so 5 times is more than 2σ below.
    assert!(
        rms(&nl_r) > 5.0 * 0.05 && rms(&vv_r) > 5.0 * 0.05,
        "RMS errors below 0.25°"
    );
    // 3. The real data's distance between the estimators is an ordinary draw of the replica's
    //    (within its central 90 %): nothing beyond the noise separates them.
    assert!(
        quantile(&d_r, 0.05) < real_r && real_r < quantile(&d_r, 0.95),
        "real {real_r}° outside the replica's 5–95 %"
    );
    assert!(
        quantile(&d_t, 0.05) < real_t && real_t < quantile(&d_t, 0.95),
        "real {real_t} mm outside the replica's 5–95 %"
    );
    // 4. The 0.05° is below the median distance between the two estimators (measured:
    //    62 % of the draws farther apart with 3000 draws, 66 % with these 200): a target a correct
    //    estimator misses by chance most of the time. Bounds 55–85 %: the binomial s.e. at 200
    //    draws is 3.4 %.
    let farther = share(&d_r, 0.05);
    assert!(
        (0.55..0.85).contains(&farther),
        "{:.0} % farther than 0.05°",
        100.0 * farther
    );
}

/// The depth component `nonlinear` finds on the real data (σ 4.5 mm on top of an isotropic
/// 1.6 mm) is not an artefact of estimating it from 8 stations: in the replica with the same total
/// position variance spread isotropically (no depth component), an estimate that large is rare.
#[test]
fn visp_real_data_show_a_depth_noise_component() {
    let Some(dir) = common::shared_data("visp-franka-eye-in-hand") else {
        return;
    };
    let (real, fit, _) = visp_real_fit(&dir);
    let noise = fit.noise.expect("station noise");
    let isotropic = StationNoise {
        translation: (noise.translation.powi(2) + noise.depth.powi(2) / 3.0).sqrt(),
        depth: 0.0,
        ..noise
    };
    let draws = visp_replica(&real, fit.consistency.y, &isotropic, 200, 6);
    let depths: Vec<f64> = draws.iter().map(|d| d.depth).collect();
    let larger = share(&depths, noise.depth);
    eprintln!(
        "visp: depth {:.3} mm on the real data; without a depth component ({:.3} mm isotropic) the \
         replica's estimates have median {:.3} mm, p95 {:.3} mm, {:.1} % above the real one",
        noise.depth,
        isotropic.translation,
        quantile(&depths, 0.5),
        quantile(&depths, 0.95),
        100.0 * larger
    );
    // Measured with 3000 draws: 0.9 % of the estimates larger than the real one (a one-sided
    // p-value of about 0.01; 1.0 % with these 200). Asserted: at most 5 % at 200 draws (binomial
    // s.e. 1 %).
    assert!(noise.depth > 3.0, "depth {:.3} mm", noise.depth);
    assert!(
        larger <= 0.05,
        "{:.1} % of the isotropic replica's depths above the real one",
        100.0 * larger
    );
}

/// The default workflow's outcome, printed: consistent or not, the test, the rejected pairs.
fn describe(name: &str, r: &Result<handeye::motion::MotionCalibration, handeye::Error>) {
    match r {
        Ok(c) => eprintln!(
            "{name}: consistent {} (χ² {:.1} / limit {:.1}, dof {}), rejected {:?}, rms {:.3}° / {:.3} mm",
            c.consistent(),
            c.test.chi2,
            c.test.threshold,
            c.test.dof,
            c.rejected.iter().map(|p| p.id.as_str()).collect::<Vec<_>>(),
            c.solution.consistency.rms_rotation_deg,
            c.solution.consistency.rms_translation
        ),
        Err(e) => eprintln!("{name}: {e}"),
    }
}

#[test]
fn the_default_workflow_on_the_real_data() {
    use handeye::motion::{CalibrateOptions, Selection, calibrate_axxb};
    let default = CalibrateOptions::default();
    let nonlinear = Selection::One(AxxbMethod::Nonlinear);
    if let Some(dir) = common::shared_data("visp-franka-eye-in-hand") {
        let r = calibrate_axxb(&common::visp_set(&dir), nonlinear, &default, None);
        describe("visp", &r);
        let c = r.expect("ViSP's data are consistent");
        let (r, t) = deviation(&c.solution.x, &visp_published());
        // The bound of `visp_franka_eye_in_hand_matches_the_published_flange_from_camera`.
        assert!(c.consistent() && r < 0.1 && t < 1.9, "visp default: {r:.4}°, {t:.3} mm");
    }
    if let Some(dir) = common::shared_data("moveit-pose-samples") {
        let file = import_moveit(&dir.join("pose_samples.json"), Setup::EyeToHand).expect("import");
        let r = calibrate_axxb(&file.set, nonlinear, &default, None);
        describe("moveit", &r);
        let c = r.expect("MoveIt's eye-to-hand data are consistent");
        let rot = so3::axis_rotation(0, 0.230) * so3::axis_rotation(1, -2.540) * so3::axis_rotation(2, 1.950);
        let (r, t) = deviation(&c.solution.x, &Se3::new(rot, Vector3::new(659.0, -249.0, 830.0)));
        assert!(r < 0.35 && t < 1.5, "moveit default: {r:.4}°, {t:.3} mm");
        // Labelled eye_in_hand: refused, naming `setup`.
        let wrong = PoseSet {
            setup: Setup::EyeInHand,
            ..file.set.clone()
        };
        let e = calibrate_axxb(&wrong, nonlinear, &default, None).unwrap_err();
        eprintln!("moveit as eye_in_hand: {e}");
        assert!(
            matches!(e, handeye::Error::Inconsistent { .. }) && e.to_string().contains("`setup`"),
            "{e}"
        );
    }
    if let Some(dir) = common::shared_data("camodocal-example") {
        let file = common::camodocal(&dir);
        let r = calibrate_axxb(&file.set, nonlinear, &default, None);
        describe("camodocal", &r);
        // Either a consistent result or a refusal as inconsistent (exit 1), never a silent answer.
        match r {
            Ok(c) => assert!(c.consistent() && c.solution.x.to_matrix().iter().all(|v| v.is_finite())),
            Err(e) => assert!(matches!(e, handeye::Error::Inconsistent { .. }), "{e}"),
        }
    }
    if let Some(dir) = common::shared_data("fishros-aubo") {
        let three = import_aubo(&dir.join("base_hand_on_eye_test_data.csv"), Setup::EyeInHand).expect("import");
        let e = calibrate_axxb(&three.set, nonlinear, &default, None).unwrap_err();
        assert!(matches!(e, handeye::Error::Degenerate { .. }), "{e}");
        let i5 = import_aubo(&dir.join("base_aubo_i5_data.csv"), Setup::EyeInHand).expect("import");
        let r = calibrate_axxb(&i5.set, nonlinear, &default, None);
        describe("fishros i5", &r);
        let c = r.expect("the i5 data are consistent");
        // The default is nonlinear, not Park: 5.9 mm from OpenCV's Park on these data (stations
        // disagree by 3.8 mm RMS), inside 3σ of its own covariance.
        let t_opencv = Vector3::new(44.91224100262602, 86.45787076455441, -20.424174148029);
        let d = (c.solution.x.translation - t_opencv).norm();
        let cov = c.solution.covariance.expect("nonlinear has a covariance");
        let sigma = (cov[(3, 3)] + cov[(4, 4)] + cov[(5, 5)]).sqrt();
        assert!(d < 3.0 * sigma + 1.0, "{d:.2} mm from OpenCV's Park, σ {sigma:.2} mm");
    }
}
