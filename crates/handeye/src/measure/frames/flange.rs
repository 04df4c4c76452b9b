//! The flange frame from probe points on the flange's end face and cylinder (paper section III.B:
//! "points are measured on the cylindrical surface of flange and projected to flanged end, then
//! a circle can be fitted, whose center and normal vector are respectively chosen to be the
//! origin and Z axis").
//!
//! 1. The **face** points are fitted with a plane.
//! 2. Its normal is turned to point **away from the robot**, i.e. away from the cylinder points,
//!    which lie behind the face (on the robot's side).
//! 3. The **cylinder** points are projected onto the face plane and fitted with a circle
//!    ([`crate::measure::fit::circle::fit_circle_in_plane`]); its centre is the **origin**. Points
//!    covering less than [`FitOptions::min_arc_deg`] of the circle are refused.
//! 4. **x** points from the origin to the **x-reference** projected into the face plane: a single
//!    probed point, or the centre of a circle fitted (in the face plane) to points around the
//!    locating pin hole. An x-reference closer to the axis than
//!    [`FlangeOptions::min_xref_fraction`] of the flange radius is refused. `y = z × x`.
//! 5. The cylinder points are also fitted with a **3-D cylinder** (started from the face normal and
//!    the circle) to report the angle between the cylinder's axis and the face normal.
//!
//! With a probe tip radius ([`FitOptions::tip_radius`]) the points are ball centres: the face
//! plane is moved back by the radius (against `z`, towards the robot) and the circle's and
//! cylinder's radii are reduced by it; the pin-hole circle's centre does not depend on it.
//!
//! The covariance of `tracker_from_flange` propagates, to first order, the face plane's
//! uncertainty (through the projection and both circle fits, by central differences with the
//! circles refitted), the circle centre's and the x-reference's.

use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Point3, Rotation3, Vector3};

use crate::error::{Error, InputError, Result};
use crate::geometry::{Flange, Se3, Tracker, Transform};
use crate::measure::fit::circle::{CircleInPlane, circle_in_plane_step, fit_circle_in_plane};
use crate::measure::fit::{
    Circle, Cylinder, Fit, FitOptions, ParameterCovariance, Plane, Shape, Sigma, angle_between_lines, check_arc,
    finish, fit, orthonormal_basis,
};
use crate::measure::frames::{perturb_plane, plane_tangent_covariance};
use crate::measure::propagate::propagate;
use crate::measure::reject;
use crate::uncertainty::Uncertain;

/// Settings of [`flange_frame`].
#[derive(Debug, Clone, PartialEq)]
pub struct FlangeOptions {
    /// Point σ, outlier rejection and the minimum arc, for every fit.
    pub fit: FitOptions,
    /// The x-reference must be at least this fraction of the flange radius from the axis
    /// (default 0.1).
    pub min_xref_fraction: f64,
}

impl Default for FlangeOptions {
    fn default() -> Self {
        Self {
            fit: FitOptions::default(),
            min_xref_fraction: 0.1,
        }
    }
}

/// What defined the x axis.
#[derive(Debug, Clone, PartialEq)]
pub enum XRef {
    /// One probed point (the tracker position as given).
    Point(Point3<f64>),
    /// Points around the locating pin hole, fitted with a circle in the face plane.
    Hole(Fit<Circle>),
}

