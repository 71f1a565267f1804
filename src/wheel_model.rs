//! One random wheel through the pipeline: designation -> packing -> calibrated beams ->
//! dressing -> spun state -> balanced contact for a set of loads.

use std::time::Instant;

use nalgebra::Vector3;
use serde::Serialize;

use crate::body::{add_offset_force, offset_displacement, BeamMaterial, Body, DOFS_PER_ELEMENT};
use crate::calibration;
use crate::contact::equilibrium::{
    self, Candidate, Compliance, ContactArc, ContactSettings, Equilibrium, GritColumn, GritContact,
};
use crate::contact::law::{self, GritLaw};
use crate::contact::workpiece::{LoadedGrit, WorkpieceLoad};
use crate::dressing::{self, DressingOutcome, WheelFrame};
use crate::error::{check_positive, check_range, Error, Result};
use crate::geometry::WheelSegment;
use crate::packing::{self, GrainSizes, SinteringRequest};
use crate::parameters::{Loads, ModelParameters, SLICE_WIDTH_IN_GRAINS};
use crate::process;
use crate::solvers::{ExplicitOutcome, ExplicitSettings, ExplicitSolver, StaticSolver};
use crate::wheel::properties::WheelProperties;

/// Half-length along z of the window of surface grits that may touch the workpiece [m]. A
/// contact closer than [`WINDOW_GUARD`] to its ends is an error (the load is beyond what the
/// window was sized for).
pub const WINDOW_HALF_LENGTH: f64 = 8e-3;

/// Largest cutting speed v_s accepted [m/s]: beyond high-speed grinding (about 200 m/s).
pub const MAX_CUTTING_SPEED: f64 = 500.0;

/// Distance from the window ends inside which a contact is refused [m].
pub const WINDOW_GUARD: f64 = 1e-3;

/// Relative load step of the central secant that gives the contact stiffness [-]. Wide
/// enough to span the force a grit entering the cutting band takes at once (there the local
/// stiffness is unbounded), so that the figure is the contact's, not one grit's.
const STIFFNESS_STEP: f64 = 0.1;

/// Explicit solver: time steps of the force ramp (paper Section 3.4: the force is ramped for
/// dynamic stability) [-].
const EXPLICIT_RAMP_STEPS: f64 = 2000.0;

/// Explicit solver: mass of the workpiece block in mean surface-grit masses. The block's mass
/// does not change the balanced state; this one keeps its period near the grits' [-].
const EXPLICIT_BLOCK_MASS_IN_GRITS: f64 = 100.0;

/// The body report of one wheel (`grindcontact wheel`): what the packing built.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BodyReport {
    /// Wheel designation.
    pub designation: String,
    /// Seed of this wheel.
    pub seed: u64,
    /// N_DE: elements of the wheel body within the d_s cylinder, before bond-fracture release.
    pub n_elements: usize,
    /// Length along z of the modelled slice [mm] (the chord, or less when it is cut).
    pub slice_length_mm: f64,
    /// N_DE scaled to the whole chord (n_elements times the whole segment's volume over the
    /// modelled one): the figure to hold against the paper's N_DE [-].
    pub n_elements_whole_chord: f64,
    /// Elements packed, the margins included.
    pub n_elements_packed: usize,
    /// V_g of the built body in the segment [-].
    pub volume_fraction: f64,
    /// V_g asked for (Eq. 8) [-].
    pub volume_fraction_target: f64,
    /// Mean grain diameter of the body [mm].
    pub mean_diameter_mm: f64,
    /// d_g asked for (Eq. 6) [mm].
    pub mean_diameter_target_mm: f64,
    /// Smallest and largest grain diameter [mm].
    pub diameter_range_mm: [f64; 2],
    /// Mean coordination number (beams per element) [-].
    pub coordination: f64,
    /// Eigenvalues of the fabric tensor of the bond directions [-].
    pub fabric_eigenvalues: [f64; 3],
    /// Volume fractions of the 8 equal sub-regions [-].
    pub sub_region_volume_fractions: [f64; 8],
    /// Largest |V_g,k / mean - 1| over the sub-regions [-].
    pub sub_region_spread: f64,
    /// Beams of the body.
    pub n_beams: usize,
    /// Packing fraction of the dense packing before the shrink [-].
    pub dense_volume_fraction: f64,
    /// r = d_g / d_DE (Eq. 11) [-].
    pub shrink_factor: f64,
    /// r_mu used [-].
    pub beam_radius_ratio: f64,
    /// E_mu used [GPa].
    pub beam_modulus_gpa: f64,
    /// E_s the beams were calibrated to [GPa].
    pub young_modulus_gpa: f64,
    /// Packing and bonding time [s].
    pub build_s: f64,
}

