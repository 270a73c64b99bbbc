//! Power electronics for system studies.
//!
//! [`IdealDcDc`]: a lossy ideal DC/DC converter, `v_out = k·v_in`, that
//! balances power with an efficiency lost in the direction the power flows
//! (as the lossy gear does for a shaft): with `j` the current into `p_in`,
//! the output port delivers `k`-scaled current `j/k·η` when power enters at
//! the input (`v_in·j > 0`) and `j/(k·η)` when it enters at the output. The
//! direction is a discrete state changed at located events.

use rcfsim_core::component::{
    switch_state, Accept, Branch, BranchKind, InternalDecl, Load, QuantityDecl, Setup, TerminalDecl, View,
};
use rcfsim_core::domain::{Domain, Nature};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::matrix::{Slot, Unknown};
use rcfsim_core::param::{ComponentInfo, Constraint, Default, ParamSpec, ParamValues};
use rcfsim_core::Component;

const TERMS: [TerminalDecl; 4] = [
    TerminalDecl::new("p_in", Domain::Electrical),
    TerminalDecl::new("n_in", Domain::Electrical),
    TerminalDecl::new("p_out", Domain::Electrical),
    TerminalDecl::new("n_out", Domain::Electrical),
];
const CURRENT: [InternalDecl; 1] = [InternalDecl {
    name: "i",
    nature: Nature::through(Domain::Electrical),
}];
static PARAMS: [ParamSpec; 2] = [
    ParamSpec::new("k", "1", Default::Required, "voltage ratio v_out/v_in").constraint(Constraint::Positive),
    ParamSpec::new(
        "eta",
        "1",
        Default::Value(1.0),
        "efficiency, lost in the direction the power flows",
    )
    .constraint(Constraint::Range(1e-6, 1.0)),
];
const Q: [QuantityDecl; 3] = [
    QuantityDecl {
        name: "p_in",
        unit: "W",
        doc: "power into the input port",
    },
    QuantityDecl {
        name: "p_out",
        unit: "W",
        doc: "power delivered at the output port",
    },
    QuantityDecl {
        name: "loss",
        unit: "W",
        doc: "power lost",
    },
];

/// Ideal DC/DC converter with an efficiency.
#[derive(Debug, Clone)]
pub struct IdealDcDc {
    name: String,
    k: f64,
    eff: crate::generic::DirectedEfficiency,
    u: [Unknown; 5],
    slots: Option<[Slot; 8]>,
}

impl IdealDcDc {
    /// Type description.
    pub const INFO: ComponentInfo = ComponentInfo {
        type_name: "dcdc",
        letter: None,
        doc: "ideal DC/DC converter v_out = k·v_in; efficiency eta lost in the direction of the power flow",
        terminals: &TERMS,
        params: &PARAMS,
        quantities: &Q,
    };
    /// A converter.
    pub fn new(name: &str, k: f64, eta: f64) -> Self {
        IdealDcDc {
            name: name.into(),
            k,
            eff: crate::generic::DirectedEfficiency::new(eta),
            u: [Unknown::GROUND; 5],
            slots: None,
        }
    }
    /// From resolved parameters.
    pub fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Ok(Self::new(name, p.get("k"), p.get("eta")))
    }
    fn factor(&self) -> f64 {
        self.eff.factor()
    }
    fn p_in(&self, v: &View<'_>) -> f64 {
        v.across(self.u[0], self.u[1]) * v.x(self.u[4])
    }
    fn p_out(&self, v: &View<'_>) -> f64 {
        // The output current into p_out is −j·f/k.
        v.across(self.u[2], self.u[3]) * v.x(self.u[4]) * self.factor() / self.k
    }
}

