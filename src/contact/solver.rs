//! The one interface of the contact's two solvers: the static iteration on the window's
//! compliance ([`StaticContact`], the production path) and damped explicit time stepping of
//! the whole body ([`super::ExplicitContact`], the paper's way and the reference).

use super::compliance::Compliance;
use super::iteration;
use super::law::GritLaw;
use super::settings::ContactSettings;
use super::state::{Candidate, Equilibrium};
use crate::error::Result;

/// A solver of the balanced state of the workpiece against the window grits of one wheel.
pub trait ContactSolver<L: GritLaw> {
    /// What the solver reports beside the balanced state (nothing for the static iteration,
    /// the run's figures for the explicit solver).
    type Outcome;
    /// The balanced state under `settings`.
    fn balance(&mut self, settings: &ContactSettings<L>) -> Result<(Equilibrium, Self::Outcome)>;
}

/// The static solver: the fixed-point iteration of [`iteration`] on the compliance at the
/// candidate peaks.
pub struct StaticContact<'a> {
    candidates: &'a [Candidate],
    compliance: &'a mut dyn Compliance,
}

impl<'a> StaticContact<'a> {
    /// The solver of `candidates` on a wheel of compliance `compliance`.
    pub fn new(candidates: &'a [Candidate], compliance: &'a mut dyn Compliance) -> Self {
        Self { candidates, compliance }
    }

    /// [`ContactSolver::balance`] with the iteration starting from the grit forces `initial`
    /// (one per candidate, at least 0), e.g. a balanced state for a nearby load: the same
    /// balanced state to the tolerance, in fewer iterations.
    pub fn balance_from<L: GritLaw>(
        &mut self,
        settings: &ContactSettings<L>,
        initial: &[f64],
    ) -> Result<Equilibrium> {
        iteration::solve_from(self.candidates, &mut *self.compliance, settings, initial)
    }
}

impl<L: GritLaw> ContactSolver<L> for StaticContact<'_> {
    type Outcome = ();

    /// The iteration starting from no grit force.
    fn balance(&mut self, settings: &ContactSettings<L>) -> Result<(Equilibrium, ())> {
        Ok((iteration::solve(self.candidates, &mut *self.compliance, settings)?, ()))
    }
}
