//! The simulator, in layers:
//!
//! - `sim/newton.rs`: the linear system and Newton's
//!   loop over it (load, factor when `G` changed, solve, the convergence
//!   test per unknown and per component);
//! - `sim/op.rs`: the DC operating point (plain Newton, gmin stepping,
//!   source stepping, switches settled);
//! - `sim/step.rs`: one transient step, shared by both drivers (Newton
//!   retried at ⅛ of the step, events located and the step redone onto
//!   them, the truncation-error test, accept);
//! - `sim/drive.rs`: the transient start and the fixed and adaptive drivers
//!   choosing each step's target time;
//! - `sim/recorder.rs`: output times, probe history and interpolation, rows
//!   to the sink;
//! - `sim/ledger.rs`: the energy ledger;
//! - `sim/columns.rs`: structured output lookups (a node, a difference, a
//!   quantity, an unknown by name).
//!
//! This file holds the options, the analysis specifications, the run
//! statistics and the [`Simulator`] with its read-only accessors.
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
//!
//! [`Coeffs`]: crate::integrate::Coeffs

mod columns;
mod drive;
mod grid;
mod ledger;
mod names;
mod newton;
mod op;
mod recorder;
mod ringing;
mod step;
mod stop;
#[cfg(test)]
mod testkit;

use crate::component::{Mode, View};
use crate::domain::{Domain, Nature, Variable};
use crate::error::SimError;
use crate::group::Components;
use crate::instance::Instance;
use crate::integrate::{Method, StateStore};
use crate::linsolve::{LinearSolver, SolverKind};
use crate::matrix::{is_ground, Pattern, Unknown};
use crate::record::{eval, Column};
use names::NameIndex;
use newton::{Fail, Newton, Point};
use recorder::Recorder;
use ringing::RingWatch;
use step::{Hooks, Stall};
use stop::Stops;

pub use columns::LookupError;
pub use ledger::{ComponentEnergy, Ledger};
pub use ringing::Ringing;
pub use stop::{Compare, Side, StopWhen, Stopped};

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
    /// A nonlinear transient step starts from the factors it has (chord
    /// iterations, refactoring when they contract too slowly:
    /// `.options jacobian=reuse`); false (the default): every Newton
    /// iteration refactors.
    pub jacobian_reuse: bool,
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
            jacobian_reuse: false,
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
    /// The stop condition that ended the run, and when.
    pub stopped: Option<Stopped>,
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
    /// Plain name (`out`, `l1.i`).
    pub name: String,
    /// Nature.
    pub nature: Nature,
    /// Kind.
    pub kind: UnknownKind,
    /// The owning component's name as written, for an internal unknown.
    pub(crate) owner: Option<String>,
}

impl UnknownInfo {
    /// Human label (`node 'out'`, `'l1.i' of component 'L1'`), made when a
    /// message needs it.
    pub fn label(&self) -> String {
        match &self.owner {
            None => format!("node '{}'", self.name),
            Some(c) => format!("'{}' of component '{c}'", self.name),
        }
    }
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

/// The solution and the states, borrowed apart from the components: the
/// present iterate `x`, the last accepted point `x_prev` (each with one
/// trash entry at `n` for the reference node) and the state history.
pub(crate) struct Solution {
    pub(crate) n: usize,
    pub(crate) x: Vec<f64>,
    pub(crate) x_prev: Vec<f64>,
    /// The accepted solution before `x_prev` (the chord's predictor).
    pub(crate) x_old: Vec<f64>,
    pub(crate) store: StateStore,
}

impl Solution {
    pub(crate) fn new(n: usize, store: StateStore) -> Self {
        Solution {
            n,
            x: vec![0.0; n + 1],
            x_prev: vec![0.0; n + 1],
            x_old: vec![0.0; n + 1],
            store,
        }
    }

