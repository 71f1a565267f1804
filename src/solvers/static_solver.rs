//! Static equilibrium K u = f of the linear beam network by a sparse Cholesky factorisation
//! (faer; approximate-minimum-degree ordering of the element graph), factored once per body
//! and reused for every load (MODEL.md Section 7, "static"). Clamped elements' DOFs are
//! eliminated (u = 0 there). The factor's values are single precision (the `factor` module)
//! and every solve is refined in double (`refined_solve`), unless the probe of the factor's
//! error (`probe_errors`) says the body needs a double-precision factor. The factorisation
//! and solves run sequentially (`Par::Seq`), so results do not depend on the thread count.
//!
//! A set of *window* elements can be ordered last. Their block of the factor, L_22, is then
//! the Cholesky factor of the Schur complement S = K_22 - K_21 K_11^-1 K_12, and the inverse
//! of K restricted to their DOFs is S^-1 = L_22^-T L_22^-1 (block elimination, e.g. Golub &
//! Van Loan, Matrix Computations, 4th ed., Section 4.2.10). The compliance between any points
//! carried by window elements then costs one dense triangular solve, with no sparse solve
//! (exact to the factor's precision: this block is not refined).

use std::time::Instant;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::perm::PermRef;
use faer::sparse::linalg::amd;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::{FaerError, SymbolicSparseColMatRef};
use faer::{Mat, Side};

use nalgebra::{DMatrix, Vector3};

use super::factor::{Factor, Precision};
use super::{beam_stiffnesses, check_dof_vector, check_no_floating, BeamNetwork};
use crate::body::{Body, DOFS_PER_ELEMENT};
use crate::error::{Error, Result};

/// Relative residual ||f - K u|| / ||f|| at which the refinement of a solve stops [-]: what a
/// double-precision solve of these bodies reaches.
const REFINED_RESIDUAL: f64 = 1e-13;

/// Largest relative residual a refined solve may end with [-].
const ACCEPTED_RESIDUAL: f64 = 1e-10;

/// Largest error of the single-precision factor on the window under the probe load
/// (`FactorStatistics::probe_error`) for it to be kept [-]; above it the stiffness is factored
/// again in double precision. Chosen from the ratio of the columns' error to it
/// (docs/MODEL.md section 7).
pub const MAX_SINGLE_PRECISION_ERROR: f64 = 1.25e-4;

/// Largest error of the single-precision factor over the whole body under the probe load
/// (`FactorStatistics::body_probe_error`) for it to be kept [-]: the rate at which a refined
/// solve converges, so that [`MAX_REFINEMENTS`] corrections reach [`REFINED_RESIDUAL`].
pub const MAX_REFINEMENT_RATE: f64 = 1e-2;

