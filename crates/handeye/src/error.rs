//! Errors of the library.
//!
//! Three kinds, told apart by the exit code the command line gives them:
//! [`Error::Input`] (bad input or usage, exit code 2), [`Error::Degenerate`] (the data was read
//! but cannot determine the result, exit code 1) and [`Error::Inconsistent`] (a result was
//! computed but the data disagree with it by more than their stated errors explain, exit code 1). Every message names the file and the item (field,
//! line, pose id) and says what to do.

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// What kind of error, for programs that handle some kinds (a missing file, data that disagree)
/// differently. New kinds may be added.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ErrorKind {
    /// A file that does not exist.
    MissingFile,
    /// A file that exists but cannot be read (permissions, not UTF-8, a folder).
    UnreadableFile,
    /// A field, line or value with the wrong shape, range or name (the default of an input
    /// error).
    BadField,
    /// A matrix that is not a rigid transform.
    NotRigid,
    /// Data that cannot determine the result ([`Error::Degenerate`]).
    Degenerate,
    /// Data that disagree with the result beyond their stated errors ([`Error::Inconsistent`]).
    Inconsistent,
}

/// Result alias used throughout the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// A problem with the input: a file that cannot be read, a field with the wrong shape, a matrix
/// that is not a rigid transform. Builder methods attach the file, the item and a hint.
#[derive(Debug, Clone)]
pub struct InputError {
    /// The file the problem is in, if it came from a file.
    pub file: Option<PathBuf>,
    /// The item inside the file: a field path (`transforms[2].matrix[1][3]`), a line, a pose id.
    pub item: Option<String>,
    /// What is wrong, in plain words.
    pub message: String,
    /// What the user can do about it.
    pub help: Option<String>,
    /// Its kind: [`ErrorKind::BadField`] unless set.
    kind: ErrorKind,
    /// The I/O error, when a file could not be read.
    source: Option<Arc<std::io::Error>>,
}

impl PartialEq for InputError {
    /// Equal in every field; I/O sources compare by their kind.
    fn eq(&self, other: &Self) -> bool {
        self.file == other.file
            && self.item == other.item
            && self.message == other.message
            && self.help == other.help
            && self.kind == other.kind
            && self.source.as_ref().map(|e| e.kind()) == other.source.as_ref().map(|e| e.kind())
    }
}

impl InputError {
    /// A new error with only a message.
    pub fn new(message: impl Into<String>) -> Self {
        Self {
            file: None,
            item: None,
            message: message.into(),
            help: None,
            kind: ErrorKind::BadField,
            source: None,
        }
    }
    /// A file that could not be read: [`ErrorKind::MissingFile`] when it does not exist,
    /// [`ErrorKind::UnreadableFile`] otherwise; keeps `e` as the source. The message is
    /// `cannot read {what}: {e}`.
    pub fn io(path: impl AsRef<Path>, what: &str, e: std::io::Error) -> Self {
        let kind = match e.kind() {
            std::io::ErrorKind::NotFound => ErrorKind::MissingFile,
            _ => ErrorKind::UnreadableFile,
        };
        let mut x = Self::new(format!("cannot read {what}: {e}")).file(path);
        x.kind = kind;
        x.source = Some(Arc::new(e));
        x
    }
    /// Set the kind.
    pub fn kind(mut self, kind: ErrorKind) -> Self {
        self.kind = kind;
        self
    }
    /// The kind ([`ErrorKind::BadField`] unless set).
    pub fn error_kind(&self) -> ErrorKind {
        self.kind
    }
    /// Attach the file (kept if one is already set).
    pub fn file(mut self, file: impl AsRef<Path>) -> Self {
        if self.file.is_none() {
            self.file = Some(file.as_ref().to_path_buf());
        }
        self
    }
    /// Attach the item (field path, line, id). An existing item is nested under it.
    pub fn item(mut self, item: impl Into<String>) -> Self {
        let outer = item.into();
        self.item = Some(match self.item.take() {
            Some(inner) if inner.starts_with('[') => format!("{outer}{inner}"),
            Some(inner) => format!("{outer}.{inner}"),
            None => outer,
        });
        self
    }
    /// Attach a hint saying what to do.
    pub fn help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(file) = &self.file {
            write!(f, "{}: ", file.display())?;
        }
        if let Some(item) = &self.item {
            write!(f, "`{item}`: ")?;
        }
        write!(f, "{}", self.message)?;
        if let Some(help) = &self.help {
            write!(f, "\n  help: {help}")?;
        }
        Ok(())
    }
}