/// The flange frame and how it was built.
#[derive(Debug, Clone, PartialEq)]
pub struct FlangeFrame {
    /// `tracker_from_flange`.
    pub tracker_from_flange: Transform<Tracker, Flange>,
    /// Its covariance (left tangent `(ω, v)`, rad and mm, tracker frame); `None` without a σ
    /// (not given and no redundant points to estimate it).
    pub covariance: Option<Matrix6<f64>>,
    /// The end-face plane, normal = the frame's z (away from the robot).
    pub face: Fit<Plane>,
    /// The circle of the cylinder points projected onto the face (residuals: in-plane radial
    /// distances; covariance with the face held fixed).
    pub circle: Fit<Circle>,
    /// The x-reference.
    pub x_ref: XRef,
    /// The x-reference projected into the face plane.
    pub x_ref_point: Point3<f64>,
    /// Its distance from the origin (mm).
    pub x_ref_distance: f64,
    /// Arc (degrees) covered by the cylinder points around the origin.
    pub arc_deg: f64,
    /// The 3-D cylinder of the cylinder points, or why it could not be fitted (e.g. all points
    /// at one height).
    pub cylinder: std::result::Result<Fit<Cylinder>, String>,
    /// Angle (degrees) between the cylinder's axis and the face normal, when the cylinder fitted.
    pub axis_to_normal_deg: Option<f64>,
    /// RMS of the face, circle and pin-hole residuals of the used points (mm).
    pub rms: f64,
    /// Largest absolute face, circle or pin-hole residual of the used points (mm).
    pub max_residual: f64,
    /// The σ the covariance was computed with (mm), and whether it was given.
    pub sigma: Option<(f64, bool)>,
}

impl FlangeFrame {
    /// The frame with its covariance, if there is one.
    pub fn uncertain(&self) -> Option<Uncertain<Tracker, Flange>> {
        self.covariance.map(|c| Uncertain::new(self.tracker_from_flange, c))
    }
}

/// Build the flange frame from probe points (millimetres, tracker frame) on the end face, on the
/// cylinder, and the x-reference (one point, or at least 3 around the pin hole): see the module
/// documentation.
pub fn flange_frame(
    face: &[Point3<f64>],
    cylinder: &[Point3<f64>],
    x_ref: &[Point3<f64>],
    options: &FlangeOptions,
) -> Result<FlangeFrame> {
    check_flange_inputs(cylinder, x_ref, options)?;
    let sigma = Sigma::from_option(options.fit.sigma);
    let tip = options.fit.tip_radius;
    crate::measure::fit::check_tip_radius(tip)?;
    // 1–2. The face, its normal away from the cylinder points.
    let face_fit = oriented_face(face, cylinder, options)?;
    let plane = face_fit.shape;
    // 3. The circle of the projected cylinder points (outliers judged in the face plane).
    let (circle, cyl_inliers, cyl_used) = flange_circle(&plane, cylinder, sigma, &options.fit)?;
    let arc_deg = circle.circle.coverage(&cyl_used).to_degrees();
    // 4. The x-reference.
    let hole = pin_hole(&plane, x_ref, sigma, &options.fit)?;
    let x_point = match &hole {
        Some((c, _)) => c.circle.center,
        None => plane.project(&x_ref[0]),
    };
    let origin = circle.circle.center;
    let x_distance = check_xref_distance(&origin, &x_point, circle.circle.radius, options.min_xref_fraction)?;
    let frame = flange_from(&plane, &origin, &x_point)?;
    // Residual statistics and σ (of the ball centres; the reported circle is the surface's).
    let mut circle_fit = finish(circle.circle, cylinder, cyl_inliers.clone(), circle.covariance.clone());
    if tip != 0.0 {
        circle_fit.shape = circle_fit.shape.compensate_tip(tip, None)?;
    }
    let hole_fit = hole
        .as_ref()
        .map(|(c, inl)| finish(c.circle, x_ref, inl.clone(), c.covariance.clone()));
    let stats = ResidualStats::of(&face_fit, &circle_fit, hole_fit.as_ref());
    let pooled = stats.pooled_sigma(options.fit.sigma);
    let covariance = match pooled {
        Some((s, _)) => Some(flange_covariance(
            &plane,
            face,
            &face_fit.inliers,
            &cyl_used,
            &circle,
            hole.as_ref().map(|(c, inl)| (select(x_ref, inl), c)),
            &x_point,
            s,
        )?),
        None => None,
    };
    // 5. The 3-D cylinder, for the axis-to-normal angle.
    let cylinder_fit = axis_cylinder(&plane, &circle.circle, &cyl_used, cylinder, &cyl_inliers, sigma, tip);
    let axis_to_normal_deg = cylinder_fit
        .as_ref()
        .ok()
        .map(|c| angle_between_lines(&c.shape.axis_direction, &plane.normal).to_degrees());
    Ok(FlangeFrame {
        tracker_from_flange: Transform::from_se3(frame),
        covariance,
        face: face_fit,
        circle: circle_fit,
        x_ref: match hole_fit {
            Some(h) => XRef::Hole(h),
            None => XRef::Point(x_ref[0]),
        },
        x_ref_point: x_point,
        x_ref_distance: x_distance,
        arc_deg,
        cylinder: cylinder_fit,
        axis_to_normal_deg,
        rms: stats.rms(),
        max_residual: stats.max,
        sigma: pooled,
    })
}

