//! The single-grit contact law and the process relations it needs (paper Eqs. 5, 17-24, 27).

use crate::error::{check_positive, check_range, Result};
use crate::parameters::{JohnsonCookState, ShawFactorReading};

/// Shaw's hardness analogy with a viscoplastic workpiece (paper Eq. 21): the normal reaction
/// on a spherical cutting edge of radius rho_s that penetrates delta,
/// f_c = 3 sigma_y pi a^2 phi(mu), with a^2 = rho_s^2 sin^2(arccos((rho_s - delta)/rho_s))
/// = 2 rho_s delta - delta^2 and phi = sin(arctan mu) as printed or cos(arctan mu)
/// ([`ShawFactorReading`]) [N]. Zero for delta <= 0; beyond delta = rho_s the contact radius
/// stays rho_s (the tip model no longer holds: see [`tip_overloaded`]).
pub fn shaw_force(
    delta: f64,
    sharpness: f64,
    yield_stress: f64,
    force_ratio: f64,
    reading: ShawFactorReading,
) -> f64 {
    ShawLaw::new(yield_stress, force_ratio, reading).force(delta, sharpness)
}

/// [`shaw_force`] with the factors of one load case evaluated once (the contact iteration
/// calls it many times per grit); the same value, bit for bit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShawLaw {
    /// 3 sigma_y pi [Pa].
    scale: f64,
    /// phi(mu): sin(arctan mu) or cos(arctan mu) [-].
    factor: f64,
}

impl ShawLaw {
    /// The law for yield stress sigma_y [Pa], force ratio mu [-] and the reading of Eq. 21's
    /// factor.
    pub fn new(yield_stress: f64, force_ratio: f64, reading: ShawFactorReading) -> Self {
        let factor = match reading {
            ShawFactorReading::SineAsPrinted => force_ratio.atan().sin(),
            ShawFactorReading::CosineResultant => force_ratio.atan().cos(),
        };
        Self { scale: 3.0 * yield_stress * std::f64::consts::PI, factor }
    }

    /// d f_c / d delta [N/m]: 6 sigma_y pi (rho_s - delta) phi(mu) inside the tip, 0 beyond it
    /// and out of contact.
    pub fn stiffness(&self, delta: f64, sharpness: f64) -> f64 {
        if delta <= 0.0 || delta >= sharpness {
            return 0.0;
        }
        2.0 * self.scale * (sharpness - delta) * self.factor
    }

    /// f_c for penetration delta of a tip of radius rho_s = `sharpness` [N].
    #[inline]
    pub fn force(&self, delta: f64, sharpness: f64) -> f64 {
        if delta <= 0.0 {
            return 0.0;
        }
        let d = delta.min(sharpness);
        let contact_radius_sq = 2.0 * sharpness * d - d * d;
        self.scale * contact_radius_sq * self.factor
    }

    /// The force and penetration of a tip that its own force lifts: f = f_c(delta_0 - c f),
    /// for a free penetration delta_0 (the grit's reach without its own force) and a
    /// self-compliance c >= 0 [m/N]. Unique, since f_c grows with delta: below the cap,
    /// S c delta^2 - (2 rho_s S c + 1) delta + delta_0 = 0 with S = 3 sigma_y pi sin(arctan mu),
    /// whose smaller root is taken in the cancellation-free form 2 delta_0 / (b + sqrt(b^2 -
    /// 4 S c delta_0)); beyond delta = rho_s the force is the cap and delta = delta_0 - c f.
    /// With c = 0 it is ([`ShawLaw::force`] (delta_0), delta_0) [N, m].
    #[inline]
    pub fn yielding_force(&self, free_penetration: f64, self_compliance: f64, sharpness: f64) -> (f64, f64) {
        if free_penetration <= 0.0 {
            return (0.0, free_penetration);
        }
        if self_compliance <= 0.0 {
            return (self.force(free_penetration, sharpness), free_penetration);
        }
        let sc = self.scale * self.factor * self_compliance;
        let cap = self.scale * self.factor * sharpness * sharpness;
        if free_penetration - self_compliance * cap >= sharpness {
            return (cap, free_penetration - self_compliance * cap);
        }
        let b = 2.0 * sharpness * sc + 1.0;
        let delta = 2.0 * free_penetration / (b + (b * b - 4.0 * sc * free_penetration).max(0.0).sqrt());
        (self.force(delta, sharpness), delta)
    }
}

