//! Replays the fuzz corpus and every crash the fuzzers found (`fuzz/corpus/<target>/*`,
//! `fuzz/regressions/<target>/*`) through the same parse-and-check functions as the fuzz targets
//! (`fuzz/src/checks.rs`, `fuzz/src/structured.rs`, included here by path): each input is refused
//! or parsed to finite values within the input limits, never a panic. See docs/checks.md, "Fuzzing".
#![cfg(feature = "images")]

#[path = "../../../fuzz/src/checks.rs"]
#[allow(dead_code)]
mod checks;
#[path = "../../../fuzz/src/structured.rs"]
mod structured;

use std::path::{Path, PathBuf};

/// A fuzz target's name and the function it calls on an input.
type Target = (&'static str, fn(&[u8]));

/// Every fuzz target with the function it calls.
const TARGETS: [Target; 13] = [
    ("transform_file", checks::transform_file),
    ("points", checks::points),
    ("pairs", checks::pairs),
    ("camera", checks::camera),
    ("corner_file", checks::corner_file),
    ("project", checks::project),
    ("robot", checks::robot),
    ("board_spec", checks::board_spec),
    ("image", checks::image),
    ("transform_structured", structured::transform_structured),
    ("points_structured", structured::points_structured),
    ("pairs_structured", structured::pairs_structured),
    ("camera_structured", structured::camera_structured),
];

fn fuzz_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz")
}

/// The files in `fuzz/<kind>/<target>/` (none if the folder does not exist).
fn inputs(kind: &str, target: &str) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(fuzz_dir().join(kind).join(target)) else {
        return Vec::new();
    };
    let mut files: Vec<PathBuf> = entries.flatten().map(|e| e.path()).filter(|p| p.is_file()).collect();
    files.sort();
    files
}

/// Runs `check` on each file; returns the files it panicked on.
fn panics(check: fn(&[u8]), files: &[PathBuf]) -> Vec<String> {
    let mut failed = Vec::new();
    for f in files {
        let data = std::fs::read(f).unwrap();
        if std::panic::catch_unwind(|| check(&data)).is_err() {
            failed.push(f.display().to_string());
        }
    }
    failed
}

#[test]
fn every_target_has_a_corpus() {
    for (target, _) in TARGETS {
        let n = inputs("corpus", target).len();
        assert!(
            n >= 3,
            "fuzz/corpus/{target} has {n} inputs: run the fuzzer and `cargo fuzz cmin` (docs/checks.md)"
        );
    }
}

#[test]
fn the_corpus_replays_without_a_panic() {
    let mut failed = Vec::new();
    for (target, check) in TARGETS {
        failed.extend(panics(check, &inputs("corpus", target)));
    }
    assert!(failed.is_empty(), "panics on: {failed:#?}");
}

#[test]
fn every_crash_found_replays_without_a_panic() {
    let mut failed = Vec::new();
    for (target, check) in TARGETS {
        failed.extend(panics(check, &inputs("regressions", target)));
    }
    assert!(failed.is_empty(), "panics on: {failed:#?}");
}

#[test]
fn the_checks_fail_on_what_the_limits_refuse() {
    use handeye::geometry::Se3;
    use nalgebra::{Rotation3, Vector3};
    let ok = Se3::new(Rotation3::identity(), Vector3::new(1.0, 2.0, 3.0));
    checks::assert_se3(&ok, 1e7, "ok");
    let bad = [
        Se3::new(Rotation3::identity(), Vector3::new(f64::NAN, 0.0, 0.0)),
        Se3::new(Rotation3::identity(), Vector3::new(2e7, 0.0, 0.0)),
        Se3::new(
            Rotation3::from_matrix_unchecked(nalgebra::Matrix3::identity() * 2.0),
            Vector3::zeros(),
        ),
        Se3::new(
            Rotation3::from_matrix_unchecked(-nalgebra::Matrix3::identity()),
            Vector3::zeros(),
        ),
    ];
    for se3 in bad {
        assert!(
            std::panic::catch_unwind(|| checks::assert_se3(&se3, 1e7, "bad")).is_err(),
            "{se3:?} passed"
        );
    }
}

/// Deterministic pseudo-random bytes (xorshift64) for the generators.
fn bytes(seed: u64, n: usize) -> Vec<u8> {
    let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    (0..n)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x as u8
        })
        .collect()
}

/// How many of 300 generated files `parse` accepts.
fn accepted(generate: fn(&mut arbitrary::Unstructured) -> arbitrary::Result<String>, parse: fn(&str) -> bool) -> usize {
    (0..300)
        .filter(|&seed| {
            let data = bytes(seed, 256);
            generate(&mut arbitrary::Unstructured::new(&data)).is_ok_and(|text| parse(&text))
        })
        .count()
}

#[test]
fn the_structured_generators_write_files_the_parsers_accept_and_refuse() {
    use handeye::io::document::Syntax;
    use handeye::io::transform_file::{ReadOptions, parse_transforms};
    let transform = |t: &str| {
        let p = Path::new("f");
        parse_transforms(t, Syntax::of(p, t), p, &ReadOptions::default()).is_ok()
    };
    let points = |t: &str| handeye::measure::points::parse_points(t, Path::new("f.txt"), &Default::default()).is_ok();
    let pairs = |t: &str| {
        let p = Path::new("f");
        handeye::motion::pairs_file::parse_pose_pairs_csv(t, &ReadOptions::default()).is_ok()
            || handeye::io::document::parse(t, Syntax::of(p, t), p)
                .is_ok_and(|v| handeye::motion::pairs_file::parse_pose_pairs(&v, None, &ReadOptions::default()).is_ok())
    };
    let camera = |t: &str| handeye::camera::file::parse_camera(t, Path::new("f")).is_ok();
    for (name, generate, parse) in [
        (
            "transform",
            structured::transform_text as fn(&mut arbitrary::Unstructured) -> _,
            transform as fn(&str) -> bool,
        ),
        ("points", structured::points_text, points),
        ("pairs", structured::pairs_text, pairs),
        ("camera", structured::camera_text, camera),
    ] {
        let n = accepted(generate, parse);
        assert!((1..300).contains(&n), "{name}: {n} of 300 generated files accepted");
    }
}

#[test]
fn the_examples_pass_the_checks_through_the_ok_path() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let file = root.join("examples/paper/tracker_from_flange.json");
    let text = std::fs::read_to_string(&file).unwrap();
    let options = handeye::io::transform_file::ReadOptions::default();
    let parsed =
        handeye::io::transform_file::parse_transforms(&text, handeye::io::document::Syntax::Json, &file, &options);
    assert_eq!(parsed.unwrap().records.len(), 1);
    checks::transform_file(text.as_bytes());
    let points = std::fs::read(root.join("examples/measure/block.csv")).unwrap();
    checks::points(&points);
}

/// Found by the `robot` target: a joint-table line of separators only (`;`) indexed an empty
/// list of fields (a panic in `robot::parse_joint_table`).
#[test]
fn a_joint_table_line_of_separators_only_is_refused_naming_the_line() {
    for text in [";", "a 1 2\n , ;\n"] {
        let e = handeye::robot::parse_joint_table(text, true).unwrap_err();
        assert!(e.to_string().contains("line"), "{e}");
        assert!(e.to_string().contains("no joint values"), "{e}");
    }
}
