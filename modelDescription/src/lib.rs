//! The interface description of the GrindingContact FMU: the one variable table (names, value
//! references, causality, units, the library field each variable maps to), the units with
//! their display units, and the writer of `modelDescription.xml`.
//!
//! Start values are never written here: they are read from `ModelParameters::default()` and
//! `Loads::default()` through the same getters the FMI layer uses.

pub mod table;
pub mod units;
pub mod xml;

pub use table::{
    enumerations, variables, Access, Causality, EnumerationType, Initial, Value, VarType, Variability,
    Variable,
};
pub use units::{Unit, UNITS};
pub use xml::{
    date_time_utc, guid, model_description_xml, GENERATION_TOOL, LOG_CATEGORIES, MODEL_IDENTIFIER, MODEL_NAME,
};
