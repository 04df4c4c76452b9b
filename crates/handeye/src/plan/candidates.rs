//! Candidate stations: seeded random views of the board, reached by inverse kinematics and
//! checked by [`crate::plan::feasible::check_station`].
//!
//! A view is drawn as the camera's pose relative to the board: the distance uniform in the
//! range where the board fits the image (from the distance at which its outline fills the
//! image to 2.5 times that, within the detectable range), the tilt uniform up to the limit, the
//! azimuth uniform, the aim point within a quarter of the board's size of its centre and the
//! roll within ±45° of the board's x axis along the image's rows. Inverse kinematics starts from
//! the last feasible station's joints and from three random joint vectors within the limits
//! (with a start configuration: from it, and within its distance of it).
//!
//! Or the candidates are the rows of a user's joint table ([`from_table`]), each checked; the
//! infeasible rows are reported by id with the reason.

use nalgebra::Vector3;

use crate::error::Result;
use crate::geometry::Se3;
use crate::plan::feasible::{Infeasible, Near, Station, board_centre, check_station};
use crate::plan::{PlanCell, PlanOptions};
use crate::robot::KinematicModel;
use crate::sim::Gaussian;
use crate::sim::cell::{inverse_kinematics, look_at};

/// The feasible candidates found, and what was tried.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidates {
    /// The feasible stations, in the order found.
    pub stations: Vec<Station>,
    /// Views drawn.
    pub tried: usize,
    /// Draws rejected, by [`Infeasible::name`], in the order of [`Infeasible::ALL`].
    pub rejected: Vec<(&'static str, usize)>,
    /// The joint table's infeasible rows: id and [`Infeasible::name`] (empty for drawn views).
    pub refused: Vec<(String, &'static str)>,
}

/// The candidates of a joint table's `rows` (ids, rad), each checked by [`check_station`].
/// Refuses a row whose joint count is not the robot's, naming it.
pub fn from_table(cell: &PlanCell, options: &PlanOptions, rows: &[(String, Vec<f64>)]) -> Result<Candidates> {
    let mut counts = [0usize; Infeasible::ALL.len()];
    let (mut stations, mut refused) = (Vec::new(), Vec::new());
    for (id, q) in rows {
        if q.len() != cell.robot.dof() {
            let what = format!(
                "row {id} has {} joint values; {} has {}",
                q.len(),
                cell.robot.name,
                cell.robot.dof()
            );
            return Err(crate::error::InputError::new(what).item("from").into());
        }
        match check_station(cell, &options.feasibility, q) {
            Ok(s) => stations.push(Station {
                row: Some(id.clone()),
                ..s
            }),
            Err(why) => {
                counts[reason_index(why)] += 1;
                refused.push((id.clone(), why.name()));
            }
        }
    }
    Ok(Candidates {
        stations,
        tried: rows.len(),
        rejected: rejected_counts(counts),
        refused,
    })
}

fn reason_index(why: Infeasible) -> usize {
    Infeasible::ALL.iter().position(|r| *r == why).unwrap_or(0)
}

fn rejected_counts(counts: [usize; Infeasible::ALL.len()]) -> Vec<(&'static str, usize)> {
    Infeasible::ALL.iter().zip(counts).map(|(r, n)| (r.name(), n)).collect()
}

/// Draws at most this many times the wanted candidates.
const MAX_DRAWS_PER_CANDIDATE: usize = 20;

/// Draw views until `options.candidates` feasible stations are found or the draws run out
/// (at most 20 per wanted candidate). The cell and options are not validated here: see
/// [`crate::plan::feasible_candidates`].
pub fn draw(cell: &PlanCell, options: &PlanOptions) -> Result<Candidates> {
    let mut g = Gaussian::new(options.seed);
    let centre = board_centre(&cell.board)?;
    let range = sampling_distances(cell, options);
    let size = board_size(cell);
    let mut counts = [0usize; Infeasible::ALL.len()];
    let mut stations: Vec<Station> = Vec::new();
    let mut tried = 0;
    while stations.len() < options.candidates && tried < MAX_DRAWS_PER_CANDIDATE * options.candidates {
        tried += 1;
        let view = random_view(&mut g, &centre, size, range, options.feasibility.max_tilt_deg);
        let Some(camera_from_target) = view else {
            counts[0] += 1;
            continue;
        };
        let wanted = cell.base_from_flange_for(&camera_from_target);
        let last = stations.last().map(|s| s.joints.as_slice());
        let starts = ik_starts(&mut g, &cell.robot, last, options.feasibility.near.as_ref());
        let result = match inverse_kinematics(&cell.robot, &wanted, &starts) {
            None => Err(Infeasible::Unreachable),
            Some(q) => match cell.robot.into_limits(&q) {
                None => Err(Infeasible::JointLimits),
                Some(q) => check_station(cell, &options.feasibility, &q),
            },
        };
        match result {
            Ok(s) => stations.push(s),
            Err(why) => counts[reason_index(why)] += 1,
        }
    }
    Ok(Candidates {
        stations,
        tried,
        rejected: rejected_counts(counts),
        refused: Vec::new(),
    })
}

/// The rejections as text: `12 unreachable, 3 tilt` (the non-zero counts).
pub fn rejection_text(rejected: &[(&'static str, usize)]) -> String {
    let parts: Vec<String> = rejected
        .iter()
        .filter(|(_, n)| *n > 0)
        .map(|(r, n)| format!("{n} {r}"))
        .collect();
    if parts.is_empty() {
        "none rejected".into()
    } else {
        parts.join(", ")
    }
}

/// The board's outline size `(width, height)`, mm: its corners' extent plus a square each side.
fn board_size(cell: &PlanCell) -> (f64, f64) {
    let s = cell.board.square_mm.unwrap_or(0.0);
    let span = |n: usize| (n as f64 + 1.0) * s;
    (span(cell.board.cols), span(cell.board.rows))
}

/// The distances views are drawn at (module documentation).
fn sampling_distances(cell: &PlanCell, options: &PlanOptions) -> (f64, f64) {
    let (near, far) = options.feasibility.distance_range(&cell.camera, &cell.board);
    let (w, h) = cell.camera.image_size.unwrap_or((1, 1));
    let (bw, bh) = board_size(cell);
    let fit = (cell.camera.fx * bw / w as f64).max(cell.camera.fy * bh / h as f64);
    let (lo, hi) = (fit.max(near), (2.5 * fit).min(far));
    if lo < hi { (lo, hi) } else { (near, far) }
}

/// A random `camera_from_target` looking at the board (module documentation).
fn random_view(
    g: &mut Gaussian,
    centre: &Vector3<f64>,
    (bw, bh): (f64, f64),
    (near, far): (f64, f64),
    max_tilt_deg: f64,
) -> Option<Se3> {
    let d = g.uniform(near, far);
    let tilt = g.uniform(0.0, max_tilt_deg).to_radians();
    let azimuth = g.uniform(0.0, std::f64::consts::TAU);
    let aim = centre + Vector3::new(g.uniform(-bw, bw) / 4.0, g.uniform(-bh, bh) / 4.0, 0.0);
    let roll = g.uniform(-45.0, 45.0).to_radians();
    // Board z points into the board: the camera is on its −z side.
    let dir = Vector3::new(tilt.sin() * azimuth.cos(), tilt.sin() * azimuth.sin(), -tilt.cos());
    look_at(&(aim + dir * d), &aim, roll).map(|board_from_camera| board_from_camera.inverse())
}

/// IK starts: the start configuration if any, the last station's joints, then three random
/// joint vectors within the limits (and within ±180°, or within the start's distance of it).
fn ik_starts(g: &mut Gaussian, robot: &KinematicModel, last: Option<&[f64]>, near: Option<&Near>) -> Vec<Vec<f64>> {
    let pi = std::f64::consts::PI;
    let mut starts: Vec<Vec<f64>> = near.map(|n| vec![n.joints.clone()]).unwrap_or_default();
    starts.extend(last.map(|q| q.to_vec()));
    for _ in 0..3 {
        starts.push(
            robot
                .joints
                .iter()
                .enumerate()
                .map(|(k, j)| {
                    let (lo, hi) = j.limits.unwrap_or((-pi, pi));
                    let (lo, hi) = match near.and_then(|n| n.joints.get(k).map(|q| (q, n.max_distance))) {
                        Some((q, d)) => (lo.max(q - d), hi.min(q + d)),
                        None => (lo.max(-pi), hi.min(pi)),
                    };
                    g.uniform(lo, hi.max(lo))
                })
                .collect(),
        );
    }
    starts
}
