//! The linear solver behind a trait: a sparse LU (faer, supernodal or
//! simplicial as faer chooses) for real circuits and a dense LU for small
//! ones. Both equilibrate the rows by powers of two before they factor
//! (`row_scales`). The simplicial path keeps its factors in a compact
//! layout for repeated solves and refactors new values in the last pivot
//! order while the pivots hold (`RefactorPlan`, as KLU's `klu_refactor`).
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
    /// faer's simplicial factors, solved by rcfsim's substitution.
    Simplicial(Box<SimplicialFactors>),
    /// faer's own numeric LU (supernodal or simplicial as it chooses).
    Faer(Box<NumericLu<usize, f64>>),
}

/// faer's sparse LU with partial pivoting and a COLAMD column ordering.
///
/// The first factorisation is simplicial; when its fill stays below
/// [`SIMPLICIAL_FILL_LIMIT`] (ladders, meshes of moderate size) the factors
/// are kept and solved by a plain forward and backward substitution,
/// several times faster for such factors than the generic path, and later
/// factorisations reuse the pivot order while its pivots hold. Otherwise
/// faer's own numeric LU (supernodal where it pays) is used from then on.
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
    /// Row scales of the last factorisation ([`row_scales`]) and the
    /// scaled values it factored.
    row_scale: Vec<f64>,
    scaled: Vec<f64>,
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
            row_scale: Vec::new(),
            scaled: Vec::new(),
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
        matches!(self.numeric, Numeric::Simplicial(_))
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

/// Row equilibration by powers of two, as KLU scales rows before it
/// factors: every row of `A` divided by (the power of two nearest) its
/// largest magnitude, so that partial pivoting compares entries of
/// comparable rows. Without it a row made huge by its own physics (a
/// battery's charge balance `Q·a₀·soc + i = …` after a 1 ns event step has
/// a diagonal of 1e14 and a unit entry for the current) offers its unit
/// entry as the current's pivot, and the current comes out of a
/// cancellation of 1e14-sized terms: a Newton iteration that chatters by
/// its last bits. Powers of two scale exactly, so the scaled system has the
/// same solution to the last bit of its factors.
fn row_scales(p: &Pattern, values: &[f64], scale: &mut [f64], scaled: &mut [f64]) {
    scale.fill(0.0);
    for (&r, &v) in p.row_idx[..p.nnz()].iter().zip(&values[..p.nnz()]) {
        scale[r] = f64::max(scale[r], v.abs());
    }
    for s in scale.iter_mut() {
        *s = inverse_power_of_two(*s);
    }
    for (k, (&r, &v)) in p.row_idx[..p.nnz()].iter().zip(&values[..p.nnz()]).enumerate() {
        scaled[k] = v * scale[r];
    }
}

/// `2^-e` for the binary exponent `e` of `m` (1 for a zero, subnormal,
/// infinite or NaN `m`: such a row is left as it is, and the factorisation
/// or the non-finite check of the solution reports it).
fn inverse_power_of_two(m: f64) -> f64 {
    let e = ((m.to_bits() >> 52) & 0x7ff) as i64;
    if e == 0 || e == 0x7ff {
        return 1.0;
    }
    // m = 1.f·2^(e−1023); 2^(1023−e) is normal for every normal m but the
    // largest exponents, where it would be subnormal: clamp.
    let inv = (2 * 1023 - e).clamp(1, 0x7fe) as u64;
    f64::from_bits(inv << 52)
}

/// faer's simplicial factors `P·A·Q = L·U` with what rcfsim's triangular
/// solves need beside them: the column order's inverse, U's pivots as
/// reciprocals (the back substitution is a serial chain, and a
/// multiplication has a fraction of a division's latency), and whether the
/// factors' layout was checked. One solve is
/// `w = P·b; w = L⁻¹·w; w = U⁻¹·w; x = Q·w`, straight over faer's arrays.
///
/// The factors change only through [`SimplicialFactors::factor`], which
/// checks them afterwards (the unit diagonal first in every column of L,
/// the pivot last in every column of U, every index below n): that is what
/// lets [`SimplicialFactors::solve`] index without bounds checks.
struct SimplicialFactors {
    lu: simplicial::SimplicialLu<usize, f64>,
    row_fwd: Vec<usize>,
    row_inv: Vec<usize>,
    col_inv: Vec<usize>,
    inv_diag: Vec<f64>,
    /// The row scales in pivot order: `w[k] = b[row_fwd[k]]·scale_fwd[k]`.
    scale_fwd: Vec<f64>,
    /// The size the checks passed for; 0 until they did.
    checked_n: usize,
    /// A compact copy of the factors for repeated solves, and how many
    /// solves the present factors have served.
    compact: Compact,
    solves: u32,
    /// How to refactor new values in the pivot order of the last full
    /// factorisation, into `compact` (see [`RefactorPlan`]).
    plan: RefactorPlan,
    /// Factorisations done by faer (with pivoting) and in fixed order.
    full_factorisations: u64,
    fixed_order_factorisations: u64,
}

