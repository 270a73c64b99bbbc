//! Electric machines.
//!
//! [`DcMachine`]: armature resistance and inductance, back-EMF and torque
//! constants, rotor inertia and viscous friction, as the RCF DC-machine
//! stamp of the seed thesis's reference [8]. Terminals: the armature `p`,
//! `n` (electrical) and the shaft (rotational, against the ground frame);
//! internal unknown: the armature current. With `v = v(p) − v(n)`,
//! `ω` the shaft speed and `i` the current into `p`:
//!
//! ```text
//! v = R·i + L·di/dt + kE·ω                 (armature row)
//! τ_shaft = J·dω/dt + B·ω − kT·i           (torque into the shaft terminal)
//! ```
//!
//! so a free shaft obeys `J·dω/dt = kT·i − B·ω`, and a load connected to the
//! shaft node takes its torque from the machine. Motoring: `v·i > 0`,
//! `kT·i·ω > 0`.

use rcfsim_core::component::{Branch, BranchKind, InternalDecl, Load, QuantityDecl, Setup, TerminalDecl, View};
use rcfsim_core::domain::{Domain, Nature};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::integrate::StateId;
use rcfsim_core::matrix::{Slot, Unknown};
use rcfsim_core::param::{ComponentInfo, Constraint, Default, ParamSpec, ParamValues};
use rcfsim_core::Component;

const TERMS: [TerminalDecl; 3] = [
    TerminalDecl::new("p", Domain::Electrical),
    TerminalDecl::new("n", Domain::Electrical),
    TerminalDecl::new("shaft", Domain::Rotational),
];
const CURRENT: [InternalDecl; 1] = [InternalDecl {
    name: "i",
    nature: Nature::through(Domain::Electrical),
}];
static PARAMS: [ParamSpec; 7] = [
    ParamSpec::new("r", "Ohm", Default::Required, "armature resistance").constraint(Constraint::NonNegative),
    ParamSpec::new("l", "H", Default::Required, "armature inductance").constraint(Constraint::Positive),
    ParamSpec::new(
        "k",
        "V*s/rad",
        Default::Required,
        "back-EMF constant kE = torque constant kT (N*m/A)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new("j", "kg*m^2", Default::Required, "rotor inertia").constraint(Constraint::Positive),
    ParamSpec::new("b", "N*m*s/rad", Default::Value(0.0), "viscous friction").constraint(Constraint::NonNegative),
    ParamSpec::new("ic", "A", Default::Unset, "initial armature current (with UIC)"),
    ParamSpec::new("wic", "rad/s", Default::Unset, "initial shaft speed (with UIC)"),
];
const QUANTITIES: [QuantityDecl; 6] = [
    QuantityDecl {
        name: "i",
        unit: "A",
        doc: "armature current into p",
    },
    QuantityDecl {
        name: "w",
        unit: "rad/s",
        doc: "shaft speed",
    },
    QuantityDecl {
        name: "torque",
        unit: "N*m",
        doc: "electromagnetic torque kT·i",
    },
    QuantityDecl {
        name: "p_elec",
        unit: "W",
        doc: "electrical power in, v·i",
    },
    QuantityDecl {
        name: "p_mech",
        unit: "W",
        doc: "mechanical power out at the shaft, (kT·i − B·ω − J·dω/dt)·ω",
    },
    QuantityDecl {
        name: "losses",
        unit: "W",
        doc: "R·i² + B·ω²",
    },
];

/// A separately excited (or permanent-magnet) DC machine.
#[derive(Debug, Clone)]
pub struct DcMachine {
    name: String,
    r: f64,
    l: f64,
    k: f64,
    j: f64,
    b: f64,
    ic: Option<f64>,
    wic: Option<f64>,
    u: (Unknown, Unknown, Unknown, Unknown),
    slots: Option<[Slot; 8]>,
    states: Option<[StateId; 2]>,
}

impl DcMachine {
    /// Type description.
    pub const INFO: ComponentInfo = ComponentInfo {
        type_name: "dc_machine",
        letter: None,
        doc: "DC machine: armature R, L, back-EMF k·ω, torque k·i, rotor inertia J, friction B",
        terminals: &TERMS,
        params: &PARAMS,
        quantities: &QUANTITIES,
    };

    /// A machine from its constants.
    pub fn new(name: &str, r: f64, l: f64, k: f64, j: f64, b: f64) -> Self {
        DcMachine {
            name: name.into(),
            r,
            l,
            k,
            j,
            b,
            ic: None,
            wic: None,
            u: (Unknown::GROUND, Unknown::GROUND, Unknown::GROUND, Unknown::GROUND),
            slots: None,
            states: None,
        }
    }

    /// From resolved parameters.
    pub fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        let mut m = Self::new(name, p.get("r"), p.get("l"), p.get("k"), p.get("j"), p.get("b"));
        m.ic = p.opt("ic");
        m.wic = p.opt("wic");
        Ok(m)
    }

    fn vals(&self, v: &View<'_>) -> (f64, f64, f64) {
        let (p, n, w, i) = self.u;
        (v.across(p, n), v.x(w), v.x(i))
    }
}

