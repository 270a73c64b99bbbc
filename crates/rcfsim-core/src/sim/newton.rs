//! Newton–Raphson on the assembled system, and its convergence test.
//!
//! One iteration: zero `G` (when it must be rewritten) and `b`, load every
//! component, factor (only when `G` may have changed), solve `G·x = b`,
//! check the solution is finite, test convergence. The [`Newton`] owns the
//! linear system (pattern, values, right-hand side, solver) and remembers
//! which matrix its factorisation belongs to, so that a linear circuit at an
//! unchanged step only solves.

use crate::component::{Load, Mode};
use crate::error::SimError;
use crate::group::Components;
use crate::integrate::Coeffs;
use crate::linsolve::{FactorError, LinearSolver};
use crate::matrix::{Pattern, Unknown};
use crate::sim::{Options, Solution, Stats, UnknownInfo};

/// Conductance that holds a `.ic` node at its value during the DC
/// operating point: `G_IC·(v − v_ic)` dwarfs every physical conductance.
const G_IC: f64 = 1e10;

/// What one Newton solve is for.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Point {
    /// The analysis.
    pub mode: Mode,
    /// The step's integration formula ([`Coeffs::DC`] outside a step).
    pub coeffs: Coeffs,
    /// Time of the solution sought.
    pub time: f64,
    /// Time of the last accepted point.
    pub time_prev: f64,
    /// Scale of the independent sources (source stepping; else 1).
    pub source_factor: f64,
    /// Conductance from every physical across unknown to the reference.
    pub gmin: f64,
    /// Components lift their output limits ([`Load::limits_relaxed`]).
    pub relax_limits: bool,
    /// Iteration limit.
    pub max_iter: usize,
}

impl Point {
    /// The DC operating point at `gmin` and `source_factor`.
    pub fn dc(source_factor: f64, gmin: f64, max_iter: usize) -> Self {
        Point {
            mode: Mode::Dc,
            coeffs: Coeffs::DC,
            time: 0.0,
            time_prev: 0.0,
            source_factor,
            gmin,
            relax_limits: false,
            max_iter,
        }
    }
    /// A transient step from `time_prev` to `time`.
    pub fn step(coeffs: Coeffs, time: f64, time_prev: f64, max_iter: usize) -> Self {
        Point {
            mode: Mode::Tran,
            coeffs,
            time,
            time_prev,
            source_factor: 1.0,
            gmin: 0.0,
            relax_limits: false,
            max_iter,
        }
    }
}

/// Why a Newton solve failed (turned into a [`SimError`] by [`Fail::into_error`]).
#[derive(Debug)]
pub(crate) enum Fail {
    /// The factorisation found a zero pivot (in this column, if known).
    Singular(Option<usize>),
    /// The solution holds a NaN or an infinity (first at this unknown).
    NonFinite(usize),
    /// No convergence within the iteration limit.
    NoConv {
        /// The unknown farthest outside its tolerance.
        worst: usize,
        /// The component whose own test failed, if that was the reason.
        component: Option<usize>,
        /// Iterations done.
        iterations: usize,
    },
    /// A component's load failed.
    Component(usize, String),
}

impl Fail {
    /// The error for a failure at `time`, naming unknowns and components.
    pub fn into_error(self, time: f64, unknowns: &[UnknownInfo], comps: &Components) -> SimError {
        let label = |i: usize| unknowns[i].label();
        match self {
            Fail::Singular(col) => SimError::Singular {
                time,
                unknown: col.map(label).unwrap_or_else(|| "an unidentified unknown".into()),
            },
            Fail::NonFinite(i) => SimError::NonFinite {
                time,
                unknown: label(i),
            },
            Fail::NoConv {
                worst,
                component,
                iterations,
            } => SimError::NewtonFailed {
                time,
                iterations,
                unknown: if unknowns.is_empty() { "-".into() } else { label(worst) },
                component: component.map(|c| comps.get(c).name().to_string()),
            },
            Fail::Component(c, message) => SimError::Component {
                time,
                component: comps.get(c).name().to_string(),
                message,
            },
        }
    }
}

/// Which matrix a factorisation belongs to: a linear circuit's `G` changes
/// only with the mode, the step's `a₀`, gmin and the discrete state.
#[derive(Clone, Copy, PartialEq)]
struct FactorKey {
    mode: Mode,
    a0: u64,
    gmin: u64,
    generation: u64,
}

