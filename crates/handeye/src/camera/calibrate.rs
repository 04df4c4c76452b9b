//! Intrinsic calibration from views of a planar board: Zhang's closed form
//! ([`crate::camera::zhang`]), then Levenberg–Marquardt over the intrinsics, the distortion and
//! every view's `camera_from_board` ([`crate::solve::minimize_schur`]: the view poses are
//! eliminated by a Schur complement).
//!
//! The cost is `½·Σ_views Σ_corners ρ(‖π(K, d, T_i·X_j) − x_ij‖²)` with the pixel residual of
//! each corner as one block of the robust loss `ρ` (squared by default, Huber on request).
//! Parameters: `fx, fy, cx, cy`, then the coefficients of the [`DistortionModel`] in OpenCV order
//! (`k1, k2, p1, p2, k3[, k4, k5, k6]`, or the fisheye `k1, k2, k3, k4`); any of them can be held
//! fixed; with [`CalibrationOptions::board_warp`] the board's deflection `w_x, w_y` (mm,
//! [`crate::camera::warp`]) follows, started at 0. The fisheye model is refined from two starts
//! (Zhang's camera with k = 0, and OpenCV's `cv::fisheye::calibrate` start) and the lower cost
//! is kept. Pose increments are applied on the left, `T ← exp(δ)·T`, `δ = (ω, v)` (rad, mm).
//!
//! Reported as OpenCV's `calibrateCameraExtended` does: RMS `√(Σ‖r‖²/N)` over all `N` corners,
//! the same per view, and standard deviations `√diag(σ̂²·(JᵀJ)⁻¹)` with
//! `σ̂² = Σ‖r‖²/(2N − n_free)`.

use nalgebra::{DMatrix, DVector, Matrix2, Matrix2x3, Matrix3, Matrix3x6, Point2, Vector2, Vector6};

use crate::camera::clustered::SmallSample;
use crate::camera::model::{
    CameraModel, Coefficients, DistortionModel, MAX_COEFFICIENTS, distort_model, model_jacobian,
};
use crate::camera::warp::{BoardWarp, Extent};
use crate::camera::zhang::{PlanarView, zhang};
use crate::error::{Error, InputError, Result};
use crate::geometry::{Se3, so3};
use crate::solve::{Loss, Options, ResidualScale, SchurParams, SchurProblem, SchurSolution, minimize_schur};

/// The names of the intrinsic parameters in their order in the parameter vector.
pub const PARAMETER_NAMES: [&str; 4 + MAX_COEFFICIENTS] = [
    "fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6", "s1", "s2", "s3", "s4", "tau_x", "tau_y",
];

/// Options of [`calibrate`].
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationOptions {
    /// The distortion model (default: OpenCV's five coefficients).
    pub model: DistortionModel,
    /// Parameters held at their initial value, by name ([`PARAMETER_NAMES`]). A fixed
    /// distortion coefficient stays 0.
    pub fixed: Vec<String>,
    /// Robust loss on each corner's pixel residual (default squared; `Loss::Huber(1.0)` gives
    /// outlying corners less weight beyond 1 px).
    pub loss: Loss,
    /// A view whose RMS exceeds this many times the median view RMS is flagged as an outlier.
    pub outlier_factor: f64,
    /// The covariance stated for the intrinsics.
    pub covariance: CovarianceModel,
    /// Estimate a deflection of the board with the intrinsics ([`crate::camera::warp`]).
    pub board_warp: bool,
}

/// How the covariance of the intrinsics is estimated (docs/uncertainty.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CovarianceModel {
    /// `σ̂²·(JᵀJ)⁻¹` (OpenCV's `calibrateCameraExtended`): independent corner errors of one
    /// standard deviation and a model that fits; noise only.
    Gaussian,
    /// Clustered by view ([`crate::camera::clustered`]): errors correlated within an image and
    /// model misfit that differs between views are included.
    ViewClustered(SmallSample),
}

impl Default for CovarianceModel {
    /// View-clustered with the CR3 correction: the one that passes split-half cross-validation
    /// on real images and on simulated cells (docs/uncertainty.md).
    fn default() -> Self {
        CovarianceModel::ViewClustered(SmallSample::Cr3)
    }
}

impl CovarianceModel {
    /// Its name: `gaussian`, `view_clustered` (CR3), `view_clustered_cr1`, `view_clustered_cr2`.
    pub fn name(self) -> &'static str {
        match self {
            CovarianceModel::Gaussian => "gaussian",
            CovarianceModel::ViewClustered(SmallSample::Cr3) => "view_clustered",
            CovarianceModel::ViewClustered(SmallSample::Cr2) => "view_clustered_cr2",
            CovarianceModel::ViewClustered(SmallSample::Cr1) => "view_clustered_cr1",
        }
    }

    /// The model of a name of [`Self::name`] (`view-clustered` with a dash too).
    pub fn from_name(name: &str) -> Option<Self> {
        let name = name.trim().to_ascii_lowercase().replace('-', "_");
        [
            CovarianceModel::Gaussian,
            CovarianceModel::ViewClustered(SmallSample::Cr3),
            CovarianceModel::ViewClustered(SmallSample::Cr2),
            CovarianceModel::ViewClustered(SmallSample::Cr1),
        ]
        .into_iter()
        .find(|m| m.name() == name)
    }
}

