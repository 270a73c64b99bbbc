//! Internal combustion engine, map-based (seed thesis section 6.2;
//! ADVISOR's `fc_*` data).
//!
//! [`Engine`]: a torque source on a shaft, its torque following a torque
//! command through a first-order lag, within the wide-open-throttle (WOT)
//! and closed-throttle curves; its fuel rate from a map over speed and
//! torque. Terminals: the shaft (rotational, against the ground frame) and
//! the torque command (signal, N·m). Internal unknown: the delivered torque
//! `τ`.
//!
//! ```text
//! T·dτ/dt + τ = clamp(cmd + g_idle·max(0, ω_idle − ω), τ_ct(ω), τ_wot(ω))
//! τ_wot(ω) = min(s_τ·WOT(ω/s_ω), P_max/ω) · governor(ω)
//! τ_shaft = J·dω/dt − τ                      (torque into the shaft terminal)
//! ṁ_fuel = s_ω·s_τ·map(ω/s_ω, max(τ, 0)/s_τ)    (g/s, ≥ 0)
//! ```
//!
//! The governor ramps the WOT torque to zero between `w_max` and
//! `1.05·w_max`. Scaling is ADVISOR's: the speed and torque axes are
//! multiplied by `spd_scale` and `trq_scale`, the fuel rate by both (fuel
//! power scales with power). With a BSFC map (`z_unit=g/kWh`) the rate is
//! `bsfc·τ·ω/3.6e6`. At zero or negative torque the fuel rate is the map's
//! at zero torque (idling, or the closed-throttle motoring of a diesel
//! without fuel cut-off); it never falls below zero.
//!
//! Beyond the tables the WOT and closed-throttle curves hold their end
//! values and the fuel map extrapolates linearly (as ADVISOR does); an
//! accepted point whose speed or torque lies beyond an axis is reported
//! once after the run, per table input: the table, the input, the extreme
//! value seen, the axis and the first time (`Hooks::warnings`).
//!
//! Energy: the fuel power `ṁ·LHV` is supplied; what is not delivered to
//! the shaft, `ṁ·LHV − τ·ω`, is dissipated; the rotor stores `½·J·ω²`.
//! The cumulative fuel (litres, by the trapezoidal rule over the accepted
//! steps) and the efficiency are named quantities.

use rcfsim_core::component::{
    Accept, Branch, BranchKind, Descriptor, FromParams, Hooks, InternalDecl, Load, Mode, QuantityDecl, Setup,
    TerminalDecl, View,
};
use rcfsim_core::domain::{Domain, Nature};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::integrate::StateId;
use rcfsim_core::matrix::{Slot, Unknown};
use rcfsim_core::param::{check_param, Constraint, ParamDefault, ParamSpec, ParamValues};
use rcfsim_core::table::{AxisWatch, CsvData, Extrapolation, Table1, Table2, TableError};
use rcfsim_core::Component;
use std::path::Path;

