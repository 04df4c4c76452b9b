//! Point files: probe points, marker positions, reference geometry.
//!
//! Three formats, all with lengths in millimetres unless the file says `# units: m` (or the
//! caller's default unit says otherwise):
//!
//! * **CSV** (`.csv`, or any file whose first data line has a comma): `x,y,z` per line, with or
//!   without a header line. A header names the columns (case-insensitive): `x`, `y`, `z`
//!   (required), `id` (or `name`: a unique point name, used to match points between files) and
//!   `label` (a group name such as a face; `FILE#label` picks the points of one group). Other
//!   columns are ignored with a warning. Without a header, 3 columns are `x,y,z` and 4 columns
//!   are `id,x,y,z`.
//! * **Whitespace-separated text** (`.txt`, `.xyz`, anything else): the same, columns separated
//!   by spaces or tabs.
//! * **NIST `.ds`** (the NIST L2 reference data sets): the first line is the number of points N,
//!   then N lines `x y z`.
//!
//! Lines starting with `#` are comments; `# units: m` (or `mm`) anywhere states the unit. Every
//! error names the file and the line. Coordinates beyond ±10 km
//! ([`crate::io::transform_file::MAX_LENGTH_MM`]) are refused.
//!
//! The format for users: `docs/formats.md#point-files`.

use std::borrow::Cow;
use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};

use nalgebra::Point3;

use crate::error::InputError;
use crate::io::LengthUnit;
use crate::io::document;
use crate::io::transform_file::check_length_mm;

/// The syntax of a point file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PointFormat {
    /// Comma-separated values, optional header.
    Csv,
    /// Columns separated by spaces or tabs, optional header.
    Whitespace,
    /// NIST `.ds`: a count line, then `x y z` lines.
    Nist,
}

impl PointFormat {
    /// The format of a file: `.csv` → CSV, `.ds` → NIST; otherwise CSV if the first data line
    /// has a comma, NIST if it is a lone integer, whitespace-separated text else.
    pub fn of(path: &Path, text: &str) -> PointFormat {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .as_deref()
        {
            Some("csv") => return PointFormat::Csv,
            Some("ds") => return PointFormat::Nist,
            _ => {}
        }
        let first = text
            .lines()
            .map(str::trim)
            .find(|l| !l.is_empty() && !l.starts_with('#'));
        match first {
            Some(l) if l.contains(',') => PointFormat::Csv,
            Some(l) if l.parse::<usize>().is_ok() => PointFormat::Nist,
            _ => PointFormat::Whitespace,
        }
    }
}

impl fmt::Display for PointFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            PointFormat::Csv => "CSV",
            PointFormat::Whitespace => "whitespace-separated text",
            PointFormat::Nist => "NIST .ds",
        })
    }
}

/// Options for reading point files.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PointReadOptions {
    /// The unit of files that do not state one with `# units:` (default millimetres).
    pub default_unit: LengthUnit,
    /// Force a format instead of detecting it.
    pub format: Option<PointFormat>,
}

/// One point read from a file.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbedPoint {
    /// Position in millimetres.
    pub position: Point3<f64>,
    /// Its unique name (`id` column), if the file has one.
    pub id: Option<String>,
    /// Its group (`label` column), if the file has one.
    pub label: Option<String>,
    /// The line of the file it is on (1-based).
    pub line: usize,
}

/// The points of one file, in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct PointSet {
    /// The file (used in messages).
    pub path: PathBuf,
    /// The file's length unit (positions are converted to millimetres).
    pub unit: LengthUnit,
    /// The syntax it was read as.
    pub format: PointFormat,
    /// The points.
    pub points: Vec<ProbedPoint>,
    /// Plausibility warnings (a unit that looks wrong, ignored columns).
    pub warnings: Vec<String>,
}

