//! Power electronics for system studies.
//!
//! [`IdealDcDc`]: a lossy ideal DC/DC converter, `v_out = k·v_in`, that
//! balances power with an efficiency lost in the direction the power flows
//! (as the lossy gear does for a shaft): with `j` the current into `p_in`,
//! the output port delivers `k`-scaled current `j/k·η` when power enters at
//! the input (`v_in·j > 0`) and `j/(k·η)` when it enters at the output. The
//! direction is a discrete state changed at located events.
//!
//! [`AveragedConverter`]: the state-space-averaged buck, boost and
//! bidirectional half bridge, duty cycle from a signal.

mod averaged;
mod dcdc;

pub use averaged::{AveragedConverter, AveragedConverterWiring};
pub use dcdc::{IdealDcDc, IdealDcDcWiring};
