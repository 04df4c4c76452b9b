//! `reprojection`: X and Y refined over every corner observation, intrinsics fixed.
//!
//! Where the images and the board are known, the stations are not summarized by board poses:
//! corner `p` of view `i` is predicted at `π(C_i·p)` with `C_i = X⁻¹·Â_i⁻¹·Y`
//! (`Â_i` the robot side, [`PoseSet::robot_side`]) and `π` the calibrated camera, and
//!
//! ```text
//! minimize  Σ_i Σ_p |π(C_i·p) − u_ip|² / σ_px²   [ + Σ_i |ε_i|²_{Σ_robot} ]
//! ```
//!
//! over X and Y (12 parameters, left perturbations) with [`crate::solve::minimize_schur`].
//!
//! **The robot poses.** The plain problem treats the robot poses as exact. Whether the images
//! allow that is tested: `σ_px` is pooled from the single-view board-pose fits (the corner noise,
//! `Σ SSR_i / Σ (2N_i − 6)`), and the increase of the residual sum from the n single-view fits
//! to the joint fit, `D = (SSR_joint − Σ SSR_i)/σ_px²`, is χ² with `k = 6n − 12` degrees of
//! freedom when the robot poses are consistent with the images. If `D > k + 3·√(2k)`, every
//! station gets a correction of its flange pose, `F'_i = F_i·exp(ε_i)` (a local block, eliminated
//! by the Schur complement), with the prior `ε_i ~ N(0, diag(σ_r²·I, σ_t²·I))` whose two
//! standard deviations are estimated by expectation–maximization
//! (`σ² ← Σ_i (|ε̂_i|² + tr Cov(ε̂_i))/(3n)`, from the refinement's estimate). Without that, a
//! real data set whose stations disagree by more than the corners do (ViSP's Franka: 0.46° /
//! 5.4 mm between stations, 0.3 px per view) is fitted at several pixels and X pulled off by
//! degrees.
//!
//! The covariance of X is `(JᵀJ)⁻¹` of the whitened problem (Schur-reduced over the
//! corrections, [`crate::solve::SchurCovariance`]).

use nalgebra::{DMatrix, DVector, Matrix6, Point2, Point3, Vector6};

use crate::camera::calibrate::project_with_jacobians;
use crate::camera::{CameraModel, board_pose};
use crate::error::{Error, InputError};
use crate::geometry::{Se3, so3};
use crate::motion::pairs::{PoseSet, Setup};
use crate::motion::solution::HandEyeSolution;
use crate::solve::{Options, ResidualScale, SchurParams, SchurProblem, minimize_schur};

/// The corners seen at one station: board points and their pixels, in the same order.
#[derive(Debug, Clone, PartialEq)]
pub struct CornerView {
    /// Board points (board frame, mm).
    pub object: Vec<Point3<f64>>,
    /// Their pixels.
    pub image: Vec<Point2<f64>>,
}

/// How the robot poses are treated.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum RobotPoses {
    /// Test whether the images allow exact robot poses; correct them if not (the default).
    #[default]
    Test,
    /// Exact (no corrections).
    Exact,
    /// Corrected with these prior standard deviations: rotation (rad), translation (mm).
    Noisy(f64, f64),
}

/// The result of [`refine_reprojection`].
#[derive(Debug, Clone, PartialEq)]
pub struct ReprojectionSolution {
    /// X, Y (in `consistency`), the station residuals and the covariance of X.
    pub solution: HandEyeSolution,
    /// RMS corner residual of the joint fit, px.
    pub rms_px: f64,
    /// RMS corner residual of each view, px (pair order).
    pub view_rms_px: Vec<f64>,
    /// Corner noise pooled from the single-view board-pose fits, px.
    pub corner_sigma_px: f64,
    /// `D` of the exact-robot test and its degrees of freedom `6n − 12` (see the module
    /// documentation); `None` when the robot poses were not tested.
    pub robot_test: Option<(f64, usize)>,
    /// The prior of the flange corrections, rotation (rad) and translation (mm), when the robot
    /// poses were corrected.
    pub robot_noise: Option<(f64, f64)>,
    /// The correction of each station's flange pose, rotation (deg) and translation (mm).
    pub corrections: Vec<(f64, f64)>,
}

