//! AX=XB: the hand-eye transform from relative motions (paper section IV.D, eq. 15).
//!
//! For every motion between two stations (every pair of stations up to 200 stations, a bounded
//! set beyond; see [`PoseSet::motions`](crate::motion::PoseSet::motions)) `A·X = X·B`, which
//! splits into
//!
//! ```text
//! R_A·R_X = R_X·R_B                      (rotation)
//! (R_A − I)·t_X = R_X·t_B − t_A          (translation, once R_X is known)
//! ```
//!
//! The closed forms, each with its source:
//!
//! | method | rotation | translation |
//! |---|---|---|
//! | `tsai` | Tsai & Lenz, *IEEE T-RA* 5(3), 1989: `[P_A + P_B]×·c = P_B − P_A` with `P = 2 sin(θ/2)·u` and `c = tan(θ_X/2)·u_X` (linear least squares) | linear least squares |
//! | `park` | Park & Martin, *IEEE T-RA* 10(5), 1994: `R_X = argmax Σ α·R β` with `α = log R_A`, `β = log R_B` (orthogonal Procrustes by SVD, det = +1 enforced) | linear least squares |
//! | `horaud` | Horaud & Dornaika, *IJRR* 14(3), 1995: unit quaternion minimizing `Σ |q_A⊗q_X − q_X⊗q_B|²` (smallest eigenvector of a 4×4 matrix) | linear least squares |
//! | `andreff` | Andreff, Horaud & Espiau, *3DIM* 1999: `vec(R_X)` spans the null space of `I₉ − R_B⊗R_A` (Kronecker form), scaled to det = 1 and projected onto SO(3) | linear least squares with the projected rotation |
//! | `daniilidis` | Daniilidis, *IJRR* 18(3), 1999: rotation and translation together from the dual-quaternion screw equations (null space of a 6N×8 matrix, two quadratic constraints); lengths are scaled so that rotation and translation rows carry equal noise | (joint) |
//!
//! **Park–Martin with all pairs, not consecutive motions.** Park & Martin (and many tools) form the
//! motions `A_k` between consecutive stations `k, k+1`. Here every method, Park included, uses
//! every pair `i < j` ([`PoseSet::motions`](crate::motion::PoseSet::motions)): n(n−1)/2 motions instead of n − 1, so the result
//! does not depend on the order of the stations in the file (up to 200 stations; beyond, the
//! motions are the strides `(i, i + s)` of a longer log, which do depend on its order), and pairs of stations far apart in
//! the list (often the largest rotations) take part. The motions are not independent (only n − 1
//! are; a station's noise enters n − 1 of them), so all pairs is no maximum-likelihood estimate
//! either; it is the convention of OpenCV's `calibrateHandEye` and ViSP, which makes results
//! comparable. Use `nonlinear` for an estimate that counts each station once. Our motions are
//! `A = Â_i⁻¹·Â_j`, `B = C_i·C_j⁻¹`; OpenCV and ViSP write the inverses (`A = F_j⁻¹·F_i`). The
//! rotation is the same either way; the translation least squares is not invariant under that
//! inversion with noisy data (it weighs the rotation's inconsistency `R_A·R_X − R_X·R_B` by
//! different lever arms): on ViSP's Franka data with OpenCV's board poses Park gives the same
//! rotation as OpenCV's Park (0.014° from the published value) and a translation 0.35 mm from
//! OpenCV's, inside the data's uncertainty (σ ≈ 1.3–2.5 mm).
//!
//! **Failure modes handled** (those behind OpenCV #17986 and #24871, fixed there by PR #24897):
//! motions that rotate less than [`AxxbOptions::min_rotation_deg`](crate::motion::AxxbOptions::min_rotation_deg) are left out of the rotation
//! estimate (their axes are noise); the quaternions of A and B are given the same sign (w ≥ 0),
//! and motions whose rotation is within 6° of 180° (where w ≈ 0 and noise can flip that sign)
//! get their sign from a first estimate made without them; every linear system is checked for
//! rank before it is solved, and a result that is not finite is an error, never a number. Before
//! any of this, [`check_motions`](crate::motion::check_motions) refuses data that does not determine X.
//!
//! `nonlinear` (see [`crate::motion::nonlinear`]) refines the best closed form; the methods are
//! dispatched by name in [`crate::motion::dispatch`].

