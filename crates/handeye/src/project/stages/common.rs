//! What the stages share: an estimate with its covariance, a fit's residuals, what was left
//! out, and reading the project's files with errors naming the project field.

use nalgebra::{DMatrix, Matrix6};

use crate::error::{Error, InputError, Result};
use crate::geometry::{Se3, Transform};
use crate::io::{ReadOptions, read_transform_file};
use crate::measure::{FitOptions, PointReadOptions, PointSet, Registration, read_points};
use crate::project::file::{FileRef, Project};
use crate::uncertainty::Uncertain;

/// Warnings and left-out items, collected over the stages.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Notes {
    /// Warnings (units, outlier views, ambiguity).
    pub warnings: Vec<String>,
    /// What was left out (only with `skip_bad`).
    pub skipped: Vec<Skipped>,
}

/// An estimated transform with its covariance (left perturbation, rad and mm, parent frame), if
/// known.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate<A: crate::geometry::Frame, B: crate::geometry::Frame> {
    /// The transform.
    pub transform: Transform<A, B>,
    /// Its 6×6 covariance, or `None`.
    pub covariance: Option<Matrix6<f64>>,
}

impl<A: crate::geometry::Frame, B: crate::geometry::Frame> Estimate<A, B> {
    pub(crate) fn uncertain(&self) -> Option<Uncertain<A, B>> {
        self.covariance.map(|c| Uncertain::new(self.transform, c))
    }
}

/// The residuals of one fitted shape (a block face, the flange face, circle or cylinder).
#[derive(Debug, Clone, PartialEq)]
pub struct FitResiduals {
    /// What was fitted: `primary face`, `flange face`, `flange circle`, …
    pub name: String,
    /// `plane`, `circle` or `cylinder`.
    pub shape: &'static str,
    /// Signed orthogonal residual of every probed point, mm, in file order.
    pub residuals: Vec<f64>,
    /// `false` for a point rejected as an outlier.
    pub inliers: Vec<bool>,
}

impl FitResiduals {
    pub(crate) fn of<S>(name: &str, shape: &'static str, fit: &crate::measure::Fit<S>) -> Self {
        Self {
            name: name.to_string(),
            shape,
            residuals: fit.residuals.clone(),
            inliers: fit.inliers.clone(),
        }
    }
}

/// A configuration (or image) left out with `--skip-bad`.
#[derive(Debug, Clone, PartialEq)]
pub struct Skipped {
    /// The configuration, or `intrinsics` for an intrinsics image.
    pub configuration: String,
    /// The file at fault.
    pub file: String,
    /// Why.
    pub reason: String,
}

/// Name the project field and file in an error from reading or computing with a file.
pub(crate) fn in_field(e: Error, project: &Project, f: &FileRef, what: &str) -> Error {
    let pfile = project
        .path
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().to_string());
    match e {
        Error::Input(mut ie) => {
            if ie.file.is_none() {
                ie.file = Some(f.path.clone());
            }
            let inner = ie.item.take();
            ie.item = Some(match inner {
                Some(i) => format!("{pfile} {}: {i}", f.field),
                None => format!("{pfile} {}", f.field),
            });
            ie.message = format!("{what}: {}", ie.message);
            Error::Input(ie)
        }
        Error::Degenerate { what: w, reason } => Error::Degenerate {
            what: format!("{w} ({what}; {pfile} {}, {})", f.field, f.written),
            reason,
        },
        other => other,
    }
}

pub(crate) fn read_point_ref(project: &Project, f: &FileRef, what: &str) -> Result<PointSet> {
    let options = PointReadOptions {
        default_unit: project.units,
        format: None,
    };
    let set = read_points(&f.path, &options).map_err(|e| in_field(e.into(), project, f, what))?;
    let set = match &f.selector {
        Some(label) => set
            .with_label(label)
            .map_err(|e| in_field(e.into(), project, f, what))?,
        None => set,
    };
    if let Some(w) = set.warnings.iter().find(|w| w.contains("unit") || w.contains("mm")) {
        return Err(in_field(
            InputError::new(format!("unit mismatch: {w}"))
                .help("state the file's unit with a `# units: m` (or `mm`) line")
                .into(),
            project,
            f,
            what,
        ));
    }
    Ok(set)
}

pub(crate) fn read_transform_ref(project: &Project, f: &FileRef, parent: &str, child: &str, what: &str) -> Result<Se3> {
    let file =
        read_transform_file(&f.path, &ReadOptions::default()).map_err(|e| in_field(e.into(), project, f, what))?;
    if let Some(w) = file.warnings.iter().find(|w| w.contains("implausib")) {
        return Err(in_field(
            InputError::new(format!("unit mismatch: {w}")).into(),
            project,
            f,
            what,
        ));
    }
    let r = file
        .select(parent, child, f.selector.as_deref())
        .map_err(|e| in_field(e.into(), project, f, what))?;
    Ok(r.se3)
}

/// The unit check of a registration of the file `f` ([`crate::measure::check_scale`]): a
/// mismatch is an error naming the project field, a doubtful scale a warning in `notes`.
pub(crate) fn check_scale<A: crate::geometry::Frame, B: crate::geometry::Frame>(
    r: &Registration<A, B>,
    project: &Project,
    f: &FileRef,
    what: &str,
    notes: &mut Notes,
) -> Result<()> {
    match crate::measure::check_scale(r.scale) {
        Ok(None) => Ok(()),
        Ok(Some(w)) => {
            notes.warnings.push(format!("{what} ({}): {w}", f.display()));
            Ok(())
        }
        Err(e) => Err(in_field(e.into(), project, f, what)),
    }
}

/// The fits' options: the probe's σ (mm, `None`: estimated) and its tip radius (mm).
pub(crate) fn fit_options(sigma: Option<f64>, tip_radius: f64) -> FitOptions {
    FitOptions {
        sigma,
        tip_radius,
        ..FitOptions::default()
    }
}

/// A 6×6 matrix as a dynamic one.
pub(crate) fn dm(m: &Matrix6<f64>) -> DMatrix<f64> {
    DMatrix::from_column_slice(6, 6, m.as_slice())
}
