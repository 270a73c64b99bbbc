//! One integration routine for every component.
//!
//! A component that stores energy supplies a *state* `q` (a charge, a flux
//! linkage, a momentum, a heat content) at the present iterate. The
//! integrator turns it into its time derivative with a linear multistep
//! formula whose coefficients are data:
//!
//! ```text
//! q̇ₙ₊₁ ≈ a₀·qₙ₊₁ + a₁·qₙ + a₂·qₙ₋₁ + b₁·q̇ₙ
//! ```
//!
//! | method            | a₀                 | a₁          | a₂               | b₁ |
//! |-------------------|--------------------|-------------|------------------|----|
//! | DC (steady state) | 0                  | 0           | 0                | 0  |
//! | backward Euler    | 1/h                | −1/h        | 0                | 0  |
//! | trapezoidal       | 2/h                | −2/h        | 0                | −1 |
//! | Gear-2 (BDF2)     | (1+2ρ)/((1+ρ)h)    | −(1+ρ)/h    | ρ²/((1+ρ)h)      | 0  |
//!
//! with `h = tₙ₊₁ − tₙ`, `ρ = h/hₙ₋₁` (variable-step BDF2). The Jacobian
//! contribution of the state is `a₀·∂q/∂x`; a device never branches on the
//! method. The [`StateStore`] keeps the history of every state of the whole
//! system in flat arrays; accepting a step rotates them (no copy, no
//! allocation), a rejected step is simply overwritten.
//!
//! The local truncation error of the state is estimated from divided
//! differences of its history: `LTE = K·h^{p+1}·DD_{p+1}` with
//! `K = 1` (BE), `1/2` (trapezoidal), `4/3` (Gear-2) — the error constants
//! `1/2, 1/12, 2/9` times `(p+1)!`.

use std::fmt;

/// An integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// Backward Euler (first order, L-stable, damps).
    BackwardEuler,
    /// Trapezoidal rule (second order, A-stable, no numerical damping).
    #[default]
    Trapezoidal,
    /// Gear-2 / BDF2 (second order, L-stable).
    Gear2,
}

impl Method {
    /// The method's nominal order.
    pub fn order(self) -> usize {
        match self {
            Method::BackwardEuler => 1,
            Method::Trapezoidal | Method::Gear2 => 2,
        }
    }
    /// In fixed stepping, the first (backward-Euler) step after a start or
    /// a discontinuity is this fraction of the nominal step, then the step
    /// returns to the grid. The trapezoidal rule carries the derivative of
    /// that step on (`b₁ = −1`), undamped, so an O(h) error of the BE
    /// derivative would stay in every later step: it is kept small by a
    /// short first step (as SPICE does). Gear-2 uses values only and
    /// tolerates no large step ratio (variable-step BDF2 is zero-stable only
    /// for ratios below 1+√2), so it restarts at the full step.
    pub fn restart_fraction(self) -> f64 {
        match self {
            Method::Trapezoidal => 0.01,
            Method::BackwardEuler | Method::Gear2 => 1.0,
        }
    }
    /// Short name (`be`, `trap`, `gear2`).
    pub fn name(self) -> &'static str {
        match self {
            Method::BackwardEuler => "be",
            Method::Trapezoidal => "trap",
            Method::Gear2 => "gear2",
        }
    }
    /// All methods.
    pub const ALL: [Method; 3] = [Method::BackwardEuler, Method::Trapezoidal, Method::Gear2];
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The coefficients of one step: `q̇ₙ₊₁ = a[0]·qₙ₊₁ + a[1]·qₙ + a[2]·qₙ₋₁ + b1·q̇ₙ`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Coeffs {
    /// Coefficients of `qₙ₊₁, qₙ, qₙ₋₁`.
    pub a: [f64; 3],
    /// Coefficient of `q̇ₙ`.
    pub b1: f64,
    /// The order of the formula in use (0 for DC).
    pub order: usize,
    /// Error constant `K` of the LTE estimate (see the module docs).
    pub lte_k: f64,
}

impl Coeffs {
    /// Steady state: every derivative is zero.
    pub const DC: Coeffs = Coeffs {
        a: [0.0; 3],
        b1: 0.0,
        order: 0,
        lte_k: 0.0,
    };

