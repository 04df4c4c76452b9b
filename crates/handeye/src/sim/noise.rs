//! Noise models of the simulated cell and a seeded Gaussian source.
//!
//! Every random number of a simulation comes from one [`Gaussian`] (ChaCha8, seeded), drawn in a
//! fixed order, so that a seed gives the same files on every machine.

use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A seeded source of uniform and normal numbers (Box–Muller on ChaCha8).
#[derive(Debug, Clone)]
pub struct Gaussian {
    rng: ChaCha8Rng,
}

impl Gaussian {
    /// A source for `seed`.
    pub fn new(seed: u64) -> Self {
        Self {
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    /// An independent source derived from this one's seed and a stream number (used per image,
    /// so that rendering order does not change the noise).
    pub fn stream(seed: u64, stream: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream);
        Self { rng }
    }

    /// A standard normal number.
    pub fn normal(&mut self) -> f64 {
        let (u1, u2): (f64, f64) = (self.rng.random::<f64>().max(1e-300), self.rng.random());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    /// A uniform number in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.rng.random::<f64>()
    }

    /// Isotropic normal noise with `sigma` per coordinate.
    pub fn vec3(&mut self, sigma: f64) -> Vector3<f64> {
        Vector3::new(self.normal(), self.normal(), self.normal()) * sigma
    }
}

/// The measurement errors of the simulated cell. Lengths in mm, angles in degrees; every σ is a
/// standard deviation per coordinate unless its name says otherwise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseModel {
    /// The hand-held probe's tip error, per coordinate (paper: "precision up to 0.05 mm").
    pub probe_sigma_mm: f64,
    /// The tracker's volumetric error as a 3-D RMS (Creaform C-Track class: about 0.065 mm):
    /// added to every probed point and every marker, `σ = rms/√3` per coordinate.
    pub tracker_volumetric_rms_mm: f64,
    /// A retro-reflective marker's centre, per coordinate.
    pub marker_sigma_mm: f64,
    /// How far the board really is from the given (nominal) world_from_board, in its plane.
    pub board_placement_sigma_mm: f64,
    /// The board's rotation about its normal away from the nominal one.
    pub board_placement_sigma_deg: f64,
    /// Joint encoder noise of the robot.
    pub joint_sigma_deg: f64,
    /// Errors of the real robot's DH lengths (a, d) against the nominal model.
    pub dh_length_sigma_mm: f64,
    /// Errors of the real robot's DH angles (α, joint offsets) against the nominal model.
    pub dh_angle_sigma_deg: f64,
    /// Image formation: blur, vignetting and sensor noise.
    pub image: ImageNoise,
}

impl NoiseModel {
    /// The σ per coordinate of a probed point: probe and tracker errors together.
    pub fn probed_point_sigma_mm(&self) -> f64 {
        (self.probe_sigma_mm.powi(2) + self.tracker_volumetric_rms_mm.powi(2) / 3.0).sqrt()
    }

    /// The σ per coordinate of a measured marker centre.
    pub fn marker_point_sigma_mm(&self) -> f64 {
        (self.marker_sigma_mm.powi(2) + self.tracker_volumetric_rms_mm.powi(2) / 3.0).sqrt()
    }
}

impl Default for NoiseModel {
    /// The `paper` preset's errors.
    fn default() -> Self {
        Self {
            probe_sigma_mm: 0.05,
            tracker_volumetric_rms_mm: 0.065,
            marker_sigma_mm: 0.02,
            board_placement_sigma_mm: 0.03,
            board_placement_sigma_deg: 0.005,
            joint_sigma_deg: 0.002,
            dh_length_sigma_mm: 0.2,
            dh_angle_sigma_deg: 0.02,
            image: ImageNoise::default(),
        }
    }
}

/// How an image is formed from the scene's radiance (grey levels 0–255 before noise).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImageNoise {
    /// Samples per pixel side where a pixel straddles an edge (anti-aliasing by supersampling).
    pub supersampling: u32,
    /// Blur of the optics and sensor in focus (Gaussian σ, px).
    pub base_blur_px: f64,
    /// Lens focal length (mm) for the defocus blur (thin lens).
    pub focal_length_mm: f64,
    /// Aperture f-number.
    pub f_number: f64,
    /// Pixel pitch (mm).
    pub pixel_pitch_mm: f64,
    /// Distance the lens is focused at (mm).
    pub focus_distance_mm: f64,
    /// Brightness lost at the image corners: `1 − vignetting·ρ²`, ρ = 1 at the corners.
    pub vignetting: f64,
    /// Read noise, grey levels (σ).
    pub read_noise_dn: f64,
    /// Photo-electrons per grey level: shot noise has variance `level / electrons_per_dn`.
    pub electrons_per_dn: f64,
}

impl Default for ImageNoise {
    /// An 8 mm f/4 lens on a 5.7 µm-pixel sensor focused at 780 mm (the paper's camera and
    /// distance), 1.0 px blur in focus (lens, pixel aperture, demosaicing), 25 % vignetting, read
    /// noise 0.7 grey levels, 125 e⁻ per grey level (a 32 ke⁻ full well at 8 bits: shot noise
    /// σ ≈ 1.3 grey levels at level 200).
    fn default() -> Self {
        Self {
            supersampling: 8,
            base_blur_px: 1.0,
            focal_length_mm: 8.0,
            f_number: 4.0,
            pixel_pitch_mm: 0.0057,
            focus_distance_mm: 780.0,
            vignetting: 0.25,
            read_noise_dn: 0.7,
            electrons_per_dn: 125.0,
        }
    }
}

impl ImageNoise {
    /// Gaussian σ (px) of the blur for a surface at `depth_mm`: the in-focus blur combined with
    /// the thin-lens circle of confusion `c = A·f·|Z − Z_f| / (Z·(Z_f − f))` (A = f/N), whose
    /// disc has σ = c/4 per axis.
    pub fn blur_sigma_px(&self, depth_mm: f64) -> f64 {
        let f = self.focal_length_mm;
        let aperture = f / self.f_number;
        let zf = self.focus_distance_mm;
        let coc_mm = aperture * f * (depth_mm - zf).abs() / (depth_mm * (zf - f)).max(1e-9);
        let coc_px = coc_mm / self.pixel_pitch_mm;
        (self.base_blur_px.powi(2) + (coc_px / 4.0).powi(2)).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_same_seed_gives_the_same_numbers_and_normals_have_unit_variance() {
        let (mut a, mut b) = (Gaussian::new(7), Gaussian::new(7));
        let xs: Vec<f64> = (0..20_000).map(|_| a.normal()).collect();
        let ys: Vec<f64> = (0..20_000).map(|_| b.normal()).collect();
        assert_eq!(xs, ys);
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
        assert!(
            mean.abs() < 0.03 && (var - 1.0).abs() < 0.03,
            "mean {mean}, variance {var}"
        );
        let mut s = Gaussian::stream(7, 1);
        assert_ne!(s.normal(), Gaussian::new(7).normal());
    }

    #[test]
    fn blur_is_smallest_in_focus() {
        let n = ImageNoise::default();
        assert!((n.blur_sigma_px(780.0) - 1.0).abs() < 1e-12);
        assert!(n.blur_sigma_px(600.0) > n.blur_sigma_px(700.0));
        assert!(n.blur_sigma_px(1000.0) > 1.0 && n.blur_sigma_px(1000.0) < 1.3);
        let m = NoiseModel::default();
        assert!((m.probed_point_sigma_mm() - (0.05f64.powi(2) + 0.065f64.powi(2) / 3.0).sqrt()).abs() < 1e-15);
    }
}
