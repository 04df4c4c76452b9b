//! Checks of the motion data before solving, naming the offending pairs by id.
//!
//! * **Enough poses and enough rotation**: at least 3 stations, and at least
//!   [`CheckOptions::min_rotating_motions`] (default 2, the mathematical minimum) *independent*
//!   motions rotating more than [`CheckOptions::min_motion_rotation_deg`] (independent: the
//!   number of edges of a spanning forest of the graph whose edges are the rotating motions, i.e.
//!   stations − components). With all pairs of 3 stations there are 3 motions but only 2
//!   independent ones, which determine X when their axes are not parallel.
//! * **Observability**: how precisely the data can determine X, predicted before solving. The
//!   station residuals of [`crate::motion::nonlinear`] are linearized at Park's solution; each
//!   station is given isotropic noise `σ_r = σ_θ/√2` (rotation, rad) and `σ_t = σ_d/√2`
//!   (translation) from the screw-invariant disagreements `σ_θ`, `σ_d` of the motions (a motion
//!   combines two stations), floored at [`CheckOptions::noise_floor_deg`] and
//!   [`CheckOptions::noise_floor_mm`]; the covariance of X is the X block of `(JᵀWJ)⁻¹` (Y
//!   marginalized). If the largest standard deviation of X's rotation exceeds
//!   [`CheckOptions::max_std_rotation_deg`] or that of its translation exceeds
//!   [`CheckOptions::max_std_translation_mm`], the data are refused with the direction that is
//!   not determined (the eigenvector of the worst block) and the reason in terms of the motions.
//!   This replaces a count of motions: 3 stations rotating about well-spread axes are accepted
//!   (the paper's own verification), 30 stations rotating about nearly one axis are not.
//! * **Rotation axes not all parallel**: if every rotating motion turns about one axis `u`, the
//!   translation of X along `u` cannot be determined (Shiu & Ahmad 1989; Chen 1991). The spread of
//!   the axes is `atan2(√(λ₂+λ₃), √λ₁)` with `λ` the eigenvalues of `Σ uᵢuᵢᵀ`.
//! * **Pure translations**: with no rotating motion the translation of X is unobservable.
//! * **Screw invariants** (Chen 1991; HALCON's `check_hand_eye_calibration_input_poses`): for
//!   every motion, `A = X·B·X⁻¹` has the same rotation angle θ and the same translation along the
//!   screw axis `d = u·t` as `B`. Differences beyond the noise (estimated robustly from all motions)
//!   mark the motion; a station whose motions are inconsistent with most others is named.
//! * **Units**: the pitches `d_A` and `d_B` are equal in the same unit; a ratio near 1000 means one
//!   side is in metres and the other in millimetres.
//!
//! Failures that leave X undetermined are [`Error::Degenerate`] (exit code 1), never a number.

use nalgebra::{Matrix3, Vector3};

use crate::error::Error;
use crate::geometry::so3;
use crate::motion::pairs::{Motion, PoseSet};
use crate::stats::median;

/// Thresholds of the checks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CheckOptions {
    /// A motion "rotates" above this angle, degrees (default 5°).
    pub min_motion_rotation_deg: f64,
    /// Independent rotating motions required (default 2, the mathematical minimum; the
    /// observability test decides whether they suffice).
    pub min_rotating_motions: usize,
    /// Below this RMS angle of the rotation axes from a common axis, degrees, the axes count as
    /// parallel and the data as degenerate (default 2°).
    pub min_axis_spread_deg: f64,
    /// Smallest rotation-angle disagreement that is flagged, degrees (default 0.05°).
    pub screw_angle_floor_deg: f64,
    /// Smallest pitch disagreement that is flagged, mm (default 0.5 mm).
    pub screw_pitch_floor_mm: f64,
    /// A motion is flagged when its disagreement exceeds this many robust standard deviations
    /// (default 4).
    pub screw_sigmas: f64,
    /// Largest predicted standard deviation of X's rotation, degrees (default 1°).
    pub max_std_rotation_deg: f64,
    /// Largest predicted standard deviation of X's translation, mm (default 10 mm).
    pub max_std_translation_mm: f64,
    /// Smallest motion rotation noise assumed by the prediction, degrees (default 0.05°, a good
    /// robot with a good board pose): noise-free data are judged by their geometry at this noise.
    pub noise_floor_deg: f64,
    /// Smallest motion translation noise assumed by the prediction, mm (default 0.5 mm).
    pub noise_floor_mm: f64,
}

