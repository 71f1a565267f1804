//! The contact arc and its law: for a loaded state of the peaks and a level w of the
//! workpiece face, which grits touch on the finished side A'-A and on the cutting arc A-B,
//! how deep (Eqs. 15-17) and with what force (the grit law, Eq. 21). Shared by the static
//! iteration and the explicit solver's contact load.

use super::law::GritLaw;
use super::peaks::Peaks;
use super::settings::ContactSettings;
use super::state::Candidate;
use crate::error::{Error, Result};
use crate::parameters::{CuttingArcReading, PeakDepthReading};

/// The A'-A and A-B reactions for a face level w (Eqs. 15-17, 21), for a loaded state of
/// the peaks: shared by the static iteration and the explicit solver's contact load.
pub struct ContactArc<'a, L> {
    candidates: &'a [Candidate],
    peaks: &'a Peaks,
    settings: &'a ContactSettings<L>,
    /// Candidates on the finished side (z <= 0).
    finished: Vec<usize>,
    /// Candidates on the cutting arc (z > 0).
    cutting: Vec<usize>,
    /// Loaded peak level of the deepest A'-A grit.
    deepest_level: f64,
    /// y_p of the deepest A'-A grit.
    deepest_depth: f64,
}

impl<'a, L: GritLaw> ContactArc<'a, L> {
    /// Sorts the candidates into the finished side (z <= 0) and the cutting arc (z > 0) and
    /// finds the deepest finished-side grit.
    pub fn new(
        candidates: &'a [Candidate],
        peaks: &'a Peaks,
        settings: &'a ContactSettings<L>,
    ) -> Result<Self> {
        let (finished, cutting): (Vec<usize>, Vec<usize>) =
            (0..candidates.len()).partition(|&i| peaks.z[i] <= 0.0);
        let deepest =
            finished.iter().copied().reduce(|a, b| if peaks.y[b] > peaks.y[a] { b } else { a }).ok_or_else(
                || Error::Solver("no surface grit on the finished (A'-A) side of the window".into()),
            )?;
        Ok(Self {
            candidates,
            peaks,
            settings,
            finished,
            cutting,
            deepest_level: peaks.y[deepest],
            deepest_depth: candidates[deepest].depth,
        })
    }

    /// Drops the grits that carry nothing at any face level at or above `lowest_face`: on the
    /// finished side the peaks at or below it, on the cutting arc those never in the band
    /// there. [`ContactArc::evaluate`] then leaves their entries as they are (zero them).
    pub(crate) fn keep_reachable(&mut self, lowest_face: f64) {
        let peaks = self.peaks;
        self.finished.retain(|&i| peaks.free_y[i] > lowest_face);
        let (reading, a_e, deepest) =
            (self.settings.cutting_arc, self.settings.effective_depth, self.deepest_level);
        self.cutting.retain(|&k| match reading {
            CuttingArcReading::DeepestTip => deepest - peaks.free_y[k] < a_e,
            CuttingArcReading::WorkpieceFace => lowest_face - peaks.free_y[k] < a_e,
        });
    }

    /// The grit law of these settings.
    pub fn law(&self) -> &L {
        &self.settings.law
    }

    /// Loaded level of the deepest finished-side peak [m].
    pub(crate) fn deepest_level(&self) -> f64 {
        self.deepest_level
    }

    /// The largest normal force that cutting-arc grit k can carry and stay in the band for
    /// face level w: its free peak lies within a_e of the band's reference level, less by its
    /// own force times its self-compliance. Infinite for a grit that its own force does not
    /// move; <= 0 (nothing) for one out of the band even unloaded.
    fn band_capacity(&self, k: usize, face: f64) -> f64 {
        let level = match self.settings.cutting_arc {
            CuttingArcReading::DeepestTip => self.deepest_level,
            CuttingArcReading::WorkpieceFace => face,
        };
        let margin = self.settings.effective_depth - (level - self.peaks.free_y[k]);
        if margin <= 0.0 {
            0.0
        } else if self.peaks.self_compliance[k] > 0.0 {
            margin / self.peaks.self_compliance[k]
        } else {
            f64::INFINITY
        }
    }

    /// Grit forces and penetrations for face level w; writes into the slices and returns the
    /// total normal force [N].
    pub(crate) fn evaluate(&self, face: f64, forces: &mut [f64], penetrations: &mut [f64]) -> f64 {
        let s = self.settings;
        let mut total = 0.0;
        // The largest y_p over the finished-side grits in contact (for that reading of Eq. 16).
        let mut largest_depth = f64::NEG_INFINITY;
        for &i in &self.finished {
            let (f, delta) = self.settings.law.yielding_force(
                self.peaks.free_y[i] - face,
                self.peaks.self_compliance[i],
                self.candidates[i].sharpness,
            );
            if f > 0.0 {
                largest_depth = largest_depth.max(self.candidates[i].depth);
            }
            forces[i] = f;
            penetrations[i] = delta;
            total += f;
        }
        let peak_penetration = self.deepest_level - face;
        let reference_depth = match s.peak_depth {
            PeakDepthReading::DeepestGrit => self.deepest_depth,
            PeakDepthReading::LargestInContact if largest_depth.is_finite() => largest_depth,
            PeakDepthReading::LargestInContact => self.deepest_depth,
        };
        // Eq. 16 without the chip term decides who reaches the farthest contact z_MAX of Eq. 17.
        let base = |k: usize| peak_penetration + reference_depth - self.candidates[k].depth;
        let z_far = self
            .cutting
            .iter()
            .filter(|&&k| self.band_capacity(k, face) > 0.0 && base(k) > 0.0)
            .map(|&k| self.peaks.z[k])
            .fold(0.0, f64::max);
        for &k in &self.cutting {
            // A grit that its Eq. 16 force would lift out of the band carries what keeps it on
            // the band's edge (the set-valued reading of the band's end; docs/MODEL.md 7).
            let capacity = self.band_capacity(k, face);
            let (f, delta) = if capacity > 0.0 {
                let chip = if z_far > 0.0 {
                    s.max_uncut_chip_thickness * (self.peaks.z[k] / z_far).min(1.0)
                } else {
                    0.0
                };
                let delta = base(k) + chip;
                (self.settings.law.force(delta, self.candidates[k].sharpness).min(capacity), delta)
            } else {
                (0.0, 0.0)
            };
            forces[k] = f;
            penetrations[k] = delta;
            total += f;
        }
        total
    }
}
