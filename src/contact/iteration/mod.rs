//! The static solver's iteration (paper Section 3.4.1; MODEL.md section 7): the balanced
//! state of the workpiece block against the surface grits, solved on the grits near the
//! contact.
//!
//! The wheel enters only through its compliance at the grit peaks: the displacement of every
//! candidate peak under a unit load on one grit (a column, from the static solver). The
//! unknowns are the grit forces and the level w of the workpiece face. Iteration: displace
//! the peaks by the current forces ([`crate::contact::peaks`]); find w so that the grit
//! reactions carry the applied force (`reaction`); step the forces towards those reactions
//! (`relaxation`); repeat until they no longer change, or until they have settled on a
//! balance of the discontinuous law (`settling`). Every iteration starts from the unloaded
//! wheel, so the result depends on the loads only, never on what was solved before.

mod reaction;
mod relaxation;
mod settling;

use reaction::{react, Reaction};
use relaxation::Relaxation;
use settling::Settling;

use crate::contact::compliance::Compliance;
use crate::contact::law::GritLaw;
use crate::contact::peaks::{loaded_peaks, peak_displacements, CombinedColumns, Peaks};
use crate::contact::settings::ContactSettings;
use crate::contact::state::{Balance, Candidate, Equilibrium};
use crate::error::{Error, Result};

/// Passes after a first that did not balance, each from where the last stopped with half its
/// starting step (`solve_from`).
const RECOVERY_PASSES: usize = 6;

/// Solves the balanced state of `candidates` under `settings`, the iteration starting from
/// no grit force.
pub fn solve<L: GritLaw>(
    candidates: &[Candidate],
    compliance: &mut dyn Compliance,
    settings: &ContactSettings<L>,
) -> Result<Equilibrium> {
    solve_from(candidates, compliance, settings, &vec![0.0; candidates.len()])
}

/// [`solve`] with the iteration starting from the grit forces `initial` (one per candidate, at
/// least 0), e.g. a balanced state for a nearby load: the same balanced state to the
/// tolerance, in fewer iterations.
pub fn solve_from<L: GritLaw>(
    candidates: &[Candidate],
    compliance: &mut dyn Compliance,
    settings: &ContactSettings<L>,
    initial: &[f64],
) -> Result<Equilibrium> {
    let n = candidates.len();
    if initial.len() != n || !initial.iter().all(|f| f.is_finite() && *f >= 0.0) {
        return Err(Error::Usage(format!(
            "initial grit forces: {} finite values >= 0 expected, one per candidate ({n})",
            initial.len()
        )));
    }
    let total = settings.slice_normal_force;
    if !(total.is_finite() && total >= 0.0) {
        return Err(Error::out_of_range("slice_normal_force_n", total, "0 <= value"));
    }
    if total == 0.0 {
        return Ok(Equilibrium::unloaded(n));
    }
    let mut iteration = Iteration {
        candidates,
        compliance,
        settings,
        forces: initial.to_vec(),
        hint: None,
        combined: vec![None; n],
        iterations: 0,
    };
    let mut first_relaxation = 1.0;
    // A pass ends when the forces stop changing (or settle between two alternating reactions)
    // or after max_iterations. The reported state is then the reaction to the final forces; at
    // a grit on the edge of the band that reaction can jump away from forces that had stopped
    // changing, or a two-cycle can outlast the pass. Such a pass is not accepted: the
    // iteration goes on from where it stopped, with the step halved (RECOVERY_PASSES more at
    // most). A pass that balances is the last, so a state balanced by the first pass is the
    // one it always was.
    let (peaks, mut reaction, set_valued, residual, converged) = loop {
        let end = iteration.pass(first_relaxation)?;
        // The state the final forces produce, and how far it is from them.
        let (peaks, reaction) = iteration.react()?;
        let residual = relative_residual(&iteration.forces, &reaction.forces, end.set_valued, total);
        let balanced = end.converged && residual <= settings.tolerance * 10.0;
        if balanced
            || iteration.compliance.is_rigid()
            || first_relaxation <= 0.5f64.powi(RECOVERY_PASSES as i32)
        {
            break (peaks, reaction, end.set_valued, residual, balanced);
        }
        first_relaxation *= 0.5;
    };
    // A set-valued balance reports the settled forces themselves.
    if set_valued.is_some() {
        reaction.forces.clone_from(&iteration.forces);
    }
    let displacement =
        peak_displacements(candidates.len(), &*iteration.compliance, &iteration.forces, settings.force_ratio);
    let balance = Balance {
        face: reaction.face,
        peak_penetration: reaction.peak_penetration,
        z: &peaks.z,
        forces: &reaction.forces,
        penetrations: &reaction.penetrations,
        cutting_arc: &reaction.cutting_arc,
        displacement,
        residual,
        iterations: iteration.iterations,
        converged,
    };
    Ok(Equilibrium::report(balance, candidates, &settings.law))
}

