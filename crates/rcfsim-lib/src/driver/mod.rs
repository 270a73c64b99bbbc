//! The automatic driver (seed thesis section 7.6, figure 7-7): it follows
//! a drive cycle by computing the wheel torque the vehicle needs.
//!
//! [`Driver`]: signal block with inputs `vref` (the cycle's speed, m/s),
//! `v` (the vehicle's, m/s) and `grade` (rad, a conditional terminal
//! present with `grade_in=1`; else a flat road), and outputs `traction`
//! and `brake` (wheel torques, N·m, both ≥ 0).
//!
//! ```text
//! a_ref = (vref − w)/tf,  tf·dw/dt = vref − w        (filtered dvref/dt)
//! F_ff  = m·a_ref + ½·ρ·Cd·A·vref² + m·g·Cr·cos α·min(1, vref/v_stop) + m·g·sin α
//! T     = r·F_ff + kp·(vref − v) + x,   dx/dt = ki·(vref − v)
//! traction = clamp(T, 0, t_max),  brake = clamp(−T, 0, b_max)
//! ```
//!
//! The feed-forward is the road load of the reference motion, so the PI
//! only corrects the model error. The integrator is reset while the
//! vehicle stands (`vref ≤ v_stop`): `x = 0`, and the outputs are no
//! traction and the holding brake `b_stop` (anti-windup at zero speed, as
//! in the thesis). The split between traction and braking and the limits
//! are regions changed at located events, so each region is smooth for
//! Newton.
//!
//! The driver also watches how well the vehicle follows the cycle
//! ([`trace`]): the reference's and the vehicle's distances, the largest
//! speed shortfall and the time outside the SAE J1376/J2951 tolerance band
//! (±2 mph within ±1 s) are quantities a `.meas` can take, and a run that
//! misses the trace says so in a warning after the run.
//!
//! [`blend`] splits the brake torque between regeneration and the friction
//! brake, the regeneration fading out toward standstill.

pub mod blend;
pub mod trace;

use trace::{Point, TraceWatch};

use rcfsim_core::component::{
    switch_state, Accept, Branch, BranchKind, Descriptor, FromParams, Hooks, InternalDecl, Load, Mode, QuantityDecl,
    Setup, TerminalDecl, View,
};
use rcfsim_core::domain::{Domain, Nature};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::integrate::StateId;
use rcfsim_core::matrix::{Slot, Unknown};
use rcfsim_core::param::{Constraint, ParamDefault, ParamSpec, ParamValues};
use rcfsim_core::Component;

/// The four always there, then the conditional grade input.
const TERMS: [TerminalDecl; 5] = [
    TerminalDecl::new("vref", Domain::Signal),
    TerminalDecl::new("v", Domain::Signal),
    TerminalDecl::new("traction", Domain::Signal),
    TerminalDecl::new("brake", Domain::Signal),
    TerminalDecl::conditional("grade", Domain::Signal, "grade_in"),
];
/// The integral part of the torque and the filtered reference speed.
const STATES: [InternalDecl; 2] = [
    InternalDecl::new("x", Nature::across(Domain::Signal)),
    InternalDecl::new("w", Nature::across(Domain::Signal)),
];

