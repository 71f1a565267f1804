//! Grit-workpiece contact (paper Sections 3.4-3.4.2; MODEL.md sections 6-7): the
//! single-grit law (Shaw's hardness analogy with a viscoplastic workpiece) and the balanced
//! state of the workpiece against the surface grits, by concern:
//!
//! - [`state`]: the grits that may touch, the grits in contact, the balanced state;
//! - [`compliance`] and [`peaks`]: the wheel's compliance at the peaks and the loaded peaks;
//! - [`arc`] and [`law`]: the contact arc (Eqs. 15-17) and the grit law (Eq. 21), generic over
//!   the law through [`GritLaw`];
//! - [`settings`]: what the contact needs of the process for one load case;
//! - [`iteration`]: the static solver's fixed point, its reactions, relaxation and settling;
//! - [`solver`]: the one interface ([`ContactSolver`]) of the static ([`StaticContact`]) and
//!   the explicit ([`ExplicitContact`], on [`workpiece`]'s block) solvers.

pub mod arc;
pub mod compliance;
pub mod explicit;
pub mod iteration;
pub mod law;
pub mod peaks;
pub mod settings;
pub mod solver;
pub mod state;
pub mod workpiece;

pub use arc::ContactArc;
pub use compliance::{Compliance, GritColumn, KnownColumns, RigidWheel};
pub use explicit::ExplicitContact;
pub use iteration::{solve, solve_from};
pub use law::{GritLaw, ShawLaw};
pub use peaks::Peaks;
pub use settings::ContactSettings;
pub use solver::{ContactSolver, StaticContact};
pub use state::{Candidate, Equilibrium, GritContact};