impl Default for CalibrationOptions {
    fn default() -> Self {
        Self {
            model: DistortionModel::Standard,
            fixed: Vec::new(),
            loss: Loss::Squared,
            outlier_factor: 3.0,
            covariance: CovarianceModel::default(),
            board_warp: false,
        }
    }
}

/// Parse a comma-separated list of held parameters (the option `fix`): parameter names, plus
/// `principal_point` (cx, cy), `focal` (fx, fy), `tangential` (p1, p2), `prism` (s1–s4), `tilt`
/// (tau_x, tau_y) and `distortion` (all coefficients).
pub fn parse_fixed(list: &str) -> Result<Vec<String>, InputError> {
    let mut out = Vec::new();
    for item in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let lower = item.to_ascii_lowercase();
        let names: Vec<&str> = match lower.as_str() {
            "principal_point" | "pp" => vec!["cx", "cy"],
            "focal" | "focal_length" => vec!["fx", "fy"],
            "tangential" => vec!["p1", "p2"],
            "prism" | "thin_prism" => vec!["s1", "s2", "s3", "s4"],
            "tilt" => vec!["tau_x", "tau_y"],
            "distortion" => PARAMETER_NAMES[4..].to_vec(),
            name if PARAMETER_NAMES.contains(&name) => {
                vec![PARAMETER_NAMES[PARAMETER_NAMES.iter().position(|p| *p == name).unwrap_or(0)]]
            }
            _ => {
                return Err(InputError::new(format!("unknown parameter `{item}`")).item("fix").help(
                    "name parameters among fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6, s1, s2, s3, s4, tau_x, tau_y, principal_point, focal, tangential, prism, tilt, distortion",
                ));
            }
        };
        for n in names {
            if !out.iter().any(|o: &String| o == n) {
                out.push(n.to_string());
            }
        }
    }
    Ok(out)
}

/// The name of parameter `i` of `model`'s parameter vector: `fx, fy, cx, cy`, then the
/// model's coefficients ([`DistortionModel::coefficient_names`]).
pub fn parameter_name(model: DistortionModel, i: usize) -> &'static str {
    match i {
        0..4 => PARAMETER_NAMES[i],
        _ => model.coefficient_names()[i - 4],
    }
}

/// The indices in `model`'s parameter vector of the parameters named in `fixed`; names the
/// model does not have (`p1` of the fisheye model, `k6` of the standard one) are ignored.
fn fixed_indices(fixed: &[String], model: DistortionModel) -> Result<Vec<usize>> {
    let mut out = Vec::new();
    for name in fixed {
        if !PARAMETER_NAMES.contains(&name.as_str()) {
            return Err(InputError::new(format!("unknown parameter `{name}`"))
                .item("fix")
                .into());
        }
        if let Some(i) = (0..4 + model.len()).find(|&i| parameter_name(model, i) == name) {
            out.push(i);
        }
    }
    Ok(out)
}

/// Start values of the refinement: Zhang's closed form (for the fisheye model with k = 0); for
/// a model that extends a simpler one ([`DistortionModel::simpler`]) also that model's refined
/// camera and poses with the extra terms at 0, so that the richer model never fits worse; for
/// the fisheye model also OpenCV's `cv::fisheye::calibrate` start (f = max(w, h)/π, the image
/// centre, k = 0, each pose from the homography of the corners unprojected with it).
fn starts(
    views: &[PlanarView],
    image_size: (u32, u32),
    options: &CalibrationOptions,
) -> Result<Vec<(CameraModel, Vec<Se3>)>> {
    let model = options.model;
    let zhang = zhang(views, image_size);
    if model != DistortionModel::Fisheye {
        let z = zhang?;
        let mut out = vec![(z.camera, z.poses)];
        if let Some(simpler) = model.simpler() {
            let options = CalibrationOptions {
                model: simpler,
                covariance: CovarianceModel::Gaussian,
                ..options.clone()
            };
            if let Ok(c) = calibrate(views, image_size, &options) {
                out.push((c.camera, c.views.iter().map(|v| v.camera_from_board).collect()));
            }
        }
        return Ok(out);
    }
    let mut out = Vec::new();
    if let Some(start) = fisheye_start(views, image_size) {
        out.push(start);
    }
    match zhang {
        Ok(z) => out.push((z.camera.with_fisheye([0.0; 4]), z.poses)),
        Err(e) if out.is_empty() => return Err(e),
        Err(_) => {}
    }
    Ok(out)
}

/// The refinement from each start (fixed coefficients at 0) with the lowest cost, and its start.
fn refine_best(
    problem: &Reprojection<'_>,
    starts: Vec<(CameraModel, Vec<Se3>)>,
    options: &Options,
) -> Result<(CameraModel, SchurSolution<DVector<f64>, Se3>)> {
    let n_global = problem.num_global_params();
    let mut best: Option<(CameraModel, SchurSolution<DVector<f64>, Se3>)> = None;
    let mut first_error = None;
    for (start, poses) in starts {
        let mut g0 = DVector::zeros(n_global);
        g0.rows_mut(0, 4)
            .copy_from_slice(&[start.fx, start.fy, start.cx, start.cy]);
        for i in 4..4 + problem.model.len() {
            g0[i] = if options.fixed.contains(&i) {
                0.0
            } else {
                start.distortion[i - 4]
            };
        }
        let x0 = SchurParams {
            global: g0,
            locals: poses,
        };
        match minimize_schur(problem, x0, options) {
            Ok(s) if best.as_ref().is_none_or(|(_, b)| s.cost < b.cost) => best = Some((start, s)),
            Ok(_) => {}
            Err(e) => first_error = first_error.or(Some(e)),
        }
    }
    best.ok_or_else(|| {
        first_error.unwrap_or_else(|| Error::degenerate("the intrinsics", "no start for the refinement"))
    })
}