static PARAMS: [ParamSpec; 21] = [
    ParamSpec::new("m", "kg", ParamDefault::Required, "vehicle mass").constraint(Constraint::Positive),
    ParamSpec::new("r", "m", ParamDefault::Required, "wheel radius").constraint(Constraint::Positive),
    ParamSpec::new("cd", "1", ParamDefault::Value(0.0), "drag coefficient").constraint(Constraint::NonNegative),
    ParamSpec::new("area", "m^2", ParamDefault::Value(0.0), "frontal area").constraint(Constraint::NonNegative),
    ParamSpec::new("rho", "kg/m^3", ParamDefault::Value(1.2), "air density").constraint(Constraint::NonNegative),
    ParamSpec::new("cr", "1", ParamDefault::Value(0.0), "rolling-resistance coefficient")
        .constraint(Constraint::NonNegative),
    ParamSpec::new("g", "m/s^2", ParamDefault::Value(9.81), "gravity").constraint(Constraint::Positive),
    ParamSpec::new(
        "kp",
        "N*m*s/m",
        ParamDefault::Required,
        "proportional gain on the speed error (wheel torque per m/s)",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "ki",
        "N*m/m",
        ParamDefault::Required,
        "integral gain (wheel torque per m of distance error)",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "tf",
        "s",
        ParamDefault::Value(0.5),
        "time constant of the filtered reference acceleration",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "t_max",
        "N*m",
        ParamDefault::Value(f64::INFINITY),
        "largest traction torque",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "p_max",
        "W",
        ParamDefault::Value(f64::INFINITY),
        "largest traction power at the wheels: the traction limit is min(t_max, p_max·r/v)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "b_max",
        "N*m",
        ParamDefault::Value(f64::INFINITY),
        "largest brake torque",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "v_stop",
        "m/s",
        ParamDefault::Value(0.05),
        "below this reference speed the vehicle stands: reset",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "b_stop",
        "N*m",
        ParamDefault::Value(0.0),
        "brake torque held while standing",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "feedforward",
        "0|1",
        ParamDefault::Value(1.0),
        "1: road-load feed-forward on (0: PI only)",
    )
    .constraint(Constraint::Range(0.0, 1.0)),
    ParamSpec::flag(
        "grade_in",
        "1: the grade input terminal `grade` (rad) is present (else the feed-forward assumes a flat road)",
    ),
    ParamSpec::new(
        "tol_v",
        "m/s",
        ParamDefault::Value(0.89408),
        "trace-miss band: speed tolerance (2 mph, SAE J1376/J2951)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "tol_t",
        "s",
        ParamDefault::Value(1.0),
        "trace-miss band: time tolerance (1 s; at most 10 s)",
    )
    .constraint(Constraint::Range(0.0, trace::MAX_TOL_T)),
    ParamSpec::new(
        "tol_dist",
        "1",
        ParamDefault::Value(1e-3),
        "a distance shortfall above this fraction of the reference's distance is a trace miss",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "trace",
        "0|1",
        ParamDefault::Value(1.0),
        "1: vref is a trace to follow, a miss is reported after the run (0: a command such as distance_cycle's, \
         whose steps no vehicle follows: the figures are kept, no warning)",
    )
    .constraint(Constraint::Range(0.0, 1.0)),
];

const Q: [QuantityDecl; 10] = [
    QuantityDecl::new("torque", "N*m", "the wheel torque asked for, T (traction positive)"),
    QuantityDecl::new("feedforward", "N*m", "its feed-forward part r·F_ff"),
    QuantityDecl::new("x", "N*m", "its integral part"),
    QuantityDecl::new("error", "m/s", "speed error vref − v"),
    QuantityDecl::new("stopped", "1", "1 while standing (integrator reset), else 0"),
    QuantityDecl::new("distance_ref", "m", "the reference's distance so far, ∫ vref dt"),
    QuantityDecl::new("distance", "m", "the vehicle's distance so far, ∫ v dt"),
    QuantityDecl::new("shortfall", "m", "distance_ref − distance"),
    QuantityDecl::new("max_miss", "m/s", "the largest speed shortfall vref − v so far (≥ 0)"),
    QuantityDecl::new(
        "miss_time",
        "s",
        "time outside the band ±tol_v within ±tol_t of the reference so far (0.1 s samples)",
    ),
];

/// Which branch of the output split is active.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Region {
    Stopped,
    /// Traction limited to t_max.
    TractionMax,
    /// 0 ≤ T ≤ t_max.
    Traction,
    /// −b_max ≤ T < 0.
    Brake,
    /// Brake limited to b_max.
    BrakeMax,
}

// The columns of a row of the driver's slots: the torque's five inputs in
// the order of `Torque::d`, then the two outputs.
const VREF: usize = 0;
const V: usize = 1;
const X: usize = 3;
const W: usize = 4;
const OUT: usize = 5;

