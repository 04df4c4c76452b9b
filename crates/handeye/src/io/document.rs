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

/// The largest text input read, in bytes (256 MiB: a million-row point file is about 40 MB).
/// Larger files are refused (exit 2) before they are read, so that `/dev/zero` or a runaway file
/// cannot exhaust memory.
pub const MAX_TEXT_BYTES: u64 = 256 * 1024 * 1024;

/// Read a text input file to a string, naming it in the error. Refused (exit 2): anything that
/// is not a regular file (after following symbolic links: devices, FIFOs, sockets, folders),
/// files over [`MAX_TEXT_BYTES`], binary files (a NUL byte: `/proc/self/environ`) and text that
/// is not UTF-8, each without quoting the content. A leading UTF-8 byte-order mark is removed.
pub fn read_text(path: &Path) -> Result<String, InputError> {
    let bytes = read_bytes(path, MAX_TEXT_BYTES, "text")?;
    if bytes.contains(&0) {
        return Err(InputError::new("not a text file (it contains NUL bytes)")
            .file(path)
            .help("give the path of a text file"));
    }
    let mut text = String::from_utf8(bytes).map_err(|e| {
        InputError::new(format!(
            "the file is not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        ))
        .file(path)
        .help("the file must be UTF-8 text")
    })?;
    if text.starts_with('\u{feff}') {
        text.drain(..'\u{feff}'.len_utf8());
    }
    Ok(text)
}

/// Read an input file's bytes, naming it in the error. Refused (exit 2): anything that is not a
/// regular file (after following symbolic links) and files over `limit` bytes, checked before
/// reading and again while reading (a file that grows). `what` names the expected content
/// (`text`, `image`) in the help.
pub fn read_bytes(path: &Path, limit: u64, what: &str) -> Result<Vec<u8>, InputError> {
    use std::io::Read;
    let file = std::fs::File::open(path).map_err(|e| open_error(path, e))?;
    let meta = file.metadata().map_err(|e| open_error(path, e))?;
    if !meta.is_file() {
        return Err(InputError::new(format!("not a regular file ({})", file_kind(&meta)))
            .file(path)
            .help(format!("give the path of {} file", article(what))));
    }
    let too_big = || {
        InputError::new(format!("the file is larger than the limit of {} MiB", limit >> 20))
            .file(path)
            .help(match what {
                "text" => "split the data into smaller files".to_string(),
                _ => format!("the limit is for one {what} file; reduce its size"),
            })
    };
    if meta.len() > limit {
        return Err(too_big());
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| open_error(path, e))?;
    if bytes.len() as u64 > limit {
        return Err(too_big());
    }
    Ok(bytes)
}

/// "a text", "an image".
fn article(what: &str) -> String {
    match what.chars().next() {
        Some('a' | 'e' | 'i' | 'o' | 'u') => format!("an {what}"),
        _ => format!("a {what}"),
    }
}

/// The error for a file that cannot be opened or read.
fn open_error(path: &Path, e: std::io::Error) -> InputError {
    let help = match e.kind() {
        std::io::ErrorKind::NotFound => "check the path (relative paths start at the current directory)",
        _ => "check that the file exists and is readable",
    };
    InputError::io(path, "the file", e).help(help)
}

/// A short name for the kind of a file that is not a regular file.
pub fn file_kind(meta: &std::fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if meta.is_dir() {
        "a folder"
    } else {
        "not a regular file"
    }
}

/// Parse a JSON or YAML document into a tree of values. JSON objects with a key given twice are
/// refused with the key and the line (YAML's parser refuses them itself).
pub fn parse(text: &str, syntax: Syntax, path: &Path) -> Result<Value, InputError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    match syntax {
        Syntax::Json => parse_json_strict(text).map_err(|e| {
            InputError::new(format!("invalid JSON: {e}")).file(path).item(format!(
                "line {}, column {}",
                e.line(),
                e.column()
            ))
        }),
        Syntax::Yaml => {
            let body = strip_opencv_directive(text);
            // `.nan`/`.inf` become null in the tree and are refused where a number is expected.
            // The parser's message quotes the offending line: keep its first line only.
            serde_saphyr::from_str::<Value>(body).map_err(|e| {
                let message = e.to_string();
                let first = message.lines().next().unwrap_or_default();
                InputError::new(format!("invalid YAML: {first}")).file(path)
            })
        }
    }
}

/// Parse JSON text into a tree, refusing an object that has a key twice.
pub fn parse_json_strict(text: &str) -> Result<Value, serde_json::Error> {
    use serde::de::Deserialize;
    let mut de = serde_json::Deserializer::from_str(text);
    let Strict(v) = Strict::deserialize(&mut de)?;
    de.end()?;
    Ok(v)
}

/// A JSON value deserialized with duplicate object keys refused.
struct Strict(Value);

impl<'de> serde::Deserialize<'de> for Strict {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(StrictVisitor).map(Strict)
    }
}

