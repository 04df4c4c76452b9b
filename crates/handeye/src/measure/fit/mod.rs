//! Orthogonal-distance least-squares fits of probe points: plane, line, sphere, circle in 3-D,
//! cylinder, cone.
//!
//! Every fit minimises the sum of squared **orthogonal** distances from the points to the shape
//! (the metrology definition, ISO 10360-6 / ASME B89.4.10, the one the NIST reference fits use).
//! The plane and the line have closed forms (the centred scatter matrix's eigenvectors are the
//! optimum); the sphere, the circle, the cylinder and the cone start from a closed form and are
//! refined by the crate's Levenberg–Marquardt solver.
//!
//! [`fit`] returns a [`Fit`]: the shape, a signed residual for every point, RMS and maximum
//! residual over the points used, and the parameter covariance `σ²·(JᵀJ)⁻¹` (`J` the Jacobian of
//! the orthogonal distances at the solution), with `σ` estimated from the residuals
//! (`σ̂² = Σr²/(m − n)`) or given ([`FitOptions::sigma`], such as a probe's 0.05 mm). The
//! covariance is written in ambient coordinates ([`ParameterCovariance`]): a unit direction has a
//! rank-2 3×3 block, so the matrix is singular by construction.
//!
//! With [`FitOptions::robust`] outliers are rejected first ([`crate::measure::reject`]) and the fit
//! and its covariance use the remaining points; [`Fit::rejected`] lists the others.
//!
//! Degenerate input (too few points, collinear points for a plane, coplanar points for a sphere,
//! an arc too short for a circle or a cylinder) is refused with [`crate::Error::Degenerate`] and
//! the reason.

pub mod circle;
pub mod cone;
pub mod cylinder;
pub mod line;
mod moments;
pub mod plane;
pub(crate) mod shape;
pub mod sphere;

use nalgebra::{Matrix3, Point3, SymmetricEigen, Vector3};

use crate::error::{Error, InputError, Result};
use crate::io::transform_file::MAX_LENGTH_MM;
use crate::measure::reject::{self, RobustOptions};
use crate::solve::{self, DenseSolution, Problem, ResidualScale, Termination};

pub use circle::{Circle, Circle2};
pub use cone::Cone;
pub use cylinder::Cylinder;
pub use line::Line;
pub use plane::Plane;
pub use shape::{ParameterCovariance, Shape, Sigma};
pub use sphere::Sphere;

/// `true` for covariance parameters that are lengths (centres, points, offsets, radii,
/// distances), `false` for unit-vector components (`normal_*`, `direction_*`,
/// `axis_direction_*`) and angles (`half_angle`, rad).
pub fn is_length_parameter(name: &str) -> bool {
    !(name.starts_with("normal") || name.contains("direction") || name.contains("angle"))
}

/// The residual variance for `m` residuals and `n` parameters with sum of squares `ssq`:
/// `(σ², dof, given)`, or `None` when it cannot be estimated (no redundancy).
pub(crate) fn residual_variance(sigma: Sigma, ssq: f64, m: usize, n: usize) -> Option<(f64, usize, bool)> {
    let dof = m.saturating_sub(n);
    match sigma {
        Sigma::Given(s) => Some((s * s, dof, true)),
        Sigma::Estimated if dof == 0 => None,
        Sigma::Estimated => Some((ssq / dof as f64, dof, false)),
    }
}

/// Run the Levenberg–Marquardt solver for a fit and require convergence. `Stalled` (no further
/// decrease possible at rounding level) counts as converged.
pub(crate) fn solve_fit<P: Problem>(problem: &P, x0: P::Params, what: &str) -> Result<DenseSolution<P::Params>> {
    let solution = solve::minimize(problem, x0, &solve::Options::default())?;
    match solution.termination {
        t if t.is_converged() => Ok(solution),
        Termination::Stalled => Ok(solution),
        _ => Err(Error::degenerate(
            what,
            format!(
                "the least-squares iteration did not converge in {} steps (the points may not determine it)",
                solution.iterations
            ),
        )),
    }
}

