//! Signals and control blocks, solved in the same system as the physics.
//!
//! A signal node carries a value (its across variable, dimensionless or in
//! the unit the user gives it). A block's output terminal *drives* its
//! node: the block writes its output equation into the node's row, and the
//! inputs of other blocks only read the node. So every signal node has
//! exactly one driver: none is a floating node, two are a loop of ideal
//! sources (the structural checks report both). Sensors turn an across or
//! through variable of any domain into a signal; actuators turn a signal
//! into an across or through variable.

use rcfsim_core::component::{
    switch_state, Accept, Branch, BranchKind, InternalDecl, Load, Mode, QuantityDecl, Setup, TerminalDecl, View,
};
use rcfsim_core::domain::{Domain, Nature};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::integrate::StateId;
use rcfsim_core::matrix::{Slot, Unknown};
use rcfsim_core::param::{ComponentInfo, Constraint, Default, ParamSpec, ParamValues};
use rcfsim_core::Component;

const fn sig(name: &'static str) -> TerminalDecl {
    TerminalDecl::new(name, Domain::Signal)
}

const Y: [QuantityDecl; 1] = [QuantityDecl {
    name: "y",
    unit: "1",
    doc: "the output",
}];

/// The output's driver branch, for the structural checks.
fn drives(out: usize) -> Vec<Branch> {
    vec![Branch::new(out, Branch::REFERENCE, BranchKind::AcrossSource)]
}

/// The row of a driven output `y = Σ kᵢ·uᵢ + c`: `G[y,y] = 1`, `G[y,uᵢ] = −kᵢ`.
#[derive(Debug, Clone, Default)]
struct Row {
    y: Option<Unknown>,
    diag: Option<Slot>,
    inputs: Vec<Slot>,
    input_unknowns: Vec<Unknown>,
}

impl Row {
    fn reserve(s: &mut Setup<'_>, y: Unknown, inputs: &[Unknown]) -> Self {
        Row {
            y: Some(y),
            diag: Some(s.slot(y, y)),
            inputs: inputs.iter().map(|&u| s.slot(y, u)).collect(),
            input_unknowns: inputs.to_vec(),
        }
    }
    fn y(&self) -> Unknown {
        self.y.expect("set up")
    }
}

macro_rules! named {
    () => {
        fn name(&self) -> &str {
            &self.name
        }
        fn type_name(&self) -> &'static str {
            Self::INFO.type_name
        }
    };
}

// ---------------------------------------------------------------------------

const T_OUT: [TerminalDecl; 1] = [sig("y")];
static CONST_P: [ParamSpec; 1] = [ParamSpec::new("value", "1", Default::Required, "the constant")];

/// `y = value`.
#[derive(Debug, Clone)]
pub struct Constant {
    name: String,
    value: f64,
    row: Row,
}

impl Constant {
    /// Type description.
    pub const INFO: ComponentInfo = ComponentInfo {
        type_name: "constant",
        letter: None,
        doc: "signal source: y = value",
        terminals: &T_OUT,
        params: &CONST_P,
        quantities: &Y,
    };
    /// A constant.
    pub fn new(name: &str, value: f64) -> Self {
        Constant {
            name: name.into(),
            value,
            row: Row::default(),
        }
    }
    /// From resolved parameters.
    pub fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Ok(Self::new(name, p.get("value")))
    }
}

impl Component for Constant {
    named!();
    fn terminals(&self) -> &[TerminalDecl] {
        &T_OUT
    }
    fn topology(&self) -> Vec<Branch> {
        drives(0)
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        self.row = Row::reserve(s, s.terminal(0), &[]);
        Ok(())
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        l.add_g(self.row.diag.expect("set up"), 1.0);
        l.add_b(self.row.y(), self.value * l.source_factor());
        Ok(())
    }
    fn quantities(&self) -> &[QuantityDecl] {
        &Y
    }
    fn quantity(&self, _k: usize, v: &View<'_>) -> f64 {
        v.x(self.row.y())
    }
}

// ---------------------------------------------------------------------------

static STEP_P: [ParamSpec; 3] = [
    ParamSpec::new("t0", "s", Default::Value(0.0), "step time").constraint(Constraint::NonNegative),
    ParamSpec::new("before", "1", Default::Value(0.0), "value before t0"),
    ParamSpec::new("after", "1", Default::Value(1.0), "value from t0 on"),
];

static RAMP_P: [ParamSpec; 4] = [
    ParamSpec::new("t0", "s", Default::Value(0.0), "start of the ramp").constraint(Constraint::NonNegative),
    ParamSpec::new("duration", "s", Default::Required, "duration of the ramp").constraint(Constraint::Positive),
    ParamSpec::new("offset", "1", Default::Value(0.0), "value before t0"),
    ParamSpec::new("height", "1", Default::Value(1.0), "rise over the ramp"),
];

/// `step`: `y = before` until `t0`, `after` from then on (the step ending
/// on `t0` still sees `before`). `ramp`: from `offset` at `t0` linearly to
/// `offset + height` at `t0 + duration`, then constant (both corners are
/// breakpoints).
#[derive(Debug, Clone)]
pub struct Step {
    name: String,
    info: &'static ComponentInfo,
    t0: f64,
    /// 0 for a step.
    duration: f64,
    before: f64,
    after: f64,
    row: Row,
}

impl Step {
    /// Type description.
    pub const INFO: ComponentInfo = ComponentInfo {
        type_name: "step",
        letter: None,
        doc: "signal source: a step from BEFORE to AFTER at T0 (a breakpoint)",
        terminals: &T_OUT,
        params: &STEP_P,
        quantities: &Y,
    };
    /// `ramp`.
    pub const RAMP: ComponentInfo = ComponentInfo {
        type_name: "ramp",
        letter: None,
        doc: "signal source: from OFFSET at T0 linearly to OFFSET + HEIGHT at T0 + DURATION (breakpoints)",
        terminals: &T_OUT,
        params: &RAMP_P,
        quantities: &Y,
    };
    /// A step.
    pub fn new(name: &str, t0: f64, before: f64, after: f64) -> Self {
        Step {
            name: name.into(),
            info: &Self::INFO,
            t0,
            duration: 0.0,
            before,
            after,
            row: Row::default(),
        }
    }
    /// A ramp from `offset` at `t0` to `offset + height` at `t0 + duration`.
    pub fn ramp(name: &str, t0: f64, duration: f64, offset: f64, height: f64) -> Self {
        Step {
            info: &Self::RAMP,
            duration,
            ..Self::new(name, t0, offset, offset + height)
        }
    }
    /// `step` from resolved parameters.
    pub fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Ok(Self::new(name, p.get("t0"), p.get("before"), p.get("after")))
    }
    /// `ramp` from resolved parameters.
    pub fn ramp_from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Ok(Self::ramp(
            name,
            p.get("t0"),
            p.get("duration"),
            p.get("offset"),
            p.get("height"),
        ))
    }
    fn value(&self, t: f64, mode: Mode) -> f64 {
        if self.duration > 0.0 {
            let f = ((t - self.t0) / self.duration).clamp(0.0, 1.0);
            return self.before + (self.after - self.before) * f;
        }
        if t > self.t0 || (self.t0 == 0.0 && mode == Mode::Tran) {
            self.after
        } else {
            self.before
        }
    }
}

