//! Benchmarks of the static chain (paper eq. 2–4) and of the averaging methods.
//! Run: `cargo bench -p handeye --bench geometry`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use handeye::geometry::{Board, Camera, Flange, MeanMethod, Se3, Tracker, Transform, World, mean, so3};
use handeye::paper;
use nalgebra::Vector3;

fn chain(c: &mut Criterion) {
    let t = |m| paper::transform(m).expect("published matrices are rigid");
    let tracker_from_world: Transform<Tracker, World> = Transform::from_se3(t(&paper::EQ5_TRACKER_FROM_WORLD));
    let tracker_from_flange: Transform<Tracker, Flange> = Transform::from_se3(t(&paper::EQ6_TRACKER_FROM_FLANGE));
    let world_from_board: Transform<World, Board> = Transform::from_se3(t(&paper::EQ7_WORLD_FROM_BOARD));
    let camera_from_board: Transform<Camera, Board> = Transform::from_se3(t(&paper::EQ8_CAMERA_FROM_BOARD));
    c.bench_function("static chain (eq. 2 + eq. 4)", |b| {
        b.iter(|| {
            let tb = handeye::chain::tracker_from_board(black_box(&tracker_from_world), black_box(&world_from_board));
            handeye::chain::flange_from_camera(black_box(&tracker_from_flange), &tb, black_box(&camera_from_board))
        })
    });
    c.bench_function("so3 log", |b| {
        let r = so3::exp(&Vector3::new(0.3, -1.2, 2.0));
        b.iter(|| so3::log(black_box(&r)))
    });
}

fn averaging(c: &mut Criterion) {
    let three: Vec<Se3> = paper::EQ9_11_FLANGE_FROM_CAMERA
        .iter()
        .map(|m| paper::transform(m).expect("rigid"))
        .collect();
    let fifty: Vec<Se3> = (0..50)
        .map(|i| {
            let f = i as f64;
            Se3::from_rotvec_translation(
                &Vector3::new(
                    0.01 * (f * 1.3).sin(),
                    0.02 * (f * 0.7).cos(),
                    -0.59 + 0.01 * (f * 2.1).sin(),
                ),
                &Vector3::new(-72.0 + (f * 0.9).sin(), -161.0, 124.0),
            )
        })
        .collect();
    for method in [MeanMethod::Rodrigues, MeanMethod::Chordal, MeanMethod::Geodesic] {
        c.bench_function(&format!("mean {method} (3 inputs, paper eq. 9-11)"), |b| {
            b.iter(|| mean(black_box(&three), method))
        });
        c.bench_function(&format!("mean {method} (50 inputs)"), |b| {
            b.iter(|| mean(black_box(&fifty), method))
        });
    }
}

criterion_group!(benches, chain, averaging);
criterion_main!(benches);
