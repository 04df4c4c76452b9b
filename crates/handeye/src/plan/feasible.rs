//! Whether a station can be used: the robot can take it, and the camera sees the board well
//! enough to be detected there.
//!
//! A station (joint values `q`) is feasible when
//! 1. every joint is inside its limits ([`crate::robot::Joint::limits`]);
//! 2. the board faces the camera, tilted by less than `max_tilt_deg` (the angle between the
//!    board's normal and the line of sight from the board's centre to the camera);
//! 3. the camera–board distance (to the board's centre) is within `distance_mm`, by default from
//!    100 mm to the distance at which a square spans 10 px;
//! 4. a chessboard is whole in the image, its outer squares included, `margin_px` from the
//!    edges (sampled along the outline, which distortion bends), and its labelling is not
//!    ambiguous: when the board looks the same turned by a half turn, corner (0, 0) must be
//!    clearly (100 px of `u + v`) the corner nearest the image's top-left, which is how the
//!    detector labels it ([`crate::board::label`]); a ChArUco board needs at least
//!    `min_charuco_fraction` of its corners in the image with the margin;
//! 5. with a start configuration ([`Near`]), no joint further from it than its `max_distance`.

use nalgebra::{Point2, Point3, Vector3};

use crate::board::{BoardSpec, BoardSymmetry};
use crate::camera::CameraModel;
use crate::error::{Error, InputError, Result};
use crate::geometry::Se3;
use crate::plan::PlanCell;

/// A start configuration the stations must stay near.
#[derive(Debug, Clone, PartialEq)]
pub struct Near {
    /// The start's joint values, rad.
    pub joints: Vec<f64>,
    /// The largest difference of any joint from the start, rad.
    pub max_distance: f64,
}

impl Near {
    /// Whether `q` is within the distance of the start on every joint.
    pub fn contains(&self, q: &[f64]) -> bool {
        q.len() == self.joints.len()
            && q.iter()
                .zip(&self.joints)
                .all(|(a, b)| (a - b).abs() <= self.max_distance)
    }
}

/// The limits of a feasible station.
#[derive(Debug, Clone, PartialEq)]
pub struct Feasibility {
    /// Distance of the board (outline or corners) from the image edges, px (default 12).
    pub margin_px: f64,
    /// Largest tilt of the board to the line of sight, degrees (default 60).
    pub max_tilt_deg: f64,
    /// Camera–board distance range, mm; `None`: 100 mm to the distance of a 10 px square.
    pub distance_mm: Option<(f64, f64)>,
    /// Share of a ChArUco board's corners that must be in the image (default 0.5).
    pub min_charuco_fraction: f64,
    /// Stay near a start configuration (default: none).
    pub near: Option<Near>,
}

impl Default for Feasibility {
    fn default() -> Self {
        Self {
            margin_px: 12.0,
            max_tilt_deg: 60.0,
            distance_mm: None,
            min_charuco_fraction: 0.5,
            near: None,
        }
    }
}