/// Geometry of the slice, resolved from the parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slice {
    /// d_s / 2 [m].
    pub radius: f64,
    /// b_s [m].
    pub width: f64,
    /// h_s [m].
    pub height: f64,
    /// Half-length along z of the modelled part of the segment [m]: the half chord, or less
    /// when the slice is cut along z (MODEL.md section 2).
    pub half_length: f64,
}

impl Slice {
    /// Resolves and checks the slice of `parameters` for grains of diameter `grain_diameter`.
    pub fn new(parameters: &ModelParameters, grain_diameter: f64) -> Result<Self> {
        let g = &parameters.geometry;
        let d_s = check_range("wheel_diameter_m", g.wheel_diameter, 0.02, 2.0)?;
        let width = g.slice_width.unwrap_or(SLICE_WIDTH_IN_GRAINS * grain_diameter);
        check_range("slice_width_m", width, 3.0 * grain_diameter, 50e-3)?;
        let height = check_range("slice_height_m", g.slice_height, 4.0 * grain_diameter, 0.25 * d_s)?;
        let mut slice = Self { radius: 0.5 * d_s, width, height, half_length: f64::INFINITY };
        slice.half_length = slice.half_chord();
        if let Some(length) = g.slice_length {
            let shortest = 2.0 * (WINDOW_HALF_LENGTH + 2.0 * WINDOW_GUARD);
            let length = check_range("slice_length_m", length, shortest, 2.0 * slice.radius)?;
            slice.half_length = slice.half_length.min(0.5 * length);
        }
        if slice.half_chord() < WINDOW_HALF_LENGTH + 2.0 * WINDOW_GUARD {
            return Err(Error::out_of_range(
                "slice_height_m",
                height,
                format!(
                    "a height whose chord is longer than {} m",
                    2.0 * (WINDOW_HALF_LENGTH + 2.0 * WINDOW_GUARD)
                ),
            ));
        }
        Ok(slice)
    }

    /// Half-length of the chord of the segment at the cutting plane [m].
    pub fn half_chord(&self) -> f64 {
        (2.0 * self.radius * self.height - self.height * self.height).sqrt()
    }

    /// Whether the slice is shorter than the chord (cut along z).
    pub fn is_cut(&self) -> bool {
        self.half_length < self.half_chord()
    }

    /// Volume of the modelled dressed segment (its cross-section area times b_s) [m^3].
    pub fn volume(&self) -> f64 {
        if self.is_cut() {
            crate::geometry::Region::volume(&self.region(0.0))
        } else {
            let (r, h) = (self.radius, self.height);
            let area = r * r * ((r - h) / r).acos() - (r - h) * self.half_chord();
            area * self.width
        }
    }

    /// The modelled segment as a packing region of radius `radius + extra` (cut along z when
    /// the slice is).
    pub fn region(&self, extra: f64) -> WheelSegment {
        WheelSegment {
            centre_y: -self.radius,
            radius: self.radius + extra,
            cut_plane_y: -self.height,
            width: self.width,
            half_length: if self.is_cut() { self.half_length } else { f64::INFINITY },
        }
    }

    /// The dressed wheel's frame.
    pub fn frame(&self) -> WheelFrame {
        WheelFrame { centre_y: -self.radius, radius: self.radius }
    }
}

/// What a solved wheel gives for one set of loads.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WheelResult {
    /// The balanced state.
    pub equilibrium: Equilibrium,
    /// Largest peak displacement of a window grit from the spun state [m].
    pub deflection_max: f64,
    /// Mean peak displacement of the grits in contact [m].
    pub deflection_mean: f64,
    /// Mean normal force per grit in contact [N].
    pub force_mean: f64,
    /// Largest force on one grit [N].
    pub force_max: f64,
    /// N_c / (l_c b_s) [1/m^2].
    pub grain_density: f64,
    /// dF_n' / d(approach) [N/m^2].
    pub contact_stiffness: f64,
    /// Pressure along z at [`crate::model::pressure_profile_positions`] [Pa].
    pub pressure_profile: [f64; crate::model::PRESSURE_PROFILE_POINTS],
}

