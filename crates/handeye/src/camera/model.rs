//! The pinhole camera with OpenCV's distortion model.
//!
//! A point `p = (X, Y, Z)` in the camera frame (z along the optical axis, x right, y down)
//! projects to pixel `(u, v)` (pixel centres at integers, origin at the centre of the top-left
//! pixel, as in OpenCV):
//!
//! ```text
//! x = X/Z, y = Y/Z, r² = x² + y²
//! radial = (1 + k1·r² + k2·r⁴ + k3·r⁶) / (1 + k4·r² + k5·r⁴ + k6·r⁶)
//! x' = x·radial + 2·p1·x·y + p2·(r² + 2x²) + s1·r² + s2·r⁴
//! y' = y·radial + p1·(r² + 2y²) + 2·p2·x·y + s3·r² + s4·r⁴
//! (x'', y'') = tilt(τx, τy)·(x', y')      ([`crate::camera::tilt`]; identity at τ = 0)
//! u = fx·x'' + cx,   v = fy·y'' + cy
//! ```
//!
//! Coefficients are kept in OpenCV's order `(k1, k2, p1, p2, k3, k4, k5, k6, s1, s2, s3, s4,
//! τx, τy)`. [`DistortionModel::Standard`] uses the first five (OpenCV's default, ROS
//! `plumb_bob`), [`DistortionModel::Rational`] eight (OpenCV `CALIB_RATIONAL_MODEL`, ROS
//! `rational_polynomial`), [`DistortionModel::ThinPrism`] twelve (`| CALIB_THIN_PRISM_MODEL`)
//! and [`DistortionModel::Tilted`] all fourteen (`| CALIB_TILTED_MODEL`); ROS has no name
//! for the last two.
//!
//! [`DistortionModel::Fisheye`] is OpenCV's `cv::fisheye` (Kannala–Brandt; ROS `equidistant`),
//! with its coefficients `(k1, k2, k3, k4)` in the first four entries and skew α = 0:
//!
//! ```text
//! r = √(x² + y²), θ = atan(r), θd = θ·(1 + k1·θ² + k2·θ⁴ + k3·θ⁶ + k4·θ⁸)
//! x' = (θd/r)·x,   y' = (θd/r)·y          (x' = x, y' = y at r = 0)
//! ```

use nalgebra::{Matrix2, Matrix3, Point2, Point3, SMatrix, Vector2, Vector3};

use crate::camera::tilt::Tilt;
use crate::error::InputError;

/// Which distortion coefficients a camera uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DistortionModel {
    /// No distortion.
    None,
    /// `k1, k2, p1, p2, k3` (OpenCV's default; ROS `plumb_bob`).
    #[default]
    Standard,
    /// `k1, k2, p1, p2, k3, k4, k5, k6` (ROS `rational_polynomial`).
    Rational,
    /// The rational model and OpenCV's thin prism `s1, s2, s3, s4` (12 coefficients).
    ThinPrism,
    /// The thin-prism model and OpenCV's sensor tilt `τx, τy`, rad (14 coefficients).
    Tilted,
    /// `k1, k2, k3, k4` of OpenCV's `cv::fisheye` (ROS `equidistant`).
    Fisheye,
}

/// Number of OpenCV pinhole distortion coefficients (the tilted model's).
pub const MAX_COEFFICIENTS: usize = 14;

/// The distortion coefficients of a camera, OpenCV order; entries beyond the model's are zero.
pub type Coefficients = [f64; MAX_COEFFICIENTS];

/// Coefficient names of the pinhole models, OpenCV order.
pub const PINHOLE_NAMES: [&str; MAX_COEFFICIENTS] = [
    "k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6", "s1", "s2", "s3", "s4", "tau_x", "tau_y",
];

/// Coefficient names of the fisheye model, OpenCV order.
const FISHEYE_NAMES: [&str; 4] = ["k1", "k2", "k3", "k4"];

impl DistortionModel {
    /// Number of coefficients written for this model.
    pub fn len(self) -> usize {
        match self {
            DistortionModel::None => 0,
            DistortionModel::Standard => 5,
            DistortionModel::Rational => 8,
            DistortionModel::ThinPrism => 12,
            DistortionModel::Tilted => 14,
            DistortionModel::Fisheye => 4,
        }
    }

