//! The numerical tensile test (paper Section 3.2, ref. [21] André et al. 2012): a cylindrical
//! specimen sintered exactly as the wheel (same V_g, shrink, bonding rule), clamped at the
//! bottom grip and pulled by equal axial forces on the top grip; the strains are measured in
//! the middle third only, away from the grips (Saint-Venant).

use std::f64::consts::PI;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::body::beam::{BeamKernel, BeamStiffness};
use crate::body::{BeamMaterial, Body, DOFS_PER_ELEMENT};
use crate::error::{check_positive, check_range, Error, Result};
use crate::geometry::Cylinder;
use crate::packing::{sinter, GrainSizes, SinteringRequest};
use crate::solvers::StaticSolver;

use super::fit::displacement_gradient;

/// How one tensile specimen is built.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpecimenSettings {
    /// Volume fraction V_g of the grains (Eq. 8) [-]. Default 0.48 (A46I8V).
    pub volume_fraction: f64,
    /// Mean grain diameter d_g [m]. Default 0.330e-3 (A46I8V). E_macro / E_mu does not
    /// depend on it (the beam network scales with d_g).
    pub mean_diameter: f64,
    /// Half range mu_g of the uniform grain sizes [m] (Eq. 7). Default 0.049e-3 (A46I8V).
    pub half_range: f64,
    /// Target number of elements in the specimen (before floating elements are removed) [-].
    /// Default 5000.
    pub elements: usize,
    /// Length over diameter of the cylinder [-]. Default 2.
    pub aspect_ratio: f64,
    /// Packing margin around the cylinder, in mean grain diameters (as the wheel) [-].
    /// Default 1.5.
    pub margin_in_grains: f64,
    /// Bonding tolerance of the dense packing (as the wheel) [-]. Default 0.01.
    pub bond_tolerance: f64,
    /// Depth of each grip from its end face, in mean grain diameters [-]. Default 1.
    pub grip_in_grains: f64,
    /// Seed of the random packing. Default 1.
    pub seed: u64,
}

impl Default for SpecimenSettings {
    fn default() -> Self {
        Self {
            volume_fraction: 0.48,
            mean_diameter: 0.330e-3,
            half_range: 0.049e-3,
            elements: 5000,
            aspect_ratio: 2.0,
            margin_in_grains: 1.5,
            bond_tolerance: 0.01,
            grip_in_grains: 1.0,
            seed: 1,
        }
    }
}

/// A sintered tensile specimen: the geometry only, so that one packing serves every beam
/// radius ratio and material of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Specimen {
    /// Cylinder radius R [m].
    pub radius: f64,
    /// Cylinder length [m], along z, centred at the origin.
    pub length: f64,
    /// Grip depth [m].
    pub grip: f64,
    /// Element centres [m].
    pub positions: Vec<Vector3<f64>>,
    /// Final (shrunk) element radii [m].
    pub radii: Vec<f64>,
    /// Bonds of the dense packing.
    pub bonds: Vec<[u32; 2]>,
    /// Shrink factor r of Eq. 11 [-].
    pub shrink_factor: f64,
    /// Seed of the packing.
    pub seed: u64,
}

/// Result of one tensile test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TensileResult {
    /// Elements kept (tied to the bottom grip by beams) [-].
    pub elements: usize,
    /// Beams kept [-].
    pub beams: usize,
    /// Elements in the middle third, where the strains are measured [-].
    pub measured_elements: usize,
    /// Nominal axial stress sigma = F / (pi R^2) [Pa].
    pub stress: f64,
    /// Axial strain eps_z: least-squares du_z/dz in the middle third [-].
    pub axial_strain: f64,
    /// Lateral strain eps_lat: mean of du_x/dx and du_y/dy in the middle third [-].
    pub lateral_strain: f64,
    /// Macroscopic Young's modulus E_macro = sigma / eps_z [Pa].
    pub young_modulus: f64,
    /// Macroscopic Poisson's ratio nu_macro = -eps_lat / eps_z [-].
    pub poisson_ratio: f64,
}

/// Radius R of a cylinder of length `aspect_ratio` x 2R that holds `elements` grains at
/// volume fraction V_g: N E[pi d^3 / 6] = V_g pi R^2 (2 a R).
pub fn specimen_radius(settings: &SpecimenSettings) -> f64 {
    let sizes = GrainSizes { mean_diameter: settings.mean_diameter, half_range: settings.half_range };
    let volume = settings.elements as f64 * sizes.mean_grain_volume() / settings.volume_fraction;
    (volume / (2.0 * PI * settings.aspect_ratio)).cbrt()
}

