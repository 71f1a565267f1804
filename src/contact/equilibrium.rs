//! The balanced state of the workpiece block against the surface grits (paper Sections 3.4,
//! 3.4.1; MODEL.md sections 6-7), solved on the grits near the contact.
//!
//! The wheel enters only through its compliance at the grit peaks: the displacement of every
//! candidate peak under a unit load on one grit (a column, from the static solver). The
//! unknowns are the grit forces and the level w of the workpiece face. Iteration: displace
//! the peaks by the current forces; find w so that the grit reactions carry the applied force;
//! take the new forces; repeat until they no longer change. Every iteration starts from the
//! unloaded wheel, so the result depends on the loads only, never on what was solved before.

use nalgebra::Vector3;
use serde::Serialize;

use super::law::{GritLaw, ShawLaw};
use crate::error::{Error, Result};
use crate::parameters::{CuttingArcReading, PeakDepthReading};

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

/// Displacement of every candidate's peak under a unit load on one grit.
#[derive(Debug, Clone, PartialEq)]
pub struct GritColumn {
    /// Under a unit normal force on the grit's peak (1 N towards the wheel, -y) [m/N].
    pub normal: Vec<Vector3<f64>>,
    /// Under a unit tangential force on the grit's peak (1 N along -z) [m/N].
    pub tangential: Vec<Vector3<f64>>,
}

impl GritColumn {
    /// ||other - self|| / ||self|| over the peaks `rows` keeps, normal and tangential
    /// responses together: how far another model of the same wheel moves this column (the
    /// proof of the cut slice, docs/MODEL.md section 2).
    pub fn relative_change(&self, other: &GritColumn, rows: impl Fn(usize) -> bool) -> f64 {
        let (mut diff, mut norm) = (0.0, 0.0);
        for i in (0..self.normal.len()).filter(|&i| rows(i)) {
            diff += (self.normal[i] - other.normal[i]).norm_squared()
                + (self.tangential[i] - other.tangential[i]).norm_squared();
            norm += self.normal[i].norm_squared() + self.tangential[i].norm_squared();
        }
        (diff / norm).sqrt()
    }
}

/// The wheel's compliance at the candidate peaks.
pub trait Compliance {
    /// Makes the columns of the listed candidates available (computing them if needed).
    /// The values must not depend on which columns were computed before or together.
    fn ensure_columns(&mut self, candidates: &[usize]) -> Result<()>;
    /// The column of a candidate, if available, with one entry per candidate in its normal
    /// and its tangential part. A rigid wheel has none. A column, once returned, stays the
    /// same for the life of the value (a balance keeps combinations of it).
    fn column(&self, candidate: usize) -> Option<&GritColumn>;
    /// Whether the wheel is rigid (no column is ever needed).
    fn is_rigid(&self) -> bool {
        false
    }
}

/// A rigid wheel: grits do not move under load. The baseline of MODEL.md section 9.
#[derive(Debug, Clone, Copy, Default)]
pub struct RigidWheel;

impl Compliance for RigidWheel {
    fn ensure_columns(&mut self, _: &[usize]) -> Result<()> {
        Ok(())
    }
    fn column(&self, _: usize) -> Option<&GritColumn> {
        None
    }
    fn is_rigid(&self) -> bool {
        true
    }
}

/// What the contact needs to know of the process, for one load case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactSettings {
    /// Applied normal force on the slice, F_n' b_s [N].
    pub normal_force: f64,
    /// mu = F_t' / F_n' (Eq. 19) [-].
    pub force_ratio: f64,
    /// a_e [m].
    pub effective_depth: f64,
    /// h_cu,MAX [m].
    pub max_uncut_chip_thickness: f64,
    /// Which grits take part on the A-B side.
    pub cutting_arc: CuttingArcReading,
    /// The grit law of this load case: Shaw's (Eq. 21) with sigma_y, mu and the reading of
    /// its factor.
    pub law: ShawLaw,
    /// Which y_p,MAX enters Eq. 16.
    pub peak_depth: PeakDepthReading,
    /// Relative change of the grit forces at which the iteration stops [-].
    pub tolerance: f64,
    /// Largest number of iterations.
    pub max_iterations: usize,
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
    /// The balanced state of `balance`: the grits with a force are in contact, l_c spans
    /// their z (paper Section 3.4), and a penetration beyond a grit's tip is flagged by the
    /// law. The one builder of a loaded state, for the static and the explicit solver (the
    /// unloaded state, no grit in contact, is written out where F = 0 is met).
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

