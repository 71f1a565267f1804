//! One contact model: an ensemble of random wheels built from the parameters, and the
//! balanced state for a set of loads. This is the one entry point the front ends (CLI, FMU)
//! call.

use rayon::prelude::*;

pub use crate::ensemble::ContactOutputs;
use crate::ensemble::{combine, summarise};
use crate::error::{Error, Result};
use crate::parameters::{Loads, ModelParameters, ResponseMode, SolverKind};
pub use crate::pipeline::{pressure_profile_positions, PRESSURE_PROFILE_HALF_WIDTH, PRESSURE_PROFILE_POINTS};
use crate::pipeline::{Factors, PackedWheel, Valid, WheelModel, WheelResult};
use crate::process::LoadCase;
use crate::response::{ResponseMap, Source};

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
    /// The arithmetic of its factor (`FactorStatistics::precision`): double when the
    /// single-precision factor failed its probe or its factorisation.
    pub precision: crate::solvers::Precision,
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
    /// The response map, once built or read (`ContactModel::response_map`).
    map: Option<std::sync::Arc<ResponseMap>>,
    /// Whether that map was read from the disk cache.
    map_from_cache: bool,
}

/// The relative step of the exact mode's derivatives: the loads move along the direction
/// until one of them has changed by 1% of its size (F_n', F_t' at least 1 N/mm, a 1 um).
const EXACT_TANGENT_STEP: f64 = 0.01;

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
                    precision: wheel.solver_statistics().precision,
                });
                Ok(wheel)
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            parameters: given.clone(),
            resolved: parameters.clone(),
            wheels,
            map: None,
            map_from_cache: false,
        })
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

    /// The response map of the ensemble over the envelope of `response` (docs/MODEL.md
    /// section 10): read from the disk cache of `packing.cache` if this build of the code made
    /// it before for the same parameters, else built from the wheels (and stored). The same map
    /// either way, bit for bit.
    pub fn response_map(&mut self) -> Result<&ResponseMap> {
        if self.map.is_none() {
            let location = crate::cache::CacheLocation::resolve(&self.resolved.packing.cache)?;
            let key = crate::response::cache::key(&self.resolved);
            let cached = match &location {
                crate::cache::CacheLocation::Directory(d) => crate::response::cache::load(d, &key),
                crate::cache::CacheLocation::Off => None,
            };
            self.map_from_cache = cached.is_some();
            let map = match cached {
                Some(map) => map,
                None => {
                    let map = ResponseMap::build(&self.resolved, &self.wheels)?;
                    if let crate::cache::CacheLocation::Directory(d) = &location {
                        // A failure to store costs the next start a rebuild, nothing else.
                        let _ = crate::response::cache::store(d, &key, &map);
                    }
                    map
                }
            };
            self.map = Some(std::sync::Arc::new(map));
        }
        // Set just above.
        Ok(self.map.as_deref().expect("the map was just set"))
    }

    /// Whether the model answers from its response map (`respond`, `tangent`): in map mode
    /// with the static solver. The map is made of static equilibria; the explicit solver, the
    /// paper's way, is chosen to check them and solves every step itself.
    pub fn answers_from_map(&self) -> bool {
        self.resolved.response.mode == ResponseMode::Map && self.resolved.solver.kind == SolverKind::Static
    }

    /// The response map if it has been built or set.
    pub fn built_response_map(&self) -> Option<&ResponseMap> {
        self.map.as_deref()
    }

    /// Uses `map` (a map of this model, e.g. from a serialised FMU state) as the model's
    /// response map; refused if it was built over another envelope or its parts do not fit
    /// together.
    pub fn set_response_map(&mut self, map: ResponseMap) -> Result<()> {
        if map.requested != self.resolved.response {
            return Err(Error::Usage(
                "the response map was built over another envelope than the model's".into(),
            ));
        }
        if !map.is_whole() {
            return Err(Error::Usage(
                "the response map's axes, surfaces and flags do not fit together".into(),
            ));
        }
        self.map = Some(std::sync::Arc::new(map));
        self.map_from_cache = false;
        Ok(())
    }

    /// Whether the response map was read from the disk cache (false when it was built, set,
    /// or not made yet).
    pub fn response_map_from_cache(&self) -> bool {
        self.map.is_some() && self.map_from_cache
    }

    /// The outputs for `loads` in the model's response mode, and where they came from: exact
    /// solves, or the map (built when first needed); in map mode, loads outside the envelope
    /// and no normal force are solved exactly, and so is every step with the explicit solver
    /// (the map is made of static equilibria).
    pub fn respond(&mut self, loads: &Loads) -> Result<(ContactOutputs, Source)> {
        let case = loads.resolve(&self.resolved.process)?;
        match self.mapped(&case)? {
            None => Ok((self.solve(loads)?, Source::Exact)),
            Some(Err(why)) => Ok((self.solve(loads)?, Source::OutsideEnvelope(why))),
            Some(Ok(map)) => Ok((map.evaluate(&self.resolved, &case), Source::Map)),
        }
    }

    /// The derivative of every Real output along the loads' `direction` at `loads` (the
    /// Real fields of the result; its flags false, its counts 0), in the model's response mode.
    /// From the map: its analytic derivative. Exact: the central difference of exact solves
    /// at loads moved along `direction` until one of them changed by [`EXACT_TANGENT_STEP`] of
    /// its size (one-sided where the step back leaves the allowed loads): a secant of the
    /// staircase, documented in docs/MODEL.md section 10.
    pub fn tangent(&mut self, loads: &Loads, direction: &Loads) -> Result<(ContactOutputs, Source)> {
        let case = loads.resolve(&self.resolved.process)?;
        let source = match self.mapped(&case)? {
            None => Source::Exact,
            Some(Err(why)) => Source::OutsideEnvelope(why),
            Some(Ok(map)) => return Ok((map.tangent(&self.resolved, &case, direction), Source::Map)),
        };
        let scale = [
            loads.normal_force.abs().max(1e3),
            loads.tangential_force.abs().max(1e3),
            loads.set_depth.abs().max(1e-6),
        ];
        let along = [direction.normal_force, direction.tangential_force, direction.set_depth];
        let reach = along.iter().zip(&scale).map(|(d, s)| d.abs() / s).fold(0.0, f64::max);
        if !(reach > 0.0 && reach.is_finite()) {
            let here = self.solve(loads)?;
            return Ok((combine(&here, &here, |_, _| 0.0), source));
        }
        let t = EXACT_TANGENT_STEP / reach;
        let moved = |s: f64| Loads {
            normal_force: loads.normal_force + s * direction.normal_force,
            tangential_force: loads.tangential_force + s * direction.tangential_force,
            set_depth: loads.set_depth + s * direction.set_depth,
        };
        let plus = self.solve(&moved(t))?;
        let (minus, span) = match self.solve(&moved(-t)) {
            Ok(minus) => (minus, 2.0 * t),
            Err(_) => (self.solve(loads)?, t),
        };
        Ok((combine(&plus, &minus, |p, m| (p - m) / span), source))
    }

    /// In map mode with a normal force, the map for `case` or why `case` lies outside it;
    /// None in exact mode or without a normal force.
    #[allow(clippy::type_complexity)]
    fn mapped(
        &mut self,
        case: &crate::process::LoadCase,
    ) -> Result<Option<std::result::Result<std::sync::Arc<ResponseMap>, String>>> {
        if !self.answers_from_map() || case.loads.normal_force == 0.0 {
            return Ok(None);
        }
        self.response_map()?;
        let map = self.map.clone().expect("the map was just built");
        Ok(Some(match map.outside(case) {
            Some(why) => Err(why),
            None => Ok(map),
        }))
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
