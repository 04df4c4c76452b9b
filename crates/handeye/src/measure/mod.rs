//! Measurement geometry: probe points to shapes, shapes to frames (paper section III.B).
//!
//! * [`points`]: point files (CSV, whitespace text, NIST `.ds`), millimetres inside.
//! * [`fit`](mod@fit): orthogonal-distance least-squares fits (plane, line, sphere, circle, cylinder)
//!   with residuals and parameter covariance; [`robust`]: outlier rejection for them.
//! * [`frames`]: the world frame from three faces of the block (CMM 3-2-1) and the flange
//!   frame from its end face and cylinder.
//! * [`register`](mod@register): rigid registration of known points (marker clusters, board corners) to
//!   measured ones, by id or by distances; [`board`]: board geometry for it.
//!
//! Everything is in millimetres, in the tracker frame unless stated; covariances of frames are
//! on the left tangent `(ω, v)` in the parent frame, as [`crate::uncertainty::Uncertain`].
//!
//! ```
//! use handeye::measure::fit::{Cylinder, FitOptions, fit};
//! use nalgebra::Point3;
//!
//! // 24 points on a cylinder of radius 40 mm around the z axis, at several heights.
//! let points: Vec<Point3<f64>> = (0..24)
//!     .map(|i| {
//!         let t = i as f64 * 0.26;
//!         Point3::new(40.0 * t.cos(), 40.0 * t.sin(), (i % 4) as f64 * 5.0)
//!     })
//!     .collect();
//! let f = fit::<Cylinder>(&points, &FitOptions::with_sigma(0.05))?;
//! assert!((f.shape.radius - 40.0).abs() < 1e-9);
//! assert!(f.shape.axis_direction.z > 0.999_999);
//! let sd_radius = f.covariance.unwrap().std_dev("radius").unwrap();
//! assert!(sd_radius > 0.0 && sd_radius < 0.05);
//! # Ok::<(), handeye::Error>(())
//! ```

pub mod board_points;
pub mod fit;
pub mod frames;
pub mod output;
pub mod points;
mod propagate;
pub mod register;
pub mod reject;
pub mod unit_scale;
pub mod workflow;

pub use board_points::{BoardPoints, board_points_of, read_board_points};
pub use fit::{Fit, FitOptions, ParameterCovariance, Shape, Sigma, fit};
pub use frames::{BlockFrame, BlockOptions, FaceAngles, FlangeFrame, FlangeOptions, XRef, block_frame, flange_frame};
pub use points::{PointFormat, PointReadOptions, PointSet, ProbedPoint, read_points};
pub use register::{Matching, RegisterOptions, Registration, kabsch, register};
pub use reject::RobustOptions;
pub use unit_scale::{SCALE_ERROR, SCALE_WARNING, check_scale};
pub use workflow::{
    FlangePoints, Points, ShapeKind, block_frame_out, board_frame_out, fit_points, flange_frame_out, register_out,
};