impl Component for Step {
    fn name(&self) -> &str {
        &self.name
    }
    fn type_name(&self) -> &'static str {
        self.info.type_name
    }
    fn terminals(&self) -> &[TerminalDecl] {
        &T_OUT
    }
    fn topology(&self) -> Vec<Branch> {
        drives(0)
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        self.row = Row::reserve(s, s.terminal(0), &[]);
        Ok(())
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let v = self.value(l.time(), l.mode());
        l.add_g(self.row.diag.expect("set up"), 1.0);
        l.add_b(self.row.y(), v * l.source_factor());
        Ok(())
    }
    fn has_breakpoints(&self) -> bool {
        true
    }
    fn next_breakpoint(&self, t: f64) -> Option<f64> {
        [self.t0, self.t0 + self.duration].into_iter().find(|&b| b > t)
    }
    fn quantities(&self) -> &[QuantityDecl] {
        &Y
    }
    fn quantity(&self, _k: usize, v: &View<'_>) -> f64 {
        v.x(self.row.y())
    }
}

// ---------------------------------------------------------------------------

const T_SISO: [TerminalDecl; 2] = [sig("u"), sig("y")];
const T_MISO: [TerminalDecl; 3] = [sig("u1"), sig("u2"), sig("y")];
static GAIN_P: [ParamSpec; 1] = [ParamSpec::new("k", "1", Default::Required, "gain")];
static SUM_P: [ParamSpec; 2] = [
    ParamSpec::new("k1", "1", Default::Value(1.0), "weight of u1"),
    ParamSpec::new("k2", "1", Default::Value(1.0), "weight of u2 (−1 for a difference)"),
];

/// `y = k·u` (one input) or `y = k1·u1 + k2·u2` (two).
#[derive(Debug, Clone)]
pub struct Linear {
    name: String,
    info: &'static ComponentInfo,
    k: Vec<f64>,
    row: Row,
}

impl Linear {
    /// `gain`: `y = k·u`.
    pub const GAIN: ComponentInfo = ComponentInfo {
        type_name: "gain",
        letter: None,
        doc: "y = k·u",
        terminals: &T_SISO,
        params: &GAIN_P,
        quantities: &Y,
    };
    /// `sum`: `y = k1·u1 + k2·u2`.
    pub const SUM: ComponentInfo = ComponentInfo {
        type_name: "sum",
        letter: None,
        doc: "y = k1·u1 + k2·u2",
        terminals: &T_MISO,
        params: &SUM_P,
        quantities: &Y,
    };
    /// A gain.
    pub fn gain(name: &str, k: f64) -> Self {
        Linear {
            name: name.into(),
            info: &Self::GAIN,
            k: vec![k],
            row: Row::default(),
        }
    }
    /// A weighted sum of two inputs.
    pub fn sum(name: &str, k1: f64, k2: f64) -> Self {
        Linear {
            name: name.into(),
            info: &Self::SUM,
            k: vec![k1, k2],
            row: Row::default(),
        }
    }
    /// `gain` from resolved parameters.
    pub fn gain_from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Ok(Self::gain(name, p.get("k")))
    }
    /// `sum` from resolved parameters.
    pub fn sum_from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Ok(Self::sum(name, p.get("k1"), p.get("k2")))
    }
}

impl Component for Linear {
    fn name(&self) -> &str {
        &self.name
    }
    fn type_name(&self) -> &'static str {
        self.info.type_name
    }
    fn terminals(&self) -> &[TerminalDecl] {
        self.info.terminals
    }
    fn topology(&self) -> Vec<Branch> {
        drives(self.k.len())
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        let n = self.k.len();
        let inputs: Vec<Unknown> = (0..n).map(|i| s.terminal(i)).collect();
        self.row = Row::reserve(s, s.terminal(n), &inputs);
        Ok(())
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        l.add_g(self.row.diag.expect("set up"), 1.0);
        for (s, k) in self.row.inputs.iter().zip(&self.k) {
            l.add_g(*s, -k);
        }
        Ok(())
    }
    fn needs_rhs_load(&self) -> bool {
        false
    }
    fn quantities(&self) -> &[QuantityDecl] {
        &Y
    }
    fn quantity(&self, _k: usize, v: &View<'_>) -> f64 {
        v.x(self.row.y())
    }
}

// ---------------------------------------------------------------------------

static INT_P: [ParamSpec; 2] = [
    ParamSpec::new("k", "1/s", Default::Value(1.0), "gain"),
    ParamSpec::new(
        "y0",
        "1",
        Default::Value(0.0),
        "initial output (also the operating point's)",
    ),
];
static LAG_P: [ParamSpec; 2] = [
    ParamSpec::new("k", "1", Default::Value(1.0), "static gain"),
    ParamSpec::new("t", "s", Default::Required, "time constant").constraint(Constraint::Positive),
];

/// `dy/dt = k·u` (integrator, `y = y0` at the operating point) or
/// `T·dy/dt + y = k·u` (first-order lag).
#[derive(Debug, Clone)]
pub struct Dynamic {
    name: String,
    info: &'static ComponentInfo,
    k: f64,
    /// Time constant (lag) or 0 (integrator).
    t: f64,
    y0: f64,
    row: Row,
    q: Option<StateId>,
}

impl Dynamic {
    /// `integrator`.
    pub const INTEGRATOR: ComponentInfo = ComponentInfo {
        type_name: "integrator",
        letter: None,
        doc: "dy/dt = k·u; y = y0 at the operating point and at the start",
        terminals: &T_SISO,
        params: &INT_P,
        quantities: &Y,
    };
    /// `first_order`.
    pub const FIRST_ORDER: ComponentInfo = ComponentInfo {
        type_name: "first_order",
        letter: None,
        doc: "first-order lag: T·dy/dt + y = k·u",
        terminals: &T_SISO,
        params: &LAG_P,
        quantities: &Y,
    };
    /// An integrator.
    pub fn integrator(name: &str, k: f64, y0: f64) -> Self {
        Dynamic {
            name: name.into(),
            info: &Self::INTEGRATOR,
            k,
            t: 0.0,
            y0,
            row: Row::default(),
            q: None,
        }
    }
    /// A first-order lag.
    pub fn first_order(name: &str, k: f64, t: f64) -> Self {
        Dynamic {
            name: name.into(),
            info: &Self::FIRST_ORDER,
            k,
            t,
            y0: 0.0,
            row: Row::default(),
            q: None,
        }
    }
    /// `integrator` from resolved parameters.
    pub fn integrator_from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Ok(Self::integrator(name, p.get("k"), p.get("y0")))
    }
    /// `first_order` from resolved parameters.
    pub fn first_order_from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Ok(Self::first_order(name, p.get("k"), p.get("t")))
    }
    fn is_integrator(&self) -> bool {
        self.t == 0.0
    }
}

impl Component for Dynamic {
    fn name(&self) -> &str {
        &self.name
    }
    fn type_name(&self) -> &'static str {
        self.info.type_name
    }
    fn terminals(&self) -> &[TerminalDecl] {
        &T_SISO
    }
    fn topology(&self) -> Vec<Branch> {
        drives(1)
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        let (u, y) = (s.terminal(0), s.terminal(1));
        self.row = Row::reserve(s, y, &[u]);
        // q = y (integrator) or T·y (lag); its history enters y's row with −1.
        let c = if self.is_integrator() { 1.0 } else { self.t };
        self.q = Some(s.linear_storage("output", 1e-12, &[(y, c)], &[(y, -1.0)]));
        Ok(())
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let (d, su) = (self.row.diag.expect("set up"), self.row.inputs[0]);
        let y = self.row.y();
        let q = self.q.expect("set up");
        if self.is_integrator() {
            match l.mode() {
                Mode::Dc | Mode::InitUic => {
                    // y = y0: the integrator holds its initial output.
                    l.integrate(q, self.y0);
                    l.add_g(d, 1.0);
                    l.add_b(y, self.y0);
                }
                Mode::Tran => {
                    // a0·y + hist − k·u = 0.
                    let yv = l.x(y);
                    let (qd, a0) = l.integrate(q, yv);
                    l.add_g(d, a0);
                    l.add_g(su, -self.k);
                    l.add_b(y, a0 * yv - qd);
                }
            }
        } else {
            // T·dy/dt + y − k·u = 0, T·ẏ = a0·T·y + hist.
            let yv = l.x(y);
            let (qd, a0) = l.integrate(q, self.t * yv);
            l.add_g(d, a0 * self.t + 1.0);
            l.add_g(su, -self.k);
            l.add_b(y, a0 * self.t * yv - qd);
        }
        Ok(())
    }
    fn needs_rhs_load(&self) -> bool {
        false
    }
    fn quantities(&self) -> &[QuantityDecl] {
        &Y
    }
    fn quantity(&self, _k: usize, v: &View<'_>) -> f64 {
        v.x(self.row.y())
    }
}

