//! The single-grit contact law (paper Eqs. 17, 21): Shaw's hardness analogy on a spherical
//! cutting edge. The process relations it is fed from (Eqs. 5, 18, 23, 24, 27) are in
//! [`crate::process`].

use crate::parameters::ShawFactorReading;

/// Shaw's hardness analogy with a viscoplastic workpiece (paper Eq. 21): the normal reaction
/// on a spherical cutting edge of radius rho_s that penetrates delta,
/// f_c = 3 sigma_y pi a^2 phi(mu), with a^2 = rho_s^2 sin^2(arccos((rho_s - delta)/rho_s))
/// = 2 rho_s delta - delta^2 and phi = sin(arctan mu) as printed or cos(arctan mu)
/// ([`ShawFactorReading`]) [N]. Zero for delta <= 0; beyond delta = rho_s the contact radius
/// stays rho_s (the tip model no longer holds: see [`GritLaw::overloaded`]).
pub fn shaw_force(
    delta: f64,
    sharpness: f64,
    yield_stress: f64,
    force_ratio: f64,
    reading: ShawFactorReading,
) -> f64 {
    ShawLaw::new(yield_stress, force_ratio, reading).force(delta, sharpness)
}

/// A single-grit contact law: everything the contact iteration, the explicit solver's
/// contact load and the overload warning ask of a grit. The contact settings carry the law of
/// their load case ([`crate::contact::ContactSettings::law`], generic over it); another law is
/// another implementation of this trait there (docs/ARCHITECTURE.md). A law is plain data,
/// shared by the explicit solver's threads.
pub trait GritLaw: Send + Sync {
    /// Normal reaction of a tip of radius rho_s = `sharpness` that penetrates delta [N];
    /// zero for delta <= 0 and non-decreasing in delta.
    fn force(&self, delta: f64, sharpness: f64) -> f64;
    /// d force / d delta [N/m].
    fn stiffness(&self, delta: f64, sharpness: f64) -> f64;
    /// Whether delta is beyond what the law models (its force is then capped: a warning).
    fn overloaded(&self, delta: f64, sharpness: f64) -> bool;
    /// The force and penetration of a tip that its own force lifts: f = force(delta_0 - c f)
    /// for a free penetration delta_0 and a self-compliance c >= 0 [m/N] [N, m].
    fn yielding_force(&self, free_penetration: f64, self_compliance: f64, sharpness: f64) -> (f64, f64);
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
}

impl GritLaw for ShawLaw {
    /// d f_c / d delta [N/m]: 6 sigma_y pi (rho_s - delta) phi(mu) inside the tip, 0 beyond it
    /// and out of contact.
    fn stiffness(&self, delta: f64, sharpness: f64) -> f64 {
        if delta <= 0.0 || delta >= sharpness {
            return 0.0;
        }
        2.0 * self.scale * (sharpness - delta) * self.factor
    }

    /// f_c for penetration delta of a tip of radius rho_s = `sharpness` [N].
    #[inline]
    fn force(&self, delta: f64, sharpness: f64) -> f64 {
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
    fn yielding_force(&self, free_penetration: f64, self_compliance: f64, sharpness: f64) -> (f64, f64) {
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

    /// Beyond the spherical tip (delta > rho_s).
    fn overloaded(&self, delta: f64, sharpness: f64) -> bool {
        delta > sharpness
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    const SINE: ShawFactorReading = ShawFactorReading::SineAsPrinted;

    /// Eq. 21 by hand for rho_s 29 um, delta 5 um, sigma_y 810 MPa, mu 0.49 (sine reading):
    /// a^2 = 2*29*5 - 25 = 265 um^2; sin(atan 0.49) = 0.49/sqrt(1.2401) = 0.44001525;
    /// f = 3 * 810e6 * pi * 265e-12 * 0.44001525 = 0.890163426 N [N].
    pub(crate) const HAND_COMPUTED_FORCE: f64 = 0.890_163_426;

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
        let f = shaw_force(5e-6, 29e-6, 810e6, 0.49, SINE);
        // The constant has 9 digits: its rounding is below 1e-9 of it.
        assert!((f - HAND_COMPUTED_FORCE).abs() < 1e-9 * HAND_COMPUTED_FORCE, "{f}");
    }

    #[test]
    fn shaw_force_is_zero_out_of_contact_and_capped_beyond_the_tip() {
        assert_eq!(shaw_force(-1e-6, 29e-6, 810e6, 0.5, SINE), 0.0);
        let at_tip = shaw_force(29e-6, 29e-6, 810e6, 0.5, SINE);
        assert_eq!(shaw_force(40e-6, 29e-6, 810e6, 0.5, SINE), at_tip);
        let law = ShawLaw::new(810e6, 0.5, SINE);
        assert!(law.overloaded(40e-6, 29e-6) && !law.overloaded(20e-6, 29e-6));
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
}