/// The wiring of a [`Driver`].
#[derive(Debug, Clone, Copy)]
pub struct DriverWiring {
    vref: Unknown,
    v: Unknown,
    traction: Unknown,
    brake: Unknown,
    /// The grade input, when its terminal is present.
    grade: Option<Unknown>,
    /// The integral part of the torque (internal).
    x: Unknown,
    /// The filtered reference speed (internal).
    w: Unknown,
    /// Rows traction, brake, x, w against columns vref, v, grade, x, w,
    /// traction, brake (an absent grade's column is the reference node:
    /// those slots are the trash entry).
    slots: [[Slot; 7]; 4],
    /// `x` (its derivative is `ki·(vref − v)`).
    integral: StateId,
    /// `tf·w`.
    filter: StateId,
}

/// The automatic driver.
#[derive(Debug, Clone)]
pub struct Driver {
    name: String,
    m: f64,
    r: f64,
    /// ½·ρ·Cd·A.
    k_aero: f64,
    cr: f64,
    g: f64,
    kp: f64,
    ki: f64,
    tf: f64,
    t_max: f64,
    p_max: f64,
    b_max: f64,
    v_stop: f64,
    b_stop: f64,
    ff: bool,
    /// The `grade` terminal is present.
    grade_in: bool,
    region: Region,
    trace: TraceWatch,
    /// A missed trace is reported (`trace=1`).
    warn_miss: bool,
}

/// Partial derivatives of the requested torque over (vref, v, grade, x, w).
struct Torque {
    t: f64,
    d: [f64; 5],
    ff: f64,
}

impl FromParams for Driver {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "driver",
        letter: None,
        doc: "automatic driver: PI on the speed error plus the road-load feed-forward of the reference; traction and \
              brake wheel torques; integrator reset at standstill; grade input with grade_in=1",
        terminals: &TERMS,
        internals: &STATES,
        params: &PARAMS,
        quantities: &Q,
    };

    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Ok(Driver {
            name: name.into(),
            m: p.get("m"),
            r: p.get("r"),
            k_aero: 0.5 * p.get("rho") * p.get("cd") * p.get("area"),
            cr: p.get("cr"),
            g: p.get("g"),
            kp: p.get("kp"),
            ki: p.get("ki"),
            tf: p.get("tf"),
            t_max: p.get("t_max"),
            p_max: p.get("p_max"),
            b_max: p.get("b_max"),
            v_stop: p.get("v_stop"),
            b_stop: p.get("b_stop"),
            ff: p.get("feedforward") != 0.0,
            grade_in: p.flag("grade_in"),
            region: Region::Stopped,
            trace: TraceWatch::new(p.get("tol_v"), p.get("tol_t"), p.get("tol_dist")),
            warn_miss: p.get("trace") != 0.0,
        })
    }
}

impl Driver {
    /// With the `grade` input terminal (`grade_in=1`) or without.
    pub fn with_grade(mut self, on: bool) -> Self {
        self.grade_in = on;
        self
    }

    /// The requested torque at (vref, v, grade, x, w).
    fn torque(&self, vref: f64, v: f64, grade: f64, x: f64, w: f64) -> Torque {
        let mut d = [0.0; 5];
        let mut ff = 0.0;
        if self.ff {
            // m·(vref − w)/tf
            let k = self.r * self.m / self.tf;
            ff += k * (vref - w);
            d[0] += k;
            d[4] -= k;
            // aerodynamic drag of the reference speed
            ff += self.r * self.k_aero * vref * vref.abs();
            d[0] += self.r * self.k_aero * 2.0 * vref.abs();
            // rolling resistance, faded in from standstill
            let fade = (vref / self.v_stop).clamp(0.0, 1.0);
            let dfade = if vref > 0.0 && vref < self.v_stop {
                1.0 / self.v_stop
            } else {
                0.0
            };
            let roll = self.r * self.m * self.g * self.cr;
            let (sg, cg) = crate::generic::sin_cos(grade);
            ff += roll * cg * fade;
            d[0] += roll * cg * dfade;
            d[2] -= roll * sg * fade;
            // grade
            let climb = self.r * self.m * self.g;
            ff += climb * sg;
            d[2] += climb * cg;
        }
        let t = ff + self.kp * (vref - v) + x;
        d[0] += self.kp;
        d[1] -= self.kp;
        d[3] += 1.0;
        Torque { t, d, ff }
    }

