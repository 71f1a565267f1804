//! Grit-workpiece contact: the single-grit law (Shaw's hardness analogy with a viscoplastic
//! workpiece) and the balanced state of the workpiece against the surface grits.

pub mod equilibrium;
pub mod law;
pub mod workpiece;

pub use equilibrium::{
    Candidate, Compliance, ContactArc, ContactSettings, Equilibrium, GritColumn, Peaks, RigidWheel,
};
