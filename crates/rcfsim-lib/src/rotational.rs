//! Rotational domain: angular speed ω (rad/s) across, torque τ (N·m)
//! through, positive into the flange. An inertia stores against the
//! reference (the ground frame, node `0`); a damper and a spring connect
//! two flanges (either may be `0`).

use crate::domain_element;
use rcfsim_core::component::{InternalDecl, QuantityDecl, TerminalDecl};
use rcfsim_core::domain::{Domain, Nature};

/// Two flanges.
pub const TWO: [TerminalDecl; 2] = [
    TerminalDecl::new("flange_a", Domain::Rotational),
    TerminalDecl::new("flange_b", Domain::Rotational),
];
/// One flange.
pub const ONE: [TerminalDecl; 1] = [TerminalDecl::new("flange", Domain::Rotational)];
/// A torque as internal unknown.
pub const TORQUE: [InternalDecl; 1] = [InternalDecl {
    name: "tau",
    nature: Nature::through(Domain::Rotational),
}];

const Q_TWO: [QuantityDecl; 3] = [
    QuantityDecl {
        name: "tau",
        unit: "N*m",
        doc: "torque into flange_a (out of flange_b)",
    },
    QuantityDecl {
        name: "w",
        unit: "rad/s",
        doc: "relative speed, flange_a against flange_b",
    },
    QuantityDecl {
        name: "p",
        unit: "W",
        doc: "power: dissipated (damper), stored (spring: energy in J), supplied (sources)",
    },
];
const Q_INERTIA: [QuantityDecl; 3] = [
    QuantityDecl {
        name: "w",
        unit: "rad/s",
        doc: "angular speed",
    },
    QuantityDecl {
        name: "tau",
        unit: "N*m",
        doc: "accelerating torque J·dω/dt",
    },
    QuantityDecl {
        name: "energy",
        unit: "J",
        doc: "kinetic energy ½·J·ω²",
    },
];

domain_element!(conductor Damper, "damper", "rotational damper: τ = d·(ω_a − ω_b)", TWO,
    param "d" ["b"] "N*m*s/rad" "damping coefficient", quantities Q_TWO);
domain_element!(storage Inertia, "inertia", "rotational inertia against the ground frame: τ = J·dω/dt", ONE,
    param "j" "kg*m^2" "moment of inertia", ic "rad/s" "initial speed (with UIC)",
    state "angular momentum" 1e-9, energy true, quantities Q_INERTIA);
domain_element!(compliance Spring, "spring", "torsional spring: dτ/dt = c·(ω_a − ω_b); internal unknown: its torque", TWO, TORQUE,
    param "c" "N*m/rad" "torsional stiffness", ic "N*m" "initial torque (with UIC)", abstol 1e-12, quantities Q_TWO);
domain_element!(through_source TorqueSource, "torque_source", "ideal torque source: the torque leaves flange_a's node and enters flange_b's", TWO, "N*m", quantities Q_TWO);
domain_element!(across_source SpeedSource, "speed_source", "ideal speed source: ω_a − ω_b = value; internal unknown: its torque", TWO, TORQUE, "rad/s", quantities Q_TWO);