impl Component for IdealDcDc {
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
        // The input port is an across constraint (v_in = v_out/k), the
        // output a controlled current.
        vec![
            Branch::new(0, 1, BranchKind::AcrossSource),
            Branch::new(2, 3, BranchKind::ThroughSource),
        ]
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        let (a, b, c, d, j) = (
            s.terminal(0),
            s.terminal(1),
            s.terminal(2),
            s.terminal(3),
            s.internal(0),
        );
        self.u = [a, b, c, d, j];
        self.slots = Some([
            s.slot(a, j),
            s.slot(b, j),
            s.slot(c, j),
            s.slot(d, j),
            s.slot(j, a),
            s.slot(j, b),
            s.slot(j, c),
            s.slot(j, d),
        ]);
        Ok(())
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let s = self.slots.expect("set up");
        let g = self.factor() / self.k;
        // Input port: j into p_in; output port: −j·f/k into p_out.
        for (k, v) in [1.0, -1.0, -g, g].into_iter().enumerate() {
            l.add_g(s[k], v);
        }
        // Constraint: k·v_in − v_out = 0.
        for (k, v) in [self.k, -self.k, -1.0, 1.0].into_iter().enumerate() {
            l.add_g(s[4 + k], v);
        }
        Ok(())
    }
    fn needs_rhs_load(&self) -> bool {
        false
    }
    fn has_events(&self) -> bool {
        self.eff.is_lossy()
    }
    fn event_time(&self, v: &View<'_>) -> Option<f64> {
        self.eff.event_time(
            v,
            (v.x_prev(self.u[0]) - v.x_prev(self.u[1])) * v.x_prev(self.u[4]),
            self.p_in(v),
        )
    }
    fn has_accept(&self) -> bool {
        self.eff.is_lossy()
    }
    fn accept(&mut self, a: &mut Accept<'_>) {
        if self.eff.update(self.p_in(a.view())) {
            a.discontinuity();
        }
    }
    fn settle(&mut self, v: &View<'_>) -> bool {
        let p = self.p_in(v);
        self.eff.update(p)
    }
    fn quantities(&self) -> &[QuantityDecl] {
        &Q
    }
    fn quantity(&self, k: usize, v: &View<'_>) -> f64 {
        match k {
            0 => self.p_in(v),
            1 => self.p_out(v),
            _ => self.dissipated_power(v),
        }
    }
    fn dissipated_power(&self, v: &View<'_>) -> f64 {
        self.p_in(v) - self.p_out(v)
    }
    fn params(&self) -> Vec<(&'static str, f64)> {
        vec![("k", self.k), ("eta", self.eff.eta)]
    }
}

// ---------------------------------------------------------------------------

use rcfsim_core::component::Mode;
use rcfsim_core::integrate::StateId;

/// Which averaged converter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Topology {
    /// High-voltage input, inductor on the low-voltage output; power flows
    /// high → low only (the freewheeling diode blocks a reverse current).
    Buck,
    /// Inductor on the low-voltage input, diode to the high-voltage output;
    /// power flows low → high only.
    Boost,
    /// Half bridge: the inductor on the low side, two switches; the
    /// current, and the power, flow either way.
    Bidirectional,
}

const AVG_BUCK_TERMS: [TerminalDecl; 6] = [
    TerminalDecl::new("in_p", Domain::Electrical),
    TerminalDecl::new("in_n", Domain::Electrical),
    TerminalDecl::new("out_p", Domain::Electrical),
    TerminalDecl::new("out_n", Domain::Electrical),
    TerminalDecl::new("d", Domain::Signal),
    TerminalDecl::optional("heat", Domain::Thermal),
];
const AVG_BIDIR_TERMS: [TerminalDecl; 6] = [
    TerminalDecl::new("lo_p", Domain::Electrical),
    TerminalDecl::new("lo_n", Domain::Electrical),
    TerminalDecl::new("hi_p", Domain::Electrical),
    TerminalDecl::new("hi_n", Domain::Electrical),
    TerminalDecl::new("d", Domain::Signal),
    TerminalDecl::optional("heat", Domain::Thermal),
];
const INDUCTOR_CURRENT: [InternalDecl; 1] = [InternalDecl {
    name: "i",
    nature: Nature::through(Domain::Electrical),
}];
static AVG_PARAMS: [ParamSpec; 3] = [
    ParamSpec::new("l", "H", Default::Required, "inductance").constraint(Constraint::Positive),
    ParamSpec::new("rl", "Ohm", Default::Value(0.0), "inductor resistance").constraint(Constraint::NonNegative),
    ParamSpec::new("ic", "A", Default::Unset, "initial inductor current (with UIC)"),
];
const AVG_Q: [QuantityDecl; 6] = [
    QuantityDecl {
        name: "i_l",
        unit: "A",
        doc: "inductor current in the converter's conducting direction (bidirectional: low → high side)",
    },
    QuantityDecl {
        name: "duty",
        unit: "1",
        doc: "the duty cycle applied (the input clamped to [0, 1])",
    },
    QuantityDecl {
        name: "p_in",
        unit: "W",
        doc: "power into the input port (bidirectional: the low side)",
    },
    QuantityDecl {
        name: "p_out",
        unit: "W",
        doc: "power out of the output port (bidirectional: the high side)",
    },
    QuantityDecl {
        name: "loss",
        unit: "W",
        doc: "inductor resistance loss rl·i²",
    },
    QuantityDecl {
        name: "blocking",
        unit: "1",
        doc: "1 while the diode blocks (discontinuous conduction), else 0",
    },
];