/// The covariance of an LM fit in its tangent coordinates, `σ²·(JᵀJ)⁻¹` from the solver, named
/// `parameters`; `None` when σ is estimated and there is no redundancy.
pub(crate) fn solver_covariance<X>(
    solution: &DenseSolution<X>,
    sigma: Sigma,
    parameters: Vec<&'static str>,
) -> Result<Option<ParameterCovariance>> {
    let m = solution.residuals.len();
    let n = solution.num_free();
    let scale = match sigma {
        Sigma::Given(s) => ResidualScale::Known(s),
        Sigma::Estimated if m <= n => return Ok(None),
        Sigma::Estimated => ResidualScale::Estimated,
    };
    let c = solution.covariance(scale)?;
    Ok(Some(ParameterCovariance {
        parameters,
        matrix: c.matrix,
        sigma: c.sigma2.sqrt(),
        sigma_given: sigma.given().is_some(),
        dof: c.dof,
    }))
}

/// Spreads (RMS, along a principal axis of the points) below this fraction of the largest are
/// rounding, not data: the scatter's eigenvalues are accurate to about `ε·λ₁`, i.e. spreads to
/// about `√ε ≈ 1.5e-8` of the largest, so exactly collinear or coplanar points computed in
/// floating point show spreads of that order.
pub(crate) const FLAT_RATIO: f64 = 1e-6;

/// Default of [`FitOptions::min_arc_deg`]: circles and cylinders whose points cover a shorter
/// arc around the axis are refused.
pub const DEFAULT_MIN_ARC_DEG: f64 = 30.0;

/// Options of [`fit`].
#[derive(Debug, Clone, PartialEq)]
pub struct FitOptions {
    /// Known standard deviation of the point noise (mm); `None` estimates it from the residuals.
    pub sigma: Option<f64>,
    /// Reject outliers first (RANSAC start, then iterative reweighting).
    pub robust: Option<RobustOptions>,
    /// Smallest arc (degrees) the points of a circle or cylinder must cover around its axis
    /// (default [`DEFAULT_MIN_ARC_DEG`]); the centre of a shorter arc is barely determined.
    pub min_arc_deg: f64,
    /// Radius (mm) of the probe's ball tip when the points are the ball's centres, as trackers
    /// report them (0: the points are on the surface). The fit is made to the centres and the
    /// surface is then moved by the radius **against its outward normal**, towards the material
    /// ([`Shape::compensate_tip`]): a plane towards the side opposite [`FitOptions::outward`],
    /// a sphere, cylinder, circle or cone towards its axis or centre (a boss, a ball, a pin
    /// probed from outside). For a bore or a hole probed from inside, give a negative radius.
    pub tip_radius: f64,
    /// For a plane: a direction (roughly) out of the material, towards the side the probe was
    /// on. The plane's normal is turned to it, and a tip radius needs it.
    pub outward: Option<Vector3<f64>>,
}

impl FitOptions {
    /// The options a user gives a fit or a frame (`handeye fit`, `frame`, the Python package):
    /// σ in mm (`None`: estimated), outlier rejection at `robust_threshold` σ when given, the
    /// smallest arc of a circle or cylinder in degrees, the probe's tip radius in mm.
    pub fn probe(sigma: Option<f64>, robust_threshold: Option<f64>, min_arc_deg: f64, tip_radius: f64) -> Self {
        Self {
            sigma,
            robust: robust_threshold.map(|threshold| RobustOptions {
                threshold,
                ..RobustOptions::default()
            }),
            min_arc_deg,
            tip_radius,
            outward: None,
        }
    }
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            sigma: None,
            robust: None,
            min_arc_deg: DEFAULT_MIN_ARC_DEG,
            tip_radius: 0.0,
            outward: None,
        }
    }
}

