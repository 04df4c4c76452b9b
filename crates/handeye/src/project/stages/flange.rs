//! Stage 3, **flange**: the flange frame from its probe points in the reference configuration,
//! and the flange markers in that frame (`flange_from_tracker · markers`); or the markers in the
//! flange frame, given; or nothing (every configuration gives `tracker_from_flange`).

use nalgebra::Matrix6;

use crate::error::{InputError, Result};
use crate::geometry::{Flange, Tracker};
use crate::measure::{FlangeOptions, ProbedPoint, flange_frame};
use crate::project::file::{FileRef, FlangeSource, Project};

use super::common::{Estimate, FitResiduals, fit_options, in_field, read_point_ref};

/// The flange stage.
#[derive(Debug, Clone, PartialEq)]
pub struct FlangeResult {
    /// `probed`, `markers_in_flange` or `none`.
    pub source: String,
    /// `tracker_from_flange` of the reference configuration (probed).
    pub reference: Option<Estimate<Tracker, Flange>>,
    /// RMS and largest residual of the flange fits (mm).
    pub residuals: Option<(f64, f64)>,
    /// The markers in the flange frame.
    pub markers_in_flange: Vec<ProbedPoint>,
    /// Covariance of the flange frame's error in the flange frame (shared by all
    /// configurations).
    pub frame_covariance: Option<Matrix6<f64>>,
    /// The face, circle and cylinder fits' residuals, when probed.
    pub fits: Vec<FitResiduals>,
}

/// The flange of `project` (see the module documentation).
pub fn flange(project: &Project) -> Result<FlangeResult> {
    match &project.flange {
        FlangeSource::None => Ok(FlangeResult {
            source: "none".into(),
            reference: None,
            residuals: None,
            markers_in_flange: Vec::new(),
            frame_covariance: None,
            fits: Vec::new(),
        }),
        FlangeSource::MarkersInFlange(f) => {
            let m = read_point_ref(project, f, "the markers in the flange frame")?;
            Ok(FlangeResult {
                source: "markers_in_flange".into(),
                reference: None,
                residuals: None,
                markers_in_flange: m.points,
                frame_covariance: None,
                fits: Vec::new(),
            })
        }
        FlangeSource::Probed {
            face,
            cylinder,
            x_ref,
            markers,
        } => probed(project, [face, cylinder, x_ref], markers),
    }
}

fn probed(project: &Project, [face, cylinder, x_ref]: [&FileRef; 3], markers: &FileRef) -> Result<FlangeResult> {
    let fp = read_point_ref(project, face, "the flange face")?;
    let cp = read_point_ref(project, cylinder, "the flange cylinder")?;
    let xp = read_point_ref(project, x_ref, "the flange x-reference")?;
    let frame = flange_frame(
        &fp.positions(),
        &cp.positions(),
        &xp.positions(),
        &FlangeOptions {
            fit: fit_options(project.probe_sigma, project.probe_tip_radius),
            ..FlangeOptions::default()
        },
    )
    .map_err(|e| in_field(e, project, face, "the flange frame"))?;
    let what = "the flange markers of the reference configuration";
    let m = read_point_ref(project, markers, what)?;
    if !m.has_ids() {
        return Err(in_field(
            InputError::new("the markers have no ids")
                .help("name every marker (header `id,x,y,z`) so that each configuration's markers match by id")
                .into(),
            project,
            markers,
            what,
        ));
    }
    let flange_from_tracker = frame.tracker_from_flange.inverse();
    let in_flange: Vec<ProbedPoint> = m
        .points
        .iter()
        .map(|p| ProbedPoint {
            position: flange_from_tracker.se3().transform_point(&p.position),
            ..p.clone()
        })
        .collect();
    // The frame's error in the flange frame: ε = Ad_{T_ref⁻¹}·δ.
    let frame_covariance = frame.covariance.map(|c| {
        let ad = flange_from_tracker.se3().adjoint();
        ad * c * ad.transpose()
    });
    let mut fits = vec![
        FitResiduals::of("flange face", "plane", &frame.face),
        FitResiduals::of("flange circle", "circle", &frame.circle),
    ];
    if let Ok(c) = &frame.cylinder {
        fits.push(FitResiduals::of("flange cylinder", "cylinder", c));
    }
    Ok(FlangeResult {
        source: "probed".into(),
        reference: Some(Estimate {
            transform: frame.tracker_from_flange,
            covariance: frame.covariance,
        }),
        residuals: Some((frame.rms, frame.max_residual)),
        markers_in_flange: in_flange,
        frame_covariance,
        fits,
    })
}
