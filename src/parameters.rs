//! Every parameter of the model, with its one default.
//!
//! Each field's doc comment gives its meaning, its unit (SI) and its default, and the paper's
//! equation or table it comes from. The defaults describe the validation case A46I8V-M-10
//! (paper Table 1 and Table 3); the per-wheel ones (density, d_b, L, rho_s) are `None` and
//! follow the designation and the dressing (`ModelParameters::resolved`). The FMU's start
//! values and the CLI's defaults are read from here, never written again.

use serde::{Deserialize, Serialize};

pub mod field;

/// All parameters of one model (one wheel, its dressing, the process and the solver).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct ModelParameters {
    /// The wheel: designation and bulk-property overrides.
    pub wheel: WheelParameters,
    /// The modelled slice of the wheel.
    pub geometry: GeometryParameters,
    /// The numerical sintering that builds the wheel body.
    pub packing: PackingParameters,
    /// The single-point dressing that makes the surface.
    pub dressing: DressingParameters,
    /// Process kinematics and machine.
    pub process: ProcessParameters,
    /// The grit-workpiece contact law.
    pub contact: ContactParameters,
    /// The equilibrium solver.
    pub solver: SolverParameters,
    /// The ensemble of random wheels.
    pub ensemble: EnsembleParameters,
    /// The analytic contact-length baselines reported beside the model.
    pub baseline: BaselineParameters,
    /// How a step's outputs are answered: exact solves or the response map of the ensemble.
    #[serde(default)]
    pub response: ResponseParameters,
}

/// The wheel designation and optional overrides of the bulk properties it implies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WheelParameters {
    /// ISO 525 designation (abrasive, mesh, grade, structure, bond), e.g. `A46I8V`.
    /// Default `A46I8V`.
    pub designation: String,
    /// Young's modulus E_s of the wheel [Pa]; `None` takes it from the grade table
    /// (`wheel::grade`, through paper Table 1: I -> 32 GPa, K -> 43 GPa). Default `None`.
    pub young_modulus: Option<f64>,
    /// Poisson's ratio nu_s of the wheel [-]. Default 0.2 (paper Table 1).
    pub poisson_ratio: f64,
    /// Bulk density of the wheel [kg/m^3]; `None` follows the designation: paper Table 1's
    /// for its wheels, else estimated from V_g (see `wheel::properties`). Default `None`
    /// (1854 for A46I8V).
    pub density: Option<f64>,
    /// Half-range mu_g of the uniform grain-size distribution [m]; `None` takes Eq. 7 with the
    /// neighbouring FEPA grits. Default `None`.
    pub grain_size_half_range: Option<f64>,
}

impl Default for WheelParameters {
    fn default() -> Self {
        Self {
            designation: "A46I8V".to_string(),
            young_modulus: None,
            poisson_ratio: 0.2,
            density: None,
            grain_size_half_range: None,
        }
    }
}

/// The modelled slice: a circular segment of the wheel (paper Fig. 2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GeometryParameters {
    /// Wheel diameter d_s after dressing [m]. Default 0.300 (paper Table 1).
    pub wheel_diameter: f64,
    /// Axial width b_s of the slice [m]; `None` takes `SLICE_WIDTH_IN_GRAINS * d_g`.
    /// Default `None` (2.64e-3 for A46I8V).
    pub slice_width: Option<f64>,
    /// Height h_s of the cutting plane above the bottom point A [m]. Default 5.1e-3
    /// (paper Table 1, from the FEM stress analysis of paper Fig. 3).
    pub slice_height: f64,
    /// Length along z of the modelled part of the segment, centred on the bottom point A,
    /// its ends free [m]; `None` models the whole chord (78 mm for the defaults), as the paper
    /// does. Default `Some(SLICE_LENGTH)`.
    pub slice_length: Option<f64>,
}

/// The slice width in mean grain diameters when the user gives none: 8.0 d_g, the width
/// with which the paper's own DEM rows satisfy G_dyn = N_c / (l_c b_s) in all six A46I8V
/// cases (2.64 mm; paper Table 1 states 2.24 mm = 6.8 d_g). Chosen by the criterion of
/// docs/VALIDATION.md; docs/MODEL.md section 2.
pub(crate) const SLICE_WIDTH_IN_GRAINS: f64 = 8.0;

