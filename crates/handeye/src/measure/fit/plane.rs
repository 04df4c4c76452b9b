//! Plane fit: closed form, which is already the orthogonal-distance optimum.
//!
//! With the centroid `c` and the centred scatter matrix `S = Σ (pᵢ − c)(pᵢ − c)ᵀ`, the plane
//! minimising `Σ (n·(pᵢ − c'))²` passes through `c` and its normal is the eigenvector of the
//! smallest eigenvalue `λ₃` of `S` (the residual sum of squares is `λ₃`). No iteration can
//! improve it.
//!
//! Covariance. Perturb the normal as `n' = n + α·u + β·v` (`u`, `v` the other eigenvectors,
//! eigenvalues `λ₁ ≥ λ₂`) and the plane along `n` by `δ` at `c`: the residuals
//! `rᵢ = n'·(pᵢ − c) − δ` have the Jacobian rows `[(pᵢ − c)·u, (pᵢ − c)·v, −1]` and, because the
//! data are centred and `u`, `v` diagonalise `S`, `JᵀJ = diag(λ₁, λ₂, N)`. So
//! `Σ_n = σ²·(u uᵀ/λ₁ + v vᵀ/λ₂)`, `var(δ) = σ²/N`, uncorrelated, with `σ̂² = λ₃/(N − 3)`.

use nalgebra::{DMatrix, Point3, Vector3};

use crate::error::{Error, Result};
use crate::measure::fit::{
    FLAT_RATIO, ParameterCovariance, Shape, Sigma, centroid_scatter, residual_variance, sorted_eigen,
};

/// A plane through `point` with unit `normal`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// A point on the plane (for a fit: the centroid of the points).
    pub point: Point3<f64>,
    /// Unit normal. For a fit its sign is chosen so that its largest component is positive;
    /// frames orient it (outward from a block, away from a flange).
    pub normal: Vector3<f64>,
}

/// Names of the covariance parameters of a plane: the normal's components and the offset of
/// the plane along its normal at `point`.
pub const PLANE_PARAMETERS: [&str; 4] = ["normal_x", "normal_y", "normal_z", "offset"];

impl Plane {
    /// Signed distance of `p` from the plane (positive on the side the normal points to).
    pub fn signed_distance(&self, p: &Point3<f64>) -> f64 {
        self.normal.dot(&(p - self.point))
    }

    /// Orthogonal projection of `p` onto the plane.
    pub fn project(&self, p: &Point3<f64>) -> Point3<f64> {
        p - self.normal * self.signed_distance(p)
    }

    /// The same plane with the opposite normal.
    pub fn flipped(&self) -> Plane {
        Plane {
            point: self.point,
            normal: -self.normal,
        }
    }

    /// `d` of the plane equation `n·x = d`.
    pub fn offset(&self) -> f64 {
        self.normal.dot(&self.point.coords)
    }
}

/// Make the largest component of a direction positive (a deterministic sign for fits).
pub(crate) fn canonical_sign(v: Vector3<f64>) -> Vector3<f64> {
    let i = v.iamax();
    if v[i] < 0.0 { -v } else { v }
}

impl Shape for Plane {
    const NAME: &'static str = "plane";
    const MIN_POINTS: usize = 3;
    const NUM_PARAMS: usize = 3;

    fn estimate(points: &[Point3<f64>]) -> Result<Self> {
        Ok(fit_closed_form(points)?.plane)
    }

    fn refine(
        points: &[Point3<f64>],
        _start: Option<&Self>,
        sigma: Sigma,
        with_covariance: bool,
    ) -> Result<(Self, Option<ParameterCovariance>)> {
        let ClosedForm { plane, values, u, v } = fit_closed_form(points)?;
        let covariance = if with_covariance {
            residual_variance(sigma, values[2].max(0.0), points.len(), 3).map(|(s2, dof, given)| {
                let n_cov = (u * u.transpose()) * (s2 / values[0]) + (v * v.transpose()) * (s2 / values[1]);
                let mut m = DMatrix::zeros(4, 4);
                m.fixed_view_mut::<3, 3>(0, 0).copy_from(&n_cov);
                m[(3, 3)] = s2 / points.len() as f64;
                ParameterCovariance {
                    parameters: PLANE_PARAMETERS.to_vec(),
                    matrix: m,
                    sigma: s2.sqrt(),
                    sigma_given: given,
                    dof,
                }
            })
        } else {
            None
        };
        Ok((plane, covariance))
    }

