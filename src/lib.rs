//! GrindingContact: a discrete-element model of the contact between a grinding wheel and the
//! workpiece in surface grinding.
//!
//! The pipeline, in order (each stage in its own module; a stage never calls a later one):
//! [`wheel`] (designation -> bulk properties), [`geometry`] (the modelled slice),
//! [`packing`] (numerical sintering, bonding, shrink), [`body`] (elements and beams),
//! [`calibration`] (beam micro-parameters), [`dressing`] (surface topography),
//! [`process`] (the process relations: Johnson-Cook, Eqs. 5, 18, 23, 24),
//! [`contact`] (grit-workpiece law and detection), [`solvers`] (static and explicit
//! equilibrium), [`pipeline`] (one wheel through the stages: build, solve, its result), [`model`] (the ensemble of
//! random wheels: the entry point of the CLI and the FMU), [`validation`] (the paper's
//! cases), [`wheel_defaults`] (the per-wheel parameters a designation implies), [`report`] and `baselines` (the validation table). `cache` is the disk
//! cache's one store for packings, built wheels and response maps (its location, the entries'
//! envelope, atomic writes, checked reads).
//! SI units throughout; conversions live in [`units`].
//!
//! The public API is what the CLI, the FMU (through the variable table of
//! `modelDescription`), the tests and the examples use: [`model::ContactModel`] (build, pack,
//! from_packings, solve) with [`parameters::ModelParameters`] (checked by
//! `ModelParameters::check`) and [`parameters::Loads`]; one wheel's stages in
//! [`pipeline`]; the solvers, body and packing types the tests drive directly; the validation
//! cases and the report. What nothing outside the crate uses is `pub(crate)`, but for a type
//! that a public signature carries and a few documented helpers (the unit conversions, the
//! paper's process table, the calibration-grid regeneration, Eq. 21 as a function).

// `!(x > 0.0)` is this crate's check that refuses NaN along with the non-positive values
// (`x <= 0.0` would let NaN through); clippy would rewrite it with partial_cmp, less clearly.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub(crate) mod baselines;
pub mod body;
pub(crate) mod cache;
pub mod calibration;
pub mod contact;
pub mod dressing;
pub mod ensemble;
pub mod error;
pub mod geometry;
pub mod model;
pub mod packing;
pub mod parameters;
pub mod pipeline;
pub mod process;
pub mod report;
pub mod response;
pub mod solvers;
pub mod units;
pub mod validation;
pub mod wheel;
pub mod wheel_defaults;

pub use error::{Error, Result};
