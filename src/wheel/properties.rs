//! Bulk properties of the wheel from its designation (paper Eqs. 6-8, Fig. 12), with the
//! user's overrides applied and range-checked.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::parameters::field::{
    DENSITY, GRAIN_SIZE_HALF_RANGE, MEASURED_GRAIN_DENSITY, POISSON_RATIO, YOUNG_MODULUS,
};
use crate::parameters::WheelParameters;
use crate::units::mm_to_m;
use crate::wheel::designation::{Designation, FEPA_F_MACROGRITS, MAX_STRUCTURE};
use crate::wheel::grade;

/// Random dense packing limit of spheres: V_g must stay below it.
pub(crate) const DENSE_PACKING_LIMIT: f64 = 0.64;
/// Smallest V_g the packing is meant for (a looser body is not a bonded wheel).
pub(crate) const MIN_VOLUME_FRACTION: f64 = 0.2;

/// Bulk properties of one wheel, SI units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WheelProperties {
    /// Mean grain diameter d_g [m] (Eq. 6).
    pub mean_grain_diameter: f64,
    /// Half-range mu_g of the uniform grain-size distribution on [d_g - mu_g, d_g + mu_g] [m]
    /// (Eq. 7, or the user's value).
    pub grain_size_half_range: f64,
    /// Volume fraction of abrasive V_g [-] (Eq. 8).
    pub volume_fraction: f64,
    /// Young's modulus E_s [Pa] (grade table, or the user's sonic value).
    pub young_modulus: f64,
    /// Poisson's ratio nu_s [-].
    pub poisson_ratio: f64,
    /// Bulk density of the wheel [kg/m^3].
    pub density: f64,
}

/// Mean grain diameter d_g = 15.2 / M mm of mesh M (Eq. 6) [m].
pub fn mean_grain_diameter(mesh: u32) -> f64 {
    mm_to_m(15.2 / f64::from(mesh))
}

/// Half-range mu_g = (d_g1 - d_g2) / 2 (Eq. 7) [m], d_g1 and d_g2 the Eq. 6 sizes of the next
/// coarser and next finer grit of the FEPA F series. At an end of the series the one
/// neighbour is mirrored: mu_g = |d_g - d_g(neighbour)|.
pub fn grain_size_half_range(mesh: u32) -> Result<f64> {
    let Some(i) = FEPA_F_MACROGRITS.iter().position(|m| *m == mesh) else {
        return Err(Error::OutOfRange {
            field: "mesh",
            value: mesh.to_string(),
            allowed: "a FEPA F macrogrit number (4 ... 220)".into(),
        });
    };
    let d = |j: usize| mean_grain_diameter(FEPA_F_MACROGRITS[j]);
    let last = FEPA_F_MACROGRITS.len() - 1;
    Ok(match i {
        0 => d(0) - d(1),
        _ if i == last => d(last - 1) - d(last),
        _ => (d(i - 1) - d(i + 1)) / 2.0,
    })
}

/// Volume fraction of abrasive V_g = 2 (32 - S) % of structure number S (Eq. 8) [-].
pub fn volume_fraction(structure: u32) -> f64 {
    2.0 * (32.0 - f64::from(structure)) / 100.0
}

impl WheelProperties {
    /// The properties of `parameters.designation`, with the overrides of `parameters`.
    ///
    /// Checks: E_s 1..200 GPa, 0 < nu_s < 0.5, density 500..6000 kg/m^3, 0 <= mu_g < d_g,
    /// 0.2 <= V_g < 0.64 (the dense packing limit; structure 0 reaches it).
    ///
    /// Density when not given: grain density of the abrasive times V_g (3950 V_g for
    /// alumina), the grains alone. Table 1 gives 1854 and 2096 kg/m^3 for A46I8V and A60K7V;
    /// the estimate, 1896 and 1975, is +2 % and -6 % off. It only feeds the element masses
    /// (centrifugal force, explicit dynamics).
    pub fn from_parameters(parameters: &WheelParameters) -> Result<Self> {
        let designation = Designation::parse(&parameters.designation)?;
        let mean_grain_diameter = mean_grain_diameter(designation.mesh);

        let volume_fraction = volume_fraction(designation.structure);
        if !(MIN_VOLUME_FRACTION..DENSE_PACKING_LIMIT).contains(&volume_fraction) {
            return Err(Error::Designation {
                designation: parameters.designation.clone(),
                field: "structure",
                value: designation.structure.to_string(),
                allowed: format!(
                    "1..{MAX_STRUCTURE}: V_g = 2 (32 - S) % (Eq. 8) = {volume_fraction} must be \
                     below the dense packing limit {DENSE_PACKING_LIMIT} and at least \
                     {MIN_VOLUME_FRACTION}"
                ),
            });
        }

        let young_modulus = match parameters.young_modulus {
            Some(e) => YOUNG_MODULUS.check(e)?,
            None => grade::young_modulus(designation.grade)?,
        };

        let nu = parameters.poisson_ratio;
        POISSON_RATIO.check(nu)?;

        let density = match parameters.density {
            Some(rho) => DENSITY.check(rho)?,
            None => designation.abrasive_material().grain_density() * volume_fraction,
        };

        let grain_size_half_range = match parameters.grain_size_half_range {
            Some(mu) => {
                if !(mu.is_finite() && mu >= 0.0 && mu < mean_grain_diameter) {
                    return Err(
                        GRAIN_SIZE_HALF_RANGE.error(mu, format!("0 <= value < d_g = {mean_grain_diameter}"))
                    );
                }
                mu
            }
            None => grain_size_half_range(designation.mesh)?,
        };

        Ok(Self {
            mean_grain_diameter,
            grain_size_half_range,
            volume_fraction,
            young_modulus,
            poisson_ratio: nu,
            density,
        })
    }

