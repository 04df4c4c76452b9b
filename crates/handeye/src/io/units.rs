//! Length units of files. Inside the library every length is in millimetres.

use std::fmt;
use std::str::FromStr;

use crate::error::InputError;

/// A length unit a file may use.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
pub enum LengthUnit {
    /// Millimetres (the default).
    #[default]
    #[serde(rename = "mm")]
    Millimetre,
    /// Metres.
    #[serde(rename = "m")]
    Metre,
}

impl LengthUnit {
    /// How many millimetres one unit is.
    pub fn in_mm(self) -> f64 {
        match self {
            LengthUnit::Millimetre => 1.0,
            LengthUnit::Metre => 1000.0,
        }
    }

    /// The name written in files: `mm` or `m`.
    pub fn name(self) -> &'static str {
        match self {
            LengthUnit::Millimetre => "mm",
            LengthUnit::Metre => "m",
        }
    }
}

impl fmt::Display for LengthUnit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for LengthUnit {
    type Err = InputError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "mm" | "millimetre" | "millimetres" | "millimeter" | "millimeters" => Ok(LengthUnit::Millimetre),
            "m" | "metre" | "metres" | "meter" | "meters" => Ok(LengthUnit::Metre),
            _ => Err(InputError::new(format!("unknown length unit `{s}`")).help("write `mm` or `m`")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_and_scale() {
        assert_eq!("m".parse::<LengthUnit>().unwrap().in_mm(), 1000.0);
        assert_eq!("Millimetres".parse::<LengthUnit>().unwrap(), LengthUnit::Millimetre);
        assert!("cm".parse::<LengthUnit>().is_err());
    }
}