impl Component for DcMachine {
    fn name(&self) -> &str {
        &self.name
    }
    fn type_name(&self) -> &'static str {
        Self::INFO.type_name
    }
    fn terminals(&self) -> &[TerminalDecl] {
        &TERMS
    }
    fn internals(&self) -> &[InternalDecl] {
        &CURRENT
    }
    fn topology(&self) -> Vec<Branch> {
        // The armature is R in series with L and the back-EMF: a path at
        // the operating point unless R = 0.
        let armature = if self.r > 0.0 {
            BranchKind::Conductive
        } else {
            BranchKind::Inductive
        };
        vec![
            Branch::new(0, 1, armature),
            Branch::new(2, Branch::REFERENCE, BranchKind::Capacitive),
        ]
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        let (p, n, w, i) = (s.terminal(0), s.terminal(1), s.terminal(2), s.internal(0));
        self.u = (p, n, w, i);
        self.slots = Some([
            s.slot(p, i),
            s.slot(n, i),
            s.slot(i, p),
            s.slot(i, n),
            s.slot(i, i),
            s.slot(i, w),
            s.slot(w, w),
            s.slot(w, i),
        ]);
        self.states = Some([
            s.linear_storage("armature flux", 1e-12, &[(i, self.l)], &[(i, 1.0)]),
            s.linear_storage("angular momentum", 1e-9, &[(w, self.j)], &[(w, -1.0)]),
        ]);
        Ok(())
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let s = self.slots.expect("set up");
        let [sf, sm] = self.states.expect("set up");
        let (_, _, w, i) = self.u;
        let uic = l.mode() == rcfsim_core::component::Mode::InitUic;
        let iv = if uic { self.ic.unwrap_or(l.x(i)) } else { l.x(i) };
        let wv = if uic { self.wic.unwrap_or(l.x(w)) } else { l.x(w) };
        let (dflux, a0) = l.integrate(sf, self.l * iv);
        let (dmom, _) = l.integrate(sm, self.j * wv);
        // Terminal rows: the armature current enters p, leaves n.
        l.add_g(s[0], 1.0);
        l.add_g(s[1], -1.0);
        // Armature row: v(p) − v(n) − R·i − dλ/dt − k·ω = 0.
        l.add_g(s[2], 1.0);
        l.add_g(s[3], -1.0);
        l.add_g(s[4], -self.r - a0 * self.l);
        l.add_g(s[5], -self.k);
        l.add_b(i, dflux - a0 * self.l * iv);
        // Shaft row: τ = J·dω/dt + B·ω − k·i.
        l.add_g(s[6], a0 * self.j + self.b);
        l.add_g(s[7], -self.k);
        l.add_b(w, a0 * self.j * wv - dmom);
        Ok(())
    }
    fn needs_rhs_load(&self) -> bool {
        // Its history currents are storage terms the core adds itself.
        false
    }
    fn quantities(&self) -> &[QuantityDecl] {
        &QUANTITIES
    }
    fn quantity(&self, k: usize, v: &View<'_>) -> f64 {
        let (u, w, i) = self.vals(v);
        let [_, sm] = self.states.expect("set up");
        match k {
            0 => i,
            1 => w,
            2 => self.k * i,
            3 => u * i,
            4 => (self.k * i - self.b * w - v.qdot(sm, 0)) * w,
            _ => self.r * i * i + self.b * w * w,
        }
    }
    fn stored_energy(&self, v: &View<'_>) -> f64 {
        let (_, w, i) = self.vals(v);
        0.5 * self.l * i * i + 0.5 * self.j * w * w
    }
    fn dissipated_power(&self, v: &View<'_>) -> f64 {
        self.quantity(5, v)
    }
    fn params(&self) -> Vec<(&'static str, f64)> {
        vec![
            ("r", self.r),
            ("l", self.l),
            ("k", self.k),
            ("j", self.j),
            ("b", self.b),
        ]
    }
}
