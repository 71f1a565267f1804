//! The numeric Cholesky factor of the static solver, in single precision: the stiffness is
//! assembled in double precision and rounded to single for the factorisation, which halves
//! the factor's memory and takes less time (docs/BENCHMARKS.md, "Issue 23"). Solves with it are
//! refined in double precision (mixed-precision iterative refinement: the residual f - K x in
//! double, the correction from the single-precision factor; Higham, Accuracy and Stability of
//! Numerical Algorithms, 2nd ed., SIAM 2002, chapter 12; the loop is
//! `StaticSolver::refined_solve`). The window compliance is read from the factor's trailing
//! block as it is, unrefined: docs/MODEL.md section 7 gives its measured error. A stiffness whose single-precision factorisation fails (a pivot not positive after
//! rounding) is factored in double precision.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::supernodal::SupernodalLltRef;
use faer::sparse::linalg::cholesky::{LltRef, SymbolicCholesky, SymbolicCholeskyRaw};
use faer::sparse::SparseColMatRef;
use faer::{Conj, Mat, MatMut, Par, Side};
use nalgebra::DMatrix;

use crate::error::{Error, Result};

/// The arithmetic of a factor's values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Precision {
    /// IEEE single precision (4 bytes an entry), solves refined in double.
    Single,
    /// IEEE double precision (8 bytes an entry).
    Double,
}

/// The values of L in L L^T = K, in the symbolic structure they were factored in.
#[derive(Debug)]
pub(crate) enum Factor {
    Single(Vec<f32>),
    Double(Vec<f64>),
}

impl Factor {
    /// Factors the matrix `values` (in `pattern`, lower triangle used) under `symbolic`, in
    /// `precision`; a single-precision factorisation that fails is done again in double.
    pub fn numeric(
        symbolic: &SymbolicCholesky<usize>,
        pattern: faer::sparse::SymbolicSparseColMatRef<'_, usize>,
        values: &[f64],
        precision: Precision,
    ) -> Result<Self> {
        if precision == Precision::Double {
            return factor_values(symbolic, SparseColMatRef::new(pattern, values))
                .map(Self::Double)
                .map_err(Failure::into_error);
        }
        let single: Vec<f32> = values.iter().map(|&v| v as f32).collect();
        match factor_values(symbolic, SparseColMatRef::new(pattern, &single)) {
            Ok(factor) => Ok(Self::Single(factor)),
            Err(Failure::NotPositive(_)) => {
                drop(single);
                factor_values(symbolic, SparseColMatRef::new(pattern, values))
                    .map(Self::Double)
                    .map_err(Failure::into_error)
            }
            Err(e) => Err(e.into_error()),
        }
    }

    /// The arithmetic of the values.
    pub fn precision(&self) -> Precision {
        match self {
            Self::Single(_) => Precision::Single,
            Self::Double(_) => Precision::Double,
        }
    }

    /// Number of stored values.
    pub fn len(&self) -> usize {
        match self {
            Self::Single(v) => v.len(),
            Self::Double(v) => v.len(),
        }
    }

    /// Memory of the values [bytes].
    pub fn bytes(&self) -> usize {
        match self {
            Self::Single(v) => std::mem::size_of_val(v.as_slice()),
            Self::Double(v) => std::mem::size_of_val(v.as_slice()),
        }
    }

    /// Overwrites `rhs` (one column per right-hand side) with K^-1 rhs in the factor's
    /// arithmetic: exact to the factor's rounding, not refined.
    pub fn solve_in_place(&self, symbolic: &SymbolicCholesky<usize>, rhs: &mut Mat<f64>) -> Result<()> {
        match self {
            Self::Double(factor) => solve_values(symbolic, factor, rhs.as_mut()),
            Self::Single(factor) => {
                let mut single = Mat::<f32>::from_fn(rhs.nrows(), rhs.ncols(), |i, j| rhs[(i, j)] as f32);
                solve_values(symbolic, factor, single.as_mut())?;
                for j in 0..rhs.ncols() {
                    for i in 0..rhs.nrows() {
                        rhs[(i, j)] = f64::from(single[(i, j)]);
                    }
                }
                Ok(())
            }
        }
    }

