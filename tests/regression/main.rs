//! Regression tests, one module per thing they guard.

mod netlist_names;
mod reused_factorisation_history;
mod thermal_sources_outside_energy_ledger;
