//! Solve: a dressed wheel factored and spun ([`WheelModel`]), then balanced against the
//! workpiece for a set of loads (static iteration on the window's compliance columns, or
//! explicit time stepping).

use std::time::Instant;

use nalgebra::Vector3;

use super::build::{BodyReport, BuildTimes, DressedWheel, PackedWheel};
use super::model_cache;
use super::result::WheelResult;
use super::{IntoValid, Valid};
use crate::body::{add_offset_force, offset_displacement, Body, DOFS_PER_ELEMENT};
use crate::cache::CacheLocation;
use crate::contact::workpiece::LoadedGrit;
use crate::contact::{
    Candidate, ContactSettings, ContactSolver, Equilibrium, ExplicitContact, GritColumn, KnownColumns,
    ShawLaw, StaticContact,
};
use crate::dressing::{self, DressingOutcome};
use crate::error::{Error, Result};
use crate::geometry::{Slice, WINDOW_GUARD, WINDOW_HALF_LENGTH};
use crate::parameters::field::NORMAL_FORCE;
use crate::parameters::{Loads, ModelParameters};
use crate::process::{self, LoadCase};
use crate::solvers::{ExplicitOutcome, ExplicitSettings, Precision, StaticSolver};
use crate::wheel::properties::WheelProperties;

/// Relative load step of the central secant that gives the contact stiffness [-]. Wide
/// enough to span the force a grit entering the cutting band takes at once (there the local
/// stiffness is unbounded), so that the figure is the contact's, not one grit's.
const STIFFNESS_STEP: f64 = 0.1;

/// Where a build takes its factorisation's products from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Factors {
    /// Factor the stiffness (what [`WheelModel::build`] and the timing tools do).
    Compute,
    /// From the cache of built wheels (`model_cache`) when it has them, else factor and store
    /// them there (what the ensembles of [`crate::model::ContactModel`] do).
    Cached,
}

/// One built, dressed and spun wheel.
#[derive(Debug, Clone)]
pub struct WheelModel {
    /// Seed of this wheel.
    pub seed: u64,
    /// Bulk properties from the designation.
    pub properties: WheelProperties,
    /// The slice.
    pub slice: Slice,
    /// The dressed body.
    pub body: Body,
    /// What dressing did, with the surface grits.
    pub dressing: DressingOutcome,
    /// What the packing built.
    pub report: BodyReport,
    /// The window grits (indices into `dressing.grits`), by increasing z.
    pub window: Vec<usize>,
    /// The window grits in the spun, unloaded wheel.
    pub candidates: Vec<Candidate>,
    /// Largest displacement of a window grit peak under the centrifugal load alone [m].
    pub spin_deflection: f64,
    /// Centrifugal load, 6 per element [N, N m].
    centrifugal: Vec<f64>,
    /// Spun state: displacement under the centrifugal load, 6 per element [m, rad].
    spin: Vec<f64>,
    /// The factored stiffness, until [`WheelModel::release_factor`]: the contact iteration
    /// needs only the window's columns; a whole displacement field needs the factor (it is
    /// then factored again).
    solver: Option<std::sync::Arc<StaticSolver>>,
    /// Figures of the factorisation made at the build; for a wheel read from the cache of
    /// built wheels, those of the build that wrote the entry (its sizes are this wheel's, its
    /// seconds that build's).
    statistics: crate::solvers::FactorStatistics,
    /// The compliance column of every window grit (from the factor's trailing block).
    columns: Vec<GritColumn>,
    /// Wall times of the build's stages.
    pub times: BuildTimes,
}

impl WheelModel {
    /// Builds wheel number `seed` of `parameters`: packs, bonds, calibrates, dresses, factors
    /// the stiffness and solves the spun state.
    pub fn build(parameters: &impl IntoValid, seed: u64) -> Result<Self> {
        Self::build_with(&*parameters.valid()?, seed, Factors::Compute)
    }

    /// [`WheelModel::build`], with the factorisation's products from `factors`.
    pub(crate) fn build_with(
        parameters: &Valid<ModelParameters>,
        seed: u64,
        factors: Factors,
    ) -> Result<Self> {
        Self::from_packing_with(parameters, &PackedWheel::pack(parameters, seed)?, factors)
    }

