//! Power electronics for system studies.
//!
//! [`IdealDcDc`]: a lossy ideal DC/DC converter, `v_out = k·v_in`, that
//! balances power with an efficiency lost in the direction the power flows
//! (as the lossy gear does for a shaft): with `j` the current into `p_in`,
//! the output port delivers `k`-scaled current `j/k·η` when power enters at
//! the input (`v_in·j > 0`) and `j/(k·η)` when it enters at the output. The
//! direction is a discrete state changed at located events.

use rcfsim_core::component::{Accept, Branch, BranchKind, InternalDecl, Load, QuantityDecl, Setup, TerminalDecl, View};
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
