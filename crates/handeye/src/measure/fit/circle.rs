//! Circles: a geometric circle fit in a plane ([`Circle2`]), and a circle in 3-D ([`Circle`]):
//! the plane of the points first, then the circle of the points projected into it.
//!
//! **In the plane.** With 2-D coordinates `qᵢ` (centred), Kåsa's algebraic fit
//! `|q|² = 2·a·q + k` starts Levenberg–Marquardt on the orthogonal distances
//! `|qᵢ − a| − r` (Jacobian rows `[−(qᵢ − a)ᵀ/|qᵢ − a|, −1]`); covariance `σ²·(JᵀJ)⁻¹` from the
//! solver.
//!
//! **In 3-D.** The plane is the orthogonal-distance plane of the points
//! ([`crate::measure::fit::plane`]); the points are projected onto it and fitted as above. The
//! reported residual of a point is its in-plane radial distance `|P(p) − c| − r`; its distance
//! from the plane is [`Circle::plane_distance`]. The covariance of `(normal, center, radius)`
//! adds the plane's uncertainty (propagated through the projection and the circle fit by
//! central differences) to the in-plane circle's.
//!
//! An arc shorter than [`crate::measure::FitOptions::min_arc_deg`] is refused: the centre of a
//! short arc is barely determined.

use nalgebra::{DMatrix, DVector, Point2, Point3, Vector2, Vector3};

use crate::error::{Error, Result};
use crate::measure::fit::plane;
use crate::measure::fit::{
    ParameterCovariance, Plane, Shape, Sigma, arc_coverage, orthonormal_basis, solve_fit, solver_covariance,
};
use crate::solve::Problem;

/// A circle in a plane, in that plane's 2-D coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle2 {
    /// Centre.
    pub center: Point2<f64>,
    /// Radius.
    pub radius: f64,
}

/// A circle in 3-D.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    /// Centre.
    pub center: Point3<f64>,
    /// Unit normal of its plane (largest component positive for a fit).
    pub normal: Vector3<f64>,
    /// Radius.
    pub radius: f64,
}

/// Names of the covariance parameters of a 3-D circle.
pub const CIRCLE_PARAMETERS: [&str; 7] = [
    "normal_x", "normal_y", "normal_z", "center_x", "center_y", "center_z", "radius",
];

impl Circle {
    /// The circle's plane.
    pub fn plane(&self) -> Plane {
        Plane {
            point: self.center,
            normal: self.normal,
        }
    }

    /// Signed distance of `p` from the circle's plane.
    pub fn plane_distance(&self, p: &Point3<f64>) -> f64 {
        self.normal.dot(&(p - self.center))
    }

    /// In-plane radial residual: distance of the projection of `p` from the centre, minus the radius.
    pub fn radial_residual(&self, p: &Point3<f64>) -> f64 {
        let d = p - self.center;
        (d - self.normal * self.normal.dot(&d)).norm() - self.radius
    }

    /// 3-D distance of `p` from the circle (the curve).
    pub fn distance(&self, p: &Point3<f64>) -> f64 {
        self.plane_distance(p).hypot(self.radial_residual(p))
    }

    /// Angular coverage (rad) of points around the circle's centre.
    pub fn coverage(&self, points: &[Point3<f64>]) -> f64 {
        let (u, v) = orthonormal_basis(&self.normal);
        arc_coverage(points, &self.center, &u, &v)
    }
}

struct Circle2Problem<'a> {
    q: &'a [Vector2<f64>],
}

