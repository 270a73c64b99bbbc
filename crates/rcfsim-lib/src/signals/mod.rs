//! Signals and control blocks, solved in the same system as the physics.
//!
//! A signal node carries a value (its across variable, dimensionless or in
//! the unit the user gives it). A block's output terminal *drives* its
//! node: the block writes its output equation into the node's row, and the
//! inputs of other blocks only read the node. So every signal node has
//! exactly one driver: none is a floating node, two are a loop of ideal
//! sources (the structural checks report both). Sensors turn an across or
//! through variable of any domain into a signal; actuators turn a signal
//! into an across or through variable.
//!
//! One type per block, each with its descriptor ([`FromParams`]):
//! - sources: [`Constant`], [`Step`], [`Ramp`], [`TimeTable`];
//! - linear blocks: [`Gain`], [`Sum`], [`Integrator`], [`FirstOrder`];
//! - control: [`Pi`], [`Pid`], [`RateLimiter`];
//! - nonlinear and discrete: [`Saturation`], [`Product`], [`Relay`];
//! - lookup tables: [`Lookup1d`], [`Lookup2d`];
//! - sensors and actuators of every domain: the [`Transducer`] family.
//!
//! [`FromParams`]: rcfsim_core::component::FromParams

use crate::registry::{Entry, Registry, RegistryError};
use rcfsim_core::component::{Branch, BranchKind, QuantityDecl, Setup, TerminalDecl, View};
use rcfsim_core::domain::Domain;
use rcfsim_core::error::BuildError;
use rcfsim_core::matrix::{Slot, Unknown};
use rcfsim_core::table::TableError;

mod control;
mod linear;
mod lookup;
mod nonlinear;
mod sensors;
mod sources;

pub use control::{DerivativeWiring, Pi, PiWiring, Pid, PidWiring, RateLimiter, RateLimiterWiring};
pub use linear::{DynamicWiring, FirstOrder, Gain, Integrator, Sum};
pub use lookup::{Lookup1d, Lookup2d};
pub use nonlinear::{Product, Relay, Saturation};
pub use sensors::{Transducer, TransducerWiring};
pub use sources::{Constant, Ramp, Step, TimeTable};

/// Register the signal types in `r`, section by section: sources, blocks,
/// sensors, actuators (the order of `rcfsim components`).
pub(crate) fn register(r: &mut Registry) -> Result<(), RegistryError> {
    const SOURCES: &str = "Signals: sources";
    r.register::<Constant>(SOURCES)?
        .register::<Step>(SOURCES)?
        .register::<Ramp>(SOURCES)?
        .register::<TimeTable>(SOURCES)?;
    const BLOCKS: &str = "Signals: blocks";
    r.register::<Gain>(BLOCKS)?
        .register::<Sum>(BLOCKS)?
        .register::<Product>(BLOCKS)?
        .register::<Integrator>(BLOCKS)?
        .register::<FirstOrder>(BLOCKS)?
        .register::<Pi>(BLOCKS)?
        .register::<Pid>(BLOCKS)?
        .register::<Saturation>(BLOCKS)?
        .register::<RateLimiter>(BLOCKS)?
        .register::<Relay>(BLOCKS)?
        .register::<Lookup1d>(BLOCKS)?
        .register::<Lookup2d>(BLOCKS)?;
    let sensors = [
        Transducer::VOLTAGE_SENSOR,
        Transducer::CURRENT_SENSOR,
        Transducer::POWER_SENSOR,
        Transducer::SPEED_SENSOR,
        Transducer::TORQUE_SENSOR,
        Transducer::SHAFT_POWER_SENSOR,
        Transducer::VELOCITY_SENSOR,
        Transducer::FORCE_SENSOR,
        Transducer::TRANSLATIONAL_POWER_SENSOR,
        Transducer::TEMPERATURE_SENSOR,
        Transducer::HEAT_FLOW_SENSOR,
    ];
    let actuators = [
        Transducer::VOLTAGE_ACTUATOR,
        Transducer::CURRENT_ACTUATOR,
        Transducer::SPEED_ACTUATOR,
        Transducer::TORQUE_ACTUATOR,
        Transducer::VELOCITY_ACTUATOR,
        Transducer::FORCE_ACTUATOR,
        Transducer::TEMPERATURE_ACTUATOR,
        Transducer::HEAT_FLOW_ACTUATOR,
    ];
    let sections = [
        ("Sensors (any domain to a signal)", &sensors[..]),
        ("Actuators (a signal to any domain)", &actuators[..]),
    ];
    for (section, members) in sections {
        for &descriptor in members {
            r.register_entry(Entry {
                descriptor,
                build: Some(|c, d, name, nodes, p| c.add(Transducer::from_params(name, d, p)?, nodes)),
                section,
            })?;
        }
    }
    Ok(())
}

