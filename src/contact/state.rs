//! The contact's state: the grits that may touch, the grits in contact and the balanced
//! state that either solver ends with (paper Section 3.4).

use nalgebra::Vector3;
use serde::Serialize;

use super::law::GritLaw;

/// A surface grit that may touch the workpiece.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Candidate {
    /// Peak position in the spun, unloaded wheel [m] (frame of [`crate::body`]).
    pub peak: Vector3<f64>,
    /// y_p: radial depth of the peak below the d_s cylinder (Eq. 12) [m].
    pub depth: f64,
    /// rho_s: cutting-edge radius [m].
    pub sharpness: f64,
}

/// One grit in contact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GritContact {
    /// Index into the candidates.
    pub candidate: usize,
    /// Loaded peak position along z [m].
    pub z: f64,
    /// Penetration delta (Eq. 15 on A'-A, Eq. 16 on A-B) [m].
    pub penetration: f64,
    /// Normal force f_n = f_c (Eq. 21) [N].
    pub force: f64,
    /// Whether the grit is on the A-B side (the cutting arc, z > 0).
    pub cutting_arc: bool,
}

/// The balanced state.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Equilibrium {
    /// Level w of the workpiece face (the finished surface), along y [m].
    pub face: f64,
    /// The grits in contact, in candidate order.
    pub contacts: Vec<GritContact>,
    /// Displacement of every candidate's peak from the spun, unloaded state [m].
    pub displacement: Vec<Vector3<f64>>,
    /// l_c = z_max - z_min over the grits in contact [m].
    pub contact_length: f64,
    /// delta_MAX: largest penetration on the A'-A side [m].
    pub peak_penetration: f64,
    /// max(|sum f - F|, sum |f_next - f|) / F [-].
    pub residual: f64,
    /// Iterations used.
    pub iterations: usize,
    /// Whether the residual reached the tolerance.
    pub converged: bool,
    /// Whether a penetration went beyond the spherical tip (delta > rho_s).
    pub tip_overloaded: bool,
}

/// What a solver ended with, from which [`Equilibrium::report`] makes the balanced state:
/// per candidate its loaded z, force, penetration and side, and the state's figures.
pub(crate) struct Balance<'a> {
    /// Level of the workpiece face [m].
    pub face: f64,
    /// delta_MAX [m].
    pub peak_penetration: f64,
    /// Loaded peak position along z, per candidate [m].
    pub z: &'a [f64],
    /// Normal force, per candidate (0: not in contact) [N].
    pub forces: &'a [f64],
    /// Penetration, per candidate [m].
    pub penetrations: &'a [f64],
    /// Whether the candidate is on the cutting arc A-B.
    pub cutting_arc: &'a [bool],
    /// Displacement of every candidate's peak from the spun, unloaded state [m].
    pub displacement: Vec<Vector3<f64>>,
    /// Relative residual [-].
    pub residual: f64,
    /// Iterations or time steps used.
    pub iterations: usize,
    /// Whether the residual reached the tolerance.
    pub converged: bool,
}

impl Equilibrium {
    /// The state under no load of `candidates` grits: none in contact, the face at infinity.
    pub(crate) fn unloaded(candidates: usize) -> Self {
        Self {
            face: f64::INFINITY,
            contacts: Vec::new(),
            displacement: vec![Vector3::zeros(); candidates],
            contact_length: 0.0,
            peak_penetration: 0.0,
            residual: 0.0,
            iterations: 0,
            converged: true,
            tip_overloaded: false,
        }
    }

    /// The balanced state of `balance`: the grits with a force are in contact, l_c spans
    /// their z (paper Section 3.4), and a penetration beyond a grit's tip is flagged by the
    /// law. The one builder of a loaded state, for the static and the explicit solver (the
    /// unloaded state, no grit in contact, is [`Equilibrium::unloaded`]).
    pub(crate) fn report(balance: Balance, candidates: &[Candidate], law: &impl GritLaw) -> Self {
        let mut contacts = Vec::new();
        let mut overloaded = false;
        for (j, candidate) in candidates.iter().enumerate() {
            if balance.forces[j] > 0.0 {
                overloaded |= law.overloaded(balance.penetrations[j], candidate.sharpness);
                contacts.push(GritContact {
                    candidate: j,
                    z: balance.z[j],
                    penetration: balance.penetrations[j],
                    force: balance.forces[j],
                    cutting_arc: balance.cutting_arc[j],
                });
            }
        }
        let (z_min, z_max) = contacts
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), c| (lo.min(c.z), hi.max(c.z)));
        Self {
            face: balance.face,
            contact_length: if contacts.is_empty() { 0.0 } else { z_max - z_min },
            contacts,
            displacement: balance.displacement,
            peak_penetration: balance.peak_penetration,
            residual: balance.residual,
            iterations: balance.iterations,
            converged: balance.converged,
            tip_overloaded: overloaded,
        }
    }
}