    fn residual(&self, p: &Point3<f64>) -> f64 {
        self.signed_distance(p)
    }

    /// Turned towards `outward`, then moved by `tip_radius` against it.
    fn compensate_tip(&self, tip_radius: f64, outward: Option<&Vector3<f64>>) -> Result<Self> {
        let Some(o) = outward else {
            return Err(crate::InputError::new(
                "a plane's outward side is not known, so the probe's tip radius cannot be compensated",
            )
            .item("outward")
            .help("give the direction out of the material, towards the probe (e.g. --outward 0,0,1)")
            .into());
        };
        let p = self.orient(o)?;
        Ok(Plane {
            point: p.point - p.normal * tip_radius,
            normal: p.normal,
        })
    }

    /// The normal turned to the side of `outward`; refused when `outward` is within 5° of the
    /// plane (the side is then unclear).
    fn orient(&self, outward: &Vector3<f64>) -> Result<Self> {
        let c = self.normal.dot(outward) / outward.norm();
        if c.is_nan() || c.abs() <= 5f64.to_radians().sin() {
            return Err(crate::InputError::new(format!(
                "the outward direction is {:.1}° from the plane: it does not say which side is out",
                c.clamp(-1.0, 1.0).asin().abs().to_degrees()
            ))
            .item("outward")
            .help("give a direction roughly along the plane's normal, out of the material")
            .into());
        }
        Ok(if c < 0.0 { self.flipped() } else { *self })
    }
}

/// The closed-form plane with the sorted scatter eigenvalues and the in-plane eigenvectors
/// `u` (largest spread) and `v`. Refuses fewer than 3 points and points that are collinear
/// (or scatter no more across their best line than off their best plane).
pub(crate) fn fit_closed_form(points: &[Point3<f64>]) -> Result<ClosedForm> {
    let n = points.len();
    if n < 3 {
        return Err(Error::degenerate(
            "the plane",
            format!(
                "{n} point{} given; a plane needs at least 3",
                if n == 1 { " is" } else { "s are" }
            ),
        ));
    }
    let (c, s) = centroid_scatter(points);
    let (values, vectors) = sorted_eigen(&s);
    let nf = n as f64;
    let along = (values[0].max(0.0) / nf).sqrt();
    let across = (values[1].max(0.0) / nf).sqrt();
    let off = (values[2].max(0.0) / nf).sqrt();
    if along == 0.0 {
        return Err(Error::degenerate("the plane", "all points are the same point"));
    }
    if across <= FLAT_RATIO * along || across <= 3.0 * off {
        return Err(Error::degenerate(
            "the plane",
            format!(
                "the points are collinear or do not lie on a plane: they spread {:.4} mm across their best line \
                 and {:.4} mm off their best plane (RMS), so the plane's tilt about that line is undetermined; \
                 probe points spread over a flat face",
                across, off
            ),
        ));
    }
    let normal = canonical_sign(vectors.column(2).into_owned());
    let u = vectors.column(0).into_owned();
    let v = normal.cross(&u);
    Ok(ClosedForm {
        plane: Plane { point: c, normal },
        values,
        u,
        v,
    })
}

/// The closed-form plane, the scatter eigenvalues (descending) and the in-plane eigenvectors.
pub(crate) struct ClosedForm {
    pub plane: Plane,
    pub values: Vector3<f64>,
    pub u: Vector3<f64>,
    pub v: Vector3<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::fit::testing::*;
    use crate::measure::fit::{FitOptions, angle_between_lines, fit};

