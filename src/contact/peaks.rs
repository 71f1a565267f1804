//! The loaded state of the peaks: where the grit forces move every candidate's peak through
//! the wheel's compliance (the columns' superposition, u_i = sum_j f_j (c_n,ij + mu c_t,ij)).

use nalgebra::Vector3;

use super::compliance::Compliance;
use super::state::Candidate;
use crate::error::{Error, Result};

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

/// Displacement of every peak from the spun state under the grit forces.
pub(super) fn peak_displacements(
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
pub(super) type CombinedColumns = Vec<Option<Vec<[f64; 2]>>>;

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

/// The peaks of `candidates` loaded by the grit `forces` (normal, with mu times them
/// tangential) through `compliance`, with each grit's level free of its own force and its
/// self-compliance.
pub(super) fn loaded_peaks(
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::compliance::GritColumn;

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
        let zeros = GritColumn { normal: vec![Vector3::zeros(); 3], tangential: vec![Vector3::zeros(); 3] };
        let mut columns = vec![zeros; 3];
        columns[1].tangential.pop();
        let compliance = Appearing { columns, available: vec![true; 3] };
        let e = peak_shifts(3, &compliance, &[0.0, 1.0, 0.0], 0.5, &mut vec![None; 3]).unwrap_err();
        assert!(e.to_string().contains("compliance column 1"), "{e}");
    }
}
