//! Statistics of a packing (pure functions): the checks of MODEL.md Section 3.

use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

use super::Packing;
use crate::geometry::Region;

fn sphere_volume(r: f64) -> f64 {
    4.0 / 3.0 * std::f64::consts::PI * r * r * r
}

/// Volume fraction: sum of the volumes of the elements whose centre is inside the region,
/// over the region volume (the V_g of Eq. 8 that the model must match).
pub fn volume_fraction(positions: &[Vector3<f64>], radii: &[f64], region: &dyn Region) -> f64 {
    let solid: f64 = positions
        .iter()
        .zip(radii)
        .filter(|(p, _)| region.signed_distance(p) <= 0.0)
        .map(|(_, &r)| sphere_volume(r))
        .sum();
    solid / region.volume()
}

/// Mean diameter 2 mean(R) [m] (d_g after the shrink of Eq. 11); 0 for no element.
pub fn mean_diameter(radii: &[f64]) -> f64 {
    if radii.is_empty() {
        return 0.0;
    }
    2.0 * radii.iter().sum::<f64>() / radii.len() as f64
}

/// Mean coordination number 2 N_bonds / N_elements; 0 for no element.
pub fn coordination(n_elements: usize, bonds: &[[u32; 2]]) -> f64 {
    if n_elements == 0 {
        return 0.0;
    }
    2.0 * bonds.len() as f64 / n_elements as f64
}

/// Eigenvalues (ascending, sum 1) of the fabric tensor mean(n (x) n) of the unit bond
/// directions; x separations use the minimum image when `period` is given. Isotropy: each
/// is 1/3. Zeros when there is no bond.
pub fn fabric_eigenvalues(positions: &[Vector3<f64>], bonds: &[[u32; 2]], period: Option<f64>) -> [f64; 3] {
    let mut tensor = Matrix3::zeros();
    let mut count = 0usize;
    for &[i, j] in bonds {
        let (Some(pi), Some(pj)) = (positions.get(i as usize), positions.get(j as usize)) else {
            continue;
        };
        let mut d = pj - pi;
        if let Some(w) = period {
            d.x -= w * (d.x / w).round();
        }
        let norm = d.norm();
        if norm > 0.0 {
            let n = d / norm;
            tensor += n * n.transpose();
            count += 1;
        }
    }
    if count == 0 {
        return [0.0; 3];
    }
    tensor /= count as f64;
    let mut values: [f64; 3] = tensor.symmetric_eigenvalues().into();
    values.sort_by(f64::total_cmp);
    values
}

/// Volume fraction of each of the region's 8 equal sub-regions (homogeneity check):
/// volumes of the elements whose centre is in sub-region k over region volume / 8.
pub fn sub_region_volume_fractions(
    positions: &[Vector3<f64>],
    radii: &[f64],
    region: &dyn Region,
) -> [f64; 8] {
    let mut solid = [0.0; 8];
    for (p, &r) in positions.iter().zip(radii) {
        if region.signed_distance(p) <= 0.0 {
            let k = region.sub_region(p).min(7);
            solid[k] += sphere_volume(r);
        }
    }
    let eighth = region.volume() / 8.0;
    solid.map(|s| s / eighth)
}

/// The figures of a built packing, for logs and reports.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PackingReport {
    /// Number of kept elements N_DE.
    pub n_elements: usize,
    /// Number of bonds (beams).
    pub n_bonds: usize,
    /// Volume fraction of the model (target V_g).
    pub volume_fraction: f64,
    /// Mean element diameter [m] (target d_g).
    pub mean_diameter: f64,
    /// Mean coordination number (about 6).
    pub coordination: f64,
    /// Fabric tensor eigenvalues, ascending (each 1/3 when isotropic).
    pub fabric_eigenvalues: [f64; 3],
    /// Volume fractions of the 8 equal sub-regions.
    pub sub_region_volume_fractions: [f64; 8],
    /// Largest relative deviation of a sub-region volume fraction from their mean.
    pub sub_region_spread: f64,
    /// Packing fraction before the shrink.
    pub dense_volume_fraction: f64,
    /// Shrink factor r of Eq. 11.
    pub shrink_factor: f64,
    /// Wall-clock time of the build [s].
    pub build_seconds: f64,
}

impl PackingReport {
    /// Computes the statistics of `packing` in `region`.
    pub fn new(packing: &Packing, region: &dyn Region, build_seconds: f64) -> Self {
        let sub = sub_region_volume_fractions(&packing.positions, &packing.radii, region);
        let mean_sub = sub.iter().sum::<f64>() / 8.0;
        let sub_region_spread = if mean_sub > 0.0 {
            sub.iter().fold(0.0_f64, |m, v| m.max((v / mean_sub - 1.0).abs()))
        } else {
            0.0
        };
        Self {
            n_elements: packing.positions.len(),
            n_bonds: packing.bonds.len(),
            volume_fraction: volume_fraction(&packing.positions, &packing.radii, region),
            mean_diameter: mean_diameter(&packing.radii),
            coordination: coordination(packing.positions.len(), &packing.bonds),
            fabric_eigenvalues: fabric_eigenvalues(&packing.positions, &packing.bonds, region.periodic_x()),
            sub_region_volume_fractions: sub,
            sub_region_spread,
            dense_volume_fraction: packing.dense_volume_fraction,
            shrink_factor: packing.shrink_factor,
            build_seconds,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fabric_of_three_orthogonal_bonds_is_isotropic() {
        let p = vec![Vector3::zeros(), Vector3::x(), Vector3::y(), Vector3::z()];
        let e = fabric_eigenvalues(&p, &[[0, 1], [0, 2], [0, 3]], None);
        for v in e {
            assert!((v - 1.0 / 3.0).abs() < 1e-12);
        }
        let e = fabric_eigenvalues(&p, &[[0, 1]], None);
        assert!((e[2] - 1.0).abs() < 1e-12 && e[0].abs() < 1e-12);
    }

    #[test]
    fn coordination_counts_both_ends_of_a_bond() {
        assert_eq!(coordination(4, &[[0, 1], [2, 3]]), 1.0);
        assert_eq!(mean_diameter(&[1.0, 3.0]), 4.0);
    }
}
