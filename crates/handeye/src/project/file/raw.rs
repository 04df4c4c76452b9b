//! The project file as written: one struct per table, deserialized by serde with unknown keys
//! refused (`deny_unknown_fields`). Every key is optional here, so that a missing one is reported
//! by the validation ([`super::validate`]) with what to write; values keep their byte span
//! ([`Spanned`]) for the line in errors.

use std::fmt;
use std::marker::PhantomData;

use serde::de::{MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use toml::Spanned;

/// A string value with its span.
pub(super) type Text = Spanned<String>;

/// The whole file.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawProject {
    pub version: Option<Spanned<f64>>,
    pub name: Option<Text>,
    pub units: Option<Text>,
    pub board: Option<Spanned<RawBoard>>,
    pub camera: Option<Spanned<RawCamera>>,
    pub world: Option<Spanned<RawWorld>>,
    pub board_in_world: Option<Spanned<RawBoardInWorld>>,
    pub flange: Option<Spanned<RawFlange>>,
    pub probe: Option<Spanned<RawProbe>>,
    #[serde(rename = "static")]
    pub static_: Option<Spanned<RawStatic>>,
    pub robot: Option<Spanned<RawRobot>>,
    pub detections: Option<Spanned<RawDetections>>,
    pub configurations: Option<Spanned<Ordered<Spanned<RawConfiguration>>>>,
}

/// `[board]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawBoard {
    pub spec: Option<Text>,
}

/// `[camera]`: intrinsics images or a camera file.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawCamera {
    pub images: Option<Spanned<Vec<Text>>>,
    pub file: Option<Text>,
    pub distortion: Option<Text>,
    pub fix: Option<Spanned<Vec<Text>>>,
    /// A number of halvings or a boolean: kept as a TOML value and checked by the validation.
    pub cross_validate: Option<Spanned<toml::Value>>,
}

/// `[world]`: three probed faces or the frame, given.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawWorld {
    pub primary: Option<Text>,
    pub secondary: Option<Text>,
    pub tertiary: Option<Text>,
    pub tracker_from_world: Option<Text>,
}

/// `[board_in_world]`. The placement σ is one number or three: kept as a TOML value and
/// checked by the validation (so that a wrong shape gets the format's own message).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawBoardInWorld {
    pub world_from_board: Option<Text>,
    pub probed: Option<Text>,
    pub placement_sigma_deg: Option<Spanned<toml::Value>>,
    pub placement_sigma_mm: Option<Spanned<toml::Value>>,
}

/// `[flange]`: probed points or the markers in the flange frame.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawFlange {
    pub face: Option<Text>,
    pub cylinder: Option<Text>,
    pub x_ref: Option<Text>,
    pub markers: Option<Text>,
    pub markers_in_flange: Option<Text>,
}

/// `[probe]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawProbe {
    pub sigma: Option<Spanned<f64>>,
    pub marker_sigma: Option<Spanned<f64>>,
    pub tip_radius: Option<Spanned<f64>>,
}

/// `[static]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawStatic {
    pub mean: Option<Text>,
}

/// `[robot]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawRobot {
    pub model: Option<Text>,
    pub joints: Option<Text>,
    pub joint_units: Option<Text>,
    pub dh_length_sigma_mm: Option<Spanned<f64>>,
    pub dh_angle_sigma_deg: Option<Spanned<f64>>,
    pub joint_sigma_deg: Option<Spanned<f64>>,
}

/// `[detections]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawDetections {
    pub file: Option<Text>,
}

/// `[configurations.NAME]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawConfiguration {
    pub image: Option<Text>,
    pub flange_markers: Option<Text>,
    pub tracker_from_flange: Option<Text>,
    pub joints: Option<Spanned<Vec<f64>>>,
    pub base_from_flange: Option<Text>,
}

/// A table keyed by name, in the file's order (a configuration's place in the file is its place
/// in the results).
#[derive(Debug, Clone)]
pub(super) struct Ordered<T>(pub Vec<(String, T)>);

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Ordered<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_map(OrderedVisitor(PhantomData))
    }
}

struct OrderedVisitor<T>(PhantomData<T>);

impl<'de, T: Deserialize<'de>> Visitor<'de> for OrderedVisitor<T> {
    type Value = Ordered<T>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a table of named tables")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        let mut entries = Vec::new();
        while let Some(entry) = map.next_entry()? {
            entries.push(entry);
        }
        Ok(Ordered(entries))
    }
}

impl<T: Serialize> Serialize for Ordered<T> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}