/// A numeric refactorisation in a fixed pivot order, as KLU's
/// `klu_refactor`: the structure of L and U and the row and column orders
/// come from the last full factorisation (faer's, with partial pivoting);
/// new values are factored column by column (left-looking, Gilbert–Peierls
/// without the symbolic step) straight into the compact arrays. A system
/// that refactors every Newton iteration (every nonlinear circuit: the
/// bus, 32 unknowns) spends most of faer's factorisation time in its
/// per-call bookkeeping; this loop has none. Each pivot is checked as
/// threshold partial pivoting would (at least 1e-3 of the largest entry
/// below it, KLU's default tolerance); when one fails, or is zero, the
/// full factorisation with pivoting is done instead and the plan rebuilt.
#[derive(Default)]
struct RefactorPlan {
    /// Built for the present structure.
    valid: bool,
    /// Building it was tried for the present structure.
    tried: bool,
    /// Per pivot column, the entries of A: permuted row and position in
    /// the value array.
    a_ptr: Vec<u32>,
    a_row: Vec<u32>,
    a_pos: Vec<u32>,
    /// Dense work column, zero outside a column's elimination.
    x: Vec<f64>,
}

/// Relative pivot tolerance of the fixed-order refactorisation.
const REFACTOR_PIVOT_TOL: f64 = 1e-3;

/// The checked factors copied into a compact layout: `u32` indices, L's
/// unit diagonal and U's pivots taken out, so a solve streams 12 bytes per
/// entry instead of 16 (on the 10k ladder 70 µs per step instead of 82).
/// The copy of faer's factors costs about a tenth of their
/// factorisation, so it is made only when one of them serves a second
/// solve (a linear circuit at a fixed step: every step after the first);
/// a fresh faer factorisation's first solve runs where faer left it.
/// Refactorisations in the fixed pivot order write into these arrays
/// directly (every nonlinear circuit from its second factorisation on).
#[derive(Default)]
struct Compact {
    /// The size of the copied factors; 0 while there is no valid copy.
    n: usize,
    row_fwd: Vec<u32>,
    col_inv: Vec<u32>,
    l_ptr: Vec<u32>,
    l_idx: Vec<u32>,
    l_val: Vec<f64>,
    u_ptr: Vec<u32>,
    u_idx: Vec<u32>,
    u_val: Vec<f64>,
}

impl SimplicialFactors {
    fn new(n: usize, col_inv: &[usize]) -> Self {
        SimplicialFactors {
            lu: simplicial::SimplicialLu::new(),
            row_fwd: vec![0; n],
            row_inv: vec![0; n],
            col_inv: col_inv.to_vec(),
            inv_diag: vec![0.0; n],
            scale_fwd: vec![1.0; n],
            checked_n: 0,
            compact: Compact::default(),
            solves: 0,
            plan: RefactorPlan::default(),
            full_factorisations: 0,
            fixed_order_factorisations: 0,
        }
    }

