//! What `fk` writes: base_from_flange of every row of a joint table, as a transform file (a list
//! under `transforms`, each entry named by the row's id).

use std::path::Path;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::geometry::{Base, Flange, Frame};
use crate::io::finite::check_finite_document;
use crate::io::output::TransformOut;
use crate::io::units::LengthUnit;
use crate::robot::{load_model, read_joint_table};

/// One row's transform, named by the row's id.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct NamedPoseOut {
    /// The row's id.
    pub name: String,
    /// base_from_flange.
    #[serde(flatten)]
    pub transform: TransformOut,
}

/// The robot and every row's base_from_flange.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ForwardOut {
    /// The robot model's name.
    pub robot: String,
    /// Where its parameters come from.
    pub source: String,
    /// The length unit of the translations.
    pub units: LengthUnit,
    /// One transform per row, in file order.
    pub transforms: Vec<NamedPoseOut>,
}

/// `fk`: the robot `robot` (a built-in name or a model file) at every row of the joint table
/// `joints` (radians, or degrees with `degrees`), translations in `unit`.
pub fn forward_table(robot: &str, joints: &Path, degrees: bool, unit: LengthUnit) -> Result<ForwardOut> {
    let model = load_model(robot, None)?;
    let rows = read_joint_table(joints, degrees)?;
    let transforms = rows
        .iter()
        .map(|(id, q)| {
            let t = model.forward(q).map_err(|e| e.item(id.clone()).file(joints))?;
            Ok(NamedPoseOut {
                name: id.clone(),
                transform: TransformOut::new(Base::NAME, Flange::NAME, t.se3(), unit)?,
            })
        })
        .collect::<Result<_>>()?;
    let out = ForwardOut {
        robot: model.name,
        source: model.source,
        units: unit,
        transforms,
    };
    check_finite_document(&out)?;
    Ok(out)
}
