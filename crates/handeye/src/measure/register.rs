//! Rigid registration of point sets: known points of a body (marker positions in the flange
//! frame, corners of the printed board) to the same points measured by the tracker, giving
//! `tracker_from_body`.
//!
//! **Closed form** (Kabsch / Umeyama): with centroids `q̄`, `m̄` and `H = Σ (qᵢ − q̄)(mᵢ − m̄)ᵀ =
//! U·S·Vᵀ`, the rotation minimising `Σ |mᵢ − (R·qᵢ + t)|²` is `R = V·diag(1, 1, d)·Uᵀ` with
//! `d = sign det(V·Uᵀ)` (the reflection guard: never a mirror image), and `t = m̄ − R·q̄`. This
//! is the least-squares optimum; no iteration improves it. Umeyama's similarity scale
//! `s = tr(S·diag(1, 1, d))/Σ|qᵢ − q̄|²` is reported as a check (1 when the two files use the
//! same unit and the body is rigid).
//!
//! **Correspondence**: by id when both sets name their points; otherwise by the distances
//! between points (which a rigid motion keeps): three well-spread measured points are matched
//! to every reference triple with the same side lengths (within
//! [`RegisterOptions::match_tolerance`]), each hypothesis is extended to all points by nearest
//! neighbours and refined, and the assignments whose every residual is within the tolerance are
//! kept. If more than one distinct assignment fits, the reference geometry is too symmetric for
//! distances alone: this is refused with the alternatives rather than guessed.
//!
//! **Covariance** of the transform on the left tangent `(ω, v)` in the parent frame (as
//! [`crate::uncertainty::Uncertain`]): the residual `rᵢ = mᵢ − exp(δ)·T·qᵢ` has the Jacobian
//! `[[xᵢ]×, −I]` with `xᵢ = T·qᵢ`, and `Σ = σ²·(JᵀJ)⁻¹`, `σ` given or `σ̂² = Σ|rᵢ|²/(3N − 6)`.
//! Reference positions are taken as exact.

use std::collections::HashMap;

use nalgebra::{Matrix3, Matrix6, Point3, Rotation3, Vector3};

use crate::error::{Error, InputError, Result};
use crate::geometry::{Frame, Se3, Transform, so3};
use crate::measure::points::ProbedPoint;
use crate::uncertainty::Uncertain;

/// Settings of [`register`].
#[derive(Debug, Clone, PartialEq)]
pub struct RegisterOptions {
    /// Known standard deviation of the measured positions (mm, per coordinate); `None` estimates
    /// it from the residuals.
    pub sigma: Option<f64>,
    /// Largest residual (mm) of a correct correspondence when matching by distances (default 0.5).
    pub match_tolerance: f64,
}

impl Default for RegisterOptions {
    fn default() -> Self {
        Self {
            sigma: None,
            match_tolerance: 0.5,
        }
    }
}

/// How the points were paired.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Matching {
    /// By their ids.
    ById,
    /// By the distances between points (the ids of the measured points were missing).
    ByDistance,
}

/// The result of [`register`]: `parent_from_child` with residuals and uncertainty.
#[derive(Debug, Clone, PartialEq)]
pub struct Registration<A: Frame, B: Frame> {
    /// `a_from_b` (measured ≈ a_from_b · reference) with its covariance.
    pub transform: Uncertain<A, B>,
    /// `(reference index, measured index)` of every pair used, in measured order.
    pub pairs: Vec<(usize, usize)>,
    /// `measured − a_from_b·reference` per pair (mm, parent frame).
    pub residuals: Vec<Vector3<f64>>,
    /// `√(mean |rᵢ|²)` (mm).
    pub rms: f64,
    /// Largest `|rᵢ|` (mm).
    pub max_residual: f64,
    /// Umeyama's best similarity scale (1 for consistent units; 1000 for mm against m).
    pub scale: f64,
    /// How the points were paired.
    pub matching: Matching,
    /// Standard deviation used for the covariance (mm per coordinate).
    pub sigma: f64,
    /// `true` if `sigma` was given.
    pub sigma_given: bool,
    /// `3N − 6`.
    pub dof: usize,
}

