//! The world (block) frame from three probed faces, CMM 3-2-1 style (paper section III.B).
//!
//! Each face is fitted with a plane ([`crate::measure::fit`](mod@crate::measure::fit)); normals are made to point out of
//! the block, i.e. away from the centroid `G` of all probed points (`n·(c − G) > 0`, `c` the
//! face's centroid). Then `z = n_primary`, `x = normalize(n_secondary − (n_secondary·z)·z)`,
//! `y = z × x`, and the origin is the intersection point of the three planes, the solution of
//! `[n₁ n₂ n₃]ᵀ·o = [n₁·c₁, n₂·c₂, n₃·c₃]`. The tertiary face fixes only the origin. Faces closer
//! than [`BlockOptions::min_face_angle_deg`] to parallel, or three faces whose normals are nearly
//! coplanar (meeting in a line, not a point), are refused.
//!
//! The three planes' covariances are propagated to the frame (one σ pooled over all faces when
//! none is given).

use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Point3, Rotation3, Vector3};

use crate::error::{Error, Result};
use crate::geometry::{Se3, Tracker, Transform, World};
use crate::measure::fit::{
    Fit, FitOptions, ParameterCovariance, Plane, Sigma, angle_between_directions, angle_between_lines, fit,
    orthonormal_basis,
};
use crate::measure::frames::{perturb_plane, plane_tangent_covariance};
use crate::measure::propagate::propagate;
use crate::uncertainty::Uncertain;

/// Settings of [`block_frame`].
#[derive(Debug, Clone, PartialEq)]
pub struct BlockOptions {
    /// Point σ and outlier rejection for the three plane fits.
    pub fit: FitOptions,
    /// Smallest angle (degrees) between two faces' planes; nearer to parallel is refused
    /// (default 10°).
    pub min_face_angle_deg: f64,
}

impl Default for BlockOptions {
    fn default() -> Self {
        Self {
            fit: FitOptions::default(),
            min_face_angle_deg: 10.0,
        }
    }
}

/// Angles (degrees) between the outward normals of the three faces: 90° for a right-angled
/// corner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaceAngles {
    /// Between the primary and the secondary face.
    pub primary_secondary: f64,
    /// Between the primary and the tertiary face.
    pub primary_tertiary: f64,
    /// Between the secondary and the tertiary face.
    pub secondary_tertiary: f64,
}

impl FaceAngles {
    /// The largest deviation from 90° (degrees).
    pub fn max_deviation_from_square(&self) -> f64 {
        [self.primary_secondary, self.primary_tertiary, self.secondary_tertiary]
            .iter()
            .map(|a| (a - 90.0).abs())
            .fold(0.0, f64::max)
    }
}

/// The world frame built from three faces of the block.
#[derive(Debug, Clone, PartialEq)]
pub struct BlockFrame {
    /// `tracker_from_world`.
    pub tracker_from_world: Transform<Tracker, World>,
    /// Its covariance (left tangent `(ω, v)`, rad and mm, tracker frame); `None` when σ is
    /// estimated and the faces have no redundant points.
    pub covariance: Option<Matrix6<f64>>,
    /// The plane fits of the primary, secondary and tertiary faces, normals pointing out of the
    /// block (residuals positive outside).
    pub faces: [Fit<Plane>; 3],
    /// Angles between the outward normals.
    pub angles: FaceAngles,
    /// Angle (degrees) between the tertiary face's normal and the frame's y axis (up to sign):
    /// 0 when the tertiary face is square to the other two.
    pub tertiary_to_y_deg: f64,
    /// RMS of the residuals of all used points (mm).
    pub rms: f64,
    /// Largest absolute residual of the used points (mm).
    pub max_residual: f64,
    /// The σ the covariance was computed with (mm), and whether it was given.
    pub sigma: Option<(f64, bool)>,
}

impl BlockFrame {
    /// The frame with its covariance, if there is one.
    pub fn uncertain(&self) -> Option<Uncertain<Tracker, World>> {
        self.covariance.map(|c| Uncertain::new(self.tracker_from_world, c))
    }
}

const FACE_NAMES: [&str; 3] = ["primary", "secondary", "tertiary"];

