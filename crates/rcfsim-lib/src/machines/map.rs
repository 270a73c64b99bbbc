//! [`MapMachine`]: an efficiency-map machine (the thesis's traction motor
//! and generator), a torque source on the shaft and a power sink or source
//! on the DC bus.

use rcfsim_core::component::{
    Branch, BranchKind, Descriptor, FromParams, Hooks, Load, QuantityDecl, Setup, TerminalDecl, View,
};
use rcfsim_core::domain::Domain;
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::matrix::{Slot, Unknown};
use rcfsim_core::param::{check_param, Constraint, ParamDefault, ParamSpec, ParamValues};
use rcfsim_core::table::{AxisWatch, CsvData, Table2, TableError};
use rcfsim_core::Component;
use std::path::Path;

static PARAMS: [ParamSpec; 11] = [
    ParamSpec::new(
        "tau_max",
        "N*m",
        ParamDefault::Required,
        "peak torque (motoring and generating)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "p_max",
        "W",
        ParamDefault::Required,
        "peak power: above p_max/tau_max the torque limit falls as p_max/|ω| (field weakening)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "eta",
        "1",
        ParamDefault::Value(0.9),
        "constant efficiency (when no map is given)",
    )
    .constraint(Constraint::Range(1e-3, 1.0)),
    ParamSpec::new(
        "map",
        "path",
        ParamDefault::Unset,
        "efficiency map CSV (speed, torque, efficiency), e.g. an ADVISOR motor map",
    )
    .constraint(Constraint::File),
    ParamSpec::new(
        "x",
        "column",
        ParamDefault::Unset,
        "map speed column (default speed_rad_s)",
    )
    .constraint(Constraint::Text),
    ParamSpec::new(
        "y",
        "column",
        ParamDefault::Unset,
        "map torque column (default torque_nm)",
    )
    .constraint(Constraint::Text),
    ParamSpec::new(
        "z",
        "column",
        ParamDefault::Unset,
        "map efficiency column (default efficiency)",
    )
    .constraint(Constraint::Text),
    ParamSpec::new(
        "v_min",
        "V",
        ParamDefault::Value(1.0),
        "bus voltage below which the current is computed at v_min",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "spd_scale",
        "1",
        ParamDefault::Value(1.0),
        "map speed-axis scale factor (ADVISOR *_spd_scale)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "trq_scale",
        "1",
        ParamDefault::Value(1.0),
        "map torque-axis scale factor (ADVISOR *_trq_scale)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "map_sign",
        "1",
        ParamDefault::Value(1.0),
        "1: the map's torque is the torque delivered (a motor map); \
         -1: the torque absorbed (a generator map such as GC_PM63)",
    )
    .constraint(Constraint::Range(-1.0, 1.0)),
];
const QUANTITIES: [QuantityDecl; 6] = [
    QuantityDecl::new("torque", "N*m", "shaft torque delivered (the command within the limit)"),
    QuantityDecl::new("w", "rad/s", "shaft speed"),
    QuantityDecl::new("p_mech", "W", "mechanical power delivered, torque·ω"),
    QuantityDecl::new(
        "p_elec",
        "W",
        "electrical power drawn from the bus (negative when generating)",
    ),
    QuantityDecl::new("i", "A", "bus current into p"),
    QuantityDecl::new("limit", "N*m", "torque limit at this speed, min(tau_max, p_max/|ω|)"),
];

/// An efficiency-map machine (the thesis's traction motor and generator):
/// the torque follows the command signal within `±min(τmax, Pmax/|ω|)`;
/// the bus supplies `P_m/η` when motoring (`P_m = τ·ω > 0`) and receives
/// `|P_m|·η` when generating, `η` from a 2-D map of (speed, torque) or a
/// constant. The bus current is `P_e/v` (`v` floored at `v_min`). Beyond
/// the map's axes η holds its edge values; an accepted point beyond one is
/// reported once after the run (`Hooks::warnings`).
#[derive(Debug, Clone)]
pub struct MapMachine {
    name: String,
    tau_max: f64,
    p_max: f64,
    eta: f64,
    map: Option<EfficiencyMap>,
    /// +1: the map's torque axis is the delivered torque; −1: the absorbed.
    map_sign: f64,
    v_min: f64,
}

/// An efficiency map with its inputs watched at the accepted points.
#[derive(Debug, Clone)]
struct EfficiencyMap {
    table: Table2,
    /// The speed and the torque as looked up (in the map's sign).
    watch: [AxisWatch; 2],
}

/// The wiring of a [`MapMachine`].
#[derive(Debug, Clone, Copy)]
pub struct MapMachineWiring {
    p: Unknown,
    n: Unknown,
    shaft: Unknown,
    cmd: Unknown,
    /// The bus rows p and n × the columns p, n, shaft, cmd.
    bus: [[Slot; 4]; 2],
    /// Shaft row × shaft and cmd.
    w_w: Slot,
    w_c: Slot,
}