impl Feasibility {
    /// Refuses a negative or non-finite margin, a tilt outside (0, 90)°, a distance range that
    /// is not `0 < min < max`, a ChArUco fraction outside (0, 1], and a start that is not
    /// finite or whose distance is not positive.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, what: String| Err(Error::from(InputError::new(what).item(field)));
        if !(self.margin_px.is_finite() && self.margin_px >= 0.0) {
            return bad(
                "feasibility.margin_px",
                format!("{} px is not a margin", self.margin_px),
            );
        }
        if !(self.max_tilt_deg > 0.0 && self.max_tilt_deg < 90.0) {
            return bad(
                "feasibility.max_tilt_deg",
                format!("{}° is not a tilt limit in (0, 90)°", self.max_tilt_deg),
            );
        }
        if let Some((lo, hi)) = self.distance_mm
            && !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < hi)
        {
            return bad(
                "feasibility.distance_mm",
                format!("[{lo}, {hi}] mm is not a distance range 0 < min < max"),
            );
        }
        if !(self.min_charuco_fraction > 0.0 && self.min_charuco_fraction <= 1.0) {
            return bad(
                "feasibility.min_charuco_fraction",
                format!("{} is not a fraction in (0, 1]", self.min_charuco_fraction),
            );
        }
        if let Some(n) = &self.near {
            if n.joints.iter().any(|v| !v.is_finite()) {
                return bad("feasibility.near", "a joint value of the start is not finite".into());
            }
            if !(n.max_distance.is_finite() && n.max_distance > 0.0) {
                return bad(
                    "feasibility.near.max_distance",
                    format!("{}° is not a positive joint distance", n.max_distance.to_degrees()),
                );
            }
        }
        Ok(())
    }

    /// The distance range (mm): the given one, or 100 mm to the distance at which a square
    /// spans 10 px (`f·s/10`, `f` the smaller focal length).
    pub fn distance_range(&self, camera: &CameraModel, board: &BoardSpec) -> (f64, f64) {
        self.distance_mm.unwrap_or_else(|| {
            let s = board.square_mm.unwrap_or(0.0);
            (100.0, (camera.fx.min(camera.fy) * s / 10.0).max(100.0 + 1e-9))
        })
    }
}

/// Why a station is not feasible.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Infeasible {
    /// No joint solution reaches the pose (inverse kinematics failed).
    Unreachable,
    /// A joint is outside its limits.
    JointLimits,
    /// A joint is further from the start configuration than allowed.
    FarFromStart,
    /// The board faces away from the camera or is tilted beyond the limit.
    Tilt,
    /// The board is too close or too far.
    Distance,
    /// The board (or enough ChArUco corners) is not in the image with the margin.
    Image,
    /// The labelling of a symmetric chessboard would be ambiguous.
    Labelling,
}

impl Infeasible {
    /// Every reason, in the order of the checks.
    pub const ALL: [Infeasible; 7] = [
        Infeasible::Unreachable,
        Infeasible::JointLimits,
        Infeasible::FarFromStart,
        Infeasible::Tilt,
        Infeasible::Distance,
        Infeasible::Image,
        Infeasible::Labelling,
    ];

    /// Its name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Infeasible::Unreachable => "unreachable",
            Infeasible::JointLimits => "joint limits",
            Infeasible::FarFromStart => "far from the start",
            Infeasible::Tilt => "tilt",
            Infeasible::Distance => "distance",
            Infeasible::Image => "not in the image",
            Infeasible::Labelling => "ambiguous labelling",
        }
    }
}

/// A feasible station.
#[derive(Debug, Clone, PartialEq)]
pub struct Station {
    /// The joint values, rad.
    pub joints: Vec<f64>,
    /// The id of the joint table's row it came from (none for a drawn view).
    pub row: Option<String>,
    /// `base_from_flange` by the model's forward kinematics, mm.
    pub base_from_flange: Se3,
    /// What the camera sees there, mm.
    pub camera_from_target: Se3,
    /// Distance from the camera to the board's centre, mm.
    pub distance_mm: f64,
    /// Tilt of the board to the line of sight, rad.
    pub tilt: f64,
    /// The board corners (indices into [`BoardSpec::object_points`]) in the image with the
    /// margin, and their exact projections.
    pub corners: Vec<(usize, Point2<f64>)>,
}

/// The board's centre (mm, board frame): the middle of its corners.
pub fn board_centre(board: &BoardSpec) -> Result<Vector3<f64>> {
    let pts = board.object_points()?;
    let (lo, hi) = bounds(&pts);
    Ok((lo + hi) / 2.0)
}

fn bounds(pts: &[Point3<f64>]) -> (Vector3<f64>, Vector3<f64>) {
    let lo = pts.iter().fold(Vector3::repeat(f64::INFINITY), |a, p| a.inf(&p.coords));
    let hi = pts
        .iter()
        .fold(Vector3::repeat(f64::NEG_INFINITY), |a, p| a.sup(&p.coords));
    (lo, hi)
}

