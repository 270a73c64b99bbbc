//! The component registry: the extension point between the library and
//! the netlist. Every built-in type is listed with its [`ComponentInfo`]
//! (terminals, parameter table, quantities), which feeds the netlist
//! elaborator, `rcfsim components` and `docs/components.md`. A type that
//! can be built from its parameter table alone has an `add` constructor and
//! is usable in a netlist as an `A` element:
//!
//! ```text
//! Aname node1 node2 … type key=value …
//! ```
//!
//! Adding a component to the library and an entry here makes it usable
//! from netlists with no parser change. SPICE's own letters (`R C L K V I E
//! G F H D S`) keep their SPICE syntax; the elaborator builds those.

use crate::electrical::*;
use rcfsim_core::error::BuildError;
use rcfsim_core::param::{ComponentInfo, ParamValues};
use rcfsim_core::Circuit;

/// Builds one instance into a circuit: name, node names, resolved
/// parameters. Returns the component's index.
pub type AddFn = fn(&mut Circuit, &str, &[&str], &ParamValues) -> Result<usize, BuildError>;

/// One registered component type.
#[derive(Clone, Copy)]
pub struct Entry {
    /// Description (type name, SPICE letter, terminals, parameters, quantities).
    pub info: &'static ComponentInfo,
    /// Constructor from the parameter table, for `A` elements (`None` for
    /// types that need SPICE's own syntax, such as a coupling `K`).
    pub add: Option<AddFn>,
}

macro_rules! adder {
    ($t:ty) => {
        Some(|c: &mut Circuit, name: &str, nodes: &[&str], p: &ParamValues| c.add(<$t>::from_params(name, p)?, nodes))
    };
}

