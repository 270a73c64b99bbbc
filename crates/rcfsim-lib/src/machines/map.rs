//! [`MapMachine`]: an efficiency-map machine (the thesis's traction motor
//! and generator), a torque source on the shaft and a power sink or source
//! on the DC bus.

use super::UnderVoltage;
use rcfsim_core::component::{
    switch_state, Accept, Branch, BranchKind, Descriptor, FromParams, Hooks, Load, Mode, QuantityDecl, Setup,
    TerminalDecl, View,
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
        "bus voltage below which the machine is a constant impedance: torque and power × (v/v_min)², \
         i = P·v/v_min² (a warning says when)",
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
const QUANTITIES: [QuantityDecl; 7] = [
    QuantityDecl::new(
        "torque",
        "N*m",
        "shaft torque delivered (the command within the limit, derated below v_min)",
    ),
    QuantityDecl::new("w", "rad/s", "shaft speed"),
    QuantityDecl::new("p_mech", "W", "mechanical power delivered, torque·ω"),
    QuantityDecl::new(
        "p_elec",
        "W",
        "electrical power drawn from the bus (negative when generating)",
    ),
    QuantityDecl::new("i", "A", "bus current into p"),
    QuantityDecl::new("limit", "N*m", "torque limit at this speed, min(tau_max, p_max/|ω|)"),
    QuantityDecl::new(
        "derate",
        "1",
        "the bus-voltage derating of torque and power: 1, or (v/v_min)² below v_min",
    ),
];

/// An efficiency-map machine (the thesis's traction motor and generator):
/// the torque follows the command signal within `±min(τmax, Pmax/|ω|)`;
/// the bus supplies `P_m/η` when motoring (`P_m = τ·ω > 0`) and receives
/// `|P_m|·η` when generating, `η` from a 2-D map of (speed, torque) or a
/// constant. The bus current is `P_e/v`. Below `v_min` the torque and the
/// power scale by `(v/v_min)²`, a constant impedance ([`UnderVoltage`]): a
/// demand beyond the source's maximum power point settles at a low positive
/// bus voltage, with a warning. Beyond the map's axes η holds its
/// edge values; an accepted point beyond one is reported once after the
/// run (`Hooks::warnings`).
#[derive(Debug, Clone)]
pub struct MapMachine {
    name: String,
    tau_max: f64,
    p_max: f64,
    eta: f64,
    map: Option<EfficiencyMap>,
    /// +1: the map's torque axis is the delivered torque; −1: the absorbed.
    map_sign: f64,
    /// The derating below `v_min`, and the accepted points below it.
    uv: UnderVoltage,
    /// The law below `v_min` holds (a discrete state, switched where the
    /// accepted bus voltage crosses it).
    derated: bool,
    /// Between a UIC start's initial load and its observation at t = 0.
    uic_start: bool,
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
        m.uv = UnderVoltage::new(p.get("v_min"));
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
            uv: UnderVoltage::new(1.0),
            derated: false,
            uic_start: false,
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
    /// [`Component::load`] while derated: `τ = s·τ₀` and `P_e = s·P_e(ω, τ₀)`
    /// with `s = (v/v_min)²` (η at the commanded point), so the bus current
    /// `i = P_e(ω, τ₀)·v/v_min²` is linear in `v`, a constant impedance.
    fn load_derated(
        &self,
        wr: &MapMachineWiring,
        l: &mut Load<'_>,
        v: f64,
        (tau0, dtau0_w, dtau0_c): (f64, f64, f64),
    ) -> Result<(), ComponentError> {
        let (p, n, w, c) = (wr.p, wr.n, wr.shaft, wr.cmd);
        let (wv, cv) = (l.x(w), l.x(c));
        let (s, _) = self.uv.scale(v);
        let (pe0, dpe_w, dpe_t) = self.electrical(wv, tau0);
        let vm2 = self.uv.v_min() * self.uv.v_min();
        // i = P_e0·v/v_min², linear in v.
        let i = pe0 * v / vm2;
        let di_dv = pe0 / vm2;
        let di_dw = (dpe_w + dpe_t * dtau0_w) * v / vm2;
        let di_dc = dpe_t * dtau0_c * v / vm2;
        let g = [di_dv, -di_dv, di_dw, di_dc];
        for (k, &gk) in g.iter().enumerate() {
            l.add_g(wr.bus[0][k], gk);
            l.add_g(wr.bus[1][k], -gk);
        }
        let bi = di_dv * v + di_dw * wv + di_dc * cv - i;
        l.add_b(p, bi);
        l.add_b(n, -bi);
        // Shaft: −s·τ₀ into the terminal. Its slope in v (2v/v_min²·τ₀) has no
        // matrix entry: one more entry reorders the sparse LU of every circuit
        // with a map machine and moves its results by rounding; Newton
        // converges on the true residual all the same, linearly while derated.
        let (tau, dtau_w, dtau_c) = (s * tau0, s * dtau0_w, s * dtau0_c);
        l.add_g(wr.w_w, -dtau_w);
        l.add_g(wr.w_c, -dtau_c);
        l.add_b(w, -dtau_w * wv - dtau_c * cv + tau);
        Ok(())
    }
    /// Whether the solution in `v` calls for the derated law: its bus below
    /// `v_min`.
    fn wants_derating(&self, wr: &MapMachineWiring, v: &View<'_>) -> bool {
        self.uv.below(v.across(wr.p, wr.n))
    }
    /// Event hook: a solution on the other side of `v_min` than the present
    /// law. Reported at the step's start, so that the step is redone from
    /// there in the other state: at a fold the bus jumps, with no crossing
    /// to locate.
    fn event(&self, wr: &MapMachineWiring, v: &View<'_>) -> Option<f64> {
        (self.wants_derating(wr, v) != self.derated).then(|| v.time_prev())
    }
    /// Settle hook: the law the solution calls for (not from the initial
    /// conditions of a UIC start: a bus without `.ic` is at its initial
    /// guess, 0 V, until the start is solved).
    fn settle_law(&mut self, wr: &MapMachineWiring, v: &View<'_>) -> bool {
        if v.mode() == Mode::InitUic {
            return false;
        }
        let next = self.wants_derating(wr, v);
        switch_state(&mut self.derated, next)
    }
    /// Accept hook: the law of the accepted point (it holds already unless
    /// the event could not be landed on).
    fn accept_step(&mut self, wr: &MapMachineWiring, a: &mut Accept<'_>) {
        let next = self.wants_derating(wr, a.view());
        a.switch(&mut self.derated, next);
    }
    /// With full power down to `v_min` (V; checked against the parameter
    /// table), derated below it.
    pub fn with_v_min(mut self, v_min: f64) -> Result<Self, BuildError> {
        self.uv = UnderVoltage::new(check_param(Self::DESCRIPTOR.params, &self.name, "v_min", v_min)?);
        Ok(self)
    }
    /// Observe hook: the bus voltage, and the map's inputs `(ω, ±τ₀)` as
    /// [`MapMachine::efficiency`] looks them up (at the commanded torque,
    /// also while derated), at an accepted point.
    fn observe(&mut self, wr: &MapMachineWiring, v: &View<'_>) {
        // A UIC start is observed at t = 0 once it is solved.
        self.uic_start = false;
        let (w, u) = (v.x(wr.shaft), v.across(wr.p, wr.n));
        let tau = self.torque(w, v.x(wr.cmd)).0;
        let (sign, t) = (self.map_sign, v.time());
        self.uv.see(u, t);
        if let Some(m) = &mut self.map {
            m.watch[0].see(w, t);
            m.watch[1].see(sign * tau, t);
        }
    }
    /// Warnings hook: the bus below v_min, each map input that left its
    /// axis; once each.
    fn warnings(&self, report: &mut dyn FnMut(String)) {
        let map = self.map.iter().flat_map(|m| &m.watch).map(AxisWatch::warning);
        for m in [self.uv.warning()].into_iter().chain(map).flatten() {
            report(m);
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
    /// `(τ, ω, P_e, v(p) − v(n))`, derated while the law below `v_min` holds.
    fn values(&self, wr: &MapMachineWiring, v: &View<'_>) -> (f64, f64, f64, f64) {
        let (wv, cv, u) = (v.x(wr.shaft), v.x(wr.cmd), v.across(wr.p, wr.n));
        let tau = self.torque(wv, cv).0;
        let pe = self.electrical(wv, tau).0;
        let s = self.derate(u);
        (tau * s, wv, pe * s, u)
    }
    /// The scale of torque and power at the bus voltage `u`: 1, or
    /// `(u/v_min)²` while derated.
    fn derate(&self, u: f64) -> f64 {
        if self.derated {
            self.uv.scale(u).0
        } else {
            1.0
        }
    }
}

impl Component for MapMachine {
    type Wiring = MapMachineWiring;
    const HOOKS: Hooks<Self> = Hooks {
        accept: Some(Self::accept_step),
        settle: Some(Self::settle_law),
        event_time: Some(Self::event),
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
        let (tau, dtau_w, dtau_c) = self.torque(wv, cv);
        match l.mode() {
            Mode::InitUic => self.uic_start = true,
            // The solve that makes a UIC start consistent: no accepted point
            // has set the law yet, and the initial guess (0 V) is no state of
            // the bus. From its second iteration the law follows the
            // iterate, and the last one's is the state the start keeps.
            Mode::Tran if self.uic_start && l.iteration() > 0 => self.derated = self.uv.below(v_raw),
            _ => {}
        }
        if self.derated {
            return self.load_derated(wr, l, v_raw, (tau, dtau_w, dtau_c));
        }
        // An iterate below v_min draws P_e/v_min (a Newton aid: a solution
        // there switches to the derated law).
        let (v, dv_on) = if v_raw > self.uv.v_min() {
            (v_raw, 1.0)
        } else {
            (self.uv.v_min(), 0.0)
        };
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
            // Derated: i = P_e0·u/v_min², exactly s·P_e0/u where u ≠ 0.
            4 if self.derated => self.electrical(w, self.torque(w, v.x(wr.cmd)).0).0 * u / self.uv.v_min().powi(2),
            4 => pe / u.max(self.uv.v_min()),
            5 => self.limit(w).0,
            _ => self.derate(u),
        }
    }
    fn dissipated_power(&self, wr: &MapMachineWiring, v: &View<'_>) -> f64 {
        let (tau, w, pe, _) = self.values(wr, v);
        pe - tau * w
    }
}
