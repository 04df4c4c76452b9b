//! The static method from transform files, using only the library:
//! `cargo run -p handeye --example static_chain` (reads `examples/paper/`).

use std::path::Path;

use handeye::chain;
use handeye::geometry::{Board, Camera, Flange, Frame, Tracker, Transform, World};
use handeye::io::{ReadOptions, read_transform_file};

/// Read `a_from_b` from a file, checking that the file says it holds that transform.
fn load<A: Frame, B: Frame>(file: &str) -> Result<Transform<A, B>, handeye::Error> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/paper")
        .join(file);
    let transforms = read_transform_file(&path, &ReadOptions::default())?;
    Ok(Transform::from_se3(transforms.select(A::NAME, B::NAME, None)?.se3))
}

fn main() -> Result<(), handeye::Error> {
    let tracker_from_flange: Transform<Tracker, Flange> = load("tracker_from_flange.json")?;
    let tracker_from_world: Transform<Tracker, World> = load("tracker_from_world.json")?;
    let world_from_board: Transform<World, Board> = load("world_from_board.yaml")?;
    let camera_from_board: Transform<Camera, Board> = load("camera_from_board.json")?;

    let tracker_from_board = chain::tracker_from_board(&tracker_from_world, &world_from_board);
    let flange_from_camera = chain::flange_from_camera(&tracker_from_flange, &tracker_from_board, &camera_from_board);

    println!("flange_from_camera (mm):\n{}", flange_from_camera.se3().to_matrix());
    Ok(())
}