/// max(|sum f - F|, mismatch) / F for the forces `forces` and their reaction `reaction`: the
/// mismatch is sum |g - f|, or for forces settled on a set-valued balance their distance
/// `set_valued` from it (they are then what is carried) [-].
fn relative_residual(forces: &[f64], reaction: &[f64], set_valued: Option<f64>, total: f64) -> f64 {
    let mismatch: f64 = match set_valued {
        Some(gap) => gap,
        None => forces.iter().zip(reaction).map(|(a, b)| (a - b).abs()).sum(),
    };
    let carried: f64 = match set_valued {
        Some(_) => forces.iter().sum(),
        None => reaction.iter().sum(),
    };
    ((carried - total).abs()).max(mismatch) / total
}

/// How a pass of the iteration ended.
struct PassEnd {
    /// Whether the forces stopped changing (or settled).
    converged: bool,
    /// The distance of settled forces from their set-valued balance [N].
    set_valued: Option<f64>,
}

/// The iteration's state across its passes.
struct Iteration<'a, L> {
    candidates: &'a [Candidate],
    compliance: &'a mut dyn Compliance,
    settings: &'a ContactSettings<L>,
    /// The current grit forces, per candidate [N].
    forces: Vec<f64>,
    /// The last iteration's face level, where the next bracketing starts [m].
    hint: Option<f64>,
    /// The combined columns met so far.
    combined: CombinedColumns,
    /// Iterations used, over all passes.
    iterations: usize,
}