    /// [`WheelModel::build`] from a packed wheel (shared by the dressings of one wheel and
    /// seed): calibrates, dresses, factors and spins it.
    pub fn from_packing(parameters: &impl IntoValid, packed: &PackedWheel) -> Result<Self> {
        Self::from_packing_with(&*parameters.valid()?, packed, Factors::Compute)
    }

    /// [`WheelModel::from_packing`], with the factorisation's products from `factors`.
    pub(crate) fn from_packing_with(
        parameters: &Valid<ModelParameters>,
        packed: &PackedWheel,
        factors: Factors,
    ) -> Result<Self> {
        let dressed = DressedWheel::from_packing(parameters, packed)?;
        Self::from_dressed_with(parameters, packed.seed, dressed, factors, Precision::Single)
    }

    /// [`WheelModel::build`] from a dressed wheel: factors and spins it.
    pub fn from_dressed(parameters: &impl IntoValid, seed: u64, dressed: DressedWheel) -> Result<Self> {
        Self::from_dressed_with(&*parameters.valid()?, seed, dressed, Factors::Compute, Precision::Single)
    }

    /// [`WheelModel::from_dressed`] with the factor's values in `precision`: every build
    /// factors in single precision (`solvers::factor`); `Precision::Double` is its reference,
    /// what the proof of docs/MODEL.md section 7 compares it with.
    pub fn from_dressed_with_precision(
        parameters: &impl IntoValid,
        seed: u64,
        dressed: DressedWheel,
        precision: Precision,
    ) -> Result<Self> {
        Self::from_dressed_with(&*parameters.valid()?, seed, dressed, Factors::Compute, precision)
    }

    /// [`WheelModel::from_dressed`], with the factorisation's products from `factors`, a
    /// factor computed in `precision`.
    fn from_dressed_with(
        parameters: &Valid<ModelParameters>,
        seed: u64,
        dressed: DressedWheel,
        factors: Factors,
        precision: Precision,
    ) -> Result<Self> {
        let DressedWheel { properties, slice, body, dressing, report, mut times } = dressed;

        let mut window: Vec<usize> = (0..dressing.grits.len())
            .filter(|&g| dressing.grits[g].peak.z.abs() <= WINDOW_HALF_LENGTH)
            .collect();
        window.sort_by(|&a, &b| dressing.grits[a].peak.z.total_cmp(&dressing.grits[b].peak.z));

        // Spun state (Eq. 23): f = m omega^2 r, radial from the wheel axis.
        let v_s = parameters.process.cutting_speed;
        let omega = process::wheel_angular_speed(v_s, 2.0 * slice.radius);
        let mut centrifugal = vec![0.0; body.dofs()];
        for (i, (p, m)) in body.positions.iter().zip(&body.masses).enumerate() {
            let radial = Vector3::new(0.0, p.y + slice.radius, p.z);
            let f = m * omega * omega * radial;
            centrifugal[DOFS_PER_ELEMENT * i..DOFS_PER_ELEMENT * i + 3].copy_from_slice(f.as_slice());
        }

        // The cache gives the products that the factorisation would give, bit for bit, or nothing.
        let window_grits: Vec<&dressing::Grit> = window.iter().map(|&g| &dressing.grits[g]).collect();
        let cache = match factors {
            Factors::Compute => None,
            Factors::Cached => match CacheLocation::resolve(&parameters.packing.cache)? {
                CacheLocation::Directory(d) => {
                    Some((d, model_cache::key(&body, &window_grits, &centrifugal)))
                }
                CacheLocation::Off => None,
            },
        };
        let start = Instant::now();
        let cached =
            cache.as_ref().and_then(|(dir, key)| model_cache::load(dir, key, body.dofs(), window.len()));
        let (products, solver) = match cached {
            Some(products) => {
                times.factor_s = start.elapsed().as_secs_f64();
                times.model_from_cache = true;
                (products, None)
            }
            None => {
                let (products, solver) =
                    factor_products(&body, &window_grits, &centrifugal, precision, &mut times)?;
                if let Some((dir, key)) = &cache {
                    // A cache that cannot be written costs the next build its factorisation again.
                    let _ = model_cache::store(dir, key, &products);
                }
                (products, Some(std::sync::Arc::new(solver)))
            }
        };
        let model_cache::FactorProducts { statistics, spin, columns } = products;

        let mut spin_deflection = 0.0f64;
        let candidates: Vec<Candidate> = window
            .iter()
            .map(|&g| {
                let grit = &dressing.grits[g];
                let moved = offset_displacement(&spin, grit.element as usize, &grit.peak_offset);
                spin_deflection = spin_deflection.max(moved.norm());
                Candidate { peak: grit.peak + moved, depth: grit.depth, sharpness: grit.sharpness }
            })
            .collect();
        Ok(Self {
            seed,
            properties,
            slice,
            body,
            dressing,
            report,
            window,
            candidates,
            spin_deflection,
            centrifugal,
            spin,
            statistics,
            solver,
            columns,
            times,
        })
    }