/// Whether a penetration exceeds the spherical tip (delta > rho_s): the force is then capped
/// and a warning is due.
pub fn tip_overloaded(delta: f64, sharpness: f64) -> bool {
    delta > sharpness
}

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

    const SINE: ShawFactorReading = ShawFactorReading::SineAsPrinted;

    #[test]
    fn the_cosine_reading_carries_the_normal_share_of_the_hardness_resultant() {
        // f_n = H A cos(arctan mu), f_t = mu f_n: their resultant is H A, whatever mu.
        let (delta, rho, s) = (5e-6, 29e-6, 810e6);
        let full = 3.0 * s * std::f64::consts::PI * (2.0 * rho * delta - delta * delta);
        for mu in [0.0, 0.3, 0.55, 1.0] {
            let f_n = shaw_force(delta, rho, s, mu, ShawFactorReading::CosineResultant);
            assert!(((f_n * f_n * (1.0 + mu * mu)).sqrt() / full - 1.0).abs() < 1e-12, "{mu}");
        }
        assert_eq!(shaw_force(delta, rho, s, 0.0, SINE), 0.0);
    }

    #[test]
    fn shaw_force_matches_a_hand_computation() {
        // rho_s 29 um, delta 5 um, sigma_y 810 MPa, mu 0.49:
        // a^2 = 2*29*5 - 25 = 265 um^2; sin(atan 0.49) = 0.49/sqrt(1.2401) = 0.440015
        // f = 3 * 810e6 * pi * 265e-12 * 0.440015 = 0.890171 N.
        let f = shaw_force(5e-6, 29e-6, 810e6, 0.49, SINE);
        assert!((f - 0.890_171).abs() < 1e-5, "{f}");
    }

    #[test]
    fn shaw_force_is_zero_out_of_contact_and_capped_beyond_the_tip() {
        assert_eq!(shaw_force(-1e-6, 29e-6, 810e6, 0.5, SINE), 0.0);
        let at_tip = shaw_force(29e-6, 29e-6, 810e6, 0.5, SINE);
        assert_eq!(shaw_force(40e-6, 29e-6, 810e6, 0.5, SINE), at_tip);
        assert!(tip_overloaded(40e-6, 29e-6) && !tip_overloaded(20e-6, 29e-6));
    }

    #[test]
    fn a_yielding_tip_balances_its_own_lift() {
        let law = ShawLaw::new(810e6, 0.55, ShawFactorReading::CosineResultant);
        let rho = 29e-6;
        for (free, c) in [(5e-6, 1e-7), (8e-6, 1.1e-5), (2e-6, 1e-4), (40e-6, 1e-6), (29.5e-6, 3e-7)] {
            let (f, delta) = law.yielding_force(free, c, rho);
            // f = f_c(delta) and delta = free - c f, to rounding.
            assert!(
                (f - law.force(delta, rho)).abs() <= 1e-12 * f.max(1.0),
                "{free} {c}: {f} vs {}",
                law.force(delta, rho)
            );
            assert!(
                (delta - (free - c * f)).abs() <= 1e-12 * free,
                "{free} {c}: {delta} vs {}",
                free - c * f
            );
            assert!(f > 0.0 && f < law.force(free, rho) + 1e-15);
        }
        assert_eq!(law.yielding_force(5e-6, 0.0, rho), (law.force(5e-6, rho), 5e-6));
        assert_eq!(law.yielding_force(-1e-6, 1e-6, rho).0, 0.0);
    }

    #[test]
    fn shaw_stiffness_is_the_derivative_of_the_force() {
        let (rho, s, mu) = (27e-6, 810e6, 0.45);
        for delta in [0.5e-6, 3e-6, 10e-6, 20e-6] {
            let h = 1e-10;
            let numeric = (shaw_force(delta + h, rho, s, mu, SINE) - shaw_force(delta - h, rho, s, mu, SINE))
                / (2.0 * h);
            let exact = ShawLaw::new(s, mu, SINE).stiffness(delta, rho);
            assert!((numeric / exact - 1.0).abs() < 1e-6, "{delta}: {numeric} vs {exact}");
        }
    }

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
