//! Equilibrium of the bonded body (MODEL.md Section 7): a sparse direct solver for K u = f
//! ([`StaticSolver`], the production path) and damped explicit time integration
//! ([`ExplicitSolver`], the paper's DEM way and the reference). Both use the same linear beam
//! (`crate::body::beam`), so they converge to the same equilibrium.

pub mod explicit;
pub mod static_solver;

pub use explicit::{ConstantLoad, ExplicitOutcome, ExplicitSettings, ExplicitSolver, ExternalLoad};
pub use static_solver::{FactorStatistics, Ordering, StaticSolver};

use crate::body::beam::{BeamKernel, BeamStiffness};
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
        return Err(Error::Solver(format!(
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

/// The beams of a body in the form the solvers apply them: end indices and kernels, in the
/// body's beam order (so sums run in a fixed order: results are deterministic).
#[derive(Debug, Clone)]
pub(crate) struct BeamNetwork {
    /// First-element DOF offsets (6 a) and second (6 b).
    pub ends: Vec<[usize; 2]>,
    /// Per-beam axis and stiffnesses.
    pub kernels: Vec<BeamKernel>,
}

impl BeamNetwork {
    /// Precomputes every beam's axis and stiffnesses from the undeformed positions.
    pub fn new(body: &Body) -> Result<Self> {
        check_body(body)?;
        let mut ends = Vec::with_capacity(body.beams.len());
        let mut kernels = Vec::with_capacity(body.beams.len());
        for beam in &body.beams {
            let stiffness = BeamStiffness::of_beam(beam, &body.material)?;
            let (a, b) = (beam.a as usize, beam.b as usize);
            kernels.push(BeamKernel::new(
                &stiffness,
                &body.positions[a],
                &body.positions[b],
            )?);
            ends.push([DOFS_PER_ELEMENT * a, DOFS_PER_ELEMENT * b]);
        }
        Ok(Self { ends, kernels })
    }

    /// Overwrites `out` with K u (all degrees of freedom; lengths checked by the caller).
    #[inline]
    pub fn apply(&self, u: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        for (kernel, &[a, b]) in self.kernels.iter().zip(&self.ends) {
            let ua: &[f64; 6] = block(u, a);
            let ub: &[f64; 6] = block(u, b);
            let (fa, fb) = kernel.end_loads(ua, ub);
            let oa = block_mut(out, a);
            for i in 0..6 {
                oa[i] += fa[i];
            }
            let ob = block_mut(out, b);
            for i in 0..6 {
                ob[i] += fb[i];
            }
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
    (&mut values[offset..offset + 6])
        .try_into()
        .expect("6 entries")
}
