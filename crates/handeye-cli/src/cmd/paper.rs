//! `handeye paper`: section IV of the paper, recomputed from its published numbers.

use handeye::Error;
use handeye::geometry::Se3;
use handeye::paper::{self, Printed};

use crate::output;

#[derive(clap::Args)]
pub struct Args {
    /// Print one JSON document on stdout instead of text.
    #[arg(long)]
    json: bool,
}

fn row(label: &str, computed: &[f64], published: &[f64], digits: usize) -> String {
    let fmt = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:>9.digits$}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let diff: Vec<f64> = computed.iter().zip(published).map(|(a, b)| a - b).collect();
    format!(
        "  {label:<12} computed  {}\n  {:<12} published {}\n  {:<12} diff      {}\n",
        fmt(computed),
        "",
        fmt(published),
        "",
        fmt(&diff)
    )
}

fn v6(t: &Se3) -> [f64; 6] {
    let w = t.rotvec();
    [w.x, w.y, w.z, t.translation.x, t.translation.y, t.translation.z]
}

fn printed_rows(m: &Printed) -> Vec<f64> {
    m[..3].iter().flat_map(|r| r.iter().copied()).collect()
}

fn computed_rows(t: &Se3) -> Vec<f64> {
    let m = t.to_matrix();
    (0..3)
        .flat_map(|r| (0..4).map(move |c| (r, c)))
        .map(|(r, c)| m[(r, c)])
        .collect()
}

pub fn run(args: &Args) -> Result<(), Error> {
    if args.json {
        print!("{}", output::json_of(&paper::output::reproduce_out()?));
        return Ok(());
    }
    let rep = paper::reproduce()?;
    println!("Section IV of Wang, Ping, Xu & Li, recomputed from the published numbers.");
    println!("Published matrices are rounded to 4 digits; each is projected onto SO(3) before use.\n");
    println!(
        "Eq. 4 applied to eq. 5–8 (tracker_from_flange⁻¹ · tracker_from_world · world_from_board · camera_from_board⁻¹),"
    );
    println!("against the printed eq. 9 (rows of the 3×4 [R | t], mm):");
    let c = computed_rows(&rep.eq9_from_inputs);
    let p = printed_rows(&paper::EQ9_11_FLANGE_FROM_CAMERA[0]);
    for r in 0..3 {
        print!(
            "{}",
            row(&format!("row {}", r + 1), &c[4 * r..4 * r + 4], &p[4 * r..4 * r + 4], 4)
        );
    }
    let d = rep.eq9_check.translation_diff;
    println!("  rotation between them: {:.4}°", rep.eq9_check.rotation_deg);
    println!(
        "  DISCREPANCY: the published inputs give y = {:.2} mm, eq. 9 prints {:.1} mm ({:+.1} mm); x, z differ by {:+.2}, {:+.2} mm.",
        rep.eq9_from_inputs.translation.y,
        paper::EQ9_11_FLANGE_FROM_CAMERA[0][1][3],
        -d.y,
        -d.x,
        -d.z
    );
    println!("  Eq. 10, 11 and Table II also have y ≈ −161 mm, so a printed input is the likely culprit.\n");

    println!("Eq. 12: V_i = (Rodrigues vector [rad], translation [mm]) of eq. 9–11:");
    for (i, (v, pv)) in rep.eq12.iter().zip(paper::EQ12_V).enumerate() {
        print!("{}", row(&format!("V{}", i + 1), v.as_slice(), &pv, 4));
    }
    println!("\nEq. 13: the mean of the V_i (the paper's Rodrigues mean):");
    print!("{}", row("V", &v6(&rep.rodrigues.mean), &paper::EQ13_MEAN_V, 4));
    println!("\nEq. 14: its matrix:");
    let c = computed_rows(&rep.rodrigues.mean);
    let p = printed_rows(&paper::EQ14_FLANGE_FROM_CAMERA);
    for r in 0..3 {
        print!(
            "{}",
            row(&format!("row {}", r + 1), &c[4 * r..4 * r + 4], &p[4 * r..4 * r + 4], 4)
        );
    }
    println!("\nOther rotation means of eq. 9–11 (translation is the arithmetic mean in all):");
    for m in [&rep.chordal, &rep.geodesic] {
        let w = m.mean.rotvec();
        let apart = handeye::geometry::so3::angle_between(&m.mean.rotation, &rep.rodrigues.mean.rotation);
        println!(
            "  {:<9} rotvec [{:.5}, {:.5}, {:.5}]  {:.2e}° from the Rodrigues mean",
            m.method.name(),
            w.x,
            w.y,
            w.z,
            apart.to_degrees()
        );
    }
    println!(
        "  spread of eq. 9–11 around the mean: rms {:.3}° and {:.3} mm",
        rep.rodrigues.rms_rotation_deg, rep.rodrigues.rms_translation
    );
    let t = &rep.table2;
    println!("\nTable II: static (eq. 14) − traditional (AX=XB):");
    println!(
        "  translation difference [{:+.2}, {:+.2}, {:+.2}] mm, distance {:.2} mm (paper: (−0.48, −1.5, −0.9), \"at most 1.5 mm\" per axis)",
        t.translation_diff.x, t.translation_diff.y, t.translation_diff.z, t.translation_norm
    );
    println!(
        "  rotation between them {:.2}° (not stated in the paper)",
        t.rotation_deg
    );
    Ok(())
}
