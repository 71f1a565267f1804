//! Damped explicit time integration to the balanced state (MODEL.md Section 7, "explicit
//! DEM", the reference solver).
//!
//! - Velocity Verlet on all six DOFs per element. The elements are spheres (isotropic inertia
//!   I = 2/5 m R²), so Euler's equations reduce to I dω/dt = M with no gyroscopic term, and
//!   under the small-rotation (linear) beam the rotation vector integrates like a
//!   translation. The internal force is exactly K u (the same beam as the static solver).
//! - Stable time step: Δt = fraction × 2/ω_bound, with ω_bound² the largest Gershgorin row
//!   sum of M^-1/2 K M^-1/2 (per element, translational and rotational rows, from the beams'
//!   12×12 matrices), a guaranteed upper bound of the highest natural frequency.
//! - Damping: mass-proportional viscous damping c = 2 ζ ω₀ (force −c m v, moment −c I ω),
//!   with ω₀ estimated on the fly as the Rayleigh quotient ω₀² = uᵀKu / uᵀMu of the current
//!   displacement (Underwood's adaptive dynamic relaxation), or fixed by the caller. It
//!   damps every mode at the same rate ζ ω₀ and vanishes at rest, so it does not move the
//!   equilibrium. The damping term is integrated trapezoidally (unconditionally stable).
//! - Balanced when ‖K u − f_ext‖ / max(‖f_ext‖, ‖K u‖) < tolerance over the free DOFs, the
//!   kinetic energy is below a fraction of the strain energy, and the load says it is settled.

use std::time::Instant;

use rayon::prelude::*;

use super::{beam_stiffnesses, check_dof_vector, BeamNetwork};
use crate::body::{Body, DOFS_PER_ELEMENT};
use crate::error::{check_positive, check_range, Error, Result};
use crate::parameters::field::{DAMPING_RATIO, TIME_STEP_FRACTION, TOLERANCE};

/// DOFs per task of the per-DOF loops of a time step: fixed, so that the balance sums run in
/// the same order whatever the thread count.
const DOFS_PER_TASK: usize = 6 * 1024;

/// Loads applied by the caller at every step (e.g. the contact model, with its own state).
pub trait ExternalLoad: Send {
    /// Writes the external generalized forces (6 per element, overwrite `out`) for the current
    /// displacement and velocity; may advance its own internal state by `dt`.
    /// The velocity passed is the half-step velocity v(t - Δt/2) of velocity Verlet; the
    /// first call has `dt` = 0 and zero velocity.
    fn forces(&mut self, displacement: &[f64], velocity: &[f64], dt: f64, out: &mut [f64]);
    /// Whether the load's own state is settled too (e.g. workpiece at rest); default true.
    fn settled(&self) -> bool {
        true
    }
}

/// A constant load vector (6 per element) as an [`ExternalLoad`].
#[derive(Debug, Clone, PartialEq)]
pub struct ConstantLoad(pub Vec<f64>);

impl ExternalLoad for ConstantLoad {
    fn forces(&mut self, _displacement: &[f64], _velocity: &[f64], _dt: f64, out: &mut [f64]) {
        // A vector of the wrong length yields NaN, which `run` reports as an error.
        if self.0.len() == out.len() {
            out.copy_from_slice(&self.0);
        } else {
            out.fill(f64::NAN);
        }
    }
}

/// Tunables of the explicit solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExplicitSettings {
    /// Fraction of the critical step 2/ω_bound used as the time step [-]; default 0.9.
    /// (ω_bound is an upper bound, so up to 1 is stable.)
    pub time_step_fraction: f64,
    /// Damping ratio ζ of the fundamental-mode estimate ω₀ [-]; default 1 (critical).
    pub damping_ratio: f64,
    /// Step limit; the run stops unconverged there [-]; default 1,000,000.
    pub max_steps: u64,
    /// Relative force residual ‖K u − f_ext‖ / ‖f_ext‖ for balance [-]; default 1e-6.
    pub tolerance: f64,
    /// Kinetic energy over strain energy (½ uᵀKu) for rest [-]; default 1e-10.
    pub kinetic_energy_tolerance: f64,
    /// ω₀ [rad/s] for the damping; `None` (default) estimates it adaptively (Rayleigh).
    pub fundamental_angular_frequency: Option<f64>,
}

