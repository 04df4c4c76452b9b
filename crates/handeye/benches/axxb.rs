//! AX=XB and AX=YB per method on 50 pose pairs: MoveIt Calibration's 50 real eye-to-hand samples
//! from `../shared/data` (the same data OpenCV's `calibrateHandEye` is timed on in the README),
//! or, where that folder is absent, a seeded synthetic set of 50. Checks included; also the whole
//! default workflow (`calibrate_axxb`), and with its JSON document.
//! Run: `cargo bench -p handeye --bench axxb`.

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use handeye::geometry::Se3;
use handeye::io::LengthUnit;
use handeye::motion::output::MotionCalibrationOut;
use handeye::motion::pairs_file::import_moveit;
use handeye::motion::solve_axxb_unchecked;
use handeye::motion::solve_axyb_unchecked;
use handeye::motion::{
    AxxbMethod, AxxbOptions, AxybMethod, CalibrateOptions, PosePair, PoseSet, Selection, Setup, calibrate_axxb,
    check_motions,
};
use nalgebra::Vector3;

fn fifty() -> PoseSet {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/moveit-pose-samples/pose_samples.json");
    if let Ok(f) = import_moveit(&path, Setup::EyeToHand) {
        return f.set;
    }
    eprintln!("notice: {} absent, benchmarking a synthetic set", path.display());
    let x = Se3::from_rotvec_translation(&Vector3::new(0.1, -0.2, 1.5), &Vector3::new(50.0, -30.0, 80.0));
    let y = Se3::from_rotvec_translation(&Vector3::new(3.0, 0.1, 0.2), &Vector3::new(600.0, 100.0, 50.0));
    let pairs = (0..50)
        .map(|k| {
            let f = k as f64;
            let r = Se3::from_rotvec_translation(
                &Vector3::new(0.5 * (1.3 * f).sin(), 0.4 * (0.7 * f).cos(), 0.6 * (0.3 * f).sin()),
                &Vector3::new(500.0 + 50.0 * (0.9 * f).sin(), 40.0 * f.cos(), 400.0),
            );
            PosePair {
                id: format!("p{k}"),
                base_from_flange: r,
                camera_from_target: x.inverse() * r.inverse() * y,
                camera_covariance: None,
            }
        })
        .collect();
    PoseSet::new(Setup::EyeInHand, LengthUnit::Millimetre, pairs).expect("valid")
}

fn methods(c: &mut Criterion) {
    let set = fifty();
    let options = AxxbOptions::default();
    c.bench_function("checks (50 pairs)", |b| {
        b.iter(|| check_motions(black_box(&set), &options.checks))
    });
    for m in AxxbMethod::ALL {
        c.bench_function(&format!("axxb {m} (50 pairs)"), |b| {
            b.iter(|| solve_axxb_unchecked(black_box(&set), m, &options))
        });
    }
    // The whole default path: checks, consensus, checks again, nonlinear with its covariance,
    // the consistency test (issue 13 item 6: target 20 ms on one core for 50 pairs).
    let default = CalibrateOptions::default();
    c.bench_function("calibrate_axxb default (50 pairs)", |b| {
        b.iter(|| calibrate_axxb(black_box(&set), Selection::One(AxxbMethod::Nonlinear), &default, None))
    });
    // The same with the JSON document written (what `handeye axxb --json` prints).
    c.bench_function("calibrate_axxb default + JSON (50 pairs)", |b| {
        b.iter(|| {
            let cal = calibrate_axxb(black_box(&set), Selection::One(AxxbMethod::Nonlinear), &default, None)
                .expect("MoveIt's pairs calibrate");
            let doc = MotionCalibrationOut::new(&set, &cal, false, &[], set.unit).expect("finite");
            serde_json::to_string_pretty(&doc).expect("serializes")
        })
    });
    for m in AxybMethod::ALL {
        c.bench_function(&format!("axyb {m} (50 pairs)"), |b| {
            b.iter(|| solve_axyb_unchecked(black_box(&set), m, &options))
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(3));
    targets = methods
}
criterion_main!(benches);
