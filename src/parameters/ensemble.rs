//! The ensemble of random wheels.

use serde::{Deserialize, Serialize};

use crate::error::Bound::*;

/// Largest ensemble [-].
pub const MAX_WHEELS: u32 = 64;

parameter_group! {
    /// The ensemble of random wheels that every result is averaged over (paper Section 4).
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct EnsembleParameters in (ModelParameters.ensemble) {
        /// Number of random wheels [-], at most [`MAX_WHEELS`]. Default 4 (as the paper).
        pub wheels: u32 = 4
            => WHEELS "ensemble_wheels", range Inclusive(1.0), Inclusive(MAX_WHEELS as f64),
            fmi Integer 1070 "nWheels": "number of random wheels every result is averaged over; one wheel's lc scatters by 6-22%, so the default 4 (the paper's) leaves a standard error of 3-11%; in the validation cases 17 wheels bring it under 3% with medium and fine dressing, coarse dressing needs 27-55 (docs/VALIDATION.md)";
    }
}
