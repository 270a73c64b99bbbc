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

use crate::generic::HeatPort;

const TERMS: [TerminalDecl; 4] = [
    TerminalDecl::new("p", Domain::Electrical),
    TerminalDecl::new("n", Domain::Electrical),
    TerminalDecl::new("shaft", Domain::Rotational),
    TerminalDecl::optional("heat", Domain::Thermal),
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
    /// The optional heat port (fourth terminal): R·i² + B·ω² flow out.
    heat: HeatPort<2>,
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
            heat: HeatPort::default(),
        }
    }

    /// With a heat port: connect it as the fourth terminal.
    pub fn with_heat_port(mut self, on: bool) -> Self {
        self.heat.set_wanted(on);
        self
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
        &TERMS[..3 + usize::from(self.heat.is_wanted())]
    }
    fn internals(&self) -> &[InternalDecl] {
        &CURRENT
    }
    fn is_linear(&self) -> bool {
        !self.heat.is_wanted()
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
        self.heat.setup(s, 3, [i, w]);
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
        // Heat port: R·i² + B·ω².
        let (i0, w0) = (l.x(i), l.x(w));
        let loss = self.r * i0 * i0 + self.b * w0 * w0;
        self.heat
            .load(l, loss, [2.0 * self.r * i0, 2.0 * self.b * w0], [i0, w0]);
        Ok(())
    }
    fn needs_rhs_load(&self) -> bool {
        // Its history currents are storage terms the core adds itself;
        // a heat port's linearised losses are not.
        self.heat.is_wanted()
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

// ---------------------------------------------------------------------------

use rcfsim_core::table::{CsvData, Table2};

static MAP_PARAMS: [ParamSpec; 11] = [
    ParamSpec::new(
        "tau_max",
        "N*m",
        Default::Required,
        "peak torque (motoring and generating)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "p_max",
        "W",
        Default::Required,
        "peak power: above p_max/tau_max the torque limit falls as p_max/|ω| (field weakening)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "eta",
        "1",
        Default::Value(0.9),
        "constant efficiency (when no map is given)",
    )
    .constraint(Constraint::Range(1e-3, 1.0)),
    ParamSpec::new(
        "map",
        "path",
        Default::Unset,
        "efficiency map CSV (speed, torque, efficiency), e.g. an ADVISOR motor map",
    )
    .constraint(Constraint::File),
    ParamSpec::new("x", "column", Default::Unset, "map speed column (default speed_rad_s)")
        .constraint(Constraint::Text),
    ParamSpec::new("y", "column", Default::Unset, "map torque column (default torque_nm)").constraint(Constraint::Text),
    ParamSpec::new(
        "z",
        "column",
        Default::Unset,
        "map efficiency column (default efficiency)",
    )
    .constraint(Constraint::Text),
    ParamSpec::new(
        "v_min",
        "V",
        Default::Value(1.0),
        "bus voltage below which the current is computed at v_min",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new("spd_scale", "1", Default::Value(1.0), "map speed-axis scale factor (ADVISOR *_spd_scale)")
        .constraint(Constraint::Positive),
    ParamSpec::new("trq_scale", "1", Default::Value(1.0), "map torque-axis scale factor (ADVISOR *_trq_scale)")
        .constraint(Constraint::Positive),
    ParamSpec::new(
        "map_sign",
        "1",
        Default::Value(1.0),
        "1: the map's torque is the torque delivered (a motor map); -1: the torque absorbed (a generator map such as GC_PM63)",
    )
    .constraint(Constraint::Range(-1.0, 1.0)),
];
const MAP_TERMS: [TerminalDecl; 4] = [
    TerminalDecl::new("p", Domain::Electrical),
    TerminalDecl::new("n", Domain::Electrical),
    TerminalDecl::new("shaft", Domain::Rotational),
    TerminalDecl::new("cmd", Domain::Signal),
];
const MAP_Q: [QuantityDecl; 6] = [
    QuantityDecl {
        name: "torque",
        unit: "N*m",
        doc: "shaft torque delivered (the command within the limit)",
    },
    QuantityDecl {
        name: "w",
        unit: "rad/s",
        doc: "shaft speed",
    },
    QuantityDecl {
        name: "p_mech",
        unit: "W",
        doc: "mechanical power delivered, torque·ω",
    },
    QuantityDecl {
        name: "p_elec",
        unit: "W",
        doc: "electrical power drawn from the bus (negative when generating)",
    },
    QuantityDecl {
        name: "i",
        unit: "A",
        doc: "bus current into p",
    },
    QuantityDecl {
        name: "limit",
        unit: "N*m",
        doc: "torque limit at this speed, min(tau_max, p_max/|ω|)",
    },
];

/// An efficiency-map machine (the thesis's traction motor and generator):
/// the torque follows the command signal within `±min(τmax, Pmax/|ω|)`;
/// the bus supplies `P_m/η` when motoring (`P_m = τ·ω > 0`) and receives
/// `|P_m|·η` when generating, `η` from a 2-D map of (speed, torque) or a
/// constant. The bus current is `P_e/v` (`v` floored at `v_min`).
#[derive(Debug, Clone)]
pub struct MapMachine {
    name: String,
    tau_max: f64,
    p_max: f64,
    eta: f64,
    map: Option<Table2>,
    /// +1: the map's torque axis is the delivered torque; −1: the absorbed.
    map_sign: f64,
    v_min: f64,
    u: [Unknown; 4],
    slots: Option<[Slot; 10]>,
}

impl MapMachine {
    /// Type description.
    pub const INFO: ComponentInfo = ComponentInfo {
        type_name: "map_machine",
        letter: None,
        doc: "efficiency-map machine: torque from a signal within the torque/power limits; losses from a map or a constant η; power from the DC bus",
        terminals: &MAP_TERMS,
        params: &MAP_PARAMS,
        quantities: &MAP_Q,
    };
    /// A machine with constant efficiency.
    pub fn new(name: &str, tau_max: f64, p_max: f64, eta: f64) -> Self {
        MapMachine {
            name: name.into(),
            tau_max,
            p_max,
            eta,
            map: None,
            map_sign: 1.0,
            v_min: 1.0,
            u: [Unknown::GROUND; 4],
            slots: None,
        }
    }
    /// With an efficiency map `η(ω, τ)`.
    pub fn with_map(mut self, map: Table2) -> Self {
        self.map = Some(map);
        self
    }
    /// From resolved parameters (reads the map file if given).
    pub fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        let mut m = Self::new(name, p.get("tau_max"), p.get("p_max"), p.get("eta"));
        m.v_min = p.get("v_min");
        if let Some(path) = p.text("map") {
            let err = |e: rcfsim_core::table::TableError| BuildError::Reference {
                component: name.into(),
                message: e.to_string(),
            };
            let data = CsvData::read(std::path::Path::new(path)).map_err(err)?;
            let t = data
                .table2(
                    p.text("x").unwrap_or("speed_rad_s"),
                    p.text("y").unwrap_or("torque_nm"),
                    p.text("z").unwrap_or("efficiency"),
                )
                .map_err(err)?;
            m.map = Some(t.scaled(p.get("spd_scale"), p.get("trq_scale"), 1.0));
            m.map_sign = if p.get("map_sign") < 0.0 { -1.0 } else { 1.0 };
        }
        Ok(m)
    }
    /// Limit and its slope in ω.
    fn limit(&self, w: f64) -> (f64, f64) {
        let fw = self.p_max / w.abs().max(1e-9);
        if fw < self.tau_max {
            (fw, -fw / w.abs().max(1e-9) * w.signum())
        } else {
            (self.tau_max, 0.0)
        }
    }
    /// `(τ, ∂τ/∂ω, ∂τ/∂cmd)`.
    fn torque(&self, w: f64, cmd: f64) -> (f64, f64, f64) {
        let (lim, dlim) = self.limit(w);
        if cmd > lim {
            (lim, dlim, 0.0)
        } else if cmd < -lim {
            (-lim, -dlim, 0.0)
        } else {
            (cmd, 0.0, 1.0)
        }
    }
    /// `(η, ∂η/∂ω, ∂η/∂τ)`.
    fn efficiency(&self, w: f64, tau: f64) -> (f64, f64, f64) {
        match &self.map {
            Some(t) => {
                let (e, dx, dy) = t.eval(w, self.map_sign * tau);
                let dy = dy * self.map_sign;
                if e > 1e-3 {
                    (e, dx, dy)
                } else {
                    (1e-3, 0.0, 0.0)
                }
            }
            None => (self.eta, 0.0, 0.0),
        }
    }
    /// `(P_e, ∂P_e/∂ω, ∂P_e/∂τ)` for speed `w` and torque `tau`.
    fn electrical(&self, w: f64, tau: f64) -> (f64, f64, f64) {
        let pm = tau * w;
        let (e, ew, et) = self.efficiency(w, tau);
        if pm >= 0.0 {
            // P_e = P_m/η.
            (pm / e, tau / e - pm * ew / (e * e), w / e - pm * et / (e * e))
        } else {
            // P_e = P_m·η.
            (pm * e, tau * e + pm * ew, w * e + pm * et)
        }
    }
    fn values(&self, v: &View<'_>) -> (f64, f64, f64, f64) {
        let [p, n, w, c] = self.u;
        let (wv, cv) = (v.x(w), v.x(c));
        let tau = self.torque(wv, cv).0;
        let pe = self.electrical(wv, tau).0;
        (tau, wv, pe, v.across(p, n))
    }
}

impl Component for MapMachine {
    fn name(&self) -> &str {
        &self.name
    }
    fn type_name(&self) -> &'static str {
        Self::INFO.type_name
    }
    fn terminals(&self) -> &[TerminalDecl] {
        &MAP_TERMS
    }
    fn topology(&self) -> Vec<Branch> {
        // A power sink or source on the bus and a torque source on the
        // shaft; the command is an input only.
        vec![
            Branch::new(0, 1, BranchKind::ThroughSource),
            Branch::new(2, Branch::REFERENCE, BranchKind::ThroughSource),
        ]
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        let (p, n, w, c) = (s.terminal(0), s.terminal(1), s.terminal(2), s.terminal(3));
        self.u = [p, n, w, c];
        self.slots = Some([
            s.slot(p, p),
            s.slot(p, n),
            s.slot(p, w),
            s.slot(p, c),
            s.slot(n, p),
            s.slot(n, n),
            s.slot(n, w),
            s.slot(n, c),
            s.slot(w, w),
            s.slot(w, c),
        ]);
        Ok(())
    }
    fn is_linear(&self) -> bool {
        false
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let s = self.slots.expect("set up");
        let [p, n, w, c] = self.u;
        let (wv, cv) = (l.x(w), l.x(c));
        let v_raw = l.x(p) - l.x(n);
        let (v, dv_on) = if v_raw > self.v_min {
            (v_raw, 1.0)
        } else {
            (self.v_min, 0.0)
        };
        let (tau, dtau_w, dtau_c) = self.torque(wv, cv);
        let (pe, dpe_w, dpe_t) = self.electrical(wv, tau);
        // Bus current into p: i = P_e/v.
        let i = pe / v;
        let di_dv = -pe / (v * v) * dv_on;
        let di_dw = (dpe_w + dpe_t * dtau_w) / v;
        let di_dc = dpe_t * dtau_c / v;
        let g = [di_dv, -di_dv, di_dw, di_dc];
        for k in 0..4 {
            l.add_g(s[k], g[k]);
            l.add_g(s[4 + k], -g[k]);
        }
        let bi = di_dv * v_raw + di_dw * wv + di_dc * cv - i;
        l.add_b(p, bi);
        l.add_b(n, -bi);
        // Shaft: the machine delivers τ, so the torque into its terminal is −τ.
        l.add_g(s[8], -dtau_w);
        l.add_g(s[9], -dtau_c);
        l.add_b(w, -dtau_w * wv - dtau_c * cv + tau);
        Ok(())
    }
    fn quantities(&self) -> &[QuantityDecl] {
        &MAP_Q
    }
    fn quantity(&self, k: usize, v: &View<'_>) -> f64 {
        let (tau, w, pe, u) = self.values(v);
        match k {
            0 => tau,
            1 => w,
            2 => tau * w,
            3 => pe,
            4 => pe / u.max(self.v_min),
            _ => self.limit(w).0,
        }
    }
    fn dissipated_power(&self, v: &View<'_>) -> f64 {
        let (tau, w, pe, _) = self.values(v);
        pe - tau * w
    }
    fn params(&self) -> Vec<(&'static str, f64)> {
        vec![("tau_max", self.tau_max), ("p_max", self.p_max), ("eta", self.eta)]
    }
}

