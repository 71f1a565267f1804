//! Static equilibrium K u = f of the linear beam network by a sparse Cholesky factorisation
//! (faer, approximate-minimum-degree ordering), factored once per body and reused for every
//! load (MODEL.md Section 7, "static"). Clamped elements' DOFs are eliminated (u = 0 there).
//! The factorisation and solves run sequentially (`Par::Seq`), so results do not depend on
//! the thread count.

use std::time::Instant;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::perm::PermRef;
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

/// Fill-reducing orderings tried before the factorisation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ordering {
    /// faer's approximate minimum degree on the scalar matrix.
    MinimumDegree,
    /// Recursive coordinate bisection of the elements with beam separators ordered last.
    NestedDissection,
}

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
    /// Fill-reducing ordering chosen (the one with the smaller factor).
    pub ordering: Ordering,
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
        let symbolic_error = |e| Error::Solver(format!("symbolic factorisation failed: {e:?}"));
        let amd = factorize_symbolic_cholesky(
            pattern,
            Side::Lower,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams::default(),
        )
        .map_err(symbolic_error)?;
        // Geometric nested dissection usually fills less on 3D bodies; keep the smaller factor.
        let (forward, inverse) = nested_dissection(body, &reduced_element, &neighbours);
        let permutation = PermRef::new_checked(&forward, &inverse, reduced_dofs);
        let dissected = factorize_symbolic_cholesky(
            pattern,
            Side::Lower,
            SymmetricOrdering::Custom(permutation),
            CholeskySymbolicParams::default(),
        )
        .map_err(symbolic_error)?;
        let (symbolic, ordering) = if dissected.len_val() < amd.len_val() {
            (dissected, Ordering::NestedDissection)
        } else {
            (amd, Ordering::MinimumDegree)
        };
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
            ordering,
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

