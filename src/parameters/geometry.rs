//! The modelled slice of the wheel.

use serde::{Deserialize, Serialize};

use crate::error::Bound::*;

/// The slice width in mean grain diameters when the user gives none: 8.0 d_g, the width
/// with which the paper's own DEM rows satisfy G_dyn = N_c / (l_c b_s) in all six A46I8V
/// cases (2.64 mm; paper Table 1 states 2.24 mm = 6.8 d_g). Chosen by the criterion of
/// docs/VALIDATION.md; docs/MODEL.md section 2.
pub(crate) const SLICE_WIDTH_IN_GRAINS: f64 = 8.0;

/// The length of the modelled slice along z when the user gives none: 40 mm, centred on
/// the bottom point A, for the 16 mm window of grits that may touch. Cut from the same dressed
/// wheel, the window's compliance columns move by less than 0.5% against the whole chord
/// (docs/MODEL.md section 2, `examples/slice_cut.rs`).
pub const SLICE_LENGTH: f64 = 40e-3;

/// The shortest slice: the window of grits that may touch (`geometry::WINDOW_HALF_LENGTH`,
/// 8 mm each side of A) with two guards (`geometry::WINDOW_GUARD`, 1 mm) at both ends [m].
pub(crate) const SHORTEST_SLICE: f64 = 20e-3;

/// The most elements a slice may hold, estimated as V_g V / (pi d_g^3 / 6) from its volume V
/// [-]. Above the largest body of the claimed range with the paper's geometry (mesh 120 at
/// structure 4, the whole chord: about 141,000) and eight times the default A60K7V slice
/// (21,800 elements, a single-precision factor of 229 MiB). The factor grows with about the
/// 1.5th power of the element count (93 MiB for A46I8V's 12,000), so a body at the bound
/// needs about 5 GiB per factor and 10 GiB for the two built at a time. Without a bound the
/// declared ranges allow 10^9 elements, whose allocation would fail and abort the process (a
/// host's too).
pub const MAX_ELEMENTS: f64 = 175_000.0;

parameter_group! {
    /// The modelled slice: a circular segment of the wheel (paper Fig. 2).
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct GeometryParameters in (ModelParameters.geometry) {
        /// Wheel diameter d_s after dressing [m]; from 25 mm, the smallest whose segment
        /// (h_s <= d_s / 4) holds the window of grits. Default 0.300 (paper Table 1).
        pub wheel_diameter: f64 = 0.300
            => WHEEL_DIAMETER "wheel_diameter_m", range Inclusive(0.025), Inclusive(2.0),
            fmi Real 1010 "d_s" unit "m" in "mm": "wheel diameter d_s after dressing";
        /// Axial width b_s of the slice [m], at least 3 d_g; `None` takes
        /// `SLICE_WIDTH_IN_GRAINS * d_g`. Default `None` (2.64e-3 for A46I8V).
        pub slice_width: Option<f64> = None
            => SLICE_WIDTH "slice_width_m", range Exclusive(0.0), Inclusive(50e-3),
            fmi Real 1011 "b_s" unit "m" in "mm":
                "axial width b_s of the modelled slice; 0: derived as 8.0 mean grain diameters";
        /// Height h_s of the cutting plane above the bottom point A [m], between 4 d_g and
        /// d_s / 4, with a chord that holds the window of grits. Default 5.1e-3 (paper
        /// Table 1, from the FEM stress analysis of paper Fig. 3).
        pub slice_height: f64 = 5.1e-3
            => SLICE_HEIGHT "slice_height_m", range Exclusive(0.0), Inclusive(0.5),
            fmi Real 1012 "h_s" unit "m" in "mm": "height h_s of the cutting plane above the bottom point A";
        /// Length along z of the modelled part of the segment, centred on the bottom point A,
        /// its ends free [m], at most d_s; `None` models the whole chord (78 mm for the
        /// defaults), as the paper does. Default `Some(SLICE_LENGTH)`.
        pub slice_length: Option<f64> = Some(SLICE_LENGTH)
            => SLICE_LENGTH "slice_length_m", range Inclusive(SHORTEST_SLICE), Inclusive(2.0),
            fmi Real 1013 "l_s" unit "m" in "mm":
                "length along z of the modelled part of the slice, centred on A (free ends); 0: the whole chord, as the paper";
    }
}
