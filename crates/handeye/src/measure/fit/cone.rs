//! Cone fit: a search over axis directions with an algebraic cone for the start, then geometric
//! Levenberg–Marquardt. Parametrised as NIST's reference fits: a point on the axis, the axis
//! direction (the cone opens towards it), the orthogonal distance `d` from that point to the
//! surface, and the half apex angle `ψ`.
//!
//! **Residual** (orthogonal distance, positive outside): with `t = (q − p₀)·a` and `ρ` the
//! distance of `q` from the axis, `r = ρ·cos ψ − t·sin ψ − d`.
//!
//! **Start.** For a candidate direction `w`, the projections `s` of the (centred) points onto the
//! plane ⊥ `w` satisfy `|s − c|² = (R₀ + m·t)²` on a cone, which is linear in
//! `(c, R₀² − |c|², 2R₀m, m²)`: `[2s, 1, t, t²]·x = |s|²`. Its least-squares error ranks about 400
//! directions over the hemisphere; the best few start LM. The sums in its normal equations are
//! contractions of the points' moments up to order 4, so each direction costs O(1).
//!
//! **Refinement.** Tangent step `(α, β, μ, ν, δd, δψ)` as for the cylinder (tilt and shift of
//! the axis), plus the distance and the angle; the axis point is kept nearest the centroid, and
//! the distance is corrected for that slide along the axis (`d += s·sin ψ`), so the slide changes
//! no residual. Jacobian row: `[−(t·cos ψ/ρ + sin ψ)(w·u), −(t·cos ψ/ρ + sin ψ)(w·v),
//! −cos ψ (w·u)/ρ, −cos ψ (w·v)/ρ, −1, −ρ sin ψ − t cos ψ]`.

use nalgebra::{DMatrix, DVector, Point3, Vector3};

use crate::error::{Error, Result};
use crate::measure::fit::moments::Moments;
use crate::measure::fit::{
    FLAT_RATIO, ParameterCovariance, Shape, Sigma, arc_coverage, centroid_scatter, orthonormal_basis, solve_fit,
    solver_covariance, sorted_eigen,
};
use crate::solve::Problem;

/// A right circular cone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cone {
    /// A point on the axis (for a fit: the axis point nearest the centroid of the points).
    pub axis_point: Point3<f64>,
    /// Unit axis direction, towards the opening (the radius grows along it).
    pub axis_direction: Vector3<f64>,
    /// Orthogonal distance from `axis_point` to the surface (NIST's "distance").
    pub distance: f64,
    /// Half apex angle `ψ` (rad), in (0, π/2).
    pub half_angle: f64,
}

/// Names of the covariance parameters of a cone.
pub const CONE_PARAMETERS: [&str; 8] = [
    "axis_direction_x",
    "axis_direction_y",
    "axis_direction_z",
    "axis_point_x",
    "axis_point_y",
    "axis_point_z",
    "distance",
    "half_angle",
];

impl Cone {
    /// Radius of the cone at the axis point, `d / cos ψ`.
    pub fn radius_at_axis_point(&self) -> f64 {
        self.distance / self.half_angle.cos()
    }

    /// The apex: `p₀ − a·(d / sin ψ)`.
    pub fn apex(&self) -> Point3<f64> {
        self.axis_point - self.axis_direction * (self.distance / self.half_angle.sin())
    }

    /// Signed orthogonal distance of `p` from the surface (positive outside), valid on the
    /// opening side of the apex.
    pub fn signed_distance(&self, p: &Point3<f64>) -> f64 {
        let q = p - self.axis_point;
        let t = q.dot(&self.axis_direction);
        let rho = (q - self.axis_direction * t).norm();
        rho * self.half_angle.cos() - t * self.half_angle.sin() - self.distance
    }

    /// Angular coverage (rad) of points around the axis.
    pub fn coverage(&self, points: &[Point3<f64>]) -> f64 {
        let (u, v) = orthonormal_basis(&self.axis_direction);
        arc_coverage(points, &self.axis_point, &u, &v)
    }
}