/// OpenCV's fisheye start (see [`starts`]); `None` if a view has fewer than 4 corners within
/// 80° of the axis or no pose.
fn fisheye_start(views: &[PlanarView], (w, h): (u32, u32)) -> Option<(CameraModel, Vec<Se3>)> {
    let f = f64::from(w.max(h)) / std::f64::consts::PI;
    let camera = CameraModel::pinhole(f, f, f64::from(w) / 2.0 - 0.5, f64::from(h) / 2.0 - 0.5).with_fisheye([0.0; 4]);
    let max_r = 80f64.to_radians().tan();
    let mut poses = Vec::with_capacity(views.len());
    for v in views {
        let (mut plane, mut normalized) = (Vec::new(), Vec::new());
        for (x, uv) in v.object.iter().zip(&v.image) {
            if let Some(n) = camera.undistort(uv).filter(|n| n.norm() < max_r) {
                plane.push(Point2::new(x.x, x.y));
                normalized.push(Point2::new(n.x, n.y));
            }
        }
        if plane.len() < 4 {
            return None;
        }
        let h = crate::geometry::homography::fit_homography(&plane, &normalized)?;
        poses.push(crate::camera::zhang::pose_from_homography(&Matrix3::identity(), &h)?);
    }
    Some((camera, poses))
}

/// One calibrated view.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewResult {
    /// `camera_from_board` (mm).
    pub camera_from_board: Se3,
    /// RMS reprojection error of the view, px.
    pub rms_px: f64,
    /// Residual `projected − observed` of each corner, px, in the view's corner order.
    pub residuals: Vec<Vector2<f64>>,
    /// Standard deviations of the pose's tangent coordinates `(ω, v)` (rad, mm), left
    /// perturbation.
    pub pose_std_dev: Option<Vector6<f64>>,
    /// The view's RMS is more than [`CalibrationOptions::outlier_factor`] times the median.
    pub outlier: bool,
}

/// The result of [`calibrate`].
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// The camera.
    pub camera: CameraModel,
    /// RMS reprojection error over all corners, px (OpenCV's `calibrateCamera` return value).
    pub rms_px: f64,
    /// Per view, in input order.
    pub views: Vec<ViewResult>,
    /// Standard deviations of `fx, fy, cx, cy` and the model's coefficients ([`PARAMETER_NAMES`]
    /// order, 0 for fixed ones); `None` if the normal matrix is rank-deficient.
    pub std_dev: Option<Vec<(String, f64)>>,
    /// Covariance of the same parameters, in the same order (zero for fixed ones); `None` with
    /// [`Self::std_dev`].
    pub covariance: Option<nalgebra::DMatrix<f64>>,
    /// Why the covariance is missing, if it is.
    pub std_dev_error: Option<String>,
    /// The covariance model of [`Self::covariance`]: the one asked for, or
    /// [`CovarianceModel::Gaussian`] where the view-clustered one cannot be computed.
    pub covariance_model: CovarianceModel,
    /// Why the view-clustered covariance asked for was replaced by the Gaussian one.
    pub covariance_note: Option<String>,
    /// The board's deflection, if [`CalibrationOptions::board_warp`]; the views' poses and
    /// residuals are those of the deflected board.
    pub board_warp: Option<BoardWarp>,
    /// 1σ of `w_x, w_y` (mm), with [`Self::covariance`].
    pub board_warp_std_dev: Option<[f64; 2]>,
    /// The closed form's camera, before refinement.
    pub initial_camera: CameraModel,
    /// Levenberg–Marquardt trial steps.
    pub iterations: usize,
    /// Whether the iteration met a convergence test.
    pub converged: bool,
}