/// The length of the modelled slice along z when the user gives none: 40 mm, centred on
/// the bottom point A, for the 16 mm window of grits that may touch. Cut from the same dressed
/// wheel, the window's compliance columns move by less than 0.5% against the whole chord
/// (docs/MODEL.md section 2, `examples/slice_cut.rs`).
pub const SLICE_LENGTH: f64 = 40e-3;

impl Default for GeometryParameters {
    fn default() -> Self {
        Self {
            wheel_diameter: 0.300,
            slice_width: None,
            slice_height: 5.1e-3,
            slice_length: Some(SLICE_LENGTH),
        }
    }
}

/// Numerical sintering (paper Section 3.1, ref. [21]): dense random packing, bonding, shrink.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PackingParameters {
    /// Seed of the random wheel (packing, bond-fracture release, fracture term). Default 1.
    pub seed: u64,
    /// Radial margin packed beyond d_s/2 and above the cutting plane, in mean grain
    /// diameters, cut away afterwards so that no wall effect reaches the model [-]. Default 1.5.
    pub margin_in_grains: f64,
    /// Two elements of the dense packing are bonded when their gap is below this fraction of
    /// the sum of their radii [-]. Default 0.01.
    pub bond_tolerance: f64,
    /// Where packed and built wheels are cached on disk (`cache`, `packing::cache`,
    /// `pipeline::model_cache`; a re-instantiation of the same wheels reads them instead of
    /// building them): empty for the default (`$GRINDING_CONTACT_CACHE`, else
    /// `$XDG_CACHE_HOME/grinding-contact/packings`, else `~/.cache/grinding-contact/packings`),
    /// `off` for none, or an absolute directory. It changes how fast a wheel is built, never
    /// the wheel. Default empty.
    #[serde(default)]
    pub cache: String,
}

impl Default for PackingParameters {
    fn default() -> Self {
        Self { seed: 1, margin_in_grains: 1.5, bond_tolerance: 0.01, cache: String::new() }
    }
}

/// How the fracture amplitude h_f of Chen and Rowe (paper Eq. 2) is read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum FractureAmplitudeRule {
    /// h_f = A_d u_d / (4 f_d), Eq. 2 as printed.
    AsPrinted,
    /// h_f = A_d / (4 f_d u_d): the overlap divides, so that more overlap gives a smoother
    /// surface (paper Section 4.3, Fig. 13). See docs/MODEL.md for the numbers of both.
    OverlapDivides,
}

/// Single-point dressing (paper Section 3.3, Eqs. 1-4, 12-14; Table 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DressingParameters {
    /// Dressing depth of cut a_d [m]. Default 20e-6 (paper Table 1).
    pub depth: f64,
    /// Dressing feed f_d [m per wheel revolution]. Default 0.4e-3 (medium, paper Table 1).
    pub feed: f64,
    /// Dressing overlap u_d [-]; `None` takes b_d / f_d (which reproduces the 1/2/4 of
    /// paper Table 1). Default `None`.
    pub overlap: Option<f64>,
    /// Dresser tip radius rho_d [m]. Default 4.06e-3 (paper Table 1).
    pub tip_radius: f64,
    /// Dresser width b_d [m]. Default 0.8e-3 (paper Table 1).
    pub width: f64,
    /// Mean grain dimension d_b removed by bond fracture (Malkin, Eq. 3) [m]; `None` derives
    /// it from `measured_grain_density` by Eq. 3, or, without one, follows the designation and
    /// the dressing (`validation::designation_defaults`, docs/MODEL.md section 5); a d_b below
    /// d_g / 2 releases no grain. Default `None` (for A46I8V medium: from its measured G_dyn).
    pub bond_fracture_depth: Option<f64>,
    /// Measured dynamic grain density G_dyn [1/m^2] of the dressed wheel, from which Eq. 3
    /// gives d_b when `bond_fracture_depth` is `None`: the paper's way in (Section 2.2).
    /// Default `None`.
    pub measured_grain_density: Option<f64>,
    /// Keep the helix shift f_d phi / (2 pi) of the dresser path at the angular position phi
    /// of a grain (the paper ignores it). Default true.
    pub helix_shift: bool,
    /// Reading of Eq. 2. Default [`FractureAmplitudeRule::OverlapDivides`].
    pub fracture_rule: FractureAmplitudeRule,
}