impl Default for CheckOptions {
    fn default() -> Self {
        Self {
            min_motion_rotation_deg: 5.0,
            min_rotating_motions: 2,
            min_axis_spread_deg: 2.0,
            screw_angle_floor_deg: 0.05,
            screw_pitch_floor_mm: 0.5,
            screw_sigmas: 4.0,
            max_std_rotation_deg: 1.0,
            max_std_translation_mm: 10.0,
            noise_floor_deg: 0.05,
            noise_floor_mm: 0.5,
        }
    }
}

/// The screw invariants of one motion.
#[derive(Debug, Clone, PartialEq)]
pub struct ScrewCheck {
    /// Ids of the two stations.
    pub ids: (String, String),
    /// Rotation angles of A and B, degrees.
    pub angle_deg: (f64, f64),
    /// Translations along the screw axis of A and B, mm.
    pub pitch: (f64, f64),
    /// `|θ_A − θ_B|` in units of the robust noise estimate.
    pub angle_score: f64,
    /// `|d_A − d_B|` in units of the robust noise estimate.
    pub pitch_score: f64,
    /// Beyond [`CheckOptions::screw_sigmas`] in either.
    pub flagged: bool,
}

/// How consistent one station is with the others.
#[derive(Debug, Clone, PartialEq)]
pub struct StationScore {
    /// The pair's id.
    pub id: String,
    /// Median over the station's motions of the larger screw score: about 1 for a station with
    /// ordinary noise, large for a station inconsistent with most others.
    pub score: f64,
    /// `score` beyond [`CheckOptions::screw_sigmas`].
    pub flagged: bool,
}

/// What the checks found. Produced only where X is determined.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionReport {
    /// Number of stations.
    pub stations: usize,
    /// Number of motions (pairs of stations).
    pub motions: usize,
    /// Motions rotating more than the threshold (both A and B).
    pub rotating_motions: usize,
    /// Independent rotating motions (stations − connected components of the rotating-motion graph).
    pub independent_rotating_motions: usize,
    /// RMS angle of the rotation axes of A from their common axis, degrees.
    pub axis_spread_deg: f64,
    /// Robust noise estimate of the rotation-angle disagreement, degrees.
    pub angle_noise_deg: f64,
    /// Robust noise estimate of the pitch disagreement, mm.
    pub pitch_noise_mm: f64,
    /// Screw invariants of the rotating motions.
    pub screw: Vec<ScrewCheck>,
    /// Stations ranked from least to most consistent (largest score first).
    pub ranking: Vec<StationScore>,
    /// The predicted precision of X (see the module documentation).
    pub observability: Observability,
    /// Things the user should know that do not stop the solve.
    pub warnings: Vec<String>,
}

impl MotionReport {
    /// Ids of the flagged stations, worst first.
    pub fn flagged_ids(&self) -> Vec<&str> {
        self.ranking
            .iter()
            .filter(|s| s.flagged)
            .map(|s| s.id.as_str())
            .collect()
    }
}

/// The precision of X predicted from the motions' geometry and the screw-invariant noise.
#[derive(Debug, Clone, PartialEq)]
pub struct Observability {
    /// Station noise assumed: rotation (rad) and translation (mm), 1σ per axis.
    pub station_noise: (f64, f64),
    /// Largest standard deviation of X's rotation, degrees, and its axis (parent frame of X).
    pub std_rotation_deg: (f64, Vector3<f64>),
    /// Largest standard deviation of X's translation, mm, and its direction.
    pub std_translation_mm: (f64, Vector3<f64>),
    /// The predicted 6×6 covariance of X (left perturbation, rad² and mm²).
    pub covariance: nalgebra::Matrix6<f64>,
}

/// Rotation axis (unit) and angle (rad) of a rotation; the axis is `None` below 1e-9 rad.
fn axis_angle(r: &nalgebra::Rotation3<f64>) -> (Option<Vector3<f64>>, f64) {
    let w = so3::log(r);
    let a = w.norm();
    if a < 1e-9 { (None, a) } else { (Some(w / a), a) }
}

/// Number of edges of a spanning forest of the graph on `n` nodes with the given edges.
fn independent_edges(n: usize, edges: impl Iterator<Item = (usize, usize)>) -> usize {
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    let mut count = 0;
    for (a, b) in edges {
        let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
        if ra != rb {
            parent[ra] = rb;
            count += 1;
        }
    }
    count
}