/// Wall times of the stages of one wheel's build [s] (`grindcontact bench`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct BuildTimes {
    /// Packing and bonding.
    pub pack_s: f64,
    /// Calibration table lookup.
    pub lookup_s: f64,
    /// Body from the bonded spheres, dressing, masses.
    pub dress_s: f64,
    /// Assembly, ordering and numeric factorisation of K (window last), trailing block.
    pub factor_s: f64,
    /// Spun state (one solve).
    pub spin_s: f64,
    /// Compliance columns of the window grits from the trailing block.
    pub window_s: f64,
    /// Whether the packing was read from the disk cache (`pack_s` is then the read).
    pub packing_from_cache: bool,
}

/// A packed and bonded wheel body, before calibration and dressing: what the dressings of one
/// wheel and seed share (the packing depends on the designation, the geometry, the packing
/// parameters and the seed only).
#[derive(Debug, Clone)]
pub struct PackedWheel {
    /// Seed of this wheel.
    pub seed: u64,
    /// Bulk properties from the designation.
    pub properties: WheelProperties,
    /// The slice.
    pub slice: Slice,
    /// The sintered, bonded elements.
    pub packing: packing::Packing,
    /// Wall time of the packing and bonding, or of reading it from the cache [s].
    pub build_s: f64,
    /// Whether the packing was read from the cache.
    pub from_cache: bool,
    /// The parameters the packing was made from.
    inputs: (
        crate::parameters::WheelParameters,
        crate::parameters::GeometryParameters,
        crate::parameters::PackingParameters,
    ),
}

impl PackedWheel {
    /// Packs and bonds wheel number `seed` of `parameters` (MODEL.md section 3).
    pub fn pack(parameters: &ModelParameters, seed: u64) -> Result<Self> {
        let properties = WheelProperties::from_parameters(&parameters.wheel)?;
        let d_g = properties.mean_grain_diameter;
        let slice = Slice::new(parameters, d_g)?;
        let pack = &parameters.packing;
        check_range("packing_margin_in_grains", pack.margin_in_grains, 0.5, 5.0)?;
        check_range("bond_tolerance", pack.bond_tolerance, 0.0, 0.2)?;

        // The undressed wheel: one grain beyond d_s / 2 (MODEL.md section 3).
        let start = Instant::now();
        let region = slice.region(d_g);
        let request = SinteringRequest {
            region: &region,
            sizes: GrainSizes { mean_diameter: d_g, half_range: properties.grain_size_half_range },
            volume_fraction: properties.volume_fraction,
            margin: pack.margin_in_grains * d_g,
            bond_tolerance: pack.bond_tolerance,
            seed,
        };
        // The cache gives the packing that sintering would give, bit for bit, or nothing.
        let cache = match packing::cache::CacheLocation::resolve(&pack.cache)? {
            packing::cache::CacheLocation::Directory(d) => Some((d, packing::cache::key(&region, &request))),
            packing::cache::CacheLocation::Off => None,
        };
        let cached = cache.as_ref().and_then(|(dir, key)| packing::cache::load(dir, key));
        let from_cache = cached.is_some();
        let packing = match cached {
            Some(p) => p,
            None => {
                let p = packing::sinter(&request)?;
                if let Some((dir, key)) = &cache {
                    // A cache that cannot be written costs the next build its packing again.
                    let _ = packing::cache::store(dir, key, &p);
                }
                p
            }
        };
        let build_s = start.elapsed().as_secs_f64();
        let mut packing_inputs = parameters.packing.clone();
        packing_inputs.cache.clear();
        let inputs = (parameters.wheel.clone(), parameters.geometry.clone(), packing_inputs);
        Ok(Self { seed, properties, slice, packing, build_s, from_cache, inputs })
    }

    /// Whether `parameters` ask for this packing (same designation, geometry and packing
    /// parameters but the cache location; the dressing, process and contact may differ).
    pub fn serves(&self, parameters: &ModelParameters) -> bool {
        let same_packing = self.inputs.2.seed == parameters.packing.seed
            && self.inputs.2.margin_in_grains == parameters.packing.margin_in_grains
            && self.inputs.2.bond_tolerance == parameters.packing.bond_tolerance;
        self.inputs.0 == parameters.wheel && self.inputs.1 == parameters.geometry && same_packing
    }
}

/// A wheel body dressed and ready to be factorised: the stages before the solvers.
#[derive(Debug, Clone)]
pub struct DressedWheel {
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
    /// Wall times of the stages so far.
    pub times: BuildTimes,
}

impl DressedWheel {
    /// Packs, bonds, calibrates and dresses wheel number `seed` of `parameters`.
    pub fn build(parameters: &ModelParameters, seed: u64) -> Result<Self> {
        Self::from_packing(parameters, &PackedWheel::pack(parameters, seed)?)
    }