/// Least-squares rigid transform with `measured ≈ T·reference` (Kabsch with the reflection
/// guard), and Umeyama's similarity scale. Needs at least 3 pairs, not collinear.
pub fn kabsch(reference: &[Point3<f64>], measured: &[Point3<f64>]) -> Result<(Se3, f64)> {
    let n = reference.len();
    if n != measured.len() {
        return Err(InputError::new(format!("{n} reference points but {} measured points", measured.len())).into());
    }
    if n < 3 {
        return Err(Error::degenerate(
            "the rigid transform",
            format!("{n} point pairs; a rigid transform needs at least 3 points that are not collinear"),
        ));
    }
    let nf = n as f64;
    let qc = reference.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / nf;
    let mc = measured.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / nf;
    let mut h = Matrix3::zeros();
    let mut var_q = 0.0;
    let mut scatter_q = Matrix3::zeros();
    for (q, m) in reference.iter().zip(measured) {
        let dq = q.coords - qc;
        let dm = m.coords - mc;
        h += dq * dm.transpose();
        var_q += dq.norm_squared();
        scatter_q += dq * dq.transpose();
    }
    check_not_collinear(&scatter_q, nf, "reference")?;
    let svd = h.svd(true, true);
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
        return Err(Error::degenerate("the rigid transform", "the SVD did not converge"));
    };
    let v = v_t.transpose();
    let d = if (v * u.transpose()).determinant() < 0.0 {
        -1.0
    } else {
        1.0
    };
    // Singular values come sorted descending from nalgebra's SVD of a 3×3; order them anyway.
    let mut idx = [0usize, 1, 2];
    idx.sort_by(|&a, &b| svd.singular_values[b].total_cmp(&svd.singular_values[a]));
    let mut dm = Matrix3::identity();
    dm[(idx[2], idx[2])] = d;
    let r = v * dm * u.transpose();
    let rotation = Rotation3::from_matrix_unchecked(r);
    let t = mc - rotation * qc;
    let trace: f64 = (0..3).map(|i| svd.singular_values[i] * dm[(i, i)]).sum();
    let scale = if var_q > 0.0 { trace / var_q } else { 1.0 };
    Ok((Se3::new(rotation, t), scale))
}

fn check_not_collinear(scatter: &Matrix3<f64>, n: f64, which: &str) -> Result<()> {
    let mut e: Vec<f64> = scatter.symmetric_eigenvalues().iter().map(|x| x.max(0.0)).collect();
    e.sort_by(|a, b| b.total_cmp(a));
    let along = (e[0] / n).sqrt();
    let across = (e[1] / n).sqrt();
    if along == 0.0 || across <= 1e-3 * along {
        return Err(Error::degenerate(
            "the rigid transform",
            format!(
                "the {which} points are collinear (RMS {across:.2e} mm off their common line, {along:.3} mm along \
                 it): the rotation about that line is undetermined; use at least 3 points that are not on one line"
            ),
        ));
    }
    Ok(())
}