/// The limit of the exact-robot test for `k` degrees of freedom: `k + 3·√(2k)` (the mean of
/// χ²(k) plus three of its standard deviations).
pub fn robot_test_limit(k: usize) -> f64 {
    k as f64 + 3.0 * (2.0 * k as f64).sqrt()
}

impl ReprojectionSolution {
    /// The exact-robot test with its limit: `(D, k, robot_test_limit(k))`.
    pub fn robot_test_with_limit(&self) -> Option<(f64, usize, f64)> {
        self.robot_test.map(|(d, k)| (d, k, robot_test_limit(k)))
    }
}

struct Reprojection<'a> {
    set: &'a PoseSet,
    views: &'a [CornerView],
    camera: &'a CameraModel,
    sigma_px: f64,
    /// Prior σ of the flange corrections `(rotation, translation)`; `None`: robot exact.
    prior: Option<(f64, f64)>,
}

impl Reprojection<'_> {
    /// The robot side `Â'_i` for a corrected flange pose.
    fn robot_side(&self, flange: &Se3) -> Se3 {
        match self.set.setup {
            Setup::EyeInHand => *flange,
            Setup::EyeToHand => flange.inverse(),
        }
    }

    /// `(log(R_Fᵀ·R_F'), R_Fᵀ·(t_F' − t_F))`: the correction of station `k` in its flange frame.
    fn correction(&self, k: usize, flange: &Se3) -> Vector6<f64> {
        let f = &self.set.pairs[k].base_from_flange;
        let w = so3::log(&(f.rotation.inverse() * flange.rotation));
        let t = f.rotation.inverse() * (flange.translation - f.translation);
        Vector6::new(w.x, w.y, w.z, t.x, t.y, t.z)
    }
}

