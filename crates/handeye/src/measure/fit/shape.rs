//! What every fitted shape provides ([`Shape`]), where the point noise's σ comes from
//! ([`Sigma`]) and the covariance of fitted parameters ([`ParameterCovariance`]): the part of
//! the fits that the outlier rejection ([`crate::measure::reject`]) needs, so that it depends on
//! this file and not on the fitting workflow.

use nalgebra::{DMatrix, Matrix3, Point3, SymmetricEigen, Vector3};

use crate::error::{InputError, Result};

/// Where the standard deviation of the point noise comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sigma {
    /// Estimated from the residuals, `σ̂² = Σr²/(m − n)`.
    Estimated,
    /// Known (mm): the probe's point repeatability, e.g. 0.05 mm.
    Given(f64),
}

impl Sigma {
    /// `Given(σ)` for `Some(σ)`, `Estimated` for `None`.
    pub fn from_option(sigma: Option<f64>) -> Sigma {
        sigma.map_or(Sigma::Estimated, Sigma::Given)
    }

    /// The given value, if any.
    pub fn given(self) -> Option<f64> {
        match self {
            Sigma::Given(s) => Some(s),
            Sigma::Estimated => None,
        }
    }

    /// Refuse a given σ that is not finite and positive.
    pub fn validate(self) -> Result<()> {
        match self {
            Sigma::Given(s) if !(s.is_finite() && s > 0.0) => Err(InputError::new(format!(
                "the point standard deviation must be finite and positive, got {s}"
            ))
            .item("sigma")
            .into()),
            _ => Ok(()),
        }
    }
}

/// Covariance of fitted parameters, in ambient coordinates (see each shape for its parameters).
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterCovariance {
    /// Parameter names, in the order of the matrix rows (`normal_x`, …, `radius`).
    pub parameters: Vec<&'static str>,
    /// The covariance (mm² for lengths, unitless for unit-vector components).
    pub matrix: DMatrix<f64>,
    /// The residual standard deviation used (mm).
    pub sigma: f64,
    /// `true` if `sigma` was given, `false` if estimated from the residuals.
    pub sigma_given: bool,
    /// Degrees of freedom `m − n` (residuals minus free parameters).
    pub dof: usize,
}

impl ParameterCovariance {
    /// Standard deviation of a named parameter.
    pub fn std_dev(&self, name: &str) -> Option<f64> {
        let i = self.parameters.iter().position(|p| *p == name)?;
        Some(self.matrix[(i, i)].max(0.0).sqrt())
    }

    /// The 3×3 block of three consecutive parameters starting at `first` (e.g. `center_x`).
    pub fn block3(&self, first: &str) -> Option<Matrix3<f64>> {
        let i = self.parameters.iter().position(|p| *p == first)?;
        (i + 3 <= self.matrix.nrows()).then(|| self.matrix.fixed_view::<3, 3>(i, i).into_owned())
    }

    /// Standard deviation (rad) of the direction of a unit vector whose three components start
    /// at `first`: the root of the largest eigenvalue of its (rank-2) block, i.e. the worst
    /// tilt.
    pub fn direction_std_dev(&self, first: &str) -> Option<f64> {
        let b = self.block3(first)?;
        let e = SymmetricEigen::new(b).eigenvalues;
        Some(e.max().max(0.0).sqrt())
    }

    /// The same covariance with lengths divided by `unit_mm` (for output in another unit):
    /// entries scale by the product of the factors of their row and column parameter.
    pub fn in_unit(&self, unit_mm: f64, is_length: impl Fn(&str) -> bool) -> ParameterCovariance {
        let f: Vec<f64> = self
            .parameters
            .iter()
            .map(|p| if is_length(p) { 1.0 / unit_mm } else { 1.0 })
            .collect();
        let n = self.parameters.len();
        ParameterCovariance {
            parameters: self.parameters.clone(),
            matrix: DMatrix::from_fn(n, n, |i, j| self.matrix[(i, j)] * f[i] * f[j]),
            sigma: self.sigma / unit_mm,
            sigma_given: self.sigma_given,
            dof: self.dof,
        }
    }
}

/// A shape that can be fitted to points by orthogonal-distance least squares.
pub trait Shape: Sized + Clone {
    /// Name used in messages (`plane`, `cylinder`).
    const NAME: &'static str;
    /// Smallest number of points that determines the shape (the sample size of RANSAC).
    const MIN_POINTS: usize;
    /// Why fewer points do not do, appended to the refusal (e.g. " (5 points lie on up to six
    /// different cylinders)").
    const MIN_POINTS_REASON: &'static str = "";
    /// Number of free parameters (degrees of freedom of the shape).
    const NUM_PARAMS: usize;
    /// Number of residual components per point: 1, or 2 for a line (the perpendicular offset).
    const RESIDUAL_DIM: usize = 1;

    /// A quick estimate from few points (closed form where there is one), used to score random
    /// samples; it need not be the least-squares optimum.
    fn estimate(points: &[Point3<f64>]) -> Result<Self>;

    /// The least-squares fit, from `start` where an iteration needs one, and the covariance of
    /// its parameters when `with_covariance` is set.
    fn refine(
        points: &[Point3<f64>],
        start: Option<&Self>,
        sigma: Sigma,
        with_covariance: bool,
    ) -> Result<(Self, Option<ParameterCovariance>)>;

    /// Signed orthogonal residual of a point (distance to the shape, positive outside).
    fn residual(&self, p: &Point3<f64>) -> f64;

    /// Distance used to tell outliers from inliers (default `|residual|`).
    fn outlier_distance(&self, p: &Point3<f64>) -> f64 {
        self.residual(p).abs()
    }

    /// For shapes with an axis (circle, cylinder): the angular coverage (rad) of the points
    /// around it, see [`super::arc_coverage`]. `None` for the others.
    fn arc_coverage(&self, _points: &[Point3<f64>]) -> Option<f64> {
        None
    }

    /// The surface of a shape fitted to ball centres: moved by `tip_radius` against its outward
    /// normal (see [`super::FitOptions::tip_radius`]; `outward` orients a plane). The default refuses:
    /// a line is not a surface.
    fn compensate_tip(&self, _tip_radius: f64, _outward: Option<&Vector3<f64>>) -> Result<Self> {
        Err(InputError::new(format!(
            "a {} is not a surface: the probe's tip radius cannot be compensated",
            Self::NAME
        ))
        .item("tip_radius")
        .help("fit the surfaces the edge lies on, or leave the tip radius out")
        .into())
    }

    /// For a plane: the normal turned towards `outward`. Other shapes are returned unchanged.
    fn orient(&self, _outward: &Vector3<f64>) -> Result<Self> {
        Ok(self.clone())
    }
}
