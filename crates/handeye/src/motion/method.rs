//! The names of the motion-based methods: [`AxxbMethod`] (AX=XB) and [`AxybMethod`] (AX=YB).

use std::fmt;
use std::str::FromStr;

use crate::error::InputError;

/// An AX=XB method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum AxxbMethod {
    /// Tsai & Lenz 1989.
    Tsai,
    /// Park & Martin 1994.
    Park,
    /// Horaud & Dornaika 1995.
    Horaud,
    /// Andreff, Horaud & Espiau 1999.
    Andreff,
    /// Daniilidis 1999 (dual quaternions).
    Daniilidis,
    /// Joint nonlinear refinement of the best closed form ([`crate::motion::nonlinear`]).
    Nonlinear,
}

impl AxxbMethod {
    /// Every method, closed forms first.
    pub const ALL: [AxxbMethod; 6] = [
        AxxbMethod::Tsai,
        AxxbMethod::Park,
        AxxbMethod::Horaud,
        AxxbMethod::Andreff,
        AxxbMethod::Daniilidis,
        AxxbMethod::Nonlinear,
    ];

    /// The closed-form methods.
    pub const CLOSED_FORM: [AxxbMethod; 5] = [
        AxxbMethod::Tsai,
        AxxbMethod::Park,
        AxxbMethod::Horaud,
        AxxbMethod::Andreff,
        AxxbMethod::Daniilidis,
    ];

    /// The name used on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            AxxbMethod::Tsai => "tsai",
            AxxbMethod::Park => "park",
            AxxbMethod::Horaud => "horaud",
            AxxbMethod::Andreff => "andreff",
            AxxbMethod::Daniilidis => "daniilidis",
            AxxbMethod::Nonlinear => "nonlinear",
        }
    }
}

impl fmt::Display for AxxbMethod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for AxxbMethod {
    type Err = InputError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        AxxbMethod::ALL
            .into_iter()
            .find(|m| m.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| {
                InputError::new(format!("unknown AX=XB method `{s}`"))
                    .help("use tsai, park, horaud, andreff, daniilidis or nonlinear (or all)")
            })
    }
}

/// An AX=YB method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum AxybMethod {
    /// Shah 2013 (Kronecker product, separable).
    Shah,
    /// Li, Wang & Wu 2010 (Kronecker product, simultaneous).
    Li,
    /// Joint nonlinear refinement.
    Nonlinear,
}

impl AxybMethod {
    /// Every method.
    pub const ALL: [AxybMethod; 3] = [AxybMethod::Shah, AxybMethod::Li, AxybMethod::Nonlinear];

    /// The name used on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            AxybMethod::Shah => "shah",
            AxybMethod::Li => "li",
            AxybMethod::Nonlinear => "nonlinear",
        }
    }
}

impl fmt::Display for AxybMethod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for AxybMethod {
    type Err = InputError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        AxybMethod::ALL
            .into_iter()
            .find(|m| m.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| {
                InputError::new(format!("unknown AX=YB method `{s}`")).help("use shah, li or nonlinear (or all)")
            })
    }
}
