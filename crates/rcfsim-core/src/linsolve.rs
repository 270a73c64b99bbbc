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
use faer::sparse::linalg::lu::{self as sparse_lu, simplicial, LuSymbolicParams, NumericLu, SymbolicLu};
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

/// Fill ratio `nnz(L+U)/nnz(A)` up to which the simplicial factors are kept
/// (with rcfsim's own triangular solves); above it faer's supernodal path
/// serves (dense blocks pay off when the factors fill in).
pub const SIMPLICIAL_FILL_LIMIT: f64 = 6.0;

enum Numeric {
    /// Not yet decided (before the first factorisation).
    Undecided,
    /// faer's simplicial factors, solved by [`simplicial_solve`].
    Simplicial {
        lu: simplicial::SimplicialLu<usize, f64>,
        row_fwd: Vec<usize>,
        row_inv: Vec<usize>,
        /// Reciprocals of U's diagonal: the back substitution is a serial
        /// chain, and a multiplication has a fraction of a division's latency.
        inv_diag: Vec<f64>,
    },
    /// faer's own numeric LU (supernodal or simplicial as it chooses).
    Faer(NumericLu<usize, f64>),
}

/// faer's sparse LU with partial pivoting and a COLAMD column ordering.
///
/// The first factorisation is simplicial; when its fill stays below
/// [`SIMPLICIAL_FILL_LIMIT`] (ladders, meshes of moderate size) the factors
/// are kept and solved by a plain forward and backward substitution over
/// faer's CSC factors, which for such factors is several times faster than
/// the generic path. Otherwise faer's own numeric LU (supernodal where it
/// pays) is used from then on.
pub struct SparseLu {
    symbolic: Option<SymbolicLu<usize>>,
    /// A nested-dissection column order (forward, inverse), and whether it
    /// is the one in use instead of COLAMD's.
    nd: (Vec<usize>, Vec<usize>),
    use_nd: bool,
    numeric: Numeric,
    factor_mem: Option<MemBuffer>,
    simplicial_mem: Option<MemBuffer>,
    solve_mem: Option<MemBuffer>,
    work: Vec<f64>,
    factored: bool,
}

impl Default for SparseLu {
    fn default() -> Self {
        SparseLu {
            symbolic: None,
            nd: (Vec::new(), Vec::new()),
            use_nd: false,
            numeric: Numeric::Undecided,
            factor_mem: None,
            simplicial_mem: None,
            solve_mem: None,
            work: Vec::new(),
            factored: false,
        }
    }
}

impl SparseLu {
    /// True when the nested-dissection order is in use.
    pub fn uses_nested_dissection(&self) -> bool {
        self.use_nd
    }
    /// True when the simplicial path with rcfsim's substitution is in use.
    pub fn is_simplicial(&self) -> bool {
        matches!(self.numeric, Numeric::Simplicial { .. })
    }
}

fn singular(col_fwd: &[usize], e: LuError) -> FactorError {
    match e {
        LuError::SymbolicSingular { index } => FactorError::Singular {
            column: col_fwd.get(index).copied(),
        },
        LuError::Generic(_) => FactorError::Backend,
    }
}

/// The factors' layout rcfsim's substitution relies on: the unit diagonal
/// first in every column of L, the pivot last in every column of U.
/// When it holds, fill `inv_diag` with the reciprocals of U's pivots.
fn diagonals_in_place(lu: &simplicial::SimplicialLu<usize, f64>, inv_diag: &mut [f64]) -> bool {
    let (l, u) = (lu.l_factor_unsorted(), lu.u_factor_unsorted());
    let (lp, li) = (l.col_ptr(), l.row_idx());
    let (up, ui, uv) = (u.col_ptr(), u.row_idx(), u.val());
    let ok =
        (0..lu.ncols()).all(|j| lp[j] < lp[j + 1] && li[lp[j]] == j && up[j] < up[j + 1] && ui[up[j + 1] - 1] == j);
    if ok {
        for (j, d) in inv_diag.iter_mut().enumerate() {
            *d = 1.0 / uv[up[j + 1] - 1];
        }
    }
    ok
}

/// Estimated cost of one solve with these factors, in units of one
/// multiply-add: the entries, or the longest chain of dependent columns
/// times the latency of one link (about 8), whichever bounds it.
fn solve_cost(lu: &simplicial::SimplicialLu<usize, f64>) -> f64 {
    let l = lu.l_factor_unsorted();
    let (lp, li) = (l.col_ptr(), l.row_idx());
    let n = lu.ncols();
    let mut depth = vec![0u32; n];
    let mut longest = 0u32;
    for j in 0..n {
        let d = depth[j] + 1;
        longest = longest.max(d);
        for &i in &li[lp[j] + 1..lp[j + 1]] {
            depth[i] = depth[i].max(d);
        }
    }
    let nnz = (l.compute_nnz() + lu.u_factor_unsorted().compute_nnz()) as f64;
    nnz.max(2.0 * 8.0 * longest as f64)
}