impl Problem for Circle2Problem<'_> {
    type Params = DVector<f64>;

    fn num_params(&self) -> usize {
        3
    }
    fn num_residuals(&self) -> usize {
        self.q.len()
    }
    fn residuals(&self, x: &DVector<f64>, r: &mut DVector<f64>) {
        let a = Vector2::new(x[0], x[1]);
        for (i, q) in self.q.iter().enumerate() {
            r[i] = (q - a).norm() - x[2];
        }
    }
    fn jacobian(&self, x: &DVector<f64>, j: &mut DMatrix<f64>) {
        let a = Vector2::new(x[0], x[1]);
        for (i, q) in self.q.iter().enumerate() {
            let d = q - a;
            let n = d.norm();
            if n > 0.0 {
                j[(i, 0)] = -d.x / n;
                j[(i, 1)] = -d.y / n;
            }
            j[(i, 2)] = -1.0;
        }
    }
    fn retract(&self, x: &DVector<f64>, delta: &DVector<f64>) -> DVector<f64> {
        x + delta
    }
    fn parameter_name(&self, index: usize) -> String {
        ["center_u", "center_v", "radius"][index].to_string()
    }
}

/// Kåsa's algebraic circle on centred 2-D points.
fn algebraic2(q: &[Vector2<f64>]) -> Result<(Vector2<f64>, f64)> {
    let n = q.len();
    let a = DMatrix::from_fn(n, 3, |i, k| if k < 2 { 2.0 * q[i][k] } else { 1.0 });
    let b = DVector::from_fn(n, |i, _| q[i].norm_squared());
    let svd = a.svd(true, true);
    let smax = svd.singular_values.max();
    let x = svd
        .solve(&b, 1e-12 * smax)
        .map_err(|e| Error::degenerate("the circle", format!("the algebraic start failed: {e}")))?;
    let center = Vector2::new(x[0], x[1]);
    let r2 = x[2] + center.norm_squared();
    if !(r2.is_finite() && r2 > 0.0) {
        return Err(Error::degenerate("the circle", "the points do not determine a circle"));
    }
    Ok((center, r2.sqrt()))
}

fn check_2d(points: &[Point2<f64>]) -> Result<(Vector2<f64>, Vec<Vector2<f64>>)> {
    let n = points.len();
    if n < 3 {
        return Err(Error::degenerate(
            "the circle",
            format!(
                "{n} point{} given; a circle needs at least 3",
                if n == 1 { " is" } else { "s are" }
            ),
        ));
    }
    let c = points.iter().fold(Vector2::zeros(), |a, p| a + p.coords) / n as f64;
    let q: Vec<Vector2<f64>> = points.iter().map(|p| p.coords - c).collect();
    let s = q.iter().fold(nalgebra::Matrix2::zeros(), |s, d| s + d * d.transpose());
    let e = s.symmetric_eigenvalues();
    let (hi, lo) = (e.max().max(0.0), e.min().max(0.0));
    if hi == 0.0 || lo <= 1e-18 * hi {
        return Err(Error::degenerate(
            "the circle",
            "the points are collinear (or coincide): no circle passes through them",
        ));
    }
    Ok((c, q))
}

/// Geometric circle fit of 2-D points, with the covariance of `(center_u, center_v, radius)`.
pub fn fit_circle2(
    points: &[Point2<f64>],
    start: Option<&Circle2>,
    sigma: Sigma,
    with_covariance: bool,
) -> Result<(Circle2, Option<ParameterCovariance>)> {
    let (c, q) = check_2d(points)?;
    let (a, r) = match start {
        Some(s) => (s.center.coords - c, s.radius),
        None => algebraic2(&q)?,
    };
    let problem = Circle2Problem { q: &q };
    let solution = solve_fit(&problem, DVector::from_vec(vec![a.x, a.y, r]), "the circle")?;
    let x = &solution.params;
    if !(x[2].is_finite() && x[2] > 0.0) {
        return Err(Error::degenerate("the circle", "the fit ran to a non-positive radius"));
    }
    let circle = Circle2 {
        center: Point2::from(c + Vector2::new(x[0], x[1])),
        radius: x[2],
    };
    let covariance = if with_covariance {
        solver_covariance(&solution, sigma, vec!["center_u", "center_v", "radius"])?
    } else {
        None
    };
    Ok((circle, covariance))
}

/// A circle fitted to points projected onto a given plane.
#[derive(Debug, Clone, PartialEq)]
pub struct CircleInPlane {
    /// The circle (its normal is the plane's).
    pub circle: Circle,
    /// Covariance of `(center_x, center_y, center_z, radius)` for the plane held fixed (the
    /// centre's block has rank 2, in the plane).
    pub covariance: Option<ParameterCovariance>,
    /// The in-plane basis `(u, v)` used.
    pub basis: (Vector3<f64>, Vector3<f64>),
}

