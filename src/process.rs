//! The process relations of surface grinding that feed the contact (paper Eqs. 5, 18, 23, 24,
//! 27): the workpiece's yield stress, the effective depth of cut, the geometric contact
//! length, the maximum uncut chip thickness and the wheel's angular speed.

use crate::error::Result;
use crate::parameters::field::{SET_DEPTH, TANGENTIAL_FORCE};
use crate::parameters::{JohnsonCookState, Loads, ProcessParameters};

/// Johnson-Cook effective yield stress (paper Eq. 27, tool-steel constants as printed, m = 1)
/// [Pa]: [1860 + 477 eps^0.18] [1 + 0.012 ln(rate / rate_0)] [1 - (T - 280)/(1763 - 280)] MPa.
/// The state is one that `ModelParameters::check` passed.
pub(crate) fn johnson_cook(state: &JohnsonCookState) -> f64 {
    let hardening = 1860.0 + 477.0 * state.plastic_strain.powf(0.18);
    let rate = 1.0 + 0.012 * (state.strain_rate / state.reference_strain_rate).ln();
    let thermal = 1.0 - (state.temperature - 280.0) / (1763.0 - 280.0);
    hardening * rate * thermal * 1e6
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
pub(crate) fn wheel_angular_speed(cutting_speed: f64, wheel_diameter: f64) -> f64 {
    let rpm = 60.0 * cutting_speed / (std::f64::consts::PI * wheel_diameter);
    std::f64::consts::PI * rpm / 30.0
}

/// The loads of one solve and what they give, derived once: the effective depth of cut
/// (Eq. 24) and the force ratio (Eq. 19).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LoadCase {
    /// The loads, checked.
    pub loads: Loads,
    /// a_e [m].
    pub effective_depth: f64,
    /// mu = F_t' / F_n' [-].
    pub force_ratio: f64,
}

/// The effective depth of cut (Eq. 24) and the force ratio (Eq. 19) of the loads (their range
/// check, `Loads::check`, is in `parameters::field`).
impl Loads {
    /// The load case of these loads under the process `p` (which passed
    /// `ModelParameters::check`): the loads checked, a_e and mu.
    pub(crate) fn resolve(&self, p: &ProcessParameters) -> Result<LoadCase> {
        Ok(LoadCase {
            loads: *self,
            effective_depth: self.effective_depth(p)?,
            force_ratio: self.force_ratio()?,
        })
    }

    /// a_e for `loads` (Eq. 24, or a_e = a), checked: positive whenever there is a load [m].
    /// `p` passed `ModelParameters::check`.
    pub(crate) fn effective_depth(&self, p: &ProcessParameters) -> Result<f64> {
        self.check()?;
        let loads = self;
        let a_e = if p.use_machine_stiffness {
            effective_depth(loads.set_depth, loads.normal_force, p.machine_stiffness)
        } else {
            loads.set_depth
        };
        if loads.normal_force > 0.0 && !(a_e > 0.0) {
            return Err(SET_DEPTH.error(
                loads.set_depth,
                format!("a depth that leaves a_e = a - F_n'/k_m > 0 under the load (a_e = {a_e} m)"),
            ));
        }
        Ok(a_e.max(0.0))
    }

    /// mu = F_t' / F_n' (Eq. 19), in (0, 2]; 0.5 when there is no normal force.
    pub(crate) fn force_ratio(&self) -> Result<f64> {
        let loads = self;
        if loads.normal_force == 0.0 {
            return Ok(0.5);
        }
        let mu = loads.tangential_force / loads.normal_force;
        if !(mu.is_finite() && mu > 0.0 && mu <= 2.0) {
            return Err(TANGENTIAL_FORCE
                .error(loads.tangential_force, format!("0 < F_t' <= 2 F_n' (mu = F_t'/F_n' = {mu})")));
        }
        Ok(mu)
    }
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
        assert!((johnson_cook(&state) - 2337e6).abs() < 1.0);
        let hot = JohnsonCookState { temperature: 1763.0, ..state };
        assert!(johnson_cook(&hot).abs() < 1e-6);
    }

    #[test]
    fn geometric_contact_length_with_machine_stiffness_reproduces_table_3() {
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
    fn wheel_angular_speed_is_twice_the_cutting_speed_over_the_diameter() {
        assert!((wheel_angular_speed(24.0, 0.3) - 160.0).abs() < 1e-9);
    }

    use crate::parameters::ModelParameters;

    fn loads(normal_force: f64, tangential_force: f64, set_depth: f64) -> Loads {
        Loads { normal_force, tangential_force, set_depth }
    }

    #[test]
    fn bad_loads_are_errors_that_name_the_input() {
        let p = ModelParameters::default();
        let named = |l: Loads, field: &str| {
            let e = l.effective_depth(&p.process).and_then(|_| l.force_ratio()).unwrap_err();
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
        assert_eq!(loads(0.0, 0.0, 0.0).effective_depth(&p.process).unwrap(), 0.0);
        assert!(loads(0.0, 0.0, 0.0).force_ratio().is_ok());
    }

    #[test]
    fn effective_depth_follows_eq_24_or_the_set_depth() {
        let mut p = ModelParameters::default();
        let l = Loads::default();
        let a_e = l.effective_depth(&p.process).unwrap();
        assert!((a_e - (10e-6 - 9.3e3 / 2.2e9)).abs() < 1e-18);
        p.process.use_machine_stiffness = false;
        assert_eq!(l.effective_depth(&p.process).unwrap(), 10e-6);
    }
}
