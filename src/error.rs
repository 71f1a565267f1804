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
    /// A model parameter or a load outside its allowed range (or NaN), as found by
    /// [`crate::parameters::ModelParameters::check`] and [`crate::parameters::Loads::check`],
    /// or a load a solve cannot balance (a_e <= 0, mu > 2, beyond what the tips carry, a
    /// contact at the window's guard).
    #[error("{name} = {value} is out of range: allowed {allowed}")]
    Parameter {
        /// Where the value lives, e.g. `ModelParameters.geometry.slice_length` or
        /// `Loads.normal_force`: the path the FMU's variable table gives each field.
        path: &'static str,
        /// Its name with the unit (snake_case, as the library's messages name it).
        name: &'static str,
        /// The value given, formatted in the unit of the name.
        value: String,
        /// The allowed range, in words.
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

/// One end of a declared [`Range`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bound {
    /// No bound on this side (the value must still be finite).
    Unbounded,
    /// The value itself is allowed.
    Inclusive(f64),
    /// Values beyond it are allowed, not the value itself (a speed > 0). An FMU variable
    /// declares it as its min or max, which FMI reads as inclusive: the library refuses it.
    Exclusive(f64),
}

impl Bound {
    /// The number of the bound, if any.
    pub const fn value(self) -> Option<f64> {
        match self {
            Bound::Unbounded => None,
            Bound::Inclusive(x) | Bound::Exclusive(x) => Some(x),
        }
    }
}

/// The static range of a parameter or load, as its declaration gives it (`parameters`):
/// what `ModelParameters::check` and `Loads::check` check before any rule that depends on
/// other fields.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower end.
    pub min: Bound,
    /// Upper end.
    pub max: Bound,
}

impl Range {
    /// Any finite value.
    pub const FINITE: Range = Range { min: Bound::Unbounded, max: Bound::Unbounded };

    /// Whether `value` is finite and within the range.
    pub fn contains(&self, value: f64) -> bool {
        let above = match self.min {
            Bound::Unbounded => true,
            Bound::Inclusive(m) => value >= m,
            Bound::Exclusive(m) => value > m,
        };
        let below = match self.max {
            Bound::Unbounded => true,
            Bound::Inclusive(m) => value <= m,
            Bound::Exclusive(m) => value < m,
        };
        value.is_finite() && above && below
    }

    /// The range in words, as the errors give it (e.g. `0 < value <= 500`).
    pub fn text(&self) -> String {
        let low = match self.min {
            Bound::Unbounded => String::new(),
            Bound::Inclusive(m) => format!("{m} <= "),
            Bound::Exclusive(m) => format!("{m} < "),
        };
        let high = match self.max {
            Bound::Unbounded => String::new(),
            Bound::Inclusive(m) => format!(" <= {m}"),
            Bound::Exclusive(m) => format!(" < {m}"),
        };
        if low.is_empty() && high.is_empty() {
            "a finite value".to_string()
        } else {
            format!("{low}value{high}")
        }
    }
}

/// The identity of one parameter or load: its path in [`crate::parameters`], its name with
/// the unit and its declared static range. Every check of a user's value goes through one of
/// these (see [`crate::parameters::field`]), so that an error names the field the same way
/// wherever it was found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Field {
    /// `ModelParameters.<group>.<field>` or `Loads.<field>`.
    pub path: &'static str,
    /// snake_case name with the unit suffix (e.g. `slice_length_m`).
    pub name: &'static str,
    /// The declared static range (the rules that depend on other fields come on top).
    pub range: Range,
}

impl Field {
    /// The error for `value` outside `allowed`.
    pub fn error(&self, value: impl std::fmt::Display, allowed: impl Into<String>) -> Error {
        Error::Parameter {
            path: self.path,
            name: self.name,
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }

    /// `value`, if within the declared range.
    pub fn check(&self, value: f64) -> Result<f64> {
        if self.range.contains(value) {
            Ok(value)
        } else {
            Err(self.error(value, self.range.text()))
        }
    }

    /// `value`, if within the declared range and at most `max` (a bound that depends on other
    /// fields).
    pub fn at_most(&self, value: f64, max: f64) -> Result<f64> {
        self.check(value)?;
        if value <= max {
            Ok(value)
        } else {
            Err(self.error(value, format!("{}, at most {max}", self.range.text())))
        }
    }

    /// `value`, if within the declared range and at least `min` (a bound that depends on
    /// other fields).
    pub fn at_least(&self, value: f64, min: f64) -> Result<f64> {
        self.check(value)?;
        if value >= min {
            Ok(value)
        } else {
            Err(self.error(value, format!("{}, at least {min}", self.range.text())))
        }
    }

    /// `value`, if finite and within `[min, max]` (a range that depends on other fields).
    pub fn range(&self, value: f64, min: f64, max: f64) -> Result<f64> {
        if value.is_finite() && value >= min && value <= max {
            Ok(value)
        } else {
            Err(self.error(value, format!("{min} <= value <= {max}")))
        }
    }

    /// `value`, if finite, strictly positive and at most `max`.
    pub fn positive(&self, value: f64, max: f64) -> Result<f64> {
        if value.is_finite() && value > 0.0 && value <= max {
            Ok(value)
        } else {
            Err(self.error(value, format!("0 < value <= {max}")))
        }
    }
}

/// Result type of the physics library.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// Builds an [`Error::OutOfRange`] from a float value.
    pub fn out_of_range(field: &'static str, value: f64, allowed: impl Into<String>) -> Self {
        Error::OutOfRange { field, value: format!("{value}"), allowed: allowed.into() }
    }

    /// A per-wheel default read before `ModelParameters::resolved` filled it: the caller's
    /// mistake (the stages take resolved parameters).
    pub(crate) fn unresolved(path: &str) -> Self {
        Error::Usage(format!("ModelParameters.{path} is None: the stages take ModelParameters::resolved()"))
    }
}

/// Checks that `value` is finite and within `[min, max]`; the error names `field`.
pub(crate) fn check_range(field: &'static str, value: f64, min: f64, max: f64) -> Result<f64> {
    if value.is_finite() && value >= min && value <= max {
        Ok(value)
    } else {
        Err(Error::out_of_range(field, value, format!("{min} <= value <= {max}")))
    }
}

/// Checks that `value` is finite and strictly positive (and at most `max`).
pub(crate) fn check_positive(field: &'static str, value: f64, max: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 && value <= max {
        Ok(value)
    } else {
        Err(Error::out_of_range(field, value, format!("0 < value <= {max}")))
    }
}
