//! Cylinder fit: a search over axis directions for the start, then geometric
//! Levenberg–Marquardt.
//!
//! **Start.** For a candidate axis direction `w`, the points projected onto the plane ⊥ `w` lie
//! on a circle if `w` is the axis; Kåsa's algebraic circle fit of the projections gives a centre,
//! a radius and an algebraic error `E(w)` (Eberly's formulation of the cylinder fit). `E` is
//! evaluated on about 400 directions spread evenly over the hemisphere (and the three principal
//! axes of the points); the best few local minima start the refinement, and the one with the
//! lowest orthogonal-distance cost wins. The moments of the points up to order 4 are computed
//! once, so each direction costs O(1) whatever the number of points.
//!
//! **Refinement.** The parameters are a point `p₀` on the axis (kept the axis point nearest the
//! centroid of the data, which the fit centres on), the unit direction `a` and the radius `r`;
//! the residual of point `i` is `ρᵢ − r`, `ρᵢ = |wᵢ|`, `wᵢ = dᵢ − (dᵢ·a)·a`, `dᵢ = qᵢ − p₀`. With
//! `u`, `v` completing `a`, the tangent step is `(α, β, μ, ν, δr)`: `a' = normalize(a + α·u + β·v)`,
//! `p₀' = p₀ + μ·u + ν·v` (then slid along `a'` back to the point nearest the centroid, which
//! changes no residual), `r' = r + δr`. Jacobian row:
//! `[−(dᵢ·a)(wᵢ·u)/ρᵢ, −(dᵢ·a)(wᵢ·v)/ρᵢ, −(wᵢ·u)/ρᵢ, −(wᵢ·v)/ρᵢ, −1]`.
//!
//! The covariance `σ²·(JᵀJ)⁻¹` (solver) is mapped to ambient coordinates
//! `(axis_direction xyz, axis_point xyz, radius)` (rank 5).

use nalgebra::{DMatrix, DVector, Point3, Vector3};

use crate::error::{Error, Result};
use crate::measure::fit::moments::Moments;
use crate::measure::fit::plane::canonical_sign;
use crate::measure::fit::{
    FLAT_RATIO, ParameterCovariance, Shape, Sigma, arc_coverage, centroid_scatter, orthonormal_basis, solve_fit,
    solver_covariance, sorted_eigen,
};
use crate::solve::Problem;

/// A cylinder: the axis line and the radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cylinder {
    /// A point on the axis (for a fit: the axis point nearest the centroid of the points).
    pub axis_point: Point3<f64>,
    /// Unit axis direction (for a fit: largest component positive).
    pub axis_direction: Vector3<f64>,
    /// Radius.
    pub radius: f64,
}

/// Names of the covariance parameters of a cylinder.
pub const CYLINDER_PARAMETERS: [&str; 7] = [
    "axis_direction_x",
    "axis_direction_y",
    "axis_direction_z",
    "axis_point_x",
    "axis_point_y",
    "axis_point_z",
    "radius",
];

impl Cylinder {
    /// Distance of `p` from the axis.
    pub fn axis_distance(&self, p: &Point3<f64>) -> f64 {
        (p - self.axis_point).cross(&self.axis_direction).norm()
    }

    /// Signed distance of `p` from the surface (positive outside).
    pub fn signed_distance(&self, p: &Point3<f64>) -> f64 {
        self.axis_distance(p) - self.radius
    }

    /// Angular coverage (rad) of points around the axis.
    pub fn coverage(&self, points: &[Point3<f64>]) -> f64 {
        let (u, v) = orthonormal_basis(&self.axis_direction);
        arc_coverage(points, &self.axis_point, &u, &v)
    }
}

/// The state of the iteration (centred coordinates).
#[derive(Debug, Clone)]
struct State {
    p0: Vector3<f64>,
    a: Vector3<f64>,
    r: f64,
}

struct CylinderProblem<'a> {
    q: &'a [Vector3<f64>],
}