/// Calibrate a camera from at least 3 views (see the module documentation).
pub fn calibrate(views: &[PlanarView], image_size: (u32, u32), options: &CalibrationOptions) -> Result<Calibration> {
    if views.len() < 3 {
        return Err(InputError::new(format!(
            "{} usable views; calibration needs at least 3 (better 10 or more, at varied tilts)",
            views.len()
        ))
        .help("add images in which the whole board is found")
        .into());
    }
    for (i, v) in views.iter().enumerate() {
        if v.object.len() != v.image.len() || v.object.len() < 4 {
            return Err(InputError::new(format!(
                "view {i} has {} board points and {} image points",
                v.object.len(),
                v.image.len()
            ))
            .into());
        }
    }
    let model = options.model;
    let n_global = 4 + model.len();
    let fixed = fixed_indices(&options.fixed, model)?;
    let warp = options
        .board_warp
        .then(|| crate::camera::warp::extent(views))
        .transpose()?;
    let problem = Reprojection { views, model, warp };
    let solve_options = Options {
        loss: options.loss,
        fixed,
        max_iterations: 300,
        ..Options::default()
    };
    let (initial_camera, solution) = refine_best(&problem, starts(views, image_size, options)?, &solve_options)?;
    let g = &solution.params.global;
    let camera = problem.camera(g, image_size);
    camera
        .validate()
        .map_err(|e| Error::degenerate("the intrinsics", format!("the refinement diverged: {}", e.message)))?;

    let total: usize = views.iter().map(|v| v.image.len()).sum();
    let mut offset = 0;
    let mut view_results = Vec::with_capacity(views.len());
    let mut sum_sq = 0.0;
    let (cov, cov_err, covariance_model, covariance_note) =
        match stated_covariance(&problem, &solution, &solve_options.fixed, options.covariance) {
            Ok((c, kind, note)) => (Some(c), None, kind, note),
            Err(e) => (None, Some(e.to_string()), options.covariance, None),
        };
    for (k, (view, pose)) in views.iter().zip(&solution.params.locals).enumerate() {
        let n = view.image.len();
        let residuals: Vec<Vector2<f64>> = (0..n)
            .map(|i| {
                Vector2::new(
                    solution.residuals[offset + 2 * i],
                    solution.residuals[offset + 2 * i + 1],
                )
            })
            .collect();
        offset += 2 * n;
        let ss: f64 = residuals.iter().map(|r| r.norm_squared()).sum();
        sum_sq += ss;
        let pose_std_dev = cov
            .as_ref()
            .and_then(|c| c.local_std_devs(k))
            .map(|s| Vector6::from_column_slice(s.as_slice()));
        view_results.push(ViewResult {
            camera_from_board: *pose,
            rms_px: (ss / n as f64).sqrt(),
            residuals,
            pose_std_dev,
            outlier: false,
        });
    }
    let mut rms_sorted: Vec<f64> = view_results.iter().map(|v| v.rms_px).collect();
    rms_sorted.sort_by(f64::total_cmp);
    let median = rms_sorted[rms_sorted.len() / 2];
    for v in &mut view_results {
        v.outlier = v.rms_px > options.outlier_factor * median;
    }
    let std_dev = cov.as_ref().map(|c| {
        let s = c.global_std_devs();
        (0..n_global)
            .map(|i| (parameter_name(model, i).to_string(), s[i]))
            .collect()
    });
    let board_warp = warp.map(|extent| BoardWarp {
        extent,
        deflection_mm: [g[n_global], g[n_global + 1]],
    });
    let board_warp_std_dev = cov
        .as_ref()
        .filter(|_| warp.is_some())
        .map(|c| c.global_std_devs())
        .map(|s| [s[n_global], s[n_global + 1]]);
    Ok(Calibration {
        camera,
        rms_px: (sum_sq / total as f64).sqrt(),
        views: view_results,
        std_dev,
        covariance: cov
            .as_ref()
            .map(|c| c.global.view((0, 0), (n_global, n_global)).into_owned()),
        std_dev_error: cov_err,
        covariance_model,
        covariance_note,
        board_warp,
        board_warp_std_dev,
        initial_camera,
        iterations: solution.iterations,
        converged: solution.termination.is_converged(),
    })
}

/// The solver's covariance, its global block replaced by the view-clustered one if `kind` asks
/// for it (the poses keep the Gaussian covariance), with the model used and, if the
/// view-clustered one could not be computed, why.
fn stated_covariance(
    problem: &Reprojection<'_>,
    solution: &SchurSolution<DVector<f64>, Se3>,
    fixed: &[usize],
    kind: CovarianceModel,
) -> Result<(crate::solve::SchurCovariance, CovarianceModel, Option<String>)> {
    let mut cov = solution.covariance(ResidualScale::Estimated)?;
    let CovarianceModel::ViewClustered(correction) = kind else {
        return Ok((cov, kind, None));
    };
    let p = &solution.params;
    match crate::camera::clustered::view_clustered_covariance(
        problem,
        &p.global,
        &p.locals,
        &solution.residuals,
        fixed,
        correction,
    ) {
        Ok(global) => {
            cov.global = global;
            Ok((cov, kind, None))
        }
        Err(e) => Ok((
            cov,
            CovarianceModel::Gaussian,
            Some(format!("{e}; the σ are the Gaussian ones (noise only)")),
        )),
    }
}

/// A calibration from detections, keyed by image path.
#[cfg(feature = "images")]
#[derive(Debug, Clone, PartialEq)]
pub struct ImageCalibration {
    /// The calibration; `views[i]` belongs to `paths[i]`.
    pub calibration: Calibration,
    /// The image of each calibrated view.
    pub paths: Vec<std::path::PathBuf>,
    /// The views calibrated, in the order of `paths`.
    pub views: Vec<PlanarView>,
    /// Images not used, with the reason.
    pub skipped: Vec<(std::path::PathBuf, String)>,
}