    /// L_22, the trailing block of L over the `window` DOFs, which the ordering put last
    /// (checked), in double precision.
    pub fn trailing_block(
        &self,
        symbolic: &SymbolicCholesky<usize>,
        window: &[usize],
    ) -> Result<DMatrix<f64>> {
        match self {
            Self::Single(factor) => trailing_block(symbolic, factor, window),
            Self::Double(factor) => trailing_block(symbolic, factor, window),
        }
    }
}

/// Why a numeric factorisation failed.
enum Failure {
    /// Out of memory (the message says for what).
    Memory(&'static str),
    /// A pivot was not positive (faer's message).
    NotPositive(String),
}

impl Failure {
    fn into_error(self) -> Error {
        match self {
            Self::Memory(what) => Error::Solver(format!("out of memory for the {what}")),
            Self::NotPositive(e) => Error::Solver(format!("singular or indefinite stiffness matrix: {e}")),
        }
    }
}

/// The numeric factorisation of `matrix` in the arithmetic of its values, one thread.
fn factor_values<T: faer::traits::RealField + Copy>(
    symbolic: &SymbolicCholesky<usize>,
    matrix: SparseColMatRef<'_, usize, T>,
) -> std::result::Result<Vec<T>, Failure> {
    let mut factor = Vec::new();
    factor.try_reserve_exact(symbolic.len_val()).map_err(|_| Failure::Memory("Cholesky factor"))?;
    factor.resize(symbolic.len_val(), T::zero_impl());
    let par = Par::Seq;
    let mut buffer = MemBuffer::try_new(symbolic.factorize_numeric_llt_scratch::<T>(par, Default::default()))
        .map_err(|_| Failure::Memory("factorisation workspace"))?;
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
        .map_err(|e| Failure::NotPositive(format!("{e:?}")))?;
    Ok(factor)
}

/// `rhs` overwritten with K^-1 rhs from the factor `factor`, one thread.
fn solve_values<T: faer::traits::RealField + Copy>(
    symbolic: &SymbolicCholesky<usize>,
    factor: &[T],
    rhs: MatMut<'_, T>,
) -> Result<()> {
    let par = Par::Seq;
    let mut buffer = MemBuffer::try_new(symbolic.solve_in_place_scratch::<T>(rhs.ncols(), par))
        .map_err(|_| Error::Solver("out of memory for the solve workspace".into()))?;
    LltRef::new(symbolic, factor).solve_in_place_with_conj(Conj::No, rhs, par, MemStack::new(&mut buffer));
    Ok(())
}

/// L_22 of the values `factor` (see [`Factor::trailing_block`]).
fn trailing_block<T: faer::traits::RealField + Copy + Into<f64>>(
    symbolic: &SymbolicCholesky<usize>,
    factor: &[T],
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
                            block[(r - first, c - first)] = values[(k, c - start)].into();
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
                        block[(row_idx[p] - first, c - first)] = factor[p].into();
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
    use crate::body::{Beam, BeamMaterial, Body};
    use crate::solvers::static_solver::{MAX_REFINEMENT_RATE, MAX_SINGLE_PRECISION_ERROR};
    use crate::solvers::test_bodies::chain;
    use crate::solvers::StaticSolver;
    use nalgebra::Vector3;

    /// A cubic lattice of side x side x side elements 1 mm apart, bonded to their six
    /// neighbours, clamped on its bottom face (z = 0): a frame of beams held on one face, as
    /// the wheel's slice is.
    fn lattice(side: usize) -> Body {
        let index = |x: usize, y: usize, z: usize| (x + side * (y + side * z)) as u32;
        let mut positions = Vec::new();
        let mut beams = Vec::new();
        for z in 0..side {
            for y in 0..side {
                for x in 0..side {
                    positions.push(Vector3::new(x as f64, y as f64, z as f64) * 1e-3);
                    for (dx, dy, dz) in [(1, 0, 0), (0, 1, 0), (0, 0, 1)] {
                        if x + dx < side && y + dy < side && z + dz < side {
                            let (a, b) = (index(x, y, z), index(x + dx, y + dy, z + dz));
                            beams.push(Beam { a, b, length: 1e-3, radius: 0.3e-3 });
                        }
                    }
                }
            }
        }
        let n = positions.len();
        Body {
            clamped: positions.iter().map(|p| p.z == 0.0).collect(),
            positions,
            radii: vec![0.5e-3; n],
            masses: vec![1e-6; n],
            inertias: vec![1e-13; n],
            beams,
            material: BeamMaterial { young_modulus: 1e11, poisson_ratio: 0.2 },
        }
    }

    fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
        let d: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
        let n: f64 = a.iter().map(|x| x * x).sum();
        (d / n).sqrt()
    }

