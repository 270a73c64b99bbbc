//! The component trait and the contexts of its lifecycle.
//!
//! 1. **Declare**: [`Component::terminals`] (name and domain of each) and
//!    [`Component::internals`] (the `y` of RCF: an inductor current, a
//!    machine flux …). The circuit turns them into unknowns.
//! 2. **Reserve** ([`Component::setup`]): matrix [`Slot`]s for every entry
//!    of `G` it will write, and integrated states ([`StateId`]). Once.
//! 3. **Load** ([`Component::load`]), every Newton iteration: write `G` and
//!    `b` for the present iterate: `[i; 0] = G·[v; y] − [b1; b2]`, i.e. add
//!    `G` to the slots and `b` to the right-hand side of the rows of its
//!    terminals (`b1`) and internals (`b2`).
//! 4. **Accept** ([`Component::accept`]): the step converged and passed
//!    every test; commit discrete history (a switch state, a region).
//!
//! Optional hooks have defaults: a truncation-error estimate beyond the
//! automatic one of its states, breakpoints, discrete events, its own
//! convergence test, a step limit, named quantities and an energy report.
//!
//! Sign convention: a through variable is positive **into** the terminal.
//! A component's terminal rows therefore carry the through variable it
//! draws from the node; KCL makes the sum over a node zero.

use crate::domain::{Domain, Nature};
use crate::error::{BuildError, ComponentError};
use crate::integrate::{Coeffs, StateId, StateStore};
use crate::matrix::{PatternBuilder, Slot, Unknown};

/// A terminal declaration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TerminalDecl {
    /// Terminal name (`p`, `n`, `shaft` …).
    pub name: &'static str,
    /// Its domain.
    pub domain: Domain,
    /// An optional terminal may be left out of a netlist line; optional
    /// terminals come last (a machine's or a converter's heat port).
    pub optional: bool,
}

impl TerminalDecl {
    /// A terminal of `domain`.
    pub const fn new(name: &'static str, domain: Domain) -> Self {
        TerminalDecl {
            name,
            domain,
            optional: false,
        }
    }
    /// An optional terminal of `domain` (it must come after the required ones).
    pub const fn optional(name: &'static str, domain: Domain) -> Self {
        TerminalDecl {
            name,
            domain,
            optional: true,
        }
    }
    /// The name as a usage line shows it: `[heat]` when optional.
    pub fn usage_name(&self) -> String {
        if self.optional {
            format!("[{}]", self.name)
        } else {
            self.name.to_string()
        }
    }
}

/// The number of required (not optional) terminals in `t`.
pub fn required_terminals(t: &[TerminalDecl]) -> usize {
    t.iter().filter(|d| !d.optional).count()
}

/// An internal unknown declaration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InternalDecl {
    /// Name (`i` for a branch current).
    pub name: &'static str,
    /// Its nature (sets the Newton tolerance).
    pub nature: Nature,
}

/// A named output quantity of a component (`soc`, `i`, `temperature`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuantityDecl {
    /// Name, lower case.
    pub name: &'static str,
    /// SI unit.
    pub unit: &'static str,
    /// One line of documentation.
    pub doc: &'static str,
}

/// How a component connects two of its terminals, for the structural
/// checks run before a simulation (floating nodes, loops of ideal across
/// sources, cut-sets of through sources).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BranchKind {
    /// A finite conductance: a DC path (resistor, diode, switch, damper).
    Conductive,
    /// Open at DC, a path in transient (capacitor, heat capacitor).
    Capacitive,
    /// A short at DC whose through variable is a state (inductor, spring).
    Inductive,
    /// An ideal across source or constraint (voltage source, E, H, ideal gear).
    AcrossSource,
    /// An ideal through source (current source, F, G, torque source).
    ThroughSource,
}

/// One connection between terminals `a` and `b` (terminal indices).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Branch {
    /// First terminal.
    pub a: usize,
    /// Second terminal.
    pub b: usize,
    /// Its kind.
    pub kind: BranchKind,
}