    /// Coefficients for a step `h` (previous step `h_prev`) with the given
    /// formula order (1 = backward Euler whatever the method).
    pub fn new(method: Method, order: usize, h: f64, h_prev: f64) -> Coeffs {
        if order <= 1 || method == Method::BackwardEuler {
            return Coeffs {
                a: [1.0 / h, -1.0 / h, 0.0],
                b1: 0.0,
                order: 1,
                lte_k: 1.0,
            };
        }
        match method {
            Method::Trapezoidal => Coeffs {
                a: [2.0 / h, -2.0 / h, 0.0],
                b1: -1.0,
                order: 2,
                lte_k: 0.5,
            },
            Method::Gear2 => {
                let rho = h / h_prev;
                Coeffs {
                    a: [
                        (1.0 + 2.0 * rho) / ((1.0 + rho) * h),
                        -(1.0 + rho) / h,
                        rho * rho / ((1.0 + rho) * h),
                    ],
                    b1: 0.0,
                    order: 2,
                    lte_k: 4.0 / 3.0,
                }
            }
            Method::BackwardEuler => unreachable!("handled above"),
        }
    }
}

/// Handle of one integrated state in the [`StateStore`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StateId(pub(crate) u32);

/// Declaration of a state: its owner (component index), its name and its
/// absolute tolerance (in the state's own unit: C, Wb, kg·m/s, J …).
#[derive(Debug, Clone)]
#[allow(dead_code)] // owner and name are kept for diagnostics
pub(crate) struct StateDecl {
    pub owner: usize,
    pub name: &'static str,
    pub abstol: f64,
    /// True for a state that is a fixed linear combination of unknowns
    /// (`q = C·(v_a − v_b)`): the core recomputes it from the solution.
    pub linear: bool,
}

/// Number of past points kept for every state.
const DEPTH: usize = 4;

/// Flat storage of all states of the system and their history.
///
/// One array per history level (structure of arrays): level 0 is the step
/// being computed, level 1 the last accepted point, and so on. The levels
/// form a ring, so accepting a step only moves the ring's head (no copy);
/// the passes the core makes over all states every step (history currents,
/// refresh from the solution) read and write the arrays in order.
#[derive(Debug, Clone)]
pub struct StateStore {
    pub(crate) decls: Vec<StateDecl>,
    q: [Vec<f64>; DEPTH],
    qd: [Vec<f64>; 2],
    /// Physical array of logical level 0.
    head: usize,
    dhead: usize,
    /// Linear states: (state, first term, end of terms).
    lin: Vec<(u32, u32, u32)>,
    /// Terms of linear states: (unknown index, coefficient).
    lin_terms: Vec<(u32, f64)>,
    /// Linear storage elements: (state, first b term, end of b terms).
    storage: Vec<(u32, u32, u32)>,
    /// Right-hand-side incidence of storage histories: (row, coefficient).
    storage_terms: Vec<(u32, f64)>,
    /// Linear states of one term, `q = k·x(u)` (a capacitor to the
    /// reference, an inductor's flux): (state, unknown, k). The passes over
    /// them skip the term ranges of the general lists.
    lin1: Vec<(u32, u32, f64)>,
    /// Storage elements of one right-hand-side term: (state, row, k).
    storage1: Vec<(u32, u32, f64)>,
    /// One more than the largest unknown in `lin1` (checked once per pass
    /// against the solution's length, so the pass indexes unchecked).
    one_term_unknowns_below: usize,
    /// One more than the largest row in `storage1`.
    one_term_rows_below: usize,
}

/// File the terms of a linear state, or the right-hand-side terms of a
/// storage history, for the passes over them: terms on the reference are
/// dropped; a single one goes to the flat list `one` (raising its bound
/// past the unknown or row), several to `many` as a range of `terms`.
fn file_terms(
    id: StateId,
    given: &[(crate::matrix::Unknown, f64)],
    one: &mut Vec<(u32, u32, f64)>,
    below: &mut usize,
    many: &mut Vec<(u32, u32, u32)>,
    terms: &mut Vec<(u32, f64)>,
) {
    let kept: Vec<(u32, f64)> = given
        .iter()
        .filter_map(|&(u, c)| u.index().map(|i| (i as u32, c)))
        .collect();
    if let [(u, c)] = kept[..] {
        one.push((id.0, u, c));
        *below = (*below).max(u as usize + 1);
    } else {
        let start = terms.len() as u32;
        terms.extend_from_slice(&kept);
        many.push((id.0, start, terms.len() as u32));
    }
}

