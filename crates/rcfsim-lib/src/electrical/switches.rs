//! Switches: the voltage-controlled switch with hysteresis (SPICE `SW`) and
//! a time-controlled switch. Both are linear within a step; a change of
//! state is a located event (the step is redone to end on the crossing, as
//! PSCAD interpolates to the switching instant), then a discontinuity.

use super::{FOUR_PIN, IV, TWO_PIN};
use rcfsim_core::component::{switch_state, Accept, Branch, BranchKind, Load, QuantityDecl, Setup, TerminalDecl, View};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::matrix::Unknown;
use rcfsim_core::param::{ComponentInfo, Constraint, Default, ParamSpec, ParamValues};
use rcfsim_core::stamp::Conductance;
use rcfsim_core::Component;

static SW_PARAMS: [ParamSpec; 5] = [
    ParamSpec::new("vt", "V", Default::Value(0.0), "threshold voltage"),
    ParamSpec::new(
        "vh",
        "V",
        Default::Value(0.0),
        "hysteresis voltage (on above VT+VH, off below VT−VH)",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new("ron", "Ohm", Default::Value(1.0), "on resistance").constraint(Constraint::Positive),
    ParamSpec::new("roff", "Ohm", Default::Value(1e12), "off resistance").constraint(Constraint::Positive),
    ParamSpec::new(
        "on",
        "0|1",
        Default::Value(0.0),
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
    g: Option<Conductance>,
    ctl: (Unknown, Unknown),
}

impl Switch {
    /// Type description.
    pub const INFO: ComponentInfo = ComponentInfo {
        type_name: "vswitch",
        letter: Some('S'),
        doc: "voltage-controlled switch with hysteresis (SPICE SW model), control v(cp,cn)",
        terminals: &FOUR_PIN,
        params: &SW_PARAMS,
        quantities: &IV,
    };
    /// A switch.
    pub fn new(name: &str, vt: f64, vh: f64, ron: f64, roff: f64, on: bool) -> Self {
        Switch {
            name: name.into(),
            vt,
            vh,
            gon: 1.0 / ron,
            goff: 1.0 / roff,
            on,
            g: None,
            ctl: (Unknown::GROUND, Unknown::GROUND),
        }
    }
    /// From resolved parameters.
    pub fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Ok(Self::new(
            name,
            p.get("vt"),
            p.get("vh"),
            p.get("ron"),
            p.get("roff"),
            p.get("on") >= 0.5,
        ))
    }
    /// Resolve and construct from (name, value) pairs.
    pub fn with(name: &str, given: &[(&str, f64)]) -> Result<Self, BuildError> {
        Self::from_params(name, &ParamValues::resolve(&SW_PARAMS, name, given)?)
    }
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
}

fn iv_quantity(k: usize, u: f64, g: f64) -> f64 {
    match k {
        0 => u * g,
        1 => u,
        _ => u * u * g,
    }
}

impl Component for Switch {
    fn topology(&self) -> Vec<Branch> {
        vec![Branch::new(0, 1, BranchKind::Conductive)]
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn type_name(&self) -> &'static str {
        Self::INFO.type_name
    }
    fn terminals(&self) -> &[TerminalDecl] {
        &FOUR_PIN
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        self.g = Some(Conductance::reserve(s, s.terminal(0), s.terminal(1)));
        self.ctl = (s.terminal(2), s.terminal(3));
        Ok(())
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        self.g.expect("set up").stamp(l, self.g_now());
        Ok(())
    }
    fn has_events(&self) -> bool {
        true
    }
    fn event_time(&self, v: &View<'_>) -> Option<f64> {
        let (c0, c1) = (
            v.x_prev(self.ctl.0) - v.x_prev(self.ctl.1),
            v.across(self.ctl.0, self.ctl.1),
        );
        if self.next_state(c1) == self.on {
            return None;
        }
        let thr = if self.on { self.vt - self.vh } else { self.vt + self.vh };
        Some(v.crossing_time(c0, c1, thr))
    }
    fn has_accept(&self) -> bool {
        true
    }
    fn accept(&mut self, a: &mut Accept<'_>) {
        let c = a.view().across(self.ctl.0, self.ctl.1);
        let s = self.next_state(c);
        a.switch(&mut self.on, s);
    }
    fn settle(&mut self, v: &View<'_>) -> bool {
        let s = self.next_state(v.across(self.ctl.0, self.ctl.1));
        switch_state(&mut self.on, s)
    }
    fn quantities(&self) -> &[QuantityDecl] {
        &IV
    }
    fn quantity(&self, k: usize, v: &View<'_>) -> f64 {
        let g = self.g.expect("set up");
        iv_quantity(k, v.across(g.a, g.b), self.g_now())
    }
    fn dissipated_power(&self, v: &View<'_>) -> f64 {
        self.quantity(2, v)
    }
}

// ---------------------------------------------------------------------------

static TSW_PARAMS: [ParamSpec; 4] = [
    ParamSpec::new("ron", "Ohm", Default::Value(1e-3), "closed resistance").constraint(Constraint::Positive),
    ParamSpec::new("roff", "Ohm", Default::Value(1e9), "open resistance").constraint(Constraint::Positive),
    ParamSpec::new("ton", "s", Default::Unset, "closing time").constraint(Constraint::NonNegative),
    ParamSpec::new("toff", "s", Default::Unset, "opening time").constraint(Constraint::NonNegative),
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
    done: [bool; 2],
    g: Option<Conductance>,
}

impl TimeSwitch {
    /// Type description.
    pub const INFO: ComponentInfo = ComponentInfo {
        type_name: "tswitch",
        letter: None,
        doc: "time-controlled switch: closes at TON, opens at TOFF (exactly on the instant)",
        terminals: &TWO_PIN,
        params: &TSW_PARAMS,
        quantities: &IV,
    };
    /// A time switch.
    pub fn new(name: &str, ron: f64, roff: f64, ton: Option<f64>, toff: Option<f64>) -> Self {
        let closed = match (ton, toff) {
            (None, Some(_)) => true,
            (Some(a), Some(b)) => b < a,
            _ => false,
        };
        TimeSwitch {
            name: name.into(),
            gon: 1.0 / ron,
            goff: 1.0 / roff,
            ton,
            toff,
            closed,
            done: [false; 2],
            g: None,
        }
    }
    /// From resolved parameters.
    pub fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Ok(Self::new(
            name,
            p.get("ron"),
            p.get("roff"),
            p.opt("ton"),
            p.opt("toff"),
        ))
    }
    fn g_now(&self) -> f64 {
        if self.closed {
            self.gon
        } else {
            self.goff
        }
    }
}