/// The common axis of a set of unit axes (sign-free) and the RMS angle from it, degrees.
fn axis_spread(axes: &[Vector3<f64>]) -> (Vector3<f64>, f64) {
    let mut s = Matrix3::zeros();
    for u in axes {
        s += u * u.transpose();
    }
    let eig = s.symmetric_eigen();
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let l1 = eig.eigenvalues[order[0]].max(0.0);
    let rest = (eig.eigenvalues[order[1]].max(0.0) + eig.eigenvalues[order[2]].max(0.0)).sqrt();
    let axis = eig.eigenvectors.column(order[0]).into_owned();
    (axis, rest.atan2(l1.sqrt()).to_degrees())
}

fn fmt_axis(u: &Vector3<f64>) -> String {
    // Make the largest component positive so that the printed axis is stable.
    let k = u.iamax();
    let u = if u[k] < 0.0 { -u } else { *u };
    format!("({:.3}, {:.3}, {:.3})", u.x, u.y, u.z)
}

/// Run the checks on a pose set. `Err(Error::Degenerate)` names what cannot be determined.
pub fn check_motions(set: &PoseSet, options: &CheckOptions) -> Result<MotionReport, Error> {
    let x_name = set.setup.x_name();
    let n = set.pairs.len();
    if n < 3 {
        return Err(Error::degenerate(
            &x_name,
            format!(
                "{n} pose pair(s) given; at least 3 are needed (2 motions with rotation axes that are not parallel), \
                 and many more for a checked result"
            ),
        ));
    }
    let motions = set.motions();
    check_motion_list(set, &motions, options)
}

/// The checks on a given list of motions of `set` (see [`check_motions`]).
pub fn check_motion_list(set: &PoseSet, motions: &[Motion], options: &CheckOptions) -> Result<MotionReport, Error> {
    let x_name = set.setup.x_name();
    let n = set.pairs.len();
    let min_rot = options.min_motion_rotation_deg.to_radians();
    let rotating: Vec<&Motion> = motions
        .iter()
        .filter(|m| m.angle_a() > min_rot && m.angle_b() > min_rot)
        .collect();
    let independent = independent_edges(n, rotating.iter().map(|m| (m.i, m.j)));
    let mut warnings = Vec::new();

    unit_check(set, motions, &mut warnings)?;

    if rotating.is_empty() {
        return Err(Error::degenerate(
            &x_name,
            format!(
                "no motion rotates more than {:.1}°: with (nearly) pure translations the translation of {x_name} is \
                 unobservable; move the robot so that the flange rotates between poses, about at least two different axes",
                options.min_motion_rotation_deg
            ),
        ));
    }
    let axes: Vec<Vector3<f64>> = rotating.iter().filter_map(|m| axis_angle(&m.a.rotation).0).collect();
    let (axis, spread) = axis_spread(&axes);
    if spread < options.min_axis_spread_deg || independent < 2 {
        return Err(Error::degenerate(
            &x_name,
            format!(
                "every motion rotates about one axis u = {} in the {} frame (spread of the axes {spread:.2}°, \
                 less than {:.1}°): the translation of {x_name} along u is unobservable (and its rotation about u too \
                 if the translations are all along u); add poses that rotate the flange about a different axis",
                fmt_axis(&axis),
                set.setup.motion_frame(),
                options.min_axis_spread_deg
            ),
        ));
    }
    if independent < options.min_rotating_motions.max(2) {
        return Err(Error::degenerate(
            &x_name,
            format!(
                "too few motions: {independent} independent motion(s) rotate more than {:.1}° ({} poses), at least {} \
                 are required (CheckOptions::min_rotating_motions); add poses with different orientations",
                options.min_motion_rotation_deg,
                n,
                options.min_rotating_motions.max(2)
            ),
        ));
    }
    if spread < 10.0 {
        warnings.push(format!(
            "the rotation axes are nearly parallel (spread {spread:.1}° about {} in the {} frame): the translation of {x_name} \
             along that axis is poorly determined",
            fmt_axis(&axis),
            set.setup.motion_frame()
        ));
    }

    let (screw, angle_noise_deg, pitch_noise_mm) = screw_checks(set, &rotating, options);
    let ranking = rank_stations(set, &rotating, &screw, options);
    let observability = observability(set, motions, angle_noise_deg, pitch_noise_mm, options)?;
    let (sr, ar) = observability.std_rotation_deg;
    let (st, at) = observability.std_translation_mm;
    let frame = set.setup.x_frames().0;
    let why = |part: &str| {
        let (what, limit) = if part == "rotation" {
            (
                format!("{sr:.3}° about {}", fmt_axis(&ar)),
                format!("CheckOptions::max_std_rotation_deg = {}°", options.max_std_rotation_deg),
            )
        } else {
            (
                format!("{st:.2} mm along {}", fmt_axis(&at)),
                format!(
                    "CheckOptions::max_std_translation_mm = {} mm",
                    options.max_std_translation_mm
                ),
            )
        };
        format!(
            "the {part} of {x_name} is not determined by these poses: predicted ±{what} in the {frame} frame \
             (1σ, from the geometry of the {n} poses and a station noise of {:.3}° / {:.3} mm estimated from the \
             screw invariants; limit {limit}); the rotation axes of the motions spread {spread:.1}° about u = {} in \
             the {} frame; add poses that rotate the flange about other axes",
            observability.station_noise.0.to_degrees(),
            observability.station_noise.1,
            fmt_axis(&axis),
            set.setup.motion_frame()
        )
    };
    if st.is_nan() || st > options.max_std_translation_mm {
        return Err(Error::degenerate(&x_name, why("translation")));
    }
    if sr.is_nan() || sr > options.max_std_rotation_deg {
        return Err(Error::degenerate(&x_name, why("rotation")));
    }
    Ok(MotionReport {
        stations: n,
        motions: motions.len(),
        rotating_motions: rotating.len(),
        independent_rotating_motions: independent,
        axis_spread_deg: spread,
        angle_noise_deg,
        pitch_noise_mm,
        screw,
        ranking,
        observability,
        warnings,
    })
}

