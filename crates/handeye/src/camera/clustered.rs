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

use crate::error::{Error, Result};
use crate::solve::SchurProblem;

/// One view's reduced information `S_k` and score `s_k`, over the free intrinsics.
struct ViewTerms {
    information: DMatrix<f64>,
    score: DVector<f64>,
}

/// The view-clustered covariance (module documentation) of the global parameters of `problem`
/// (one local block per view) at `g`, the poses `poses` and the stacked residuals `residuals`; zero rows and columns for `fixed`.
pub(crate) fn view_clustered_covariance<P: SchurProblem<Global = DVector<f64>>>(
    problem: &P,
    g: &DVector<f64>,
    poses: &[P::Local],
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

/// Where the views without view `k` keep less than this fraction of the information in some
/// direction (an eigenvalue of `B_k` within it of 1), view `k` is indispensable and the
/// view-clustered covariance is refused.
const LEAVE_ONE_OUT_TOLERANCE: f64 = 1e-6;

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
        if b.eigenvalues.max() >= 1.0 - LEAVE_ONE_OUT_TOLERANCE {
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
fn view_terms<P: SchurProblem<Global = DVector<f64>>>(
    problem: &P,
    g: &DVector<f64>,
    pose: &P::Local,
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
