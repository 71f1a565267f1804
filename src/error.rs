//! The physics library's one error type.
//!
//! Every variant that concerns user input names the field, the value given and the range that
//! is allowed, so that a front end (CLI, FMU log) can print it as it is.

use thiserror::Error;

/// Errors of the physics library.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// A numeric parameter or input outside its allowed range (or NaN).
    #[error("{field} = {value} is out of range: allowed {allowed}")]
    OutOfRange {
        /// Name of the parameter, as in [`crate::parameters`] (snake_case, with unit suffix).
        field: &'static str,
        /// The value given, formatted in the unit of the field name.
        value: String,
        /// The allowed range, in words (e.g. "0 < value <= 2").
        allowed: String,
    },
    /// A wheel designation that does not follow the supported ISO 525 pattern.
    #[error("wheel designation {designation:?}: {field} {value:?} is invalid: allowed {allowed}")]
    Designation {
        /// The whole designation string.
        designation: String,
        /// Which part of it is wrong ("abrasive", "mesh", "grade", "structure", "bond", ...).
        field: &'static str,
        /// The offending part.
        value: String,
        /// What is allowed there.
        allowed: String,
    },
    /// A call that breaks the library's contract: the caller's mistake, not the model's or the
    /// user's input (arguments of mismatched lengths, a packing given for other parameters, a
    /// body with floating elements, ...).
    #[error("usage: {0}")]
    Usage(String),
    /// A model that cannot be solved (singular stiffness, no convergence, ...).
    #[error("solver: {0}")]
    Solver(String),
    /// Data shipped with the model (calibration table, validation table) is unreadable.
    #[error("data {name}: {message}")]
    Data {
        /// Which data set.
        name: &'static str,
        /// What is wrong.
        message: String,
    },
}

/// Result type of the physics library.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// Builds an [`Error::OutOfRange`] from a float value.
    pub fn out_of_range(field: &'static str, value: f64, allowed: impl Into<String>) -> Self {
        Error::OutOfRange { field, value: format!("{value}"), allowed: allowed.into() }
    }
}

/// Checks that `value` is finite and within `[min, max]`; the error names `field`.
pub fn check_range(field: &'static str, value: f64, min: f64, max: f64) -> Result<f64> {
    if value.is_finite() && value >= min && value <= max {
        Ok(value)
    } else {
        Err(Error::out_of_range(field, value, format!("{min} <= value <= {max}")))
    }
}

/// Checks that `value` is finite and strictly positive (and at most `max`).
pub fn check_positive(field: &'static str, value: f64, max: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 && value <= max {
        Ok(value)
    } else {
        Err(Error::out_of_range(field, value, format!("0 < value <= {max}")))
    }
}
