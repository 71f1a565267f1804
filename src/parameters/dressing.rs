//! The single-point dressing that makes the wheel's surface.

use serde::{Deserialize, Serialize};

use crate::error::Bound::*;

enumeration! {
    /// How the fracture amplitude h_f of Chen and Rowe (paper Eq. 2) is read.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
    pub enum FractureAmplitudeRule as "FractureRule" {
        /// h_f = A_d u_d / (4 f_d), Eq. 2 as printed.
        AsPrinted = (1, "asPrinted", "h_f = A_d u_d / (4 f_d), Eq. 2 as printed"),
        /// h_f = A_d / (4 f_d u_d): the overlap divides, so that more overlap gives a smoother
        /// surface (paper Section 4.3, Fig. 13). See docs/MODEL.md for the numbers of both.
        OverlapDivides = (2, "overlapDivides", "h_f = A_d / (4 f_d u_d): more overlap, smoother surface"),
    }
}

parameter_group! {
    /// Single-point dressing (paper Section 3.3, Eqs. 1-4, 12-14; Table 1).
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct DressingParameters in (ModelParameters.dressing) {
        /// Dressing depth of cut a_d [m], below the dresser tip radius. Default 20e-6 (paper
        /// Table 1).
        pub depth: f64 = 20e-6
            => DRESSING_DEPTH "dressing_depth_m", range Exclusive(0.0), Inclusive(1e-3),
            fmi Real 1030 "a_d" unit "m" in "um": "dressing depth of cut a_d";
        /// Dressing feed f_d [m per wheel revolution]. Default 0.4e-3 (medium, paper Table 1).
        pub feed: f64 = 0.4e-3
            => DRESSING_FEED "dressing_feed_m", range Exclusive(0.0), Inclusive(10e-3),
            fmi Real 1031 "f_d" unit "m" in "mm": "dressing feed f_d per wheel revolution";
        /// Dressing overlap u_d [-]; `None` takes b_d / f_d (which reproduces the 1/2/4 of
        /// paper Table 1). Default `None`.
        pub overlap: Option<f64> = None
            => DRESSING_OVERLAP "dressing_overlap", range Inclusive(0.1), Inclusive(100.0),
            fmi Real 1032 "u_d": "dressing overlap u_d; 0: derived as b_d / f_d";
        /// Dresser tip radius rho_d [m]. Default 4.06e-3 (paper Table 1).
        pub tip_radius: f64 = 4.06e-3
            => DRESSER_TIP_RADIUS "dresser_tip_radius_m", range Exclusive(0.0), Inclusive(0.1),
            fmi Real 1033 "rho_d" unit "m" in "mm": "dresser tip radius rho_d";
        /// Dresser width b_d [m]. Default 0.8e-3 (paper Table 1).
        pub width: f64 = 0.8e-3
            => DRESSER_WIDTH "dresser_width_m", range Exclusive(0.0), Inclusive(0.1),
            fmi Real 1034 "b_d" unit "m" in "mm": "dresser width b_d";
        /// Mean grain dimension d_b removed by bond fracture (Malkin, Eq. 3) [m], below d_g;
        /// `None` derives it from `measured_grain_density` by Eq. 3, or, without one, follows
        /// the designation and the dressing (`designation_defaults`, docs/MODEL.md section 5);
        /// a d_b below d_g / 2 releases no grain. Default `None` (for A46I8V medium: from its
        /// measured G_dyn).
        pub bond_fracture_depth: Option<f64> = None
            => BOND_FRACTURE_DEPTH "bond_fracture_depth_m", range Inclusive(0.0), Unbounded,
            fmi Real 1035 "d_b" unit "m" in "um":
                "mean grain dimension d_b removed by bond fracture (Eq. 3); 0: derived from GdynMeasured by Eq. 3, or, when that is 0 too, from the designation and the dressing (docs/MODEL.md section 5); a d_b below d_g/2 releases no grain";
        /// Measured dynamic grain density G_dyn [1/m^2] of the dressed wheel, at most Eq. 4's
        /// G_o, from which Eq. 3 gives d_b when `bond_fracture_depth` is `None`: the paper's
        /// way in (Section 2.2); unused (and unchecked) beside a given d_b. Default `None`.
        pub measured_grain_density: Option<f64> = None
            => MEASURED_GRAIN_DENSITY "measured_grain_density_per_m2", range Exclusive(0.0), Unbounded,
            when |p| p.dressing.bond_fracture_depth.is_none(),
            fmi Real 1036 "GdynMeasured" unit "1/m2" in "1/mm2":
                "measured dynamic grain density G_dyn of the dressed wheel: d_b follows from it by Eq. 3 (the paper's way in) when d_b is 0; 0: none";
        /// Keep the helix shift f_d phi / (2 pi) of the dresser path at the angular position phi
        /// of a grain (the paper ignores it). Default true.
        pub helix_shift: bool = true
            => HELIX_SHIFT "helix_shift",
            fmi Boolean 1037 "helixShift": "keep the helix shift of the dresser path (the paper ignores it)";
        /// Reading of Eq. 2. Default [`FractureAmplitudeRule::OverlapDivides`].
        pub fracture_rule: FractureAmplitudeRule = FractureAmplitudeRule::OverlapDivides
            => FRACTURE_RULE "fracture_rule",
            fmi Enumeration 1038 "fractureRule": "reading of the fracture amplitude of Eq. 2";
    }
}
