//! The state-space-averaged converters: buck, boost, bidirectional half
//! bridge (one implementation, three descriptors).

use crate::generic::HeatPort;
use rcfsim_core::component::{
    switch_state, Accept, Branch, BranchKind, Descriptor, Hooks, InternalDecl, Load, Mode, QuantityDecl, Setup,
    TerminalDecl, View,
};
use rcfsim_core::domain::{Domain, Nature};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::integrate::StateId;
use rcfsim_core::matrix::{Slot, Unknown};
use rcfsim_core::param::{check_param, Constraint, ParamDefault, ParamSpec, ParamValues};
use rcfsim_core::Component;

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
    TerminalDecl::conditional("heat", Domain::Thermal, HeatPort::<1>::FLAG),
];
const AVG_BIDIR_TERMS: [TerminalDecl; 6] = [
    TerminalDecl::new("lo_p", Domain::Electrical),
    TerminalDecl::new("lo_n", Domain::Electrical),
    TerminalDecl::new("hi_p", Domain::Electrical),
    TerminalDecl::new("hi_n", Domain::Electrical),
    TerminalDecl::new("d", Domain::Signal),
    TerminalDecl::conditional("heat", Domain::Thermal, HeatPort::<1>::FLAG),
];
const INDUCTOR_CURRENT: [InternalDecl; 1] = [InternalDecl::new("i", Nature::through(Domain::Electrical))];
static AVG_PARAMS: [ParamSpec; 4] = [
    ParamSpec::new("l", "H", ParamDefault::Required, "inductance").constraint(Constraint::Positive),
    ParamSpec::new("rl", "Ohm", ParamDefault::Value(0.0), "inductor resistance").constraint(Constraint::NonNegative),
    ParamSpec::new("ic", "A", ParamDefault::Unset, "initial inductor current (with UIC)"),
    ParamSpec::flag(
        HeatPort::<1>::FLAG,
        "1: the heat port is present (losses flow out of it)",
    ),
];
const AVG_Q: [QuantityDecl; 6] = [
    QuantityDecl::new(
        "i_l",
        "A",
        "inductor current in the converter's conducting direction (bidirectional: low → high side)",
    ),
    QuantityDecl::new("duty", "1", "the duty cycle applied (the input clamped to [0, 1])"),
    QuantityDecl::new("p_in", "W", "power into the input port (bidirectional: the low side)"),
    QuantityDecl::new(
        "p_out",
        "W",
        "power out of the output port (bidirectional: the high side)",
    ),
    QuantityDecl::new("loss", "W", "inductor resistance loss rl·i²"),
    QuantityDecl::new(
        "blocking",
        "1",
        "1 while the diode blocks (discontinuous conduction), else 0",
    ),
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
    descriptor: &'static Descriptor,
    topo: Topology,
    l: f64,
    rl: f64,
    ic: Option<f64>,
    /// Whether the heat terminal (the sixth) is present: rl·i² flows out.
    heat: bool,
    /// The diode blocks: the inductor row is `j = 0`.
    blocked: bool,
}

/// The wiring of an [`AveragedConverter`], in the low/high orientation of
/// the equations (the buck's input is its high side).
#[derive(Debug, Clone, Copy)]
pub struct AveragedConverterWiring {
    lo_p: Unknown,
    lo_n: Unknown,
    hi_p: Unknown,
    hi_n: Unknown,
    /// The duty-cycle input.
    d: Unknown,
    /// The inductor current, flowing in from `lo_p`.
    j: Unknown,
    /// Rows lo_p, lo_n, hi_p, hi_n, j × columns lo_p, lo_n, hi_p, hi_n, d, j.
    slots: [[Slot; 6]; 5],
    /// The inductor flux `L·j`.
    flux: StateId,
    /// The heat port's row, when the terminal is present.
    heat: Option<HeatPort<1>>,
}

impl AveragedConverterWiring {
    /// The unknowns the stamp depends on: lo_p, lo_n, hi_p, hi_n, d, j.
    fn columns(&self) -> [Unknown; 6] {
        [self.lo_p, self.lo_n, self.hi_p, self.hi_n, self.d, self.j]
    }
    /// The rows it writes: lo_p, lo_n, hi_p, hi_n, j.
    fn rows(&self) -> [Unknown; 5] {
        [self.lo_p, self.lo_n, self.hi_p, self.hi_n, self.j]
    }
}

