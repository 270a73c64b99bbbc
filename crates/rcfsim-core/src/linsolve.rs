//! The linear solver behind a trait: a sparse LU (faer, supernodal or
//! simplicial as faer chooses) for real circuits and a dense LU for small
//! ones.
//!
//! Lifecycle: [`LinearSolver::analyze`] once per topology (fill-reducing
//! ordering and symbolic factorisation), [`LinearSolver::factor`] whenever
//! the matrix values changed, [`LinearSolver::solve`] every time a right-hand
//! side is ready. All workspace is allocated in `analyze`; `solve` never
//! allocates, and `factor` allocates only if pivoting grows the factors
//! beyond every earlier factorisation.

use crate::matrix::Pattern;
use dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::lu::partial_pivoting as dense_lu;
use faer::sparse::linalg::lu::{self as sparse_lu, LuSymbolicParams, NumericLu, SymbolicLu};
use faer::sparse::linalg::LuError;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, Mat, MatMut, Par};

/// Why a factorisation failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FactorError {
    /// No usable pivot for this (original) column.
    Singular {
        /// Column of the failing pivot (an unknown index), when known.
        column: Option<usize>,
    },
    /// Out of memory or another failure of the back end.
    Backend,
}

/// A linear solver for `A x = b` with a fixed sparsity pattern.
pub trait LinearSolver: Send {
    /// Symbolic analysis of the pattern (once per topology).
    fn analyze(&mut self, pattern: &Pattern) -> Result<(), FactorError>;
    /// Numeric factorisation of `values` (laid out as `pattern`).
    fn factor(&mut self, pattern: &Pattern, values: &[f64]) -> Result<(), FactorError>;
    /// Overwrite `rhs` with the solution.
    fn solve(&mut self, rhs: &mut [f64]);
    /// Name for statistics.
    fn name(&self) -> &'static str;
}

/// Which solver to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SolverKind {
    /// Dense below [`DENSE_LIMIT`] unknowns, sparse above.
    #[default]
    Auto,
    /// Always the sparse LU.
    Sparse,
    /// Always the dense LU.
    Dense,
}

/// Largest system solved densely by [`SolverKind::Auto`]; chosen from the
/// `linear_solvers` benchmark (see `docs/performance.md`).
pub const DENSE_LIMIT: usize = 4;

/// Make a solver for an `n`-unknown system.
pub fn make_solver(kind: SolverKind, n: usize) -> Box<dyn LinearSolver> {
    match kind {
        SolverKind::Dense => Box::new(DenseLu::default()),
        SolverKind::Sparse => Box::new(SparseLu::default()),
        SolverKind::Auto if n <= DENSE_LIMIT => Box::new(DenseLu::default()),
        SolverKind::Auto => Box::new(SparseLu::default()),
    }
}

/// faer's sparse LU with partial pivoting and a COLAMD column ordering.
#[derive(Default)]
pub struct SparseLu {
    symbolic: Option<SymbolicLu<usize>>,
    numeric: NumericLu<usize, f64>,
    factor_mem: Option<MemBuffer>,
    solve_mem: Option<MemBuffer>,
    factored: bool,
}

impl LinearSolver for SparseLu {
    fn analyze(&mut self, p: &Pattern) -> Result<(), FactorError> {
        let sym = SymbolicSparseColMatRef::new_checked(p.n, p.n, &p.col_ptr, None, &p.row_idx);
        let symbolic =
            sparse_lu::factorize_symbolic_lu(sym, LuSymbolicParams::default()).map_err(|_| FactorError::Backend)?;
        let freq = symbolic.factorize_numeric_lu_scratch::<f64>(Par::Seq, Default::default());
        let sreq = symbolic.solve_in_place_scratch::<f64>(1, Par::Seq);
        self.factor_mem = Some(MemBuffer::try_new(freq).map_err(|_| FactorError::Backend)?);
        self.solve_mem = Some(MemBuffer::try_new(sreq).map_err(|_| FactorError::Backend)?);
        self.symbolic = Some(symbolic);
        self.factored = false;
        Ok(())
    }

    fn factor(&mut self, p: &Pattern, values: &[f64]) -> Result<(), FactorError> {
        let symbolic = self.symbolic.as_ref().expect("analyze before factor");
        let mem = self.factor_mem.as_mut().expect("analyze before factor");
        let sym = SymbolicSparseColMatRef::new_checked(p.n, p.n, &p.col_ptr, None, &p.row_idx);
        let a = SparseColMatRef::new(sym, &values[..p.nnz()]);
        self.factored = false;
        let res = symbolic.factorize_numeric_lu(&mut self.numeric, a, Par::Seq, MemStack::new(mem), Default::default());
        match res {
            Ok(_) => {
                self.factored = true;
                Ok(())
            }
            Err(LuError::SymbolicSingular { index }) => {
                let col = symbolic.col_perm().arrays().0.get(index).copied();
                Err(FactorError::Singular { column: col })
            }
            Err(LuError::Generic(_)) => Err(FactorError::Backend),
        }
    }

    fn solve(&mut self, rhs: &mut [f64]) {
        assert!(self.factored, "solve after a successful factor");
        let symbolic = self.symbolic.as_ref().expect("analyzed");
        let mem = self.solve_mem.as_mut().expect("analyzed");
        let lu = sparse_lu::LuRef::new_unchecked(symbolic, &self.numeric);
        let n = rhs.len();
        let x = MatMut::from_column_major_slice_mut(rhs, n, 1);
        lu.solve_in_place_with_conj(Conj::No, x, Par::Seq, MemStack::new(mem));
    }