/// The loaded state of the peaks.
#[derive(Debug, Clone, PartialEq)]
pub struct Peaks {
    /// Loaded peak level along y, per candidate [m].
    pub y: Vec<f64>,
    /// Loaded peak position along z, per candidate [m].
    pub z: Vec<f64>,
    /// Peak level along y under the forces of every other grit, without the grit's own [m].
    pub free_y: Vec<f64>,
    /// How far the peak rises (towards the wheel, -y) per newton of its own normal force,
    /// with its tangential force mu f_n: -(c_n + mu c_t) . y of its own column, >= 0 [m/N].
    /// Zero where the peaks are not moved by a compliance (a rigid wheel, the explicit solver).
    pub self_compliance: Vec<f64>,
}

impl Peaks {
    /// Peaks at the levels `y` and positions `z`, not moved by their own forces.
    pub fn fixed(y: Vec<f64>, z: Vec<f64>) -> Self {
        let n = y.len();
        Self { free_y: y.clone(), y, z, self_compliance: vec![0.0; n] }
    }
}

/// Grit forces for a loaded state of the peaks, and the face level that balances them.
struct Reaction {
    face: f64,
    forces: Vec<f64>,
    penetrations: Vec<f64>,
    cutting_arc: Vec<bool>,
    peak_penetration: f64,
}

/// Iterations without a new smallest change after which the relaxation is halved.
const STAGNATION: usize = 8;

/// Smallest relaxation factor of the fixed point.
const MIN_RELAXATION: f64 = 1.0 / 1048576.0;

/// Passes after a first that did not balance, each from where the last stopped with half its
/// starting step (`solve_from`).
const RECOVERY_PASSES: usize = 6;

/// Reactions a recovery pass keeps to test the forces against their convex hull.
const RECENT_REACTIONS: usize = 8;

/// Frank-Wolfe steps of [`hull_distance`].
const HULL_STEPS: usize = 200;

/// Solves the balanced state of `candidates` under `settings`, the iteration starting from
/// no grit force.
pub fn solve(
    candidates: &[Candidate],
    compliance: &mut dyn Compliance,
    settings: &ContactSettings,
) -> Result<Equilibrium> {
    solve_from(candidates, compliance, settings, &vec![0.0; candidates.len()])
}