// ---------------------------------------------------------------------------

static PI_P: [ParamSpec; 5] = [
    ParamSpec::new("kp", "1", Default::Required, "proportional gain"),
    ParamSpec::new("ki", "1/s", Default::Required, "integral gain"),
    ParamSpec::new("min", "1", Default::Value(f64::NEG_INFINITY), "lower output limit"),
    ParamSpec::new("max", "1", Default::Value(f64::INFINITY), "upper output limit"),
    ParamSpec::new(
        "kt",
        "1/s",
        Default::Value(0.0),
        "anti-windup: 0 clamps (the integral stops on a limit); kt > 0 resets it by back-calculation, dx/dt = ki·e + kt·(y − v)",
    )
    .constraint(Constraint::NonNegative),
];
static PID_P: [ParamSpec; 7] = [
    ParamSpec::new("kp", "1", Default::Required, "proportional gain"),
    ParamSpec::new("ki", "1/s", Default::Required, "integral gain"),
    ParamSpec::new("kd", "s", Default::Required, "derivative gain"),
    ParamSpec::new("tf", "s", Default::Required, "time constant of the derivative's first-order filter")
        .constraint(Constraint::Positive),
    ParamSpec::new("min", "1", Default::Value(f64::NEG_INFINITY), "lower output limit"),
    ParamSpec::new("max", "1", Default::Value(f64::INFINITY), "upper output limit"),
    ParamSpec::new(
        "kt",
        "1/s",
        Default::Value(0.0),
        "anti-windup: 0 clamps (the integral stops on a limit); kt > 0 resets it by back-calculation, dx/dt = ki·e + kt·(y − v)",
    )
    .constraint(Constraint::NonNegative),
];
const T_PI: [TerminalDecl; 2] = [sig("e"), sig("y")];
const PI_STATE: [InternalDecl; 1] = [InternalDecl {
    name: "x",
    nature: Nature::across(Domain::Signal),
}];
const PID_STATE: [InternalDecl; 2] = [
    InternalDecl {
        name: "x",
        nature: Nature::across(Domain::Signal),
    },
    InternalDecl {
        name: "w",
        nature: Nature::across(Domain::Signal),
    },
];
const PI_Q: [QuantityDecl; 2] = [
    QuantityDecl {
        name: "y",
        unit: "1",
        doc: "the output, v = kp·e + x (+ d) within [min, max]",
    },
    QuantityDecl {
        name: "x",
        unit: "1",
        doc: "the integral part",
    },
];
const PID_Q: [QuantityDecl; 3] = [
    PI_Q[0],
    PI_Q[1],
    QuantityDecl {
        name: "d",
        unit: "1",
        doc: "the filtered derivative part, kd/tf·(e − w) with tf·dw/dt = e − w",
    },
];

/// PI or PID controller with output limits and anti-windup.
///
/// ```text
/// v = kp·e + x + d,  d = kd·s/(1 + tf·s)·e  (PID only: d = kd/tf·(e − w), tf·dw/dt = e − w)
/// y = clamp(v, min, max)
/// dx/dt = ki·e                      inside the limits
/// dx/dt = 0                         on a limit, kt = 0 (clamping)
/// dx/dt = ki·e + kt·(y − v)         on a limit, kt > 0 (back-calculation reset)
/// ```
///
/// Entering and leaving a limit are located events; between them each
/// region is linear. At the operating point `x = 0` and `w = e`.
#[derive(Debug, Clone)]
pub struct Pi {
    name: String,
    info: &'static ComponentInfo,
    /// A PID (with the derivative filter's state), else a PI.
    pid: bool,
    kp: f64,
    ki: f64,
    kd: f64,
    tf: f64,
    kt: f64,
    min: f64,
    max: f64,
    /// −1 on the lower limit, +1 on the upper, 0 inside.
    region: i8,
    /// e, y, x, w (w = GROUND for a PI).
    u: [Unknown; 4],
    slots: Option<[Slot; 9]>,
    q: Option<[StateId; 2]>,
}

impl Pi {
    /// `pi`.
    pub const INFO: ComponentInfo = ComponentInfo {
        type_name: "pi",
        letter: None,
        doc: "PI controller y = kp·e + ki·∫e within [min, max]; anti-windup by clamping or back-calculation (kt)",
        terminals: &T_PI,
        params: &PI_P,
        quantities: &PI_Q,
    };
    /// `pid`.
    pub const PID: ComponentInfo = ComponentInfo {
        type_name: "pid",
        letter: None,
        doc: "PID controller y = kp·e + ki·∫e + kd·s/(1+tf·s)·e within [min, max]; anti-windup by clamping or back-calculation (kt)",
        terminals: &T_PI,
        params: &PID_P,
        quantities: &PID_Q,
    };
    /// A PI controller with clamping anti-windup.
    pub fn new(name: &str, kp: f64, ki: f64, min: f64, max: f64) -> Self {
        Pi {
            name: name.into(),
            info: &Self::INFO,
            pid: false,
            kp,
            ki,
            kd: 0.0,
            tf: 1.0,
            kt: 0.0,
            min,
            max,
            region: 0,
            u: [Unknown::GROUND; 4],
            slots: None,
            q: None,
        }
    }
    /// A PID controller with clamping anti-windup (`tf` > 0: the
    /// derivative's filter time constant).
    pub fn pid(name: &str, kp: f64, ki: f64, kd: f64, tf: f64, min: f64, max: f64) -> Self {
        Pi {
            info: &Self::PID,
            pid: true,
            kd,
            tf,
            ..Self::new(name, kp, ki, min, max)
        }
    }
    /// Back-calculation anti-windup with tracking gain `kt` (0: clamping).
    pub fn with_tracking(mut self, kt: f64) -> Self {
        self.kt = kt;
        self
    }
    /// `pi` from resolved parameters.
    pub fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        let (min, max) = Self::limits(name, p)?;
        Ok(Self::new(name, p.get("kp"), p.get("ki"), min, max).with_tracking(p.get("kt")))
    }
    /// `pid` from resolved parameters.
    pub fn pid_from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        let (min, max) = Self::limits(name, p)?;
        Ok(Self::pid(name, p.get("kp"), p.get("ki"), p.get("kd"), p.get("tf"), min, max).with_tracking(p.get("kt")))
    }
    fn limits(name: &str, p: &ParamValues) -> Result<(f64, f64), BuildError> {
        let (min, max) = (p.get("min"), p.get("max"));
        if min >= max {
            return Err(BuildError::BadParameter {
                component: name.into(),
                param: "max".into(),
                value: max,
                expected: format!("a value above min = {min}"),
            });
        }
        Ok((min, max))
    }
    fn is_pid(&self) -> bool {
        self.pid
    }
    /// The unclamped output `v = kp·e + x + kd/tf·(e − w)`.
    fn unclamped(&self, e: f64, x: f64, w: f64) -> f64 {
        let d = if self.is_pid() {
            self.kd / self.tf * (e - w)
        } else {
            0.0
        };
        self.kp * e + x + d
    }
    fn unclamped_at(&self, v: &View<'_>, prev: bool) -> f64 {
        let [e, _, x, w] = self.u;
        let get = |u: Unknown| if prev { v.x_prev(u) } else { v.x(u) };
        let wv = if self.is_pid() { get(w) } else { 0.0 };
        self.unclamped(get(e), get(x), wv)
    }
    /// The region the unclamped output `v` calls for; on a limit it stays
    /// there while `v` sits exactly on it (no chatter at the boundary).
    fn region_of(&self, v: f64) -> i8 {
        sticky_region(self.region, v, self.min, self.max)
    }
}