/// Check the station at joint values `q` (rad) against `limits` (module documentation).
pub fn check_station(cell: &PlanCell, limits: &Feasibility, q: &[f64]) -> std::result::Result<Station, Infeasible> {
    if cell.robot.limit_violation(q).is_some() {
        return Err(Infeasible::JointLimits);
    }
    if limits.near.as_ref().is_some_and(|n| !n.contains(q)) {
        return Err(Infeasible::FarFromStart);
    }
    let base_from_flange = *cell.robot.forward(q).map_err(|_| Infeasible::Unreachable)?.se3();
    let c = cell.camera_from_target(&base_from_flange);
    let centre = board_centre(&cell.board).map_err(|_| Infeasible::Image)?;
    let p = c.transform_point(&Point3::from(centre)).coords;
    let normal = c.rotation * Vector3::z();
    // Board z points into the board: it faces the camera when z and the line of sight agree.
    let tilt = normal.cross(&p).norm().atan2(normal.dot(&p));
    if tilt >= limits.max_tilt_deg.to_radians() {
        return Err(Infeasible::Tilt);
    }
    let (near, far) = limits.distance_range(&cell.camera, &cell.board);
    let distance_mm = p.norm();
    if !(near..=far).contains(&distance_mm) {
        return Err(Infeasible::Distance);
    }
    let corners = visible_corners(cell, limits, &c)?;
    Ok(Station {
        joints: q.to_vec(),
        row: None,
        base_from_flange,
        camera_from_target: c,
        distance_mm,
        tilt,
        corners,
    })
}

/// The corners in the image with the margin (all of them and the outline for a chessboard,
/// enough for a ChArUco board), or why not.
fn visible_corners(
    cell: &PlanCell,
    limits: &Feasibility,
    c: &Se3,
) -> std::result::Result<Vec<(usize, Point2<f64>)>, Infeasible> {
    let (camera, board) = (&cell.camera, &cell.board);
    let (w, h) = camera.image_size.ok_or(Infeasible::Image)?;
    let m = limits.margin_px;
    let inside = |p: &Point2<f64>| p.x >= m && p.y >= m && p.x <= w as f64 - 1.0 - m && p.y <= h as f64 - 1.0 - m;
    let project = |x: &Point3<f64>| camera.project(&c.transform_point(x)).filter(inside);
    let pts = board.object_points().map_err(|_| Infeasible::Image)?;
    let corners: Vec<(usize, Point2<f64>)> = pts
        .iter()
        .enumerate()
        .filter_map(|(i, x)| project(x).map(|p| (i, p)))
        .collect();
    if board.charuco_markers().is_some() {
        let needed = (limits.min_charuco_fraction * pts.len() as f64).ceil() as usize;
        return if corners.len() >= needed.max(4) {
            Ok(corners)
        } else {
            Err(Infeasible::Image)
        };
    }
    if corners.len() < pts.len() || !outline_inside(board, &pts, &project) {
        return Err(Infeasible::Image);
    }
    let last = corners.len() - 1;
    let (first, end) = (corners[0].1, corners[last].1);
    if board.symmetry() != BoardSymmetry::None && first.x + first.y > end.x + end.y - 100.0 {
        return Err(Infeasible::Labelling);
    }
    Ok(corners)
}

/// Whether the board's outline (one square beyond the outer corners), sampled at 40 points
/// per side, projects inside the image.
fn outline_inside(
    board: &BoardSpec,
    pts: &[Point3<f64>],
    project: &impl Fn(&Point3<f64>) -> Option<Point2<f64>>,
) -> bool {
    let s = board.square_mm.unwrap_or(0.0);
    let (lo, hi) = bounds(pts);
    let (x0, y0, x1, y1) = (lo.x - s, lo.y - s, hi.x + s, hi.y + s);
    (0..=40).all(|k| {
        let f = k as f64 / 40.0;
        let (x, y) = (x0 + f * (x1 - x0), y0 + f * (y1 - y0));
        [(x, y0), (x, y1), (x0, y), (x1, y)]
            .iter()
            .all(|&(u, v)| project(&Point3::new(u, v, 0.0)).is_some())
    })
}