/// Largest probe tip radius accepted, mm.
pub const MAX_TIP_RADIUS_MM: f64 = 100.0;

/// Refuse a tip radius that is not finite or beyond ±[`MAX_TIP_RADIUS_MM`].
pub fn check_tip_radius(radius: f64) -> Result<()> {
    if radius.is_finite() && radius.abs() <= MAX_TIP_RADIUS_MM {
        return Ok(());
    }
    Err(InputError::new(format!(
        "the probe tip radius must be a finite length of at most {MAX_TIP_RADIUS_MM} mm, got {radius}"
    ))
    .item("tip_radius")
    .into())
}

/// The surface's outward side for [`FitOptions::outward`]: a finite, non-zero direction.
fn check_outward(outward: &Vector3<f64>) -> Result<Vector3<f64>> {
    let n = outward.norm();
    if n.is_finite() && n > 0.0 {
        return Ok(outward / n);
    }
    Err(InputError::new(format!(
        "the outward direction must be a finite non-zero vector, got {:?}",
        outward.as_slice()
    ))
    .item("outward")
    .into())
}

/// A radius moved by the tip compensation, refused when it does not stay positive.
pub(crate) fn compensated_radius(what: &str, radius: f64, tip_radius: f64) -> Result<f64> {
    let r = radius - tip_radius;
    if r > 0.0 {
        return Ok(r);
    }
    Err(Error::degenerate(
        format!("the {what}"),
        format!(
            "the ball centres lie on a {what} of radius {radius:.4} mm, not more than the tip radius {tip_radius} mm: \
             for a bore or a hole probed from inside give the tip radius as a negative number"
        ),
    ))
}

impl FitOptions {
    /// Default options with a known point σ (mm).
    pub fn with_sigma(sigma: f64) -> Self {
        Self {
            sigma: Some(sigma),
            ..Self::default()
        }
    }
}

/// A fitted shape with its residuals and uncertainty.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit<S> {
    /// The shape.
    pub shape: S,
    /// Signed orthogonal residual of every input point, in input order (rejected points too):
    /// see [`Shape::residual`].
    pub residuals: Vec<f64>,
    /// `inliers[i]` is `false` for a point rejected as an outlier.
    pub inliers: Vec<bool>,
    /// RMS of the residuals of the points used.
    pub rms: f64,
    /// Largest absolute residual of the points used.
    pub max_residual: f64,
    /// Parameter covariance; `None` when σ is estimated and there is no redundancy (as many
    /// residuals as parameters).
    pub covariance: Option<ParameterCovariance>,
}

impl<S> Fit<S> {
    /// Indices of the rejected points.
    pub fn rejected(&self) -> Vec<usize> {
        (0..self.inliers.len()).filter(|&i| !self.inliers[i]).collect()
    }

    /// Number of points used.
    pub fn num_used(&self) -> usize {
        self.inliers.iter().filter(|&&b| b).count()
    }
}

/// Fit a shape to points (millimetres): see the module documentation. With a tip radius
/// ([`FitOptions::tip_radius`]) the residuals, RMS and covariance are those of the ball centres
/// against the surface through them; the returned shape is the compensated surface.
pub fn fit<S: Shape>(points: &[Point3<f64>], options: &FitOptions) -> Result<Fit<S>> {
    let sigma = Sigma::from_option(options.sigma);
    sigma.validate()?;
    check_tip_radius(options.tip_radius)?;
    check_finite(points)?;
    enough_points::<S>(points.len())?;
    let inliers = match &options.robust {
        Some(r) => reject::inliers::<S>(points, sigma, r)?,
        None => vec![true; points.len()],
    };
    // Without rejection every point is used: no copy.
    let used: std::borrow::Cow<[Point3<f64>]> = if inliers.iter().all(|&k| k) {
        std::borrow::Cow::Borrowed(points)
    } else {
        std::borrow::Cow::Owned(
            points
                .iter()
                .zip(&inliers)
                .filter(|(_, keep)| **keep)
                .map(|(p, _)| *p)
                .collect(),
        )
    };
    let start = if options.robust.is_some() {
        Some(S::estimate(&used)?)
    } else {
        None
    };
    let (shape, covariance) = S::refine(&used, start.as_ref(), sigma, true)?;
    check_arc(&shape, &used, options.min_arc_deg)?;
    let shape = match options.outward {
        Some(o) => shape.orient(&check_outward(&o)?)?,
        None => shape,
    };
    let mut result = finish(shape, points, inliers, covariance);
    if options.tip_radius != 0.0 {
        // Residuals and covariance stay those of the ball centres (a constant offset changes
        // neither); only the surface moves.
        result.shape = result
            .shape
            .compensate_tip(options.tip_radius, options.outward.as_ref())?;
    }
    Ok(result)
}

