//! Controllers: PI and PID with output limits and anti-windup, and a
//! slew-rate limiter. Entering and leaving a limit are located events;
//! within a region each is linear.

use super::{drives, sig, Siso, T_SISO, Y};
use rcfsim_core::component::{
    switch_state, Accept, Branch, Descriptor, FromParams, Hooks, InternalDecl, Load, Mode, QuantityDecl, Setup,
    TerminalDecl, View,
};
use rcfsim_core::domain::{Domain, Nature};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::integrate::StateId;
use rcfsim_core::matrix::{Slot, Unknown};
use rcfsim_core::param::{check_param, Constraint, ParamDefault, ParamSpec, ParamValues};
use rcfsim_core::Component;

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

/// The check of a pair of output limits `min < max` (either may be
/// infinite: no limit, so they skip the table's finiteness check), which
/// no single table constraint can say.
fn limits(name: &str, min: f64, max: f64) -> Result<(f64, f64), BuildError> {
    if min >= max || min.is_nan() || max.is_nan() {
        return Err(BuildError::BadParameter {
            component: name.into(),
            param: "max".into(),
            value: max,
            expected: format!("a value above min = {min}"),
        });
    }
    Ok((min, max))
}

// ---------------------------------------------------------------------------

const T_PI: [TerminalDecl; 2] = [sig("e"), sig("y")];
const X: InternalDecl = InternalDecl::new("x", Nature::across(Domain::Signal));
const PI_Q: [QuantityDecl; 2] = [
    QuantityDecl::new("y", "1", "the output, v = kp·e + x (+ d) within [min, max]"),
    QuantityDecl::new("x", "1", "the integral part"),
];
const ANTI_WINDUP_DOC: &str =
    "anti-windup: 0 clamps (the integral stops on a limit); kt > 0 resets it by back-calculation, \
     dx/dt = ki·e + kt·(y − v)";
const KP: ParamSpec = ParamSpec::new("kp", "1", ParamDefault::Required, "proportional gain");
const KI: ParamSpec = ParamSpec::new("ki", "1/s", ParamDefault::Required, "integral gain");
const MIN: ParamSpec = ParamSpec::new("min", "1", ParamDefault::Value(f64::NEG_INFINITY), "lower output limit");
const MAX: ParamSpec = ParamSpec::new("max", "1", ParamDefault::Value(f64::INFINITY), "upper output limit");
const KT: ParamSpec =
    ParamSpec::new("kt", "1/s", ParamDefault::Value(0.0), ANTI_WINDUP_DOC).constraint(Constraint::NonNegative);

/// The wiring a PI and a PID share: the output row `y` against `e`, `x`,
/// and the integral's row `x`, with its state.
#[derive(Debug, Clone, Copy)]
pub struct PiWiring {
    e: Unknown,
    y: Unknown,
    x: Unknown,
    yy: Slot,
    ye: Slot,
    yx: Slot,
    xx: Slot,
    xe: Slot,
    qx: StateId,
}

/// The PID's derivative filter `w` (`tf·dw/dt = e − w`): its entries in
/// the output and integral rows, its own row, its state `tf·w`.
#[derive(Debug, Clone, Copy)]
pub struct DerivativeWiring {
    w: Unknown,
    yw: Slot,
    xw: Slot,
    ww: Slot,
    we: Slot,
    qw: StateId,
}

/// The wiring of a [`Pid`].
#[derive(Debug, Clone, Copy)]
pub struct PidWiring {
    pi: PiWiring,
    d: DerivativeWiring,
}

/// The derivative part of a PID, `d = kd·s/(1 + tf·s)·e = kd/tf·(e − w)`.
#[derive(Debug, Clone, Copy)]
struct Derivative {
    kd: f64,
    tf: f64,
}

/// The PID's derivative part with its wiring; `None` for a PI.
type Deriv<'a> = Option<(&'a Derivative, &'a DerivativeWiring)>;

/// What a PI and a PID share: gains, limits, anti-windup, the limit
/// region; the PID hands in its derivative part.
#[derive(Debug, Clone)]
struct PiCore {
    kp: f64,
    ki: f64,
    kt: f64,
    min: f64,
    max: f64,
    /// −1 on the lower limit, +1 on the upper, 0 inside.
    region: i8,
}

