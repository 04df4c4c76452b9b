//! Where in the project file: byte spans turned into line numbers and field paths
//! (`configurations.c2.image`), and the errors that carry them.

use std::ops::Range;
use std::path::{Path, PathBuf};

use toml::Spanned;
use toml::de::{DeTable, DeValue};

use crate::error::InputError;

use super::FileRef;

/// Where the project's format is documented, for the help of errors that have no better one.
pub(super) const FORMAT_HELP: &str = "see docs/formats.md, \"Project files\", for the format";

/// The 1-based line holding byte `at` of `text`.
pub(super) fn line_of(text: &str, at: usize) -> usize {
    let mut at = at.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    text[..at].matches('\n').count() + 1
}

/// The error of deserializing `text` (a syntax error, an unknown key, a wrong type, a duplicate
/// key), with the file, the field (where the span falls on one) and the line.
pub(super) fn toml_error(e: &toml::de::Error, text: &str, path: &Path) -> InputError {
    let span = e.span();
    let line = span.as_ref().map(|s| line_of(text, s.start));
    let mut out = match DeTable::parse(text) {
        Err(_) => InputError::new(format!("not a valid TOML file: {}", e.message().trim())),
        Ok(doc) => {
            let field = span.as_ref().and_then(|s| field_at(doc.get_ref(), s.start));
            let out = InputError::new(e.message().trim());
            match field {
                Some(f) => out.item(f),
                None => out,
            }
        }
    };
    if let Some(n) = line {
        out.message = format!("line {n}: {}", out.message);
        if out.item.is_none() {
            out.item = Some(format!("line {n}"));
        }
    }
    out.file(path).help(FORMAT_HELP)
}

/// The dotted path (`configurations.c2.joints[1]`) of the key or value holding byte `at`.
fn field_at(root: &DeTable, at: usize) -> Option<String> {
    let mut path = Vec::new();
    in_table(root, at, &mut path).then(|| {
        path.iter().fold(String::new(), |s, p| match p {
            Step::Key(k) if s.is_empty() => k.clone(),
            Step::Key(k) => format!("{s}.{k}"),
            Step::Index(i) => format!("{s}[{i}]"),
        })
    })
}

enum Step {
    Key(String),
    Index(usize),
}

fn in_table(t: &DeTable, at: usize, path: &mut Vec<Step>) -> bool {
    for (k, v) in t.iter() {
        path.push(Step::Key(k.get_ref().to_string()));
        if k.span().contains(&at) || in_value(v, at, path) {
            return true;
        }
        path.pop();
    }
    false
}

fn in_value(v: &Spanned<DeValue>, at: usize, path: &mut Vec<Step>) -> bool {
    let inside = match v.get_ref() {
        DeValue::Table(t) => in_table(t, at, path),
        DeValue::Array(a) => a.iter().enumerate().any(|(i, x)| {
            path.push(Step::Index(i));
            let found = in_value(x, at, path);
            if !found {
                path.pop();
            }
            found
        }),
        _ => false,
    };
    inside || v.span().contains(&at)
}

/// The project being read: its file, folder and text, for errors and paths.
pub(super) struct Ctx<'a> {
    pub path: &'a Path,
    pub dir: PathBuf,
    pub text: &'a str,
}

impl Ctx<'_> {
    /// An error at `field`, on the line of `span` when there is one.
    pub fn err(&self, field: &str, span: Option<Range<usize>>, message: impl Into<String>) -> InputError {
        let message = message.into();
        let message = match span {
            Some(s) => format!("line {}: {message}", line_of(self.text, s.start)),
            None => message,
        };
        InputError::new(message).file(self.path).item(field)
    }

    /// Another parser's error about the value at `field` (its own item, a flag name, is
    /// replaced by the field).
    pub fn relocate(&self, e: InputError, field: &str, span: Option<Range<usize>>) -> InputError {
        let mut out = self.err(field, span, e.message.clone()).kind(e.error_kind());
        out.help = e.help;
        out
    }

    /// A finite number, or an error naming the field.
    pub fn number(&self, v: &Option<Spanned<f64>>, field: &str) -> Result<Option<f64>, InputError> {
        match v {
            None => Ok(None),
            Some(x) if x.get_ref().is_finite() => Ok(Some(*x.get_ref())),
            Some(x) => Err(self.err(
                field,
                Some(x.span()),
                format!("expected a finite number, found {}", x.get_ref()),
            )),
        }
    }

    /// The file named at `field`, if given.
    pub fn file(&self, v: &Option<Spanned<String>>, field: &str) -> Result<Option<FileRef>, InputError> {
        v.as_ref().map(|s| self.file_ref(s, field)).transpose()
    }

    /// The file named at `field`; missing, an error on the line of `table` (its table's span).
    pub fn required_file(
        &self,
        v: &Option<Spanned<String>>,
        field: &str,
        table: Range<usize>,
    ) -> Result<FileRef, InputError> {
        let key = field.rsplit('.').next().unwrap_or(field);
        self.file(v, field)?
            .ok_or_else(|| self.err(field, Some(table), format!("missing `{key}`")))
    }

    /// A path as written (`FILE` or `FILE#selector`), resolved against the project's folder.
    pub fn file_ref(&self, s: &Spanned<String>, field: &str) -> Result<FileRef, InputError> {
        let text = s.get_ref().as_str();
        if text.trim().is_empty() {
            return Err(self.err(field, Some(s.span()), "the path is empty"));
        }
        let (file, selector) = match text.rsplit_once('#') {
            Some((f, sel))
                if !f.is_empty() && !sel.is_empty() && !sel.contains('/') && !self.dir.join(text).exists() =>
            {
                (f, Some(sel.to_string()))
            }
            _ => (text, None),
        };
        let p = Path::new(file);
        let path = if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.dir.join(p)
        };
        Ok(FileRef {
            written: file.to_string(),
            path,
            selector,
            field: field.to_string(),
        })
    }
}