/// [`solve`] with the iteration starting from the grit forces `initial` (one per candidate, at
/// least 0), e.g. a balanced state for a nearby load: the same balanced state to the
/// tolerance, in fewer iterations.
pub(crate) fn solve_from(
    candidates: &[Candidate],
    compliance: &mut dyn Compliance,
    settings: &ContactSettings,
    initial: &[f64],
) -> Result<Equilibrium> {
    let n = candidates.len();
    if initial.len() != n || !initial.iter().all(|f| f.is_finite() && *f >= 0.0) {
        return Err(Error::Usage(format!(
            "initial grit forces: {} finite values >= 0 expected, one per candidate ({n})",
            initial.len()
        )));
    }
    let total = settings.normal_force;
    if !(total.is_finite() && total >= 0.0) {
        return Err(Error::out_of_range("normal_force_n", total, "0 <= value"));
    }
    if total == 0.0 {
        return Ok(Equilibrium {
            face: f64::INFINITY,
            contacts: Vec::new(),
            displacement: vec![Vector3::zeros(); n],
            contact_length: 0.0,
            peak_penetration: 0.0,
            residual: 0.0,
            iterations: 0,
            converged: true,
            tip_overloaded: false,
        });
    }
    let mut forces = initial.to_vec();
    let mut hint: Option<f64> = None;
    let mut combined: CombinedColumns = vec![None; n];
    let mut iterations = 0;
    let mut first_relaxation = 1.0;
    // A pass ends when the forces stop changing (or settle between two alternating reactions)
    // or after max_iterations. The reported state is then the reaction to the final forces; at
    // a grit on the edge of the band that reaction can jump away from forces that had stopped
    // changing, or a two-cycle can outlast the pass. Such a pass is not accepted: the
    // iteration goes on from where it stopped, with the step halved (RECOVERY_PASSES more at
    // most). A pass that balances is the last, so a state balanced by the first pass is the
    // one it always was.
    let (peaks, mut reaction, set_valued, converged) = loop {
        let pass_start = iterations;
        let mut relaxation = first_relaxation;
        let mut previous_change = f64::INFINITY;
        let mut growing = 0;
        let (mut best_change, mut since_best) = (f64::INFINITY, 0);
        let mut converged = false;
        // The previous iteration's reaction, and the distance of the forces from the segment
        // between it and the current one where that is what ended the iteration.
        let mut previous_reaction: Option<Vec<f64>> = None;
        let mut set_valued: Option<f64> = None;
        // In a recovery pass, the last reactions: several grits on the edge of the band make
        // the reactions cycle through more than two states, and the settled forces lie in
        // their convex hull rather than on a segment.
        let mut recent: Vec<Vec<f64>> = Vec::new();
        while iterations - pass_start < settings.max_iterations {
            iterations += 1;
            let peaks = loaded_peaks(candidates, compliance, &forces, settings.force_ratio, &mut combined)?;
            let reaction = react(candidates, &peaks, settings, hint)?;
            hint = Some(reaction.face);
            if !compliance.is_rigid() {
                let missing: Vec<usize> =
                    (0..n).filter(|&j| reaction.forces[j] > 0.0 && compliance.column(j).is_none()).collect();
                if !missing.is_empty() {
                    compliance.ensure_columns(&missing)?;
                }
            }
            let change = forces.iter().zip(&reaction.forces).map(|(a, b)| (a - b).abs()).sum::<f64>();
            if change <= settings.tolerance * total {
                forces = reaction.forces;
                converged = true;
                break;
            }
            // A grit whose entry into the band moves the balance past its own entry has no
            // single-valued reaction: the reactions of two neighbouring iterates alternate, and the
            // relaxed forces settle between them. They are balanced (the set-valued reading of the
            // discontinuous law, as at a jump of the face level in `react`) once they lie, to the
            // tolerance, on the segment between the two reactions, and the relaxed step has become
            // smaller than the tolerance (so that the two iterates are neighbours to it).
            if let Some(previous) = &previous_reaction {
                let gap = segment_distance(&forces, previous, &reaction.forces);
                if relaxation * change <= settings.tolerance * total && gap <= settings.tolerance * total {
                    set_valued = Some(gap);
                    converged = true;
                    break;
                }
            }
            if pass_start > 0 {
                if recent.len() == RECENT_REACTIONS {
                    recent.remove(0);
                }
                recent.push(reaction.forces.clone());
                if recent.len() == RECENT_REACTIONS && relaxation * change <= settings.tolerance * total {
                    let gap = hull_distance(&forces, &recent);
                    if gap <= settings.tolerance * total {
                        set_valued = Some(gap);
                        converged = true;
                        break;
                    }
                }
            }
            // Halve the step when the change stops shrinking: three growing changes in a row, or
            // no new smallest change in STAGNATION iterations (a two-cycle of a grit at the end of
            // the band, whose entry unloads the others enough to lift the face past it).
            if change < best_change {
                best_change = change;
                since_best = 0;
            } else {
                since_best += 1;
            }
            if change >= previous_change {
                growing += 1;
            } else {
                growing = 0;
            }
            // A recovery pass halves no further than a step of half the tolerance: smaller
            // steps would only slow the forces on their way into the hull of the reactions.
            let floor = if pass_start > 0 { 0.5 * settings.tolerance * total / change } else { 0.0 };
            if (growing >= 3 || since_best >= STAGNATION) && relaxation > floor {
                relaxation = (relaxation * 0.5_f64).max(MIN_RELAXATION);
                growing = 0;
                since_best = 0;
            }
            previous_change = change;
            for (f, g) in forces.iter_mut().zip(&reaction.forces) {
                *f += relaxation * (g - *f);
            }
            previous_reaction = Some(reaction.forces);
            if compliance.is_rigid() {
                // A rigid wheel is balanced by the first reaction.
                converged = true;
                break;
            }
        }
        // The state the final forces produce, and how far it is from them; a set-valued
        // balance reports the settled forces themselves.
        let peaks = loaded_peaks(candidates, compliance, &forces, settings.force_ratio, &mut combined)?;
        let reaction = react(candidates, &peaks, settings, hint)?;
        let mismatch: f64 = match set_valued {
            Some(gap) => gap,
            None => forces.iter().zip(&reaction.forces).map(|(a, b)| (a - b).abs()).sum(),
        };
        let carried: f64 = match set_valued {
            Some(_) => forces.iter().sum(),
            None => reaction.forces.iter().sum(),
        };
        let residual = ((carried - total).abs()).max(mismatch) / total;
        let balanced = converged && residual <= settings.tolerance.max(1e-12) * 10.0;
        if balanced || compliance.is_rigid() || first_relaxation <= 0.5f64.powi(RECOVERY_PASSES as i32) {
            break (peaks, reaction, set_valued, converged);
        }
        first_relaxation *= 0.5;
    };
    let mismatch: f64 = match set_valued {
        Some(gap) => {
            reaction.forces.clone_from(&forces);
            gap
        }
        None => forces.iter().zip(&reaction.forces).map(|(a, b)| (a - b).abs()).sum(),
    };
    let carried: f64 = reaction.forces.iter().sum();
    let residual = ((carried - total).abs()).max(mismatch) / total;
    let converged = converged && residual <= settings.tolerance.max(1e-12) * 10.0;

    let displacement = peak_displacements(candidates.len(), compliance, &forces, settings.force_ratio);
    let balance = Balance {
        face: reaction.face,
        peak_penetration: reaction.peak_penetration,
        z: &peaks.z,
        forces: &reaction.forces,
        penetrations: &reaction.penetrations,
        cutting_arc: &reaction.cutting_arc,
        displacement,
        residual,
        iterations,
        converged,
    };
    Ok(Equilibrium::report(balance, candidates, &settings.law))
}