/// In-plane basis of a plane: `u` from [`orthonormal_basis`] of its normal.
fn plane_basis(plane: &Plane) -> (Vector3<f64>, Vector3<f64>) {
    orthonormal_basis(&plane.normal)
}

/// Project points onto `plane` and fit a circle to them (see the module documentation).
/// `start` is a previous 3-D circle near the answer (warm start), if any.
pub fn fit_circle_in_plane(
    plane: &Plane,
    points: &[Point3<f64>],
    start: Option<&Circle>,
    sigma: Sigma,
    with_covariance: bool,
) -> Result<CircleInPlane> {
    let (u, v) = plane_basis(plane);
    let to2 = |p: &Point3<f64>| {
        let d = p - plane.point;
        Point2::new(d.dot(&u), d.dot(&v))
    };
    let q: Vec<Point2<f64>> = points.iter().map(to2).collect();
    let start2 = start.map(|c| Circle2 {
        center: to2(&c.center),
        radius: c.radius,
    });
    let (c2, cov2) = fit_circle2(&q, start2.as_ref(), sigma, with_covariance)?;
    let center = plane.point + u * c2.center.x + v * c2.center.y;
    let covariance = cov2.map(|c| {
        // center = p + u·cu + v·cv: embed the 2-D block.
        let mut j = DMatrix::zeros(4, 3);
        for k in 0..3 {
            j[(k, 0)] = u[k];
            j[(k, 1)] = v[k];
        }
        j[(3, 2)] = 1.0;
        ParameterCovariance {
            parameters: vec!["center_x", "center_y", "center_z", "radius"],
            matrix: &j * &c.matrix * j.transpose(),
            sigma: c.sigma,
            sigma_given: c.sigma_given,
            dof: c.dof,
        }
    });
    Ok(CircleInPlane {
        circle: Circle {
            center,
            normal: plane.normal,
            radius: c2.radius,
        },
        covariance,
        basis: (u, v),
    })
}

/// One Gauss–Newton step of the in-plane circle fit of `points` projected onto `plane`, from
/// `start` (a circle fitted in a nearby plane). Used to differentiate the fit with respect to the
/// plane: from the optimum for the original plane, the step is first-order exact.
pub(crate) fn circle_in_plane_step(plane: &Plane, points: &[Point3<f64>], start: &Circle) -> Result<Circle> {
    let (u, v) = plane_basis(plane);
    let s = start.center - plane.point;
    let (a0, b0, r0) = (s.dot(&u), s.dot(&v), start.radius);
    let mut jtj = nalgebra::Matrix3::zeros();
    let mut jtr = Vector3::zeros();
    for p in points {
        let d = p - plane.point;
        let (x, y) = (d.dot(&u) - a0, d.dot(&v) - b0);
        let n = x.hypot(y);
        if n == 0.0 {
            continue;
        }
        let row = Vector3::new(-x / n, -y / n, -1.0);
        jtj += row * row.transpose();
        jtr += row * (n - r0);
    }
    let step = jtj
        .cholesky()
        .ok_or_else(|| Error::degenerate("the circle", "the points do not determine a circle"))?
        .solve(&(-jtr));
    Ok(Circle {
        center: plane.point + u * (a0 + step.x) + v * (b0 + step.y),
        normal: plane.normal,
        radius: r0 + step.z,
    })
}

/// The 3-D circle of points: plane, then the in-plane circle; covariance of
/// `(normal, center, radius)` when requested.
fn fit_circle3(
    points: &[Point3<f64>],
    start: Option<&Circle>,
    sigma: Sigma,
    with_covariance: bool,
) -> Result<(Circle, Option<ParameterCovariance>)> {
    let (plane, plane_cov) =
        <Plane as Shape>::refine(points, None, sigma, with_covariance).map_err(|e| rename(e, "the circle's plane"))?;
    let inplane = fit_circle_in_plane(&plane, points, start, sigma, with_covariance)?;
    let circle = inplane.circle;
    let covariance = match (plane_cov, inplane.covariance) {
        (Some(pc), Some(cc)) => Some(combine(&plane, &pc, &circle, &cc, points)?),
        _ => None,
    };
    Ok((circle, covariance))
}