impl Default for DressingParameters {
    fn default() -> Self {
        Self {
            depth: 20e-6,
            feed: 0.4e-3,
            overlap: None,
            tip_radius: 4.06e-3,
            width: 0.8e-3,
            bond_fracture_depth: None,
            measured_grain_density: None,
            helix_shift: true,
            fracture_rule: FractureAmplitudeRule::OverlapDivides,
        }
    }
}

/// Process kinematics and the machine (paper Table 1, Eqs. 18, 23, 24).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProcessParameters {
    /// Cutting speed v_s [m/s]. Default 24 (paper Table 1).
    pub cutting_speed: f64,
    /// Work speed v_w [m/s]. Default 0.5 (paper Table 1).
    pub work_speed: f64,
    /// Machine-wheel-workpiece stiffness per unit width k_m [N/m^2] (Eq. 24). Default 2.2e9
    /// (2.2 N/(mm um): reproduces every l_g of paper Table 3 within 1%).
    pub machine_stiffness: f64,
    /// Whether a_e = a - F_n' / k_m (Eq. 24); otherwise a_e = a. Default true.
    pub use_machine_stiffness: bool,
    /// Maximum uncut chip thickness h_cu,MAX [m]; `None` computes Eq. 18 from
    /// `grit_spacing` and a_e, so that it follows the load. Default `None`.
    pub max_uncut_chip_thickness: Option<f64>,
    /// Mean distance L between surface grits along the cutting direction [m], for Eq. 18;
    /// `None` follows the designation and the dressing (`validation::designation_defaults`):
    /// for A46I8V medium the L with which Eq. 18 gives paper Table 1's h_cu,MAX (0.39 and 0.58
    /// um at a = 10 and 20 um), mean of the two. Default `None`.
    pub grit_spacing: Option<f64>,
}

impl Default for ProcessParameters {
    fn default() -> Self {
        Self {
            cutting_speed: 24.0,
            work_speed: 0.5,
            machine_stiffness: 2.2e9,
            use_machine_stiffness: true,
            max_uncut_chip_thickness: None,
            grit_spacing: None,
        }
    }
}

/// Which grits take part on the A-B side (MODEL.md section 6; docs/MODEL.md section 6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum CuttingArcReading {
    /// Grits whose peak lies within a_e of the tip of the deepest grit.
    DeepestTip,
    /// Grits whose peak lies within a_e of the workpiece face: the uncut layer a_e thick
    /// lies on the block's face (the paper: "a distance of the depth of cut a_e from the
    /// workpiece DE surface"). Adopted.
    WorkpieceFace,
}

/// How the force ratio enters Shaw's law (paper Eq. 21; docs/MODEL.md section 6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ShawFactorReading {
    /// f_c = 3 sigma_y pi a^2 sin(arctan mu), Eq. 21 as printed: the normal force vanishes
    /// as mu -> 0.
    SineAsPrinted,
    /// f_c = 3 sigma_y pi a^2 cos(arctan mu): the resultant of f_n and f_t = mu f_n is the
    /// hardness 3 sigma_y times the contact area (Shaw's analogy), so f_n is its component
    /// normal to the workpiece.
    CosineResultant,
}

/// Which y_p,MAX enters Eq. 16 (docs/MODEL.md section 6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum PeakDepthReading {
    /// y_p of the deepest A'-A grit, the one whose penetration is delta_MAX.
    DeepestGrit,
    /// The largest y_p over the A'-A grits in contact, as the symbol reads.
    LargestInContact,
}

