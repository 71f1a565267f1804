//! What one solved wheel gives for one set of loads ([`WheelResult`]: the per-wheel figures
//! that the ensemble's summary, [`crate::ensemble`], averages), and the bins of the pressure
//! profile.

use serde::Serialize;

use crate::contact::Equilibrium;

/// Number of points of the contact-pressure profile along z.
pub const PRESSURE_PROFILE_POINTS: usize = 20;

/// Half-width of the window of the pressure profile, centred on the bottom point A [m].
pub const PRESSURE_PROFILE_HALF_WIDTH: f64 = 5e-3;

/// z position of the centre of each bin of the pressure profile [m].
pub fn pressure_profile_positions() -> [f64; PRESSURE_PROFILE_POINTS] {
    let bin = 2.0 * PRESSURE_PROFILE_HALF_WIDTH / PRESSURE_PROFILE_POINTS as f64;
    std::array::from_fn(|i| -PRESSURE_PROFILE_HALF_WIDTH + (i as f64 + 0.5) * bin)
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
    /// Pressure along z at [`pressure_profile_positions`] [Pa].
    pub pressure_profile: [f64; PRESSURE_PROFILE_POINTS],
}

impl WheelResult {
    /// The figures of a balanced state of a slice `width` wide [m], with its contact
    /// stiffness [N/m^2].
    pub(crate) fn from_equilibrium(equilibrium: Equilibrium, contact_stiffness: f64, width: f64) -> Self {
        let n_c = equilibrium.contacts.len();
        let deflection_max = equilibrium.displacement.iter().map(|d| d.norm()).fold(0.0, f64::max);
        let (mut sum_deflection, mut sum_force, mut force_max) = (0.0, 0.0, 0.0f64);
        let positions = pressure_profile_positions();
        let bin = positions[1] - positions[0];
        let mut pressure = [0.0; PRESSURE_PROFILE_POINTS];
        for c in &equilibrium.contacts {
            sum_deflection += equilibrium.displacement[c.candidate].norm();
            sum_force += c.force;
            force_max = force_max.max(c.force);
            let k = ((c.z - positions[0]) / bin + 0.5).floor();
            if k >= 0.0 && (k as usize) < pressure.len() {
                pressure[k as usize] += c.force / (bin * width);
            }
        }
        let mean = |s: f64| if n_c > 0 { s / n_c as f64 } else { 0.0 };
        let grain_density = if equilibrium.contact_length > 0.0 {
            n_c as f64 / (equilibrium.contact_length * width)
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
