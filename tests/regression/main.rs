//! Regression tests, one module per thing they guard.

mod reused_factorisation_history;
