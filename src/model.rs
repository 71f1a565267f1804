//! One contact model: an ensemble of random wheels built from the parameters, and the
//! balanced state for a set of loads. This is the one entry point the front ends (CLI, FMU)
//! call.

use serde::{Deserialize, Serialize};

use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::parameters::{Loads, ModelParameters, SolverKind};
pub use crate::pipeline::{pressure_profile_positions, PRESSURE_PROFILE_HALF_WIDTH, PRESSURE_PROFILE_POINTS};
use crate::pipeline::{Factors, PackedWheel, Valid, WheelModel, WheelResult};
use crate::process::{geometric_contact_length, LoadCase};

/// The balanced state for one set of loads, averaged over the ensemble of wheels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContactOutputs {
    /// Contact length l_c, largest distance between grits in contact, ensemble mean [m].
    pub contact_length: f64,
    /// Standard deviation of l_c over the ensemble [m].
    pub contact_length_std: f64,
    /// Geometric contact length l_g = sqrt(d_s a_e) (Eq. 5) [m].
    pub geometric_contact_length: f64,
    /// Effective depth of cut a_e (Eq. 24) [m].
    pub effective_depth: f64,
    /// Maximum grit penetration delta_MAX, ensemble mean [m].
    pub peak_penetration: f64,
    /// Standard deviation of delta_MAX over the ensemble [m].
    pub peak_penetration_std: f64,
    /// Largest displacement of a surface grit from the unloaded, spun state, mean [m].
    pub deflection_max: f64,
    /// Mean displacement of the grits in contact from the unloaded, spun state [m].
    pub deflection_mean: f64,
    /// Grits in contact N_c, ensemble mean [-].
    pub contacts_mean: f64,
    /// Dynamic grain density G_dyn = N_c / (l_c b_s) (Eq. 26 with N_c) [1/m^2].
    pub grain_density: f64,
    /// Mean normal force per grit in contact [N].
    pub force_mean: f64,
    /// Largest normal force on one grit [N].
    pub force_max: f64,
    /// Apparent contact pressure F_n' / l_c [Pa].
    pub apparent_pressure: f64,
    /// Contact stiffness dF_n' / d(approach) per unit width [N/m^2].
    pub contact_stiffness: f64,
    /// Relative force residual |F - sum f_n| / F of the worst wheel [-].
    pub residual: f64,
    /// Whether every wheel of the ensemble reached the tolerance.
    pub converged: bool,
    /// Wheels that did not reach the tolerance: they are left out of every mean and standard
    /// deviation (all wheels are used, and `converged` is false, only if none converged) [-].
    pub unconverged_wheels: u32,
    /// Whether a grit penetrated beyond its spherical tip (delta > rho_s): the tip model no
    /// longer holds there and its force is capped (a warning).
    pub tip_overloaded: bool,
    /// Normal contact pressure along z, at [`pressure_profile_positions`] [Pa].
    pub pressure_profile: [f64; PRESSURE_PROFILE_POINTS],
}

/// One wheel of an ensemble built (what [`ContactModel::build_with_progress`] reports).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelBuilt {
    /// Seed of the wheel.
    pub seed: u64,
    /// Wheels built so far, this one included.
    pub built: usize,
    /// Wheels of the ensemble.
    pub total: usize,
    /// Wall time of this wheel's build [s].
    pub seconds: f64,
    /// Whether its packing came from the disk cache.
    pub packing_from_cache: bool,
    /// Whether its factorisation's products came from the cache of built wheels (then no
    /// factorisation was made).
    pub model_from_cache: bool,
}

/// An ensemble of built wheels, ready to be loaded.
#[derive(Debug, Clone)]
pub struct ContactModel {
    /// The parameters as given.
    parameters: ModelParameters,
    /// The same, resolved (`ModelParameters::resolved`): what the wheels were built and are
    /// solved with.
    resolved: Valid<ModelParameters>,
    wheels: Vec<WheelModel>,
}

impl ContactModel {
    /// Builds every wheel of the ensemble (packing, calibration, dressing, factorisation),
    /// wheel k from seed `packing.seed + k`, in parallel; the result does not depend on the
    /// number of threads. Each wheel keeps its window's compliance columns and frees its
    /// factor ([`WheelModel::release_factor`]).
    ///
    /// Packings and the factorisation's products go through the disk cache of
    /// `packing.cache` (src/packing/cache.rs, src/pipeline/model_cache.rs): a wheel built
    /// before by the same build of the code, with the same inputs, is read rather than
    /// factored again, and gives the same outputs bit for bit.
    pub fn build(parameters: &ModelParameters) -> Result<Self> {
        Self::build_with_progress(parameters, &|_| {})
    }

