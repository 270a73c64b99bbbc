//! [`DcMachine`]: armature resistance and inductance, back-EMF and torque
//! constants, rotor inertia and viscous friction, as the RCF DC-machine
//! stamp of the seed thesis's reference [8]. Terminals: the armature `p`,
//! `n` (electrical), the shaft (rotational, against the ground frame) and
//! the conditional heat port `heat` (thermal, with `heat=1`); internal
//! unknown: the armature current. With `v = v(p) − v(n)`, `ω` the shaft
//! speed and `i` the current into `p`:
//!
//! ```text
//! v = R·i + L·di/dt + kE·ω                 (armature row)
//! τ_shaft = J·dω/dt + B·ω − kT·i           (torque into the shaft terminal)
//! ```
//!
//! so a free shaft obeys `J·dω/dt = kT·i − B·ω`, and a load connected to the
//! shaft node takes its torque from the machine. Motoring: `v·i > 0`,
//! `kT·i·ω > 0`.

use crate::generic::HeatPort;
use rcfsim_core::component::{
    Branch, BranchKind, Descriptor, FromParams, InternalDecl, Load, Mode, QuantityDecl, Setup, TerminalDecl, View,
};
use rcfsim_core::domain::{Domain, Nature};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::integrate::StateId;
use rcfsim_core::matrix::{Slot, Unknown};
use rcfsim_core::param::{check_param, Constraint, ParamDefault, ParamSpec, ParamValues};
use rcfsim_core::Component;

static PARAMS: [ParamSpec; 8] = [
    ParamSpec::new("r", "Ohm", ParamDefault::Required, "armature resistance").constraint(Constraint::NonNegative),
    ParamSpec::new("l", "H", ParamDefault::Required, "armature inductance").constraint(Constraint::Positive),
    ParamSpec::new(
        "k",
        "V*s/rad",
        ParamDefault::Required,
        "back-EMF constant kE = torque constant kT (N*m/A)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new("j", "kg*m^2", ParamDefault::Required, "rotor inertia").constraint(Constraint::Positive),
    ParamSpec::new("b", "N*m*s/rad", ParamDefault::Value(0.0), "viscous friction").constraint(Constraint::NonNegative),
    ParamSpec::new("ic", "A", ParamDefault::Unset, "initial armature current (with UIC)"),
    ParamSpec::new("wic", "rad/s", ParamDefault::Unset, "initial shaft speed (with UIC)"),
    ParamSpec::flag("heat", "1: the heat port is present (losses flow out of it)"),
];
const QUANTITIES: [QuantityDecl; 6] = [
    QuantityDecl::new("i", "A", "armature current into p"),
    QuantityDecl::new("w", "rad/s", "shaft speed"),
    QuantityDecl::new("torque", "N*m", "electromagnetic torque kT·i"),
    QuantityDecl::new("p_elec", "W", "electrical power in, v·i"),
    QuantityDecl::new(
        "p_mech",
        "W",
        "mechanical power out at the shaft, (kT·i − B·ω − J·dω/dt)·ω",
    ),
    QuantityDecl::new("losses", "W", "R·i² + B·ω²"),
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
    /// The conditional heat port is present: R·i² + B·ω² flow out of it.
    heat: bool,
}

/// The wiring of a [`DcMachine`]: its unknowns, the slots of the armature
/// and shaft rows (named row_column), its two storages and the heat port.
#[derive(Debug, Clone, Copy)]
pub struct DcMachineWiring {
    p: Unknown,
    n: Unknown,
    shaft: Unknown,
    /// The armature current (internal).
    i: Unknown,
    p_i: Slot,
    n_i: Slot,
    i_p: Slot,
    i_n: Slot,
    i_i: Slot,
    i_w: Slot,
    w_w: Slot,
    w_i: Slot,
    /// `λ = L·i`.
    flux: StateId,
    /// `J·ω`.
    momentum: StateId,
    heat: Option<HeatPort<2>>,
}

impl FromParams for DcMachine {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "dc_machine",
        letter: None,
        doc: "DC machine: armature R, L, back-EMF k·ω, torque k·i, rotor inertia J, friction B",
        terminals: &[
            TerminalDecl::new("p", Domain::Electrical),
            TerminalDecl::new("n", Domain::Electrical),
            TerminalDecl::new("shaft", Domain::Rotational),
            TerminalDecl::conditional("heat", Domain::Thermal, "heat"),
        ],
        internals: &[InternalDecl::new("i", Nature::through(Domain::Electrical))],
        params: &PARAMS,
        quantities: &QUANTITIES,
    };
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        let mut m = Self::new(name, p.get("r"), p.get("l"), p.get("k"), p.get("j"), p.get("b"))?;
        m.ic = p.opt("ic");
        m.wic = p.opt("wic");
        Ok(m.with_heat_port(p.flag("heat")))
    }
}

impl DcMachine {
    /// A machine from its constants (checked against the parameter table).
    pub fn new(name: &str, r: f64, l: f64, k: f64, j: f64, b: f64) -> Result<Self, BuildError> {
        let params = Self::DESCRIPTOR.params;
        Ok(DcMachine {
            name: name.into(),
            r: check_param(params, name, "r", r)?,
            l: check_param(params, name, "l", l)?,
            k: check_param(params, name, "k", k)?,
            j: check_param(params, name, "j", j)?,
            b: check_param(params, name, "b", b)?,
            ic: None,
            wic: None,
            heat: false,
        })
    }