static PARAMS: [ParamSpec; 20] = [
    ParamSpec::new(
        "fuel_map",
        "path",
        ParamDefault::Required,
        "fuel map CSV in long form (speed, torque, fuel rate or BSFC), e.g. ADVISOR's engine_map_FC_CI171.csv",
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
        "map fuel column (default fuel_g_per_s)",
    )
    .constraint(Constraint::Text),
    ParamSpec::new(
        "z_unit",
        "g/s|g/kWh",
        ParamDefault::Unset,
        "unit of the fuel column: g/s (default) or g/kWh (BSFC)",
    )
    .constraint(Constraint::Text),
    ParamSpec::new(
        "wot",
        "path",
        ParamDefault::Required,
        "wide-open-throttle curve CSV (speed, max torque[, closed-throttle torque])",
    )
    .constraint(Constraint::File),
    ParamSpec::new(
        "wot_x",
        "column",
        ParamDefault::Unset,
        "WOT speed column (default speed_rad_s)",
    )
    .constraint(Constraint::Text),
    ParamSpec::new(
        "wot_y",
        "column",
        ParamDefault::Unset,
        "WOT torque column (default torque_max_nm)",
    )
    .constraint(Constraint::Text),
    ParamSpec::new(
        "ct_y",
        "column",
        ParamDefault::Unset,
        "closed-throttle torque column (default closed_throttle_torque_nm if present, else no motoring torque)",
    )
    .constraint(Constraint::Text),
    ParamSpec::new(
        "trq_scale",
        "1",
        ParamDefault::Value(1.0),
        "torque scale factor (ADVISOR fc_trq_scale)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "spd_scale",
        "1",
        ParamDefault::Value(1.0),
        "speed scale factor (ADVISOR fc_spd_scale)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "p_max",
        "W",
        ParamDefault::Value(f64::INFINITY),
        "power limit on the WOT torque",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "w_max",
        "rad/s",
        ParamDefault::Unset,
        "governed maximum speed (default the WOT curve's last speed)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "w_idle",
        "rad/s",
        ParamDefault::Value(0.0),
        "idle speed of the idle governor",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "g_idle",
        "N*m*s/rad",
        ParamDefault::Value(0.0),
        "idle governor gain: torque added per rad/s below w_idle (0: off)",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "t",
        "s",
        ParamDefault::Value(1.5),
        "time constant of the torque response",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "j",
        "kg*m^2",
        ParamDefault::Value(0.0),
        "rotor inertia (0: none; put it on the shaft node instead)",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new("density", "g/L", ParamDefault::Value(850.0), "fuel density").constraint(Constraint::Positive),
    ParamSpec::new("lhv", "J/g", ParamDefault::Value(43000.0), "fuel lower heating value")
        .constraint(Constraint::Positive),
    ParamSpec::new(
        "tic",
        "N*m",
        ParamDefault::Unset,
        "initial torque (with UIC; default 0)",
    ),
];

const QUANTITIES: [QuantityDecl; 9] = [
    QuantityDecl::new("torque", "N*m", "torque delivered to the shaft"),
    QuantityDecl::new("speed", "rad/s", "shaft speed"),
    QuantityDecl::new("power", "W", "mechanical power delivered, torque·speed"),
    QuantityDecl::new("fuel_rate", "g/s", "fuel mass flow"),
    QuantityDecl::new("fuel", "L", "cumulative fuel since the start of the transient"),
    QuantityDecl::new("fuel_power", "W", "fuel power, fuel_rate·LHV"),
    QuantityDecl::new("efficiency", "1", "power/fuel_power (0 when no fuel flows)"),
    QuantityDecl::new(
        "limit",
        "N*m",
        "WOT torque at this speed (with the power limit and the governor)",
    ),
    QuantityDecl::new(
        "demand",
        "N*m",
        "the torque the lag follows: the command (plus the idle governor) within the limits",
    ),
];

/// A map-based internal combustion engine.
#[derive(Debug, Clone)]
pub struct Engine {
    name: String,
    fuel: Table2,
    bsfc: bool,
    wot: Table1,
    ct: Option<Table1>,
    p_max: f64,
    w_max: f64,
    w_idle: f64,
    g_idle: f64,
    t: f64,
    j: f64,
    density: f64,
    lhv: f64,
    tic: Option<f64>,
    /// Cumulative fuel (g) up to the last accepted step.
    fuel_g: f64,
    /// The tables' inputs at the accepted points, for the warnings.
    watch: Watches,
}

/// The inputs of the engine's tables, watched at the accepted points.
#[derive(Debug, Clone)]
struct Watches {
    /// The fuel map's speed and torque.
    fuel: [AxisWatch; 2],
    wot: AxisWatch,
    ct: Option<AxisWatch>,
}

impl Watches {
    fn new(fuel: &Table2, bsfc: bool, wot: &Table1, ct: Option<&Table1>) -> Self {
        let what = if bsfc { "BSFC map" } else { "fuel map" };
        Watches {
            fuel: fuel.watches(what, ("speed", "rad/s"), ("torque", "N*m")),
            wot: wot.watch("WOT curve", "speed", "rad/s"),
            ct: ct.map(|t| t.watch("closed-throttle curve", "speed", "rad/s")),
        }
    }
}

/// The wiring of an [`Engine`].
#[derive(Debug, Clone, Copy)]
pub struct EngineWiring {
    shaft: Unknown,
    cmd: Unknown,
    /// The delivered torque (internal).
    tau: Unknown,
    /// The torque row against τ, ω and cmd; the shaft row against τ and ω.
    tau_tau: Slot,
    tau_w: Slot,
    tau_cmd: Slot,
    w_tau: Slot,
    w_w: Slot,
    /// `T·τ` (the lag) and `J·ω`.
    lag: StateId,
    momentum: StateId,
}

/// The derivative of `clamp(v, lo, hi)` in v, lo and hi.
fn clamp_d(v: f64, lo: f64, hi: f64) -> (f64, [f64; 3]) {
    if v > hi {
        (hi, [0.0, 0.0, 1.0])
    } else if v < lo {
        (lo, [0.0, 1.0, 0.0])
    } else {
        (v, [1.0, 0.0, 0.0])
    }
}

impl FromParams for Engine {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "engine",
        letter: None,
        doc: "map-based combustion engine: torque command through a first-order lag within the WOT and \
              closed-throttle curves; fuel from a map; cumulative litres",
        terminals: &[
            TerminalDecl::new("shaft", Domain::Rotational),
            TerminalDecl::new("cmd", Domain::Signal),
        ],
        internals: &[InternalDecl::new("tau", Nature::through(Domain::Rotational))],
        params: &PARAMS,
        quantities: &QUANTITIES,
    };
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        let err = |e: TableError| BuildError::Reference {
            component: name.into(),
            message: e.to_string(),
        };
        let bad = |param: &str, value: f64, expected: &str| BuildError::BadParameter {
            component: name.into(),
            param: param.into(),
            value,
            expected: expected.into(),
        };
        let (st, sw) = (p.get("trq_scale"), p.get("spd_scale"));
        let bsfc = match p.text("z_unit").unwrap_or("g/s") {
            "g/s" => false,
            "g/kWh" | "g/kwh" => true,
            _ => return Err(bad("z_unit", f64::NAN, "g/s or g/kWh")),
        };
        let map_path = p.text("fuel_map").unwrap_or_default();
        let data = CsvData::read(Path::new(map_path)).map_err(err)?;
        let zcol = p
            .text("z")
            .unwrap_or(if bsfc { "bsfc_g_per_kwh" } else { "fuel_g_per_s" });
        let mut fuel = data
            .table2(
                p.text("x").unwrap_or("speed_rad_s"),
                p.text("y").unwrap_or("torque_nm"),
                zcol,
            )
            .map_err(err)?;
        // ADVISOR's maps extrapolate linearly beyond the grid.
        fuel.extrapolation = Extrapolation::Linear;
        // A BSFC is per unit of power: only the axes scale.
        let fuel = fuel.scaled(sw, st, if bsfc { 1.0 } else { sw * st });
        let wot_path = p.text("wot").unwrap_or_default();
        let wdata = CsvData::read(Path::new(wot_path)).map_err(err)?;
        let wx = p.text("wot_x").unwrap_or("speed_rad_s");
        let wot = wdata
            .table1(Some(wx), Some(p.text("wot_y").unwrap_or("torque_max_nm")))
            .map_err(err)?
            .scaled(sw, st);
        let ct = match p.text("ct_y") {
            Some(col) => Some(wdata.table1(Some(wx), Some(col)).map_err(err)?),
            None => wdata.table1(Some(wx), Some("closed_throttle_torque_nm")).ok(),
        }
        .map(|t| t.scaled(sw, st));
        // A data check, not a table constraint: motoring torques are ≤ 0.
        if ct.as_ref().is_some_and(|t| t.y().iter().any(|&v| v > 0.0)) {
            return Err(bad("ct_y", f64::NAN, "a closed-throttle torque column of values ≤ 0"));
        }
        let mut e = Self::new(name, fuel, wot, ct);
        e.bsfc = bsfc;
        e.watch = Watches::new(&e.fuel, bsfc, &e.wot, e.ct.as_ref());
        e.p_max = p.get("p_max");
        if let Some(w) = p.opt("w_max") {
            e.w_max = w;
        }
        e.w_idle = p.get("w_idle");
        e.g_idle = p.get("g_idle");
        e.t = p.get("t");
        e.j = p.get("j");
        e.density = p.get("density");
        e.lhv = p.get("lhv");
        e.tic = p.opt("tic");
        Ok(e)
    }
}

