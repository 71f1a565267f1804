//! The process loads: what changes at every FMU communication step.

use serde::{Deserialize, Serialize};

use crate::error::Bound::*;
use crate::error::Result;

/// Largest specific normal force F_n' [N/m] (10 kN/mm).
pub const MAX_NORMAL_FORCE: f64 = 1e7;

/// Largest force ratio mu = F_t' / F_n' a solve balances [-] (`Loads::force_ratio`).
pub const MAX_FORCE_RATIO: f64 = 2.0;

/// Largest set depth of cut a [m].
pub const MAX_SET_DEPTH: f64 = 1e-3;

parameter_group! {
    /// The process loads: what changes at every FMU communication step.
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct Loads in (Loads) {
        /// Specific normal force F_n' [N/m]. Default 9.3e3 (9.3 N/mm, A46I8V-M-10).
        pub normal_force: f64 = 9.3e3
            => NORMAL_FORCE "normal_force_n_per_m", range Inclusive(0.0), Inclusive(MAX_NORMAL_FORCE),
            fmi Real 1 "Fn" unit "N/m" in "N/mm": "specific normal force F_n' (0: no contact)";
        /// Specific tangential force F_t' [N/m]; mu = F_t' / F_n'. Default 5.115e3 (mu 0.55).
        pub tangential_force: f64 = 9.3e3 * 0.55
            => TANGENTIAL_FORCE "tangential_force_n_per_m",
            range Inclusive(0.0), Inclusive(MAX_FORCE_RATIO * MAX_NORMAL_FORCE),
            fmi Real 2 "Ft" unit "N/m" in "N/mm": "specific tangential force F_t'; mu = Ft / Fn";
        /// Set depth of cut a [m]. Default 10e-6 (A46I8V-M-10).
        pub set_depth: f64 = 10e-6
            => SET_DEPTH "set_depth_m", range Inclusive(0.0), Inclusive(MAX_SET_DEPTH),
            fmi Real 3 "a" unit "m" in "um":
                "set depth of cut a; a_e = a - Fn / k_m when useMachineStiffness (Eq. 24)";
    }
}

impl Loads {
    /// Checks the loads against their declared ranges: finite, 0 <= F_n' <= 1e7 N/m,
    /// 0 <= F_t' <= 2e7 N/m, 0 <= a <= 1 mm.
    pub fn check(&self) -> Result<()> {
        for p in super::declared_loads() {
            (p.check)(self)?;
        }
        Ok(())
    }
}
