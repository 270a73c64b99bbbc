//! # rcfsim
//!
//! Transient simulation of vehicular power systems in resistive companion
//! form. This crate gathers the solver core ([`core`], crate `rcfsim-core`)
//! and the component library ([`lib`], crate `rcfsim-lib`).
//!
//! Start with `rcfsim_core`'s guided tour, then `docs/ARCHITECTURE.md`.

pub use rcfsim_core as core;
pub use rcfsim_lib as lib;
/// `sim.column("v(out)")`: output names parsed by the netlist layer.
pub use rcfsim_netlist::names::ColumnByName;

pub mod catalogue;
pub mod cli;
pub mod measures;
pub mod memory;
pub mod output;
pub mod run;
pub mod sweep;
