//! What the contact needs to know of the process for one load case.

use super::law::ShawLaw;
use crate::parameters::{CuttingArcReading, PeakDepthReading};

/// What the contact needs to know of the process, for one load case, with the grit law `L`
/// of that case (any [`super::GritLaw`]; the model's is Shaw's, Eq. 21).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactSettings<L = ShawLaw> {
    /// Applied normal force on the slice, F_n' b_s [N].
    pub slice_normal_force: f64,
    /// mu = F_t' / F_n' (Eq. 19) [-].
    pub force_ratio: f64,
    /// a_e [m].
    pub effective_depth: f64,
    /// h_cu,MAX [m].
    pub max_uncut_chip_thickness: f64,
    /// Which grits take part on the A-B side.
    pub cutting_arc: CuttingArcReading,
    /// The grit law of this load case: in the model Shaw's (Eq. 21) with sigma_y, mu and the
    /// reading of its factor.
    pub law: L,
    /// Which y_p,MAX enters Eq. 16.
    pub peak_depth: PeakDepthReading,
    /// Relative change of the grit forces at which the iteration stops [-].
    pub tolerance: f64,
    /// Largest number of iterations.
    pub max_iterations: usize,
}
