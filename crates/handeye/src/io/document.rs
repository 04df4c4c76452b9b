//! Parsing JSON and YAML documents into a tree, with errors that name the file and position,
//! and typed accessors that name the field.

use std::path::Path;

use serde_json::Value;

use crate::error::InputError;

/// The syntax of a document.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Syntax {
    /// JSON.
    Json,
    /// YAML (OpenCV's `%YAML:1.0` directive line is accepted).
    Yaml,
}

impl Syntax {
    /// The syntax of a file: by extension (`.json`, `.yaml`, `.yml`), otherwise JSON if the text
    /// starts with `{` or `[`, else YAML.
    pub fn of(path: &Path, text: &str) -> Syntax {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .as_deref()
        {
            Some("json") => Syntax::Json,
            Some("yaml" | "yml") => Syntax::Yaml,
            _ if text.trim_start().starts_with(['{', '[']) => Syntax::Json,
            _ => Syntax::Yaml,
        }
    }
}

/// Read a file to a string, naming it in the error.
pub fn read_text(path: &Path) -> Result<String, InputError> {
    std::fs::read_to_string(path).map_err(|e| {
        let help = match e.kind() {
            std::io::ErrorKind::NotFound => "check the path (relative paths start at the current directory)",
            std::io::ErrorKind::InvalidData => "the file must be UTF-8 text",
            _ => "check that the file exists and is readable",
        };
        InputError::io(path, "the file", e).help(help)
    })
}

/// Parse a JSON or YAML document into a tree of values.
pub fn parse(text: &str, syntax: Syntax, path: &Path) -> Result<Value, InputError> {
    match syntax {
        Syntax::Json => serde_json::from_str(text).map_err(|e| {
            InputError::new(format!("invalid JSON: {e}")).file(path).item(format!(
                "line {}, column {}",
                e.line(),
                e.column()
            ))
        }),
        Syntax::Yaml => {
            let body = strip_opencv_directive(text);
            // `.nan`/`.inf` become null in the tree and are refused where a number is expected.
            serde_saphyr::from_str::<Value>(body).map_err(|e| InputError::new(format!("invalid YAML: {e}")).file(path))
        }
    }
}

/// Remove OpenCV's `%YAML:1.0` (or `%YAML 1.x`) directive line, which YAML parsers reject.
pub fn strip_opencv_directive(text: &str) -> &str {
    let trimmed = text.trim_start_matches('\u{feff}');
    if trimmed.starts_with("%YAML") {
        match trimmed.find('\n') {
            Some(i) => &trimmed[i + 1..],
            None => "",
        }
    } else {
        trimmed
    }
}

/// The JSON type name of a value, for messages.
pub fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null (or a non-finite number)",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "a list",
        Value::Object(_) => "an object",
    }
}

/// A finite number.
pub fn number(v: &Value) -> Result<f64, InputError> {
    match v.as_f64() {
        Some(x) if x.is_finite() => Ok(x),
        _ => Err(InputError::new(format!("expected a finite number, found {}", kind(v)))),
    }
}

/// A list of exactly `n` finite numbers.
pub fn numbers(v: &Value, n: usize) -> Result<Vec<f64>, InputError> {
    let list = v
        .as_array()
        .ok_or_else(|| InputError::new(format!("expected a list of {n} numbers, found {}", kind(v))))?;
    if list.len() != n {
        return Err(InputError::new(format!("expected {n} numbers, found {}", list.len())));
    }
    list.iter()
        .enumerate()
        .map(|(i, x)| number(x).map_err(|e| e.item(format!("[{i}]"))))
        .collect()
}

/// A list of finite numbers of any length.
pub fn number_list(v: &Value) -> Result<Vec<f64>, InputError> {
    let list = v
        .as_array()
        .ok_or_else(|| InputError::new(format!("expected a list of numbers, found {}", kind(v))))?;
    list.iter()
        .enumerate()
        .map(|(i, x)| number(x).map_err(|e| e.item(format!("[{i}]"))))
        .collect()
}

/// A row-major matrix given as a list of rows; returns `(rows, data)` with every row the same
/// length.
pub fn matrix_rows(v: &Value) -> Result<Vec<Vec<f64>>, InputError> {
    let rows = v
        .as_array()
        .ok_or_else(|| InputError::new(format!("expected a list of rows, found {}", kind(v))))?;
    let mut out = Vec::with_capacity(rows.len());
    for (i, row) in rows.iter().enumerate() {
        if row.is_number() {
            return Err(InputError::new("expected a list of rows, found a flat list of numbers")
                .help("write the matrix row by row: [[r11, r12, r13, tx], [r21, …], …]"));
        }
        out.push(number_list(row).map_err(|e| e.item(format!("[{i}]")))?);
    }
    Ok(out)
}

/// A string field.
pub fn string(v: &Value) -> Result<&str, InputError> {
    v.as_str()
        .ok_or_else(|| InputError::new(format!("expected a string, found {}", kind(v))))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn opencv_directive_is_stripped() {
        let text = "%YAML:1.0\n---\nunits: m\n";
        let v = parse(text, Syntax::Yaml, Path::new("x.yaml")).unwrap();
        assert_eq!(v["units"], "m");
    }

    #[test]
    fn json_errors_have_line_and_column() {
        let e = parse("{\n \"a\": [1, 2,\n}", Syntax::Json, Path::new("bad.json")).unwrap_err();
        assert!(e.item.as_deref().unwrap().starts_with("line 3"), "{e}");
        assert!(e.to_string().starts_with("bad.json: "), "{e}");
    }

    #[test]
    fn yaml_nan_is_not_a_number() {
        // Refused by the parser itself, with the position.
        let e = parse("a: .nan\n", Syntax::Yaml, Path::new("x.yaml")).unwrap_err();
        assert!(e.message.contains("line 1 column 4"), "{e}");
    }

    #[test]
    fn syntax_by_extension_then_content() {
        assert_eq!(Syntax::of(Path::new("a.yml"), "{}"), Syntax::Yaml);
        assert_eq!(Syntax::of(Path::new("a.txt"), "  {\"a\":1}"), Syntax::Json);
        assert_eq!(Syntax::of(Path::new("a"), "a: 1"), Syntax::Yaml);
    }

    #[test]
    fn flat_matrix_gets_a_hint() {
        let v: Value = serde_json::json!([1.0, 0.0, 0.0]);
        let e = matrix_rows(&v).unwrap_err();
        assert!(e.help.unwrap().contains("row by row"));
    }
}
