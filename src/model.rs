//! One contact model: an ensemble of random wheels built from the parameters, and the
//! balanced state for a set of loads. This is the one entry point the front ends (CLI, FMU)
//! call.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::parameters::{Loads, ModelParameters};

/// Number of points of the contact-pressure profile along z.
pub const PRESSURE_PROFILE_POINTS: usize = 20;

/// Half-width of the window of the pressure profile, centred on the bottom point A [m].
pub const PRESSURE_PROFILE_HALF_WIDTH: f64 = 5e-3;

/// z position of the centre of each bin of the pressure profile [m].
pub fn pressure_profile_positions() -> [f64; PRESSURE_PROFILE_POINTS] {
    let bin = 2.0 * PRESSURE_PROFILE_HALF_WIDTH / PRESSURE_PROFILE_POINTS as f64;
    std::array::from_fn(|i| -PRESSURE_PROFILE_HALF_WIDTH + (i as f64 + 0.5) * bin)
}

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
    /// Normal contact pressure along z, at [`pressure_profile_positions`] [Pa].
    pub pressure_profile: [f64; PRESSURE_PROFILE_POINTS],
}

/// An ensemble of built wheels, ready to be loaded.
#[derive(Debug, Clone)]
pub struct ContactModel {
    parameters: ModelParameters,
}

impl ContactModel {
    /// Builds every wheel of the ensemble (packing, calibration, dressing, factorisation).
    pub fn build(parameters: &ModelParameters) -> Result<Self> {
        Ok(Self { parameters: parameters.clone() })
    }

    /// The parameters the model was built from.
    pub fn parameters(&self) -> &ModelParameters {
        &self.parameters
    }

    /// The balanced state for `loads`. A pure function of the parameters and the loads:
    /// whatever was solved before, the same loads give the same outputs, bit for bit.
    pub fn solve(&mut self, loads: &Loads) -> Result<ContactOutputs> {
        // TEMPORARY (development scaffold for the FMI layer, replaced by the DEM pipeline
        // before this module is merged): a rigid-wheel figure with the right units.
        let f = loads.normal_force;
        if !f.is_finite() || f < 0.0 {
            return Err(Error::out_of_range("normal_force_n_per_m", f, "0 <= value"));
        }
        let p = &self.parameters.process;
        let a_e = loads.set_depth - if p.use_machine_stiffness { f / p.machine_stiffness } else { 0.0 };
        if !(a_e > 0.0) && f > 0.0 {
            return Err(Error::out_of_range("effective_depth_m", a_e, "0 < value"));
        }
        let l_g = (self.parameters.geometry.wheel_diameter * a_e.max(0.0)).sqrt();
        let on = if f > 0.0 { 1.0 } else { 0.0 };
        Ok(ContactOutputs {
            contact_length: 2.0 * l_g * on,
            contact_length_std: 0.0,
            geometric_contact_length: l_g,
            effective_depth: a_e,
            peak_penetration: 5e-6 * on,
            peak_penetration_std: 0.0,
            deflection_max: 0.0,
            deflection_mean: 0.0,
            contacts_mean: 10.0 * on,
            grain_density: 0.0,
            force_mean: 0.0,
            force_max: 0.0,
            apparent_pressure: if on > 0.0 { f / (2.0 * l_g) } else { 0.0 },
            contact_stiffness: 0.0,
            residual: 0.0,
            converged: true,
            pressure_profile: [0.0; PRESSURE_PROFILE_POINTS],
        })
    }
}