/// For a value going from `x0` to `x1` over the step, in limit region
/// `region`: the time at which it crosses into another region (the limit
/// between them located by [`View::crossing_time`]), if it does.
fn limit_event_time(v: &View<'_>, region: i8, x0: f64, x1: f64, lo: f64, hi: f64) -> Option<f64> {
    let next = sticky_region(region, x1, lo, hi);
    if next == region {
        return None;
    }
    let thr = if next == 1 || region == 1 { hi } else { lo };
    Some(v.crossing_time(x0, x1, thr))
}

/// The region of `v` against `[lo, hi]` (−1 below, 0 inside, +1 above),
/// staying on a limit while `v` equals it.
fn sticky_region(now: i8, v: f64, lo: f64, hi: f64) -> i8 {
    if v > hi || (now == 1 && v == hi) {
        1
    } else if v < lo || (now == -1 && v == lo) {
        -1
    } else {
        0
    }
}

impl Component for Pi {
    fn name(&self) -> &str {
        &self.name
    }
    fn type_name(&self) -> &'static str {
        self.info.type_name
    }
    fn terminals(&self) -> &[TerminalDecl] {
        &T_PI
    }
    fn internals(&self) -> &[InternalDecl] {
        if self.is_pid() {
            &PID_STATE
        } else {
            &PI_STATE
        }
    }
    fn topology(&self) -> Vec<Branch> {
        drives(1)
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        let (e, y, x) = (s.terminal(0), s.terminal(1), s.internal(0));
        let w = if self.is_pid() { s.internal(1) } else { Unknown::GROUND };
        self.u = [e, y, x, w];
        self.slots = Some([
            s.slot(y, y),
            s.slot(y, e),
            s.slot(y, x),
            s.slot(y, w),
            s.slot(x, x),
            s.slot(x, e),
            s.slot(x, w),
            s.slot(w, w),
            s.slot(w, e),
        ]);
        let qx = s.linear_state("integral", 1e-12, &[(x, 1.0)]);
        let qw = if self.is_pid() {
            s.linear_state("derivative filter", 1e-12, &[(w, self.tf)])
        } else {
            qx
        };
        self.q = Some([qx, qw]);
        Ok(())
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let s = self.slots.expect("set up");
        let [qx, qw] = self.q.expect("set up");
        let [_, y, x, w] = self.u;
        let pid = self.is_pid();
        let dg = if pid { self.kd / self.tf } else { 0.0 };
        let tran = l.mode() == Mode::Tran;
        // Output row: y = v inside the limits, the limit on one.
        l.add_g(s[0], 1.0);
        match self.region {
            0 => {
                l.add_g(s[1], -(self.kp + dg));
                l.add_g(s[2], -1.0);
                if pid {
                    l.add_g(s[3], dg);
                }
            }
            1 => l.add_b(y, self.max),
            _ => l.add_b(y, self.min),
        }
        // Integral row.
        let xv = l.x(x);
        let (qd, a0) = l.integrate(qx, xv);
        if !tran {
            // At the operating point x holds its value (0).
            l.add_g(s[4], 1.0);
        } else {
            // a0·x + hist = ki·e (+ kt·(lim − v) on a limit).
            l.add_g(s[4], a0);
            l.add_b(x, a0 * xv - qd);
            match (self.region, self.kt > 0.0) {
                (0, _) => l.add_g(s[5], -self.ki),
                (_, false) => {}
                (r, true) => {
                    let lim = if r > 0 { self.max } else { self.min };
                    l.add_g(s[5], -self.ki + self.kt * (self.kp + dg));
                    l.add_g(s[4], self.kt);
                    if pid {
                        l.add_g(s[6], -self.kt * dg);
                    }
                    l.add_b(x, self.kt * lim);
                }
            }
        }
        // Derivative filter: tf·dw/dt + w − e = 0 (w = e at the operating point).
        if pid {
            let wv = l.x(w);
            let (qd, a0) = l.integrate(qw, self.tf * wv);
            if tran {
                l.add_g(s[7], a0 * self.tf + 1.0);
                l.add_b(w, a0 * self.tf * wv - qd);
            } else {
                l.add_g(s[7], 1.0);
            }
            l.add_g(s[8], -1.0);
        }
        Ok(())
    }
    fn needs_rhs_load(&self) -> bool {
        // On a limit its output row carries the limit.
        true
    }
    fn has_events(&self) -> bool {
        self.min.is_finite() || self.max.is_finite()
    }
    fn event_time(&self, v: &View<'_>) -> Option<f64> {
        let (v0, v1) = (self.unclamped_at(v, true), self.unclamped_at(v, false));
        limit_event_time(v, self.region, v0, v1, self.min, self.max)
    }
    fn has_accept(&self) -> bool {
        self.has_events()
    }
    fn accept(&mut self, a: &mut Accept<'_>) {
        let next = self.region_of(self.unclamped_at(a.view(), false));
        a.switch(&mut self.region, next);
    }
    fn settle(&mut self, v: &View<'_>) -> bool {
        let next = self.region_of(self.unclamped_at(v, false));
        switch_state(&mut self.region, next)
    }
    fn quantities(&self) -> &[QuantityDecl] {
        self.info.quantities
    }
    fn quantity(&self, k: usize, v: &View<'_>) -> f64 {
        let [e, y, x, w] = self.u;
        match k {
            0 => v.x(y),
            1 => v.x(x),
            _ => self.kd / self.tf * (v.x(e) - v.x(w)),
        }
    }
}

// ---------------------------------------------------------------------------

static RATE_P: [ParamSpec; 3] = [
    ParamSpec::new("rising", "1/s", Default::Required, "largest rate of rise").constraint(Constraint::Positive),
    ParamSpec::new(
        "falling",
        "1/s",
        Default::Unset,
        "largest rate of fall, negative (default −rising)",
    ),
    ParamSpec::new(
        "td",
        "s",
        Default::Value(1e-3),
        "time constant of the tracking inside the rate limits",
    )
    .constraint(Constraint::Positive),
];

/// Slew-rate limiter, as Modelica's `SlewRateLimiter`:
///
/// ```text
/// dy/dt = clamp((u − y)/td, falling, rising)
/// ```
///
/// Inside the limits the output follows the input as a first-order lag of
/// time constant `td` (keep `td` above a few steps with the trapezoidal
/// rule, which rings on a stiff lag; BE and Gear-2 do not); on a limit it
/// ramps at the limit. Entering and leaving a limit are located events.
/// At the operating point `y = u`.
#[derive(Debug, Clone)]
pub struct RateLimiter {
    name: String,
    rising: f64,
    falling: f64,
    td: f64,
    region: i8,
    row: Row,
    q: Option<StateId>,
}