    /// [`ContactModel::build`] that factors every wheel, neither reading nor writing the cache
    /// of built wheels (packings still go through theirs): what a benchmark of the build
    /// times. The same model, bit for bit.
    pub fn build_factoring(parameters: &ModelParameters) -> Result<Self> {
        let given = parameters;
        let parameters = &parameters.resolved()?;
        let seeds = ensemble_seeds(parameters);
        Self::assemble(given, parameters, &seeds, &|_| {}, &|k| {
            WheelModel::build_with(parameters, seeds[k], Factors::Compute)
        })
    }

    /// [`ContactModel::build`], telling `progress` of each wheel as it is built (from the
    /// building threads, in the order they finish; the model does not depend on that order).
    pub fn build_with_progress(
        parameters: &ModelParameters,
        progress: &(dyn Fn(&WheelBuilt) + Sync),
    ) -> Result<Self> {
        let given = parameters;
        let parameters = &parameters.resolved()?;
        let seeds = ensemble_seeds(parameters);
        Self::assemble(given, parameters, &seeds, progress, &|k| {
            WheelModel::build_with(parameters, seeds[k], Factors::Cached)
        })
    }

    /// The packed wheels of the ensemble of `parameters` (wheel k from seed `packing.seed +
    /// k`), in parallel, through the disk cache: what the ensembles of one wheel with other
    /// dressings, process or contact parameters share ([`ContactModel::from_packings`]).
    /// `progress` is told each seed as its packing is ready.
    pub fn pack(parameters: &ModelParameters, progress: &(dyn Fn(u64) + Sync)) -> Result<Vec<PackedWheel>> {
        let parameters = &parameters.resolved()?;
        ensemble_seeds(parameters)
            .par_iter()
            .map(|&seed| {
                let packed = PackedWheel::pack(parameters, seed)?;
                progress(seed);
                Ok(packed)
            })
            .collect()
    }

    /// [`ContactModel::build_with_progress`] from the packings of [`ContactModel::pack`] (made
    /// from the same wheel, geometry and packing parameters and ensemble size): calibrates,
    /// dresses and factors each; the same model, bit for bit, as a build from scratch.
    pub fn from_packings(
        parameters: &ModelParameters,
        packings: &[PackedWheel],
        progress: &(dyn Fn(&WheelBuilt) + Sync),
    ) -> Result<Self> {
        let given = parameters;
        let parameters = &parameters.resolved()?;
        let seeds = ensemble_seeds(parameters);
        let matches = packings.len() == seeds.len() && packings.iter().zip(&seeds).all(|(p, s)| p.seed == *s);
        if !matches {
            return Err(Error::Usage(format!(
                "{} packings given for an ensemble of {} wheels from seed {}: one per wheel, in seed order",
                packings.len(),
                seeds.len(),
                parameters.packing.seed
            )));
        }
        Self::assemble(given, parameters, &seeds, progress, &|k| {
            WheelModel::from_packing_with(parameters, &packings[k], Factors::Cached)
        })
    }