/// The grit-workpiece contact law (Shaw's hardness analogy, Eqs. 19-22, 27).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContactParameters {
    /// Cutting-edge sharpness radius rho_s [m]; `None` follows the designation
    /// (`validation::designation_defaults`: paper Table 1's for its wheels, 29 um for A46I8V).
    /// Default `None`.
    pub sharpness_radius: Option<f64>,
    /// Standard deviation of rho_s from grit to grit [m]; 0 gives every grit rho_s, as the
    /// paper. Default 0.
    pub sharpness_std: f64,
    /// Effective yield stress sigma_y of the workpiece [Pa]; `None` evaluates Johnson-Cook
    /// (Eq. 27) from `johnson_cook`. Default 810e6 (paper Section 4.2).
    pub yield_stress: Option<f64>,
    /// Johnson-Cook state, used when `yield_stress` is `None`.
    pub johnson_cook: JohnsonCookState,
    /// Which grits take part on the A-B side. Default [`CuttingArcReading::WorkpieceFace`].
    pub cutting_arc: CuttingArcReading,
    /// How mu enters Eq. 21. Default [`ShawFactorReading::SineAsPrinted`].
    pub shaw_factor: ShawFactorReading,
    /// Which y_p,MAX enters Eq. 16. Default [`PeakDepthReading::LargestInContact`].
    pub peak_depth: PeakDepthReading,
    /// Damping coefficient c of the contact (Eq. 22, made dimensionally sound as
    /// 2 c sqrt(k_c M_iw)); explicit solver only, it does not change the equilibrium [-].
    /// Default 0.5.
    pub damping: f64,
}

impl Default for ContactParameters {
    fn default() -> Self {
        Self {
            sharpness_radius: None,
            sharpness_std: 0.0,
            yield_stress: Some(810e6),
            johnson_cook: JohnsonCookState::default(),
            cutting_arc: CuttingArcReading::WorkpieceFace,
            shaw_factor: ShawFactorReading::SineAsPrinted,
            peak_depth: PeakDepthReading::LargestInContact,
            damping: 0.5,
        }
    }
}

/// Inputs of the Johnson-Cook yield stress of paper Eq. 27 (tool-steel constants as printed:
/// A = 1860 MPa, B = 477 MPa, n = 0.18, C = 0.012, T_room = 280 K, T_melt = 1763 K, m = 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JohnsonCookState {
    /// Plastic strain epsilon_p [-]. Default 1.0.
    pub plastic_strain: f64,
    /// Plastic strain rate [1/s]. Default 1e5.
    pub strain_rate: f64,
    /// Reference strain rate [1/s]. Default 1.0.
    pub reference_strain_rate: f64,
    /// Temperature T [K]. Default 950 (paper Section 4.2).
    pub temperature: f64,
}

impl Default for JohnsonCookState {
    fn default() -> Self {
        Self { plastic_strain: 1.0, strain_rate: 1e5, reference_strain_rate: 1.0, temperature: 950.0 }
    }
}

/// Which solver finds the balanced state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SolverKind {
    /// Sparse factorisation of the beam network, then a small nonlinear contact problem.
    Static,
    /// Damped velocity-Verlet time stepping (the paper's way; the reference).
    Explicit,
}

/// The equilibrium solver (MODEL.md section 7).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SolverParameters {
    /// Solver. Default [`SolverKind::Static`].
    pub kind: SolverKind,
    /// Relative force residual |F - sum f_n| / F at which the state counts as balanced [-].
    /// Default 1e-6.
    pub tolerance: f64,
    /// Explicit solver: largest number of time steps. Default 2,000,000.
    pub max_steps: u64,
    /// Explicit solver: fraction of the critical time step used [-]. Default 0.5.
    pub time_step_fraction: f64,
    /// Explicit solver: global damping ratio of the lowest modes [-]. Default 0.05.
    pub damping_ratio: f64,
}

impl Default for SolverParameters {
    fn default() -> Self {
        Self {
            kind: SolverKind::Static,
            tolerance: 1e-6,
            max_steps: 2_000_000,
            time_step_fraction: 0.5,
            damping_ratio: 0.05,
        }
    }
}