impl Branch {
    /// Stands for the reference node in place of a terminal index (an
    /// inertia or a heat capacitor stores against the reference).
    pub const REFERENCE: usize = usize::MAX;

    /// A branch of `kind` between terminals `a` and `b`.
    pub const fn new(a: usize, b: usize, kind: BranchKind) -> Self {
        Branch { a, b, kind }
    }
}

/// What analysis a load is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// DC operating point: every derivative is zero.
    Dc,
    /// Setting the initial state for a transient started with UIC: states
    /// take the components' own initial conditions.
    InitUic,
    /// A transient time step.
    Tran,
}

/// The behaviour of a component: its lifecycle and hooks. See the module
/// documentation for the lifecycle and the sign convention.
pub trait Component: Send {
    /// Instance name (`R1`).
    fn name(&self) -> &str;
    /// Type name as listed by `rcfsim components` (`resistor`).
    fn type_name(&self) -> &'static str;
    /// Terminals, in connection order.
    fn terminals(&self) -> &[TerminalDecl];
    /// Internal unknowns.
    fn internals(&self) -> &[InternalDecl] {
        &[]
    }
    /// Reserve matrix slots and states. Called once per topology.
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError>;
    /// Load `G` and `b` for the present iterate.
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError>;
    /// Commit a converged, accepted step. Called only when
    /// [`Component::has_accept`] is true.
    fn accept(&mut self, _a: &mut Accept<'_>) {}
    /// True when [`Component::accept`] does something (the driver calls
    /// only those components, so that a large linear circuit pays nothing).
    fn has_accept(&self) -> bool {
        false
    }

    /// How the terminals are connected, for the structural checks. The
    /// default joins terminal 0 to every other terminal by a conductive
    /// branch (connected, no special role); components with sources,
    /// capacitive or inductive paths, or sensing-only terminals say so.
    fn topology(&self) -> Vec<Branch> {
        (1..self.terminals().len())
            .map(|k| Branch::new(0, k, BranchKind::Conductive))
            .collect()
    }
    /// True when `G` depends only on parameters, the step's integration
    /// coefficients and the committed discrete state (not on the iterate
    /// or on time). A circuit of linear components solves each step once.
    fn is_linear(&self) -> bool {
        true
    }
    /// False when, with the factorisation reused, `load` would add nothing
    /// to `b` beyond the history currents of its storage elements
    /// ([`Setup::linear_storage`]), which the core adds itself: a linear
    /// resistor, capacitor or inductor. The component is then not called in
    /// such transient iterations.
    fn needs_rhs_load(&self) -> bool {
        true
    }
    /// Own convergence test after a Newton iteration (beyond the unknowns'
    /// tolerances).
    fn converged(&self, _v: &View<'_>) -> bool {
        true
    }
    /// Truncation-error estimate beyond the automatic one of the states:
    /// the ratio error/tolerance (above 1 rejects the step).
    fn truncation_error(&self, _v: &View<'_>) -> Option<f64> {
        None
    }
    /// True when [`Component::next_breakpoint`] can return something.
    fn has_breakpoints(&self) -> bool {
        false
    }
    /// The first breakpoint strictly after `t` (source corners, switching
    /// instants known in advance).
    fn next_breakpoint(&self, _t: f64) -> Option<f64> {
        None
    }
    /// True when [`Component::event_time`] can return something.
    fn has_events(&self) -> bool {
        false
    }
    /// For the step just computed (from `v.time_prev()` to `v.time()`):
    /// the time at which a discrete event (a switch or diode changing
    /// region) happens within it, if any. The driver re-steps onto it.
    fn event_time(&self, _v: &View<'_>) -> Option<f64> {
        None
    }
    /// At the operating point (or the initial state of a UIC transient):
    /// make the discrete state (switch, region) consistent with the
    /// solution; return true if it changed, and the operating point is
    /// solved again.
    fn settle(&mut self, _v: &View<'_>) -> bool {
        false
    }
    /// True when [`Component::max_step`] can return something.
    fn has_max_step(&self) -> bool {
        false
    }
    /// The largest step this component allows next.
    fn max_step(&self, _v: &View<'_>) -> Option<f64> {
        None
    }
    /// Named output quantities.
    fn quantities(&self) -> &[QuantityDecl] {
        &[]
    }
    /// Value of quantity `k` (index into [`Component::quantities`]).
    fn quantity(&self, _k: usize, _v: &View<'_>) -> f64 {
        f64::NAN
    }
    /// Energy stored now (J).
    fn stored_energy(&self, _v: &View<'_>) -> f64 {
        0.0
    }
    /// Power dissipated now (W, ≥ 0 for a passive element).
    fn dissipated_power(&self, _v: &View<'_>) -> f64 {
        0.0
    }
    /// Power delivered into the system now by a source (W).
    fn supplied_power(&self, _v: &View<'_>) -> f64 {
        0.0
    }
    /// The numeric parameters other components may read at setup (an
    /// inductor's `l` for a coupling), as (lower-case name, value).
    fn params(&self) -> Vec<(&'static str, f64)> {
        Vec::new()
    }
    /// A numeric parameter by name (lower case), from [`Component::params`].
    fn param(&self, name: &str) -> Option<f64> {
        self.params().into_iter().find(|(n, _)| *n == name).map(|(_, v)| v)
    }
}

/// What a component may know of another at setup (a coupling `K` of its
/// inductors, a current-controlled source of its voltage source).
#[derive(Debug, Clone, Copy)]
pub struct OtherComponent<'a> {
    /// Its type name.
    pub type_name: &'static str,
    /// Its internal unknowns.
    pub internals: &'a [Unknown],
    /// Its parameters ([`Component::params`]).
    pub params: &'a [(&'static str, f64)],
}