    /// What components see of it at `time` (the step from `time_prev`).
    #[inline]
    pub(crate) fn view(&self, time: f64, time_prev: f64, mode: Mode) -> View<'_> {
        View {
            n: self.n,
            x: &self.x,
            x_prev: &self.x_prev,
            store: &self.store,
            time,
            time_prev,
            mode,
        }
    }

    /// Back to the last accepted point, for a step to be redone.
    #[inline]
    pub(crate) fn restore_prev(&mut self) {
        self.x.copy_from_slice(&self.x_prev);
    }

    /// The first iterate of a step of `h` after one of `h_last`: the
    /// straight line through the last two accepted solutions,
    /// `x = x_prev + (h/h_last)·(x_prev − x_old)` (DASSL's and IDA's
    /// predictor, first order).
    pub(crate) fn predict(&mut self, h: f64, h_last: f64) {
        let r = h / h_last;
        for ((x, &p), &o) in self.x.iter_mut().zip(&self.x_prev).zip(&self.x_old) {
            *x = p + r * (p - o);
        }
    }
}

/// A warning a component reported ([`Simulator::warnings`]): a table
/// looked up beyond its axis, a load derated below its minimum voltage.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Warning {
    /// The component's name.
    pub component: String,
    /// What it says (without the name).
    pub message: String,
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "'{}': {}", self.component, self.message)
    }
}

