//! OpenCV's formulations of the closed forms (Tsai, Park, Horaud, Andreff, Daniilidis, Shah, Li),
//! for code ported from `cv2.calibrateHandEye` and `cv2.calibrateRobotWorldHandEye` that must give OpenCV's numbers (the Python package's
//! `calibrate_hand_eye`, docs/python.md). The library's own closed forms
//! ([`crate::motion::axxb`], [`crate::motion::axyb`]) differ from OpenCV 5.1 in four ways, each
//! measured on ViSP's Franka data against ViSP's published result:
//!
//! * the motions: OpenCV forms every pair `i < j` too, but writes it `A = Â_j⁻¹·Â_i`,
//!   `B = C_j·C_i⁻¹` (the inverse of ours; [`opencv_motions`]): the rotation is the same, the
//!   translation's least squares weighs the noise differently (0.06–0.4 mm here);
//! * Tsai: OpenCV keeps only the motions with `2·sin(θ/2)` in [0.3, 1.7] (θ from 17.5° to 116.4°)
//!   for A and B, in rotation and translation (OpenCV PR #24897); ours keeps every motion
//!   rotating more than 2° and resolves the quaternion sign near 180° (OpenCV 0.254° from the
//!   published rotation, ours 0.059°);
//! * Andreff and Li: OpenCV takes the translation from the joint linear system whose rotation
//!   part is then projected onto SO(3) (reproduced here: `andreff_joint`, `li_joint`); ours
//!   solves the translation again with the projected rotation (OpenCV's Andreff 8.0 mm from the
//!   published translation, ours 0.3 mm; Li 43 mm against 0.2 mm);
//! * Shah: OpenCV solves the translations from `A_i·X = Z·B_i` written with OpenCV's
//!   `world2cam` and `base2gripper` (2.1 mm from the published translation, ours 0.2 mm).
//!
//! OpenCV's Andreff, Daniilidis and Li mix unitless and length rows in one linear system, so
//! their answer depends on the unit the translations are given in (on ViSP's stations, metres
//! against millimetres: Andreff 0.44° / 40 mm, Daniilidis 1.05° / 0.9 mm, Li 0.20° / 21 mm apart);
//! they are built here in [`PoseSet::unit`], the unit the input was given in.
//!
//! [`hand_eye`] and [`robot_world_hand_eye`] run the library's checks first
//! ([`check_motions`]): data that cannot determine X are an [`Error::Degenerate`], where OpenCV
//! returns a number.

use nalgebra::{DMatrix, DVector, Matrix3, Rotation3, SVector, Vector3, Vector4};

use crate::error::Error;
use crate::geometry::Se3;
use crate::geometry::so3;
use crate::motion::axxb::closed_form;
use crate::motion::axyb::closed_form_axyb;
use crate::motion::checks::{CheckOptions, check_motions};
use crate::motion::dispatch::{solve_axxb_unchecked, solve_axyb_unchecked};
use crate::motion::linalg::{nearest_rotation, quat_left, rotation_of_quat};
use crate::motion::method::{AxxbMethod, AxybMethod};
use crate::motion::options::AxxbOptions;
use crate::motion::pairs::{Motion, PoseSet};

/// The range of `2·sin(θ/2)` of the motions OpenCV's Tsai keeps, for A and for B.
pub const TSAI_WINDOW: (f64, f64) = (0.3, 1.7);

/// OpenCV's motions: for every pair `i < j`, `A = Â_j⁻¹·Â_i` and `B = C_j·C_i⁻¹`.
pub fn opencv_motions(set: &PoseSet) -> Vec<Motion> {
    let n = set.pairs.len();
    let mut out = Vec::with_capacity(n * n.saturating_sub(1) / 2);
    for i in 0..n {
        for j in i + 1..n {
            out.push(Motion::new(
                i,
                j,
                set.robot_side(j).inverse() * set.robot_side(i),
                set.camera_side(j) * set.camera_side(i).inverse(),
            ));
        }
    }
    out
}