impl PointSet {
    /// A set made in code (no file): `path` is only used in messages.
    pub fn from_positions(path: impl Into<PathBuf>, positions: &[Point3<f64>]) -> PointSet {
        PointSet {
            path: path.into(),
            unit: LengthUnit::Millimetre,
            format: PointFormat::Whitespace,
            points: positions
                .iter()
                .enumerate()
                .map(|(i, p)| ProbedPoint {
                    position: *p,
                    id: None,
                    label: None,
                    line: i + 1,
                })
                .collect(),
            warnings: Vec::new(),
        }
    }

    /// The positions in millimetres.
    pub fn positions(&self) -> Vec<Point3<f64>> {
        self.points.iter().map(|p| p.position).collect()
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// `true` when the file has no points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// `true` when every point has an id.
    pub fn has_ids(&self) -> bool {
        !self.points.is_empty() && self.points.iter().all(|p| p.id.is_some())
    }

    /// Where point `index` is, for messages: `file:line` (with its id if it has one).
    pub fn location(&self, index: usize) -> String {
        match self.points.get(index) {
            Some(p) => match &p.id {
                Some(id) => format!("{}:{} (`{id}`)", self.path.display(), p.line),
                None => format!("{}:{}", self.path.display(), p.line),
            },
            None => format!("{}", self.path.display()),
        }
    }

    /// The points whose `label` is `label` (as `FILE#label` on the command line).
    pub fn with_label(&self, label: &str) -> Result<PointSet, InputError> {
        let points: Vec<ProbedPoint> = self
            .points
            .iter()
            .filter(|p| p.label.as_deref() == Some(label))
            .cloned()
            .collect();
        if points.is_empty() {
            let mut labels: Vec<&str> = self.points.iter().filter_map(|p| p.label.as_deref()).collect();
            labels.sort_unstable();
            labels.dedup();
            let help = if labels.is_empty() {
                "the file has no `label` column; add one (header `x,y,z,label`) or use a file per group".to_string()
            } else {
                format!("the labels in the file are: {}", labels.join(", "))
            };
            return Err(InputError::new(format!("no point has the label `{label}`"))
                .file(&self.path)
                .help(help));
        }
        Ok(PointSet { points, ..self.clone() })
    }
}

/// Read a point file (see the module documentation for the formats).
pub fn read_points(path: &Path, options: &PointReadOptions) -> Result<PointSet, InputError> {
    let text = document::read_text(path)?;
    parse_points(&text, path, options)
}

/// Parse the text of a point file; `path` is used in messages and to detect the format.
pub fn parse_points(text: &str, path: &Path, options: &PointReadOptions) -> Result<PointSet, InputError> {
    let format = options.format.unwrap_or_else(|| PointFormat::of(path, text));
    let unit = declared_unit(text).map_err(|e| e.file(path))?;
    let unit = unit.unwrap_or(options.default_unit);
    let scale = unit.in_mm();
    let mut warnings = Vec::new();
    let rows: Vec<Row<'_>> = match format {
        PointFormat::Csv => csv_rows(text).map_err(|e| e.file(path))?,
        PointFormat::Whitespace | PointFormat::Nist => whitespace_rows(text),
    };
    let mut points = match format {
        PointFormat::Nist => nist_points(&rows).map_err(|e| e.file(path))?,
        _ => table_points(&rows, &mut warnings).map_err(|e| e.file(path))?,
    };
    if points.is_empty() {
        return Err(InputError::new("the file has no points")
            .file(path)
            .help("write one point per line: x,y,z (CSV) or x y z"));
    }
    for p in &mut points {
        check_coordinates(p, unit).map_err(|e| e.file(path))?;
        p.position *= scale;
    }
    check_unique_ids(&points).map_err(|e| e.file(path))?;
    if let Some(w) = unit_warning(&points, unit) {
        warnings.push(format!("{}: {w}", path.display()));
    }
    Ok(PointSet {
        path: path.to_path_buf(),
        unit,
        format,
        points,
        warnings,
    })
}