#[derive(Debug, Clone)]
struct State {
    p0: Vector3<f64>,
    a: Vector3<f64>,
    d: f64,
    psi: f64,
}

struct ConeProblem<'a> {
    q: &'a [Vector3<f64>],
}

impl Problem for ConeProblem<'_> {
    type Params = State;

    fn num_params(&self) -> usize {
        6
    }
    fn num_residuals(&self) -> usize {
        self.q.len()
    }
    fn residuals(&self, x: &State, r: &mut DVector<f64>) {
        let (s, c) = x.psi.sin_cos();
        for (i, q) in self.q.iter().enumerate() {
            let d = q - x.p0;
            let t = d.dot(&x.a);
            r[i] = (d - x.a * t).norm() * c - t * s - x.d;
        }
    }
    fn jacobian(&self, x: &State, j: &mut DMatrix<f64>) {
        let (u, v) = orthonormal_basis(&x.a);
        let (s, c) = x.psi.sin_cos();
        for (i, q) in self.q.iter().enumerate() {
            let d = q - x.p0;
            let t = d.dot(&x.a);
            let w = d - x.a * t;
            let rho = w.norm();
            let (wu, wv) = (w.dot(&u), w.dot(&v));
            if rho > 0.0 {
                let tilt = t * c / rho + s;
                j[(i, 0)] = -tilt * wu;
                j[(i, 1)] = -tilt * wv;
                j[(i, 2)] = -c * wu / rho;
                j[(i, 3)] = -c * wv / rho;
            } else {
                j[(i, 0)] = -s * wu;
                j[(i, 1)] = -s * wv;
            }
            j[(i, 4)] = -1.0;
            j[(i, 5)] = -rho * s - t * c;
        }
    }
    fn retract(&self, x: &State, delta: &DVector<f64>) -> State {
        let (u, v) = orthonormal_basis(&x.a);
        let a = (x.a + u * delta[0] + v * delta[1]).normalize();
        let p = x.p0 + u * delta[2] + v * delta[3];
        let psi = x.psi + delta[5];
        // Slide the axis point to the one nearest the centroid, keeping every residual.
        let slide = -p.dot(&a);
        State {
            p0: p + a * slide,
            a,
            d: x.d + delta[4] + slide * psi.sin(),
            psi,
        }
    }
    fn parameter_name(&self, index: usize) -> String {
        [
            "axis_tilt_u",
            "axis_tilt_v",
            "axis_shift_u",
            "axis_shift_v",
            "distance",
            "half_angle",
        ][index]
            .to_string()
    }
}

/// The algebraic cone for direction `w` from the moments of the centred points: a state and its
/// least-squares error. With `s` the projection ⊥ `w` (basis `u`, `v`) and `t = q·w`, the rows
/// are `[2s_u, 2s_v, 1, t, t²]` and the right-hand side `|s|² = |q|² − t²`; every sum in the
/// normal equations is a contraction of the moments (`Σq = 0`).
fn algebraic_for_direction(m: &Moments, w: &Vector3<f64>) -> Option<(f64, State)> {
    let (u, v) = orthonormal_basis(w);
    let (uu, uv, vv) = (m.c2(&u, &u), m.c2(&u, &v), m.c2(&v, &v));
    let (uw, vw, ww) = (m.c2(&u, w), m.c2(&v, w), m.c2(w, w));
    let (uww, vww, www) = (m.c3(&u, w, w), m.c3(&v, w, w), m.c3(w, w, w));
    let wwww = m.c4(w, w, w, w);
    // Sums with |s|² = |q|² − t².
    let s2 = m.tr2() - ww;
    let s2u = m.tr3(&u) - uww;
    let s2v = m.tr3(&v) - vww;
    let s2t = m.tr3(w) - www;
    let s2tt = m.tr4(w, w) - wwww;
    let s4 = m.tr4tr() - 2.0 * m.tr4(w, w) + wwww;
    let a = [
        [4.0 * uu, 4.0 * uv, 0.0, 2.0 * uw, 2.0 * uww],
        [4.0 * uv, 4.0 * vv, 0.0, 2.0 * vw, 2.0 * vww],
        [0.0, 0.0, m.n, 0.0, ww],
        [2.0 * uw, 2.0 * vw, 0.0, ww, www],
        [2.0 * uww, 2.0 * vww, ww, www, wwww],
    ];
    let rhs = [2.0 * s2u, 2.0 * s2v, s2, s2t, s2tt];
    let x = cholesky_solve5(a, rhs)?;
    let err = (s4 - (0..5).map(|k| x[k] * rhs[k]).sum::<f64>()).max(0.0);
    let c = u * x[0] + v * x[1];
    let r0_sq = x[2] + x[0] * x[0] + x[1] * x[1];
    if !(r0_sq.is_finite() && r0_sq > 0.0) {
        return None;
    }
    let r0 = r0_sq.sqrt();
    let mut slope = x[3] / (2.0 * r0);
    let mut a = *w;
    if slope < 0.0 {
        slope = -slope;
        a = -a;
    }
    let psi = slope.atan();
    if !(psi.is_finite() && psi > 0.0 && psi < std::f64::consts::FRAC_PI_2) {
        return None;
    }
    let p0 = c - a * c.dot(&a);
    Some((
        err,
        State {
            p0,
            a,
            d: r0 * psi.cos(),
            psi,
        },
    ))
}