const fn sig(name: &'static str) -> TerminalDecl {
    TerminalDecl::new(name, Domain::Signal)
}

/// A source's terminal.
const T_OUT: [TerminalDecl; 1] = [sig("y")];
/// A one-input block's terminals.
const T_SISO: [TerminalDecl; 2] = [sig("u"), sig("y")];
/// A two-input block's terminals.
const T_MISO: [TerminalDecl; 3] = [sig("u1"), sig("u2"), sig("y")];

/// The one quantity of most blocks.
const Y: [QuantityDecl; 1] = [QuantityDecl::new("y", "1", "the output")];

/// The output's driver branch, for the structural checks.
fn drives(out: usize) -> Vec<Branch> {
    vec![Branch::new(out, Branch::REFERENCE, BranchKind::AcrossSource)]
}

/// A data file or a column that does not load, as a build error.
fn table_error(name: &str, e: TableError) -> BuildError {
    BuildError::Reference {
        component: name.into(),
        message: e.to_string(),
    }
}

/// The row of a driven output `y` with no input (a source): its unknown and
/// the diagonal entry `G[y, y]`.
#[derive(Debug, Clone, Copy)]
pub struct Row {
    y: Unknown,
    diag: Slot,
}

impl Row {
    /// Terminal 0 is the output.
    fn setup(s: &mut Setup<'_>) -> Row {
        let y = s.terminal(0);
        Row { y, diag: s.slot(y, y) }
    }
    /// The output's value.
    fn output(&self, v: &View<'_>) -> f64 {
        v.x(self.y)
    }
}

/// The row of a one-input block (terminals `u`, `y`): `G[y, y]` and
/// `G[y, u]`.
#[derive(Debug, Clone, Copy)]
pub struct Siso {
    y: Unknown,
    diag: Slot,
    u: Unknown,
    su: Slot,
}

impl Siso {
    /// Terminal 0 is the input, terminal 1 the output.
    fn setup(s: &mut Setup<'_>) -> Siso {
        let (u, y) = (s.terminal(0), s.terminal(1));
        let diag = s.slot(y, y);
        Siso {
            y,
            diag,
            u,
            su: s.slot(y, u),
        }
    }
    /// The output's value.
    fn output(&self, v: &View<'_>) -> f64 {
        v.x(self.y)
    }
}

/// The row of a two-input block (terminals `u1`, `u2`, `y`): `G[y, y]`,
/// `G[y, u1]` and `G[y, u2]`.
#[derive(Debug, Clone, Copy)]
pub struct Miso {
    y: Unknown,
    diag: Slot,
    u1: Unknown,
    su1: Slot,
    u2: Unknown,
    su2: Slot,
}

impl Miso {
    /// Terminals 0 and 1 are the inputs, terminal 2 the output.
    fn setup(s: &mut Setup<'_>) -> Miso {
        let (u1, u2, y) = (s.terminal(0), s.terminal(1), s.terminal(2));
        let diag = s.slot(y, y);
        let su1 = s.slot(y, u1);
        Miso {
            y,
            diag,
            u1,
            su1,
            u2,
            su2: s.slot(y, u2),
        }
    }
    /// The output's value.
    fn output(&self, v: &View<'_>) -> f64 {
        v.x(self.y)
    }
}