impl OtherComponent<'_> {
    /// Parameter `name`.
    pub fn param(&self, name: &str) -> Option<f64> {
        self.params.iter().find(|(n, _)| *n == name).map(|&(_, v)| v)
    }
}

/// Setup context: the component's unknowns, slot and state reservation.
pub struct Setup<'a> {
    pub(crate) index: usize,
    pub(crate) terminals: &'a [Unknown],
    pub(crate) internals: &'a [Unknown],
    pub(crate) pattern: &'a mut PatternBuilder,
    pub(crate) store: &'a mut StateStore,
    pub(crate) lookup: &'a dyn Fn(&str) -> Option<OtherComponent<'a>>,
}

impl<'a> Setup<'a> {
    /// The unknown of terminal `k` (the reference node is [`Unknown::GROUND`]).
    pub fn terminal(&self, k: usize) -> Unknown {
        self.terminals[k]
    }
    /// The unknown of internal `k`.
    pub fn internal(&self, k: usize) -> Unknown {
        self.internals[k]
    }
    /// Reserve the matrix entry `(row, col)`.
    pub fn slot(&mut self, row: Unknown, col: Unknown) -> Slot {
        self.pattern.reserve(row, col)
    }
    /// Declare an integrated state with its absolute tolerance (in the
    /// state's unit) for the truncation-error control.
    pub fn state(&mut self, name: &'static str, abstol: f64) -> StateId {
        self.store.declare(self.index, name, abstol)
    }
    /// Declare a state that is a fixed linear combination of unknowns,
    /// `q = Σ cₖ·x(uₖ)` (a linear capacitor's charge, an inductor's flux).
    /// The component still integrates it in `load`; after each solve the
    /// core recomputes it from the solution without calling the component.
    pub fn linear_state(&mut self, name: &'static str, abstol: f64, terms: &[(Unknown, f64)]) -> StateId {
        self.store.declare_linear(self.index, name, abstol, terms)
    }
    /// A linear *storage element*: a linear state `q = Σ cₖ·x(uₖ)` whose
    /// companion history current `q̇ − a₀·q` enters the right-hand side rows
    /// `b_terms` with their coefficients (a capacitor: `(p, −1), (n, +1)`;
    /// an inductor: its branch row, `+1`). When the factorisation is reused
    /// the core adds those currents itself, so a component whose load
    /// adds nothing else to `b` can say [`Component::needs_rhs_load`] false
    /// and is not called at all.
    pub fn linear_storage(
        &mut self,
        name: &'static str,
        abstol: f64,
        q_terms: &[(Unknown, f64)],
        b_terms: &[(Unknown, f64)],
    ) -> StateId {
        let id = self.store.declare_linear(self.index, name, abstol, q_terms);
        self.store.make_storage(id, b_terms);
        id
    }
    /// Another component by name (case-insensitive).
    pub fn component(&self, name: &str) -> Option<OtherComponent<'a>> {
        (self.lookup)(name)
    }
}