/// Refuse a circle or cylinder whose points cover less than `min_arc_deg` around its axis.
pub(crate) fn check_arc<S: Shape>(shape: &S, points: &[Point3<f64>], min_arc_deg: f64) -> Result<()> {
    if !(min_arc_deg.is_finite() && (0.0..=360.0).contains(&min_arc_deg)) {
        return Err(InputError::new(format!(
            "the minimum arc must be between 0° and 360°, got {min_arc_deg}°"
        ))
        .item("min_arc_deg")
        .into());
    }
    if let Some(coverage) = shape.arc_coverage(points) {
        let deg = coverage.to_degrees();
        if deg < min_arc_deg {
            return Err(Error::degenerate(
                format!("the {}", S::NAME),
                format!(
                    "the points cover only a {deg:.1}° arc around its axis (at least {min_arc_deg}° is needed): the \
                     centre and radius of so short an arc are barely determined; probe around more of the {}",
                    S::NAME
                ),
            ));
        }
    }
    Ok(())
}

/// Assemble a [`Fit`] from a shape and the points.
pub(crate) fn finish<S: Shape>(
    shape: S,
    points: &[Point3<f64>],
    inliers: Vec<bool>,
    covariance: Option<ParameterCovariance>,
) -> Fit<S> {
    let residuals: Vec<f64> = points.iter().map(|p| shape.residual(p)).collect();
    let used = residuals.iter().zip(&inliers).filter(|(_, k)| **k).map(|(r, _)| *r);
    let (mut ssq, mut max, mut n) = (0.0, 0.0_f64, 0usize);
    for r in used {
        ssq += r * r;
        max = max.max(r.abs());
        n += 1;
    }
    Fit {
        shape,
        residuals,
        inliers,
        rms: if n > 0 { (ssq / n as f64).sqrt() } else { 0.0 },
        max_residual: max,
        covariance,
    }
}

/// Refuse non-finite coordinates and coordinates beyond ±[`MAX_LENGTH_MM`] (10 km), whose
/// squares would overflow the scatter sums (points read from files are already checked).
pub(crate) fn check_finite(points: &[Point3<f64>]) -> Result<()> {
    let bad = |v: &f64| !(v.is_finite() && v.abs() <= MAX_LENGTH_MM);
    match points.iter().position(|p| p.iter().any(bad)) {
        Some(i) => Err(InputError::new(format!(
            "a coordinate is not finite or beyond ±1e7 mm (10 km): {:?}",
            points[i].coords.as_slice()
        ))
        .item(format!("point {}", i + 1))
        .help("check the points' numbers and unit")
        .into()),
        None => Ok(()),
    }
}

/// Refuse fewer points than the shape needs.
pub(crate) fn enough_points<S: Shape>(n: usize) -> Result<()> {
    if n < S::MIN_POINTS {
        return Err(Error::degenerate(
            format!("the {}", S::NAME),
            format!(
                "{n} point{} given; a {} needs at least {}{}",
                if n == 1 { " is" } else { "s are" },
                S::NAME,
                S::MIN_POINTS,
                S::MIN_POINTS_REASON
            ),
        ));
    }
    Ok(())
}

