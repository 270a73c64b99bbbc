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
    param "d" ["b"] "N*m*s/rad" "damping coefficient", energy true, quantities Q_TWO);
domain_element!(storage Inertia, "inertia", "rotational inertia against the ground frame: τ = J·dω/dt", ONE,
    param "j" "kg*m^2" "moment of inertia", ic "rad/s" "initial speed (with UIC)",
    state "angular momentum" 1e-9, energy true, quantities Q_INERTIA);
domain_element!(compliance Spring, "spring", "torsional spring: dτ/dt = c·(ω_a − ω_b); internal unknown: its torque", TWO, TORQUE,
    param "c" "N*m/rad" "torsional stiffness", ic "N*m" "initial torque (with UIC)", abstol 1e-12, quantities Q_TWO);
domain_element!(through_source TorqueSource, "torque_source", "ideal torque source: the torque leaves flange_a's node and enters flange_b's", TWO, "N*m", energy true, quantities Q_TWO);
domain_element!(across_source SpeedSource, "speed_source", "ideal speed source: ω_a − ω_b = value; internal unknown: its torque", TWO, TORQUE, "rad/s", energy true, quantities Q_TWO);

// ---------------------------------------------------------------------------

use rcfsim_core::component::{Accept, Branch, BranchKind, Load, Setup, View};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::matrix::{Slot, Unknown};
use rcfsim_core::param::{ComponentInfo, Constraint, Default, ParamSpec, ParamValues};
use rcfsim_core::Component;

static GEAR_P: [ParamSpec; 2] = [
    ParamSpec::new("ratio", "1", Default::Required, "speed ratio ω_a/ω_b").constraint(Constraint::Positive),
    ParamSpec::new(
        "eta",
        "1",
        Default::Value(1.0),
        "efficiency, lost in the direction the power flows",
    )
    .constraint(Constraint::Range(1e-6, 1.0)),
];
const Q_GEAR: [QuantityDecl; 3] = [
    QuantityDecl {
        name: "tau",
        unit: "N*m",
        doc: "torque into flange_a",
    },
    QuantityDecl {
        name: "p",
        unit: "W",
        doc: "power into flange_a",
    },
    QuantityDecl {
        name: "loss",
        unit: "W",
        doc: "power lost, (1 − η)·|power in|",
    },
];

/// Ideal gear `ω_a = ratio·ω_b` with an efficiency that loses power in the
/// direction it flows: with `τ_a` the torque into flange_a,
/// `τ_b = −ratio·τ_a·η` when power enters at a (`τ_a·ω_a > 0`) and
/// `−ratio·τ_a/η` when it enters at b. The direction is a discrete state;
/// its changes (power through zero) are located events.
#[derive(Debug, Clone)]
pub struct Gear {
    name: String,
    ratio: f64,
    eff: crate::generic::DirectedEfficiency,
    u: (Unknown, Unknown, Unknown),
    slots: Option<[Slot; 4]>,
}

impl Gear {
    /// Type description.
    pub const INFO: ComponentInfo = ComponentInfo {
        type_name: "gear",
        letter: None,
        doc: "ideal gear ω_a = ratio·ω_b; efficiency η lost in the direction of the power flow",
        terminals: &TWO,
        params: &GEAR_P,
        quantities: &Q_GEAR,
    };
    /// A gear.
    pub fn new(name: &str, ratio: f64, eta: f64) -> Self {
        Gear {
            name: name.into(),
            ratio,
            eff: crate::generic::DirectedEfficiency::new(eta),
            u: (Unknown::GROUND, Unknown::GROUND, Unknown::GROUND),
            slots: None,
        }
    }
    /// From resolved parameters.
    pub fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Ok(Self::new(name, p.get("ratio"), p.get("eta")))
    }
    fn factor(&self) -> f64 {
        self.eff.factor()
    }
    fn power_a(&self, v: &View<'_>) -> f64 {
        v.x(self.u.2) * v.x(self.u.0)
    }
}

impl Component for Gear {
    fn name(&self) -> &str {
        &self.name
    }
    fn type_name(&self) -> &'static str {
        Self::INFO.type_name
    }
    fn terminals(&self) -> &[TerminalDecl] {
        &TWO
    }
    fn internals(&self) -> &[InternalDecl] {
        &TORQUE
    }
    fn topology(&self) -> Vec<Branch> {
        vec![Branch::new(0, 1, BranchKind::AcrossSource)]
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        let (a, b, j) = (s.terminal(0), s.terminal(1), s.internal(0));
        self.u = (a, b, j);
        self.slots = Some([s.slot(a, j), s.slot(b, j), s.slot(j, a), s.slot(j, b)]);
        Ok(())
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let s = self.slots.expect("set up");
        // Flange rows: τ_a into a, τ_b = −ratio·f·τ_a into b.
        l.add_g(s[0], 1.0);
        l.add_g(s[1], -self.ratio * self.factor());
        // Kinematic row: ω_a − ratio·ω_b = 0.
        l.add_g(s[2], 1.0);
        l.add_g(s[3], -self.ratio);
        Ok(())
    }
    fn needs_rhs_load(&self) -> bool {
        false
    }
    fn has_events(&self) -> bool {
        self.eff.is_lossy()
    }
    fn event_time(&self, v: &View<'_>) -> Option<f64> {
        self.eff
            .event_time(v, v.x_prev(self.u.2) * v.x_prev(self.u.0), self.power_a(v))
    }
    fn has_accept(&self) -> bool {
        self.eff.is_lossy()
    }
    fn accept(&mut self, a: &mut Accept<'_>) {
        if self.eff.update(self.power_a(a.view())) {
            a.discontinuity();
        }
    }
    fn settle(&mut self, v: &View<'_>) -> bool {
        let p = self.power_a(v);
        self.eff.update(p)
    }
    fn quantities(&self) -> &[QuantityDecl] {
        &Q_GEAR
    }
    fn quantity(&self, k: usize, v: &View<'_>) -> f64 {
        let p = self.power_a(v);
        match k {
            0 => v.x(self.u.2),
            1 => p,
            _ => self.dissipated_power(v),
        }
    }
    fn dissipated_power(&self, v: &View<'_>) -> f64 {
        // Power in at a minus power out at b: τ_a·ω_a + τ_b·ω_b.
        let (wa, wb, ta) = (v.x(self.u.0), v.x(self.u.1), v.x(self.u.2));
        ta * wa - self.ratio * self.factor() * ta * wb
    }
    fn params(&self) -> Vec<(&'static str, f64)> {
        vec![("ratio", self.ratio), ("eta", self.eff.eta)]
    }
}