/// Most corrections of a refined solve.
const MAX_REFINEMENTS: usize = 10;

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
    /// Memory of the factor's values [bytes] (4 or 8 per entry; index arrays not counted).
    pub factor_bytes: usize,
    /// Arithmetic of the factor's values: single, or double when the single-precision
    /// factorisation failed or a probe error exceeded its bound ([`MAX_SINGLE_PRECISION_ERROR`]
    /// at the window, [`MAX_REFINEMENT_RATE`] over the body).
    pub precision: Precision,
    /// The relative error of an unrefined solve with the single-precision factor on the window
    /// elements' translations, under the probe load (`StaticSolver::probe_errors`) [-]; `None`
    /// when no single-precision factor was made.
    pub probe_error: Option<f64>,
    /// The same over every free element's translations [-].
    pub body_probe_error: Option<f64>,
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
    factor: Factor,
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
        Self::with_window_and_precision(body, window, Precision::Single)
    }

    /// [`StaticSolver::with_window`] with the factor's values in `precision` (the `factor`
    /// module: single precision is the production path, double its reference).
    pub fn with_window_and_precision(body: &Body, window: &[usize], precision: Precision) -> Result<Self> {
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
        let factor = Factor::numeric(&symbolic, pattern, &values, precision)?;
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
            factor_bytes: factor.bytes(),
            precision: factor.precision(),
            probe_error: None,
            body_probe_error: None,
            ordering,
            assembly_seconds,
            symbolic_seconds,
            numeric_seconds,
        };
        let mut solver = Self {
            dofs: d * n,
            reduced_index,
            symbolic,
            factor,
            network,
            statistics,
            window: window.to_vec(),
            window_factor: DMatrix::zeros(0, 0),
        };
        if solver.factor.precision() == Precision::Single {
            let (at_window, body) = solver.probe_errors(&window_dofs)?;
            solver.statistics.probe_error = Some(at_window);
            solver.statistics.body_probe_error = Some(body);
            if !(at_window <= MAX_SINGLE_PRECISION_ERROR && body <= MAX_REFINEMENT_RATE) {
                let start = Instant::now();
                // The single-precision factor is freed before the double one is made.
                solver.factor = Factor::Double(Vec::new());
                solver.factor = Factor::numeric(&solver.symbolic, pattern, &values, Precision::Double)?;
                solver.statistics.numeric_seconds += start.elapsed().as_secs_f64();
                solver.statistics.precision = Precision::Double;
                solver.statistics.factor_bytes = solver.factor.bytes();
            }
        }
        solver.window_factor = solver.factor.trailing_block(&solver.symbolic, &window_dofs)?;
        Ok(solver)
    }

    /// The relative errors of one unrefined solve with the factor, for the probe load: a unit
    /// force along y on each element of `window` (its DOFs, in reduced numbering; each free
    /// element when it is empty). Each is estimated as ||d|| / ||x_0|| over translations, x_0
    /// the solve and d the correction its residual gives (the refinement's first step).
    /// Returns (the error on the window elements' translations, which is what the unrefined
    /// trailing block gives the window compliance; the error on every free element's
    /// translations, the rate at which a refinement converges). With no window both are the
    /// body's. docs/MODEL.md section 7 gives how they relate to the columns' error.
    fn probe_errors(&self, window: &[usize]) -> Result<(f64, f64)> {
        let d = DOFS_PER_ELEMENT;
        let reduced_dofs = self.statistics.free_dofs;
        let mut load = Mat::<f64>::zeros(reduced_dofs, 1);
        if window.is_empty() {
            for element in 0..reduced_dofs / d {
                load[(d * element + 1, 0)] = 1.0;
            }
        } else {
            for element in window.chunks(d) {
                load[(element[1], 0)] = 1.0;
            }
        }
        let mut x = load.clone();
        self.factor.solve_in_place(&self.symbolic, &mut x)?;
        let mut correction = self.reduced_residual(&load, &x);
        self.factor.solve_in_place(&self.symbolic, &mut correction)?;
        let relative = |dofs: &mut dyn Iterator<Item = usize>| {
            let (mut error, mut norm) = (0.0, 0.0);
            for i in dofs.filter(|i| i % d < 3) {
                error += correction[(i, 0)].powi(2);
                norm += x[(i, 0)].powi(2);
            }
            (error / norm).sqrt()
        };
        let body = relative(&mut (0..reduced_dofs));
        let at_window = if window.is_empty() { body } else { relative(&mut window.iter().copied()) };
        Ok((at_window, body))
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

    /// [`StaticSolver::solve`] for several load vectors at once (one blocked solve; with a
    /// single-precision factor a column's last bits depend on the batch, `refined_solve`).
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
        let rhs = self.refined_solve(rhs)?;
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

    /// K^-1 b on the free DOFs (one column per right-hand side): the factor's solve, then, for
    /// a single-precision factor, corrections x += K_s^-1 (b - K x), the residual in double
    /// precision, until every column's relative residual is at most [`REFINED_RESIDUAL`] or no
    /// longer halves, at most [`MAX_REFINEMENTS`] corrections. An error if the largest ends
    /// above [`ACCEPTED_RESIDUAL`] or is not a number. Every column takes the same corrections,
    /// so a column's last bits depend on the others solved with it.
    fn refined_solve(&self, b: Mat<f64>) -> Result<Mat<f64>> {
        let mut x = b.clone();
        self.factor.solve_in_place(&self.symbolic, &mut x)?;
        if self.factor.precision() == Precision::Double {
            return Ok(x);
        }
        let norm = |m: &Mat<f64>, j: usize| (0..m.nrows()).map(|i| m[(i, j)] * m[(i, j)]).sum::<f64>().sqrt();
        let scale: Vec<f64> = (0..b.ncols()).map(|j| norm(&b, j)).collect();
        let mut previous = vec![f64::INFINITY; b.ncols()];
        for corrections in 0.. {
            let mut residual = self.reduced_residual(&b, &x);
            let relative: Vec<f64> = (0..b.ncols())
                .map(|j| if scale[j] > 0.0 { norm(&residual, j) / scale[j] } else { norm(&residual, j) })
                .collect();
            // A column is settled when refined, or when its residual no longer halves (a NaN
            // settles at once, and is refused below).
            let settled =
                relative.iter().zip(&previous).all(|(&r, &p)| r <= REFINED_RESIDUAL || !(r <= 0.5 * p));
            if settled || corrections == MAX_REFINEMENTS {
                let worst =
                    relative
                        .iter()
                        .fold(0.0, |w: f64, &r| if w.is_nan() || r.is_nan() { f64::NAN } else { w.max(r) });
                if !(worst <= ACCEPTED_RESIDUAL) {
                    return Err(Error::Solver(format!(
                        "the refined solve stopped at a relative residual of {worst:e} after {corrections} \
                         corrections, above {ACCEPTED_RESIDUAL:e}"
                    )));
                }
                break;
            }
            previous = relative;
            self.factor.solve_in_place(&self.symbolic, &mut residual)?;
            x += &residual;
        }
        Ok(x)
    }

    /// b - K x on the free DOFs, column by column (K x from the beams).
    fn reduced_residual(&self, b: &Mat<f64>, x: &Mat<f64>) -> Mat<f64> {
        let mut residual = b.clone();
        let (mut u, mut ku) = (vec![0.0; self.dofs], vec![0.0; self.dofs]);
        for column in 0..b.ncols() {
            for (dof, &r) in self.reduced_index.iter().enumerate() {
                u[dof] = if r != usize::MAX { x[(r, column)] } else { 0.0 };
            }
            self.network.apply(&u, &mut ku);
            for (dof, &r) in self.reduced_index.iter().enumerate() {
                if r != usize::MAX {
                    residual[(r, column)] -= ku[dof];
                }
            }
        }
        residual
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solvers::test_bodies::chain;
    use nalgebra::Vector3;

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
