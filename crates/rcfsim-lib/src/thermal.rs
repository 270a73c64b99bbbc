//! Thermal domain: temperature T (K) across, heat flow Q̇ (W) through,
//! positive into the port. Node `0` is 0 K: a heat capacitor stores `C·T`
//! against it, and losses to the surroundings go through a conductor or a
//! convection to a node held at the ambient temperature by a
//! `temperature_source` (not to `0`).
//!
//! Heat is outside the energy ledger of the electrical and mechanical
//! system: what a resistor or a machine dissipates leaves it as heat
//! (through a heat port into a thermal node); thermal elements report no
//! stored, dissipated or supplied energy of their own.

use crate::domain_element;
use rcfsim_core::component::{InternalDecl, QuantityDecl, TerminalDecl};
use rcfsim_core::domain::{Domain, Nature};

/// Two ports.
pub const TWO: [TerminalDecl; 2] = [
    TerminalDecl::new("port_a", Domain::Thermal),
    TerminalDecl::new("port_b", Domain::Thermal),
];
/// One port.
pub const ONE: [TerminalDecl; 1] = [TerminalDecl::new("port", Domain::Thermal)];
/// A heat flow as internal unknown.
pub const HEAT_FLOW: [InternalDecl; 1] = [InternalDecl {
    name: "q",
    nature: Nature::through(Domain::Thermal),
}];

const Q_TWO: [QuantityDecl; 3] = [
    QuantityDecl {
        name: "q",
        unit: "W",
        doc: "heat flow into port_a (out of port_b)",
    },
    QuantityDecl {
        name: "dt",
        unit: "K",
        doc: "temperature difference, port_a against port_b",
    },
    QuantityDecl {
        name: "p",
        unit: "W",
        doc: "the heat flow times the temperature difference (sources: W·K)",
    },
];
const Q_CAP: [QuantityDecl; 3] = [
    QuantityDecl {
        name: "t",
        unit: "K",
        doc: "temperature",
    },
    QuantityDecl {
        name: "q",
        unit: "W",
        doc: "heat flow into it, C·dT/dt",
    },
    QuantityDecl {
        name: "heat",
        unit: "J",
        doc: "heat content C·T (from 0 K)",
    },
];

domain_element!(conductor ThermalConductor, "thermal_conductor", "thermal conductor: Q̇ = G·(T_a − T_b)", TWO,
    param "g" ["gth"] "W/K" "thermal conductance", energy false, quantities Q_TWO);
domain_element!(conductor Convection, "convection", "convection: Q̇ = h·A·(T_a − T_b), port_b the fluid", TWO,
    param "ha" ["hA"] "W/K" "heat transfer coefficient times area", energy false, quantities Q_TWO);
domain_element!(storage HeatCapacitor, "heat_capacitor", "heat capacitor: Q̇ = C·dT/dt", ONE,
    param "c" "J/K" "heat capacity", ic "K" "initial temperature (with UIC)",
    state "heat" 1e-9, energy false, quantities Q_CAP);
domain_element!(through_source HeatFlowSource, "heat_flow_source",
    "ideal heat-flow source: the heat flow leaves port_a's node and enters port_b's", TWO, "W",
    energy false, quantities Q_TWO);
domain_element!(across_source TemperatureSource, "temperature_source",
    "ideal temperature source: T_a − T_b = value; internal unknown: its heat flow", TWO, HEAT_FLOW, "K",
    energy false, quantities Q_TWO);