// ---------------------------------------------------------------------------

/// Terminals of the PMSM with its averaged inverter.
const PMSM_TERMS: [TerminalDecl; 8] = [
    TerminalDecl::new("p", Domain::Electrical),
    TerminalDecl::new("n", Domain::Electrical),
    TerminalDecl::new("shaft", Domain::Rotational),
    TerminalDecl::new("vd", Domain::Signal),
    TerminalDecl::new("vq", Domain::Signal),
    TerminalDecl::new("id", Domain::Signal),
    TerminalDecl::new("iq", Domain::Signal),
    TerminalDecl::optional("heat", Domain::Thermal),
];
const PMSM_CURRENTS: [InternalDecl; 2] = [
    InternalDecl {
        name: "id",
        nature: Nature::through(Domain::Electrical),
    },
    InternalDecl {
        name: "iq",
        nature: Nature::through(Domain::Electrical),
    },
];
static PMSM_PARAMS: [ParamSpec; 10] = [
    ParamSpec::new("rs", "Ohm", Default::Required, "stator resistance per phase").constraint(Constraint::NonNegative),
    ParamSpec::new("ld", "H", Default::Required, "d-axis inductance").constraint(Constraint::Positive),
    ParamSpec::new("lq", "H", Default::Required, "q-axis inductance").constraint(Constraint::Positive),
    ParamSpec::new("psi", "Wb", Default::Required, "permanent-magnet flux linkage").constraint(Constraint::NonNegative),
    ParamSpec::new("pp", "1", Default::Required, "pole pairs").constraint(Constraint::Positive),
    ParamSpec::new("j", "kg*m^2", Default::Required, "rotor inertia").constraint(Constraint::Positive),
    ParamSpec::new("b", "N*m*s/rad", Default::Value(0.0), "viscous friction").constraint(Constraint::NonNegative),
    ParamSpec::new(
        "vlimit",
        "1",
        Default::Value(1.0),
        "1: the inverter limits |v_dq| to v_dc/√3 (space-vector modulation's linear range), scaling the command; 0: no limit",
    )
    .constraint(Constraint::Range(0.0, 1.0)),
    ParamSpec::new(
        "v_min",
        "V",
        Default::Value(1.0),
        "bus voltage below which the DC current is computed at v_min",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new("wic", "rad/s", Default::Unset, "initial shaft speed (with UIC)"),
];
const PMSM_Q: [QuantityDecl; 9] = [
    QuantityDecl {
        name: "id",
        unit: "A",
        doc: "d-axis current (amplitude-invariant)",
    },
    QuantityDecl {
        name: "iq",
        unit: "A",
        doc: "q-axis current",
    },
    QuantityDecl {
        name: "w",
        unit: "rad/s",
        doc: "shaft speed (mechanical)",
    },
    QuantityDecl {
        name: "torque",
        unit: "N*m",
        doc: "electromagnetic torque 1.5·pp·(ψ·iq + (Ld − Lq)·id·iq)",
    },
    QuantityDecl {
        name: "vd",
        unit: "V",
        doc: "d-axis voltage applied (the command within the inverter's limit)",
    },
    QuantityDecl {
        name: "vq",
        unit: "V",
        doc: "q-axis voltage applied",
    },
    QuantityDecl {
        name: "p_dc",
        unit: "W",
        doc: "power drawn from the DC bus = 1.5·(vd·id + vq·iq)",
    },
    QuantityDecl {
        name: "p_mech",
        unit: "W",
        doc: "mechanical power out at the shaft, (torque − B·ω − J·dω/dt)·ω",
    },
    QuantityDecl {
        name: "losses",
        unit: "W",
        doc: "1.5·Rs·(id² + iq²) + B·ω²",
    },
];

/// Permanent-magnet synchronous machine in the rotor's dq frame
/// (amplitude-invariant Park transform), fed by an averaged inverter.
///
/// ```text
/// vd = Rs·id + Ld·did/dt − ωe·Lq·iq          ωe = pp·ω
/// vq = Rs·iq + Lq·diq/dt + ωe·(Ld·id + ψ)
/// τe = 1.5·pp·(ψ·iq + (Ld − Lq)·id·iq)
/// τ_shaft = J·dω/dt + B·ω − τe                (torque into the shaft terminal)
/// i_dc = 1.5·(vd·id + vq·iq) / v_dc           (into p: the inverter is lossless)
/// ```
///
/// The dq voltages come from the signal inputs `vd`, `vq` (a current
/// controller built from the signal blocks, or constants); with `vlimit=1`
/// a command beyond the linear modulation range `|v| ≤ v_dc/√3` is scaled
/// back onto it. The currents are reported on the signal outputs `id`,
/// `iq` for such a controller. Energy: `0.75·(Ld·id² + Lq·iq²) + ½·J·ω²`
/// stored, `1.5·Rs·(id² + iq²) + B·ω²` dissipated.
#[derive(Debug, Clone)]
pub struct Pmsm {
    name: String,
    rs: f64,
    ld: f64,
    lq: f64,
    psi: f64,
    pp: f64,
    j: f64,
    b: f64,
    vlimit: bool,
    v_min: f64,
    wic: Option<f64>,
    /// p, n, shaft, vd*, vq*, id out, iq out, id, iq.
    u: [Unknown; 9],
    /// Rows p, n, id, iq, ω × columns p, n, vd*, vq*, id, iq, ω; then the
    /// two output rows' four entries.
    slots: Option<([[Slot; 7]; 5], [Slot; 4])>,
    states: Option<[StateId; 3]>,
    /// The optional heat port (eighth terminal): the copper and friction
    /// losses flow out.
    heat: HeatPort<3>,
}

/// Applied dq voltages and their partial derivatives with respect to
/// (vd*, vq*, v_dc).
struct Applied {
    v: [f64; 2],
    dv: [[f64; 3]; 2],
}

impl Pmsm {
    /// Type description.
    pub const INFO: ComponentInfo = ComponentInfo {
        type_name: "pmsm",
        letter: None,
        doc: "PMSM dq model (Rs, Ld, Lq, ψ, pole pairs, J, B) fed by an averaged inverter that balances DC-side power; dq voltage commands in, dq currents out",
        terminals: &PMSM_TERMS,
        params: &PMSM_PARAMS,
        quantities: &PMSM_Q,
    };

    /// A machine from its constants (inverter limit on).
    #[allow(clippy::too_many_arguments)]
    pub fn new(name: &str, rs: f64, ld: f64, lq: f64, psi: f64, pp: f64, j: f64, b: f64) -> Self {
        Pmsm {
            name: name.into(),
            rs,
            ld,
            lq,
            psi,
            pp,
            j,
            b,
            vlimit: true,
            v_min: 1.0,
            wic: None,
            u: [Unknown::GROUND; 9],
            slots: None,
            states: None,
            heat: HeatPort::default(),
        }
    }

    /// With a heat port: connect it as the eighth terminal.
    pub fn with_heat_port(mut self, on: bool) -> Self {
        self.heat.set_wanted(on);
        self
    }

    /// Switch the inverter's voltage limit on or off.
    pub fn with_voltage_limit(mut self, on: bool) -> Self {
        self.vlimit = on;
        self
    }

    /// From resolved parameters.
    pub fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        let mut m = Self::new(
            name,
            p.get("rs"),
            p.get("ld"),
            p.get("lq"),
            p.get("psi"),
            p.get("pp"),
            p.get("j"),
            p.get("b"),
        );
        m.vlimit = p.get("vlimit") != 0.0;
        m.v_min = p.get("v_min");
        m.wic = p.opt("wic");
        Ok(m)
    }

    /// The inverter's output for commands `(cd, cq)` on a bus `vdc`.
    fn applied(&self, cd: f64, cq: f64, vdc: f64) -> Applied {
        let m = cd.hypot(cq);
        let vmax = vdc.max(0.0) / 3f64.sqrt();
        if !self.vlimit || m <= vmax {
            return Applied {
                v: [cd, cq],
                dv: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            };
        }
        // v = c·vmax/|c|.
        let s = vmax / m;
        let m3 = m * m * m;
        let dvdc = if vdc > 0.0 { 1.0 / (3f64.sqrt() * m) } else { 0.0 };
        let ds = [-vmax * cd / m3, -vmax * cq / m3, dvdc];
        Applied {
            v: [cd * s, cq * s],
            dv: [
                [s + cd * ds[0], cd * ds[1], cd * ds[2]],
                [cq * ds[0], s + cq * ds[1], cq * ds[2]],
            ],
        }
    }

    fn torque(&self, id: f64, iq: f64) -> f64 {
        1.5 * self.pp * (self.psi * iq + (self.ld - self.lq) * id * iq)
    }

    /// (v_dc, vd*, vq*, id, iq, ω) from a view.
    fn vals(&self, v: &View<'_>) -> [f64; 6] {
        let u = self.u;
        [
            v.across(u[0], u[1]),
            v.x(u[3]),
            v.x(u[4]),
            v.x(u[7]),
            v.x(u[8]),
            v.x(u[2]),
        ]
    }
}

