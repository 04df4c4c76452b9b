//! OpenCV's formulations of the closed forms (Tsai, Park, Horaud, Daniilidis, Shah), for code ported from `cv2.calibrateHandEye` and
//! `cv2.calibrateRobotWorldHandEye` that must give OpenCV's numbers (the Python package's
//! `calibrate_hand_eye`, docs/python.md). The library's own closed forms
//! ([`crate::motion::axxb`], [`crate::motion::axyb`]) differ from OpenCV 5.1 in four ways, each
//! measured on ViSP's Franka data against ViSP's published result:
//!
//! * the motions: OpenCV forms every pair `i < j` too, but writes it `A = Â_j⁻¹·Â_i`,
//!   `B = C_j·C_i⁻¹` (the inverse of ours; [`opencv_motions`]): the rotation is the same, the
//!   translation's least squares weighs the noise differently (0.06–0.4 mm here);
//! * Tsai: OpenCV keeps only the motions with `2·sin(θ/2)` in [0.3, 1.7] (θ from 17.5° to 116.4°)
//!   for A and B, in rotation and translation (OpenCV PR #24897); ours keeps every motion
//!   rotating more than 2° and resolves the quaternion sign near 180° (OpenCV 0.254° from the
//!   published rotation, ours 0.059°);
//! * Andreff and Li: OpenCV takes the translation from the joint linear system whose rotation
//!   part is then projected onto SO(3); ours solves the translation again with the projected
//!   rotation (OpenCV's Andreff 8.0 mm from the published translation, ours 0.3 mm; Li 43 mm
//!   against 0.2 mm). **Not reproduced here**: Andreff and Li are the library's closed forms
//!   (with OpenCV's motions), up to 0.45° / 41 mm from OpenCV's on ViSP's 8 stations;
//! * Shah: OpenCV solves the translations from `A_i·X = Z·B_i` written with OpenCV's
//!   `world2cam` and `base2gripper` (2.1 mm from the published translation, ours 0.2 mm).
//!
//! [`hand_eye`] and [`robot_world_hand_eye`] run the library's checks first
//! ([`check_motions`]): data that cannot determine X are an [`Error::Degenerate`], where OpenCV
//! returns a number.

use nalgebra::{DMatrix, DVector, Rotation3, Vector3};

use crate::error::Error;
use crate::geometry::Se3;
use crate::motion::axxb::closed_form;
use crate::motion::axyb::closed_form_axyb;
use crate::motion::checks::{CheckOptions, check_motions};
use crate::motion::dispatch::{solve_axxb_unchecked, solve_axyb_unchecked};
use crate::motion::method::{AxxbMethod, AxybMethod};
use crate::motion::options::AxxbOptions;
use crate::motion::pairs::{Motion, PoseSet};

/// The range of `2·sin(θ/2)` of the motions OpenCV's Tsai keeps, for A and for B.
pub const TSAI_WINDOW: (f64, f64) = (0.3, 1.7);

/// OpenCV's motions: for every pair `i < j`, `A = Â_j⁻¹·Â_i` and `B = C_j·C_i⁻¹`.
pub fn opencv_motions(set: &PoseSet) -> Vec<Motion> {
    let n = set.pairs.len();
    let mut out = Vec::with_capacity(n * n.saturating_sub(1) / 2);
    for i in 0..n {
        for j in i + 1..n {
            out.push(Motion {
                i,
                j,
                a: set.robot_side(j).inverse() * set.robot_side(i),
                b: set.camera_side(j) * set.camera_side(i).inverse(),
            });
        }
    }
    out
}

/// X by OpenCV's formulation of `method` (see the module documentation), after the checks;
/// `nonlinear` (not an OpenCV method) is the library's refinement.
pub fn hand_eye(set: &PoseSet, method: AxxbMethod, checks: &CheckOptions) -> Result<Se3, Error> {
    check_motions(set, checks)?;
    let what = set.setup.x_name();
    let motions = opencv_motions(set);
    match method {
        AxxbMethod::Nonlinear => {
            let options = AxxbOptions {
                checks: *checks,
                ..AxxbOptions::default()
            };
            Ok(solve_axxb_unchecked(set, method, &options)?.x)
        }
        AxxbMethod::Tsai => {
            let in_window = |angle: f64| {
                let p = 2.0 * (angle / 2.0).sin();
                (TSAI_WINDOW.0..=TSAI_WINDOW.1).contains(&p)
            };
            let kept: Vec<Motion> = motions
                .into_iter()
                .filter(|m| in_window(m.angle_a()) && in_window(m.angle_b()))
                .collect();
            closed_form(method, &kept, 0.0, &what)
        }
        _ => closed_form(method, &motions, 0.0, &what),
    }
}

/// `(X, Y)` by OpenCV's formulation of `method` (see the module documentation), after the
/// checks; `nonlinear` is the library's refinement.
pub fn robot_world_hand_eye(set: &PoseSet, method: AxybMethod, checks: &CheckOptions) -> Result<(Se3, Se3), Error> {
    check_motions(set, checks)?;
    let what = format!("{} and {}", set.setup.x_name(), set.setup.y_name());
    match method {
        AxybMethod::Nonlinear => {
            let s = solve_axyb_unchecked(set, method, &AxxbOptions::default())?;
            Ok((s.x, s.consistency.y))
        }
        AxybMethod::Shah => {
            let (x, y) = closed_form_axyb(method, set)?;
            let (w_t_b, c_t_g) = translations_given_rotations(set, &x.rotation.inverse(), &what)?;
            Ok(from_opencv(y.rotation.inverse(), w_t_b, x.rotation.inverse(), c_t_g))
        }
        AxybMethod::Li => closed_form_axyb(method, set),
    }
}