    /// The compliance columns of the window grits, in the order of `window`.
    pub fn window_columns(&self) -> &[GritColumn] {
        &self.columns
    }

    /// Figures of the factorised stiffness (sizes, memory, times).
    pub fn solver_statistics(&self) -> &crate::solvers::FactorStatistics {
        &self.statistics
    }

    /// Frees the factored stiffness (most of a wheel's memory: 90-240 MiB in single precision). Balanced states
    /// need only the window's compliance columns, kept; [`WheelModel::loaded_displacement`]
    /// factors the stiffness again (the same factor, bit for bit).
    pub fn release_factor(&mut self) {
        self.solver = None;
    }

    /// The centrifugal load, 6 per element [N, N m].
    pub fn centrifugal_load(&self) -> &[f64] {
        &self.centrifugal
    }

    /// The contact settings of `loads` for this wheel (Eqs. 18, 19, 24, 27).
    pub fn contact_settings(&self, parameters: &impl IntoValid, loads: &Loads) -> Result<ContactSettings> {
        let parameters = &*parameters.valid()?;
        self.settings_for(parameters, &loads.resolve(&parameters.process)?)
    }

    /// The contact settings of `case` for this wheel.
    fn settings_for(&self, parameters: &Valid<ModelParameters>, case: &LoadCase) -> Result<ContactSettings> {
        let c = &parameters.contact;
        let p = &parameters.process;
        let yield_stress = c.yield_stress.unwrap_or_else(|| process::johnson_cook(&c.johnson_cook));
        let a_e = case.effective_depth;
        let chip = match p.max_uncut_chip_thickness {
            Some(h) => h,
            None => process::max_uncut_chip_thickness(
                p.grit_spacing.ok_or_else(|| Error::unresolved("process.grit_spacing"))?,
                p.work_speed,
                p.cutting_speed,
                a_e,
                2.0 * self.slice.radius,
            ),
        };
        Ok(ContactSettings {
            slice_normal_force: case.loads.normal_force * self.slice.width,
            force_ratio: case.force_ratio,
            law: ShawLaw::new(yield_stress, case.force_ratio, c.shaw_factor),
            effective_depth: a_e,
            max_uncut_chip_thickness: chip,
            cutting_arc: c.cutting_arc,
            peak_depth: c.peak_depth,
            tolerance: parameters.solver.tolerance,
            max_iterations: 2000,
        })
    }

    /// The balanced state of this wheel under `loads` (static solver).
    pub fn solve(&mut self, parameters: &impl IntoValid, loads: &Loads) -> Result<WheelResult> {
        let parameters = &*parameters.valid()?;
        self.solve_case(parameters, &loads.resolve(&parameters.process)?)
    }

