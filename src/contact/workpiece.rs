//! The workpiece block as a load on the explicit solver (paper Sections 3.4-3.4.2): one rigid
//! block with one vertical degree of freedom under force control, starting almost touching,
//! the normal force applied as a ramp; the grit reactions of Shaw's law with the contact
//! damping of Eq. 22 in a dimensionally sound form, f_d = 2 c sqrt(k_c M_iw) (v_i - v_w) . n,
//! k_c = d f_c / d delta; the centrifugal load on every element (Eq. 23).

use nalgebra::Vector3;

use super::arc::ContactArc;
use super::law::GritLaw;
use super::peaks::Peaks;
use super::settings::ContactSettings;
use super::state::Candidate;
use crate::body::{add_offset_force, offset_displacement, DOFS_PER_ELEMENT};
use crate::solvers::ExternalLoad;

/// A surface grit as the explicit solver sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LoadedGrit {
    /// Element index in the body.
    pub element: usize,
    /// Peak position in the undeformed, unspun wheel [m].
    pub peak: Vector3<f64>,
    /// r_p [m].
    pub offset: Vector3<f64>,
    /// Element mass [kg].
    pub mass: f64,
}

/// The workpiece block and the grit reactions of the law `L`, for
/// [`crate::solvers::ExplicitSolver`].
pub(crate) struct WorkpieceLoad<'a, L> {
    grits: &'a [LoadedGrit],
    candidates: &'a [Candidate],
    settings: &'a ContactSettings<L>,
    centrifugal: &'a [f64],
    damping: f64,
    mass: f64,
    ramp_time: f64,
    time: f64,
    /// Face level w [m].
    pub face: f64,
    velocity: f64,
    /// Normal force carried by the grits at the last step, without damping [N].
    pub carried: f64,
    peaks: Peaks,
    forces: Vec<f64>,
    penetrations: Vec<f64>,
}

impl<'a, L: GritLaw> WorkpieceLoad<'a, L> {
    /// A block of mass `mass` almost touching the deepest peak of the displacement
    /// `initial`; the force reaches its value after `ramp_time`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        grits: &'a [LoadedGrit],
        candidates: &'a [Candidate],
        settings: &'a ContactSettings<L>,
        centrifugal: &'a [f64],
        damping: f64,
        mass: f64,
        ramp_time: f64,
        initial: &[f64],
    ) -> Self {
        let n = grits.len();
        let mut load = Self {
            grits,
            candidates,
            settings,
            centrifugal,
            damping,
            mass,
            ramp_time,
            time: 0.0,
            face: 0.0,
            velocity: 0.0,
            carried: 0.0,
            peaks: Peaks::fixed(vec![0.0; n], vec![0.0; n]),
            forces: vec![0.0; n],
            penetrations: vec![0.0; n],
        };
        load.update_peaks(initial);
        let deepest = (0..n)
            .filter(|&i| load.peaks.z[i] <= 0.0)
            .map(|i| load.peaks.y[i])
            .fold(f64::NEG_INFINITY, f64::max);
        load.face = deepest + 1e-16;
        load
    }

    fn update_peaks(&mut self, u: &[f64]) {
        for (k, g) in self.grits.iter().enumerate() {
            let p = g.peak + offset_displacement(u, g.element, &g.offset);
            self.peaks.y[k] = p.y;
            self.peaks.free_y[k] = p.y;
            self.peaks.z[k] = p.z;
        }
    }

    /// Grit forces and penetrations at the last step.
    pub(crate) fn reactions(&self) -> (&[f64], &[f64], &Peaks) {
        (&self.forces, &self.penetrations, &self.peaks)
    }
}

impl<L: GritLaw> ExternalLoad for WorkpieceLoad<'_, L> {
    fn forces(&mut self, displacement: &[f64], velocity: &[f64], dt: f64, out: &mut [f64]) {
        out.copy_from_slice(self.centrifugal);
        self.time += dt;
        self.update_peaks(displacement);
        let s = self.settings;
        let law = &s.law;
        let carried = match ContactArc::new(self.candidates, &self.peaks, s) {
            Ok(arc) => arc.evaluate(self.face, &mut self.forces, &mut self.penetrations),
            Err(_) => {
                self.forces.fill(0.0);
                0.0
            }
        };
        self.carried = carried;
        let mut on_block = 0.0;
        let mut block_stiffness = 0.0;
        for (k, g) in self.grits.iter().enumerate() {
            let f_c = self.forces[k];
            if f_c <= 0.0 {
                continue;
            }
            let sharpness = self.candidates[k].sharpness;
            let k_c = law.stiffness(self.penetrations[k], sharpness).max(law.stiffness(1e-9, sharpness));
            block_stiffness += k_c;
            let m_iw = g.mass * self.mass / (g.mass + self.mass);
            let e = DOFS_PER_ELEMENT * g.element;
            let approach = velocity[e + 1] - self.velocity;
            let f_n = (f_c + 2.0 * self.damping * (k_c * m_iw).sqrt() * approach).max(0.0);
            on_block += f_n;
            let force = Vector3::new(0.0, -f_n, -s.force_ratio * f_n);
            add_offset_force(out, g.element, &g.offset, &force);
        }
        // The block: M dv/dt = -F(t) + sum f_n - c v, critically damped on its contact stiffness.
        let applied = s.slice_normal_force * (self.time / self.ramp_time).min(1.0);
        let block_damping = 2.0 * (block_stiffness * self.mass).sqrt();
        let acceleration = (-applied + on_block - block_damping * self.velocity) / self.mass;
        self.velocity += dt * acceleration;
        self.face += dt * self.velocity;
    }

    fn settled(&self) -> bool {
        let s = self.settings;
        self.time >= self.ramp_time
            && (self.carried - s.slice_normal_force).abs() <= s.tolerance * s.slice_normal_force
            && self.velocity.abs() * self.ramp_time <= s.tolerance * 1e-6
    }
}
