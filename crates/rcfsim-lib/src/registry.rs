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

/// An `add` for a transducer type (one implementation, many types).
macro_rules! transducer {
    ($konst:ident) => {
        Entry {
            info: &crate::signals::Transducer::$konst,
            add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
                c.add(
                    crate::signals::Transducer::from_params(n, &crate::signals::Transducer::$konst, p)?,
                    nodes,
                )
            }),
        }
    };
}

macro_rules! adder {
    ($t:ty) => {
        Some(|c: &mut Circuit, name: &str, nodes: &[&str], p: &ParamValues| c.add(<$t>::from_params(name, p)?, nodes))
    };
}

static ENTRIES: &[Entry] = &[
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
        info: &converters::AveragedConverter::BUCK,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(
                converters::AveragedConverter::from_params(n, &converters::AveragedConverter::BUCK, p)?
                    .with_heat_port(nodes.len() > 5),
                nodes,
            )
        }),
    },
    Entry {
        info: &converters::AveragedConverter::BOOST,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(
                converters::AveragedConverter::from_params(n, &converters::AveragedConverter::BOOST, p)?
                    .with_heat_port(nodes.len() > 5),
                nodes,
            )
        }),
    },
    Entry {
        info: &converters::AveragedConverter::BIDIRECTIONAL,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(
                converters::AveragedConverter::from_params(n, &converters::AveragedConverter::BIDIRECTIONAL, p)?
                    .with_heat_port(nodes.len() > 5),
                nodes,
            )
        }),
    },
    Entry {
        info: &crate::machines::MapMachine::INFO,
        add: adder!(crate::machines::MapMachine),
    },
    Entry {
        info: &crate::engine::Engine::INFO,
        add: adder!(crate::engine::Engine),
    },
    Entry {
        info: &crate::energy_management::Ems::INFO,
        add: adder!(crate::energy_management::Ems),
    },
    Entry {
        info: &crate::driver::Driver::INFO,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(
                crate::driver::Driver::from_params(n, p)?.with_grade(nodes.len() > 4),
                nodes,
            )
        }),
    },
    Entry {
        info: &crate::machines::DcMachine::INFO,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(
                crate::machines::DcMachine::from_params(n, p)?.with_heat_port(nodes.len() > 3),
                nodes,
            )
        }),
    },
    Entry {
        info: &crate::machines::Pmsm::INFO,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(
                crate::machines::Pmsm::from_params(n, p)?.with_heat_port(nodes.len() > 7),
                nodes,
            )
        }),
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
        info: &crate::signals::Step::RAMP,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(crate::signals::Step::ramp_from_params(n, p)?, nodes)
        }),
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
        info: &crate::signals::Pi::PID,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(crate::signals::Pi::pid_from_params(n, p)?, nodes)
        }),
    },
    Entry {
        info: &crate::signals::RateLimiter::INFO,
        add: adder!(crate::signals::RateLimiter),
    },
    transducer!(POWER_SENSOR),
    transducer!(SHAFT_POWER_SENSOR),
    transducer!(TRANSLATIONAL_POWER_SENSOR),
    transducer!(VOLTAGE_SENSOR),
    transducer!(SPEED_SENSOR),
    transducer!(VELOCITY_SENSOR),
    transducer!(TEMPERATURE_SENSOR),
    transducer!(CURRENT_SENSOR),
    transducer!(TORQUE_SENSOR),
    transducer!(FORCE_SENSOR),
    transducer!(HEAT_FLOW_SENSOR),
    transducer!(CURRENT_ACTUATOR),
    transducer!(TORQUE_ACTUATOR),
    transducer!(FORCE_ACTUATOR),
    transducer!(HEAT_FLOW_ACTUATOR),
    transducer!(VOLTAGE_ACTUATOR),
    transducer!(SPEED_ACTUATOR),
    transducer!(VELOCITY_ACTUATOR),
    transducer!(TEMPERATURE_ACTUATOR),
    Entry {
        info: &crate::battery::Battery::INFO,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(
                crate::battery::Battery::from_params(n, p)?.with_soc_output(nodes.len() > 3),
                nodes,
            )
        }),
    },
    Entry {
        info: &crate::vehicle::VehicleBody::INFO,
        add: Some(|c: &mut Circuit, n: &str, nodes: &[&str], p: &ParamValues| {
            c.add(
                crate::vehicle::VehicleBody::from_params(n, p)?.with_inputs(nodes.len().saturating_sub(1)),
                nodes,
            )
        }),
    },
    Entry {
        info: &crate::vehicle::SlipWheel::INFO,
        add: adder!(crate::vehicle::SlipWheel),
    },
    Entry {
        info: &crate::vehicle::RollingWheel::INFO,
        add: adder!(crate::vehicle::RollingWheel),
    },
];

