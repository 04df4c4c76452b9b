//! Two streams with their own clocks: a robot stream (100–500 Hz) and a camera stream (5–30 Hz,
//! dropped frames allowed), each stamped on its own clock ([`PoseStream`]). The workflow
//! [`calibrate_streams`]:
//!
//! 1. **Coarse offset** ([`coarse_offset`]): the camera's angular speed between consecutive
//!    frames against the robot's at the same instants shifted by `δ` (angular speeds are the
//!    same in both frames, whatever X), Pearson correlation on a 1 ms grid over
//!    `±max_offset_s`, refined by a parabola through the peak. Refused when the camera hardly
//!    turns or turns at a constant speed (the speeds' spread below [`MIN_SPEED_SPREAD`]) or the
//!    peak correlation is below [`MIN_CORRELATION`].
//! 2. **Pairs** at the coarse offset: each camera frame with the robot pose at its time plus `δ`
//!    by interpolation on SE(3) ([`PoseStream::at`]); frames outside the robot stream or inside
//!    its gaps are left out (counted in a warning). Then the AX=XB workflow
//!    ([`calibrate_axxb`]: checks, outlier rejection, nonlinear).
//! 3. **Joint refinement** of `(X, Y, δ)` on the inliers, the station residuals of
//!    [`crate::motion::nonlinear`] with `Â_j = Â(τ_j + δ)`, weighted by the noise model step 2
//!    estimated; the covariance of `(X, δ)` is `(JᵀΣ⁻¹J)⁻¹` (Jacobian by central differences).
//!    An offset known to worse than [`MAX_OFFSET_STD_S`] is refused as not determined.
//! 4. The workflow again on the pairs at the refined offset: the result, with the covariance of
//!    X from step 3 and `clock_offset_s` = what to add to the camera's times to put them on the
//!    robot's clock.
//!
//! With [`StreamOptions::known_offset_s`] steps 1 and 3 are skipped.

use std::collections::HashMap;

use nalgebra::{DVector, Matrix6, Vector6};

use crate::error::{Error, InputError};
use crate::geometry::{Se3, so3};
use crate::io::LengthUnit;
use crate::motion::calibrate::{CalibrateOptions, MotionCalibration, Selection, calibrate_axxb};
use crate::motion::method::AxxbMethod;
use crate::motion::nonlinear::{combine, shapes, whitening_of};
use crate::motion::pairs::{PosePair, PoseSet, Setup};
use crate::motion::solution::ValueStd;
use crate::motion::streams::{GAP_FACTOR, PoseStream};
use crate::solve::{self, Options, Problem, ResidualScale};

/// The smallest spread (standard deviation) of the camera's angular speed, rad/s, that can
/// determine the offset.
pub const MIN_SPEED_SPREAD: f64 = 0.01;

/// The smallest peak correlation of the angular speeds accepted.
pub const MIN_CORRELATION: f64 = 0.5;

/// The largest standard deviation of the refined offset accepted, s.
pub const MAX_OFFSET_STD_S: f64 = 0.01;

/// Options of [`calibrate_streams`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StreamOptions {
    /// The largest clock offset searched, s (default 0.5).
    pub max_offset_s: f64,
    /// The offset when it is known (camera time + offset = robot time), s: no estimate.
    pub known_offset_s: Option<f64>,
}

/// The largest `max_offset_s` accepted, s: the coarse search correlates at every millisecond
/// within it, so its cost grows with it.
pub const MAX_SEARCHED_OFFSET_S: f64 = 5.0;

impl StreamOptions {
    /// Refuse a search range that is not in (0, [`MAX_SEARCHED_OFFSET_S`]] s and a known offset
    /// that is not finite, naming the field.
    pub fn validate(&self) -> Result<(), InputError> {
        let max = self.max_offset_s;
        if !(max.is_finite() && max > 0.0 && max <= MAX_SEARCHED_OFFSET_S) {
            return Err(InputError::new(format!(
                "StreamOptions::max_offset_s {max} s is not in (0, {MAX_SEARCHED_OFFSET_S}] s"
            ))
            .help("give the largest plausible clock offset between the streams, e.g. 0.5 s"));
        }
        if let Some(d) = self.known_offset_s
            && !d.is_finite()
        {
            return Err(InputError::new(format!(
                "StreamOptions::known_offset_s {d} is not finite"
            )));
        }
        Ok(())
    }
}

impl Default for StreamOptions {
    fn default() -> Self {
        Self {
            max_offset_s: 0.5,
            known_offset_s: None,
        }
    }
}

