//! Sensors and actuators of every domain: one implementation, one
//! descriptor per member (`Transducer::VOLTAGE_SENSOR` …), the stamp chosen
//! by the member's [`Kind`] when the instance is built.

use super::drives;
use rcfsim_core::component::{
    Branch, BranchKind, Descriptor, InternalDecl, Load, QuantityDecl, Setup, TerminalDecl, View,
};
use rcfsim_core::domain::{Domain, Nature};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::matrix::{Slot, Unknown};
use rcfsim_core::param::{check_param, ParamDefault, ParamSpec, ParamValues};
use rcfsim_core::Component;

/// What a [`Transducer`] does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    /// `y = x(a)`: terminals `a`, `y`.
    AcrossSensor,
    /// In line between `a` and `b` (no across drop), `y` = the through
    /// variable: terminals `a`, `b`, `y`; internal: the through variable.
    ThroughSensor,
    /// A through variable `k·u` leaves `a`'s node and enters `b`'s:
    /// terminals `u`, `a`, `b`.
    ThroughActuator,
    /// `x(a) − x(b) = k·u`: terminals `u`, `a`, `b`; internal: its through.
    AcrossActuator,
    /// In line between `a` and `b` as a through sensor, `y` = the through
    /// variable times an across: `x(a)` against the reference (terminals
    /// `a`, `b`, `y`: shaft or translational power), or `x(pv) − x(nv)`
    /// (terminals `a`, `b`, `pv`, `nv`, `y`: electrical power).
    PowerSensor,
}

impl Kind {
    const fn is_sensor(self) -> bool {
        matches!(self, Kind::AcrossSensor | Kind::ThroughSensor | Kind::PowerSensor)
    }
}

const K_P: [ParamSpec; 1] = [ParamSpec::new(
    "k",
    "1",
    ParamDefault::Value(1.0),
    "gain from the signal to the physical value",
)];
const Q_SENSOR: [QuantityDecl; 1] = [QuantityDecl::new("y", "1", "the measured value")];
const Q_ACTUATOR: [QuantityDecl; 1] = [QuantityDecl::new("value", "1", "the imposed value k·u")];

const I_E: [InternalDecl; 1] = [InternalDecl::new("i", Nature::through(Domain::Electrical))];
const I_R: [InternalDecl; 1] = [InternalDecl::new("tau", Nature::through(Domain::Rotational))];
const I_T: [InternalDecl; 1] = [InternalDecl::new("f", Nature::through(Domain::Translational))];
const I_H: [InternalDecl; 1] = [InternalDecl::new("q", Nature::through(Domain::Thermal))];

/// A sensor or an actuator of one domain: the family member's descriptor
/// (kept per instance) and its kind.
#[derive(Debug, Clone)]
pub struct Transducer {
    name: String,
    descriptor: &'static Descriptor,
    kind: Kind,
    /// The actuators' gain (1 for a sensor).
    k: f64,
}

/// Declares each member as a `static` (an address of its own: the kind of a
/// descriptor handed to [`Transducer::new`] is found by identity, never by
/// name), its `Transducer::NAME` const, and the family table.
macro_rules! family {
    (
        $($konst:ident, $kind:ident, $tname:literal, $doc:literal, [$($term:literal: $dom:ident),*], $internal:expr;)*
    ) => {
        $(
            static $konst: Descriptor = Descriptor {
                type_name: $tname,
                letter: None,
                doc: $doc,
                terminals: &[$(TerminalDecl::new($term, Domain::$dom)),*],
                internals: $internal,
                params: if Kind::$kind.is_sensor() { &[] } else { &K_P },
                quantities: if Kind::$kind.is_sensor() { &Q_SENSOR } else { &Q_ACTUATOR },
            };
        )*
        /// Every member with its kind.
        static FAMILY: &[(&Descriptor, Kind)] = &[$((&$konst, Kind::$kind)),*];
        impl Transducer {
            $(
                #[doc = $doc]
                pub const $konst: &'static Descriptor = &$konst;
            )*
        }
    };
}

