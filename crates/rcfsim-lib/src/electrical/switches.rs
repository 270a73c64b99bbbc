//! Switches: the voltage-controlled switch with hysteresis (SPICE `SW`) and
//! a time-controlled switch. Both are linear within a step; a change of
//! state is a located event (the step is redone to end on the crossing, as
//! PSCAD interpolates to the switching instant), then a discontinuity.

use super::{FOUR_PIN, IV, TWO_PIN};
use rcfsim_core::component::{
    switch_state, Accept, Branch, BranchKind, Descriptor, FromParams, Hooks, Load, Setup, View,
};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::matrix::Unknown;
use rcfsim_core::param::{check_opt, check_param, Constraint, ParamDefault, ParamSpec, ParamValues};
use rcfsim_core::stamp::Conductance;
use rcfsim_core::Component;

/// `i`, `v`, `p` of a conductance `g` across `u`.
fn iv_quantity(k: usize, u: f64, g: f64) -> f64 {
    match k {
        0 => u * g,
        1 => u,
        _ => u * u * g,
    }
}

static SW_PARAMS: [ParamSpec; 5] = [
    ParamSpec::new("vt", "V", ParamDefault::Value(0.0), "threshold voltage"),
    ParamSpec::new(
        "vh",
        "V",
        ParamDefault::Value(0.0),
        "hysteresis voltage (on above VT+VH, off below VT−VH)",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new("ron", "Ohm", ParamDefault::Value(1.0), "on resistance").constraint(Constraint::Positive),
    ParamSpec::new("roff", "Ohm", ParamDefault::Value(1e12), "off resistance").constraint(Constraint::Positive),
    ParamSpec::new(
        "on",
        "0|1",
        ParamDefault::Value(0.0),
        "initial state when the control lies inside the hysteresis band",
    )
    .constraint(Constraint::Range(0.0, 1.0)),
];

/// Voltage-controlled switch between `p` and `n`, controlled by
/// `v(cp) − v(cn)`.
#[derive(Debug, Clone)]
pub struct Switch {
    name: String,
    vt: f64,
    vh: f64,
    gon: f64,
    goff: f64,
    on: bool,
}

/// The wiring of a [`Switch`].
#[derive(Debug, Clone, Copy)]
pub struct SwitchWiring {
    /// Between `p` and `n`.
    g: Conductance,
    /// The control pair, `cp` and `cn`.
    cp: Unknown,
    cn: Unknown,
}

impl SwitchWiring {
    fn control(&self, v: &View<'_>) -> f64 {
        v.across(self.cp, self.cn)
    }
}

impl FromParams for Switch {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "vswitch",
        letter: Some('S'),
        doc: "voltage-controlled switch with hysteresis (SPICE SW model), control v(cp,cn)",
        terminals: &FOUR_PIN,
        internals: &[],
        params: &SW_PARAMS,
        quantities: &IV,
    };
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Self::new(
            name,
            p.get("vt"),
            p.get("vh"),
            p.get("ron"),
            p.get("roff"),
            p.get("on") >= 0.5,
        )
    }
}

impl Switch {
    /// A switch.
    pub fn new(name: &str, vt: f64, vh: f64, ron: f64, roff: f64, on: bool) -> Result<Self, BuildError> {
        let params = Self::DESCRIPTOR.params;
        Ok(Switch {
            name: name.into(),
            vt: check_param(params, name, "vt", vt)?,
            vh: check_param(params, name, "vh", vh)?,
            gon: 1.0 / check_param(params, name, "ron", ron)?,
            goff: 1.0 / check_param(params, name, "roff", roff)?,
            on,
        })
    }
    /// Resolve and construct from (name, value) pairs.
    pub fn with(name: &str, given: &[(&str, f64)]) -> Result<Self, BuildError> {
        Self::from_params(name, &ParamValues::resolve(Self::DESCRIPTOR.params, name, given)?)
    }
    /// On above `vt + vh`, off below `vt − vh`, unchanged in between.
    fn next_state(&self, c: f64) -> bool {
        if self.on {
            c >= self.vt - self.vh
        } else {
            c > self.vt + self.vh
        }
    }
    fn g_now(&self) -> f64 {
        if self.on {
            self.gon
        } else {
            self.goff
        }
    }
    /// Hook: the control crossing the threshold of the present state.
    fn event(&self, w: &SwitchWiring, v: &View<'_>) -> Option<f64> {
        let (c0, c1) = (v.x_prev(w.cp) - v.x_prev(w.cn), w.control(v));
        if self.next_state(c1) == self.on {
            return None;
        }
        let thr = if self.on { self.vt - self.vh } else { self.vt + self.vh };
        Some(v.crossing_time(c0, c1, thr))
    }
    /// Hook: the state of the accepted control voltage.
    fn accept_step(&mut self, w: &SwitchWiring, a: &mut Accept<'_>) {
        let c = w.control(a.view());
        let s = self.next_state(c);
        a.switch(&mut self.on, s);
    }
    /// Hook: the state of the solution's control voltage.
    fn settle_state(&mut self, w: &SwitchWiring, v: &View<'_>) -> bool {
        let s = self.next_state(w.control(v));
        switch_state(&mut self.on, s)
    }
}