/// X by OpenCV's formulation of `method` (see the module documentation), after the checks;
/// `nonlinear` (not an OpenCV method) is the library's refinement.
pub fn hand_eye(set: &PoseSet, method: AxxbMethod, checks: &CheckOptions) -> Result<Se3, Error> {
    check_motions(set, checks)?;
    let what = set.setup.x_name();
    let motions = opencv_motions(set);
    match method {
        AxxbMethod::Nonlinear => {
            let options = AxxbOptions {
                checks: *checks,
                ..AxxbOptions::default()
            };
            Ok(solve_axxb_unchecked(set, method, &options)?.x)
        }
        AxxbMethod::Tsai => {
            let in_window = |angle: f64| {
                let p = 2.0 * (angle / 2.0).sin();
                (TSAI_WINDOW.0..=TSAI_WINDOW.1).contains(&p)
            };
            let kept: Vec<Motion> = motions
                .into_iter()
                .filter(|m| in_window(m.angle_a()) && in_window(m.angle_b()))
                .collect();
            closed_form(method, &kept, 0.0, &what)
        }
        AxxbMethod::Andreff => andreff_joint(&motions, set.unit.in_mm(), &what),
        AxxbMethod::Daniilidis => daniilidis_svd(&motions, set.unit.in_mm(), &what),
        _ => closed_form(method, &motions, 0.0, &what),
    }
}

/// `(X, Y)` by OpenCV's formulation of `method` (see the module documentation), after the
/// checks; `nonlinear` is the library's refinement.
pub fn robot_world_hand_eye(set: &PoseSet, method: AxybMethod, checks: &CheckOptions) -> Result<(Se3, Se3), Error> {
    check_motions(set, checks)?;
    let what = format!("{} and {}", set.setup.x_name(), set.setup.y_name());
    match method {
        AxybMethod::Nonlinear => {
            let s = solve_axyb_unchecked(set, method, &AxxbOptions::default())?;
            Ok((s.x, s.consistency.y))
        }
        AxybMethod::Shah => {
            let (x, y) = closed_form_axyb(method, set)?;
            let (w_t_b, c_t_g) = translations_given_rotations(set, &x.rotation.inverse(), &what)?;
            Ok(from_opencv(y.rotation.inverse(), w_t_b, x.rotation.inverse(), c_t_g))
        }
        AxybMethod::Li => li_joint(set, &what),
    }
}

/// OpenCV's Andreff: one least-squares solve of `[I₉ − R_A⊗R_B, 0; I₃⊗t_Bᵀ, I₃ − R_A]·[r; t] =
/// [0; t_A]` over every motion (`r` = the rows of `R_X`), the rotation part then projected onto
/// SO(3) ([`opencv_rotation`]); the translation is the system's, not solved again. The system
/// mixes unitless and length rows, so its solution depends on the length unit: it is built in
/// the input's unit (`unit_mm` mm), as OpenCV sees the numbers.
fn andreff_joint(motions: &[Motion], unit_mm: f64, what: &str) -> Result<Se3, Error> {
    let mut a = DMatrix::zeros(12 * motions.len(), 12);
    let mut rhs = DVector::zeros(12 * motions.len());
    for (k, m) in motions.iter().enumerate() {
        let (ra, rb) = (m.a.rotation.matrix(), m.b.rotation.matrix());
        let row = 12 * k;
        for (p, q) in (0..3).flat_map(|p| (0..3).map(move |q| (p, q))) {
            // Row 3p+q of R_A⊗R_B against unknown 3r+s: R_A[p,r]·R_B[q,s].
            for (r, s) in (0..3).flat_map(|r| (0..3).map(move |s| (r, s))) {
                let identity = if (p, q) == (r, s) { 1.0 } else { 0.0 };
                a[(row + 3 * p + q, 3 * r + s)] = identity - ra[(p, r)] * rb[(q, s)];
            }
        }
        for p in 0..3 {
            for s in 0..3 {
                a[(row + 9 + p, 3 * p + s)] = m.b.translation[s] / unit_mm;
                let identity = if p == s { 1.0 } else { 0.0 };
                a[(row + 9 + p, 9 + s)] = identity - ra[(p, s)];
            }
            rhs[row + 9 + p] = m.a.translation[p] / unit_mm;
        }
    }
    let x = least_squares(a, rhs, what)?;
    let rotation = opencv_rotation(&rows_of(&x, 0), what)?;
    Ok(Se3::new(rotation, Vector3::new(x[9], x[10], x[11]) * unit_mm))
}