/// Build the block (world) frame from probe points on its primary, secondary and tertiary faces
/// (millimetres, tracker frame): see the module documentation.
pub fn block_frame(
    primary: &[Point3<f64>],
    secondary: &[Point3<f64>],
    tertiary: &[Point3<f64>],
    options: &BlockOptions,
) -> Result<BlockFrame> {
    let min_angle = options.min_face_angle_deg;
    check_min_face_angle(min_angle)?;
    let sets = [primary, secondary, tertiary];
    let tip = options.fit.tip_radius;
    crate::measure::fit::check_tip_radius(tip)?;
    let mut fits = fit_faces(&sets, &options.fit)?;
    check_face_angles(&fits, min_angle)?;
    orient_outward(&sets, &mut fits)?;
    let n: Vec<Vector3<f64>> = fits.iter().map(|f| f.shape.normal).collect();
    // Ball centres lie outside the faces by the tip radius: move each plane inward.
    for f in fits.iter_mut() {
        f.shape.point -= f.shape.normal * tip;
    }
    let planes: Vec<Plane> = fits.iter().map(|f| f.shape).collect();
    let frame = block_from_planes(&planes)?;
    // Residual statistics over all faces, and one pooled σ when none is given.
    let (ssq, count, max) = residual_stats(&fits);
    let sigma = match options.fit.sigma {
        Some(s) => Some((s, true)),
        None if count > 9 => Some(((ssq / (count - 9) as f64).sqrt(), false)),
        None => None,
    };
    let covariance = match sigma {
        Some((s, _)) => Some(frame_covariance(&fits, &sets, &planes, s)?),
        None => None,
    };
    let [n1, n2, n3] = [n[0], n[1], n[2]];
    let y = frame.rotation * Vector3::y();
    let deg = |a: &Vector3<f64>, b: &Vector3<f64>| angle_between_directions(a, b).to_degrees();
    let faces: [Fit<Plane>; 3] = fits
        .try_into()
        .map_err(|_| Error::degenerate("the block frame", "three faces are needed"))?;
    Ok(BlockFrame {
        tracker_from_world: Transform::from_se3(frame),
        covariance,
        faces,
        angles: FaceAngles {
            primary_secondary: deg(&n1, &n2),
            primary_tertiary: deg(&n1, &n3),
            secondary_tertiary: deg(&n2, &n3),
        },
        tertiary_to_y_deg: angle_between_lines(&n3, &y).to_degrees(),
        rms: if count > 0 { (ssq / count as f64).sqrt() } else { 0.0 },
        max_residual: max,
        sigma,
    })
}

/// Refuses a minimum face angle (degrees) that is not finite and strictly between 0° and 90°
/// (input error on `min_face_angle_deg`).
fn check_min_face_angle(min_angle: f64) -> Result<()> {
    if !(min_angle.is_finite() && min_angle > 0.0 && min_angle < 90.0) {
        return Err(
            crate::InputError::new(format!("the minimum face angle must be in (0°, 90°), got {min_angle}°"))
                .item("min_face_angle_deg")
                .into(),
        );
    }
    Ok(())
}

/// The planes through the ball centres of the three point sets (tip radius 0, no outward hint;
/// the tip radius is applied once they face outward), in order. Refuses a failed fit, named
/// after its face.
fn fit_faces(sets: &[&[Point3<f64>]; 3], fit_options: &FitOptions) -> Result<Vec<Fit<Plane>>> {
    let centres = FitOptions {
        tip_radius: 0.0,
        outward: None,
        ..fit_options.clone()
    };
    let mut fits = Vec::with_capacity(3);
    for (k, pts) in sets.iter().enumerate() {
        let f = fit::<Plane>(pts, &centres).map_err(|e| face_error(e, k))?;
        fits.push(f);
    }
    Ok(fits)
}

