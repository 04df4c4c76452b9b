//! `register` applies the library's one unit policy for a registration's scale
//! (`handeye::measure::check_scale`): within 0.1 % silent, within 1 % a warning, beyond refused
//! (exit 2) naming the measured file.

mod common;
use common::handeye;

use handeye::measure::{SCALE_ERROR, SCALE_WARNING};

/// Register the example flange markers against themselves scaled by `s` about their centroid.
fn register_scaled(s: f64) -> std::process::Output {
    let reference = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/measure/markers_flange.csv");
    let text = std::fs::read_to_string(&reference).expect("example");
    let rows: Vec<(String, [f64; 3])> = text
        .lines()
        .filter(|l| l.starts_with('m'))
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let p = [1, 2, 3].map(|i| f[i].parse::<f64>().expect("number"));
            (f[0].to_string(), p)
        })
        .collect();
    let n = rows.len() as f64;
    let c = [0, 1, 2].map(|k| rows.iter().map(|(_, p)| p[k]).sum::<f64>() / n);
    let mut out = String::from("id,x,y,z\n");
    for (id, p) in &rows {
        let q = [0, 1, 2].map(|k| c[k] + s * (p[k] - c[k]) + 100.0);
        out += &format!("{id},{:.6},{:.6},{:.6}\n", q[0], q[1], q[2]);
    }
    let dir = tempfile::tempdir().expect("tmp");
    let measured = dir.path().join("measured.csv");
    std::fs::write(&measured, out).expect("write");
    handeye()
        .args(["register", "--child", "flange", "--reference"])
        .arg(&reference)
        .arg("--measured")
        .arg(&measured)
        .output()
        .expect("runs")
}

#[test]
fn register_warns_then_refuses_by_the_library_thresholds() {
    let quiet = register_scaled(1.0 + 0.5 * SCALE_WARNING);
    assert_eq!(quiet.status.code(), Some(0));
    assert!(!String::from_utf8_lossy(&quiet.stderr).contains("scale"));
    let warned = register_scaled(1.0 + 0.5 * (SCALE_WARNING + SCALE_ERROR));
    assert_eq!(warned.status.code(), Some(0));
    let stderr = String::from_utf8_lossy(&warned.stderr);
    assert!(stderr.contains("warning") && stderr.contains("same unit"), "{stderr}");
    for s in [1.0 + 2.0 * SCALE_ERROR, 1e-3] {
        let refused = register_scaled(s);
        assert_eq!(refused.status.code(), Some(2), "scale {s}");
        assert!(refused.stdout.is_empty(), "no output");
        let stderr = String::from_utf8_lossy(&refused.stderr);
        assert!(
            stderr.contains("unit mismatch") && stderr.contains("measured.csv"),
            "{stderr}"
        );
    }
}