/// OpenCV's Li: one least-squares solve over every station of `(C_R⊗I₃)·w − (I₃⊗G_Rᵀ)·z = 0` and
/// `(I₃⊗G_tᵀ)·z − C_R·wtb + ctg = C_t`, with `C_i` = world2cam, `G_i` = base2gripper, `w`, `z`
/// the rows of `wRb` and `cRg`; both rotations projected onto SO(3) ([`opencv_rotation`]), the
/// translations the system's (built in the input's unit, as for Andreff).
fn li_joint(set: &PoseSet, what: &str) -> Result<(Se3, Se3), Error> {
    let unit_mm = set.unit.in_mm();
    let n = set.pairs.len();
    let mut a = DMatrix::zeros(12 * n, 24);
    let mut rhs = DVector::zeros(12 * n);
    for k in 0..n {
        let c = set.camera_side(k);
        let g = set.robot_side(k).inverse();
        let (cr, gr) = (c.rotation.matrix(), g.rotation.matrix());
        let row = 12 * k;
        for (p, q) in (0..3).flat_map(|p| (0..3).map(move |q| (p, q))) {
            for (r, s) in (0..3).flat_map(|r| (0..3).map(move |s| (r, s))) {
                // (C_R⊗I₃)[3p+q, 3r+s] = C_R[p,r]·δ(q,s); (I₃⊗G_Rᵀ)[3p+q, 3r+s] = δ(p,r)·G_R[s,q].
                if q == s {
                    a[(row + 3 * p + q, 3 * r + s)] = cr[(p, r)];
                }
                if p == r {
                    a[(row + 3 * p + q, 9 + 3 * r + s)] = -gr[(s, q)];
                }
            }
        }
        for p in 0..3 {
            for s in 0..3 {
                a[(row + 9 + p, 9 + 3 * p + s)] = g.translation[s] / unit_mm;
                a[(row + 9 + p, 18 + s)] = -cr[(p, s)];
            }
            a[(row + 9 + p, 21 + p)] = 1.0;
            rhs[row + 9 + p] = c.translation[p] / unit_mm;
        }
    }
    let x = least_squares(a, rhs, what)?;
    let w_r_b = opencv_rotation(&rows_of(&x, 0), what)?;
    let c_r_g = opencv_rotation(&rows_of(&x, 9), what)?;
    let w_t_b = Vector3::new(x[18], x[19], x[20]) * unit_mm;
    let c_t_g = Vector3::new(x[21], x[22], x[23]) * unit_mm;
    Ok(from_opencv(w_r_b, w_t_b, c_r_g, c_t_g))
}