/// State-space-averaged DC/DC converter (continuous conduction), duty
/// cycle from a signal: buck, boost or bidirectional half bridge.
///
/// All three share one form. With the inductor on the low-voltage side and
/// `j` its current flowing in from `lo_p`, the switch pole averages to
/// `m·v_hi` and draws `m·j` from the high side:
///
/// ```text
/// v_lo − rl·j − L·dj/dt − m·v_hi = 0     (inductor row)
/// i(lo_p) = j,   i(hi_p) = −m·j          (currents into the terminals)
/// ```
///
/// with `m = d` for the buck and the half bridge (`d` the upper switch's
/// duty) and `m = 1 − d` for the boost (`d` the lower switch's). So the
/// steady states are `v_out = d·v_in` (buck) and `v_out = v_in/(1 − d)`
/// (boost), and power is conserved through the switches. The buck and the
/// boost have a diode: when their inductor current falls to zero it stays
/// there (a located event; the inductor row becomes `j = 0`) until the
/// voltage across the inductor drives it forward again. That is the
/// diode's blocking, not a model of discontinuous conduction's averaged
/// gain. The bidirectional converter conducts both ways.
#[derive(Debug, Clone)]
pub struct AveragedConverter {
    name: String,
    info: &'static ComponentInfo,
    topo: Topology,
    l: f64,
    rl: f64,
    ic: Option<f64>,
    blocked: bool,
    /// lo_p, lo_n, hi_p, hi_n, d, j.
    u: [Unknown; 6],
    /// Rows lo_p, lo_n, hi_p, hi_n, j × columns lo_p, lo_n, hi_p, hi_n, d, j.
    slots: Option<[[Slot; 6]; 5]>,
    state: Option<StateId>,
    /// The optional heat port (sixth terminal): rl·i² flows out.
    heat: crate::generic::HeatPort<1>,
}

impl AveragedConverter {
    /// `buck`.
    pub const BUCK: ComponentInfo = ComponentInfo {
        type_name: "buck",
        letter: None,
        doc: "averaged buck converter (CCM, diode blocks reverse current): v_out = d·v_in; inductor l, rl inside",
        terminals: &AVG_BUCK_TERMS,
        params: &AVG_PARAMS,
        quantities: &AVG_Q,
    };
    /// `boost`.
    pub const BOOST: ComponentInfo = ComponentInfo {
        type_name: "boost",
        letter: None,
        doc:
            "averaged boost converter (CCM, diode blocks reverse current): v_out = v_in/(1 − d); inductor l, rl inside",
        terminals: &AVG_BUCK_TERMS,
        params: &AVG_PARAMS,
        quantities: &AVG_Q,
    };
    /// `bidirectional`.
    pub const BIDIRECTIONAL: ComponentInfo = ComponentInfo {
        type_name: "bidirectional",
        letter: None,
        doc: "averaged bidirectional half-bridge DC/DC: v_lo = d·v_hi in steady state, current either way; inductor on the low side",
        terminals: &AVG_BIDIR_TERMS,
        params: &AVG_PARAMS,
        quantities: &AVG_Q,
    };