    /// Calibrates and dresses a packed wheel with the dressing of `parameters`; an error when
    /// the packing was made from other wheel, geometry or packing parameters.
    pub fn from_packing(parameters: &ModelParameters, packed: &PackedWheel) -> Result<Self> {
        if !packed.serves(parameters) {
            return Err(Error::Usage(
                "the packing was made from other wheel, geometry or packing parameters".into(),
            ));
        }
        let PackedWheel { seed, properties, slice, packing: ref packed, build_s, from_cache, .. } = *packed;
        let d_g = properties.mean_grain_diameter;
        let start = Instant::now();
        let beams = calibration::lookup(properties.volume_fraction, properties.poisson_ratio)?;
        let lookup_s = start.elapsed().as_secs_f64();
        let start = Instant::now();
        let material = BeamMaterial {
            young_modulus: beams.modulus_ratio * properties.young_modulus,
            poisson_ratio: properties.poisson_ratio,
        };
        let cut_plane = -slice.height;
        let clamped = packed.positions.iter().zip(&packed.radii).map(|(p, r)| p.y - r < cut_plane).collect();
        let n_packed = packed.positions.len();
        let dressed_region = slice.region(0.0);
        let report =
            body_report(parameters, &properties, packed, &dressed_region, seed, n_packed, &beams, build_s);
        let mut body = Body::from_bonded_spheres(
            packed.positions.clone(),
            packed.radii.clone(),
            &packed.bonds,
            beams.radius_ratio,
            material,
            1.0,
            clamped,
        );

        let dressing = dressing::dress(
            &mut body,
            slice.frame(),
            &parameters.dressing,
            &parameters.contact,
            d_g,
            properties.volume_fraction,
            seed,
        )?;
        body.distribute_mass(properties.density * slice.volume());
        let times = BuildTimes {
            pack_s: build_s,
            lookup_s,
            dress_s: start.elapsed().as_secs_f64(),
            packing_from_cache: from_cache,
            ..BuildTimes::default()
        };
        Ok(Self { properties, slice, body, dressing, report, times })
    }

    /// This wheel cut to |z| <= `half_length` after dressing, with the same elements, beams
    /// and grits where they are kept: the comparison that proves a shorter slice leaves the
    /// window unchanged (MODEL.md section 2). `clamp_ends` also clamps the elements that the
    /// end planes cut (|z| + R > half_length); otherwise the ends are free. Elements left
    /// without a beam chain to a clamped one are removed; masses are shared anew from the
    /// modelled volume.
    pub fn cut(&self, half_length: f64, clamp_ends: bool) -> Result<Self> {
        let half_length = check_positive("slice_half_length_m", half_length, self.slice.half_chord())?;
        let mut body = self.body.clone();
        let keep: Vec<bool> = body.positions.iter().map(|p| p.z.abs() <= half_length).collect();
        let first = body.retain(&keep);
        if clamp_ends {
            for i in 0..body.len() {
                body.clamped[i] |= body.positions[i].z.abs() + body.radii[i] > half_length;
            }
        }
        let second = body.remove_floating();
        let grits = self
            .dressing
            .grits
            .iter()
            .filter_map(|g| {
                let element = first[g.element as usize].and_then(|e| second[e as usize])?;
                Some(dressing::Grit { element, ..*g })
            })
            .collect();
        let slice = Slice { half_length, ..self.slice };
        body.distribute_mass(self.properties.density * slice.volume());
        let dressing = DressingOutcome { grits, ..self.dressing.clone() };
        Ok(Self {
            properties: self.properties,
            slice,
            body,
            dressing,
            report: self.report.clone(),
            times: self.times,
        })
    }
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
    /// Figures of the factorisation made at the build.
    statistics: crate::solvers::FactorStatistics,
    /// The compliance column of every window grit (from the factor's trailing block).
    columns: Vec<GritColumn>,
    /// Wall times of the build's stages.
    pub times: BuildTimes,
}

impl WheelModel {
    /// Builds wheel number `seed` of `parameters`: packs, bonds, calibrates, dresses, factors
    /// the stiffness and solves the spun state.
    pub fn build(parameters: &ModelParameters, seed: u64) -> Result<Self> {
        Self::from_packing(parameters, &PackedWheel::pack(parameters, seed)?)
    }

    /// [`WheelModel::build`] from a packed wheel (shared by the dressings of one wheel and
    /// seed): calibrates, dresses, factors and spins it.
    pub fn from_packing(parameters: &ModelParameters, packed: &PackedWheel) -> Result<Self> {
        Self::from_dressed(parameters, packed.seed, DressedWheel::from_packing(parameters, packed)?)
    }

