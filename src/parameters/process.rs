//! Process kinematics and the machine.

use serde::{Deserialize, Serialize};

use crate::error::Bound::*;

/// Largest cutting speed v_s accepted [m/s]: beyond high-speed grinding (about 200 m/s).
pub const MAX_CUTTING_SPEED: f64 = 500.0;

parameter_group! {
    /// Process kinematics and the machine (paper Table 1, Eqs. 18, 23, 24).
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct ProcessParameters in (ModelParameters.process) {
        /// Cutting speed v_s [m/s]. Default 24 (paper Table 1).
        pub cutting_speed: f64 = 24.0
            => CUTTING_SPEED "cutting_speed_m_per_s", range Exclusive(0.0), Inclusive(MAX_CUTTING_SPEED),
            fmi Real 1040 "v_s" unit "m/s": "cutting speed v_s";
        /// Work speed v_w [m/s], at most v_s. Default 0.5 (paper Table 1).
        pub work_speed: f64 = 0.5
            => WORK_SPEED "work_speed_m_per_s", range Exclusive(0.0), Inclusive(MAX_CUTTING_SPEED),
            fmi Real 1041 "v_w" unit "m/s" in "m/min": "work speed v_w";
        /// Machine-wheel-workpiece stiffness per unit width k_m [N/m^2] (Eq. 24), used with
        /// `use_machine_stiffness`. Default 2.2e9 (2.2 N/(mm um): reproduces every l_g of paper
        /// Table 3 within 1%).
        pub machine_stiffness: f64 = 2.2e9
            => MACHINE_STIFFNESS "machine_stiffness_n_per_m2", range Exclusive(0.0), Inclusive(1e15),
            when |p| p.process.use_machine_stiffness,
            fmi Real 1042 "k_m" unit "N/m2" in "N/(mm.um)": "machine-wheel-workpiece stiffness per unit width k_m (Eq. 24)";
        /// Whether a_e = a - F_n' / k_m (Eq. 24); otherwise a_e = a. Default true.
        pub use_machine_stiffness: bool = true
            => USE_MACHINE_STIFFNESS "use_machine_stiffness",
            fmi Boolean 1043 "useMachineStiffness": "a_e = a - Fn / k_m (Eq. 24) when true, else a_e = a";
        /// Maximum uncut chip thickness h_cu,MAX [m]; `None` computes Eq. 18 from
        /// `grit_spacing` and a_e, so that it follows the load. Default `None`.
        pub max_uncut_chip_thickness: Option<f64> = None
            => MAX_UNCUT_CHIP_THICKNESS "max_uncut_chip_thickness_m", range Inclusive(0.0), Inclusive(1e-4),
            fmi Real 1044 "hcuMax" unit "m" in "um": "maximum uncut chip thickness h_cu,MAX; 0: computed by Eq. 18 from L";
        /// Mean distance L between surface grits along the cutting direction [m], for Eq. 18;
        /// `None` follows the designation and the dressing (`designation_defaults`): for
        /// A46I8V medium the L with which Eq. 18 gives paper Table 1's h_cu,MAX (0.39 and 0.58
        /// um at a = 10 and 20 um), mean of the two. Default `None`.
        pub grit_spacing: Option<f64> = None
            => GRIT_SPACING "grit_spacing_m", range Exclusive(0.0), Inclusive(0.1),
            fmi Real 1045 "L" unit "m" in "mm":
                "mean distance L between surface grits along the cutting direction, for Eq. 18; 0: from the designation and the dressing";
    }
}
