//! The library's error type: every failure names the field, file or cause.

use thiserror::Error;

/// Result alias used across the library.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong in the pure core.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum Error {
    /// A file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The OS message.
        message: String,
    },
    /// A document did not parse (the message carries line and column).
    #[error("cannot parse {what}: {message}")]
    Parse {
        /// What was being parsed.
        what: String,
        /// Parser message.
        message: String,
    },
    /// A value parsed but is not acceptable.
    #[error("invalid {field}: {reason}")]
    Invalid {
        /// Dotted path of the offending field, e.g. `obstacles[2].radius_m`.
        field: String,
        /// Why it is rejected.
        reason: String,
    },
    /// A long run was stopped before its end (Ctrl-C in the caller).
    #[error("stopped before the end")]
    Interrupted,
    /// Something happened in a named file. The underlying error is part of
    /// the message, not a separate `source()`, so an error chain printed
    /// with `{:#}` does not repeat it.
    #[error("{path}: {inner}")]
    InFile {
        /// The file.
        path: String,
        /// The underlying error.
        inner: Box<Error>,
    },
}

impl Error {
    /// Shorthand for [`Error::Invalid`].
    pub fn invalid(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Invalid {
            field: field.into(),
            reason: reason.into(),
        }
    }

    /// The same error with `prefix.` before an [`Error::Invalid`]'s field
    /// (a table checked on its own, then named where it sits in a file).
    pub fn under(self, prefix: &str) -> Self {
        match self {
            Error::Invalid { field, reason } => Error::Invalid {
                field: format!("{prefix}.{field}"),
                reason,
            },
            other => other,
        }
    }

    /// Wraps the error with the file it came from.
    pub fn in_file(self, path: &std::path::Path) -> Self {
        Error::InFile {
            path: path.display().to_string(),
            inner: Box::new(self),
        }
    }
}

/// Fails with [`Error::Invalid`] unless every component is finite.
pub fn check_finite3(field: &str, v: [f64; 3]) -> Result<()> {
    if v.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(Error::invalid(field, format!("must be finite, got {v:?}")))
    }
}

/// The largest coordinate a map's point may have (m, each axis): a thousand
/// times the largest map, and far from where squared distances overflow.
pub const MAX_COORD_M: f64 = 1e6;

/// Fails with [`Error::Invalid`] unless every component is finite and
/// within [`MAX_COORD_M`] of the origin.
pub fn check_coord3(field: &str, v: [f64; 3]) -> Result<()> {
    check_finite3(field, v)?;
    if v.iter().all(|c| c.abs() <= MAX_COORD_M) {
        Ok(())
    } else {
        Err(Error::invalid(
            field,
            format!("each coordinate must be within +-{MAX_COORD_M:e} m, got {v:?}"),
        ))
    }
}