/// Checks, in this order: the minimum x-reference fraction is finite and in `[0, 1)`; the
/// x-reference has 1 or at least 3 points; the cylinder and x-reference points are finite.
/// Refuses anything else with an input error naming the item.
fn check_flange_inputs(cylinder: &[Point3<f64>], x_ref: &[Point3<f64>], options: &FlangeOptions) -> Result<()> {
    let frac = options.min_xref_fraction;
    if !(frac.is_finite() && (0.0..1.0).contains(&frac)) {
        return Err(InputError::new(format!(
            "the minimum x-reference fraction must be in [0, 1), got {frac}"
        ))
        .item("min_xref_fraction")
        .into());
    }
    if x_ref.is_empty() || x_ref.len() == 2 {
        return Err(InputError::new(format!(
            "{} x-reference points given: give one probed point, or at least 3 points around the pin hole",
            x_ref.len()
        ))
        .item("x_ref")
        .into());
    }
    crate::measure::fit::check_finite(cylinder)?;
    crate::measure::fit::check_finite(x_ref)?;
    Ok(())
}

/// The face plane fitted to the face points as ball centres (tip radius 0, no outward hint),
/// its normal (and residual signs) turned away from the mean of the cylinder points, then moved
/// back against the normal by the tip radius. Refuses fewer than 3 cylinder points, and cylinder
/// points whose mean signed distance from the face is within `3·rms + 1e-9` mm of it (side
/// unknown).
fn oriented_face(face: &[Point3<f64>], cylinder: &[Point3<f64>], options: &FlangeOptions) -> Result<Fit<Plane>> {
    let tip = options.fit.tip_radius;
    let centres = FitOptions {
        tip_radius: 0.0,
        outward: None,
        ..options.fit.clone()
    };
    let mut face_fit = fit::<Plane>(face, &centres).map_err(|e| rename(e, "the flange face"))?;
    if cylinder.len() < Circle::MIN_POINTS {
        return Err(Error::degenerate(
            "the flange circle",
            format!("{} cylinder points given; a circle needs at least 3", cylinder.len()),
        ));
    }
    let behind = cylinder.iter().map(|p| face_fit.shape.signed_distance(p)).sum::<f64>() / cylinder.len() as f64;
    if behind.abs() <= 3.0 * face_fit.rms + 1e-9 {
        return Err(Error::degenerate(
            "the flange frame",
            format!(
                "cannot tell which side of the face the robot is on: the cylinder points are on average only \
                 {:.4} mm from the face plane; probe the cylinder behind the face (towards the robot)",
                behind.abs()
            ),
        ));
    }
    if behind > 0.0 {
        face_fit.shape = face_fit.shape.flipped();
        for r in &mut face_fit.residuals {
            *r = -*r;
        }
    }
    // Ball centres lie in front of the face by the tip radius: move the plane back.
    face_fit.shape.point -= face_fit.shape.normal * tip;
    Ok(face_fit)
}

/// The circle (ball centres) fitted in the face plane to the cylinder points, with outliers
/// judged on the points projected onto the plane; returns it, the inlier mask and the used
/// points. Refuses a failed rejection or fit (named "the flange circle") and an arc below
/// `min_arc_deg` (named "the flange cylinder").
fn flange_circle(
    plane: &Plane,
    cylinder: &[Point3<f64>],
    sigma: Sigma,
    fit_options: &FitOptions,
) -> Result<(CircleInPlane, Vec<bool>, Vec<Point3<f64>>)> {
    let projected: Vec<Point3<f64>> = cylinder.iter().map(|p| plane.project(p)).collect();
    let cyl_inliers = match &fit_options.robust {
        Some(r) => reject::inliers::<Circle>(&projected, sigma, r).map_err(|e| rename(e, "the flange circle"))?,
        None => vec![true; cylinder.len()],
    };
    let cyl_used: Vec<Point3<f64>> = select(cylinder, &cyl_inliers);
    let circle =
        fit_circle_in_plane(plane, &cyl_used, None, sigma, true).map_err(|e| rename(e, "the flange circle"))?;
    check_arc(&circle.circle, &cyl_used, fit_options.min_arc_deg).map_err(|e| rename(e, "the flange cylinder"))?;
    Ok((circle, cyl_inliers, cyl_used))
}

