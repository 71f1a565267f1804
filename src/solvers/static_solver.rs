//! Static equilibrium K u = f of the linear beam network by a sparse Cholesky factorisation
//! (faer; approximate-minimum-degree ordering of the element graph), factored once per body
//! and reused for every load (MODEL.md Section 7, "static"). Clamped elements' DOFs are
//! eliminated (u = 0 there). The factorisation and solves run sequentially (`Par::Seq`), so
//! results do not depend on the thread count.
//!
//! A set of *window* elements can be ordered last. Their block of the factor, L_22, is then
//! the Cholesky factor of the Schur complement S = K_22 - K_21 K_11^-1 K_12, and the inverse
//! of K restricted to their DOFs is S^-1 = L_22^-T L_22^-1 (block elimination, e.g. Golub &
//! Van Loan, Matrix Computations, 4th ed., Section 4.2.10). The compliance between any points
//! carried by window elements then costs one dense triangular solve, with no sparse solve.

use std::time::Instant;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::perm::PermRef;
use faer::sparse::linalg::amd;
use faer::sparse::linalg::cholesky::supernodal::SupernodalLltRef;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky, SymbolicCholeskyRaw,
    SymmetricOrdering,
};
use faer::sparse::{FaerError, SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, Mat, Par, Side};

use nalgebra::{DMatrix, Vector3};

use super::{beam_stiffnesses, check_dof_vector, check_no_floating, BeamNetwork};
use crate::body::{Body, DOFS_PER_ELEMENT};
use crate::error::{Error, Result};

/// Fill-reducing ordering of the factorisation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Ordering {
    /// faer's approximate minimum degree on the element graph (6 x 6 blocks), each element's
    /// DOFs kept together, the elements numbered in body order.
    MinimumDegree,
    /// The same with the elements numbered in reverse order (AMD breaks ties by the
    /// numbering).
    MinimumDegreeReversed,
}

/// Size and cost of the factorisation, for reporting.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FactorStatistics {
    /// Degrees of freedom left after eliminating the clamped elements.
    pub free_dofs: usize,
    /// Stored entries of the reduced K (both triangles).
    pub matrix_nonzeros: usize,
    /// Stored entries of the Cholesky factor L (supernodal blocks included).
    pub factor_nonzeros: usize,
    /// Memory of the factor's values [bytes] (8 per entry; index arrays not counted).
    pub factor_bytes: usize,
    /// Fill-reducing ordering used (of those tried, the one of fewer operations).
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
    /// The window elements (body numbering), whose DOFs are ordered last, in that order.
    window: Vec<usize>,
    /// L_22: the trailing block of the factor over the window DOFs (lower triangular).
    window_factor: DMatrix<f64>,
}

impl StaticSolver {
    /// Assembles K from all beams, eliminates the clamped elements and factors K = L L^T.
    /// Errors when the body is inconsistent, a beam is degenerate, or K is singular (an
    /// element not tied to a clamp: use `Body::remove_floating` first).
    pub fn new(body: &Body) -> Result<Self> {
        Self::with_window(body, &[])
    }