/// The two streams of [`calibrate_streams`].
#[derive(Debug, Clone, Copy)]
pub struct Streams<'a> {
    /// `base_from_flange` on the robot's clock.
    pub robot: &'a PoseStream,
    /// `camera_from_target` on the camera's clock.
    pub camera: &'a PoseStream,
    /// Eye-in-hand or eye-to-hand.
    pub setup: Setup,
    /// The unit results are reported in.
    pub unit: LengthUnit,
}

impl Streams<'_> {
    fn max_interval(&self) -> f64 {
        GAP_FACTOR * self.robot.median_interval()
    }

    /// The robot side `Â` at robot time `t`.
    fn robot_side(&self, t: f64) -> Option<Se3> {
        let a = self.robot.at(t, self.max_interval())?;
        Some(match self.setup {
            Setup::EyeInHand => a,
            Setup::EyeToHand => a.inverse(),
        })
    }

    /// The camera frames whose robot pose can be interpolated at every offset of `offsets`.
    fn usable_frames(&self, offsets: &[f64]) -> Vec<usize> {
        (0..self.camera.t.len())
            .filter(|&j| {
                offsets
                    .iter()
                    .all(|d| self.robot.at(self.camera.t[j] + d, self.max_interval()).is_some())
            })
            .collect()
    }

    /// The pose pairs of `frames` at offset `delta`, keyed `frame<index>` (the camera sample's
    /// index in its stream).
    fn pairs(&self, frames: &[usize], delta: f64) -> Result<PoseSet, Error> {
        let pairs = frames
            .iter()
            .filter_map(|&j| {
                let robot = self.robot.at(self.camera.t[j] + delta, self.max_interval())?;
                Some(PosePair::new(format!("frame{j}"), robot, self.camera.poses[j]))
            })
            .collect();
        Ok(PoseSet::new(self.setup, self.unit, pairs)?)
    }
}

/// Angular speed `(mid time, rad/s)` between consecutive samples.
fn angular_speeds(s: &PoseStream) -> Vec<(f64, f64)> {
    s.t.windows(2)
        .zip(s.poses.windows(2))
        .map(|(t, p)| {
            let angle = so3::angle_between(&p[0].rotation, &p[1].rotation);
            (0.5 * (t[0] + t[1]), angle / (t[1] - t[0]))
        })
        .collect()
}

/// Linear interpolation of `(time, value)` samples at `t` (`None` outside).
fn interpolate(samples: &[(f64, f64)], t: f64) -> Option<f64> {
    let k = samples.partition_point(|s| s.0 <= t);
    if k == 0 || k >= samples.len() {
        return None;
    }
    let (a, b) = (samples[k - 1], samples[k]);
    Some(a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0))
}

fn pearson(pairs: &[(f64, f64)]) -> f64 {
    let n = pairs.len() as f64;
    let (ma, mb) = pairs.iter().fold((0.0, 0.0), |(a, b), p| (a + p.0 / n, b + p.1 / n));
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (a, b) in pairs {
        sab += (a - ma) * (b - mb);
        saa += (a - ma).powi(2);
        sbb += (b - mb).powi(2);
    }
    sab / (saa * sbb).sqrt().max(1e-300)
}

fn undetermined(why: String) -> Error {
    Error::degenerate(
        "clock_offset_s",
        format!(
            "{why}: the clock offset between the streams is not determined; record while the robot speeds up and \
             slows down its turning (not at rest, not at a constant speed), or give the offset (StreamOptions::known_offset_s)"
        ),
    )
}

