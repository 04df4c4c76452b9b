//! Checking that a matrix read from a file is a rigid transform, and projecting rounded
//! rotations onto SO(3).
//!
//! Published and measured matrices are rounded (the paper's have `|RᵀR − I|` up to 1.2e-4). A
//! rotation block within `tolerance` of orthonormal is replaced by the nearest rotation in the
//! Frobenius norm, `R' = U·Vᵀ` from the SVD `R = U·Σ·Vᵀ`, and the size of that correction is
//! reported. Beyond the tolerance, or with `det R < 0` (a reflection), the matrix is refused.

use nalgebra::{Matrix3, Matrix4, Rotation3};

use crate::error::{ErrorKind, InputError};
use crate::geometry::Se3;

/// Default tolerance on `max |RᵀR − I|` and `|det R − 1|` for matrices read from files.
pub const DEFAULT_RIGID_TOLERANCE: f64 = 1e-3;

/// How far a rotation block read from a file was from a rotation, and how much it was changed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidityReport {
    /// `max |RᵀR − I|` over the nine elements.
    pub orthogonality_error: f64,
    /// `det R`.
    pub determinant: f64,
    /// `max |R' − R|`: the largest change of an element by the projection onto SO(3).
    pub correction: f64,
}

/// The nearest rotation to a 3×3 matrix, refusing non-finite values, reflections and matrices
/// farther than `tolerance` from orthonormal.
pub fn project_to_rotation(r: &Matrix3<f64>, tolerance: f64) -> Result<(Rotation3<f64>, RigidityReport), InputError> {
    if r.iter().any(|v| !v.is_finite()) {
        return Err(InputError::new("the rotation block has a non-finite element"));
    }
    let det = r.determinant();
    let orthogonality_error = (r.transpose() * r - Matrix3::identity()).abs().max();
    if det <= 0.0 {
        return Err(InputError::new(format!(
            "the rotation block is a reflection or singular (det R = {det:.6}), not a rotation"
        ))
        .help("a right-handed rotation has det R = +1; check the sign of one axis (a left-handed frame) and the matrix layout (row-major)")
        .kind(ErrorKind::NotRigid));
    }
    if orthogonality_error > tolerance || (det - 1.0).abs() > tolerance {
        return Err(InputError::new(format!(
            "the rotation block is not orthonormal: max |RᵀR − I| = {orthogonality_error:.3e}, det R = {det:.6} \
             (tolerance {tolerance:e})"
        ))
        .help("check that the matrix is complete, row-major and not transposed; if its values are only coarsely rounded, raise the tolerance (--rigid-tolerance)")
        .kind(ErrorKind::NotRigid));
    }
    let svd = r.svd(true, true);
    let (u, v_t) = (svd.u.expect("u requested"), svd.v_t.expect("v_t requested"));
    let projected = u * v_t;
    let correction = (projected - r).abs().max();
    Ok((
        Rotation3::from_matrix_unchecked(projected),
        RigidityReport {
            orthogonality_error,
            determinant: det,
            correction,
        },
    ))
}

/// A rigid transform from a homogeneous 4×4 matrix: finite, bottom row `[0 0 0 1]` (to 1e-9),
/// rotation block within `tolerance` of a rotation (then projected onto SO(3)).
pub fn rigid_from_matrix(m: &Matrix4<f64>, tolerance: f64) -> Result<(Se3, RigidityReport), InputError> {
    if let Some(bad) = m.iter().find(|v| !v.is_finite()) {
        return Err(InputError::new(format!("the matrix has a non-finite element ({bad})")));
    }
    let bottom = [m[(3, 0)], m[(3, 1)], m[(3, 2)], m[(3, 3)]];
    let expected = [0.0, 0.0, 0.0, 1.0];
    if bottom.iter().zip(expected).any(|(a, b)| (a - b).abs() > 1e-9) {
        return Err(InputError::new(format!(
            "the bottom row is {bottom:?}, a rigid transform has [0, 0, 0, 1]"
        ))
        .help("write the homogeneous matrix row by row; a 3×4 [R|t] needs the row [0, 0, 0, 1] added")
        .kind(ErrorKind::NotRigid));
    }
    let (rotation, report) = project_to_rotation(&m.fixed_view::<3, 3>(0, 0).into_owned(), tolerance)?;
    Ok((Se3::new(rotation, m.fixed_view::<3, 1>(0, 3).into_owned()), report))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_eq5() -> Matrix4<f64> {
        Matrix4::new(
            -0.9891, 0.1418, -0.0405, 70.79, 0.0490, 0.0572, -0.9972, 529.6, -0.1391, -0.9882, -0.0636, 2329.0, 0.0,
            0.0, 0.0, 1.0,
        )
    }

    #[test]
    fn rounded_matrix_is_projected_and_reported() {
        let (t, report) = rigid_from_matrix(&paper_eq5(), DEFAULT_RIGID_TOLERANCE).unwrap();
        assert!(
            report.orthogonality_error > 1e-5 && report.orthogonality_error < 2e-4,
            "{report:?}"
        );
        assert!(report.correction > 0.0 && report.correction < 1e-4, "{report:?}");
        let r = t.rotation.matrix();
        assert!((r.transpose() * r - Matrix3::identity()).abs().max() < 1e-14);
        assert!((r.determinant() - 1.0).abs() < 1e-14);
    }

    #[test]
    fn reflection_is_refused() {
        let mut m = paper_eq5();
        for c in 0..4 {
            m[(0, c)] = -m[(0, c)];
        }
        let e = rigid_from_matrix(&m, DEFAULT_RIGID_TOLERANCE).unwrap_err();
        assert!(e.message.contains("reflection"), "{e}");
    }

    #[test]
    fn non_rigid_beyond_tolerance_is_refused_with_size() {
        let mut m = paper_eq5();
        m[(0, 0)] *= 1.01;
        let e = rigid_from_matrix(&m, DEFAULT_RIGID_TOLERANCE).unwrap_err();
        assert!(e.message.contains("not orthonormal"), "{e}");
        assert!(e.message.contains("e-2"), "{e}");
        // The same matrix passes with a looser tolerance.
        assert!(rigid_from_matrix(&m, 0.05).is_ok());
    }

    #[test]
    fn bad_bottom_row_and_nan() {
        let mut m = paper_eq5();
        m[(3, 2)] = 1.0;
        assert!(rigid_from_matrix(&m, 1e-3).unwrap_err().message.contains("bottom row"));
        let mut m = paper_eq5();
        m[(1, 1)] = f64::NAN;
        assert!(rigid_from_matrix(&m, 1e-3).unwrap_err().message.contains("non-finite"));
    }
}
