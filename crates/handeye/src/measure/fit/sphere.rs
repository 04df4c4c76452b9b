//! Sphere fit: algebraic start, geometric Levenberg–Marquardt refinement.
//!
//! **Closed form (start)**: on data centred at their centroid, `|q|² = 2·a·q + k` with
//! `k = r² − |a|²` is linear in `(a, k)` (Kåsa's fit); it is exact for exact data and biased for
//! noisy partial spheres, so it only starts the iteration.
//!
//! **Refinement**: minimise `Σ (|qᵢ − a| − r)²` (orthogonal distances) over `(a, r)` with the
//! crate's LM solver; Jacobian rows `[−(qᵢ − a)ᵀ/|qᵢ − a|, −1]`. Covariance `σ²·(JᵀJ)⁻¹` from the
//! solver, in the coordinates `(center_x, center_y, center_z, radius)`.

use nalgebra::{DMatrix, DVector, Point3, Vector3};

use crate::error::{Error, Result};
use crate::measure::fit::{
    FLAT_RATIO, ParameterCovariance, Shape, Sigma, centroid_scatter, solve_fit, solver_covariance, sorted_eigen,
};
use crate::solve::Problem;

/// A sphere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere {
    /// Centre.
    pub center: Point3<f64>,
    /// Radius.
    pub radius: f64,
}

/// Names of the covariance parameters of a sphere.
pub const SPHERE_PARAMETERS: [&str; 4] = ["center_x", "center_y", "center_z", "radius"];

impl Sphere {
    /// Signed distance of `p` from the surface (positive outside).
    pub fn signed_distance(&self, p: &Point3<f64>) -> f64 {
        (p - self.center).norm() - self.radius
    }
}

/// The sphere problem on centred points; parameters `(a, r)` relative to the centroid.
struct SphereProblem<'a> {
    q: &'a [Vector3<f64>],
}

impl Problem for SphereProblem<'_> {
    type Params = DVector<f64>;

    fn num_params(&self) -> usize {
        4
    }
    fn num_residuals(&self) -> usize {
        self.q.len()
    }
    fn residuals(&self, x: &DVector<f64>, r: &mut DVector<f64>) {
        let a = Vector3::new(x[0], x[1], x[2]);
        for (i, q) in self.q.iter().enumerate() {
            r[i] = (q - a).norm() - x[3];
        }
    }
    fn jacobian(&self, x: &DVector<f64>, j: &mut DMatrix<f64>) {
        let a = Vector3::new(x[0], x[1], x[2]);
        for (i, q) in self.q.iter().enumerate() {
            let d = q - a;
            let n = d.norm();
            if n > 0.0 {
                for k in 0..3 {
                    j[(i, k)] = -d[k] / n;
                }
            }
            j[(i, 3)] = -1.0;
        }
    }
    fn retract(&self, x: &DVector<f64>, delta: &DVector<f64>) -> DVector<f64> {
        x + delta
    }
    fn parameter_name(&self, index: usize) -> String {
        SPHERE_PARAMETERS[index].to_string()
    }
}

/// Refuse fewer than 4 points, or points on one plane (they lie on infinitely many spheres).
fn check_points(points: &[Point3<f64>]) -> Result<(Point3<f64>, Vec<Vector3<f64>>)> {
    let n = points.len();
    if n < 4 {
        return Err(Error::degenerate(
            "the sphere",
            format!(
                "{n} point{} given; a sphere needs at least 4",
                if n == 1 { " is" } else { "s are" }
            ),
        ));
    }
    let (c, s) = centroid_scatter(points);
    let (values, _) = sorted_eigen(&s);
    let extent = (values[0].max(0.0) / n as f64).sqrt();
    let off = (values[2].max(0.0) / n as f64).sqrt();
    if off <= FLAT_RATIO * extent {
        return Err(Error::degenerate(
            "the sphere",
            "the points lie on one plane: a circle of points lies on infinitely many spheres; probe points off \
             that plane",
        ));
    }
    Ok((c, points.iter().map(|p| p - c).collect()))
}

/// Kåsa's algebraic fit on centred points: `(a, r)`.
fn algebraic(q: &[Vector3<f64>]) -> Result<(Vector3<f64>, f64)> {
    let n = q.len();
    let a = DMatrix::from_fn(n, 4, |i, k| if k < 3 { 2.0 * q[i][k] } else { 1.0 });
    let b = DVector::from_fn(n, |i, _| q[i].norm_squared());
    let svd = a.svd(true, true);
    let smax = svd.singular_values.max();
    let x = svd
        .solve(&b, 1e-12 * smax)
        .map_err(|e| Error::degenerate("the sphere", format!("the algebraic start failed: {e}")))?;
    let center = Vector3::new(x[0], x[1], x[2]);
    let r2 = x[3] + center.norm_squared();
    if !(r2.is_finite() && r2 > 0.0) {
        return Err(Error::degenerate("the sphere", "the points do not determine a sphere"));
    }
    Ok((center, r2.sqrt()))
}

impl Shape for Sphere {
    /// The radius less the tip radius (a ball probed from outside).
    fn compensate_tip(&self, tip_radius: f64, _outward: Option<&Vector3<f64>>) -> Result<Self> {
        Ok(Sphere {
            radius: crate::measure::fit::compensated_radius("sphere", self.radius, tip_radius)?,
            ..*self
        })
    }