/// OpenCV's Daniilidis: the dual quaternions of the motions (OpenCV's quaternion signs,
/// [`opencv_dual_quat`]) stacked into `T` (6 rows per motion, Daniilidis eq. 31), X from the two right
/// singular vectors of its smallest singular values (eq. 34–35), without the length scaling of
/// the library's Daniilidis. Built in the input's unit (`unit_mm` mm),
/// as OpenCV sees the numbers: the answer depends on it.
fn daniilidis_svd(motions: &[Motion], unit_mm: f64, what: &str) -> Result<Se3, Error> {
    let mut t = DMatrix::zeros(6 * motions.len(), 8);
    for (k, m) in motions.iter().enumerate() {
        let (qa, da) = opencv_dual_quat(&m.a, unit_mm);
        let (qb, db) = opencv_dual_quat(&m.b, unit_mm);
        let (a, b) = (qa.fixed_rows::<3>(1).into_owned(), qb.fixed_rows::<3>(1).into_owned());
        let (a1, b1) = (da.fixed_rows::<3>(1).into_owned(), db.fixed_rows::<3>(1).into_owned());
        let row = 6 * k;
        t.fixed_view_mut::<3, 1>(row, 0).copy_from(&(a - b));
        t.fixed_view_mut::<3, 3>(row, 1).copy_from(&so3::hat(&(a + b)));
        t.fixed_view_mut::<3, 1>(row + 3, 0).copy_from(&(a1 - b1));
        t.fixed_view_mut::<3, 3>(row + 3, 1).copy_from(&so3::hat(&(a1 + b1)));
        t.fixed_view_mut::<3, 1>(row + 3, 4).copy_from(&(a - b));
        t.fixed_view_mut::<3, 3>(row + 3, 5).copy_from(&so3::hat(&(a + b)));
    }
    let v_t = t
        .svd(false, true)
        .v_t
        .ok_or_else(|| Error::degenerate(what, "the SVD of the dual-quaternion system failed"))?;
    let column = |k: usize| SVector::<f64, 8>::from_fn(|r, _| v_t[(k, r)]);
    let (w1, w2) = (column(6), column(7));
    let (u1, v1) = (w1.fixed_rows::<4>(0), w1.fixed_rows::<4>(4));
    let (u2, v2) = (w2.fixed_rows::<4>(0), w2.fixed_rows::<4>(4));
    let (a, b, c) = (u1.dot(&v1), u1.dot(&v2) + u2.dot(&v1), u2.dot(&v2));
    let q = constrained_dual_quat(&w1, &w2, a, b, c);
    let x = q.and_then(|q| {
        from_dual_quat(
            &q.fixed_rows::<4>(0).into_owned(),
            &q.fixed_rows::<4>(4).into_owned(),
            unit_mm,
        )
    });
    match x {
        Some(x) if x.to_matrix().iter().all(|v| v.is_finite()) => Ok(x),
        _ => Err(Error::degenerate(
            what,
            "the dual-quaternion system has no real solution (motions about one axis, or too noisy)",
        )),
    }
}

/// Daniilidis' constraint on `q = λ₁·w₁ + λ₂·w₂`: `a·λ₁² + b·λ₁λ₂ + c·λ₂² = 0` (the real and
/// dual parts orthogonal), its two roots taken in the stable form `(r, a)` and `(c, r)` with
/// `r = −(b + sign(b)·√(b² − 4ac))/2` (OpenCV divides by `a`, which fails where the SVD's basis
/// puts the pure-dual direction `(0, q)` in `w₁`, as on exact data), the root whose real part is
/// the larger share of `q` kept (OpenCV keeps the larger `|λ₁/λ₂·u₁ + u₂|²`: the same root where
/// the motions determine X), and `q` scaled to a unit real part. `None` without a real root.
fn constrained_dual_quat(
    w1: &SVector<f64, 8>,
    w2: &SVector<f64, 8>,
    a: f64,
    b: f64,
    c: f64,
) -> Option<SVector<f64, 8>> {
    let disc = b * b - 4.0 * a * c;
    if disc.is_nan() || disc < 0.0 {
        return None;
    }
    let r = -0.5 * (b + b.signum() * disc.sqrt());
    let real_share = |q: &SVector<f64, 8>| q.fixed_rows::<4>(0).norm_squared() / q.norm_squared();
    let q = [(r, a), (c, r)]
        .iter()
        .map(|&(l1, l2)| w1 * l1 + w2 * l2)
        .filter(|q| q.norm_squared() > 0.0)
        .max_by(|p, q| real_share(p).total_cmp(&real_share(q)))?;
    let real = q.fixed_rows::<4>(0).norm();
    (real > 0.0).then(|| q / real)
}

/// OpenCV's `homogeneous2dualQuaternion` with lengths in units of `unit_mm` mm: `q` by
/// [`opencv_quat`], negated when its real part is negative (OpenCV PR #24897), `q' = ½·(0, t)·q`.
fn opencv_dual_quat(m: &Se3, unit_mm: f64) -> (Vector4<f64>, Vector4<f64>) {
    let q = opencv_quat(m.rotation.matrix());
    let q = if q[0] < 0.0 { -q } else { q };
    let t = m.translation / unit_mm;
    (q, quat_left(&Vector4::new(0.0, t.x, t.y, t.z)) * q * 0.5)
}