/// A `# units: m` comment line, if any (two different ones are an error).
fn declared_unit(text: &str) -> Result<Option<LengthUnit>, InputError> {
    let mut found: Option<(LengthUnit, usize)> = None;
    for (i, line) in text.lines().enumerate() {
        let Some(comment) = line.trim().strip_prefix('#') else {
            continue;
        };
        let comment = comment.trim();
        let Some(rest) = comment
            .strip_prefix("units")
            .or_else(|| comment.strip_prefix("unit"))
            .map(str::trim_start)
        else {
            continue;
        };
        let Some(value) = rest.strip_prefix(':').or_else(|| rest.strip_prefix('=')) else {
            continue;
        };
        let unit: LengthUnit = value
            .trim()
            .parse()
            .map_err(|e: InputError| e.item(format!("line {}", i + 1)))?;
        match found {
            Some((u, first)) if u != unit => {
                return Err(InputError::new(format!(
                    "the file states two units: `{}` on line {first} and `{}` on line {}",
                    u,
                    unit,
                    i + 1
                ))
                .help("keep one `# units:` line"));
            }
            Some(_) => {}
            None => found = Some((unit, i + 1)),
        }
    }
    Ok(found.map(|(u, _)| u))
}

/// A row of a point file: its line number and its fields (borrowed from the text unless the line
/// had quotes).
type Row<'a> = (usize, Vec<Cow<'a, str>>);

/// CSV rows, one physical line each (quoted fields may hold commas, not line breaks), so that
/// line numbers count comment and blank lines. Linear in the file's size: a line without quotes
/// is split directly, only a quoted line goes through the CSV parser.
fn csv_rows(text: &str) -> Result<Vec<Row<'_>>, InputError> {
    let mut rows = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let trimmed = line.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        let fields: Vec<Cow<'_, str>> = if trimmed.contains('"') {
            let fields = quoted_csv_fields(trimmed).map_err(|e| e.item(format!("line {}", i + 1)))?;
            fields.into_iter().map(Cow::Owned).collect()
        } else {
            trimmed.split(',').map(|f| Cow::Borrowed(f.trim())).collect()
        };
        if fields.iter().all(|f| f.is_empty()) {
            continue;
        }
        rows.push((i + 1, fields));
    }
    Ok(rows)
}

/// The fields of one CSV line with quotes, by the CSV parser.
fn quoted_csv_fields(line: &str) -> Result<Vec<String>, InputError> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(line.as_bytes());
    let mut record = csv::StringRecord::new();
    match reader.read_record(&mut record) {
        Ok(_) => Ok(record.iter().map(str::to_string).collect()),
        Err(e) => Err(InputError::new(format!("invalid CSV: {e}"))),
    }
}

fn whitespace_rows(text: &str) -> Vec<Row<'_>> {
    text.lines()
        .enumerate()
        .filter_map(|(i, line)| {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                return None;
            }
            Some((i + 1, line.split_whitespace().map(Cow::Borrowed).collect()))
        })
        .collect()
}

/// Refuse a point (still in the file's `unit`) with a coordinate beyond the plausible range.
fn check_coordinates(p: &ProbedPoint, unit: LengthUnit) -> Result<(), InputError> {
    for (v, axis) in p.position.iter().zip(["x", "y", "z"]) {
        check_length_mm(v * unit.in_mm(), *v, unit).map_err(|mut e| {
            e.message = format!("{axis}: {}", e.message);
            e.item(format!("line {}", p.line))
        })?;
    }
    Ok(())
}

fn number_at(field: &str, line: usize, column: &str) -> Result<f64, InputError> {
    match field.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(
            InputError::new(format!("{column} is not finite ({})", document::excerpt(field)))
                .item(format!("line {line}")),
        ),
        Err(_) => Err(
            InputError::new(format!("{column} is not a number: {}", document::excerpt(field)))
                .item(format!("line {line}"))
                .help("coordinates are plain decimal numbers (a decimal point, not a comma)"),
        ),
    }
}

