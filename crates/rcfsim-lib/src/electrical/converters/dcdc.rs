//! The ideal DC/DC converter with a directed efficiency.

use crate::generic::DirectedEfficiency;
use rcfsim_core::component::{
    Accept, Branch, BranchKind, Descriptor, FromParams, Hooks, InternalDecl, Load, Mode, QuantityDecl, Setup,
    TerminalDecl, View,
};
use rcfsim_core::domain::{Domain, Nature};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::matrix::{Slot, Unknown};
use rcfsim_core::param::{check_param, Constraint, ParamDefault, ParamSpec, ParamValues};
use rcfsim_core::Component;

const TERMS: [TerminalDecl; 4] = [
    TerminalDecl::new("p_in", Domain::Electrical),
    TerminalDecl::new("n_in", Domain::Electrical),
    TerminalDecl::new("p_out", Domain::Electrical),
    TerminalDecl::new("n_out", Domain::Electrical),
];
const CURRENT: [InternalDecl; 1] = [InternalDecl::new("i", Nature::through(Domain::Electrical))];
static PARAMS: [ParamSpec; 2] = [
    ParamSpec::new("k", "1", ParamDefault::Required, "voltage ratio v_out/v_in").constraint(Constraint::Positive),
    ParamSpec::new(
        "eta",
        "1",
        ParamDefault::Value(1.0),
        "efficiency, lost in the direction the power flows",
    )
    .constraint(Constraint::Range(1e-6, 1.0)),
];
const Q: [QuantityDecl; 3] = [
    QuantityDecl::new("p_in", "W", "power into the input port"),
    QuantityDecl::new("p_out", "W", "power delivered at the output port"),
    QuantityDecl::new("loss", "W", "power lost"),
];

/// Ideal DC/DC converter with an efficiency.
#[derive(Debug, Clone)]
pub struct IdealDcDc {
    name: String,
    k: f64,
    eff: DirectedEfficiency,
}

/// The wiring of an [`IdealDcDc`].
#[derive(Debug, Clone, Copy)]
pub struct IdealDcDcWiring {
    p_in: Unknown,
    n_in: Unknown,
    p_out: Unknown,
    n_out: Unknown,
    /// The current into `p_in`.
    j: Unknown,
    /// `(p_in, j)`, `(n_in, j)`, `(p_out, j)`, `(n_out, j)`, then the
    /// constraint row `(j, p_in)`, `(j, n_in)`, `(j, p_out)`, `(j, n_out)`.
    slots: [Slot; 8],
}

impl FromParams for IdealDcDc {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "dcdc",
        letter: None,
        doc: "ideal DC/DC converter v_out = k·v_in; efficiency eta lost in the direction of the power flow",
        terminals: &TERMS,
        internals: &CURRENT,
        params: &PARAMS,
        quantities: &Q,
    };
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Self::new(name, p.get("k"), p.get("eta"))
    }
}

impl IdealDcDc {
    /// A converter.
    pub fn new(name: &str, k: f64, eta: f64) -> Result<Self, BuildError> {
        let params = Self::DESCRIPTOR.params;
        Ok(IdealDcDc {
            name: name.into(),
            k: check_param(params, name, "k", k)?,
            eff: DirectedEfficiency::new(check_param(params, name, "eta", eta)?),
        })
    }
    fn factor(&self) -> f64 {
        self.eff.factor()
    }
    fn p_in(w: &IdealDcDcWiring, v: &View<'_>) -> f64 {
        v.across(w.p_in, w.n_in) * v.x(w.j)
    }
    fn p_out(&self, w: &IdealDcDcWiring, v: &View<'_>) -> f64 {
        // The output current into p_out is −j·f/k.
        v.across(w.p_out, w.n_out) * v.x(w.j) * self.factor() / self.k
    }
    /// Hook: the input power crossing zero against the present direction
    /// (a lossless converter has no events: its direction changes nothing).
    fn event(&self, w: &IdealDcDcWiring, v: &View<'_>) -> Option<f64> {
        if !self.eff.is_lossy() {
            return None;
        }
        self.eff.event_time(
            v,
            (v.x_prev(w.p_in) - v.x_prev(w.n_in)) * v.x_prev(w.j),
            Self::p_in(w, v),
        )
    }
    /// Hook: the direction of the accepted input power (lossy only).
    fn accept_step(&mut self, w: &IdealDcDcWiring, a: &mut Accept<'_>) {
        if self.eff.is_lossy() && self.eff.update(Self::p_in(w, a.view())) {
            a.discontinuity();
        }
    }
    /// Hook: the direction of the solution's input power. At the operating
    /// point always; at the start of a transient step (an event's, in
    /// [`Mode::Tran`]) only when lossy, as only then it takes part in events.
    fn settle_direction(&mut self, w: &IdealDcDcWiring, v: &View<'_>) -> bool {
        if v.mode() == Mode::Tran && !self.eff.is_lossy() {
            return false;
        }
        let p = Self::p_in(w, v);
        self.eff.update(p)
    }
}

impl Component for IdealDcDc {
    type Wiring = IdealDcDcWiring;
    const HOOKS: Hooks<Self> = Hooks {
        accept: Some(Self::accept_step),
        settle: Some(Self::settle_direction),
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
        // The input port is an across constraint (v_in = v_out/k), the
        // output a controlled current.
        vec![
            Branch::new(0, 1, BranchKind::AcrossSource),
            Branch::new(2, 3, BranchKind::ThroughSource),
        ]
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<IdealDcDcWiring, BuildError> {
        let (a, b, c, d, j) = (
            s.terminal(0),
            s.terminal(1),
            s.terminal(2),
            s.terminal(3),
            s.internal(0),
        );
        Ok(IdealDcDcWiring {
            p_in: a,
            n_in: b,
            p_out: c,
            n_out: d,
            j,
            slots: [
                s.slot(a, j),
                s.slot(b, j),
                s.slot(c, j),
                s.slot(d, j),
                s.slot(j, a),
                s.slot(j, b),
                s.slot(j, c),
                s.slot(j, d),
            ],
        })
    }
    fn load(&mut self, w: &IdealDcDcWiring, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let s = w.slots;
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
    fn quantity(&self, w: &IdealDcDcWiring, k: usize, v: &View<'_>) -> f64 {
        match k {
            0 => Self::p_in(w, v),
            1 => self.p_out(w, v),
            _ => self.dissipated_power(w, v),
        }
    }
    fn dissipated_power(&self, w: &IdealDcDcWiring, v: &View<'_>) -> f64 {
        Self::p_in(w, v) - self.p_out(w, v)
    }
}
