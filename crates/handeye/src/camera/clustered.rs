//! The view-clustered covariance of the intrinsics: a cluster-robust (sandwich, Huber–White)
//! covariance with the views as clusters and the CR3 (jackknife) small-sample correction.
//!
//! For view `k` let `J_k` be the Jacobian of its residuals `r_k` with respect to the free
//! intrinsics, with the view's own pose projected out (`J̃_k = J_k − J_pose·(J_poseᵀJ_pose)⁻¹·
//! J_poseᵀJ_k`), `S_k = J̃_kᵀJ̃_k`, `S = Σ_k S_k` (the reduced normal matrix) and `s_k = J_kᵀr_k`
//! (the view's score; `J_poseᵀr_k = 0` at the optimum). The covariance is
//!
//! `Σ = Σ_k δ_k·δ_kᵀ`, `δ_k = (S − S_k)⁻¹·s_k`,
//!
//! `δ_k` being the one-step change of the intrinsics when view `k` is left out. This is the
//! sandwich `S⁻¹·(Σ_k ŝ_k ŝ_kᵀ)·S⁻¹` with each view's score corrected for its leverage
//! (`ŝ_k = S·(S − S_k)⁻¹·s_k`, Bell and McCaffrey's CR3): without the correction the sandwich of
//! few clusters is biased low (each view's residuals are partly absorbed by its own fit). Where
//! the model is right and the corner errors are independent it estimates `σ²·S⁻¹`, the usual
//! covariance; residuals correlated within an image and model misfit that differs between views
//! enter it. It needs every leave-one-view-out normal matrix `S − S_k` to be invertible.
//! The residuals enter unweighted: exact for the squared loss.

use nalgebra::{DMatrix, DVector};

use crate::camera::calibrate::Reprojection;
use crate::error::{Error, Result};
use crate::geometry::Se3;
use crate::solve::SchurProblem;

/// One view's reduced information `S_k` and score `s_k`, over the free intrinsics.
struct ViewTerms {
    information: DMatrix<f64>,
    score: DVector<f64>,
}

/// The view-clustered covariance (module documentation) of the global parameters at `g`, the
/// poses `poses` and the stacked residuals `residuals`; zero rows and columns for `fixed`.
pub(crate) fn view_clustered_covariance(
    problem: &Reprojection<'_>,
    g: &DVector<f64>,
    poses: &[Se3],
    residuals: &DVector<f64>,
    fixed: &[usize],
    correction: SmallSample,
) -> Result<DMatrix<f64>> {
    let n = problem.num_global_params();
    let free: Vec<usize> = (0..n).filter(|i| !fixed.contains(i)).collect();
    let mut offset = 0;
    let mut terms = Vec::with_capacity(poses.len());
    for (k, pose) in poses.iter().enumerate() {
        let m = problem.num_residuals(k);
        let r = residuals.rows(offset, m).into_owned();
        offset += m;
        terms.push(view_terms(problem, g, pose, k, &r, &free)?);
    }
    let cov_free = clustered_sum(&terms, free.len(), correction)?;
    let mut cov = DMatrix::zeros(n, n);
    for (a, &i) in free.iter().enumerate() {
        for (b, &j) in free.iter().enumerate() {
            cov[(i, j)] = cov_free[(a, b)];
        }
    }
    Ok(cov)
}

/// The small-sample correction of the view-clustered covariance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SmallSample {
    /// `G/(G − 1)·S⁻¹(Σ s_k s_kᵀ)S⁻¹` (CR1).
    Cr1,
    /// Each score corrected by `(I − S_k S⁻¹)^(−1/2)` (CR2, Bell–McCaffrey).
    Cr2,
    /// Each score corrected by `(I − S_k S⁻¹)^(−1)` (CR3, the one-step jackknife).
    Cr3,
}