/// Sinters a specimen: `packing::sinter` on a [`Cylinder`] with the wheel's margin and bonding
/// rule.
pub fn build_specimen(settings: &SpecimenSettings) -> Result<Specimen> {
    check_range("calibration_elements", settings.elements as f64, 50.0, 1e6)?;
    check_range("calibration_aspect_ratio", settings.aspect_ratio, 1.0, 10.0)?;
    check_range("calibration_grip_in_grains", settings.grip_in_grains, 0.2, 5.0)?;
    check_positive("mean_grain_diameter_m", settings.mean_diameter, f64::MAX)?;
    check_range("volume_fraction", settings.volume_fraction, 0.05, 0.64)?;
    let radius = specimen_radius(settings);
    let length = 2.0 * settings.aspect_ratio * radius;
    let grip = settings.grip_in_grains * settings.mean_diameter;
    if length < 6.0 * grip {
        return Err(Error::out_of_range(
            "calibration_elements",
            settings.elements as f64,
            format!("a specimen longer than 6 grips ({} m); give more elements", 6.0 * grip),
        ));
    }
    let region = Cylinder::new(radius, length)?;
    let packing = sinter(&SinteringRequest {
        region: &region,
        sizes: GrainSizes { mean_diameter: settings.mean_diameter, half_range: settings.half_range },
        volume_fraction: settings.volume_fraction,
        margin: settings.margin_in_grains * settings.mean_diameter,
        bond_tolerance: settings.bond_tolerance,
        seed: settings.seed,
    })?;
    Ok(Specimen {
        radius,
        length,
        grip,
        positions: packing.positions,
        radii: packing.radii,
        bonds: packing.bonds,
        shrink_factor: packing.shrink_factor,
        seed: settings.seed,
    })
}

/// Runs the tensile test with beams of radius ratio r_mu and the given beam material:
/// bottom grip (centres within `grip` of the face z = -L/2) clamped, top grip loaded by equal
/// axial forces of total F = 1e-4 E_mu pi R^2, elements not tied to the clamp removed, direct
/// static solve; E_macro = sigma / eps_z and nu_macro = -eps_lat / eps_z from the
/// least-squares displacement gradient of the middle third (|z| <= L/6).
pub fn tensile_test(specimen: &Specimen, radius_ratio: f64, material: BeamMaterial) -> Result<TensileResult> {
    TensileRig::new(specimen, radius_ratio, material)?.direct()
}

/// A specimen mounted in the test: its body (floating elements removed) with one factored
/// stiffness (the reference r_mu and material). [`TensileRig::test`] runs the test at any
/// other r_mu and material by conjugate gradients preconditioned with that factor: the beam
/// stiffness is r^2 K_axial + r^4 K_bending (+ G terms), so the preconditioned spectrum lies
/// within [min, max] of (r/r_0)^2 and (r/r_0)^4 (times G/G_0 for torsion), and a handful
/// of iterations reach the direct answer to about 1e-11.
pub struct TensileRig<'s> {
    specimen: &'s Specimen,
    body: Body,
    reference_radius_ratio: f64,
    loaded: Vec<usize>,
    measured: Vec<usize>,
    solver: StaticSolver,
}

/// Relative preconditioned-residual norm at which [`TensileRig::test`] stops [-].
const CG_TOLERANCE: f64 = 1e-11;
/// Conjugate-gradient iterations at most.
const CG_MAX_ITERATIONS: usize = 400;

impl<'s> TensileRig<'s> {
    /// Mounts the specimen and factors its stiffness at the reference r_mu and material.
    pub fn new(specimen: &'s Specimen, radius_ratio: f64, material: BeamMaterial) -> Result<Self> {
        check_material(radius_ratio, &material)?;
        let half = 0.5 * specimen.length;
        let clamped: Vec<bool> = specimen.positions.iter().map(|p| p.z < -half + specimen.grip).collect();
        // Static solver: masses do not enter; any positive total mass will do.
        let mut body = Body::from_bonded_spheres(
            specimen.positions.clone(),
            specimen.radii.clone(),
            &specimen.bonds,
            radius_ratio,
            material,
            1.0,
            clamped,
        );
        body.remove_floating();
        let loaded: Vec<usize> =
            (0..body.len()).filter(|&i| body.positions[i].z > half - specimen.grip).collect();
        if loaded.is_empty() || body.clamped.iter().all(|&c| !c) {
            return Err(Error::Solver(
                "tensile specimen: no load path from the top grip to the clamped bottom grip".into(),
            ));
        }
        let measured: Vec<usize> =
            (0..body.len()).filter(|&i| body.positions[i].z.abs() <= specimen.length / 6.0).collect();
        let solver = StaticSolver::new(&body)?;
        Ok(Self { specimen, body, reference_radius_ratio: radius_ratio, loaded, measured, solver })
    }

