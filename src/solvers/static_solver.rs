//! Static equilibrium K u = f of the linear beam network by a sparse Cholesky factorisation
//! (faer, approximate-minimum-degree ordering), factored once per body and reused for every
//! load (MODEL.md Section 7, "static"). Clamped elements' DOFs are eliminated (u = 0 there).
//! The factorisation and solves run sequentially (`Par::Seq`), so results do not depend on
//! the thread count.

use std::time::Instant;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky,
    SymmetricOrdering,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, Mat, Par, Side};

use super::{check_dof_vector, check_no_floating, BeamNetwork};
use crate::body::beam::global_stiffness;
use crate::body::{Body, DOFS_PER_ELEMENT};
use crate::error::{Error, Result};

/// Size and cost of the factorisation, for reporting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FactorStatistics {
    /// Degrees of freedom left after eliminating the clamped elements.
    pub free_dofs: usize,
    /// Stored entries of the reduced K (both triangles).
    pub matrix_nonzeros: usize,
    /// Stored entries of the Cholesky factor L (supernodal blocks included).
    pub factor_nonzeros: usize,
    /// Memory of the factor's values [bytes] (8 per entry; index arrays not counted).
    pub factor_bytes: usize,
    /// Wall time of assembly [s].
    pub assembly_seconds: f64,
    /// Wall time of the ordering and symbolic analysis [s].
    pub symbolic_seconds: f64,
    /// Wall time of the numeric factorisation [s].
    pub numeric_seconds: f64,
}

/// A factored stiffness matrix of one body, reused for any number of loads.
#[derive(Debug)]
pub struct StaticSolver {
    dofs: usize,
    /// For each DOF, its index in the reduced system (`usize::MAX` when clamped).
    reduced_index: Vec<usize>,
    symbolic: SymbolicCholesky<usize>,
    factor: Vec<f64>,
    network: BeamNetwork,
    statistics: FactorStatistics,
}

impl StaticSolver {
    /// Assembles K from all beams, eliminates the clamped elements and factors K = L L^T.
    /// Errors when the body is inconsistent, a beam is degenerate, or K is singular (an
    /// element not tied to a clamp: use `Body::remove_floating` first).
    pub fn new(body: &Body) -> Result<Self> {
        let start = Instant::now();
        let network = BeamNetwork::new(body)?;
        check_no_floating(body)?;
        let n = body.len();
        // Reduced element numbering: the unclamped elements in body order.
        let mut reduced_element = vec![usize::MAX; n];
        let mut free = 0usize;
        for (i, &clamped) in body.clamped.iter().enumerate() {
            if !clamped {
                reduced_element[i] = free;
                free += 1;
            }
        }
        if free == 0 {
            return Err(Error::Solver(
                "every element is clamped: nothing to solve".into(),
            ));
        }
        // Block sparsity: each free element couples with itself and its free neighbours.
        let mut neighbours: Vec<Vec<usize>> = (0..free).map(|j| vec![j]).collect();
        for beam in &body.beams {
            let (ra, rb) = (
                reduced_element[beam.a as usize],
                reduced_element[beam.b as usize],
            );
            if ra != usize::MAX && rb != usize::MAX {
                neighbours[ra].push(rb);
                neighbours[rb].push(ra);
            }
        }
        for list in &mut neighbours {
            list.sort_unstable();
            list.dedup();
        }
        let d = DOFS_PER_ELEMENT;
        let reduced_dofs = d * free;
        let mut col_ptr = Vec::with_capacity(reduced_dofs + 1);
        col_ptr.push(0usize);
        let mut row_idx = Vec::new();
        for list in &neighbours {
            for _q in 0..d {
                for &i in list {
                    row_idx.extend(d * i..d * i + d);
                }
                col_ptr.push(row_idx.len());
            }
        }
        let mut values = vec![0.0f64; row_idx.len()];
        for beam in &body.beams {
            let ends = [beam.a as usize, beam.b as usize];
            let k = global_stiffness(
                beam,
                &body.material,
                &body.positions[ends[0]],
                &body.positions[ends[1]],
            )?;
            for (beta, &col_element) in ends.iter().enumerate() {
                let rc = reduced_element[col_element];
                if rc == usize::MAX {
                    continue;
                }
                for (alpha, &row_element) in ends.iter().enumerate() {
                    let rr = reduced_element[row_element];
                    if rr == usize::MAX {
                        continue;
                    }
                    // The list is sorted and contains rr by construction.
                    let position = neighbours[rc]
                        .binary_search(&rr)
                        .map_err(|_| Error::Solver("internal: missing sparsity block".into()))?;
                    for q in 0..d {
                        let base = col_ptr[d * rc + q] + d * position;
                        for p in 0..d {
                            values[base + p] += k[(d * alpha + p, d * beta + q)];
                        }
                    }
                }
            }
        }
        let assembly_seconds = start.elapsed().as_secs_f64();

        let start = Instant::now();
        let pattern = SymbolicSparseColMatRef::new_checked(
            reduced_dofs,
            reduced_dofs,
            &col_ptr,
            None,
            &row_idx,
        );
        let symbolic = factorize_symbolic_cholesky(
            pattern,
            Side::Lower,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams::default(),
        )
        .map_err(|e| Error::Solver(format!("symbolic factorisation failed: {e:?}")))?;
        let symbolic_seconds = start.elapsed().as_secs_f64();

        let start = Instant::now();
        let matrix = SparseColMatRef::new(pattern, &values);
        let mut factor = Vec::new();
        factor
            .try_reserve_exact(symbolic.len_val())
            .map_err(|_| Error::Solver("out of memory for the Cholesky factor".into()))?;
        factor.resize(symbolic.len_val(), 0.0);
        let par = Par::Seq;
        let mut buffer = MemBuffer::try_new(
            symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()),
        )
        .map_err(|_| Error::Solver("out of memory for the factorisation workspace".into()))?;
        symbolic
            .factorize_numeric_llt(
                &mut factor,
                matrix,
                Side::Lower,
                LltRegularization::default(),
                par,
                MemStack::new(&mut buffer),
                Default::default(),
            )
            .map_err(|e| {
                Error::Solver(format!("singular or indefinite stiffness matrix: {e:?}"))
            })?;
        let numeric_seconds = start.elapsed().as_secs_f64();