impl PiCore {
    /// The output and integral rows with the integral's state (a PID adds
    /// its derivative filter's entries).
    fn setup(s: &mut Setup<'_>) -> PiWiring {
        let (e, y, x) = (s.terminal(0), s.terminal(1), s.internal(0));
        PiWiring {
            e,
            y,
            x,
            yy: s.slot(y, y),
            ye: s.slot(y, e),
            yx: s.slot(y, x),
            xx: s.slot(x, x),
            xe: s.slot(x, e),
            qx: s.linear_state("integral", 1e-12, &[(x, 1.0)]),
        }
    }

    fn load(&self, w: &PiWiring, der: Deriv<'_>, l: &mut Load<'_>) {
        let dg = match der {
            Some((d, _)) => d.kd / d.tf,
            None => 0.0,
        };
        let tran = l.mode() == Mode::Tran;
        // Output row: y = v inside the limits, the limit on one.
        l.add_g(w.yy, 1.0);
        match self.region {
            0 => {
                l.add_g(w.ye, -(self.kp + dg));
                l.add_g(w.yx, -1.0);
                if let Some((_, dw)) = der {
                    l.add_g(dw.yw, dg);
                }
            }
            1 => l.add_b(w.y, self.max),
            _ => l.add_b(w.y, self.min),
        }
        // Integral row.
        let xv = l.x(w.x);
        let (qd, a0) = l.integrate(w.qx, xv);
        if !tran {
            // At the operating point x holds its value (0).
            l.add_g(w.xx, 1.0);
        } else {
            // a0·x + hist = ki·e (+ kt·(lim − v) on a limit).
            l.add_g(w.xx, a0);
            l.add_b(w.x, a0 * xv - qd);
            match (self.region, self.kt > 0.0) {
                (0, _) => l.add_g(w.xe, -self.ki),
                (_, false) => {}
                (r, true) => {
                    let lim = if r > 0 { self.max } else { self.min };
                    l.add_g(w.xe, -self.ki + self.kt * (self.kp + dg));
                    l.add_g(w.xx, self.kt);
                    if let Some((_, dw)) = der {
                        l.add_g(dw.xw, -self.kt * dg);
                    }
                    l.add_b(w.x, self.kt * lim);
                }
            }
        }
        // Derivative filter: tf·dw/dt + w − e = 0 (w = e at the operating point).
        if let Some((d, dw)) = der {
            let wv = l.x(dw.w);
            let (qd, a0) = l.integrate(dw.qw, d.tf * wv);
            if tran {
                l.add_g(dw.ww, a0 * d.tf + 1.0);
                l.add_b(dw.w, a0 * d.tf * wv - qd);
            } else {
                l.add_g(dw.ww, 1.0);
            }
            l.add_g(dw.we, -1.0);
        }
    }

    /// The unclamped output `v = kp·e + x + kd/tf·(e − w)`.
    fn unclamped(&self, e: f64, x: f64, der: Option<(&Derivative, f64)>) -> f64 {
        let d = match der {
            Some((d, w)) => d.kd / d.tf * (e - w),
            None => 0.0,
        };
        self.kp * e + x + d
    }

    fn unclamped_at(&self, w: &PiWiring, der: Deriv<'_>, v: &View<'_>, prev: bool) -> f64 {
        let get = |u: Unknown| if prev { v.x_prev(u) } else { v.x(u) };
        self.unclamped(get(w.e), get(w.x), der.map(|(d, dw)| (d, get(dw.w))))
    }

    /// The region the unclamped output `v` calls for; on a limit it stays
    /// there while `v` sits exactly on it (no chatter at the boundary).
    fn region_of(&self, v: f64) -> i8 {
        sticky_region(self.region, v, self.min, self.max)
    }

    fn event(&self, w: &PiWiring, der: Deriv<'_>, v: &View<'_>) -> Option<f64> {
        let (v0, v1) = (self.unclamped_at(w, der, v, true), self.unclamped_at(w, der, v, false));
        limit_event_time(v, self.region, v0, v1, self.min, self.max)
    }

    fn accept(&mut self, w: &PiWiring, der: Deriv<'_>, a: &mut Accept<'_>) {
        let next = self.region_of(self.unclamped_at(w, der, a.view(), false));
        a.switch(&mut self.region, next);
    }

    fn settle(&mut self, w: &PiWiring, der: Deriv<'_>, v: &View<'_>) -> bool {
        let next = self.region_of(self.unclamped_at(w, der, v, false));
        switch_state(&mut self.region, next)
    }
}

/// PI controller with output limits and anti-windup.
///
/// ```text
/// v = kp·e + x
/// y = clamp(v, min, max)
/// dx/dt = ki·e                      inside the limits
/// dx/dt = 0                         on a limit, kt = 0 (clamping)
/// dx/dt = ki·e + kt·(y − v)         on a limit, kt > 0 (back-calculation reset)
/// ```
///
/// Entering and leaving a limit are located events; between them each
/// region is linear. At the operating point `x = 0`.
#[derive(Debug, Clone)]
pub struct Pi {
    name: String,
    core: PiCore,
}