family! {
    VOLTAGE_SENSOR, AcrossSensor, "voltage_sensor", "signal y = v(a)", ["a": Electrical, "y": Signal], &[];
    SPEED_SENSOR, AcrossSensor, "speed_sensor", "signal y = ω(a)", ["a": Rotational, "y": Signal], &[];
    VELOCITY_SENSOR, AcrossSensor, "velocity_sensor", "signal y = v(a)", ["a": Translational, "y": Signal], &[];
    TEMPERATURE_SENSOR, AcrossSensor, "temperature_sensor", "signal y = T(a)", ["a": Thermal, "y": Signal], &[];
    CURRENT_SENSOR, ThroughSensor, "current_sensor", "in line from a to b: signal y = the current from a to b",
        ["a": Electrical, "b": Electrical, "y": Signal], &I_E;
    TORQUE_SENSOR, ThroughSensor, "torque_sensor", "in line from a to b: signal y = the torque from a to b",
        ["a": Rotational, "b": Rotational, "y": Signal], &I_R;
    FORCE_SENSOR, ThroughSensor, "force_sensor", "in line from a to b: signal y = the force from a to b",
        ["a": Translational, "b": Translational, "y": Signal], &I_T;
    HEAT_FLOW_SENSOR, ThroughSensor, "heat_flow_sensor", "in line from a to b: signal y = the heat flow from a to b",
        ["a": Thermal, "b": Thermal, "y": Signal], &I_H;
    CURRENT_ACTUATOR, ThroughActuator, "current_actuator", "current k·u from a through it to b",
        ["u": Signal, "a": Electrical, "b": Electrical], &[];
    TORQUE_ACTUATOR, ThroughActuator, "torque_actuator", "torque k·u leaving a's node, entering b's",
        ["u": Signal, "a": Rotational, "b": Rotational], &[];
    FORCE_ACTUATOR, ThroughActuator, "force_actuator", "force k·u leaving a's node, entering b's",
        ["u": Signal, "a": Translational, "b": Translational], &[];
    HEAT_FLOW_ACTUATOR, ThroughActuator, "heat_flow_actuator", "heat flow k·u leaving a's node, entering b's",
        ["u": Signal, "a": Thermal, "b": Thermal], &[];
    VOLTAGE_ACTUATOR, AcrossActuator, "voltage_actuator", "v(a) − v(b) = k·u",
        ["u": Signal, "a": Electrical, "b": Electrical], &I_E;
    SPEED_ACTUATOR, AcrossActuator, "speed_actuator", "ω(a) − ω(b) = k·u",
        ["u": Signal, "a": Rotational, "b": Rotational], &I_R;
    VELOCITY_ACTUATOR, AcrossActuator, "velocity_actuator", "v(a) − v(b) = k·u",
        ["u": Signal, "a": Translational, "b": Translational], &I_T;
    TEMPERATURE_ACTUATOR, AcrossActuator, "temperature_actuator", "T(a) − T(b) = k·u",
        ["u": Signal, "a": Thermal, "b": Thermal], &I_H;
    POWER_SENSOR, PowerSensor, "power_sensor",
        "in line from a to b: signal y = the current from a to b times v(pv) − v(nv)",
        ["a": Electrical, "b": Electrical, "pv": Electrical, "nv": Electrical, "y": Signal], &I_E;
    SHAFT_POWER_SENSOR, PowerSensor, "shaft_power_sensor",
        "in line from a to b: signal y = the torque from a to b times ω(a)",
        ["a": Rotational, "b": Rotational, "y": Signal], &I_R;
    TRANSLATIONAL_POWER_SENSOR, PowerSensor, "translational_power_sensor",
        "in line from a to b: signal y = the force from a to b times v(a)",
        ["a": Translational, "b": Translational, "y": Signal], &I_T;
}

/// The wiring of a [`Transducer`], by kind.
#[derive(Debug, Clone, Copy)]
pub struct TransducerWiring(Wiring);