impl RateLimiter {
    /// Type description.
    pub const INFO: ComponentInfo = ComponentInfo {
        type_name: "rate_limiter",
        letter: None,
        doc: "slew-rate limiter dy/dt = clamp((u − y)/td, falling, rising)",
        terminals: &T_SISO,
        params: &RATE_P,
        quantities: &Y,
    };
    /// A rate limiter.
    pub fn new(name: &str, rising: f64, falling: f64, td: f64) -> Self {
        RateLimiter {
            name: name.into(),
            rising,
            falling,
            td,
            region: 0,
            row: Row::default(),
            q: None,
        }
    }
    /// From resolved parameters.
    pub fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        let rising = p.get("rising");
        let falling = p.opt("falling").unwrap_or(-rising);
        if falling >= 0.0 {
            return Err(BuildError::BadParameter {
                component: name.into(),
                param: "falling".into(),
                value: falling,
                expected: "a negative rate".into(),
            });
        }
        Ok(Self::new(name, rising, falling, p.get("td")))
    }
    fn rate(&self, v: &View<'_>, prev: bool) -> f64 {
        let (u, y) = (self.row.input_unknowns[0], self.row.y());
        if prev {
            (v.x_prev(u) - v.x_prev(y)) / self.td
        } else {
            (v.x(u) - v.x(y)) / self.td
        }
    }
    fn region_of(&self, r: f64) -> i8 {
        sticky_region(self.region, r, self.falling, self.rising)
    }
}

impl Component for RateLimiter {
    named!();
    fn terminals(&self) -> &[TerminalDecl] {
        &T_SISO
    }
    fn topology(&self) -> Vec<Branch> {
        drives(1)
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        let (u, y) = (s.terminal(0), s.terminal(1));
        self.row = Row::reserve(s, y, &[u]);
        self.q = Some(s.linear_state("output", 1e-12, &[(y, 1.0)]));
        Ok(())
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let (d, su) = (self.row.diag.expect("set up"), self.row.inputs[0]);
        let y = self.row.y();
        let yv = l.x(y);
        let (qd, a0) = l.integrate(self.q.expect("set up"), yv);
        if l.mode() != Mode::Tran {
            l.add_g(d, 1.0);
            l.add_g(su, -1.0);
            return Ok(());
        }
        match self.region {
            // td·dy/dt + y − u = 0.
            0 => {
                l.add_g(d, self.td * a0 + 1.0);
                l.add_g(su, -1.0);
                l.add_b(y, self.td * (a0 * yv - qd));
            }
            // dy/dt = limit.
            r => {
                let rate = if r > 0 { self.rising } else { self.falling };
                l.add_g(d, a0);
                l.add_b(y, a0 * yv - qd + rate);
            }
        }
        Ok(())
    }
    fn has_events(&self) -> bool {
        true
    }
    fn event_time(&self, v: &View<'_>) -> Option<f64> {
        let (r0, r1) = (self.rate(v, true), self.rate(v, false));
        limit_event_time(v, self.region, r0, r1, self.falling, self.rising)
    }
    fn has_accept(&self) -> bool {
        true
    }
    fn accept(&mut self, a: &mut Accept<'_>) {
        let next = self.region_of(self.rate(a.view(), false));
        a.switch(&mut self.region, next);
    }
    fn settle(&mut self, v: &View<'_>) -> bool {
        if v.mode() != Mode::Tran {
            // At the operating point y = u: inside the limits.
            return false;
        }
        let next = self.region_of(self.rate(v, false));
        switch_state(&mut self.region, next)
    }
    fn quantities(&self) -> &[QuantityDecl] {
        &Y
    }
    fn quantity(&self, _k: usize, v: &View<'_>) -> f64 {
        v.x(self.row.y())
    }
}

// ---------------------------------------------------------------------------
// Sensors and actuators, one type per domain from one implementation.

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

/// A sensor or an actuator of one domain.
#[derive(Debug, Clone)]
pub struct Transducer {
    name: String,
    info: &'static ComponentInfo,
    kind: Kind,
    k: f64,
    u: Vec<Unknown>,
    slots: Vec<Slot>,
}

static K_P: [ParamSpec; 1] = [ParamSpec::new(
    "k",
    "1",
    Default::Value(1.0),
    "gain from the signal to the physical value",
)];
static NO_P: [ParamSpec; 0] = [];

const Q_SENSOR: [QuantityDecl; 1] = [QuantityDecl {
    name: "y",
    unit: "1",
    doc: "the measured value",
}];
const Q_ACTUATOR: [QuantityDecl; 1] = [QuantityDecl {
    name: "value",
    unit: "1",
    doc: "the imposed value k·u",
}];

macro_rules! transducers {
    ($($konst:ident, $kind:ident, $tname:literal, $doc:literal, [$($term:literal: $dom:ident),*], $internal:expr;)*) => {
        impl Transducer {
            $(
                #[doc = $doc]
                pub const $konst: ComponentInfo = ComponentInfo {
                    type_name: $tname,
                    letter: None,
                    doc: $doc,
                    terminals: &[$(TerminalDecl::new($term, Domain::$dom)),*],
                    params: if Kind::$kind.is_sensor() { &NO_P } else { &K_P },
                    quantities: if Kind::$kind.is_sensor() { &Q_SENSOR } else { &Q_ACTUATOR },
                };
            )*
            /// Every sensor and actuator type, with its kind and internals.
            fn table() -> &'static [(&'static ComponentInfo, Kind, &'static [InternalDecl])] {
                &[$((&Transducer::$konst, Kind::$kind, $internal)),*]
            }
        }
    };
}

const I_E: [InternalDecl; 1] = [InternalDecl {
    name: "i",
    nature: Nature::through(Domain::Electrical),
}];
const I_R: [InternalDecl; 1] = [InternalDecl {
    name: "tau",
    nature: Nature::through(Domain::Rotational),
}];
const I_T: [InternalDecl; 1] = [InternalDecl {
    name: "f",
    nature: Nature::through(Domain::Translational),
}];
const I_H: [InternalDecl; 1] = [InternalDecl {
    name: "q",
    nature: Nature::through(Domain::Thermal),
}];