/// Solve the symmetric positive-definite 5×5 system `A·x = b` by Cholesky (plain arrays: this
/// runs 400 times per fit); `None` if `A` is not positive definite.
#[allow(clippy::needless_range_loop)]
fn cholesky_solve5(mut a: [[f64; 5]; 5], b: [f64; 5]) -> Option<[f64; 5]> {
    let scale = (0..5).map(|i| a[i][i].abs()).fold(0.0, f64::max);
    for j in 0..5 {
        let mut d = a[j][j];
        for k in 0..j {
            d -= a[j][k] * a[j][k];
        }
        if d.is_nan() || d <= 1e-14 * scale {
            return None;
        }
        let d = d.sqrt();
        a[j][j] = d;
        for i in j + 1..5 {
            let mut s = a[i][j];
            for k in 0..j {
                s -= a[i][k] * a[j][k];
            }
            a[i][j] = s / d;
        }
    }
    let mut y = [0.0; 5];
    for i in 0..5 {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i][k] * y[k];
        }
        y[i] = s / a[i][i];
    }
    let mut x = [0.0; 5];
    for i in (0..5).rev() {
        let mut s = y[i];
        for k in i + 1..5 {
            s -= a[k][i] * x[k];
        }
        x[i] = s / a[i][i];
    }
    Some(x)
}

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

fn starts(q: &[Vector3<f64>], principal: &[Vector3<f64>]) -> Vec<State> {
    let moments = Moments::new(q);
    let mut scored: Vec<(f64, State)> = hemisphere(400)
        .iter()
        .chain(principal)
        .filter_map(|w| algebraic_for_direction(&moments, w))
        .collect();
    scored.sort_by(|x, y| x.0.total_cmp(&y.0));
    // The best few distinct minima whose algebraic error is comparable with the best one.
    let best = scored.first().map_or(0.0, |s| s.0);
    let mut picked: Vec<State> = Vec::new();
    for (e, s) in scored {
        if !picked.is_empty() && e > 4.0 * best {
            break;
        }
        if picked
            .iter()
            .all(|p| crate::measure::fit::angle_between_lines(&p.a, &s.a) > 15f64.to_radians())
        {
            picked.push(s);
            if picked.len() == 4 {
                break;
            }
        }
    }
    picked
}

/// The centroid, the centred points and the principal axes.
type Centred = (Point3<f64>, Vec<Vector3<f64>>, [Vector3<f64>; 3]);