impl Component for Switch {
    type Wiring = SwitchWiring;
    const HOOKS: Hooks<Self> = Hooks {
        accept: Some(Self::accept_step),
        settle: Some(Self::settle_state),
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
        // The control pair only senses.
        vec![Branch::new(0, 1, BranchKind::Conductive)]
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<SwitchWiring, BuildError> {
        Ok(SwitchWiring {
            g: Conductance::reserve(s, s.terminal(0), s.terminal(1)),
            cp: s.terminal(2),
            cn: s.terminal(3),
        })
    }
    fn load(&mut self, w: &SwitchWiring, l: &mut Load<'_>) -> Result<(), ComponentError> {
        w.g.stamp(l, self.g_now());
        Ok(())
    }
    fn quantity(&self, w: &SwitchWiring, k: usize, v: &View<'_>) -> f64 {
        iv_quantity(k, w.g.across_in(v), self.g_now())
    }
    fn dissipated_power(&self, w: &SwitchWiring, v: &View<'_>) -> f64 {
        self.quantity(w, 2, v)
    }
}

// ---------------------------------------------------------------------------

static TSW_PARAMS: [ParamSpec; 4] = [
    ParamSpec::new("ron", "Ohm", ParamDefault::Value(1e-3), "closed resistance").constraint(Constraint::Positive),
    ParamSpec::new("roff", "Ohm", ParamDefault::Value(1e9), "open resistance").constraint(Constraint::Positive),
    ParamSpec::new("ton", "s", ParamDefault::Unset, "closing time").constraint(Constraint::NonNegative),
    ParamSpec::new("toff", "s", ParamDefault::Unset, "opening time").constraint(Constraint::NonNegative),
];

/// A switch that closes at `ton` and opens at `toff` (either optional). It
/// starts closed when only `toff` is given, or when `toff < ton`.
#[derive(Debug, Clone)]
pub struct TimeSwitch {
    name: String,
    gon: f64,
    goff: f64,
    ton: Option<f64>,
    toff: Option<f64>,
    closed: bool,
    /// Whether the closing (`ton`) and the opening (`toff`) instant have
    /// been applied.
    done: [bool; 2],
}

impl FromParams for TimeSwitch {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "tswitch",
        letter: None,
        doc: "time-controlled switch: closes at TON, opens at TOFF (exactly on the instant)",
        terminals: &TWO_PIN,
        internals: &[],
        params: &TSW_PARAMS,
        quantities: &IV,
    };
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Self::new(name, p.get("ron"), p.get("roff"), p.opt("ton"), p.opt("toff"))
    }
}

impl TimeSwitch {
    /// A time switch.
    pub fn new(name: &str, ron: f64, roff: f64, ton: Option<f64>, toff: Option<f64>) -> Result<Self, BuildError> {
        let params = Self::DESCRIPTOR.params;
        let (ron, roff) = (
            check_param(params, name, "ron", ron)?,
            check_param(params, name, "roff", roff)?,
        );
        let (ton, toff) = (
            check_opt(params, name, "ton", ton)?,
            check_opt(params, name, "toff", toff)?,
        );
        let closed = match (ton, toff) {
            (None, Some(_)) => true,
            (Some(a), Some(b)) => b < a,
            _ => false,
        };
        Ok(TimeSwitch {
            name: name.into(),
            gon: 1.0 / ron,
            goff: 1.0 / roff,
            ton,
            toff,
            closed,
            done: [false; 2],
        })
    }
    fn g_now(&self) -> f64 {
        if self.closed {
            self.gon
        } else {
            self.goff
        }
    }
    /// Hook: the next of `ton`, `toff` after `t`.
    fn breakpoint(&self, t: f64) -> Option<f64> {
        [self.ton, self.toff]
            .into_iter()
            .flatten()
            .filter(|&b| b > t)
            .reduce(f64::min)
    }
    /// Hook: instants at or before the start apply from the start.
    fn settle_start(&mut self, _w: &Conductance, v: &View<'_>) -> bool {
        let before = self.closed;
        for (k, (tk, state)) in [(self.ton, true), (self.toff, false)].into_iter().enumerate() {
            if tk.is_some_and(|tk| tk <= v.time()) && !self.done[k] {
                self.done[k] = true;
                self.closed = state;
            }
        }
        before != self.closed
    }
    /// Hook: the step that ends on an instant still used the old state; the
    /// new one holds from here on.
    fn accept_step(&mut self, _w: &Conductance, a: &mut Accept<'_>) {
        let t = a.view().time();
        for (k, (tk, state)) in [(self.ton, true), (self.toff, false)].into_iter().enumerate() {
            if let Some(tk) = tk {
                if !self.done[k] && t >= tk {
                    self.done[k] = true;
                    if self.closed != state {
                        self.closed = state;
                        a.discontinuity();
                    }
                }
            }
        }
    }
}

impl Component for TimeSwitch {
    type Wiring = Conductance;
    const HOOKS: Hooks<Self> = Hooks {
        accept: Some(Self::accept_step),
        settle: Some(Self::settle_start),
        next_breakpoint: Some(Self::breakpoint),
        ..Hooks::NONE
    };
    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<Conductance, BuildError> {
        Ok(Conductance::reserve(s, s.terminal(0), s.terminal(1)))
    }
    fn load(&mut self, w: &Conductance, l: &mut Load<'_>) -> Result<(), ComponentError> {
        w.stamp(l, self.g_now());
        Ok(())
    }
    fn quantity(&self, w: &Conductance, k: usize, v: &View<'_>) -> f64 {
        iv_quantity(k, w.across_in(v), self.g_now())
    }
    fn dissipated_power(&self, w: &Conductance, v: &View<'_>) -> f64 {
        self.quantity(w, 2, v)
    }
}
