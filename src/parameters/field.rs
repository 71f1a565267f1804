//! The identity of every parameter and load (MODEL.md; docs/ARCHITECTURE.md): one [`Field`]
//! each, declared with its parameter (`parameters::declaration`), with the path the FMU's
//! variable table gives it, the name with the unit that the messages use and its static
//! range. Every check of a user's value reports under one of these;
//! `ModelParameters::check` (src/pipeline/check.rs) and [`Loads::check`](super::Loads)
//! are where the values are checked.

use std::sync::LazyLock;

use crate::error::Field;

pub use super::baseline::fields::*;
pub use super::contact::fields::*;
pub use super::dressing::fields::*;
pub use super::ensemble::fields::*;
pub use super::geometry::fields::*;
pub use super::johnson_cook::fields::*;
pub use super::loads::fields::*;
pub use super::packing::fields::*;
pub use super::process::fields::*;
pub use super::response::fields::*;
pub use super::solver::fields::*;
pub use super::wheel::fields::*;

/// Every field, parameters then loads, in declaration order.
pub static ALL: LazyLock<Vec<Field>> = LazyLock::new(|| {
    let parameters = super::declared().iter().map(|p| p.field);
    parameters.chain(super::declared_loads().iter().map(|p| p.field)).collect()
});