impl FromParams for Pi {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "pi",
        letter: None,
        doc: "PI controller y = kp·e + ki·∫e within [min, max]; anti-windup by clamping or back-calculation (kt)",
        terminals: &T_PI,
        internals: &[X],
        params: &[KP, KI, MIN, MAX, KT],
        quantities: &PI_Q,
    };
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        let (min, max) = limits(name, p.get("min"), p.get("max"))?;
        Ok(Pi {
            name: name.into(),
            core: PiCore {
                kp: p.get("kp"),
                ki: p.get("ki"),
                kt: p.get("kt"),
                min,
                max,
                region: 0,
            },
        })
    }
}

impl Pi {
    /// A PI controller with clamping anti-windup; `min`, `max` may be
    /// infinite (no limit).
    pub fn new(name: &str, kp: f64, ki: f64, min: f64, max: f64) -> Result<Self, BuildError> {
        let check = |param: &str, v: f64| check_param(Self::DESCRIPTOR.params, name, param, v);
        let (min, max) = limits(name, min, max)?;
        Ok(Pi {
            name: name.into(),
            core: PiCore {
                kp: check("kp", kp)?,
                ki: check("ki", ki)?,
                kt: 0.0,
                min,
                max,
                region: 0,
            },
        })
    }
    /// Back-calculation anti-windup with tracking gain `kt` (0: clamping).
    pub fn with_tracking(mut self, kt: f64) -> Result<Self, BuildError> {
        self.core.kt = check_param(Self::DESCRIPTOR.params, &self.name, "kt", kt)?;
        Ok(self)
    }
    fn accept_step(&mut self, w: &PiWiring, a: &mut Accept<'_>) {
        self.core.accept(w, None, a);
    }
    fn settle_region(&mut self, w: &PiWiring, v: &View<'_>) -> bool {
        self.core.settle(w, None, v)
    }
    fn event(&self, w: &PiWiring, v: &View<'_>) -> Option<f64> {
        self.core.event(w, None, v)
    }
}

impl Component for Pi {
    type Wiring = PiWiring;
    const HOOKS: Hooks<Self> = Hooks {
        accept: Some(Self::accept_step),
        settle: Some(Self::settle_region),
        event_time: Some(Self::event),
        ..Hooks::NONE
    };
    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn topology(&self) -> Vec<Branch> {
        drives(1)
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<PiWiring, BuildError> {
        Ok(PiCore::setup(s))
    }
    fn load(&mut self, w: &PiWiring, l: &mut Load<'_>) -> Result<(), ComponentError> {
        self.core.load(w, None, l);
        Ok(())
    }
    fn needs_rhs_load(&self) -> bool {
        // On a limit its output row carries the limit.
        true
    }
    fn quantity(&self, w: &PiWiring, k: usize, v: &View<'_>) -> f64 {
        match k {
            0 => v.x(w.y),
            _ => v.x(w.x),
        }
    }
}

// ---------------------------------------------------------------------------

const PID_STATE: [InternalDecl; 2] = [X, InternalDecl::new("w", Nature::across(Domain::Signal))];
const PID_Q: [QuantityDecl; 3] = [
    PI_Q[0],
    PI_Q[1],
    QuantityDecl::new(
        "d",
        "1",
        "the filtered derivative part, kd/tf·(e − w) with tf·dw/dt = e − w",
    ),
];

/// PID controller with output limits and anti-windup: the [`Pi`] with a
/// filtered derivative part,
///
/// ```text
/// v = kp·e + x + d,  d = kd·s/(1 + tf·s)·e = kd/tf·(e − w),  tf·dw/dt = e − w
/// ```
///
/// At the operating point `x = 0` and `w = e`.
#[derive(Debug, Clone)]
pub struct Pid {
    name: String,
    core: PiCore,
    der: Derivative,
}

impl FromParams for Pid {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "pid",
        letter: None,
        doc: "PID controller y = kp·e + ki·∫e + kd·s/(1+tf·s)·e within [min, max]; anti-windup by clamping or \
              back-calculation (kt)",
        terminals: &T_PI,
        internals: &PID_STATE,
        params: &[
            KP,
            KI,
            ParamSpec::new("kd", "s", ParamDefault::Required, "derivative gain"),
            ParamSpec::new(
                "tf",
                "s",
                ParamDefault::Required,
                "time constant of the derivative's first-order filter",
            )
            .constraint(Constraint::Positive),
            MIN,
            MAX,
            KT,
        ],
        quantities: &PID_Q,
    };
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        let (min, max) = limits(name, p.get("min"), p.get("max"))?;
        Ok(Pid {
            name: name.into(),
            core: PiCore {
                kp: p.get("kp"),
                ki: p.get("ki"),
                kt: p.get("kt"),
                min,
                max,
                region: 0,
            },
            der: Derivative {
                kd: p.get("kd"),
                tf: p.get("tf"),
            },
        })
    }
}

