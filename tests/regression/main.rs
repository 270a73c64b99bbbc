//! Regression tests, one module per thing they guard.

#[path = "../common/mod.rs"]
mod common;

mod dense_solver_through_event_steps;
mod netlist_names;
mod non_finite_solution_is_an_error;
mod reused_factorisation_history;
mod thermal_sources_outside_energy_ledger;
mod uic_start_is_consistent;