    /// [`WheelModel::build`] from a dressed wheel: factors and spins it.
    pub fn from_dressed(parameters: &ModelParameters, seed: u64, dressed: DressedWheel) -> Result<Self> {
        let DressedWheel { properties, slice, body, dressing, report, mut times } = dressed;

        let mut window: Vec<usize> = (0..dressing.grits.len())
            .filter(|&g| dressing.grits[g].peak.z.abs() <= WINDOW_HALF_LENGTH)
            .collect();
        window.sort_by(|&a, &b| dressing.grits[a].peak.z.total_cmp(&dressing.grits[b].peak.z));
        let start = Instant::now();
        let solver = StaticSolver::with_window(&body, &window_elements(&dressing.grits, &window))?;
        times.factor_s = start.elapsed().as_secs_f64();

        // Spun state (Eq. 23): f = m omega^2 r, radial from the wheel axis.
        let v_s =
            check_positive("cutting_speed_m_per_s", parameters.process.cutting_speed, MAX_CUTTING_SPEED)?;
        let omega = process::wheel_angular_speed(v_s, 2.0 * slice.radius);
        let mut centrifugal = vec![0.0; body.dofs()];
        for (i, (p, m)) in body.positions.iter().zip(&body.masses).enumerate() {
            let radial = Vector3::new(0.0, p.y + slice.radius, p.z);
            let f = m * omega * omega * radial;
            centrifugal[DOFS_PER_ELEMENT * i..DOFS_PER_ELEMENT * i + 3].copy_from_slice(f.as_slice());
        }
        let start = Instant::now();
        let spin = solver.solve(&centrifugal)?;
        times.spin_s = start.elapsed().as_secs_f64();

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
        let start = Instant::now();
        let columns = window_columns(&solver, &dressing.grits, &window)?;
        times.window_s = start.elapsed().as_secs_f64();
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
            statistics: *solver.statistics(),
            solver: Some(std::sync::Arc::new(solver)),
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

    /// Frees the factored stiffness (most of a wheel's memory: 100-400 MiB). Balanced states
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
    pub fn contact_settings(&self, parameters: &ModelParameters, loads: &Loads) -> Result<ContactSettings> {
        let c = &parameters.contact;
        let p = &parameters.process;
        let yield_stress = match c.yield_stress {
            Some(s) => check_positive("yield_stress_pa", s, 1e11)?,
            None => process::johnson_cook(&c.johnson_cook)?,
        };
        let a_e = effective_depth(parameters, loads)?;
        let chip = match p.max_uncut_chip_thickness {
            Some(h) => check_range("max_uncut_chip_thickness_m", h, 0.0, 1e-4)?,
            None => process::max_uncut_chip_thickness(
                p.grit_spacing,
                p.work_speed,
                p.cutting_speed,
                a_e,
                2.0 * self.slice.radius,
            ),
        };
        Ok(ContactSettings {
            normal_force: loads.normal_force * self.slice.width,
            force_ratio: force_ratio(loads)?,
            law: law::ShawLaw::new(yield_stress, force_ratio(loads)?, c.shaw_factor),
            effective_depth: a_e,
            max_uncut_chip_thickness: chip,
            cutting_arc: c.cutting_arc,
            peak_depth: c.peak_depth,
            tolerance: parameters.solver.tolerance,
            max_iterations: 2000,
        })
    }

    /// The balanced state of this wheel under `loads` (static solver).
    pub fn solve(&mut self, parameters: &ModelParameters, loads: &Loads) -> Result<WheelResult> {
        let settings = self.contact_settings(parameters, loads)?;
        let state = self.equilibrium(&settings, None)?;
        let stiffness = if settings.normal_force > 0.0 {
            // The two neighbouring states start from the balanced one, scaled.
            let mut forces = vec![0.0; self.candidates.len()];
            for c in &state.contacts {
                forces[c.candidate] = c.force;
            }
            let mut near = |factor: f64| {
                let start: Vec<f64> = forces.iter().map(|f| f * factor).collect();
                let near = ContactSettings { normal_force: settings.normal_force * factor, ..settings };
                self.equilibrium(&near, Some(&start))
            };
            let plus = near(1.0 + STIFFNESS_STEP)?;
            let minus = near(1.0 - STIFFNESS_STEP)?;
            2.0 * STIFFNESS_STEP * loads.normal_force / (minus.face - plus.face)
        } else {
            0.0
        };
        Ok(self.summarise(state, stiffness))
    }

    /// The balanced state of this wheel under `loads` by damped explicit time stepping (the
    /// paper's way), from the spun state with the workpiece almost touching. The contact
    /// stiffness is taken from the static solver.
    pub fn solve_explicit(
        &mut self,
        parameters: &ModelParameters,
        loads: &Loads,
    ) -> Result<(WheelResult, ExplicitOutcome)> {
        let settings = self.contact_settings(parameters, loads)?;
        let solver_parameters = &parameters.solver;
        let mut explicit = ExplicitSolver::new(
            &self.body,
            ExplicitSettings {
                time_step_fraction: solver_parameters.time_step_fraction,
                damping_ratio: solver_parameters.damping_ratio,
                max_steps: solver_parameters.max_steps,
                tolerance: solver_parameters.tolerance,
                ..ExplicitSettings::default()
            },
        )?;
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
        let grit_mass = grits.iter().map(|g| g.mass).sum::<f64>() / grits.len().max(1) as f64;
        let ramp = EXPLICIT_RAMP_STEPS * explicit.stable_time_step();
        let mut load = WorkpieceLoad::new(
            &grits,
            &self.candidates,
            settings,
            &self.centrifugal,
            parameters.contact.damping,
            EXPLICIT_BLOCK_MASS_IN_GRITS * grit_mass,
            ramp,
            &self.spin,
        );
        let outcome = explicit.run(&mut load, Some(&self.spin))?;
        let (forces, penetrations, peaks) = load.reactions();
        let relative: Vec<f64> = outcome.displacement.iter().zip(&self.spin).map(|(u, s)| u - s).collect();
        let displacement: Vec<Vector3<f64>> =
            grits.iter().map(|g| offset_displacement(&relative, g.element, &g.offset)).collect();
        let mut contacts = Vec::new();
        let mut overloaded = false;
        for k in 0..grits.len() {
            if forces[k] > 0.0 {
                overloaded |= settings.law.overloaded(penetrations[k], self.candidates[k].sharpness);
                contacts.push(GritContact {
                    candidate: k,
                    z: peaks.z[k],
                    penetration: penetrations[k],
                    force: forces[k],
                    cutting_arc: peaks.z[k] > 0.0,
                });
            }
        }
        let (lo, hi) = contacts
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), c| (lo.min(c.z), hi.max(c.z)));
        let deepest = ContactArc::new(&self.candidates, peaks, &settings)?.deepest_level();
        let residual = outcome
            .residual
            .max((load.carried - settings.normal_force).abs() / settings.normal_force.max(f64::MIN_POSITIVE));
        let state = Equilibrium {
            face: load.face,
            contact_length: if contacts.is_empty() { 0.0 } else { hi - lo },
            contacts,
            displacement,
            peak_penetration: deepest - load.face,
            residual,
            iterations: outcome.steps as usize,
            converged: outcome.converged,
            tip_overloaded: overloaded,
        };
        let stiffness = self.solve(parameters, loads)?.contact_stiffness;
        Ok((self.summarise(state, stiffness), outcome))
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
                let solver = std::sync::Arc::new(StaticSolver::with_window(
                    &self.body,
                    &window_elements(&self.dressing.grits, &self.window),
                )?);
                self.solver = Some(solver.clone());
                solver
            }
        };
        solver.solve(&load)
    }

    /// The balanced state for `settings`, the iteration starting from the grit forces
    /// `start` (none: from no force).
    fn equilibrium(&mut self, settings: &ContactSettings, start: Option<&[f64]>) -> Result<Equilibrium> {
        let mut compliance = WindowCompliance { columns: &self.columns };
        let state = match start {
            Some(forces) => equilibrium::solve_from(&self.candidates, &mut compliance, settings, forces)?,
            None => equilibrium::solve(&self.candidates, &mut compliance, settings)?,
        };
        let guard = WINDOW_HALF_LENGTH - WINDOW_GUARD;
        if let Some(c) = state.contacts.iter().find(|c| c.z.abs() > guard) {
            return Err(Error::OutOfRange {
                field: "normal_force_n_per_m",
                value: format!("{}", settings.normal_force / self.slice.width),
                allowed: format!(
                    "a load whose contact stays within |z| < {guard} m of the bottom point (a grit touches at z = {} m)",
                    c.z
                ),
            });
        }
        Ok(state)
    }

    fn summarise(&self, equilibrium: Equilibrium, contact_stiffness: f64) -> WheelResult {
        let n_c = equilibrium.contacts.len();
        let deflection_max = equilibrium.displacement.iter().map(|d| d.norm()).fold(0.0, f64::max);
        let (mut sum_deflection, mut sum_force, mut force_max) = (0.0, 0.0, 0.0f64);
        let positions = crate::model::pressure_profile_positions();
        let bin = positions[1] - positions[0];
        let mut pressure = [0.0; crate::model::PRESSURE_PROFILE_POINTS];
        for c in &equilibrium.contacts {
            sum_deflection += equilibrium.displacement[c.candidate].norm();
            sum_force += c.force;
            force_max = force_max.max(c.force);
            let k = ((c.z - positions[0]) / bin + 0.5).floor();
            if k >= 0.0 && (k as usize) < pressure.len() {
                pressure[k as usize] += c.force / (bin * self.slice.width);
            }
        }
        let mean = |s: f64| if n_c > 0 { s / n_c as f64 } else { 0.0 };
        let grain_density = if equilibrium.contact_length > 0.0 {
            n_c as f64 / (equilibrium.contact_length * self.slice.width)
        } else {
            0.0
        };
        WheelResult {
            deflection_max,
            deflection_mean: mean(sum_deflection),
            force_mean: mean(sum_force),
            force_max,
            grain_density,
            contact_stiffness,
            pressure_profile: pressure,
            equilibrium,
        }
    }
}