    /// The model this one extends by more coefficients (rational → pinhole, thin-prism →
    /// rational, tilted → thin-prism); `None` for the others.
    pub fn simpler(self) -> Option<Self> {
        match self {
            DistortionModel::Rational => Some(DistortionModel::Standard),
            DistortionModel::ThinPrism => Some(DistortionModel::Rational),
            DistortionModel::Tilted => Some(DistortionModel::ThinPrism),
            _ => None,
        }
    }

    /// Its name on the command line: `none`, `pinhole`, `rational`, `thin_prism`, `tilted`,
    /// `fisheye`.
    pub fn name(self) -> &'static str {
        match self {
            DistortionModel::None => "none",
            DistortionModel::Standard => "pinhole",
            DistortionModel::Rational => "rational",
            DistortionModel::ThinPrism => "thin_prism",
            DistortionModel::Tilted => "tilted",
            DistortionModel::Fisheye => "fisheye",
        }
    }

    /// The names of the model's coefficients, in their order.
    pub fn coefficient_names(self) -> &'static [&'static str] {
        match self {
            DistortionModel::Fisheye => &FISHEYE_NAMES,
            m => &PINHOLE_NAMES[..m.len()],
        }
    }

    /// The model named `name`: `pinhole` (or `standard`, `plumb_bob`), `rational`
    /// (`rational_polynomial`), `thin_prism`, `tilted`, `fisheye` (`equidistant`), `none`.
    pub fn from_name(name: &str) -> Option<Self> {
        match name.to_ascii_lowercase().replace('-', "_").as_str() {
            "pinhole" | "standard" | "plumb_bob" | "opencv5" => Some(DistortionModel::Standard),
            "rational" | "rational_polynomial" | "opencv8" => Some(DistortionModel::Rational),
            "thin_prism" | "opencv12" => Some(DistortionModel::ThinPrism),
            "tilted" | "opencv14" => Some(DistortionModel::Tilted),
            "fisheye" | "equidistant" | "kannala_brandt" => Some(DistortionModel::Fisheye),
            "none" => Some(DistortionModel::None),
            _ => None,
        }
    }

    /// `true` for [`DistortionModel::None`].
    pub fn is_empty(self) -> bool {
        self == DistortionModel::None
    }

    /// The simplest pinhole model of a list of OpenCV coefficients: 0, 4 or 5 (`k1 k2 p1 p2
    /// [k3]`), 8 (… `k4 k5 k6`), 12 (… `s1 s2 s3 s4`), 14 (… `τx τy`); trailing terms that
    /// are all zero fall to the smaller model (14 with τ = 0 is thin-prism, 12 with s = 0 rational).
    pub fn for_coefficients(coefficients: &[f64]) -> Result<Self, InputError> {
        let zero_from = |i: usize| coefficients[i..].iter().all(|c| *c == 0.0);
        match coefficients.len() {
            0 => Ok(DistortionModel::None),
            4 | 5 => Ok(DistortionModel::Standard),
            8 => Ok(DistortionModel::Rational),
            12 | 14 if zero_from(8) => Ok(DistortionModel::Rational),
            12 => Ok(DistortionModel::ThinPrism),
            14 if zero_from(12) => Ok(DistortionModel::ThinPrism),
            14 => Ok(DistortionModel::Tilted),
            n => Err(InputError::new(format!(
                "{n} distortion coefficients: OpenCV has 4, 5 (k1 k2 p1 p2 [k3]), 8 (… k4 k5 k6), 12 (… s1 s2 s3 s4) or 14 (… τx τy)"
            ))
            .help("write the coefficients in OpenCV's order, as many as the model has")),
        }
    }

    /// The ROS `distortion_model` name; `None` for the thin-prism and tilted models, which ROS
    /// does not name (its `rational_polynomial` has 8 coefficients).
    pub fn ros_name(self) -> Option<&'static str> {
        match self {
            DistortionModel::Rational => Some("rational_polynomial"),
            DistortionModel::Fisheye => Some("equidistant"),
            DistortionModel::ThinPrism | DistortionModel::Tilted => None,
            _ => Some("plumb_bob"),
        }
    }

    /// The `distortion_model` written in JSON camera files and outputs: the ROS name where there
    /// is one, else [`Self::name`] (`thin_prism`, `tilted`); `none` without distortion.
    pub fn file_name(self) -> &'static str {
        match self {
            DistortionModel::None => "none",
            m => m.ros_name().unwrap_or(m.name()),
        }
    }
}