/// Calibrate from board detections: the found views are used (partial ones only if they were
/// detected with `allow_partial`), each result keyed by its image path. Images of different
/// sizes are refused, naming them; fewer than 3 usable views are refused, naming the failures.
#[cfg(feature = "images")]
pub fn calibrate_detections(
    detections: &[crate::board::BoardDetection],
    board: &crate::board::BoardSpec,
    options: &CalibrationOptions,
) -> Result<ImageCalibration> {
    use std::collections::BTreeMap;
    board.square()?;
    let mut skipped = Vec::new();
    let mut used = Vec::new();
    for d in detections {
        match &d.status {
            crate::board::DetectStatus::Found if d.corners.len() >= 4 => used.push(d),
            crate::board::DetectStatus::Found => skipped.push((d.path.clone(), "too few corners".to_string())),
            crate::board::DetectStatus::NotFound(why) => skipped.push((d.path.clone(), why.clone())),
            crate::board::DetectStatus::Unreadable(e) => skipped.push((d.path.clone(), e.message.clone())),
        }
    }
    let mut sizes: BTreeMap<(u32, u32), Vec<String>> = BTreeMap::new();
    for d in &used {
        sizes
            .entry((d.width, d.height))
            .or_default()
            .push(d.path.display().to_string());
    }
    if sizes.len() > 1 {
        let groups: Vec<String> = sizes
            .iter()
            .map(|((w, h), files)| format!("{w}×{h}: {}", files.join(", ")))
            .collect();
        return Err(
            InputError::new(format!("the images have different sizes ({})", groups.join("; ")))
                .help("calibrate images of one camera at one resolution; remove or re-export the odd ones")
                .into(),
        );
    }
    if used.len() < 3 {
        let failures: Vec<String> = skipped
            .iter()
            .map(|(p, why)| format!("{}: {why}", p.display()))
            .collect();
        return Err(InputError::new(format!(
            "{} usable views; calibration needs at least 3{}",
            used.len(),
            if failures.is_empty() {
                String::new()
            } else {
                format!(" (not usable: {})", failures.join("; "))
            }
        ))
        .help("add images in which the whole board is found")
        .into());
    }
    let image_size = (used[0].width, used[0].height);
    let views: Vec<PlanarView> = used
        .iter()
        .map(|d| {
            Ok(PlanarView {
                object: d.object_points(board)?,
                image: d.points(),
            })
        })
        .collect::<Result<_, InputError>>()?;
    let calibration = calibrate(&views, image_size, options)?;
    Ok(ImageCalibration {
        calibration,
        paths: used.iter().map(|d| d.path.clone()).collect(),
        views,
        skipped,
    })
}

/// Calibrate from a corner file (the `detect --json` format, [`crate::board::read_corner_file`])
/// without its images, as [`calibrate_detections`].
#[cfg(feature = "images")]
pub fn calibrate_corner_file(
    path: &std::path::Path,
    board: &crate::board::BoardSpec,
    options: &CalibrationOptions,
) -> Result<ImageCalibration> {
    let detections = crate::board::corner_file::read_corner_file(path, board)?;
    calibrate_detections(&detections, board, options)
}

/// The reprojection problem: globals `(fx, fy, cx, cy, coefficients…[, w_x, w_y])`, one `Se3`
/// per view; the deflection `w` over `warp`'s extent if given ([`crate::camera::warp`]).
pub(crate) struct Reprojection<'a> {
    pub views: &'a [PlanarView],
    pub model: DistortionModel,
    pub warp: Option<Extent>,
}

impl Reprojection<'_> {
    fn coefficients(&self, g: &DVector<f64>) -> Coefficients {
        let mut k = [0.0; MAX_COEFFICIENTS];
        for (i, kk) in k.iter_mut().enumerate().take(self.model.len()) {
            *kk = g[4 + i];
        }
        k
    }

    /// Board point `x` on the surface of the deflection in `g`, and `∂z/∂(w_x, w_y)`.
    fn board_point(&self, g: &DVector<f64>, x: &nalgebra::Point3<f64>) -> (nalgebra::Point3<f64>, [f64; 2]) {
        let Some(extent) = &self.warp else {
            return (*x, [0.0; 2]);
        };
        let n = 4 + self.model.len();
        let b = BoardWarp::basis(extent, x);
        (nalgebra::Point3::new(x.x, x.y, x.z + g[n] * b[0] + g[n + 1] * b[1]), b)
    }

    fn camera(&self, g: &DVector<f64>, image_size: (u32, u32)) -> CameraModel {
        CameraModel {
            fx: g[0],
            fy: g[1],
            cx: g[2],
            cy: g[3],
            distortion: self.coefficients(g),
            model: self.model,
            image_size: Some(image_size),
        }
    }
}

/// `∂(u, v)/∂(fx, fy, cx, cy, k1, …, τy)`.
pub(crate) type IntrinsicsJacobian = nalgebra::SMatrix<f64, 2, { 4 + MAX_COEFFICIENTS }>;

