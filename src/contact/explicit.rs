//! The explicit contact solver (the paper's way, Sections 3.4-3.4.2): the whole body under
//! the centrifugal load and the workpiece block of [`super::workpiece`], stepped by
//! [`crate::solvers::ExplicitSolver`] from the spun state until it settles.

use nalgebra::Vector3;

use super::arc::ContactArc;
use super::law::GritLaw;
use super::settings::ContactSettings;
use super::solver::ContactSolver;
use super::state::{Balance, Candidate, Equilibrium};
use super::workpiece::{LoadedGrit, WorkpieceLoad};
use crate::body::{offset_displacement, Body};
use crate::error::Result;
use crate::solvers::{ExplicitOutcome, ExplicitSettings, ExplicitSolver};

/// Time steps of the force ramp (paper Section 3.4: the force is ramped for dynamic
/// stability) [-].
const RAMP_STEPS: f64 = 2000.0;

/// Mass of the workpiece block in mean surface-grit masses. The block's mass does not change
/// the balanced state; this one keeps its period near the grits' [-].
const BLOCK_MASS_IN_GRITS: f64 = 100.0;

/// The explicit solver of one wheel's contact.
pub struct ExplicitContact<'a> {
    solver: ExplicitSolver,
    grits: &'a [LoadedGrit],
    candidates: &'a [Candidate],
    centrifugal: &'a [f64],
    spin: &'a [f64],
    damping: f64,
}

impl<'a> ExplicitContact<'a> {
    /// The solver of the window grits `grits` of `body` (their spun, unloaded `candidates`
    /// in the same order), under the `centrifugal` load (6 per element [N, N m]) from its
    /// spun state `spin` (6 per element [m, rad]), with the time stepping of `settings` and
    /// the contact damping ratio `damping` (Eq. 22) [-].
    pub(crate) fn new(
        body: &Body,
        grits: &'a [LoadedGrit],
        candidates: &'a [Candidate],
        centrifugal: &'a [f64],
        spin: &'a [f64],
        settings: ExplicitSettings,
        damping: f64,
    ) -> Result<Self> {
        Ok(Self {
            solver: ExplicitSolver::new(body, settings)?,
            grits,
            candidates,
            centrifugal,
            spin,
            damping,
        })
    }
}

impl<L: GritLaw> ContactSolver<L> for ExplicitContact<'_> {
    type Outcome = ExplicitOutcome;

    /// From the spun state with the workpiece almost touching, the force ramped over
    /// RAMP_STEPS stable time steps.
    fn balance(&mut self, settings: &ContactSettings<L>) -> Result<(Equilibrium, ExplicitOutcome)> {
        let grits = self.grits;
        let grit_mass = grits.iter().map(|g| g.mass).sum::<f64>() / grits.len().max(1) as f64;
        let ramp = RAMP_STEPS * self.solver.stable_time_step();
        let mut load = WorkpieceLoad::new(
            grits,
            self.candidates,
            settings,
            self.centrifugal,
            self.damping,
            BLOCK_MASS_IN_GRITS * grit_mass,
            ramp,
            self.spin,
        );
        let outcome = self.solver.run(&mut load, Some(self.spin))?;
        let (forces, penetrations, peaks) = load.reactions();
        let relative: Vec<f64> = outcome.displacement.iter().zip(self.spin).map(|(u, s)| u - s).collect();
        let displacement: Vec<Vector3<f64>> =
            grits.iter().map(|g| offset_displacement(&relative, g.element, &g.offset)).collect();
        let deepest = ContactArc::new(self.candidates, peaks, settings)?.deepest_level();
        let residual = outcome.residual.max(
            (load.carried - settings.slice_normal_force).abs()
                / settings.slice_normal_force.max(f64::MIN_POSITIVE),
        );
        let cutting_arc: Vec<bool> = peaks.z.iter().map(|&z| z > 0.0).collect();
        let balance = Balance {
            face: load.face,
            peak_penetration: deepest - load.face,
            z: &peaks.z,
            forces,
            penetrations,
            cutting_arc: &cutting_arc,
            displacement,
            residual,
            iterations: outcome.steps as usize,
            converged: outcome.converged,
        };
        let state = Equilibrium::report(balance, self.candidates, &settings.law);
        Ok((state, outcome))
    }
}