use nalgebra::{Matrix3, Matrix4, Rotation3, SMatrix, SVector, Vector3, Vector4};

use crate::error::{Error, InputError};
use crate::geometry::{Se3, so3};
use crate::motion::linalg::{
    dual_quat_of, nearest_rotation, quat_left, quat_of, quat_right, rotation_of_quat, solve_spd, sorted_symmetric_eigen,
};
use crate::motion::method::AxxbMethod;
use crate::motion::pairs::Motion;
use crate::stats::median;

/// One closed-form method on a list of motions. `what` names X in errors.
pub fn closed_form(method: AxxbMethod, motions: &[Motion], min_rotation_deg: f64, what: &str) -> Result<Se3, Error> {
    let min_rot = min_rotation_deg.to_radians();
    let rotating: Vec<Motion> = motions
        .iter()
        .copied()
        .filter(|m| m.angle_a() > min_rot && m.angle_b() > min_rot)
        .collect();
    if rotating.len() < 2 {
        return Err(Error::degenerate(
            what,
            format!("fewer than 2 motions rotate more than {min_rotation_deg}°: the rotation of X is not determined"),
        ));
    }
    let x = match method {
        AxxbMethod::Tsai => with_translation(rotation_tsai(&rotating, what)?, motions, what)?,
        AxxbMethod::Park => with_translation(rotation_park(&rotating, what)?, motions, what)?,
        AxxbMethod::Horaud => with_translation(rotation_horaud(&rotating, what)?, motions, what)?,
        AxxbMethod::Andreff => with_translation(rotation_andreff(&rotating, what)?, motions, what)?,
        AxxbMethod::Daniilidis => daniilidis(&rotating, what)?,
        AxxbMethod::Nonlinear => {
            return Err(Error::from(InputError::new(
                "`nonlinear` is not a closed form; use solve_axxb",
            )));
        }
    };
    finite(x, what)
}

fn finite(x: Se3, what: &str) -> Result<Se3, Error> {
    if x.to_matrix().iter().all(|v| v.is_finite()) {
        Ok(x)
    } else {
        Err(Error::degenerate(
            what,
            "the solution is not finite (ill-conditioned motions)",
        ))
    }
}

fn rank_error(what: &str, part: &str) -> Error {
    Error::degenerate(
        what,
        format!("{part}: the linear system is rank-deficient (the rotation axes of the motions are (nearly) parallel)"),
    )
}

/// `(R_A − I)·t = R·t_B − t_A` in the least-squares sense.
pub fn translation_least_squares(r: &Rotation3<f64>, motions: &[Motion], what: &str) -> Result<Vector3<f64>, Error> {
    let mut n = Matrix3::zeros();
    let mut b = Vector3::zeros();
    for m in motions {
        let c = m.a.rotation.matrix() - Matrix3::identity();
        let rhs = r * m.b.translation - m.a.translation;
        n += c.transpose() * c;
        b += c.transpose() * rhs;
    }
    solve_spd(&n, &b, 1e-12).ok_or_else(|| rank_error(what, "translation"))
}

fn with_translation(r: Rotation3<f64>, motions: &[Motion], what: &str) -> Result<Se3, Error> {
    let t = translation_least_squares(&r, motions, what)?;
    Ok(Se3::new(r, t))
}

/// Tsai & Lenz: modified Rodrigues vectors `P = 2 sin(θ/2)·u`; `[P_A + P_B]×·c = P_B − P_A` with the
/// Cayley vector `c = tan(θ_X/2)·u_X`. Cannot represent θ_X = 180° (a limitation of the method).
fn rotation_tsai(motions: &[Motion], what: &str) -> Result<Rotation3<f64>, Error> {
    let modified = |r: &Rotation3<f64>| {
        let w = so3::log(r);
        let a = w.norm();
        if a < 1e-12 {
            Vector3::zeros()
        } else {
            w * (2.0 * (0.5 * a).sin() / a)
        }
    };
    let mut n = Matrix3::zeros();
    let mut b = Vector3::zeros();
    for m in motions {
        let (pa, pb) = (modified(&m.a.rotation), modified(&m.b.rotation));
        let s = so3::hat(&(pa + pb));
        n += s.transpose() * s;
        b += s.transpose() * (pb - pa);
    }
    let c = solve_spd(&n, &b, 1e-12).ok_or_else(|| {
        Error::degenerate(
            what,
            "Tsai–Lenz: the rotation system is rank-deficient (parallel rotation axes, or a hand-eye rotation of 180°, \
             which this method cannot represent; use park)",
        )
    })?;
    let s = c.norm();
    let factor = if s < 1e-12 { 2.0 } else { 2.0 * s.atan() / s };
    Ok(so3::exp(&(c * factor)))
}