static BUCK_DESCRIPTOR: Descriptor = Descriptor {
    type_name: "buck",
    letter: None,
    doc: "averaged buck converter (CCM, diode blocks reverse current): v_out = d·v_in; inductor l, rl inside",
    terminals: &AVG_BUCK_TERMS,
    internals: &INDUCTOR_CURRENT,
    params: &AVG_PARAMS,
    quantities: &AVG_Q,
};
static BOOST_DESCRIPTOR: Descriptor = Descriptor {
    type_name: "boost",
    letter: None,
    doc: "averaged boost converter (CCM, diode blocks reverse current): v_out = v_in/(1 − d); inductor l, rl inside",
    terminals: &AVG_BUCK_TERMS,
    internals: &INDUCTOR_CURRENT,
    params: &AVG_PARAMS,
    quantities: &AVG_Q,
};
static BIDIRECTIONAL_DESCRIPTOR: Descriptor = Descriptor {
    type_name: "bidirectional",
    letter: None,
    doc: "averaged bidirectional half-bridge DC/DC: v_lo = d·v_hi in steady state, current either way; \
          inductor on the low side",
    terminals: &AVG_BIDIR_TERMS,
    internals: &INDUCTOR_CURRENT,
    params: &AVG_PARAMS,
    quantities: &AVG_Q,
};

impl AveragedConverter {
    /// `buck`.
    pub const BUCK: &'static Descriptor = &BUCK_DESCRIPTOR;
    /// `boost`.
    pub const BOOST: &'static Descriptor = &BOOST_DESCRIPTOR;
    /// `bidirectional`.
    pub const BIDIRECTIONAL: &'static Descriptor = &BIDIRECTIONAL_DESCRIPTOR;

    /// The descriptor of a member.
    fn descriptor_of(topo: Topology) -> &'static Descriptor {
        match topo {
            Topology::Buck => Self::BUCK,
            Topology::Boost => Self::BOOST,
            Topology::Bidirectional => Self::BIDIRECTIONAL,
        }
    }
    /// The member whose descriptor is `d`: the descriptors are statics, one
    /// address each, so a member is known by its descriptor's address.
    fn topology_of(d: &'static Descriptor) -> Option<Topology> {
        [Topology::Buck, Topology::Boost, Topology::Bidirectional]
            .into_iter()
            .find(|&t| std::ptr::eq(Self::descriptor_of(t), d))
    }
    fn with(name: &str, topo: Topology, l: f64, rl: f64) -> Result<Self, BuildError> {
        let descriptor = Self::descriptor_of(topo);
        let params = descriptor.params;
        Ok(AveragedConverter {
            name: name.into(),
            descriptor,
            topo,
            l: check_param(params, name, "l", l)?,
            rl: check_param(params, name, "rl", rl)?,
            ic: None,
            heat: false,
            blocked: false,
        })
    }
    /// With a heat port: connect it as the sixth terminal.
    pub fn with_heat_port(mut self, on: bool) -> Self {
        self.heat = on;
        self
    }
    /// A buck converter: terminals `in_p in_n out_p out_n d`.
    pub fn buck(name: &str, l: f64, rl: f64) -> Result<Self, BuildError> {
        Self::with(name, Topology::Buck, l, rl)
    }
    /// A boost converter: terminals `in_p in_n out_p out_n d`.
    pub fn boost(name: &str, l: f64, rl: f64) -> Result<Self, BuildError> {
        Self::with(name, Topology::Boost, l, rl)
    }
    /// A bidirectional half bridge: terminals `lo_p lo_n hi_p hi_n d`.
    pub fn bidirectional(name: &str, l: f64, rl: f64) -> Result<Self, BuildError> {
        Self::with(name, Topology::Bidirectional, l, rl)
    }
    /// From resolved parameters, for the member `d` ([`AveragedConverter::BUCK`],
    /// [`AveragedConverter::BOOST`] or [`AveragedConverter::BIDIRECTIONAL`]).
    pub fn from_params(name: &str, d: &'static Descriptor, p: &ParamValues) -> Result<Self, BuildError> {
        let topo = Self::topology_of(d).ok_or_else(|| BuildError::Reference {
            component: name.into(),
            message: format!("'{}' is not an averaged converter", d.type_name),
        })?;
        let mut c = Self::with(name, topo, p.get("l"), p.get("rl"))?.with_heat_port(p.flag(HeatPort::<1>::FLAG));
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
    fn drive(&self, w: &AveragedConverterWiring, v: &View<'_>, prev: bool) -> f64 {
        let get = |u: Unknown| if prev { v.x_prev(u) } else { v.x(u) };
        let (m, _) = self.ratio(get(w.d));
        self.direction() * ((get(w.lo_p) - get(w.lo_n)) - m * (get(w.hi_p) - get(w.hi_n)))
    }
    fn current(&self, w: &AveragedConverterWiring, v: &View<'_>, prev: bool) -> f64 {
        let j = if prev { v.x_prev(w.j) } else { v.x(w.j) };
        self.direction() * j
    }
    /// Whether the diode blocks, for the solution in `v`: it starts to when
    /// the current falls below zero, and stops when the drive turns
    /// positive (never for the half bridge).
    fn next_blocked(&self, w: &AveragedConverterWiring, v: &View<'_>) -> bool {
        if self.topo == Topology::Bidirectional {
            return false;
        }
        if self.blocked {
            self.drive(w, v, false) <= 0.0
        } else {
            self.current(w, v, false) < 0.0
        }
    }
    fn ports(&self, w: &AveragedConverterWiring, v: &View<'_>) -> (f64, f64, f64) {
        let j = v.x(w.j);
        let (m, _) = self.ratio(v.x(w.d));
        let p_lo = v.across(w.lo_p, w.lo_n) * j;
        let p_hi = v.across(w.hi_p, w.hi_n) * m * j;
        (p_lo, p_hi, j)
    }
    /// Hook: the diode starting or stopping to block within the step.
    fn event(&self, w: &AveragedConverterWiring, v: &View<'_>) -> Option<f64> {
        if self.next_blocked(w, v) == self.blocked {
            return None;
        }
        Some(if self.blocked {
            v.crossing_time(self.drive(w, v, true), self.drive(w, v, false), 0.0)
        } else {
            v.crossing_time(self.current(w, v, true), self.current(w, v, false), 0.0)
        })
    }
    /// Hook: the diode's state for the accepted solution.
    fn accept_step(&mut self, w: &AveragedConverterWiring, a: &mut Accept<'_>) {
        let next = self.next_blocked(w, a.view());
        a.switch(&mut self.blocked, next);
    }
    /// Hook: the diode's state for the solution.
    fn settle_diode(&mut self, w: &AveragedConverterWiring, v: &View<'_>) -> bool {
        let next = self.next_blocked(w, v);
        switch_state(&mut self.blocked, next)
    }
}