impl StateStore {
    pub(crate) fn new() -> Self {
        StateStore {
            decls: Vec::new(),
            q: Default::default(),
            qd: Default::default(),
            head: 0,
            dhead: 0,
            lin: Vec::new(),
            lin_terms: Vec::new(),
            storage: Vec::new(),
            storage_terms: Vec::new(),
            lin1: Vec::new(),
            storage1: Vec::new(),
            one_term_unknowns_below: 0,
            one_term_rows_below: 0,
        }
    }

    #[inline]
    fn lv(&self, level: usize) -> usize {
        (self.head + level) & (DEPTH - 1)
    }

    #[inline]
    fn dlv(&self, level: usize) -> usize {
        (self.dhead + level) & 1
    }

    pub(crate) fn declare(&mut self, owner: usize, name: &'static str, abstol: f64) -> StateId {
        let id = StateId(self.decls.len() as u32);
        self.decls.push(StateDecl {
            owner,
            name,
            abstol,
            linear: false,
        });
        for v in &mut self.q {
            v.push(0.0);
        }
        for v in &mut self.qd {
            v.push(0.0);
        }
        id
    }

    /// Declare a state that is the linear combination `Σ cₖ·x(uₖ)` of
    /// unknowns (terms on the reference node are dropped).
    pub(crate) fn declare_linear(
        &mut self,
        owner: usize,
        name: &'static str,
        abstol: f64,
        terms: &[(crate::matrix::Unknown, f64)],
    ) -> StateId {
        let id = self.declare(owner, name, abstol);
        self.decls[id.0 as usize].linear = true;
        file_terms(
            id,
            terms,
            &mut self.lin1,
            &mut self.one_term_unknowns_below,
            &mut self.lin,
            &mut self.lin_terms,
        );
        id
    }

    /// Make linear state `id` a storage element whose history current
    /// enters the right-hand side rows `b_terms` with their coefficients:
    /// when the matrix is reused the core adds them itself and need not
    /// call the owner.
    pub(crate) fn make_storage(&mut self, id: StateId, b_terms: &[(crate::matrix::Unknown, f64)]) {
        file_terms(
            id,
            b_terms,
            &mut self.storage1,
            &mut self.one_term_rows_below,
            &mut self.storage,
            &mut self.storage_terms,
        );
    }

    /// Add every storage element's history current to `rhs`.
    pub(crate) fn add_storage_rhs(&self, c: &Coeffs, rhs: &mut [f64]) {
        let (q1, q2, d1) = (
            &self.q[self.lv(1)][..],
            &self.q[self.lv(2)][..],
            &self.qd[self.dlv(1)][..],
        );
        let (a1, a2, b1) = (c.a[1], c.a[2], c.b1);
        assert!(
            self.one_term_rows_below <= rhs.len(),
            "storage rows inside the right-hand side"
        );
        for &(id, row, k) in &self.storage1 {
            let i = id as usize;
            // SAFETY: a state id indexes every level (each level grows with
            // `declare`), and `make_storage` raised `one_term_rows_below`
            // above every row, which the assertion holds under rhs.len().
            unsafe {
                let hist = a1 * q1.get_unchecked(i) + a2 * q2.get_unchecked(i) + b1 * d1.get_unchecked(i);
                *rhs.get_unchecked_mut(row as usize) += k * hist;
            }
        }
        for &(id, a, b) in &self.storage {
            let i = id as usize;
            let hist = a1 * q1[i] + a2 * q2[i] + b1 * d1[i];
            for &(row, k) in &self.storage_terms[a as usize..b as usize] {
                rhs[row as usize] += k * hist;
            }
        }
    }

    /// True when some state is not linear (its owner must reload to
    /// refresh it).
    pub(crate) fn general_owners(&self) -> Vec<usize> {
        let mut v: Vec<usize> = self.decls.iter().filter(|d| !d.linear).map(|d| d.owner).collect();
        v.dedup();
        v
    }