/// Step 1 of the module documentation: the offset (s) maximizing the correlation of the
/// angular speeds, with that correlation.
pub fn coarse_offset(robot: &PoseStream, camera: &PoseStream, max_offset_s: f64) -> Result<(f64, f64), Error> {
    let wr = angular_speeds(robot);
    // Camera intervals longer than 3 median intervals (several dropped frames) average the
    // speed over too long a time: left out.
    let limit = 3.0 * camera.median_interval();
    let wc: Vec<(f64, f64)> = angular_speeds(camera)
        .into_iter()
        .zip(camera.t.windows(2))
        .filter(|(_, t)| t[1] - t[0] <= limit)
        .map(|(w, _)| w)
        .collect();
    let mean = wc.iter().map(|w| w.1).sum::<f64>() / wc.len().max(1) as f64;
    let spread = (wc.iter().map(|w| (w.1 - mean).powi(2)).sum::<f64>() / wc.len().max(1) as f64).sqrt();
    if wc.len() < 10 || spread.is_nan() || spread < MIN_SPEED_SPREAD {
        return Err(undetermined(format!(
            "the camera's angular speed varies by {:.3}°/s (1σ over {} frame intervals), less than {:.2}°/s",
            spread.to_degrees(),
            wc.len(),
            MIN_SPEED_SPREAD.to_degrees()
        )));
    }
    let steps = (max_offset_s / 1e-3).round() as i64;
    let score = |d: f64| {
        let pairs: Vec<(f64, f64)> = wc
            .iter()
            .filter_map(|&(t, w)| interpolate(&wr, t + d).map(|r| (w, r)))
            .collect();
        if pairs.len() < wc.len() / 2 {
            f64::NEG_INFINITY
        } else {
            pearson(&pairs)
        }
    };
    let scores: Vec<f64> = (-steps..=steps).map(|k| score(k as f64 * 1e-3)).collect();
    let best = (0..scores.len())
        .max_by(|&a, &b| scores[a].total_cmp(&scores[b]))
        .unwrap_or(0);
    if scores[best].is_nan() || scores[best] < MIN_CORRELATION {
        return Err(undetermined(format!(
            "the angular speeds of the streams correlate by at most {:.2} within ±{max_offset_s} s (at least {MIN_CORRELATION} needed)",
            scores[best]
        )));
    }
    let mut delta = (best as i64 - steps) as f64 * 1e-3;
    if best > 0 && best + 1 < scores.len() {
        let (a, b, c) = (scores[best - 1], scores[best], scores[best + 1]);
        let curvature = a - 2.0 * b + c;
        if curvature < 0.0 {
            delta += 1e-3 * 0.5 * (a - c) / curvature;
        }
    }
    Ok((delta, scores[best]))
}

/// The stream residuals over `(X, Y, δ)` (step 3 of the module documentation).
struct StreamStations<'a> {
    streams: Streams<'a>,
    frames: Vec<usize>,
    whitening: Vec<Matrix6<f64>>,
}

impl Problem for StreamStations<'_> {
    type Params = (Se3, Se3, f64);

    fn num_params(&self) -> usize {
        13
    }
    fn num_residuals(&self) -> usize {
        6 * self.frames.len()
    }
    fn residual_blocks(&self) -> Vec<usize> {
        vec![6; self.frames.len()]
    }
    fn residuals(&self, (x, y, d): &(Se3, Se3, f64), r: &mut DVector<f64>) {
        let x_inv = x.inverse();
        for (i, (&j, w)) in self.frames.iter().zip(&self.whitening).enumerate() {
            let e = match self.streams.robot_side(self.streams.camera.t[j] + d) {
                Some(a) => {
                    let delta = self.streams.camera.poses[j] * (x_inv * a.inverse() * *y).inverse();
                    let phi = so3::log(&delta.rotation);
                    w * Vector6::new(
                        phi.x,
                        phi.y,
                        phi.z,
                        delta.translation.x,
                        delta.translation.y,
                        delta.translation.z,
                    )
                }
                None => Vector6::repeat(f64::NAN),
            };
            r.fixed_rows_mut::<6>(6 * i).copy_from(&e);
        }
    }
    fn retract(&self, (x, y, d): &(Se3, Se3, f64), delta: &DVector<f64>) -> (Se3, Se3, f64) {
        let dx = Vector6::from_fn(|i, _| delta[i]);
        let dy = Vector6::from_fn(|i, _| delta[6 + i]);
        (Se3::exp(&dx) * *x, Se3::exp(&dy) * *y, d + delta[12])
    }
    fn parameter_name(&self, index: usize) -> String {
        match index {
            12 => "clock offset".to_string(),
            i if i < 6 => format!("X[{i}]"),
            i => format!("Y[{}]", i - 6),
        }
    }
}