/// Solve with simplicial factors: `P·A·Q = L·U`, `x = Q·U⁻¹·L⁻¹·P·b`.
fn simplicial_solve(
    lu: &simplicial::SimplicialLu<usize, f64>,
    inv_diag: &[f64],
    row_fwd: &[usize],
    col_inv: &[usize],
    w: &mut [f64],
    b: &mut [f64],
) {
    let n = b.len();
    for i in 0..n {
        w[i] = b[row_fwd[i]];
    }
    let l = lu.l_factor_unsorted();
    let (lp, li, lv) = (l.col_ptr(), l.row_idx(), l.val());
    for j in 0..n {
        let xj = w[j];
        if xj != 0.0 {
            for p in lp[j] + 1..lp[j + 1] {
                w[li[p]] -= lv[p] * xj;
            }
        }
    }
    let u = lu.u_factor_unsorted();
    let (up, ui, uv) = (u.col_ptr(), u.row_idx(), u.val());
    for j in (0..n).rev() {
        let last = up[j + 1] - 1;
        let xj = w[j] * inv_diag[j];
        w[j] = xj;
        if xj != 0.0 {
            for p in up[j]..last {
                w[ui[p]] -= uv[p] * xj;
            }
        }
    }
    for i in 0..n {
        b[i] = w[col_inv[i]];
    }
}

impl LinearSolver for SparseLu {
    fn analyze(&mut self, p: &Pattern) -> Result<(), FactorError> {
        let sym = SymbolicSparseColMatRef::new_checked(p.n, p.n, &p.col_ptr, None, &p.row_idx);
        let symbolic =
            sparse_lu::factorize_symbolic_lu(sym, LuSymbolicParams::default()).map_err(|_| FactorError::Backend)?;
        let freq = symbolic.factorize_numeric_lu_scratch::<f64>(Par::Seq, Default::default());
        let sreq = symbolic.solve_in_place_scratch::<f64>(1, Par::Seq);
        let simp = simplicial::factorize_simplicial_numeric_lu_scratch::<usize, f64>(p.n, p.n);
        self.factor_mem = Some(MemBuffer::try_new(freq).map_err(|_| FactorError::Backend)?);
        self.simplicial_mem = Some(MemBuffer::try_new(simp).map_err(|_| FactorError::Backend)?);
        self.solve_mem = Some(MemBuffer::try_new(sreq).map_err(|_| FactorError::Backend)?);
        self.work = vec![0.0; p.n];
        let fwd = crate::ordering::nested_dissection(p);
        let mut inv = vec![0; p.n];
        for (k, &v) in fwd.iter().enumerate() {
            inv[v] = k;
        }
        self.nd = (fwd, inv);
        self.use_nd = false;
        self.symbolic = Some(symbolic);
        self.numeric = Numeric::Undecided;
        self.factored = false;
        Ok(())
    }

    fn factor(&mut self, p: &Pattern, values: &[f64]) -> Result<(), FactorError> {
        let symbolic = self.symbolic.as_ref().expect("analyze before factor");
        let sym = SymbolicSparseColMatRef::new_checked(p.n, p.n, &p.col_ptr, None, &p.row_idx);
        let a = SparseColMatRef::new(sym, &values[..p.nnz()]);
        self.factored = false;
        if matches!(self.numeric, Numeric::Undecided) {
            // Simplicial factors in both orders; the shallower nested
            // dissection wins unless it fills in noticeably more.
            let mem = self.simplicial_mem.as_mut().expect("analyzed");
            let mut best: Option<(f64, f64, bool, Numeric)> = None;
            for use_nd in [false, true] {
                let mut lu = simplicial::SimplicialLu::new();
                let (mut row_fwd, mut row_inv) = (vec![0; p.n], vec![0; p.n]);
                let (cf, ci): (&[usize], &[usize]) = if use_nd {
                    (&self.nd.0, &self.nd.1)
                } else {
                    symbolic.col_perm().arrays()
                };
                let perm = faer::perm::PermRef::new_checked(cf, ci, p.n);
                simplicial::factorize_simplicial_numeric_lu(
                    &mut row_fwd,
                    &mut row_inv,
                    &mut lu,
                    a,
                    perm,
                    MemStack::new(mem),
                )
                .map_err(|e| singular(cf, e))?;
                let nnz = (lu.l_factor_unsorted().compute_nnz() + lu.u_factor_unsorted().compute_nnz()) as f64;
                let cost = solve_cost(&lu);
                let mut inv_diag = vec![0.0; p.n];
                let ok = diagonals_in_place(&lu, &mut inv_diag);
                if std::env::var("RCFSIM_DEBUG_LU").is_ok() {
                    eprintln!("order nd={use_nd}: nnz {nnz} cost {cost} diag-ok {ok}");
                }
                if !ok {
                    continue;
                }
                let better = match &best {
                    None => true,
                    Some((b, _, _, _)) => cost < *b,
                };
                if better {
                    best = Some((
                        cost,
                        nnz,
                        use_nd,
                        Numeric::Simplicial {
                            lu,
                            row_fwd,
                            row_inv,
                            inv_diag,
                        },
                    ));
                }
            }
            match best {
                Some((_, nnz, use_nd, num)) if nnz / p.nnz().max(1) as f64 <= SIMPLICIAL_FILL_LIMIT => {
                    self.use_nd = use_nd;
                    self.numeric = num;
                    self.factored = true;
                    return Ok(());
                }
                _ => {
                    self.use_nd = false;
                    self.numeric = Numeric::Faer(NumericLu::new());
                }
            }
        }
        match &mut self.numeric {
            Numeric::Simplicial {
                lu,
                row_fwd,
                row_inv,
                inv_diag,
            } => {
                let mem = self.simplicial_mem.as_mut().expect("analyzed");
                let (cf, ci): (&[usize], &[usize]) = if self.use_nd {
                    (&self.nd.0, &self.nd.1)
                } else {
                    symbolic.col_perm().arrays()
                };
                let perm = faer::perm::PermRef::new_checked(cf, ci, p.n);
                simplicial::factorize_simplicial_numeric_lu(row_fwd, row_inv, lu, a, perm, MemStack::new(mem))
                    .map_err(|e| singular(cf, e))?;
                if !diagonals_in_place(lu, inv_diag) {
                    // Pivoting may reorder nothing that matters here, but
                    // if the layout ever differs, use faer's solve path.
                    self.numeric = Numeric::Undecided;
                    return self.factor(p, values);
                }
            }
            Numeric::Faer(numeric) => {
                let mem = self.factor_mem.as_mut().expect("analyze before factor");
                symbolic
                    .factorize_numeric_lu(numeric, a, Par::Seq, MemStack::new(mem), Default::default())
                    .map_err(|e| singular(symbolic.col_perm().arrays().0, e))?;
            }
            Numeric::Undecided => unreachable!("decided above"),
        }
        self.factored = true;
        Ok(())
    }