impl FromParams for MapMachine {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "map_machine",
        letter: None,
        doc: "efficiency-map machine: torque from a signal within the torque/power limits; losses from a map or a \
              constant η; power from the DC bus",
        terminals: &[
            TerminalDecl::new("p", Domain::Electrical),
            TerminalDecl::new("n", Domain::Electrical),
            TerminalDecl::new("shaft", Domain::Rotational),
            TerminalDecl::new("cmd", Domain::Signal),
        ],
        internals: &[],
        params: &PARAMS,
        quantities: &QUANTITIES,
    };
    /// Reads the map file if given.
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        let mut m = Self::new(name, p.get("tau_max"), p.get("p_max"), p.get("eta"))?;
        m.v_min = p.get("v_min");
        if let Some(path) = p.text("map") {
            let err = |e: TableError| BuildError::Reference {
                component: name.into(),
                message: e.to_string(),
            };
            let data = CsvData::read(Path::new(path)).map_err(err)?;
            let t = data
                .table2(
                    p.text("x").unwrap_or("speed_rad_s"),
                    p.text("y").unwrap_or("torque_nm"),
                    p.text("z").unwrap_or("efficiency"),
                )
                .map_err(err)?;
            m.map_sign = if p.get("map_sign") < 0.0 { -1.0 } else { 1.0 };
            m = m.with_map(t.scaled(p.get("spd_scale"), p.get("trq_scale"), 1.0));
        }
        Ok(m)
    }
}

impl MapMachine {
    /// A machine with constant efficiency (values checked against the
    /// parameter table).
    pub fn new(name: &str, tau_max: f64, p_max: f64, eta: f64) -> Result<Self, BuildError> {
        let params = Self::DESCRIPTOR.params;
        Ok(MapMachine {
            name: name.into(),
            tau_max: check_param(params, name, "tau_max", tau_max)?,
            p_max: check_param(params, name, "p_max", p_max)?,
            eta: check_param(params, name, "eta", eta)?,
            map: None,
            map_sign: 1.0,
            v_min: 1.0,
        })
    }
    /// With an efficiency map `η(ω, τ)`.
    pub fn with_map(mut self, map: Table2) -> Self {
        let torque = if self.map_sign < 0.0 {
            "absorbed torque"
        } else {
            "torque"
        };
        let watch = map.watches("efficiency map", ("speed", "rad/s"), (torque, "N*m"));
        self.map = Some(EfficiencyMap { table: map, watch });
        self
    }
    /// Observe hook: the map's inputs at an accepted point, `(ω, ±τ)` as
    /// [`MapMachine::efficiency`] looks them up.
    fn observe(&mut self, wr: &MapMachineWiring, v: &View<'_>) {
        let (tau, w, _, _) = self.values(wr, v);
        let sign = self.map_sign;
        if let Some(m) = &mut self.map {
            let t = v.time();
            m.watch[0].see(w, t);
            m.watch[1].see(sign * tau, t);
        }
    }
    /// Warnings hook: each map input that left its axis, once.
    fn warnings(&self, report: &mut dyn FnMut(String)) {
        for a in self.map.iter().flat_map(|m| &m.watch) {
            if let Some(m) = a.warning() {
                report(m);
            }
        }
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
            Some(m) => {
                let (e, dx, dy) = m.table.eval(w, self.map_sign * tau);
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
    /// `(τ, ω, P_e, v(p) − v(n))`.
    fn values(&self, wr: &MapMachineWiring, v: &View<'_>) -> (f64, f64, f64, f64) {
        let (wv, cv) = (v.x(wr.shaft), v.x(wr.cmd));
        let tau = self.torque(wv, cv).0;
        let pe = self.electrical(wv, tau).0;
        (tau, wv, pe, v.across(wr.p, wr.n))
    }
}

impl Component for MapMachine {
    type Wiring = MapMachineWiring;
    const HOOKS: Hooks<Self> = Hooks {
        observe: Some(Self::observe),
        warnings: Some(Self::warnings),
        ..Hooks::NONE
    };
    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn topology(&self) -> Vec<Branch> {
        // A power sink or source on the bus and a torque source on the
        // shaft; the command is an input only.
        vec![
            Branch::new(0, 1, BranchKind::ThroughSource),
            Branch::new(2, Branch::REFERENCE, BranchKind::ThroughSource),
        ]
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<MapMachineWiring, BuildError> {
        let (p, n, w, c) = (s.terminal(0), s.terminal(1), s.terminal(2), s.terminal(3));
        let bus = [p, n].map(|row| [p, n, w, c].map(|col| s.slot(row, col)));
        let (w_w, w_c) = (s.slot(w, w), s.slot(w, c));
        Ok(MapMachineWiring {
            p,
            n,
            shaft: w,
            cmd: c,
            bus,
            w_w,
            w_c,
        })
    }
    fn is_linear(&self) -> bool {
        false
    }
    fn load(&mut self, wr: &MapMachineWiring, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let (p, n, w, c) = (wr.p, wr.n, wr.shaft, wr.cmd);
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
        for (k, &gk) in g.iter().enumerate() {
            l.add_g(wr.bus[0][k], gk);
            l.add_g(wr.bus[1][k], -gk);
        }
        let bi = di_dv * v_raw + di_dw * wv + di_dc * cv - i;
        l.add_b(p, bi);
        l.add_b(n, -bi);
        // Shaft: the machine delivers τ, so the torque into its terminal is −τ.
        l.add_g(wr.w_w, -dtau_w);
        l.add_g(wr.w_c, -dtau_c);
        l.add_b(w, -dtau_w * wv - dtau_c * cv + tau);
        Ok(())
    }
    fn quantity(&self, wr: &MapMachineWiring, k: usize, v: &View<'_>) -> f64 {
        let (tau, w, pe, u) = self.values(wr, v);
        match k {
            0 => tau,
            1 => w,
            2 => tau * w,
            3 => pe,
            4 => pe / u.max(self.v_min),
            _ => self.limit(w).0,
        }
    }
    fn dissipated_power(&self, wr: &MapMachineWiring, v: &View<'_>) -> f64 {
        let (tau, w, pe, _) = self.values(wr, v);
        pe - tau * w
    }
}
