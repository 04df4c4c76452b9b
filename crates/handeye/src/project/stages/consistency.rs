//! Stage 8b, **consistency**: do the configurations agree with each other as well as their
//! predicted errors say?
//!
//! Each configuration's estimate `T_i` deviates from the mean `M` by `δ_i = log(T_i·M⁻¹)` (left,
//! flange frame, rad and mm). To first order `δ_i = ε_i − ε̄`, with `ε_i` its error over the
//! independent sources ([`ErrorModel`]): the shared sources (board, world and flange frames,
//! intrinsics) cancel, so the test sees only what differs between configurations. With `δ` the
//! stacked `δ_i` and `C` their joint covariance (rank `6·(N−1)`),
//! `χ² = δᵀ·C⁺·δ` is tested against the 99.9 % quantile of `χ²(rank C)`.
//!
//! A failure means the chain is wrong, not noisy: a board spec with rows and columns swapped or
//! the wrong square size, `world_from_board` with its origin at another corner or its axes
//! swapped, a file in the wrong unit. Not every mistake is visible: swapping the block's primary
//! and secondary faces turns the world frame by 180° (about (x + z)/√2), and the configurations
//! see it only as far as the camera sees the board differently in them (in the paper's simulated
//! cell they disagree by about 40° and the test fails); with configurations that see the board
//! alike it is a 180° error no test can see. Check the faces' names against the block.

use nalgebra::{DMatrix, DVector, Matrix6, Vector6};

use crate::error::Error;
use crate::geometry::Se3;

use super::configurations::ConfigurationResult;
use super::mean::{ErrorModel, StaticResult};

/// One configuration's disagreement with the mean.
#[derive(Debug, Clone, PartialEq)]
pub struct Disagreement {
    /// The configuration.
    pub configuration: String,
    /// Its rotation from the mean, degrees.
    pub rotation_deg: f64,
    /// Its translation from the mean, mm.
    pub translation_mm: f64,
    /// Predicted 1σ of the rotation from the mean (the norm of its rotation part), degrees.
    pub predicted_rotation_deg: f64,
    /// Predicted 1σ of the translation from the mean (the norm of its translation part), mm.
    pub predicted_translation_mm: f64,
    /// `δ_iᵀ·C_ii⁺·δ_i`: its own χ² (6 degrees of freedom, or the rank of `C_ii`).
    pub chi2: f64,
}

/// The χ² test of the configurations' spread against their predicted covariances.
#[derive(Debug, Clone, PartialEq)]
pub struct Consistency {
    /// `false` only when the test ran and failed.
    pub consistent: bool,
    /// The statistic `χ² = δᵀ·C⁺·δ`, when the test ran.
    pub chi2: Option<f64>,
    /// Its degrees of freedom (the rank of `C`), 0 when the test did not run.
    pub dof: usize,
    /// The 99.9 % quantile of `χ²(dof)`, when the test ran.
    pub limit: Option<f64>,
    /// Why the test did not run (one configuration, no covariance).
    pub untested: Option<String>,
    /// Per configuration, in the configurations' order (empty when the test did not run).
    pub configurations: Vec<Disagreement>,
}

impl Consistency {
    fn untested(why: impl Into<String>) -> Self {
        Self {
            consistent: true,
            chi2: None,
            dof: 0,
            limit: None,
            untested: Some(why.into()),
            configurations: Vec::new(),
        }
    }
}

/// The normal distribution's 99.9 % quantile.
const Z_999: f64 = 3.090_232_306_167_813;

/// The 99.9 % quantile of χ²(k) by Wilson–Hilferty, `k·(1 − a + z·√a)³` with `a = 2/(9k)`
/// (within 2 % of the exact value for k ≥ 3).
pub fn chi2_quantile_999(k: usize) -> f64 {
    let k = k.max(1) as f64;
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + Z_999 * a.sqrt()).powi(3)
}

/// The pseudo-inverse quadratic form `xᵀ·C⁺·x` and the rank of `C`, computed on the correlation
/// matrix (rotation rad² and translation mm² differ by orders of magnitude); eigenvalues below
/// 1e-9 of the largest are the null space.
fn quadratic_form(c: &DMatrix<f64>, x: &DVector<f64>) -> (f64, usize) {
    let s = DVector::from_iterator(c.nrows(), c.diagonal().iter().map(|v| v.max(0.0).sqrt()));
    let n = c.nrows();
    let mut r = DMatrix::zeros(n, n);
    let mut y = DVector::zeros(n);
    for i in 0..n {
        y[i] = if s[i] > 0.0 { x[i] / s[i] } else { 0.0 };
        for j in 0..n {
            if s[i] > 0.0 && s[j] > 0.0 {
                r[(i, j)] = c[(i, j)] / (s[i] * s[j]);
            }
        }
    }
    let eig = r.symmetric_eigen();
    let top = eig.eigenvalues.iter().copied().fold(0.0, f64::max);
    let (mut q, mut rank) = (0.0, 0);
    for (k, &l) in eig.eigenvalues.iter().enumerate() {
        if l > 1e-9 * top {
            let p = eig.eigenvectors.column(k).dot(&y);
            q += p * p / l;
            rank += 1;
        }
    }
    (q, rank)
}