impl Pid {
    /// A PID controller with clamping anti-windup (`tf` > 0: the
    /// derivative's filter time constant); `min`, `max` may be infinite
    /// (no limit).
    pub fn new(name: &str, kp: f64, ki: f64, kd: f64, tf: f64, min: f64, max: f64) -> Result<Self, BuildError> {
        let check = |param: &str, v: f64| check_param(Self::DESCRIPTOR.params, name, param, v);
        let (min, max) = limits(name, min, max)?;
        Ok(Pid {
            name: name.into(),
            core: PiCore {
                kp: check("kp", kp)?,
                ki: check("ki", ki)?,
                kt: 0.0,
                min,
                max,
                region: 0,
            },
            der: Derivative {
                kd: check("kd", kd)?,
                tf: check("tf", tf)?,
            },
        })
    }
    /// Back-calculation anti-windup with tracking gain `kt` (0: clamping).
    pub fn with_tracking(mut self, kt: f64) -> Result<Self, BuildError> {
        self.core.kt = check_param(Self::DESCRIPTOR.params, &self.name, "kt", kt)?;
        Ok(self)
    }
    fn accept_step(&mut self, w: &PidWiring, a: &mut Accept<'_>) {
        self.core.accept(&w.pi, Some((&self.der, &w.d)), a);
    }
    fn settle_region(&mut self, w: &PidWiring, v: &View<'_>) -> bool {
        self.core.settle(&w.pi, Some((&self.der, &w.d)), v)
    }
    fn event(&self, w: &PidWiring, v: &View<'_>) -> Option<f64> {
        self.core.event(&w.pi, Some((&self.der, &w.d)), v)
    }
}

impl Component for Pid {
    type Wiring = PidWiring;
    const HOOKS: Hooks<Self> = Hooks {
        accept: Some(Self::accept_step),
        settle: Some(Self::settle_region),
        event_time: Some(Self::event),
        ..Hooks::NONE
    };
    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn topology(&self) -> Vec<Branch> {
        drives(1)
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<PidWiring, BuildError> {
        let pi = PiCore::setup(s);
        let w = s.internal(1);
        let d = DerivativeWiring {
            w,
            yw: s.slot(pi.y, w),
            xw: s.slot(pi.x, w),
            ww: s.slot(w, w),
            we: s.slot(w, pi.e),
            qw: s.linear_state("derivative filter", 1e-12, &[(w, self.der.tf)]),
        };
        Ok(PidWiring { pi, d })
    }
    fn load(&mut self, w: &PidWiring, l: &mut Load<'_>) -> Result<(), ComponentError> {
        self.core.load(&w.pi, Some((&self.der, &w.d)), l);
        Ok(())
    }
    fn needs_rhs_load(&self) -> bool {
        // On a limit its output row carries the limit.
        true
    }
    fn quantity(&self, w: &PidWiring, k: usize, v: &View<'_>) -> f64 {
        let (pi, d) = (&w.pi, &w.d);
        match k {
            0 => v.x(pi.y),
            1 => v.x(pi.x),
            _ => self.der.kd / self.der.tf * (v.x(pi.e) - v.x(d.w)),
        }
    }
}

// ---------------------------------------------------------------------------

/// The wiring of a [`RateLimiter`]: its row and the output as a state.
#[derive(Debug, Clone, Copy)]
pub struct RateLimiterWiring {
    row: Siso,
    q: StateId,
}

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
}

/// `falling` must be negative (its default, −rising, depends on another
/// parameter: no table constraint says it).
fn falling_rate(name: &str, falling: f64) -> Result<f64, BuildError> {
    if falling >= 0.0 {
        return Err(BuildError::BadParameter {
            component: name.into(),
            param: "falling".into(),
            value: falling,
            expected: "a negative rate".into(),
        });
    }
    Ok(falling)
}