impl SchurProblem for Reprojection<'_> {
    type Global = (Se3, Se3);
    type Local = Se3;

    fn num_global_params(&self) -> usize {
        12
    }
    fn num_locals(&self) -> usize {
        self.views.len()
    }
    fn num_local_params(&self, _k: usize) -> usize {
        6
    }
    fn num_residuals(&self, k: usize) -> usize {
        2 * self.views[k].image.len() + 6
    }
    fn residuals(&self, (x, y): &(Se3, Se3), flange: &Se3, k: usize, r: &mut DVector<f64>) {
        let c = x.inverse() * self.robot_side(flange).inverse() * *y;
        let cam = self.camera;
        let view = &self.views[k];
        for (i, (p, uv)) in view.object.iter().zip(&view.image).enumerate() {
            match project_with_jacobians([cam.fx, cam.fy, cam.cx, cam.cy], &cam.distortion, cam.model, &c, p) {
                Some((q, _, _)) => {
                    r[2 * i] = (q.x - uv.x) / self.sigma_px;
                    r[2 * i + 1] = (q.y - uv.y) / self.sigma_px;
                }
                None => {
                    r[2 * i] = f64::NAN;
                    r[2 * i + 1] = f64::NAN;
                }
            }
        }
        if let Some((sr, st)) = self.prior {
            let e = self.correction(k, flange);
            let o = 2 * view.image.len();
            for i in 0..3 {
                r[o + i] = e[i] / sr;
                r[o + 3 + i] = e[3 + i] / st;
            }
        }
    }
    /// Left perturbation `ε` of `C`: `−Ad_{X⁻¹}·δx`, `Ad_{X⁻¹Â'⁻¹}·δy`, and for the flange
    /// `F'·exp(δ)`: `−Ad_{X⁻¹}·δ` (eye-in-hand) or `Ad_{X⁻¹F'}·δ` (eye-to-hand).
    fn jacobians(
        &self,
        (x, y): &(Se3, Se3),
        flange: &Se3,
        k: usize,
        j_global: &mut DMatrix<f64>,
        j_local: &mut DMatrix<f64>,
    ) {
        let x_inv = x.inverse();
        let a_inv = self.robot_side(flange).inverse();
        let c = x_inv * a_inv * *y;
        let ad_x = -x_inv.adjoint();
        let ad_y = (x_inv * a_inv).adjoint();
        let ad_f = match self.set.setup {
            Setup::EyeInHand => ad_x,
            Setup::EyeToHand => (x_inv * *flange).adjoint(),
        };
        let cam = self.camera;
        let view = &self.views[k];
        for (i, p) in view.object.iter().enumerate() {
            if let Some((_, _, jp)) =
                project_with_jacobians([cam.fx, cam.fy, cam.cx, cam.cy], &cam.distortion, cam.model, &c, p)
            {
                let jp = jp / self.sigma_px;
                j_global.view_mut((2 * i, 0), (2, 6)).copy_from(&(jp * ad_x));
                j_global.view_mut((2 * i, 6), (2, 6)).copy_from(&(jp * ad_y));
                j_local.view_mut((2 * i, 0), (2, 6)).copy_from(&(jp * ad_f));
            }
        }
        if let Some((sr, st)) = self.prior {
            let f = &self.set.pairs[k].base_from_flange;
            let e = self.correction(k, flange);
            let phi = nalgebra::Vector3::new(e[0], e[1], e[2]);
            let o = 2 * view.image.len();
            j_local
                .view_mut((o, 0), (3, 3))
                .copy_from(&(so3::right_jacobian_inverse(&phi) / sr));
            j_local
                .view_mut((o + 3, 3), (3, 3))
                .copy_from(&((f.rotation.inverse() * flange.rotation).matrix() / st));
        }
    }
    fn retract_global(&self, (x, y): &(Se3, Se3), delta: &DVector<f64>) -> (Se3, Se3) {
        let dx = Vector6::from_fn(|i, _| delta[i]);
        let dy = Vector6::from_fn(|i, _| delta[6 + i]);
        (Se3::exp(&dx) * *x, Se3::exp(&dy) * *y)
    }
    fn retract_local(&self, _k: usize, flange: &Se3, delta: &DVector<f64>) -> Se3 {
        *flange * Se3::exp(&Vector6::from_fn(|i, _| delta[i]))
    }
    /// Translations are in mm: steps of 1e-3 mm keep the differences above rounding.
    fn fd_step(&self, index: usize) -> f64 {
        if index % 6 < 3 {
            crate::solve::DEFAULT_FD_STEP
        } else {
            1e-3
        }
    }
    fn global_name(&self, i: usize) -> String {
        let (t, i) = if i < 6 { ("X", i) } else { ("Y", i - 6) };
        format!("{t} {}", ["ω_x", "ω_y", "ω_z", "v_x", "v_y", "v_z"][i])
    }
    fn local_name(&self, k: usize, i: usize) -> String {
        format!(
            "flange correction of {} {}",
            self.set.pairs[k].id,
            ["ω_x", "ω_y", "ω_z", "v_x", "v_y", "v_z"][i]
        )
    }
}

/// Sum of squared pixel residuals of view `k` (unweighted) from a residual vector of group `k`.
fn pixel_ssr(problem: &Reprojection<'_>, global: &(Se3, Se3), flange: &Se3, k: usize) -> f64 {
    let mut r = DVector::zeros(problem.num_residuals(k));
    problem.residuals(global, flange, k, &mut r);
    let n = 2 * problem.views[k].image.len();
    r.rows(0, n).norm_squared() * problem.sigma_px.powi(2)
}

