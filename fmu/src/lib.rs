#![allow(non_snake_case)] // the crate is named after the modelIdentifier, GrindingContact

//! The FMI 2.0 Co-Simulation layer of GrindingContact (shared library `GrindingContact`).
//!
//! As in the Modelica Reference FMUs: [`fmi2`] is the C ABI (pointer checks, phase check,
//! panic guard), [`phase`] the phases and the one table of which call is legal in which,
//! `instance` the instance life cycle, logging and variable access through
//! the variable table of `model_description`, [`state`] the FMU state and its serialised
//! form, `uri` the resource location. The layer knows no physics: it calls
//! `ContactModel::build` and `ContactModel::solve`. No process-wide state: every datum lives
//! in an instance, the threads too (`workers`: each instance's pool, joined when it is freed).

//!
//! Public: the C ABI, the phase table and the state's serialised form (the tests in `tests/`
//! drive them); the instance and the URI parsing are the crate's own.

pub mod fmi2;
pub(crate) mod instance;
pub mod phase;
pub mod state;
pub(crate) mod uri;
pub(crate) mod workers;
