//! AX=YB (robot-world/hand-eye): X and the target's pose Y together, from the stations directly.
//!
//! Every station gives `Â_i·X = Y·B_i` with `Â_i` the robot side ([`PoseSet::robot_side`](crate::motion::PoseSet::robot_side)) and
//! `B_i = C_i⁻¹ = target_from_camera_i`:
//!
//! | setup | X | Y |
//! |---|---|---|
//! | eye-in-hand | `flange_from_camera` | `base_from_target` |
//! | eye-to-hand | `base_from_camera` | `flange_from_target` |
//!
//! Methods:
//! * `shah` — Shah, *J. Mechanisms Robotics* 5(3), 2013, "Solving the robot-world/hand-eye
//!   calibration problem using the Kronecker product": `K = Σ R_Bᵢ ⊗ R_Aᵢ` maps `vec(R_X)` to
//!   `n·vec(R_Y)`; the top singular vectors give both rotations (scaled to det = 1, projected onto
//!   SO(3)); then the translations by linear least squares `R_A·t_X − t_Y = R_Y·t_B − t_A`.
//! * `li` — Li, Wang & Wu, *Int. J. Phys. Sci.* 5(10), 2010, "Simultaneous robot-world and
//!   hand-eye calibration using dual-quaternions and Kronecker product" (its Kronecker form):
//!   one linear least-squares system in `vec(R_X), vec(R_Y), t_X, t_Y` (24 unknowns), lengths
//!   scaled to a typical station distance; the rotations are projected onto SO(3) and the
//!   translations re-estimated with them (OpenCV keeps the translations of the unconstrained
//!   solve, which costs it 43 mm on the ViSP data).
//! * `nonlinear` — the joint refinement of [`crate::motion::nonlinear`], from the better of the two.

use nalgebra::{DMatrix, DVector, Matrix3, SMatrix, SVector, Vector3};

use crate::error::{Error, InputError};
use crate::geometry::Se3;
use crate::motion::linalg::{nearest_rotation, solve_spd, sorted_symmetric_eigen_dyn};
use crate::motion::method::AxybMethod;
use crate::motion::pairs::PoseSet;
use crate::stats::median;

/// One closed form of AX=YB (`shah` or `li`): `(X, Y)`, both finite.
pub fn closed_form_axyb(method: AxybMethod, set: &PoseSet) -> Result<(Se3, Se3), Error> {
    let what = format!("{} and {}", set.setup.x_name(), set.setup.y_name());
    let (x, y) = match method {
        AxybMethod::Shah => shah(set, &what)?,
        AxybMethod::Li => li(set, &what)?,
        AxybMethod::Nonlinear => {
            return Err(InputError::new("`nonlinear` is not a closed form; use solve_axyb").into());
        }
    };
    for t in [&x, &y] {
        if !t.to_matrix().iter().all(|v| v.is_finite()) {
            return Err(Error::degenerate(
                &what,
                "the solution is not finite (ill-conditioned data)",
            ));
        }
    }
    Ok((x, y))
}

/// `(A_i, B_i)` of `A·X = Y·B` for every station.
fn stations(set: &PoseSet) -> Vec<(Se3, Se3)> {
    (0..set.pairs.len())
        .map(|i| (set.robot_side(i), set.camera_side(i).inverse()))
        .collect()
}

fn rank_error(what: &str, part: &str) -> Error {
    Error::degenerate(
        what,
        format!("{part}: the linear system is rank-deficient (too few poses or rotations about one axis only)"),
    )
}

/// Scale a 3×3 block to det = +1 (cube root) and project it onto SO(3).
fn to_rotation(m: &Matrix3<f64>) -> Option<nalgebra::Rotation3<f64>> {
    let det = m.determinant();
    if !det.is_finite() || det.abs() <= 1e-12 {
        return None;
    }
    nearest_rotation(&(m * (det.signum() / det.abs().cbrt())))
}

/// Translations given the rotations: `R_A·t_X − t_Y = R_Y·t_B − t_A`.
fn translations(
    st: &[(Se3, Se3)],
    ry: &nalgebra::Rotation3<f64>,
    what: &str,
) -> Result<(Vector3<f64>, Vector3<f64>), Error> {
    let mut n = SMatrix::<f64, 6, 6>::zeros();
    let mut b = SVector::<f64, 6>::zeros();
    for (a, bb) in st {
        let mut c = SMatrix::<f64, 3, 6>::zeros();
        c.fixed_view_mut::<3, 3>(0, 0).copy_from(a.rotation.matrix());
        c.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-Matrix3::identity()));
        let rhs = ry * bb.translation - a.translation;
        n += c.transpose() * c;
        b += c.transpose() * rhs;
    }
    let t = solve_spd(&n, &b, 1e-12).ok_or_else(|| rank_error(what, "translation"))?;
    Ok((t.fixed_rows::<3>(0).into_owned(), t.fixed_rows::<3>(3).into_owned()))
}

