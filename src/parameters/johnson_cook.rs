//! The state at which the Johnson-Cook yield stress is evaluated.

use serde::{Deserialize, Serialize};

use crate::error::Bound::*;

parameter_group! {
    /// Inputs of the Johnson-Cook yield stress of paper Eq. 27 (tool-steel constants as printed:
    /// A = 1860 MPa, B = 477 MPa, n = 0.18, C = 0.012, T_room = 280 K, T_melt = 1763 K, m = 1),
    /// used (and checked) when `ContactParameters::yield_stress` is `None`.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct JohnsonCookState in (ModelParameters.contact.johnson_cook) {
        /// Plastic strain epsilon_p [-]. Default 1.0.
        pub plastic_strain: f64 = 1.0
            => PLASTIC_STRAIN "plastic_strain", range Inclusive(0.0), Inclusive(100.0),
            when |p| p.contact.yield_stress.is_none(),
            fmi Real 1053 "jcStrain": "Johnson-Cook plastic strain (used when sigma_y is 0)";
        /// Plastic strain rate [1/s]. Default 1e5.
        pub strain_rate: f64 = 1e5
            => STRAIN_RATE "strain_rate_per_s", range Exclusive(0.0), Inclusive(1e12),
            when |p| p.contact.yield_stress.is_none(),
            fmi Real 1054 "jcStrainRate" unit "1/s": "Johnson-Cook plastic strain rate (used when sigma_y is 0)";
        /// Reference strain rate [1/s]. Default 1.0.
        pub reference_strain_rate: f64 = 1.0
            => REFERENCE_STRAIN_RATE "reference_strain_rate_per_s", range Exclusive(0.0), Inclusive(1e12),
            when |p| p.contact.yield_stress.is_none(),
            fmi Real 1055 "jcReferenceStrainRate" unit "1/s": "Johnson-Cook reference strain rate (used when sigma_y is 0)";
        /// Temperature T [K], between T_room and T_melt. Default 950 (paper Section 4.2).
        pub temperature: f64 = 950.0
            => TEMPERATURE "temperature_k", range Inclusive(280.0), Inclusive(1763.0),
            when |p| p.contact.yield_stress.is_none(),
            fmi Real 1056 "jcTemperature" unit "K": "Johnson-Cook temperature T (used when sigma_y is 0)";
    }
}