/// Register `reference` (points of the body, in frame `B`) to `measured` (the same points in
/// frame `A`): see the module documentation.
pub fn register<A: Frame, B: Frame>(
    reference: &[ProbedPoint],
    measured: &[ProbedPoint],
    options: &RegisterOptions,
) -> Result<Registration<A, B>> {
    if !(options.match_tolerance.is_finite() && options.match_tolerance > 0.0) {
        return Err(InputError::new(format!(
            "the match tolerance must be finite and positive, got {}",
            options.match_tolerance
        ))
        .item("match_tolerance")
        .into());
    }
    if let Some(s) = options.sigma
        && !(s.is_finite() && s > 0.0)
    {
        return Err(InputError::new(format!(
            "the point standard deviation must be finite and positive, got {s}"
        ))
        .item("sigma")
        .into());
    }
    let measured_ids = measured.iter().filter(|p| p.id.is_some()).count();
    if measured_ids != 0 && measured_ids != measured.len() {
        let missing = measured.iter().find(|p| p.id.is_none()).map_or(0, |p| p.line);
        return Err(InputError::new("some measured points have ids and others do not")
            .item(format!("line {missing}"))
            .help("give every point an id, or none (then they are matched by their distances)")
            .into());
    }
    let by_id = measured_ids == measured.len() && !measured.is_empty() && reference.iter().all(|p| p.id.is_some());
    let (pairs, matching) = if by_id {
        (pairs_by_id(reference, measured)?, Matching::ById)
    } else {
        let r: Vec<Point3<f64>> = reference.iter().map(|p| p.position).collect();
        let m: Vec<Point3<f64>> = measured.iter().map(|p| p.position).collect();
        (
            match_by_distance(&r, &m, options.match_tolerance, reference)?,
            Matching::ByDistance,
        )
    };
    let q: Vec<Point3<f64>> = pairs.iter().map(|&(i, _)| reference[i].position).collect();
    let m: Vec<Point3<f64>> = pairs.iter().map(|&(_, j)| measured[j].position).collect();
    check_not_collinear(&centred_scatter(&m), m.len() as f64, "measured")?;
    let (t, scale) = kabsch(&q, &m)?;
    check_not_mirrored(&q, &m, &t)?;
    let residuals: Vec<Vector3<f64>> = q.iter().zip(&m).map(|(q, m)| m - t.transform_point(q)).collect();
    let ssq: f64 = residuals.iter().map(|r| r.norm_squared()).sum();
    let n = residuals.len();
    let dof = 3 * n - 6;
    let (sigma, sigma_given) = match options.sigma {
        Some(s) => (s, true),
        None => ((ssq / dof as f64).sqrt(), false),
    };
    let covariance = transform_covariance(&t, &q, sigma)?;
    Ok(Registration {
        transform: Uncertain::new(Transform::from_se3(t), covariance),
        pairs,
        rms: (ssq / n as f64).sqrt(),
        max_residual: residuals.iter().map(|r| r.norm()).fold(0.0, f64::max),
        residuals,
        scale,
        matching,
        sigma,
        sigma_given,
        dof,
    })
}

fn centred_scatter(points: &[Point3<f64>]) -> Matrix3<f64> {
    let n = points.len().max(1) as f64;
    let c = points.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / n;
    points.iter().fold(Matrix3::zeros(), |s, p| {
        let d = p.coords - c;
        s + d * d.transpose()
    })
}

/// `σ²·(JᵀJ)⁻¹` of the left tangent `(ω, v)` for `mᵢ = exp(δ)·T·qᵢ + rᵢ`.
fn transform_covariance(t: &Se3, reference: &[Point3<f64>], sigma: f64) -> Result<Matrix6<f64>> {
    let mut jtj = Matrix6::zeros();
    for q in reference {
        let x = t.transform_point(q).coords;
        let hx = so3::hat(&x);
        // J = [[x]×, −I]: JᵀJ = [[x]×ᵀ[x]×, −[x]×ᵀ; −[x]×, I].
        let mut j = nalgebra::Matrix3x6::zeros();
        j.fixed_view_mut::<3, 3>(0, 0).copy_from(&hx);
        j.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-Matrix3::identity()));
        jtj += j.transpose() * j;
    }
    let inv = jtj.try_inverse().ok_or_else(|| {
        Error::degenerate(
            "the covariance of the rigid transform",
            "the normal matrix is singular (collinear points)",
        )
    })?;
    let cov = inv * (sigma * sigma);
    Ok((cov + cov.transpose()) * 0.5)
}

/// Refuse a measured set that is the mirror image of the reference (a reflection would fit much
/// better than any rotation): a left-handed frame or swapped axes in one of the files.
fn check_not_mirrored(q: &[Point3<f64>], m: &[Point3<f64>], t: &Se3) -> Result<()> {
    let rms_rot = rms_of(q, m, |p| t.transform_point(p));
    // The best reflection: register the mirrored reference (z → −z) and compare.
    let mirrored: Vec<Point3<f64>> = q.iter().map(|p| Point3::new(p.x, p.y, -p.z)).collect();
    let Ok((tm, _)) = kabsch(&mirrored, m) else {
        return Ok(());
    };
    let rms_ref = rms_of(&mirrored, m, |p| tm.transform_point(p));
    let extent = (centred_scatter(q).trace() / q.len() as f64).sqrt();
    if rms_rot > 2.0 * rms_ref + 1e-6 * extent && rms_rot > 1e-3 * extent {
        return Err(InputError::new(format!(
            "the measured points are a mirror image of the reference points: a reflection fits with RMS {rms_ref:.4} mm, \
             the best rotation only with {rms_rot:.4} mm"
        ))
        .help("check the handedness of the frames and the order of the x, y, z columns in both files")
        .into());
    }
    Ok(())
}

