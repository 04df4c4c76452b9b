//! The workflow of `static`: the four (or five) input transforms as read from their files to
//! [`StaticChainOut`], the result of paper eq. 4 with the inputs it was computed from.

use crate::error::Result;
use crate::geometry::{Board, Camera, Flange, Frame, Tracker, Transform, World};
use crate::io::finite::check_finite_document;
use crate::io::output::{InputOut, StaticChainOut, TransformOut};
use crate::io::transform_file::TransformRecord;
use crate::io::units::LengthUnit;

/// An input transform as read, with the argument it was read from (`FILE#name`).
#[derive(Debug, Clone, Copy)]
pub struct Input<'a> {
    /// The input's id.
    pub id: &'a str,
    /// The transform as read.
    pub record: &'a TransformRecord,
}

impl Input<'_> {
    fn transform<A: Frame, B: Frame>(&self) -> Transform<A, B> {
        Transform::from_se3(self.record.se3)
    }

    fn out(&self, name: &str) -> InputOut {
        InputOut::new(name, self.id, self.record)
    }
}

/// Where the board is in the tracker.
#[derive(Debug, Clone, Copy)]
pub enum BoardInTracker<'a> {
    /// Measured directly: tracker_from_board.
    Direct(Input<'a>),
    /// Through the world frame: tracker_from_world and world_from_board (eq. 2).
    ViaWorld {
        tracker_from_world: Input<'a>,
        world_from_board: Input<'a>,
    },
}

/// The inputs of the static chain (paper eq. 4).
#[derive(Debug, Clone, Copy)]
pub struct StaticInputs<'a> {
    pub tracker_from_flange: Input<'a>,
    pub board: BoardInTracker<'a>,
    pub camera_from_board: Input<'a>,
}

/// `static`: flange_from_camera (eq. 4) and tracker_from_board (given, or eq. 2) written in
/// `unit`, with the inputs in the order tracker_from_flange, camera_from_board, the board's.
pub fn static_chain(inputs: &StaticInputs, unit: LengthUnit) -> Result<StaticChainOut> {
    let mut read = vec![
        inputs.tracker_from_flange.out("tracker_from_flange"),
        inputs.camera_from_board.out("camera_from_board"),
    ];
    let tracker_from_board: Transform<Tracker, Board> = match inputs.board {
        BoardInTracker::Direct(tb) => {
            read.push(tb.out("tracker_from_board"));
            tb.transform()
        }
        BoardInTracker::ViaWorld {
            tracker_from_world,
            world_from_board,
        } => {
            read.push(tracker_from_world.out("tracker_from_world"));
            read.push(world_from_board.out("world_from_board"));
            super::tracker_from_board(
                &tracker_from_world.transform::<Tracker, World>(),
                &world_from_board.transform(),
            )
        }
    };
    let flange_from_camera = super::flange_from_camera(
        &inputs.tracker_from_flange.transform(),
        &tracker_from_board,
        &inputs.camera_from_board.transform::<Camera, Board>(),
    );
    let out = StaticChainOut {
        flange_from_camera: TransformOut::new(Flange::NAME, Camera::NAME, flange_from_camera.se3(), unit)?,
        tracker_from_board: TransformOut::new(Tracker::NAME, Board::NAME, tracker_from_board.se3(), unit)?,
        inputs: read,
    };
    check_finite_document(&out)?;
    Ok(out)
}