/// Park & Martin: `R_X = argmax Σ α·(R β)`, the orthogonal Procrustes solution of `H = Σ α βᵀ`.
fn rotation_park(motions: &[Motion], what: &str) -> Result<Rotation3<f64>, Error> {
    let mut h = Matrix3::zeros();
    for m in motions {
        h += so3::log(&m.a.rotation) * so3::log(&m.b.rotation).transpose();
    }
    let sv = h.singular_values();
    let mut s: Vec<f64> = sv.iter().copied().collect();
    s.sort_by(|a, b| b.total_cmp(a));
    if s[0].is_nan() || s[0] <= 0.0 || s[1] <= 1e-12 * s[0] {
        return Err(rank_error(what, "Park–Martin rotation"));
    }
    nearest_rotation(&h).ok_or_else(|| rank_error(what, "Park–Martin rotation"))
}

/// Quaternions of A and B of every motion with a consistent sign: w ≥ 0 for both, and for
/// motions near 180° (|w| < sin 3°) the sign of q_B that best fits `first` (a first estimate of
/// X, if any).
fn signed_quaternions(motions: &[Motion], first: Option<&Rotation3<f64>>) -> Vec<(Vector4<f64>, Vector4<f64>, bool)> {
    let near = 3f64.to_radians().sin();
    motions
        .iter()
        .map(|m| {
            let qa = quat_of(&m.a.rotation);
            let mut qb = quat_of(&m.b.rotation);
            let ambiguous = qa[0].abs() < near || qb[0].abs() < near;
            if ambiguous && let Some(x) = first {
                let qx = quat_of(x);
                let lhs = quat_left(&qa) * qx;
                if (lhs - quat_left(&qx) * qb).norm() > (lhs + quat_left(&qx) * qb).norm() {
                    qb = -qb;
                }
            }
            (qa, qb, ambiguous)
        })
        .collect()
}

/// Horaud & Dornaika: the unit quaternion minimizing `Σ |(L(q_A) − R(q_B))·q_X|²`.
fn rotation_horaud(motions: &[Motion], what: &str) -> Result<Rotation3<f64>, Error> {
    let solve = |signed: &[(Vector4<f64>, Vector4<f64>, bool)], skip_ambiguous: bool| {
        let mut n = Matrix4::zeros();
        let mut used = 0;
        for (qa, qb, ambiguous) in signed {
            if skip_ambiguous && *ambiguous {
                continue;
            }
            let m = quat_left(qa) - quat_right(qb);
            n += m.transpose() * m;
            used += 1;
        }
        let (values, vectors) = sorted_symmetric_eigen(&n);
        if used < 2 || values[1] <= 1e-12 * values[3].max(1e-300) {
            return None;
        }
        rotation_of_quat(&vectors.column(0).into_owned())
    };
    let first_pass = signed_quaternions(motions, None);
    let any_ambiguous = first_pass.iter().any(|s| s.2);
    let first = solve(&first_pass, true).or_else(|| solve(&first_pass, false));
    let first = first.ok_or_else(|| rank_error(what, "Horaud–Dornaika rotation"))?;
    if !any_ambiguous {
        return Ok(first);
    }
    solve(&signed_quaternions(motions, Some(&first)), false).ok_or_else(|| rank_error(what, "Horaud–Dornaika rotation"))
}