/// Read-only view of the solution, states and time.
pub struct View<'a> {
    pub(crate) n: usize,
    pub(crate) x: &'a [f64],
    pub(crate) x_prev: &'a [f64],
    pub(crate) store: &'a StateStore,
    pub(crate) time: f64,
    pub(crate) time_prev: f64,
    pub(crate) mode: Mode,
}

impl<'a> View<'a> {
    /// Present value of an unknown (0 for the reference node).
    #[inline]
    pub fn x(&self, u: Unknown) -> f64 {
        self.x[u.pos(self.n)]
    }
    /// Value at the last accepted point.
    #[inline]
    pub fn x_prev(&self, u: Unknown) -> f64 {
        self.x_prev[u.pos(self.n)]
    }
    /// `x(a) − x(b)`.
    #[inline]
    pub fn across(&self, a: Unknown, b: Unknown) -> f64 {
        self.x(a) - self.x(b)
    }
    /// State value, `level` steps back (0 = present).
    #[inline]
    pub fn q(&self, s: StateId, level: usize) -> f64 {
        self.store.q(s, level)
    }
    /// State derivative (0 = present, 1 = last accepted).
    #[inline]
    pub fn qdot(&self, s: StateId, level: usize) -> f64 {
        self.store.qdot(s, level)
    }
    /// Present time.
    #[inline]
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Time of the last accepted point.
    #[inline]
    pub fn time_prev(&self) -> f64 {
        self.time_prev
    }
    /// The analysis mode.
    #[inline]
    pub fn mode(&self) -> Mode {
        self.mode
    }
    /// The time within the step at which a quantity that went linearly
    /// from `q0` (at [`View::time_prev`]) to `q1` (at [`View::time`])
    /// crosses `threshold` — the event time a switch, a diode, a relay or a
    /// limiter reports from [`Component::event_time`].
    pub fn crossing_time(&self, q0: f64, q1: f64, threshold: f64) -> f64 {
        let f = if q1 != q0 {
            ((threshold - q0) / (q1 - q0)).clamp(0.0, 1.0)
        } else {
            1.0
        };
        self.time_prev + f * (self.time - self.time_prev)
    }
}

/// Load context: the present iterate, and the matrix and right-hand side to
/// add to.
pub struct Load<'a> {
    pub(crate) n: usize,
    pub(crate) x: &'a [f64],
    pub(crate) x_prev: &'a [f64],
    pub(crate) values: &'a mut [f64],
    pub(crate) slot_pos: &'a [usize],
    pub(crate) rhs: &'a mut [f64],
    pub(crate) store: &'a mut StateStore,
    pub(crate) coeffs: Coeffs,
    pub(crate) time: f64,
    pub(crate) time_prev: f64,
    pub(crate) mode: Mode,
    pub(crate) source_factor: f64,
    pub(crate) iteration: usize,
    pub(crate) want_matrix: bool,
    pub(crate) noncon: bool,
}