impl std::error::Error for InputError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.source.as_deref().map(|e| e as &(dyn std::error::Error + 'static))
    }
}

/// `text` with the library's option fields, written `` the option `field` `` (or `` `field` ``),
/// renamed to a program's names for them: `names` holds `(field, name)` pairs. For texts that
/// are not errors (a detection's reason); errors have [`Error::with_option_names`].
pub fn rename_options(text: &str, names: &[(&str, &str)]) -> String {
    names.iter().fold(text.to_string(), |t, (field, name)| {
        t.replace(&format!("the option `{field}`"), name)
            .replace(&format!("`{field}`"), name)
    })
}

/// The error type of the library.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Bad input: unreadable or malformed file, wrong shape, unknown convention. Exit code 2.
    #[error("{0}")]
    Input(#[source] InputError),
    /// The input was read but cannot determine the result (parallel planes, rotations about one
    /// axis only, inputs whose mean is undefined). Never replaced by a number. Exit code 1.
    #[error("{what} cannot be determined: {reason}")]
    Degenerate {
        /// What could not be computed.
        what: String,
        /// Why, in terms of the data.
        reason: String,
    },
    /// A result was computed, but the data disagree with it by more than their stated errors
    /// explain (a χ² test failed): never returned as an answer unless the caller asked to accept
    /// inconsistent data. Exit code 1.
    #[error("{what} is inconsistent: {disagreement}{}", likely_cause.as_ref().map(|c| format!("\n  likely cause: {c}")).unwrap_or_default())]
    Inconsistent {
        /// What was tested (the configurations' mean, the AX=XB residuals).
        what: String,
        /// What disagrees, in terms of the data (which items, by how much against what).
        disagreement: String,
        /// The likely cause and what to check, where it can be named.
        likely_cause: Option<String>,
    },
}

impl Error {
    /// The exit code the command line uses for this error: 2 for input, 1 for degenerate data.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Input(_) => 2,
            Error::Degenerate { .. } | Error::Inconsistent { .. } => 1,
        }
    }

    /// What kind of error this is.
    pub fn kind(&self) -> ErrorKind {
        match self {
            Error::Input(e) => e.kind,
            Error::Degenerate { .. } => ErrorKind::Degenerate,
            Error::Inconsistent { .. } => ErrorKind::Inconsistent,
        }
    }

    /// The error with the library's option fields, written `` the option `field` `` (or
    /// `` `field` ``) in its text, renamed to a program's names for them (a command's flags):
    /// `names` holds `(field, name)` pairs.
    pub fn with_option_names(self, names: &[(&str, &str)]) -> Self {
        let rename = |text: String| rename_options(&text, names);
        match self {
            Error::Input(mut e) => {
                e.message = rename(e.message);
                e.help = e.help.map(rename);
                Error::Input(e)
            }
            Error::Degenerate { what, reason } => Error::Degenerate {
                what,
                reason: rename(reason),
            },
            Error::Inconsistent {
                what,
                disagreement,
                likely_cause,
            } => Error::Inconsistent {
                what,
                disagreement: rename(disagreement),
                likely_cause: likely_cause.map(rename),
            },
        }
    }

    /// Shorthand for a degenerate-data error.
    pub fn degenerate(what: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Degenerate {
            what: what.into(),
            reason: reason.into(),
        }
    }

    /// Shorthand for an inconsistent-data error.
    pub fn inconsistent(
        what: impl Into<String>,
        disagreement: impl Into<String>,
        likely_cause: Option<String>,
    ) -> Self {
        Error::Inconsistent {
            what: what.into(),
            disagreement: disagreement.into(),
            likely_cause,
        }
    }

    /// Attach a file to an input error (no effect on other kinds).
    pub fn in_file(self, file: impl AsRef<Path>) -> Self {
        match self {
            Error::Input(e) => Error::Input(e.file(file)),
            other => other,
        }
    }

    /// Attach an item to an input error (no effect on other kinds).
    pub fn at(self, item: impl Into<String>) -> Self {
        match self {
            Error::Input(e) => Error::Input(e.item(item)),
            other => other,
        }
    }
}