/// Centroid and centred scatter matrix `Σ (p − c)(p − c)ᵀ` (two passes, so large offsets do
/// not cost precision).
pub(crate) fn centroid_scatter(points: &[Point3<f64>]) -> (Point3<f64>, Matrix3<f64>) {
    let n = points.len().max(1) as f64;
    let c = points.iter().fold(Vector3::zeros(), |acc, p| acc + p.coords) / n;
    // Accumulate per block to keep the rounding error of very long sums small.
    let mut total = Matrix3::zeros();
    for chunk in points.chunks(4096) {
        let mut s = Matrix3::zeros();
        for p in chunk {
            let d = p.coords - c;
            s += d * d.transpose();
        }
        total += s;
    }
    (Point3::from(c), total)
}

/// Eigen-decomposition of a symmetric 3×3 matrix with eigenvalues sorted **descending**
/// (nalgebra returns them unsorted): `(values, vectors as columns)`.
pub(crate) fn sorted_eigen(m: &Matrix3<f64>) -> (Vector3<f64>, Matrix3<f64>) {
    let e = SymmetricEigen::new(*m);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| e.eigenvalues[b].total_cmp(&e.eigenvalues[a]));
    let values = Vector3::new(
        e.eigenvalues[order[0]],
        e.eigenvalues[order[1]],
        e.eigenvalues[order[2]],
    );
    let vectors = Matrix3::from_columns(&[
        e.eigenvectors.column(order[0]).into_owned(),
        e.eigenvectors.column(order[1]).into_owned(),
        e.eigenvectors.column(order[2]).into_owned(),
    ]);
    (values, vectors)
}

/// Angle (rad) between two directions, `atan2(|a × b|, a · b)` (accurate for tiny angles).
pub fn angle_between_directions(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}

/// Angle (rad) between two lines (directions up to sign), in `[0, π/2]`.
pub fn angle_between_lines(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b).abs())
}