    /// Factor `a` (rows already scaled by `row_scale`) in the column order
    /// `perm` (whose inverse `new` was given). `Ok(false)` when the
    /// factors' layout is not the one the solve relies on (the caller then
    /// uses faer's solve).
    fn factor(
        &mut self,
        a: SparseColMatRef<'_, usize, f64>,
        row_scale: &[f64],
        perm: faer::perm::PermRef<'_, usize>,
        mem: &mut MemBuffer,
    ) -> Result<bool, FactorError> {
        if self.checked_n > 0 {
            // A refactorisation: in the pivot order of the last full one
            // when its pivots still hold.
            if !self.plan.valid && !self.plan.tried {
                // Once per full factorisation: a structure that fails the
                // plan's checks is not tried again until the next one.
                self.plan.tried = true;
                if self.compact.n == 0 {
                    self.make_compact();
                }
                self.build_plan(a, perm);
            }
            if self.plan.valid && self.refactor_in_order(a.val()) {
                // The rows were scaled afresh for these values.
                self.set_scale_fwd(row_scale);
                self.solves = 0;
                self.fixed_order_factorisations += 1;
                return Ok(true);
            }
        }
        self.full_factorisations += 1;
        self.checked_n = 0;
        self.compact.n = 0;
        self.plan.valid = false;
        self.plan.tried = false;
        self.solves = 0;
        let r = simplicial::factorize_simplicial_numeric_lu(
            &mut self.row_fwd,
            &mut self.row_inv,
            &mut self.lu,
            a,
            perm,
            MemStack::new(mem),
        );
        r.map_err(|e| singular(perm.arrays().0, e))?;
        let n = self.lu.ncols();
        if n >= u32::MAX as usize {
            return Ok(false);
        }
        let (l, u) = (self.lu.l_factor_unsorted(), self.lu.u_factor_unsorted());
        let (lp, li) = (l.col_ptr(), l.row_idx());
        let (up, ui, uv) = (u.col_ptr(), u.row_idx(), u.val());
        let sizes = lp.len() == n + 1
            && up.len() == n + 1
            && li.len() >= lp[n]
            && ui.len() >= up[n]
            && l.val().len() >= lp[n]
            && uv.len() >= up[n]
            && self.row_fwd.len() == n
            && self.col_inv.len() == n
            && self.inv_diag.len() == n
            && self.scale_fwd.len() == n
            && row_scale.len() == n;
        let layout =
            sizes && (0..n).all(|j| lp[j] < lp[j + 1] && li[lp[j]] == j && up[j] < up[j + 1] && ui[up[j + 1] - 1] == j);
        let below_n = |v: &[usize]| v.iter().copied().max().is_none_or(|m| m < n);
        let ok = layout
            && [&li[..lp[n]], &ui[..up[n]], &self.row_fwd[..], &self.col_inv[..]]
                .into_iter()
                .all(below_n);
        if ok {
            for (j, d) in self.inv_diag.iter_mut().enumerate() {
                *d = 1.0 / uv[up[j + 1] - 1];
            }
            self.set_scale_fwd(row_scale);
            self.checked_n = n;
        }
        Ok(ok)
    }

    /// The row scales in the pivot order of the present factors.
    fn set_scale_fwd(&mut self, row_scale: &[f64]) {
        for (s, &r) in self.scale_fwd.iter_mut().zip(&self.row_fwd) {
            *s = row_scale[r];
        }
    }

    /// `b ← A⁻¹·b`, with `w` (length ≥ n) as workspace: from the compact
    /// copy once these factors serve a second solve.
    fn solve(&mut self, w: &mut [f64], b: &mut [f64]) {
        if self.compact.n == 0 && self.solves >= 1 && self.checked_n > 0 {
            self.make_compact();
        }
        self.solves = self.solves.saturating_add(1);
        if self.compact.n > 0 {
            self.compact.solve(&self.inv_diag, &self.scale_fwd, w, b);
        } else {
            self.solve_in_place(w, b);
        }
    }

    /// Copy the checked factors into [`Compact`] (into its vectors: no
    /// allocation unless the factors grew).
    fn make_compact(&mut self) {
        let n = self.checked_n;
        let c = &mut self.compact;
        c.n = 0;
        let (l, u) = (self.lu.l_factor_unsorted(), self.lu.u_factor_unsorted());
        let (lp, li, lv) = (l.col_ptr(), l.row_idx(), l.val());
        let (up, ui, uv) = (u.col_ptr(), u.row_idx(), u.val());
        if n == 0 || lp[n] >= u32::MAX as usize || up[n] >= u32::MAX as usize {
            // Offsets that do not fit in u32: no copy, the solves stay on
            // faer's arrays.
            return;
        }
        let narrow = |v: &mut Vec<u32>, from: &[usize]| {
            v.clear();
            v.extend(from.iter().map(|&i| i as u32));
        };
        narrow(&mut c.row_fwd, &self.row_fwd);
        narrow(&mut c.col_inv, &self.col_inv);
        for v in [&mut c.l_ptr, &mut c.l_idx, &mut c.u_ptr, &mut c.u_idx] {
            v.clear();
        }
        c.l_val.clear();
        c.u_val.clear();
        c.l_ptr.push(0);
        c.u_ptr.push(0);
        for j in 0..n {
            let (la, lb, ua, ub) = (lp[j] + 1, lp[j + 1], up[j], up[j + 1] - 1);
            c.l_idx.extend(li[la..lb].iter().map(|&i| i as u32));
            c.l_val.extend_from_slice(&lv[la..lb]);
            c.l_ptr.push(c.l_idx.len() as u32);
            let start = c.u_idx.len();
            c.u_idx.extend(ui[ua..ub].iter().map(|&i| i as u32));
            c.u_val.extend_from_slice(&uv[ua..ub]);
            // Rows ascending: the order in which the fixed-order
            // refactorisation eliminates (columns are short: insertion).
            let (idx, val) = (&mut c.u_idx[start..], &mut c.u_val[start..]);
            for a in 1..idx.len() {
                let mut b = a;
                while b > 0 && idx[b - 1] > idx[b] {
                    idx.swap(b - 1, b);
                    val.swap(b - 1, b);
                    b -= 1;
                }
            }
            c.u_ptr.push(c.u_idx.len() as u32);
        }
        c.n = n;
    }