impl From<InputError> for Error {
    fn from(e: InputError) -> Self {
        Error::Input(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn message_names_file_item_and_help() {
        let e = InputError::new("expected 4 rows, found 3")
            .item("matrix")
            .item("tracker_from_flange")
            .file("poses/flange.json")
            .help("write the full 4×4 matrix");
        assert_eq!(
            e.to_string(),
            "poses/flange.json: `tracker_from_flange.matrix`: expected 4 rows, found 3\n  help: write the full 4×4 matrix"
        );
    }

    #[test]
    fn index_items_nest_without_dot() {
        let e = InputError::new("not a number").item("[1][3]").item("matrix");
        assert_eq!(e.item.as_deref(), Some("matrix[1][3]"));
    }

    #[test]
    fn kinds_tell_errors_apart_and_keep_the_io_source() {
        let missing = std::fs::read("/nonexistent/handeye/x.json").unwrap_err();
        let e = Error::from(InputError::io("/nonexistent/handeye/x.json", "the file", missing));
        assert_eq!(e.kind(), ErrorKind::MissingFile);
        let source = std::error::Error::source(&e).and_then(std::error::Error::source);
        let io = source
            .and_then(|s| s.downcast_ref::<std::io::Error>())
            .expect("io source");
        assert_eq!(io.kind(), std::io::ErrorKind::NotFound);
        assert!(
            e.to_string()
                .starts_with("/nonexistent/handeye/x.json: cannot read the file"),
            "{e}"
        );
        assert_eq!(Error::from(InputError::new("x")).kind(), ErrorKind::BadField);
        let rigid = InputError::new("not orthonormal").kind(ErrorKind::NotRigid);
        assert_eq!(Error::from(rigid).kind(), ErrorKind::NotRigid);
        assert_eq!(Error::degenerate("a", "b").kind(), ErrorKind::Degenerate);
        assert_eq!(Error::inconsistent("a", "b", None).kind(), ErrorKind::Inconsistent);
    }

    #[test]
    fn option_fields_are_renamed_to_flags() {
        let e = Error::from(InputError::new("no board").help("use the option `skip_bad` to leave it out"))
            .with_option_names(&[("skip_bad", "--skip-bad")]);
        assert!(e.to_string().contains("help: use --skip-bad to leave it out"), "{e}");
        let e = Error::inconsistent("m", "use the option `accept_inconsistent`", None)
            .with_option_names(&[("accept_inconsistent", "--accept-inconsistent")]);
        assert!(e.to_string().contains("use --accept-inconsistent"), "{e}");
    }

    #[test]
    fn exit_codes() {
        assert_eq!(Error::from(InputError::new("x")).exit_code(), 2);
        assert_eq!(Error::degenerate("mean", "inputs cancel").exit_code(), 1);
        let e = Error::inconsistent(
            "the mean",
            "c1 and c2 are 14° apart (predicted σ 0.05°)",
            Some("the board spec".into()),
        );
        assert_eq!(e.exit_code(), 1);
        assert_eq!(
            e.to_string(),
            "the mean is inconsistent: c1 and c2 are 14° apart (predicted σ 0.05°)\n  likely cause: the board spec"
        );
    }
}