/// Largest focal length or principal-point coordinate accepted, px (no sensor is 10⁷ px wide).
pub const MAX_PIXELS: f64 = 1e7;

/// Largest distortion coefficient magnitude accepted (real lenses stay within a few hundred).
pub const MAX_DISTORTION: f64 = 1e6;

/// A calibrated pinhole camera with OpenCV distortion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraModel {
    /// Focal length along u, px.
    pub fx: f64,
    /// Focal length along v, px.
    pub fy: f64,
    /// Principal point u, px.
    pub cx: f64,
    /// Principal point v, px.
    pub cy: f64,
    /// `(k1, k2, p1, p2, k3, k4, k5, k6, s1, s2, s3, s4, τx, τy)`, or `(k1, k2, k3, k4)` for
    /// the fisheye model; entries beyond the model's are zero.
    pub distortion: Coefficients,
    /// Which coefficients are in use.
    pub model: DistortionModel,
    /// Image `(width, height)` the camera was calibrated at, px.
    pub image_size: Option<(u32, u32)>,
}

impl CameraModel {
    /// A camera without distortion.
    pub fn pinhole(fx: f64, fy: f64, cx: f64, cy: f64) -> Self {
        Self {
            fx,
            fy,
            cx,
            cy,
            distortion: [0.0; MAX_COEFFICIENTS],
            model: DistortionModel::None,
            image_size: None,
        }
    }

    /// Set the distortion coefficients (OpenCV order; 0, 4, 5, 8, 12 or 14 of them).
    pub fn with_distortion(mut self, coefficients: &[f64]) -> Result<Self, InputError> {
        self.model = DistortionModel::for_coefficients(coefficients)?;
        self.distortion = [0.0; MAX_COEFFICIENTS];
        for (d, c) in self.distortion.iter_mut().zip(coefficients) {
            *d = *c;
        }
        if self.model == DistortionModel::Standard && coefficients.len() == 4 {
            self.distortion[4] = 0.0;
        }
        Ok(self)
    }

    /// The coefficients of the model, OpenCV order.
    pub fn coefficients(&self) -> &[f64] {
        &self.distortion[..self.model.len()]
    }

    /// The camera matrix `K = [fx 0 cx; 0 fy cy; 0 0 1]`.
    pub fn camera_matrix(&self) -> Matrix3<f64> {
        Matrix3::new(self.fx, 0.0, self.cx, 0.0, self.fy, self.cy, 0.0, 0.0, 1.0)
    }

    /// A camera with the fisheye model's coefficients `(k1, k2, k3, k4)`.
    pub fn with_fisheye(mut self, k: [f64; 4]) -> Self {
        self.model = DistortionModel::Fisheye;
        self.distortion = [0.0; MAX_COEFFICIENTS];
        self.distortion[..4].copy_from_slice(&k);
        self
    }