    /// Recompute every linear state (and its derivative by the step's
    /// formula) from the solution `x`.
    pub(crate) fn refresh_linear(&mut self, c: &Coeffs, x: &[f64]) {
        let (l0, l1, l2) = (self.lv(0), self.lv(1), self.lv(2));
        let (d0, d1) = (self.dlv(0), self.dlv(1));
        let [qa, qb, qc, qe] = &mut self.q;
        let qs: [&mut Vec<f64>; DEPTH] = [qa, qb, qc, qe];
        let [da, db] = &mut self.qd;
        let ds: [&mut Vec<f64>; 2] = [da, db];
        // Split borrows: level 0 written, levels 1 and 2 read.
        let mut qs = qs.map(Some);
        let q0: &mut [f64] = qs[l0].take().expect("distinct levels");
        let q1: &[f64] = qs[l1].take().expect("distinct levels");
        let q2: &[f64] = qs[l2].take().expect("distinct levels");
        let mut ds = ds.map(Some);
        let dq0: &mut [f64] = ds[d0].take().expect("distinct levels");
        let dq1: &[f64] = ds[d1].take().expect("distinct levels");
        let [a0, a1, a2] = c.a;
        let b1 = c.b1;
        assert!(
            self.one_term_unknowns_below <= x.len(),
            "linear-state unknowns inside the solution"
        );
        for &(id, u, k) in &self.lin1 {
            let i = id as usize;
            // SAFETY: a state id indexes every level (each level grows with
            // `declare`), and `declare_linear` raised
            // `one_term_unknowns_below` above every unknown, which the
            // assertion holds under x.len().
            unsafe {
                let q = k * x.get_unchecked(u as usize);
                *q0.get_unchecked_mut(i) = q;
                *dq0.get_unchecked_mut(i) =
                    a0 * q + a1 * q1.get_unchecked(i) + a2 * q2.get_unchecked(i) + b1 * dq1.get_unchecked(i);
            }
        }
        for &(id, a, b) in &self.lin {
            let i = id as usize;
            let q: f64 = self.lin_terms[a as usize..b as usize]
                .iter()
                .map(|&(u, k)| k * x[u as usize])
                .sum();
            q0[i] = q;
            dq0[i] = a0 * q + a1 * q1[i] + a2 * q2[i] + b1 * dq1[i];
        }
    }

    /// Number of states.
    pub fn len(&self) -> usize {
        self.decls.len()
    }

    /// True when there are no states.
    pub fn is_empty(&self) -> bool {
        self.decls.is_empty()
    }

    /// The state at `level` steps back (0 = the step being computed).
    #[inline]
    pub fn q(&self, id: StateId, level: usize) -> f64 {
        self.q[self.lv(level)][id.0 as usize]
    }

    /// Set the present and the last accepted value and rate of a state
    /// (for tests of what reads them).
    #[cfg(test)]
    pub(crate) fn set_for_test(&mut self, id: StateId, q0: f64, qd0: f64, q1: f64, qd1: f64) {
        let (l0, l1, d0, d1) = (self.lv(0), self.lv(1), self.dlv(0), self.dlv(1));
        let i = id.0 as usize;
        (self.q[l0][i], self.q[l1][i], self.qd[d0][i], self.qd[d1][i]) = (q0, q1, qd0, qd1);
    }

    /// The derivative at `level` (0 = present, 1 = last accepted).
    #[inline]
    pub fn qdot(&self, id: StateId, level: usize) -> f64 {
        self.qd[self.dlv(level)][id.0 as usize]
    }

    /// The one integration routine: stores `q` as the present value and
    /// returns `(q̇, a₀)`, the derivative by the step's formula and its
    /// sensitivity to `q`.
    #[inline]
    pub fn integrate(&mut self, c: &Coeffs, id: StateId, q: f64) -> (f64, f64) {
        let i = id.0 as usize;
        let qdot = c.a[0] * q + self.history(c, id);
        let (l0, d0) = (self.lv(0), self.dlv(0));
        self.q[l0][i] = q;
        self.qd[d0][i] = qdot;
        (qdot, c.a[0])
    }

    /// The history part of the step's derivative, `a₁·qₙ + a₂·qₙ₋₁ + b₁·q̇ₙ`,
    /// so that `q̇ₙ₊₁ = a₀·qₙ₊₁ + history`.
    #[inline]
    pub fn history(&self, c: &Coeffs, id: StateId) -> f64 {
        let i = id.0 as usize;
        c.a[1] * self.q[self.lv(1)][i] + c.a[2] * self.q[self.lv(2)][i] + c.b1 * self.qd[self.dlv(1)][i]
    }

    /// Accept the present values: they become level 1. The new level 0 is
    /// whatever the oldest level held; every state writes it (by
    /// `integrate` or the refresh) before it is read.
    pub(crate) fn rotate(&mut self) {
        self.head = (self.head + DEPTH - 1) & (DEPTH - 1);
        self.dhead ^= 1;
    }