#[derive(Debug, Clone, Copy)]
enum Wiring {
    /// `(y, y)`, `(y, a)`.
    AcrossSensor { y: Unknown, slots: [Slot; 2] },
    /// `(a, j)`, `(b, j)`, `(j, a)`, `(j, b)`, `(y, y)`, `(y, j)`.
    ThroughSensor { y: Unknown, slots: [Slot; 6] },
    /// The through sensor's six, then `(y, pv)`, `(y, nv)`.
    PowerSensor {
        y: Unknown,
        j: Unknown,
        pv: Unknown,
        nv: Unknown,
        slots: [Slot; 8],
    },
    /// `(a, u)`, `(b, u)`.
    ThroughActuator {
        u: Unknown,
        a: Unknown,
        b: Unknown,
        slots: [Slot; 2],
    },
    /// `(a, j)`, `(b, j)`, `(j, a)`, `(j, b)`, `(j, u)`.
    AcrossActuator {
        u: Unknown,
        a: Unknown,
        b: Unknown,
        j: Unknown,
        slots: [Slot; 5],
    },
}

impl Transducer {
    /// The member `d` (one of this type's constants) with gain `k` (an
    /// actuator's; a sensor ignores it).
    pub fn new(name: &str, d: &'static Descriptor, k: f64) -> Result<Self, BuildError> {
        let kind = Self::kind_of(name, d)?;
        let k = if kind.is_sensor() {
            k
        } else {
            check_param(d.params, name, "k", k)?
        };
        Ok(Transducer {
            name: name.into(),
            descriptor: d,
            kind,
            k,
        })
    }
    /// The member `d` from resolved parameters.
    pub fn from_params(name: &str, d: &'static Descriptor, p: &ParamValues) -> Result<Self, BuildError> {
        let kind = Self::kind_of(name, d)?;
        let k = if kind.is_sensor() { 1.0 } else { p.get("k") };
        Ok(Transducer {
            name: name.into(),
            descriptor: d,
            kind,
            k,
        })
    }
    /// Every member of the family.
    pub fn types() -> impl Iterator<Item = &'static Descriptor> {
        FAMILY.iter().map(|&(d, _)| d)
    }
    /// The kind of member `d`, by the identity of its static.
    fn kind_of(name: &str, d: &'static Descriptor) -> Result<Kind, BuildError> {
        FAMILY
            .iter()
            .find(|&&(m, _)| std::ptr::eq(m, d))
            .map(|&(_, kind)| kind)
            .ok_or_else(|| BuildError::Reference {
                component: name.into(),
                message: format!("'{}' is not a sensor or actuator type", d.type_name),
            })
    }
}

/// Add `values` to `slots`, in order.
fn stamp(l: &mut Load<'_>, slots: &[Slot], values: &[f64]) {
    for (slot, v) in slots.iter().zip(values) {
        l.add_g(*slot, *v);
    }
}