transducers! {
    VOLTAGE_SENSOR, AcrossSensor, "voltage_sensor", "signal y = v(a)", ["a": Electrical, "y": Signal], &[];
    SPEED_SENSOR, AcrossSensor, "speed_sensor", "signal y = ω(a)", ["a": Rotational, "y": Signal], &[];
    VELOCITY_SENSOR, AcrossSensor, "velocity_sensor", "signal y = v(a)", ["a": Translational, "y": Signal], &[];
    TEMPERATURE_SENSOR, AcrossSensor, "temperature_sensor", "signal y = T(a)", ["a": Thermal, "y": Signal], &[];
    CURRENT_SENSOR, ThroughSensor, "current_sensor", "in line from a to b: signal y = the current from a to b", ["a": Electrical, "b": Electrical, "y": Signal], &I_E;
    TORQUE_SENSOR, ThroughSensor, "torque_sensor", "in line from a to b: signal y = the torque from a to b", ["a": Rotational, "b": Rotational, "y": Signal], &I_R;
    FORCE_SENSOR, ThroughSensor, "force_sensor", "in line from a to b: signal y = the force from a to b", ["a": Translational, "b": Translational, "y": Signal], &I_T;
    HEAT_FLOW_SENSOR, ThroughSensor, "heat_flow_sensor", "in line from a to b: signal y = the heat flow from a to b", ["a": Thermal, "b": Thermal, "y": Signal], &I_H;
    CURRENT_ACTUATOR, ThroughActuator, "current_actuator", "current k·u from a through it to b", ["u": Signal, "a": Electrical, "b": Electrical], &[];
    TORQUE_ACTUATOR, ThroughActuator, "torque_actuator", "torque k·u leaving a's node, entering b's", ["u": Signal, "a": Rotational, "b": Rotational], &[];
    FORCE_ACTUATOR, ThroughActuator, "force_actuator", "force k·u leaving a's node, entering b's", ["u": Signal, "a": Translational, "b": Translational], &[];
    HEAT_FLOW_ACTUATOR, ThroughActuator, "heat_flow_actuator", "heat flow k·u leaving a's node, entering b's", ["u": Signal, "a": Thermal, "b": Thermal], &[];
    VOLTAGE_ACTUATOR, AcrossActuator, "voltage_actuator", "v(a) − v(b) = k·u", ["u": Signal, "a": Electrical, "b": Electrical], &I_E;
    SPEED_ACTUATOR, AcrossActuator, "speed_actuator", "ω(a) − ω(b) = k·u", ["u": Signal, "a": Rotational, "b": Rotational], &I_R;
    VELOCITY_ACTUATOR, AcrossActuator, "velocity_actuator", "v(a) − v(b) = k·u", ["u": Signal, "a": Translational, "b": Translational], &I_T;
    TEMPERATURE_ACTUATOR, AcrossActuator, "temperature_actuator", "T(a) − T(b) = k·u", ["u": Signal, "a": Thermal, "b": Thermal], &I_H;
    POWER_SENSOR, PowerSensor, "power_sensor", "in line from a to b: signal y = the current from a to b times v(pv) − v(nv)", ["a": Electrical, "b": Electrical, "pv": Electrical, "nv": Electrical, "y": Signal], &I_E;
    SHAFT_POWER_SENSOR, PowerSensor, "shaft_power_sensor", "in line from a to b: signal y = the torque from a to b times ω(a)", ["a": Rotational, "b": Rotational, "y": Signal], &I_R;
    TRANSLATIONAL_POWER_SENSOR, PowerSensor, "translational_power_sensor", "in line from a to b: signal y = the force from a to b times v(a)", ["a": Translational, "b": Translational, "y": Signal], &I_T;
}

impl Transducer {
    /// The transducer of type `info` (one of this type's constants).
    pub fn new(name: &str, info: &'static ComponentInfo, k: f64) -> Self {
        let kind = Self::table()
            .iter()
            .find(|(i, _, _)| i.type_name == info.type_name)
            .map(|e| e.1)
            .expect("a transducer type");
        Transducer {
            name: name.into(),
            info,
            kind,
            k,
            u: Vec::new(),
            slots: Vec::new(),
        }
    }
    /// Every sensor and actuator type.
    pub fn types() -> impl Iterator<Item = &'static ComponentInfo> {
        Self::table().iter().map(|e| e.0)
    }
    /// From resolved parameters, for type `info`.
    pub fn from_params(name: &str, info: &'static ComponentInfo, p: &ParamValues) -> Result<Self, BuildError> {
        let k = if info.params.is_empty() { 1.0 } else { p.get("k") };
        Ok(Self::new(name, info, k))
    }
    fn internal(&self) -> &'static [InternalDecl] {
        Self::table()
            .iter()
            .find(|e| e.1 == self.kind && e.0.type_name == self.info.type_name)
            .map_or(&[], |e| e.2)
    }
}

impl Component for Transducer {
    fn name(&self) -> &str {
        &self.name
    }
    fn type_name(&self) -> &'static str {
        self.info.type_name
    }
    fn terminals(&self) -> &[TerminalDecl] {
        self.info.terminals
    }
    fn internals(&self) -> &[InternalDecl] {
        self.internal()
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
                    self.info.terminals.len() - 1,
                    Branch::REFERENCE,
                    BranchKind::AcrossSource,
                ),
            ],
            Kind::ThroughActuator => vec![Branch::new(1, 2, BranchKind::ThroughSource)],
            Kind::AcrossActuator => vec![Branch::new(1, 2, BranchKind::AcrossSource)],
        }
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        let t: Vec<Unknown> = (0..self.info.terminals.len()).map(|k| s.terminal(k)).collect();
        match self.kind {
            Kind::AcrossSensor => {
                let (a, y) = (t[0], t[1]);
                self.slots = vec![s.slot(y, y), s.slot(y, a)];
            }
            Kind::ThroughSensor => {
                let (a, b, y, j) = (t[0], t[1], t[2], s.internal(0));
                self.slots = vec![
                    s.slot(a, j),
                    s.slot(b, j),
                    s.slot(j, a),
                    s.slot(j, b),
                    s.slot(y, y),
                    s.slot(y, j),
                ];
                self.u = vec![a, b, y, j];
                return Ok(());
            }
            Kind::PowerSensor => {
                let (a, b, j) = (t[0], t[1], s.internal(0));
                let (pv, nv, y) = if t.len() == 5 {
                    (t[2], t[3], t[4])
                } else {
                    (a, Unknown::GROUND, t[2])
                };
                self.slots = vec![
                    s.slot(a, j),
                    s.slot(b, j),
                    s.slot(j, a),
                    s.slot(j, b),
                    s.slot(y, y),
                    s.slot(y, j),
                    s.slot(y, pv),
                    s.slot(y, nv),
                ];
                self.u = vec![a, b, y, j, pv, nv];
                return Ok(());
            }
            Kind::ThroughActuator => {
                let (u, a, b) = (t[0], t[1], t[2]);
                self.slots = vec![s.slot(a, u), s.slot(b, u)];
            }
            Kind::AcrossActuator => {
                let (u, a, b, j) = (t[0], t[1], t[2], s.internal(0));
                self.slots = vec![s.slot(a, j), s.slot(b, j), s.slot(j, a), s.slot(j, b), s.slot(j, u)];
                self.u = vec![u, a, b, j];
                return Ok(());
            }
        }
        self.u = t;
        Ok(())
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let s = &self.slots;
        if self.kind == Kind::PowerSensor {
            // y − j·w = 0 with w = x(pv) − x(nv), linearised at (j₀, w₀):
            // y − w₀·j − j₀·w = −j₀·w₀.
            let (y, j, pv, nv) = (self.u[2], self.u[3], self.u[4], self.u[5]);
            let (jv, wv) = (l.x(j), l.x(pv) - l.x(nv));
            for (slot, v) in s.iter().zip([1.0, -1.0, 1.0, -1.0, 1.0, -wv, -jv, jv]) {
                l.add_g(*slot, v);
            }
            l.add_b(y, -jv * wv);
            return Ok(());
        }
        let g: &[f64] = match self.kind {
            Kind::AcrossSensor => &[1.0, -1.0],
            Kind::ThroughSensor => &[1.0, -1.0, 1.0, -1.0, 1.0, -1.0],
            Kind::ThroughActuator => &[self.k, -self.k],
            Kind::AcrossActuator => &[1.0, -1.0, 1.0, -1.0, -self.k],
            Kind::PowerSensor => unreachable!("loaded above"),
        };
        for (slot, v) in s.iter().zip(g) {
            l.add_g(*slot, *v);
        }
        Ok(())
    }
    fn needs_rhs_load(&self) -> bool {
        self.kind == Kind::PowerSensor
    }
    fn is_linear(&self) -> bool {
        self.kind != Kind::PowerSensor
    }
    fn quantities(&self) -> &[QuantityDecl] {
        self.info.quantities
    }
    fn quantity(&self, _k: usize, v: &View<'_>) -> f64 {
        match self.kind {
            Kind::AcrossSensor => v.x(self.u[1]),
            Kind::ThroughSensor | Kind::PowerSensor => v.x(self.u[2]),
            Kind::ThroughActuator | Kind::AcrossActuator => self.k * v.x(self.u[0]),
        }
    }
    fn supplied_power(&self, v: &View<'_>) -> f64 {
        match self.kind {
            // k·u leaves a's node and enters b's.
            Kind::ThroughActuator => self.k * v.x(self.u[0]) * v.across(self.u[2], self.u[1]),
            // Its through variable j flows into a: it delivers −(x_a − x_b)·j.
            Kind::AcrossActuator => -v.across(self.u[1], self.u[2]) * v.x(self.u[3]),
            Kind::AcrossSensor | Kind::ThroughSensor | Kind::PowerSensor => 0.0,
        }
    }
}