impl Engine {
    /// An engine from its tables (already scaled): fuel rate in g/s over
    /// (speed, torque), WOT and closed-throttle curves over speed.
    pub fn new(name: &str, fuel: Table2, wot: Table1, ct: Option<Table1>) -> Self {
        let w_max = *wot.x().last().expect("a table has points");
        Engine {
            watch: Watches::new(&fuel, false, &wot, ct.as_ref()),
            name: name.into(),
            fuel,
            bsfc: false,
            wot,
            ct,
            p_max: f64::INFINITY,
            w_max,
            w_idle: 0.0,
            g_idle: 0.0,
            t: 1.5,
            j: 0.0,
            density: 850.0,
            lhv: 43000.0,
            tic: None,
            fuel_g: 0.0,
        }
    }

    /// The power limit (W), checked against the parameter table.
    pub fn with_power_limit(mut self, p_max: f64) -> Result<Self, BuildError> {
        self.p_max = check_param(Self::DESCRIPTOR.params, &self.name, "p_max", p_max)?;
        Ok(self)
    }

    /// The torque time constant (s), checked against the parameter table.
    pub fn with_time_constant(mut self, t: f64) -> Result<Self, BuildError> {
        self.t = check_param(Self::DESCRIPTOR.params, &self.name, "t", t)?;
        Ok(self)
    }