/// With at least 3 x-reference points: the pin-hole circle fitted in the face plane (outliers
/// judged on the projected points) and its inlier mask; `None` for a single probed point.
/// Refuses a failed rejection, a failed fit or an arc below `min_arc_deg` (fit and arc named
/// "the pin-hole circle").
fn pin_hole(
    plane: &Plane,
    x_ref: &[Point3<f64>],
    sigma: Sigma,
    fit_options: &FitOptions,
) -> Result<Option<(CircleInPlane, Vec<bool>)>> {
    if x_ref.len() < 3 {
        return Ok(None);
    }
    let inliers = match &fit_options.robust {
        Some(r) => reject::inliers::<Circle>(&x_ref.iter().map(|p| plane.project(p)).collect::<Vec<_>>(), sigma, r)?,
        None => vec![true; x_ref.len()],
    };
    let used = select(x_ref, &inliers);
    let c = fit_circle_in_plane(plane, &used, None, sigma, true).map_err(|e| rename(e, "the pin-hole circle"))?;
    check_arc(&c.circle, &used, fit_options.min_arc_deg).map_err(|e| rename(e, "the pin-hole circle"))?;
    Ok(Some((c, inliers)))
}

/// The distance (mm) from the origin to the projected x-reference. Refuses a distance below
/// `frac` times the flange radius (the x-reference is too near the axis to set a direction).
fn check_xref_distance(origin: &Point3<f64>, x_point: &Point3<f64>, radius: f64, frac: f64) -> Result<f64> {
    let x_distance = (x_point - origin).norm();
    if x_distance < frac * radius {
        return Err(Error::degenerate(
            "the flange frame's x axis",
            format!(
                "the x-reference is {x_distance:.3} mm from the flange axis (flange radius {radius:.3} mm): on the \
                 axis, it cannot set a direction; probe the locating pin hole or a point near the rim"
            ),
        ));
    }
    Ok(x_distance)
}

/// Pooled residual statistics of the used (inlier) points of the face, circle and pin-hole fits,
/// accumulated in that order; each fit counts 3 parameters against its degrees of freedom.
struct ResidualStats {
    /// Sum of squared residuals (mm²).
    ssq: f64,
    /// Number of used residuals.
    count: usize,
    /// Largest absolute used residual (mm).
    max: f64,
    /// Degrees of freedom: used points minus 3, per fit, floored at 0.
    dof: usize,
}

impl ResidualStats {
    /// The statistics of the face, circle and (when present) pin-hole fits.
    fn of(face: &Fit<Plane>, circle: &Fit<Circle>, hole: Option<&Fit<Circle>>) -> Self {
        let mut stats = Self {
            ssq: 0.0,
            count: 0,
            max: 0.0,
            dof: 0,
        };
        stats.add(&face.residuals, &face.inliers, 3);
        stats.add(&circle.residuals, &circle.inliers, 3);
        if let Some(h) = hole {
            stats.add(&h.residuals, &h.inliers, 3);
        }
        stats
    }

    /// Adds the inlier residuals of one fit with `params` parameters.
    fn add(&mut self, res: &[f64], inl: &[bool], params: usize) {
        let mut n = 0;
        for (r, k) in res.iter().zip(inl) {
            if *k {
                self.ssq += r * r;
                self.max = self.max.max(r.abs());
                n += 1;
            }
        }
        self.count += n;
        self.dof += n.saturating_sub(params);
    }