    /// [`WheelModel::solve`] for a load case.
    pub(crate) fn solve_case(
        &mut self,
        parameters: &Valid<ModelParameters>,
        case: &LoadCase,
    ) -> Result<WheelResult> {
        let settings = self.settings_for(parameters, case)?;
        let state = self.equilibrium(&settings, None)?;
        let stiffness = if settings.slice_normal_force > 0.0 {
            // The two neighbouring states start from the balanced one, scaled.
            let mut forces = vec![0.0; self.candidates.len()];
            for c in &state.contacts {
                forces[c.candidate] = c.force;
            }
            let near = |factor: f64| {
                let start: Vec<f64> = forces.iter().map(|f| f * factor).collect();
                let near =
                    ContactSettings { slice_normal_force: settings.slice_normal_force * factor, ..settings };
                self.equilibrium(&near, Some(&start))
            };
            let plus = near(1.0 + STIFFNESS_STEP)?;
            let minus = near(1.0 - STIFFNESS_STEP)?;
            2.0 * STIFFNESS_STEP * case.loads.normal_force / (minus.face - plus.face)
        } else {
            0.0
        };
        Ok(WheelResult::from_equilibrium(state, stiffness, self.slice.width))
    }

    /// The balanced state of `case` (static solver) without its contact stiffness (0): one
    /// equilibrium instead of three, what the response map's design takes (`response`).
    pub(crate) fn balance(
        &self,
        parameters: &Valid<ModelParameters>,
        case: &LoadCase,
    ) -> Result<WheelResult> {
        let settings = self.settings_for(parameters, case)?;
        Ok(WheelResult::from_equilibrium(self.equilibrium(&settings, None)?, 0.0, self.slice.width))
    }

    /// The balanced state of this wheel under `loads` by damped explicit time stepping (the
    /// paper's way), from the spun state with the workpiece almost touching. The contact
    /// stiffness is taken from the static solver.
    pub fn solve_explicit(
        &mut self,
        parameters: &impl IntoValid,
        loads: &Loads,
    ) -> Result<(WheelResult, ExplicitOutcome)> {
        let parameters = &*parameters.valid()?;
        self.solve_explicit_case(parameters, &loads.resolve(&parameters.process)?)
    }

    /// [`WheelModel::solve_explicit`] for a load case.
    pub(crate) fn solve_explicit_case(
        &mut self,
        parameters: &Valid<ModelParameters>,
        case: &LoadCase,
    ) -> Result<(WheelResult, ExplicitOutcome)> {
        let settings = self.settings_for(parameters, case)?;
        let solver_parameters = &parameters.solver;
        let time_stepping = ExplicitSettings {
            time_step_fraction: solver_parameters.time_step_fraction,
            damping_ratio: solver_parameters.damping_ratio,
            max_steps: solver_parameters.max_steps,
            tolerance: solver_parameters.tolerance,
            ..ExplicitSettings::default()
        };
        let grits: Vec<LoadedGrit> = self
            .window
            .iter()
            .map(|&g| {
                let grit = &self.dressing.grits[g];
                LoadedGrit {
                    element: grit.element as usize,
                    peak: grit.peak,
                    offset: grit.peak_offset,
                    mass: self.body.masses[grit.element as usize],
                }
            })
            .collect();
        let (state, outcome) = ExplicitContact::new(
            &self.body,
            &grits,
            &self.candidates,
            &self.centrifugal,
            &self.spin,
            time_stepping,
            parameters.contact.damping,
        )?
        .balance(&settings)?;
        let state = self.within_guard(&settings, state)?;
        let stiffness = self.solve_case(parameters, case)?.contact_stiffness;
        Ok((WheelResult::from_equilibrium(state, stiffness, self.slice.width), outcome))
    }

    /// The whole displacement field (6 per element) of the balanced state under `loads`,
    /// spin included: one more solve with the grit forces of the balanced state.
    pub fn loaded_displacement(&mut self, parameters: &ModelParameters, loads: &Loads) -> Result<Vec<f64>> {
        let settings = self.contact_settings(parameters, loads)?;
        let state = self.equilibrium(&settings, None)?;
        let mut load = self.centrifugal.clone();
        for c in &state.contacts {
            let grit = &self.dressing.grits[self.window[c.candidate]];
            let force = Vector3::new(0.0, -c.force, -settings.force_ratio * c.force);
            add_offset_force(&mut load, grit.element as usize, &grit.peak_offset, &force);
        }
        let solver = match &self.solver {
            Some(solver) => solver.clone(),
            None => {
                // In the precision the build's factor ended in, so the same factor, bit for bit.
                let solver = std::sync::Arc::new(StaticSolver::with_window_and_precision(
                    &self.body,
                    &window_elements(
                        &self.window.iter().map(|&g| &self.dressing.grits[g]).collect::<Vec<_>>(),
                    ),
                    self.statistics.precision,
                )?);
                self.solver = Some(solver.clone());
                solver
            }
        };
        solver.solve(&load)
    }