    /// Copy the last accepted values into the present level (at the start
    /// of a transient, so that the `t = 0` outputs read the initial state).
    pub(crate) fn seed_present(&mut self) {
        let (l0, l1, d0, d1) = (self.lv(0), self.lv(1), self.dlv(0), self.dlv(1));
        let src = self.q[l1].clone();
        self.q[l0].copy_from_slice(&src);
        let src = self.qd[d1].clone();
        self.qd[d0].copy_from_slice(&src);
    }

    /// Estimate the local truncation error of every state for the step just
    /// computed and return `(ratio, state)`: the largest `LTE / tolerance`
    /// and the state that gave it. `times` holds `tₙ₊₁, tₙ, tₙ₋₁, tₙ₋₂`,
    /// `valid` how many of them carry a usable history.
    pub(crate) fn lte_ratio(
        &self,
        c: &Coeffs,
        times: &[f64; DEPTH],
        valid: usize,
        reltol: f64,
    ) -> Option<(f64, usize)> {
        let p = c.order;
        if p == 0 || valid < p + 2 || self.decls.is_empty() {
            return None;
        }
        let h = times[0] - times[1];
        let hp1 = h.powi(p as i32 + 1);
        let mut worst = (0.0f64, 0usize);
        for (i, d) in self.decls.iter().enumerate() {
            let qs: [f64; DEPTH] = std::array::from_fn(|l| self.q[self.lv(l)][i]);
            let dd = divided_difference(&qs[..p + 2], &times[..p + 2]);
            let err = (c.lte_k * hp1 * dd).abs();
            let scale = qs[0].abs().max(qs[1].abs());
            // Tolerance on q, and on the flow q̇ integrated over the step.
            let qd = self
                .qdot(StateId(i as u32), 0)
                .abs()
                .max(self.qdot(StateId(i as u32), 1).abs());
            let tol = reltol * scale.max(h * qd) + d.abstol;
            let r = err / tol;
            if r > worst.0 {
                worst = (r, i);
            }
        }
        Some(worst)
    }
}

/// Highest-order divided difference of `q` over the points `t`.
fn divided_difference(q: &[f64], t: &[f64]) -> f64 {
    let n = q.len();
    let mut d = [0.0f64; DEPTH];
    d[..n].copy_from_slice(q);
    for k in 1..n {
        for i in 0..n - k {
            d[i] = (d[i] - d[i + 1]) / (t[i] - t[i + k]);
        }
    }
    d[0]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn exact_derivative(method: Method, order: usize) {
        // A formula of order p differentiates polynomials of degree p exactly
        // (trapezoidal needs the exact previous derivative for that).
        let (h, hp) = (0.1, 0.07);
        let (t1, t0, tm) = (1.0 + h, 1.0, 1.0 - hp);
        let f = |t: f64| 3.0 + 2.0 * t + if order == 2 { 0.5 * t * t } else { 0.0 };
        let fd = |t: f64| 2.0 + if order == 2 { t } else { 0.0 };
        let c = Coeffs::new(method, order, h, hp);
        let got = c.a[0] * f(t1) + c.a[1] * f(t0) + c.a[2] * f(tm) + c.b1 * fd(t0);
        assert!(
            (got - fd(t1)).abs() < 1e-9,
            "{method} order {order}: {got} vs {}",
            fd(t1)
        );
    }

    #[test]
    fn formulas_are_exact_on_polynomials_of_their_order() {
        exact_derivative(Method::BackwardEuler, 1);
        exact_derivative(Method::Trapezoidal, 2);
        exact_derivative(Method::Gear2, 2);
        exact_derivative(Method::Gear2, 1);
    }

    #[test]
    fn divided_difference_of_cubic_is_its_leading_coefficient() {
        let t = [0.3, 0.2, 0.05, -0.1];
        let q: Vec<f64> = t.iter().map(|&x| 2.0 * x * x * x - x + 1.0).collect();
        assert!((divided_difference(&q, &t) - 2.0).abs() < 1e-9);
    }

    #[test]
    fn rotation_keeps_history() {
        let mut s = StateStore::new();
        let id = s.declare(0, "q", 1e-12);
        let c = Coeffs::new(Method::BackwardEuler, 1, 1.0, 1.0);
        for k in 1..=3 {
            s.integrate(&c, id, k as f64);
            s.rotate();
        }
        assert_eq!(s.q(id, 1), 3.0);
        assert_eq!(s.q(id, 2), 2.0);
        assert_eq!(s.q(id, 3), 1.0);
        assert_eq!(s.qdot(id, 1), 1.0);
    }
}
