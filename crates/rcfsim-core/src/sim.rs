//! The simulator: Newton–Raphson, the DC operating point and the transient
//! driver.
//!
//! One step from `tₙ` to `tₙ₊₁`:
//! 1. pick the target time (the step, cut to land on breakpoints and output
//!    times; in adaptive mode, the step the truncation error allows);
//! 2. integration coefficients for the step ([`Coeffs`]): backward Euler for
//!    the first step after a discontinuity, then the method's own order;
//! 3. Newton: zero `G` and `b`, load every component, factor if `G` changed
//!    (for a linear circuit at a fixed step: never after the first time),
//!    solve, test convergence per unknown and per component;
//! 4. events: if a component reports a region change inside the step, the
//!    step is redone to end on it;
//! 5. truncation error (adaptive): reject and shrink, or accept and propose
//!    the next step;
//! 6. accept: record outputs, components commit, states rotate.

use crate::component::{Accept, Component, Load, Mode, View};
use crate::domain::{Nature, Variable};
use crate::error::SimError;
use crate::group::Components;
use crate::integrate::{Coeffs, Method, StateStore};
use crate::linsolve::{FactorError, LinearSolver, SolverKind};
use crate::matrix::{is_ground, Pattern, Unknown};
use crate::record::{eval, Column, Probe, Sink};

/// Solver options (SPICE's `.options`).
#[derive(Debug, Clone)]
pub struct Options {
    /// Integration method.
    pub method: Method,
    /// Relative tolerance (Newton and truncation error).
    pub reltol: f64,
    /// Override of the electrical across tolerance (SPICE `vntol`).
    pub vntol: Option<f64>,
    /// Override of the electrical through tolerance (SPICE `abstol`).
    pub abstol: Option<f64>,
    /// Conductance from every physical across unknown to the reference
    /// during the DC operating point (keeps capacitor-only nodes defined).
    /// Signal nodes get none: their rows are block equations, not KCL.
    pub gmin: f64,
    /// Newton iteration limit for the DC operating point (SPICE `itl1`).
    pub itl_dc: usize,
    /// Newton iteration limit per time step (SPICE `itl4`).
    pub itl_tran: usize,
    /// Linear solver.
    pub solver: SolverKind,
    /// Critical damping adjustment: after a discontinuity, two half steps of
    /// backward Euler, then the method again.
    pub damping: bool,
    /// Truncation-error tolerance factor (SPICE `trtol`): the estimate is
    /// divided by it before it is compared with the tolerance.
    pub trtol: f64,
    /// Smallest step; default `1e-9 ×` the nominal step.
    pub hmin: Option<f64>,
    /// How close (as a fraction of the nominal step) a step must end to a
    /// located event.
    pub event_tol: f64,
    /// Keep the energy ledger (∫ supplied and dissipated power, stored energy).
    pub energy: bool,
    /// Refactor the matrix at every Newton iteration even when it did not
    /// change (for benchmarks and for checking the reuse logic).
    pub always_refactor: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            method: Method::Trapezoidal,
            reltol: 1e-3,
            vntol: None,
            abstol: None,
            gmin: 1e-12,
            itl_dc: 100,
            itl_tran: 20,
            solver: SolverKind::Auto,
            damping: false,
            trtol: 1.0,
            hmin: None,
            event_tol: 1e-6,
            energy: false,
            always_refactor: false,
        }
    }
}

/// How the transient steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Stepping {
    /// At the fixed step (cut only to land on breakpoints and events).
    #[default]
    Fixed,
    /// Controlled by the local truncation error, up to the maximum step.
    Adaptive,
}

/// A transient analysis (SPICE `.tran TSTEP TSTOP [TSTART [TMAX]] [UIC]`).
#[derive(Debug, Clone)]
pub struct TranSpec {
    /// Output interval, and the step in fixed stepping.
    pub step: f64,
    /// End time.
    pub stop: f64,
    /// First output time.
    pub start: f64,
    /// Largest internal step.
    pub max_step: Option<f64>,
    /// Skip the operating point; start from the initial conditions.
    pub uic: bool,
    /// Fixed or adaptive.
    pub stepping: Stepping,
}

impl TranSpec {
    /// The nominal internal step of fixed stepping: `step`, or `TMAX` when
    /// that is smaller.
    fn nominal_step(&self) -> f64 {
        self.max_step.map_or(self.step, |m| m.min(self.step))
    }
    /// Fixed stepping at `step` to `stop`.
    pub fn fixed(step: f64, stop: f64) -> Self {
        TranSpec {
            step,
            stop,
            start: 0.0,
            max_step: None,
            uic: false,
            stepping: Stepping::Fixed,
        }
    }
    /// Adaptive stepping with output every `step` and at most `max_step`.
    pub fn adaptive(step: f64, stop: f64, max_step: f64) -> Self {
        TranSpec {
            step,
            stop,
            start: 0.0,
            max_step: Some(max_step),
            uic: false,
            stepping: Stepping::Adaptive,
        }
    }
    /// Start from initial conditions.
    pub fn uic(mut self) -> Self {
        self.uic = true;
        self
    }
}

/// Run statistics.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Stats {
    /// Accepted steps.
    pub accepted: usize,
    /// Steps rejected by the truncation-error test.
    pub rejected_lte: usize,
    /// Steps rejected because Newton failed.
    pub rejected_newton: usize,
    /// Steps redone to land on an event.
    pub rejected_event: usize,
    /// Newton iterations.
    pub newton_iterations: usize,
    /// Numeric factorisations.
    pub factorizations: usize,
    /// Triangular solves.
    pub solves: usize,
    /// Breakpoints landed on.
    pub breakpoints: usize,
    /// Discrete events (discontinuities reported by components).
    pub events: usize,
    /// Smallest accepted step.
    pub min_step: f64,
    /// Largest accepted step.
    pub max_step: f64,
}

/// `Σ v·0` over `v`: 0 when every value is finite, NaN otherwise.
fn all_finite_probe(v: &[f64]) -> f64 {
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

/// What the driver does with a step after looking for events in it.
enum EventRedo {
    /// No event inside: keep it.
    Accept,
    /// Redo it to end at this time, just past the event.
    To(f64),
    /// Redo it as it was, from the state switched at its start.
    Same,
}

/// The energy ledger of a run (with [`Options::energy`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Ledger {
    /// ∫ supplied power dt (J).
    pub supplied: f64,
    /// ∫ dissipated power dt (J).
    pub dissipated: f64,
    /// Stored energy at the start (J).
    pub stored_start: f64,
    /// Stored energy now (J).
    pub stored: f64,
    /// The same four terms per component, in the circuit's order; the
    /// totals above are their sums.
    pub components: Vec<ComponentEnergy>,
}

