//! The analytic contact-length baselines reported beside the model (not set by the FMU).

use serde::{Deserialize, Serialize};

use crate::error::Bound::*;

parameter_group! {
    /// The analytic baselines a user would otherwise pick (MODEL.md section 9).
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct BaselineParameters in (ModelParameters.baseline) {
        /// Roughness factor R_r of the Rowe-Qi formula [-]. Default 5.
        pub roughness_factor: f64 = 5.0
            => ROUGHNESS_FACTOR "roughness_factor", range Exclusive(0.0), Inclusive(1e3);
        /// Young's modulus of the workpiece (steel) for E* [Pa]. Default 210e9.
        pub workpiece_young_modulus: f64 = 210e9
            => WORKPIECE_YOUNG_MODULUS "workpiece_young_modulus_pa", range Exclusive(0.0), Inclusive(2e12);
        /// Poisson's ratio of the workpiece (steel) for E* [-]. Default 0.3.
        pub workpiece_poisson_ratio: f64 = 0.3
            => WORKPIECE_POISSON_RATIO "workpiece_poisson_ratio", range Inclusive(0.0), Inclusive(0.5);
    }
}