fn check_points(points: &[Point3<f64>]) -> Result<Centred> {
    let n = points.len();
    if n < 7 {
        return Err(Error::degenerate(
            "the cone",
            format!(
                "{n} point{} given; a cone needs at least 7 (6 points lie exactly on several different cones)",
                if n == 1 { " is" } else { "s are" }
            ),
        ));
    }
    let (c, s) = centroid_scatter(points);
    let (values, vectors) = sorted_eigen(&s);
    let extent = (values[0].max(0.0) / n as f64).sqrt();
    let across = (values[1].max(0.0) / n as f64).sqrt();
    let off = (values[2].max(0.0) / n as f64).sqrt();
    if extent == 0.0 || across <= FLAT_RATIO * extent || off <= FLAT_RATIO * extent {
        return Err(Error::degenerate(
            "the cone",
            "the points are collinear or coplanar: they do not determine a cone",
        ));
    }
    let principal = [
        vectors.column(0).into_owned(),
        vectors.column(1).into_owned(),
        vectors.column(2).into_owned(),
    ];
    Ok((c, points.iter().map(|p| p - c).collect(), principal))
}

impl Shape for Cone {
    /// The surface moved towards the axis by the tip radius: `distance` (orthogonal, from the
    /// axis point) less the tip radius, the half angle unchanged (the apex moves along the axis
    /// towards the opening by `r / sin ψ`).
    fn compensate_tip(&self, tip_radius: f64, _outward: Option<&Vector3<f64>>) -> Result<Self> {
        Ok(Cone {
            distance: crate::measure::fit::compensated_radius("cone", self.distance, tip_radius)?,
            ..*self
        })
    }

