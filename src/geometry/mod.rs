//! The modelled slice ([`Slice`], its window and the wheel's frame) and the domains that are
//! packed with grains: the circular segment of the wheel below the
//! cutting plane (paper Section 3.1, Fig. 2) and cylindrical tensile specimens (Section 3.2).
//!
//! Frame: x axial, y radial at the contact (positive towards the workpiece), z tangential;
//! origin at the bottom point A of the dressed wheel, wheel centre at (0, -d_s/2, 0).

mod region;
mod slice;

pub use region::{Cylinder, Region, WheelSegment};
pub use slice::{Slice, WheelFrame, WINDOW_GUARD, WINDOW_HALF_LENGTH};