    fn with(name: &str, info: &'static ComponentInfo, topo: Topology, l: f64, rl: f64) -> Self {
        AveragedConverter {
            name: name.into(),
            info,
            topo,
            l,
            rl,
            ic: None,
            blocked: false,
            u: [Unknown::GROUND; 6],
            slots: None,
            state: None,
            heat: crate::generic::HeatPort::default(),
        }
    }
    /// With a heat port: connect it as the sixth terminal.
    pub fn with_heat_port(mut self, on: bool) -> Self {
        self.heat.set_wanted(on);
        self
    }
    /// A buck converter: terminals `in_p in_n out_p out_n d`.
    pub fn buck(name: &str, l: f64, rl: f64) -> Self {
        Self::with(name, &Self::BUCK, Topology::Buck, l, rl)
    }
    /// A boost converter: terminals `in_p in_n out_p out_n d`.
    pub fn boost(name: &str, l: f64, rl: f64) -> Self {
        Self::with(name, &Self::BOOST, Topology::Boost, l, rl)
    }
    /// A bidirectional half bridge: terminals `lo_p lo_n hi_p hi_n d`.
    pub fn bidirectional(name: &str, l: f64, rl: f64) -> Self {
        Self::with(name, &Self::BIDIRECTIONAL, Topology::Bidirectional, l, rl)
    }
    /// From resolved parameters, for type `info` (one of the constants).
    pub fn from_params(name: &str, info: &'static ComponentInfo, p: &ParamValues) -> Result<Self, BuildError> {
        let topo = match info.type_name {
            "buck" => Topology::Buck,
            "boost" => Topology::Boost,
            _ => Topology::Bidirectional,
        };
        let mut c = Self::with(name, info, topo, p.get("l"), p.get("rl"));
        c.ic = p.opt("ic");
        Ok(c)
    }
    /// `(m, ∂m/∂d)` for a duty input `d` (clamped to [0, 1]).
    fn ratio(&self, d: f64) -> (f64, f64) {
        let dc = d.clamp(0.0, 1.0);
        let inside = if (0.0..=1.0).contains(&d) { 1.0 } else { 0.0 };
        match self.topo {
            Topology::Boost => (1.0 - dc, -inside),
            _ => (dc, inside),
        }
    }
    /// +1 when the conducting direction is `j > 0` (boost), −1 for the buck
    /// (its current flows out to the low side), 0 when both are allowed.
    fn direction(&self) -> f64 {
        match self.topo {
            Topology::Boost => 1.0,
            Topology::Buck => -1.0,
            Topology::Bidirectional => 0.0,
        }
    }
    /// The inductor current in the conducting direction.
    fn i_l(&self, j: f64) -> f64 {
        if self.topo == Topology::Buck {
            -j
        } else {
            j
        }
    }
    /// The voltage that drives the inductor current in its conducting
    /// direction, `±(v_lo − m·v_hi)`, at `x` or at the previous step.
    fn drive(&self, v: &View<'_>, prev: bool) -> f64 {
        let get = |k: usize| if prev { v.x_prev(self.u[k]) } else { v.x(self.u[k]) };
        let (m, _) = self.ratio(get(4));
        self.direction() * ((get(0) - get(1)) - m * (get(2) - get(3)))
    }
    fn current(&self, v: &View<'_>, prev: bool) -> f64 {
        let j = if prev { v.x_prev(self.u[5]) } else { v.x(self.u[5]) };
        self.direction() * j
    }
    /// Whether the diode blocks, for the solution in `v`.
    fn next_blocked(&self, v: &View<'_>) -> bool {
        if self.topo == Topology::Bidirectional {
            return false;
        }
        if self.blocked {
            self.drive(v, false) <= 0.0
        } else {
            self.current(v, false) < 0.0
        }
    }
    fn ports(&self, v: &View<'_>) -> (f64, f64, f64) {
        let u = self.u;
        let j = v.x(u[5]);
        let (m, _) = self.ratio(v.x(u[4]));
        let p_lo = v.across(u[0], u[1]) * j;
        let p_hi = v.across(u[2], u[3]) * m * j;
        (p_lo, p_hi, j)
    }
}