/// Refuses, in this order, two faces whose planes are less than `min_angle` degrees apart
/// (pairs primary–secondary, primary–tertiary, secondary–tertiary), and normals so nearly
/// coplanar that `|n₁·(n₂×n₃)| < sin(min_angle)` (no corner point).
fn check_face_angles(fits: &[Fit<Plane>], min_angle: f64) -> Result<()> {
    let n: Vec<Vector3<f64>> = fits.iter().map(|f| f.shape.normal).collect();
    for (a, b) in [(0, 1), (0, 2), (1, 2)] {
        let angle = angle_between_lines(&n[a], &n[b]).to_degrees();
        if angle < min_angle {
            return Err(Error::degenerate(
                "the block frame",
                format!(
                    "the {} and {} faces are {} (their planes are {angle:.3}° apart, less than {min_angle}°); probe \
                     three adjacent faces of the block",
                    FACE_NAMES[a],
                    FACE_NAMES[b],
                    if angle < 1e-3 {
                        "the same or parallel"
                    } else {
                        "nearly parallel"
                    }
                ),
            ));
        }
    }
    let det = n[0].dot(&n[1].cross(&n[2]));
    if det.abs() < min_angle.to_radians().sin() {
        return Err(Error::degenerate(
            "the block frame",
            format!(
                "the three faces meet in a line rather than a point (their normals are nearly coplanar, \
                 |n₁·(n₂×n₃)| = {:.4}); the origin is undetermined: probe three faces that form a corner",
                det.abs()
            ),
        ));
    }
    Ok(())
}

/// Turns each face's normal away from the centroid of all used (inlier) points of the three
/// faces. Refuses a face whose plane is within `3·rms + 1e-9·|point − centroid|` mm of that
/// centroid (outside unknown), checking the faces in order.
fn orient_outward(sets: &[&[Point3<f64>]; 3], fits: &mut [Fit<Plane>]) -> Result<()> {
    let used: Vec<Point3<f64>> = sets
        .iter()
        .zip(fits.iter())
        .flat_map(|(pts, f)| pts.iter().zip(&f.inliers).filter(|(_, k)| **k).map(|(p, _)| *p))
        .collect();
    let g = Point3::from(used.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / used.len() as f64);
    for (k, f) in fits.iter_mut().enumerate() {
        let side = f.shape.signed_distance(&g);
        let noise = 3.0 * f.rms + 1e-9 * (f.shape.point - g).norm();
        if side.abs() <= noise {
            return Err(Error::degenerate(
                "the block frame",
                format!(
                    "cannot tell the outside of the {} face: the centroid of all probed points is only {:.4} mm from \
                     its plane; probe the three faces of one corner, away from their common edges",
                    FACE_NAMES[k],
                    side.abs()
                ),
            ));
        }
        if side > 0.0 {
            flip(f);
        }
    }
    Ok(())
}

/// Sum of squares (mm²), count and largest absolute value (mm) of the inlier residuals of all
/// faces, accumulated face by face in order.
fn residual_stats(fits: &[Fit<Plane>]) -> (f64, usize, f64) {
    let (mut ssq, mut count, mut max) = (0.0, 0usize, 0.0_f64);
    for f in fits {
        for (r, k) in f.residuals.iter().zip(&f.inliers) {
            if *k {
                ssq += r * r;
                count += 1;
                max = max.max(r.abs());
            }
        }
    }
    (ssq, count, max)
}

/// The frame covariance for the pooled σ `s` (mm): each face's plane covariance at `s`,
/// propagated through [`block_covariance`]. Refuses what those refuse.
fn frame_covariance(fits: &[Fit<Plane>], sets: &[&[Point3<f64>]; 3], planes: &[Plane], s: f64) -> Result<Matrix6<f64>> {
    let covs: Vec<ParameterCovariance> = fits
        .iter()
        .zip(sets)
        .map(|(f, pts)| plane_covariance_with(f, pts, s))
        .collect::<Result<_>>()?;
    block_covariance(planes, &covs)
}

fn face_error(e: Error, k: usize) -> Error {
    match e {
        Error::Degenerate { what, reason } => Error::Degenerate {
            what: format!("{what} of the {} face", FACE_NAMES[k]),
            reason,
        },
        Error::Input(i) => Error::Input(i.item(format!("{} face", FACE_NAMES[k]))),
        other => other,
    }
}

/// Turn a plane fit around (normal, residual signs; the covariance is unchanged up to sign of
/// the normal–offset cross terms, which are zero for a plane fit at its centroid).
fn flip(f: &mut Fit<Plane>) {
    f.shape = f.shape.flipped();
    for r in &mut f.residuals {
        *r = -*r;
    }
}