    /// Elements of the mounted body.
    pub fn elements(&self) -> usize {
        self.body.len()
    }

    /// The test at the reference r_mu and material (direct solve).
    pub(crate) fn direct(&self) -> Result<TensileResult> {
        let forces = self.forces(self.body.material.young_modulus);
        let u = self.solver.solve(&forces)?;
        self.result(&u, self.body.material.young_modulus)
    }

    /// The test at r_mu `radius_ratio` and `material` (preconditioned conjugate gradients).
    pub fn test(&self, radius_ratio: f64, material: BeamMaterial) -> Result<TensileResult> {
        check_material(radius_ratio, &material)?;
        let scale = radius_ratio / self.reference_radius_ratio;
        let mut kernels = Vec::with_capacity(self.body.beams.len());
        for beam in &self.body.beams {
            let stiffness = BeamStiffness::new(beam.length, scale * beam.radius, &material)?;
            let (a, b) = (beam.a as usize, beam.b as usize);
            kernels.push(BeamKernel::new(&stiffness, &self.body.positions[a], &self.body.positions[b])?);
        }
        let forces = self.forces(material.young_modulus);
        let u = self.conjugate_gradients(&kernels, &forces)?;
        self.result(&u, material.young_modulus)
    }

    /// Equal axial forces on the top grip, total 1e-4 E_mu pi R^2.
    fn forces(&self, young_modulus: f64) -> Vec<f64> {
        let area = PI * self.specimen.radius * self.specimen.radius;
        let per_element = 1e-4 * young_modulus * area / self.loaded.len() as f64;
        let mut forces = vec![0.0; self.body.dofs()];
        for &i in &self.loaded {
            forces[DOFS_PER_ELEMENT * i + 2] = per_element;
        }
        forces
    }

    /// K u over all DOFs, clamped rows zeroed, beams in body order.
    fn apply(&self, kernels: &[BeamKernel], u: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        for (kernel, beam) in kernels.iter().zip(&self.body.beams) {
            let (a, b) = (DOFS_PER_ELEMENT * beam.a as usize, DOFS_PER_ELEMENT * beam.b as usize);
            let (fa, fb) = kernel.end_loads(six(u, a), six(u, b));
            for k in 0..6 {
                out[a + k] += fa[k];
                out[b + k] += fb[k];
            }
        }
        for (i, &c) in self.body.clamped.iter().enumerate() {
            if c {
                out[DOFS_PER_ELEMENT * i..DOFS_PER_ELEMENT * (i + 1)].fill(0.0);
            }
        }
    }

    /// Solves K u = f on the free DOFs, preconditioned by the reference factor.
    fn conjugate_gradients(&self, kernels: &[BeamKernel], forces: &[f64]) -> Result<Vec<f64>> {
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let mut u = self.solver.solve(forces)?;
        let mut ku = vec![0.0; u.len()];
        self.apply(kernels, &u, &mut ku);
        let mut residual: Vec<f64> = forces.iter().zip(&ku).map(|(f, k)| f - k).collect();
        let mut z = self.solver.solve(&residual)?;
        let reference = dot(forces, &u);
        let mut rz = dot(&residual, &z);
        let mut direction = z.clone();
        let mut kd = ku;
        for _ in 0..CG_MAX_ITERATIONS {
            if rz.abs() <= CG_TOLERANCE * CG_TOLERANCE * reference.abs() {
                return Ok(u);
            }
            self.apply(kernels, &direction, &mut kd);
            let alpha = rz / dot(&direction, &kd);
            for k in 0..u.len() {
                u[k] += alpha * direction[k];
                residual[k] -= alpha * kd[k];
            }
            z = self.solver.solve(&residual)?;
            let rz_next = dot(&residual, &z);
            let beta = rz_next / rz;
            rz = rz_next;
            for k in 0..u.len() {
                direction[k] = z[k] + beta * direction[k];
            }
        }
        Err(Error::Solver(format!(
            "tensile test: conjugate gradients did not converge in {CG_MAX_ITERATIONS} iterations"
        )))
    }

