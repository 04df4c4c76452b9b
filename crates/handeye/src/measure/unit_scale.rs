//! One unit policy for a registration's scale: Umeyama's best similarity scale `s` between the
//! reference and the measured points is 1 when both files are in the same unit (1000 for mm
//! against m). Used by the command line (`register`, `frame board`) and by the project run alike.
//!
//! | `|s − 1|` | verdict |
//! |---|---|
//! | ≤ [`SCALE_WARNING`] (0.1 %) | consistent |
//! | ≤ [`SCALE_ERROR`] (1 %) | a warning: the units agree, but the points may be distorted or mismatched |
//! | above, or `s` not finite | refused as a unit mismatch (an input error) |

use crate::error::InputError;

/// `|s − 1|` above which a warning is given.
pub const SCALE_WARNING: f64 = 1e-3;

/// `|s − 1|` above which the registration is refused as a unit mismatch.
pub const SCALE_ERROR: f64 = 0.01;

/// Check a registration's scale `s` against the policy above: `Ok(None)` consistent,
/// `Ok(Some(warning))` between the thresholds, `Err` a unit mismatch (saying what to do).
pub fn check_scale(scale: f64) -> Result<Option<String>, InputError> {
    let off = (scale - 1.0).abs();
    if !off.is_finite() || off > SCALE_ERROR {
        return Err(InputError::new(format!(
            "unit mismatch: the measured points are {scale:.4} times the size of the reference points"
        ))
        .help("one of the files is in another unit: state it with a `# units: m` (or `mm`) line"));
    }
    Ok((off > SCALE_WARNING).then(|| {
        format!(
            "the best-fitting scale between the reference and the measured points is {scale:.6}, not 1: check that \
             both files use the same unit"
        )
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_side_of_each_threshold() {
        assert_eq!(check_scale(1.0), Ok(None));
        assert_eq!(check_scale(1.0 + 0.9 * SCALE_WARNING), Ok(None));
        assert_eq!(check_scale(1.0 - 0.9 * SCALE_WARNING), Ok(None));
        for s in [
            1.0 + 1.1 * SCALE_WARNING,
            1.0 - 1.1 * SCALE_WARNING,
            1.0 + 0.9 * SCALE_ERROR,
        ] {
            let w = check_scale(s).expect("a warning, not an error").expect("a warning");
            assert!(w.contains("same unit") && w.contains(&format!("{s:.6}")), "{w}");
        }
        for s in [
            1.0 + 1.1 * SCALE_ERROR,
            1.0 - 1.1 * SCALE_ERROR,
            1000.0,
            1e-3,
            f64::NAN,
            f64::INFINITY,
        ] {
            let e = check_scale(s).expect_err("a unit mismatch");
            assert!(e.message.contains("unit mismatch"), "{e}");
            assert!(e.help.as_deref().is_some_and(|h| h.contains("# units: m")), "{e}");
        }
    }
}