    /// Builds wheel k of `seeds` with `build`, in parallel, and frees its factor.
    fn assemble(
        given: &ModelParameters,
        parameters: &Valid<ModelParameters>,
        seeds: &[u64],
        progress: &(dyn Fn(&WheelBuilt) + Sync),
        build: &(dyn Fn(usize) -> Result<WheelModel> + Sync),
    ) -> Result<Self> {
        let done = std::sync::atomic::AtomicUsize::new(0);
        let wheels = (0..seeds.len())
            .into_par_iter()
            .map(|k| {
                let start = std::time::Instant::now();
                let mut wheel = build(k)?;
                // The balanced states need the window's columns only: an ensemble holds no
                // factor, so that its memory does not grow with a factor per wheel.
                wheel.release_factor();
                progress(&WheelBuilt {
                    seed: seeds[k],
                    built: done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1,
                    total: seeds.len(),
                    seconds: start.elapsed().as_secs_f64(),
                    packing_from_cache: wheel.times.packing_from_cache,
                    model_from_cache: wheel.times.model_from_cache,
                });
                Ok(wheel)
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self { parameters: given.clone(), resolved: parameters.clone(), wheels })
    }

    /// The parameters the model was built from.
    pub fn parameters(&self) -> &ModelParameters {
        &self.parameters
    }

    /// The parameters the wheels were built from and are solved with: [`Self::parameters`]
    /// with the per-wheel defaults of the designation filled in (`ModelParameters::resolved`).
    pub fn resolved_parameters(&self) -> &ModelParameters {
        &self.resolved
    }

    /// The wheels of the ensemble.
    pub fn wheels(&self) -> &[WheelModel] {
        &self.wheels
    }

    /// The balanced state of every wheel for `loads`, in wheel order.
    pub fn solve_wheels(&mut self, loads: &Loads) -> Result<Vec<WheelResult>> {
        let case = loads.resolve(&self.resolved.process)?;
        self.solve_case(&case)
    }

    /// The balanced state of every wheel for `case` (resolved from the model's parameters).
    fn solve_case(&mut self, case: &LoadCase) -> Result<Vec<WheelResult>> {
        let parameters = &self.resolved;
        self.wheels
            .par_iter_mut()
            .map(|wheel| match parameters.solver.kind {
                SolverKind::Static => wheel.solve_case(parameters, case),
                SolverKind::Explicit => wheel.solve_explicit_case(parameters, case).map(|(result, _)| result),
            })
            .collect()
    }

    /// The balanced state for `loads`. A pure function of the parameters and the loads:
    /// whatever was solved before, the same loads give the same outputs, bit for bit.
    pub fn solve(&mut self, loads: &Loads) -> Result<ContactOutputs> {
        // The parameters passed validation at the build; a_e and mu are derived here, once.
        let case = loads.resolve(&self.resolved.process)?;
        let results = self.solve_case(&case)?;
        ensemble_outputs(&self.resolved, &case, &results)
    }
}

/// The seeds of the ensemble's wheels: wheel k from `packing.seed + k`.
fn ensemble_seeds(parameters: &ModelParameters) -> Vec<u64> {
    (0..parameters.ensemble.wheels as u64).map(|k| parameters.packing.seed.wrapping_add(k)).collect()
}

/// The ensemble outputs for `loads` from the results of its wheels, in wheel order (what
/// [`ContactModel::solve`] returns).
fn ensemble_outputs(
    parameters: &ModelParameters,
    case: &LoadCase,
    results: &[WheelResult],
) -> Result<ContactOutputs> {
    if results.is_empty() {
        return Err(Error::Usage("no wheel results to summarise".into()));
    }
    Ok(summarise(parameters, &case.loads, case.effective_depth, results))
}

/// Mean and sample standard deviation.
fn mean_std(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let v: Vec<f64> = values.collect();
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = if v.len() > 1 { v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0) } else { 0.0 };
    (mean, var.sqrt())
}

/// Ensemble outputs from the wheel results (means over the converged wheels, in wheel order;
/// over all of them if none converged).
fn summarise(parameters: &ModelParameters, loads: &Loads, a_e: f64, all: &[WheelResult]) -> ContactOutputs {
    let good: Vec<&WheelResult> = all.iter().filter(|r| r.equilibrium.converged).collect();
    let results: Vec<&WheelResult> = if good.is_empty() { all.iter().collect() } else { good };
    let mean = |f: &dyn Fn(&WheelResult) -> f64| mean_std(results.iter().map(|r| f(r)));
    let (contact_length, contact_length_std) = mean(&|r| r.equilibrium.contact_length);
    let (peak_penetration, peak_penetration_std) = mean(&|r| r.equilibrium.peak_penetration);
    let mut pressure_profile = [0.0; PRESSURE_PROFILE_POINTS];
    for r in &results {
        for (p, q) in pressure_profile.iter_mut().zip(&r.pressure_profile) {
            *p += q / results.len() as f64;
        }
    }
    ContactOutputs {
        contact_length,
        contact_length_std,
        geometric_contact_length: geometric_contact_length(parameters.geometry.wheel_diameter, a_e),
        effective_depth: a_e,
        peak_penetration,
        peak_penetration_std,
        deflection_max: mean(&|r| r.deflection_max).0,
        deflection_mean: mean(&|r| r.deflection_mean).0,
        contacts_mean: mean(&|r| r.equilibrium.contacts.len() as f64).0,
        grain_density: mean(&|r| r.grain_density).0,
        force_mean: mean(&|r| r.force_mean).0,
        force_max: mean(&|r| r.force_max).0,
        apparent_pressure: if contact_length > 0.0 { loads.normal_force / contact_length } else { 0.0 },
        contact_stiffness: mean(&|r| r.contact_stiffness).0,
        residual: all.iter().map(|r| r.equilibrium.residual).fold(0.0, f64::max),
        converged: all.iter().all(|r| r.equilibrium.converged),
        unconverged_wheels: all.iter().filter(|r| !r.equilibrium.converged).count() as u32,
        tip_overloaded: results.iter().any(|r| r.equilibrium.tip_overloaded),
        pressure_profile,
    }
}