    /// The σ to use and whether it was given: the given one, else `sqrt(ssq/dof)` when `dof > 0`,
    /// else `None`.
    fn pooled_sigma(&self, given: Option<f64>) -> Option<(f64, bool)> {
        match given {
            Some(s) => Some((s, true)),
            None if self.dof > 0 => Some(((self.ssq / self.dof as f64).sqrt(), false)),
            None => None,
        }
    }

    /// RMS of the used residuals (mm), 0 with none.
    fn rms(&self) -> f64 {
        if self.count > 0 {
            (self.ssq / self.count as f64).sqrt()
        } else {
            0.0
        }
    }
}

/// The 3-D cylinder refined from the used cylinder points, started from the circle's centre and
/// radius and the face normal, finished over all cylinder points with their inlier mask and its
/// radius reduced by a non-zero tip radius; a failure is returned as its message, not raised.
fn axis_cylinder(
    plane: &Plane,
    circle: &Circle,
    cyl_used: &[Point3<f64>],
    cylinder: &[Point3<f64>],
    cyl_inliers: &[bool],
    sigma: Sigma,
    tip: f64,
) -> std::result::Result<Fit<Cylinder>, String> {
    let start = Cylinder {
        axis_point: circle.center,
        axis_direction: plane.normal,
        radius: circle.radius,
    };
    <Cylinder as Shape>::refine(cyl_used, Some(&start), sigma, true)
        .map(|(c, cov)| finish(c, cylinder, cyl_inliers.to_vec(), cov))
        .and_then(|mut f| {
            if tip != 0.0 {
                f.shape = f.shape.compensate_tip(tip, None)?;
            }
            Ok(f)
        })
        .map_err(|e| e.to_string())
}

fn select(points: &[Point3<f64>], keep: &[bool]) -> Vec<Point3<f64>> {
    points.iter().zip(keep).filter(|(_, k)| **k).map(|(p, _)| *p).collect()
}

fn rename(e: Error, what: &str) -> Error {
    match e {
        Error::Degenerate { reason, .. } => Error::degenerate(what, reason),
        Error::Input(i) => Error::Input(i.item(what.trim_start_matches("the ").replace(' ', "_"))),
        other => other,
    }
}

/// `tracker_from_flange` from the face plane (normal = z), the origin and the x-reference.
fn flange_from(plane: &Plane, origin: &Point3<f64>, x_point: &Point3<f64>) -> Result<Se3> {
    let z = plane.normal;
    let d = x_point - origin;
    let x = d - z * z.dot(&d);
    let n = x.norm();
    if n == 0.0 {
        return Err(Error::degenerate(
            "the flange frame's x axis",
            "the x-reference is on the axis",
        ));
    }
    let x = x / n;
    let y = z.cross(&x);
    Ok(Se3::new(
        Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z])),
        origin.coords,
    ))
}

