//! Equilibrium of the bonded body (MODEL.md Section 7): a sparse direct solver for K u = f
//! ([`StaticSolver`], the production path) and damped explicit time integration
//! ([`ExplicitSolver`], the paper's DEM way and the reference). Both use the same linear beam
//! (`crate::body::beam`), so they converge to the same equilibrium.

pub mod explicit;
pub mod factor;
pub mod static_solver;

pub use explicit::{ConstantLoad, ExplicitOutcome, ExplicitSettings, ExplicitSolver, ExternalLoad};
pub use factor::Precision;
pub use static_solver::{FactorStatistics, Ordering, StaticSolver};

use nalgebra::SMatrix;

use crate::body::beam::{global_stiffness, BeamKernel, BeamStiffness};
use crate::body::{Body, DOFS_PER_ELEMENT};
use crate::error::{Error, Result};

/// Checks that the per-element arrays agree in length and that every beam joins two distinct,
/// existing elements.
pub(crate) fn check_body(body: &Body) -> Result<()> {
    let n = body.len();
    for (field, len) in [
        ("body.radii", body.radii.len()),
        ("body.masses", body.masses.len()),
        ("body.inertias", body.inertias.len()),
        ("body.clamped", body.clamped.len()),
    ] {
        if len != n {
            return Err(Error::OutOfRange {
                field,
                value: format!("{len} entries"),
                allowed: format!("one per element ({n})"),
            });
        }
    }
    for (index, beam) in body.beams.iter().enumerate() {
        if beam.a as usize >= n || beam.b as usize >= n || beam.a == beam.b {
            return Err(Error::OutOfRange {
                field: "body.beams",
                value: format!("beam {index} joins elements {} and {}", beam.a, beam.b),
                allowed: format!("two distinct elements below {n}"),
            });
        }
    }
    Ok(())
}

/// Checks that every unclamped element is tied to a clamp by a chain of beams; otherwise K is
/// singular (a floating grain or cluster has rigid-body modes).
pub(crate) fn check_no_floating(body: &Body) -> Result<()> {
    let reached = body.connected_to_clamp();
    let floating = reached.iter().filter(|&&r| !r).count();
    if floating > 0 {
        let first = reached.iter().position(|&r| !r).unwrap_or(0);
        return Err(Error::Usage(format!(
            "singular stiffness: {floating} element(s) (first: {first}) are not tied to a \
             clamped element by beams; call Body::remove_floating first"
        )));
    }
    Ok(())
}

/// Checks that a vector has one entry per degree of freedom and only finite values.
pub(crate) fn check_dof_vector(field: &'static str, values: &[f64], dofs: usize) -> Result<()> {
    if values.len() != dofs {
        return Err(Error::OutOfRange {
            field,
            value: format!("{} entries", values.len()),
            allowed: format!("6 per element ({dofs})"),
        });
    }
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(Error::out_of_range(field, values[i], "finite values"));
    }
    Ok(())
}

/// Each beam's end elements and its 12 x 12 stiffness in global axes (`body::beam`), in
/// beam order: what the static assembly and the explicit solver's frequency bound both sum.
pub(crate) fn beam_stiffnesses(
    body: &Body,
) -> impl Iterator<Item = Result<([usize; 2], SMatrix<f64, 12, 12>)>> + '_ {
    body.beams.iter().map(|beam| {
        let ends = [beam.a as usize, beam.b as usize];
        let k = global_stiffness(beam, &body.material, &body.positions[ends[0]], &body.positions[ends[1]])?;
        Ok((ends, k))
    })
}

/// The beams of a body in the form the solvers apply them: end indices and kernels, stored
/// part by part (see [`PARTS`]), so that the sums run in one fixed order whatever the number
/// of threads: results are deterministic.
#[derive(Debug, Clone)]
pub(crate) struct BeamNetwork {
    /// First-element DOF offsets (6 a) and second (6 b).
    pub ends: Vec<[usize; 2]>,
    /// Per-beam axis and stiffnesses.
    pub kernels: Vec<BeamKernel>,
    /// Elements of part p: `part_elements[p]..part_elements[p + 1]`.
    part_elements: Vec<usize>,
    /// Beams (storage order) of part p, both ends in it: `part_beams[p]..part_beams[p + 1]`;
    /// the beams from `part_beams[PARTS]` on join two parts.
    part_beams: Vec<usize>,
}

