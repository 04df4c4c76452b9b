//! Known points of the board (or any plate) in the board frame, to register to probed points.
//!
//! [`BoardPoints`] come from a **chessboard spec** (`chessboard:COLSxROWS:SQUARE`, as
//! [`crate::board::BoardSpec`]: its inner-corner grid, [`BoardPoints::chessboard`]), a **point
//! file** ([`crate::measure::points`]) listing points of the plate in the board frame, with ids,
//! or a **JSON/YAML document** ([`read_board_points`]):
//!
//! ```yaml
//! units: mm                 # optional, default mm
//! inner_corners: [8, 6]     # the printed grid: 8 × 6 inner corners (a 9 × 7-square board)
//! square_size: 30           # side of a square
//! points:                   # optional: other points of the plate, board frame
//!   pin_a: [-20.0, -15.0, 0.0]
//! ```
//!
//! Grid corner `(i, j)` (i along the first index, j along the second) is at `(i·s, j·s, 0)`,
//! the board-frame convention of `docs/conventions.md` (origin at an inner corner, z = x × y into the
//! board), and has the id `i_j` (`0_0`, `7_5`, …), which probed points name to be matched.
//!
//! The format for users: `docs/formats.md#point-files`.

use std::path::Path;

use nalgebra::Point3;
use serde_json::Value;

use crate::error::InputError;
use crate::io::LengthUnit;
use crate::io::document::{self, Syntax};
use crate::measure::points::{PointReadOptions, ProbedPoint, parse_points};

/// The known points of a board (board frame, millimetres), with ids. Not to be confused with
/// [`crate::board::BoardSpec`], the printed grid that detection looks for: a chessboard spec
/// gives its inner corners through [`BoardPoints::chessboard`].
#[derive(Debug, Clone, PartialEq)]
pub struct BoardPoints {
    /// Every known point, with its id.
    pub points: Vec<ProbedPoint>,
}

impl BoardPoints {
    /// The inner corners of a chessboard spec: corner `(c, r)` at `(c·s, r·s, 0)` with the id
    /// `c_r`, the board frame of detection ([`crate::board::BoardSpec::object_points`]). Needs
    /// the square size.
    pub fn chessboard(spec: &crate::board::BoardSpec) -> Result<Self, InputError> {
        Ok(Self {
            points: grid_corners(spec.cols, spec.rows, spec.square()?),
        })
    }
}

/// The board's known points from `arg`, a chessboard spec (`chessboard:…`, `checkerboard:…`;
/// [`BoardPoints::chessboard`]) or a file ([`read_board_points`]); `what` names `arg` in errors.
pub fn board_points_of(arg: &str, what: &str, options: &PointReadOptions) -> Result<BoardPoints, InputError> {
    let kind = arg.split(':').next().unwrap_or_default();
    if kind.eq_ignore_ascii_case("chessboard") || kind.eq_ignore_ascii_case("checkerboard") {
        let spec: crate::board::BoardSpec = arg.parse().map_err(|e: InputError| e.item(what))?;
        return BoardPoints::chessboard(&spec);
    }
    read_board_points(Path::new(arg), options)
}

/// The inner corners of a printed grid: `cols × rows` corners `s` apart, ids `i_j`.
pub fn grid_corners(cols: usize, rows: usize, square_size_mm: f64) -> Vec<ProbedPoint> {
    let mut out = Vec::with_capacity(cols * rows);
    for j in 0..rows {
        for i in 0..cols {
            out.push(ProbedPoint {
                position: Point3::new(i as f64 * square_size_mm, j as f64 * square_size_mm, 0.0),
                id: Some(format!("{i}_{j}")),
                label: None,
                line: 0,
            });
        }
    }
    out
}

const KEYS: [&str; 7] = [
    "units",
    "inner_corners",
    "square_size",
    "points",
    "name",
    "comment",
    "description",
];

/// Read the known points of a board: a JSON/YAML document (by extension, or text starting with
/// `{`) or a point file with ids.
pub fn read_board_points(path: &Path, options: &PointReadOptions) -> Result<BoardPoints, InputError> {
    let text = document::read_text(path)?;
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    let is_document = matches!(ext.as_deref(), Some("json" | "yaml" | "yml")) || text.trim_start().starts_with('{');
    if !is_document {
        let set = parse_points(&text, path, options)?;
        if let Some(p) = set.points.iter().find(|p| p.id.is_none()) {
            return Err(InputError::new("a board point has no id")
                .file(path)
                .item(format!("line {}", p.line))
                .help("name every point of the board (header `id,x,y,z`) so probed points can refer to it"));
        }
        return Ok(BoardPoints { points: set.points });
    }
    let root = document::parse(&text, Syntax::of(path, &text), path)?;
    parse_spec(&root, options.default_unit).map_err(|e| e.file(path))
}

