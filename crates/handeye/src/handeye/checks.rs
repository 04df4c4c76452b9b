//! Checks of the motion data before solving, naming the offending pairs by id.
//!
//! * **Enough poses and enough rotation**: at least 3 stations, and at least
//!   [`CheckOptions::min_rotating_motions`] *independent* motions rotating more than
//!   [`CheckOptions::min_motion_rotation_deg`] (independent: the number of edges of a spanning
//!   forest of the graph whose edges are the rotating motions, i.e. stations − components). With
//!   all pairs of 3 stations there are 3 motions but only 2 independent ones.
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
use crate::handeye::pairs::{Motion, PoseSet};

/// Thresholds of the checks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CheckOptions {
    /// A motion "rotates" above this angle, degrees (default 5°).
    pub min_motion_rotation_deg: f64,
    /// Independent rotating motions required (default 3; at least 2 are needed mathematically).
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
}

impl Default for CheckOptions {
    fn default() -> Self {
        Self {
            min_motion_rotation_deg: 5.0,
            min_rotating_motions: 3,
            min_axis_spread_deg: 2.0,
            screw_angle_floor_deg: 0.05,
            screw_pitch_floor_mm: 0.5,
            screw_sigmas: 4.0,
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

/// Rotation axis (unit) and angle (rad) of a rotation; the axis is `None` below 1e-9 rad.
fn axis_angle(r: &nalgebra::Rotation3<f64>) -> (Option<Vector3<f64>>, f64) {
    let w = so3::log(r);
    let a = w.norm();
    if a < 1e-9 { (None, a) } else { (Some(w / a), a) }
}

/// Median of a slice (0 for an empty one).
pub(crate) fn median(values: &[f64]) -> f64 {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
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
                 are needed to check the result; add poses with different orientations",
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
        warnings,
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
    use crate::handeye::pairs::{PosePair, Setup};
    use crate::io::LengthUnit;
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
}