/// Pixel residual of one corner and (optionally) its Jacobians: `∂r/∂(fx, fy, cx, cy, k[14])` and
/// `∂r/∂δ` for `T ← exp(δ)·T`. `None` behind the camera.
pub(crate) fn project_with_jacobians(
    intrinsics: [f64; 4],
    k: &Coefficients,
    model: DistortionModel,
    pose: &Se3,
    x: &nalgebra::Point3<f64>,
) -> Option<(Point2<f64>, IntrinsicsJacobian, nalgebra::SMatrix<f64, 2, 6>)> {
    let [fx, fy, cx, cy] = intrinsics;
    let p = pose.rotation * x.coords + pose.translation;
    if p.z <= 0.0 || p.z.is_nan() {
        return None;
    }
    let (xn, yn) = (p.x / p.z, p.y / p.z);
    let (d, jd) = distort_model(model, k, xn, yn);
    let uv = Point2::new(fx * d.x + cx, fy * d.y + cy);
    let f = Matrix2::new(fx, 0.0, 0.0, fy);
    let mut ji = IntrinsicsJacobian::zeros();
    ji[(0, 0)] = d.x;
    ji[(1, 1)] = d.y;
    ji[(0, 2)] = 1.0;
    ji[(1, 3)] = 1.0;
    let jk = f * model_jacobian(model, k, xn, yn);
    ji.fixed_view_mut::<2, MAX_COEFFICIENTS>(0, 4).copy_from(&jk);
    let z2 = p.z * p.z;
    let jproj = Matrix2x3::new(1.0 / p.z, 0.0, -p.x / z2, 0.0, 1.0 / p.z, -p.y / z2);
    let mut dp = Matrix3x6::zeros();
    dp.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-so3::hat(&p)));
    dp.fixed_view_mut::<3, 3>(0, 3).copy_from(&Matrix3::identity());
    let jp = f * jd * jproj * dp;
    Some((uv, ji, jp))
}