/// The frame covariance: parameters `θ` = face plane `(α, β, δ)`, circle-centre shift in the
/// plane `(cu, cv)`, x-reference shift (a point: 3 coordinates, σ²·I; a hole: its centre's
/// `(hu, hv)`). The plane perturbation refits both circles.
#[allow(clippy::too_many_arguments)]
fn flange_covariance(
    plane: &Plane,
    face: &[Point3<f64>],
    face_inliers: &[bool],
    cyl_used: &[Point3<f64>],
    circle: &CircleInPlane,
    hole: Option<(Vec<Point3<f64>>, &CircleInPlane)>,
    x_point: &Point3<f64>,
    sigma: f64,
) -> Result<Matrix6<f64>> {
    let given = Sigma::Given(sigma);
    let face_used = select(face, face_inliers);
    let (_, plane_cov) = <Plane as Shape>::refine(&face_used, None, given, true)?;
    let plane_cov = plane_cov.ok_or_else(|| Error::degenerate("the flange covariance", "no plane covariance"))?;
    let (u, v) = orthonormal_basis(&plane.normal);
    // σ²·(JᵀJ)⁻¹ for the pooled σ: rescale the circles' covariances.
    let rescaled = |c: &CircleInPlane, what: &str| -> Result<ParameterCovariance> {
        let mut cov = c.covariance.clone().ok_or_else(|| {
            Error::degenerate(
                "the flange covariance",
                format!(
                    "the {what}'s points determine it exactly (no more points than its 3 parameters), so their \
                         scatter says nothing about its uncertainty; probe more points or give the probe's σ (--sigma)"
                ),
            )
        })?;
        if cov.sigma > 0.0 {
            cov.matrix *= (sigma / cov.sigma).powi(2);
        } else {
            return Err(Error::degenerate(
                "the flange covariance",
                format!("the {what} fits exactly and no σ was given"),
            ));
        }
        cov.sigma = sigma;
        Ok(cov)
    };
    let circle_cov = rescaled(circle, "flange circle")?;
    let hole_cov = match &hole {
        Some((_, c)) => Some(rescaled(c, "pin-hole circle")?),
        None => None,
    };
    let in_plane = |c: &ParameterCovariance| -> Matrix3<f64> {
        // The centre's 2×2 block in the basis (u, v), padded.
        let b = c.matrix.fixed_view::<3, 3>(0, 0).into_owned();
        let mut m = Matrix3::zeros();
        m[(0, 0)] = u.dot(&(b * u));
        m[(0, 1)] = u.dot(&(b * v));
        m[(1, 0)] = m[(0, 1)];
        m[(1, 1)] = v.dot(&(b * v));
        m
    };
    let x_dim = if hole.is_some() { 2 } else { 3 };
    let k = 5 + x_dim;
    let mut cov = DMatrix::zeros(k, k);
    cov.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&plane_tangent_covariance(&plane_cov, &u, &v));
    cov.fixed_view_mut::<2, 2>(3, 3)
        .copy_from(&in_plane(&circle_cov).fixed_view::<2, 2>(0, 0));
    match &hole_cov {
        Some(h) => cov
            .fixed_view_mut::<2, 2>(5, 5)
            .copy_from(&in_plane(h).fixed_view::<2, 2>(0, 0)),
        None => cov
            .fixed_view_mut::<3, 3>(5, 5)
            .copy_from(&(Matrix3::identity() * (sigma * sigma))),
    }
    let frame = |t: &DVector<f64>| -> Result<Se3> {
        let th = t.as_slice();
        let moved = perturb_plane(plane, &u, &v, &th[0..3]);
        let plane_moved = th[0..3].iter().any(|x| *x != 0.0);
        let centre = if plane_moved {
            circle_in_plane_step(&moved, cyl_used, &circle.circle)?.center
        } else {
            circle.circle.center
        } + u * th[3]
            + v * th[4];
        let x = match &hole {
            Some((pts, c)) => {
                let h = if plane_moved {
                    circle_in_plane_step(&moved, pts, &c.circle)?.center
                } else {
                    c.circle.center
                };
                h + u * th[5] + v * th[6]
            }
            None => x_point + Vector3::new(th[5], th[6], th[7]),
        };
        flange_from(&moved, &centre, &x)
    };
    let mut steps = vec![1e-6, 1e-6, 1e-4, 1e-4, 1e-4];
    steps.extend(std::iter::repeat_n(1e-4, x_dim));
    propagate(frame, &cov, &steps)
}

#[cfg(test)]
pub(crate) mod testing {
    //! A synthetic flange in a random pose.
    use super::*;
    use crate::measure::fit::testing::*;
    use rand_chacha::ChaCha8Rng;

    /// The flange's probe points, flange frame (mm): face points on z = 0 between radii 12 and
    /// 36; `n_cyl` cylinder points on radius 40 at z ∈ [−15, −3] (behind the face) over
    /// `arc_deg` of the circle; the pin hole (radius 3) at (31.5, 0) probed `n_hole` times
    /// (none: one point at (31.5, 0, 0) is the x-reference).
    pub struct FlangeSample {
        pub face: Vec<Point3<f64>>,
        pub cylinder: Vec<Point3<f64>>,
        pub x_ref: Vec<Point3<f64>>,
    }

