//! One method by name: [`solve_axxb`] and [`solve_axyb`] dispatch to the closed forms
//! ([`crate::motion::axxb`], [`crate::motion::axyb`]) or to the refinement
//! ([`crate::motion::nonlinear`]). The whole workflow (checks, outlier rejection, the
//! consistency test) is [`crate::motion::calibrate`].

use crate::error::Error;
use crate::motion::axxb::closed_form;
use crate::motion::axyb::closed_form_axyb;
use crate::motion::checks::{MotionReport, check_motions};
use crate::motion::method::{AxxbMethod, AxybMethod};
use crate::motion::nonlinear::{refine_axxb, refine_axyb};
use crate::motion::options::AxxbOptions;
use crate::motion::pairs::PoseSet;
use crate::motion::solution::{AxybSolution, HandEyeSolution};

/// Solve AX=XB with one method, after the checks. Returns the solution and the check report.
pub fn solve_axxb(
    set: &PoseSet,
    method: AxxbMethod,
    options: &AxxbOptions,
) -> Result<(HandEyeSolution, MotionReport), Error> {
    let report = check_motions(set, &options.checks)?;
    let solution = solve_axxb_unchecked(set, method, options)?;
    Ok((solution, report))
}

/// Solve AX=XB with one method without running the checks first (the linear systems are still
/// checked for rank).
pub fn solve_axxb_unchecked(
    set: &PoseSet,
    method: AxxbMethod,
    options: &AxxbOptions,
) -> Result<HandEyeSolution, Error> {
    let x = match method {
        AxxbMethod::Nonlinear => return refine_axxb(set, options),
        closed => closed_form(closed, &set.motions(), options.min_rotation_deg, &set.setup.x_name())?,
    };
    let consistency = set.consistency(&x)?;
    Ok(HandEyeSolution {
        method: method.name().to_string(),
        x,
        consistency,
        covariance: None,
        noise: None,
    })
}

/// Solve AX=YB with one method, after the checks of [`check_motions`].
pub fn solve_axyb(
    set: &PoseSet,
    method: AxybMethod,
    options: &AxxbOptions,
) -> Result<(AxybSolution, MotionReport), Error> {
    let report = check_motions(set, &options.checks)?;
    Ok((solve_axyb_unchecked(set, method, options)?, report))
}

/// Solve AX=YB without the motion checks (the linear systems are still checked for rank).
pub fn solve_axyb_unchecked(set: &PoseSet, method: AxybMethod, _options: &AxxbOptions) -> Result<AxybSolution, Error> {
    if method == AxybMethod::Nonlinear {
        return refine_axyb(set);
    }
    let (x, y) = closed_form_axyb(method, set)?;
    Ok(AxybSolution {
        method: method.name().to_string(),
        x,
        consistency: set.consistency_with(&x, &y),
        covariance: None,
        noise: None,
    })
}