    /// Static (theoretical) surface grain density G_o = 6 V_g / (pi d_g^2) of a plane cut
    /// through the wheel body (Eq. 4) [1/m^2].
    pub(crate) fn static_grain_density(&self) -> f64 {
        6.0 * self.volume_fraction / (std::f64::consts::PI * self.mean_grain_diameter.powi(2))
    }

    /// Mean grain dimension removed by bond fracture d_b = d_g (1 - G_dyn / G_o) (Malkin,
    /// Eq. 3 solved for d_b) [m], from a measured dynamic grain density G_dyn [1/m^2];
    /// 0 < G_dyn <= G_o, so that 0 <= d_b < d_g.
    pub fn bond_fracture_depth(&self, measured_grain_density: f64) -> Result<f64> {
        let g_o = self.static_grain_density();
        let g = measured_grain_density;
        if !(g.is_finite() && g > 0.0 && g <= g_o) {
            return Err(MEASURED_GRAIN_DENSITY.error(g, format!("0 < value <= G_o = {g_o} (Eq. 4)")));
        }
        Ok(self.mean_grain_diameter * (1.0 - g / g_o))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wheel(designation: &str) -> WheelParameters {
        WheelParameters { designation: designation.into(), ..WheelParameters::default() }
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn a46i8v_has_the_table_1_grain_size_volume_fraction_and_modulus() {
        let p = WheelProperties::from_parameters(&wheel("A46I8V")).unwrap();
        assert!(rel(p.mean_grain_diameter, 0.3304e-3) < 2e-4, "{}", p.mean_grain_diameter);
        assert_eq!(p.volume_fraction, 0.48);
        assert_eq!(p.young_modulus, 32e9);
        assert_eq!(p.poisson_ratio, 0.2);
        // No density given: the grains' 3950 kg/m^3 times V_g (Table 1's 1854 comes through
        // `ModelParameters::resolved`).
        assert_eq!(p.density, 3950.0 * 0.48);
        let given = WheelParameters { density: Some(1854.0), ..wheel("A46I8V") };
        assert_eq!(WheelProperties::from_parameters(&given).unwrap().density, 1854.0);
        // Eq. 7 with F40 and F54: (0.380 - 0.2815) / 2 mm.
        assert!(rel(p.grain_size_half_range, 0.04926e-3) < 1e-3, "{}", p.grain_size_half_range);
    }

    #[test]
    fn a60k7v_has_the_table_1_grain_size_volume_fraction_and_modulus() {
        let p = WheelProperties::from_parameters(&wheel("A60K7V")).unwrap();
        assert!(rel(p.mean_grain_diameter, 0.2533e-3) < 2e-4, "{}", p.mean_grain_diameter);
        assert_eq!(p.volume_fraction, 0.50);
        assert_eq!(p.young_modulus, 43e9);
        // Eq. 7 with F54 and F70: (0.2815 - 0.2171) / 2 mm.
        assert!(rel(p.grain_size_half_range, 0.03217e-3) < 1e-3, "{}", p.grain_size_half_range);
    }

    #[test]
    fn grain_size_half_range_mirrors_the_one_neighbour_at_the_series_ends() {
        let coarsest = grain_size_half_range(4).unwrap();
        assert!(rel(coarsest, mm_to_m(15.2 / 4.0 - 15.2 / 5.0)) < 1e-12);
        let finest = grain_size_half_range(220).unwrap();
        assert!(rel(finest, mm_to_m(15.2 / 180.0 - 15.2 / 220.0)) < 1e-12);
        for m in FEPA_F_MACROGRITS {
            let mu = grain_size_half_range(m).unwrap();
            assert!(mu > 0.0 && mu < mean_grain_diameter(m), "F{m}: mu_g {mu}");
        }
        assert!(grain_size_half_range(47).is_err());
    }

    #[test]
    fn estimated_density_is_alumina_grains_at_v_g() {
        let params = WheelParameters { density: None, ..wheel("A46I8V") };
        let p = WheelProperties::from_parameters(&params).unwrap();
        assert!(rel(p.density, 3950.0 * 0.48) < 1e-12);
        // Against Table 1's 1854 kg/m^3: within +3 %.
        assert!(rel(p.density, 1854.0) < 0.03);
        let params = WheelParameters { density: None, ..wheel("A60K7V") };
        let p = WheelProperties::from_parameters(&params).unwrap();
        // Against Table 1's 2096 kg/m^3: within 6 % (the estimate is 5.8 % low).
        assert!(rel(p.density, 2096.0) < 0.06);
    }

    #[test]
    fn overrides_replace_the_derived_values() {
        let params = WheelParameters {
            young_modulus: Some(35e9),
            poisson_ratio: 0.25,
            density: Some(2000.0),
            grain_size_half_range: Some(0.1e-3),
            ..wheel("A46I8V")
        };
        let p = WheelProperties::from_parameters(&params).unwrap();
        assert_eq!(
            (p.young_modulus, p.poisson_ratio, p.density, p.grain_size_half_range),
            (35e9, 0.25, 2000.0, 0.1e-3)
        );
    }

    #[test]
    fn overrides_out_of_range_are_errors_naming_the_field() {
        let base = wheel("A46I8V");
        let bad = [
            (WheelParameters { young_modulus: Some(0.5e9), ..base.clone() }, "young_modulus_pa"),
            (WheelParameters { young_modulus: Some(f64::NAN), ..base.clone() }, "young_modulus_pa"),
            (WheelParameters { poisson_ratio: 0.5, ..base.clone() }, "poisson_ratio"),
            (WheelParameters { poisson_ratio: 0.0, ..base.clone() }, "poisson_ratio"),
            (WheelParameters { density: Some(7000.0), ..base.clone() }, "density_kg_per_m3"),
            (
                WheelParameters { grain_size_half_range: Some(0.3305e-3), ..base.clone() },
                "grain_size_half_range_m",
            ),
            (
                WheelParameters { grain_size_half_range: Some(-1e-6), ..base.clone() },
                "grain_size_half_range_m",
            ),
        ];
        for (params, expected) in bad {
            match WheelProperties::from_parameters(&params) {
                Err(Error::Parameter { name, .. }) => assert_eq!(name, expected),
                other => panic!("{params:?}: {other:?}"),
            }
        }
    }

    #[test]
    fn structure_0_reaches_the_dense_packing_limit_and_is_an_error() {
        match WheelProperties::from_parameters(&wheel("A46I0V")) {
            Err(Error::Designation { field, value, .. }) => {
                assert_eq!((field, value.as_str()), ("structure", "0"))
            }
            other => panic!("{other:?}"),
        }
        let p = WheelProperties::from_parameters(&wheel("A46I16V")).unwrap();
        assert_eq!(p.volume_fraction, 0.32);
    }

    #[test]
    fn designation_errors_pass_through() {
        assert!(matches!(
            WheelProperties::from_parameters(&wheel("A46I8B")),
            Err(Error::Designation { field: "bond", .. })
        ));
    }

    #[test]
    fn bond_fracture_depth_inverts_malkin_eq_3() {
        let p = WheelProperties::from_parameters(&wheel("A46I8V")).unwrap();
        let g_o = p.static_grain_density();
        // G_o = 6 * 0.48 / (pi * 0.3304^2) = 8.40 grits/mm^2.
        assert!(rel(g_o, 8.396e6) < 1e-3, "{g_o}");
        assert_eq!(p.bond_fracture_depth(g_o).unwrap(), 0.0);
        let d_b = p.bond_fracture_depth(0.5 * g_o).unwrap();
        assert!(rel(d_b, 0.5 * p.mean_grain_diameter) < 1e-12);
        assert!(p.bond_fracture_depth(1.01 * g_o).is_err());
        assert!(p.bond_fracture_depth(0.0).is_err());
    }
}
