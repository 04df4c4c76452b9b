//! The options of the motion-based solvers.

use crate::motion::checks::CheckOptions;

/// Options of the AX=XB solvers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxxbOptions {
    /// The checks run before solving.
    pub checks: CheckOptions,
    /// Motions rotating less than this, degrees, are left out of the rotation estimate
    /// (default 2°). They still enter the translation, where they carry no weight.
    pub min_rotation_deg: f64,
}

impl Default for AxxbOptions {
    fn default() -> Self {
        Self {
            checks: CheckOptions::default(),
            min_rotation_deg: 2.0,
        }
    }
}
