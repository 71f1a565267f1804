//! Rigid clusters: a kinematic reduction of the body for the static solver. The elements of a
//! cluster move as one rigid body, so that the cluster carries six degrees of freedom, the
//! translation u_c and the rotation theta_c of its reference point x_c (the mean of its
//! elements' centres): element i of the cluster moves by u_i = u_c + theta_c x (x_i - x_c),
//! theta_i = theta_c. With T_i that 6 x 6 map, the reduced stiffness is T^T K T and the reduced
//! load T^T f (a Ritz reduction: the reduced body is stiffer than the full one, never softer;
//! e.g. Cook, Malkus, Plesha & Witt, Concepts and Applications of Finite Element Analysis, 4th
//! ed., Section 9.2, rigid links). The beams inside one cluster do not deform and drop out.
//!
//! A *node* of the reduced system is a free element of no cluster or a cluster. Nodes are
//! numbered in body order of their first element, so that without clusters a node is an
//! unclamped element in body order, as the solver numbered them before the reduction existed.

use nalgebra::{SMatrix, Vector3};

use crate::body::{Body, DOFS_PER_ELEMENT};
use crate::error::{Error, Result};

/// The cluster of each element: `clusters[i]` is its cluster's number, or [`NO_CLUSTER`] for an
/// element that keeps its own six degrees of freedom. Clamped elements are in no cluster.
pub type Clusters = [u32];

/// The cluster number of an element in no cluster.
pub const NO_CLUSTER: u32 = u32::MAX;

/// The nodes of the reduced system and each element's place in it.
#[derive(Debug, Clone)]
pub(crate) struct Nodes {
    /// For each element, its node (`usize::MAX` when clamped).
    pub node: Vec<usize>,
    /// For each element of a cluster, its centre's offset from the cluster's reference point
    /// (`None` for an element that is its own node or clamped).
    pub arm: Vec<Option<Vector3<f64>>>,
    /// Number of nodes.
    pub count: usize,
}

impl Nodes {
    /// The nodes of `body` under `clusters` (one entry per element; `None`: no cluster).
    pub fn new(body: &Body, clusters: Option<&Clusters>) -> Result<Self> {
        let n = body.len();
        if let Some(clusters) = clusters {
            if clusters.len() != n {
                return Err(Error::OutOfRange {
                    field: "clusters",
                    value: format!("{} entries", clusters.len()),
                    allowed: format!("one per element ({n})"),
                });
            }
        }
        let cluster_of = |i: usize| clusters.map_or(NO_CLUSTER, |c| c[i]);
        let mut node = vec![usize::MAX; n];
        let mut cluster_node = std::collections::HashMap::new();
        let mut count = 0usize;
        for (i, &clamped) in body.clamped.iter().enumerate() {
            let cluster = cluster_of(i);
            if clamped {
                if cluster != NO_CLUSTER {
                    return Err(Error::out_of_range("clusters", i as f64, "an unclamped element"));
                }
                continue;
            }
            node[i] = if cluster == NO_CLUSTER {
                count += 1;
                count - 1
            } else {
                *cluster_node.entry(cluster).or_insert_with(|| {
                    count += 1;
                    count - 1
                })
            };
        }
        let mut arm = vec![None; n];
        if !cluster_node.is_empty() {
            let mut sum = vec![(Vector3::zeros(), 0usize); count];
            for i in (0..n).filter(|&i| cluster_of(i) != NO_CLUSTER) {
                sum[node[i]].0 += body.positions[i];
                sum[node[i]].1 += 1;
            }
            for i in (0..n).filter(|&i| cluster_of(i) != NO_CLUSTER) {
                let (total, members) = sum[node[i]];
                arm[i] = Some(body.positions[i] - total / members as f64);
            }
        }
        Ok(Self { node, arm, count })
    }

    /// T_a^T k T_b-transformed beam stiffness for a beam of ends `ends` (the identity where an
    /// end is its own node).
    pub fn transform(&self, ends: [usize; 2], k: SMatrix<f64, 12, 12>) -> SMatrix<f64, 12, 12> {
        if self.arm[ends[0]].is_none() && self.arm[ends[1]].is_none() {
            return k;
        }
        let mut t = SMatrix::<f64, 12, 12>::identity();
        for (end, &element) in ends.iter().enumerate() {
            if let Some(r) = self.arm[element] {
                // u_i = u_c + theta_c x r = u_c - [r]x theta_c.
                let skew = r.cross_matrix();
                for p in 0..3 {
                    for q in 0..3 {
                        t[(6 * end + p, 6 * end + 3 + q)] = -skew[(p, q)];
                    }
                }
            }
        }
        t.transpose() * k * t
    }

    /// Adds the generalised load `f` of element `element` (6 entries) to its node's load
    /// `out` (6 entries): T_i^T f, the force and its moment about the reference point.
    pub fn add_load(&self, element: usize, f: &[f64], out: &mut [f64]) {
        match self.arm[element] {
            None => {
                for p in 0..DOFS_PER_ELEMENT {
                    out[p] += f[p];
                }
            }
            Some(r) => {
                let force = Vector3::new(f[0], f[1], f[2]);
                let moment = r.cross(&force);
                for p in 0..3 {
                    out[p] += f[p];
                    out[3 + p] += f[3 + p] + moment[p];
                }
            }
        }
    }