/// An elaborated circuit, ready to analyse.
pub struct Simulator {
    comps: Components,
    unknowns: Vec<UnknownInfo>,
    newton: Newton,
    sol: Solution,
    hooks: Hooks,
    opts: Options,
    stats: Stats,
    /// Time of the present solution, and of the last four accepted points.
    time: f64,
    times: [f64; 4],
    /// Accepted points since the last discontinuity (limits the order).
    depth: usize,
    /// The last accepted step.
    h_last: f64,
    ledger: Ledger,
    rec: Recorder,
    /// The watch for steps that make no progress.
    stall: Stall,
    /// The watch for trapezoidal ringing.
    ring: RingWatch,
    /// The stop conditions.
    stops: Stops,
    /// Lookups of nodes, components and unknowns by name.
    node_names: NameIndex,
    comp_names: NameIndex,
    unknown_names: NameIndex,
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
            .map(|u| match (u.nature.domain, u.nature.variable) {
                (Domain::Electrical, Variable::Across) => opts.vntol.unwrap_or(u.nature.abstol()),
                (Domain::Electrical, Variable::Through) => opts.abstol.unwrap_or(u.nature.abstol()),
                _ => u.nature.abstol(),
            })
            .collect();
        // gmin goes to the physical across unknowns; signal rows are block
        // equations, not KCL.
        let across_diag = unknowns
            .iter()
            .enumerate()
            .filter(|(_, u)| u.nature.variable == Variable::Across && u.nature.domain != Domain::Signal)
            .map(|(i, _)| pattern.diag_pos[i])
            .collect();
        let nonlinear = comps.iter().any(|c| !c.is_linear());
        let state_owners = store.general_owners();
        let hooks = Hooks::new(&comps);
        Simulator {
            newton: Newton::new(pattern, solver, abstol, across_diag, nonlinear, state_owners),
            sol: Solution::new(n, store),
            hooks,
            comps,
            unknowns,
            opts,
            stats: Stats::default(),
            time: 0.0,
            times: [0.0; 4],
            depth: 1,
            h_last: 0.0,
            ledger: Ledger::default(),
            rec: Recorder::default(),
            stall: Stall::default(),
            ring: RingWatch::default(),
            stops: Stops::default(),
            node_names: NameIndex::default(),
            comp_names: NameIndex::default(),
            unknown_names: NameIndex::default(),
        }
    }

    /// Summary of the system.
    pub fn summary(&self) -> Summary {
        Summary {
            unknowns: self.sol.n,
            nonzeros: self.newton.pattern.nnz(),
            components: self.comps.len(),
            states: self.sol.store.len(),
            linear: !self.newton.nonlinear,
            solver: self.newton.solver_name(),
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
        self.newton.forget_factorisation();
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
    pub fn component(&self, index: usize) -> &dyn Instance {
        self.comps.get(index)
    }

    /// The index of the component named `name` (case-insensitive).
    pub fn component_index(&self, name: &str) -> Option<usize> {
        self.comp_names
            .find(self.comps.len(), |i| Some(self.comps.get(i).name()), name, false)
    }

    /// The unknown of node `name` (`None` for unknown names; the reference
    /// node gives [`Unknown::GROUND`]).
    pub fn node(&self, name: &str) -> Option<Unknown> {
        if is_ground(name) {
            return Some(Unknown::GROUND);
        }
        let node_name = |i: usize| {
            let u = &self.unknowns[i];
            matches!(u.kind, UnknownKind::Node(_)).then_some(u.name.as_str())
        };
        self.node_names
            .find(self.unknowns.len(), node_name, name, false)
            .map(|i| Unknown(i as u32))
    }

    /// Present value of an unknown.
    pub fn value(&self, u: Unknown) -> f64 {
        self.sol.x[u.pos(self.sol.n)]
    }

    /// Present value of node `name`.
    pub fn node_value(&self, name: &str) -> Option<f64> {
        self.node(name).map(|u| self.value(u))
    }

    /// The statistics of the last analysis.
    pub fn stats(&self) -> &Stats {
        &self.stats
    }

    /// What the components noted at the accepted points since the circuit
    /// was built (the operating point, each transient's start and its
    /// accepted steps), in the circuit's order, each once: also after a
    /// failed run, whose cause they often show.
    pub fn warnings(&self) -> Vec<Warning> {
        let mut out = Vec::new();
        for c in self.comps.iter() {
            c.warnings(&mut |message| {
                out.push(Warning {
                    component: c.name().to_string(),
                    message,
                })
            });
        }
        out
    }

    /// The energy ledger of the last transient.
    pub fn ledger(&self) -> &Ledger {
        &self.ledger
    }

    /// The sparsity pattern.
    pub fn pattern(&self) -> &Pattern {
        &self.newton.pattern
    }

    /// The matrix values of the last load (laid out as [`Simulator::pattern`]).
    pub fn matrix_values(&self) -> &[f64] {
        &self.newton.values[..self.newton.pattern.nnz()]
    }

    /// Set an initial condition on a node (SPICE `.ic`): held during the
    /// operating point, or the starting value with UIC.
    pub fn set_ic(&mut self, node: Unknown, value: f64) {
        if !node.is_ground() {
            self.newton.node_ic.push((node, value));
        }
    }

    /// Evaluate a column at the present solution.
    pub fn probe(&self, c: &Column) -> f64 {
        eval(&c.probe, &self.view(), &self.comps)
    }

    /// Evaluate every column at the present solution (the row of an
    /// operating point): a value that is not finite is a
    /// [`SimError::NonFinite`] naming the column and what it reads.
    pub fn probe_row(&self, cols: &[Column]) -> Result<Vec<f64>, SimError> {
        cols.iter()
            .map(|c| {
                let v = self.probe(c);
                if v.is_finite() {
                    Ok(v)
                } else {
                    Err(columns::non_finite_output(self.time, c, &self.unknowns, &self.comps))
                }
            })
            .collect()
    }

    /// The present solution as a transient view.
    fn view(&self) -> View<'_> {
        self.sol.view(self.time, self.times[0], Mode::Tran)
    }

    /// One Newton solve on the present solution.
    fn solve(&mut self, p: &Point) -> Result<usize, Fail> {
        self.newton
            .solve(&mut self.comps, &mut self.sol, p, &self.opts, &mut self.stats)
    }

    /// The error for a Newton failure at `time`.
    fn fail(&self, f: Fail, time: f64) -> SimError {
        f.into_error(time, &self.unknowns, &self.comps)
    }
}
