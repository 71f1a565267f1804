//! The cohesive beam: a linear (small-displacement) 3D Euler-Bernoulli beam of circular
//! section between two element centres (paper Section 3.2, André et al. 2012, ref. [21]).
//!
//! Two forms of the same stiffness: the 12×12 matrix in the global frame (for the sparse
//! static solver), built as R^T K_local R in a local frame; and [`BeamKernel`], which applies
//! it to the end displacements in vector form, needing only the beam axis (for the explicit
//! solver). Because the section is circular (I_y = I_z = I), the stiffness does not depend on
//! how the local transverse axes are chosen about the beam axis.
//!
//! Sign convention: the end loads returned are K_e u_e, the generalized forces that must act
//! on the two elements to hold them at the displacement u_e; the beam pulls on the elements
//! with -K_e u_e. End-load order: (F_a, M_a, F_b, M_b), each a 3-vector (same as the DOFs).

use nalgebra::{Matrix3, SMatrix, Vector3};

use super::{Beam, BeamMaterial};
use crate::error::{Error, Result};

/// The six scalar stiffnesses of one beam (ref. [21]; A = π R_mu², I = π R_mu⁴/4, J = 2 I).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamStiffness {
    /// E A / L, axial [N/m].
    pub axial: f64,
    /// 12 E I / L³, transverse force per transverse end offset [N/m].
    pub shear: f64,
    /// 6 E I / L², force per end rotation and moment per end offset [N].
    pub coupling: f64,
    /// 4 E I / L, moment per rotation of the same end [N m].
    pub bending_near: f64,
    /// 2 E I / L, moment per rotation of the other end [N m].
    pub bending_far: f64,
    /// G J / L, torsion [N m].
    pub torsion: f64,
}

impl BeamStiffness {
    /// The stiffnesses of a beam of length `length` [m] and section radius `radius` [m].
    pub fn new(length: f64, radius: f64, material: &BeamMaterial) -> Result<Self> {
        crate::error::check_positive("beam_length_m", length, f64::MAX)?;
        crate::error::check_positive("beam_radius_m", radius, f64::MAX)?;
        crate::error::check_positive("young_modulus_pa", material.young_modulus, f64::MAX)?;
        crate::error::check_range("poisson_ratio", material.poisson_ratio, -0.999, 0.5)?;
        let e = material.young_modulus;
        let g = material.shear_modulus();
        let area = std::f64::consts::PI * radius * radius;
        let inertia = area * radius * radius / 4.0;
        let polar = 2.0 * inertia;
        let l = length;
        Ok(Self {
            axial: e * area / l,
            shear: 12.0 * e * inertia / (l * l * l),
            coupling: 6.0 * e * inertia / (l * l),
            bending_near: 4.0 * e * inertia / l,
            bending_far: 2.0 * e * inertia / l,
            torsion: g * polar / l,
        })
    }

    /// The stiffnesses of a body's beam (its rest length and section radius).
    pub fn of_beam(beam: &Beam, material: &BeamMaterial) -> Result<Self> {
        Self::new(beam.length, beam.radius, material)
    }

    /// The 12×12 stiffness in the local frame (x along the beam from a to b), DOFs
    /// (u, v, w, θx, θy, θz) of a then of b: the standard 3D Euler-Bernoulli frame element.
    pub(crate) fn local_matrix(&self) -> SMatrix<f64, 12, 12> {
        let mut k = SMatrix::<f64, 12, 12>::zeros();
        let (ka, kt, k12, k6, k4, k2) =
            (self.axial, self.torsion, self.shear, self.coupling, self.bending_near, self.bending_far);
        let mut set = |i: usize, j: usize, value: f64| {
            k[(i, j)] = value;
            k[(j, i)] = value;
        };
        // Axial (u) and torsion (θx).
        set(0, 0, ka);
        set(6, 6, ka);
        set(0, 6, -ka);
        set(3, 3, kt);
        set(9, 9, kt);
        set(3, 9, -kt);
        // Bending in the x-y plane: v with θz.
        set(1, 1, k12);
        set(7, 7, k12);
        set(1, 7, -k12);
        set(1, 5, k6);
        set(1, 11, k6);
        set(5, 7, -k6);
        set(7, 11, -k6);
        set(5, 5, k4);
        set(11, 11, k4);
        set(5, 11, k2);
        // Bending in the x-z plane: w with θy (opposite coupling sign).
        set(2, 2, k12);
        set(8, 8, k12);
        set(2, 8, -k12);
        set(2, 4, -k6);
        set(2, 10, -k6);
        set(4, 8, k6);
        set(8, 10, k6);
        set(4, 4, k4);
        set(10, 10, k4);
        set(4, 10, k2);
        k
    }
}