impl Default for ExplicitSettings {
    fn default() -> Self {
        Self {
            time_step_fraction: 0.9,
            damping_ratio: 1.0,
            max_steps: 1_000_000,
            tolerance: 1e-6,
            kinetic_energy_tolerance: 1e-10,
            fundamental_angular_frequency: None,
        }
    }
}

/// Result of [`ExplicitSolver::run`].
#[derive(Debug, Clone, PartialEq)]
pub struct ExplicitOutcome {
    /// Final displacements, 6 per element [m, rad].
    pub displacement: Vec<f64>,
    /// Time steps taken.
    pub steps: u64,
    /// Final relative residual ‖K u − f_ext‖ / max(‖f_ext‖, ‖K u‖) [-].
    pub residual: f64,
    /// Final kinetic energy [J].
    pub kinetic_energy: f64,
    /// Whether the balance criteria were all met.
    pub converged: bool,
    /// Wall time of the time stepping [s].
    pub seconds: f64,
    /// Simulated time [s].
    pub simulated_time: f64,
    /// Beams × steps / seconds: whole steps (elements and load included) per wall second.
    pub bond_updates_per_second: f64,
}

/// Explicit solver for one body: precomputed beam kernels, per-DOF masses and work arrays.
#[derive(Debug, Clone)]
pub struct ExplicitSolver {
    settings: ExplicitSettings,
    network: BeamNetwork,
    /// Mass (translational DOFs) or inertia (rotational), 0 for clamped elements.
    mass: Vec<f64>,
    /// 1 / mass, 0 for clamped elements.
    inverse_mass: Vec<f64>,
    time_step: f64,
    critical_time_step: f64,
    displacement: Vec<f64>,
    velocity: Vec<f64>,
    internal: Vec<f64>,
    external: Vec<f64>,
}

impl ExplicitSolver {
    /// Prepares the beams, masses and the stable time step. Errors on an inconsistent body,
    /// a non-positive mass or inertia of a free element, or out-of-range settings.
    pub fn new(body: &Body, settings: ExplicitSettings) -> Result<Self> {
        // The fields that come from SolverParameters report under their parameter's field.
        TIME_STEP_FRACTION.check(settings.time_step_fraction)?;
        DAMPING_RATIO.check(settings.damping_ratio)?;
        TOLERANCE.positive(settings.tolerance, 1.0)?;
        check_range("kinetic_energy_tolerance", settings.kinetic_energy_tolerance, 0.0, 1.0)?;
        if let Some(omega) = settings.fundamental_angular_frequency {
            check_positive("fundamental_angular_frequency_rad_per_s", omega, f64::MAX)?;
        }
        let network = BeamNetwork::new(body)?;
        let d = DOFS_PER_ELEMENT;
        let dofs = body.dofs();
        let mut mass = vec![0.0; dofs];
        let mut inverse_mass = vec![0.0; dofs];
        for i in 0..body.len() {
            if body.clamped[i] {
                continue;
            }
            let m = check_positive("element_mass_kg", body.masses[i], f64::MAX)?;
            let inertia = check_positive("element_inertia_kg_m2", body.inertias[i], f64::MAX)?;
            for p in 0..d {
                let value = if p < 3 { m } else { inertia };
                mass[d * i + p] = value;
                inverse_mass[d * i + p] = 1.0 / value;
            }
        }
        // Gershgorin: ω_max² ≤ max_i Σ_j |K_ij| / sqrt(m_i m_j) over the free DOFs.
        let mut row_sums = vec![0.0; dofs];
        for stiffness in beam_stiffnesses(body) {
            let (ends, k) = stiffness?;
            for (alpha, &ea) in ends.iter().enumerate() {
                for p in 0..d {
                    let row = d * ea + p;
                    if inverse_mass[row] == 0.0 {
                        continue;
                    }
                    let mut sum = 0.0;
                    for (beta, &eb) in ends.iter().enumerate() {
                        for q in 0..d {
                            let column = d * eb + q;
                            sum += k[(d * alpha + p, d * beta + q)].abs()
                                * (inverse_mass[row] * inverse_mass[column]).sqrt();
                        }
                    }
                    row_sums[row] += sum;
                }
            }
        }
        let omega_bound_squared = row_sums.iter().copied().fold(0.0, f64::max);
        if !(omega_bound_squared > 0.0 && omega_bound_squared.is_finite()) {
            return Err(Error::Solver(
                "no free element is held by a beam: no time step can be derived".into(),
            ));
        }
        let critical_time_step = 2.0 / omega_bound_squared.sqrt();
        Ok(Self {
            settings,
            network,
            mass,
            inverse_mass,
            time_step: settings.time_step_fraction * critical_time_step,
            critical_time_step,
            displacement: vec![0.0; dofs],
            velocity: vec![0.0; dofs],
            internal: vec![0.0; dofs],
            external: vec![0.0; dofs],
        })
    }

