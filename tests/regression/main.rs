//! Regression tests, one module per thing they guard.

#[path = "../common/mod.rs"]
mod common;

mod absurd_output_sizes_are_refused;
mod bus_holds_at_a_standstill;
mod dense_solver_through_event_steps;
mod hopeless_newton_runs_end;
mod interrupted_run_leaves_no_partial_file;
mod long_runs_are_announced;
mod netlist_names;
mod non_finite_solution_is_an_error;
mod rate_limiter_starts_on_its_limit_under_uic;
mod reused_factorisation_history;
mod runs_are_bit_identical;
mod thermal_sources_outside_energy_ledger;
mod trace_miss_is_reported;
mod trapezoidal_ringing_is_reported;
mod uic_start_is_consistent;
mod wide_print_lookups_are_not_quadratic;