/// Two unit vectors `(u, v)` completing the unit vector `n` to a right-handed basis `(u, v, n)`.
pub fn orthonormal_basis(n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    // Pick the axis least aligned with n for a well-conditioned cross product.
    let a = if n.x.abs() <= n.y.abs() && n.x.abs() <= n.z.abs() {
        Vector3::x()
    } else if n.y.abs() <= n.z.abs() {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let u = a.cross(n).normalize();
    let v = n.cross(&u);
    (u, v)
}

/// Angular coverage (rad) of points around an axis: 2π minus the largest empty gap between the
/// points' angles about the axis (through `center`, direction `axis`, with in-plane basis
/// `u`, `v`). A full circle gives close to 2π, points all within a 20° arc give at most 20°.
pub fn arc_coverage(points: &[Point3<f64>], center: &Point3<f64>, u: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
    let mut angles: Vec<f64> = points
        .iter()
        .map(|p| {
            let d = p - center;
            d.dot(v).atan2(d.dot(u))
        })
        .collect();
    if angles.len() < 2 {
        return 0.0;
    }
    angles.sort_by(f64::total_cmp);
    let two_pi = 2.0 * std::f64::consts::PI;
    let mut gap = angles[0] + two_pi - angles[angles.len() - 1];
    for w in angles.windows(2) {
        gap = gap.max(w[1] - w[0]);
    }
    two_pi - gap
}

#[cfg(test)]
pub(crate) mod testing {
    //! Seeded synthetic data for the fit tests.
    use nalgebra::Vector3;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    pub fn rng(seed: u64) -> ChaCha8Rng {
        ChaCha8Rng::seed_from_u64(seed)
    }

    /// Standard normal by Box–Muller.
    pub fn normal(rng: &mut ChaCha8Rng) -> f64 {
        let (u1, u2): (f64, f64) = (rng.random::<f64>().max(1e-300), rng.random());
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }

    /// Isotropic Gaussian noise of standard deviation `sigma` per coordinate.
    pub fn noise(rng: &mut ChaCha8Rng, sigma: f64) -> Vector3<f64> {
        Vector3::new(normal(rng), normal(rng), normal(rng)) * sigma
    }

    /// A uniformly random unit vector.
    pub fn unit(rng: &mut ChaCha8Rng) -> Vector3<f64> {
        loop {
            let v = Vector3::new(normal(rng), normal(rng), normal(rng));
            if v.norm() > 1e-6 {
                return v.normalize();
            }
        }
    }

    pub fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * rng.random::<f64>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angles_are_accurate_for_tiny_values() {
        let a = Vector3::new(1.0, 0.0, 0.0);
        let b = Vector3::new(1.0, 1e-12, 0.0);
        assert!((angle_between_directions(&a, &b) - 1e-12).abs() < 1e-24);
        assert!((angle_between_lines(&a, &(-b)) - 1e-12).abs() < 1e-20);
    }

    #[test]
    fn basis_is_orthonormal_and_right_handed() {
        for n in [
            Vector3::x(),
            Vector3::y(),
            -Vector3::z(),
            Vector3::new(1.0, 2.0, -3.0).normalize(),
        ] {
            let (u, v) = orthonormal_basis(&n);
            assert!(u.dot(&n).abs() < 1e-15 && v.dot(&n).abs() < 1e-15 && u.dot(&v).abs() < 1e-15);
            assert!((u.cross(&v) - n).norm() < 1e-15);
        }
    }

    #[test]
    fn arc_coverage_of_a_short_arc_and_a_full_circle() {
        let pts = |from: f64, to: f64, n: usize| -> Vec<Point3<f64>> {
            (0..n)
                .map(|i| {
                    let t = (from + (to - from) * i as f64 / (n - 1) as f64).to_radians();
                    Point3::new(t.cos(), t.sin(), 0.0)
                })
                .collect()
        };
        let c = Point3::origin();
        let (u, v) = (Vector3::x(), Vector3::y());
        assert!((arc_coverage(&pts(170.0, 190.0, 7), &c, &u, &v).to_degrees() - 20.0).abs() < 1e-9);
        assert!((arc_coverage(&pts(0.0, 350.0, 36), &c, &u, &v).to_degrees() - 350.0).abs() < 1e-9);
    }

    #[test]
    fn tip_radius_moves_each_surface_against_its_outward_normal() {
        use std::f64::consts::TAU;
        let r = 3.0;
        let opts = |outward: Option<Vector3<f64>>| FitOptions {
            tip_radius: r,
            outward,
            ..FitOptions::default()
        };
        let grid = |f: &dyn Fn(f64, f64) -> Point3<f64>| -> Vec<Point3<f64>> {
            (0..8)
                .flat_map(|i| (0..5).map(move |j| (i, j)))
                .map(|(i, j)| f(i as f64 / 8.0, j as f64 / 4.0))
                .collect()
        };
        // Plane z = 10, the probe above it (outward +z): ball centres at z = 13.
        let pts = grid(&|u, v| Point3::new(100.0 * u, 60.0 * v, 10.0 + r));
        let p = fit::<Plane>(&pts, &opts(Some(Vector3::new(0.1, 0.0, 1.0))))
            .unwrap()
            .shape;
        assert!(
            (p.normal - Vector3::z()).norm() < 1e-12 && (p.point.z - 10.0).abs() < 1e-12,
            "{p:?}"
        );
        // The probe below it (outward −z): ball centres at z = 7, the normal turned to −z.
        let pts = grid(&|u, v| Point3::new(100.0 * u, 60.0 * v, 10.0 - r));
        let p = fit::<Plane>(&pts, &opts(Some(-Vector3::z()))).unwrap().shape;
        assert!(
            (p.normal + Vector3::z()).norm() < 1e-12 && (p.point.z - 10.0).abs() < 1e-12,
            "{p:?}"
        );
        // Without an outward side a plane cannot be compensated (exit 2).
        assert_eq!(fit::<Plane>(&pts, &opts(None)).unwrap_err().exit_code(), 2);
        // Sphere of radius 20 probed from outside: centres on radius 23.
        let c = Point3::new(5.0, -7.0, 30.0);
        let pts = grid(&|u, v| {
            let (t, z) = (TAU * u, 0.9 * (2.0 * v - 1.0));
            c + Vector3::new(t.cos() * (1.0 - z * z).sqrt(), t.sin() * (1.0 - z * z).sqrt(), z) * (20.0 + r)
        });
        let sph = fit::<Sphere>(&pts, &opts(None)).unwrap().shape;
        assert!(
            (sph.radius - 20.0).abs() < 1e-9 && (sph.center - c).norm() < 1e-9,
            "{sph:?}"
        );
        // Cylinder of radius 25 (a boss): centres on radius 28; a bore of radius 25 probed from
        // inside: centres on radius 22, tip radius given negative.
        for (centres, tip) in [(25.0 + r, r), (25.0 - r, -r)] {
            let pts = grid(&|u, v| Point3::new(centres * (TAU * u).cos(), centres * (TAU * u).sin(), 40.0 * v));
            let o = FitOptions {
                tip_radius: tip,
                ..FitOptions::default()
            };
            let cyl = fit::<Cylinder>(&pts, &o).unwrap().shape;
            assert!((cyl.radius - 25.0).abs() < 1e-9, "{cyl:?}");
        }
        // Circle of radius 15: centres on radius 18.
        let pts: Vec<Point3<f64>> = (0..12)
            .map(|i| {
                Point3::new(
                    18.0 * (TAU * i as f64 / 12.0).cos(),
                    18.0 * (TAU * i as f64 / 12.0).sin(),
                    2.0,
                )
            })
            .collect();
        assert!((fit::<Circle>(&pts, &opts(None)).unwrap().shape.radius - 15.0).abs() < 1e-9);
        // Cone (axis z through the origin, half angle 20°, distance 10): centres on the cone
        // offset outward by r, i.e. distance 13 with the same axis and angle.
        let psi = 20f64.to_radians();
        let pts = grid(&|u, v| {
            let h = 30.0 * v;
            let rho = (10.0 + r) / psi.cos() + h * psi.tan();
            Point3::new(rho * (TAU * u).cos(), rho * (TAU * u).sin(), h)
        });
        let cone = fit::<Cone>(&pts, &opts(None)).unwrap().shape;
        let truth = Cone {
            axis_point: Point3::origin(),
            axis_direction: Vector3::z(),
            distance: 10.0,
            half_angle: psi,
        };
        // The compensated cone is the true one: the same radius at every height.
        for h in [0.0, 15.0, 30.0] {
            let at = |k: &Cone| {
                let t = (Point3::new(0.0, 0.0, h) - k.axis_point).dot(&k.axis_direction);
                k.radius_at_axis_point() + t * k.half_angle.tan()
            };
            assert!((at(&cone) - at(&truth)).abs() < 1e-7, "{cone:?}");
        }
        // A line is not a surface.
        let line: Vec<Point3<f64>> = (0..5).map(|i| Point3::new(i as f64, 0.0, 0.0)).collect();
        assert_eq!(fit::<Line>(&line, &opts(None)).unwrap_err().exit_code(), 2);
    }

    #[test]
    fn sorted_eigen_is_descending() {
        let m = Matrix3::from_diagonal(&Vector3::new(1.0, 3.0, 2.0));
        let (values, vectors) = sorted_eigen(&m);
        assert_eq!(values, Vector3::new(3.0, 2.0, 1.0));
        assert!((vectors.column(0).abs() - Vector3::y()).norm() < 1e-15);
    }
}