    fn name(&self) -> &'static str {
        "sparse-lu"
    }
}

/// Dense LU with partial pivoting (faer), for small systems.
pub struct DenseLu {
    lu: Mat<f64>,
    perm: Vec<usize>,
    perm_inv: Vec<usize>,
    factor_mem: Option<MemBuffer>,
    solve_mem: Option<MemBuffer>,
    factored: bool,
}

impl Default for DenseLu {
    fn default() -> Self {
        DenseLu {
            lu: Mat::zeros(0, 0),
            perm: Vec::new(),
            perm_inv: Vec::new(),
            factor_mem: None,
            solve_mem: None,
            factored: false,
        }
    }
}

impl LinearSolver for DenseLu {
    fn analyze(&mut self, p: &Pattern) -> Result<(), FactorError> {
        let n = p.n;
        self.lu = Mat::zeros(n, n);
        self.perm = vec![0; n];
        self.perm_inv = vec![0; n];
        let freq: StackReq = dense_lu::factor::lu_in_place_scratch::<usize, f64>(n, n, Par::Seq, Default::default());
        let sreq = dense_lu::solve::solve_in_place_scratch::<usize, f64>(n, 1, Par::Seq);
        self.factor_mem = Some(MemBuffer::try_new(freq).map_err(|_| FactorError::Backend)?);
        self.solve_mem = Some(MemBuffer::try_new(sreq).map_err(|_| FactorError::Backend)?);
        Ok(())
    }

    fn factor(&mut self, p: &Pattern, values: &[f64]) -> Result<(), FactorError> {
        let n = p.n;
        self.lu.fill(0.0);
        for j in 0..n {
            let (a, b) = (p.col_ptr[j], p.col_ptr[j + 1]);
            for (&r, &v) in p.row_idx[a..b].iter().zip(&values[a..b]) {
                self.lu[(r, j)] = v;
            }
        }
        // Scale-aware singularity test: a pivot below eps·max|A| is zero.
        let amax = values[..p.nnz()].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mem = self.factor_mem.as_mut().expect("analyze before factor");
        let _ = dense_lu::factor::lu_in_place(
            self.lu.as_mut(),
            &mut self.perm,
            &mut self.perm_inv,
            Par::Seq,
            MemStack::new(mem),
            Default::default(),
        );
        self.factored = false;
        for j in 0..n {
            let d = self.lu[(j, j)];
            if d.is_nan() || d.abs() <= amax * 1e-15 {
                // Column j of U: report the original column of the pivot.
                return Err(FactorError::Singular { column: Some(j) });
            }
        }
        self.factored = true;
        Ok(())
    }

    fn solve(&mut self, rhs: &mut [f64]) {
        assert!(self.factored, "solve after a successful factor");
        let n = rhs.len();
        let mem = self.solve_mem.as_mut().expect("analyzed");
        let perm = faer::perm::PermRef::new_checked(&self.perm, &self.perm_inv, n);
        let x = MatMut::from_column_major_slice_mut(rhs, n, 1);
        dense_lu::solve::solve_in_place_with_conj(
            self.lu.as_ref(),
            self.lu.as_ref(),
            perm,
            Conj::No,
            x,
            Par::Seq,
            MemStack::new(mem),
        );
    }

    fn name(&self) -> &'static str {
        "dense-lu"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::matrix::{PatternBuilder, Unknown};

    fn tridiag(n: usize) -> (Pattern, Vec<f64>) {
        let mut b = PatternBuilder::default();
        let mut slots = vec![];
        for i in 0..n {
            slots.push((b.reserve(Unknown(i as u32), Unknown(i as u32)), 4.0));
            if i + 1 < n {
                slots.push((b.reserve(Unknown(i as u32), Unknown(i as u32 + 1)), -1.0));
                slots.push((b.reserve(Unknown(i as u32 + 1), Unknown(i as u32)), -2.0));
            }
        }
        let p = b.build(n);
        let mut v = vec![0.0; p.nnz() + 1];
        for (s, x) in slots {
            v[p.slot_pos[s.0 as usize]] += x;
        }
        (p, v)
    }

    fn check(mut s: Box<dyn LinearSolver>) {
        let n = 30;
        let (p, v) = tridiag(n);
        s.analyze(&p).unwrap();
        s.factor(&p, &v).unwrap();
        let x_true: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        // b = A x
        let mut b = vec![0.0; n];
        for (j, xj) in x_true.iter().enumerate() {
            for k in p.col_ptr[j]..p.col_ptr[j + 1] {
                b[p.row_idx[k]] += v[k] * xj;
            }
        }
        s.solve(&mut b);
        for i in 0..n {
            assert!(
                (b[i] - x_true[i]).abs() < 1e-12,
                "{}: {} vs {}",
                s.name(),
                b[i],
                x_true[i]
            );
        }
    }

    #[test]
    fn sparse_and_dense_solve_a_nonsymmetric_system() {
        check(Box::new(SparseLu::default()));
        check(Box::new(DenseLu::default()));
    }

    #[test]
    fn dense_reports_singular() {
        let mut b = PatternBuilder::default();
        let s = b.reserve(Unknown(0), Unknown(1));
        let p = b.build(2);
        let mut v = vec![0.0; p.nnz() + 1];
        v[p.slot_pos[s.0 as usize]] = 1.0;
        let mut d = DenseLu::default();
        d.analyze(&p).unwrap();
        assert!(matches!(d.factor(&p, &v), Err(FactorError::Singular { .. })));
    }
}