impl Problem for CylinderProblem<'_> {
    type Params = State;

    fn num_params(&self) -> usize {
        5
    }
    fn num_residuals(&self) -> usize {
        self.q.len()
    }
    fn residuals(&self, x: &State, r: &mut DVector<f64>) {
        for (i, q) in self.q.iter().enumerate() {
            let d = q - x.p0;
            r[i] = (d - x.a * d.dot(&x.a)).norm() - x.r;
        }
    }
    fn jacobian(&self, x: &State, j: &mut DMatrix<f64>) {
        let (u, v) = orthonormal_basis(&x.a);
        for (i, q) in self.q.iter().enumerate() {
            let d = q - x.p0;
            let t = d.dot(&x.a);
            let w = d - x.a * t;
            let rho = w.norm();
            if rho > 0.0 {
                let (wu, wv) = (w.dot(&u) / rho, w.dot(&v) / rho);
                j[(i, 0)] = -t * wu;
                j[(i, 1)] = -t * wv;
                j[(i, 2)] = -wu;
                j[(i, 3)] = -wv;
            }
            j[(i, 4)] = -1.0;
        }
    }
    fn retract(&self, x: &State, delta: &DVector<f64>) -> State {
        let (u, v) = orthonormal_basis(&x.a);
        let a = (x.a + u * delta[0] + v * delta[1]).normalize();
        let p = x.p0 + u * delta[2] + v * delta[3];
        State {
            p0: p - a * p.dot(&a),
            a,
            r: x.r + delta[4],
        }
    }
    fn parameter_name(&self, index: usize) -> String {
        ["axis_tilt_u", "axis_tilt_v", "axis_shift_u", "axis_shift_v", "radius"][index].to_string()
    }
}

impl Moments {
    /// Kåsa's circle of the points projected onto the plane ⊥ `w` (through the centroid):
    /// `(centre, radius, algebraic error Σ(|s|² − 2c·s − k)²)`. With `s = (u·q, v·q)`, `Σs = 0`,
    /// `A = Σssᵀ`, `g = Σ|s|²s`: `c = A⁻¹g/2`, `k = Σ|s|²/N`, error `Σ|s|⁴ − 2c·g − k·Σ|s|²`.
    fn circle(&self, w: &Vector3<f64>) -> Option<(Vector3<f64>, f64, f64)> {
        let (u, v) = orthonormal_basis(w);
        let (u, v, w) = ([u.x, u.y, u.z], [v.x, v.y, v.z], [w.x, w.y, w.z]);
        let mut p = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                p[i][j] = if i == j { 1.0 } else { 0.0 } - w[i] * w[j];
            }
        }
        let (mut auu, mut auv, mut avv, mut b_sum) = (0.0, 0.0, 0.0, 0.0);
        let (mut gu, mut gv, mut h) = (0.0, 0.0, 0.0);
        for i in 0..3 {
            for j in 0..3 {
                let m2 = self.m2[i][j];
                auu += u[i] * u[j] * m2;
                auv += u[i] * v[j] * m2;
                avv += v[i] * v[j] * m2;
                b_sum += p[i][j] * m2;
                for k in 0..3 {
                    let pm3 = p[i][j] * self.m3[i][j][k];
                    gu += pm3 * u[k];
                    gv += pm3 * v[k];
                    for l in 0..3 {
                        h += p[i][j] * p[k][l] * self.m4[i][j][k][l];
                    }
                }
            }
        }
        let det = auu * avv - auv * auv;
        if det.is_nan() || det <= 0.0 {
            return None;
        }
        let cu = 0.5 * (avv * gu - auv * gv) / det;
        let cv = 0.5 * (auu * gv - auv * gu) / det;
        let k = b_sum / self.n;
        let r2 = k + cu * cu + cv * cv;
        if !(r2.is_finite() && r2 > 0.0) {
            return None;
        }
        let err = (h - 2.0 * (cu * gu + cv * gv) - k * b_sum).max(0.0);
        let (u, v) = (Vector3::from(u), Vector3::from(v));
        Some((u * cu + v * cv, r2.sqrt(), err))
    }
}

/// About `n` unit vectors spread evenly over the hemisphere z ≥ 0 (a Fibonacci spiral).
fn hemisphere(n: usize) -> Vec<Vector3<f64>> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let t = golden * i as f64;
            Vector3::new(r * t.cos(), r * t.sin(), z)
        })
        .collect()
}