    #[test]
    fn a_well_conditioned_body_factors_in_single_precision_and_its_solves_are_refined_to_double() {
        let body = lattice(7);
        let top: Vec<usize> = (0..body.len()).filter(|&i| body.positions[i].z == 6e-3).collect();
        let single = StaticSolver::with_window(&body, &top).unwrap();
        let double = StaticSolver::with_window_and_precision(&body, &top, Precision::Double).unwrap();
        let (of_single, of_double) = (single.statistics(), double.statistics());
        assert_eq!((of_single.precision, of_double.precision), (Precision::Single, Precision::Double));
        let probe = of_single.probe_error.unwrap();
        assert!(probe > 0.0 && probe <= MAX_SINGLE_PRECISION_ERROR, "{probe:e}");
        assert!(of_single.body_probe_error.unwrap() <= MAX_REFINEMENT_RATE);
        assert_eq!((of_double.probe_error, of_double.body_probe_error), (None, None));
        assert_eq!(2 * of_single.factor_bytes, of_double.factor_bytes);
        // A load of zero is solved to zero.
        assert!(single.solve(&vec![0.0; body.dofs()]).unwrap().iter().all(|&u| u == 0.0));
        // A load on the top face and a body load along x: refined, the solves agree with the
        // double-precision factor's to its own rounding.
        let mut forces = vec![0.0; body.dofs()];
        for (k, &e) in top.iter().enumerate() {
            forces[6 * e + 2] = -1.0 - 0.1 * k as f64;
        }
        let mut sideways = vec![0.0; body.dofs()];
        for e in 0..body.len() {
            sideways[6 * e] = 0.5;
        }
        for f in [&forces, &sideways] {
            let (u, v) = (single.solve(f).unwrap(), double.solve(f).unwrap());
            assert!(relative_difference(&v, &u) < 1e-12, "{:e}", relative_difference(&v, &u));
        }
        // The window compliance comes unrefined from the single-precision factor: within the
        // order of its probe error, and not the double's bits.
        let points: Vec<(usize, Vector3<f64>)> =
            top.iter().map(|&e| (e, Vector3::new(0.0, 0.0, 0.5e-3))).collect();
        let (a, b) = (single.window_compliance(&points).unwrap(), double.window_compliance(&points).unwrap());
        let change = (&a - &b).norm() / b.norm();
        assert!(change > 0.0 && change < 100.0 * probe, "{change:e} against a probe error of {probe:e}");
    }

    #[test]
    fn a_body_beyond_single_precision_is_factored_again_in_double() {
        let body = chain();
        let solver = StaticSolver::with_window(&body, &[99]).unwrap();
        let statistics = solver.statistics();
        assert_eq!(statistics.precision, Precision::Double);
        assert!(statistics.probe_error.unwrap() > MAX_SINGLE_PRECISION_ERROR);
        let double = StaticSolver::with_window_and_precision(&body, &[99], Precision::Double).unwrap();
        assert_eq!(statistics.factor_bytes, double.statistics().factor_bytes);
        let mut forces = vec![0.0; body.dofs()];
        forces[6 * 99] = 1e-3;
        assert_eq!(solver.solve(&forces).unwrap(), double.solve(&forces).unwrap());
        let point = [(99, Vector3::new(0.0, 0.1e-3, 0.0))];
        assert_eq!(solver.window_compliance(&point).unwrap(), double.window_compliance(&point).unwrap());
    }
}