impl<L: GritLaw> Iteration<'_, L> {
    /// The loaded peaks of the current forces and their reaction.
    fn react(&mut self) -> Result<(Peaks, Reaction)> {
        let peaks = loaded_peaks(
            self.candidates,
            &*self.compliance,
            &self.forces,
            self.settings.force_ratio,
            &mut self.combined,
        )?;
        let reaction = react(self.candidates, &peaks, self.settings, self.hint)?;
        Ok((peaks, reaction))
    }

    /// One pass of at most max_iterations, from the current forces with the relaxation
    /// starting at `first_relaxation`; a pass after the first is a recovery pass.
    fn pass(&mut self, first_relaxation: f64) -> Result<PassEnd> {
        let s = self.settings;
        let (n, total) = (self.candidates.len(), s.slice_normal_force);
        let bound = s.tolerance * total;
        let pass_start = self.iterations;
        let recovery = pass_start > 0;
        let mut relaxation = Relaxation::new(first_relaxation);
        let mut settling = Settling::new(recovery);
        while self.iterations - pass_start < s.max_iterations {
            self.iterations += 1;
            let (_, reaction) = self.react()?;
            self.hint = Some(reaction.face);
            if !self.compliance.is_rigid() {
                let missing: Vec<usize> = (0..n)
                    .filter(|&j| reaction.forces[j] > 0.0 && self.compliance.column(j).is_none())
                    .collect();
                if !missing.is_empty() {
                    self.compliance.ensure_columns(&missing)?;
                }
            }
            let change = self.forces.iter().zip(&reaction.forces).map(|(a, b)| (a - b).abs()).sum::<f64>();
            if change <= bound {
                self.forces = reaction.forces;
                return Ok(PassEnd { converged: true, set_valued: None });
            }
            let small_step = relaxation.factor() * change <= bound;
            if let Some(gap) = settling.settled(&self.forces, &reaction.forces, small_step, bound) {
                return Ok(PassEnd { converged: true, set_valued: Some(gap) });
            }
            // A recovery pass halves no further than a step of half the tolerance: smaller
            // steps would only slow the forces on their way into the hull of the reactions.
            let floor = if recovery { 0.5 * s.tolerance * total / change } else { 0.0 };
            relaxation.observe(change, floor);
            relaxation.step(&mut self.forces, &reaction.forces);
            settling.remember(reaction.forces);
            if self.compliance.is_rigid() {
                // A rigid wheel is balanced by the first reaction.
                return Ok(PassEnd { converged: true, set_valued: None });
            }
        }
        Ok(PassEnd { converged: false, set_valued: None })
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::*;
    use crate::contact::compliance::{GritColumn, RigidWheel};
    use crate::contact::law::ShawLaw;
    use crate::parameters::{CuttingArcReading, PeakDepthReading};

    fn settings(force: f64) -> ContactSettings {
        settings_with(force, ShawLaw::new(810e6, 0.5, crate::parameters::ShawFactorReading::SineAsPrinted))
    }

    fn settings_with<L>(force: f64, law: L) -> ContactSettings<L> {
        ContactSettings {
            slice_normal_force: force,
            force_ratio: 0.5,
            effective_depth: 10e-6,
            max_uncut_chip_thickness: 0.4e-6,
            cutting_arc: CuttingArcReading::DeepestTip,
            law,
            peak_depth: PeakDepthReading::DeepestGrit,
            tolerance: 1e-9,
            max_iterations: 500,
        }
    }

    /// Grits at the bottom of a wheel of radius 0.15 m, every 0.5 mm along z, equal depth.
    fn row() -> Vec<Candidate> {
        (-10..=10)
            .map(|k| {
                let z = k as f64 * 0.5e-3;
                Candidate {
                    peak: Vector3::new(0.0, -(0.15 - (0.15f64 * 0.15 - z * z).sqrt()), z),
                    depth: 0.0,
                    sharpness: 29e-6,
                }
            })
            .collect()
    }

    #[test]
    fn a_single_grit_carries_the_whole_load_with_the_shaw_penetration() {
        let grit = [Candidate { peak: Vector3::new(0.0, 0.0, 0.0), depth: 0.0, sharpness: 29e-6 }];
        // The hand-computed force at mu 0.49 for 5 um; the settings use mu 0.5, force scaled alike.
        let force =
            crate::contact::law::tests::HAND_COMPUTED_FORCE * 0.5f64.atan().sin() / 0.49f64.atan().sin();
        let state = solve(&grit, &mut RigidWheel, &settings(force)).unwrap();
        assert_eq!(state.contacts.len(), 1);
        assert!((state.peak_penetration - 5e-6).abs() < 1e-9 * 5e-6, "{}", state.peak_penetration);
        assert!(state.residual < 1e-12);
    }

    #[test]
    fn no_load_gives_no_contact() {
        let state = solve(&row(), &mut RigidWheel, &settings(0.0)).unwrap();
        assert!(state.contacts.is_empty());
        assert_eq!(state.contact_length, 0.0);
    }

    #[test]
    fn the_balanced_reactions_carry_the_applied_force() {
        let state = solve(&row(), &mut RigidWheel, &settings(10.0)).unwrap();
        let carried: f64 = state.contacts.iter().map(|c| c.force).sum();
        assert!((carried - 10.0).abs() < 1e-9, "{carried}");
        assert!(state.contacts.len() > 2);
    }

    #[test]
    fn rigid_cutting_arc_ends_near_the_geometric_contact_length() {
        // Equal grit depths: the A-B band P_max - p_k < a_e ends at z = sqrt(d_s a_e) = 1.73 mm.
        let state = solve(&row(), &mut RigidWheel, &settings(10.0)).unwrap();
        let z_max = state.contacts.iter().map(|c| c.z).fold(f64::MIN, f64::max);
        assert!((z_max - 1.5e-3).abs() < 1e-9, "{z_max}");
    }

    #[test]
    fn more_force_lengthens_the_contact_on_the_finished_side() {
        let light = solve(&row(), &mut RigidWheel, &settings(5.0)).unwrap();
        let heavy = solve(&row(), &mut RigidWheel, &settings(40.0)).unwrap();
        let z_min = |s: &Equilibrium| s.contacts.iter().map(|c| c.z).fold(f64::MAX, f64::min);
        assert!(z_min(&heavy) < z_min(&light));
        assert!(heavy.peak_penetration > light.peak_penetration);
    }

    /// A wheel rigid but for one grit, whose peak rises `lift` [m/N] under its own force.
    struct OneLooseGrit {
        columns: Vec<GritColumn>,
    }

    impl OneLooseGrit {
        fn new(n: usize, loose: usize, lift: f64) -> Self {
            let columns = (0..n)
                .map(|j| {
                    let mut normal = vec![Vector3::zeros(); n];
                    if j == loose {
                        normal[j] = Vector3::new(0.0, -lift, 0.0);
                    }
                    GritColumn { normal, tangential: vec![Vector3::zeros(); n] }
                })
                .collect();
            Self { columns }
        }
    }

    impl Compliance for OneLooseGrit {
        fn ensure_columns(&mut self, _: &[usize]) -> Result<()> {
            Ok(())
        }
        fn column(&self, candidate: usize) -> Option<&GritColumn> {
            Some(&self.columns[candidate])
        }
    }

    #[test]
    fn a_loose_cutting_arc_grit_that_its_force_lifts_out_of_the_band_stays_on_its_edge() {
        // Seeds 8, 16 and 19 of A46I8V cycled for 2000 iterations on such a grit: with its
        // Eq. 16 force it rose out of the a_e band, without it fell back in.
        let grits = row();
        let loose = 12; // z = 1 mm, inside the band of the rigid row (which ends at 1.5 mm)
        let mut s = settings(10.0);
        s.cutting_arc = CuttingArcReading::WorkpieceFace;
        let rigid = solve(&grits, &mut RigidWheel, &s).unwrap();
        let alone =
            rigid.contacts.iter().find(|c| c.candidate == loose).expect("in contact when rigid").force;
        // 12 um per newton: its rigid-wheel force would lift it far beyond a_e = 10 um.
        let lift = 12e-6;
        assert!(alone * lift > s.effective_depth, "{alone} N");
        let state = solve(&grits, &mut OneLooseGrit::new(grits.len(), loose, lift), &s).unwrap();
        assert!(state.converged, "residual {} after {} iterations", state.residual, state.iterations);
        let carried: f64 = state.contacts.iter().map(|c| c.force).sum();
        assert!((carried / 10.0 - 1.0).abs() < 1e-9, "{carried}");
        let f = state.contacts.iter().find(|c| c.candidate == loose).expect("still in contact").force;
        // On the band's edge: the face minus its loaded peak is a_e.
        let loaded = grits[loose].peak.y - lift * f;
        assert!(f > 0.0 && f < alone, "{f} of {alone}");
        assert!(
            ((state.face - loaded) / s.effective_depth - 1.0).abs() < 1e-6,
            "{} vs {}",
            state.face - loaded,
            s.effective_depth
        );
    }

    #[test]
    fn a_loose_finished_side_grit_carries_the_force_that_balances_its_own_lift() {
        let grits = row();
        let loose = 9; // z = -0.5 mm
        let s = settings(10.0);
        // 20 um per newton: 40 times the law's compliance near the tip; a plain fixed point diverges.
        let lift = 20e-6;
        let state = solve(&grits, &mut OneLooseGrit::new(grits.len(), loose, lift), &s).unwrap();
        assert!(
            state.converged && state.iterations < 50,
            "residual {} after {} iterations",
            state.residual,
            state.iterations
        );
        let c = state.contacts.iter().find(|c| c.candidate == loose).expect("in contact");
        let law = s.law;
        let delta = grits[loose].peak.y - lift * c.force - state.face;
        assert!(
            (law.force(delta, 29e-6) / c.force - 1.0).abs() < 1e-6,
            "{} vs {}",
            law.force(delta, 29e-6),
            c.force
        );
    }

    #[test]
    fn an_overload_no_tip_can_carry_is_an_error() {
        let grit = [Candidate { peak: Vector3::zeros(), depth: 0.0, sharpness: 29e-6 }];
        let err = solve(&grit, &mut RigidWheel, &settings(1e4)).unwrap_err();
        assert!(err.to_string().contains("slice_normal_force_n"), "{err}");
    }

    /// A law other than Shaw's: a linear spring of stiffness k per metre of tip radius,
    /// f = k rho_s delta.
    #[derive(Debug, Clone, Copy)]
    struct LinearSpring(f64);

    impl GritLaw for LinearSpring {
        fn force(&self, delta: f64, sharpness: f64) -> f64 {
            self.0 * sharpness * delta.max(0.0)
        }
        fn stiffness(&self, delta: f64, sharpness: f64) -> f64 {
            if delta > 0.0 {
                self.0 * sharpness
            } else {
                0.0
            }
        }
        fn overloaded(&self, delta: f64, sharpness: f64) -> bool {
            delta > sharpness
        }
        fn yielding_force(&self, free_penetration: f64, self_compliance: f64, sharpness: f64) -> (f64, f64) {
            let k = self.0 * sharpness;
            let f = k * free_penetration.max(0.0) / (1.0 + k * self_compliance);
            (f, free_penetration - self_compliance * f)
        }
    }

    #[test]
    fn another_grit_law_plugs_into_the_same_iteration() {
        let grit = [Candidate { peak: Vector3::zeros(), depth: 0.0, sharpness: 29e-6 }];
        // k rho_s = 2.9e5 N/m: 1 N presses the tip in by 1 / 2.9e5 m.
        let spring = settings_with(1.0, LinearSpring(1e10));
        let state = solve(&grit, &mut RigidWheel, &spring).unwrap();
        assert_eq!(state.contacts.len(), 1);
        let expected = 1.0 / (1e10 * 29e-6);
        assert!((state.peak_penetration / expected - 1.0).abs() < 1e-9, "{}", state.peak_penetration);
        // A wheel loose under the grit: the spring and the wheel in series carry the same load.
        let loose = solve(&grit, &mut OneLooseGrit::new(1, 0, 1e-6), &spring).unwrap();
        assert!(loose.converged);
        assert!((loose.contacts[0].force - 1.0).abs() < 1e-9, "{}", loose.contacts[0].force);
    }
}