// ---------------------------------------------------------------------------

static BRAKE_P: [ParamSpec; 2] = [
    ParamSpec::new("tau_max", "N*m", Default::Required, "braking torque at full command")
        .constraint(Constraint::Positive),
    ParamSpec::new(
        "w_reg",
        "rad/s",
        Default::Value(0.1),
        "speed below which the friction is regularised (tanh)",
    )
    .constraint(Constraint::Positive),
];
const BRAKE_T: [TerminalDecl; 2] = [
    TerminalDecl::new("flange", Domain::Rotational),
    TerminalDecl::new("u", Domain::Signal),
];
const Q_BRAKE: [QuantityDecl; 2] = [
    QuantityDecl {
        name: "tau",
        unit: "N*m",
        doc: "braking torque taken from the flange",
    },
    QuantityDecl {
        name: "p",
        unit: "W",
        doc: "power dissipated",
    },
];

/// Friction brake against the ground frame driven by a signal `u` in
/// [0, 1]: `τ = u·τmax·tanh(ω/ω_reg)` into the flange (opposing motion).
/// The tanh regularises Coulomb friction through zero speed so that
/// standstill is well posed for Newton.
#[derive(Debug, Clone)]
pub struct Brake {
    name: String,
    tau_max: f64,
    w_reg: f64,
    u: (Unknown, Unknown),
    slots: Option<[Slot; 2]>,
}

impl Brake {
    /// Type description.
    pub const INFO: ComponentInfo = ComponentInfo {
        type_name: "brake",
        letter: None,
        doc: "friction brake driven by a signal u ∈ [0,1]: τ = u·tau_max·tanh(ω/w_reg)",
        terminals: &BRAKE_T,
        params: &BRAKE_P,
        quantities: &Q_BRAKE,
    };
    /// A brake.
    pub fn new(name: &str, tau_max: f64, w_reg: f64) -> Self {
        Brake {
            name: name.into(),
            tau_max,
            w_reg,
            u: (Unknown::GROUND, Unknown::GROUND),
            slots: None,
        }
    }
    /// From resolved parameters.
    pub fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Ok(Self::new(name, p.get("tau_max"), p.get("w_reg")))
    }
    /// `(τ, ∂τ/∂ω, ∂τ/∂u)`.
    fn torque(&self, w: f64, u: f64) -> (f64, f64, f64) {
        let c = u.clamp(0.0, 1.0);
        let th = (w / self.w_reg).tanh();
        let du = if (0.0..=1.0).contains(&u) {
            self.tau_max * th
        } else {
            0.0
        };
        (
            c * self.tau_max * th,
            c * self.tau_max * (1.0 - th * th) / self.w_reg,
            du,
        )
    }
}

impl Component for Brake {
    fn name(&self) -> &str {
        &self.name
    }
    fn type_name(&self) -> &'static str {
        Self::INFO.type_name
    }
    fn terminals(&self) -> &[TerminalDecl] {
        &BRAKE_T
    }
    fn topology(&self) -> Vec<Branch> {
        vec![Branch::new(0, Branch::REFERENCE, BranchKind::Conductive)]
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        let (w, u) = (s.terminal(0), s.terminal(1));
        self.u = (w, u);
        self.slots = Some([s.slot(w, w), s.slot(w, u)]);
        Ok(())
    }
    fn is_linear(&self) -> bool {
        false
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let s = self.slots.expect("set up");
        let (w, u) = self.u;
        let (wv, uv) = (l.x(w), l.x(u));
        let (t, dw, du) = self.torque(wv, uv);
        l.add_g(s[0], dw);
        l.add_g(s[1], du);
        l.add_b(w, dw * wv + du * uv - t);
        Ok(())
    }
    fn quantities(&self) -> &[QuantityDecl] {
        &Q_BRAKE
    }
    fn quantity(&self, k: usize, v: &View<'_>) -> f64 {
        let (w, u) = (v.x(self.u.0), v.x(self.u.1));
        let t = self.torque(w, u).0;
        if k == 0 {
            t
        } else {
            t * w
        }
    }
    fn dissipated_power(&self, v: &View<'_>) -> f64 {
        self.quantity(1, v)
    }
    fn params(&self) -> Vec<(&'static str, f64)> {
        vec![("tau_max", self.tau_max), ("w_reg", self.w_reg)]
    }
}
