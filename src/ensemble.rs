//! The ensemble's outputs: what the wheels of one model give for one set of loads, averaged
//! (the means and spreads every front end reports), below both the exact solves of
//! [`crate::model`] and the response map of [`crate::response`].

use serde::{Deserialize, Serialize};

use crate::parameters::{Loads, ModelParameters};
use crate::pipeline::{WheelResult, PRESSURE_PROFILE_POINTS};
use crate::process::geometric_contact_length;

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

/// The Real fields of `a` and `b` combined by `f` (field by field); flags false, counts 0.
pub(crate) fn combine(a: &ContactOutputs, b: &ContactOutputs, f: impl Fn(f64, f64) -> f64) -> ContactOutputs {
    ContactOutputs {
        contact_length: f(a.contact_length, b.contact_length),
        contact_length_std: f(a.contact_length_std, b.contact_length_std),
        geometric_contact_length: f(a.geometric_contact_length, b.geometric_contact_length),
        effective_depth: f(a.effective_depth, b.effective_depth),
        peak_penetration: f(a.peak_penetration, b.peak_penetration),
        peak_penetration_std: f(a.peak_penetration_std, b.peak_penetration_std),
        deflection_max: f(a.deflection_max, b.deflection_max),
        deflection_mean: f(a.deflection_mean, b.deflection_mean),
        contacts_mean: f(a.contacts_mean, b.contacts_mean),
        grain_density: f(a.grain_density, b.grain_density),
        force_mean: f(a.force_mean, b.force_mean),
        force_max: f(a.force_max, b.force_max),
        apparent_pressure: f(a.apparent_pressure, b.apparent_pressure),
        contact_stiffness: f(a.contact_stiffness, b.contact_stiffness),
        residual: f(a.residual, b.residual),
        converged: false,
        unconverged_wheels: 0,
        tip_overloaded: false,
        pressure_profile: std::array::from_fn(|i| f(a.pressure_profile[i], b.pressure_profile[i])),
    }
}

/// Mean and sample standard deviation.
fn mean_std(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let v: Vec<f64> = values.collect();
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = if v.len() > 1 { v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0) } else { 0.0 };
    (mean, var.sqrt())
}

/// The wheels the means of `outputs` are over, of an ensemble of `wheels`: those that
/// converged, or all of them when none did ([`summarise`]).
pub fn wheels_of_the_means(outputs: &ContactOutputs, wheels: u32) -> u32 {
    if outputs.unconverged_wheels >= wheels {
        wheels
    } else {
        wheels - outputs.unconverged_wheels
    }
}

/// Ensemble outputs from the wheel results (means over the converged wheels, in wheel order;
/// over all of them if none converged).
pub(crate) fn summarise(
    parameters: &ModelParameters,
    loads: &Loads,
    a_e: f64,
    all: &[WheelResult],
) -> ContactOutputs {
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