fn rms_of(q: &[Point3<f64>], m: &[Point3<f64>], f: impl Fn(&Point3<f64>) -> Point3<f64>) -> f64 {
    let ssq: f64 = q.iter().zip(m).map(|(q, m)| (m - f(q)).norm_squared()).sum();
    (ssq / q.len().max(1) as f64).sqrt()
}

fn pairs_by_id(reference: &[ProbedPoint], measured: &[ProbedPoint]) -> Result<Vec<(usize, usize)>> {
    let index: HashMap<&str, usize> = reference
        .iter()
        .enumerate()
        .filter_map(|(i, p)| p.id.as_deref().map(|id| (id, i)))
        .collect();
    measured
        .iter()
        .enumerate()
        .map(|(j, p)| {
            let id = p.id.as_deref().unwrap_or_default();
            index.get(id).map(|&i| (i, j)).ok_or_else(|| {
                let mut known: Vec<&str> = index.keys().copied().collect();
                known.sort_unstable();
                let shown = if known.len() > 12 {
                    format!("{}, …", known[..12].join(", "))
                } else {
                    known.join(", ")
                };
                Error::from(
                    InputError::new(format!("the measured point `{id}` is not among the reference points"))
                        .item(format!("line {}", p.line))
                        .help(format!("the reference ids are: {shown}")),
                )
            })
        })
        .collect()
}

fn dist(a: &Point3<f64>, b: &Point3<f64>) -> f64 {
    (a - b).norm()
}

/// Pair measured points with reference points by their mutual distances (see the module
/// documentation). Returns `(reference index, measured index)` in measured order.
pub(crate) fn match_by_distance(
    reference: &[Point3<f64>],
    measured: &[Point3<f64>],
    tol: f64,
    reference_points: &[ProbedPoint],
) -> Result<Vec<(usize, usize)>> {
    check_match_counts(reference.len(), measured.len())?;
    let [a, b, c] = base_triple(measured, tol)?;
    let found = candidate_assignments(reference, measured, [a, b, c], tol);
    unique_assignment(found, reference.len(), measured.len(), tol, reference_points)
}

/// What the distance-matching errors are about.
const MATCH_WHAT: &str = "the correspondence of measured and reference points";

/// Refuses fewer than 3 measured points, and more measured (`m`) than reference (`n`) points.
fn check_match_counts(n: usize, m: usize) -> Result<()> {
    let what = MATCH_WHAT;
    if m < 3 {
        return Err(Error::degenerate(
            what,
            format!("{m} measured points; at least 3 that are not collinear are needed"),
        ));
    }
    if m > n {
        return Err(Error::degenerate(
            what,
            format!(
                "{m} measured points but only {n} reference points: every measured point must be a reference point"
            ),
        ));
    }
    Ok(())
}

/// A well-spread base triple of measured point indices `[a, b, c]`: `a` farthest from the
/// centroid, `b` farthest from `a`, `c` farthest from the line `ab` (the first index on ties
/// broken as `max_by` does). Refuses, when `|ab|` or `c`'s distance from the line is within
/// `tol`, a tolerance of at least 10 % of `|ab|` (input error on `match_tolerance`), else
/// (nearly) collinear points.
fn base_triple(measured: &[Point3<f64>], tol: f64) -> Result<[usize; 3]> {
    let m = measured.len();
    let mc = Point3::from(measured.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / m as f64);
    let far = |from: &Point3<f64>| {
        (0..m)
            .max_by(|&i, &j| dist(&measured[i], from).total_cmp(&dist(&measured[j], from)))
            .unwrap_or(0)
    };
    let a = far(&mc);
    let b = far(&measured[a]);
    let ab = measured[b] - measured[a];
    let off_line = |i: usize| (measured[i] - measured[a]).cross(&ab).norm() / ab.norm().max(f64::MIN_POSITIVE);
    let c = (0..m).max_by(|&i, &j| off_line(i).total_cmp(&off_line(j))).unwrap_or(0);
    if (ab.norm() <= tol || off_line(c) <= tol) && tol >= 0.1 * ab.norm() {
        return Err(InputError::new(format!(
            "the match tolerance {tol} mm is not small against the measured points' extent ({:.3} mm): distances \
             within it cannot tell the points apart",
            ab.norm()
        ))
        .item("match_tolerance")
        .help("give a tolerance of a few times the points' noise (the default is 0.5 mm)")
        .into());
    }
    if ab.norm() <= tol || off_line(c) <= tol {
        return Err(Error::degenerate(
            MATCH_WHAT,
            format!(
                "the measured points are (nearly) collinear: {:.3} mm at most off their common line",
                off_line(c)
            ),
        ));
    }
    Ok([a, b, c])
}