    /// `(τ_wot(ω), dτ_wot/dω)` with the power limit and the governor.
    fn wot(&self, w: f64) -> (f64, f64) {
        let (mut t, mut dt) = self.wot.eval(w);
        let wa = w.abs().max(1e-9);
        if t * wa > self.p_max {
            t = self.p_max / wa;
            dt = -self.p_max / (wa * wa) * w.signum();
        }
        // Governor: linear to zero over [w_max, 1.05·w_max].
        let band = 0.05 * self.w_max;
        if w > self.w_max {
            let f = ((self.w_max + band - w) / band).clamp(0.0, 1.0);
            let df = if f > 0.0 && f < 1.0 { -1.0 / band } else { 0.0 };
            dt = dt * f + t * df;
            t *= f;
        }
        (t.max(0.0), if t > 0.0 { dt } else { 0.0 })
    }

    fn ct(&self, w: f64) -> (f64, f64) {
        self.ct.as_ref().map_or((0.0, 0.0), |t| t.eval(w))
    }

    /// `(demand, ∂/∂cmd, ∂/∂ω)`.
    fn demand(&self, w: f64, cmd: f64) -> (f64, f64, f64) {
        let (idle, didle) = if w < self.w_idle {
            (self.g_idle * (self.w_idle - w), -self.g_idle)
        } else {
            (0.0, 0.0)
        };
        let (hi, dhi) = self.wot(w);
        let (lo, dlo) = self.ct(w);
        let (d, [dv, dl, dh]) = clamp_d(cmd + idle, lo.min(hi), hi);
        (d, dv, dv * didle + dl * dlo + dh * dhi)
    }

    /// Fuel rate (g/s) at speed `w` and torque `tau`.
    pub fn fuel_rate(&self, w: f64, tau: f64) -> f64 {
        let t = tau.max(0.0);
        let z = self.fuel.eval(w, t).0;
        let rate = if self.bsfc { z * t * w / 3.6e6 } else { z };
        rate.max(0.0)
    }

    /// `(ω, τ)`.
    fn vals(w: &EngineWiring, v: &View<'_>) -> (f64, f64) {
        (v.x(w.shaft), v.x(w.tau))
    }

    /// Fuel burnt (g) up to the view's time: the committed sum plus the
    /// present step's trapezoid (zero once the step is accepted).
    fn fuel_grams(&self, wr: &EngineWiring, v: &View<'_>) -> f64 {
        let h = v.time() - v.time_prev();
        if v.mode() != Mode::Tran || h <= 0.0 {
            return self.fuel_g;
        }
        let (w0, t0) = (v.x_prev(wr.shaft), v.x_prev(wr.tau));
        let (w1, t1) = Self::vals(wr, v);
        self.fuel_g + 0.5 * h * (self.fuel_rate(w0, t0) + self.fuel_rate(w1, t1))
    }

    /// Accept hook: commit the step's fuel.
    fn accept_step(&mut self, wr: &EngineWiring, a: &mut Accept<'_>) {
        self.fuel_g = self.fuel_grams(wr, a.view());
    }

    /// Observe hook: the tables' inputs at an accepted point — the curves
    /// at ω, the fuel map at (ω, max(τ, 0)), as the model looks them up.
    fn observe(&mut self, wr: &EngineWiring, v: &View<'_>) {
        let ((w, tau), t) = (Self::vals(wr, v), v.time());
        let [fw, ft] = &mut self.watch.fuel;
        fw.see(w, t);
        ft.see(tau.max(0.0), t);
        self.watch.wot.see(w, t);
        if let Some(ct) = &mut self.watch.ct {
            ct.see(w, t);
        }
    }