    const NAME: &'static str = "cone";
    const MIN_POINTS: usize = 7;
    const MIN_POINTS_REASON: &'static str = " (6 points lie exactly on several different cones)";
    const NUM_PARAMS: usize = 6;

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
        let candidates = match start {
            Some(s) => {
                let a = s.axis_direction.normalize();
                let p = s.axis_point - c;
                let slide = -p.dot(&a);
                vec![State {
                    p0: p + a * slide,
                    a,
                    d: s.distance + slide * s.half_angle.sin(),
                    psi: s.half_angle,
                }]
            }
            None => starts(&q, &principal),
        };
        let problem = ConeProblem { q: &q };
        let mut best: Option<crate::solve::DenseSolution<State>> = None;
        let mut last_error = None;
        for x0 in candidates {
            match solve_fit(&problem, x0, "the cone") {
                Ok(s) if s.params.psi > 0.0 && s.params.psi < std::f64::consts::FRAC_PI_2 => {
                    if best.as_ref().is_none_or(|b| s.cost < b.cost) {
                        best = Some(s);
                    }
                }
                Ok(_) => {}
                Err(e) => last_error = Some(e),
            }
        }
        let Some(solution) = best else {
            return Err(last_error.unwrap_or_else(|| {
                Error::degenerate("the cone", "no start converged to a cone (half angle in (0°, 90°))")
            }));
        };
        let x = solution.params.clone();
        let cone = Cone {
            axis_point: c + x.p0,
            axis_direction: x.a,
            distance: x.d,
            half_angle: x.psi,
        };
        let covariance = if with_covariance {
            solver_covariance(&solution, sigma, CONE_PARAMETERS.to_vec())?.map(|mut cov| {
                // Ambient: δa = u·α + v·β; δp₀ = u·μ + v·ν + a·s with the slide s = −p₀·δa, which
                // also moves d by s·sin ψ.
                let (u, v) = orthonormal_basis(&x.a);
                let (pu, pv) = (x.p0.dot(&u), x.p0.dot(&v));
                let mut j = DMatrix::zeros(8, 6);
                for k in 0..3 {
                    j[(k, 0)] = u[k];
                    j[(k, 1)] = v[k];
                    j[(3 + k, 0)] = -x.a[k] * pu;
                    j[(3 + k, 1)] = -x.a[k] * pv;
                    j[(3 + k, 2)] = u[k];
                    j[(3 + k, 3)] = v[k];
                }
                j[(6, 0)] = -pu * x.psi.sin();
                j[(6, 1)] = -pv * x.psi.sin();
                j[(6, 4)] = 1.0;
                j[(7, 5)] = 1.0;
                cov.matrix = &j * &cov.matrix * j.transpose();
                cov
            })
        } else {
            None
        };
        Ok((cone, covariance))
    }

    fn residual(&self, p: &Point3<f64>) -> f64 {
        self.signed_distance(p)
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
    fn small_cholesky_solves_a_system() {
        let m = nalgebra::Matrix5::from_fn(|i, j| if i == j { 6.0 } else { 1.0 / (1.0 + (i + j) as f64) });
        let b = [1.0, -2.0, 0.5, 3.0, -1.0];
        let x = cholesky_solve5(std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)])), b).unwrap();
        let r = m * nalgebra::Vector5::from_column_slice(&x) - nalgebra::Vector5::from_column_slice(&b);
        assert!(r.norm() < 1e-14);
        assert!(cholesky_solve5([[0.0; 5]; 5], b).is_none());
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let q = vec![
            Vector3::new(10.0, 2.0, -3.0),
            Vector3::new(-4.0, 8.0, 1.0),
            Vector3::new(0.5, -7.0, 6.0),
            Vector3::new(3.0, 3.0, 9.0),
        ];
        let p = ConeProblem { q: &q };
        let a = Vector3::new(0.2, -0.1, 1.0).normalize();
        let p0 = Vector3::new(0.3, 0.4, 0.0);
        let x = State {
            p0: p0 - a * p0.dot(&a),
            a,
            d: 6.0,
            psi: 0.4,
        };
        let check = check_jacobian(&p, &x);
        assert!(check.is_within(1e-6), "{}", check.max_error);
    }

    #[test]
    fn noisy_cones_are_recovered_with_consistent_covariance() {
        // χ² of the 6 free parameters (tilt 2, shift 2, distance, angle), with the distance
        // compared at the fitted axis point: mean 6.
        let mut r = rng(51);
        let (mut chi2, trials) = (0.0, 100);
        for k in 0..trials {
            let a = unit(&mut r);
            let apex = Point3::from(noise(&mut r, 200.0));
            let psi = uniform(&mut r, 10f64.to_radians(), 60f64.to_radians());
            let (u, v) = orthonormal_basis(&a);
            let arc = if k % 2 == 0 { 360.0 } else { 200.0 };
            let pts: Vec<Point3<f64>> = (0..40)
                .map(|_| {
                    let h = uniform(&mut r, 20.0, 60.0);
                    let t = uniform(&mut r, 0.0, arc).to_radians();
                    apex + a * h + (u * t.cos() + v * t.sin()) * (h * psi.tan()) + noise(&mut r, 0.05)
                })
                .collect();
            let f = fit::<Cone>(&pts, &FitOptions::with_sigma(0.05)).unwrap();
            let s = f.shape;
            assert!(angle_between_lines(&s.axis_direction, &a).to_degrees() < 2.0, "{k}");
            assert!(s.axis_direction.dot(&a) > 0.0, "opens the other way: {k}");
            let c = Point3::from(pts.iter().fold(Vector3::zeros(), |acc, p| acc + p.coords) / pts.len() as f64);
            // The true axis point nearest the centroid, and the true distance there.
            let p = apex + a * a.dot(&(c - apex));
            let d = (p - apex).norm() * psi.sin();
            let e = DVector::from_vec(vec![
                a.x - s.axis_direction.x,
                a.y - s.axis_direction.y,
                a.z - s.axis_direction.z,
                p.x - s.axis_point.x,
                p.y - s.axis_point.y,
                p.z - s.axis_point.z,
                d - s.distance,
                psi - s.half_angle,
            ]);
            let cov = f.covariance.unwrap();
            let pinv = cov.matrix.clone().pseudo_inverse(1e-14 * cov.matrix.norm()).unwrap();
            chi2 += e.dot(&(&pinv * &e));
        }
        let mean = chi2 / trials as f64;
        eprintln!("{}: mean χ² = {mean:.3}", module_path!());
        assert!((mean - 6.0).abs() < 0.8, "mean χ² = {mean}");
    }
}