/// OpenCV's `rot2quat` `(w, x, y, z)`: `w > 0` when the trace is positive, else the one of
/// `x`, `y`, `z` of the largest diagonal element is positive.
fn opencv_quat(m: &Matrix3<f64>) -> Vector4<f64> {
    let (m00, m11, m22) = (m[(0, 0)], m[(1, 1)], m[(2, 2)]);
    let trace = m00 + m11 + m22;
    let (d0, d1, d2) = (m[(2, 1)] - m[(1, 2)], m[(0, 2)] - m[(2, 0)], m[(1, 0)] - m[(0, 1)]);
    let (s01, s02, s12) = (m[(0, 1)] + m[(1, 0)], m[(0, 2)] + m[(2, 0)], m[(1, 2)] + m[(2, 1)]);
    if trace > 0.0 {
        let s = (trace + 1.0).sqrt() * 2.0;
        Vector4::new(0.25 * s, d0 / s, d1 / s, d2 / s)
    } else if m00 > m11 && m00 > m22 {
        let s = (1.0 + m00 - m11 - m22).sqrt() * 2.0;
        Vector4::new(d0 / s, 0.25 * s, s01 / s, s02 / s)
    } else if m11 > m22 {
        let s = (1.0 + m11 - m00 - m22).sqrt() * 2.0;
        Vector4::new(d1 / s, s01 / s, 0.25 * s, s12 / s)
    } else {
        let s = (1.0 + m22 - m00 - m11).sqrt() * 2.0;
        Vector4::new(d2 / s, s02 / s, s12 / s, 0.25 * s)
    }
}

/// OpenCV's `dualQuaternion2homogeneous`: the rotation of `q`, `t = 2·q'·q̄`, lengths back in
/// mm.
fn from_dual_quat(q: &Vector4<f64>, dual: &Vector4<f64>, unit_mm: f64) -> Option<Se3> {
    let rotation = rotation_of_quat(q)?;
    let conj = Vector4::new(q[0], -q[1], -q[2], -q[3]);
    let t = quat_left(dual) * conj * 2.0;
    let translation = Vector3::new(t[1], t[2], t[3]) * unit_mm;
    translation
        .iter()
        .all(|v| v.is_finite())
        .then(|| Se3::new(rotation, translation))
}

/// The 3×3 matrix whose rows are `x[start..start + 9]`.
fn rows_of(x: &DVector<f64>, start: usize) -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| x[start + 3 * r + c])
}

/// OpenCV's `normalizeRotation`: refused when `|det m|` is below `f32::EPSILON`, else the
/// rotation nearest to `sign(det m)·m`.
fn opencv_rotation(m: &Matrix3<f64>, what: &str) -> Result<Rotation3<f64>, Error> {
    let det = m.determinant();
    if det.is_nan() || det.abs() < f64::from(f32::EPSILON) {
        return Err(Error::degenerate(
            what,
            "the linear system's rotation part is singular (ill-conditioned motions)",
        ));
    }
    nearest_rotation(&(m * det.signum())).ok_or_else(|| Error::degenerate(what, "the rotation cannot be normalized"))
}

/// OpenCV's unknowns of AX=YB: `wTb = Y⁻¹` and `cTg = X⁻¹`, with `A_i = C_i` (world2cam) and
/// `B_i = Â_i⁻¹` (base2gripper): `A_i·wTb = cTg·B_i`.
fn from_opencv(w_r_b: Rotation3<f64>, w_t_b: Vector3<f64>, c_r_g: Rotation3<f64>, c_t_g: Vector3<f64>) -> (Se3, Se3) {
    (Se3::new(c_r_g, c_t_g).inverse(), Se3::new(w_r_b, w_t_b).inverse())
}

