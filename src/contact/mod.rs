//! Grit-workpiece contact: the single-grit law (Shaw's hardness analogy with a viscoplastic
//! workpiece) and the balanced state of the workpiece against the surface grits.

pub mod equilibrium;
pub mod law;

pub use equilibrium::{Candidate, Compliance, ContactSettings, Equilibrium, GritColumn, RigidWheel};