    /// [`StaticSolver::new`] with the DOFs of the elements `window` (body numbering, free,
    /// each once) ordered last, so that [`StaticSolver::window_compliance`] can be used.
    pub fn with_window(body: &Body, window: &[usize]) -> Result<Self> {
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
            return Err(Error::Solver("every element is clamped: nothing to solve".into()));
        }
        // Block sparsity: each free element couples with itself and its free neighbours.
        let mut neighbours: Vec<Vec<usize>> = (0..free).map(|j| vec![j]).collect();
        for beam in &body.beams {
            let (ra, rb) = (reduced_element[beam.a as usize], reduced_element[beam.b as usize]);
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
        for stiffness in beam_stiffnesses(body) {
            let (ends, k) = stiffness?;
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
        let pattern =
            SymbolicSparseColMatRef::new_checked(reduced_dofs, reduced_dofs, &col_ptr, None, &row_idx);
        let symbolic_error = |e| Error::Solver(format!("symbolic factorisation failed: {e:?}"));
        let window_elements = window_elements(window, &reduced_element)?;
        let window_dofs: Vec<usize> = window_elements.iter().flat_map(|&r| d * r..d * r + d).collect();
        // Every bonded pair of elements couples all 6 x 6 of their DOFs, so the scalar graph is
        // the element graph with each node repeated six times: an ordering of the elements, each
        // element's DOFs kept together, orders K from a graph of 36 times fewer edges.
        // AMD breaks ties by the numbering, and on these bodies the elements numbered in body
        // order or in reverse give factors whose cost differs by up to a quarter either way:
        // both are computed and the one of fewer operations kept (counted on the element graph).
        let body_order: Vec<usize> = (0..free).collect();
        let reversed: Vec<usize> = (0..free).rev().collect();
        let mut chosen: Option<(f64, Vec<usize>, Ordering)> = None;
        for (numbering, ordering) in
            [(body_order, Ordering::MinimumDegree), (reversed, Ordering::MinimumDegreeReversed)]
        {
            let order = minimum_degree(&neighbours, &numbering, &window_elements).map_err(symbolic_error)?;
            let work = factor_work(&neighbours, &order);
            if chosen.as_ref().is_none_or(|(least, ..)| work < *least) {
                chosen = Some((work, order, ordering));
            }
        }
        // Two candidates were tried just above, so `chosen` is set.
        let (_, element_order, ordering) =
            chosen.ok_or_else(|| Error::Solver("internal: no ordering".into()))?;
        let (forward, inverse) = dof_permutation(&element_order, d);
        let permutation = PermRef::new_checked(&forward, &inverse, reduced_dofs);
        let symbolic = factorize_symbolic_cholesky(
            pattern,
            Side::Lower,
            SymmetricOrdering::Custom(permutation),
            CholeskySymbolicParams::default(),
        )
        .map_err(symbolic_error)?;
        // AMD only: a geometric nested dissection of the elements (bisection at the median of
        // the longest extent, the bonded boundary layer as separator) never gives the smaller
        // factor (12-44% more entries on 384 wheels of both designations; docs/BENCHMARKS.md).
        let symbolic_seconds = start.elapsed().as_secs_f64();

        let start = Instant::now();
        let matrix = SparseColMatRef::new(pattern, &values);
        let mut factor = Vec::new();
        factor
            .try_reserve_exact(symbolic.len_val())
            .map_err(|_| Error::Solver("out of memory for the Cholesky factor".into()))?;
        factor.resize(symbolic.len_val(), 0.0);
        let par = Par::Seq;
        let mut buffer =
            MemBuffer::try_new(symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()))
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
            .map_err(|e| Error::Solver(format!("singular or indefinite stiffness matrix: {e:?}")))?;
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
        let window_factor = trailing_block(&symbolic, &factor, &window_dofs)?;
        Ok(Self {
            dofs: d * n,
            reduced_index,
            symbolic,
            factor,
            network,
            statistics,
            window: window.to_vec(),
            window_factor,
        })
    }

