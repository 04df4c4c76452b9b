//! Stage 2, **board**: `tracker_from_board = tracker_from_world · world_from_board` (eq. 2), or
//! by registering probed board corners to the board's grid.

use crate::board::BoardSpec;
use crate::error::Result;
use crate::geometry::{Board, Tracker, Transform, World};
use crate::measure::{RegisterOptions, Registration, register};
use crate::project::file::{BoardSource, FileRef, Project};
use crate::uncertainty::Uncertain;

use super::common::{Estimate, Notes, check_scale, in_field, read_point_ref, read_transform_ref};
use super::world::WorldResult;

/// The board stage.
#[derive(Debug, Clone, PartialEq)]
pub struct BoardResult {
    /// `world_from_board`, when given.
    pub world_from_board: Option<Transform<World, Board>>,
    /// `tracker_from_board`.
    pub tracker_from_board: Estimate<Tracker, Board>,
    /// `given` or `probed`.
    pub source: String,
    /// Registration RMS and largest residual (mm), when probed.
    pub residuals: Option<(f64, f64)>,
}

/// The board of `project` in the tracker frame, from the world frame and the given
/// `world_from_board` (its covariance: the world frame's, the placement σ enters in the mean's
/// budget), or from probed corners (a doubtful registration scale is a warning in `notes`).
pub fn board(project: &Project, world: &WorldResult, notes: &mut Notes) -> Result<BoardResult> {
    match &project.board_in_world {
        BoardSource::Given(f) => {
            let wb: Transform<World, Board> =
                Transform::from_se3(read_transform_ref(project, f, "world", "board", "world_from_board")?);
            let tb = world.tracker_from_world.transform * wb;
            let covariance = world
                .tracker_from_world
                .uncertain()
                .map(|u| (u * Uncertain::exact(wb)).covariance);
            Ok(BoardResult {
                world_from_board: Some(wb),
                tracker_from_board: Estimate {
                    transform: tb,
                    covariance,
                },
                source: "given".into(),
                residuals: None,
            })
        }
        BoardSource::Probed(f) => probed(project, &project.board, f, notes),
    }
}

fn probed(project: &Project, board: &BoardSpec, f: &FileRef, notes: &mut Notes) -> Result<BoardResult> {
    let probed = read_point_ref(project, f, "the probed board points")?;
    let grid = crate::measure::board_points::grid_corners(board.cols, board.rows, board.square()?);
    let r: Registration<Tracker, Board> = register(
        &grid,
        &probed.points,
        &RegisterOptions {
            sigma: project.probe_sigma,
            ..RegisterOptions::default()
        },
    )
    .map_err(|e| in_field(e, project, f, "tracker_from_board from the probed board points"))?;
    check_scale(&r, project, f, "the probed board points", notes)?;
    Ok(BoardResult {
        world_from_board: None,
        tracker_from_board: Estimate {
            transform: r.transform.transform,
            covariance: Some(r.transform.covariance),
        },
        source: "probed".into(),
        residuals: Some((r.rms, r.max_residual)),
    })
}
