//! The wheel body: discrete elements (the grains) bonded by cohesive beams.
//!
//! Frame (MODEL.md): x axial (across the wheel width), y radial at the contact, positive
//! towards the workpiece (downwards), z tangential (cutting direction). The origin is the
//! bottom point A of the dressed, undeformed wheel: the wheel centre is at (0, -d_s/2, 0) and
//! the cutting plane at y = -h_s. Degrees of freedom: 6 per element, ordered
//! (u_x, u_y, u_z, theta_x, theta_y, theta_z), element after element.

pub mod beam;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Degrees of freedom per element (3 translations, 3 rotations).
pub const DOFS_PER_ELEMENT: usize = 6;

/// A cohesive Euler-Bernoulli beam between two element centres (paper Section 3.2, ref. [21]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Beam {
    /// First element.
    pub a: u32,
    /// Second element.
    pub b: u32,
    /// Rest length L: centre distance at creation [m].
    pub length: f64,
    /// Cross-section radius R_mu = r_mu (R_a + R_b) / 2 [m].
    pub radius: f64,
}

/// Elastic properties of the beam material (calibrated, paper Table 2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BeamMaterial {
    /// Micro-scale Young's modulus E_mu [Pa].
    pub young_modulus: f64,
    /// Micro-scale Poisson's ratio nu_mu [-]; G_mu = E_mu / (2 (1 + nu_mu)).
    pub poisson_ratio: f64,
}

impl BeamMaterial {
    /// Shear modulus G_mu = E_mu / (2 (1 + nu_mu)) [Pa].
    pub fn shear_modulus(&self) -> f64 {
        self.young_modulus / (2.0 * (1.0 + self.poisson_ratio))
    }
}

/// A bonded-particle body ready for the solvers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Body {
    /// Element centres in the undeformed state [m].
    pub positions: Vec<Vector3<f64>>,
    /// Element radii (after the shrink of Eq. 11) [m].
    pub radii: Vec<f64>,
    /// Element masses [kg].
    pub masses: Vec<f64>,
    /// Rotational inertia of each element, 2/5 m R^2 [kg m^2].
    pub inertias: Vec<f64>,
    /// Cohesive beams.
    pub beams: Vec<Beam>,
    /// Elements held fixed (all six degrees of freedom).
    pub clamped: Vec<bool>,
    /// Beam material.
    pub material: BeamMaterial,
}

impl Body {
    /// Builds a body from bonded spheres (the output of the packing): one beam per bond, of
    /// rest length the centre distance and radius R_mu = r_mu (R_a + R_b) / 2 (paper Section
    /// 3.2); `total_mass` (bulk density times domain volume, MODEL.md section 3) shared among
    /// the elements in proportion to their volume; rotational inertia of a sphere, 2/5 m R^2.
    pub(crate) fn from_bonded_spheres(
        positions: Vec<Vector3<f64>>,
        radii: Vec<f64>,
        bonds: &[[u32; 2]],
        radius_ratio: f64,
        material: BeamMaterial,
        total_mass: f64,
        clamped: Vec<bool>,
    ) -> Self {
        let beams = bonds
            .iter()
            .map(|&[a, b]| Beam {
                a,
                b,
                length: (positions[b as usize] - positions[a as usize]).norm(),
                radius: radius_ratio * 0.5 * (radii[a as usize] + radii[b as usize]),
            })
            .collect();
        let mut body =
            Self { positions, radii, masses: Vec::new(), inertias: Vec::new(), beams, clamped, material };
        body.distribute_mass(total_mass);
        body
    }

    /// Shares `total_mass` among the elements in proportion to their volume and sets their
    /// rotational inertia, 2/5 m R^2 (MODEL.md section 3).
    pub fn distribute_mass(&mut self, total_mass: f64) {
        let volume: f64 = self.radii.iter().map(|r| r * r * r).sum();
        self.masses = self.radii.iter().map(|r| total_mass * r * r * r / volume).collect();
        self.inertias = self.masses.iter().zip(&self.radii).map(|(m, r)| 0.4 * m * r * r).collect();
    }

    /// Number of elements.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether the body has no element.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Number of degrees of freedom, clamped ones included.
    pub fn dofs(&self) -> usize {
        DOFS_PER_ELEMENT * self.len()
    }

    /// Mean coordination number: beams per element, counted at both ends.
    pub fn coordination(&self) -> f64 {
        if self.is_empty() {
            0.0
        } else {
            2.0 * self.beams.len() as f64 / self.len() as f64
        }
    }