static ENTRIES: [Entry; 64] = [
    Entry {
        info: &basic::Resistor::INFO,
        add: adder!(basic::Resistor),
    },
    Entry {
        info: &basic::Capacitor::INFO,
        add: adder!(basic::Capacitor),
    },
    Entry {
        info: &basic::Inductor::INFO,
        add: adder!(basic::Inductor),
    },
    Entry {
        info: &basic::HeatingResistor::INFO,
        add: adder!(basic::HeatingResistor),
    },
    Entry {
        info: &basic::Coupling::INFO,
        add: None,
    },
    Entry {
        info: &sources::VoltageSource::INFO,
        add: None,
    },
    Entry {
        info: &sources::CurrentSource::INFO,
        add: None,
    },
    Entry {
        info: &controlled::Vcvs::INFO,
        add: adder!(controlled::Vcvs),
    },
    Entry {
        info: &controlled::Vccs::INFO,
        add: adder!(controlled::Vccs),
    },
    Entry {
        info: &controlled::Cccs::INFO,
        add: None,
    },
    Entry {
        info: &controlled::Ccvs::INFO,
        add: None,
    },
    Entry {
        info: &semiconductors::Diode::INFO,
        add: adder!(semiconductors::Diode),
    },
    Entry {
        info: &switches::Switch::INFO,
        add: adder!(switches::Switch),
    },
    Entry {
        info: &switches::TimeSwitch::INFO,
        add: adder!(switches::TimeSwitch),
    },
    Entry {
        info: &crate::rotational::Damper::INFO,
        add: adder!(crate::rotational::Damper),
    },
    Entry {
        info: &crate::rotational::Inertia::INFO,
        add: adder!(crate::rotational::Inertia),
    },
    Entry {
        info: &crate::rotational::Spring::INFO,
        add: adder!(crate::rotational::Spring),
    },
    Entry {
        info: &crate::rotational::TorqueSource::INFO,
        add: adder!(crate::rotational::TorqueSource),
    },
    Entry {
        info: &crate::rotational::SpeedSource::INFO,
        add: adder!(crate::rotational::SpeedSource),
    },
    Entry {
        info: &crate::translational::TDamper::INFO,
        add: adder!(crate::translational::TDamper),
    },
    Entry {
        info: &crate::translational::Mass::INFO,
        add: adder!(crate::translational::Mass),
    },
    Entry {
        info: &crate::translational::TSpring::INFO,
        add: adder!(crate::translational::TSpring),
    },
    Entry {
        info: &crate::translational::ForceSource::INFO,
        add: adder!(crate::translational::ForceSource),
    },
    Entry {
        info: &crate::translational::VelocitySource::INFO,
        add: adder!(crate::translational::VelocitySource),
    },
    Entry {
        info: &crate::thermal::ThermalConductor::INFO,
        add: adder!(crate::thermal::ThermalConductor),
    },
    Entry {
        info: &crate::thermal::Convection::INFO,
        add: adder!(crate::thermal::Convection),
    },
    Entry {
        info: &crate::thermal::HeatCapacitor::INFO,
        add: adder!(crate::thermal::HeatCapacitor),
    },
    Entry {
        info: &crate::thermal::HeatFlowSource::INFO,
        add: adder!(crate::thermal::HeatFlowSource),
    },
    Entry {
        info: &crate::thermal::TemperatureSource::INFO,
        add: adder!(crate::thermal::TemperatureSource),
    },
    Entry {
        info: &crate::rotational::Gear::INFO,
        add: adder!(crate::rotational::Gear),
    },
    Entry {
        info: &converters::IdealDcDc::INFO,
        add: adder!(converters::IdealDcDc),
    },
    Entry {
        info: &crate::machines::MapMachine::INFO,
        add: adder!(crate::machines::MapMachine),
    },
    Entry {
        info: &crate::machines::DcMachine::INFO,
        add: adder!(crate::machines::DcMachine),
    },
    Entry {
        info: &crate::signals::Constant::INFO,
        add: adder!(crate::signals::Constant),
    },
    Entry {
        info: &crate::signals::Step::INFO,
        add: adder!(crate::signals::Step),
    },
    Entry {
        info: &crate::signals::Linear::GAIN,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(crate::signals::Linear::gain_from_params(n, p)?, nodes)
        }),
    },
    Entry {
        info: &crate::signals::Linear::SUM,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(crate::signals::Linear::sum_from_params(n, p)?, nodes)
        }),
    },
    Entry {
        info: &crate::signals::Dynamic::INTEGRATOR,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(crate::signals::Dynamic::integrator_from_params(n, p)?, nodes)
        }),
    },
    Entry {
        info: &crate::signals::Dynamic::FIRST_ORDER,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(crate::signals::Dynamic::first_order_from_params(n, p)?, nodes)
        }),
    },
    Entry {
        info: &crate::signals::Lookup::ONE,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add_boxed(Box::new(crate::signals::Lookup::one_from_params(n, p)?), nodes)
        }),
    },
    Entry {
        info: &crate::signals::Lookup::TWO,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add_boxed(Box::new(crate::signals::Lookup::two_from_params(n, p)?), nodes)
        }),
    },
    Entry {
        info: &crate::signals::Nonlinear::SATURATION,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(
                crate::signals::Nonlinear::from_params(n, &crate::signals::Nonlinear::SATURATION, p)?,
                nodes,
            )
        }),
    },
    Entry {
        info: &crate::signals::Nonlinear::PRODUCT,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(
                crate::signals::Nonlinear::from_params(n, &crate::signals::Nonlinear::PRODUCT, p)?,
                nodes,
            )
        }),
    },
    Entry {
        info: &crate::signals::Nonlinear::RELAY,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(
                crate::signals::Nonlinear::from_params(n, &crate::signals::Nonlinear::RELAY, p)?,
                nodes,
            )
        }),
    },
    Entry {
        info: &crate::signals::TimeTable::INFO,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(crate::signals::TimeTable::from_params(n, p)?, nodes)
        }),
    },
    Entry {
        info: &crate::rotational::Brake::INFO,
        add: adder!(crate::rotational::Brake),
    },
    Entry {
        info: &crate::signals::Pi::INFO,
        add: adder!(crate::signals::Pi),
    },
    Entry {
        info: &crate::signals::Transducer::VOLTAGE_SENSOR,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(
                crate::signals::Transducer::from_params(n, &crate::signals::Transducer::VOLTAGE_SENSOR, p)?,
                nodes,
            )
        }),
    },
    Entry {
        info: &crate::signals::Transducer::SPEED_SENSOR,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(
                crate::signals::Transducer::from_params(n, &crate::signals::Transducer::SPEED_SENSOR, p)?,
                nodes,
            )
        }),
    },
    Entry {
        info: &crate::signals::Transducer::VELOCITY_SENSOR,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(
                crate::signals::Transducer::from_params(n, &crate::signals::Transducer::VELOCITY_SENSOR, p)?,
                nodes,
            )
        }),
    },
    Entry {
        info: &crate::signals::Transducer::TEMPERATURE_SENSOR,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(
                crate::signals::Transducer::from_params(n, &crate::signals::Transducer::TEMPERATURE_SENSOR, p)?,
                nodes,
            )
        }),
    },
    Entry {
        info: &crate::signals::Transducer::CURRENT_SENSOR,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(
                crate::signals::Transducer::from_params(n, &crate::signals::Transducer::CURRENT_SENSOR, p)?,
                nodes,
            )
        }),
    },
    Entry {
        info: &crate::signals::Transducer::TORQUE_SENSOR,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(
                crate::signals::Transducer::from_params(n, &crate::signals::Transducer::TORQUE_SENSOR, p)?,
                nodes,
            )
        }),
    },
    Entry {
        info: &crate::signals::Transducer::FORCE_SENSOR,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(
                crate::signals::Transducer::from_params(n, &crate::signals::Transducer::FORCE_SENSOR, p)?,
                nodes,
            )
        }),
    },
    Entry {
        info: &crate::signals::Transducer::HEAT_FLOW_SENSOR,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(
                crate::signals::Transducer::from_params(n, &crate::signals::Transducer::HEAT_FLOW_SENSOR, p)?,
                nodes,
            )
        }),
    },
    Entry {
        info: &crate::signals::Transducer::CURRENT_ACTUATOR,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(
                crate::signals::Transducer::from_params(n, &crate::signals::Transducer::CURRENT_ACTUATOR, p)?,
                nodes,
            )
        }),
    },
    Entry {
        info: &crate::signals::Transducer::TORQUE_ACTUATOR,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(
                crate::signals::Transducer::from_params(n, &crate::signals::Transducer::TORQUE_ACTUATOR, p)?,
                nodes,
            )
        }),
    },
    Entry {
        info: &crate::signals::Transducer::FORCE_ACTUATOR,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(
                crate::signals::Transducer::from_params(n, &crate::signals::Transducer::FORCE_ACTUATOR, p)?,
                nodes,
            )
        }),
    },
    Entry {
        info: &crate::signals::Transducer::HEAT_FLOW_ACTUATOR,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(
                crate::signals::Transducer::from_params(n, &crate::signals::Transducer::HEAT_FLOW_ACTUATOR, p)?,
                nodes,
            )
        }),
    },
    Entry {
        info: &crate::signals::Transducer::VOLTAGE_ACTUATOR,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(
                crate::signals::Transducer::from_params(n, &crate::signals::Transducer::VOLTAGE_ACTUATOR, p)?,
                nodes,
            )
        }),
    },
    Entry {
        info: &crate::signals::Transducer::SPEED_ACTUATOR,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(
                crate::signals::Transducer::from_params(n, &crate::signals::Transducer::SPEED_ACTUATOR, p)?,
                nodes,
            )
        }),
    },
    Entry {
        info: &crate::signals::Transducer::VELOCITY_ACTUATOR,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(
                crate::signals::Transducer::from_params(n, &crate::signals::Transducer::VELOCITY_ACTUATOR, p)?,
                nodes,
            )
        }),
    },
    Entry {
        info: &crate::signals::Transducer::TEMPERATURE_ACTUATOR,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(
                crate::signals::Transducer::from_params(n, &crate::signals::Transducer::TEMPERATURE_ACTUATOR, p)?,
                nodes,
            )
        }),
    },
    Entry {
        info: &crate::battery::Battery::INFO,
        add: adder!(crate::battery::Battery),
    },
];

/// Every registered type.
pub fn entries() -> &'static [Entry] {
    &ENTRIES
}

/// The type named `name` (case-insensitive).
pub fn find(name: &str) -> Option<&'static Entry> {
    ENTRIES.iter().find(|e| e.info.type_name.eq_ignore_ascii_case(name))
}

/// The type with SPICE letter `letter`.
pub fn by_letter(letter: char) -> Option<&'static Entry> {
    let l = letter.to_ascii_uppercase();
    ENTRIES.iter().find(|e| e.info.letter == Some(l))
}