/// The covariance of a plane fit for a given σ (the pooled one): `σ²·(JᵀJ)⁻¹` scales with σ², so
/// the fit's own covariance is rescaled; without one (no redundancy) it is recomputed.
fn plane_covariance_with(f: &Fit<Plane>, points: &[Point3<f64>], sigma: f64) -> Result<ParameterCovariance> {
    use crate::measure::fit::Shape;
    if let Some(c) = &f.covariance
        && c.sigma > 0.0
    {
        let mut c = c.clone();
        c.matrix *= (sigma / c.sigma).powi(2);
        c.sigma = sigma;
        c.sigma_given = true;
        return Ok(c);
    }
    let used: Vec<Point3<f64>> = points
        .iter()
        .zip(&f.inliers)
        .filter(|(_, k)| **k)
        .map(|(p, _)| *p)
        .collect();
    let (_, cov) = Plane::refine(&used, None, Sigma::Given(sigma), true)?;
    cov.ok_or_else(|| Error::degenerate("the plane covariance", "no covariance with a given σ"))
}

/// `tracker_from_world` from three outward-oriented planes.
pub(crate) fn block_from_planes(planes: &[Plane]) -> Result<Se3> {
    let z = planes[0].normal;
    let x = planes[1].normal - z * planes[1].normal.dot(&z);
    let xn = x.norm();
    if xn < 1e-12 {
        return Err(Error::degenerate(
            "the block frame",
            "the primary and secondary normals are parallel",
        ));
    }
    let x = x / xn;
    let y = z.cross(&x);
    let a = Matrix3::from_rows(&[
        planes[0].normal.transpose(),
        planes[1].normal.transpose(),
        planes[2].normal.transpose(),
    ]);
    let b = Vector3::new(planes[0].offset(), planes[1].offset(), planes[2].offset());
    let origin = a
        .lu()
        .solve(&b)
        .ok_or_else(|| Error::degenerate("the block frame", "the three planes do not meet in a point"))?;
    Ok(Se3::new(
        Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z])),
        origin,
    ))
}

fn block_covariance(planes: &[Plane], covs: &[ParameterCovariance]) -> Result<Matrix6<f64>> {
    let bases: Vec<(Vector3<f64>, Vector3<f64>)> = planes.iter().map(|p| orthonormal_basis(&p.normal)).collect();
    let mut sigma = DMatrix::zeros(9, 9);
    for (k, c) in covs.iter().enumerate() {
        let t = plane_tangent_covariance(c, &bases[k].0, &bases[k].1);
        sigma.fixed_view_mut::<3, 3>(3 * k, 3 * k).copy_from(&t);
    }
    let frame = |theta: &DVector<f64>| {
        let moved: Vec<Plane> = (0..3)
            .map(|k| {
                perturb_plane(
                    &planes[k],
                    &bases[k].0,
                    &bases[k].1,
                    &theta.as_slice()[3 * k..3 * k + 3],
                )
            })
            .collect();
        block_from_planes(&moved)
    };
    propagate(frame, &sigma, &[1e-6, 1e-6, 1e-4, 1e-6, 1e-6, 1e-4, 1e-6, 1e-6, 1e-4])
}

#[cfg(test)]
pub(crate) mod testing {
    //! A synthetic block corner in a random pose.
    use super::*;
    use crate::measure::fit::testing::*;
    use rand_chacha::ChaCha8Rng;

    /// A random pose of the world frame in the tracker frame (the tracker 1.5–3 m away).
    pub fn random_pose(r: &mut ChaCha8Rng) -> Se3 {
        Se3::from_rotvec_translation(
            &(unit(r) * uniform(r, 0.0, 3.1)),
            &Vector3::new(
                uniform(r, -500.0, 500.0),
                uniform(r, -500.0, 500.0),
                uniform(r, 1500.0, 3000.0),
            ),
        )
    }

