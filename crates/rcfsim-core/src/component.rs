//! The component trait, its hook table and the contexts of its lifecycle.
//!
//! 1. **Declare**: the type's [`Descriptor`] names its terminals (with
//!    their domains; a conditional one switched by a flag parameter), its
//!    internal unknowns (the `y` of RCF: an inductor current, a machine
//!    flux …), its parameters and its quantities. The circuit turns
//!    terminals and internals into unknowns.
//! 2. **Wire** ([`Component::setup`]), once per topology: reserve matrix
//!    [`Slot`](crate::matrix::Slot)s for every entry of `G` it will write
//!    and its integrated states, and return them as the component's
//!    [`Component::Wiring`]: a struct of named fields, handed back to every
//!    later call, so nothing is looked up or unwrapped in the hot loop.
//! 3. **Load** ([`Component::load`]), every Newton iteration: write `G` and
//!    `b` for the present iterate: `[i; 0] = G·[v; y] − [b1; b2]`, i.e. add
//!    `G` to the slots and `b` to the right-hand side of the rows of its
//!    terminals (`b1`) and internals (`b2`).
//! 4. **Hooks** ([`Hooks`], the type's [`Component::HOOKS`] table, after
//!    ngspice's device table): accept a converged step, settle a discrete
//!    state, breakpoints, events, a step limit, its own convergence and
//!    truncation-error tests, observing the accepted points and reporting
//!    warnings after the run. An absent entry *is* the capability flag: the
//!    simulator calls only the components whose entry is there.
//!
//! Sign convention: a through variable is positive **into** the terminal.
//! A component's terminal rows therefore carry the through variable it
//! draws from the node; KCL makes the sum over a node zero.

pub use crate::context::{switch_state, Accept, Load, OtherComponent, Setup, View};
pub use crate::descriptor::{Branch, BranchKind, Descriptor, InternalDecl, QuantityDecl, TerminalDecl};
use crate::error::{BuildError, ComponentError};
use crate::param::ParamValues;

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