/// The ensemble of random wheels that every result is averaged over (paper Section 4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnsembleParameters {
    /// Number of random wheels [-]. Default 4 (as the paper).
    pub wheels: u32,
}

/// Largest ensemble [-].
pub const MAX_WHEELS: u32 = 64;

impl Default for EnsembleParameters {
    fn default() -> Self {
        Self { wheels: 4 }
    }
}

/// The analytic baselines a user would otherwise pick (MODEL.md section 9).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BaselineParameters {
    /// Roughness factor R_r of the Rowe-Qi formula [-]. Default 5.
    pub roughness_factor: f64,
    /// Young's modulus of the workpiece (steel) for E* [Pa]. Default 210e9.
    pub workpiece_young_modulus: f64,
    /// Poisson's ratio of the workpiece (steel) for E* [-]. Default 0.3.
    pub workpiece_poisson_ratio: f64,
}

impl Default for BaselineParameters {
    fn default() -> Self {
        Self { roughness_factor: 5.0, workpiece_young_modulus: 210e9, workpiece_poisson_ratio: 0.3 }
    }
}

/// How the outputs for a step's loads are found (docs/MODEL.md section 10).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ResponseMode {
    /// Every step solves the ensemble's balanced state for its loads: l_c as the paper
    /// defines it, a staircase in the loads for each wheel.
    Exact,
    /// Every step evaluates the response map: smooth surfaces fitted, after the build, to the
    /// ensemble's exact outputs over a design of loads covering the envelope below
    /// (`response::ResponseMap`); loads outside the envelope are solved exactly.
    Map,
}

/// The response map's mode and envelope (docs/MODEL.md section 10). The envelope is a box
/// in (F_n', mu = F_t'/F_n', a_e): the map is built over it, and a step whose loads fall
/// outside it is solved exactly, with a warning.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResponseParameters {
    /// Exact solves or the map. Default [`ResponseMode::Map`] (the FMU in a feedback loop;
    /// the CLI's `validate` always solves exactly).
    pub mode: ResponseMode,
    /// Smallest specific normal force F_n' of the envelope [N/m]. Default 0.5e3.
    pub normal_force_min: f64,
    /// Largest specific normal force F_n' of the envelope [N/m]. Default 25e3 (the paper's
    /// cases reach 19.3 N/mm).
    pub normal_force_max: f64,
    /// Smallest force ratio mu = F_t'/F_n' of the envelope [-]. Default 0.3.
    pub force_ratio_min: f64,
    /// Largest force ratio mu of the envelope [-]. Default 0.8.
    pub force_ratio_max: f64,
    /// Smallest effective depth of cut a_e (Eq. 24) of the envelope [m]. Default 0.5e-6.
    pub effective_depth_min: f64,
    /// Largest effective depth of cut a_e of the envelope [m]. Default 25e-6 (the paper's
    /// cases reach 15.3 um; a = 20 um at most).
    pub effective_depth_max: f64,
}

impl Default for ResponseParameters {
    fn default() -> Self {
        Self {
            mode: ResponseMode::Map,
            normal_force_min: 0.5e3,
            normal_force_max: 25e3,
            force_ratio_min: 0.3,
            force_ratio_max: 0.8,
            effective_depth_min: 0.5e-6,
            effective_depth_max: 25e-6,
        }
    }
}

/// The process loads: what changes at every FMU communication step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Loads {
    /// Specific normal force F_n' [N/m]. Default 9.3e3 (9.3 N/mm, A46I8V-M-10).
    pub normal_force: f64,
    /// Specific tangential force F_t' [N/m]; mu = F_t' / F_n'. Default 5.115e3 (mu 0.55).
    pub tangential_force: f64,
    /// Set depth of cut a [m]. Default 10e-6 (A46I8V-M-10).
    pub set_depth: f64,
}

impl Default for Loads {
    fn default() -> Self {
        Self { normal_force: 9.3e3, tangential_force: 9.3e3 * 0.55, set_depth: 10e-6 }
    }
}