fn nist_points(rows: &[Row<'_>]) -> Result<Vec<ProbedPoint>, InputError> {
    let Some(((count_line, first), rest)) = rows.split_first() else {
        return Ok(Vec::new());
    };
    let count = match first.as_slice() {
        [n] => n.parse::<usize>().map_err(|_| {
            InputError::new(format!("expected the number of points, found {}", document::excerpt(n)))
                .item(format!("line {count_line}"))
                .help("a NIST .ds file starts with a line holding the number of points")
        })?,
        _ => {
            return Err(InputError::new("expected the number of points on the first line")
                .item(format!("line {count_line}"))
                .help("a NIST .ds file starts with a line holding the number of points"));
        }
    };
    if rest.len() != count {
        return Err(InputError::new(format!(
            "the first line says {count} points but the file has {}",
            rest.len()
        ))
        .item(format!("line {count_line}"))
        .help("the file may be truncated; check the count"));
    }
    rest.iter()
        .map(|(line, fields)| {
            if fields.len() != 3 {
                return Err(
                    InputError::new(format!("expected 3 numbers x y z, found {}", fields.len()))
                        .item(format!("line {line}")),
                );
            }
            Ok(ProbedPoint {
                position: Point3::new(
                    number_at(&fields[0], *line, "x")?,
                    number_at(&fields[1], *line, "y")?,
                    number_at(&fields[2], *line, "z")?,
                ),
                id: None,
                label: None,
                line: *line,
            })
        })
        .collect()
}

/// Column positions of a table.
struct Columns {
    x: usize,
    y: usize,
    z: usize,
    id: Option<usize>,
    label: Option<usize>,
}

fn header_columns(fields: &[Cow<'_, str>], line: usize, warnings: &mut Vec<String>) -> Result<Columns, InputError> {
    let mut map: HashMap<&'static str, usize> = HashMap::new();
    let mut ignored = Vec::new();
    for (i, f) in fields.iter().enumerate() {
        let key = match f.to_ascii_lowercase().as_str() {
            "x" => "x",
            "y" => "y",
            "z" => "z",
            "id" | "name" => "id",
            "label" => "label",
            _ => {
                ignored.push(f.to_string());
                continue;
            }
        };
        if map.insert(key, i).is_some() {
            return Err(InputError::new(format!("the header names column `{key}` twice"))
                .item(format!("line {line}"))
                .help("name each column once"));
        }
    }
    let need = |k: &str| {
        map.get(k).copied().ok_or_else(|| {
            InputError::new(format!("the header has no `{k}` column"))
                .item(format!("line {line}"))
                .help("a header names the columns x, y, z and optionally id and label")
        })
    };
    let columns = Columns {
        x: need("x")?,
        y: need("y")?,
        z: need("z")?,
        id: map.get("id").copied(),
        label: map.get("label").copied(),
    };
    if !ignored.is_empty() {
        warnings.push(format!("line {line}: ignoring the columns {}", ignored.join(", ")));
    }
    Ok(columns)
}

fn table_points(rows: &[Row<'_>], warnings: &mut Vec<String>) -> Result<Vec<ProbedPoint>, InputError> {
    let Some((first_line, first)) = rows.first() else {
        return Ok(Vec::new());
    };
    let is_header = first.iter().any(|f| f.parse::<f64>().is_err())
        && first
            .iter()
            .any(|f| matches!(f.to_ascii_lowercase().as_str(), "x" | "y" | "z"));
    let (columns, data) = if is_header {
        (header_columns(first, *first_line, warnings)?, &rows[1..])
    } else {
        let columns = match first.len() {
            3 => Columns {
                x: 0,
                y: 1,
                z: 2,
                id: None,
                label: None,
            },
            4 => Columns {
                x: 1,
                y: 2,
                z: 3,
                id: Some(0),
                label: None,
            },
            n => {
                return Err(
                    InputError::new(format!("expected 3 columns x,y,z or 4 columns id,x,y,z, found {n}"))
                        .item(format!("line {first_line}"))
                        .help("for other layouts add a header line naming the columns, e.g. `id,x,y,z,label`"),
                );
            }
        };
        (columns, rows)
    };
    let width = first.len();
    data.iter()
        .map(|(line, fields)| {
            if fields.len() != width {
                return Err(InputError::new(format!(
                    "expected {width} columns (as on line {first_line}), found {}",
                    fields.len()
                ))
                .item(format!("line {line}")));
            }
            let text = |c: Option<usize>| c.map(|i| fields[i].to_string()).filter(|s| !s.is_empty());
            Ok(ProbedPoint {
                position: Point3::new(
                    number_at(&fields[columns.x], *line, "x")?,
                    number_at(&fields[columns.y], *line, "y")?,
                    number_at(&fields[columns.z], *line, "z")?,
                ),
                id: text(columns.id),
                label: text(columns.label),
                line: *line,
            })
        })
        .collect()
}

fn check_unique_ids(points: &[ProbedPoint]) -> Result<(), InputError> {
    let mut seen: HashMap<&str, usize> = HashMap::new();
    for p in points {
        if let Some(id) = &p.id
            && let Some(first) = seen.insert(id, p.line)
        {
            return Err(
                InputError::new(format!("the id {} is also on line {first}", document::excerpt(id)))
                    .item(format!("line {}", p.line))
                    .help("ids name points uniquely; use the `label` column for groups"),
            );
        }
    }
    Ok(())
}

/// A warning when the extent of the points does not fit the unit (all within 1 mm, or spread
/// over more than 20 m).
fn unit_warning(points: &[ProbedPoint], unit: LengthUnit) -> Option<String> {
    if points.len() < 2 {
        return None;
    }
    let first = points[0].position;
    let (lo, hi) = points.iter().fold((first, first), |(lo, hi), p| {
        (
            lo.coords.inf(&p.position.coords).into(),
            hi.coords.sup(&p.position.coords).into(),
        )
    });
    let extent_mm = (hi - lo).norm();
    match unit {
        LengthUnit::Millimetre if extent_mm > 0.0 && extent_mm < 1.0 => Some(format!(
            "the points span only {extent_mm:.4} mm; if the file is in metres, write `# units: m` or pass the unit"
        )),
        LengthUnit::Metre if extent_mm > 20_000.0 => Some(format!(
            "the points span {:.1} m; if the file is in millimetres, write `# units: mm`",
            extent_mm / 1000.0
        )),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str, name: &str) -> Result<PointSet, InputError> {
        parse_points(text, Path::new(name), &PointReadOptions::default())
    }

    #[test]
    fn csv_with_header_ids_labels_comments_and_units() {
        let text = "# probe points of the block\n# units: m\nid,label,x,y,z\n\na1,top,0.1,0.2,0.3\n# mid-file comment\na2,top,1,2,3\n";
        let s = parse(text, "p.csv").unwrap();
        assert_eq!(s.unit, LengthUnit::Metre);
        assert_eq!(s.len(), 2);
        assert_eq!(s.points[0].position, Point3::new(100.0, 200.0, 300.0));
        assert_eq!(s.points[1].id.as_deref(), Some("a2"));
        assert_eq!(s.points[1].label.as_deref(), Some("top"));
        assert_eq!(s.points[1].line, 7);
        assert_eq!(s.location(1), "p.csv:7 (`a2`)");
    }

    #[test]
    fn headerless_csv_and_four_columns() {
        let s = parse("1,2,3\n4,5,6\n", "p.csv").unwrap();
        assert_eq!(s.points[1].position, Point3::new(4.0, 5.0, 6.0));
        assert!(s.points[0].id.is_none());
        let s = parse("m1, 1, 2, 3\nm2, 4, 5, 6\n", "p.csv").unwrap();
        assert_eq!(s.points[1].id.as_deref(), Some("m2"));
        assert_eq!(s.points[1].position, Point3::new(4.0, 5.0, 6.0));
    }

    #[test]
    fn whitespace_text_and_nist() {
        let s = parse("# x y z\n1 2 3\n\t4\t5   6\n", "p.txt").unwrap();
        assert_eq!(s.format, PointFormat::Whitespace);
        assert_eq!(s.points[1].position, Point3::new(4.0, 5.0, 6.0));
        let s = parse("2\r\n1\t2\t3\r\n4\t5\t6\r\n", "a.ds").unwrap();
        assert_eq!(s.format, PointFormat::Nist);
        assert_eq!(s.points[1].line, 3);
        // Detected from the content too.
        assert_eq!(parse("2\n1 2 3\n4 5 6\n", "a.pts").unwrap().format, PointFormat::Nist);
    }

    #[test]
    fn errors_name_the_file_and_line() {
        let e = parse("x,y,z\n1,2,3\n1,2,oops\n", "bad.csv").unwrap_err();
        assert_eq!(e.file.as_deref(), Some(Path::new("bad.csv")));
        assert_eq!(e.item.as_deref(), Some("line 3"));
        assert!(e.message.contains("z is not a number"), "{e}");

        let e = parse("1 2 3\n1 2\n", "bad.txt").unwrap_err();
        assert_eq!(e.item.as_deref(), Some("line 2"));

        let e = parse("3\n1 2 3\n", "short.ds").unwrap_err();
        assert!(e.message.contains("says 3 points but the file has 1"), "{e}");

        let e = parse("id,x,y,z\na,1,2,3\na,4,5,6\n", "dup.csv").unwrap_err();
        assert!(e.message.contains("also on line 2"), "{e}");
        assert_eq!(e.item.as_deref(), Some("line 3"));

        let e = parse("1,2,3,4,5\n", "wide.csv").unwrap_err();
        assert!(e.help.unwrap().contains("header"));

        let e = parse("# only comments\n", "empty.csv").unwrap_err();
        assert!(e.message.contains("no points"));

        let e = parse("1 2 nan\n", "nan.txt").unwrap_err();
        assert!(e.message.contains("not finite"), "{e}");

        let e = parse("1 2 3\n1e308 0 0\n", "huge.txt").unwrap_err();
        assert_eq!(e.item.as_deref(), Some("line 2"));
        assert!(e.message.contains("x: 1e308 mm is not a plausible length"), "{e}");
        assert_eq!(e.file.as_deref(), Some(Path::new("huge.txt")));

        let e = parse("# units: m\n# units: mm\n1 2 3\n", "u.txt").unwrap_err();
        assert!(e.message.contains("two units"), "{e}");

        let e = parse("a,b,c\n1,2,3\n", "nohead.csv").unwrap_err();
        assert!(
            e.message.contains("x, y, z") || e.message.contains("not a number"),
            "{e}"
        );
    }

    #[test]
    fn labels_select_groups() {
        let s = parse("x y z label\n0 0 0 top\n1 0 0 side\n2 0 0 top\n", "b.txt").unwrap();
        let top = s.with_label("top").unwrap();
        assert_eq!(top.len(), 2);
        let e = s.with_label("front").unwrap_err();
        assert!(e.help.unwrap().contains("side, top"));
    }

    #[test]
    fn unit_that_looks_wrong_warns() {
        let s = parse("0.1 0.2 0.3\n0.4 0.5 0.6\n", "m.txt").unwrap();
        assert_eq!(s.warnings.len(), 1, "{:?}", s.warnings);
        let s = parse("10 20 30\n40 50 60\n", "mm.txt").unwrap();
        assert!(s.warnings.is_empty());
    }

    #[test]
    fn ignored_columns_warn() {
        let s = parse("x,y,z,nx,ny,nz\n1,2,3,0,0,1\n", "n.csv").unwrap();
        assert!(s.warnings[0].contains("nx, ny, nz"), "{:?}", s.warnings);
    }
}