/// L1 distance of `x` from the nearest point of the segment [a, b] in the Euclidean sense
/// (an upper bound of the L1 distance from the segment).
/// L1 norm of `x` less its nearest point (Euclidean, by Frank-Wolfe steps on the weights) in
/// the convex hull of `points`: an upper bound of the L1 distance from the hull (0 points: the
/// L1 norm of `x`).
fn hull_distance(x: &[f64], points: &[Vec<f64>]) -> f64 {
    let Some(first) = points.first() else { return x.iter().map(|v| v.abs()).sum() };
    let mut nearest = first.clone();
    for step in 0..HULL_STEPS {
        // The vertex that most lowers |x - nearest|^2 along it.
        let slope =
            |p: &Vec<f64>| p.iter().zip(&nearest).zip(x).map(|((p, q), x)| (p - q) * (q - x)).sum::<f64>();
        let Some(vertex) = points.iter().min_by(|a, b| slope(a).total_cmp(&slope(b))) else { break };
        if slope(vertex) >= 0.0 {
            break;
        }
        let (mut along, mut length) = (0.0, 0.0);
        for ((p, q), x) in vertex.iter().zip(&nearest).zip(x) {
            along += (x - q) * (p - q);
            length += (p - q) * (p - q);
        }
        let t = if length > 0.0 { (along / length).clamp(0.0, 1.0) } else { 0.0 };
        if t == 0.0 && step > 0 {
            break;
        }
        for (q, p) in nearest.iter_mut().zip(vertex) {
            *q += t * (p - *q);
        }
    }
    x.iter().zip(&nearest).map(|(x, q)| (x - q).abs()).sum()
}

fn segment_distance(x: &[f64], a: &[f64], b: &[f64]) -> f64 {
    let (mut along, mut length) = (0.0, 0.0);
    for ((x, a), b) in x.iter().zip(a).zip(b) {
        along += (x - a) * (b - a);
        length += (b - a) * (b - a);
    }
    let t = if length > 0.0 { (along / length).clamp(0.0, 1.0) } else { 0.0 };
    x.iter().zip(a).zip(b).map(|((x, a), b)| (x - (a + t * (b - a))).abs()).sum()
}

/// Displacement of every peak from the spun state under the grit forces.
fn peak_displacements(
    n: usize,
    compliance: &dyn Compliance,
    forces: &[f64],
    force_ratio: f64,
) -> Vec<Vector3<f64>> {
    let mut displacement = vec![Vector3::zeros(); n];
    for (j, &f) in forces.iter().enumerate() {
        if f == 0.0 {
            continue;
        }
        if let Some(column) = compliance.column(j) {
            // u_i += f (c_n,i + mu c_t,i): i indexes three arrays, as the equation does.
            #[allow(clippy::needless_range_loop)]
            for i in 0..n {
                displacement[i] += f * (column.normal[i] + force_ratio * column.tangential[i]);
            }
        }
    }
    displacement
}