    /// Points on the three faces of the corner of a block occupying x, y, z ≤ 0 in the world
    /// frame: primary z = 0 (outward +z), secondary x = 0 (outward +x), tertiary y = 0 (outward +y,
    /// so it is the frame's y axis). `n` points per face, 5–100 mm from the corner, noise σ.
    pub fn block_points(world: &Se3, n: usize, sigma: f64, r: &mut ChaCha8Rng) -> [Vec<Point3<f64>>; 3] {
        let face = |f: &dyn Fn(f64, f64) -> Point3<f64>, r: &mut ChaCha8Rng| -> Vec<Point3<f64>> {
            (0..n)
                .map(|_| {
                    let (a, b) = (uniform(r, -100.0, -5.0), uniform(r, -100.0, -5.0));
                    world.transform_point(&f(a, b)) + noise(r, sigma)
                })
                .collect()
        };
        let p = face(&|a, b| Point3::new(a, b, 0.0), r);
        let s = face(&|a, b| Point3::new(0.0, a, b), r);
        let t = face(&|a, b| Point3::new(a, 0.0, b), r);
        [p, s, t]
    }
}

#[cfg(test)]
mod tests {
    use super::testing::*;
    use super::*;
    use crate::measure::fit::testing::*;
    use crate::uncertainty::left_error;

    #[test]
    fn tip_radius_moves_the_faces_into_the_block() {
        // A block at x, y, z < 0 with faces x = 0, y = 0, z = 0; a 3 mm ball's centres lie 3 mm
        // outside each face.
        let r = 3.0;
        let grid = |f: &dyn Fn(f64, f64) -> Point3<f64>| -> Vec<Point3<f64>> {
            (0..5)
                .flat_map(|i| (0..4).map(move |j| (i, j)))
                .map(|(i, j)| f(-5.0 - 10.0 * i as f64, -5.0 - 12.0 * j as f64))
                .collect()
        };
        let primary = grid(&|a, b| Point3::new(a, b, r));
        let secondary = grid(&|a, b| Point3::new(r, a, b));
        let tertiary = grid(&|a, b| Point3::new(a, r, b));
        let options = |tip_radius| BlockOptions {
            fit: FitOptions {
                tip_radius,
                ..FitOptions::default()
            },
            ..BlockOptions::default()
        };
        let f = block_frame(&primary, &secondary, &tertiary, &options(r)).unwrap();
        let t = f.tracker_from_world.se3();
        assert!(t.translation.norm() < 1e-9, "{:?}", t.translation);
        assert!(crate::geometry::so3::angle_between(&t.rotation, &nalgebra::Rotation3::identity()) < 1e-12);
        // Without it the corner is that of the ball centres.
        let f = block_frame(&primary, &secondary, &tertiary, &options(0.0)).unwrap();
        assert!((f.tracker_from_world.se3().translation - Vector3::new(r, r, r)).norm() < 1e-9);
    }

    fn given(sigma: f64) -> BlockOptions {
        BlockOptions {
            fit: FitOptions {
                sigma: Some(sigma),
                robust: None,
                ..Default::default()
            },
            ..Default::default()
        }
    }

    #[test]
    fn exact_corner_gives_the_exact_frame() {
        let mut r = rng(1);
        let truth = random_pose(&mut r);
        let [p, s, t] = block_points(&truth, 8, 0.0, &mut r);
        let b = block_frame(&p, &s, &t, &BlockOptions::default()).unwrap();
        assert!(left_error(b.tracker_from_world.se3(), &truth).norm() < 1e-9);
        assert!((b.angles.max_deviation_from_square()) < 1e-9);
        assert!(b.tertiary_to_y_deg < 1e-9);
    }