/// The predicted covariance of X (see the module documentation).
fn observability(
    set: &PoseSet,
    motions: &[Motion],
    angle_noise_deg: f64,
    pitch_noise_mm: f64,
    options: &CheckOptions,
) -> Result<Observability, Error> {
    use crate::motion::axxb::closed_form;
    use crate::motion::method::AxxbMethod;
    use crate::solve::Problem;
    use nalgebra::{DMatrix, Matrix6};
    let x_name = set.setup.x_name();
    let x = closed_form(AxxbMethod::Park, motions, 2.0, &x_name)?;
    let y = set.robot_side(0) * x * set.camera_side(0);
    // A motion combines two stations: σ_station = σ_motion/√2.
    let sr = angle_noise_deg.max(options.noise_floor_deg).to_radians() / 2f64.sqrt();
    let st = pitch_noise_mm.max(options.noise_floor_mm) / 2f64.sqrt();
    let w = Matrix6::from_diagonal(&nalgebra::Vector6::new(
        1.0 / sr,
        1.0 / sr,
        1.0 / sr,
        1.0 / st,
        1.0 / st,
        1.0 / st,
    ));
    let problem = crate::motion::stations::Stations::new(set, vec![w; set.pairs.len()]);
    let mut j = DMatrix::zeros(problem.num_residuals(), 12);
    problem.jacobian(&(x, y), &mut j);
    let h = j.transpose() * &j;
    // Scale to unit diagonal before inverting (rotation and translation differ by orders of
    // magnitude); a direction without information is reported as infinitely uncertain.
    let d = h.diagonal().map(|v| if v > 0.0 { 1.0 / v.sqrt() } else { 0.0 });
    let c = DMatrix::from_fn(12, 12, |r, k| h[(r, k)] * d[r] * d[k]);
    let eig = c.symmetric_eigen();
    let largest = eig.eigenvalues.iter().copied().fold(0.0, f64::max);
    let mut inv = DMatrix::zeros(12, 12);
    for (i, &l) in eig.eigenvalues.iter().enumerate() {
        let v = eig.eigenvectors.column(i);
        let scale = if l > 1e-14 * largest { 1.0 / l } else { 1e300 };
        inv += v * v.transpose() * scale;
    }
    let covariance = Matrix6::from_fn(|r, k| inv[(r, k)] * d[r] * d[k]);
    let covariance = if covariance.iter().all(|v| v.is_finite()) && d.iter().take(6).all(|v| *v > 0.0) {
        covariance
    } else {
        Matrix6::from_diagonal_element(f64::INFINITY)
    };
    let ((rot, rot_axis), (tr, tr_axis)) = crate::motion::stations::worst_directions(&covariance);
    Ok(Observability {
        station_noise: (sr, st),
        std_rotation_deg: (rot.to_degrees(), rot_axis),
        std_translation_mm: (tr, tr_axis),
        covariance,
    })
}