impl Component for AveragedConverter {
    fn name(&self) -> &str {
        &self.name
    }
    fn type_name(&self) -> &'static str {
        self.info.type_name
    }
    fn terminals(&self) -> &[TerminalDecl] {
        &self.info.terminals[..5 + usize::from(self.heat.is_wanted())]
    }
    fn internals(&self) -> &[InternalDecl] {
        &INDUCTOR_CURRENT
    }
    fn topology(&self) -> Vec<Branch> {
        // Terminal order to (lo, hi): the buck's input is its high side.
        // The low port is the inductor in series with the switch pole's
        // voltage m·v_hi: a path at the operating point, whose voltage the
        // high side sets (not a short); the high port draws m·j.
        let (lo, hi) = if self.topo == Topology::Buck { (2, 0) } else { (0, 2) };
        vec![
            Branch::new(lo, lo + 1, BranchKind::Conductive),
            Branch::new(hi, hi + 1, BranchKind::ThroughSource),
        ]
    }
    fn is_linear(&self) -> bool {
        false
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        let t: Vec<Unknown> = (0..5).map(|k| s.terminal(k)).collect();
        let j = s.internal(0);
        self.u = if self.topo == Topology::Buck {
            [t[2], t[3], t[0], t[1], t[4], j]
        } else {
            [t[0], t[1], t[2], t[3], t[4], j]
        };
        let u = self.u;
        let rows = [u[0], u[1], u[2], u[3], u[5]];
        self.slots = Some(rows.map(|r| u.map(|c| s.slot(r, c))));
        self.state = Some(s.linear_state("inductor flux", 1e-12, &[(j, self.l)]));
        self.heat.setup(s, 5, [j]);
        Ok(())
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let g = self.slots.expect("set up");
        let u = self.u;
        let x0 = u.map(|k| l.x(k));
        let [lp, ln, hp, hn, d, j] = x0;
        let jq = if l.mode() == Mode::InitUic {
            self.ic.map_or(j, |i| if self.topo == Topology::Buck { -i } else { i })
        } else {
            j
        };
        let (dflux, a0) = l.integrate(self.state.expect("set up"), self.l * jq);
        let (m, dm) = self.ratio(d);
        let vh = hp - hn;
        // Columns lo_p, lo_n, hi_p, hi_n, d, j.
        let mut jac = [[0.0f64; 6]; 5];
        let mut f = [0.0f64; 5];
        f[0] = j;
        jac[0][5] = 1.0;
        f[1] = -j;
        jac[1][5] = -1.0;
        f[2] = -m * j;
        jac[2][4] = -dm * j;
        jac[2][5] = -m;
        f[3] = m * j;
        jac[3][4] = dm * j;
        jac[3][5] = m;
        if self.blocked {
            f[4] = j;
            jac[4][5] = 1.0;
        } else {
            f[4] = (lp - ln) - self.rl * j - dflux - m * vh;
            jac[4] = [1.0, -1.0, -m, m, -dm * vh, -self.rl - a0 * self.l];
        }
        let rows = [u[0], u[1], u[2], u[3], u[5]];
        for r in 0..5 {
            let mut gx = 0.0;
            for c in 0..6 {
                l.add_g(g[r][c], jac[r][c]);
                gx += jac[r][c] * x0[c];
            }
            l.add_b(rows[r], gx - f[r]);
        }
        self.heat.load(l, self.rl * j * j, [2.0 * self.rl * j], [j]);
        Ok(())
    }
    fn has_events(&self) -> bool {
        self.topo != Topology::Bidirectional
    }
    fn event_time(&self, v: &View<'_>) -> Option<f64> {
        if self.next_blocked(v) == self.blocked {
            return None;
        }
        Some(if self.blocked {
            v.crossing_time(self.drive(v, true), self.drive(v, false), 0.0)
        } else {
            v.crossing_time(self.current(v, true), self.current(v, false), 0.0)
        })
    }
    fn has_accept(&self) -> bool {
        self.has_events()
    }
    fn accept(&mut self, a: &mut Accept<'_>) {
        let next = self.next_blocked(a.view());
        a.switch(&mut self.blocked, next);
    }
    fn settle(&mut self, v: &View<'_>) -> bool {
        let next = self.next_blocked(v);
        switch_state(&mut self.blocked, next)
    }
    fn quantities(&self) -> &[QuantityDecl] {
        &AVG_Q
    }
    fn quantity(&self, k: usize, v: &View<'_>) -> f64 {
        let (p_lo, p_hi, j) = self.ports(v);
        // Input and output in the user's orientation.
        let (p_in, p_out) = match self.topo {
            Topology::Buck => (-p_hi, -p_lo),
            _ => (p_lo, p_hi),
        };
        match k {
            0 => self.i_l(j),
            1 => v.x(self.u[4]).clamp(0.0, 1.0),
            2 => p_in,
            3 => p_out,
            4 => self.rl * j * j,
            _ => f64::from(u8::from(self.blocked)),
        }
    }
    fn stored_energy(&self, v: &View<'_>) -> f64 {
        let j = v.x(self.u[5]);
        0.5 * self.l * j * j
    }
    fn dissipated_power(&self, v: &View<'_>) -> f64 {
        self.rl * v.x(self.u[5]).powi(2)
    }
    fn params(&self) -> Vec<(&'static str, f64)> {
        vec![("l", self.l), ("rl", self.rl)]
    }
}