    fn solve(&mut self, rhs: &mut [f64]) {
        assert!(self.factored, "solve after a successful factor");
        let symbolic = self.symbolic.as_ref().expect("analyzed");
        match &self.numeric {
            Numeric::Simplicial {
                lu, row_fwd, inv_diag, ..
            } => {
                let col_inv = if self.use_nd {
                    &self.nd.1
                } else {
                    symbolic.col_perm().arrays().1
                };
                simplicial_solve(lu, inv_diag, row_fwd, col_inv, &mut self.work, rhs);
            }
            Numeric::Faer(numeric) => {
                let mem = self.solve_mem.as_mut().expect("analyzed");
                let lu = sparse_lu::LuRef::new_unchecked(symbolic, numeric);
                let n = rhs.len();
                let x = MatMut::from_column_major_slice_mut(rhs, n, 1);
                lu.solve_in_place_with_conj(Conj::No, x, Par::Seq, MemStack::new(mem));
            }
            Numeric::Undecided => unreachable!("factored"),
        }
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
        // A zero pivot is singular; a tiny one is left to the check of the
        // solution for non-finite values (a relative threshold misfires on
        // the wide value ranges of short steps).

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
            if d.is_nan() || d == 0.0 {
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

    /// A 2-D grid (nested dissection with disconnected halves, fill): the
    /// solution of a known right-hand side comes back.
    #[test]
    fn sparse_lu_solves_a_grid() {
        let (w, h) = (23, 17);
        let n = w * h;
        let id = |i: usize, j: usize| Unknown((i * h + j) as u32);
        let mut b = PatternBuilder::default();
        let mut entries = vec![];
        for i in 0..w {
            for j in 0..h {
                entries.push((b.reserve(id(i, j), id(i, j)), 4.5 + (i % 3) as f64));
                if i + 1 < w {
                    entries.push((b.reserve(id(i, j), id(i + 1, j)), -1.0));
                    entries.push((b.reserve(id(i + 1, j), id(i, j)), -1.2));
                }
                if j + 1 < h {
                    entries.push((b.reserve(id(i, j), id(i, j + 1)), -0.9));
                    entries.push((b.reserve(id(i, j + 1), id(i, j)), -1.1));
                }
            }
        }
        let p = b.build(n);
        let mut v = vec![0.0; p.nnz() + 1];
        for (s, x) in entries {
            v[p.slot_pos[s.0 as usize]] += x;
        }
        let x_true: Vec<f64> = (0..n).map(|k| ((k * 7) % 11) as f64 - 5.0).collect();
        let mut rhs = vec![0.0; n];
        for (j, xj) in x_true.iter().enumerate() {
            for k in p.col_ptr[j]..p.col_ptr[j + 1] {
                rhs[p.row_idx[k]] += v[k] * xj;
            }
        }
        let mut lu = SparseLu::default();
        lu.analyze(&p).unwrap();
        lu.factor(&p, &v).unwrap();
        lu.factor(&p, &v).unwrap(); // the refactorisation path too
        lu.solve(&mut rhs);
        for k in 0..n {
            assert!((rhs[k] - x_true[k]).abs() < 1e-10, "{k}: {} vs {}", rhs[k], x_true[k]);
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