    /// Map A's entries to their pivot columns and permuted rows, and check
    /// that the factors' structure holds each of them and is closed under
    /// the elimination (it is, unless the factorisation dropped a
    /// structural entry; then there is no plan and every factorisation is
    /// a full one).
    fn build_plan(&mut self, a: SparseColMatRef<'_, usize, f64>, perm: faer::perm::PermRef<'_, usize>) {
        let n = self.checked_n;
        let c = &self.compact;
        let pl = &mut self.plan;
        pl.valid = false;
        let (ap, ai) = (a.symbolic().col_ptr(), a.symbolic().row_idx());
        let cf = perm.arrays().0;
        if c.n != n || ap.len() != n + 1 || cf.len() != n || self.row_inv.len() != n {
            return;
        }
        if (0..n).any(|r| self.row_inv[r] >= n || self.row_fwd[self.row_inv[r]] != r) {
            return;
        }
        pl.a_ptr.clear();
        pl.a_row.clear();
        pl.a_pos.clear();
        pl.x.clear();
        pl.x.resize(n, 0.0);
        pl.a_ptr.push(0);
        // x as a marker of column j's structure (U rows, j, L rows).
        for (j, &col) in cf.iter().enumerate() {
            let (ua, ub) = (c.u_ptr[j] as usize, c.u_ptr[j + 1] as usize);
            let (la, lb) = (c.l_ptr[j] as usize, c.l_ptr[j + 1] as usize);
            for &k in c.u_idx[ua..ub].iter().chain(&c.l_idx[la..lb]) {
                pl.x[k as usize] = 1.0;
            }
            pl.x[j] = 1.0;
            let mut held = true;
            for (p, &orig) in ai.iter().enumerate().take(ap[col + 1]).skip(ap[col]) {
                let r = self.row_inv[orig];
                held &= pl.x[r] != 0.0;
                pl.a_row.push(r as u32);
                pl.a_pos.push(p as u32);
            }
            // The elimination only writes inside the structure: every row
            // of an L column that updates column j is one of column j's.
            for &k in &c.u_idx[ua..ub] {
                let (ka, kb) = (c.l_ptr[k as usize] as usize, c.l_ptr[k as usize + 1] as usize);
                held &= c.l_idx[ka..kb].iter().all(|&i| pl.x[i as usize] != 0.0);
            }
            for &k in c.u_idx[ua..ub].iter().chain(&c.l_idx[la..lb]) {
                pl.x[k as usize] = 0.0;
            }
            pl.x[j] = 0.0;
            if !held {
                return;
            }
            pl.a_ptr.push(pl.a_row.len() as u32);
        }
        pl.valid = true;
    }

    /// Factor `values` (A's, scaled) in the plan's pivot order into the
    /// compact arrays. False, leaving the factors unusable, when a pivot
    /// fails the threshold test.
    fn refactor_in_order(&mut self, values: &[f64]) -> bool {
        let n = self.checked_n;
        let (c, pl) = (&mut self.compact, &mut self.plan);
        c.n = 0;
        let x = &mut pl.x[..];
        for j in 0..n {
            for q in pl.a_ptr[j] as usize..pl.a_ptr[j + 1] as usize {
                x[pl.a_row[q] as usize] = values[pl.a_pos[q] as usize];
            }
            // U(k, j) for k ascending, each final when its turn comes.
            let (ua, ub) = (c.u_ptr[j] as usize, c.u_ptr[j + 1] as usize);
            for q in ua..ub {
                let k = c.u_idx[q] as usize;
                let ukj = x[k];
                c.u_val[q] = ukj;
                x[k] = 0.0;
                if ukj != 0.0 {
                    for r in c.l_ptr[k] as usize..c.l_ptr[k + 1] as usize {
                        x[c.l_idx[r] as usize] -= c.l_val[r] * ukj;
                    }
                }
            }
            let pivot = x[j];
            x[j] = 0.0;
            let (la, lb) = (c.l_ptr[j] as usize, c.l_ptr[j + 1] as usize);
            let below = c.l_idx[la..lb].iter().fold(0.0f64, |m, &i| m.max(x[i as usize].abs()));
            let ok = pivot.is_finite() && pivot != 0.0 && pivot.abs() >= REFACTOR_PIVOT_TOL * below;
            let inv = 1.0 / pivot;
            for r in la..lb {
                let i = c.l_idx[r] as usize;
                c.l_val[r] = x[i] * inv;
                x[i] = 0.0;
            }
            if !ok {
                // The work column is clean again (every structural row was
                // zeroed); the caller factors with pivoting.
                for v in x[j + 1..].iter_mut() {
                    *v = 0.0;
                }
                return false;
            }
            self.inv_diag[j] = inv;
        }
        c.n = n;
        true
    }