impl Component for AveragedConverter {
    type Wiring = AveragedConverterWiring;
    const HOOKS: Hooks<Self> = Hooks {
        accept: Some(Self::accept_step),
        settle: Some(Self::settle_diode),
        event_time: Some(Self::event),
        ..Hooks::NONE
    };
    fn descriptor(&self) -> &'static Descriptor {
        self.descriptor
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn terminals(&self) -> &[TerminalDecl] {
        // The conditional heat terminal is the last one.
        &self.descriptor.terminals[..5 + usize::from(self.heat)]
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
    fn setup(&self, s: &mut Setup<'_>) -> Result<AveragedConverterWiring, BuildError> {
        let t: [Unknown; 5] = std::array::from_fn(|k| s.terminal(k));
        let j = s.internal(0);
        // The buck's input pair is its high side.
        let ((lo_p, lo_n), (hi_p, hi_n)) = if self.topo == Topology::Buck {
            ((t[2], t[3]), (t[0], t[1]))
        } else {
            ((t[0], t[1]), (t[2], t[3]))
        };
        let cols = [lo_p, lo_n, hi_p, hi_n, t[4], j];
        let rows = [lo_p, lo_n, hi_p, hi_n, j];
        let slots = rows.map(|r| cols.map(|c| s.slot(r, c)));
        let flux = s.linear_state("inductor flux", 1e-12, &[(j, self.l)]);
        Ok(AveragedConverterWiring {
            lo_p,
            lo_n,
            hi_p,
            hi_n,
            d: t[4],
            j,
            slots,
            flux,
            heat: HeatPort::setup(s, [j]),
        })
    }
    fn load(&mut self, w: &AveragedConverterWiring, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let x0 = w.columns().map(|k| l.x(k));
        let [lp, ln, hp, hn, d, j] = x0;
        let jq = if l.mode() == Mode::InitUic {
            self.ic.map_or(j, |i| if self.topo == Topology::Buck { -i } else { i })
        } else {
            j
        };
        let (dflux, a0) = l.integrate(w.flux, self.l * jq);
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
        // b = J·x₀ − f(x₀) per row.
        for (r, row) in w.rows().into_iter().enumerate() {
            let mut gx = 0.0;
            for c in 0..6 {
                l.add_g(w.slots[r][c], jac[r][c]);
                gx += jac[r][c] * x0[c];
            }
            l.add_b(row, gx - f[r]);
        }
        if let Some(h) = &w.heat {
            h.load(l, self.rl * j * j, [2.0 * self.rl * j], [j]);
        }
        Ok(())
    }
    fn quantity(&self, w: &AveragedConverterWiring, k: usize, v: &View<'_>) -> f64 {
        let (p_lo, p_hi, j) = self.ports(w, v);
        // Input and output in the user's orientation.
        let (p_in, p_out) = match self.topo {
            Topology::Buck => (-p_hi, -p_lo),
            _ => (p_lo, p_hi),
        };
        match k {
            0 => self.i_l(j),
            1 => v.x(w.d).clamp(0.0, 1.0),
            2 => p_in,
            3 => p_out,
            4 => self.rl * j * j,
            _ => f64::from(u8::from(self.blocked)),
        }
    }
    fn stored_energy(&self, w: &AveragedConverterWiring, v: &View<'_>) -> f64 {
        let j = v.x(w.j);
        0.5 * self.l * j * j
    }
    fn dissipated_power(&self, w: &AveragedConverterWiring, v: &View<'_>) -> f64 {
        self.rl * v.x(w.j).powi(2)
    }
}