/// Andreff: `(I₉ − R_B ⊗ R_A)·vec(R_X) = 0` (column-major vec), the null vector scaled to det = +1
/// and projected onto SO(3).
fn rotation_andreff(motions: &[Motion], what: &str) -> Result<Rotation3<f64>, Error> {
    let mut n = SMatrix::<f64, 9, 9>::zeros();
    for m in motions {
        let k: SMatrix<f64, 9, 9> = m.b.rotation.matrix().kronecker(m.a.rotation.matrix());
        let c = SMatrix::<f64, 9, 9>::identity() - k;
        n += c.transpose() * c;
    }
    let (values, vectors) = sorted_symmetric_eigen(&n);
    if values[1] <= 1e-12 * values[8].max(1e-300) {
        return Err(rank_error(what, "Andreff rotation"));
    }
    let v: SVector<f64, 9> = vectors.column(0).into_owned();
    let mut r = Matrix3::from_column_slice(v.as_slice());
    let det = r.determinant();
    if det.is_nan() || det.abs() <= 1e-12 {
        return Err(rank_error(what, "Andreff rotation"));
    }
    r *= det.signum() / det.abs().cbrt();
    nearest_rotation(&r).ok_or_else(|| rank_error(what, "Andreff rotation"))
}

/// Daniilidis: per motion the 6×8 block
/// `[a − b, [a + b]×, 0, 0; a′ − b′, [a′ + b′]×, a − b, [a + b]×]` acting on `(q, q′)`, with
/// `a, a′` (`b, b′`) the vector parts of the real and dual quaternions of A (B). The solution is
/// `λ₁v₇ + λ₂v₈` of the two smallest right singular vectors with `|q| = 1` and `q·q′ = 0` (of the
/// two roots, the one whose real part is largest for `λ₁² + λ₂² = 1`: the other is `(0, q)`).
fn daniilidis(motions: &[Motion], what: &str) -> Result<Se3, Error> {
    // Lengths in units of L, chosen so that the real rows (noise ~ σ_rotation) and the dual rows
    // (noise ~ σ_translation / L) weigh alike: L = σ_t/σ_r, estimated from the disagreement of
    // the screw invariants (angle, rad, and pitch, mm) of the motions, within 0.1–100 typical
    // motion lengths; the typical length itself where the data are noise-free.
    let lengths: Vec<f64> = motions
        .iter()
        .flat_map(|m| [m.a.translation.norm(), m.b.translation.norm()])
        .collect();
    let typical = median(&lengths).max(1e-9);
    let angle_noise = median(
        &motions
            .iter()
            .map(|m| (m.angle_a() - m.angle_b()).abs())
            .collect::<Vec<_>>(),
    );
    let pitch_noise = median(
        &motions
            .iter()
            .filter_map(|m| {
                let (ua, ub) = (so3::log(&m.a.rotation), so3::log(&m.b.rotation));
                (ua.norm() > 1e-9 && ub.norm() > 1e-9).then(|| {
                    (ua.normalize().dot(&m.a.translation).abs() - ub.normalize().dot(&m.b.translation).abs()).abs()
                })
            })
            .collect::<Vec<_>>(),
    );
    let scale = if angle_noise > 1e-9 && pitch_noise > 1e-9 * typical {
        (pitch_noise / angle_noise).clamp(0.1 * typical, 100.0 * typical)
    } else {
        typical
    };
    let scaled: Vec<Motion> = motions
        .iter()
        .map(|m| m.with_translations_scaled(1.0 / scale))
        .collect();
    let solve = |first: Option<&Rotation3<f64>>, skip_ambiguous: bool| -> Option<Se3> {
        let signed = signed_quaternions(&scaled, first);
        let mut n = SMatrix::<f64, 8, 8>::zeros();
        let mut used = 0;
        for (m, (qa, qb, ambiguous)) in scaled.iter().zip(&signed) {
            if skip_ambiguous && *ambiguous {
                continue;
            }
            let (_, da) = dual_quat_of(&m.a);
            let (_, db0) = dual_quat_of(&m.b);
            // The dual part must carry the same sign as the real part chosen for B.
            let db = if qb.dot(&quat_of(&m.b.rotation)) < 0.0 {
                -db0
            } else {
                db0
            };
            let (a, b) = (qa.fixed_rows::<3>(1).into_owned(), qb.fixed_rows::<3>(1).into_owned());
            let (a1, b1) = (da.fixed_rows::<3>(1).into_owned(), db.fixed_rows::<3>(1).into_owned());
            let mut s = SMatrix::<f64, 6, 8>::zeros();
            s.fixed_view_mut::<3, 1>(0, 0).copy_from(&(a - b));
            s.fixed_view_mut::<3, 3>(0, 1).copy_from(&so3::hat(&(a + b)));
            s.fixed_view_mut::<3, 1>(3, 0).copy_from(&(a1 - b1));
            s.fixed_view_mut::<3, 3>(3, 1).copy_from(&so3::hat(&(a1 + b1)));
            s.fixed_view_mut::<3, 1>(3, 4).copy_from(&(a - b));
            s.fixed_view_mut::<3, 3>(3, 5).copy_from(&so3::hat(&(a + b)));
            n += s.transpose() * s;
            used += 1;
        }
        if used < 2 {
            return None;
        }
        let (values, vectors) = sorted_symmetric_eigen(&n);
        if values[2] <= 1e-12 * values[7].max(1e-300) {
            return None;
        }
        let (v7, v8) = (vectors.column(0).into_owned(), vectors.column(1).into_owned());
        let (u1, w1) = (v7.fixed_rows::<4>(0).into_owned(), v7.fixed_rows::<4>(4).into_owned());
        let (u2, w2) = (v8.fixed_rows::<4>(0).into_owned(), v8.fixed_rows::<4>(4).into_owned());
        // (λ₁u₁ + λ₂u₂)·(λ₁w₁ + λ₂w₂) = 0: a homogeneous quadratic in (λ₁, λ₂).
        let (qa_, qb_, qc_) = (u1.dot(&w1), u1.dot(&w2) + u2.dot(&w1), u2.dot(&w2));
        // The null space is spanned by the solution (q, q′) and (0, q) (zero real part), so of the
        // two roots keep the one with the larger real part for (λ₁, λ₂) on the unit circle.
        let norm2 = |l1: f64, l2: f64| (u1 * l1 + u2 * l2).norm_squared() / (l1 * l1 + l2 * l2).max(1e-300);
        let candidates: Vec<(f64, f64)> = homogeneous_quadratic_roots(qa_, qb_, qc_);
        let (l1, l2) = candidates
            .into_iter()
            .max_by(|a, b| norm2(a.0, a.1).total_cmp(&norm2(b.0, b.1)))?;
        let k = (u1 * l1 + u2 * l2).norm();
        if k.is_nan() || k <= 1e-12 {
            return None;
        }
        let (l1, l2) = (l1 / k, l2 / k);
        let q = u1 * l1 + u2 * l2;
        let qd = w1 * l1 + w2 * l2;
        let r = rotation_of_quat(&q)?;
        let qn = q / q.norm();
        // t = 2·q′⊗q*
        let conj = Vector4::new(qn[0], -qn[1], -qn[2], -qn[3]);
        let tq = quat_left(&(qd / q.norm())) * conj * 2.0;
        Some(Se3::new(r, Vector3::new(tq[1], tq[2], tq[3]) * scale))
    };
    let signed = signed_quaternions(&scaled, None);
    let any_ambiguous = signed.iter().any(|s| s.2);
    let first = solve(None, true)
        .or_else(|| solve(None, false))
        .ok_or_else(|| rank_error(what, "Daniilidis"))?;
    if !any_ambiguous {
        return Ok(first);
    }
    solve(Some(&first.rotation), false).ok_or_else(|| rank_error(what, "Daniilidis"))
}

/// Real solutions `(λ₁, λ₂)` (up to scale) of `a·λ₁² + b·λ₁λ₂ + c·λ₂² = 0`; a negative
/// discriminant (noise) is taken as zero.
fn homogeneous_quadratic_roots(a: f64, b: f64, c: f64) -> Vec<(f64, f64)> {
    let disc = (b * b - 4.0 * a * c).max(0.0).sqrt();
    if a.abs() >= c.abs() {
        if a == 0.0 {
            return vec![(1.0, 0.0), (0.0, 1.0)];
        }
        // s = λ₁/λ₂, stable form of the two roots.
        let qq = -0.5 * (b + b.signum() * disc);
        let mut out = vec![];
        if qq != 0.0 {
            out.push((qq / a, 1.0));
            out.push((c / qq, 1.0));
        } else {
            out.push((0.0, 1.0));
        }
        out
    } else {
        // t = λ₂/λ₁ solves c·t² + b·t + a = 0.
        let qq = -0.5 * (b + b.signum() * disc);
        let mut out = vec![];
        if qq != 0.0 {
            out.push((1.0, qq / c));
            out.push((1.0, a / qq));
        } else {
            out.push((1.0, 0.0));
        }
        out
    }
}
