//! Frames from probe points: the world (block) frame from three faces, and the flange frame
//! from its end face and cylinder (paper section III.B).
//!
//! **Block frame, CMM 3-2-1 style** ([`block`]): `z` = the primary face's outward normal, `x` =
//! the secondary's made orthogonal to it, `y = z × x`, origin = the intersection of the three
//! face planes.
//!
//! **Flange frame** ([`flange`]). The end face is fitted with a plane; the cylinder points are projected onto
//! it and fitted with a circle; origin = the circle's centre; `z` = the face normal pointing away
//! from the robot, i.e. away from the cylinder points (which lie behind the face);
//! `x` = the direction from the origin to the x-reference projected into the face plane (a single
//! probed point, or the centre of a circle fitted to points around the locating pin hole);
//! `y = z × x`. The cylinder is also fitted in 3-D to report the angle between its axis and the
//! face normal (a flange whose face is not square to its cylinder).
//!
//! **Probe tip.** With [`crate::measure::FitOptions::tip_radius`] the points are ball centres:
//! each face plane is moved by the radius against its outward normal (into the block; behind
//! the flange face), before the frame is built.
//!
//! **Uncertainty.** Each fit's parameter covariance is propagated to the frame to first order
//! (by central differences through the construction): the frame covariance is on the left tangent `(ω, v)` in the
//! tracker frame, as [`crate::uncertainty::Uncertain`]. Without a given σ, one σ is estimated
//! from all the residuals together (the same probe measured every face).

pub mod block;
pub mod flange;

pub use block::{BlockFrame, BlockOptions, FaceAngles, block_frame};
pub use flange::{FlangeFrame, FlangeOptions, XRef, flange_frame};

use nalgebra::{Matrix3, Vector3};

use crate::measure::fit::{ParameterCovariance, Plane};

/// A plane moved by tangent parameters `(α, β, δ)`: normal `normalize(n + α·u + β·v)`, point
/// `c + δ·n`.
pub(crate) fn perturb_plane(p: &Plane, u: &Vector3<f64>, v: &Vector3<f64>, t: &[f64]) -> Plane {
    Plane {
        normal: (p.normal + u * t[0] + v * t[1]).normalize(),
        point: p.point + p.normal * t[2],
    }
}

/// The 3×3 covariance of a plane's tangent parameters `(α, β, δ)` in the basis `(u, v)`.
pub(crate) fn plane_tangent_covariance(cov: &ParameterCovariance, u: &Vector3<f64>, v: &Vector3<f64>) -> Matrix3<f64> {
    let n = cov.matrix.fixed_view::<3, 3>(0, 0).into_owned();
    let mut t = Matrix3::zeros();
    let basis = [u, v];
    for i in 0..2 {
        for j in 0..2 {
            t[(i, j)] = basis[i].dot(&(n * basis[j]));
        }
        t[(i, 2)] = basis[i].dot(&cov.matrix.fixed_view::<3, 1>(0, 3).into_owned());
        t[(2, i)] = t[(i, 2)];
    }
    t[(2, 2)] = cov.matrix[(3, 3)];
    t
}