/// Pitches `d = u·t` of A and B (mm) with `u` the rotation axis; near 180° the axis sign is
/// ambiguous and only `|d|` is compared.
fn pitches(m: &Motion) -> Option<(f64, f64, bool)> {
    let (ua, _) = axis_angle(&m.a.rotation);
    let (ub, _) = axis_angle(&m.b.rotation);
    let (ua, ub) = (ua?, ub?);
    let near_pi = m.angle_a().max(m.angle_b()) > 179f64.to_radians();
    Some((ua.dot(&m.a.translation), ub.dot(&m.b.translation), near_pi))
}

fn screw_checks(set: &PoseSet, rotating: &[&Motion], options: &CheckOptions) -> (Vec<ScrewCheck>, f64, f64) {
    let mut raw = Vec::with_capacity(rotating.len());
    for m in rotating {
        let da = (m.angle_a() - m.angle_b()).abs().to_degrees();
        let (pa, pb, dp) = match pitches(m) {
            Some((pa, pb, near_pi)) => {
                let d = if near_pi {
                    (pa.abs() - pb.abs()).abs()
                } else {
                    (pa - pb).abs()
                };
                (pa, pb, d)
            }
            None => (0.0, 0.0, 0.0),
        };
        raw.push((m, da, pa, pb, dp));
    }
    // Robust standard deviations of the disagreements (their expected value is 0).
    let sigma_angle = 1.4826 * median(&raw.iter().map(|r| r.1).collect::<Vec<_>>());
    let sigma_pitch = 1.4826 * median(&raw.iter().map(|r| r.4).collect::<Vec<_>>());
    let k = options.screw_sigmas;
    let scale_angle = sigma_angle.max(options.screw_angle_floor_deg / k);
    let scale_pitch = sigma_pitch.max(options.screw_pitch_floor_mm / k);
    let checks = raw
        .into_iter()
        .map(|(m, da, pa, pb, dp)| {
            let angle_score = da / scale_angle;
            let pitch_score = dp / scale_pitch;
            ScrewCheck {
                ids: (set.pairs[m.i].id.clone(), set.pairs[m.j].id.clone()),
                angle_deg: (m.angle_a().to_degrees(), m.angle_b().to_degrees()),
                pitch: (pa, pb),
                angle_score,
                pitch_score,
                flagged: angle_score > k || pitch_score > k,
            }
        })
        .collect();
    (checks, sigma_angle, sigma_pitch)
}

fn rank_stations(
    set: &PoseSet,
    rotating: &[&Motion],
    screw: &[ScrewCheck],
    options: &CheckOptions,
) -> Vec<StationScore> {
    let mut per_station: Vec<Vec<f64>> = vec![Vec::new(); set.pairs.len()];
    for (m, s) in rotating.iter().zip(screw) {
        let e = s.angle_score.max(s.pitch_score);
        per_station[m.i].push(e);
        per_station[m.j].push(e);
    }
    let mut ranking: Vec<StationScore> = per_station
        .iter()
        .enumerate()
        .filter(|(_, v)| !v.is_empty())
        .map(|(i, v)| {
            let score = median(v);
            StationScore {
                id: set.pairs[i].id.clone(),
                score,
                flagged: score > options.screw_sigmas,
            }
        })
        .collect();
    ranking.sort_by(|a, b| b.score.total_cmp(&a.score));
    ranking
}

