//! The static hand-eye method (paper section III, eq. 2–4).
//!
//! The tracker measures the world frame (three faces of the marble block) and the flange frame
//! (flange cylinder and face); the board's pose in the world is known; the camera sees the board
//! once. Then, with no robot motion,
//!
//! ```text
//! tracker_from_board = tracker_from_world · world_from_board                       (eq. 2)
//! tracker_from_board = tracker_from_flange · flange_from_camera · camera_from_board (eq. 3)
//! flange_from_camera = tracker_from_flange⁻¹ · tracker_from_board · camera_from_board⁻¹ (eq. 4)
//! ```
//!
//! Each function is a few fixed-size products: no allocation, well under a microsecond.

pub mod output;

use crate::geometry::{Board, Camera, Flange, Tracker, Transform, World};

/// Paper eq. 2: `tracker_from_board = tracker_from_world · world_from_board`.
#[inline]
pub fn tracker_from_board(
    tracker_from_world: &Transform<Tracker, World>,
    world_from_board: &Transform<World, Board>,
) -> Transform<Tracker, Board> {
    *tracker_from_world * *world_from_board
}

/// Paper eq. 4: `flange_from_camera = tracker_from_flange⁻¹ · tracker_from_board · camera_from_board⁻¹`.
#[inline]
pub fn flange_from_camera(
    tracker_from_flange: &Transform<Tracker, Flange>,
    tracker_from_board: &Transform<Tracker, Board>,
    camera_from_board: &Transform<Camera, Board>,
) -> Transform<Flange, Camera> {
    tracker_from_flange.inverse() * *tracker_from_board * camera_from_board.inverse()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Se3;
    use approx::assert_relative_eq;
    use nalgebra::Vector3;

    #[test]
    fn recovers_a_known_hand_eye_transform() {
        let t = |w: [f64; 3], p: [f64; 3]| Se3::from_rotvec_translation(&Vector3::from(w), &Vector3::from(p));
        let flange_from_camera_true: Transform<Flange, Camera> =
            Transform::from_se3(t([0.02, 0.03, -0.59], [-72.0, -160.0, 124.0]));
        let tracker_from_flange: Transform<Tracker, Flange> =
            Transform::from_se3(t([1.2, -0.4, 2.0], [-262.9, -320.8, 2351.0]));
        let tracker_from_world: Transform<Tracker, World> =
            Transform::from_se3(t([-1.5, 0.2, 0.1], [70.8, 529.6, 2329.0]));
        let world_from_board: Transform<World, Board> = Transform::from_se3(t([0.0, 0.0, 0.0], [51.5, 51.5, 0.0]));
        let tracker_from_board = tracker_from_board(&tracker_from_world, &world_from_board);
        // What the camera would see if the hand-eye transform were the true one.
        let camera_from_board = (tracker_from_flange * flange_from_camera_true).inverse() * tracker_from_board;
        let estimate = flange_from_camera(&tracker_from_flange, &tracker_from_board, &camera_from_board);
        assert_relative_eq!(
            estimate.se3().to_matrix(),
            flange_from_camera_true.se3().to_matrix(),
            epsilon = 1e-9
        );
    }
}