    /// The time step used: `time_step_fraction` × the critical step [s].
    pub fn stable_time_step(&self) -> f64 {
        self.time_step
    }

    /// The critical step 2/ω_bound (Gershgorin bound of the highest frequency) [s].
    pub fn critical_time_step(&self) -> f64 {
        self.critical_time_step
    }

    /// Number of degrees of freedom (6 per element).
    pub fn dofs(&self) -> usize {
        self.mass.len()
    }

    /// Integrates from `initial` displacements (zero when `None`; clamped entries set to 0)
    /// and zero velocity until balanced or `max_steps`. The time loop runs on a thread of the
    /// rayon pool, so that the beam loop of every step is shared out without a hand-over from
    /// the caller's thread (same results with any number of threads).
    pub fn run(&mut self, load: &mut dyn ExternalLoad, initial: Option<&[f64]>) -> Result<ExplicitOutcome> {
        rayon::scope(|_| self.run_on_this_thread(load, initial))
    }

    fn run_on_this_thread(
        &mut self,
        load: &mut dyn ExternalLoad,
        initial: Option<&[f64]>,
    ) -> Result<ExplicitOutcome> {
        let dofs = self.dofs();
        match initial {
            Some(u0) => {
                check_dof_vector("initial_displacement_m", u0, dofs)?;
                for ((u, &value), &w) in self.displacement.iter_mut().zip(u0).zip(&self.inverse_mass) {
                    *u = if w > 0.0 { value } else { 0.0 };
                }
            }
            None => self.displacement.fill(0.0),
        }
        self.velocity.fill(0.0);
        let dt = self.time_step;
        let half = 0.5 * dt;
        let settings = self.settings;
        let ke_tolerance = settings.kinetic_energy_tolerance;
        // ζ ω₀ Δt at most 1 keeps the explicit half of the damping term from reversing v.
        let max_damping = 1.0 / half;
        let mut damping = settings
            .fundamental_angular_frequency
            .map_or(0.0, |omega| (2.0 * settings.damping_ratio * omega).min(max_damping));

        load.forces(&self.displacement, &self.velocity, 0.0, &mut self.external);
        check_external(&self.external, dofs)?;
        self.network.apply_parallel(&self.displacement, &mut self.internal);
        let mut norms = self.norms();
        let start = Instant::now();
        let mut steps = 0u64;
        let mut converged = norms.balanced(ke_tolerance, settings.tolerance) && load.settled();
        while !converged && steps < settings.max_steps {
            // First half kick (damping explicit) and drift.
            self.velocity
                .par_chunks_mut(DOFS_PER_TASK)
                .zip(self.displacement.par_chunks_mut(DOFS_PER_TASK))
                .zip(self.external.par_chunks(DOFS_PER_TASK))
                .zip(self.internal.par_chunks(DOFS_PER_TASK))
                .zip(self.inverse_mass.par_chunks(DOFS_PER_TASK))
                .for_each(|((((velocity, displacement), external), internal), inverse_mass)| {
                    for i in 0..velocity.len() {
                        let (w, v) = (inverse_mass[i], velocity[i]);
                        let v_half = v + half * ((external[i] - internal[i]) * w - damping * v);
                        velocity[i] = v_half;
                        displacement[i] += dt * v_half;
                    }
                });
            load.forces(&self.displacement, &self.velocity, dt, &mut self.external);
            self.network.apply_parallel(&self.displacement, &mut self.internal);
            // Second half kick, damping implicit: v (1 + c Δt/2) = v_half + Δt/2 r / m.
            // The balance sums are gathered in the same pass, per task, then added in task
            // order (the same sums whatever the thread count).
            let implicit = 1.0 / (1.0 + half * damping);
            let partial: Vec<Norms> = self
                .velocity
                .par_chunks_mut(DOFS_PER_TASK)
                .zip(self.displacement.par_chunks(DOFS_PER_TASK))
                .zip(self.external.par_chunks(DOFS_PER_TASK))
                .zip(self.internal.par_chunks(DOFS_PER_TASK))
                .zip(self.mass.par_chunks(DOFS_PER_TASK).zip(self.inverse_mass.par_chunks(DOFS_PER_TASK)))
                .map(|((((velocity, displacement), external), internal), (mass, inverse_mass))| {
                    let mut norms = Norms::default();
                    for i in 0..velocity.len() {
                        let (k, f) = (internal[i], external[i]);
                        let v = (velocity[i] + half * (f - k) * inverse_mass[i]) * implicit;
                        velocity[i] = v;
                        norms.add(mass[i], displacement[i], v, k, f);
                    }
                    norms
                })
                .collect();
            norms = Norms::default();
            for part in &partial {
                norms.merge(part);
            }
            steps += 1;
            if settings.fundamental_angular_frequency.is_none() && norms.modal_mass > 0.0 {
                let omega_squared = (norms.work / norms.modal_mass).max(0.0);
                damping = (2.0 * settings.damping_ratio * omega_squared.sqrt()).min(max_damping);
            }
            converged = norms.balanced(ke_tolerance, settings.tolerance) && load.settled();
        }
        let seconds = start.elapsed().as_secs_f64();
        check_external(&self.external, dofs)?;
        if !norms.kinetic.is_finite() {
            return Err(Error::Solver(format!(
                "explicit integration diverged after {steps} steps (time step {dt} s)"
            )));
        }
        let bond_updates = self.network.kernels.len() as f64 * steps as f64;
        Ok(ExplicitOutcome {
            displacement: self.displacement.clone(),
            steps,
            residual: norms.residual(),
            kinetic_energy: norms.kinetic,
            converged,
            seconds,
            simulated_time: steps as f64 * dt,
            bond_updates_per_second: if seconds > 0.0 { bond_updates / seconds } else { 0.0 },
        })
    }