/// The corner noise from the single-view fits: the summed squared corner residuals of each
/// view's own board pose and their degrees of freedom `Σ (2m − 6)`. Refuses views with fewer
/// than 4 points or with points and corners of different counts.
fn single_view_fits(set: &PoseSet, views: &[CornerView], camera: &CameraModel) -> Result<(f64, usize), Error> {
    let mut ssr0 = 0.0;
    let mut dof0 = 0usize;
    for (v, p) in views.iter().zip(&set.pairs) {
        if v.object.len() != v.image.len() || v.object.len() < 4 {
            return Err(InputError::new(format!(
                "pair {}: {} board points and {} corners; at least 4 of each, in the same order",
                p.id,
                v.object.len(),
                v.image.len()
            ))
            .into());
        }
        let pose = board_pose(camera, &v.object, &v.image)?;
        ssr0 += pose.residuals.iter().map(|r| r.norm_squared()).sum::<f64>();
        dof0 += 2 * v.image.len() - 6;
    }
    Ok((ssr0, dof0))
}

/// Refine X and Y over the corners of every view, from `start` (X, and Y in its consistency).
/// `views` are in the order of `set.pairs`; intrinsics are fixed.
pub fn refine_reprojection(
    set: &PoseSet,
    views: &[CornerView],
    camera: &CameraModel,
    start: &HandEyeSolution,
    robot: RobotPoses,
) -> Result<ReprojectionSolution, Error> {
    let what = set.setup.x_name();
    let n = set.pairs.len();
    if views.len() != n {
        return Err(InputError::new(format!("{} corner views for {n} pairs", views.len())).into());
    }
    camera.validate()?;
    let (ssr0, dof0) = single_view_fits(set, views, camera)?;
    let corner_sigma_px = (ssr0 / dof0.max(1) as f64).sqrt().max(1e-6);

    let flanges: Vec<Se3> = set.pairs.iter().map(|p| p.base_from_flange).collect();
    let x0 = SchurParams {
        global: (start.x, start.consistency.y),
        locals: flanges.clone(),
    };
    let fixed_locals: Vec<usize> = (12..12 + 6 * n).collect();
    let exact_options = Options {
        fixed: fixed_locals,
        ..Options::default()
    };
    let mut problem = Reprojection {
        set,
        views,
        camera,
        sigma_px: corner_sigma_px,
        prior: None,
    };
    let rough = Options {
        cost_tolerance: 1e-10,
        gradient_tolerance: 1e-8,
        ..exact_options.clone()
    };
    let (mut solution, robot_test, robot_noise) = match robot {
        RobotPoses::Exact | RobotPoses::Test => {
            // The test needs the joint fit's residual to a few digits only.
            let s = minimize_schur(&problem, x0.clone(), &rough)?;
            let ssr: f64 = (0..n)
                .map(|k| pixel_ssr(&problem, &s.params.global, &s.params.locals[k], k))
                .sum();
            let k = (6 * n).saturating_sub(12);
            let d = (ssr - ssr0).max(0.0) / corner_sigma_px.powi(2);
            let consistent = d <= robot_test_limit(k);
            if robot == RobotPoses::Exact || consistent {
                let s = minimize_schur(&problem, s.params, &exact_options)?;
                (s, Some((d, k)), None)
            } else {
                // Corrections, with the prior estimated from the nonlinear residuals as a start.
                let noise = start.noise.map_or((1e-3, 1.0), |nz| {
                    (
                        nz.flange_rotation.max(nz.target_rotation).max(1e-6),
                        // The per-axis RMS of the isotropic and depth components together.
                        (nz.translation.powi(2) + nz.depth.powi(2) / 3.0).sqrt().max(1e-3),
                    )
                });
                let (s, prior) = with_corrections(&mut problem, x0.clone(), noise, true)?;
                (s, Some((d, k)), Some(prior))
            }
        }
        RobotPoses::Noisy(sr, st) => {
            if !(sr.is_finite() && sr > 0.0 && st.is_finite() && st > 0.0) {
                return Err(InputError::new("the robot-pose standard deviations must be finite and positive").into());
            }
            let (s, prior) = with_corrections(&mut problem, x0.clone(), (sr, st), false)?;
            (s, None, Some(prior))
        }
    };
    if problem.prior.is_none() {
        solution.params.locals = flanges;
    }
    let (x, y) = solution.params.global;
    if !(x.to_matrix().iter().chain(y.to_matrix().iter()).all(|v| v.is_finite())) {
        return Err(Error::degenerate(&what, "the reprojection refinement diverged"));
    }
    let covariance = solution
        .covariance(ResidualScale::Known(1.0))
        .ok()
        .map(|c| Matrix6::from_fn(|i, j| c.global[(i, j)]));
    let mut total = 0.0;
    let mut count = 0usize;
    let view_rms_px = (0..n)
        .map(|k| {
            let s = pixel_ssr(&problem, &solution.params.global, &solution.params.locals[k], k);
            total += s;
            count += views[k].image.len();
            (s / views[k].image.len() as f64).sqrt()
        })
        .collect();
    let corrections = (0..n)
        .map(|k| {
            let e = problem.correction(k, &solution.params.locals[k]);
            (e.fixed_rows::<3>(0).norm().to_degrees(), e.fixed_rows::<3>(3).norm())
        })
        .collect();
    Ok(ReprojectionSolution {
        solution: HandEyeSolution {
            method: "reprojection".to_string(),
            x,
            consistency: set.consistency_with(&x, &y),
            covariance,
            noise: None,
        },
        rms_px: (total / count.max(1) as f64).sqrt(),
        view_rms_px,
        corner_sigma_px,
        robot_test,
        robot_noise,
        corrections,
    })
}