struct StrictVisitor;

impl<'de> serde::de::Visitor<'de> for StrictVisitor {
    type Value = Value;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E>(self, v: bool) -> Result<Value, E> {
        Ok(Value::Bool(v))
    }
    fn visit_i64<E>(self, v: i64) -> Result<Value, E> {
        Ok(Value::from(v))
    }
    fn visit_u64<E>(self, v: u64) -> Result<Value, E> {
        Ok(Value::from(v))
    }
    fn visit_f64<E>(self, v: f64) -> Result<Value, E> {
        Ok(Value::from(v))
    }
    fn visit_str<E>(self, v: &str) -> Result<Value, E> {
        Ok(Value::String(v.to_owned()))
    }
    fn visit_string<E>(self, v: String) -> Result<Value, E> {
        Ok(Value::String(v))
    }
    fn visit_unit<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }
    fn visit_none<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }
    fn visit_some<D: serde::Deserializer<'de>>(self, d: D) -> Result<Value, D::Error> {
        d.deserialize_any(self)
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Value, A::Error> {
        let mut out = Vec::new();
        while let Some(Strict(v)) = seq.next_element()? {
            out.push(v);
        }
        Ok(Value::Array(out))
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<Value, A::Error> {
        let mut out = serde_json::Map::new();
        while let Some(key) = map.next_key::<String>()? {
            if out.contains_key(&key) {
                return Err(serde::de::Error::custom(format!(
                    "the key {} is given twice in one object (remove one)",
                    Value::String(key)
                )));
            }
            let Strict(v) = map.next_value()?;
            out.insert(key, v);
        }
        Ok(Value::Object(out))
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

/// A short, escaped excerpt of text read from an input, for messages: in backticks, at most 40
/// characters, control characters and quotes escaped (`\n`, `\u{0}`), `…` when cut. Messages
/// quote file content only through this.
pub fn excerpt(text: &str) -> String {
    const MAX: usize = 40;
    let mut out = String::from("`");
    for (i, c) in text.chars().enumerate() {
        if i == MAX {
            out.push('…');
            break;
        }
        if c.is_control() || c == '`' {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out.push('`');
    out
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
    fn json_duplicate_keys_are_refused_with_key_and_line() {
        let e = parse(
            "{\"units\": \"mm\",\n \"units\": \"m\"}",
            Syntax::Json,
            Path::new("t.json"),
        )
        .unwrap_err();
        assert!(e.message.contains("\"units\" is given twice"), "{e}");
        assert!(e.item.as_deref().unwrap().starts_with("line 2"), "{e}");
        let nested = "{\"setup\": {\"matrix\": [[1]],\n\n \"matrix\": [[2]]}}";
        let e = parse(nested, Syntax::Json, Path::new("t.json")).unwrap_err();
        assert!(e.message.contains("\"matrix\""), "{e}");
        assert!(e.item.as_deref().unwrap().starts_with("line 3"), "{e}");
        // The same key in two objects is fine.
        let v = parse("[{\"a\": 1}, {\"a\": 2}]", Syntax::Json, Path::new("t.json")).unwrap();
        assert_eq!(v[1]["a"], 2);
    }

    #[test]
    fn yaml_duplicate_keys_are_refused() {
        assert!(parse("a: 1\na: 2\n", Syntax::Yaml, Path::new("t.yaml")).is_err());
    }

    #[test]
    fn strict_json_keeps_numbers_and_order() {
        let text = "{\"z\": 0.1, \"a\": [1, -2, 3.5e-3, null, true, \"s\"]}";
        let v = parse(text, Syntax::Json, Path::new("t.json")).unwrap();
        assert_eq!(v, serde_json::from_str::<Value>(text).unwrap());
        assert_eq!(v.as_object().unwrap().keys().next().unwrap(), "z");
        assert!(parse("{} x", Syntax::Json, Path::new("t.json")).is_err());
    }

    #[test]
    fn a_byte_order_mark_is_accepted() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.json");
        std::fs::write(&p, "\u{feff}{\"units\": \"mm\"}").unwrap();
        let text = read_text(&p).unwrap();
        assert_eq!(parse(&text, Syntax::of(&p, &text), &p).unwrap()["units"], "mm");
        assert_eq!(parse("\u{feff}{\"a\": 1}", Syntax::Json, &p).unwrap()["a"], 1);
        assert_eq!(parse("\u{feff}a: 1\n", Syntax::Yaml, &p).unwrap()["a"], 1);
    }

    #[cfg(unix)]
    #[test]
    fn devices_and_folders_are_not_read() {
        let e = read_text(Path::new("/dev/zero")).unwrap_err();
        assert!(e.message.contains("not a regular file (a device)"), "{e}");
        let dir = tempfile::tempdir().unwrap();
        let e = read_text(dir.path()).unwrap_err();
        assert!(e.message.contains("a folder"), "{e}");
    }

    #[test]
    fn a_file_over_the_limit_is_refused_before_reading() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("big.csv");
        let f = std::fs::File::create(&p).unwrap();
        f.set_len(MAX_TEXT_BYTES + 1).unwrap(); // sparse: no disk used
        let e = read_text(&p).unwrap_err();
        assert!(e.message.contains("larger than the limit of 256 MiB"), "{e}");
    }

    #[test]
    fn a_binary_file_is_refused_without_quoting_it() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("environ");
        std::fs::write(&p, b"SECRET=1\0HOME=/root\0").unwrap();
        let e = read_text(&p).unwrap_err().to_string();
        assert!(e.contains("NUL bytes") && !e.contains("SECRET"), "{e}");
    }

    #[test]
    fn yaml_errors_do_not_quote_the_line() {
        let e = parse("a: [1, 2\nsecret: x: y\n", Syntax::Yaml, Path::new("t.yaml")).unwrap_err();
        assert!(!e.to_string().contains("secret"), "{e}");
    }

    #[test]
    fn non_utf8_is_refused_without_quoting_it() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("bin.csv");
        std::fs::write(&p, b"ab\xffcd").unwrap();
        let e = read_text(&p).unwrap_err();
        assert!(e.message.contains("offset 2"), "{e}");
    }

    #[test]
    fn excerpts_are_short_and_escaped() {
        assert_eq!(excerpt("x"), "`x`");
        assert_eq!(excerpt("a\u{0}b\nc"), "`a\\u{0}b\\nc`");
        let long = excerpt(&"é".repeat(1000));
        assert_eq!(long.chars().count(), 43);
        assert!(long.ends_with("…`"));
    }

    #[test]
    fn flat_matrix_gets_a_hint() {
        let v: Value = serde_json::json!([1.0, 0.0, 0.0]);
        let e = matrix_rows(&v).unwrap_err();
        assert!(e.help.unwrap().contains("row by row"));
    }
}
