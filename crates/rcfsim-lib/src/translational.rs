//! Translational domain: speed v (m/s) across, force F (N) through,
//! positive into the flange. A mass stores against the reference (the
//! ground frame, node `0`).

use crate::domain_element;
use rcfsim_core::component::{InternalDecl, QuantityDecl, TerminalDecl};
use rcfsim_core::domain::{Domain, Nature};

/// Two flanges.
pub const TWO: [TerminalDecl; 2] = [
    TerminalDecl::new("flange_a", Domain::Translational),
    TerminalDecl::new("flange_b", Domain::Translational),
];
/// One flange.
pub const ONE: [TerminalDecl; 1] = [TerminalDecl::new("flange", Domain::Translational)];
/// A force as internal unknown.
pub const FORCE: [InternalDecl; 1] = [InternalDecl {
    name: "f",
    nature: Nature::through(Domain::Translational),
}];

const Q_TWO: [QuantityDecl; 3] = [
    QuantityDecl {
        name: "f",
        unit: "N",
        doc: "force into flange_a (out of flange_b)",
    },
    QuantityDecl {
        name: "v",
        unit: "m/s",
        doc: "relative speed, flange_a against flange_b",
    },
    QuantityDecl {
        name: "p",
        unit: "W",
        doc: "power: dissipated (damper), stored (spring: energy in J), supplied (sources)",
    },
];
const Q_MASS: [QuantityDecl; 3] = [
    QuantityDecl {
        name: "v",
        unit: "m/s",
        doc: "speed",
    },
    QuantityDecl {
        name: "f",
        unit: "N",
        doc: "accelerating force m·dv/dt",
    },
    QuantityDecl {
        name: "energy",
        unit: "J",
        doc: "kinetic energy ½·m·v²",
    },
];

domain_element!(conductor TDamper, "tdamper", "translational damper: F = d·(v_a − v_b)", TWO,
    param "d" ["b"] "N*s/m" "damping coefficient", energy true, quantities Q_TWO);
domain_element!(storage Mass, "mass", "mass against the ground frame: F = m·dv/dt", ONE,
    param "m" "kg" "mass", ic "m/s" "initial speed (with UIC)",
    state "momentum" 1e-9, energy true, quantities Q_MASS);
domain_element!(compliance TSpring, "tspring",
    "translational spring: dF/dt = k·(v_a − v_b); internal unknown: its force", TWO, FORCE,
    param "k" "N/m" "stiffness", ic "N" "initial force (with UIC)", abstol 1e-12, quantities Q_TWO);
domain_element!(through_source ForceSource, "force_source",
    "ideal force source: the force leaves flange_a's node and enters flange_b's", TWO, "N",
    energy true, quantities Q_TWO);
domain_element!(across_source VelocitySource, "velocity_source",
    "ideal speed source: v_a − v_b = value; internal unknown: its force", TWO, FORCE, "m/s",
    energy true, quantities Q_TWO);