fn shah(set: &PoseSet, what: &str) -> Result<(Se3, Se3), Error> {
    let st = stations(set);
    let mut k = SMatrix::<f64, 9, 9>::zeros();
    for (a, b) in &st {
        k += b.rotation.matrix().kronecker(a.rotation.matrix());
    }
    let svd = k.svd(true, true);
    let (u, v_t) = match (svd.u, svd.v_t) {
        (Some(u), Some(v)) => (u, v),
        _ => return Err(rank_error(what, "Shah rotation")),
    };
    let mut order: Vec<usize> = (0..9).collect();
    order.sort_by(|&i, &j| svd.singular_values[j].total_cmp(&svd.singular_values[i]));
    let (s1, s2) = (svd.singular_values[order[0]], svd.singular_values[order[1]]);
    if s1.is_nan() || s1 <= 0.0 || s2 > (1.0 - 1e-9) * s1 {
        // K = n·vec(R_Y)·vec(R_X)ᵀ/3 has one dominant singular value when X and Y are determined.
        return Err(rank_error(what, "Shah rotation"));
    }
    let vx = v_t.row(order[0]).transpose();
    let uy = u.column(order[0]).into_owned();
    let mx = Matrix3::from_column_slice(vx.as_slice());
    let my = Matrix3::from_column_slice(uy.as_slice());
    // u and v share a sign ambiguity: fix it with det(R_X) > 0 and apply the same to R_Y.
    let sign = mx.determinant().signum();
    let rx = to_rotation(&(mx * sign)).ok_or_else(|| rank_error(what, "Shah rotation"))?;
    let ry = to_rotation(&(my * sign)).ok_or_else(|| rank_error(what, "Shah rotation"))?;
    let (tx, ty) = translations(&st, &ry, what)?;
    Ok((Se3::new(rx, tx), Se3::new(ry, ty)))
}

fn li(set: &PoseSet, what: &str) -> Result<(Se3, Se3), Error> {
    let st = stations(set);
    let lengths: Vec<f64> = st
        .iter()
        .flat_map(|(a, b)| [a.translation.norm(), b.translation.norm()])
        .collect();
    let scale = median(&lengths).max(1e-9);
    let mut n = DMatrix::<f64>::zeros(24, 24);
    let mut rhs = DVector::<f64>::zeros(24);
    for (a, b) in &st {
        let (ra, rb) = (a.rotation.matrix(), b.rotation.matrix());
        let (ta, tb) = (a.translation / scale, b.translation / scale);
        let mut c = DMatrix::<f64>::zeros(12, 24);
        // R_A·R_X − R_Y·R_B = 0
        let kx: SMatrix<f64, 9, 9> = Matrix3::identity().kronecker(ra);
        let ky: SMatrix<f64, 9, 9> = rb.transpose().kronecker(&Matrix3::identity());
        c.view_mut((0, 0), (9, 9)).copy_from(&kx);
        c.view_mut((0, 9), (9, 9)).copy_from(&(-ky));
        // R_A·t_X − t_Y − R_Y·t_B = −t_A, with R_Y·t_B = (t_Bᵀ ⊗ I)·vec(R_Y)
        let kt: SMatrix<f64, 3, 9> = tb.transpose().kronecker(&Matrix3::identity());
        c.view_mut((9, 9), (3, 9)).copy_from(&(-kt));
        c.view_mut((9, 18), (3, 3)).copy_from(ra);
        c.view_mut((9, 21), (3, 3)).copy_from(&(-Matrix3::identity()));
        let mut d = DVector::<f64>::zeros(12);
        d.rows_mut(9, 3).copy_from(&(-ta));
        n += c.transpose() * &c;
        rhs += c.transpose() * d;
    }
    let (values, vectors) = sorted_symmetric_eigen_dyn(&n);
    let largest = values[23];
    if largest.is_nan() || largest <= 0.0 || values[0] <= 1e-12 * largest {
        return Err(rank_error(what, "Li"));
    }
    let coeffs = vectors.transpose() * &rhs;
    let sol = &vectors * DVector::from_fn(24, |i, _| coeffs[i] / values[i]);
    let rx = to_rotation(&Matrix3::from_column_slice(&sol.as_slice()[0..9])).ok_or_else(|| rank_error(what, "Li"))?;
    let ry = to_rotation(&Matrix3::from_column_slice(&sol.as_slice()[9..18])).ok_or_else(|| rank_error(what, "Li"))?;
    let (tx, ty) = translations(&st, &ry, what)?;
    Ok((Se3::new(rx, tx), Se3::new(ry, ty)))
}
