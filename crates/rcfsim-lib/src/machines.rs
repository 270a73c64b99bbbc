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

// ---------------------------------------------------------------------------

use rcfsim_core::table::{CsvData, Table2};

static MAP_PARAMS: [ParamSpec; 8] = [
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
            m.map = Some(t);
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
                let (e, dx, dy) = t.eval(w, tau);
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