/// The (y, z) parts of the combined columns c_n,i + mu c_t,i of the grits that have carried a
/// force in one balance, made the first time a grit carries one and its column is available
/// (the same numbers as [`peak_displacements`] forms at each call).
type CombinedColumns = Vec<Option<Vec<[f64; 2]>>>;

/// The y and z of [`peak_displacements`], bit for bit (every component is summed over the
/// grits in the same order, each term formed by the same operations), from the combined
/// columns kept in `combined`. A column without one entry per candidate is an error.
fn peak_shifts(
    n: usize,
    compliance: &dyn Compliance,
    forces: &[f64],
    force_ratio: f64,
    combined: &mut CombinedColumns,
) -> Result<Vec<[f64; 2]>> {
    let mut shift = vec![[0.0; 2]; n];
    for (j, &f) in forces.iter().enumerate() {
        if f == 0.0 {
            continue;
        }
        if combined[j].is_none() {
            if let Some(column) = compliance.column(j) {
                if column.normal.len() != n || column.tangential.len() != n {
                    return Err(Error::Usage(format!(
                        "compliance column {j}: {} normal and {} tangential entries, {n} (one per candidate) expected",
                        column.normal.len(),
                        column.tangential.len()
                    )));
                }
                combined[j] = Some(
                    column
                        .normal
                        .iter()
                        .zip(&column.tangential)
                        .map(|(c_n, c_t)| [c_n.y + force_ratio * c_t.y, c_n.z + force_ratio * c_t.z])
                        .collect(),
                );
            }
        }
        if let Some(column) = &combined[j] {
            for (s, c) in shift.iter_mut().zip(column) {
                s[0] += f * c[0];
                s[1] += f * c[1];
            }
        }
    }
    Ok(shift)
}

fn loaded_peaks(
    candidates: &[Candidate],
    compliance: &dyn Compliance,
    forces: &[f64],
    force_ratio: f64,
    combined: &mut CombinedColumns,
) -> Result<Peaks> {
    let displacement = peak_shifts(candidates.len(), compliance, forces, force_ratio, combined)?;
    let y: Vec<f64> = candidates.iter().zip(&displacement).map(|(c, d)| c.peak.y + d[0]).collect();
    let self_compliance: Vec<f64> = (0..candidates.len())
        .map(|j| match compliance.column(j) {
            Some(c) => (-(c.normal[j].y + force_ratio * c.tangential[j].y)).max(0.0),
            None => 0.0,
        })
        .collect();
    Ok(Peaks {
        free_y: y.iter().zip(&self_compliance).zip(forces).map(|((y, c), f)| y + c * f).collect(),
        z: candidates.iter().zip(&displacement).map(|(c, d)| c.peak.z + d[1]).collect(),
        y,
        self_compliance,
    })
}

/// The A'-A and A-B reactions for a face level w (Eqs. 15-17, 21), for a loaded state of
/// the peaks: shared by the static iteration and the explicit solver's contact load.
pub struct ContactArc<'a> {
    candidates: &'a [Candidate],
    peaks: &'a Peaks,
    settings: &'a ContactSettings,
    /// Candidates on the finished side (z <= 0).
    finished: Vec<usize>,
    /// Candidates on the cutting arc (z > 0).
    cutting: Vec<usize>,
    /// Loaded peak level of the deepest A'-A grit.
    deepest_level: f64,
    /// y_p of the deepest A'-A grit.
    deepest_depth: f64,
}

