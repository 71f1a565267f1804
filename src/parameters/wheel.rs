//! The wheel: its designation and the bulk properties it implies, with their overrides.

use serde::{Deserialize, Serialize};

use crate::error::Bound::*;

parameter_group! {
    /// The wheel designation and optional overrides of the bulk properties it implies.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct WheelParameters in (ModelParameters.wheel) {
        /// ISO 525 designation (abrasive, mesh, grade, structure, bond), e.g. `A46I8V`.
        /// Default `A46I8V`.
        pub designation: String = "A46I8V".to_string()
            => DESIGNATION "designation",
            fmi String 1000 "wheel":
                "ISO 525 wheel designation (abrasive, mesh, grade, structure, bond), e.g. A46I8V";
        /// Young's modulus E_s of the wheel [Pa]; `None` takes it from the grade table
        /// (`wheel::grade`, through paper Table 1: I -> 32 GPa, K -> 43 GPa). Default `None`.
        pub young_modulus: Option<f64> = None
            => YOUNG_MODULUS "young_modulus_pa", range Inclusive(1e9), Inclusive(200e9),
            fmi Real 1001 "E_s" unit "Pa" in "GPa":
                "Young's modulus E_s of the wheel; 0: from the grade of the designation (Table 1)";
        /// Poisson's ratio nu_s of the wheel [-]: within the grid of the shipped calibration
        /// table (MODEL.md section 3). Default 0.2 (paper Table 1).
        pub poisson_ratio: f64 = 0.2
            => POISSON_RATIO "poisson_ratio", range Inclusive(0.15), Inclusive(0.25),
            fmi Real 1002 "nu_s": "Poisson's ratio nu_s of the wheel";
        /// Bulk density of the wheel [kg/m^3]; `None` follows the designation: paper Table 1's
        /// for its wheels, else estimated from V_g (see `wheel::properties`). Default `None`
        /// (1854 for A46I8V).
        pub density: Option<f64> = None
            => DENSITY "density_kg_per_m3", range Inclusive(500.0), Inclusive(6000.0),
            fmi Real 1003 "rho_wheel" unit "kg/m3" in "g/cm3":
                "bulk density of the wheel; 0: from the designation (Table 1 for its wheels, else estimated from the grain volume fraction V_g)";
        /// Half-range mu_g of the uniform grain-size distribution [m], below the mean grain
        /// diameter d_g; `None` takes Eq. 7 with the neighbouring FEPA grits. Default `None`.
        pub grain_size_half_range: Option<f64> = None
            => GRAIN_SIZE_HALF_RANGE "grain_size_half_range_m", range Inclusive(0.0), Unbounded,
            fmi Real 1004 "mu_g" unit "m" in "um":
                "half-range mu_g of the uniform grain-size distribution; 0: Eq. 7 with the neighbouring FEPA grits";
    }
}