/// a_e for `loads` (Eq. 24, or a_e = a), checked: positive whenever there is a load [m].
pub fn effective_depth(parameters: &ModelParameters, loads: &Loads) -> Result<f64> {
    check_loads(loads)?;
    let p = &parameters.process;
    let a_e = if p.use_machine_stiffness {
        check_positive("machine_stiffness_n_per_m2", p.machine_stiffness, 1e15)?;
        process::effective_depth(loads.set_depth, loads.normal_force, p.machine_stiffness)
    } else {
        loads.set_depth
    };
    if loads.normal_force > 0.0 && !(a_e > 0.0) {
        return Err(Error::OutOfRange {
            field: "set_depth_m",
            value: format!("{}", loads.set_depth),
            allowed: format!("a depth that leaves a_e = a - F_n'/k_m > 0 under the load (a_e = {a_e} m)"),
        });
    }
    Ok(a_e.max(0.0))
}

/// mu = F_t' / F_n' (Eq. 19), in (0, 2]; 0.5 when there is no normal force.
pub fn force_ratio(loads: &Loads) -> Result<f64> {
    if loads.normal_force == 0.0 {
        return Ok(0.5);
    }
    let mu = loads.tangential_force / loads.normal_force;
    if !(mu.is_finite() && mu > 0.0 && mu <= 2.0) {
        return Err(Error::OutOfRange {
            field: "tangential_force_n_per_m",
            value: format!("{}", loads.tangential_force),
            allowed: format!("0 < F_t' <= 2 F_n' (mu = F_t'/F_n' = {mu})"),
        });
    }
    Ok(mu)
}

