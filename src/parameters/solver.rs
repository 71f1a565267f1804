//! The equilibrium solver.

use serde::{Deserialize, Serialize};

use crate::error::Bound::*;

enumeration! {
    /// Which solver finds the balanced state.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
    pub enum SolverKind as "Solver" {
        /// Sparse factorisation of the beam network, then a small nonlinear contact problem.
        Static = (1, "static", "sparse factorisation of the beam network and a small contact problem"),
        /// Damped velocity-Verlet time stepping (the paper's way; the reference).
        Explicit = (2, "explicit", "damped velocity-Verlet time stepping (the paper's way)"),
    }
}

/// The smallest tolerance: the face level that balances the total is found to 1e-13 of it
/// (MODEL.md section 7), so below 1e-12 the iteration cannot tell a balanced state from one
/// that is not, and every solve would run to its iteration limit and end unconverged.
pub const MIN_TOLERANCE: f64 = 1e-12;

parameter_group! {
    /// The equilibrium solver (MODEL.md section 7).
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct SolverParameters in (ModelParameters.solver) {
        /// Solver. Default [`SolverKind::Static`].
        pub kind: SolverKind = SolverKind::Static
            => SOLVER_KIND "solver",
            fmi Enumeration 1060 "solver": "equilibrium solver";
        /// Relative force residual |F - sum f_n| / F at which the state counts as balanced [-],
        /// at least [`MIN_TOLERANCE`]. Default 1e-6.
        pub tolerance: f64 = 1e-6
            => TOLERANCE "tolerance", range Inclusive(MIN_TOLERANCE), Inclusive(1.0),
            fmi Real 1061 "tolerance": "relative force residual at which the state counts as balanced";
        /// Explicit solver: largest number of time steps. Default 2,000,000.
        pub max_steps: u64 = 2_000_000
            => MAX_STEPS "max_steps", range Inclusive(1.0), Unbounded,
            when |p| p.solver.kind == SolverKind::Explicit,
            fmi Integer 1062 "maxSteps": "explicit solver: largest number of time steps";
        /// Explicit solver: fraction of the critical time step used [-]. Default 0.5.
        pub time_step_fraction: f64 = 0.5
            => TIME_STEP_FRACTION "time_step_fraction", range Exclusive(0.0), Inclusive(1.0),
            when |p| p.solver.kind == SolverKind::Explicit,
            fmi Real 1063 "timeStepFraction": "explicit solver: fraction of the critical time step used";
        /// Explicit solver: global damping ratio of the lowest modes [-]. Default 0.05.
        pub damping_ratio: f64 = 0.05
            => DAMPING_RATIO "damping_ratio", range Inclusive(0.0), Inclusive(100.0),
            when |p| p.solver.kind == SolverKind::Explicit,
            fmi Real 1064 "dampingRatio": "explicit solver: global damping ratio of the lowest modes";
    }
}
