//! The published numbers of Wang, Ping, Xu & Li, *Static Hand-eye Calibration Method of
//! Industrial Robot* (section IV), and their reproduction.
//!
//! The paper's matrices are printed with 4 significant digits, so their rotation blocks are up to
//! 1.2e-4 from orthonormal. **Choice:** every published matrix is projected onto SO(3) (nearest
//! rotation, SVD) before it is used, exactly as a matrix read from a file would be. With that,
//! eq. 4 applied to eq. 5–8 gives the rotation of eq. 9 to 1e-4 and the translation
//! (−72.83, −151.20, 123.98) mm (inverting the unprojected matrices instead gives
//! (−72.86, −151.20, 123.97) mm).
//!
//! **Discrepancy in the paper:** eq. 9 prints y = −161.1 mm; the published inputs give
//! −151.2 mm, 9.9 mm away. x and z agree within 0.3 mm. Eq. 10–11 (other configurations) and
//! Table II have y ≈ −161 too, so the error is most likely in a printed input (eq. 5–8), not in
//! eq. 9; the inputs of configurations 2 and 3 are not published, so this cannot be settled.

pub mod output;

use nalgebra::{Matrix4, Vector3, Vector6};

use crate::chain;
use crate::error::Error;
use crate::geometry::{
    Board, Camera, Comparison, DEFAULT_RIGID_TOLERANCE, Flange, Mean, MeanMethod, Se3, Tracker, Transform, World,
    compare, mean, rigid_from_matrix,
};

/// A 4×4 matrix as printed (row-major).
pub type Printed = [[f64; 4]; 4];

/// Table I: focal lengths (px) in x and y.
pub const TABLE1_FOCAL_PX: [f64; 2] = [1404.7, 1392.6];
/// Table I: principal point (px).
pub const TABLE1_PRINCIPAL_POINT_PX: [f64; 2] = [315.3, 228.7];

/// Eq. 5, `tracker_from_world` (ᶜᵗʳᵃᶜᵏT_w).
pub const EQ5_TRACKER_FROM_WORLD: Printed = [
    [-0.9891, 0.1418, -0.0405, 70.79],
    [0.0490, 0.0572, -0.9972, 529.6],
    [-0.1391, -0.9882, -0.0636, 2329.0],
    [0.0, 0.0, 0.0, 1.0],
];
/// Eq. 6, `tracker_from_flange` (ᶜᵗʳᵃᶜᵏT_f).
pub const EQ6_TRACKER_FROM_FLANGE: Printed = [
    [0.1383, 0.9038, 0.4049, -262.9],
    [0.0412, -0.4138, 0.9094, -320.8],
    [0.9895, -0.1091, -0.0945, 2351.0],
    [0.0, 0.0, 0.0, 1.0],
];
/// Eq. 7, `world_from_board` (ʷT_calib), "measured directly".
pub const EQ7_WORLD_FROM_BOARD: Printed = [
    [1.0, 0.0, 0.0, 51.5],
    [0.0, 1.0, 0.0, 51.5],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];