    /// With the heat port: the fourth terminal `heat` (`heat=1`).
    pub fn with_heat_port(mut self, on: bool) -> Self {
        self.heat = on;
        self
    }

    /// `(v(p) − v(n), ω, i)`.
    fn vals(w: &DcMachineWiring, v: &View<'_>) -> (f64, f64, f64) {
        (v.across(w.p, w.n), v.x(w.shaft), v.x(w.i))
    }
}

impl Component for DcMachine {
    type Wiring = DcMachineWiring;
    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn terminals(&self) -> &[TerminalDecl] {
        // The heat port is the last terminal.
        &Self::DESCRIPTOR.terminals[..3 + usize::from(self.heat)]
    }
    fn is_linear(&self) -> bool {
        !self.heat
    }
    fn topology(&self) -> Vec<Branch> {
        // The armature is R in series with L and the back-EMF: a path at
        // the operating point unless R = 0.
        let armature = if self.r > 0.0 {
            BranchKind::Conductive
        } else {
            BranchKind::Inductive
        };
        // The shaft: its inertia, and its viscous friction b·ω, a DC path.
        let mut b = vec![
            Branch::new(0, 1, armature),
            Branch::new(2, Branch::REFERENCE, BranchKind::Capacitive),
        ];
        if self.b > 0.0 {
            b.push(Branch::new(2, Branch::REFERENCE, BranchKind::Conductive));
        }
        b
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<DcMachineWiring, BuildError> {
        let (p, n, w, i) = (s.terminal(0), s.terminal(1), s.terminal(2), s.internal(0));
        // Reserved in this order: terminal rows, armature row, shaft row.
        let (p_i, n_i) = (s.slot(p, i), s.slot(n, i));
        let (i_p, i_n, i_i, i_w) = (s.slot(i, p), s.slot(i, n), s.slot(i, i), s.slot(i, w));
        let (w_w, w_i) = (s.slot(w, w), s.slot(w, i));
        let flux = s.linear_storage("armature flux", 1e-12, &[(i, self.l)], &[(i, 1.0)]);
        let momentum = s.linear_storage("angular momentum", 1e-9, &[(w, self.j)], &[(w, -1.0)]);
        let heat = HeatPort::setup(s, [i, w]);
        Ok(DcMachineWiring {
            p,
            n,
            shaft: w,
            i,
            p_i,
            n_i,
            i_p,
            i_n,
            i_i,
            i_w,
            w_w,
            w_i,
            flux,
            momentum,
            heat,
        })
    }
    fn load(&mut self, wr: &DcMachineWiring, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let (w, i) = (wr.shaft, wr.i);
        let uic = l.mode() == Mode::InitUic;
        let iv = if uic { self.ic.unwrap_or(l.x(i)) } else { l.x(i) };
        let wv = if uic { self.wic.unwrap_or(l.x(w)) } else { l.x(w) };
        let (dflux, a0) = l.integrate(wr.flux, self.l * iv);
        let (dmom, _) = l.integrate(wr.momentum, self.j * wv);
        // Terminal rows: the armature current enters p, leaves n.
        l.add_g(wr.p_i, 1.0);
        l.add_g(wr.n_i, -1.0);
        // Armature row: v(p) − v(n) − R·i − dλ/dt − k·ω = 0.
        l.add_g(wr.i_p, 1.0);
        l.add_g(wr.i_n, -1.0);
        l.add_g(wr.i_i, -self.r - a0 * self.l);
        l.add_g(wr.i_w, -self.k);
        l.add_b(i, dflux - a0 * self.l * iv);
        // Shaft row: τ = J·dω/dt + B·ω − k·i.
        l.add_g(wr.w_w, a0 * self.j + self.b);
        l.add_g(wr.w_i, -self.k);
        l.add_b(w, a0 * self.j * wv - dmom);
        // Heat port: R·i² + B·ω² flow out.
        if let Some(heat) = &wr.heat {
            let (i0, w0) = (l.x(i), l.x(w));
            let loss = self.r * i0 * i0 + self.b * w0 * w0;
            heat.load(l, loss, [2.0 * self.r * i0, 2.0 * self.b * w0], [i0, w0]);
        }
        Ok(())
    }
    fn needs_rhs_load(&self) -> bool {
        // Its history currents are storage terms the core adds itself;
        // a heat port's linearised losses are not.
        self.heat
    }
    fn quantity(&self, wr: &DcMachineWiring, k: usize, v: &View<'_>) -> f64 {
        let (u, w, i) = Self::vals(wr, v);
        match k {
            0 => i,
            1 => w,
            2 => self.k * i,
            3 => u * i,
            4 => (self.k * i - self.b * w - v.qdot(wr.momentum, 0)) * w,
            _ => self.r * i * i + self.b * w * w,
        }
    }
    fn stored_energy(&self, wr: &DcMachineWiring, v: &View<'_>) -> f64 {
        let (_, w, i) = Self::vals(wr, v);
        0.5 * self.l * i * i + 0.5 * self.j * w * w
    }
    fn dissipated_power(&self, wr: &DcMachineWiring, v: &View<'_>) -> f64 {
        self.quantity(wr, 5, v)
    }
}
