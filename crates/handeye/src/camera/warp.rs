//! A board that is not flat: mrcal's `calobject_warp`, a parabolic deflection of the board's
//! surface along its z axis, estimated with the intrinsics (`intrinsics --board-warp`).
//!
//! `z(x, y) = w_x·(1 − u²) + w_y·(1 − v²)` with `u = (2x − x₀ − x₁)/(x₁ − x₀)` and
//! `v = (2y − y₀ − y₁)/(y₁ − y₀)` over the extent `[x₀, x₁] × [y₀, y₁]` of the board points:
//! `w_x` and `w_y` (mm) are the deflection at the middle of the board relative to its edges,
//! along x and along y, positive along the board's +z. The edges stay at z = 0, so the board's
//! frame keeps its meaning. The split-half cross-validation's `z` covers the intrinsics, not
//! `w`; the held-out views are posed on the predicting half's deflected board.

use nalgebra::Point3;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::camera::zhang::PlanarView;
use crate::error::{InputError, Result};

/// The extent of the board points `[x₀, x₁, y₀, y₁]` (mm) over which a deflection is defined.
pub type Extent = [f64; 4];

/// A deflected board surface (module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoardWarp {
    /// `[x₀, x₁, y₀, y₁]`, mm.
    pub extent: Extent,
    /// `[w_x, w_y]`, mm.
    pub deflection_mm: [f64; 2],
}

impl BoardWarp {
    /// `[1 − u², 1 − v²]` at board point `p`: `∂z/∂(w_x, w_y)`.
    pub fn basis(extent: &Extent, p: &Point3<f64>) -> [f64; 2] {
        let [x0, x1, y0, y1] = *extent;
        let u = (2.0 * p.x - x0 - x1) / (x1 - x0);
        let v = (2.0 * p.y - y0 - y1) / (y1 - y0);
        [1.0 - u * u, 1.0 - v * v]
    }

    /// Board point `p` on the deflected surface.
    pub fn apply(&self, p: &Point3<f64>) -> Point3<f64> {
        let [a, b] = Self::basis(&self.extent, p);
        Point3::new(p.x, p.y, p.z + self.deflection_mm[0] * a + self.deflection_mm[1] * b)
    }

    /// The deflected surface's points of `object`.
    pub fn warped(&self, object: &[Point3<f64>]) -> Vec<Point3<f64>> {
        object.iter().map(|p| self.apply(p)).collect()
    }
}

/// The extent of the board points of all `views`; refused if they do not span both axes.
pub fn extent(views: &[PlanarView]) -> Result<Extent> {
    let mut e = [f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY];
    for p in views.iter().flat_map(|v| &v.object) {
        e = [e[0].min(p.x), e[1].max(p.x), e[2].min(p.y), e[3].max(p.y)];
    }
    if !(e[1] - e[0] > 0.0 && e[3] - e[2] > 0.0) {
        return Err(InputError::new("the board points do not span both of the board's axes")
            .item("board_warp")
            .help("a deflection needs a two-dimensional board; calibrate without --board-warp")
            .into());
    }
    Ok(e)
}

/// The deflection estimated with the intrinsics, as `intrinsics` writes it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BoardWarpOut {
    /// `[w_x, w_y]`: the deflection at the middle of the board relative to its edges along x
    /// and along y, mm, positive along the board's +z.
    pub deflection_mm: [f64; 2],
    /// Their 1σ, mm, where the calibration has a covariance (the same covariance model as the
    /// intrinsics').
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub std_dev_mm: Option<[f64; 2]>,
    /// `[x₀, x₁, y₀, y₁]`, mm: the extent of the board points the deflection spans.
    pub extent_mm: [f64; 4],
    /// The model, in words.
    pub model: String,
}

/// The model in words, as [`BoardWarpOut::model`].
pub const MODEL: &str = "z = w_x·(1 − u²) + w_y·(1 − v²), u and v the board point's x and y scaled to [−1, 1] over the extent (mrcal's calobject_warp)";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn is_zero_on_the_edges_and_the_deflection_in_the_middle() {
        let w = BoardWarp {
            extent: [0.0, 240.0, 0.0, 150.0],
            deflection_mm: [0.8, -0.3],
        };
        assert_eq!(w.apply(&Point3::new(0.0, 0.0, 0.0)).z, 0.0);
        assert_eq!(w.apply(&Point3::new(240.0, 150.0, 0.0)).z, 0.0);
        assert!((w.apply(&Point3::new(120.0, 75.0, 0.0)).z - 0.5).abs() < 1e-12);
        assert!((w.apply(&Point3::new(120.0, 0.0, 0.0)).z - 0.8).abs() < 1e-12);
        let flat = [PlanarView {
            object: vec![Point3::new(0.0, 5.0, 0.0), Point3::new(10.0, 5.0, 0.0)],
            image: vec![],
        }];
        assert!(extent(&flat).is_err());
    }
}