    /// Residual, energies and Rayleigh-quotient sums over the free DOFs.
    fn norms(&self) -> Norms {
        let mut n = Norms::default();
        for i in 0..self.mass.len() {
            n.add(self.mass[i], self.displacement[i], self.velocity[i], self.internal[i], self.external[i]);
        }
        n
    }
}

/// Sums over the free DOFs used for the stopping test and the damping estimate.
#[derive(Debug, Clone, Copy, Default)]
struct Norms {
    residual_squared: f64,
    external_squared: f64,
    internal_squared: f64,
    kinetic: f64,
    /// uᵀ K u = twice the strain energy.
    work: f64,
    /// uᵀ M u.
    modal_mass: f64,
}

impl Norms {
    /// Adds one DOF of mass (or inertia) `m` (0 when clamped), displacement `u`, velocity `v`,
    /// internal force `k` = (K u)_i and external force `f`.
    #[inline(always)]
    fn add(&mut self, m: f64, u: f64, v: f64, k: f64, f: f64) {
        let free = if m > 0.0 { 1.0 } else { 0.0 };
        let r = (k - f) * free;
        self.residual_squared += r * r;
        self.external_squared += f * f * free;
        self.internal_squared += k * k * free;
        self.kinetic += 0.5 * m * v * v;
        self.work += u * k * free;
        self.modal_mass += m * u * u;
    }

    /// Adds the sums of another set of DOFs.
    fn merge(&mut self, other: &Norms) {
        self.residual_squared += other.residual_squared;
        self.external_squared += other.external_squared;
        self.internal_squared += other.internal_squared;
        self.kinetic += other.kinetic;
        self.work += other.work;
        self.modal_mass += other.modal_mass;
    }

    fn residual(&self) -> f64 {
        let scale = self.external_squared.max(self.internal_squared);
        if scale > 0.0 {
            (self.residual_squared / scale).sqrt()
        } else {
            0.0
        }
    }

    fn balanced(&self, ke_tolerance: f64, tolerance: f64) -> bool {
        let strain = 0.5 * self.work;
        self.residual() < tolerance && (self.kinetic == 0.0 || self.kinetic <= ke_tolerance * strain)
    }
}

/// The load must fill 6 finite values per element.
fn check_external(values: &[f64], dofs: usize) -> Result<()> {
    check_dof_vector("external_forces_n", values, dofs)
}
