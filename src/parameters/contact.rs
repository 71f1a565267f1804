//! The grit-workpiece contact law.

use serde::{Deserialize, Serialize};

use super::JohnsonCookState;
use crate::error::Bound::*;
use crate::parameters::SolverKind;

enumeration! {
    /// Which grits take part on the A-B side (MODEL.md section 6; docs/MODEL.md section 6).
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
    pub enum CuttingArcReading as "CuttingArc" {
        /// Grits whose peak lies within a_e of the tip of the deepest grit.
        DeepestTip = (1, "deepestTip", "grits whose peak lies within a_e of the tip of the deepest grit"),
        /// Grits whose peak lies within a_e of the workpiece face: the uncut layer a_e thick
        /// lies on the block's face (the paper: "a distance of the depth of cut a_e from the
        /// workpiece DE surface"). Adopted.
        WorkpieceFace = (2, "workpieceFace", "grits whose peak lies within a_e of the workpiece face"),
    }
}

enumeration! {
    /// How the force ratio enters Shaw's law (paper Eq. 21; docs/MODEL.md section 6).
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
    pub enum ShawFactorReading as "ShawFactor" {
        /// f_c = 3 sigma_y pi a^2 sin(arctan mu), Eq. 21 as printed: the normal force vanishes
        /// as mu -> 0.
        SineAsPrinted = (1, "sineAsPrinted", "f_c = 3 sigma_y pi a^2 sin(arctan mu), Eq. 21 as printed"),
        /// f_c = 3 sigma_y pi a^2 cos(arctan mu): the resultant of f_n and f_t = mu f_n is the
        /// hardness 3 sigma_y times the contact area (Shaw's analogy), so f_n is its component
        /// normal to the workpiece.
        CosineResultant = (2, "cosineResultant", "f_c = 3 sigma_y pi a^2 cos(arctan mu): the resultant of f_n and f_t is the hardness times the area"),
    }
}

enumeration! {
    /// Which y_p,MAX enters Eq. 16 (docs/MODEL.md section 6).
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
    pub enum PeakDepthReading as "PeakDepth" {
        /// y_p of the deepest A'-A grit, the one whose penetration is delta_MAX.
        DeepestGrit = (1, "deepestGrit", "y_p of the deepest A'-A grit"),
        /// The largest y_p over the A'-A grits in contact, as the symbol reads.
        LargestInContact = (2, "largestInContact", "the largest y_p over the A'-A grits in contact"),
    }
}

parameter_group! {
    /// The grit-workpiece contact law (Shaw's hardness analogy, Eqs. 19-22, 27).
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct ContactParameters in (ModelParameters.contact) {
        /// Cutting-edge sharpness radius rho_s [m]; grit tip radii are micrometres (paper
        /// Table 2: 27-29 um), a millimetre bounds them. `None` follows the designation
        /// (`designation_defaults`: paper Table 1's for its wheels, 29 um for A46I8V).
        /// Default `None`.
        pub sharpness_radius: Option<f64> = None
            => SHARPNESS_RADIUS "sharpness_radius_m", range Exclusive(0.0), Inclusive(1e-3),
            fmi Real 1050 "rho_s" unit "m" in "um":
                "cutting-edge sharpness radius rho_s; 0: from the designation (Table 1 for its wheels)";
        /// Standard deviation of rho_s from grit to grit [m]; 0 gives every grit rho_s, as the
        /// paper. Default 0.
        pub sharpness_std: f64 = 0.0
            => SHARPNESS_STD "sharpness_std_m", range Inclusive(0.0), Inclusive(1e-3),
            fmi Real 1051 "rho_sStd" unit "m" in "um": "standard deviation of rho_s from grit to grit (0: every grit rho_s)";
        /// Effective yield stress sigma_y of the workpiece [Pa]; `None` evaluates Johnson-Cook
        /// (Eq. 27) from `johnson_cook`. Default 810e6 (paper Section 4.2).
        pub yield_stress: Option<f64> = Some(810e6)
            => YIELD_STRESS "yield_stress_pa", range Exclusive(0.0), Inclusive(1e11),
            fmi Real 1052 "sigma_y" unit "Pa" in "MPa":
                "effective yield stress sigma_y of the workpiece; 0: Johnson-Cook (Eq. 27) from the jc* parameters";
        /// Johnson-Cook state, used when `yield_stress` is `None`.
        pub johnson_cook: JohnsonCookState = JohnsonCookState::default(), nested;
        /// Which grits take part on the A-B side. Default [`CuttingArcReading::WorkpieceFace`].
        pub cutting_arc: CuttingArcReading = CuttingArcReading::WorkpieceFace
            => CUTTING_ARC "cutting_arc",
            fmi Enumeration 1057 "cuttingArc": "which grits take part on the A-B side";
        /// How mu enters Eq. 21. Default [`ShawFactorReading::SineAsPrinted`].
        pub shaw_factor: ShawFactorReading = ShawFactorReading::SineAsPrinted
            => SHAW_FACTOR "shaw_factor",
            fmi Enumeration 1059 "shawFactor": "how mu enters Shaw's law (Eq. 21)";
        /// Which y_p,MAX enters Eq. 16. Default [`PeakDepthReading::LargestInContact`].
        pub peak_depth: PeakDepthReading = PeakDepthReading::LargestInContact
            => PEAK_DEPTH "peak_depth",
            fmi Enumeration 1065 "peakDepth": "which y_p,MAX enters Eq. 16";
        /// Damping coefficient c of the contact (Eq. 22, made dimensionally sound as
        /// 2 c sqrt(k_c M_iw)); explicit solver only, it does not change the equilibrium [-].
        /// Default 0.5.
        pub damping: f64 = 0.5
            => CONTACT_DAMPING "contact_damping", range Inclusive(0.0), Inclusive(100.0),
            when |p| p.solver.kind == SolverKind::Explicit,
            fmi Real 1058 "contactDamping": "damping coefficient c of the contact (Eq. 22); explicit solver only";
    }
}