/// Minimum-norm least squares `a·x = b` (OpenCV's `DECOMP_SVD`).
fn least_squares(a: DMatrix<f64>, b: DVector<f64>, what: &str) -> Result<DVector<f64>, Error> {
    let x = a
        .svd(true, true)
        .solve(&b, 1e-12)
        .map_err(|e| Error::degenerate(what, format!("the linear system cannot be solved: {e}")))?;
    if x.iter().all(|v| v.is_finite()) {
        Ok(x)
    } else {
        Err(Error::degenerate(
            what,
            "the solution is not finite (ill-conditioned motions)",
        ))
    }
}

/// OpenCV's Shah translations given the rotation `cRg`: `−C_R·wtb + ctg = C_t − cRg·B_t`.
fn translations_given_rotations(
    set: &PoseSet,
    c_r_g: &Rotation3<f64>,
    what: &str,
) -> Result<(Vector3<f64>, Vector3<f64>), Error> {
    let n = set.pairs.len();
    let mut a = DMatrix::zeros(3 * n, 6);
    let mut rhs = DVector::zeros(3 * n);
    for k in 0..n {
        let c = set.camera_side(k);
        let g = set.robot_side(k).inverse();
        let b = c.translation - c_r_g * g.translation;
        for row in 0..3 {
            for col in 0..3 {
                a[(3 * k + row, col)] = -c.rotation.matrix()[(row, col)];
            }
            a[(3 * k + row, 3 + row)] = 1.0;
            rhs[3 * k + row] = b[row];
        }
    }
    let x = least_squares(a, rhs, what)?;
    Ok((Vector3::new(x[0], x[1], x[2]), Vector3::new(x[3], x[4], x[5])))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::LengthUnit;
    use crate::motion::pairs::{PosePair, Setup};

    fn t(w: [f64; 3], p: [f64; 3]) -> Se3 {
        Se3::from_rotvec_translation(&Vector3::from(w), &Vector3::from(p))
    }

    /// Exact eye-in-hand stations of a known X and Y.
    fn exact(x: &Se3, y: &Se3) -> PoseSet {
        let pairs = (0..8)
            .map(|k| {
                let f = k as f64;
                let robot = t(
                    [0.4 * f.sin(), 0.3 * f.cos(), 0.2 * f - 0.6],
                    [400.0 + 30.0 * f, 50.0 * f.sin(), 300.0],
                );
                PosePair::new(format!("p{k}"), robot, x.inverse() * robot.inverse() * *y)
            })
            .collect();
        PoseSet::new(Setup::EyeInHand, LengthUnit::Millimetre, pairs).unwrap()
    }

    #[test]
    fn every_method_recovers_exact_x_and_y() {
        let x = t([0.1, -0.4, 1.2], [50.0, -30.0, 80.0]);
        let y = t([2.0, 0.3, -0.2], [600.0, 100.0, -50.0]);
        let set = exact(&x, &y);
        let close = |a: &Se3, b: &Se3| (a.to_matrix() - b.to_matrix()).abs().max() < 1e-7;
        for m in AxxbMethod::ALL {
            let got = hand_eye(&set, m, &CheckOptions::default()).unwrap();
            assert!(close(&got, &x), "{m}: {got:?}");
        }
        for m in AxybMethod::ALL {
            let (gx, gy) = robot_world_hand_eye(&set, m, &CheckOptions::default()).unwrap();
            assert!(close(&gx, &x) && close(&gy, &y), "{m}");
        }
    }

    #[test]
    fn motions_are_the_inverses_of_the_librarys() {
        let set = exact(
            &t([0.1, 0.2, 0.3], [1.0, 2.0, 3.0]),
            &t([0.0, 0.0, 1.0], [500.0, 0.0, 0.0]),
        );
        let ours = set.motions();
        let theirs = opencv_motions(&set);
        assert_eq!(ours.len(), theirs.len());
        for (a, b) in ours.iter().zip(&theirs) {
            assert_eq!((a.i, a.j), (b.i, b.j));
            assert!((a.a.inverse().to_matrix() - b.a.to_matrix()).abs().max() < 1e-9);
            assert!((a.b.inverse().to_matrix() - b.b.to_matrix()).abs().max() < 1e-9);
        }
    }
}