/// Step 3: `(δ, σ_δ, covariance of X)` from the workflow's result `cal` at offset `d0`.
fn refine_offset(streams: Streams<'_>, cal: &MotionCalibration, d0: f64) -> Result<(ValueStd, Matrix6<f64>), Error> {
    let noise = cal
        .solution
        .noise
        .ok_or_else(|| Error::degenerate("clock_offset_s", "no noise estimate"))?;
    // The streams' set has no board-pose covariances: the first four components.
    let theta = &noise.variances()[..4];
    let index: HashMap<&str, usize> = cal
        .inliers
        .pairs
        .iter()
        .enumerate()
        .map(|(k, p)| (p.id.as_str(), k))
        .collect();
    // Frames that stay inside the robot stream for offsets within 50 ms of the start.
    let safe = streams.usable_frames(&[d0 - 0.05, d0 + 0.05]);
    let frames: Vec<usize> = safe
        .into_iter()
        .filter(|j| index.contains_key(format!("frame{j}").as_str()))
        .collect();
    let subset: Vec<usize> = frames.iter().map(|j| index[format!("frame{j}").as_str()]).collect();
    let set = cal.inliers.subset(&subset);
    let whitening = shapes(&set, &cal.solution.x, false)
        .iter()
        .map(|g| whitening_of(&combine(g, theta)))
        .collect::<Option<Vec<_>>>()
        .ok_or_else(|| Error::degenerate("clock_offset_s", "the station noise model is not positive definite"))?;
    let problem = StreamStations {
        streams,
        frames,
        whitening,
    };
    let start = (cal.solution.x, cal.solution.consistency.y, d0);
    let s = solve::minimize(&problem, start, &Options::default())?;
    let cov = s
        .covariance(ResidualScale::Known(1.0))
        .map_err(|_| undetermined("the joint normal matrix of X, Y and the offset is singular".into()))?
        .matrix;
    let std = cov[(12, 12)].max(0.0).sqrt();
    let d = s.params.2;
    if !(d.is_finite() && std <= MAX_OFFSET_STD_S) {
        return Err(undetermined(format!(
            "the joint refinement gives {:.1} ± {:.1} ms",
            1e3 * d,
            1e3 * std
        )));
    }
    Ok((ValueStd { value: d, std }, Matrix6::from_fn(|i, j| cov[(i, j)])))
}

/// Refuse camera times more than `max` outside the robot stream's span (no offset within the
/// search can put them on it).
fn check_spans(streams: &Streams<'_>, max: f64) -> Result<(), Error> {
    let (r, c) = (&streams.robot.t, &streams.camera.t);
    let (r0, r1) = (r[0], r[r.len() - 1]);
    if let Some(j) = c.iter().position(|&t| t + max < r0 || t - max > r1) {
        return Err(InputError::new(format!(
            "camera frame {j} at {:.3} s is outside the robot stream ({r0:.3} s to {r1:.3} s) by more than the largest \
             clock offset searched ({max} s)",
            c[j]
        ))
        .item(format!("camera sample {}", j + 1))
        .help("give streams that cover the same time, or trim the camera stream to the robot's")
        .into());
    }
    Ok(())
}

/// The two-stream workflow (see the module documentation).
pub fn calibrate_streams(
    streams: Streams<'_>,
    selection: Selection<AxxbMethod>,
    options: &CalibrateOptions,
    stream_options: &StreamOptions,
) -> Result<MotionCalibration, Error> {
    if options.estimate_scale || matches!(selection, Selection::Reprojection) {
        return Err(InputError::new(
            "two streams are calibrated with metric camera poses and without the reprojection method",
        )
        .help("leave out CalibrateOptions::estimate_scale and the reprojection method")
        .into());
    }
    stream_options.validate()?;
    let max = stream_options.max_offset_s;
    check_spans(&streams, max)?;
    let all = streams.usable_frames(&[-max, max]);
    let left_out = streams.camera.t.len() - all.len();
    let (offset, covariance) = match stream_options.known_offset_s {
        Some(d) => (ValueStd { value: d, std: 0.0 }, None),
        None => {
            let (d0, _) = coarse_offset(streams.robot, streams.camera, max)?;
            let first = calibrate_axxb(
                &streams.pairs(&all, d0)?,
                Selection::One(AxxbMethod::Nonlinear),
                options,
                None,
            )?;
            let (d, c) = refine_offset(streams, &first, d0)?;
            (d, Some(c))
        }
    };
    let mut cal = calibrate_axxb(&streams.pairs(&all, offset.value)?, selection, options, None)?;
    if let Some(c) = covariance
        && cal.result_method == AxxbMethod::Nonlinear.name()
    {
        cal.solution.covariance = Some(c);
    }
    if left_out > 0 {
        cal.report.warnings.push(format!(
            "{left_out} of {} camera frames left out: within {max} s of the robot stream's ends or in its gaps \
             (intervals over {GAP_FACTOR} × the median)",
            streams.camera.t.len()
        ));
    }
    cal.clock_offset_s = Some(offset);
    Ok(cal)
}