    #[test]
    fn noisy_corners_are_within_tolerance_and_the_covariance_is_consistent() {
        // 1000 seeded corners, σ = 0.05 mm, 50 points per face: every frame within 0.2° and
        // 0.1 mm, and the mean of the normalized squared 6-dof error is 6 (χ²₆) within 10 %
        // (also with σ estimated, on 250 of them).
        let mut r = rng(2024);
        let trials = 1000;
        let (mut chi2, mut chi2_est) = (0.0, 0.0);
        let mut worst = (0.0_f64, 0.0_f64);
        for k in 0..trials {
            let truth = random_pose(&mut r);
            let [p, s, t] = block_points(&truth, 50, 0.05, &mut r);
            let b = block_frame(&p, &s, &t, &given(0.05)).unwrap();
            let est = b.tracker_from_world.se3();
            let rot = crate::geometry::so3::angle_between(&est.rotation, &truth.rotation).to_degrees();
            let trans = (est.translation - truth.translation).norm();
            assert!(rot < 0.2 && trans < 0.1, "rotation {rot}°, translation {trans} mm");
            worst = (worst.0.max(rot), worst.1.max(trans));
            let e = left_error(&truth, est);
            chi2 += e.dot(&(b.covariance.unwrap().try_inverse().unwrap() * e));
            // With σ estimated from the residuals (pooled over the faces), every fourth trial.
            if k % 4 == 0 {
                let b2 = block_frame(&p, &s, &t, &BlockOptions::default()).unwrap();
                chi2_est += e.dot(&(b2.covariance.unwrap().try_inverse().unwrap() * e));
            }
        }
        eprintln!("{}: worst error {:.4}°, {:.4} mm", module_path!(), worst.0, worst.1);
        let mean = chi2 / trials as f64;
        eprintln!("{}: mean χ² = {mean:.3}", module_path!());
        assert!((mean - 6.0).abs() < 0.6, "mean χ² with σ given = {mean}");
        let mean = chi2_est / (trials / 4) as f64;
        eprintln!("{}: mean χ² = {mean:.3}", module_path!());
        assert!((mean - 6.0).abs() < 0.6, "mean χ² with σ estimated = {mean}");
    }

    #[test]
    fn outward_normals_and_angles_of_a_skewed_block() {
        // Tilt the secondary face by 0.5° about the world y axis: the reported angle shows it.
        let mut r = rng(3);
        let truth = random_pose(&mut r);
        let [p, _, t] = block_points(&truth, 10, 0.0, &mut r);
        let tilt = crate::geometry::so3::exp(&Vector3::new(0.0, 0.5f64.to_radians(), 0.0));
        let s: Vec<Point3<f64>> = (0..10)
            .map(|i| {
                let q = tilt * Point3::new(0.0, -20.0 - 10.0 * i as f64, -15.0 - 12.0 * (i % 4) as f64);
                truth.transform_point(&q)
            })
            .collect();
        let b = block_frame(&p, &s, &t, &BlockOptions::default()).unwrap();
        assert!((b.angles.primary_secondary - 90.5).abs() < 1e-6, "{:?}", b.angles);
        for (k, f) in b.faces.iter().enumerate() {
            // Outward: the face normals, in world coordinates, are +z, +x, +y.
            let w = truth.inverse().transform_vector(&f.shape.normal);
            assert!(w[[2, 0, 1][k]] > 0.99, "face {k}: {w}");
        }
    }

    #[test]
    fn parallel_identical_and_prism_faces_are_refused() {
        let mut r = rng(4);
        let truth = random_pose(&mut r);
        let [p, s, t] = block_points(&truth, 10, 0.01, &mut r);
        // The same face twice.
        let e = block_frame(&p, &p, &t, &BlockOptions::default()).unwrap_err();
        assert_eq!(e.exit_code(), 1);
        assert!(
            e.to_string()
                .contains("primary and secondary faces are the same or parallel"),
            "{e}"
        );
        // Three parallel faces (the primary shifted).
        let p2: Vec<Point3<f64>> = p
            .iter()
            .map(|q| q + truth.rotation * Vector3::new(0.0, 0.0, -30.0))
            .collect();
        let p3: Vec<Point3<f64>> = p
            .iter()
            .map(|q| q + truth.rotation * Vector3::new(0.0, 0.0, -60.0))
            .collect();
        let e = block_frame(&p, &p2, &p3, &BlockOptions::default()).unwrap_err();
        assert!(e.to_string().contains("parallel"), "{e}");
        // Three faces of a prism: a 45° chamfer between the primary and the secondary face has its
        // normal in their normals' plane, so the three planes meet in a line.
        let chamfer: Vec<Point3<f64>> = (0..10)
            .map(|i| {
                let a = -10.0 - 8.0 * i as f64;
                let b = -20.0 - 13.0 * (i % 5) as f64;
                truth.transform_point(&Point3::new(a, b, -100.0 - a))
            })
            .collect();
        let e = block_frame(&p, &s, &chamfer, &BlockOptions::default()).unwrap_err();
        assert!(e.to_string().contains("meet in a line"), "{e}");
    }
}