    /// Check that every value is finite and plausible: focal lengths in (0, [`MAX_PIXELS`]],
    /// `|cx|`, `|cy|` ≤ [`MAX_PIXELS`], every distortion coefficient within
    /// ±[`MAX_DISTORTION`]. The error names the parameter (`fx`, `k1`, …).
    pub fn validate(&self) -> Result<(), InputError> {
        // Every stored pinhole coefficient enters the projection; the fisheye model uses four.
        let names: &[&str] = match self.model {
            DistortionModel::Fisheye => &FISHEYE_NAMES,
            _ => &PINHOLE_NAMES,
        };
        let pixels = [("fx", self.fx), ("fy", self.fy), ("cx", self.cx), ("cy", self.cy)];
        let coefficients = names.iter().zip(self.distortion).map(|(n, v)| (*n, v));
        if let Some((n, v)) = pixels.iter().copied().chain(coefficients).find(|(_, v)| !v.is_finite()) {
            return Err(InputError::new(format!("the camera has a non-finite parameter: {n} = {v}")).item(n));
        }
        if self.fx <= 0.0 || self.fy <= 0.0 {
            return Err(InputError::new(format!(
                "the focal lengths must be positive, got fx = {}, fy = {}",
                self.fx, self.fy
            )));
        }
        if let Some((n, v)) = pixels.iter().find(|(_, v)| v.abs() > MAX_PIXELS) {
            return Err(InputError::new(format!(
                "{n} = {v:e} px is not plausible (at most {MAX_PIXELS:e} px in magnitude)"
            ))
            .item(*n)
            .help("check the camera matrix: it is in pixels, row-major [fx 0 cx; 0 fy cy; 0 0 1]"));
        }
        let mut coefficients = names.iter().zip(self.distortion);
        if let Some((n, v)) = coefficients.find(|(_, v)| v.abs() > MAX_DISTORTION) {
            return Err(InputError::new(format!(
                "distortion coefficient {n} = {v:e} is not plausible (at most {MAX_DISTORTION:e} in magnitude)"
            ))
            .item(*n)
            .help(if self.model == DistortionModel::Fisheye {
                "check the order of the coefficients (OpenCV fisheye: k1 k2 k3 k4)"
            } else {
                "check the order of the coefficients (OpenCV: k1 k2 p1 p2 k3 k4 k5 k6 s1 s2 s3 s4 τx τy)"
            }));
        }
        Ok(())
    }

    /// Distort normalized coordinates `(x, y)` to `(x', y')`.
    pub fn distort(&self, x: f64, y: f64) -> Vector2<f64> {
        distort_model(self.model, &self.distortion, x, y).0
    }

    /// Project a point in the camera frame; `None` if it is not in front of the camera.
    pub fn project(&self, p: &Point3<f64>) -> Option<Point2<f64>> {
        if p.z <= 0.0 || p.z.is_nan() {
            return None;
        }
        let d = self.distort(p.x / p.z, p.y / p.z);
        Some(Point2::new(self.fx * d.x + self.cx, self.fy * d.y + self.cy))
    }

    /// Normalized undistorted coordinates `(x, y)` of a pixel: inverts [`Self::project`] by
    /// Newton's method on the distortion (converges to 1e-14 within the calibrated field of
    /// view; `None` where it does not converge).
    pub fn undistort(&self, uv: &Point2<f64>) -> Option<Vector2<f64>> {
        let target = Vector2::new((uv.x - self.cx) / self.fx, (uv.y - self.cy) / self.fy);
        if self.model == DistortionModel::None {
            return Some(target);
        }
        if self.model == DistortionModel::Fisheye {
            return undistort_fisheye(&self.distortion, target);
        }
        let mut x = target;
        for _ in 0..50 {
            let (d, j) = distort(&self.distortion, x.x, x.y);
            let e = d - target;
            if e.norm() < 1e-15 {
                return Some(x);
            }
            let step = j.try_inverse()? * e;
            x -= step;
            if !(x.x.is_finite() && x.y.is_finite()) {
                return None;
            }
        }
        let (d, _) = distort(&self.distortion, x.x, x.y);
        ((d - target).norm() < 1e-10).then_some(x)
    }

    /// The direction of the ray that images at pixel `uv`, camera frame: `(x, y, 1)` of
    /// [`Self::undistort`] for the pinhole models; for the fisheye model the unit vector at
    /// θ off the axis, which may look sideways or backwards (θ up to π, where [`Self::project`],
    /// limited to points in front, has no image). `None` where the inverse does not converge.
    pub fn ray(&self, uv: &Point2<f64>) -> Option<Vector3<f64>> {
        if self.model != DistortionModel::Fisheye {
            return self.undistort(uv).map(|xy| Vector3::new(xy.x, xy.y, 1.0));
        }
        let target = Vector2::new((uv.x - self.cx) / self.fx, (uv.y - self.cy) / self.fy);
        let theta_d = target.norm();
        if theta_d < 1e-15 {
            return Some(Vector3::z());
        }
        let theta = fisheye_theta(&self.distortion, theta_d)?;
        let side = target * (theta.sin() / theta_d);
        Some(Vector3::new(side.x, side.y, theta.cos()))
    }
}