impl Component for Transducer {
    type Wiring = TransducerWiring;
    fn descriptor(&self) -> &'static Descriptor {
        self.descriptor
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn topology(&self) -> Vec<Branch> {
        match self.kind {
            Kind::AcrossSensor => drives(1),
            Kind::ThroughSensor => vec![
                Branch::new(0, 1, BranchKind::AcrossSource),
                Branch::new(2, Branch::REFERENCE, BranchKind::AcrossSource),
            ],
            Kind::PowerSensor => vec![
                Branch::new(0, 1, BranchKind::AcrossSource),
                Branch::new(
                    self.descriptor.terminals.len() - 1,
                    Branch::REFERENCE,
                    BranchKind::AcrossSource,
                ),
            ],
            Kind::ThroughActuator => vec![Branch::new(1, 2, BranchKind::ThroughSource)],
            Kind::AcrossActuator => vec![Branch::new(1, 2, BranchKind::AcrossSource)],
        }
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<TransducerWiring, BuildError> {
        let w = match self.kind {
            Kind::AcrossSensor => {
                let (a, y) = (s.terminal(0), s.terminal(1));
                Wiring::AcrossSensor {
                    y,
                    slots: [s.slot(y, y), s.slot(y, a)],
                }
            }
            Kind::ThroughSensor => {
                let (a, b, y, j) = (s.terminal(0), s.terminal(1), s.terminal(2), s.internal(0));
                Wiring::ThroughSensor {
                    y,
                    slots: [
                        s.slot(a, j),
                        s.slot(b, j),
                        s.slot(j, a),
                        s.slot(j, b),
                        s.slot(y, y),
                        s.slot(y, j),
                    ],
                }
            }
            Kind::PowerSensor => {
                let (a, b, j) = (s.terminal(0), s.terminal(1), s.internal(0));
                let y = s.terminal(self.descriptor.terminals.len() - 1);
                // The electrical sensor has its own voltage terminals; the
                // shaft and translational ones take x(a) against the reference.
                let (pv, nv) = match (s.port("pv"), s.port("nv")) {
                    (Some(pv), Some(nv)) => (pv, nv),
                    _ => (a, Unknown::GROUND),
                };
                Wiring::PowerSensor {
                    y,
                    j,
                    pv,
                    nv,
                    slots: [
                        s.slot(a, j),
                        s.slot(b, j),
                        s.slot(j, a),
                        s.slot(j, b),
                        s.slot(y, y),
                        s.slot(y, j),
                        s.slot(y, pv),
                        s.slot(y, nv),
                    ],
                }
            }
            Kind::ThroughActuator => {
                let (u, a, b) = (s.terminal(0), s.terminal(1), s.terminal(2));
                Wiring::ThroughActuator {
                    u,
                    a,
                    b,
                    slots: [s.slot(a, u), s.slot(b, u)],
                }
            }
            Kind::AcrossActuator => {
                let (u, a, b, j) = (s.terminal(0), s.terminal(1), s.terminal(2), s.internal(0));
                Wiring::AcrossActuator {
                    u,
                    a,
                    b,
                    j,
                    slots: [s.slot(a, j), s.slot(b, j), s.slot(j, a), s.slot(j, b), s.slot(j, u)],
                }
            }
        };
        Ok(TransducerWiring(w))
    }
    fn load(&mut self, w: &TransducerWiring, l: &mut Load<'_>) -> Result<(), ComponentError> {
        match &w.0 {
            Wiring::PowerSensor { y, j, pv, nv, slots } => {
                // y − j·w = 0 with w = x(pv) − x(nv), linearised at (j₀, w₀):
                // y − w₀·j − j₀·w = −j₀·w₀.
                let (jv, wv) = (l.x(*j), l.x(*pv) - l.x(*nv));
                stamp(l, slots, &[1.0, -1.0, 1.0, -1.0, 1.0, -wv, -jv, jv]);
                l.add_b(*y, -jv * wv);
            }
            Wiring::AcrossSensor { slots, .. } => stamp(l, slots, &[1.0, -1.0]),
            Wiring::ThroughSensor { slots, .. } => stamp(l, slots, &[1.0, -1.0, 1.0, -1.0, 1.0, -1.0]),
            Wiring::ThroughActuator { slots, .. } => stamp(l, slots, &[self.k, -self.k]),
            Wiring::AcrossActuator { slots, .. } => stamp(l, slots, &[1.0, -1.0, 1.0, -1.0, -self.k]),
        }
        Ok(())
    }
    fn needs_rhs_load(&self) -> bool {
        self.kind == Kind::PowerSensor
    }
    fn is_linear(&self) -> bool {
        self.kind != Kind::PowerSensor
    }
    fn quantity(&self, w: &TransducerWiring, _k: usize, v: &View<'_>) -> f64 {
        match w.0 {
            Wiring::AcrossSensor { y, .. } | Wiring::ThroughSensor { y, .. } | Wiring::PowerSensor { y, .. } => v.x(y),
            Wiring::ThroughActuator { u, .. } | Wiring::AcrossActuator { u, .. } => self.k * v.x(u),
        }
    }
    fn supplied_power(&self, w: &TransducerWiring, v: &View<'_>) -> f64 {
        match w.0 {
            // k·u leaves a's node and enters b's.
            Wiring::ThroughActuator { u, a, b, .. } => self.k * v.x(u) * v.across(b, a),
            // Its through variable j flows into a: it delivers −(x_a − x_b)·j.
            Wiring::AcrossActuator { a, b, j, .. } => -v.across(a, b) * v.x(j),
            Wiring::AcrossSensor { .. } | Wiring::ThroughSensor { .. } | Wiring::PowerSensor { .. } => 0.0,
        }
    }
}