impl Component for TimeSwitch {
    fn name(&self) -> &str {
        &self.name
    }
    fn type_name(&self) -> &'static str {
        Self::INFO.type_name
    }
    fn terminals(&self) -> &[TerminalDecl] {
        &TWO_PIN
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        self.g = Some(Conductance::reserve(s, s.terminal(0), s.terminal(1)));
        Ok(())
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        self.g.expect("set up").stamp(l, self.g_now());
        Ok(())
    }
    fn has_breakpoints(&self) -> bool {
        true
    }
    fn next_breakpoint(&self, t: f64) -> Option<f64> {
        [self.ton, self.toff]
            .into_iter()
            .flatten()
            .filter(|&b| b > t)
            .reduce(f64::min)
    }
    fn settle(&mut self, v: &View<'_>) -> bool {
        // Instants at or before the start apply from the start.
        let before = self.closed;
        for (k, (tk, state)) in [(self.ton, true), (self.toff, false)].into_iter().enumerate() {
            if tk.is_some_and(|tk| tk <= v.time()) && !self.done[k] {
                self.done[k] = true;
                self.closed = state;
            }
        }
        before != self.closed
    }
    fn has_accept(&self) -> bool {
        true
    }
    fn accept(&mut self, a: &mut Accept<'_>) {
        // The step that ends on the instant still used the old state; the
        // new one holds from here on.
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
    fn quantities(&self) -> &[QuantityDecl] {
        &IV
    }
    fn quantity(&self, k: usize, v: &View<'_>) -> f64 {
        let g = self.g.expect("set up");
        iv_quantity(k, v.across(g.a, g.b), self.g_now())
    }
    fn dissipated_power(&self, v: &View<'_>) -> f64 {
        self.quantity(2, v)
    }
}