/// Every distinct full assignment (reference index per measured point) with its RMS, in the
/// order found: for each ordered reference triple whose three distances match the base
/// triple's within `tol`, the Kabsch fit of the triple extended by [`extend`]; hypotheses whose
/// fit or extension fails are skipped.
fn candidate_assignments(
    reference: &[Point3<f64>],
    measured: &[Point3<f64>],
    [a, b, c]: [usize; 3],
    tol: f64,
) -> Vec<(Vec<usize>, f64)> {
    let n = reference.len();
    let (dab, dac, dbc) = (
        dist(&measured[a], &measured[b]),
        dist(&measured[a], &measured[c]),
        dist(&measured[b], &measured[c]),
    );
    let base = [measured[a], measured[b], measured[c]];
    let mut found: Vec<(Vec<usize>, f64)> = Vec::new();
    for i in 0..n {
        for j in 0..n {
            if j == i || (dist(&reference[i], &reference[j]) - dab).abs() > tol {
                continue;
            }
            for k in 0..n {
                if k == i
                    || k == j
                    || (dist(&reference[i], &reference[k]) - dac).abs() > tol
                    || (dist(&reference[j], &reference[k]) - dbc).abs() > tol
                {
                    continue;
                }
                let Ok((t, _)) = kabsch(&[reference[i], reference[j], reference[k]], &base) else {
                    continue;
                };
                let Some((assignment, rms)) = extend(reference, measured, &t, tol) else {
                    continue;
                };
                if !found.iter().any(|(f, _)| *f == assignment) {
                    found.push((assignment, rms));
                }
            }
        }
    }
    found
}

/// The only assignment as `(reference index, measured index)` pairs in measured order, after a
/// stable sort by RMS. Refuses none (no assignment within `tol`) and several (the reference is
/// too symmetric; the message names the best two and the first measured point where they
/// differ, by reference id or 1-based number).
fn unique_assignment(
    mut found: Vec<(Vec<usize>, f64)>,
    n: usize,
    m: usize,
    tol: f64,
    reference_points: &[ProbedPoint],
) -> Result<Vec<(usize, usize)>> {
    let what = MATCH_WHAT;
    found.sort_by(|x, y| x.1.total_cmp(&y.1));
    match found.len() {
        0 => Err(Error::degenerate(
            what,
            format!(
                "no assignment of the {m} measured points to the {n} reference points keeps every distance within \
                 {tol} mm; check that both files hold the same body in the same unit, or give the points ids"
            ),
        )),
        1 => Ok(found
            .swap_remove(0)
            .0
            .into_iter()
            .enumerate()
            .map(|(j, i)| (i, j))
            .collect()),
        count => {
            let (best, next) = (&found[0], &found[1]);
            let differ = (0..m).find(|&j| best.0[j] != next.0[j]).unwrap_or(0);
            let name = |i: usize| match reference_points.get(i).and_then(|p| p.id.as_deref()) {
                Some(id) => format!("`{id}`"),
                None => format!("reference point {}", i + 1),
            };
            Err(Error::degenerate(
                what,
                format!(
                    "the reference points are too symmetric for matching by distances: {count} different assignments \
                     fit within {tol} mm (RMS {:.4} mm and {:.4} mm for the best two; measured point {} is {} in one \
                     and {} in the other); give the measured points ids, or lower the match tolerance if the \
                     second is clearly worse than the measurement accuracy",
                    best.1,
                    next.1,
                    differ + 1,
                    name(best.0[differ]),
                    name(next.0[differ]),
                ),
            ))
        }
    }
}