fn rename(e: Error, what: &str) -> Error {
    match e {
        Error::Degenerate { reason, .. } => Error::degenerate(what, reason),
        other => other,
    }
}

/// `Σ(n, c, r) = J_p·Σ_plane·J_pᵀ + Σ_in-plane`, `J_p` by central differences of the whole
/// construction (projection and circle fit) in the plane's tangent parameters `(α, β, δ)`.
fn combine(
    plane: &Plane,
    plane_cov: &ParameterCovariance,
    circle: &Circle,
    circle_cov: &ParameterCovariance,
    points: &[Point3<f64>],
) -> Result<ParameterCovariance> {
    let (u, v) = orthonormal_basis(&plane.normal);
    let theta_cov = crate::measure::frames::plane_tangent_covariance(plane_cov, &u, &v);
    let values = |t: &[f64]| -> Result<DVector<f64>> {
        let moved = crate::measure::frames::perturb_plane(plane, &u, &v, t);
        let c = circle_in_plane_step(&moved, points, circle)?;
        Ok(DVector::from_vec(vec![
            c.normal.x, c.normal.y, c.normal.z, c.center.x, c.center.y, c.center.z, c.radius,
        ]))
    };
    let steps = [1e-6, 1e-6, 1e-4];
    let mut j = DMatrix::zeros(7, 3);
    for k in 0..3 {
        let mut t = [0.0; 3];
        t[k] = steps[k];
        let plus = values(&t)?;
        t[k] = -steps[k];
        let minus = values(&t)?;
        j.set_column(k, &((plus - minus) / (2.0 * steps[k])));
    }
    let tc = DMatrix::from_fn(3, 3, |a, b| theta_cov[(a, b)]);
    let mut m = &j * tc * j.transpose();
    for a in 0..4 {
        for b in 0..4 {
            m[(3 + a, 3 + b)] += circle_cov.matrix[(a, b)];
        }
    }
    let m = (&m + m.transpose()) * 0.5;
    Ok(ParameterCovariance {
        parameters: CIRCLE_PARAMETERS.to_vec(),
        matrix: m,
        sigma: circle_cov.sigma,
        sigma_given: circle_cov.sigma_given,
        dof: circle_cov.dof,
    })
}

impl Shape for Circle {
    /// The radius less the tip radius (a section of a boss or pin probed from outside).
    fn compensate_tip(&self, tip_radius: f64, _outward: Option<&Vector3<f64>>) -> Result<Self> {
        Ok(Circle {
            radius: crate::measure::fit::compensated_radius("circle", self.radius, tip_radius)?,
            ..*self
        })
    }

    const NAME: &'static str = "circle";
    const MIN_POINTS: usize = 3;
    const NUM_PARAMS: usize = 6;

    fn estimate(points: &[Point3<f64>]) -> Result<Self> {
        let plane = plane::fit_closed_form(points)?.plane;
        let (u, v) = plane_basis(&plane);
        let q: Vec<Point2<f64>> = points
            .iter()
            .map(|p| {
                let d = p - plane.point;
                Point2::new(d.dot(&u), d.dot(&v))
            })
            .collect();
        let (c, q) = check_2d(&q)?;
        let (a, r) = algebraic2(&q)?;
        let a = c + a;
        Ok(Circle {
            center: plane.point + u * a.x + v * a.y,
            normal: plane.normal,
            radius: r,
        })
    }

    fn refine(
        points: &[Point3<f64>],
        start: Option<&Self>,
        sigma: Sigma,
        with_covariance: bool,
    ) -> Result<(Self, Option<ParameterCovariance>)> {
        fit_circle3(points, start, sigma, with_covariance)
    }