    /// (vref, v, grade, x, w) at the present point or the last accepted one.
    fn inputs(&self, w: &DriverWiring, v: &View<'_>, prev: bool) -> [f64; 5] {
        let get = |u: Unknown| if prev { v.x_prev(u) } else { v.x(u) };
        let grade = w.grade.map_or(0.0, get);
        [get(w.vref), get(w.v), grade, get(w.x), get(w.w)]
    }

    fn requested(&self, w: &DriverWiring, v: &View<'_>, prev: bool) -> f64 {
        let [a, b, c, d, e] = self.inputs(w, v, prev);
        self.torque(a, b, c, d, e).t
    }

    /// The traction limit at vehicle speed `v`, `min(t_max, p_max·r/v)`,
    /// and its derivative in `v`.
    fn t_limit(&self, v: f64) -> (f64, f64) {
        let va = v.abs().max(self.v_stop);
        let tp = self.p_max * self.r / va;
        if tp < self.t_max {
            let d = if v.abs() > self.v_stop {
                -tp / va * v.signum()
            } else {
                0.0
            };
            (tp, d)
        } else {
            (self.t_max, 0.0)
        }
    }

    /// The region for reference speed `vref`, speed `v` and torque `t`,
    /// sticky on the boundaries.
    fn region_for(&self, vref: f64, v: f64, t: f64) -> Region {
        if vref <= self.v_stop {
            return Region::Stopped;
        }
        let now = self.region;
        let t_max = self.t_limit(v).0;
        if t > t_max || (now == Region::TractionMax && t == t_max) {
            Region::TractionMax
        } else if t < -self.b_max || (now == Region::BrakeMax && t == -self.b_max) {
            Region::BrakeMax
        } else if t > 0.0 || (t == 0.0 && now != Region::Brake) {
            Region::Traction
        } else {
            Region::Brake
        }
    }

    fn next_region(&self, w: &DriverWiring, v: &View<'_>) -> Region {
        self.region_for(v.x(w.vref), v.x(w.v), self.requested(w, v, false))
    }

    /// The requested torque less the threshold between two regions, at
    /// the previous or present point (its sign change locates the event).
    fn margin(&self, w: &DriverWiring, v: &View<'_>, prev: bool, a: Region, b: Region) -> f64 {
        let t = self.requested(w, v, prev);
        let vv = if prev { v.x_prev(w.v) } else { v.x(w.v) };
        match (a, b) {
            (Region::TractionMax, _) | (_, Region::TractionMax) => t - self.t_limit(vv).0,
            (Region::BrakeMax, _) | (_, Region::BrakeMax) => t + self.b_max,
            _ => t,
        }
    }

    /// Event hook: where in the step the region changes (the reference
    /// crossing `v_stop`, or the torque crossing a region's threshold).
    fn region_change(&self, w: &DriverWiring, v: &View<'_>) -> Option<f64> {
        let next = self.next_region(w, v);
        if next == self.region {
            return None;
        }
        let (vr0, vr1) = (v.x_prev(w.vref), v.x(w.vref));
        if (next == Region::Stopped) != (self.region == Region::Stopped) {
            return Some(v.crossing_time(vr0, vr1, self.v_stop));
        }
        let (m0, m1) = (
            self.margin(w, v, true, self.region, next),
            self.margin(w, v, false, self.region, next),
        );
        Some(v.crossing_time(m0, m1, 0.0))
    }

    /// Accept hook: take the region of the accepted point.
    fn accept_step(&mut self, w: &DriverWiring, a: &mut Accept<'_>) {
        let next = self.next_region(w, a.view());
        a.switch(&mut self.region, next);
    }