/// Nested-dissection ordering of the reduced system from the element positions: split the
/// elements at the median of their longest extent, order the two halves recursively and the
/// separator (the elements of the first half bonded across) last; each element keeps its six
/// DOFs together. Returns (forward, inverse) DOF permutations (forward[new] = old).
fn nested_dissection(
    body: &Body,
    reduced_element: &[usize],
    neighbours: &[Vec<usize>],
) -> (Vec<usize>, Vec<usize>) {
    const LEAF: usize = 32;
    let free = neighbours.len();
    let mut positions = vec![[0.0f64; 3]; free];
    for (element, &r) in reduced_element.iter().enumerate() {
        if r != usize::MAX {
            let p = body.positions[element];
            positions[r] = [p.x, p.y, p.z];
        }
    }
    let mut order = Vec::with_capacity(free);
    let mut stamp = vec![0usize; free];
    let mut counter = 0usize;
    // Explicit stack of tasks: a set to split, or a separator to emit after its halves.
    enum Task {
        Split(Vec<usize>),
        Emit(Vec<usize>),
    }
    let mut tasks = vec![Task::Split((0..free).collect())];
    while let Some(task) = tasks.pop() {
        let mut set = match task {
            Task::Emit(separator) => {
                order.extend(separator);
                continue;
            }
            Task::Split(set) => set,
        };
        if set.len() <= LEAF {
            order.extend(set);
            continue;
        }
        let mut low = [f64::MAX; 3];
        let mut high = [f64::MIN; 3];
        for &e in &set {
            for c in 0..3 {
                low[c] = low[c].min(positions[e][c]);
                high[c] = high[c].max(positions[e][c]);
            }
        }
        let axis = (0..3)
            .max_by(|&i, &j| (high[i] - low[i]).total_cmp(&(high[j] - low[j])))
            .unwrap_or(0);
        set.sort_by(|&i, &j| {
            positions[i][axis]
                .total_cmp(&positions[j][axis])
                .then(i.cmp(&j))
        });
        let mut right = set.split_off(set.len() / 2);
        let mut left = set;
        // Separator: the boundary layer of whichever half has the smaller one.
        counter += 2;
        for &e in &left {
            stamp[e] = counter - 1;
        }
        for &e in &right {
            stamp[e] = counter;
        }
        let touches = |e: &usize, side: usize| neighbours[*e].iter().any(|&n| stamp[n] == side);
        let left_boundary = left.iter().filter(|e| touches(e, counter)).count();
        let right_boundary = right.iter().filter(|e| touches(e, counter - 1)).count();
        let separator: Vec<usize>;
        if left_boundary <= right_boundary {
            let (s, rest): (Vec<usize>, Vec<usize>) =
                left.into_iter().partition(|e| touches(e, counter));
            separator = s;
            left = rest;
        } else {
            let (s, rest): (Vec<usize>, Vec<usize>) =
                right.into_iter().partition(|e| touches(e, counter - 1));
            separator = s;
            right = rest;
        }
        // Popped in reverse: left first, then right, then the separator.
        tasks.push(Task::Emit(separator));
        tasks.push(Task::Split(right));
        tasks.push(Task::Split(left));
    }
    let d = DOFS_PER_ELEMENT;
    let mut forward = Vec::with_capacity(d * free);
    for &e in &order {
        forward.extend(d * e..d * e + d);
    }
    let mut inverse = vec![0usize; d * free];
    for (new, &old) in forward.iter().enumerate() {
        inverse[old] = new;
    }
    (forward, inverse)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::{Beam, BeamMaterial};
    use nalgebra::Vector3;

    /// A clamped-at-one-end chain of 100 elements along z, bonded to neighbours.
    fn chain() -> Body {
        let n = 100;
        Body {
            positions: (0..n)
                .map(|i| Vector3::new(0.0, 0.0, i as f64 * 1e-3))
                .collect(),
            radii: vec![0.5e-3; n],
            masses: vec![1e-6; n],
            inertias: vec![1e-13; n],
            beams: (0..n - 1)
                .map(|i| Beam {
                    a: i as u32,
                    b: i as u32 + 1,
                    length: 1e-3,
                    radius: 0.2e-3,
                })
                .collect(),
            clamped: (0..n).map(|i| i == 0).collect(),
            material: BeamMaterial {
                young_modulus: 1e9,
                poisson_ratio: 0.2,
            },
        }
    }

    #[test]
    fn nested_dissection_orders_every_dof_exactly_once() {
        let body = chain();
        let free = body.len() - 1;
        let reduced: Vec<usize> = (0..body.len()).map(|i| i.wrapping_sub(1)).collect();
        let mut neighbours: Vec<Vec<usize>> = (0..free).map(|j| vec![j]).collect();
        for j in 0..free - 1 {
            neighbours[j].push(j + 1);
            neighbours[j + 1].push(j);
        }
        let (forward, inverse) = nested_dissection(&body, &reduced, &neighbours);
        let mut seen = forward.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..6 * free).collect::<Vec<_>>());
        for (new, &old) in forward.iter().enumerate() {
            assert_eq!(inverse[old], new);
        }
    }

    #[test]
    fn chain_end_deflects_as_a_cantilever_under_a_tip_force() {
        let body = chain();
        let solver = StaticSolver::new(&body).unwrap();
        let mut forces = vec![0.0; body.dofs()];
        let tip = body.len() - 1;
        forces[6 * tip] = 1e-3; // transverse (x) force at the free end
        let u = solver.solve(&forces).unwrap();
        let length = tip as f64 * 1e-3;
        let inertia = std::f64::consts::PI * 0.2e-3f64.powi(4) / 4.0;
        let expected = 1e-3 * length.powi(3) / (3.0 * 1e9 * inertia);
        // Condition number ~ (EA/L) / (3EI/L_tot^3) ~ 3e7, so rounding allows ~1e-8 here.
        assert!(
            (u[6 * tip] / expected - 1.0).abs() < 1e-7,
            "{} vs {expected}",
            u[6 * tip]
        );
        assert!(
            u[..6].iter().all(|&v| v == 0.0),
            "clamped DOFs stay at zero"
        );
    }

    #[test]
    fn wrong_lengths_and_floating_elements_are_errors() {
        let mut body = chain();
        let solver = StaticSolver::new(&body).unwrap();
        assert!(solver.solve(&[1.0; 7]).is_err());
        assert!(solver.stiffness_times(&[0.0; 3]).is_err());
        body.beams.remove(50);
        assert!(matches!(StaticSolver::new(&body), Err(Error::Solver(_))));
        body.masses.pop();
        assert!(StaticSolver::new(&body).is_err());
    }
}