// ---------------------------------------------------------------------------
// Lookup tables from CSV data files.

use rcfsim_core::table::{CsvData, Extrapolation, Table1, Table2};

static LUT1_P: [ParamSpec; 4] = [
    ParamSpec::new(
        "file",
        "path",
        Default::Required,
        "CSV data file (header line, then rows)",
    )
    .constraint(Constraint::File),
    ParamSpec::new("x", "column", Default::Unset, "input column (default: the first)").constraint(Constraint::Text),
    ParamSpec::new("y", "column", Default::Unset, "output column (default: the second)").constraint(Constraint::Text),
    ParamSpec::new(
        "extrapolate",
        "0|1",
        Default::Value(0.0),
        "1: continue the end segments; 0: hold the end values",
    )
    .constraint(Constraint::Range(0.0, 1.0)),
];
static LUT2_P: [ParamSpec; 5] = [
    ParamSpec::new(
        "file",
        "path",
        Default::Required,
        "CSV data file covering a complete (x, y) grid",
    )
    .constraint(Constraint::File),
    ParamSpec::new("x", "column", Default::Required, "first input column").constraint(Constraint::Text),
    ParamSpec::new("y", "column", Default::Required, "second input column").constraint(Constraint::Text),
    ParamSpec::new("z", "column", Default::Required, "output column").constraint(Constraint::Text),
    ParamSpec::new(
        "extrapolate",
        "0|1",
        Default::Value(0.0),
        "1: continue the edge cells; 0: hold the edge values",
    )
    .constraint(Constraint::Range(0.0, 1.0)),
];

enum Map {
    One(Table1),
    Two(Table2),
}

impl std::fmt::Debug for Map {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Map::One(_) => "Table1",
            Map::Two(_) => "Table2",
        })
    }
}

/// `y = f(u)` or `y = f(u1, u2)` by linear (bilinear) interpolation in a
/// table from a CSV file; linearised for Newton with the table's slopes.
#[derive(Debug)]
pub struct Lookup {
    name: String,
    info: &'static ComponentInfo,
    map: Map,
    row: Row,
}

fn table_error(name: &str, e: rcfsim_core::table::TableError) -> BuildError {
    BuildError::Reference {
        component: name.into(),
        message: e.to_string(),
    }
}

impl Lookup {
    /// `lookup1d`.
    pub const ONE: ComponentInfo = ComponentInfo {
        type_name: "lookup1d",
        letter: None,
        doc: "1-D lookup table y = f(u) from a CSV file, linear interpolation",
        terminals: &T_SISO,
        params: &LUT1_P,
        quantities: &Y,
    };
    /// `lookup2d`.
    pub const TWO: ComponentInfo = ComponentInfo {
        type_name: "lookup2d",
        letter: None,
        doc: "2-D lookup table y = f(u1, u2) from a CSV file, bilinear interpolation",
        terminals: &T_MISO,
        params: &LUT2_P,
        quantities: &Y,
    };
    /// A 1-D table block.
    pub fn one(name: &str, t: Table1) -> Self {
        Lookup {
            name: name.into(),
            info: &Self::ONE,
            map: Map::One(t),
            row: Row::default(),
        }
    }
    /// A 2-D table block.
    pub fn two(name: &str, t: Table2) -> Self {
        Lookup {
            name: name.into(),
            info: &Self::TWO,
            map: Map::Two(t),
            row: Row::default(),
        }
    }
    /// `lookup1d` from resolved parameters (reads the file).
    pub fn one_from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        let path = p.text("file").unwrap_or_default();
        let data = CsvData::read(std::path::Path::new(path)).map_err(|e| table_error(name, e))?;
        let mut t = data
            .table1(p.text("x"), p.text("y"))
            .map_err(|e| table_error(name, e))?;
        if p.get("extrapolate") >= 0.5 {
            t.extrapolation = Extrapolation::Linear;
        }
        Ok(Self::one(name, t))
    }
    /// `lookup2d` from resolved parameters (reads the file).
    pub fn two_from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        let path = p.text("file").unwrap_or_default();
        let data = CsvData::read(std::path::Path::new(path)).map_err(|e| table_error(name, e))?;
        let col = |k: &str| p.text(k).unwrap_or_default();
        let mut t = data
            .table2(col("x"), col("y"), col("z"))
            .map_err(|e| table_error(name, e))?;
        if p.get("extrapolate") >= 0.5 {
            t.extrapolation = Extrapolation::Linear;
        }
        Ok(Self::two(name, t))
    }
}

impl Component for Lookup {
    fn name(&self) -> &str {
        &self.name
    }
    fn type_name(&self) -> &'static str {
        self.info.type_name
    }
    fn terminals(&self) -> &[TerminalDecl] {
        self.info.terminals
    }
    fn topology(&self) -> Vec<Branch> {
        drives(self.info.terminals.len() - 1)
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        let n = self.info.terminals.len() - 1;
        let inputs: Vec<Unknown> = (0..n).map(|i| s.terminal(i)).collect();
        self.row = Row::reserve(s, s.terminal(n), &inputs);
        Ok(())
    }
    fn is_linear(&self) -> bool {
        false
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        // y − f(u) = 0, linearised: y − f'(u₀)·u = f(u₀) − f'(u₀)·u₀.
        let y = self.row.y();
        l.add_g(self.row.diag.expect("set up"), 1.0);
        match &self.map {
            Map::One(t) => {
                let u0 = l.x(self.row.input_unknowns[0]);
                let (f, d) = t.eval(u0);
                l.add_g(self.row.inputs[0], -d);
                l.add_b(y, f - d * u0);
            }
            Map::Two(t) => {
                let (u1, u2) = (self.row.input_unknowns[0], self.row.input_unknowns[1]);
                let (a, b) = (l.x(u1), l.x(u2));
                let (f, dx, dy) = t.eval(a, b);
                l.add_g(self.row.inputs[0], -dx);
                l.add_g(self.row.inputs[1], -dy);
                l.add_b(y, f - dx * a - dy * b);
            }
        }
        Ok(())
    }
    fn quantities(&self) -> &[QuantityDecl] {
        &Y
    }
    fn quantity(&self, _k: usize, v: &View<'_>) -> f64 {
        v.x(self.row.y())
    }
}

// ---------------------------------------------------------------------------
// Nonlinear and discrete blocks.

static SAT_P: [ParamSpec; 2] = [
    ParamSpec::new("min", "1", Default::Required, "lower limit"),
    ParamSpec::new("max", "1", Default::Required, "upper limit"),
];
static RELAY_P: [ParamSpec; 4] = [
    ParamSpec::new("on", "1", Default::Required, "switch on when u rises above this"),
    ParamSpec::new(
        "off",
        "1",
        Default::Required,
        "switch off when u falls below this (≤ on)",
    ),
    ParamSpec::new("high", "1", Default::Value(1.0), "output when on"),
    ParamSpec::new("low", "1", Default::Value(0.0), "output when off"),
];
static NO_PARAMS: [ParamSpec; 0] = [];

/// Saturation `y = min(max(u, lo), hi)`, product `y = u1·u2`, or a
/// hysteresis relay (comparator with `on = off`): `y = high` from `u > on`
/// until `u < off`, then `low` (switching at located events).
#[derive(Debug, Clone)]
pub struct Nonlinear {
    name: String,
    info: &'static ComponentInfo,
    p: [f64; 4],
    state: bool,
    row: Row,
}