const SEARCH_DIRECTIONS: usize = 400;
const STARTS: usize = 4;
/// A start whose algebraic error exceeds the best one's by this factor is not refined.
const RIVAL_FACTOR: f64 = 4.0;

/// Candidate starting states, best algebraic error first.
fn starts(q: &[Vector3<f64>], principal: &[Vector3<f64>]) -> Vec<State> {
    let moments = Moments::new(q);
    let dirs = hemisphere(SEARCH_DIRECTIONS);
    let mut scored: Vec<(f64, Vector3<f64>, State)> = dirs
        .iter()
        .chain(principal)
        .filter_map(|w| {
            let (c, r, e) = moments.circle(w)?;
            Some((e, *w, State { p0: c, a: *w, r }))
        })
        .collect();
    scored.sort_by(|x, y| x.0.total_cmp(&y.0));
    // Keep the best few that are not within ~15° of a better one (distinct minima), and only
    // those whose algebraic error is comparable with the best (a clear winner needs no rivals).
    let best = scored.first().map_or(0.0, |s| s.0);
    let mut picked: Vec<(Vector3<f64>, State)> = Vec::new();
    for (e, w, s) in scored {
        if !picked.is_empty() && e > RIVAL_FACTOR * best {
            break;
        }
        if picked
            .iter()
            .all(|(p, _)| crate::measure::fit::angle_between_lines(p, &w) > 15f64.to_radians())
        {
            picked.push((w, s));
            if picked.len() == STARTS {
                break;
            }
        }
    }
    picked.into_iter().map(|(_, s)| s).collect()
}

/// The centroid, the centred points and the principal axes.
type Centred = (Point3<f64>, Vec<Vector3<f64>>, [Vector3<f64>; 3]);

fn check_points(points: &[Point3<f64>]) -> Result<Centred> {
    let n = points.len();
    if n < 6 {
        return Err(Error::degenerate(
            "the cylinder",
            format!(
                "{n} point{} given; a cylinder needs at least 6 (5 points lie on up to six different cylinders)",
                if n == 1 { " is" } else { "s are" }
            ),
        ));
    }
    let (c, s) = centroid_scatter(points);
    let (values, vectors) = sorted_eigen(&s);
    let extent = (values[0].max(0.0) / n as f64).sqrt();
    let across = (values[1].max(0.0) / n as f64).sqrt();
    let off = (values[2].max(0.0) / n as f64).sqrt();
    if extent == 0.0 || across <= FLAT_RATIO * extent {
        return Err(Error::degenerate(
            "the cylinder",
            "the points are collinear: they do not determine a cylinder",
        ));
    }
    if off <= FLAT_RATIO * extent {
        return Err(Error::degenerate(
            "the cylinder",
            format!(
                "the points lie on one plane (they spread {off:.1e} mm off it): points in one plane do not \
                 determine a cylinder's axis; probe along the cylinder too (for a circle of points, use `fit circle`)"
            ),
        ));
    }
    let principal = [
        vectors.column(0).into_owned(),
        vectors.column(1).into_owned(),
        vectors.column(2).into_owned(),
    ];
    Ok((c, points.iter().map(|p| p - c).collect(), principal))
}

/// Smallest ratio of the radius to the RMS residual for a cylinder to be told from a line:
/// points scattered about a line with isotropic noise σ fit a "cylinder" of radius ≈ 1.25σ
/// with RMS ≈ 0.66σ (the Rayleigh distribution's mean and standard deviation), a ratio ≈ 2,
/// and up to about 4 once the fit has adapted its axis to the noise; a real cylinder's ratio is
/// its radius over the probe noise, in the hundreds.
const MIN_RADIUS_OVER_RMS: f64 = 10.0;