impl SchurProblem for Reprojection<'_> {
    type Global = DVector<f64>;
    type Local = Se3;

    fn num_global_params(&self) -> usize {
        4 + self.model.len() + if self.warp.is_some() { 2 } else { 0 }
    }
    fn num_locals(&self) -> usize {
        self.views.len()
    }
    fn num_local_params(&self, _k: usize) -> usize {
        6
    }
    fn num_residuals(&self, k: usize) -> usize {
        2 * self.views[k].image.len()
    }
    fn residual_blocks(&self, k: usize) -> Vec<usize> {
        vec![2; self.views[k].image.len()]
    }
    fn residuals(&self, g: &DVector<f64>, pose: &Se3, k: usize, r: &mut DVector<f64>) {
        let kk = self.coefficients(g);
        let view = &self.views[k];
        for (i, (x, obs)) in view.object.iter().zip(&view.image).enumerate() {
            let (x, _) = self.board_point(g, x);
            match project_with_jacobians([g[0], g[1], g[2], g[3]], &kk, self.model, pose, &x) {
                Some((uv, _, _)) => {
                    r[2 * i] = uv.x - obs.x;
                    r[2 * i + 1] = uv.y - obs.y;
                }
                None => {
                    r[2 * i] = f64::NAN;
                    r[2 * i + 1] = f64::NAN;
                }
            }
        }
    }
    fn jacobians(&self, g: &DVector<f64>, pose: &Se3, k: usize, jg: &mut DMatrix<f64>, jl: &mut DMatrix<f64>) {
        let kk = self.coefficients(g);
        let n = 4 + self.model.len();
        for (i, x) in self.views[k].object.iter().enumerate() {
            let (x, b) = self.board_point(g, x);
            if let Some((_, ji, jp)) = project_with_jacobians([g[0], g[1], g[2], g[3]], &kk, self.model, pose, &x) {
                for c in 0..n {
                    jg[(2 * i, c)] = ji[(0, c)];
                    jg[(2 * i + 1, c)] = ji[(1, c)];
                }
                jl.fixed_view_mut::<2, 6>(2 * i, 0).copy_from(&jp);
                if self.warp.is_some() {
                    // ∂uv/∂p_camera is the translation block of ∂uv/∂δ; ∂p_camera/∂z = R·e_z.
                    let dz = jp.fixed_view::<2, 3>(0, 3) * pose.rotation.matrix().column(2);
                    for (c, bc) in b.iter().enumerate() {
                        jg[(2 * i, n + c)] = dz.x * bc;
                        jg[(2 * i + 1, n + c)] = dz.y * bc;
                    }
                }
            }
        }
    }
    fn retract_global(&self, g: &DVector<f64>, delta: &DVector<f64>) -> DVector<f64> {
        g + delta
    }
    fn retract_local(&self, _k: usize, pose: &Se3, delta: &DVector<f64>) -> Se3 {
        Se3::exp(&Vector6::from_column_slice(delta.as_slice())) * *pose
    }
    fn global_name(&self, i: usize) -> String {
        let n = 4 + self.model.len();
        if i < n {
            parameter_name(self.model, i).to_string()
        } else if self.warp.is_some() && i < n + 2 {
            ["w_x", "w_y"][i - n].to_string()
        } else {
            format!("global[{i}]")
        }
    }
    fn local_name(&self, k: usize, i: usize) -> String {
        format!("view {k} pose {}", ["ω_x", "ω_y", "ω_z", "v_x", "v_y", "v_z"][i.min(5)])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::zhang::tests::synthetic_views;
    use crate::solve::{AsDense, check_jacobian};

    fn truth() -> CameraModel {
        CameraModel::pinhole(536.07, 536.02, 342.37, 235.54)
            .with_distortion(&[-0.265, -0.0467, 0.00183, -0.000315, 0.2523])
            .unwrap()
    }

    #[test]
    fn jacobians_match_finite_differences() {
        let (views, poses) = synthetic_views(&truth(), 4);
        for model in [
            DistortionModel::Standard,
            DistortionModel::Rational,
            DistortionModel::ThinPrism,
            DistortionModel::Tilted,
            DistortionModel::Fisheye,
        ] {
            let problem = Reprojection {
                views: &views,
                model,
                warp: None,
            };
            let mut g = DVector::from_vec(vec![
                536.0, 530.0, 340.0, 236.0, -0.2, -0.04, 0.001, -0.0003, 0.2, 0.01, -0.02, 0.03, 0.002, -0.001, 0.0015,
                0.0007, 0.02, -0.03,
            ]);
            g = g.rows(0, 4 + model.len()).into_owned();
            let x = SchurParams {
                global: g,
                locals: poses.clone(),
            };
            let check = check_jacobian(&AsDense(&problem), &x);
            // Central differences carry a rounding error of about ε·|r|/h ≈ 1e-8 px per unit
            // for residuals of ~500 px; entries must agree to that plus 1e-6 relative.
            let floor = f64::EPSILON * 1000.0 / crate::solve::DEFAULT_FD_STEP;
            for ((a, n), idx) in check.analytic.iter().zip(check.numeric.iter()).zip(0..) {
                assert!(
                    (a - n).abs() <= 1e-6 * a.abs().max(n.abs()) + 10.0 * floor,
                    "{model:?} entry {idx}: {a} vs {n}"
                );
            }
        }
    }

    #[test]
    fn jacobians_of_the_deflection_match_finite_differences() {
        let (views, poses) = synthetic_views(&truth(), 4);
        let problem = Reprojection {
            views: &views,
            model: DistortionModel::Standard,
            warp: Some(crate::camera::warp::extent(&views).unwrap()),
        };
        let g = DVector::from_vec(vec![
            536.0, 530.0, 340.0, 236.0, -0.2, -0.04, 0.001, -0.0003, 0.2, 1.3, -0.7,
        ]);
        let check = check_jacobian(
            &AsDense(&problem),
            &SchurParams {
                global: g,
                locals: poses,
            },
        );
        let floor = f64::EPSILON * 1000.0 / crate::solve::DEFAULT_FD_STEP;
        for (a, n) in check.analytic.iter().zip(check.numeric.iter()) {
            assert!(
                (a - n).abs() <= 1e-6 * a.abs().max(n.abs()) + 10.0 * floor,
                "{a} vs {n}"
            );
        }
    }

    /// Views of a board deflected by (1.5, −0.8) mm (exact synthetic truth, 0.1 px Gaussian
    /// noise): `board_warp` recovers the deflection and the intrinsics within 3σ of the truth;
    /// the flat model fits them worse (a higher RMS) and puts fx or fy more than 3σ off.
    #[test]
    fn recovers_the_deflection_of_a_board_that_is_not_flat() {
        let truth = truth();
        let (flat, poses) = synthetic_views(&truth, 20);
        let warp = BoardWarp {
            extent: crate::camera::warp::extent(&flat).unwrap(),
            deflection_mm: [1.5, -0.8],
        };
        let mut rng: rand_chacha::ChaCha8Rng = rand::SeedableRng::seed_from_u64(9);
        let noise = rand_distr::Normal::new(0.0, 0.1).unwrap();
        let mut sample = || rand_distr::Distribution::sample(&noise, &mut rng);
        let views: Vec<PlanarView> = flat
            .iter()
            .zip(&poses)
            .map(|(v, pose)| PlanarView {
                image: warp
                    .warped(&v.object)
                    .iter()
                    .map(|p| {
                        let uv = truth.project(&pose.transform_point(p)).unwrap();
                        Point2::new(uv.x + sample(), uv.y + sample())
                    })
                    .collect(),
                object: v.object.clone(),
            })
            .collect();
        let run = |board_warp| {
            let options = CalibrationOptions {
                board_warp,
                covariance: CovarianceModel::Gaussian,
                ..CalibrationOptions::default()
            };
            calibrate(&views, (640, 480), &options).unwrap()
        };
        let warped = run(true);
        let w = warped.board_warp.unwrap();
        let sw = warped.board_warp_std_dev.unwrap();
        for ((est, sd), t) in w.deflection_mm.iter().zip(&sw).zip(&warp.deflection_mm) {
            assert!(((est - t) / sd).abs() < 3.0, "deflection {est} ± {sd} vs {t}");
            assert!(*sd < 0.2, "σ of the deflection {sd}");
        }
        let z_of = |cal: &Calibration| {
            let c = &cal.camera;
            let sd = std_devs_of(cal);
            [c.fx - truth.fx, c.fy - truth.fy, c.cx - truth.cx, c.cy - truth.cy]
                .iter()
                .zip(&sd)
                .map(|(d, s)| d / s)
                .collect::<Vec<_>>()
        };
        for (i, z) in z_of(&warped).iter().enumerate() {
            assert!(z.abs() < 3.0, "intrinsic {i}: z {z}");
        }
        let flat_fit = run(false);
        assert!(flat_fit.board_warp.is_none());
        assert!(
            flat_fit.rms_px > 1.05 * warped.rms_px,
            "{} vs {}",
            flat_fit.rms_px,
            warped.rms_px
        );
        let z = z_of(&flat_fit);
        assert!(z[0].abs().max(z[1].abs()) > 3.0, "flat fit's z {z:?}");
    }

    #[test]
    fn recovers_the_camera_from_noisy_views() {
        let truth = truth();
        let (mut views, _) = synthetic_views(&truth, 12);
        // Deterministic pseudo-noise of about 0.1 px.
        for (k, v) in views.iter_mut().enumerate() {
            for (i, p) in v.image.iter_mut().enumerate() {
                let s = ((k * 131 + i * 17) as f64).sin();
                let c = ((k * 71 + i * 29) as f64).cos();
                p.x += 0.1 * s;
                p.y += 0.1 * c;
            }
        }
        let cal = calibrate(&views, (640, 480), &CalibrationOptions::default()).unwrap();
        assert!(cal.converged);
        assert!(cal.rms_px < 0.15 && cal.rms_px > 0.05, "{}", cal.rms_px);
        let c = cal.camera;
        let sd = cal.std_dev.clone().unwrap();
        // Within 4 standard deviations of the truth.
        for (i, (est, t)) in [(c.fx, truth.fx), (c.fy, truth.fy), (c.cx, truth.cx), (c.cy, truth.cy)]
            .into_iter()
            .enumerate()
        {
            assert!(
                (est - t).abs() < 4.0 * sd[i].1 + 1e-9,
                "{}: {est} vs {t} (σ {})",
                sd[i].0,
                sd[i].1
            );
        }
        // Fixing k3 keeps it at 0; an unknown name is refused.
        let opts = CalibrationOptions {
            fixed: parse_fixed("k3,tangential").unwrap(),
            ..Default::default()
        };
        let cal = calibrate(&views, (640, 480), &opts).unwrap();
        assert_eq!(cal.camera.distortion[4], 0.0);
        assert_eq!(cal.camera.distortion[2], 0.0);
        assert!(parse_fixed("k7").is_err());
        assert!(calibrate(&views[..2], (640, 480), &CalibrationOptions::default()).is_err());
    }

    fn std_devs_of(cal: &crate::camera::Calibration) -> Vec<f64> {
        cal.std_dev.as_ref().unwrap().iter().map(|(_, s)| *s).collect()
    }

    /// Where the model is right and the corner noise independent, the view-clustered σ estimate
    /// the Gaussian ones: with 40 views each CR3 σ of fx, fy, cx, cy is within 25 % of them.
    #[test]
    fn equals_the_gaussian_covariance_where_the_model_is_right() {
        let truth = CameraModel::pinhole(536.0, 535.0, 342.0, 235.0)
            .with_distortion(&[-0.26, -0.05, 0.0018, -0.0003, 0.25])
            .unwrap();
        let (mut views, _) = synthetic_views(&truth, 40);
        let mut rng: rand_chacha::ChaCha8Rng = rand::SeedableRng::seed_from_u64(18);
        let noise = rand_distr::Normal::new(0.0, 0.2).unwrap();
        for p in views.iter_mut().flat_map(|v| v.image.iter_mut()) {
            p.x += rand_distr::Distribution::sample(&noise, &mut rng);
            p.y += rand_distr::Distribution::sample(&noise, &mut rng);
        }
        let run = |covariance| {
            let options = CalibrationOptions {
                covariance,
                ..CalibrationOptions::default()
            };
            calibrate(&views, (640, 480), &options).unwrap()
        };
        let gaussian = std_devs_of(&run(CovarianceModel::Gaussian));
        let clustered = run(CovarianceModel::ViewClustered(SmallSample::Cr3));
        assert_eq!(
            clustered.covariance_model,
            CovarianceModel::ViewClustered(SmallSample::Cr3)
        );
        for (i, (c, g)) in std_devs_of(&clustered).iter().zip(&gaussian).take(4).enumerate() {
            assert!(
                (c / g - 1.0).abs() < 0.25,
                "parameter {i}: view-clustered σ {c} vs Gaussian {g}"
            );
        }
    }

    /// Where the views without one do not determine the intrinsics (two of three views taken
    /// from the same pose, no distortion), the Gaussian covariance is stated, with the reason.
    #[test]
    fn falls_back_to_the_gaussian_covariance_where_a_view_is_indispensable() {
        let truth = CameraModel::pinhole(536.0, 535.0, 342.0, 235.0);
        let (mut views, _) = synthetic_views(&truth, 3);
        views[2] = views[1].clone();
        for (i, p) in views.iter_mut().flat_map(|v| v.image.iter_mut()).enumerate() {
            p.x += 0.1 * (i as f64 * 1.7).sin();
            p.y += 0.1 * (i as f64 * 2.3).cos();
        }
        let options = CalibrationOptions {
            fixed: crate::camera::parse_fixed("distortion").unwrap(),
            ..CalibrationOptions::default()
        };
        let cal = calibrate(&views, (640, 480), &options).unwrap();
        assert_eq!(cal.covariance_model, CovarianceModel::Gaussian);
        assert!(
            cal.covariance_note.as_deref().unwrap_or("").contains("without view"),
            "{:?}",
            cal.covariance_note
        );
        assert!(cal.std_dev.is_some());
    }
}