/// Checks the loads: finite, F_n' >= 0, a >= 0.
pub fn check_loads(loads: &Loads) -> Result<()> {
    check_range("normal_force_n_per_m", loads.normal_force, 0.0, 1e7)?;
    check_range("tangential_force_n_per_m", loads.tangential_force, 0.0, 2e7)?;
    check_range("set_depth_m", loads.set_depth, 0.0, 1e-3)?;
    Ok(())
}

/// The compliance columns of the window grits: for grit j, the displacement of every window
/// peak under a unit normal force (-y) and under a unit tangential force (-z) at peak j, from
/// the window compliance of the factor (one dense triangular solve for all of them).
/// The window grits' elements, each once, in window order: they go last in the factor, so
/// that their compliance comes from its trailing block (static_solver module docs).
fn window_elements(grits: &[dressing::Grit], window: &[usize]) -> Vec<usize> {
    let mut elements: Vec<usize> = Vec::with_capacity(window.len());
    for &g in window {
        let element = grits[g].element as usize;
        if !elements.contains(&element) {
            elements.push(element);
        }
    }
    elements
}

fn window_columns(
    solver: &StaticSolver,
    grits: &[dressing::Grit],
    window: &[usize],
) -> Result<Vec<GritColumn>> {
    let points: Vec<(usize, Vector3<f64>)> =
        window.iter().map(|&g| (grits[g].element as usize, grits[g].peak_offset)).collect();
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

/// The wheel's compliance at the window peaks: every column is known from the build.
struct WindowCompliance<'a> {
    columns: &'a [GritColumn],
}

impl Compliance for WindowCompliance<'_> {
    fn ensure_columns(&mut self, _candidates: &[usize]) -> Result<()> {
        Ok(())
    }

    fn column(&self, candidate: usize) -> Option<&GritColumn> {
        self.columns.get(candidate)
    }
}

