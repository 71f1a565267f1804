//! One reaction of the iteration: for a loaded state of the peaks, the level w of the
//! workpiece face at which the grit reactions of the contact arc (Eqs. 15-17, 21) carry the
//! applied force, and those reactions.

use crate::contact::arc::ContactArc;
use crate::contact::law::GritLaw;
use crate::contact::peaks::Peaks;
use crate::contact::settings::ContactSettings;
use crate::contact::state::Candidate;
use crate::error::{Error, Result};

/// Grit forces for a loaded state of the peaks, and the face level that balances them.
pub(super) struct Reaction {
    /// Level w of the workpiece face [m].
    pub face: f64,
    /// Normal force, per candidate [N].
    pub forces: Vec<f64>,
    /// Penetration, per candidate [m].
    pub penetrations: Vec<f64>,
    /// Whether the candidate is on the cutting arc A-B.
    pub cutting_arc: Vec<bool>,
    /// delta_MAX [m].
    pub peak_penetration: f64,
}

/// The balanced reaction of the peaks `peaks`; `hint` is a face level near the answer (the
/// previous iteration's), where the bracketing starts.
pub(super) fn react<L: GritLaw>(
    candidates: &[Candidate],
    peaks: &Peaks,
    settings: &ContactSettings<L>,
    hint: Option<f64>,
) -> Result<Reaction> {
    let n = candidates.len();
    let mut arc = ContactArc::new(candidates, peaks, settings)?;
    let mut forces = vec![0.0; n];
    let mut penetrations = vec![0.0; n];
    let target = settings.slice_normal_force;
    // The load F_n' b_s on the slice [N], reported under the load's field.
    let overload = || Error::Parameter {
        path: crate::parameters::field::NORMAL_FORCE.path,
        name: "slice_normal_force_n",
        value: format!("{}", target),
        allowed: "a load the grit tips can carry (every tip beyond its radius rho_s cannot)".into(),
    };
    // Bracket the face level [low, high], the total at least the load at low and below it at
    // high: far above the deepest tip nothing touches; below it the grits carry more and more
    // (the total falls with the face level). The deepest reach of any grit is bounded by the
    // peak depths.
    let nothing = arc.deepest_level() + 1e-3;
    let deepest_allowed = arc.deepest_level() - 2e-3;
    let (mut low, mut high);
    match hint.filter(|h| h.is_finite() && *h > deepest_allowed && *h < nothing) {
        Some(h) => {
            // From the hint, outwards by steps doubling from 10 nm.
            let mut step = 1e-8;
            if arc.evaluate(h, &mut forces, &mut penetrations) >= target {
                low = h;
                high = (h + step).min(nothing);
                while high < nothing && arc.evaluate(high, &mut forces, &mut penetrations) >= target {
                    low = high;
                    step *= 2.0;
                    high = (h + step).min(nothing);
                }
            } else {
                high = h;
                low = h - step;
                while arc.evaluate(low, &mut forces, &mut penetrations) < target {
                    high = low;
                    step *= 2.0;
                    low = h - step;
                    if low < deepest_allowed {
                        return Err(overload());
                    }
                }
            }
        }
        None => {
            high = nothing;
            let mut step = 1e-6;
            low = arc.deepest_level() - step;
            while arc.evaluate(low, &mut forces, &mut penetrations) < target {
                step *= 2.0;
                if step > 2e-3 {
                    return Err(overload());
                }
                high = low;
                low = arc.deepest_level() - step;
            }
        }
    }
    // Shrink the bracket until the total matches the load to rounding, or, where the total
    // jumps across it (a grit entering the band), to adjacent floats: the total is monotone in
    // the face level. Regula falsi with the Illinois weighting (Dowell & Jarratt 1971)
    // converges in a few evaluations where the total is smooth; a bisection step whenever
    // three steps have not halved the bracket bounds the count where it is not.
    // Only the grits that can touch at a face level in [low, high] need evaluating.
    arc.keep_reachable(low);
    forces.fill(0.0);
    penetrations.fill(0.0);
    let matched = 1e-13 * target;
    // The excess of the total over the load at the bracket ends, and the weights of the
    // interpolation (the excesses, halved by the Illinois rule).
    let mut excess_low = arc.evaluate(low, &mut forces, &mut penetrations) - target;
    let (mut weight_low, mut weight_high) =
        (excess_low, arc.evaluate(high, &mut forces, &mut penetrations) - target);
    let (mut side, mut steps, mut checkpoint) = (0i8, 0u32, high - low);
    for _ in 0..400 {
        let mid = 0.5 * (low + high);
        if mid <= low || mid >= high || excess_low <= matched {
            break;
        }
        steps += 1;
        let bisect = steps % 3 == 0 && high - low > 0.5 * checkpoint;
        if steps % 3 == 0 {
            checkpoint = high - low;
        }
        let secant = low + (high - low) * weight_low / (weight_low - weight_high);
        let x = if !bisect && secant > low && secant < high { secant } else { mid };
        let excess = arc.evaluate(x, &mut forces, &mut penetrations) - target;
        if excess >= 0.0 {
            low = x;
            excess_low = excess;
            weight_low = excess;
            if side == 1 {
                weight_high *= 0.5;
            }
            side = 1;
        } else {
            high = x;
            weight_high = excess;
            if side == -1 {
                weight_low *= 0.5;
            }
            side = -1;
        }
    }
    // The total can jump at a face level where a cutting-arc grit enters the band (it takes
    // its whole Eq. 16 force at once). Low and high are then one rounding apart and straddle
    // the jump; the balanced state engages the entering grits partly, so that the total is
    // the applied force (the set-valued reading of the discontinuous law). Where the total is
    // continuous the total at low matches the load and there is nothing to blend.
    let face = low;
    let total_low = arc.evaluate(face, &mut forces, &mut penetrations);
    if excess_low > matched {
        let mut forces_high = vec![0.0; n];
        let mut penetrations_high = vec![0.0; n];
        let total_high = arc.evaluate(high, &mut forces_high, &mut penetrations_high);
        if total_low > total_high {
            let share = ((target - total_high) / (total_low - total_high)).clamp(0.0, 1.0);
            for (f, g) in forces.iter_mut().zip(&forces_high) {
                *f = g + share * (*f - g);
            }
        }
    }
    let cutting_arc = (0..n).map(|i| peaks.z[i] > 0.0).collect();
    Ok(Reaction { face, forces, penetrations, cutting_arc, peak_penetration: arc.deepest_level() - face })
}