/// One component's terms of the [`Ledger`] (J).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ComponentEnergy {
    /// ∫ supplied power dt.
    pub supplied: f64,
    /// ∫ dissipated power dt.
    pub dissipated: f64,
    /// Stored energy at the start.
    pub stored_start: f64,
    /// Stored energy now.
    pub stored: f64,
    /// Supplied and dissipated power at the last accepted point (W), for
    /// the trapezoidal sums.
    power: (f64, f64),
}

impl Ledger {
    /// `supplied − dissipated − Δstored`, relative to the largest term.
    pub fn closure_error(&self) -> f64 {
        let d = self.stored - self.stored_start;
        let scale = self
            .supplied
            .abs()
            .max(self.dissipated.abs())
            .max(d.abs())
            .max(f64::MIN_POSITIVE);
        (self.supplied - self.dissipated - d) / scale
    }
}

/// What an unknown is.
#[derive(Debug, Clone, PartialEq)]
pub enum UnknownKind {
    /// A node (index into the circuit's nodes).
    Node(usize),
    /// Internal unknown `k` of component `c`.
    Internal(usize, usize),
}

/// Description of one unknown, for messages and outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct UnknownInfo {
    /// Human label (`node 'out'`).
    pub label: String,
    /// Plain name (`out`, `l1.i`).
    pub name: String,
    /// Nature.
    pub nature: Nature,
    /// Kind.
    pub kind: UnknownKind,
}

/// A summary of an elaborated system.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Unknowns.
    pub unknowns: usize,
    /// Structural non-zeros.
    pub nonzeros: usize,
    /// Components.
    pub components: usize,
    /// Integrated states.
    pub states: usize,
    /// True when every component is linear.
    pub linear: bool,
    /// Linear solver used.
    pub solver: &'static str,
}

/// The step controller aims at this fraction of the tolerance, so that
/// few steps are rejected and the accepted ones keep a margin.
const STEP_AIM: f64 = 0.5;

enum Fail {
    Singular(Option<usize>),
    NonFinite(usize),
    NoConv {
        worst: usize,
        component: Option<usize>,
        iterations: usize,
    },
    Component(usize, String),
}

#[derive(Clone, Copy, PartialEq)]
struct FactorKey {
    mode: Mode,
    a0: u64,
    gmin: u64,
    generation: u64,
}

/// An elaborated circuit, ready to analyse.
pub struct Simulator {
    comps: Components,
    unknowns: Vec<UnknownInfo>,
    pattern: Pattern,
    solver: Box<dyn LinearSolver>,
    store: StateStore,
    opts: Options,
    n: usize,
    abstol: Vec<f64>,
    across_diag: Vec<usize>,
    values: Vec<f64>,
    rhs: Vec<f64>,
    x: Vec<f64>,
    x_prev: Vec<f64>,
    nonlinear: bool,
    bp_comps: Vec<usize>,
    ev_comps: Vec<usize>,
    state_owners: Vec<usize>,
    accept_comps: Vec<usize>,
    max_step_comps: Vec<usize>,
    factor_key: Option<FactorKey>,
    generation: u64,
    stats: Stats,
    time: f64,
    times: [f64; 4],
    depth: usize,
    h_last: f64,
    node_ic: Vec<(Unknown, f64)>,
    ledger: Ledger,
    probe_buf: Vec<f64>,
    probe_hist: [Vec<f64>; 3],
    probe_hist_t: [f64; 3],
    probe_hist_len: usize,
}

impl Simulator {
    pub(crate) fn new(
        comps: Components,
        unknowns: Vec<UnknownInfo>,
        pattern: Pattern,
        solver: Box<dyn LinearSolver>,
        store: StateStore,
        opts: Options,
    ) -> Self {
        let n = unknowns.len();
        let abstol = unknowns
            .iter()
            .map(|u| {
                use crate::domain::Domain::Electrical;
                match (u.nature.domain, u.nature.variable) {
                    (Electrical, Variable::Across) => opts.vntol.unwrap_or(u.nature.abstol()),
                    (Electrical, Variable::Through) => opts.abstol.unwrap_or(u.nature.abstol()),
                    _ => u.nature.abstol(),
                }
            })
            .collect();
        let across_diag = unknowns
            .iter()
            .enumerate()
            .filter(|(_, u)| u.nature.variable == Variable::Across && u.nature.domain != crate::domain::Domain::Signal)
            .map(|(i, _)| pattern.diag_pos[i])
            .collect();
        let nonlinear = comps.iter().any(|c| !c.is_linear());
        let which = |f: &dyn Fn(&dyn Component) -> bool| -> Vec<usize> {
            (0..comps.len()).filter(|&i| f(comps.get(i))).collect()
        };
        let bp_comps = which(&|c| c.has_breakpoints());
        let ev_comps = which(&|c| c.has_events());
        let accept_comps = which(&|c| c.has_accept());
        let max_step_comps = which(&|c| c.has_max_step());
        let state_owners = store.general_owners();
        let nnz = pattern.nnz();
        Simulator {
            comps,
            unknowns,
            solver,
            store,
            opts,
            n,
            abstol,
            across_diag,
            values: vec![0.0; nnz + 1],
            rhs: vec![0.0; n + 1],
            x: vec![0.0; n + 1],
            x_prev: vec![0.0; n + 1],
            nonlinear,
            bp_comps,
            ev_comps,
            state_owners,
            accept_comps,
            max_step_comps,
            factor_key: None,
            generation: 0,
            stats: Stats::default(),
            time: 0.0,
            times: [0.0; 4],
            depth: 1,
            h_last: 0.0,
            node_ic: Vec::new(),
            ledger: Ledger::default(),
            probe_buf: Vec::new(),
            probe_hist: Default::default(),
            probe_hist_t: [0.0; 3],
            probe_hist_len: 0,
            pattern,
        }
    }

    /// Summary of the system.
    pub fn summary(&self) -> Summary {
        Summary {
            unknowns: self.n,
            nonzeros: self.pattern.nnz(),
            components: self.comps.len(),
            states: self.store.len(),
            linear: !self.nonlinear,
            solver: self.solver.name(),
        }
    }