    pub fn flange_points(pose: &Se3, arc_deg: f64, n_hole: usize, sigma: f64, r: &mut ChaCha8Rng) -> FlangeSample {
        let at = |p: Point3<f64>, r: &mut ChaCha8Rng| pose.transform_point(&p) + noise(r, sigma);
        let face = (0..30)
            .map(|_| {
                let (rad, t) = (uniform(r, 12.0, 36.0), uniform(r, 0.0, std::f64::consts::TAU));
                at(Point3::new(rad * t.cos(), rad * t.sin(), 0.0), r)
            })
            .collect();
        let start = uniform(r, 0.0, 360.0);
        let cylinder = (0..24)
            .map(|_| {
                let t = (start + uniform(r, 0.0, arc_deg)).to_radians();
                at(Point3::new(40.0 * t.cos(), 40.0 * t.sin(), uniform(r, -15.0, -3.0)), r)
            })
            .collect();
        let x_ref = if n_hole == 0 {
            vec![at(Point3::new(31.5, 0.0, 0.0), r)]
        } else {
            (0..n_hole)
                .map(|i| {
                    let t = i as f64 / n_hole as f64 * std::f64::consts::TAU;
                    at(
                        Point3::new(31.5 + 3.0 * t.cos(), 3.0 * t.sin(), uniform(r, -4.0, -1.0)),
                        r,
                    )
                })
                .collect()
        };
        FlangeSample { face, cylinder, x_ref }
    }
}

#[cfg(test)]
mod tests {
    use super::testing::*;
    use super::*;
    use crate::measure::fit::testing::*;
    use crate::measure::frames::block::testing::random_pose;
    use crate::uncertainty::left_error;

    #[test]
    fn tip_radius_moves_the_face_back_and_shrinks_the_circle() {
        // Flange frame = tracker frame: face z = 0 (robot at z < 0), cylinder of radius 40,
        // x-reference on +x. A 3 mm ball: centres 3 mm in front of the face and on radius 43.
        let r = 3.0;
        let tau = std::f64::consts::TAU;
        let face: Vec<Point3<f64>> = (0..12)
            .map(|i| {
                let t = tau * i as f64 / 12.0;
                Point3::new(30.0 * t.cos() + (i % 3) as f64, 30.0 * t.sin(), r)
            })
            .collect();
        let cylinder: Vec<Point3<f64>> = (0..16)
            .map(|i| {
                let t = tau * i as f64 / 16.0;
                Point3::new((40.0 + r) * t.cos(), (40.0 + r) * t.sin(), -5.0 - (i % 4) as f64 * 3.0)
            })
            .collect();
        let x_ref = [Point3::new(30.0, 0.0, r)];
        let options = FlangeOptions {
            fit: FitOptions {
                tip_radius: r,
                ..FitOptions::default()
            },
            ..FlangeOptions::default()
        };
        let f = flange_frame(&face, &cylinder, &x_ref, &options).unwrap();
        assert!(left_error(f.tracker_from_flange.se3(), &Se3::identity()).norm() < 1e-9);
        assert!((f.circle.shape.radius - 40.0).abs() < 1e-9);
        assert!((f.cylinder.unwrap().shape.radius - 40.0).abs() < 1e-9);
        // Without it the origin is on the plane of the ball centres.
        let f = flange_frame(&face, &cylinder, &x_ref, &FlangeOptions::default()).unwrap();
        assert!((f.tracker_from_flange.se3().translation.z - r).abs() < 1e-9);
    }

    #[test]
    fn exact_flange_gives_the_exact_frame() {
        let mut r = rng(10);
        for n_hole in [0, 8] {
            let truth = random_pose(&mut r);
            let s = flange_points(&truth, 360.0, n_hole, 0.0, &mut r);
            let f = flange_frame(&s.face, &s.cylinder, &s.x_ref, &FlangeOptions::default()).unwrap();
            assert!(left_error(f.tracker_from_flange.se3(), &truth).norm() < 1e-9);
            assert!(f.axis_to_normal_deg.unwrap() < 1e-7);
            assert!((f.x_ref_distance - 31.5).abs() < 1e-9);
        }
    }