    /// The solve over faer's arrays.
    fn solve_in_place(&self, w: &mut [f64], b: &mut [f64]) {
        let n = self.checked_n;
        assert!(n > 0, "solve: checked factors");
        let (l, u) = (self.lu.l_factor_unsorted(), self.lu.u_factor_unsorted());
        let t = Triangles {
            n,
            row_fwd: &self.row_fwd,
            col_inv: &self.col_inv,
            scale_fwd: &self.scale_fwd,
            inv_diag: &self.inv_diag,
            l: (l.col_ptr(), l.row_idx(), l.val()),
            l_skip: 1,
            u: (u.col_ptr(), u.row_idx(), u.val()),
            u_trim: 1,
        };
        // SAFETY: `factor` checked, after the factors last changed, that L
        // and U have n + 1 column pointers rising to within their index and
        // value arrays, that every column of L starts with its diagonal and
        // every column of U ends with its pivot (so the skipped ranges are
        // inside the columns), and that every index in them, in row_fwd and
        // in col_inv is below n.
        unsafe { substitute(&t, w, b) }
    }
}

impl Compact {
    /// The same substitution as [`SimplicialFactors::solve_in_place`] over
    /// the copy; `inv_diag` and `scale_fwd` come from the factors it was
    /// copied from.
    fn solve(&self, inv_diag: &[f64], scale_fwd: &[f64], w: &mut [f64], b: &mut [f64]) {
        assert!(self.n > 0, "solve: a valid copy");
        let t = Triangles {
            n: self.n,
            row_fwd: &self.row_fwd,
            col_inv: &self.col_inv,
            scale_fwd,
            inv_diag,
            l: (&self.l_ptr, &self.l_idx, &self.l_val),
            l_skip: 0,
            u: (&self.u_ptr, &self.u_idx, &self.u_val),
            u_trim: 0,
        };
        // SAFETY: `make_compact` copied factors that `factor` had checked
        // (every index below n, n < u32::MAX, and it copies only factors
        // whose offsets fit in u32: the narrowing is exact), building l_ptr
        // and u_ptr by pushing the index arrays' lengths: n + 1 entries
        // rising to those lengths, the value arrays as long. The
        // fixed-order refactorisation rewrites values only.
        unsafe { substitute(&t, w, b) }
    }
}

/// An index type of factor arrays: faer's `usize` or the compact `u32`.
trait FactorIndex: Copy {
    fn ix(self) -> usize;
}

impl FactorIndex for usize {
    #[inline(always)]
    fn ix(self) -> usize {
        self
    }
}

impl FactorIndex for u32 {
    #[inline(always)]
    fn ix(self) -> usize {
        self as usize
    }
}