    /// The options in force.
    pub fn options(&self) -> &Options {
        &self.opts
    }

    /// Change the options that do not alter the topology (method,
    /// tolerances, damping …). The linear solver choice is fixed at build.
    pub fn set_options(&mut self, opts: Options) {
        self.opts = opts;
        self.factor_key = None;
    }

    /// The unknowns.
    pub fn unknowns(&self) -> &[UnknownInfo] {
        &self.unknowns
    }

    /// The components.
    pub fn components(&self) -> &Components {
        &self.comps
    }

    /// The component at `index` (in the circuit's order).
    pub fn component(&self, index: usize) -> &dyn Component {
        self.comps.get(index)
    }

    /// The index of the component named `name` (case-insensitive).
    pub fn component_index(&self, name: &str) -> Option<usize> {
        self.comps.iter().position(|c| c.name().eq_ignore_ascii_case(name))
    }

    /// The unknown of node `name` (`None` for unknown names; the reference
    /// node gives [`Unknown::GROUND`]).
    pub fn node(&self, name: &str) -> Option<Unknown> {
        if is_ground(name) {
            return Some(Unknown::GROUND);
        }
        self.unknowns
            .iter()
            .position(|u| matches!(u.kind, UnknownKind::Node(_)) && u.name.eq_ignore_ascii_case(name))
            .map(|i| Unknown(i as u32))
    }

    /// Present value of an unknown.
    pub fn value(&self, u: Unknown) -> f64 {
        self.x[u.pos(self.n)]
    }

    /// Present value of node `name`.
    pub fn node_value(&self, name: &str) -> Option<f64> {
        self.node(name).map(|u| self.value(u))
    }

    /// The statistics of the last analysis.
    pub fn stats(&self) -> &Stats {
        &self.stats
    }

    /// The energy ledger of the last transient.
    pub fn ledger(&self) -> &Ledger {
        &self.ledger
    }

    /// The sparsity pattern.
    pub fn pattern(&self) -> &Pattern {
        &self.pattern
    }

    /// The matrix values of the last load (laid out as [`Simulator::pattern`]).
    pub fn matrix_values(&self) -> &[f64] {
        &self.values[..self.pattern.nnz()]
    }

    /// Set an initial condition on a node (SPICE `.ic`): held during the
    /// operating point, or the starting value with UIC.
    pub fn set_ic(&mut self, node: Unknown, value: f64) {
        if !node.is_ground() {
            self.node_ic.push((node, value));
        }
    }

    /// Resolve an output name: `v(node)`, `v(a,b)`, `i(name)`,
    /// `name.quantity`, or a bare node name.
    pub fn column(&self, spec: &str) -> Result<Column, String> {
        let s = spec.trim().to_ascii_lowercase().replace(' ', "");
        let name = s.clone();
        let inner = |p: &str| -> Option<String> {
            s.strip_prefix(p)
                .and_then(|r| r.strip_prefix('('))
                .and_then(|r| r.strip_suffix(')'))
                .map(str::to_string)
        };
        if let Some(args) = inner("v") {
            let parts: Vec<&str> = args.split(',').collect();
            let get = |n: &str| self.node(n).ok_or_else(|| format!("unknown node '{n}' in '{spec}'"));
            let probe = match parts.as_slice() {
                [a] => Probe::Unknown(get(a)?),
                [a, b] => Probe::Difference(get(a)?, get(b)?),
                _ => return Err(format!("'{spec}': v() takes one or two nodes")),
            };
            return Ok(Column { name, probe });
        }
        if let Some(c) = inner("i") {
            return self.quantity_column(&c, "i", name);
        }
        if let Some((c, q)) = s.split_once('.') {
            // A named quantity first, then an internal unknown `comp.internal`.
            let quantity = self
                .component_index(c)
                .map(|_| self.quantity_column(c, q, name.clone()));
            if let Some(Ok(col)) = quantity {
                return Ok(col);
            }
            if let Some(i) = self.unknowns.iter().position(|u| u.name == s) {
                return Ok(Column {
                    name,
                    probe: Probe::Unknown(Unknown(i as u32)),
                });
            }
            if let Some(Err(e)) = quantity {
                return Err(e);
            }
        }
        if let Some(u) = self.node(&s) {
            return Ok(Column {
                name: format!("v({s})"),
                probe: Probe::Unknown(u),
            });
        }
        Err(format!(
            "'{spec}' is neither a node, a v(...)/i(...) item nor a component quantity"
        ))
    }

    fn quantity_column(&self, comp: &str, q: &str, name: String) -> Result<Column, String> {
        let ci = self
            .component_index(comp)
            .ok_or_else(|| format!("unknown component '{comp}'"))?;
        let qs = self.comps.get(ci).quantities();
        let k = qs.iter().position(|d| d.name.eq_ignore_ascii_case(q)).ok_or_else(|| {
            format!(
                "component '{}' has no quantity '{q}' (it has: {})",
                self.comps.get(ci).name(),
                qs.iter().map(|d| d.name).collect::<Vec<_>>().join(", ")
            )
        })?;
        Ok(Column {
            name,
            probe: Probe::Quantity {
                component: ci,
                quantity: k,
            },
        })
    }

    /// One column per node (`v(NODE)`), the default output.
    pub fn all_node_columns(&self) -> Vec<Column> {
        self.unknowns
            .iter()
            .enumerate()
            .filter(|(_, u)| matches!(u.kind, UnknownKind::Node(_)))
            .map(|(i, u)| Column {
                name: format!("v({})", u.name.to_ascii_lowercase()),
                probe: Probe::Unknown(Unknown(i as u32)),
            })
            .collect()
    }