impl Nonlinear {
    /// `saturation`.
    pub const SATURATION: ComponentInfo = ComponentInfo {
        type_name: "saturation",
        letter: None,
        doc: "y = u limited to [min, max]",
        terminals: &T_SISO,
        params: &SAT_P,
        quantities: &Y,
    };
    /// `product`.
    pub const PRODUCT: ComponentInfo = ComponentInfo {
        type_name: "product",
        letter: None,
        doc: "y = u1·u2",
        terminals: &T_MISO,
        params: &NO_PARAMS,
        quantities: &Y,
    };
    /// `relay`.
    pub const RELAY: ComponentInfo = ComponentInfo {
        type_name: "relay",
        letter: None,
        doc: "hysteresis relay / comparator: HIGH from u > ON until u < OFF, then LOW (event-located)",
        terminals: &T_SISO,
        params: &RELAY_P,
        quantities: &Y,
    };
    /// From resolved parameters, for type `info`.
    pub fn from_params(name: &str, info: &'static ComponentInfo, p: &ParamValues) -> Result<Self, BuildError> {
        let v = match info.type_name {
            "saturation" => {
                let (lo, hi) = (p.get("min"), p.get("max"));
                if lo >= hi {
                    return Err(BuildError::BadParameter {
                        component: name.into(),
                        param: "max".into(),
                        value: hi,
                        expected: format!("a value above min = {lo}"),
                    });
                }
                [lo, hi, 0.0, 0.0]
            }
            "relay" => {
                let (on, off) = (p.get("on"), p.get("off"));
                if off > on {
                    return Err(BuildError::BadParameter {
                        component: name.into(),
                        param: "off".into(),
                        value: off,
                        expected: format!("a value ≤ on = {on}"),
                    });
                }
                [on, off, p.get("high"), p.get("low")]
            }
            _ => [0.0; 4],
        };
        Ok(Nonlinear {
            name: name.into(),
            info,
            p: v,
            state: false,
            row: Row::default(),
        })
    }
    fn relay_next(&self, u: f64) -> bool {
        if self.state {
            u >= self.p[1]
        } else {
            u > self.p[0]
        }
    }
}

impl Component for Nonlinear {
    fn name(&self) -> &str {
        &self.name
    }
    fn type_name(&self) -> &'static str {
        self.info.type_name
    }
    fn terminals(&self) -> &[TerminalDecl] {
        self.info.terminals
    }
    fn topology(&self) -> Vec<Branch> {
        drives(self.info.terminals.len() - 1)
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        let n = self.info.terminals.len() - 1;
        let inputs: Vec<Unknown> = (0..n).map(|i| s.terminal(i)).collect();
        self.row = Row::reserve(s, s.terminal(n), &inputs);
        Ok(())
    }
    fn is_linear(&self) -> bool {
        // The relay is linear within a step (its state changes at events).
        self.info.type_name == "relay"
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let y = self.row.y();
        l.add_g(self.row.diag.expect("set up"), 1.0);
        match self.info.type_name {
            "saturation" => {
                let u = l.x(self.row.input_unknowns[0]);
                if u < self.p[0] {
                    l.add_b(y, self.p[0]);
                } else if u > self.p[1] {
                    l.add_b(y, self.p[1]);
                } else {
                    l.add_g(self.row.inputs[0], -1.0);
                }
            }
            "product" => {
                // y − u1·u2 ≈ y − u2₀·u1 − u1₀·u2 + u1₀·u2₀ = 0.
                let (a, b) = (l.x(self.row.input_unknowns[0]), l.x(self.row.input_unknowns[1]));
                l.add_g(self.row.inputs[0], -b);
                l.add_g(self.row.inputs[1], -a);
                l.add_b(y, -a * b);
            }
            _ => l.add_b(y, if self.state { self.p[2] } else { self.p[3] }),
        }
        Ok(())
    }
    fn has_events(&self) -> bool {
        self.info.type_name == "relay"
    }
    fn event_time(&self, v: &View<'_>) -> Option<f64> {
        let u = self.row.input_unknowns[0];
        let (u0, u1) = (v.x_prev(u), v.x(u));
        if self.relay_next(u1) == self.state {
            return None;
        }
        let thr = if self.state { self.p[1] } else { self.p[0] };
        Some(v.crossing_time(u0, u1, thr))
    }
    fn has_accept(&self) -> bool {
        self.info.type_name == "relay"
    }
    fn accept(&mut self, a: &mut Accept<'_>) {
        let next = self.relay_next(a.view().x(self.row.input_unknowns[0]));
        a.switch(&mut self.state, next);
    }
    fn settle(&mut self, v: &View<'_>) -> bool {
        if self.info.type_name != "relay" {
            return false;
        }
        let next = self.relay_next(v.x(self.row.input_unknowns[0]));
        switch_state(&mut self.state, next)
    }
    fn quantities(&self) -> &[QuantityDecl] {
        &Y
    }
    fn quantity(&self, _k: usize, v: &View<'_>) -> f64 {
        v.x(self.row.y())
    }
}

// ---------------------------------------------------------------------------

static TT_P: [ParamSpec; 3] = [
    ParamSpec::new(
        "file",
        "path",
        Default::Required,
        "CSV data file: a time column and a value column",
    )
    .constraint(Constraint::File),
    ParamSpec::new("x", "column", Default::Unset, "time column (default: the first)").constraint(Constraint::Text),
    ParamSpec::new("y", "column", Default::Unset, "value column (default: the second)").constraint(Constraint::Text),
];

/// A signal source from a time table (a drive cycle): linear between the
/// rows, held beyond the ends; every row is a breakpoint.
#[derive(Debug)]
pub struct TimeTable {
    name: String,
    t: Table1,
    row: Row,
}

impl TimeTable {
    /// Type description.
    pub const INFO: ComponentInfo = ComponentInfo {
        type_name: "timetable",
        letter: None,
        doc: "signal source y(t) from a CSV time table (linear between rows, held beyond; rows are breakpoints)",
        terminals: &T_OUT,
        params: &TT_P,
        quantities: &Y,
    };
    /// A time-table source.
    pub fn new(name: &str, t: Table1) -> Self {
        TimeTable {
            name: name.into(),
            t,
            row: Row::default(),
        }
    }
    /// From resolved parameters (reads the file).
    pub fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        let path = p.text("file").unwrap_or_default();
        let data = CsvData::read(std::path::Path::new(path)).map_err(|e| table_error(name, e))?;
        let t = data
            .table1(p.text("x"), p.text("y"))
            .map_err(|e| table_error(name, e))?;
        Ok(Self::new(name, t))
    }
}

impl Component for TimeTable {
    named!();
    fn terminals(&self) -> &[TerminalDecl] {
        &T_OUT
    }
    fn topology(&self) -> Vec<Branch> {
        drives(0)
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        self.row = Row::reserve(s, s.terminal(0), &[]);
        Ok(())
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        l.add_g(self.row.diag.expect("set up"), 1.0);
        l.add_b(self.row.y(), self.t.eval(l.time()).0 * l.source_factor());
        Ok(())
    }
    fn has_breakpoints(&self) -> bool {
        true
    }
    fn next_breakpoint(&self, t: f64) -> Option<f64> {
        let xs = self.t.x();
        xs.get(xs.partition_point(|&x| x <= t)).copied()
    }
    fn quantities(&self) -> &[QuantityDecl] {
        &Y
    }
    fn quantity(&self, _k: usize, v: &View<'_>) -> f64 {
        v.x(self.row.y())
    }
}