/// `(x', y')` and `∂(x', y')/∂(x, y)` of the distortion `model` with coefficients `k`.
pub fn distort_model(model: DistortionModel, k: &Coefficients, x: f64, y: f64) -> (Vector2<f64>, Matrix2<f64>) {
    match model {
        DistortionModel::Fisheye => distort_fisheye(k, x, y),
        _ => distort(k, x, y),
    }
}

/// `∂(x', y')/∂k` of the distortion `model` at normalized `(x, y)`; columns in the order of
/// the model's coefficients (entries beyond them are zero). The tilt is left out where it is
/// the identity and the model has no τ columns (every model but the tilted one, with τ = 0).
pub fn model_jacobian(model: DistortionModel, k: &Coefficients, x: f64, y: f64) -> SMatrix<f64, 2, MAX_COEFFICIENTS> {
    match model {
        DistortionModel::Fisheye => fisheye_jacobian(x, y),
        DistortionModel::Tilted => distortion_jacobian(k, x, y),
        _ if k[12] == 0.0 && k[13] == 0.0 => untilted_jacobian(k, x, y),
        _ => distortion_jacobian(k, x, y),
    }
}

/// `θ = atan(r)` and `θd/r` (1 at `r = 0`).
fn fisheye_scale(k: &Coefficients, r: f64) -> (f64, f64) {
    let theta = r.atan();
    let t2 = theta * theta;
    let theta_d = theta * (1.0 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
    (theta, if r < 1e-12 { 1.0 } else { theta_d / r })
}

/// `(x', y')` and `∂(x', y')/∂(x, y)` of OpenCV's fisheye model, coefficients `k[..4]`.
pub fn distort_fisheye(k: &Coefficients, x: f64, y: f64) -> (Vector2<f64>, Matrix2<f64>) {
    let r = (x * x + y * y).sqrt();
    let (theta, s) = fisheye_scale(k, r);
    let t2 = theta * theta;
    // (ds/dr)/r: near r = 0 the series s = 1 + (k1 − 1/3)·r² + … gives 2·(k1 − 1/3).
    let ds_r = if r < 1e-6 {
        2.0 * (k[0] - 1.0 / 3.0)
    } else {
        let dtheta_d = 1.0 + t2 * (3.0 * k[0] + t2 * (5.0 * k[1] + t2 * (7.0 * k[2] + t2 * 9.0 * k[3])));
        (dtheta_d / (1.0 + r * r) - s) / (r * r)
    };
    let j = Matrix2::new(s + ds_r * x * x, ds_r * x * y, ds_r * x * y, s + ds_r * y * y);
    (Vector2::new(s * x, s * y), j)
}

/// `∂(x', y')/∂(k1, k2, k3, k4)` of the fisheye model (columns 0–3).
pub fn fisheye_jacobian(x: f64, y: f64) -> SMatrix<f64, 2, MAX_COEFFICIENTS> {
    let r = (x * x + y * y).sqrt();
    let mut j = SMatrix::<f64, 2, MAX_COEFFICIENTS>::zeros();
    if r < 1e-12 {
        return j;
    }
    let theta = r.atan();
    let t2 = theta * theta;
    let mut p = theta * t2 / r; // θ³/r, then θ⁵/r, …
    for col in 0..4 {
        j[(0, col)] = x * p;
        j[(1, col)] = y * p;
        p *= t2;
    }
    j
}

/// Normalized `(x, y)` of distorted `(x', y')` under the fisheye model: Newton on
/// `θd(θ) = |(x', y')|` for θ in [0, π/2), then `r = tan θ`. `None` where it does not converge.
fn undistort_fisheye(k: &Coefficients, target: Vector2<f64>) -> Option<Vector2<f64>> {
    let theta_d = target.norm();
    if theta_d < 1e-15 {
        return Some(target);
    }
    let theta = fisheye_theta(k, theta_d).filter(|t| *t < std::f64::consts::FRAC_PI_2)?;
    Some(target * (theta.tan() / theta_d))
}

/// The angle θ ∈ [0, π) off the optical axis with `θd(θ) = theta_d` under the fisheye model,
/// by Newton's method; `None` where it does not converge to 1e-10 or θd is not increasing.
fn fisheye_theta(k: &Coefficients, theta_d: f64) -> Option<f64> {
    let mut theta = theta_d.min(1.5);
    for _ in 0..50 {
        let t2 = theta * theta;
        let f = theta * (1.0 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3])))) - theta_d;
        let df = 1.0 + t2 * (3.0 * k[0] + t2 * (5.0 * k[1] + t2 * (7.0 * k[2] + t2 * 9.0 * k[3])));
        if df <= 0.0 {
            return None;
        }
        let step = f / df;
        theta -= step;
        if step.abs() < 1e-15 {
            break;
        }
    }
    let t2 = theta * theta;
    let residual = theta * (1.0 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3])))) - theta_d;
    ((0.0..std::f64::consts::PI).contains(&theta) && residual.abs() <= 1e-10).then_some(theta)
}

