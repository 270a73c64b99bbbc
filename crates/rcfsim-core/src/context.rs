//! The contexts a component sees: [`Setup`] when it is wired, [`Load`] in
//! every Newton iteration, [`View`] (read-only) in its hooks and output,
//! [`Accept`] when a step is committed.

use crate::component::Mode;
use crate::descriptor::{Descriptor, TerminalDecl};
use crate::integrate::{Coeffs, StateId, StateStore};
use crate::matrix::{PatternBuilder, Slot, Unknown};
use std::any::Any;

/// What a component may know of another at setup (a coupling `K` of its
/// inductors, a current-controlled source of its voltage source): its
/// descriptor, its internal unknowns, and the component itself, reached by
/// its concrete type ([`OtherComponent::get`]).
#[derive(Clone, Copy)]
pub struct OtherComponent<'a> {
    /// Its descriptor.
    pub descriptor: &'static Descriptor,
    /// Its internal unknowns.
    pub internals: &'a [Unknown],
    pub(crate) component: &'a dyn Any,
}

impl<'a> OtherComponent<'a> {
    /// The component as type `T`, if it is one (an inductor for a
    /// coupling): typed access instead of a type name and a parameter list.
    pub fn get<T: 'static>(&self) -> Option<&'a T> {
        self.component.downcast_ref::<T>()
    }
}

/// Setup context: the component's unknowns, slot and state reservation.
pub struct Setup<'a> {
    pub(crate) index: usize,
    pub(crate) terminals: &'a [Unknown],
    pub(crate) terminal_decls: &'a [TerminalDecl],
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
    /// The unknown of the present terminal named `name` (a conditional
    /// port: `None` when its flag is off).
    pub fn port(&self, name: &str) -> Option<Unknown> {
        let k = self.terminal_decls.iter().position(|t| t.name == name)?;
        Some(self.terminals[k])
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
    pub(crate) relax_limits: bool,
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
    /// The operating point's last homotopy: a component's output limits
    /// (an inverter's voltage limit, say) are lifted, so that Newton finds
    /// the solution without the limits' flat Jacobians; the operating point
    /// is then solved again with them, from there. False everywhere else.
    #[inline]
    pub fn limits_relaxed(&self) -> bool {
        self.relax_limits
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