/// A right-handed orthonormal frame whose first row is the unit axis from `a` to `b`; the
/// other two rows are transverse. Robust for any orientation: the transverse helper is the
/// global axis least aligned with the beam. Rows map global vectors to local components.
pub(crate) fn local_frame(a: &Vector3<f64>, b: &Vector3<f64>) -> Result<Matrix3<f64>> {
    let axis = unit_axis(a, b)?;
    let magnitudes = axis.abs();
    let helper = if magnitudes.x <= magnitudes.y && magnitudes.x <= magnitudes.z {
        Vector3::x()
    } else if magnitudes.y <= magnitudes.z {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let second = (helper - axis * axis.dot(&helper)).normalize();
    let third = axis.cross(&second);
    Ok(Matrix3::from_rows(&[axis.transpose(), second.transpose(), third.transpose()]))
}

/// The unit vector from `a` to `b`; an error when the two centres coincide (or are not finite).
pub(crate) fn unit_axis(a: &Vector3<f64>, b: &Vector3<f64>) -> Result<Vector3<f64>> {
    let d = b - a;
    let length = d.norm();
    if !(length.is_finite() && length > 0.0) {
        return Err(Error::out_of_range(
            "beam_centre_distance_m",
            length,
            "0 < value (the two element centres must differ)",
        ));
    }
    Ok(d / length)
}

/// The 12×12 stiffness of `beam` in the global frame, R^T K_local R with R the frame of
/// [`local_frame`] applied to each of the four 3-vectors (F_a, M_a, F_b, M_b).
pub(crate) fn global_stiffness(
    beam: &Beam,
    material: &BeamMaterial,
    position_a: &Vector3<f64>,
    position_b: &Vector3<f64>,
) -> Result<SMatrix<f64, 12, 12>> {
    let local = BeamStiffness::of_beam(beam, material)?.local_matrix();
    let frame = local_frame(position_a, position_b)?;
    let mut rotation = SMatrix::<f64, 12, 12>::zeros();
    for block in 0..4 {
        rotation.fixed_view_mut::<3, 3>(3 * block, 3 * block).copy_from(&frame);
    }
    Ok(rotation.transpose() * local * rotation)
}

/// One beam ready for repeated end-load evaluation: its axis and combined stiffnesses.
///
/// [`BeamKernel::end_loads`] computes K_e u_e exactly (to rounding) as the 12×12 matrix of
/// [`global_stiffness`] would, in vector form (about 90 flops, no frame rotation):
/// with e the axis, du = u_b - u_a, s = θ_a + θ_b, c = du × e,
/// F_a = -k_a (e·du) e - k_12 (du - (e·du) e) + k_6 s × e, F_b = -F_a,
/// M_a = k_6 c + k_4 θ_a + k_2 θ_b - (k_4 e·θ_a + k_2 e·θ_b) e + k_t e·(θ_a - θ_b) e, and
/// M_b the same with a and b swapped in the rotation terms.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C)]
pub(crate) struct BeamKernel {
    /// Unit axis from a to b (global frame).
    pub axis: [f64; 3],
    /// k_12 - k_a: coefficient of (e·du) e in F_a.
    axial_minus_shear: f64,
    /// k_12.
    shear: f64,
    /// k_6.
    coupling: f64,
    /// k_4.
    bending_near: f64,
    /// k_2.
    bending_far: f64,
    /// k_t - k_4: coefficient of (e·θ_same) e in the moment.
    torsion_minus_near: f64,
    /// k_t + k_2: coefficient of -(e·θ_other) e in the moment.
    torsion_plus_far: f64,
}

impl BeamKernel {
    /// The kernel of a beam with the given stiffnesses between centres `a` and `b`.
    pub fn new(stiffness: &BeamStiffness, a: &Vector3<f64>, b: &Vector3<f64>) -> Result<Self> {
        let axis = unit_axis(a, b)?;
        Ok(Self {
            axis: [axis.x, axis.y, axis.z],
            axial_minus_shear: stiffness.shear - stiffness.axial,
            shear: stiffness.shear,
            coupling: stiffness.coupling,
            bending_near: stiffness.bending_near,
            bending_far: stiffness.bending_far,
            torsion_minus_near: stiffness.torsion - stiffness.bending_near,
            torsion_plus_far: stiffness.torsion + stiffness.bending_far,
        })
    }

    /// End loads K_e u_e for end displacements `ua`, `ub` (u_x, u_y, u_z, θ_x, θ_y, θ_z each);
    /// returns (load on a, load on b) in the same layout.
    #[inline(always)]
    pub(crate) fn end_loads(&self, ua: &[f64; 6], ub: &[f64; 6]) -> ([f64; 6], [f64; 6]) {
        let [ex, ey, ez] = self.axis;
        let dx = ub[0] - ua[0];
        let dy = ub[1] - ua[1];
        let dz = ub[2] - ua[2];
        let sx = ua[3] + ub[3];
        let sy = ua[4] + ub[4];
        let sz = ua[5] + ub[5];
        let axial = ex * dx + ey * dy + ez * dz;
        // F_a = (k_12 - k_a)(e·du) e - k_12 du + k_6 (s × e)
        let p = self.axial_minus_shear * axial;
        let k12 = self.shear;
        let k6 = self.coupling;
        let fx = p * ex - k12 * dx + k6 * (sy * ez - sz * ey);
        let fy = p * ey - k12 * dy + k6 * (sz * ex - sx * ez);
        let fz = p * ez - k12 * dz + k6 * (sx * ey - sy * ex);
        // c = du × e
        let cx = k6 * (dy * ez - dz * ey);
        let cy = k6 * (dz * ex - dx * ez);
        let cz = k6 * (dx * ey - dy * ex);
        let ta = ex * ua[3] + ey * ua[4] + ez * ua[5];
        let tb = ex * ub[3] + ey * ub[4] + ez * ub[5];
        let (k4, k2) = (self.bending_near, self.bending_far);
        let qa = self.torsion_minus_near * ta - self.torsion_plus_far * tb;
        let qb = self.torsion_minus_near * tb - self.torsion_plus_far * ta;
        let load_a = [
            fx,
            fy,
            fz,
            cx + k4 * ua[3] + k2 * ub[3] + qa * ex,
            cy + k4 * ua[4] + k2 * ub[4] + qa * ey,
            cz + k4 * ua[5] + k2 * ub[5] + qa * ez,
        ];
        let load_b = [
            -fx,
            -fy,
            -fz,
            cx + k2 * ua[3] + k4 * ub[3] + qb * ex,
            cy + k2 * ua[4] + k4 * ub[4] + qb * ey,
            cz + k2 * ua[5] + k4 * ub[5] + qb * ez,
        ];
        (load_a, load_b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, SVector};

    const LENGTH: f64 = 0.35e-3;
    const RADIUS: f64 = 0.538 * 0.175e-3;

    fn material() -> BeamMaterial {
        BeamMaterial { young_modulus: 175e9, poisson_ratio: 0.2 }
    }

    fn beam() -> Beam {
        Beam { a: 0, b: 1, length: LENGTH, radius: RADIUS }
    }

    fn section() -> (f64, f64, f64) {
        let area = std::f64::consts::PI * RADIUS * RADIUS;
        let inertia = area * RADIUS * RADIUS / 4.0;
        (area, inertia, 2.0 * inertia)
    }

    /// Cantilever: end a clamped, load on end b; returns b's six displacements (global).
    fn cantilever(rotation: &Rotation3<f64>, load_local: [f64; 6]) -> [f64; 6] {
        let a = Vector3::new(0.1e-3, -0.2e-3, 0.3e-3);
        let b = a + rotation * Vector3::new(LENGTH, 0.0, 0.0);
        let k = global_stiffness(&beam(), &material(), &a, &b).unwrap();
        let kbb = k.fixed_view::<6, 6>(6, 6).into_owned();
        let force = rotation * Vector3::new(load_local[0], load_local[1], load_local[2]);
        let moment = rotation * Vector3::new(load_local[3], load_local[4], load_local[5]);
        let rhs =
            SVector::<f64, 6>::from_row_slice(&[force.x, force.y, force.z, moment.x, moment.y, moment.z]);
        let u = kbb.cholesky().expect("a clamped beam is positive definite").solve(&rhs);
        let t = rotation.inverse() * Vector3::new(u[0], u[1], u[2]);
        let r = rotation.inverse() * Vector3::new(u[3], u[4], u[5]);
        [t.x, t.y, t.z, r.x, r.y, r.z]
    }

    fn rotations() -> [Rotation3<f64>; 3] {
        [
            Rotation3::identity(),
            Rotation3::from_euler_angles(0.7, -1.1, 2.3),
            // Almost along global y: exercises the frame's helper-axis choice.
            Rotation3::from_euler_angles(0.0, 0.0, std::f64::consts::FRAC_PI_2 - 1e-9),
        ]
    }

    fn close(actual: f64, expected: f64) {
        let scale = expected.abs().max(1e-300);
        assert!((actual - expected).abs() <= 1e-9 * scale, "{actual} vs {expected}");
    }

    fn small(actual: f64, scale: f64) {
        assert!(actual.abs() <= 1e-9 * scale, "{actual} should vanish (scale {scale})");
    }

    #[test]
    fn tension_stretches_by_force_length_over_axial_stiffness() {
        let (area, _, _) = section();
        let force = 2.0;
        let e = material().young_modulus;
        for rotation in rotations() {
            let u = cantilever(&rotation, [force, 0.0, 0.0, 0.0, 0.0, 0.0]);
            let expected = force * LENGTH / (e * area);
            close(u[0], expected);
            for &other in &u[1..] {
                small(other, expected);
            }
        }
    }

    #[test]
    fn tip_force_deflects_cantilever_by_fl3_over_3ei_and_turns_it_by_fl2_over_2ei() {
        let (_, inertia, _) = section();
        let e = material().young_modulus;
        let force = 0.5;
        for rotation in rotations() {
            // Force along local y: deflection v, rotation θz > 0.
            let u = cantilever(&rotation, [0.0, force, 0.0, 0.0, 0.0, 0.0]);
            close(u[1], force * LENGTH.powi(3) / (3.0 * e * inertia));
            close(u[5], force * LENGTH.powi(2) / (2.0 * e * inertia));
            // Force along local z: deflection w, rotation θy < 0.
            let u = cantilever(&rotation, [0.0, 0.0, force, 0.0, 0.0, 0.0]);
            close(u[2], force * LENGTH.powi(3) / (3.0 * e * inertia));
            close(u[4], -force * LENGTH.powi(2) / (2.0 * e * inertia));
            small(u[0], u[2]);
        }
    }

    #[test]
    fn tip_moment_deflects_cantilever_by_ml2_over_2ei_and_turns_it_by_ml_over_ei() {
        let (_, inertia, _) = section();
        let e = material().young_modulus;
        let moment = 1e-4;
        for rotation in rotations() {
            let u = cantilever(&rotation, [0.0, 0.0, 0.0, 0.0, 0.0, moment]);
            close(u[1], moment * LENGTH.powi(2) / (2.0 * e * inertia));
            close(u[5], moment * LENGTH / (e * inertia));
            let u = cantilever(&rotation, [0.0, 0.0, 0.0, 0.0, moment, 0.0]);
            close(u[2], -moment * LENGTH.powi(2) / (2.0 * e * inertia));
            close(u[4], moment * LENGTH / (e * inertia));
        }
    }

    #[test]
    fn torque_twists_by_torque_length_over_gj() {
        let (_, _, polar) = section();
        let g = material().shear_modulus();
        let torque = 1e-4;
        for rotation in rotations() {
            let u = cantilever(&rotation, [0.0, 0.0, 0.0, torque, 0.0, 0.0]);
            close(u[3], torque * LENGTH / (g * polar));
            for i in [0, 1, 2, 4, 5] {
                small(u[i], u[3] * LENGTH);
            }
        }
    }

    #[test]
    fn rigid_body_motions_load_a_beam_with_nothing() {
        for rotation in rotations() {
            let a = Vector3::new(1e-3, 2e-3, -1e-3);
            let b = a + rotation * Vector3::new(LENGTH, 0.0, 0.0);
            let stiffness = BeamStiffness::of_beam(&beam(), &material()).unwrap();
            let k = global_stiffness(&beam(), &material(), &a, &b).unwrap();
            let kernel = BeamKernel::new(&stiffness, &a, &b).unwrap();
            let translation = Vector3::new(1e-6, -2e-6, 3e-6);
            let spin = Vector3::new(-2e-3, 1e-3, 0.5e-3);
            // Small rigid rotation about a: u(x) = ω × (x - a), θ = ω.
            let ub_rot = spin.cross(&(b - a));
            let ua = [translation.x, translation.y, translation.z, spin.x, spin.y, spin.z];
            let ub = [
                translation.x + ub_rot.x,
                translation.y + ub_rot.y,
                translation.z + ub_rot.z,
                spin.x,
                spin.y,
                spin.z,
            ];
            let u = SVector::<f64, 12>::from_iterator(ua.iter().chain(ub.iter()).copied());
            let scale = stiffness.axial * translation.norm();
            assert!((k * u).norm() <= 1e-9 * scale, "matrix: {}", (k * u).norm());
            let (fa, fb) = kernel.end_loads(&ua, &ub);
            for value in fa.iter().chain(fb.iter()) {
                small(*value, scale);
            }
        }
    }

    #[test]
    fn stiffness_matrix_is_symmetric_and_the_kernel_applies_it() {
        let stiffness = BeamStiffness::of_beam(&beam(), &material()).unwrap();
        for rotation in rotations() {
            let a = Vector3::new(0.0, 0.0, 0.0);
            let b = rotation * Vector3::new(LENGTH, 0.0, 0.0);
            let k = global_stiffness(&beam(), &material(), &a, &b).unwrap();
            let norm = k.norm();
            assert!((k - k.transpose()).norm() <= 1e-14 * norm);
            let kernel = BeamKernel::new(&stiffness, &a, &b).unwrap();
            // Columns of K, one unit displacement at a time (rotations scaled by L).
            for j in 0..12 {
                let mut u = [0.0; 12];
                u[j] = if j % 6 < 3 { 1e-6 } else { 1e-6 / LENGTH };
                let ua: [f64; 6] = u[..6].try_into().unwrap();
                let ub: [f64; 6] = u[6..].try_into().unwrap();
                let (fa, fb) = kernel.end_loads(&ua, &ub);
                let expected = k * SVector::<f64, 12>::from_row_slice(&u);
                for i in 0..12 {
                    let got = if i < 6 { fa[i] } else { fb[i - 6] };
                    assert!(
                        (got - expected[i]).abs() <= 1e-12 * norm * 1e-6 / LENGTH,
                        "K[{i},{j}]: kernel {got} vs matrix {}",
                        expected[i]
                    );
                }
            }
        }
    }

    #[test]
    fn coincident_centres_are_an_error_not_a_panic() {
        let a = Vector3::new(1.0, 2.0, 3.0);
        assert!(global_stiffness(&beam(), &material(), &a, &a).is_err());
        assert!(BeamStiffness::new(0.0, RADIUS, &material()).is_err());
    }
}