    /// The compliance between points carried by window elements: for points p_i = (element,
    /// offset from its centre), the 3k x 3k matrix C with u_i = sum_j C_ij f_j, the
    /// displacement of point i (translation plus rotation x offset) under forces f_j at the
    /// points j (each a force at its point, so a force and a moment on its element). C =
    /// B K^-1 B^T = G^T G with G = L_22^-1 B^T, B the 3k x m map of the window DOFs to the
    /// points.
    pub fn window_compliance(&self, points: &[(usize, Vector3<f64>)]) -> Result<DMatrix<f64>> {
        let d = DOFS_PER_ELEMENT;
        let m = self.window_factor.nrows();
        let mut b_t = DMatrix::<f64>::zeros(m, 3 * points.len());
        for (j, (element, offset)) in points.iter().enumerate() {
            let slot = self.window.iter().position(|w| w == element).ok_or_else(|| {
                Error::out_of_range(
                    "window_point_element",
                    *element as f64,
                    "an element of the window the solver was factored with",
                )
            })?;
            // Displacement of the point: t + r x offset = t - offset x r.
            for c in 0..3 {
                b_t[(d * slot + c, 3 * j + c)] = 1.0;
            }
            let skew = offset.cross_matrix();
            for r in 0..3 {
                for c in 0..3 {
                    b_t[(d * slot + 3 + c, 3 * j + r)] = -skew[(r, c)];
                }
            }
        }
        let g = self
            .window_factor
            .solve_lower_triangular(&b_t)
            .ok_or_else(|| Error::Solver("singular window block of the factor".into()))?;
        Ok(g.transpose() * g)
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
        all.pop().ok_or_else(|| Error::Solver("internal: no solution returned".into()))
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
        let mut buffer = MemBuffer::try_new(self.symbolic.solve_in_place_scratch::<f64>(forces.len(), par))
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
    pub(crate) fn stiffness_times(&self, u: &[f64]) -> Result<Vec<f64>> {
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
        Ok(if f2 > 0.0 { (r2 / f2).sqrt() } else { r2.sqrt() })
    }
}

/// The reduced numbers of the window elements, in their order; errors on an element out of
/// range, clamped, or given twice.
fn window_elements(window: &[usize], reduced_element: &[usize]) -> Result<Vec<usize>> {
    let mut reduced = Vec::with_capacity(window.len());
    let mut seen = std::collections::HashSet::new();
    for &element in window {
        let r = *reduced_element.get(element).ok_or_else(|| {
            Error::out_of_range(
                "window_element",
                element as f64,
                format!("0 <= value < {}", reduced_element.len()),
            )
        })?;
        if r == usize::MAX || !seen.insert(element) {
            return Err(Error::out_of_range("window_element", element as f64, "a free element, given once"));
        }
        reduced.push(r);
    }
    Ok(reduced)
}

/// faer's approximate minimum degree ordering of the element graph (`neighbours[e]`: the
/// elements bonded to element e and e itself, sorted) with the elements numbered by
/// `numbering` (numbering[label] = element), then the elements `last` moved to the end in
/// their order, the others keeping their relative order. Returns the element order
/// (order[new] = old).
fn minimum_degree(
    neighbours: &[Vec<usize>],
    numbering: &[usize],
    last: &[usize],
) -> std::result::Result<Vec<usize>, FaerError> {
    let n = neighbours.len();
    let mut label = vec![0usize; n];
    for (l, &e) in numbering.iter().enumerate() {
        label[e] = l;
    }
    let mut col_ptr = Vec::with_capacity(n + 1);
    col_ptr.push(0usize);
    let mut row_idx = Vec::new();
    for &e in numbering {
        let start = row_idx.len();
        row_idx.extend(neighbours[e].iter().map(|&j| label[j]));
        row_idx[start..].sort_unstable();
        col_ptr.push(row_idx.len());
    }
    let graph = SymbolicSparseColMatRef::new_checked(n, n, &col_ptr, None, &row_idx);
    let mut forward = vec![0usize; n];
    let mut inverse = vec![0usize; n];
    let mut buffer = MemBuffer::try_new(amd::order_scratch::<usize>(n, row_idx.len()))
        .map_err(|_| FaerError::OutOfMemory)?;
    amd::order(&mut forward, &mut inverse, graph, amd::Control::default(), MemStack::new(&mut buffer))?;
    let mut is_last = vec![false; n];
    for &e in last {
        is_last[e] = true;
    }
    let mut order: Vec<usize> = forward.into_iter().map(|l| numbering[l]).filter(|&e| !is_last[e]).collect();
    order.extend_from_slice(last);
    Ok(order)
}

/// Operations of the Cholesky factorisation of K under the element order `order`
/// (order[new] = old), up to a constant factor: the sum over the columns of L of their
/// squared number of entries (supernode amalgamation not counted). From the elimination tree
/// of the element graph and the row subtrees, which give each element column's number of
/// blocks c (Davis, Direct Methods for Sparse Linear Systems, SIAM 2006, chapter 4); its six
/// DOF columns have 6 (c - 1) + 6 - q entries, q = 0..5. Linear in the entries of the
/// element factor (a few ms for a wheel).
fn factor_work(neighbours: &[Vec<usize>], order: &[usize]) -> f64 {
    const NONE: usize = usize::MAX;
    let n = order.len();
    let mut position = vec![0usize; n];
    for (new, &old) in order.iter().enumerate() {
        position[old] = new;
    }
    // Elimination tree (Liu's algorithm, with path compression through `ancestor`).
    let mut parent = vec![NONE; n];
    let mut ancestor = vec![NONE; n];
    for k in 0..n {
        for &j in &neighbours[order[k]] {
            let mut i = position[j];
            if i >= k {
                continue;
            }
            while ancestor[i] != NONE && ancestor[i] != k {
                let next = ancestor[i];
                ancestor[i] = k;
                i = next;
            }
            if ancestor[i] == NONE {
                ancestor[i] = k;
                parent[i] = k;
            }
        }
    }
    // Row k of L is the union of the tree paths from its entries of K up to k: each node on
    // them gains one block in its column.
    let mut blocks = vec![1usize; n];
    let mut visited = vec![NONE; n];
    for k in 0..n {
        visited[k] = k;
        for &j in &neighbours[order[k]] {
            let mut i = position[j];
            while i < k && visited[i] != k {
                blocks[i] += 1;
                visited[i] = k;
                i = parent[i];
            }
        }
    }
    let d = DOFS_PER_ELEMENT;
    blocks
        .iter()
        .flat_map(|&c| (0..d).map(move |q| (d * (c - 1) + d - q) as f64))
        .map(|entries| entries * entries)
        .sum()
}

/// The DOF permutation of an element order (order[new] = old), each element's `d` DOFs
/// together and in their order. Returns (forward, inverse).
fn dof_permutation(order: &[usize], d: usize) -> (Vec<usize>, Vec<usize>) {
    let forward: Vec<usize> = order.iter().flat_map(|&e| d * e..d * e + d).collect();
    let mut inverse = vec![0usize; forward.len()];
    for (new, &old) in forward.iter().enumerate() {
        inverse[old] = new;
    }
    (forward, inverse)
}

/// L_22, the trailing block of the factor L over the `window` DOFs, which the ordering put
/// last (checked).
fn trailing_block(
    symbolic: &SymbolicCholesky<usize>,
    factor: &[f64],
    window: &[usize],
) -> Result<DMatrix<f64>> {
    let m = window.len();
    let mut block = DMatrix::<f64>::zeros(m, m);
    if m == 0 {
        return Ok(block);
    }
    let n = symbolic.nrows();
    let first = n - m;
    let ordered_last = match symbolic.perm() {
        Some(p) => window.iter().enumerate().all(|(k, &dof)| p.arrays().1[dof] == first + k),
        None => window.iter().enumerate().all(|(k, &dof)| dof == first + k),
    };
    if !ordered_last {
        return Err(Error::Solver("internal: the window DOFs are not ordered last".into()));
    }
    match symbolic.raw() {
        SymbolicCholeskyRaw::Supernodal(supernodal) => {
            let llt = SupernodalLltRef::new(supernodal, factor);
            let (begin, end_of) = (supernodal.supernode_begin(), supernodal.supernode_end());
            for s in 0..supernodal.n_supernodes() {
                let (start, end) = (begin[s], end_of[s]);
                if end <= first {
                    continue;
                }
                let node = llt.supernode(s);
                let values = node.val();
                let rows: Vec<usize> = (start..end).chain(node.pattern().iter().copied()).collect();
                for c in start.max(first)..end {
                    for (k, &r) in rows.iter().enumerate() {
                        if r >= c {
                            block[(r - first, c - first)] = values[(k, c - start)];
                        }
                    }
                }
            }
        }
        SymbolicCholeskyRaw::Simplicial(simplicial) => {
            let (col_ptr, row_idx) = (simplicial.col_ptr(), simplicial.row_idx());
            for c in first..n {
                for p in col_ptr[c]..col_ptr[c + 1] {
                    if row_idx[p] >= c {
                        block[(row_idx[p] - first, c - first)] = factor[p];
                    }
                }
            }
        }
    }
    Ok(block)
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

    /// factor_work against a symbolic elimination on a dense boolean matrix of a 4 x 4 x 4
    /// grid of elements bonded to their 6 neighbours, in a scrambled order.
    #[test]
    fn factor_work_equals_the_squared_column_counts_of_a_dense_elimination() {
        let side = 4;
        let n = side * side * side;
        let index = |x: usize, y: usize, z: usize| x + side * (y + side * z);
        let mut neighbours: Vec<Vec<usize>> = (0..n).map(|e| vec![e]).collect();
        for z in 0..side {
            for y in 0..side {
                for x in 0..side {
                    let e = index(x, y, z);
                    for (dx, dy, dz) in [(1, 0, 0), (0, 1, 0), (0, 0, 1)] {
                        if x + dx < side && y + dy < side && z + dz < side {
                            let f = index(x + dx, y + dy, z + dz);
                            neighbours[e].push(f);
                            neighbours[f].push(e);
                        }
                    }
                }
            }
        }
        for list in &mut neighbours {
            list.sort_unstable();
        }
        let order: Vec<usize> = (0..n).map(|k| (k * 37) % n).collect();
        // Eliminate the element graph in that order: each pivot joins its later neighbours.
        let mut coupled = vec![vec![false; n]; n];
        for (e, list) in neighbours.iter().enumerate() {
            for &f in list {
                coupled[e][f] = true;
            }
        }
        let mut expected = 0.0;
        for (k, &pivot) in order.iter().enumerate() {
            let later: Vec<usize> = order[k + 1..].iter().copied().filter(|&f| coupled[pivot][f]).collect();
            for &a in &later {
                for &b in &later {
                    coupled[a][b] = true;
                }
            }
            let blocks = 1 + later.len();
            for q in 0..6 {
                expected += ((6 * (blocks - 1) + 6 - q) as f64).powi(2);
            }
        }
        assert_eq!(factor_work(&neighbours, &order), expected);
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
        assert!((u[6 * tip] / expected - 1.0).abs() < 1e-7, "{} vs {expected}", u[6 * tip]);
        assert!(u[..6].iter().all(|&v| v == 0.0), "clamped DOFs stay at zero");
    }

    /// The window compliance against full solves, on the chain (a simplicial factor).
    #[test]
    fn window_compliance_equals_the_responses_of_full_solves() {
        use crate::body::{add_offset_force, offset_displacement};
        let body = chain();
        let window = [99, 40, 70];
        let solver = StaticSolver::with_window(&body, &window).unwrap();
        let points = [
            (99, Vector3::new(0.0, 0.3e-3, 0.1e-3)),
            (40, Vector3::new(0.2e-3, 0.0, 0.0)),
            (70, Vector3::zeros()),
            (99, Vector3::new(-0.1e-3, 0.0, 0.0)),
        ];
        let c = solver.window_compliance(&points).unwrap();
        let scale = c.abs().max();
        for (j, (element, offset)) in points.iter().enumerate() {
            for direction in 0..3 {
                let mut force = Vector3::zeros();
                force[direction] = 1.0;
                let mut load = vec![0.0; body.dofs()];
                add_offset_force(&mut load, *element, offset, &force);
                let u = solver.solve(&load).unwrap();
                for (i, (e, o)) in points.iter().enumerate() {
                    let expected = offset_displacement(&u, *e, o);
                    for k in 0..3 {
                        let got = c[(3 * i + k, 3 * j + direction)];
                        assert!(
                            (got - expected[k]).abs() <= 1e-9 * scale,
                            "C[{i},{k};{j},{direction}] {got} vs {}",
                            expected[k]
                        );
                    }
                }
            }
        }
        assert!(solver.window_compliance(&[(41, Vector3::zeros())]).is_err(), "not a window element");
    }

    #[test]
    fn a_window_of_clamped_repeated_or_missing_elements_is_an_error() {
        let body = chain();
        assert!(StaticSolver::with_window(&body, &[0]).is_err(), "clamped");
        assert!(StaticSolver::with_window(&body, &[5, 5]).is_err(), "twice");
        assert!(StaticSolver::with_window(&body, &[100]).is_err(), "out of range");
    }

    #[test]
    fn wrong_lengths_and_floating_elements_are_errors() {
        let mut body = chain();
        let solver = StaticSolver::new(&body).unwrap();
        assert!(solver.solve(&[1.0; 7]).is_err());
        assert!(solver.stiffness_times(&[0.0; 3]).is_err());
        body.beams.remove(50);
        assert!(matches!(StaticSolver::new(&body), Err(Error::Usage(_))));
        body.masses.pop();
        assert!(StaticSolver::new(&body).is_err());
    }
}