/// Refuse a radius within [`MIN_RADIUS_OVER_RMS`] RMS residuals: the points are a line within
/// their noise.
fn check_not_a_line(radius: f64, rms: f64) -> Result<()> {
    if radius > MIN_RADIUS_OVER_RMS * rms {
        return Ok(());
    }
    Err(Error::degenerate(
        "the cylinder",
        format!(
            "the fitted radius {radius:.4} mm is within {MIN_RADIUS_OVER_RMS} times the RMS residual \
             {rms:.4} mm: the points lie along a line within their noise, not around an axis; probe around \
             the cylinder"
        ),
    ))
}

fn cost(q: &[Vector3<f64>], s: &State) -> f64 {
    q.iter()
        .map(|p| {
            let d = p - s.p0;
            ((d - s.a * d.dot(&s.a)).norm() - s.r).powi(2)
        })
        .sum()
}

fn to_cylinder(c: &Point3<f64>, s: &State) -> Cylinder {
    Cylinder {
        axis_point: c + s.p0,
        axis_direction: canonical_sign(s.a),
        radius: s.r,
    }
}

impl Shape for Cylinder {
    const NAME: &'static str = "cylinder";
    const MIN_POINTS: usize = 6;
    const MIN_POINTS_REASON: &'static str = " (5 points lie on up to six different cylinders)";
    const NUM_PARAMS: usize = 5;

    fn estimate(points: &[Point3<f64>]) -> Result<Self> {
        Ok(Self::refine(points, None, Sigma::Estimated, false)?.0)
    }

    fn refine(
        points: &[Point3<f64>],
        start: Option<&Self>,
        sigma: Sigma,
        with_covariance: bool,
    ) -> Result<(Self, Option<ParameterCovariance>)> {
        let (c, q, principal) = check_points(points)?;
        let candidates: Vec<State> = match start {
            Some(s) => {
                let a = s.axis_direction.normalize();
                let p = s.axis_point - c;
                vec![State {
                    p0: p - a * p.dot(&a),
                    a,
                    r: s.radius,
                }]
            }
            None => starts(&q, &principal),
        };
        let problem = CylinderProblem { q: &q };
        let mut best: Option<crate::solve::DenseSolution<State>> = None;
        let mut last_error = None;
        for x0 in candidates {
            match solve_fit(&problem, x0, "the cylinder") {
                Ok(s) if s.params.r.is_finite() && s.params.r > 0.0 => {
                    if best.as_ref().is_none_or(|b| s.cost < b.cost) {
                        best = Some(s);
                    }
                }
                Ok(_) => {}
                Err(e) => last_error = Some(e),
            }
        }
        let Some(solution) = best else {
            return Err(last_error.unwrap_or_else(|| Error::degenerate("the cylinder", "no start converged")));
        };
        debug_assert!((cost(&q, &solution.params) - 2.0 * solution.cost).abs() <= 1e-9 * (1.0 + solution.cost));
        let state = solution.params.clone();
        check_not_a_line(state.r, (2.0 * solution.cost / q.len() as f64).sqrt())?;
        let cylinder = to_cylinder(&c, &state);
        let covariance = if with_covariance {
            solver_covariance(&solution, sigma, CYLINDER_PARAMETERS.to_vec())?.map(|mut c| {
                // Ambient: δa = u·α + v·β; δp₀ = u·μ + v·ν − a·(p₀·δa) (the slide along the axis).
                let (u, v) = orthonormal_basis(&state.a);
                let mut j = DMatrix::zeros(7, 5);
                for k in 0..3 {
                    j[(k, 0)] = u[k];
                    j[(k, 1)] = v[k];
                    j[(3 + k, 0)] = -state.a[k] * state.p0.dot(&u);
                    j[(3 + k, 1)] = -state.a[k] * state.p0.dot(&v);
                    j[(3 + k, 2)] = u[k];
                    j[(3 + k, 3)] = v[k];
                }
                j[(6, 4)] = 1.0;
                // The reported direction may be −a (sign convention): flip its rows.
                if cylinder.axis_direction.dot(&state.a) < 0.0 {
                    for k in 0..3 {
                        for col in 0..5 {
                            j[(k, col)] = -j[(k, col)];
                        }
                    }
                }
                c.matrix = &j * &c.matrix * j.transpose();
                c
            })
        } else {
            None
        };
        Ok((cylinder, covariance))
    }

