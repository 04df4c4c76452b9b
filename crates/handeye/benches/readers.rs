//! Benchmarks of the readers: a million-row probe-point file read and a plane fitted to it
//! (target: under 2 s), the same file's parse alone, and a 100 000-row joint table.
//! Run: `cargo bench -p handeye --bench readers`.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use handeye::measure::fit::{FitOptions, Plane, fit};
use handeye::measure::points::parse_points;
use handeye::measure::{PointReadOptions, read_points};

/// A CSV point file of `n` rows `id,x,y,z` on a tilted plane, with a `# units: mm` line.
fn point_file_text(n: usize) -> String {
    let mut s = String::with_capacity(n * 40);
    s.push_str("# units: mm\nid,x,y,z\n");
    for i in 0..n {
        let (x, y) = ((i % 1000) as f64 * 0.5, (i / 1000) as f64 * 0.3);
        let z = 0.01 * x - 0.02 * y + 0.001 * ((i * 7919) % 13) as f64;
        s.push_str(&format!("p{i},{x:.4},{y:.4},{z:.5}\n"));
    }
    s
}

fn readers(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("temporary folder");
    let path = dir.path().join("plane.csv");
    let text = point_file_text(1_000_000);
    std::fs::write(&path, &text).expect("write the point file");
    let options = PointReadOptions::default();
    let mut group = c.benchmark_group("readers");
    group.sample_size(10);
    group.bench_function("read 1,000,000 probe points + plane fit", |b| {
        b.iter(|| {
            let set = read_points(black_box(&path), &options).expect("read");
            let pts: Vec<_> = set.points.iter().map(|p| p.position).collect();
            fit::<Plane>(&pts, &FitOptions::default()).expect("plane")
        })
    });
    group.bench_function("parse 1,000,000 probe points", |b| {
        b.iter(|| parse_points(black_box(&text), Path::new("plane.csv"), &options).expect("parse"))
    });
    let joints: String = (0..100_000).map(|i| format!("p{i}, 1, 2, 3, 4, 5, 6\n")).collect();
    group.bench_function("parse a 100,000-row joint table", |b| {
        b.iter(|| handeye::robot::parse_joint_table(black_box(&joints), true).expect("joints"))
    });
    group.finish();
}

criterion_group!(benches, readers);
criterion_main!(benches);