/// Elements are split into this many consecutive index ranges (the packing orders elements
/// along z, so these are slabs of the wheel, joined by few beams). Each part's own beams are
/// applied in parallel, the beams between parts after them. Fixed, so that the order of every
/// sum does not depend on the thread count; more than the cores, for balance.
const PARTS: usize = 8;

impl BeamNetwork {
    /// Precomputes every beam's axis and stiffnesses from the undeformed positions.
    pub fn new(body: &Body) -> Result<Self> {
        check_body(body)?;
        let n = body.len();
        let part_elements: Vec<usize> = (0..=PARTS).map(|p| p * n / PARTS).collect();
        let part_of = |e: u32| part_elements.partition_point(|&start| start <= e as usize) - 1;
        // Storage order: part 0's beams, ..., part 7's, then the beams between parts; each
        // group in body order.
        let mut groups = vec![Vec::new(); PARTS + 1];
        for (k, beam) in body.beams.iter().enumerate() {
            let (pa, pb) = (part_of(beam.a), part_of(beam.b));
            groups[if pa == pb { pa } else { PARTS }].push(k);
        }
        let mut part_beams = vec![0usize; PARTS + 1];
        let mut ends = Vec::with_capacity(body.beams.len());
        let mut kernels = Vec::with_capacity(body.beams.len());
        for (p, group) in groups.iter().enumerate() {
            for &k in group {
                let beam = &body.beams[k];
                let stiffness = BeamStiffness::of_beam(beam, &body.material)?;
                let (a, b) = (beam.a as usize, beam.b as usize);
                kernels.push(BeamKernel::new(&stiffness, &body.positions[a], &body.positions[b])?);
                ends.push([DOFS_PER_ELEMENT * a, DOFS_PER_ELEMENT * b]);
            }
            if p < PARTS {
                part_beams[p + 1] = kernels.len();
            }
        }
        Ok(Self { ends, kernels, part_elements, part_beams })
    }

    /// Overwrites `out` with K u (all degrees of freedom; lengths checked by the caller), on
    /// this thread.
    #[inline]
    pub fn apply(&self, u: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        add_beams(&self.kernels, &self.ends, u, out, 0);
    }

    /// [`BeamNetwork::apply`] with the parts' own beams on the threads of the rayon pool: each
    /// element's sum runs in the same order, so the result is `apply`'s bit for bit.
    pub(crate) fn apply_parallel(&self, u: &[f64], out: &mut [f64]) {
        use rayon::prelude::*;
        let d = DOFS_PER_ELEMENT;
        let mut parts = Vec::with_capacity(PARTS);
        let mut rest = &mut *out;
        for p in 0..PARTS {
            let (part, tail) = rest.split_at_mut(d * (self.part_elements[p + 1] - self.part_elements[p]));
            parts.push(part);
            rest = tail;
        }
        parts.into_par_iter().enumerate().for_each(|(p, part)| {
            part.fill(0.0);
            let beams = self.part_beams[p]..self.part_beams[p + 1];
            add_beams(&self.kernels[beams.clone()], &self.ends[beams], u, part, d * self.part_elements[p]);
        });
        let between = self.part_beams[PARTS]..;
        add_beams(&self.kernels[between.clone()], &self.ends[between], u, out, 0);
    }
}

/// Adds the end loads of `kernels` (ends `ends`) under u into `out`, which holds the DOFs
/// from `origin` on.
#[inline(always)]
fn add_beams(kernels: &[BeamKernel], ends: &[[usize; 2]], u: &[f64], out: &mut [f64], origin: usize) {
    for (kernel, &[a, b]) in kernels.iter().zip(ends) {
        let (fa, fb) = kernel.end_loads(block(u, a), block(u, b));
        let oa = block_mut(out, a - origin);
        for i in 0..6 {
            oa[i] += fa[i];
        }
        let ob = block_mut(out, b - origin);
        for i in 0..6 {
            ob[i] += fb[i];
        }
    }
}

/// The six DOFs of the element starting at `offset`.
#[inline(always)]
fn block(values: &[f64], offset: usize) -> &[f64; 6] {
    // The slice has exactly 6 entries, so the conversion cannot fail.
    values[offset..offset + 6].try_into().expect("6 entries")
}