/// Compare the scale of the robot and camera translations (pitches if available, else motion
/// lengths). A factor near 1000 is a metre/millimetre mix-up and stops the solve.
fn unit_check(set: &PoseSet, motions: &[Motion], warnings: &mut Vec<String>) -> Result<(), Error> {
    let lengths_a: Vec<f64> = motions.iter().map(|m| m.a.translation.norm()).collect();
    let lengths_b: Vec<f64> = motions.iter().map(|m| m.b.translation.norm()).collect();
    let typical = median(&lengths_a).max(median(&lengths_b));
    if typical <= 0.0 {
        return Ok(());
    }
    let ratios: Vec<f64> = motions
        .iter()
        .filter(|m| m.angle_a() > 2f64.to_radians())
        .filter_map(pitches)
        .filter(|(pa, pb, _)| pa.abs() > 0.05 * typical && pb.abs() > 1e-6 * typical)
        .map(|(pa, pb, _)| (pa / pb).abs())
        .collect();
    let ratio = if ratios.len() >= 3 {
        median(&ratios)
    } else {
        let b = median(&lengths_b);
        if b > 0.0 { median(&lengths_a) / b } else { 1.0 }
    };
    let unit = set.unit;
    let name = set.setup.x_name();
    if !(1.0 / 200.0..=200.0).contains(&ratio) {
        let (big, small) = if ratio > 1.0 {
            ("robot", "camera")
        } else {
            ("camera", "robot")
        };
        return Err(Error::degenerate(
            name,
            format!(
                "the {big} translations are {:.0}× the {small} translations along the same screw axes: one side is in \
                 metres and the other in millimetres (the file says `{unit}` for both); give each transform its own \
                 `units` or convert one side",
                if ratio > 1.0 { ratio } else { 1.0 / ratio }
            ),
        ));
    }
    // Plausibility of the robot poses themselves (a reach of 0.8 "mm").
    let reach: Vec<f64> = set
        .pairs
        .iter()
        .map(|p| p.base_from_flange.translation.norm())
        .collect();
    let r = median(&reach);
    if r > 0.0 && r < 5.0 {
        warnings.push(format!(
            "the flange is a median {:.3} mm from the base: the poses look like metres written as millimetres; write \
             \"units\": \"m\"",
            r
        ));
    } else if r > 20_000.0 {
        warnings.push(format!(
            "the flange is a median {:.1} m from the base: the poses look like millimetres written as metres; write \
             \"units\": \"mm\"",
            r / 1000.0
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::LengthUnit;
    use crate::motion::pairs::{PosePair, Setup};
    use nalgebra::Vector3;

    fn t(w: [f64; 3], p: [f64; 3]) -> crate::geometry::Se3 {
        crate::geometry::Se3::from_rotvec_translation(&Vector3::from(w), &Vector3::from(p))
    }

    fn set_from_robot(robots: &[crate::geometry::Se3]) -> PoseSet {
        let x = t([0.1, 0.2, -1.0], [40.0, -20.0, 60.0]);
        let y = t([3.0, 0.1, 0.0], [700.0, 0.0, 0.0]);
        let pairs = robots
            .iter()
            .enumerate()
            .map(|(k, r)| PosePair {
                id: format!("pose{k}"),
                base_from_flange: *r,
                camera_from_target: x.inverse() * r.inverse() * y,
                camera_covariance: None,
            })
            .collect();
        PoseSet::new(Setup::EyeInHand, LengthUnit::Millimetre, pairs).unwrap()
    }

    #[test]
    fn independent_edges_of_a_triangle_is_two() {
        assert_eq!(independent_edges(3, [(0, 1), (0, 2), (1, 2)].into_iter()), 2);
        assert_eq!(independent_edges(4, [(0, 1), (2, 3)].into_iter()), 2);
    }

    #[test]
    fn rotations_about_one_axis_name_the_axis() {
        let robots: Vec<_> = (0..6)
            .map(|k| {
                t(
                    [0.0, 0.0, 0.3 * k as f64],
                    [400.0 + 30.0 * k as f64, 10.0 * k as f64, 500.0],
                )
            })
            .collect();
        let e = check_motions(&set_from_robot(&robots), &CheckOptions::default()).unwrap_err();
        let msg = e.to_string();
        assert_eq!(e.exit_code(), 1);
        assert!(msg.contains("one axis u = (0.000, 0.000, 1.000)"), "{msg}");
        assert!(msg.contains("along u is unobservable"), "{msg}");
    }

    #[test]
    fn pure_translations_and_two_poses_are_degenerate() {
        let robots: Vec<_> = (0..5)
            .map(|k| {
                t(
                    [0.2, 0.1, 0.0],
                    [400.0 + 50.0 * k as f64, 20.0 * k as f64, 500.0 - 10.0 * k as f64],
                )
            })
            .collect();
        let e = check_motions(&set_from_robot(&robots), &CheckOptions::default()).unwrap_err();
        assert!(e.to_string().contains("no motion rotates"), "{e}");
        let e = check_motions(&set_from_robot(&robots[..2]), &CheckOptions::default()).unwrap_err();
        assert!(e.to_string().contains("2 pose pair(s)"), "{e}");
    }

    #[test]
    fn a_corrupted_station_is_ranked_first() {
        let robots: Vec<_> = (0..8)
            .map(|k| {
                let f = k as f64;
                t(
                    [0.4 * (f * 1.3).sin(), 0.5 * (f * 0.7).cos(), 0.3 * f],
                    [400.0 + 20.0 * f, 30.0 * (f * 2.0).sin(), 500.0],
                )
            })
            .collect();
        let mut set = set_from_robot(&robots);
        // Station 5's camera pose is off by 3° and 10 mm.
        set.pairs[5].camera_from_target = t([0.05, 0.0, 0.0], [10.0, 0.0, 0.0]) * set.pairs[5].camera_from_target;
        let report = check_motions(&set, &CheckOptions::default()).unwrap();
        assert_eq!(report.ranking[0].id, "pose5");
        assert_eq!(report.flagged_ids(), vec!["pose5"]);
    }

    #[test]
    fn metres_against_millimetres_is_refused() {
        let robots: Vec<_> = (0..6)
            .map(|k| {
                let f = k as f64;
                t(
                    [0.4 * (f * 1.3).sin(), 0.5 * (f * 0.7).cos(), 0.3 * f],
                    [400.0 + 20.0 * f, 30.0 * f, 500.0],
                )
            })
            .collect();
        let mut set = set_from_robot(&robots);
        for p in &mut set.pairs {
            p.camera_from_target = p.camera_from_target.scale_translation(1e-3);
        }
        let e = check_motions(&set, &CheckOptions::default()).unwrap_err();
        assert!(e.to_string().contains("metres and the other in millimetres"), "{e}");
    }
    /// Stations seen by a camera with pseudo-random pose noise (rotation rad, translation mm).
    fn noisy(robots: &[crate::geometry::Se3], rotation: f64, translation: f64, seed: u64) -> PoseSet {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut g = move || {
            // Box–Muller
            let u1: f64 = rng.random::<f64>().max(1e-300);
            let u2: f64 = rng.random::<f64>();
            (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
        };
        let mut set = set_from_robot(robots);
        for p in &mut set.pairs {
            let e = t(
                [rotation * g(), rotation * g(), rotation * g()],
                [translation * g(), translation * g(), translation * g()],
            );
            p.camera_from_target = e * p.camera_from_target;
        }
        set
    }

    #[test]
    fn noise_free_stations_with_two_non_parallel_motions_are_accepted() {
        // Three stations: all pairs give 3 motions of which 2 are independent, about x and y.
        let robots = [
            t([0.0, 0.0, 0.0], [400.0, 0.0, 500.0]),
            t([0.5, 0.0, 0.0], [420.0, 30.0, 480.0]),
            t([0.0, 0.5, 0.0], [380.0, -20.0, 510.0]),
        ];
        let report = check_motions(&set_from_robot(&robots), &CheckOptions::default()).unwrap();
        assert_eq!(report.independent_rotating_motions, 2);
        // Judged at the noise floor (0.05° / 0.5 mm per motion): X to a few tenths of a degree
        // and a few millimetres.
        let o = &report.observability;
        assert!(o.std_rotation_deg.0 < 0.2 && o.std_translation_mm.0 < 5.0, "{o:?}");
        // And the data do determine X exactly.
        let (s, _) = crate::motion::solve_axxb(
            &set_from_robot(&robots),
            crate::motion::AxxbMethod::Park,
            &Default::default(),
        )
        .unwrap();
        let x = t([0.1, 0.2, -1.0], [40.0, -20.0, 60.0]);
        assert!(so3::angle_between(&s.x.rotation, &x.rotation) < 1e-9);
        assert!((s.x.translation - x.translation).norm() < 1e-9);
    }

    #[test]
    fn three_well_spread_stations_with_realistic_noise_are_accepted() {
        // The paper's verification uses three stations; axes about 90° apart, 0.05° / 0.5 mm noise.
        let robots = [
            t([0.0, 0.0, 0.0], [400.0, 0.0, 500.0]),
            t([0.6, 0.0, 0.1], [420.0, 30.0, 480.0]),
            t([0.0, 0.6, -0.1], [380.0, -20.0, 510.0]),
        ];
        let set = noisy(&robots, 0.05f64.to_radians(), 0.5, 1);
        let report = check_motions(&set, &CheckOptions::default()).unwrap();
        let o = &report.observability;
        assert!(o.std_rotation_deg.0 < 0.5 && o.std_translation_mm.0 < 5.0, "{o:?}");
    }

    #[test]
    fn thirty_stations_rotating_about_nearly_one_axis_are_refused_naming_the_axis() {
        // The wrist turns about z with a wobble of ±1.4° of the axis: the spread (above the 2° of the
        // parallel-axis test) and 29 independent rotating motions satisfy any count, but the
        // translation of X along z is determined only through the wobble.
        let robots: Vec<_> = (0..30)
            .map(|k| {
                let f = k as f64;
                let wobble = 0.025;
                t(
                    [wobble * (1.7 * f).sin(), wobble * (2.3 * f).cos(), 0.2 * f],
                    [400.0 + 5.0 * (0.9 * f).sin(), 30.0 * (0.4 * f).cos(), 500.0],
                )
            })
            .collect();
        let set = noisy(&robots, 0.15f64.to_radians(), 1.5, 2);
        let options = CheckOptions::default();
        let msg = match check_motions(&set, &options) {
            Ok(r) => panic!("accepted: {:?}, spread {}°", r.observability, r.axis_spread_deg),
            Err(e) => {
                assert_eq!(e.exit_code(), 1, "{e}");
                e.to_string()
            }
        };
        assert!(
            msg.contains("the translation of flange_from_camera is not determined"),
            "{msg}"
        );
        assert!(msg.contains("along (-0.00"), "{msg}");
        // The undetermined direction is the common axis (in the flange frame, X's parent), z.
        let report = check_motions(
            &set,
            &CheckOptions {
                max_std_translation_mm: f64::INFINITY,
                ..options
            },
        )
        .unwrap();
        assert!(report.axis_spread_deg > 2.0, "{}", report.axis_spread_deg);
        assert_eq!(report.independent_rotating_motions, 29);
        let (st, dir) = report.observability.std_translation_mm;
        let z = Vector3::z();
        let along = dir.cross(&z).norm().atan2(dir.dot(&z).abs()).to_degrees();
        assert!(st > 10.0 && along < 5.0, "{st} mm along {dir:?} ({along}° from z)");
    }

    #[test]
    fn the_predicted_spread_of_x_matches_monte_carlo() {
        // Independent reference: the scatter of the nonlinear estimate over noise draws with the
        // noise the prediction assumes (isotropic per station) agrees with the predicted σ.
        let robots: Vec<_> = (0..6)
            .map(|k| {
                let f = k as f64;
                t(
                    [0.4 * (f * 1.3).sin(), 0.5 * (f * 0.7).cos(), 0.3 * f],
                    [400.0 + 20.0 * f, 30.0 * (f * 2.0).sin(), 500.0],
                )
            })
            .collect();
        let x = t([0.1, 0.2, -1.0], [40.0, -20.0, 60.0]);
        let (sr, st) = (0.1f64.to_radians(), 1.0);
        let trials = 100;
        let mut predicted = (0.0, 0.0);
        let mut cov_t = Matrix3::zeros();
        let mut cov_r = Matrix3::zeros();
        for seed in 0..trials {
            let set = noisy(&robots, sr, st, 100 + seed);
            // The prediction at the noise the data show.
            let report = check_motions(&set, &CheckOptions::default()).unwrap();
            predicted.0 += report.observability.std_rotation_deg.0 / trials as f64;
            predicted.1 += report.observability.std_translation_mm.0 / trials as f64;
            let s = crate::motion::nonlinear::refine_axxb(&set, &Default::default()).unwrap();
            let w = so3::log(&(s.x.rotation * x.rotation.inverse()));
            let d = s.x.translation - x.translation;
            cov_r += w * w.transpose() / trials as f64;
            cov_t += d * d.transpose() / trials as f64;
        }
        let worst = |m: Matrix3<f64>| m.symmetric_eigen().eigenvalues.max().sqrt();
        let (mr, mt) = (worst(cov_r).to_degrees(), worst(cov_t));
        eprintln!("predicted {predicted:?}, Monte Carlo {mr:.4}° {mt:.3} mm");
        // Seen: predicted 0.199° / 2.05 mm, Monte Carlo 0.189° / 2.15 mm (200 draws). With 100 draws
        // the Monte Carlo σ itself is good to about ±15 %.
        assert!(
            (0.7..1.4).contains(&(predicted.0 / mr)),
            "{predicted:?} vs {mr}° {mt} mm"
        );
        assert!(
            (0.7..1.4).contains(&(predicted.1 / mt)),
            "{predicted:?} vs {mr}° {mt} mm"
        );
    }
}