    /// Warnings hook: each table input that left its axis, once.
    fn warnings(&self, report: &mut dyn FnMut(String)) {
        let w = &self.watch;
        for a in w.fuel.iter().chain([&w.wot]).chain(&w.ct) {
            if let Some(m) = a.warning() {
                report(m);
            }
        }
    }
}

impl Component for Engine {
    type Wiring = EngineWiring;
    const HOOKS: Hooks<Self> = Hooks {
        accept: Some(Self::accept_step),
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
        // A torque source on the shaft (with its inertia, a storage path);
        // the command is only read.
        let kind = if self.j > 0.0 {
            BranchKind::Capacitive
        } else {
            BranchKind::ThroughSource
        };
        let mut b = vec![Branch::new(0, Branch::REFERENCE, kind)];
        // The idle governor, g_idle·(ω_idle − ω) below idle, holds the shaft
        // at the operating point: a DC path.
        if self.g_idle > 0.0 {
            b.push(Branch::new(0, Branch::REFERENCE, BranchKind::Conductive));
        }
        b
    }
    fn is_linear(&self) -> bool {
        false
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<EngineWiring, BuildError> {
        let (w, c, t) = (s.terminal(0), s.terminal(1), s.internal(0));
        let (tau_tau, tau_w, tau_cmd) = (s.slot(t, t), s.slot(t, w), s.slot(t, c));
        let (w_tau, w_w) = (s.slot(w, t), s.slot(w, w));
        let lag = s.linear_state("engine torque", 1e-9, &[(t, self.t)]);
        let momentum = s.linear_state("engine momentum", 1e-9, &[(w, self.j)]);
        Ok(EngineWiring {
            shaft: w,
            cmd: c,
            tau: t,
            tau_tau,
            tau_w,
            tau_cmd,
            w_tau,
            w_w,
            lag,
            momentum,
        })
    }
    fn load(&mut self, wr: &EngineWiring, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let (w, c, t) = (wr.shaft, wr.cmd, wr.tau);
        let (wv, cv, tv0) = (l.x(w), l.x(c), l.x(t));
        let tv = if l.mode() == Mode::InitUic {
            self.tic.unwrap_or(tv0)
        } else {
            tv0
        };
        let (dq, a0) = l.integrate(wr.lag, self.t * tv);
        let (dm, _) = l.integrate(wr.momentum, self.j * wv);
        let (d, dd_c, dd_w) = self.demand(wv, cv);
        // Torque row: T·dτ/dt + τ − demand(ω, cmd) = 0 (at the operating
        // point dτ/dt = 0: τ = demand).
        let f = dq + tv0 - d;
        let (gt, gw, gc) = (a0 * self.t + 1.0, -dd_w, -dd_c);
        l.add_g(wr.tau_tau, gt);
        l.add_g(wr.tau_w, gw);
        l.add_g(wr.tau_cmd, gc);
        l.add_b(t, gt * tv0 + gw * wv + gc * cv - f);
        // Shaft row: the torque into the terminal is J·dω/dt − τ.
        l.add_g(wr.w_tau, -1.0);
        l.add_g(wr.w_w, a0 * self.j);
        l.add_b(w, a0 * self.j * wv - dm);
        Ok(())
    }
    fn quantity(&self, wr: &EngineWiring, k: usize, v: &View<'_>) -> f64 {
        let (w, tau) = Self::vals(wr, v);
        let rate = self.fuel_rate(w, tau);
        match k {
            0 => tau,
            1 => w,
            2 => tau * w,
            3 => rate,
            4 => self.fuel_grams(wr, v) / self.density,
            5 => rate * self.lhv,
            6 => {
                if rate > 0.0 {
                    tau * w / (rate * self.lhv)
                } else {
                    0.0
                }
            }
            7 => self.wot(w).0,
            _ => self.demand(w, v.x(wr.cmd)).0,
        }
    }
    fn stored_energy(&self, wr: &EngineWiring, v: &View<'_>) -> f64 {
        let w = v.x(wr.shaft);
        0.5 * self.j * w * w
    }
    fn supplied_power(&self, wr: &EngineWiring, v: &View<'_>) -> f64 {
        let (w, tau) = Self::vals(wr, v);
        self.fuel_rate(w, tau) * self.lhv
    }
    fn dissipated_power(&self, wr: &EngineWiring, v: &View<'_>) -> f64 {
        let (w, tau) = Self::vals(wr, v);
        self.fuel_rate(w, tau) * self.lhv - tau * w
    }
}
