//! The library's errors as Python exceptions: [`Error::Input`] is `handeye.InputError`
//! (a missing file `FileNotFoundError`), [`Error::Degenerate`] `handeye.DegenerateError`,
//! [`Error::Inconsistent`] `handeye.InconsistentError`; all three are `ValueError`s.

use handeye::{Error, ErrorKind, InputError as LibInputError};
use pyo3::PyErr;
use pyo3::create_exception;
use pyo3::exceptions::{PyFileNotFoundError, PyValueError};

create_exception!(
    handeye,
    InputError,
    PyValueError,
    "Bad input: a malformed file, a wrong field or shape (the command's exit code 2)."
);
create_exception!(
    handeye,
    DegenerateError,
    PyValueError,
    "The data were read but cannot determine the result (exit code 1)."
);
create_exception!(
    handeye,
    InconsistentError,
    PyValueError,
    "The data disagree with the result beyond their stated errors (exit code 1)."
);

/// The exception of a library error, carrying the tool's message.
pub fn to_py(e: Error) -> PyErr {
    let text = e.to_string();
    match e.kind() {
        ErrorKind::MissingFile => PyFileNotFoundError::new_err(text),
        ErrorKind::Degenerate => DegenerateError::new_err(text),
        ErrorKind::Inconsistent => InconsistentError::new_err(text),
        _ => InputError::new_err(text),
    }
}

/// The exception of an input error.
pub fn input(e: LibInputError) -> PyErr {
    to_py(Error::Input(e))
}

/// An input error with a message and what to do.
pub fn bad(message: impl Into<String>, help: &str) -> PyErr {
    input(LibInputError::new(message).help(help))
}