    /// Keeps the elements for which `keep` is true, drops the beams that lose an end and
    /// renumbers. Returns, for each old element, its new index (`None` when removed).
    pub fn retain(&mut self, keep: &[bool]) -> Vec<Option<u32>> {
        assert_eq!(keep.len(), self.len(), "one flag per element");
        let mut map = vec![None; self.len()];
        let mut next = 0u32;
        for (i, &k) in keep.iter().enumerate() {
            if k {
                map[i] = Some(next);
                next += 1;
            }
        }
        retain_flagged(&mut self.positions, keep);
        retain_flagged(&mut self.radii, keep);
        retain_flagged(&mut self.masses, keep);
        retain_flagged(&mut self.inertias, keep);
        retain_flagged(&mut self.clamped, keep);
        self.beams = self
            .beams
            .iter()
            .filter_map(|beam| match (map[beam.a as usize], map[beam.b as usize]) {
                (Some(a), Some(b)) => Some(Beam { a, b, ..*beam }),
                _ => None,
            })
            .collect();
        map
    }

    /// Flags the elements connected, through beams, to at least one clamped element. The
    /// others would make the stiffness matrix singular (floating grains or clusters).
    pub(crate) fn connected_to_clamp(&self) -> Vec<bool> {
        let n = self.len();
        let mut adjacency_start = vec![0usize; n + 1];
        for beam in &self.beams {
            adjacency_start[beam.a as usize + 1] += 1;
            adjacency_start[beam.b as usize + 1] += 1;
        }
        for i in 0..n {
            adjacency_start[i + 1] += adjacency_start[i];
        }
        let mut fill = adjacency_start.clone();
        let mut adjacency = vec![0u32; 2 * self.beams.len()];
        for beam in &self.beams {
            adjacency[fill[beam.a as usize]] = beam.b;
            fill[beam.a as usize] += 1;
            adjacency[fill[beam.b as usize]] = beam.a;
            fill[beam.b as usize] += 1;
        }
        let mut reached = self.clamped.clone();
        let mut stack: Vec<u32> = (0..n as u32).filter(|&i| reached[i as usize]).collect();
        while let Some(i) = stack.pop() {
            for &j in &adjacency[adjacency_start[i as usize]..adjacency_start[i as usize + 1]] {
                if !reached[j as usize] {
                    reached[j as usize] = true;
                    stack.push(j);
                }
            }
        }
        reached
    }

    /// Removes every element that no chain of beams ties to a clamped element.
    /// Returns the old-to-new index map, as [`Body::retain`].
    pub fn remove_floating(&mut self) -> Vec<Option<u32>> {
        let keep = self.connected_to_clamp();
        self.retain(&keep)
    }
}

/// Adds to the generalized load vector `load` (6 per element) a force applied at the point
/// `offset` from the centre of `element`: the force and its moment offset x force.
pub fn add_offset_force(load: &mut [f64], element: usize, offset: &Vector3<f64>, force: &Vector3<f64>) {
    let k = DOFS_PER_ELEMENT * element;
    let moment = offset.cross(force);
    for d in 0..3 {
        load[k + d] += force[d];
        load[k + 3 + d] += moment[d];
    }
}

/// Displacement of the point `offset` from the centre of `element` under the displacement
/// field `u` (6 per element), small rotations: u + theta x offset.
pub fn offset_displacement(u: &[f64], element: usize, offset: &Vector3<f64>) -> Vector3<f64> {
    let k = DOFS_PER_ELEMENT * element;
    let translation = Vector3::new(u[k], u[k + 1], u[k + 2]);
    let rotation = Vector3::new(u[k + 3], u[k + 4], u[k + 5]);
    translation + rotation.cross(offset)
}

/// Keeps `values[i]` where `keep[i]`.
fn retain_flagged<T>(values: &mut Vec<T>, keep: &[bool]) {
    let mut flags = keep.iter();
    values.retain(|_| *flags.next().unwrap_or(&false));
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chain(n: usize) -> Body {
        Body {
            positions: (0..n).map(|i| Vector3::new(i as f64, 0.0, 0.0)).collect(),
            radii: vec![0.5; n],
            masses: vec![1.0; n],
            inertias: vec![0.1; n],
            beams: (0..n - 1)
                .map(|i| Beam { a: i as u32, b: i as u32 + 1, length: 1.0, radius: 0.2 })
                .collect(),
            clamped: (0..n).map(|i| i == 0).collect(),
            material: BeamMaterial { young_modulus: 1.0, poisson_ratio: 0.2 },
        }
    }

    #[test]
    fn removing_a_link_drops_the_floating_end_of_a_chain() {
        let mut body = chain(5);
        body.beams.remove(2); // 2-3 link gone: 3 and 4 float
        let map = body.remove_floating();
        assert_eq!(body.len(), 3);
        assert_eq!(body.beams.len(), 2);
        assert_eq!(map[3], None);
        assert_eq!(map[2], Some(2));
    }

    #[test]
    fn coordination_counts_both_ends() {
        assert!((chain(5).coordination() - 8.0 / 5.0).abs() < 1e-12);
    }
}