impl FromParams for RateLimiter {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "rate_limiter",
        letter: None,
        doc: "slew-rate limiter dy/dt = clamp((u − y)/td, falling, rising)",
        terminals: &T_SISO,
        internals: &[],
        params: &[
            ParamSpec::new("rising", "1/s", ParamDefault::Required, "largest rate of rise")
                .constraint(Constraint::Positive),
            ParamSpec::new(
                "falling",
                "1/s",
                ParamDefault::Unset,
                "largest rate of fall, negative (default −rising)",
            ),
            ParamSpec::new(
                "td",
                "s",
                ParamDefault::Value(1e-3),
                "time constant of the tracking inside the rate limits",
            )
            .constraint(Constraint::Positive),
        ],
        quantities: &Y,
    };
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        let rising = p.get("rising");
        let falling = falling_rate(name, p.opt("falling").unwrap_or(-rising))?;
        Ok(Self::build(name, rising, falling, p.get("td")))
    }
}

impl RateLimiter {
    /// A rate limiter (`falling` < 0).
    pub fn new(name: &str, rising: f64, falling: f64, td: f64) -> Result<Self, BuildError> {
        let check = |param: &str, v: f64| check_param(Self::DESCRIPTOR.params, name, param, v);
        let (rising, td) = (check("rising", rising)?, check("td", td)?);
        let falling = falling_rate(name, check("falling", falling)?)?;
        Ok(Self::build(name, rising, falling, td))
    }
    fn build(name: &str, rising: f64, falling: f64, td: f64) -> Self {
        RateLimiter {
            name: name.into(),
            rising,
            falling,
            td,
            region: 0,
        }
    }
    /// `(u − y)/td`, now or at the last accepted point.
    fn rate(&self, w: &RateLimiterWiring, v: &View<'_>, prev: bool) -> f64 {
        let (u, y) = (w.row.u, w.row.y);
        if prev {
            (v.x_prev(u) - v.x_prev(y)) / self.td
        } else {
            (v.x(u) - v.x(y)) / self.td
        }
    }
    fn region_of(&self, r: f64) -> i8 {
        sticky_region(self.region, r, self.falling, self.rising)
    }
    fn event(&self, w: &RateLimiterWiring, v: &View<'_>) -> Option<f64> {
        let (r0, r1) = (self.rate(w, v, true), self.rate(w, v, false));
        limit_event_time(v, self.region, r0, r1, self.falling, self.rising)
    }
    fn accept_step(&mut self, w: &RateLimiterWiring, a: &mut Accept<'_>) {
        let next = self.region_of(self.rate(w, a.view(), false));
        a.switch(&mut self.region, next);
    }
    fn settle_region(&mut self, w: &RateLimiterWiring, v: &View<'_>) -> bool {
        if v.mode() == Mode::Dc {
            // At the operating point y = u: inside the limits.
            return false;
        }
        // In a transient, or on the consistent UIC start (`Mode::InitUic`).
        let next = self.region_of(self.rate(w, v, false));
        switch_state(&mut self.region, next)
    }
}

impl Component for RateLimiter {
    type Wiring = RateLimiterWiring;
    const HOOKS: Hooks<Self> = Hooks {
        accept: Some(Self::accept_step),
        settle: Some(Self::settle_region),
        event_time: Some(Self::event),
        ..Hooks::NONE
    };
    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn topology(&self) -> Vec<Branch> {
        drives(1)
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<RateLimiterWiring, BuildError> {
        let row = Siso::setup(s);
        let q = s.linear_state("output", 1e-12, &[(row.y, 1.0)]);
        Ok(RateLimiterWiring { row, q })
    }
    fn load(&mut self, w: &RateLimiterWiring, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let r = &w.row;
        let yv = l.x(r.y);
        let (qd, a0) = l.integrate(w.q, yv);
        if l.mode() != Mode::Tran {
            l.add_g(r.diag, 1.0);
            l.add_g(r.su, -1.0);
            return Ok(());
        }
        match self.region {
            // td·dy/dt + y − u = 0.
            0 => {
                l.add_g(r.diag, self.td * a0 + 1.0);
                l.add_g(r.su, -1.0);
                l.add_b(r.y, self.td * (a0 * yv - qd));
            }
            // dy/dt = limit.
            reg => {
                let rate = if reg > 0 { self.rising } else { self.falling };
                l.add_g(r.diag, a0);
                l.add_b(r.y, a0 * yv - qd + rate);
            }
        }
        Ok(())
    }
    fn quantity(&self, w: &RateLimiterWiring, _k: usize, v: &View<'_>) -> f64 {
        w.row.output(v)
    }
}