/// Extend a base-triple hypothesis to every measured point by nearest neighbours, refine, and
/// accept it if every residual is within `tol`: `(reference index per measured point, RMS)`.
fn extend(reference: &[Point3<f64>], measured: &[Point3<f64>], t: &Se3, tol: f64) -> Option<(Vec<usize>, f64)> {
    let moved: Vec<Point3<f64>> = reference.iter().map(|q| t.transform_point(q)).collect();
    let mut assignment = Vec::with_capacity(measured.len());
    for p in measured {
        let (best, d) = moved
            .iter()
            .enumerate()
            .map(|(i, q)| (i, dist(p, q)))
            .min_by(|x, y| x.1.total_cmp(&y.1))?;
        if d > 3.0 * tol || assignment.contains(&best) {
            return None;
        }
        assignment.push(best);
    }
    let q: Vec<Point3<f64>> = assignment.iter().map(|&i| reference[i]).collect();
    let (t, _) = kabsch(&q, measured).ok()?;
    let mut ssq = 0.0;
    for (q, p) in q.iter().zip(measured) {
        let d = dist(p, &t.transform_point(q));
        if d > tol {
            return None;
        }
        ssq += d * d;
    }
    Some((assignment, (ssq / measured.len() as f64).sqrt()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Flange, Tracker};
    use crate::measure::fit::testing::*;
    use crate::uncertainty::left_error;

    fn points(positions: &[Point3<f64>], ids: bool) -> Vec<ProbedPoint> {
        positions
            .iter()
            .enumerate()
            .map(|(i, p)| ProbedPoint {
                position: *p,
                id: ids.then(|| format!("m{i}")),
                label: None,
                line: i + 1,
            })
            .collect()
    }

    fn random_pose(r: &mut rand_chacha::ChaCha8Rng) -> Se3 {
        Se3::from_rotvec_translation(
            &(unit(r) * uniform(r, 0.0, 3.0)),
            &Vector3::new(
                uniform(r, -800.0, 800.0),
                uniform(r, -800.0, 800.0),
                uniform(r, 1500.0, 3000.0),
            ),
        )
    }

    /// An asymmetric marker cluster on a flange (mm).
    fn cluster() -> Vec<Point3<f64>> {
        vec![
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(80.0, 5.0, 3.0),
            Point3::new(-20.0, 65.0, 10.0),
            Point3::new(35.0, -40.0, 25.0),
            Point3::new(50.0, 50.0, -8.0),
        ]
    }

    #[test]
    fn exact_data_is_recovered_exactly_by_id_and_by_distance() {
        let mut r = rng(21);
        for _ in 0..20 {
            let truth = random_pose(&mut r);
            let reference = cluster();
            let measured: Vec<Point3<f64>> = reference.iter().rev().map(|q| truth.transform_point(q)).collect();
            // By id: measured in reverse order with matching ids.
            let mut m = points(&measured, true);
            for (k, p) in m.iter_mut().enumerate() {
                p.id = Some(format!("m{}", reference.len() - 1 - k));
            }
            let reg: Registration<Tracker, Flange> =
                register(&points(&reference, true), &m, &RegisterOptions::default()).unwrap();
            assert_eq!(reg.matching, Matching::ById);
            assert!(left_error(reg.transform.transform.se3(), &truth).norm() < 1e-9);
            assert!(reg.rms < 1e-9 && (reg.scale - 1.0).abs() < 1e-12);
            // By distance: no ids in the measured file.
            let reg: Registration<Tracker, Flange> = register(
                &points(&reference, true),
                &points(&measured, false),
                &RegisterOptions::default(),
            )
            .unwrap();
            assert_eq!(reg.matching, Matching::ByDistance);
            assert!(left_error(reg.transform.transform.se3(), &truth).norm() < 1e-9);
            assert_eq!(reg.pairs[0], (4, 0));
        }
    }

    #[test]
    fn covariance_is_consistent_over_many_trials() {
        // Normalized squared error of the 6-dof pose: mean 6 (χ²₆).
        let mut r = rng(5);
        let (mut chi2, trials) = (0.0, 1000);
        let reference = cluster();
        for _ in 0..trials {
            let truth = random_pose(&mut r);
            let measured: Vec<Point3<f64>> = reference
                .iter()
                .map(|q| truth.transform_point(q) + noise(&mut r, 0.05))
                .collect();
            let reg: Registration<Tracker, Flange> = register(
                &points(&reference, true),
                &points(&measured, true),
                &RegisterOptions {
                    sigma: Some(0.05),
                    ..Default::default()
                },
            )
            .unwrap();
            let e = left_error(&truth, reg.transform.transform.se3());
            let info = reg.transform.covariance.try_inverse().unwrap();
            chi2 += e.dot(&(info * e));
        }
        let mean = chi2 / trials as f64;
        eprintln!("{}: mean χ² = {mean:.3}", module_path!());
        assert!((mean - 6.0).abs() < 0.6, "mean χ² = {mean}");
    }

    #[test]
    fn umeyama_scale_reveals_a_unit_mistake() {
        let reference = cluster();
        let measured: Vec<Point3<f64>> = reference.iter().map(|q| Point3::from(q.coords / 1000.0)).collect();
        let (_, s) = kabsch(&reference, &measured).unwrap();
        assert!((s - 1e-3).abs() < 1e-15);
    }

    #[test]
    fn symmetric_reference_is_reported_as_ambiguous() {
        // A square: four rotations fit the distances equally.
        let square = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(100.0, 0.0, 0.0),
            Point3::new(100.0, 100.0, 0.0),
            Point3::new(0.0, 100.0, 0.0),
        ];
        let truth = Se3::from_rotvec_translation(&Vector3::new(0.1, 0.2, 0.3), &Vector3::new(10.0, 20.0, 30.0));
        let measured: Vec<Point3<f64>> = square.iter().map(|q| truth.transform_point(q)).collect();
        let e = register::<Tracker, Flange>(
            &points(&square, true),
            &points(&measured, false),
            &RegisterOptions::default(),
        )
        .unwrap_err();
        assert_eq!(e.exit_code(), 1);
        assert!(e.to_string().contains("too symmetric"), "{e}");
        // With ids it is unambiguous.
        assert!(
            register::<Tracker, Flange>(
                &points(&square, true),
                &points(&measured, true),
                &RegisterOptions::default()
            )
            .is_ok()
        );
    }

    #[test]
    fn degenerate_and_bad_inputs_are_refused() {
        let line: Vec<Point3<f64>> = (0..4).map(|i| Point3::new(i as f64 * 10.0, 0.0, 0.0)).collect();
        let e = register::<Tracker, Flange>(&points(&line, true), &points(&line, true), &RegisterOptions::default())
            .unwrap_err();
        assert!(e.to_string().contains("collinear"), "{e}");
        let c = cluster();
        let e = register::<Tracker, Flange>(
            &points(&c[..2], true),
            &points(&c[..2], true),
            &RegisterOptions::default(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("at least 3"), "{e}");
        let mut m = points(&c, true);
        m[2].id = Some("nope".into());
        let e = register::<Tracker, Flange>(&points(&c, true), &m, &RegisterOptions::default()).unwrap_err();
        assert!(e.to_string().contains("`nope` is not among"), "{e}");
        assert_eq!(e.exit_code(), 2);
        // A mirror image.
        let mirrored: Vec<Point3<f64>> = c.iter().map(|p| Point3::new(-p.x, p.y, p.z)).collect();
        let e = register::<Tracker, Flange>(&points(&c, true), &points(&mirrored, true), &RegisterOptions::default())
            .unwrap_err();
        assert!(e.to_string().contains("mirror image"), "{e}");
        // A tolerance as large as the points themselves is the option's fault, not collinearity.
        let huge = RegisterOptions {
            match_tolerance: 1e9,
            ..RegisterOptions::default()
        };
        let e = register::<Tracker, Flange>(&points(&c, true), &points(&c, false), &huge).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(
            e.to_string().contains("match tolerance") && !e.to_string().contains("collinear"),
            "{e}"
        );
    }

    #[test]
    fn fewer_measured_than_reference_points_match_by_distance() {
        let mut r = rng(8);
        let truth = random_pose(&mut r);
        let reference = cluster();
        let measured: Vec<Point3<f64>> = [3usize, 0, 4]
            .iter()
            .map(|&i| truth.transform_point(&reference[i]) + noise(&mut r, 0.02))
            .collect();
        let reg: Registration<Tracker, Flange> = register(
            &points(&reference, true),
            &points(&measured, false),
            &RegisterOptions::default(),
        )
        .unwrap();
        assert_eq!(reg.pairs, vec![(3, 0), (0, 1), (4, 2)]);
    }
}