impl Component for Pmsm {
    fn name(&self) -> &str {
        &self.name
    }
    fn type_name(&self) -> &'static str {
        Self::INFO.type_name
    }
    fn terminals(&self) -> &[TerminalDecl] {
        &PMSM_TERMS[..7 + usize::from(self.heat.is_wanted())]
    }
    fn internals(&self) -> &[InternalDecl] {
        &PMSM_CURRENTS
    }
    fn topology(&self) -> Vec<Branch> {
        // The DC side draws a controlled current; the shaft has its inertia;
        // the current outputs are driven; the commands are only read.
        vec![
            Branch::new(0, 1, BranchKind::ThroughSource),
            Branch::new(2, Branch::REFERENCE, BranchKind::Capacitive),
            Branch::new(5, Branch::REFERENCE, BranchKind::AcrossSource),
            Branch::new(6, Branch::REFERENCE, BranchKind::AcrossSource),
        ]
    }
    fn is_linear(&self) -> bool {
        false
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        let t: Vec<Unknown> = (0..7).map(|k| s.terminal(k)).collect();
        let (id, iq) = (s.internal(0), s.internal(1));
        self.u = [t[0], t[1], t[2], t[3], t[4], t[5], t[6], id, iq];
        let rows = [t[0], t[1], id, iq, t[2]];
        let cols = [t[0], t[1], t[3], t[4], id, iq, t[2]];
        let g = rows.map(|row| cols.map(|col| s.slot(row, col)));
        let out = [
            s.slot(t[5], t[5]),
            s.slot(t[5], id),
            s.slot(t[6], t[6]),
            s.slot(t[6], iq),
        ];
        self.slots = Some((g, out));
        self.states = Some([
            s.linear_state("d-axis flux", 1e-12, &[(id, self.ld)]),
            s.linear_state("q-axis flux", 1e-12, &[(iq, self.lq)]),
            s.linear_state("angular momentum", 1e-9, &[(t[2], self.j)]),
        ]);
        self.heat.setup(s, 7, [id, iq, t[2]]);
        Ok(())
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let (g, out) = self.slots.expect("set up");
        let [sd, sq, sm] = self.states.expect("set up");
        let u = self.u;
        let x0 = [
            l.x(u[0]),
            l.x(u[1]),
            l.x(u[3]),
            l.x(u[4]),
            l.x(u[7]),
            l.x(u[8]),
            l.x(u[2]),
        ];
        let [_, _, cd, cq, id, iq, w0] = x0;
        let w = if l.mode() == rcfsim_core::component::Mode::InitUic {
            self.wic.unwrap_or(w0)
        } else {
            w0
        };
        let vdc = x0[0] - x0[1];
        let (dfd, a0) = l.integrate(sd, self.ld * id);
        let (dfq, _) = l.integrate(sq, self.lq * iq);
        let (dmom, _) = l.integrate(sm, self.j * w);
        let a = self.applied(cd, cq, vdc);
        let [vd, vq] = a.v;
        let we = self.pp * w0;
        // Columns: p, n, vd*, vq*, id, iq, ω. F and ∂F/∂x per row.
        let mut jac = [[0.0f64; 7]; 5];
        let mut f = [0.0f64; 5];
        // The applied voltages' partials over the columns.
        let dv = |k: usize| -> [f64; 7] { [a.dv[k][2], -a.dv[k][2], a.dv[k][0], a.dv[k][1], 0.0, 0.0, 0.0] };
        let (dvd, dvq) = (dv(0), dv(1));
        // DC current into p: i = P/v_dc, P = 1.5·(vd·id + vq·iq).
        let p_ac = 1.5 * (vd * id + vq * iq);
        let vc = vdc.max(self.v_min);
        f[0] = p_ac / vc;
        for c in 0..7 {
            let dp = 1.5 * (dvd[c] * id + dvq[c] * iq);
            jac[0][c] = dp / vc;
        }
        jac[0][4] += 1.5 * vd / vc;
        jac[0][5] += 1.5 * vq / vc;
        if vdc > self.v_min {
            jac[0][0] -= p_ac / (vc * vc);
            jac[0][1] += p_ac / (vc * vc);
        }
        f[1] = -f[0];
        jac[1] = jac[0].map(|g| -g);
        // d axis: vd − Rs·id − dλd/dt + ωe·Lq·iq = 0.
        f[2] = vd - self.rs * id - dfd + we * self.lq * iq;
        jac[2] = dvd;
        jac[2][4] -= self.rs + a0 * self.ld;
        jac[2][5] += we * self.lq;
        jac[2][6] += self.pp * self.lq * iq;
        // q axis: vq − Rs·iq − dλq/dt − ωe·(Ld·id + ψ) = 0.
        f[3] = vq - self.rs * iq - dfq - we * (self.ld * id + self.psi);
        jac[3] = dvq;
        jac[3][5] -= self.rs + a0 * self.lq;
        jac[3][4] -= we * self.ld;
        jac[3][6] -= self.pp * (self.ld * id + self.psi);
        // Shaft: τ into the terminal = dJω/dt + B·ω − τe.
        f[4] = dmom + self.b * w0 - self.torque(id, iq);
        jac[4][6] = a0 * self.j + self.b;
        jac[4][4] = -1.5 * self.pp * (self.ld - self.lq) * iq;
        jac[4][5] = -1.5 * self.pp * (self.psi + (self.ld - self.lq) * id);
        let rows = [u[0], u[1], u[7], u[8], u[2]];
        for r in 0..5 {
            let mut gx = 0.0;
            for c in 0..7 {
                l.add_g(g[r][c], jac[r][c]);
                gx += jac[r][c] * x0[c];
            }
            l.add_b(rows[r], gx - f[r]);
        }
        // Outputs: y_d = id, y_q = iq.
        l.add_g(out[0], 1.0);
        l.add_g(out[1], -1.0);
        l.add_g(out[2], 1.0);
        l.add_g(out[3], -1.0);
        // Heat port: 1.5·Rs·(id² + iq²) + B·ω².
        let loss = 1.5 * self.rs * (id * id + iq * iq) + self.b * w0 * w0;
        let grad = [3.0 * self.rs * id, 3.0 * self.rs * iq, 2.0 * self.b * w0];
        self.heat.load(l, loss, grad, [id, iq, w0]);
        Ok(())
    }
    fn quantities(&self) -> &[QuantityDecl] {
        &PMSM_Q
    }
    fn quantity(&self, k: usize, v: &View<'_>) -> f64 {
        let [vdc, cd, cq, id, iq, w] = self.vals(v);
        let a = self.applied(cd, cq, vdc);
        let [_, _, sm] = self.states.expect("set up");
        match k {
            0 => id,
            1 => iq,
            2 => w,
            3 => self.torque(id, iq),
            4 => a.v[0],
            5 => a.v[1],
            6 => 1.5 * (a.v[0] * id + a.v[1] * iq),
            7 => (self.torque(id, iq) - self.b * w - v.qdot(sm, 0)) * w,
            _ => 1.5 * self.rs * (id * id + iq * iq) + self.b * w * w,
        }
    }
    fn stored_energy(&self, v: &View<'_>) -> f64 {
        let [_, _, _, id, iq, w] = self.vals(v);
        0.75 * (self.ld * id * id + self.lq * iq * iq) + 0.5 * self.j * w * w
    }
    fn dissipated_power(&self, v: &View<'_>) -> f64 {
        self.quantity(8, v)
    }
    fn params(&self) -> Vec<(&'static str, f64)> {
        vec![
            ("rs", self.rs),
            ("ld", self.ld),
            ("lq", self.lq),
            ("psi", self.psi),
            ("pp", self.pp),
            ("j", self.j),
            ("b", self.b),
        ]
    }
}