        let mut reduced_index = vec![usize::MAX; d * n];
        for (element, &r) in reduced_element.iter().enumerate() {
            if r != usize::MAX {
                for p in 0..d {
                    reduced_index[d * element + p] = d * r + p;
                }
            }
        }
        let statistics = FactorStatistics {
            free_dofs: reduced_dofs,
            matrix_nonzeros: values.len(),
            factor_nonzeros: factor.len(),
            factor_bytes: factor.len() * std::mem::size_of::<f64>(),
            assembly_seconds,
            symbolic_seconds,
            numeric_seconds,
        };
        Ok(Self {
            dofs: d * n,
            reduced_index,
            symbolic,
            factor,
            network,
            statistics,
        })
    }

    /// Number of degrees of freedom of the body (clamped ones included).
    pub fn dofs(&self) -> usize {
        self.dofs
    }

    /// Size and timing of the factorisation.
    pub fn statistics(&self) -> &FactorStatistics {
        &self.statistics
    }

    /// Displacements u (6 per element, clamped ones 0) with K u = f on the free DOFs;
    /// the clamped entries of `forces` are ignored (they go to the reactions).
    pub fn solve(&self, forces: &[f64]) -> Result<Vec<f64>> {
        let mut all = self.solve_many(&[forces])?;
        // solve_many returns one vector per right-hand side: exactly one here.
        all.pop()
            .ok_or_else(|| Error::Solver("internal: no solution returned".into()))
    }

    /// [`StaticSolver::solve`] for several load vectors at once (one blocked solve).
    pub fn solve_many(&self, forces: &[&[f64]]) -> Result<Vec<Vec<f64>>> {
        for f in forces {
            check_dof_vector("forces_n", f, self.dofs)?;
        }
        let reduced_dofs = self.statistics.free_dofs;
        let mut rhs = Mat::<f64>::zeros(reduced_dofs, forces.len());
        for (column, f) in forces.iter().enumerate() {
            for (dof, &r) in self.reduced_index.iter().enumerate() {
                if r != usize::MAX {
                    rhs[(r, column)] = f[dof];
                }
            }
        }
        let par = Par::Seq;
        let mut buffer = MemBuffer::try_new(
            self.symbolic
                .solve_in_place_scratch::<f64>(forces.len(), par),
        )
        .map_err(|_| Error::Solver("out of memory for the solve workspace".into()))?;
        LltRef::new(&self.symbolic, &self.factor).solve_in_place_with_conj(
            Conj::No,
            rhs.as_mut(),
            par,
            MemStack::new(&mut buffer),
        );
        let mut out = Vec::with_capacity(forces.len());
        for column in 0..forces.len() {
            let mut u = vec![0.0; self.dofs];
            for (dof, &r) in self.reduced_index.iter().enumerate() {
                if r != usize::MAX {
                    u[dof] = rhs[(r, column)];
                }
            }
            out.push(u);
        }
        Ok(out)
    }

    /// K u over all DOFs (clamped rows give the reactions), from the beams directly.
    pub fn stiffness_times(&self, u: &[f64]) -> Result<Vec<f64>> {
        check_dof_vector("displacement_m", u, self.dofs)?;
        let mut out = vec![0.0; self.dofs];
        self.network.apply(u, &mut out);
        Ok(out)
    }

    /// Relative residual ‖K u − f‖ / ‖f‖ over the free DOFs (0 when both vanish).
    pub fn relative_residual(&self, u: &[f64], forces: &[f64]) -> Result<f64> {
        check_dof_vector("forces_n", forces, self.dofs)?;
        let ku = self.stiffness_times(u)?;
        let (mut r2, mut f2) = (0.0, 0.0);
        for (dof, &r) in self.reduced_index.iter().enumerate() {
            if r != usize::MAX {
                r2 += (ku[dof] - forces[dof]).powi(2);
                f2 += forces[dof] * forces[dof];
            }
        }
        Ok(if f2 > 0.0 {
            (r2 / f2).sqrt()
        } else {
            r2.sqrt()
        })
    }
}