    /// The balanced state for `settings`, the iteration starting from the grit forces
    /// `start` (none: from no force).
    fn equilibrium(&self, settings: &ContactSettings, start: Option<&[f64]>) -> Result<Equilibrium> {
        let mut compliance = KnownColumns { columns: &self.columns };
        let mut solver = StaticContact::new(&self.candidates, &mut compliance);
        let state = match start {
            Some(forces) => solver.balance_from(settings, forces)?,
            None => solver.balance(settings)?.0,
        };
        self.within_guard(settings, state)
    }

    /// `state` if none of its contacts lies in the window's guards, else the load's error:
    /// beyond them the grits that would touch are not candidates, so the state is not the
    /// wheel's (both solvers).
    fn within_guard(&self, settings: &ContactSettings, state: Equilibrium) -> Result<Equilibrium> {
        let guard = WINDOW_HALF_LENGTH - WINDOW_GUARD;
        if let Some(c) = state.contacts.iter().find(|c| c.z.abs() > guard) {
            return Err(NORMAL_FORCE.error(
                settings.slice_normal_force / self.slice.width,
                format!(
                    "a load whose contact stays within |z| < {guard} m of the bottom point (a grit touches at z = {} m)",
                    c.z
                ),
            ));
        }
        Ok(state)
    }
}

/// The window grits' elements, each once, in window order: they go last in the factor, so
/// that their compliance comes from its trailing block (static_solver module docs).
fn window_elements(window: &[&dressing::Grit]) -> Vec<usize> {
    let mut elements: Vec<usize> = Vec::with_capacity(window.len());
    for grit in window {
        let element = grit.element as usize;
        if !elements.contains(&element) {
            elements.push(element);
        }
    }
    elements
}

/// What the factorisation gives for `body`, its `window` grits (in window order) and the
/// `centrifugal` load (6 per element): the spun state, the window grits' compliance columns
/// and the factor's figures, with the factor itself, its values in `precision`. A function of
/// these three alone and the precision, which is single for every build that the cache of
/// built wheels serves (it keys the three, `model_cache::key`).
fn factor_products(
    body: &Body,
    window: &[&dressing::Grit],
    centrifugal: &[f64],
    precision: Precision,
    times: &mut BuildTimes,
) -> Result<(model_cache::FactorProducts, StaticSolver)> {
    let start = Instant::now();
    let solver = StaticSolver::with_window_and_precision(body, &window_elements(window), precision)?;
    times.factor_s = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let spin = solver.solve(centrifugal)?;
    times.spin_s = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let columns = window_columns(&solver, window)?;
    times.window_s = start.elapsed().as_secs_f64();
    Ok((model_cache::FactorProducts { statistics: *solver.statistics(), spin, columns }, solver))
}

/// The compliance columns of the window grits: for grit j, the displacement of every window
/// peak under a unit normal force (-y) and under a unit tangential force (-z) at peak j, from
/// the window compliance of the factor (one dense triangular solve for all of them).
fn window_columns(solver: &StaticSolver, window: &[&dressing::Grit]) -> Result<Vec<GritColumn>> {
    let points: Vec<(usize, Vector3<f64>)> =
        window.iter().map(|grit| (grit.element as usize, grit.peak_offset)).collect();
    let c = solver.window_compliance(&points)?;
    let response = |j: usize, direction: usize| -> Vec<Vector3<f64>> {
        (0..window.len())
            .map(|i| {
                -Vector3::new(
                    c[(3 * i, 3 * j + direction)],
                    c[(3 * i + 1, 3 * j + direction)],
                    c[(3 * i + 2, 3 * j + direction)],
                )
            })
            .collect()
    };
    Ok((0..window.len()).map(|j| GritColumn { normal: response(j, 1), tangential: response(j, 2) }).collect())
}