    /// The in-plane radial residual.
    fn residual(&self, p: &Point3<f64>) -> f64 {
        self.radial_residual(p)
    }

    /// The 3-D distance from the circle.
    fn outlier_distance(&self, p: &Point3<f64>) -> f64 {
        self.distance(p)
    }

    fn arc_coverage(&self, points: &[Point3<f64>]) -> Option<f64> {
        Some(self.coverage(points))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::fit::testing::*;
    use crate::measure::fit::{FitOptions, angle_between_lines, fit};
    use crate::solve::check_jacobian;

    #[test]
    fn jacobian_matches_finite_differences() {
        let q = vec![
            Vector2::new(10.0, 2.0),
            Vector2::new(-4.0, 8.0),
            Vector2::new(0.5, -7.0),
        ];
        let p = Circle2Problem { q: &q };
        assert!(check_jacobian(&p, &DVector::from_vec(vec![0.3, -0.2, 9.0])).is_within(1e-6));
    }

    fn ring(r: &mut rand_chacha::ChaCha8Rng, truth: &Circle, n: usize, arc_deg: f64, sigma: f64) -> Vec<Point3<f64>> {
        let (u, v) = orthonormal_basis(&truth.normal);
        let start = uniform(r, 0.0, 360.0);
        (0..n)
            .map(|_| {
                let t = (start + uniform(r, 0.0, arc_deg)).to_radians();
                truth.center + (u * t.cos() + v * t.sin()) * truth.radius + noise(r, sigma)
            })
            .collect()
    }

    #[test]
    fn noisy_circles_have_consistent_covariance() {
        // χ² of the 6 free parameters (normal tilt 2, centre 3, radius 1): mean 6.
        let mut r = rng(31);
        let (mut chi2, trials) = (0.0, 300);
        for _ in 0..trials {
            let truth = Circle {
                center: Point3::from(noise(&mut r, 300.0)),
                normal: unit(&mut r),
                radius: uniform(&mut r, 20.0, 60.0),
            };
            let pts = ring(&mut r, &truth, 20, 270.0, 0.05);
            let f = fit::<Circle>(
                &pts,
                &FitOptions {
                    sigma: Some(0.05),
                    ..Default::default()
                },
            )
            .unwrap();
            assert!(angle_between_lines(&f.shape.normal, &truth.normal).to_degrees() < 0.5);
            let cov = f.covariance.unwrap();
            let n = if f.shape.normal.dot(&truth.normal) < 0.0 {
                -truth.normal
            } else {
                truth.normal
            };
            let e = DVector::from_vec(vec![
                n.x - f.shape.normal.x,
                n.y - f.shape.normal.y,
                n.z - f.shape.normal.z,
                truth.center.x - f.shape.center.x,
                truth.center.y - f.shape.center.y,
                truth.center.z - f.shape.center.z,
                truth.radius - f.shape.radius,
            ]);
            // The covariance has rank 6 (unit normal): use the pseudo-inverse.
            let pinv = cov.matrix.clone().pseudo_inverse(1e-12 * cov.matrix.norm()).unwrap();
            chi2 += e.dot(&(&pinv * &e));
        }
        let mean = chi2 / trials as f64;
        eprintln!("{}: mean χ² = {mean:.3}", module_path!());
        assert!((mean - 6.0).abs() < 0.6, "mean χ² = {mean}");
    }

    #[test]
    fn collinear_points_and_short_arcs_are_refused() {
        let line: Vec<Point3<f64>> = (0..5).map(|i| Point3::new(i as f64, 0.0, 0.0)).collect();
        assert!(fit::<Circle>(&line, &FitOptions::default()).is_err());
        let mut r = rng(2);
        let truth = Circle {
            center: Point3::new(10.0, 20.0, 30.0),
            normal: Vector3::z(),
            radius: 40.0,
        };
        let pts = ring(&mut r, &truth, 15, 15.0, 0.01);
        let e = fit::<Circle>(&pts, &FitOptions::default()).unwrap_err();
        assert!(e.to_string().contains("arc"), "{e}");
    }
}
