//! Small linear-algebra helpers shared by the closed-form solvers: sorted symmetric
//! eigenvectors, projection onto SO(3), quaternion product matrices and dual quaternions.

use nalgebra::{DMatrix, DVector, Matrix3, Matrix4, Rotation3, SMatrix, SVector, Vector3, Vector4};

use crate::geometry::{Se3, quaternion};

/// Eigenvalues of a symmetric matrix in ascending order, with their eigenvectors as columns
/// (nalgebra returns them unsorted).
pub fn sorted_symmetric_eigen<const N: usize>(m: &SMatrix<f64, N, N>) -> (SVector<f64, N>, SMatrix<f64, N, N>) {
    let (values, vectors) = sorted_symmetric_eigen_dyn(&DMatrix::from_fn(N, N, |r, c| m[(r, c)]));
    (
        SVector::<f64, N>::from_fn(|i, _| values[i]),
        SMatrix::<f64, N, N>::from_fn(|r, c| vectors[(r, c)]),
    )
}

/// The same for a dynamically sized symmetric matrix.
pub fn sorted_symmetric_eigen_dyn(m: &DMatrix<f64>) -> (DVector<f64>, DMatrix<f64>) {
    let n = m.nrows();
    let eig = m.clone().symmetric_eigen();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let values = DVector::from_fn(n, |i, _| eig.eigenvalues[order[i]]);
    let vectors = DMatrix::from_fn(n, n, |r, c| eig.eigenvectors[(r, order[c])]);
    (values, vectors)
}

/// The rotation nearest to `m` in the Frobenius norm: `U·diag(1, 1, det(U·Vᵀ))·Vᵀ`.
/// `None` if `m` has a non-finite element or is (numerically) zero.
pub fn nearest_rotation(m: &Matrix3<f64>) -> Option<Rotation3<f64>> {
    if !m.iter().all(|v| v.is_finite()) || m.norm() < 1e-300 {
        return None;
    }
    let svd = m.svd(true, true);
    let (u, v_t) = (svd.u?, svd.v_t?);
    let d = (u * v_t).determinant().signum();
    let r = u * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * v_t;
    Some(Rotation3::from_matrix_unchecked(r))
}

/// Left multiplication matrix: `L(q)·p = q ⊗ p` for quaternions `[w, x, y, z]`.
pub fn quat_left(q: &Vector4<f64>) -> Matrix4<f64> {
    let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
    Matrix4::new(w, -x, -y, -z, x, w, -z, y, y, z, w, -x, z, -y, x, w)
}

/// Right multiplication matrix: `R(q)·p = p ⊗ q`.
pub fn quat_right(q: &Vector4<f64>) -> Matrix4<f64> {
    let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
    Matrix4::new(w, -x, -y, -z, x, w, z, -y, y, -z, w, x, z, y, -x, w)
}

/// Quaternion `[w, x, y, z]` of a rotation (w ≥ 0).
pub fn quat_of(r: &Rotation3<f64>) -> Vector4<f64> {
    Vector4::from(quaternion::wxyz_from_rotation(r))
}

/// Rotation of a quaternion of any norm (normalized first); `None` if it is zero or not finite.
pub fn rotation_of_quat(q: &Vector4<f64>) -> Option<Rotation3<f64>> {
    let n = q.norm();
    if !n.is_finite() || n < 1e-300 {
        return None;
    }
    let q = q / n;
    Some(quaternion::rotation_from_wxyz([q[0], q[1], q[2], q[3]]))
}

/// Dual quaternion `(q, q')` of a rigid transform: `q` its rotation (w ≥ 0 unless `flip`),
/// `q' = ½·(0, t) ⊗ q`.
pub fn dual_quat_of(t: &Se3) -> (Vector4<f64>, Vector4<f64>) {
    let q = quat_of(&t.rotation);
    let tq = Vector4::new(0.0, t.translation.x, t.translation.y, t.translation.z);
    (q, quat_left(&tq) * q * 0.5)
}

/// Solve the symmetric positive semi-definite system `n·x = b`, refusing (None) a matrix whose
/// smallest eigenvalue is below `rel_tol` times the largest.
pub fn solve_spd<const N: usize>(n: &SMatrix<f64, N, N>, b: &SVector<f64, N>, rel_tol: f64) -> Option<SVector<f64, N>> {
    let (values, vectors) = sorted_symmetric_eigen(n);
    let largest = values[N - 1];
    if !(largest.is_finite() && largest > 0.0) || values[0] <= rel_tol * largest {
        return None;
    }
    let coeffs = vectors.transpose() * b;
    let scaled = SVector::<f64, N>::from_fn(|i, _| coeffs[i] / values[i]);
    let x = vectors * scaled;
    x.iter().all(|v| v.is_finite()).then_some(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::so3;

    #[test]
    fn quaternion_matrices_multiply() {
        let a = quat_of(&so3::exp(&Vector3::new(0.3, -0.2, 1.0)));
        let b = quat_of(&so3::exp(&Vector3::new(-1.1, 0.4, 0.2)));
        let ab = quat_left(&a) * b;
        assert!((quat_right(&b) * a - ab).norm() < 1e-15);
        let r = rotation_of_quat(&ab).unwrap();
        let expected = rotation_of_quat(&a).unwrap() * rotation_of_quat(&b).unwrap();
        assert!(so3::angle_between(&r, &expected) < 1e-14);
    }

    #[test]
    fn nearest_rotation_of_a_scaled_rotation() {
        let r = so3::exp(&Vector3::new(0.5, 0.1, -2.0));
        let back = nearest_rotation(&(r.matrix() * 3.0)).unwrap();
        assert!(so3::angle_between(&r, &back) < 1e-14);
        assert!(nearest_rotation(&Matrix3::zeros()).is_none());
    }
}