/// Eq. 8, `camera_from_board` (ᶜT_calib), from one image.
pub const EQ8_CAMERA_FROM_BOARD: Printed = [
    [0.2903, -0.9175, -0.2718, -9.238],
    [-0.9030, -0.3566, 0.2395, 108.6],
    [-0.3167, 0.1759, -0.9321, 777.8],
    [0.0, 0.0, 0.0, 1.0],
];
/// Eq. 9–11, `flange_from_camera` of the three configurations.
pub const EQ9_11_FLANGE_FROM_CAMERA: [Printed; 3] = [
    [
        [0.8278, 0.5607, 0.0204, -73.09],
        [-0.5599, 0.8279, -0.0349, -161.1],
        [-0.0363, 0.0176, 0.9993, 124.0],
        [0.0, 0.0, 0.0, 1.0],
    ],
    [
        [0.8336, 0.5522, 0.0111, -71.11],
        [-0.5520, 0.8336, -0.0207, -161.1],
        [-0.0207, 0.0112, 0.9997, 124.1],
        [0.0, 0.0, 0.0, 1.0],
    ],
    [
        [0.8308, 0.5524, 0.0676, -72.25],
        [-0.5527, 0.8332, -0.0179, -160.9],
        [-0.0662, -0.0224, 0.9976, 122.2],
        [0.0, 0.0, 0.0, 1.0],
    ],
];
/// Eq. 12, `V_i` = (Rodrigues vector, translation) of eq. 9–11.
pub const EQ12_V: [[f64; 6]; 3] = [
    [0.0278, 0.0301, -0.5949, -73.09, -161.1, 124.0],
    [0.0169, 0.0168, -0.5850, -71.11, -161.1, 124.1],
    [-0.0024, 0.0709, -0.5861, -72.25, -160.9, 122.2],
];
/// Eq. 13, the mean of the `V_i`.
pub const EQ13_MEAN_V: [f64; 6] = [0.0141, 0.0393, -0.5887, -72.15, -161.0, 123.4];
/// Eq. 14 (= Table II, static method), the matrix of eq. 13.
pub const EQ14_FLANGE_FROM_CAMERA: Printed = [
    [0.8309, 0.5554, 0.0330, -72.15],
    [-0.5548, 0.8316, -0.0245, -161.0],
    [-0.0411, 0.0021, 0.9992, 123.4],
    [0.0, 0.0, 0.0, 1.0],
];
/// Table II, traditional method (AX=XB from robot forward kinematics).
pub const TABLE2_TRADITIONAL: Printed = [
    [0.8308, 0.5565, 0.0131, -71.67],
    [-0.5561, 0.8308, -0.0246, -159.5],
    [-0.0246, 0.0131, 0.9996, 124.3],
    [0.0, 0.0, 0.0, 1.0],
];

/// A printed matrix as a rigid transform, projected onto SO(3) like any matrix read from a file.
pub fn transform(m: &Printed) -> Result<Se3, Error> {
    let mm = Matrix4::from_fn(|r, c| m[r][c]);
    Ok(rigid_from_matrix(&mm, DEFAULT_RIGID_TOLERANCE)?.0)
}

/// Everything section IV computes, from the published inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Reproduction {
    /// Eq. 4 applied to eq. 5–8.
    pub eq9_from_inputs: Se3,
    /// `V_i` computed from eq. 9–11 (Rodrigues vector, translation).
    pub eq12: [Vector6<f64>; 3],
    /// The paper's mean (eq. 13–14): Rodrigues mean of eq. 9–11.
    pub rodrigues: Mean,
    /// The chordal mean of eq. 9–11.
    pub chordal: Mean,
    /// The geodesic mean of eq. 9–11.
    pub geodesic: Mean,
    /// Table II: static (eq. 14 as printed) compared against traditional (differences static − traditional).
    pub table2: Comparison,
    /// Eq. 4's result compared against eq. 9 as printed (differences computed − printed).
    pub eq9_check: Comparison,
}