    #[test]
    fn noisy_flanges_are_within_tolerance_and_the_covariance_is_consistent() {
        // 1000 seeded flanges (σ = 0.05 mm; half with a probed pin hole, half with one x-reference
        // point): the pin-hole frames within 0.2° and 0.1 mm, and the mean normalized squared
        // 6-dof error of all is 6 (χ²₆) within 10 %.
        let mut r = rng(77);
        let trials = 1000;
        let mut chi2 = 0.0;
        let mut worst = (0.0_f64, 0.0_f64);
        let options = FlangeOptions {
            fit: FitOptions::with_sigma(0.05),
            ..Default::default()
        };
        for k in 0..trials {
            let truth = random_pose(&mut r);
            let n_hole = if k % 2 == 0 { 10 } else { 0 };
            let s = flange_points(&truth, 360.0, n_hole, 0.05, &mut r);
            let f = flange_frame(&s.face, &s.cylinder, &s.x_ref, &options).unwrap();
            let est = f.tracker_from_flange.se3();
            if n_hole > 0 {
                let rot = crate::geometry::so3::angle_between(&est.rotation, &truth.rotation).to_degrees();
                let trans = (est.translation - truth.translation).norm();
                assert!(
                    rot < 0.2 && trans < 0.1,
                    "trial {k}: rotation {rot}°, translation {trans} mm"
                );
                worst = (worst.0.max(rot), worst.1.max(trans));
            }
            let e = left_error(&truth, est);
            chi2 += e.dot(&(f.covariance.unwrap().try_inverse().unwrap() * e));
        }
        eprintln!("{}: worst error {:.4}°, {:.4} mm", module_path!(), worst.0, worst.1);
        let mean = chi2 / trials as f64;
        eprintln!("{}: mean χ² = {mean:.3}", module_path!());
        assert!((mean - 6.0).abs() < 0.6, "mean χ² = {mean}");
    }

    #[test]
    fn short_arc_and_x_ref_on_the_axis_are_refused() {
        let mut r = rng(12);
        let truth = random_pose(&mut r);
        // All cylinder points within a 20° arc.
        let s = flange_points(&truth, 20.0, 0, 0.05, &mut r);
        let e = flange_frame(&s.face, &s.cylinder, &s.x_ref, &FlangeOptions::default()).unwrap_err();
        assert_eq!(e.exit_code(), 1);
        assert!(e.to_string().contains("arc"), "{e}");
        // The x-reference on the axis.
        let s = flange_points(&truth, 360.0, 0, 0.05, &mut r);
        let on_axis = [truth.transform_point(&Point3::new(0.2, -0.1, 0.0))];
        let e = flange_frame(&s.face, &s.cylinder, &on_axis, &FlangeOptions::default()).unwrap_err();
        assert_eq!(e.exit_code(), 1);
        assert!(e.to_string().contains("from the flange axis"), "{e}");
        // Two x-reference points are neither a point nor a hole.
        let e = flange_frame(&s.face, &s.cylinder, &s.cylinder[..2], &FlangeOptions::default()).unwrap_err();
        assert_eq!(e.exit_code(), 2);
    }

    #[test]
    fn z_points_away_from_the_cylinder_and_a_tilted_face_is_reported() {
        let mut r = rng(13);
        let truth = random_pose(&mut r);
        let s = flange_points(&truth, 360.0, 0, 0.0, &mut r);
        let f = flange_frame(&s.face, &s.cylinder, &s.x_ref, &FlangeOptions::default()).unwrap();
        assert!(
            f.tracker_from_flange
                .se3()
                .rotation
                .matrix()
                .column(2)
                .dot(&(truth.rotation * Vector3::z()))
                > 0.999
        );
        // Tilt the face by 0.3° about the flange x axis: the angle to the cylinder axis shows it.
        let tilt = Se3::from_rotvec_translation(&Vector3::new(0.3f64.to_radians(), 0.0, 0.0), &Vector3::zeros());
        let face: Vec<Point3<f64>> = s
            .face
            .iter()
            .map(|p| truth.transform_point(&tilt.transform_point(&truth.inverse().transform_point(p))))
            .collect();
        let f = flange_frame(&face, &s.cylinder, &s.x_ref, &FlangeOptions::default()).unwrap();
        assert!(
            (f.axis_to_normal_deg.unwrap() - 0.3).abs() < 1e-6,
            "{:?}",
            f.axis_to_normal_deg
        );
    }
}