/// The six DOFs of the element starting at `offset`, mutable.
#[inline(always)]
fn block_mut(values: &mut [f64], offset: usize) -> &mut [f64; 6] {
    // The slice has exactly 6 entries, so the conversion cannot fail.
    (&mut values[offset..offset + 6]).try_into().expect("6 entries")
}

/// Bodies shared by the solvers' unit tests.
#[cfg(test)]
pub(crate) mod test_bodies {
    use crate::body::{Beam, BeamMaterial, Body};
    use nalgebra::Vector3;

    /// A chain of 100 elements 1 mm apart along z, bonded to their neighbours and clamped at
    /// element 0: a cantilever of condition number about 3e7, beyond what a single-precision
    /// factor resolves.
    pub(crate) fn chain() -> Body {
        let n = 100;
        Body {
            positions: (0..n).map(|i| Vector3::new(0.0, 0.0, i as f64 * 1e-3)).collect(),
            radii: vec![0.5e-3; n],
            masses: vec![1e-6; n],
            inertias: vec![1e-13; n],
            beams: (0..n - 1)
                .map(|i| Beam { a: i as u32, b: i as u32 + 1, length: 1e-3, radius: 0.2e-3 })
                .collect(),
            clamped: (0..n).map(|i| i == 0).collect(),
            material: BeamMaterial { young_modulus: 1e9, poisson_ratio: 0.2 },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::{Beam, BeamMaterial};
    use nalgebra::Vector3;

    /// The parallel beam loop gives the sequential one's K u bit for bit, on 1, 2 and 3
    /// threads.
    #[test]
    fn the_parallel_beam_loop_equals_the_sequential_one_bit_for_bit() {
        // A 3D grid of 9 x 9 x 9 elements bonded to their 6 neighbours and 2 diagonals.
        let n = 9;
        let index = |i: usize, j: usize, k: usize| (i * n + j) * n + k;
        let mut positions = Vec::new();
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    let wobble = ((i * 7 + j * 3 + k) % 5) as f64 * 1e-5;
                    positions.push(Vector3::new(
                        i as f64 * 1e-3 + wobble,
                        j as f64 * 1e-3,
                        k as f64 * 1e-3 - wobble,
                    ));
                }
            }
        }
        let mut beams = Vec::new();
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    let a = index(i, j, k) as u32;
                    let mut bond =
                        |b: usize| beams.push(Beam { a, b: b as u32, length: 1e-3, radius: 0.2e-3 });
                    if i + 1 < n {
                        bond(index(i + 1, j, k));
                    }
                    if j + 1 < n {
                        bond(index(i, j + 1, k));
                    }
                    if k + 1 < n {
                        bond(index(i, j, k + 1));
                    }
                    if i + 1 < n && j + 1 < n {
                        bond(index(i + 1, j + 1, k));
                    }
                    if j + 1 < n && k + 1 < n {
                        bond(index(i, j + 1, k + 1));
                    }
                }
            }
        }
        let count = positions.len();
        let body = Body {
            positions,
            radii: vec![0.5e-3; count],
            masses: vec![1e-6; count],
            inertias: vec![1e-13; count],
            beams,
            clamped: (0..count).map(|i| i < n * n).collect(),
            material: BeamMaterial { young_modulus: 1e9, poisson_ratio: 0.2 },
        };
        let network = BeamNetwork::new(&body).unwrap();
        let u: Vec<f64> = (0..body.dofs()).map(|i| ((i * 2654435761) % 1000) as f64 * 1e-9 - 5e-7).collect();
        let mut sequential = vec![0.0; body.dofs()];
        network.apply(&u, &mut sequential);
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let mut parallel = vec![1.0; body.dofs()];
            pool.install(|| network.apply_parallel(&u, &mut parallel));
            assert!(
                sequential.iter().zip(&parallel).all(|(a, b)| a.to_bits() == b.to_bits()),
                "{threads} threads"
            );
        }
        let between = network.kernels.len() - network.part_beams[PARTS];
        assert!(
            between > 0 && network.part_beams.windows(2).all(|w| w[1] > w[0]),
            "every part and the joins have beams"
        );
        assert!(sequential.iter().any(|v| *v != 0.0));
    }
}
