//! How a step's outputs are answered: exact solves or the response map of the ensemble.

use serde::{Deserialize, Serialize};

use super::loads::{MAX_FORCE_RATIO, MAX_NORMAL_FORCE, MAX_SET_DEPTH};
use crate::error::Bound::*;

enumeration! {
    /// How the outputs for a step's loads are found (docs/MODEL.md section 10).
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
    pub enum ResponseMode as "ResponseMode" {
        /// Every step solves the ensemble's balanced state for its loads: l_c as the paper
        /// defines it, a staircase in the loads for each wheel.
        Exact = (1, "exact", "every step solves the ensemble's balanced state (l_c a staircase in the loads)"),
        /// Every step evaluates the response map: smooth surfaces fitted, after the build, to the
        /// ensemble's exact outputs over a design of loads covering the envelope below
        /// (`response::ResponseMap`); loads outside the envelope are solved exactly.
        Map = (2, "map", "every step evaluates the smooth response map fitted to the ensemble over the envelope"),
    }
}

/// The smallest width of the envelope in each of its loads: its maximum is at least this
/// factor times its minimum, so that the design has distinct points [-].
pub const ENVELOPE_WIDTH: f64 = 1.01;

parameter_group! {
    /// The response map's mode and envelope (docs/MODEL.md section 10). The envelope is a box
    /// in (F_n', mu = F_t'/F_n', a_e) within what the loads may be (`Loads::check`): the map is
    /// built over it, and a step whose loads fall outside it is solved exactly, with a
    /// warning. Each minimum is at most half the loads' largest value, each maximum at least
    /// [`ENVELOPE_WIDTH`] times its minimum.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct ResponseParameters in (ModelParameters.response) {
        /// Exact solves or the map. Default [`ResponseMode::Map`] (the FMU in a feedback loop;
        /// the CLI's `validate` always solves exactly).
        pub mode: ResponseMode = ResponseMode::Map
            => RESPONSE_MODE "response_mode",
            fmi Enumeration 1080 "responseMode":
                "exact solves at every step, or the smooth response map over the envelope (loads outside it solved exactly, with a warning)";
        /// Smallest specific normal force F_n' of the envelope [N/m]. Default 0.5e3.
        pub normal_force_min: f64 = 0.5e3
            => RESPONSE_NORMAL_FORCE_MIN "response_normal_force_min_n_per_m",
            range Exclusive(0.0), Inclusive(0.5 * MAX_NORMAL_FORCE),
            fmi Real 1081 "mapFnMin" unit "N/m" in "N/mm": "response map: smallest specific normal force F_n' of the envelope";
        /// Largest specific normal force F_n' of the envelope [N/m]. Default 25e3 (the paper's
        /// cases reach 19.3 N/mm).
        pub normal_force_max: f64 = 25e3
            => RESPONSE_NORMAL_FORCE_MAX "response_normal_force_max_n_per_m",
            range Exclusive(0.0), Inclusive(MAX_NORMAL_FORCE),
            fmi Real 1082 "mapFnMax" unit "N/m" in "N/mm": "response map: largest specific normal force F_n' of the envelope";
        /// Smallest force ratio mu = F_t'/F_n' of the envelope [-]. Default 0.3.
        pub force_ratio_min: f64 = 0.3
            => RESPONSE_FORCE_RATIO_MIN "response_force_ratio_min",
            range Exclusive(0.0), Inclusive(0.5 * MAX_FORCE_RATIO),
            fmi Real 1083 "mapMuMin": "response map: smallest force ratio mu = Ft / Fn of the envelope";
        /// Largest force ratio mu of the envelope [-]. Default 0.8.
        pub force_ratio_max: f64 = 0.8
            => RESPONSE_FORCE_RATIO_MAX "response_force_ratio_max",
            range Exclusive(0.0), Inclusive(MAX_FORCE_RATIO),
            fmi Real 1084 "mapMuMax": "response map: largest force ratio mu = Ft / Fn of the envelope";
        /// Smallest effective depth of cut a_e (Eq. 24) of the envelope [m]. Default 0.5e-6.
        pub effective_depth_min: f64 = 0.5e-6
            => RESPONSE_EFFECTIVE_DEPTH_MIN "response_effective_depth_min_m",
            range Exclusive(0.0), Inclusive(0.5 * MAX_SET_DEPTH),
            fmi Real 1085 "mapAeMin" unit "m" in "um": "response map: smallest effective depth of cut a_e (Eq. 24) of the envelope";
        /// Largest effective depth of cut a_e of the envelope [m]. Default 25e-6 (the paper's
        /// cases reach 15.3 um; a = 20 um at most).
        pub effective_depth_max: f64 = 25e-6
            => RESPONSE_EFFECTIVE_DEPTH_MAX "response_effective_depth_max_m",
            range Exclusive(0.0), Inclusive(MAX_SET_DEPTH),
            fmi Real 1086 "mapAeMax" unit "m" in "um": "response map: largest effective depth of cut a_e of the envelope";
    }
}