    const NAME: &'static str = "sphere";
    const MIN_POINTS: usize = 4;
    const NUM_PARAMS: usize = 4;

    fn estimate(points: &[Point3<f64>]) -> Result<Self> {
        let (c, q) = check_points(points)?;
        let (a, r) = algebraic(&q)?;
        Ok(Sphere {
            center: c + a,
            radius: r,
        })
    }

    fn refine(
        points: &[Point3<f64>],
        start: Option<&Self>,
        sigma: Sigma,
        with_covariance: bool,
    ) -> Result<(Self, Option<ParameterCovariance>)> {
        let (c, q) = check_points(points)?;
        let (a, r) = match start {
            Some(s) => (s.center - c, s.radius),
            None => algebraic(&q)?,
        };
        let problem = SphereProblem { q: &q };
        let x0 = DVector::from_vec(vec![a.x, a.y, a.z, r]);
        let solution = solve_fit(&problem, x0, "the sphere")?;
        let x = &solution.params;
        if !(x[3].is_finite() && x[3] > 0.0) {
            return Err(Error::degenerate("the sphere", "the fit ran to a non-positive radius"));
        }
        let sphere = Sphere {
            center: c + Vector3::new(x[0], x[1], x[2]),
            radius: x[3],
        };
        let covariance = if with_covariance {
            solver_covariance(&solution, sigma, SPHERE_PARAMETERS.to_vec())?
        } else {
            None
        };
        Ok((sphere, covariance))
    }

    fn residual(&self, p: &Point3<f64>) -> f64 {
        self.signed_distance(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::fit::testing::*;
    use crate::measure::fit::{FitOptions, fit};
    use crate::solve::check_jacobian;

    #[test]
    fn jacobian_matches_finite_differences() {
        let q = vec![
            Vector3::new(10.0, 2.0, -3.0),
            Vector3::new(-4.0, 8.0, 1.0),
            Vector3::new(0.5, -7.0, 6.0),
        ];
        let p = SphereProblem { q: &q };
        assert!(check_jacobian(&p, &DVector::from_vec(vec![0.3, -0.2, 0.1, 9.0])).is_within(1e-6));
    }

    #[test]
    fn noisy_cap_is_recovered_with_consistent_covariance() {
        // A 120° cap (polar angle up to 60°), 25 points, σ = 0.05 mm; χ² of (centre, radius) ~ 4.
        let mut r = rng(17);
        let (mut chi2, trials) = (0.0, 300);
        for _ in 0..trials {
            let center = Point3::from(noise(&mut r, 200.0));
            let radius = uniform(&mut r, 10.0, 40.0);
            let axis = unit(&mut r);
            let (u, v) = crate::measure::fit::orthonormal_basis(&axis);
            let pts: Vec<Point3<f64>> = (0..25)
                .map(|_| {
                    let theta = uniform(&mut r, 0.0, 60f64.to_radians());
                    let phi = uniform(&mut r, 0.0, std::f64::consts::TAU);
                    let d = axis * theta.cos() + (u * phi.cos() + v * phi.sin()) * theta.sin();
                    center + d * radius + noise(&mut r, 0.05)
                })
                .collect();
            let f = fit::<Sphere>(
                &pts,
                &FitOptions {
                    sigma: Some(0.05),
                    ..Default::default()
                },
            )
            .unwrap();
            let cov = f.covariance.unwrap();
            let e = nalgebra::Vector4::new(
                f.shape.center.x - center.x,
                f.shape.center.y - center.y,
                f.shape.center.z - center.z,
                f.shape.radius - radius,
            );
            let m = nalgebra::Matrix4::from_fn(|i, j| cov.matrix[(i, j)]);
            chi2 += e.dot(&(m.try_inverse().unwrap() * e));
        }
        let mean = chi2 / trials as f64;
        eprintln!("{}: mean χ² = {mean:.3}", module_path!());
        assert!((mean - 4.0).abs() < 0.4, "mean χ² = {mean}");
    }

    #[test]
    fn coplanar_and_too_few_points_are_refused() {
        let circle: Vec<Point3<f64>> = (0..8)
            .map(|i| {
                let t = i as f64 * 0.7;
                Point3::new(10.0 * t.cos(), 10.0 * t.sin(), 5.0)
            })
            .collect();
        let e = fit::<Sphere>(&circle, &FitOptions::default()).unwrap_err();
        assert!(e.to_string().contains("one plane"), "{e}");
        let e = fit::<Sphere>(&circle[..3], &FitOptions::default()).unwrap_err();
        assert!(e.to_string().contains("at least 4"), "{e}");
    }

    #[test]
    fn four_points_fit_exactly() {
        let s = Sphere {
            center: Point3::new(1.0, -2.0, 3.0),
            radius: 7.0,
        };
        let pts = [
            s.center + Vector3::x() * 7.0,
            s.center + Vector3::y() * 7.0,
            s.center + Vector3::z() * 7.0,
            s.center - Vector3::new(1.0, 1.0, 1.0).normalize() * 7.0,
        ];
        let f = fit::<Sphere>(&pts, &FitOptions::default()).unwrap();
        assert!((f.shape.center - s.center).norm() < 1e-12 && (f.shape.radius - 7.0).abs() < 1e-12);
        assert!(f.covariance.is_none());
    }
}