impl<'a> Load<'a> {
    /// Present iterate of an unknown (0 for the reference node).
    #[inline]
    pub fn x(&self, u: Unknown) -> f64 {
        self.x[u.pos(self.n)]
    }
    /// Value at the last accepted point.
    #[inline]
    pub fn x_prev(&self, u: Unknown) -> f64 {
        self.x_prev[u.pos(self.n)]
    }
    /// Add `g` to the matrix entry of `slot`.
    #[inline]
    pub fn add_g(&mut self, slot: Slot, g: f64) {
        if self.want_matrix {
            self.values[self.slot_pos[slot.0 as usize]] += g;
        }
    }
    /// Add `b` to the right-hand side of the row of `u`.
    #[inline]
    pub fn add_b(&mut self, u: Unknown, b: f64) {
        self.rhs[u.pos(self.n)] += b;
    }
    /// Integrate state `s` whose present value is `q`: returns `(q̇, a₀)`,
    /// its derivative by the step's formula and `∂q̇/∂q`.
    #[inline]
    pub fn integrate(&mut self, s: StateId, q: f64) -> (f64, f64) {
        self.store.integrate(&self.coeffs, s, q)
    }
    /// State value, `level` steps back.
    #[inline]
    pub fn q(&self, s: StateId, level: usize) -> f64 {
        self.store.q(s, level)
    }
    /// The history part of state `s`'s derivative this step:
    /// `q̇ = a₀·q + history`. For a linear state (whose present value the
    /// core refreshes after the solve) this is all the right-hand side
    /// needs when the matrix is reused, so such a component may skip
    /// [`Load::integrate`] then.
    #[inline]
    pub fn history(&self, s: StateId) -> f64 {
        self.store.history(&self.coeffs, s)
    }
    /// The step's integration coefficients.
    #[inline]
    pub fn coeffs(&self) -> &Coeffs {
        &self.coeffs
    }
    /// Time at the end of the step (the time of the present iterate).
    #[inline]
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Time of the last accepted point.
    #[inline]
    pub fn time_prev(&self) -> f64 {
        self.time_prev
    }
    /// The analysis mode.
    #[inline]
    pub fn mode(&self) -> Mode {
        self.mode
    }
    /// Scale for independent sources (source stepping in DC; else 1).
    #[inline]
    pub fn source_factor(&self) -> f64 {
        self.source_factor
    }
    /// Newton iteration number within this solve (0 = first).
    #[inline]
    pub fn iteration(&self) -> usize {
        self.iteration
    }
    /// True when `G` must be written this iteration (false when the solver
    /// reuses a factorisation and only `b` is needed). [`Load::add_g`]
    /// ignores writes when false; a component may skip work.
    #[inline]
    pub fn matrix_wanted(&self) -> bool {
        self.want_matrix
    }
    /// Tell the solver this iterate must not count as converged (for
    /// example because a junction voltage was limited).
    #[inline]
    pub fn not_converged(&mut self) {
        self.noncon = true;
    }
}

/// Accept context.
pub struct Accept<'a> {
    pub(crate) view: View<'a>,
    pub(crate) discontinuity: bool,
}

impl<'a> Accept<'a> {
    /// The accepted solution.
    pub fn view(&self) -> &View<'a> {
        &self.view
    }
    /// Report a discrete change (a switch toggled, a region changed): the
    /// matrix changes and the integration order restarts.
    pub fn discontinuity(&mut self) {
        self.discontinuity = true;
    }
    /// Set a discrete state to `next` ([`switch_state`]), reporting a
    /// discontinuity when it changed.
    pub fn switch<T: PartialEq>(&mut self, state: &mut T, next: T) {
        if switch_state(state, next) {
            self.discontinuity();
        }
    }
}

/// Set a component's discrete state (a switch position, a limiter region,
/// a diode's conduction) to `next`; true when it changed: what
/// [`Component::settle`] returns, and what [`Accept::switch`] reports as a
/// discontinuity.
pub fn switch_state<T: PartialEq>(state: &mut T, next: T) -> bool {
    let changed = *state != next;
    *state = next;
    changed
}
