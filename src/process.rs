//! The process relations of surface grinding that feed the contact (paper Eqs. 5, 18, 23, 24,
//! 27): the workpiece's yield stress, the effective depth of cut, the geometric contact
//! length, the maximum uncut chip thickness and the wheel's angular speed.

use crate::error::{check_positive, check_range, Result};
use crate::parameters::JohnsonCookState;

/// Johnson-Cook effective yield stress (paper Eq. 27, tool-steel constants as printed, m = 1)
/// [Pa]: [1860 + 477 eps^0.18] [1 + 0.012 ln(rate / rate_0)] [1 - (T - 280)/(1763 - 280)] MPa.
pub fn johnson_cook(state: &JohnsonCookState) -> Result<f64> {
    check_range("plastic_strain", state.plastic_strain, 0.0, 100.0)?;
    check_positive("strain_rate_per_s", state.strain_rate, 1e12)?;
    check_positive("reference_strain_rate_per_s", state.reference_strain_rate, 1e12)?;
    check_range("temperature_k", state.temperature, 280.0, 1763.0)?;
    let hardening = 1860.0 + 477.0 * state.plastic_strain.powf(0.18);
    let rate = 1.0 + 0.012 * (state.strain_rate / state.reference_strain_rate).ln();
    let thermal = 1.0 - (state.temperature - 280.0) / (1763.0 - 280.0);
    Ok(hardening * rate * thermal * 1e6)
}

/// Effective depth of cut a_e = a - F_n' / k_m (paper Eq. 24) [m].
pub fn effective_depth(set_depth: f64, normal_force: f64, machine_stiffness: f64) -> f64 {
    set_depth - normal_force / machine_stiffness
}

/// Geometric contact length l_g = sqrt(d_s a_e) (paper Eq. 5) [m].
pub fn geometric_contact_length(wheel_diameter: f64, effective_depth: f64) -> f64 {
    (wheel_diameter * effective_depth.max(0.0)).sqrt()
}

/// Maximum uncut chip thickness h_cu,MAX = 2 L (v_w / v_s) sqrt(a_e / d_s) (paper Eq. 18) [m].
pub fn max_uncut_chip_thickness(
    grit_spacing: f64,
    work_speed: f64,
    cutting_speed: f64,
    effective_depth: f64,
    wheel_diameter: f64,
) -> f64 {
    2.0 * grit_spacing * work_speed / cutting_speed * (effective_depth.max(0.0) / wheel_diameter).sqrt()
}

/// Angular speed of the wheel omega = pi N_s / 30 with N_s = 60 v_s / (pi d_s) (paper Eq. 23),
/// i.e. 2 v_s / d_s [rad/s].
pub fn wheel_angular_speed(cutting_speed: f64, wheel_diameter: f64) -> f64 {
    let rpm = 60.0 * cutting_speed / (std::f64::consts::PI * wheel_diameter);
    std::f64::consts::PI * rpm / 30.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn johnson_cook_at_room_temperature_and_reference_rate_is_the_hardening_term() {
        let state = JohnsonCookState {
            plastic_strain: 1.0,
            strain_rate: 1.0,
            reference_strain_rate: 1.0,
            temperature: 280.0,
        };
        assert!((johnson_cook(&state).unwrap() - 2337e6).abs() < 1.0);
        let hot = JohnsonCookState { temperature: 1763.0, ..state };
        assert!(johnson_cook(&hot).unwrap().abs() < 1e-6);
    }

    #[test]
    fn geometric_length_with_machine_stiffness_reproduces_table_3() {
        // A46I8V-C-10: a = 10 um, F_n' = 4.2 N/mm, k_m = 2.2 N/(mm um): l_g = 1.56 mm.
        let a_e = effective_depth(10e-6, 4.2e3, 2.2e9);
        let l_g = geometric_contact_length(0.3, a_e);
        assert!((l_g - 1.56e-3).abs() < 0.01e-3, "{l_g}");
    }

    #[test]
    fn eq18_gives_the_table_1_chip_thickness_with_the_mean_grit_spacing() {
        // A46I8V-M-10: a_e = 5.77 um, L = 2.1 mm -> about 0.39 um (Table 1).
        let h = max_uncut_chip_thickness(2.1e-3, 0.5, 24.0, 5.77e-6, 0.3);
        assert!((h - 0.385e-6).abs() < 0.01e-6, "{h}");
    }

    #[test]
    fn wheel_speed_is_twice_the_cutting_speed_over_the_diameter() {
        assert!((wheel_angular_speed(24.0, 0.3) - 160.0).abs() < 1e-9);
    }
}