/// OpenCV's unknowns of AX=YB: `wTb = Y⁻¹` and `cTg = X⁻¹`, with `A_i = C_i` (world2cam) and
/// `B_i = Â_i⁻¹` (base2gripper): `A_i·wTb = cTg·B_i`.
fn from_opencv(w_r_b: Rotation3<f64>, w_t_b: Vector3<f64>, c_r_g: Rotation3<f64>, c_t_g: Vector3<f64>) -> (Se3, Se3) {
    (Se3::new(c_r_g, c_t_g).inverse(), Se3::new(w_r_b, w_t_b).inverse())
}

/// Minimum-norm least squares `a·x = b` (OpenCV's `DECOMP_SVD`).
fn least_squares(a: DMatrix<f64>, b: DVector<f64>, what: &str) -> Result<DVector<f64>, Error> {
    let x = a
        .svd(true, true)
        .solve(&b, 1e-12)
        .map_err(|e| Error::degenerate(what, format!("the linear system cannot be solved: {e}")))?;
    if x.iter().all(|v| v.is_finite()) {
        Ok(x)
    } else {
        Err(Error::degenerate(
            what,
            "the solution is not finite (ill-conditioned motions)",
        ))
    }
}

/// OpenCV's Shah translations given the rotation `cRg`: `−C_R·wtb + ctg = C_t − cRg·B_t`.
fn translations_given_rotations(
    set: &PoseSet,
    c_r_g: &Rotation3<f64>,
    what: &str,
) -> Result<(Vector3<f64>, Vector3<f64>), Error> {
    let n = set.pairs.len();
    let mut a = DMatrix::zeros(3 * n, 6);
    let mut rhs = DVector::zeros(3 * n);
    for k in 0..n {
        let c = set.camera_side(k);
        let g = set.robot_side(k).inverse();
        let b = c.translation - c_r_g * g.translation;
        for row in 0..3 {
            for col in 0..3 {
                a[(3 * k + row, col)] = -c.rotation.matrix()[(row, col)];
            }
            a[(3 * k + row, 3 + row)] = 1.0;
            rhs[3 * k + row] = b[row];
        }
    }
    let x = least_squares(a, rhs, what)?;
    Ok((Vector3::new(x[0], x[1], x[2]), Vector3::new(x[3], x[4], x[5])))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::LengthUnit;
    use crate::motion::pairs::{PosePair, Setup};

    fn t(w: [f64; 3], p: [f64; 3]) -> Se3 {
        Se3::from_rotvec_translation(&Vector3::from(w), &Vector3::from(p))
    }

    /// Exact eye-in-hand stations of a known X and Y.
    fn exact(x: &Se3, y: &Se3) -> PoseSet {
        let pairs = (0..8)
            .map(|k| {
                let f = k as f64;
                let robot = t(
                    [0.4 * f.sin(), 0.3 * f.cos(), 0.2 * f - 0.6],
                    [400.0 + 30.0 * f, 50.0 * f.sin(), 300.0],
                );
                PosePair::new(format!("p{k}"), robot, x.inverse() * robot.inverse() * *y)
            })
            .collect();
        PoseSet::new(Setup::EyeInHand, LengthUnit::Millimetre, pairs).unwrap()
    }

    #[test]
    fn every_method_recovers_exact_x_and_y() {
        let x = t([0.1, -0.4, 1.2], [50.0, -30.0, 80.0]);
        let y = t([2.0, 0.3, -0.2], [600.0, 100.0, -50.0]);
        let set = exact(&x, &y);
        let close = |a: &Se3, b: &Se3| (a.to_matrix() - b.to_matrix()).abs().max() < 1e-7;
        for m in AxxbMethod::ALL {
            let got = hand_eye(&set, m, &CheckOptions::default()).unwrap();
            assert!(close(&got, &x), "{m}: {got:?}");
        }
        for m in AxybMethod::ALL {
            let (gx, gy) = robot_world_hand_eye(&set, m, &CheckOptions::default()).unwrap();
            assert!(close(&gx, &x) && close(&gy, &y), "{m}");
        }
    }

    #[test]
    fn motions_are_the_inverses_of_the_librarys() {
        let set = exact(
            &t([0.1, 0.2, 0.3], [1.0, 2.0, 3.0]),
            &t([0.0, 0.0, 1.0], [500.0, 0.0, 0.0]),
        );
        let ours = set.motions();
        let theirs = opencv_motions(&set);
        assert_eq!(ours.len(), theirs.len());
        for (a, b) in ours.iter().zip(&theirs) {
            assert_eq!((a.i, a.j), (b.i, b.j));
            assert!((a.a.inverse().to_matrix() - b.a.to_matrix()).abs().max() < 1e-9);
            assert!((a.b.inverse().to_matrix() - b.b.to_matrix()).abs().max() < 1e-9);
        }
    }
}
