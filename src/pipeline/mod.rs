//! One random wheel through the pipeline, in three stages (docs/ARCHITECTURE.md):
//! [`build`] (designation -> packing -> calibrated beams -> dressing: [`PackedWheel`],
//! [`DressedWheel`]), solve ([`WheelModel`]: factorisation, spun state, window compliance, then
//! the balanced contact for a set of loads) and what a solved wheel gives ([`result`]: the
//! per-wheel figures, [`WheelResult`]). The slice itself is [`crate::geometry::Slice`]; the
//! loads' checks and Eq. 24 are methods of [`crate::parameters::Loads`] (in
//! [`crate::parameters::field`] and [`crate::process`]). `ModelParameters::check`, the check of the parameters that every
//! stage's entry runs first, is in `check.rs`, above the stages whose functions it calls.

pub mod build;
mod check;
pub(crate) mod model_cache;
pub(crate) mod result;
mod wheel;

pub use build::{BodyReport, BuildTimes, DressedWheel, PackedWheel};
pub use check::{IntoValid, Valid, MAX_CUTTING_SPEED};
pub use result::{
    pressure_profile_positions, WheelResult, PRESSURE_PROFILE_HALF_WIDTH, PRESSURE_PROFILE_POINTS,
};
pub(crate) use wheel::Factors;
pub use wheel::WheelModel;
