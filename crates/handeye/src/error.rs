//! Errors of the library.
//!
//! Three kinds, told apart by the exit code the command line gives them:
//! [`Error::Input`] (bad input or usage, exit code 2), [`Error::Degenerate`] (the data was read
//! but cannot determine the result, exit code 1) and [`Error::Inconsistent`] (a result was
//! computed but the data disagree with it by more than their stated errors explain, exit code 1). Every message names the file and the item (field,
//! line, pose id) and says what to do.

use std::fmt;
use std::path::{Path, PathBuf};

/// Result alias used throughout the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// A problem with the input: a file that cannot be read, a field with the wrong shape, a matrix
/// that is not a rigid transform. Builder methods attach the file, the item and a hint.
#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    /// The file the problem is in, if it came from a file.
    pub file: Option<PathBuf>,
    /// The item inside the file: a field path (`transforms[2].matrix[1][3]`), a line, a pose id.
    pub item: Option<String>,
    /// What is wrong, in plain words.
    pub message: String,
    /// What the user can do about it.
    pub help: Option<String>,
}

impl InputError {
    /// A new error with only a message.
    pub fn new(message: impl Into<String>) -> Self {
        Self {
            file: None,
            item: None,
            message: message.into(),
            help: None,
        }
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

impl std::error::Error for InputError {}

/// The error type of the library.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Bad input: unreadable or malformed file, wrong shape, unknown convention. Exit code 2.
    #[error("{0}")]
    Input(InputError),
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