/// `Σ_k δ_k δ_kᵀ` with `δ_k = S^(−1/2)·(I − B_k)^(−a)·S^(−1/2)·s_k`, `B_k = S^(−1/2)·S_k·S^(−1/2)`,
/// `a` = 0, ½ or 1 for CR1, CR2, CR3 (CR1 scaled by `G/(G − 1)`).
fn clustered_sum(terms: &[ViewTerms], nf: usize, correction: SmallSample) -> Result<DMatrix<f64>> {
    let degenerate = |why: String| Error::degenerate("the view-clustered covariance", why);
    let total = terms.iter().fold(DMatrix::zeros(nf, nf), |acc, t| acc + &t.information);
    let eig = total.clone().symmetric_eigen();
    let max = eig.eigenvalues.max();
    if eig.eigenvalues.min() <= 1e-14 * max {
        return Err(degenerate("the views do not determine the intrinsics".into()));
    }
    let root_inv = &eig.eigenvectors
        * DMatrix::from_diagonal(&eig.eigenvalues.map(|l| 1.0 / l.sqrt()))
        * eig.eigenvectors.transpose();
    let a = match correction {
        SmallSample::Cr1 => 0.0,
        SmallSample::Cr2 => 0.5,
        SmallSample::Cr3 => 1.0,
    };
    let mut cov = DMatrix::zeros(nf, nf);
    for (k, t) in terms.iter().enumerate() {
        let b = (&root_inv * &t.information * &root_inv).symmetric_eigen();
        if b.eigenvalues.max() >= 1.0 - 1e-9 {
            return Err(degenerate(format!(
                "the views without view {k} do not determine the intrinsics"
            )));
        }
        let f = b.eigenvalues.map(|mu| (1.0 - mu).powf(-a));
        let adjust = &b.eigenvectors * DMatrix::from_diagonal(&f) * b.eigenvectors.transpose();
        let delta = &root_inv * adjust * &root_inv * &t.score;
        cov += &delta * delta.transpose();
    }
    if correction == SmallSample::Cr1 {
        let g = terms.len() as f64;
        cov *= g / (g - 1.0);
    }
    Ok(cov)
}

/// `S_k` and `s_k` of view `k` over the `free` globals.
fn view_terms(
    problem: &Reprojection<'_>,
    g: &DVector<f64>,
    pose: &Se3,
    k: usize,
    r: &DVector<f64>,
    free: &[usize],
) -> Result<ViewTerms> {
    let m = r.len();
    let mut jg = DMatrix::zeros(m, problem.num_global_params());
    let mut jl = DMatrix::zeros(m, problem.num_local_params(k));
    problem.jacobians(g, pose, k, &mut jg, &mut jl);
    let jf = jg.select_columns(free);
    let pose_info = (jl.transpose() * &jl).cholesky().ok_or_else(|| {
        Error::degenerate(
            "the view-clustered covariance",
            format!("view {k} does not determine its pose"),
        )
    })?;
    let cross = jf.transpose() * &jl;
    let information = jf.transpose() * &jf - &cross * pose_info.solve(&cross.transpose());
    Ok(ViewTerms {
        information,
        score: jf.transpose() * r,
    })
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, Normal};

    use crate::camera::calibrate::{CalibrationOptions, CovarianceModel, calibrate};
    use crate::camera::model::CameraModel;
    use crate::camera::zhang::tests::synthetic_views;

    use super::SmallSample;

    fn std_devs(cal: &crate::camera::Calibration) -> Vec<f64> {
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
        let mut rng = ChaCha8Rng::seed_from_u64(18);
        let noise = Normal::new(0.0, 0.2).unwrap();
        for p in views.iter_mut().flat_map(|v| v.image.iter_mut()) {
            p.x += noise.sample(&mut rng);
            p.y += noise.sample(&mut rng);
        }
        let run = |covariance| {
            let options = CalibrationOptions {
                covariance,
                ..CalibrationOptions::default()
            };
            calibrate(&views, (640, 480), &options).unwrap()
        };
        let gaussian = std_devs(&run(CovarianceModel::Gaussian));
        let clustered = run(CovarianceModel::ViewClustered(SmallSample::Cr3));
        assert_eq!(
            clustered.covariance_model,
            CovarianceModel::ViewClustered(SmallSample::Cr3)
        );
        for (i, (c, g)) in std_devs(&clustered).iter().zip(&gaussian).take(4).enumerate() {
            assert!(
                (c / g - 1.0).abs() < 0.25,
                "parameter {i}: view-clustered σ {c} vs Gaussian {g}"
            );
        }
    }

    /// Where the views without one do not determine the intrinsics (two of three views taken
    /// from the same pose), the Gaussian covariance is stated, with the reason.
    #[test]
    fn falls_back_to_the_gaussian_covariance_where_a_view_is_indispensable() {
        let truth = CameraModel::pinhole(536.0, 535.0, 342.0, 235.0);
        let (mut views, _) = synthetic_views(&truth, 3);
        views[2] = views[1].clone();
        for (i, p) in views.iter_mut().flat_map(|v| v.image.iter_mut()).enumerate() {
            p.x += 0.1 * (i as f64 * 1.7).sin();
            p.y += 0.1 * (i as f64 * 2.3).cos();
        }
        let cal = calibrate(&views, (640, 480), &CalibrationOptions::default()).unwrap();
        assert_eq!(cal.covariance_model, CovarianceModel::Gaussian);
        assert!(
            cal.covariance_note.as_deref().unwrap_or("").contains("without view"),
            "{:?}",
            cal.covariance_note
        );
        assert!(cal.std_dev.is_some());
    }
}