/// Recompute section IV from the published numbers.
pub fn reproduce() -> Result<Reproduction, Error> {
    let tracker_from_world: Transform<Tracker, World> = Transform::from_se3(transform(&EQ5_TRACKER_FROM_WORLD)?);
    let tracker_from_flange: Transform<Tracker, Flange> = Transform::from_se3(transform(&EQ6_TRACKER_FROM_FLANGE)?);
    let world_from_board: Transform<World, Board> = Transform::from_se3(transform(&EQ7_WORLD_FROM_BOARD)?);
    let camera_from_board: Transform<Camera, Board> = Transform::from_se3(transform(&EQ8_CAMERA_FROM_BOARD)?);
    let tracker_from_board = chain::tracker_from_board(&tracker_from_world, &world_from_board);
    let eq9 = *chain::flange_from_camera(&tracker_from_flange, &tracker_from_board, &camera_from_board).se3();

    let estimates: Vec<Se3> = EQ9_11_FLANGE_FROM_CAMERA
        .iter()
        .map(transform)
        .collect::<Result<_, _>>()?;
    let v = |t: &Se3| {
        let w: Vector3<f64> = t.rotvec();
        Vector6::new(w.x, w.y, w.z, t.translation.x, t.translation.y, t.translation.z)
    };
    Ok(Reproduction {
        eq9_from_inputs: eq9,
        eq12: [v(&estimates[0]), v(&estimates[1]), v(&estimates[2])],
        rodrigues: mean(&estimates, MeanMethod::Rodrigues)?,
        chordal: mean(&estimates, MeanMethod::Chordal)?,
        geodesic: mean(&estimates, MeanMethod::Geodesic)?,
        table2: compare(&transform(&TABLE2_TRADITIONAL)?, &transform(&EQ14_FLANGE_FROM_CAMERA)?),
        eq9_check: compare(&estimates[0], &eq9),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::so3;

    /// Largest element difference between a computed transform's 4×4 and a printed one.
    fn max_rotation_diff(t: &Se3, printed: &Printed) -> f64 {
        let m = t.to_matrix();
        (0..3)
            .flat_map(|r| (0..3).map(move |c| (r, c)))
            .map(|(r, c)| (m[(r, c)] - printed[r][c]).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn eq4_on_eq5_to_8_gives_eq9_rotation_and_the_published_inputs_translation() {
        let rep = reproduce().unwrap();
        assert!(max_rotation_diff(&rep.eq9_from_inputs, &EQ9_11_FLANGE_FROM_CAMERA[0]) < 2e-4);
        let expected = Vector3::new(-72.86, -151.20, 123.97);
        assert!(
            (rep.eq9_from_inputs.translation - expected).abs().max() < 0.1,
            "{:?}",
            rep.eq9_from_inputs.translation
        );
        // The discrepancy the README reports: y differs from the printed eq. 9 by 9.9 mm.
        assert!(
            (rep.eq9_check.translation_diff.y - 9.9).abs() < 0.05,
            "{:?}",
            rep.eq9_check.translation_diff
        );
    }

    #[test]
    fn eq12_to_14() {
        let rep = reproduce().unwrap();
        for (computed, printed) in rep.eq12.iter().zip(EQ12_V) {
            for i in 0..3 {
                assert!((computed[i] - printed[i]).abs() < 2e-4, "{computed:?} vs {printed:?}");
            }
        }
        let mean_rotvec = rep.rodrigues.mean.rotvec();
        for i in 0..3 {
            assert!((mean_rotvec[i] - EQ13_MEAN_V[i]).abs() < 5e-4, "{mean_rotvec:?}");
        }
        // Eq. 13's translations are printed to 0.1 mm (−161.03 → −161.0).
        for i in 0..3 {
            assert!((rep.rodrigues.mean.translation[i] - EQ13_MEAN_V[3 + i]).abs() < 0.05);
        }
        assert!(max_rotation_diff(&rep.rodrigues.mean, &EQ14_FLANGE_FROM_CAMERA) < 2e-4);
        for other in [&rep.chordal, &rep.geodesic] {
            let w = other.mean.rotvec();
            for i in 0..3 {
                assert!((w[i] - EQ13_MEAN_V[i]).abs() < 2e-3, "{}: {w:?}", other.method);
            }
            assert!(so3::angle_between(&other.mean.rotation, &rep.rodrigues.mean.rotation).to_degrees() < 0.01);
        }
    }

    #[test]
    fn table2_differences() {
        let t = reproduce().unwrap().table2;
        let expected = Vector3::new(-0.48, -1.5, -0.9);
        assert!(
            (t.translation_diff - expected).abs().max() < 1e-9,
            "{:?}",
            t.translation_diff
        );
        assert!((t.translation_norm - 1.81).abs() < 0.005, "{}", t.translation_norm);
        assert!((t.rotation_deg - 1.14).abs() < 0.005, "{}", t.rotation_deg);
    }
}