    fn view(&self) -> View<'_> {
        View {
            n: self.n,
            x: &self.x,
            x_prev: &self.x_prev,
            store: &self.store,
            time: self.time,
            time_prev: self.times[0],
            mode: Mode::Tran,
        }
    }

    /// Evaluate a column at the present solution.
    pub fn probe(&self, c: &Column) -> f64 {
        eval(&c.probe, &self.view(), &self.comps)
    }

    // ------------------------------------------------------------------
    // Newton

    #[allow(clippy::too_many_arguments)]
    fn load_all(
        &mut self,
        mode: Mode,
        coeffs: Coeffs,
        time: f64,
        time_prev: f64,
        source_factor: f64,
        iteration: usize,
        want_matrix: bool,
        gmin: f64,
        only: Option<&[usize]>,
    ) -> Result<bool, Fail> {
        if want_matrix {
            self.values.fill(0.0);
        }
        self.rhs.fill(0.0);
        let mut l = Load {
            n: self.n,
            x: &self.x,
            x_prev: &self.x_prev,
            values: &mut self.values,
            slot_pos: &self.pattern.slot_pos,
            rhs: &mut self.rhs,
            store: &mut self.store,
            coeffs,
            time,
            time_prev,
            mode,
            source_factor,
            iteration,
            want_matrix,
            noncon: false,
        };
        match only {
            Some(list) => {
                for &i in list {
                    self.comps
                        .get_mut(i)
                        .load(&mut l)
                        .map_err(|e| Fail::Component(i, e.0))?;
                }
            }
            None => {
                // With the factorisation reused in a time step, storage
                // elements' history currents come from the state store and
                // components that add nothing else to `b` are skipped.
                let rhs_only = !want_matrix && mode == Mode::Tran;
                self.comps
                    .load_all(&mut l, rhs_only)
                    .map_err(|(i, e)| Fail::Component(i, e.0))?;
                if rhs_only {
                    l.store.add_storage_rhs(&coeffs, l.rhs);
                }
            }
        }
        let noncon = l.noncon;
        if want_matrix && gmin > 0.0 {
            for &p in &self.across_diag {
                self.values[p] += gmin;
            }
        }
        if mode == Mode::Dc && !self.node_ic.is_empty() {
            const G_IC: f64 = 1e10;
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

    #[allow(clippy::too_many_arguments)]
    fn newton(
        &mut self,
        mode: Mode,
        coeffs: Coeffs,
        time: f64,
        time_prev: f64,
        max_iter: usize,
        source_factor: f64,
        gmin: f64,
    ) -> Result<usize, Fail> {
        let n = self.n;
        let key = FactorKey {
            mode,
            a0: coeffs.a[0].to_bits(),
            gmin: gmin.to_bits(),
            generation: self.generation,
        };
        let reltol = self.opts.reltol;
        let mut worst = (0.0f64, 0usize);
        for iter in 0..max_iter.max(1) {
            let want = self.nonlinear || self.opts.always_refactor || self.factor_key != Some(key);
            let noncon = self.load_all(mode, coeffs, time, time_prev, source_factor, iter, want, gmin, None)?;
            if want {
                self.factor_key = None;
                self.stats.factorizations += 1;
                match self.solver.factor(&self.pattern, &self.values) {
                    Ok(()) => self.factor_key = Some(key),
                    Err(FactorError::Singular { column }) => return Err(Fail::Singular(column)),
                    Err(FactorError::Backend) => return Err(Fail::Singular(None)),
                }
            }
            self.rhs[n] = 0.0;
            self.solver.solve(&mut self.rhs[..n]);
            self.stats.solves += 1;
            self.stats.newton_iterations += 1;
            // v·0 is 0 for a finite v and NaN otherwise: a sum in eight
            // independent lanes (it vectorises), searched only when it is
            // not finite.
            if !all_finite_probe(&self.rhs[..n]).is_finite() {
                let i = self.rhs[..n].iter().position(|v| !v.is_finite()).unwrap_or(0);
                return Err(Fail::NonFinite(i));
            }
            if !self.nonlinear {
                std::mem::swap(&mut self.x, &mut self.rhs);
                self.refresh(mode, coeffs, time, time_prev, source_factor)?;
                return Ok(iter + 1);
            }
            // Convergence: every unknown within reltol·max(|new|,|old|) + abstol.
            let mut conv = true;
            worst = (0.0, 0);
            for i in 0..n {
                let (new, old) = (self.rhs[i], self.x[i]);
                let tol = reltol * new.abs().max(old.abs()) + self.abstol[i];
                let r = (new - old).abs() / tol;
                if r > 1.0 {
                    conv = false;
                }
                if r > worst.0 {
                    worst = (r, i);
                }
            }
            std::mem::swap(&mut self.x, &mut self.rhs);
            if conv && !noncon && iter > 0 {
                let v = View {
                    n,
                    x: &self.x,
                    x_prev: &self.x_prev,
                    store: &self.store,
                    time,
                    time_prev,
                    mode,
                };
                if let Some(ci) = self.comps.iter().position(|c| !c.converged(&v)) {
                    if iter + 1 == max_iter {
                        return Err(Fail::NoConv {
                            worst: worst.1,
                            component: Some(ci),
                            iterations: iter + 1,
                        });
                    }
                    continue;
                }
                self.refresh(mode, coeffs, time, time_prev, source_factor)?;
                return Ok(iter + 1);
            }
        }
        Err(Fail::NoConv {
            worst: worst.1,
            component: None,
            iterations: max_iter,
        })
    }

    /// Bring every state to the converged solution: linear states are
    /// recomputed from it directly; the owners of other states reload
    /// without matrix at the solution (their right-hand side is discarded),
    /// so no state lags behind by one Newton iterate.
    fn refresh(&mut self, mode: Mode, coeffs: Coeffs, time: f64, time_prev: f64, sf: f64) -> Result<(), Fail> {
        self.store.refresh_linear(&coeffs, &self.x);
        if !self.state_owners.is_empty() {
            let owners = std::mem::take(&mut self.state_owners);
            let r = self.load_all(mode, coeffs, time, time_prev, sf, usize::MAX, false, 0.0, Some(&owners));
            self.state_owners = owners;
            r?;
        }
        Ok(())
    }

    fn fail_to_error(&self, f: Fail, time: f64) -> SimError {
        let label = |i: usize| self.unknowns[i].label.clone();
        match f {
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
                unknown: if self.n > 0 { label(worst) } else { "-".into() },
                component: component.map(|c| self.comps.get(c).name().to_string()),
            },
            Fail::Component(c, message) => SimError::Component {
                time,
                component: self.comps.get(c).name().to_string(),
                message,
            },
        }
    }

    // ------------------------------------------------------------------
    // DC operating point

    /// Compute the DC operating point (sources at `t = 0`). Falls back to
    /// gmin stepping, then source stepping. Switches and regions are then
    /// settled on the solution and it is solved again until they agree.
    pub fn op(&mut self) -> Result<(), SimError> {
        let _fp = crate::fpenv::FlushSubnormals::new();
        self.stats = Stats::default();
        self.time = 0.0;
        self.initial_guess();
        for &(u, v) in &self.node_ic {
            self.x[u.0 as usize] = v;
        }
        self.op_solve()?;
        for _ in 0..20 {
            if !self.settle() {
                return Ok(());
            }
            self.op_solve()?;
        }
        Err(SimError::OperatingPoint {
            reason: "switch and diode states do not settle (they change on every solve)".into(),
        })
    }

    /// The operating point's starting iterate: each node at its domain's
    /// initial guess, internal unknowns at 0, `.ic` values where given.
    fn initial_guess(&mut self) {
        for (i, u) in self.unknowns.iter().enumerate() {
            self.x[i] = match (u.kind.clone(), u.nature.variable) {
                (UnknownKind::Node(_), Variable::Across) => u.nature.domain.initial_guess(),
                _ => 0.0,
            };
        }
        self.x[self.n] = 0.0;
    }

    fn settle(&mut self) -> bool {
        let mut changed = false;
        let v = View {
            n: self.n,
            x: &self.x,
            x_prev: &self.x_prev,
            store: &self.store,
            time: 0.0,
            time_prev: 0.0,
            mode: Mode::Dc,
        };
        for i in 0..self.comps.len() {
            changed |= self.comps.get_mut(i).settle(&v);
        }
        if changed {
            self.generation += 1;
        }
        changed
    }

    fn op_solve(&mut self) -> Result<(), SimError> {
        let itl = self.opts.itl_dc;
        let gmin = self.opts.gmin;
        let first = match self.newton(Mode::Dc, Coeffs::DC, 0.0, 0.0, itl, 1.0, gmin) {
            Ok(_) => return Ok(()),
            Err(f) => f,
        };
        if matches!(first, Fail::Component(..)) {
            return Err(self.fail_to_error(first, 0.0));
        }
        let first_msg = self.fail_to_error(first, 0.0).to_string();
        // gmin stepping.
        self.initial_guess();
        let mut ok = true;
        let mut g = 1e-2f64;
        while g > gmin {
            if self.newton(Mode::Dc, Coeffs::DC, 0.0, 0.0, itl, 1.0, g).is_err() {
                ok = false;
                break;
            }
            g /= 10.0;
        }
        if ok && self.newton(Mode::Dc, Coeffs::DC, 0.0, 0.0, itl, 1.0, gmin).is_ok() {
            return Ok(());
        }
        // Source stepping.
        self.initial_guess();
        let (mut sf, mut ds) = (0.0f64, 0.1f64);
        let mut last_err = None;
        while sf < 1.0 {
            let next = (sf + ds).min(1.0);
            let saved = self.x.clone();
            match self.newton(Mode::Dc, Coeffs::DC, 0.0, 0.0, itl, next, gmin) {
                Ok(_) => {
                    sf = next;
                    ds = (ds * 2.0).min(0.25);
                }
                Err(f) => {
                    self.x = saved;
                    ds /= 4.0;
                    if ds < 1e-4 {
                        last_err = Some(self.fail_to_error(f, 0.0));
                        break;
                    }
                }
            }
        }
        if sf >= 1.0 {
            return Ok(());
        }
        Err(SimError::OperatingPoint {
            reason: format!(
                "{first_msg}; gmin stepping and source stepping failed too{}",
                last_err.map(|e| format!(" (last: {e})")).unwrap_or_default()
            ),
        })
    }

    // ------------------------------------------------------------------
    // Transient

    fn initial_state(&mut self, uic: bool, h_nom: f64) -> Result<(), SimError> {
        if uic {
            self.initial_guess();
            for &(u, v) in &self.node_ic {
                self.x[u.0 as usize] = v;
            }
            self.settle();
            self.load_all(Mode::InitUic, Coeffs::DC, 0.0, 0.0, 1.0, 0, false, 0.0, None)
                .map_err(|f| self.fail_to_error(f, 0.0))?;
        } else {
            self.op()?;
        }
        self.stats = Stats {
            min_step: f64::INFINITY,
            ..Stats::default()
        };
        self.store.rotate();
        self.store.seed_present();
        self.x_prev.copy_from_slice(&self.x);
        self.time = 0.0;
        self.times = [0.0; 4];
        self.depth = 1;
        self.factor_key = None;
        if uic {
            self.consistent_uic_start(h_nom);
        }
        Ok(())
    }

    /// Under UIC the states start where the user put them (a capacitor's
    /// `ic=`, an inductor's current, `.ic` node values), but the unknowns
    /// that merely follow from them — the voltage of a node that only a
    /// capacitor with `ic=` defines, a source's current — are still the
    /// zeros Newton starts from. The `t = 0` row, the energy ledger's
    /// starting point and the first step's previous solution should show
    /// the circuit as it stands at `0⁺`: so solve one backward-Euler step of
    /// a vanishing length (10⁻⁹ of the step, i.e. the states held at their
    /// initial values, the algebraic unknowns consistent with them), keep
    /// its solution as the unknowns at t = 0 and throw its states away.
    /// If that Newton fails, the zeros stay (as before, and as ngspice).
    fn consistent_uic_start(&mut self, h_nom: f64) {
        let h = 1e-9 * h_nom;
        let coeffs = Coeffs::new(Method::BackwardEuler, 1, h, h);
        let saved = self.x.clone();
        let stats = self.stats.clone();
        let itl = self.opts.itl_tran;
        match self.newton(Mode::Tran, coeffs, h, 0.0, itl, 1.0, 0.0) {
            Ok(_) => {}
            Err(_) => self.x.copy_from_slice(&saved),
        }
        // The states of the trial step are not the initial ones.
        self.store.seed_present();
        self.x_prev.copy_from_slice(&self.x);
        self.factor_key = None;
        self.stats = stats;
    }

    fn next_breakpoint(&self, t: f64) -> f64 {
        let mut bp = f64::INFINITY;
        for &i in &self.bp_comps {
            if let Some(b) = self.comps.get(i).next_breakpoint(t) {
                if b > t && b < bp {
                    bp = b;
                }
            }
        }
        bp
    }

    fn comps_max_step(&self) -> f64 {
        let v = self.view();
        self.max_step_comps
            .iter()
            .filter_map(|&i| self.comps.get(i).max_step(&v))
            .fold(f64::INFINITY, f64::min)
    }

    fn event_time(&self, t_new: f64, t_prev: f64) -> Option<f64> {
        if self.ev_comps.is_empty() {
            return None;
        }
        let v = View {
            n: self.n,
            x: &self.x,
            x_prev: &self.x_prev,
            store: &self.store,
            time: t_new,
            time_prev: t_prev,
            mode: Mode::Tran,
        };
        let mut te: Option<f64> = None;
        for &i in &self.ev_comps {
            if let Some(t) = self.comps.get(i).event_time(&v) {
                let t = t.clamp(t_prev, t_new);
                te = Some(te.map_or(t, |e: f64| e.min(t)));
            }
        }
        te
    }

    /// After a step to `target` from `t` solved: does a component report
    /// an event inside it? Then the step is redone, ending just past the
    /// event (`To`), or, for an event at its very start, from the switched
    /// state (`Same`); `Accept` otherwise (or after 50 attempts). The
    /// solution is restored to the step's start for a redo.
    fn locate_event(&mut self, target: f64, t: f64, tol: f64, hmin: f64, retries: &mut usize) -> EventRedo {
        let Some(te) = self.event_time(target, t) else {
            return EventRedo::Accept;
        };
        if te >= target - tol || *retries >= 50 {
            return EventRedo::Accept;
        }
        self.stats.rejected_event += 1;
        *retries += 1;
        if te - t > hmin {
            self.x.copy_from_slice(&self.x_prev);
            return EventRedo::To((te + 0.5 * tol).min(target));
        }
        if self.switch_at_step_start(target, t) {
            self.x.copy_from_slice(&self.x_prev);
            return EventRedo::Same;
        }
        EventRedo::Accept
    }

    /// An event located at the very start of the step just tried (the
    /// previous solution sits on a threshold, say a PI output reaching its
    /// limit exactly on a grid point): the discrete state changes at `t_prev`
    /// itself. The event components settle their state to the one the
    /// trial solution calls for ([`Component::settle`]); if any changed, the
    /// step is redone from a discontinuity. Returns whether it changed.
    fn switch_at_step_start(&mut self, t_new: f64, t_prev: f64) -> bool {
        let v = View {
            n: self.n,
            x: &self.x,
            x_prev: &self.x_prev,
            store: &self.store,
            time: t_new,
            time_prev: t_prev,
            mode: Mode::Tran,
        };
        let mut changed = false;
        for &i in &self.ev_comps {
            changed |= self.comps.get_mut(i).settle(&v);
        }
        if changed {
            self.generation += 1;
            self.depth = 1;
            self.stats.events += 1;
        }
        changed
    }

    /// Advance every component's ledger terms over an accepted step `h`.
    fn energy_per_component(&mut self, h: f64) {
        let v = View {
            n: self.n,
            x: &self.x,
            x_prev: &self.x_prev,
            store: &self.store,
            time: self.time,
            time_prev: self.times[0],
            mode: Mode::Tran,
        };
        let (mut supplied, mut dissipated, mut stored) = (0.0, 0.0, 0.0);
        for (c, e) in self.comps.iter().zip(self.ledger.components.iter_mut()) {
            let (p_in, p_d) = (c.supplied_power(&v), c.dissipated_power(&v));
            e.supplied += 0.5 * h * (p_in + e.power.0);
            e.dissipated += 0.5 * h * (p_d + e.power.1);
            e.stored = c.stored_energy(&v);
            e.power = (p_in, p_d);
            supplied += e.supplied;
            dissipated += e.dissipated;
            stored += e.stored;
        }
        self.ledger.supplied = supplied;
        self.ledger.dissipated = dissipated;
        self.ledger.stored = stored;
    }

    /// Accept the present solution at `self.time`; returns whether a
    /// component reported a discontinuity.
    fn accept(&mut self, h: f64) -> bool {
        let mut disc = false;
        if self.opts.energy {
            self.energy_per_component(h);
        }
        {
            let view = View {
                n: self.n,
                x: &self.x,
                x_prev: &self.x_prev,
                store: &self.store,
                time: self.time,
                time_prev: self.times[0],
                mode: Mode::Tran,
            };
            let mut a = Accept {
                view,
                discontinuity: false,
            };
            for &i in &self.accept_comps {
                self.comps.get_mut(i).accept(&mut a);
            }
            disc = disc || a.discontinuity;
        }
        self.store.rotate();
        self.x_prev.copy_from_slice(&self.x);
        self.times = [self.time, self.times[0], self.times[1], self.times[2]];
        self.depth += 1;
        self.h_last = h;
        self.stats.accepted += 1;
        self.stats.min_step = self.stats.min_step.min(h);
        self.stats.max_step = self.stats.max_step.max(h);
        if disc {
            self.stats.events += 1;
            self.generation += 1;
            self.depth = 1;
        }
        disc
    }

    fn eval_probes(&mut self, cols: &[Column]) {
        let mut buf = std::mem::take(&mut self.probe_buf);
        {
            let v = self.view();
            for (b, c) in buf.iter_mut().zip(cols) {
                *b = eval(&c.probe, &v, &self.comps);
            }
        }
        self.probe_buf = buf;
    }

    /// Run a transient analysis, streaming `cols` at the output times
    /// (every `spec.step` from `spec.start`) to `sink`. The caller ends the
    /// sink ([`Sink::end`]) once it has added what it wants (run metadata).
    pub fn tran(&mut self, spec: &TranSpec, cols: &[Column], sink: &mut dyn Sink) -> Result<Stats, SimError> {
        let _fp = crate::fpenv::FlushSubnormals::new();
        let bad = |m: &str| Err(SimError::Settings(m.to_string()));
        if !(spec.step > 0.0 && spec.step.is_finite()) {
            return bad("TSTEP must be positive");
        }
        if !(spec.stop > 0.0 && spec.stop.is_finite()) {
            return bad("TSTOP must be positive");
        }
        if spec.step > spec.stop {
            return bad("TSTEP must not exceed TSTOP");
        }
        if !(spec.start >= 0.0 && spec.start < spec.stop) {
            return bad("TSTART must lie in [0, TSTOP)");
        }
        if let Some(m) = spec.max_step {
            if m.is_nan() || m <= 0.0 {
                return bad("TMAX must be positive");
            }
        }
        self.initial_state(spec.uic, spec.nominal_step())?;
        if self.opts.energy {
            let v = self.view();
            let components: Vec<ComponentEnergy> = self
                .comps
                .iter()
                .map(|c| {
                    let e = c.stored_energy(&v);
                    ComponentEnergy {
                        stored_start: e,
                        stored: e,
                        power: (c.supplied_power(&v), c.dissipated_power(&v)),
                        ..ComponentEnergy::default()
                    }
                })
                .collect();
            let s = components.iter().map(|e| e.stored).sum();
            self.ledger = Ledger {
                supplied: 0.0,
                dissipated: 0.0,
                stored_start: s,
                stored: s,
                components,
            };
        }
        sink.begin(cols)?;
        self.probe_buf = vec![0.0; cols.len()];
        self.probe_hist = [vec![0.0; cols.len()], vec![0.0; cols.len()], vec![0.0; cols.len()]];
        self.probe_hist_len = 0;
        self.eval_probes(cols);
        if spec.start <= 0.0 {
            sink.row(0.0, &self.probe_buf)?;
        }
        self.push_probe_hist(0.0);
        match spec.stepping {
            Stepping::Fixed => self.run_fixed(spec, cols, sink)?,
            Stepping::Adaptive => self.run_adaptive(spec, cols, sink)?,
        }
        Ok(self.stats.clone())
    }

    fn push_probe_hist(&mut self, t: f64) {
        self.probe_hist.rotate_right(1);
        self.probe_hist_t.rotate_right(1);
        self.probe_hist[0].copy_from_slice(&self.probe_buf);
        self.probe_hist_t[0] = t;
        self.probe_hist_len = (self.probe_hist_len + 1).min(3);
    }

    fn order_for_step(&self, cda: usize) -> usize {
        if cda > 0 {
            1
        } else {
            self.opts.method.order().min(self.depth)
        }
    }

    fn hmin(&self, h_nom: f64) -> f64 {
        self.opts.hmin.unwrap_or(1e-9 * h_nom)
    }

    fn run_fixed(&mut self, spec: &TranSpec, cols: &[Column], sink: &mut dyn Sink) -> Result<(), SimError> {
        let h_nom = spec.nominal_step();
        let hmin = self.hmin(h_nom);
        let snap = 1e-9 * h_nom;
        let (mut k_grid, mut k_out) = (1u64, 1u64);
        let mut t = 0.0f64;
        let mut cut: Option<f64> = None;
        let mut cda = 0usize;
        let method = self.opts.method;
        while t < spec.stop - snap {
            let t_grid = (k_grid as f64 * h_nom).min(spec.stop);
            let t_out = (k_out as f64 * spec.step).min(spec.stop);
            let bp = self.next_breakpoint(t + snap);
            let mut target = t_grid.min(t_out);
            let mut at_bp = false;
            if bp <= target + snap {
                // Snap a breakpoint onto a grid or output time that close.
                if (target - bp).abs() > snap {
                    target = bp;
                }
                at_bp = true;
            }
            if let Some(c) = cut {
                if t + c < target - snap {
                    target = t + c;
                    at_bp = false;
                }
            }
            let hmax = self.comps_max_step();
            if t + hmax < target - snap {
                target = t + hmax;
                at_bp = false;
            }
            if cda == 2 {
                target = t + 0.5 * (target - t);
                at_bp = false;
            } else if self.depth == 1 && cda == 0 && target - t > method.restart_fraction() * h_nom * 1.5 {
                // The first-order step after a start or a discontinuity is
                // short for the trapezoidal rule (see `Method::restart_fraction`);
                // the step then returns to the grid.
                target = t + method.restart_fraction() * h_nom;
                at_bp = false;
            }
            let mut event_retries = 0;
            let (h, disc) = loop {
                let mut h = target - t;
                // A regular step is exactly h_nom (so the coefficients, and
                // with them the factorisation, do not jitter by rounding).
                if (h - h_nom).abs() <= snap {
                    h = h_nom;
                }
                if h < hmin {
                    return Err(SimError::StepTooSmall {
                        time: t,
                        step: h,
                        hmin,
                        cause: "Newton failures or events closer than the minimum step".into(),
                    });
                }
                let order = self.order_for_step(cda);
                let coeffs = Coeffs::new(method, order, h, self.h_last.max(f64::MIN_POSITIVE));
                self.time = target;
                match self.newton(Mode::Tran, coeffs, target, t, self.opts.itl_tran, 1.0, 0.0) {
                    Ok(_) => {}
                    Err(f @ Fail::NoConv { .. }) => {
                        self.stats.rejected_newton += 1;
                        if h / 8.0 < hmin {
                            return Err(self.fail_to_error(f, target));
                        }
                        self.x.copy_from_slice(&self.x_prev);
                        cut = Some(h / 8.0);
                        target = t + h / 8.0;
                        at_bp = false;
                        continue;
                    }
                    Err(f) => return Err(self.fail_to_error(f, target)),
                }
                match self.locate_event(target, t, self.opts.event_tol * h_nom, hmin, &mut event_retries) {
                    EventRedo::Accept => {}
                    EventRedo::Same => continue,
                    EventRedo::To(te) => {
                        target = te;
                        at_bp = false;
                        continue;
                    }
                }
                self.eval_probes(cols);
                let reached_out = (target - t_out).abs() <= snap;
                if reached_out && t_out >= spec.start - snap {
                    sink.row(t_out, &self.probe_buf)?;
                }
                let disc = self.accept(h);
                if reached_out {
                    k_out += 1;
                }
                break (h, disc);
            };
            let _ = h;
            t = target;
            if (t - (k_grid as f64 * h_nom).min(spec.stop)).abs() <= snap {
                k_grid += 1;
            }
            // A step cut by a breakpoint returns to the grid afterwards.
            while (k_grid as f64) * h_nom <= t + snap {
                k_grid += 1;
            }
            while (k_out as f64) * spec.step <= t + snap && (k_out as f64) * spec.step <= spec.stop {
                // An output time passed inside a cut step cannot happen: every
                // output time is a stopping point.
                k_out += 1;
            }
            if let Some(c) = cut {
                let c2 = 2.0 * c;
                cut = if c2 >= h_nom { None } else { Some(c2) };
            }
            cda = cda.saturating_sub(1);
            if at_bp {
                self.stats.breakpoints += 1;
            }
            if disc || at_bp {
                self.depth = 1;
                if self.opts.damping {
                    cda = 2;
                }
            }
        }
        Ok(())
    }

    fn run_adaptive(&mut self, spec: &TranSpec, cols: &[Column], sink: &mut dyn Sink) -> Result<(), SimError> {
        let tmax = spec.max_step.unwrap_or(spec.step).min(spec.stop);
        let hmin = self.hmin(tmax.min(spec.step));
        let snap = 1e-9 * tmax.min(spec.step);
        let method = self.opts.method;
        let mut h = tmax.min(spec.step) / 10.0;
        let mut t = 0.0f64;
        let mut k_out = 1u64;
        let mut cda = 0usize;
        let mut last_disc_t = 0.0f64;
        while t < spec.stop - snap {
            let bp = self.next_breakpoint(t + snap);
            h = h.min(tmax).min(self.comps_max_step());
            let mut target = (t + h).min(spec.stop);
            let mut at_bp = false;
            if bp <= target + snap || bp - target < hmin.max(0.1 * h) {
                // Land on the breakpoint (stretching slightly rather than
                // leaving a sliver).
                if bp <= t + h * 1.1 {
                    target = bp.min(spec.stop);
                    at_bp = true;
                }
            }
            if cda == 2 {
                target = t + 0.5 * (target - t);
                at_bp = false;
            }
            let mut event_retries = 0;
            let (h_used, ratio, order, disc) = loop {
                let hs = target - t;
                if hs < hmin {
                    return Err(SimError::StepTooSmall {
                        time: t,
                        step: hs,
                        hmin,
                        cause: "truncation error, Newton failures or events".into(),
                    });
                }
                let order = self.order_for_step(cda);
                let coeffs = Coeffs::new(method, order, hs, self.h_last.max(f64::MIN_POSITIVE));
                self.time = target;
                match self.newton(Mode::Tran, coeffs, target, t, self.opts.itl_tran, 1.0, 0.0) {
                    Ok(_) => {}
                    Err(f @ Fail::NoConv { .. }) => {
                        self.stats.rejected_newton += 1;
                        if hs / 8.0 < hmin {
                            return Err(self.fail_to_error(f, target));
                        }
                        self.x.copy_from_slice(&self.x_prev);
                        target = t + hs / 8.0;
                        at_bp = false;
                        continue;
                    }
                    Err(f) => return Err(self.fail_to_error(f, target)),
                }
                match self.locate_event(
                    target,
                    t,
                    self.opts.event_tol * spec.step.min(tmax),
                    hmin,
                    &mut event_retries,
                ) {
                    EventRedo::Accept => {}
                    EventRedo::Same => continue,
                    EventRedo::To(te) => {
                        target = te;
                        at_bp = false;
                        continue;
                    }
                }
                // Truncation error.
                let times = [target, self.times[0], self.times[1], self.times[2]];
                let mut ratio = self
                    .store
                    .lte_ratio(&coeffs, &times, self.depth + 1, self.opts.reltol)
                    .map(|(r, _)| r / self.opts.trtol);
                {
                    let v = self.view();
                    for c in self.comps.iter() {
                        if let Some(r) = c.truncation_error(&v) {
                            ratio = Some(ratio.map_or(r, |x: f64| x.max(r)));
                        }
                    }
                }
                if let Some(r) = ratio {
                    if r > 1.0 && hs > hmin * 1.01 {
                        self.stats.rejected_lte += 1;
                        let f = (STEP_AIM / r).powf(1.0 / (coeffs.order as f64 + 1.0)).clamp(0.1, 0.9);
                        self.x.copy_from_slice(&self.x_prev);
                        target = t + (hs * f).max(hmin);
                        at_bp = false;
                        continue;
                    }
                }
                self.eval_probes(cols);
                let disc = self.accept(hs);
                break (hs, ratio, coeffs.order, disc);
            };
            // Outputs in (t, target] by interpolation.
            let t_new = target;
            self.push_probe_hist(t_new);
            loop {
                let t_out = k_out as f64 * spec.step;
                if t_out > t_new + snap || t_out > spec.stop + snap {
                    break;
                }
                if t_out >= spec.start - snap {
                    self.interpolate_row(t_out.min(spec.stop), last_disc_t);
                    sink.row(t_out.min(spec.stop), &self.probe_buf)?;
                }
                k_out += 1;
            }
            t = t_new;
            cda = cda.saturating_sub(1);
            let grow = match ratio {
                Some(r) if r > 0.0 => (STEP_AIM / r).powf(1.0 / (order as f64 + 1.0)).clamp(0.2, 2.0),
                _ => 2.0,
            };
            h = (h_used * grow).min(tmax);
            if at_bp {
                self.stats.breakpoints += 1;
            }
            if disc || at_bp {
                self.depth = 1;
                last_disc_t = t;
                h = h.min(h_used).max(hmin * 10.0) * 0.1;
                h = h.max((tmax.min(spec.step)) * 1e-3);
                if self.opts.damping {
                    cda = 2;
                }
            }
        }
        Ok(())
    }

    /// Write into `probe_buf` the probe values interpolated at `t` from the
    /// recorded accepted points (quadratic where three points lie after the
    /// last discontinuity, else linear).
    fn interpolate_row(&mut self, t: f64, last_disc_t: f64) {
        let ts = self.probe_hist_t;
        let len = self.probe_hist_len;
        let quad = len >= 3 && ts[2] >= last_disc_t - 1e-300 && ts[1] > last_disc_t;
        let quad = quad && ts[1] >= last_disc_t;
        if (t - ts[0]).abs() <= 1e-15 * t.abs().max(1.0) || len < 2 {
            self.probe_buf.copy_from_slice(&self.probe_hist[0]);
            return;
        }
        if quad {
            let (t0, t1, t2) = (ts[0], ts[1], ts[2]);
            let l0 = (t - t1) * (t - t2) / ((t0 - t1) * (t0 - t2));
            let l1 = (t - t0) * (t - t2) / ((t1 - t0) * (t1 - t2));
            let l2 = (t - t0) * (t - t1) / ((t2 - t0) * (t2 - t1));
            for k in 0..self.probe_buf.len() {
                self.probe_buf[k] =
                    l0 * self.probe_hist[0][k] + l1 * self.probe_hist[1][k] + l2 * self.probe_hist[2][k];
            }
        } else {
            let (t0, t1) = (ts[0], ts[1]);
            let w = (t - t1) / (t0 - t1);
            for k in 0..self.probe_buf.len() {
                self.probe_buf[k] = w * self.probe_hist[0][k] + (1.0 - w) * self.probe_hist[1][k];
            }
        }
    }
}
