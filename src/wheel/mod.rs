//! The wheel: its ISO 525 designation and the bulk properties it implies (paper Section 3.1,
//! Eqs. 6-8; grade table after Fig. 12 and Table 1). First stage of the pipeline.

pub mod designation;
pub mod grade;
pub mod properties;

pub use designation::{AbrasiveMaterial, Bond, Designation};
pub use properties::WheelProperties;