/// The library's sections, as the Modelica Standard Library lays it out
/// per domain (basic elements, sources, sensors), in the order
/// `rcfsim components` and `docs/components.md` list them. Every
/// registered type is in exactly one (a unit test checks it).
pub static GROUPS: &[(&str, &[&str])] = &[
    (
        "Electrical: basic elements",
        &["resistor", "capacitor", "inductor", "coupling", "heating_resistor"],
    ),
    ("Electrical: sources", &["vsource", "isource"]),
    ("Electrical: controlled sources", &["vcvs", "vccs", "cccs", "ccvs"]),
    (
        "Electrical: semiconductors and switches",
        &["diode", "vswitch", "tswitch"],
    ),
    ("Power electronics", &["dcdc", "buck", "boost", "bidirectional"]),
    ("Batteries", &["battery"]),
    ("Electric machines", &["dc_machine", "pmsm", "map_machine"]),
    ("Engines", &["engine"]),
    ("Vehicle control", &["driver", "ems"]),
    (
        "Rotational: basic elements",
        &["inertia", "damper", "spring", "gear", "brake"],
    ),
    ("Rotational: sources", &["torque_source", "speed_source"]),
    ("Translational: basic elements", &["mass", "tdamper", "tspring"]),
    ("Translational: sources", &["force_source", "velocity_source"]),
    (
        "Thermal: basic elements",
        &["heat_capacitor", "thermal_conductor", "convection"],
    ),
    ("Thermal: sources", &["heat_flow_source", "temperature_source"]),
    ("Signals: sources", &["constant", "step", "ramp", "timetable"]),
    (
        "Signals: blocks",
        &[
            "gain",
            "sum",
            "product",
            "integrator",
            "first_order",
            "pi",
            "pid",
            "saturation",
            "rate_limiter",
            "relay",
            "lookup1d",
            "lookup2d",
        ],
    ),
    (
        "Sensors (any domain to a signal)",
        &[
            "voltage_sensor",
            "current_sensor",
            "power_sensor",
            "speed_sensor",
            "torque_sensor",
            "shaft_power_sensor",
            "velocity_sensor",
            "force_sensor",
            "translational_power_sensor",
            "temperature_sensor",
            "heat_flow_sensor",
        ],
    ),
    (
        "Actuators (a signal to any domain)",
        &[
            "voltage_actuator",
            "current_actuator",
            "speed_actuator",
            "torque_actuator",
            "velocity_actuator",
            "force_actuator",
            "temperature_actuator",
            "heat_flow_actuator",
        ],
    ),
    (
        "Vehicle: body, wheels and tyres",
        &["vehicle_body", "slip_wheel", "rolling_wheel"],
    ),
];

/// The registered types, section by section ([`GROUPS`]); a type missing
/// from the sections comes last, under "Other".
pub fn grouped() -> Vec<(&'static str, Vec<&'static Entry>)> {
    let mut out: Vec<(&'static str, Vec<&'static Entry>)> = GROUPS
        .iter()
        .map(|(g, names)| (*g, names.iter().filter_map(|n| find(n)).collect()))
        .collect();
    let other: Vec<&'static Entry> = ENTRIES
        .iter()
        .filter(|e| !GROUPS.iter().any(|(_, ns)| ns.contains(&e.info.type_name)))
        .collect();
    if !other.is_empty() {
        out.push(("Other", other));
    }
    out
}

/// Every registered type.
pub fn entries() -> &'static [Entry] {
    ENTRIES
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_type_is_in_exactly_one_section() {
        for e in ENTRIES {
            let n = GROUPS.iter().filter(|(_, ns)| ns.contains(&e.info.type_name)).count();
            assert_eq!(n, 1, "'{}' is in {n} sections of GROUPS", e.info.type_name);
        }
        for (g, ns) in GROUPS {
            for n in *ns {
                assert!(find(n).is_some(), "section '{g}' names '{n}', which is not registered");
            }
        }
    }
}