    /// The reference's and the vehicle's speed at the present point.
    fn point(w: &DriverWiring, v: &View<'_>) -> Point {
        Point {
            t: v.time(),
            vref: v.x(w.vref),
            v: v.x(w.v),
        }
    }

    /// Observe hook: the trace-miss watch sees the accepted point.
    fn observe(&mut self, w: &DriverWiring, v: &View<'_>) {
        self.trace.see(Self::point(w, v));
    }

    /// Warnings hook: a missed trace.
    fn warnings(&self, report: &mut dyn FnMut(String)) {
        if let Some(m) = self.trace.warning().filter(|_| self.warn_miss) {
            report(m);
        }
    }

    /// Settle hook: the region of the solution.
    fn settle_region(&mut self, w: &DriverWiring, v: &View<'_>) -> bool {
        let next = self.next_region(w, v);
        switch_state(&mut self.region, next)
    }
}

impl Component for Driver {
    type Wiring = DriverWiring;
    const HOOKS: Hooks<Self> = Hooks {
        accept: Some(Self::accept_step),
        settle: Some(Self::settle_region),
        event_time: Some(Self::region_change),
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
    fn terminals(&self) -> &[TerminalDecl] {
        &TERMS[..4 + usize::from(self.grade_in)]
    }
    fn topology(&self) -> Vec<Branch> {
        vec![
            Branch::new(2, Branch::REFERENCE, BranchKind::AcrossSource),
            Branch::new(3, Branch::REFERENCE, BranchKind::AcrossSource),
        ]
    }
    fn is_linear(&self) -> bool {
        false
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<DriverWiring, BuildError> {
        let (vref, v, traction, brake) = (s.terminal(0), s.terminal(1), s.terminal(2), s.terminal(3));
        let grade = s.port("grade");
        let (x, w) = (s.internal(0), s.internal(1));
        let cols = [vref, v, grade.unwrap_or(Unknown::GROUND), x, w, traction, brake];
        let slots = [traction, brake, x, w].map(|row| cols.map(|c| s.slot(row, c)));
        Ok(DriverWiring {
            vref,
            v,
            traction,
            brake,
            grade,
            x,
            w,
            slots,
            integral: s.linear_state("driver integral", 1e-9, &[(x, 1.0)]),
            filter: s.linear_state("reference filter", 1e-9, &[(w, self.tf)]),
        })
    }
    fn load(&mut self, w: &DriverWiring, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let g = &w.slots;
        let grade = w.grade.map_or(0.0, |u| l.x(u));
        let xin = [l.x(w.vref), l.x(w.v), grade, l.x(w.x), l.x(w.w)];
        let tq = self.torque(xin[0], xin[1], xin[2], xin[3], xin[4]);
        let tran = l.mode() == Mode::Tran;
        // Output rows: y − f(inputs) = 0, linearised: G = [−∂f; 1 on y],
        // b = G·x₀ − F(x₀) = −∂f·x₀ + f(x₀) … written per region.
        let lin = |f: f64, df: [f64; 5], sign: f64| {
            // returns (row coefficients over the five inputs, rhs)
            let coef = df.map(|d| -sign * d);
            let gx: f64 = coef.iter().zip(&xin).map(|(c, v)| c * v).sum();
            (coef, gx + sign * f)
        };
        let zero = ([0.0; 5], 0.0);
        let (tr_row, br_row) = match self.region {
            Region::Stopped => (zero, ([0.0; 5], self.b_stop)),
            Region::Traction => (lin(tq.t, tq.d, 1.0), zero),
            Region::TractionMax => {
                // y = t_limit(v), linearised in v.
                let (tl, dtl) = self.t_limit(xin[V]);
                (([0.0, -dtl, 0.0, 0.0, 0.0], tl - dtl * xin[V]), zero)
            }
            Region::Brake => (zero, lin(tq.t, tq.d, -1.0)),
            Region::BrakeMax => (zero, ([0.0; 5], self.b_max)),
        };
        for (k, (coef, rhs)) in [tr_row, br_row].into_iter().enumerate() {
            let row = if k == 0 { w.traction } else { w.brake };
            for (c, v) in coef.iter().enumerate() {
                l.add_g(g[k][c], *v);
            }
            l.add_g(g[k][OUT + k], 1.0);
            l.add_b(row, rhs);
        }
        // Integral row: dx/dt = ki·(vref − v), x = 0 while standing and at
        // the operating point.
        let xv = l.x(w.x);
        let (qd, a0) = l.integrate(w.integral, xv);
        // On a limit the integral is pulled back toward it (back-calculation
        // anti-windup, Åström & Hägglund, tracking time t_aw = kp/ki):
        // dx/dt = ki·(vref − v) − (T − T_lim)/t_aw. The torque then leaves
        // the limit only when the error itself asks for less; merely
        // holding x there lets T slide along the limit, in and out of it at
        // every step (a chattering of located events).
        let integrating = matches!(self.region, Region::Traction | Region::Brake);
        let limit = match self.region {
            Region::TractionMax => Some(self.t_limit(xin[V])),
            Region::BrakeMax => Some((-self.b_max, 0.0)),
            _ => None,
        };
        let gx = &g[2];
        if tran && integrating {
            l.add_g(gx[X], a0);
            l.add_g(gx[VREF], -self.ki);
            l.add_g(gx[V], self.ki);
            l.add_b(w.x, a0 * xv - qd);
        } else if let Some((tl, dtl)) = limit.filter(|_| tran && self.ki > 0.0) {
            let k = self.ki / self.kp.max(f64::MIN_POSITIVE);
            // F = qd − ki·(vref − v) + k·(T − T_lim), linearised.
            let mut coef = tq.d.map(|d| k * d);
            coef[VREF] -= self.ki;
            coef[V] += self.ki - k * dtl;
            coef[X] += a0;
            let f = qd - self.ki * (xin[VREF] - xin[V]) + k * (tq.t - tl);
            let gx0: f64 = coef.iter().zip(&xin).map(|(c, v)| c * v).sum();
            for (c, v) in coef.iter().enumerate() {
                l.add_g(gx[c], *v);
            }
            l.add_b(w.x, gx0 - f);
        } else if tran && self.region != Region::Stopped {
            // Held: dx/dt = 0.
            l.add_g(gx[X], a0);
            l.add_b(w.x, a0 * xv - qd);
        } else {
            l.add_g(gx[X], 1.0);
        }
        // Reference filter: tf·dw/dt + w − vref = 0 (w = vref at the
        // operating point).
        let gw = &g[3];
        let wv = l.x(w.w);
        let (qd, a0) = l.integrate(w.filter, self.tf * wv);
        if tran {
            l.add_g(gw[W], a0 * self.tf + 1.0);
            l.add_b(w.w, a0 * self.tf * wv - qd);
        } else {
            l.add_g(gw[W], 1.0);
        }
        l.add_g(gw[VREF], -1.0);
        Ok(())
    }
    fn quantity(&self, w: &DriverWiring, k: usize, v: &View<'_>) -> f64 {
        let i = self.inputs(w, v, false);
        let tq = self.torque(i[0], i[1], i[2], i[3], i[4]);
        // The trace figures as if the run ended here (the watch has seen
        // up to the previous point: a row is recorded before it is observed).
        // Only miss_time needs the pending band samples judged.
        let trace = || self.trace.integrals(Some(Self::point(w, v)));
        match k {
            0 => tq.t,
            1 => tq.ff,
            2 => i[X],
            3 => i[VREF] - i[V],
            4 => f64::from(u8::from(self.region == Region::Stopped)),
            5 => trace().distance_ref,
            6 => trace().distance,
            7 => {
                let s = trace();
                s.distance_ref - s.distance
            }
            8 => trace().max_miss,
            _ => self.trace.summary(Some(Self::point(w, v))).miss_time,
        }
    }
}