/// `(x'', y'')` and `∂(x'', y'')/∂(x, y)` of OpenCV's pinhole distortion with coefficients `k`
/// (the module documentation's formula; the tilt is skipped where `τx = τy = 0`).
pub fn distort(k: &Coefficients, x: f64, y: f64) -> (Vector2<f64>, Matrix2<f64>) {
    let (d, j) = distort_untilted(k, x, y);
    if k[12] == 0.0 && k[13] == 0.0 {
        return (d, j);
    }
    let (out, jd, _) = Tilt::new(k[12], k[13]).apply(&d);
    (out, jd * j)
}

/// `(x', y')` and `∂(x', y')/∂(x, y)`: radial, tangential and thin-prism terms, before the tilt.
fn distort_untilted(k: &Coefficients, x: f64, y: f64) -> (Vector2<f64>, Matrix2<f64>) {
    let [k1, k2, p1, p2, k3, k4, k5, k6, s1, s2, s3, s4, ..] = *k;
    let r2 = x * x + y * y;
    let r4 = r2 * r2;
    let r6 = r4 * r2;
    let num = 1.0 + k1 * r2 + k2 * r4 + k3 * r6;
    let den = 1.0 + k4 * r2 + k5 * r4 + k6 * r6;
    let radial = num / den;
    let dnum = k1 + 2.0 * k2 * r2 + 3.0 * k3 * r4; // d num / d r2
    let dden = k4 + 2.0 * k5 * r2 + 3.0 * k6 * r4;
    let dradial = (dnum * den - num * dden) / (den * den);
    let xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x) + s1 * r2 + s2 * r4;
    let yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y + s3 * r2 + s4 * r4;
    // d r2/dx = 2x, d r2/dy = 2y; the prism terms' d/d r2 are s1 + 2·s2·r2 and s3 + 2·s4·r2.
    let (dpx, dpy) = (s1 + 2.0 * s2 * r2, s3 + 2.0 * s4 * r2);
    let dxd_dx = radial + x * dradial * 2.0 * x + 2.0 * p1 * y + p2 * 6.0 * x + dpx * 2.0 * x;
    let dxd_dy = x * dradial * 2.0 * y + 2.0 * p1 * x + p2 * 2.0 * y + dpx * 2.0 * y;
    let dyd_dx = y * dradial * 2.0 * x + p1 * 2.0 * x + 2.0 * p2 * y + dpy * 2.0 * x;
    let dyd_dy = radial + y * dradial * 2.0 * y + p1 * 6.0 * y + 2.0 * p2 * x + dpy * 2.0 * y;
    (Vector2::new(xd, yd), Matrix2::new(dxd_dx, dxd_dy, dyd_dx, dyd_dy))
}

/// `∂(x'', y'')/∂k` at normalized `(x, y)`, columns in OpenCV's order `(k1, k2, p1, p2, k3, k4,
/// k5, k6, s1, s2, s3, s4, τx, τy)`.
pub fn distortion_jacobian(k: &Coefficients, x: f64, y: f64) -> SMatrix<f64, 2, MAX_COEFFICIENTS> {
    let mut j = untilted_jacobian(k, x, y);
    let (d, _) = distort_untilted(k, x, y);
    let (_, jd, jt) = Tilt::new(k[12], k[13]).apply(&d);
    j = jd * j;
    j.fixed_view_mut::<2, 2>(0, 12).copy_from(&jt);
    j
}

