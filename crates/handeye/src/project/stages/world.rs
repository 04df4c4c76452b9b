//! Stage 1, **world**: `tracker_from_world` from the block's three probed faces, or given.

use crate::error::Result;
use crate::geometry::{Tracker, Transform, World};
use crate::measure::{BlockOptions, FaceAngles, block_frame};
use crate::project::file::{FileRef, Project, WorldSource};

use super::common::{Estimate, FitResiduals, fit_options, in_field, read_point_ref, read_transform_ref};

/// The world stage.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldResult {
    /// `tracker_from_world`.
    pub tracker_from_world: Estimate<Tracker, World>,
    /// `probed` or `given`.
    pub source: String,
    /// RMS and largest residual of the face fits (mm), when probed.
    pub residuals: Option<(f64, f64)>,
    /// Angles between the faces, when probed.
    pub face_angles: Option<FaceAngles>,
    /// The three face fits' residuals, when probed.
    pub fits: Vec<FitResiduals>,
}

/// The world frame of `project`: read from its transform file, or fitted to the block's faces
/// (primary: z, secondary: x, tertiary: the origin).
pub fn world(project: &Project) -> Result<WorldResult> {
    match &project.world {
        WorldSource::Given(f) => Ok(WorldResult {
            tracker_from_world: Estimate {
                transform: Transform::from_se3(read_transform_ref(
                    project,
                    f,
                    "tracker",
                    "world",
                    "tracker_from_world",
                )?),
                covariance: None,
            },
            source: "given".into(),
            residuals: None,
            face_angles: None,
            fits: Vec::new(),
        }),
        WorldSource::Probed {
            primary,
            secondary,
            tertiary,
        } => probed(project, [primary, secondary, tertiary]),
    }
}

fn probed(project: &Project, [primary, secondary, tertiary]: [&FileRef; 3]) -> Result<WorldResult> {
    let faces = [
        read_point_ref(project, primary, "the block's primary face")?,
        read_point_ref(project, secondary, "the block's secondary face")?,
        read_point_ref(project, tertiary, "the block's tertiary face")?,
    ];
    let frame = block_frame(
        &faces[0].positions(),
        &faces[1].positions(),
        &faces[2].positions(),
        &BlockOptions {
            fit: fit_options(project.probe_sigma, project.probe_tip_radius),
            ..BlockOptions::default()
        },
    )
    .map_err(|e| in_field(e, project, primary, "the world frame from the block's faces"))?;
    Ok(WorldResult {
        tracker_from_world: Estimate {
            transform: frame.tracker_from_world,
            covariance: frame.covariance,
        },
        source: "probed".into(),
        residuals: Some((frame.rms, frame.max_residual)),
        face_angles: Some(frame.angles),
        fits: frame
            .faces
            .iter()
            .zip(["primary face", "secondary face", "tertiary face"])
            .map(|(f, n)| FitResiduals::of(n, "plane", f))
            .collect(),
    })
}