    #[test]
    fn recovers_a_noisy_plane_and_its_covariance_is_consistent() {
        // 400 trials: the normalized squared error of (normal tilt, offset) has mean 3 (χ²₃).
        let mut r = rng(7);
        let (mut chi2, trials) = (0.0, 400);
        for _ in 0..trials {
            let normal = unit(&mut r);
            let point = Point3::from(noise(&mut r, 100.0));
            let truth = Plane { point, normal };
            let (u, v) = crate::measure::fit::orthonormal_basis(&normal);
            let pts: Vec<Point3<f64>> = (0..30)
                .map(|_| {
                    point + u * uniform(&mut r, -50.0, 50.0) + v * uniform(&mut r, -30.0, 30.0) + noise(&mut r, 0.05)
                })
                .collect();
            let f = fit::<Plane>(
                &pts,
                &FitOptions {
                    sigma: Some(0.05),
                    ..Default::default()
                },
            )
            .unwrap();
            let n = if f.shape.normal.dot(&normal) < 0.0 {
                -normal
            } else {
                normal
            };
            let cov = f.covariance.unwrap();
            // Within 5 σ of the worst tilt direction.
            assert!(angle_between_lines(&f.shape.normal, &n) < 5.0 * cov.direction_std_dev("normal_x").unwrap());
            // Error in the tangent coordinates (α, β, δ) at the fitted plane.
            let dn = n - f.shape.normal;
            let (fu, fv) = crate::measure::fit::orthonormal_basis(&f.shape.normal);
            // The true plane's offset along the fitted normal at the fitted point.
            let offset = n.dot(&(truth.point - f.shape.point)) / n.dot(&f.shape.normal);
            let e = nalgebra::Vector3::new(dn.dot(&fu), dn.dot(&fv), offset);
            let b = cov.block3("normal_x").unwrap();
            let t = nalgebra::Matrix2::new(
                fu.dot(&(b * fu)),
                fu.dot(&(b * fv)),
                fv.dot(&(b * fu)),
                fv.dot(&(b * fv)),
            );
            let e2 = nalgebra::Vector2::new(e.x, e.y);
            chi2 += e2.dot(&(t.try_inverse().unwrap() * e2)) + e.z * e.z / cov.matrix[(3, 3)];
        }
        let mean = chi2 / trials as f64;
        eprintln!("{}: mean χ² = {mean:.3}", module_path!());
        assert!((mean - 3.0).abs() < 0.3, "mean χ² = {mean}");
    }

    #[test]
    fn collinear_points_are_refused_with_the_reason() {
        let pts: Vec<Point3<f64>> = (0..10).map(|i| Point3::new(i as f64, 2.0 * i as f64, 3.0)).collect();
        let e = fit::<Plane>(&pts, &FitOptions::default()).unwrap_err();
        assert_eq!(e.exit_code(), 1);
        assert!(e.to_string().contains("collinear"), "{e}");
        // Collinear in decimal, not in binary: rounding spreads them about 1e-8 mm off the line.
        let rounded: Vec<Point3<f64>> = (0..20)
            .map(|i| Point3::new(0.1 * i as f64 + 100.3, 0.7 * i as f64 - 20.1, 0.3 * i as f64 + 5.7))
            .collect();
        let e = fit::<Plane>(&rounded, &FitOptions::default()).unwrap_err();
        assert_eq!(e.exit_code(), 1);
        assert!(e.to_string().contains("collinear"), "{e}");
        let e = fit::<Plane>(&pts[..2], &FitOptions::default()).unwrap_err();
        assert!(
            e.to_string().contains("2 points are given; a plane needs at least 3"),
            "{e}"
        );
    }

    #[test]
    fn three_points_fit_exactly_without_a_covariance_unless_sigma_is_given() {
        let pts = [
            Point3::new(0.0, 0.0, 1.0),
            Point3::new(1.0, 0.0, 1.0),
            Point3::new(0.0, 1.0, 1.0),
        ];
        let f = fit::<Plane>(&pts, &FitOptions::default()).unwrap();
        assert_eq!(f.shape.normal, Vector3::z());
        assert!(f.covariance.is_none() && f.rms < 1e-15);
        let f = fit::<Plane>(
            &pts,
            &FitOptions {
                sigma: Some(0.05),
                ..Default::default()
            },
        )
        .unwrap();
        assert!((f.covariance.unwrap().std_dev("offset").unwrap() - 0.05 / 3f64.sqrt()).abs() < 1e-15);
    }
}