    fn residual(&self, p: &Point3<f64>) -> f64 {
        self.signed_distance(p)
    }

    fn arc_coverage(&self, points: &[Point3<f64>]) -> Option<f64> {
        Some(self.coverage(points))
    }

    /// The radius less the tip radius (a boss or pin probed from outside).
    fn compensate_tip(&self, tip_radius: f64, _outward: Option<&Vector3<f64>>) -> Result<Self> {
        Ok(Cylinder {
            radius: crate::measure::fit::compensated_radius("cylinder", self.radius, tip_radius)?,
            ..*self
        })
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
            Vector3::new(10.0, 2.0, -3.0),
            Vector3::new(-4.0, 8.0, 1.0),
            Vector3::new(0.5, -7.0, 6.0),
            Vector3::new(3.0, 3.0, 9.0),
        ];
        let p = CylinderProblem { q: &q };
        let a = Vector3::new(0.2, -0.1, 1.0).normalize();
        let p0 = Vector3::new(0.3, 0.4, 0.0);
        let x = State {
            p0: p0 - a * p0.dot(&a),
            a,
            r: 8.0,
        };
        let check = check_jacobian(&p, &x);
        assert!(check.is_within(1e-6), "{}", check.max_error);
    }

    #[test]
    fn moment_circle_equals_the_direct_algebraic_fit() {
        let mut r = rng(3);
        let raw: Vec<Vector3<f64>> = (0..30).map(|_| noise(&mut r, 20.0)).collect();
        let c = raw.iter().fold(Vector3::zeros(), |a, p| a + p) / raw.len() as f64;
        let q: Vec<Vector3<f64>> = raw.iter().map(|p| p - c).collect();
        let m = Moments::new(&q);
        for _ in 0..10 {
            let w = unit(&mut r);
            let (center, radius, err) = m.circle(&w).unwrap();
            // Direct: least squares [2s 1]·[c k] = |s|² on the projections.
            let (u, v) = orthonormal_basis(&w);
            let a = DMatrix::from_fn(q.len(), 3, |i, k| match k {
                0 => 2.0 * q[i].dot(&u),
                1 => 2.0 * q[i].dot(&v),
                _ => 1.0,
            });
            let b = DVector::from_fn(q.len(), |i, _| q[i].dot(&u).powi(2) + q[i].dot(&v).powi(2));
            let x = a.clone().svd(true, true).solve(&b, 1e-14).unwrap();
            let direct_center = u * x[0] + v * x[1];
            let direct_err = (&a * &x - &b).norm_squared();
            assert!((center - direct_center).norm() < 1e-9 * (1.0 + direct_center.norm()));
            assert!((radius - (x[2] + x[0] * x[0] + x[1] * x[1]).sqrt()).abs() < 1e-9 * radius);
            assert!(
                (err - direct_err).abs() < 1e-7 * (1.0 + direct_err),
                "{err} vs {direct_err}"
            );
        }
    }

    pub(crate) fn cylinder_points(
        r: &mut rand_chacha::ChaCha8Rng,
        truth: &Cylinder,
        n: usize,
        arc_deg: f64,
        length: f64,
        sigma: f64,
    ) -> Vec<Point3<f64>> {
        let (u, v) = orthonormal_basis(&truth.axis_direction);
        let start = uniform(r, 0.0, 360.0);
        (0..n)
            .map(|_| {
                let t = (start + uniform(r, 0.0, arc_deg)).to_radians();
                let h = uniform(r, -length / 2.0, length / 2.0);
                truth.axis_point
                    + truth.axis_direction * h
                    + (u * t.cos() + v * t.sin()) * truth.radius
                    + noise(r, sigma)
            })
            .collect()
    }

    #[test]
    fn long_short_and_partial_cylinders_with_consistent_covariance() {
        // χ² of the 5 free parameters (axis tilt 2, axis shift 2, radius 1): mean 5.
        let mut r = rng(41);
        let (mut chi2, trials) = (0.0, 200);
        for k in 0..trials {
            let truth = Cylinder {
                axis_point: Point3::from(noise(&mut r, 300.0)),
                axis_direction: unit(&mut r),
                radius: uniform(&mut r, 15.0, 60.0),
            };
            // Alternate long, short (disc-like) and half cylinders.
            let (arc, length) = [(360.0, 200.0), (360.0, 10.0), (180.0, 80.0)][k % 3];
            let pts = cylinder_points(&mut r, &truth, 40, arc, length, 0.05);
            let f = fit::<Cylinder>(&pts, &FitOptions::with_sigma(0.05)).unwrap();
            let s = f.shape;
            assert!(
                angle_between_lines(&s.axis_direction, &truth.axis_direction).to_degrees() < 1.0,
                "{k}"
            );
            let cov = f.covariance.unwrap();
            let a = if s.axis_direction.dot(&truth.axis_direction) < 0.0 {
                -truth.axis_direction
            } else {
                truth.axis_direction
            };
            // Like the fitted axis point, the true axis point nearest the centroid of the points.
            let c = Point3::from(pts.iter().fold(Vector3::zeros(), |acc, p| acc + p.coords) / pts.len() as f64);
            let p = truth.axis_point + a * a.dot(&(c - truth.axis_point));
            let e = DVector::from_vec(vec![
                a.x - s.axis_direction.x,
                a.y - s.axis_direction.y,
                a.z - s.axis_direction.z,
                p.x - s.axis_point.x,
                p.y - s.axis_point.y,
                p.z - s.axis_point.z,
                truth.radius - s.radius,
            ]);
            let pinv = cov.matrix.clone().pseudo_inverse(1e-14 * cov.matrix.norm()).unwrap();
            chi2 += e.dot(&(&pinv * &e));
        }
        let mean = chi2 / trials as f64;
        eprintln!("{}: mean χ² = {mean:.3}", module_path!());
        assert!((mean - 5.0).abs() < 0.6, "mean χ² = {mean}");
    }

    #[test]
    fn collinear_and_coplanar_points_are_refused_with_the_reason() {
        // Exactly collinear in decimal, not in binary: rounding spreads them about 1e-8 mm.
        let line: Vec<Point3<f64>> = (0..20)
            .map(|i| Point3::new(0.1 * i as f64 + 100.3, 0.7 * i as f64 - 20.1, 0.3 * i as f64 + 5.7))
            .collect();
        let e = fit::<Cylinder>(&line, &FitOptions::default()).unwrap_err();
        assert_eq!(e.exit_code(), 1);
        assert!(e.to_string().contains("collinear"), "{e}");
        // A line within noise is not a thin cylinder.
        let mut r = rng(2);
        let noisy: Vec<Point3<f64>> = (0..20)
            .map(|_| {
                let t = uniform(&mut r, 0.0, 100.0);
                Point3::new(t, 2.0 * t, 3.0) + noise(&mut r, 0.01)
            })
            .collect();
        let e = fit::<Cylinder>(&noisy, &FitOptions::default()).unwrap_err();
        assert_eq!(e.exit_code(), 1);
        assert!(e.to_string().contains("along a line within their noise"), "{e}");
        // 20 points of one plane.
        let flat: Vec<Point3<f64>> = (0..20)
            .map(|_| Point3::new(uniform(&mut r, 0.0, 50.0), uniform(&mut r, 0.0, 50.0), 5.0))
            .collect();
        let e = fit::<Cylinder>(&flat, &FitOptions::default()).unwrap_err();
        assert_eq!(e.exit_code(), 1);
        assert!(e.to_string().contains("lie on one plane"), "{e}");
    }

    #[test]
    fn short_arc_is_refused() {
        let mut r = rng(6);
        let truth = Cylinder {
            axis_point: Point3::new(0.0, 0.0, 0.0),
            axis_direction: Vector3::z(),
            radius: 40.0,
        };
        let pts = cylinder_points(&mut r, &truth, 30, 20.0, 50.0, 0.01);
        let e = fit::<Cylinder>(&pts, &FitOptions::default()).unwrap_err();
        assert_eq!(e.exit_code(), 1);
        assert!(e.to_string().contains("arc"), "{e}");
    }
}