fn parse_spec(root: &Value, default_unit: LengthUnit) -> Result<BoardPoints, InputError> {
    let obj = root
        .as_object()
        .ok_or_else(|| InputError::new(format!("expected an object, found {}", document::kind(root))))?;
    if let Some(k) = obj.keys().find(|k| !KEYS.contains(&k.as_str())) {
        return Err(InputError::new(format!("unknown field `{k}`"))
            .help(format!("a board spec has the fields {}", KEYS.join(", "))));
    }
    let unit = match obj.get("units") {
        Some(u) => document::string(u)
            .and_then(str::parse::<LengthUnit>)
            .map_err(|e| e.item("units"))?,
        None => default_unit,
    };
    let mm = unit.in_mm();
    let mut points = Vec::new();
    match (obj.get("inner_corners"), obj.get("square_size")) {
        (Some(c), Some(s)) => {
            let c = document::numbers(c, 2).map_err(|e| e.item("inner_corners"))?;
            let count = |v: f64| -> Result<usize, InputError> {
                if v >= 1.0 && v.fract() == 0.0 && v <= 10_000.0 {
                    Ok(v as usize)
                } else {
                    Err(
                        InputError::new(format!("expected a whole number of corners ≥ 1, found {v}"))
                            .item("inner_corners"),
                    )
                }
            };
            let s = document::number(s).map_err(|e| e.item("square_size"))?;
            if s <= 0.0 {
                return Err(InputError::new(format!("the square size must be positive, found {s}")).item("square_size"));
            }
            points.extend(grid_corners(count(c[0])?, count(c[1])?, s * mm));
        }
        (None, None) => {}
        _ => {
            return Err(InputError::new("`inner_corners` and `square_size` go together")
                .help("give both, e.g. inner_corners: [8, 6] and square_size: 30"));
        }
    }
    if let Some(list) = obj.get("points") {
        let map = list.as_object().ok_or_else(|| {
            InputError::new(format!(
                "expected a map from id to [x, y, z], found {}",
                document::kind(list)
            ))
            .item("points")
        })?;
        for (id, v) in map {
            let xyz = document::numbers(v, 3).map_err(|e| e.item(format!("points.{id}")))?;
            if points.iter().any(|p: &ProbedPoint| p.id.as_deref() == Some(id)) {
                return Err(
                    InputError::new(format!("the id `{id}` is also a grid corner")).item(format!("points.{id}"))
                );
            }
            points.push(ProbedPoint {
                position: Point3::new(xyz[0], xyz[1], xyz[2]) * mm,
                id: Some(id.clone()),
                label: None,
                line: 0,
            });
        }
    }
    if points.is_empty() {
        return Err(
            InputError::new("the board spec has no points").help("give `inner_corners` and `square_size`, or `points`")
        );
    }
    Ok(BoardPoints { points })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_and_extra_points_in_metres() {
        let v: Value = serde_json::json!({"units": "m", "inner_corners": [3, 2], "square_size": 0.03,
                                          "points": {"pin": [0.1, -0.02, 0.0]}});
        let s = parse_spec(&v, LengthUnit::Millimetre).unwrap();
        assert_eq!(s.points.len(), 7);
        let c = s.points.iter().find(|p| p.id.as_deref() == Some("2_1")).unwrap();
        assert!((c.position - Point3::new(60.0, 30.0, 0.0)).norm() < 1e-12);
        assert!((s.points[6].position - Point3::new(100.0, -20.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn chessboard_spec_gives_its_inner_corners() {
        let spec: crate::board::BoardSpec = "chessboard:3x2:2.5cm".parse().unwrap();
        let b = BoardPoints::chessboard(&spec).unwrap();
        assert_eq!(b.points.len(), 6);
        let ids: Vec<_> = b.points.iter().map(|p| p.id.as_deref().unwrap()).collect();
        assert_eq!(ids, ["0_0", "1_0", "2_0", "0_1", "1_1", "2_1"]);
        let object = spec.object_points().unwrap();
        assert!(b.points.iter().zip(&object).all(|(p, o)| p.position == *o));
        let e = BoardPoints::chessboard(&"chessboard:3x2".parse().unwrap()).unwrap_err();
        assert!(e.message.contains("no square size"), "{}", e.message);
    }

    #[test]
    fn bad_specs_name_the_field() {
        let e = parse_spec(&serde_json::json!({"inner_corners": [8, 6]}), LengthUnit::Millimetre).unwrap_err();
        assert!(e.message.contains("go together"));
        let e = parse_spec(
            &serde_json::json!({"inner_corners": [8.5, 6], "square_size": 30}),
            LengthUnit::Millimetre,
        )
        .unwrap_err();
        assert_eq!(e.item.as_deref(), Some("inner_corners"));
        let e = parse_spec(&serde_json::json!({"squares": 3}), LengthUnit::Millimetre).unwrap_err();
        assert!(e.message.contains("unknown field `squares`"));
        let e = parse_spec(&serde_json::json!({"points": {"a": [1, 2]}}), LengthUnit::Millimetre).unwrap_err();
        assert_eq!(e.item.as_deref(), Some("points.a"));
    }
}