/// `∂(x', y')/∂k` before the tilt (columns of τx, τy zero).
fn untilted_jacobian(k: &Coefficients, x: f64, y: f64) -> SMatrix<f64, 2, MAX_COEFFICIENTS> {
    let [k1, k2, _p1, _p2, k3, k4, k5, k6, ..] = *k;
    let r2 = x * x + y * y;
    let r4 = r2 * r2;
    let r6 = r4 * r2;
    let num = 1.0 + k1 * r2 + k2 * r4 + k3 * r6;
    let den = 1.0 + k4 * r2 + k5 * r4 + k6 * r6;
    let mut j = SMatrix::<f64, 2, MAX_COEFFICIENTS>::zeros();
    // radial = num/den: d/dk1 = r2/den, …; d/dk4 = −num·r2/den², …
    let dr = [
        r2 / den,
        r4 / den,
        r6 / den,
        -num * r2 / (den * den),
        -num * r4 / (den * den),
        -num * r6 / (den * den),
    ];
    for (col, d) in [(0, dr[0]), (1, dr[1]), (4, dr[2]), (5, dr[3]), (6, dr[4]), (7, dr[5])] {
        j[(0, col)] = x * d;
        j[(1, col)] = y * d;
    }
    j[(0, 2)] = 2.0 * x * y;
    j[(1, 2)] = r2 + 2.0 * y * y;
    j[(0, 3)] = r2 + 2.0 * x * x;
    j[(1, 3)] = 2.0 * x * y;
    j[(0, 8)] = r2;
    j[(0, 9)] = r4;
    j[(1, 10)] = r2;
    j[(1, 11)] = r4;
    j
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> CameraModel {
        CameraModel::pinhole(536.07, 536.02, 342.37, 235.54)
            .with_distortion(&[-0.265, -0.0467, 0.00183, -0.000315, 0.2523])
            .unwrap()
    }

    #[test]
    fn distortion_jacobians_match_finite_differences() {
        let rational = [-0.265, -0.0467, 0.00183, -0.000315, 0.2523, 0.01, -0.02, 0.03];
        let mut k = [0.0; MAX_COEFFICIENTS];
        // The rational model, then with thin-prism terms, then tilted (τ in rad).
        for extra in [
            &[][..],
            &[0.002, -0.001, 0.0015, 0.0007],
            &[0.002, -0.001, 0.0015, 0.0007, 0.02, -0.03],
        ] {
            k[..8].copy_from_slice(&rational);
            k[8..8 + extra.len()].copy_from_slice(extra);
            check_distortion_jacobians(&k, 0.31, -0.22);
        }
    }

    /// `∂/∂(x, y)` and `∂/∂k` of [`distort`] against central differences.
    fn check_distortion_jacobians(k: &Coefficients, x: f64, y: f64) {
        let (_, j) = distort(k, x, y);
        let h = 1e-7;
        for (i, (dx, dy)) in [(h, 0.0), (0.0, h)].into_iter().enumerate() {
            let fd = (distort(k, x + dx, y + dy).0 - distort(k, x - dx, y - dy).0) / (2.0 * h);
            assert!((fd - j.column(i)).norm() < 1e-8, "column {i}: {fd} vs {}", j.column(i));
        }
        let jk = distortion_jacobian(k, x, y);
        // The model's own Jacobian (the tilt left out below the tilted model) on its columns.
        let model = DistortionModel::for_coefficients(k).unwrap();
        let jm = model_jacobian(model, k, x, y);
        assert_eq!(jm.columns(0, model.len()), jk.columns(0, model.len()), "{model:?}");
        for i in 0..MAX_COEFFICIENTS {
            let (mut a, mut b) = (*k, *k);
            a[i] += h;
            b[i] -= h;
            let fd = (distort(&a, x, y).0 - distort(&b, x, y).0) / (2.0 * h);
            assert!(
                (fd - jk.column(i)).norm() < 1e-8,
                "k[{i}] of {k:?}: {fd} vs {}",
                jk.column(i)
            );
        }
    }

    #[test]
    fn undistort_inverts_projection() {
        let mut d = camera().coefficients().to_vec();
        d.extend([0.0, 0.0, 0.0, 0.002, -0.001, 0.0015, 0.0007]);
        let prism = camera().with_distortion(&d).unwrap();
        d.extend([0.02, -0.03]);
        let tilted = camera().with_distortion(&d).unwrap();
        assert_eq!(
            (prism.model, tilted.model),
            (DistortionModel::ThinPrism, DistortionModel::Tilted)
        );
        for cam in [camera(), prism, tilted] {
            for (x, y) in [(0.0, 0.0), (0.5, -0.4), (-0.55, 0.35), (0.1, 0.02)] {
                let uv = cam.project(&Point3::new(x, y, 1.0)).unwrap();
                let back = cam.undistort(&uv).unwrap();
                assert!(
                    (back - Vector2::new(x, y)).norm() < 1e-12,
                    "{:?} {x}, {y}: {back}",
                    cam.model
                );
            }
            assert!(cam.project(&Point3::new(0.0, 0.0, -1.0)).is_none());
        }
    }

    /// The fisheye rays invert the forward model to 1e-9 px over a 1280 × 960 image with
    /// θ beyond 90° (the forward model written out for rays that look backwards).
    #[test]
    fn fisheye_rays_invert_the_projection() {
        let cam = CameraModel::pinhole(320.0, 319.6, 641.3, 478.9).with_fisheye([0.03, -0.006, 0.001, -0.0001]);
        let mut beyond = 0;
        for j in (0..=960).step_by(16) {
            for i in (0..=1280).step_by(16) {
                let uv = Point2::new(i as f64 - 0.5, j as f64 - 0.5);
                let d = cam.ray(&uv).unwrap();
                let back = if d.z > 0.0 {
                    cam.project(&Point3::from(d)).unwrap()
                } else {
                    beyond += 1;
                    let r = d.xy().norm();
                    let theta = r.atan2(d.z);
                    let t2 = theta * theta;
                    let k = &cam.distortion;
                    let theta_d = theta * (1.0 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
                    Point2::new(cam.fx * d.x / r * theta_d + cam.cx, cam.fy * d.y / r * theta_d + cam.cy)
                };
                assert!((back - uv).norm() < 1e-9, "{uv}: {back}");
                assert!((d.norm() - 1.0).abs() < 1e-12);
            }
        }
        assert!(beyond > 100, "{beyond} rays beyond 90°");
        let pin = camera();
        let d = pin.ray(&Point2::new(100.0, 50.0)).unwrap();
        assert_eq!(d.z, 1.0);
    }

    #[test]
    fn coefficient_counts() {
        assert!(
            CameraModel::pinhole(1.0, 1.0, 0.0, 0.0)
                .with_distortion(&[0.0; 3])
                .is_err()
        );
        let c = CameraModel::pinhole(1.0, 1.0, 0.0, 0.0)
            .with_distortion(&[0.1, 0.2, 0.0, 0.0])
            .unwrap();
        assert_eq!(c.coefficients().len(), 5);
        let mut z = vec![0.0; 14];
        z[5] = 0.3;
        let model = |z: &[f64]| DistortionModel::for_coefficients(z).unwrap();
        assert_eq!(model(&z), DistortionModel::Rational);
        z[9] = 0.01;
        assert_eq!(model(&z), DistortionModel::ThinPrism);
        assert_eq!(model(&z[..12]), DistortionModel::ThinPrism);
        z[12] = 0.1;
        assert_eq!(model(&z), DistortionModel::Tilted);
        assert!(DistortionModel::for_coefficients(&z[..13]).is_err());
        for m in [DistortionModel::ThinPrism, DistortionModel::Tilted] {
            assert_eq!(DistortionModel::from_name(m.name()), Some(m));
            assert_eq!((m.ros_name(), m.file_name()), (None, m.name()));
        }
    }
}