/// Newton's test per unknown: `|new − old| ≤ reltol·max(|new|, |old|) +
/// abstol`. Returns whether every unknown passes, and the one farthest
/// outside its tolerance (index 0 when none is outside).
#[inline]
pub(crate) fn within_tolerance(new: &[f64], old: &[f64], abstol: &[f64], reltol: f64) -> (bool, usize) {
    let mut conv = true;
    let mut worst = (0.0f64, 0usize);
    for (i, ((&new, &old), &abstol)) in new.iter().zip(old).zip(abstol).enumerate() {
        let tol = reltol * new.abs().max(old.abs()) + abstol;
        let r = (new - old).abs() / tol;
        if r > 1.0 {
            conv = false;
        }
        if r > worst.0 {
            worst = (r, i);
        }
    }
    (conv, worst.1)
}

/// `Σ v·0` over `v`: 0 when every value is finite, NaN otherwise (a sum in
/// eight independent lanes, which vectorises).
pub(super) fn all_finite_probe(v: &[f64]) -> f64 {
    let mut acc = [0.0f64; 8];
    let mut chunks = v.chunks_exact(8);
    for c in &mut chunks {
        for k in 0..8 {
            acc[k] += c[k] * 0.0;
        }
    }
    let tail: f64 = chunks.remainder().iter().map(|x| x * 0.0).sum();
    acc.iter().sum::<f64>() + tail
}

/// A NaN or an infinity in a solution is a failure at its first unknown.
/// (`v·0` is 0 for a finite `v` and NaN otherwise: searched only when the
/// probe is not finite.)
fn check_finite(x: &[f64]) -> Result<(), Fail> {
    if all_finite_probe(x).is_finite() {
        return Ok(());
    }
    Err(Fail::NonFinite(x.iter().position(|v| !v.is_finite()).unwrap_or(0)))
}

/// The linear system and Newton's loop over it.
pub(crate) struct Newton {
    pub(crate) pattern: Pattern,
    solver: Box<dyn LinearSolver>,
    /// Matrix values (laid out as `pattern`, one trash entry at the end).
    pub(crate) values: Vec<f64>,
    /// Right-hand side, then the solution (one trash entry for ground).
    rhs: Vec<f64>,
    /// Absolute tolerance per unknown.
    abstol: Vec<f64>,
    /// Diagonal positions of the physical across unknowns (gmin goes there).
    across_diag: Vec<usize>,
    /// Some component is nonlinear: iterate to convergence.
    pub(crate) nonlinear: bool,
    /// Owners of states that are not linear in the unknowns (reloaded at
    /// the solution so their states match it).
    state_owners: Vec<usize>,
    factor_key: Option<FactorKey>,
    /// Bumped whenever a discrete state changes (a factorisation of an
    /// earlier generation is stale).
    generation: u64,
    /// `.ic` node values, held during the DC operating point.
    pub(crate) node_ic: Vec<(Unknown, f64)>,
    /// The chord step's residual `b − G·x`, then its correction.
    work: Vec<f64>,
    /// The contraction rate the chord last measured with the present
    /// factors (None after a factorisation, until measured again).
    chord_rate: Option<f64>,
}

/// A chord iteration continues while its corrections shrink at least this
/// fast (the estimated contraction rate); at a slower rate it stops and
/// the matrix is refactored at the present iterate.
const CHORD_RATE: f64 = 0.5;
/// The chord's estimated remaining error, as a fraction of the Newton
/// tolerance, below which a converged chord iterate is accepted.
const CHORD_ERROR: f64 = 1e-3;
/// Chord iterations in one solve before the matrix is refactored anyway.
const CHORD_MAX: usize = 4;

impl Newton {
    pub(crate) fn new(
        pattern: Pattern,
        solver: Box<dyn LinearSolver>,
        abstol: Vec<f64>,
        across_diag: Vec<usize>,
        nonlinear: bool,
        state_owners: Vec<usize>,
    ) -> Self {
        let n = abstol.len();
        Newton {
            values: vec![0.0; pattern.nnz() + 1],
            rhs: vec![0.0; n + 1],
            pattern,
            solver,
            abstol,
            across_diag,
            nonlinear,
            state_owners,
            factor_key: None,
            generation: 0,
            node_ic: Vec::new(),
            work: vec![0.0; n],
            chord_rate: None,
        }
    }