impl<'a> ContactArc<'a> {
    /// Sorts the candidates into the finished side (z <= 0) and the cutting arc (z > 0) and
    /// finds the deepest finished-side grit.
    pub fn new(candidates: &'a [Candidate], peaks: &'a Peaks, settings: &'a ContactSettings) -> Result<Self> {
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
    pub fn law(&self) -> &ShawLaw {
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

/// The balanced reaction of the peaks `peaks`; `hint` is a face level near the answer (the
/// previous iteration's), where the bracketing starts.
fn react(
    candidates: &[Candidate],
    peaks: &Peaks,
    settings: &ContactSettings,
    hint: Option<f64>,
) -> Result<Reaction> {
    let n = candidates.len();
    let mut arc = ContactArc::new(candidates, peaks, settings)?;
    let mut forces = vec![0.0; n];
    let mut penetrations = vec![0.0; n];
    let target = settings.normal_force;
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
    let nothing = arc.deepest_level + 1e-3;
    let deepest_allowed = arc.deepest_level - 2e-3;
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
            low = arc.deepest_level - step;
            while arc.evaluate(low, &mut forces, &mut penetrations) < target {
                step *= 2.0;
                if step > 2e-3 {
                    return Err(overload());
                }
                high = low;
                low = arc.deepest_level - step;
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
    Ok(Reaction { face, forces, penetrations, cutting_arc, peak_penetration: arc.deepest_level - face })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(force: f64) -> ContactSettings {
        ContactSettings {
            normal_force: force,
            force_ratio: 0.5,
            effective_depth: 10e-6,
            max_uncut_chip_thickness: 0.4e-6,
            cutting_arc: CuttingArcReading::DeepestTip,
            law: ShawLaw::new(810e6, 0.5, crate::parameters::ShawFactorReading::SineAsPrinted),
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
    fn rigid_cutting_arc_ends_near_the_geometric_length() {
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

    /// A compliance whose columns become available one call of `ensure_columns` at a time.
    struct Appearing {
        columns: Vec<GritColumn>,
        available: Vec<bool>,
    }

    impl Compliance for Appearing {
        fn ensure_columns(&mut self, candidates: &[usize]) -> Result<()> {
            for &j in candidates {
                self.available[j] = true;
            }
            Ok(())
        }
        fn column(&self, candidate: usize) -> Option<&GritColumn> {
            self.available[candidate].then(|| &self.columns[candidate])
        }
    }

    /// `peak_shifts` with its combined columns gives the y and z of `peak_displacements`
    /// bit for bit: random columns and forces (zeros among them), several force ratios, the
    /// columns appearing between calls, the same cache reused across calls.
    #[test]
    fn peak_shifts_are_the_y_and_z_of_peak_displacements_bit_for_bit() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let value = |rng: &mut rand_chacha::ChaCha8Rng| {
            // Magnitudes over many decades and both signs, so that rounding shows.
            let m: f64 = rng.random_range(-12.0..-3.0);
            let sign = if rng.random::<bool>() { 1.0 } else { -1.0 };
            sign * 10f64.powf(m) * rng.random::<f64>()
        };
        for trial in 0..200 {
            let n = 1 + trial % 37;
            let columns: Vec<GritColumn> = (0..n)
                .map(|_| GritColumn {
                    normal: (0..n)
                        .map(|_| Vector3::new(value(&mut rng), value(&mut rng), value(&mut rng)))
                        .collect(),
                    tangential: (0..n)
                        .map(|_| Vector3::new(value(&mut rng), value(&mut rng), value(&mut rng)))
                        .collect(),
                })
                .collect();
            let mut compliance = Appearing { columns, available: vec![false; n] };
            let ratio = [0.5, 0.49, -0.3, 1e-300, 3.7, f64::MIN_POSITIVE][trial % 6];
            let mut combined: CombinedColumns = vec![None; n];
            for _ in 0..4 {
                let forces: Vec<f64> = (0..n)
                    .map(|_| if rng.random::<f64>() < 0.3 { 0.0 } else { rng.random::<f64>() * 5.0 })
                    .collect();
                let shifts = peak_shifts(n, &compliance, &forces, ratio, &mut combined).unwrap();
                let full = peak_displacements(n, &compliance, &forces, ratio);
                for (s, d) in shifts.iter().zip(&full) {
                    assert_eq!(
                        (s[0].to_bits(), s[1].to_bits()),
                        (d.y.to_bits(), d.z.to_bits()),
                        "trial {trial}"
                    );
                }
                let next: Vec<usize> = (0..n).filter(|_| rng.random::<f64>() < 0.4).collect();
                compliance.ensure_columns(&next).unwrap();
            }
        }
    }

    #[test]
    fn a_column_of_the_wrong_length_is_an_error() {
        let mut compliance = OneLooseGrit::new(3, 1, 1e-6);
        compliance.columns[1].tangential.pop();
        let e = peak_shifts(3, &compliance, &[0.0, 1.0, 0.0], 0.5, &mut vec![None; 3]).unwrap_err();
        assert!(e.to_string().contains("compliance column 1"), "{e}");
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
        assert!(err.to_string().contains("normal_force"), "{err}");
    }
}