#[allow(clippy::too_many_arguments)]
fn body_report(
    parameters: &ModelParameters,
    properties: &WheelProperties,
    packed: &packing::Packing,
    dressed: &WheelSegment,
    seed: u64,
    n_packed: usize,
    beams: &calibration::BeamCalibration,
    build_s: f64,
) -> BodyReport {
    use crate::geometry::Region;
    let inside: Vec<usize> = (0..packed.positions.len())
        .filter(|&i| dressed.signed_distance(&packed.positions[i]) <= 0.0)
        .collect();
    let radii: Vec<f64> = inside.iter().map(|&i| packed.radii[i]).collect();
    let positions: Vec<Vector3<f64>> = inside.iter().map(|&i| packed.positions[i]).collect();
    let sub = packing::sub_region_volume_fractions(&positions, &radii, dressed);
    let sub_mean = sub.iter().sum::<f64>() / 8.0;
    let spread = sub.iter().map(|v| (v / sub_mean - 1.0).abs()).fold(0.0, f64::max);
    let (lo, hi) = radii.iter().fold((f64::MAX, 0.0f64), |(lo, hi), &r| (lo.min(r), hi.max(r)));
    let whole = WheelSegment { half_length: f64::INFINITY, ..*dressed };
    BodyReport {
        designation: parameters.wheel.designation.clone(),
        seed,
        n_elements: inside.len(),
        slice_length_mm: 2e3 * dressed.bounding_box().1.z,
        n_elements_whole_chord: inside.len() as f64 * whole.volume() / dressed.volume(),
        n_elements_packed: n_packed,
        volume_fraction: packing::volume_fraction(&positions, &radii, dressed),
        volume_fraction_target: properties.volume_fraction,
        mean_diameter_mm: packing::mean_diameter(&radii) * 1e3,
        mean_diameter_target_mm: properties.mean_grain_diameter * 1e3,
        diameter_range_mm: [2.0 * lo * 1e3, 2.0 * hi * 1e3],
        coordination: packing::coordination(packed.positions.len(), &packed.bonds),
        fabric_eigenvalues: packing::fabric_eigenvalues(&packed.positions, &packed.bonds, None),
        sub_region_volume_fractions: sub,
        sub_region_spread: spread,
        n_beams: packed.bonds.len(),
        dense_volume_fraction: packed.dense_volume_fraction,
        shrink_factor: packed.shrink_factor,
        beam_radius_ratio: beams.radius_ratio,
        beam_modulus_gpa: beams.modulus_ratio * properties.young_modulus * 1e-9,
        young_modulus_gpa: properties.young_modulus * 1e-9,
        build_s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn loads(normal_force: f64, tangential_force: f64, set_depth: f64) -> Loads {
        Loads { normal_force, tangential_force, set_depth }
    }

    #[test]
    fn bad_loads_are_errors_that_name_the_input() {
        let p = ModelParameters::default();
        let named = |l: Loads, field: &str| {
            let e = effective_depth(&p, &l).and_then(|_| force_ratio(&l)).unwrap_err();
            assert!(e.to_string().contains(field), "{e}");
        };
        named(loads(-1.0, 0.0, 10e-6), "normal_force_n_per_m");
        named(loads(f64::NAN, 0.0, 10e-6), "normal_force_n_per_m");
        named(loads(9.3e3, f64::NAN, 10e-6), "tangential_force_n_per_m");
        named(loads(9.3e3, 0.0, 10e-6), "tangential_force_n_per_m"); // mu = 0
        named(loads(9.3e3, 2.5 * 9.3e3, 10e-6), "tangential_force_n_per_m"); // mu > 2
        named(loads(9.3e3, 5e3, -1e-6), "set_depth_m");
        named(loads(9.3e3, 5e3, 3e-6), "set_depth_m"); // a_e = a - F/k_m < 0
    }

    #[test]
    fn no_normal_force_is_legal_and_needs_no_depth() {
        let p = ModelParameters::default();
        assert_eq!(effective_depth(&p, &loads(0.0, 0.0, 0.0)).unwrap(), 0.0);
        assert!(force_ratio(&loads(0.0, 0.0, 0.0)).is_ok());
    }

    #[test]
    fn effective_depth_follows_eq_24_or_the_set_depth() {
        let mut p = ModelParameters::default();
        let l = Loads::default();
        let a_e = effective_depth(&p, &l).unwrap();
        assert!((a_e - (10e-6 - 9.3e3 / 2.2e9)).abs() < 1e-18);
        p.process.use_machine_stiffness = false;
        assert_eq!(effective_depth(&p, &l).unwrap(), 10e-6);
    }
}