/// A component: what a library or a user's crate implements to add a
/// stamp. See the module documentation for the lifecycle.
pub trait Component: Send + Sized + 'static {
    /// The named matrix slots, unknowns and states [`Component::setup`]
    /// reserved (`()` for a component that needs none).
    type Wiring: Send + 'static;

    /// The optional hooks this type has; [`Hooks::NONE`] by default.
    const HOOKS: Hooks<Self> = Hooks::NONE;

    /// The type's descriptor (one per type; a family of types sharing one
    /// implementation, such as the sensors, keeps it per instance).
    fn descriptor(&self) -> &'static Descriptor;
    /// Instance name (`R1`).
    fn name(&self) -> &str;
    /// The terminals present on this instance, in connection order: the
    /// descriptor's, less the conditional ones whose flag is off. A
    /// component with conditional terminals says which are present.
    fn terminals(&self) -> &[TerminalDecl] {
        self.descriptor().terminals
    }
    /// Reserve slots and states; called once per topology.
    fn setup(&self, s: &mut Setup<'_>) -> Result<Self::Wiring, BuildError>;
    /// Load `G` and `b` for the present iterate.
    fn load(&mut self, w: &Self::Wiring, l: &mut Load<'_>) -> Result<(), ComponentError>;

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
    /// Value of quantity `k` (index into the descriptor's quantities).
    fn quantity(&self, _w: &Self::Wiring, _k: usize, _v: &View<'_>) -> f64 {
        f64::NAN
    }
    /// Energy stored now (J).
    fn stored_energy(&self, _w: &Self::Wiring, _v: &View<'_>) -> f64 {
        0.0
    }
    /// Power dissipated now (W, ≥ 0 for a passive element).
    fn dissipated_power(&self, _w: &Self::Wiring, _v: &View<'_>) -> f64 {
        0.0
    }
    /// Power delivered into the system now by a source (W).
    fn supplied_power(&self, _w: &Self::Wiring, _v: &View<'_>) -> f64 {
        0.0
    }
}

/// A component type a netlist line can build from its parameter table
/// alone (an `A` element, or a SPICE letter with plain `key=value`s): what
/// a [registry](../../rcfsim_lib/registry/index.html) needs to list it.
pub trait FromParams: Component {
    /// The type's descriptor (what [`Component::descriptor`] returns).
    const DESCRIPTOR: &'static Descriptor;
    /// Build from parameters already resolved and checked against the
    /// descriptor's table (flags of conditional terminals included).
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError>;
}

/// The optional hooks of a component type, as function pointers: an entry
/// that is `None` is a capability the type does not have, and the
/// simulator never calls it (a large linear circuit pays nothing).
///
/// ```ignore
/// const HOOKS: Hooks<Self> = Hooks {
///     accept: Some(Self::accept),
///     event_time: Some(Self::event_time),
///     ..Hooks::NONE
/// };
/// ```
pub struct Hooks<C: Component> {
    /// Commit a converged, accepted step (a switch position, a limiter
    /// region, an accumulated quantity); report a discrete change with
    /// [`Accept::discontinuity`] or [`Accept::switch`].
    pub accept: Option<AcceptHook<C>>,
    /// At the operating point (`Mode::Dc`), the initial state of a UIC
    /// transient (`Mode::InitUic`: the initial conditions, nothing solved
    /// yet), and before a step that starts on an event (`Mode::Tran`): make
    /// the discrete state consistent with the solution; true if it changed
    /// (the point is solved again).
    pub settle: Option<SettleHook<C>>,
    /// Own convergence test after a Newton iteration (beyond the unknowns'
    /// tolerances).
    pub converged: Option<ViewHook<C, bool>>,
    /// Truncation-error estimate beyond the automatic one of the states:
    /// the ratio error/tolerance (above 1 rejects the step).
    pub truncation_error: Option<ViewHook<C, Option<f64>>>,
    /// The first breakpoint strictly after `t` (source corners, switching
    /// instants known in advance).
    pub next_breakpoint: Option<fn(&C, f64) -> Option<f64>>,
    /// For the step just computed (from `v.time_prev()` to `v.time()`): the
    /// time within it at which a discrete event (a switch or diode changing
    /// region) happens, if any. The driver re-steps onto it.
    pub event_time: Option<ViewHook<C, Option<f64>>>,
    /// The largest step this component allows next.
    pub max_step: Option<ViewHook<C, Option<f64>>>,
    /// Look at an accepted point — the operating point, the transient's
    /// start and every accepted step — and note what
    /// [`Hooks::warnings`] will report (a table input beyond its axis, a
    /// load derated below its minimum voltage). It must change nothing the
    /// solution depends on, and it runs in the step loop: plain fields, no
    /// allocation.
    pub observe: Option<ObserveHook<C>>,
    /// After the run, or its failure: each warning the component has,
    /// once, through `report` (the message without the component's name,
    /// which the simulator prefixes). Called outside the step loop.
    pub warnings: Option<WarningsHook<C>>,
}

/// A hook that commits an accepted step.
pub type AcceptHook<C> = fn(&mut C, &<C as Component>::Wiring, &mut Accept<'_>);
/// A hook that may change the discrete state from a solution.
pub type SettleHook<C> = fn(&mut C, &<C as Component>::Wiring, &View<'_>) -> bool;
/// A hook that reads a solution.
pub type ViewHook<C, T> = fn(&C, &<C as Component>::Wiring, &View<'_>) -> T;
/// A hook that notes what an accepted point shows ([`Hooks::observe`]).
pub type ObserveHook<C> = fn(&mut C, &<C as Component>::Wiring, &View<'_>);
/// A hook that reports a component's warnings ([`Hooks::warnings`]).
pub type WarningsHook<C> = fn(&C, &mut dyn FnMut(String));

impl<C: Component> Hooks<C> {
    /// No hooks.
    pub const NONE: Self = Hooks {
        accept: None,
        settle: None,
        converged: None,
        truncation_error: None,
        next_breakpoint: None,
        event_time: None,
        max_step: None,
        observe: None,
        warnings: None,
    };
}