/// [`refine_reprojection`] with the views keyed by pair id (any order, extra ids ignored): a
/// pair without a view is an error naming it.
pub fn refine_reprojection_by_id(
    set: &PoseSet,
    views: &[(String, CornerView)],
    camera: &CameraModel,
    start: &HandEyeSolution,
    robot: RobotPoses,
) -> Result<ReprojectionSolution, Error> {
    let ordered = set
        .pairs
        .iter()
        .map(|p| {
            views
                .iter()
                .find(|(id, _)| *id == p.id)
                .map(|(_, v)| v.clone())
                .ok_or_else(|| InputError::new(format!("pair {} has no corners", p.id)).item(&p.id))
        })
        .collect::<Result<Vec<_>, _>>()?;
    refine_reprojection(set, &ordered, camera, start, robot)
}

type Solved = crate::solve::SchurSolution<(Se3, Se3), Se3>;

/// Solve with flange corrections; with `estimate`, the prior's two σ by EM from `prior`.
fn with_corrections(
    problem: &mut Reprojection<'_>,
    x0: SchurParams<(Se3, Se3), Se3>,
    prior: (f64, f64),
    estimate: bool,
) -> Result<(Solved, (f64, f64)), Error> {
    let n = problem.views.len();
    let mut prior = prior;
    let mut x = x0;
    let options = Options::default();
    if !estimate {
        problem.prior = Some(prior);
        let s = minimize_schur(&*problem, x, &options)?;
        return Ok((s, prior));
    }
    // The intermediate solves of the EM need less precision than the final one.
    let rough = Options {
        cost_tolerance: 1e-10,
        gradient_tolerance: 1e-8,
        ..Options::default()
    };
    for _round in 0..30 {
        problem.prior = Some(prior);
        let s = minimize_schur(&*problem, x, &rough)?;
        x = s.params.clone();
        let Ok(cov) = s.covariance(ResidualScale::Known(1.0)) else {
            return Ok((s, prior));
        };
        let (mut rot, mut tr) = (0.0, 0.0);
        for k in 0..n {
            let e = problem.correction(k, &s.params.locals[k]);
            let c = &cov.locals[k];
            rot += e.fixed_rows::<3>(0).norm_squared() + c[(0, 0)] + c[(1, 1)] + c[(2, 2)];
            tr += e.fixed_rows::<3>(3).norm_squared() + c[(3, 3)] + c[(4, 4)] + c[(5, 5)];
        }
        let next = (
            (rot / (3 * n) as f64).sqrt().max(1e-9),
            (tr / (3 * n) as f64).sqrt().max(1e-6),
        );
        let change = ((next.0 - prior.0) / prior.0)
            .abs()
            .max(((next.1 - prior.1) / prior.1).abs());
        prior = next;
        // σ to 1 %: the estimate of X moves by a small fraction of its standard deviation.
        if change < 1e-2 {
            problem.prior = Some(prior);
            let s = minimize_schur(&*problem, x, &options)?;
            return Ok((s, prior));
        }
    }
    problem.prior = Some(prior);
    let s = minimize_schur(&*problem, x, &options)?;
    Ok((s, prior))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::LengthUnit;
    use crate::motion::pairs::PosePair;
    use crate::solve::{AsDense, check_jacobian};
    use nalgebra::Vector3;

    fn t(w: [f64; 3], p: [f64; 3]) -> Se3 {
        Se3::from_rotvec_translation(&Vector3::from(w), &Vector3::from(p))
    }

    /// A consistent cell: X, Y and five views of a 9 × 6 board from 0.45–0.55 m.
    fn cell(setup: Setup) -> (PoseSet, Vec<CornerView>, CameraModel, Se3, Se3) {
        let camera = CameraModel::pinhole(600.0, 600.0, 320.0, 240.0);
        let x = t([0.02, -0.03, 1.5], [60.0, -30.0, 40.0]);
        let y = t([3.0, 0.1, -0.2], [700.0, 50.0, -100.0]);
        let board: Vec<Point3<f64>> = (0..6)
            .flat_map(|j| (0..9).map(move |i| Point3::new(25.0 * i as f64, 25.0 * j as f64, 0.0)))
            .collect();
        let mut pairs = Vec::new();
        let mut views = Vec::new();
        for k in 0..5 {
            let f = k as f64;
            let c = t(
                [0.3 * (f - 2.0) / 2.0, 0.25 * (1.3 * f).sin(), 0.2 * f],
                [-100.0, -60.0, 450.0 + 20.0 * f],
            );
            // Â·X·C = Y
            let robot = y * c.inverse() * x.inverse();
            let base_from_flange = match setup {
                Setup::EyeInHand => robot,
                Setup::EyeToHand => robot.inverse(),
            };
            pairs.push(PosePair::new(format!("p{k}"), base_from_flange, c));
            views.push(CornerView {
                object: board.clone(),
                image: board
                    .iter()
                    .map(|p| camera.project(&c.transform_point(p)).unwrap())
                    .collect(),
            });
        }
        (
            PoseSet::new(setup, LengthUnit::Millimetre, pairs).unwrap(),
            views,
            camera,
            x,
            y,
        )
    }

    #[test]
    fn analytic_jacobians_match_finite_differences() {
        for setup in [Setup::EyeInHand, Setup::EyeToHand] {
            let (set, views, camera, x, y) = cell(setup);
            let problem = Reprojection {
                set: &set,
                views: &views,
                camera: &camera,
                sigma_px: 0.5,
                prior: Some((1e-3, 0.5)),
            };
            let state = SchurParams {
                global: (
                    t([0.01, 0.0, 0.0], [1.0, 0.0, 0.0]) * x,
                    t([0.0, 0.01, 0.0], [0.0, 2.0, 0.0]) * y,
                ),
                locals: set
                    .pairs
                    .iter()
                    .map(|p| p.base_from_flange * t([0.002, -0.001, 0.003], [0.5, -0.3, 0.2]))
                    .collect(),
            };
            let check = check_jacobian(&AsDense(&problem), &state);

            assert!(
                check.is_within(1e-6),
                "{setup}: {} at {:?}",
                check.max_error,
                check.worst
            );
        }
    }
    fn start(set: &PoseSet, x: Se3, y: Se3) -> HandEyeSolution {
        HandEyeSolution {
            method: "start".into(),
            x,
            consistency: set.consistency_with(&x, &y),
            covariance: None,
            noise: None,
        }
    }

    #[test]
    fn noise_free_corners_recover_x_and_y_exactly() {
        for setup in [Setup::EyeInHand, Setup::EyeToHand] {
            let (set, views, camera, x, y) = cell(setup);
            // Start 1° and 5 mm away from the truth.
            let s0 = start(
                &set,
                t([0.01, -0.01, 0.01], [3.0, -2.0, 4.0]) * x,
                t([-0.01, 0.005, 0.01], [-5.0, 3.0, 2.0]) * y,
            );
            for robot in [RobotPoses::Exact, RobotPoses::Test] {
                let r = refine_reprojection(&set, &views, &camera, &s0, robot).unwrap();
                let rx = so3::angle_between(&r.solution.x.rotation, &x.rotation);
                let tx = (r.solution.x.translation - x.translation).norm();
                let ty = (r.solution.consistency.y.translation - y.translation).norm();
                assert!(
                    rx < 1e-10 && tx < 1e-7 && ty < 1e-7,
                    "{setup} {robot:?}: {rx} rad, {tx} mm, Y {ty} mm"
                );
                assert!(r.rms_px < 1e-7, "{}", r.rms_px);
                // Consistent robot poses pass the test and get no corrections.
                assert!(r.robot_noise.is_none(), "{robot:?}: {:?}", r.robot_test);
            }
        }
    }

    #[test]
    fn noisy_flange_poses_are_detected_corrected_and_x_is_within_its_covariance() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut g = move || {
            let u1: f64 = rng.random::<f64>().max(1e-300);
            let u2: f64 = rng.random::<f64>();
            (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
        };
        let (mut set, mut views, camera, x, y) = cell(Setup::EyeInHand);
        // Exact truth: the images see the true chain; the recorded flange poses are off by
        // 0.2° / 2 mm (robot kinematics), the corners by 0.2 px.
        let (sr, st, px) = (0.2f64.to_radians(), 2.0, 0.2);
        for (p, v) in set.pairs.iter_mut().zip(&mut views) {
            p.base_from_flange = p.base_from_flange * t([sr * g(), sr * g(), sr * g()], [st * g(), st * g(), st * g()]);
            for uv in &mut v.image {
                uv.x += px * g();
                uv.y += px * g();
            }
        }
        let r = refine_reprojection(&set, &views, &camera, &start(&set, x, y), RobotPoses::Test).unwrap();
        let (d, k) = r.robot_test.unwrap();
        assert!(
            d > k as f64 + 3.0 * (2.0 * k as f64).sqrt(),
            "robot poses not flagged: D {d} for {k}"
        );
        assert!(r.robot_noise.is_some());
        assert!((0.1..0.3).contains(&r.corner_sigma_px), "{}", r.corner_sigma_px);
        // X against the truth, in its own covariance: χ²₆ at 99.9 % is 22.46.
        let c = r.solution.covariance.unwrap();
        let e = (x * r.solution.x.inverse()).log();
        let m2 = (e.transpose() * c.try_inverse().unwrap() * e)[(0, 0)];
        assert!(m2 < 22.46, "Mahalanobis² {m2}; error {e:?}");
        // Treating the robot as exact instead fits the corners at several times their noise.
        let exact = refine_reprojection(&set, &views, &camera, &start(&set, x, y), RobotPoses::Exact).unwrap();
        assert!(exact.rms_px > 3.0 * r.corner_sigma_px, "{} px", exact.rms_px);
    }
}