    /// The displacement of element `element` (6 entries) from its node's `u` (6 entries):
    /// T_i u.
    pub fn displacement(&self, element: usize, u: &[f64]) -> [f64; 6] {
        let mut out = [0.0; 6];
        out.copy_from_slice(&u[..6]);
        if let Some(r) = self.arm[element] {
            let rotation = Vector3::new(u[3], u[4], u[5]);
            let shift = rotation.cross(&r);
            for p in 0..3 {
                out[p] += shift[p];
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::{Beam, BeamMaterial};
    use crate::solvers::StaticSolver;

    /// A chain of 100 elements along z, 1 mm apart, clamped at element 0, bent in x and y.
    fn chain() -> Body {
        let n = 100;
        let positions: Vec<Vector3<f64>> =
            (0..n).map(|i| Vector3::new(0.05e-3 * (i as f64 * 0.3).sin(), 0.0, i as f64 * 1e-3)).collect();
        // Rest lengths the centre distances, as the packing gives them.
        let beams = (0..n - 1)
            .map(|i| Beam {
                a: i as u32,
                b: i as u32 + 1,
                length: (positions[i + 1] - positions[i]).norm(),
                radius: 0.2e-3,
            })
            .collect();
        Body {
            positions,
            radii: vec![0.5e-3; n],
            masses: vec![1e-6; n],
            inertias: vec![1e-13; n],
            beams,
            clamped: (0..n).map(|i| i == 0).collect(),
            material: BeamMaterial { young_modulus: 1e9, poisson_ratio: 0.2 },
        }
    }

    /// Elements 60..100 in one cluster (from 60 on, the chain past a load at 50 is unstressed).
    fn tail_cluster() -> Vec<u32> {
        (0..100).map(|i| if i >= 60 { 7 } else { NO_CLUSTER }).collect()
    }

    #[test]
    fn a_cluster_over_an_unstressed_part_gives_the_full_solution() {
        let body = chain();
        let clusters = tail_cluster();
        let full = StaticSolver::new(&body).unwrap();
        let reduced = StaticSolver::with_clusters(&body, &[50], Some(&clusters)).unwrap();
        assert_eq!(reduced.statistics().free_dofs, 6 * (59 + 1));
        let mut forces = vec![0.0; body.dofs()];
        forces[6 * 50] = 1e-3;
        forces[6 * 50 + 1] = -2e-3;
        forces[6 * 50 + 5] = 1e-7;
        let (u, v) = (full.solve(&forces).unwrap(), reduced.solve(&forces).unwrap());
        let scale = u.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for (dof, (a, b)) in u.iter().zip(&v).enumerate() {
            assert!((a - b).abs() <= 1e-8 * scale, "DOF {dof}: {a} vs {b}");
        }
        assert!(reduced.relative_residual(&v, &forces).unwrap() < 1e-9);
    }

    #[test]
    fn a_cluster_over_a_stressed_part_is_stiffer_and_its_moments_are_carried() {
        let body = chain();
        let clusters = tail_cluster();
        let full = StaticSolver::new(&body).unwrap();
        let reduced = StaticSolver::with_clusters(&body, &[], Some(&clusters)).unwrap();
        // A force on a clustered element: its moment about the cluster's reference point
        // bends the chain below it, so the tip moves as the rigid tail says.
        let mut forces = vec![0.0; body.dofs()];
        forces[6 * 99] = 1e-3;
        let (u, v) = (full.solve(&forces).unwrap(), reduced.solve(&forces).unwrap());
        assert!(v[6 * 99] > 0.0 && v[6 * 99] < u[6 * 99], "{} vs {}", v[6 * 99], u[6 * 99]);
        // The part below the cluster sees the same shear and a moment within the tail's share.
        assert!(v[6 * 59] > 0.5 * u[6 * 59], "{} vs {}", v[6 * 59], u[6 * 59]);
        // The tail moves rigidly: equal rotations, translations linear in z.
        for i in 61..100 {
            assert!((v[6 * i + 4] - v[6 * 60 + 4]).abs() <= 1e-12 * v[6 * 60 + 4].abs());
        }
        let residual = reduced.relative_residual(&v, &forces).unwrap();
        // Rounding at a condition number of about 3e7 (the chain of the solver tests).
        assert!(residual < 1e-7, "{residual}");
        // Equal work: f . u of the reduced solution is the reduced compliance, below the full.
        assert!(forces[6 * 99] * v[6 * 99] < forces[6 * 99] * u[6 * 99]);
    }

    #[test]
    fn a_window_in_a_cluster_a_clamped_member_and_a_wrong_length_are_errors() {
        let body = chain();
        let clusters = tail_cluster();
        assert!(StaticSolver::with_clusters(&body, &[70], Some(&clusters)).is_err(), "window in a cluster");
        let mut clamped = clusters.clone();
        clamped[0] = 7;
        assert!(StaticSolver::with_clusters(&body, &[], Some(&clamped)).is_err(), "clamped member");
        assert!(StaticSolver::with_clusters(&body, &[], Some(&clusters[1..])).is_err(), "length");
    }

    #[test]
    fn without_clusters_the_solution_is_the_plain_solver_s_bit_for_bit() {
        let body = chain();
        let none = vec![NO_CLUSTER; body.len()];
        let (plain, listed) = (
            StaticSolver::with_window(&body, &[50]).unwrap(),
            StaticSolver::with_clusters(&body, &[50], Some(&none)).unwrap(),
        );
        let mut forces = vec![0.0; body.dofs()];
        forces[6 * 99 + 1] = 1e-3;
        assert_eq!(plain.solve(&forces).unwrap(), listed.solve(&forces).unwrap());
    }
}