/// Triangular factors `P·A·Q = L·U` as the substitution reads them, as
/// (column pointers, row indices, values): column `j` of L's strict lower
/// part is the range `l_ptr[j] + l_skip .. l_ptr[j + 1]` (faer keeps the unit
/// diagonal first: skip 1), column `j` of U's strict upper part
/// `u_ptr[j] .. u_ptr[j + 1] − u_trim` (faer keeps the pivot last: trim 1).
struct Triangles<'a, I> {
    n: usize,
    /// `w[k] = b[row_fwd[k]]·scale_fwd[k]`.
    row_fwd: &'a [I],
    scale_fwd: &'a [f64],
    /// `x[i] = w[col_inv[i]]`.
    col_inv: &'a [I],
    /// Reciprocals of U's pivots.
    inv_diag: &'a [f64],
    l: (&'a [I], &'a [I], &'a [f64]),
    l_skip: usize,
    u: (&'a [I], &'a [I], &'a [f64]),
    u_trim: usize,
}

/// `b ← A⁻¹·b` with `w` (length ≥ n) as workspace:
/// `w = P·b; w = L⁻¹·w; w = U⁻¹·w; b = Q·w`, indexing unchecked. The
/// lengths are asserted here.
///
/// # Safety
/// The column pointers must rise, and with `l_skip` and `u_trim` applied
/// stay within the index and value arrays; every index in the factors, in
/// `row_fwd` and in `col_inv` must be below `n`.
unsafe fn substitute<I: FactorIndex>(t: &Triangles<'_, I>, w: &mut [f64], b: &mut [f64]) {
    let n = t.n;
    let ((lp, li, lv), (up, ui, uv)) = (t.l, t.u);
    assert!(
        b.len() == n
            && w.len() >= n
            && [t.row_fwd.len(), t.col_inv.len(), t.scale_fwd.len(), t.inv_diag.len()] == [n; 4]
            && lp.len() == n + 1
            && up.len() == n + 1,
        "solve: factors of the right-hand side's size"
    );
    // SAFETY: the lengths asserted above, and the caller's guarantee for
    // the pointers and indices.
    unsafe {
        let (rf, ci, sf, d) = (
            t.row_fwd.as_ptr(),
            t.col_inv.as_ptr(),
            t.scale_fwd.as_ptr(),
            t.inv_diag.as_ptr(),
        );
        let (wp, bp) = (w.as_mut_ptr(), b.as_mut_ptr());
        for k in 0..n {
            *wp.add(k) = *bp.add((*rf.add(k)).ix()) * *sf.add(k);
        }
        let (lp, li, lv) = (lp.as_ptr(), li.as_ptr(), lv.as_ptr());
        for j in 0..n {
            let xj = *wp.add(j);
            if xj != 0.0 {
                for p in (*lp.add(j)).ix() + t.l_skip..(*lp.add(j + 1)).ix() {
                    *wp.add((*li.add(p)).ix()) -= *lv.add(p) * xj;
                }
            }
        }
        let (up, ui, uv) = (up.as_ptr(), ui.as_ptr(), uv.as_ptr());
        for j in (0..n).rev() {
            let xj = *wp.add(j) * *d.add(j);
            *wp.add(j) = xj;
            if xj != 0.0 {
                for p in (*up.add(j)).ix()..(*up.add(j + 1)).ix() - t.u_trim {
                    *wp.add((*ui.add(p)).ix()) -= *uv.add(p) * xj;
                }
            }
        }
        for i in 0..n {
            *bp.add(i) = *wp.add((*ci.add(i)).ix());
        }
    }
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
        self.row_scale = vec![1.0; p.n];
        self.scaled = vec![0.0; p.nnz()];
        // The nested-dissection order is made at the first factorisation,
        // which compares it with COLAMD's (a deck only checked needs neither).
        self.nd = (Vec::new(), Vec::new());
        self.use_nd = false;
        self.symbolic = Some(symbolic);
        self.numeric = Numeric::Undecided;
        self.factored = false;
        Ok(())
    }

    fn factor(&mut self, p: &Pattern, values: &[f64]) -> Result<(), FactorError> {
        let symbolic = self.symbolic.as_ref().expect("analyze before factor");
        let sym = SymbolicSparseColMatRef::new_checked(p.n, p.n, &p.col_ptr, None, &p.row_idx);
        row_scales(p, values, &mut self.row_scale, &mut self.scaled);
        let a = SparseColMatRef::new(sym, &self.scaled[..]);
        let row_scale = &self.row_scale[..];
        self.factored = false;
        if matches!(self.numeric, Numeric::Undecided) {
            if self.nd.0.len() != p.n {
                let fwd = crate::ordering::nested_dissection(p);
                let mut inv = vec![0; p.n];
                for (k, &v) in fwd.iter().enumerate() {
                    inv[v] = k;
                }
                self.nd = (fwd, inv);
            }
            // Simplicial factors in both orders; the shallower nested
            // dissection wins unless it fills in noticeably more.
            let mem = self.simplicial_mem.as_mut().expect("analyzed");
            let mut best: Option<(f64, f64, bool, Numeric)> = None;
            for use_nd in [false, true] {
                let (cf, ci): (&[usize], &[usize]) = if use_nd {
                    (&self.nd.0, &self.nd.1)
                } else {
                    symbolic.col_perm().arrays()
                };
                let perm = faer::perm::PermRef::new_checked(cf, ci, p.n);
                let mut f = Box::new(SimplicialFactors::new(p.n, ci));
                let ok = f.factor(a, row_scale, perm, mem)?;
                let lu = &f.lu;
                let nnz = (lu.l_factor_unsorted().compute_nnz() + lu.u_factor_unsorted().compute_nnz()) as f64;
                let cost = solve_cost(lu);
                if std::env::var("RCFSIM_DEBUG_LU").is_ok() {
                    eprintln!("order nd={use_nd}: nnz {nnz} cost {cost} layout-ok {ok}");
                }
                if !ok {
                    continue;
                }
                let better = match &best {
                    None => true,
                    Some((b, _, _, _)) => cost < *b,
                };
                if better {
                    best = Some((cost, nnz, use_nd, Numeric::Simplicial(f)));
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
                    self.numeric = Numeric::Faer(Box::new(NumericLu::new()));
                }
            }
        }
        match &mut self.numeric {
            Numeric::Simplicial(f) => {
                let mem = self.simplicial_mem.as_mut().expect("analyzed");
                let (cf, ci): (&[usize], &[usize]) = if self.use_nd {
                    (&self.nd.0, &self.nd.1)
                } else {
                    symbolic.col_perm().arrays()
                };
                let perm = faer::perm::PermRef::new_checked(cf, ci, p.n);
                if !f.factor(a, row_scale, perm, mem)? {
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
        match &mut self.numeric {
            Numeric::Simplicial(f) => f.solve(&mut self.work, rhs),
            Numeric::Faer(numeric) => {
                let mem = self.solve_mem.as_mut().expect("analyzed");
                let lu = sparse_lu::LuRef::new_unchecked(symbolic, &*numeric);
                for (b, s) in rhs.iter_mut().zip(&self.row_scale) {
                    *b *= s;
                }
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
    /// Row scales ([`row_scales`]) and the scaled values.
    row_scale: Vec<f64>,
    scaled: Vec<f64>,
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
            row_scale: Vec::new(),
            scaled: Vec::new(),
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
        self.row_scale = vec![1.0; n];
        self.scaled = vec![0.0; p.nnz()];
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
        row_scales(p, values, &mut self.row_scale, &mut self.scaled);
        for j in 0..n {
            let (a, b) = (p.col_ptr[j], p.col_ptr[j + 1]);
            for (&r, &v) in p.row_idx[a..b].iter().zip(&self.scaled[a..b]) {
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
        for (b, s) in rhs.iter_mut().zip(&self.row_scale) {
            *b *= s;
        }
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
        let mut b = times(&p, &v, &x_true);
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

    /// `A·x` for `A` in the layout of `p`.
    fn times(p: &Pattern, v: &[f64], x: &[f64]) -> Vec<f64> {
        let mut b = vec![0.0; p.n];
        for (j, xj) in x.iter().enumerate() {
            for k in p.col_ptr[j]..p.col_ptr[j + 1] {
                b[p.row_idx[k]] += v[k] * xj;
            }
        }
        b
    }

    /// A nonsymmetric 5-point `w × h` grid (diagonally dominant), and the
    /// known solution the grid tests solve for.
    fn grid(w: usize, h: usize) -> (Pattern, Vec<f64>, Vec<f64>) {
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
        let x_true = (0..n).map(|k| ((k * 7) % 11) as f64 - 5.0).collect();
        (p, v, x_true)
    }

    /// Solve `A·x = A·x_true` with `lu` and compare (bound 1e-10: round-off
    /// of these well-conditioned grids).
    fn solves_back(lu: &mut SparseLu, p: &Pattern, v: &[f64], x_true: &[f64], what: &str) {
        let mut rhs = times(p, v, x_true);
        lu.solve(&mut rhs);
        for (k, (x, t)) in rhs.iter().zip(x_true).enumerate() {
            assert!((x - t).abs() < 1e-10, "{what}, {k}: {x} vs {t}");
        }
    }

    /// A 2-D grid (nested dissection with disconnected halves, fill): the
    /// solution of a known right-hand side comes back.
    #[test]
    fn sparse_lu_solves_a_grid() {
        let (p, mut v, x_true) = grid(23, 17);
        let mut lu = SparseLu::default();
        lu.analyze(&p).unwrap();
        lu.factor(&p, &v).unwrap();
        // The second factorisation is a fixed-order refactorisation into
        // the compact factors; every solve below must use the newest ones.
        lu.factor(&p, &v).unwrap();
        for what in ["first solve", "second solve", "third solve"] {
            solves_back(&mut lu, &p, &v, &x_true, what);
        }
        // New values: the copy of the old factors must not be used.
        for (k, x) in v.iter_mut().enumerate() {
            *x *= 1.0 + 0.01 * (k % 5) as f64;
        }
        lu.factor(&p, &v).unwrap();
        for what in ["first solve after refactoring", "second solve after refactoring"] {
            solves_back(&mut lu, &p, &v, &x_true, what);
        }
    }

    #[test]
    fn sparse_and_dense_solve_a_nonsymmetric_system() {
        check(Box::new(SparseLu::default()));
        check(Box::new(DenseLu::default()));
    }

    /// A row made huge by its own physics (a charge balance after a 1 ns
    /// step: `1e14·soc + 2·i`) must not become the current's pivot: the
    /// current would come out of a cancellation of 1e14-sized terms (the
    /// dense LU without scaling gets v wrong by 1e-6 relative here).
    /// Row equilibration keeps every unknown to round-off (bound 1e-12
    /// relative, a few thousand ulps).
    #[test]
    fn row_scales_are_exact_powers_of_two() {
        for m in [1.0, 3.0, 0.75, 1e14, 7.3e-200, f64::MAX, f64::MIN_POSITIVE] {
            let s = inverse_power_of_two(m);
            let x = m * s;
            assert!(
                s.is_normal() && (0.5..4.0).contains(&x),
                "{m:e}: scale {s:e}, scaled {x:e}"
            );
            assert_eq!(
                s.to_bits() & ((1u64 << 52) - 1),
                0,
                "{m:e}: {s:e} is not a power of two"
            );
        }
        for m in [0.0, 1e-310, f64::INFINITY, f64::NAN] {
            assert_eq!(inverse_power_of_two(m), 1.0, "{m:e}");
        }
    }

    #[test]
    fn badly_scaled_rows_do_not_pick_the_pivots() {
        // Unknowns: 0 = current i, 1 = soc, 2 = voltage v.
        let rows: [[f64; 3]; 3] = [
            [2.0, 1e14, 0.0],  // charge balance
            [0.1, 0.0, 1.0],   // voltage row: v + R·i
            [-1.0, 0.0, 1e-3], // node: −i + G·v
        ];
        let mut b = PatternBuilder::default();
        let mut entries = vec![];
        for (r, row) in rows.iter().enumerate() {
            for (c, &v) in row.iter().enumerate() {
                if v != 0.0 {
                    entries.push((b.reserve(Unknown(r as u32), Unknown(c as u32)), v));
                }
            }
        }
        let p = b.build(3);
        let mut v = vec![0.0; p.nnz() + 1];
        for (s, x) in entries {
            v[p.slot_pos[s.0 as usize]] += x;
        }
        let x_true = [3.0, 0.65, 400.0];
        let rhs: Vec<f64> = rows
            .iter()
            .map(|row| row.iter().zip(&x_true).map(|(a, x)| a * x).sum())
            .collect();
        for mut s in [
            Box::new(DenseLu::default()) as Box<dyn LinearSolver>,
            Box::new(SparseLu::default()),
        ] {
            s.analyze(&p).unwrap();
            s.factor(&p, &v).unwrap();
            let mut x = rhs.clone();
            s.solve(&mut x);
            for k in 0..3 {
                let rel = (x[k] - x_true[k]).abs() / x_true[k].abs();
                assert!(
                    rel < 1e-12,
                    "{}: unknown {k} = {} (exact {}), relative error {rel:e}",
                    s.name(),
                    x[k],
                    x_true[k]
                );
            }
        }
    }

    /// The fixed-order refactorisation: new values whose row scales
    /// change (factors across powers of two) are refactored without
    /// pivoting and solve exactly; values that make a fixed pivot tiny
    /// (below 1e-3 of the entry beneath it) are refactored with pivoting
    /// instead, and solve exactly too. Bound 1e-10: round-off of these
    /// well-conditioned systems.
    #[test]
    fn refactoring_in_fixed_order_and_falling_back_to_pivoting() {
        let (p, mut v, x_true) = grid(9, 7);
        let check = |lu: &mut SparseLu, v: &[f64], what: &str| solves_back(lu, &p, v, &x_true, what);
        let counts = |lu: &SparseLu| match &lu.numeric {
            Numeric::Simplicial(f) => (f.full_factorisations, f.fixed_order_factorisations),
            _ => panic!("the grid keeps simplicial factors"),
        };
        let mut lu = SparseLu::default();
        lu.analyze(&p).unwrap();
        lu.factor(&p, &v).unwrap();
        check(&mut lu, &v, "first factorisation");
        let start = counts(&lu);
        // Rows scaled by factors that move their largest entry across
        // powers of two.
        for (k, &r) in p.row_idx.iter().enumerate() {
            v[k] *= [0.1, 3.0, 7.7, 1.0, 0.4][r % 5];
        }
        for round in 0..3 {
            lu.factor(&p, &v).unwrap();
            check(&mut lu, &v, &format!("fixed-order refactorisation {round}"));
            check(&mut lu, &v, &format!("second solve after refactorisation {round}"));
        }
        assert_eq!(
            counts(&lu),
            (start.0, start.1 + 3),
            "three refactorisations in fixed order"
        );
        // A tiny diagonal where the order put a pivot: pivoting again.
        let d = p.diag_pos[0];
        v[d] = 1e-9;
        lu.factor(&p, &v).unwrap();
        check(&mut lu, &v, "refactorisation with pivoting");
        let after = counts(&lu);
        assert_eq!(after.0, start.0 + 1, "the tiny pivot sent it back to pivoting");
        // And then the new order serves refactorisations again.
        v[d] = 2e-9;
        lu.factor(&p, &v).unwrap();
        check(&mut lu, &v, "fixed order after the new pivoting");
        assert_eq!(counts(&lu), (after.0, after.1 + 1));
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