    /// The linear solver's name.
    pub(crate) fn solver_name(&self) -> &'static str {
        self.solver.name()
    }

    /// Forget the factorisation (options or the starting state changed).
    pub(crate) fn forget_factorisation(&mut self) {
        self.factor_key = None;
        self.chord_rate = None;
    }

    /// A discrete state changed (switch, region): `G` of a linear circuit
    /// is no longer the one factored.
    pub(crate) fn discrete_state_changed(&mut self) {
        self.generation += 1;
        self.chord_rate = None;
    }

    /// Load `G` (when `want_matrix`) and `b` at the present iterate, from
    /// every component or only those in `only`. Returns whether a component
    /// flagged the iterate as not converged.
    pub(crate) fn load(
        &mut self,
        comps: &mut Components,
        sol: &mut Solution,
        p: &Point,
        iteration: usize,
        want_matrix: bool,
        only: Option<&[usize]>,
    ) -> Result<bool, Fail> {
        if want_matrix {
            self.values.fill(0.0);
        }
        self.rhs.fill(0.0);
        let mut l = Load {
            n: sol.n,
            x: &sol.x,
            x_prev: &sol.x_prev,
            values: &mut self.values,
            slot_pos: &self.pattern.slot_pos,
            rhs: &mut self.rhs,
            store: &mut sol.store,
            coeffs: p.coeffs,
            time: p.time,
            time_prev: p.time_prev,
            mode: p.mode,
            source_factor: p.source_factor,
            relax_limits: p.relax_limits,
            iteration,
            want_matrix,
            noncon: false,
        };
        match only {
            Some(list) => {
                for &i in list {
                    comps.get_mut(i).load(&mut l).map_err(|e| Fail::Component(i, e.0))?;
                }
            }
            None => {
                // With the factorisation reused in a time step, storage
                // elements' history currents come from the state store and
                // components that add nothing else to `b` are skipped.
                let rhs_only = !want_matrix && p.mode == Mode::Tran;
                comps
                    .load_all(&mut l, rhs_only)
                    .map_err(|(i, e)| Fail::Component(i, e.0))?;
                if rhs_only {
                    l.store.add_storage_rhs(&p.coeffs, l.rhs);
                }
            }
        }
        let noncon = l.noncon;
        if want_matrix && p.gmin > 0.0 {
            for &q in &self.across_diag {
                self.values[q] += p.gmin;
            }
        }
        if p.mode == Mode::Dc && !self.node_ic.is_empty() {
            for &(u, v) in &self.node_ic {
                let i = u.0 as usize;
                if want_matrix {
                    self.values[self.pattern.diag_pos[i]] += G_IC;
                }
                self.rhs[i] += G_IC * v;
            }
        }
        Ok(noncon)
    }

    /// Solve for the point `p`, starting from `sol.x`; the solution is left
    /// in `sol.x` and the states refreshed to it. Returns the iterations.
    ///
    /// A nonlinear transient step first tries the factors it already has
    /// (the chord method, as DASSL and IDA reuse their iteration matrix):
    /// the correction `δ = G_old⁻¹·(b − G·x)` from the residual of the
    /// matrix loaded at `x`. It goes on while the corrections contract at a
    /// rate below [`CHORD_RATE`], and an iterate is accepted by the same
    /// per-unknown test as a Newton update when the error it leaves,
    /// `rate/(1 − rate)·|δ|`, is below [`CHORD_ERROR`] of the tolerance;
    /// otherwise the matrix loaded at the present iterate is factored and
    /// Newton goes on from there. The first correction of a step (from the
    /// step driver's predicted iterate) takes the rate these factors last
    /// showed, so a step can end after one correction, as DASSL's and IDA's
    /// do; after a factorisation or a discrete change there is no rate until
    /// one is measured.
    pub(crate) fn solve(
        &mut self,
        comps: &mut Components,
        sol: &mut Solution,
        p: &Point,
        opts: &Options,
        stats: &mut Stats,
    ) -> Result<usize, Fail> {
        let n = sol.n;
        let key = FactorKey {
            mode: p.mode,
            a0: p.coeffs.a[0].to_bits(),
            gmin: p.gmin.to_bits(),
            generation: self.generation,
        };
        let mut worst = 0usize;
        // Chord iterations are tried until the factors are renewed here.
        let mut chord = self.nonlinear && opts.jacobian_reuse && !opts.always_refactor && p.mode == Mode::Tran;
        let (mut chords, mut last_norm) = (0usize, f64::INFINITY);
        for iter in 0..p.max_iter.max(1) {
            let want = self.nonlinear || opts.always_refactor || self.factor_key != Some(key);
            let noncon = self.load(comps, sol, p, iter, want, None)?;
            if chord && self.factor_key == Some(key) && chords < CHORD_MAX {
                chords += 1;
                let norm = self.chord_correction(sol, opts.reltol)?;
                let rate = if last_norm > 0.0 { norm / last_norm } else { 0.0 };
                // The first correction has no rate yet: it only starts.
                if iter == 0 || rate < CHORD_RATE {
                    last_norm = norm;
                    for ((r, &x), &d) in self.rhs[..n].iter_mut().zip(&sol.x[..n]).zip(&self.work) {
                        *r = x + d;
                    }
                    // Ground's trash entry of the solution is zero.
                    self.rhs[n] = 0.0;
                    stats.solves += 1;
                    stats.newton_iterations += 1;
                    let (conv, w) = within_tolerance(&self.rhs[..n], &sol.x[..n], &self.abstol, opts.reltol);
                    worst = w;
                    std::mem::swap(&mut sol.x, &mut self.rhs);
                    // The error left after this correction, rate/(1 − rate)·|δ|,
                    // within a small part of the tolerance (Newton's, quadratic,
                    // is far inside it). The first correction has no rate of its
                    // own: it takes the one these factors last showed (DASSL's
                    // and IDA's test after their first corrector iteration).
                    let rate = if iter == 0 {
                        self.chord_rate.unwrap_or(f64::INFINITY)
                    } else {
                        self.chord_rate = Some(rate);
                        rate
                    };
                    let small = rate < CHORD_RATE && norm * rate <= CHORD_ERROR * (1.0 - rate);
                    if conv && small && !noncon && self.accept(comps, sol, p, iter, worst)? {
                        return Ok(iter + 1);
                    }
                    continue;
                }
                // Too slow: factor the matrix loaded at this iterate (its
                // right-hand side is still in `rhs`).
                chord = false;
            }
            if want {
                self.factor_key = None;
                self.chord_rate = None;
                stats.factorizations += 1;
                match self.solver.factor(&self.pattern, &self.values) {
                    Ok(()) => self.factor_key = Some(key),
                    Err(FactorError::Singular { column }) => return Err(Fail::Singular(column)),
                    Err(FactorError::Backend) => return Err(Fail::Singular(None)),
                }
                chord = false;
            }
            self.rhs[n] = 0.0;
            self.solver.solve(&mut self.rhs[..n]);
            stats.solves += 1;
            stats.newton_iterations += 1;
            check_finite(&self.rhs[..n])?;
            if !self.nonlinear {
                std::mem::swap(&mut sol.x, &mut self.rhs);
                self.refresh(comps, sol, p)?;
                return Ok(iter + 1);
            }
            let (conv, w) = within_tolerance(&self.rhs[..n], &sol.x[..n], &self.abstol, opts.reltol);
            worst = w;
            std::mem::swap(&mut sol.x, &mut self.rhs);
            if conv && !noncon && iter > 0 && self.accept(comps, sol, p, iter, worst)? {
                return Ok(iter + 1);
            }
        }
        Err(Fail::NoConv {
            worst,
            component: None,
            iterations: p.max_iter,
        })
    }

    /// The chord correction `δ = G_old⁻¹·(b − G·x)` into `work`, from the
    /// matrix and right-hand side just loaded at `x` and the factors of an
    /// earlier matrix; returns `max |δᵢ|/tolᵢ` (the weighted norm the
    /// contraction rate is measured in).
    fn chord_correction(&mut self, sol: &Solution, reltol: f64) -> Result<f64, Fail> {
        let n = sol.n;
        let (x, r) = (&sol.x[..n], &mut self.work[..n]);
        r.copy_from_slice(&self.rhs[..n]);
        let pat = &self.pattern;
        for (j, &xj) in x.iter().enumerate() {
            for k in pat.col_ptr[j]..pat.col_ptr[j + 1] {
                r[pat.row_idx[k]] -= self.values[k] * xj;
            }
        }
        self.solver.solve(r);
        check_finite(r)?;
        Ok(r.iter()
            .zip(x)
            .zip(&self.abstol)
            .fold(0.0f64, |m, ((d, x), a)| m.max(d.abs() / (reltol * x.abs() + a))))
    }

    /// After a converged update: every component's own test; on success the
    /// states are brought to the solution. False to iterate on.
    fn accept(
        &mut self,
        comps: &mut Components,
        sol: &mut Solution,
        p: &Point,
        iter: usize,
        worst: usize,
    ) -> Result<bool, Fail> {
        let v = sol.view(p.time, p.time_prev, p.mode);
        if let Some(ci) = comps.iter().position(|c| !c.converged(&v)) {
            if iter + 1 == p.max_iter {
                return Err(Fail::NoConv {
                    worst,
                    component: Some(ci),
                    iterations: iter + 1,
                });
            }
            return Ok(false);
        }
        self.refresh(comps, sol, p)?;
        Ok(true)
    }

    /// Bring every state to the converged solution: linear states are
    /// recomputed from it directly; the owners of other states reload
    /// without matrix at the solution (their right-hand side is discarded),
    /// so no state lags behind by one Newton iterate.
    fn refresh(&mut self, comps: &mut Components, sol: &mut Solution, p: &Point) -> Result<(), Fail> {
        sol.store.refresh_linear(&p.coeffs, &sol.x);
        if !self.state_owners.is_empty() {
            let owners = std::mem::take(&mut self.state_owners);
            let p = Point { gmin: 0.0, ..*p };
            let r = self.load(comps, sol, &p, usize::MAX, false, Some(&owners));
            self.state_owners = owners;
            r?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::Method;
    use crate::record::MemorySink;
    use crate::sim::testkit::{Capacitor, Cubic, CurrentSource, Resistor, StepSource};
    use crate::sim::TranSpec;
    use crate::Circuit;

    /// A step into `C ∥ k·(v³ + v)` through `R` (τ = RC = 1 ms; the cubic's
    /// conductance doubles `1/R` near 1 V): the output and the counts.
    fn cubic_rc(method: Method, reuse: bool) -> (Vec<f64>, Stats) {
        let mut c = Circuit::new();
        c.add(StepSource::new("v1", 2.0, 1e-4), &["in", "0"]).unwrap();
        c.add(Resistor::new("r1", 10.0), &["in", "a"]).unwrap();
        c.add(Capacitor::new("c1", 1e-4), &["a", "0"]).unwrap();
        c.add(Cubic::new("b1", 0.05), &["a", "0"]).unwrap();
        let opts = Options {
            method,
            jacobian_reuse: reuse,
            ..Options::default()
        };
        let mut sim = c.build(opts).unwrap();
        let cols = vec![sim.node_column("a").unwrap()];
        let mut sink = MemorySink::default();
        let stats = sim.tran(&TranSpec::fixed(1e-5, 5e-3), &cols, &mut sink).unwrap();
        (sink.data, stats)
    }

    /// Reused factors (the chord method) solve each step to Newton's
    /// tolerance, as fresh factors do: the two runs agree within
    /// `reltol·|v| + vntol` everywhere (what either claims of its error),
    /// for every method; the chord factors at a small fraction of the
    /// steps (the source's step and the first steps), fresh Newton at
    /// every iteration; the chord accepts its first correction of the
    /// predicted iterate in most steps (under 1.2 iterations a step).
    #[test]
    fn reused_factors_solve_to_newtons_tolerance() {
        for method in [Method::BackwardEuler, Method::Trapezoidal, Method::Gear2] {
            let (chord, cs) = cubic_rc(method, true);
            let (fresh, fs) = cubic_rc(method, false);
            assert_eq!(chord.len(), fresh.len());
            assert!(fresh[fresh.len() - 1] > 0.5, "the cubic is in its nonlinear range");
            for (k, (a, b)) in chord.iter().zip(&fresh).enumerate() {
                assert!((a - b).abs() <= 1e-3 * b.abs() + 1e-6, "{method:?} row {k}: {a} vs {b}");
            }
            assert_eq!(
                fs.factorizations, fs.newton_iterations,
                "{method:?}: fresh factors every iteration"
            );
            assert!(
                cs.factorizations * 10 < cs.accepted,
                "{method:?}: {} factorisations in {} steps",
                cs.factorizations,
                cs.accepted
            );
            // From the predicted iterate one correction is accepted in most
            // steps (1.03 a step when this was written), fresh Newton's two.
            assert!(
                cs.newton_iterations * 10 < cs.accepted * 12,
                "{method:?}: {} chord iterations in {} steps",
                cs.newton_iterations,
                cs.accepted
            );
        }
    }

    /// The test against a hand-computed case: the worst unknown is the
    /// one with the largest ratio of change to tolerance, and a change of
    /// exactly the tolerance still passes.
    #[test]
    fn tolerance_test_per_unknown() {
        let abstol = [1e-6, 1e-6, 1e-12];
        // Unknown 0: tolerance 1e-3·2 + 1e-6; change 1e-3 (ratio ≈ 0.5).
        // Unknown 2: tolerance 1e-3·1e-9 + 1e-12; change 1e-11 (ratio ≈ 5).
        let (conv, worst) = within_tolerance(&[2.0, 1.0, 1e-9], &[1.999, 1.0, 1.01e-9], &abstol, 1e-3);
        assert!(!conv);
        assert_eq!(worst, 2);
        // A change of half the tolerance passes everywhere.
        let tol0 = 1e-3 * 4.0 + 1e-6;
        let (conv, _) = within_tolerance(&[4.0], &[4.0 - 0.5 * tol0], &abstol[..1], 1e-3);
        assert!(conv);
        let (conv, _) = within_tolerance(&[4.0], &[4.0 - 1.01 * tol0], &abstol[..1], 1e-3);
        assert!(!conv);
    }

    /// Newton on `k·(v³ + v) + g·v = I` (a cubic conductance fed by a
    /// current source, with a 1 MΩ leak): the root is found to Newton's tolerance, and in
    /// few iterations (quadratic convergence near the root).
    #[test]
    fn newton_finds_the_root_of_a_cubic() {
        let (k, i0, g) = (2.0, 16.0, 1e-6);
        let mut c = Circuit::new();
        c.add(Cubic::new("b1", k), &["a", "0"]).unwrap();
        c.add(CurrentSource::new("i1", i0), &["0", "a"]).unwrap();
        c.add(Resistor::new("r1", 1.0 / g), &["a", "0"]).unwrap();
        let mut sim = c.build(Options::default()).unwrap();
        sim.op().unwrap();
        // Root of k·(v³ + v) + g·v = I by bisection on [0, 3].
        let (mut lo, mut hi) = (0.0f64, 3.0f64);
        for _ in 0..200 {
            let m = 0.5 * (lo + hi);
            if k * (m * m * m + m) + g * m > i0 {
                hi = m;
            } else {
                lo = m;
            }
        }
        let v = sim.node_value("a").unwrap();
        // The last Newton update was within reltol·|v| + vntol; with
        // quadratic convergence the error is far below that.
        assert!((v - lo).abs() < 1e-3 * lo.abs() * 1e-2, "v = {v}, root {lo}");
        let it = sim.stats().newton_iterations;
        assert!((3..=12).contains(&it), "{it} iterations");
    }

    /// A linear circuit is solved once: two resistors in parallel fed by a
    /// current source, `v = I/(1/R₁ + 1/R₂ + gmin)` (gmin to ground at the
    /// operating point), in one iteration and one factorisation.
    #[test]
    fn linear_circuit_in_one_iteration() {
        let mut c = Circuit::new();
        c.add(CurrentSource::new("i1", 1e-3), &["0", "a"]).unwrap();
        c.add(Resistor::new("r1", 1e3), &["a", "0"]).unwrap();
        c.add(Resistor::new("r2", 3e3), &["a", "0"]).unwrap();
        let mut sim = c.build(Options::default()).unwrap();
        sim.op().unwrap();
        let v = sim.node_value("a").unwrap();
        let want = 1e-3 / (1e-3 + 1.0 / 3e3 + Options::default().gmin);
        assert!((v - want).abs() < 1e-15, "{v} vs {want}");
        assert_eq!(sim.stats().newton_iterations, 1);
        assert_eq!(sim.stats().factorizations, 1);
    }
}
