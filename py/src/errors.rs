//! The library's errors as Python exceptions: invalid input is
//! `quadplan.InvalidInput` (a `ValueError`) whose `field` names what the
//! command line names (`obstacles[2].radius_m`); a file that cannot be read
//! or written is an `OSError`; a run stopped by Ctrl-C is `KeyboardInterrupt`.

use pyo3::exceptions::{PyKeyboardInterrupt, PyOSError, PyValueError};
use pyo3::prelude::*;

use quadplan::Error;

pyo3::create_exception!(
    quadplan,
    InvalidInput,
    PyValueError,
    "Input quadplan refuses: a map, vehicle, wind or spec field, an argument, an array.\n\n\
     Its `field` attribute names the offending field as the command line does\n\
     (`obstacles[2].radius_m`, `agents`, `X[3, 7]`)."
);

/// A `quadplan.InvalidInput` naming `field`.
pub fn invalid(field: &str, reason: impl std::fmt::Display) -> PyErr {
    invalid_with_message(field, format!("invalid {field}: {reason}"))
}

fn invalid_with_message(field: &str, message: String) -> PyErr {
    Python::attach(|py| {
        let err = InvalidInput::new_err(message);
        // Setting an attribute on a fresh exception cannot fail in practice;
        // if it did, the message still names the field.
        let _ = err.value(py).setattr("field", field);
        err
    })
}

/// The Python exception of a library error.
pub fn to_py(e: Error) -> PyErr {
    let message = e.to_string();
    match innermost(&e) {
        Error::Io { .. } => PyOSError::new_err(message),
        Error::Interrupted => PyKeyboardInterrupt::new_err(message),
        Error::Invalid { field, .. } => invalid_with_message(field, message),
        Error::Parse { what, .. } => invalid_with_message(what, message),
        Error::InFile { .. } => PyValueError::new_err(message),
    }
}

fn innermost(e: &Error) -> &Error {
    match e {
        Error::InFile { inner, .. } => innermost(inner),
        other => other,
    }
}

/// `?` on library results inside binding code.
pub trait IntoPy<T> {
    /// The value, or the error as a Python exception.
    fn py_err(self) -> PyResult<T>;
}

impl<T> IntoPy<T> for quadplan::Result<T> {
    fn py_err(self) -> PyResult<T> {
        self.map_err(to_py)
    }
}

/// An int argument `field` in `lo..=hi`: a `TypeError` naming it for
/// anything but an int (a bool included), an `InvalidInput` for one out of
/// range, never the bindings' `OverflowError`.
pub fn integer(field: &str, obj: &Bound<'_, PyAny>, lo: i64, hi: i64) -> PyResult<i64> {
    use pyo3::types::{PyBool, PyInt};
    if obj.is_instance_of::<PyBool>() || !obj.is_instance_of::<PyInt>() {
        let ty = obj
            .get_type()
            .name()
            .map_or_else(|_| "?".to_string(), |n| n.to_string());
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "{field} must be an int, got {ty}"
        )));
    }
    match obj.extract::<i64>() {
        Ok(v) if (lo..=hi).contains(&v) => Ok(v),
        _ => Err(invalid(field, format!("must be {lo}..={hi}, got {obj}"))),
    }
}