/// The deviation `δ_i = log(T_i·M⁻¹)` of each configuration from the mean.
fn deviations(configurations: &[ConfigurationResult], mean: &Se3) -> Vec<Vector6<f64>> {
    let inv = mean.inverse();
    configurations
        .iter()
        .map(|c| (*c.flange_from_camera.transform.se3() * inv).log())
        .collect()
}

/// The χ² test of the configurations against their predicted covariances (module
/// documentation).
pub fn consistency(configurations: &[ConfigurationResult], result: &StaticResult, model: &ErrorModel) -> Consistency {
    let n = configurations.len();
    if n < 2 {
        return Consistency::untested("one configuration: nothing to compare it with");
    }
    let m = crate::uncertainty::budget::Linear::mean(&model.errors);
    let d: Vec<_> = model.errors.iter().map(|e| e.clone().plus(&m.scaled(-1.0))).collect();
    let mut c = DMatrix::zeros(6 * n, 6 * n);
    for i in 0..n {
        for j in 0..n {
            let cij = d[i].cross_covariance(&d[j], &model.sources);
            c.view_mut((6 * i, 6 * j), (6, 6)).copy_from(&cij);
        }
    }
    if c.iter().all(|v| *v == 0.0) {
        return Consistency::untested("no configuration has a covariance");
    }
    let delta = deviations(configurations, &result.mean.mean);
    let x = DVector::from_iterator(6 * n, delta.iter().flat_map(|v| v.iter().copied()));
    let (chi2, dof) = quadratic_form(&c, &x);
    let limit = chi2_quantile_999(dof);
    let per = configurations
        .iter()
        .zip(&delta)
        .zip(&result.mean.deviations)
        .enumerate()
        .map(|(i, ((conf, di), dev))| {
            let cii: Matrix6<f64> = c.fixed_view::<6, 6>(6 * i, 6 * i).into_owned();
            let (chi2, _) = quadratic_form(
                &DMatrix::from_column_slice(6, 6, cii.as_slice()),
                &DVector::from_column_slice(di.as_slice()),
            );
            Disagreement {
                configuration: conf.name.clone(),
                rotation_deg: dev.rotation_deg,
                translation_mm: dev.translation,
                predicted_rotation_deg: cii.fixed_view::<3, 3>(0, 0).trace().max(0.0).sqrt().to_degrees(),
                predicted_translation_mm: cii.fixed_view::<3, 3>(3, 3).trace().max(0.0).sqrt(),
                chi2,
            }
        })
        .collect();
    Consistency {
        consistent: dof == 0 || chi2 <= limit,
        chi2: Some(chi2),
        dof,
        limit: Some(limit),
        untested: None,
        configurations: per,
    }
}

/// The likely causes of an inconsistent static run, and what to check.
pub const LIKELY_CAUSES: &str = "the board spec (rows and columns swapped, or the wrong square size), world_from_board \
    (its origin at another corner of the board, or its axes swapped or z out of the board instead of into it), or a \
    file in the wrong unit; check board.spec against the printed board and world_from_board against the board's \
    corner (0, 0) on the block";

/// What a failed test found: the statistic, and the configurations that disagree most, by how
/// much against what.
pub fn disagreement(test: &Consistency) -> String {
    let mut worst: Vec<&Disagreement> = test.configurations.iter().collect();
    worst.sort_by(|a, b| b.chi2.partial_cmp(&a.chi2).unwrap_or(std::cmp::Ordering::Equal));
    let limit6 = chi2_quantile_999(6);
    let named: Vec<String> = worst
        .iter()
        .enumerate()
        .filter(|(k, w)| *k == 0 || w.chi2 > limit6)
        .map(|(_, w)| {
            format!(
                "`{}` is {:.3}° and {:.3} mm from the mean (predicted 1σ {:.4}° and {:.3} mm)",
                w.configuration, w.rotation_deg, w.translation_mm, w.predicted_rotation_deg, w.predicted_translation_mm
            )
        })
        .collect();
    format!(
        "they disagree far more than their predicted errors explain: χ² = {:.1} for {} degrees of freedom \
         (99.9 % limit {:.1}); {}",
        test.chi2.unwrap_or(f64::NAN),
        test.dof,
        test.limit.unwrap_or(f64::NAN),
        named.join("; ")
    )
}

/// The error of a failed test ([`Error::Inconsistent`], exit code 1).
pub fn inconsistent(test: &Consistency) -> Error {
    Error::inconsistent(
        "the configurations' flange_from_camera",
        format!(
            "{}. Use the option `accept_inconsistent` to get the numbers anyway",
            disagreement(test)
        ),
        Some(LIKELY_CAUSES.to_string()),
    )
}
