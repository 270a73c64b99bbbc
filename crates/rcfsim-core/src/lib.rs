//! # rcfsim-core: the resistive-companion-form solver
//!
//! A guided tour, in the order a simulation runs:
//!
//! - [`domain`]: the physical domains. Every terminal carries an *across*
//!   variable (voltage, angular speed, linear speed, temperature, signal)
//!   and a *through* variable (current, torque, force, heat flow), positive
//!   into the terminal. Node `0` is the reference of every domain.
//! - [`descriptor`]: a component type said once — terminals (conditional
//!   ones switched by a flag parameter), internals, parameters, quantities.
//! - [`component`]: the [`Component`] trait and its [`Hooks`](component::Hooks)
//!   table. A component is a black box whose terminal through variables
//!   obey `[i; 0] = G·[v; y] − [b1; b2]` (seed thesis eq. 3-1), with
//!   internal unknowns `y`. Its lifecycle: declare → wire (setup returns
//!   its named slots and states) → load `G`, `b` per Newton iteration →
//!   hooks (accept, events, breakpoints …). [`context`] holds what it sees.
//! - [`instance`]: a wired component as the simulator drives it.
//! - [`integrate`]: the one integration routine. Components hand over a
//!   charge, flux or momentum; backward Euler, trapezoidal and Gear-2 are
//!   coefficient tables.
//! - [`stamp`]: shared stamps (a conductance serves resistor, damper and
//!   thermal conductor alike).
//! - [`circuit`]: connect components to named nodes, then
//!   [`Circuit::build`] numbers the unknowns, reserves the matrix slots and
//!   analyses the sparsity pattern once.
//! - [`sim`]: the [`Simulator`], in layers (files under `sim/`):
//!   - `newton.rs`: Newton–Raphson on the assembled system (load, factor
//!     only when `G` changed, solve) and its convergence test with
//!     per-domain tolerances;
//!   - `op.rs`: the DC operating point (gmin and source stepping);
//!   - `step.rs`: one transient step, shared by both drivers (the Newton
//!     retry, the redo onto an event, the truncation-error test, accept);
//!   - `drive.rs`: [`Simulator::tran`], the fixed and adaptive drivers
//!     (target times, breakpoints, output times);
//!   - `recorder.rs`: output times, probe history, interpolated rows;
//!   - `ledger.rs`: the energy [`sim::Ledger`];
//!   - `columns.rs`: structured output lookups
//!     ([`Simulator::node_column`], [`Simulator::quantity_column`] …); the
//!     netlist crate parses names like `v(a,b)` on top of them.
//! - [`linsolve`]: faer's sparse LU (symbolic once, numeric only when `G`
//!   changed) or a dense LU for small systems.
//! - [`record`]: probes, the [`Sink`] trait and its sinks.
//! - [`param`]: declarative parameter tables shared by the netlist parser,
//!   `rcfsim components` and the docs.
//!
//! ```
//! use rcfsim_core::prelude::*;
//! use rcfsim_core::component::Descriptor;
//! use rcfsim_core::param::{ParamDefault, ParamSpec};
//! use rcfsim_core::stamp::Conductance;
//! // A one-resistor component, written against the public API.
//! struct R { name: String, g: f64 }
//! static D: Descriptor = Descriptor {
//!     type_name: "example_resistor",
//!     doc: "i = g·(v(p) − v(n))",
//!     terminals: &[TerminalDecl::new("p", Domain::Electrical), TerminalDecl::new("n", Domain::Electrical)],
//!     params: &[ParamSpec::new("g", "S", ParamDefault::Required, "conductance")],
//!     ..Descriptor::EMPTY
//! };
//! impl Component for R {
//!     type Wiring = Conductance;
//!     fn descriptor(&self) -> &'static Descriptor { &D }
//!     fn name(&self) -> &str { &self.name }
//!     fn setup(&self, s: &mut Setup<'_>) -> Result<Conductance, BuildError> {
//!         Ok(Conductance::reserve(s, s.terminal(0), s.terminal(1)))
//!     }
//!     fn load(&mut self, c: &Conductance, l: &mut Load<'_>) -> Result<(), ComponentError> {
//!         c.stamp(l, self.g);
//!         Ok(())
//!     }
//! }
//! let mut c = Circuit::new();
//! c.add(R { name: "R1".into(), g: 1e-3 }, &["a", "0"]).unwrap();
//! ```
#![warn(missing_docs)]

pub mod check;
pub mod circuit;
pub mod component;
pub mod context;
pub mod descriptor;
pub mod domain;
pub mod error;
pub mod fpenv;
pub mod group;
pub mod instance;
pub mod integrate;
pub mod linsolve;
pub mod matrix;
pub mod measure;
pub mod name_table;
pub mod ordering;
pub mod param;
pub mod record;
pub mod sim;
pub mod stamp;
pub mod suggest;
pub mod table;

pub use circuit::Circuit;
pub use component::Component;
pub use descriptor::Descriptor;
pub use instance::Instance;
pub use record::Sink;
pub use sim::Simulator;

/// The names most users need.
pub mod prelude {
    pub use crate::circuit::Circuit;
    pub use crate::component::{Component, Descriptor, FromParams, Hooks, Load, Setup, TerminalDecl, View};
    pub use crate::domain::{Domain, Nature};
    pub use crate::error::{BuildError, ComponentError, SimError};
    pub use crate::integrate::Method;
    pub use crate::linsolve::SolverKind;
    pub use crate::matrix::Unknown;
    pub use crate::record::{Column, CsvSink, MemorySink, NullSink, Sink};
    pub use crate::sim::{Options, Simulator, Stats, Stepping, TranSpec};
}
