//! The contact lengths a user would otherwise pick (MODEL.md section 9): the geometric
//! l_g = sqrt(d_s a_e) (paper Eq. 5) and the Rowe-Qi formula (paper ref. [17]),
//! l_c^2 = l_g^2 + 8 R_r^2 F_n' d_s / (pi E*), 1/E* = (1 - nu_s^2)/E_s + (1 - nu_w^2)/E_w.

use crate::parameters::BaselineParameters;

/// E*: the contact modulus of wheel and workpiece [Pa].
pub(crate) fn contact_modulus(wheel_modulus: f64, wheel_poisson: f64, baseline: &BaselineParameters) -> f64 {
    let w = &baseline;
    1.0 / ((1.0 - wheel_poisson * wheel_poisson) / wheel_modulus
        + (1.0 - w.workpiece_poisson_ratio * w.workpiece_poisson_ratio) / w.workpiece_young_modulus)
}

/// Rowe-Qi contact length [m] for a specific normal force F_n' [N/m].
pub(crate) fn rowe_qi_contact_length(
    geometric_contact_length: f64,
    normal_force: f64,
    wheel_diameter: f64,
    contact_modulus: f64,
    roughness_factor: f64,
) -> f64 {
    let elastic = 8.0 * roughness_factor * roughness_factor * normal_force * wheel_diameter
        / (std::f64::consts::PI * contact_modulus);
    (geometric_contact_length * geometric_contact_length + elastic).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rowe_qi_lengthens_the_geometric_contact_by_the_elastic_term() {
        // A46I8V-C-10: l_g 1.56 mm, 4.2 N/mm, E_s 32 GPa, nu 0.2, steel: E* = 29.13 GPa,
        // 8 * 25 * 4200 * 0.3 / (pi E*) = 2.754e-6 m^2 -> l_c = 2.277 mm.
        let e = contact_modulus(32e9, 0.2, &BaselineParameters::default());
        assert!((e - 29.13e9).abs() < 0.01e9, "{e}");
        let l = rowe_qi_contact_length(1.56e-3, 4.2e3, 0.3, e, 5.0);
        assert!((l - 2.277e-3).abs() < 0.002e-3, "{l}");
        assert_eq!(rowe_qi_contact_length(1.56e-3, 0.0, 0.3, e, 5.0), 1.56e-3);
    }
}