    /// Strains of the middle third and the macroscopic moduli.
    fn result(&self, u: &[f64], young_modulus: f64) -> Result<TensileResult> {
        let (points, displacements): (Vec<Vector3<f64>>, Vec<Vector3<f64>>) = self
            .measured
            .iter()
            .map(|&i| {
                let o = DOFS_PER_ELEMENT * i;
                (self.body.positions[i], Vector3::new(u[o], u[o + 1], u[o + 2]))
            })
            .unzip();
        let gradient = displacement_gradient(&points, &displacements)?;
        let axial_strain = gradient[(2, 2)];
        let lateral_strain = 0.5 * (gradient[(0, 0)] + gradient[(1, 1)]);
        if !(axial_strain > 0.0) {
            return Err(Error::Solver(format!(
                "tensile specimen: non-positive axial strain {axial_strain} under tension"
            )));
        }
        let stress = 1e-4 * young_modulus;
        Ok(TensileResult {
            elements: self.body.len(),
            beams: self.body.beams.len(),
            measured_elements: points.len(),
            stress,
            axial_strain,
            lateral_strain,
            young_modulus: stress / axial_strain,
            poisson_ratio: -lateral_strain / axial_strain,
        })
    }
}

fn check_material(radius_ratio: f64, material: &BeamMaterial) -> Result<()> {
    check_range("beam_radius_ratio", radius_ratio, 0.01, 2.0)?;
    check_positive("beam_young_modulus_pa", material.young_modulus, f64::MAX)?;
    check_range("beam_poisson_ratio", material.poisson_ratio, -0.99, 0.5)?;
    Ok(())
}

/// The six DOFs of the element starting at `offset`.
fn six(values: &[f64], offset: usize) -> &[f64; 6] {
    // Exactly 6 entries: the conversion cannot fail.
    values[offset..offset + 6].try_into().expect("6 entries")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small_specimen() -> Specimen {
        build_specimen(&SpecimenSettings { elements: 600, seed: 11, ..SpecimenSettings::default() })
            .expect("specimen sinters")
    }

    #[test]
    fn preconditioned_sweep_gives_the_direct_tensile_answer() {
        let specimen = small_specimen();
        let reference = BeamMaterial { young_modulus: 100e9, poisson_ratio: 0.2 };
        let rig = TensileRig::new(&specimen, 0.63, reference).expect("mounts");
        for (r, nu) in [(0.4, 0.15), (1.0, 0.25)] {
            let material = BeamMaterial { young_modulus: 30e9, poisson_ratio: nu };
            let swept = rig.test(r, material).expect("converges");
            let direct = tensile_test(&specimen, r, material).expect("solves");
            assert!((swept.young_modulus / direct.young_modulus - 1.0).abs() < 1e-9);
            assert!((swept.poisson_ratio - direct.poisson_ratio).abs() < 1e-9);
        }
    }

    #[test]
    fn thicker_beams_make_a_stiffer_specimen_with_a_smaller_poisson_ratio() {
        let specimen = small_specimen();
        let material = BeamMaterial { young_modulus: 100e9, poisson_ratio: 0.2 };
        let thin = tensile_test(&specimen, 0.4, material).expect("solves");
        let thick = tensile_test(&specimen, 0.8, material).expect("solves");
        assert!(thick.young_modulus > 2.0 * thin.young_modulus);
        assert!(thick.poisson_ratio < thin.poisson_ratio);
        assert!(thin.poisson_ratio > 0.0 && thin.poisson_ratio < 0.5);
        assert!(thin.elements > 500 && thin.measured_elements > 100);
    }

    #[test]
    fn macroscopic_modulus_is_proportional_to_the_beam_modulus() {
        let specimen = small_specimen();
        let soft = tensile_test(&specimen, 0.6, BeamMaterial { young_modulus: 1e9, poisson_ratio: 0.2 });
        let stiff = tensile_test(&specimen, 0.6, BeamMaterial { young_modulus: 7e9, poisson_ratio: 0.2 });
        let (soft, stiff) = (soft.expect("solves"), stiff.expect("solves"));
        assert!((stiff.young_modulus / soft.young_modulus / 7.0 - 1.0).abs() < 1e-9);
        assert!((stiff.poisson_ratio - soft.poisson_ratio).abs() < 1e-9);
    }
}
