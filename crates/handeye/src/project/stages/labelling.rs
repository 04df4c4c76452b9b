//! Stage 7, **labelling**: for a symmetric board, that every configuration labels the same
//! physical corner as (0, 0).

use nalgebra::Vector3;

use crate::board::{BoardSpec, BoardSymmetry};
use crate::error::{Error, Result};
use crate::geometry::{Board, Camera, Se3, Transform, so3};

use super::board::BoardResult;
use super::common::Notes;
use super::configurations::ConfigurationResult;

/// The labelling check of a symmetric board.
#[derive(Debug, Clone, PartialEq)]
pub enum Labelling {
    /// The board has no symmetry: corner (0, 0) is decided by the image.
    Unambiguous,
    /// Symmetric, and every configuration's estimate agrees with the image-based labelling and
    /// disagrees with the turned one (by the angles given, degrees).
    Consistent {
        /// Largest rotation between two configurations' estimates with the image-based labels.
        spread_deg: f64,
        /// Smallest rotation between them if one configuration's labels were turned.
        turned_deg: f64,
    },
    /// Symmetric with one configuration: nothing to check against.
    Unchecked,
}

/// The half turn of the board in its plane: the other labelling of a symmetric board,
/// `board_from_turned` (turned corner (0, 0) is corner (cols−1, rows−1)).
pub fn half_turn(cols: usize, rows: usize, square_mm: f64) -> Se3 {
    Se3::new(
        so3::axis_rotation(2, std::f64::consts::PI),
        Vector3::new((cols as f64 - 1.0) * square_mm, (rows as f64 - 1.0) * square_mm, 0.0),
    )
}

/// Rotation (deg) between two estimates.
pub(crate) fn angle_deg(a: &Se3, b: &Se3) -> f64 {
    so3::angle_between(&a.rotation, &b.rotation).to_degrees()
}

/// Beyond this rotation between two configurations' estimates, they cannot both be right.
pub(crate) const LABELLING_DISAGREEMENT_DEG: f64 = 20.0;

/// The labelling check of `board` over the configurations: a half-turn disagreement between
/// them (more than [`LABELLING_DISAGREEMENT_DEG`]) is degenerate, naming the configurations whose
/// turned labels would agree with the others.
pub fn labelling(
    board: &BoardSpec,
    configurations: &[ConfigurationResult],
    board_in_world: &BoardResult,
    notes: &mut Notes,
) -> Result<Labelling> {
    let square = board.square()?;
    let warnings = &mut notes.warnings;
    if board.symmetry() == BoardSymmetry::None {
        return Ok(Labelling::Unambiguous);
    }
    if board.symmetry() == BoardSymmetry::QuarterTurn {
        warnings.push(format!(
            "the board {board} looks the same after a quarter turn: corner (0, 0) is the image's top-left corner in every view; only the half turn is checked"
        ));
    }
    if configurations.len() < 2 {
        warnings.push(format!(
            "the board {board} looks the same after a half turn, and with one configuration nothing checks that corner (0, 0) \
             (found at pixel ({:.0}, {:.0}) of {}) is the corner world_from_board refers to",
            configurations[0].detection.origin_px.x, configurations[0].detection.origin_px.y, configurations[0].image
        ));
        return Ok(Labelling::Unchecked);
    }
    let turn: Transform<Board, Board> = Transform::from_se3(half_turn(board.cols, board.rows, square));
    let tb = board_in_world.tracker_from_board.transform;
    let estimate = |c: &ConfigurationResult, turned: bool| -> Se3 {
        let cb: Transform<Camera, Board> = Transform::from_se3(c.board_pose.camera_from_board);
        let cb = if turned { cb * turn } else { cb };
        *crate::chain::flange_from_camera(&c.tracker_from_flange.transform, &tb, &cb).se3()
    };
    let plain: Vec<Se3> = configurations.iter().map(|c| estimate(c, false)).collect();
    let mut spread = 0.0_f64;
    let mut worst = (0, 0);
    for i in 0..plain.len() {
        for j in i + 1..plain.len() {
            let a = angle_deg(&plain[i], &plain[j]);
            if a > spread {
                spread = a;
                worst = (i, j);
            }
        }
    }
    // The nearest a turned labelling of any one configuration comes to the others.
    let mut turned_deg = f64::INFINITY;
    for (i, c) in configurations.iter().enumerate() {
        let t = estimate(c, true);
        for (j, p) in plain.iter().enumerate() {
            if i != j {
                turned_deg = turned_deg.min(angle_deg(&t, p));
            }
        }
    }
    if spread > LABELLING_DISAGREEMENT_DEG {
        let (i, j) = worst;
        let flips: Vec<String> = configurations
            .iter()
            .enumerate()
            .filter(|(k, c)| {
                let t = estimate(c, true);
                let others: Vec<&Se3> = plain
                    .iter()
                    .enumerate()
                    .filter(|(m, _)| m != k)
                    .map(|(_, p)| p)
                    .collect();
                let agree_turned = others
                    .iter()
                    .filter(|p| angle_deg(&t, p) < LABELLING_DISAGREEMENT_DEG)
                    .count();
                let agree_plain = others
                    .iter()
                    .filter(|p| angle_deg(&plain[*k], p) < LABELLING_DISAGREEMENT_DEG)
                    .count();
                agree_turned > agree_plain
            })
            .map(|(_, c)| {
                format!(
                    "`{}` (corner (0, 0) found at pixel ({:.0}, {:.0}))",
                    c.name, c.detection.origin_px.x, c.detection.origin_px.y
                )
            })
            .collect();
        // Only a labelling turn that brings a configuration in line is blamed on the labelling;
        // any other disagreement is the consistency test's.
        if flips.is_empty() {
            return Ok(Labelling::Consistent {
                spread_deg: spread,
                turned_deg,
            });
        }
        return Err(Error::degenerate(
            "flange_from_camera",
            format!(
                "the configurations disagree by {spread:.1}° (`{}` against `{}`): the board {board} looks the same after a half \
                 turn, and the images label different physical corners as (0, 0){}. Corner (0, 0) is the one nearest the \
                 image's top-left: take the images with the camera rolled so that the same board corner is top-left in every \
                 configuration",
                configurations[i].name,
                configurations[j].name,
                if flips.is_empty() {
                    String::new()
                } else {
                    format!("; with its labels turned, {} agrees with the others", flips.join(", "))
                }
            ),
        ));
    }
    Ok(Labelling::Consistent {
        spread_deg: spread,
        turned_deg,
    })
}
