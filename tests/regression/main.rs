//! Regression tests, one module per thing they guard.

mod reused_factorisation_history;
mod thermal_sources_outside_energy_ledger;
