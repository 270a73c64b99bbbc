//! Basic elements: resistor, capacitor, inductor, coupled inductors.
//!
//! Companion forms (see `docs/formulation.md`): with the step's formula
//! `q̇ = a₀·q + hist`,
//! - capacitor `q = C·v`: `i = a₀C·v + hist` — a conductance `a₀C` and a
//!   current `−hist`;
//! - inductor `λ = L·i` with its current as internal unknown:
//!   `v − a₀L·i = hist` on its own row.

use super::{IV, TWO_PIN};
use rcfsim_core::component::{Branch, BranchKind, InternalDecl, Load, Mode, QuantityDecl, Setup, TerminalDecl, View};
use rcfsim_core::domain::{Domain, Nature};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::integrate::StateId;
use rcfsim_core::matrix::{Slot, Unknown};
use rcfsim_core::param::{ComponentInfo, Constraint, Default, ParamSpec, ParamValues};
use rcfsim_core::stamp::Conductance;
use rcfsim_core::Component;

fn bad(component: &str, param: &str, value: f64, expected: &str) -> BuildError {
    BuildError::BadParameter {
        component: component.into(),
        param: param.into(),
        value,
        expected: expected.into(),
    }
}

// ---------------------------------------------------------------------------

/// Linear resistor.
#[derive(Debug, Clone)]
pub struct Resistor {
    name: String,
    r: f64,
    c: Option<Conductance>,
}

static R_PARAMS: [ParamSpec; 1] =
    [
        ParamSpec::new("r", "Ohm", Default::Required, "resistance (non-zero; negative allowed)")
            .aliases(&["resistance", "value"]),
    ];

impl Resistor {
    /// Type description.
    pub const INFO: ComponentInfo = ComponentInfo {
        type_name: "resistor",
        letter: Some('R'),
        doc: "linear resistor: i = (v(p) − v(n)) / r",
        terminals: &TWO_PIN,
        params: &R_PARAMS,
        quantities: &IV,
    };
    /// A resistor of `r` ohms.
    pub fn new(name: &str, r: f64) -> Result<Self, BuildError> {
        if r == 0.0 || !r.is_finite() {
            return Err(bad(name, "r", r, "a finite, non-zero resistance"));
        }
        Ok(Resistor {
            name: name.into(),
            r,
            c: None,
        })
    }
    /// From resolved parameters.
    pub fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Self::new(name, p.get("r"))
    }
    /// Resolve and construct from (name, value) pairs.
    pub fn with(name: &str, given: &[(&str, f64)]) -> Result<Self, BuildError> {
        Self::from_params(name, &ParamValues::resolve(&R_PARAMS, name, given)?)
    }
    fn v(&self, v: &View<'_>) -> f64 {
        let c = self.c.expect("set up");
        v.across(c.a, c.b)
    }
}

impl Component for Resistor {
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
        self.c = Some(Conductance::reserve(s, s.terminal(0), s.terminal(1)));
        Ok(())
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        if l.matrix_wanted() {
            self.c.expect("set up").stamp(l, 1.0 / self.r);
        }
        Ok(())
    }
    fn needs_rhs_load(&self) -> bool {
        false
    }
    fn quantities(&self) -> &[QuantityDecl] {
        &IV
    }
    fn quantity(&self, k: usize, v: &View<'_>) -> f64 {
        let u = self.v(v);
        match k {
            0 => u / self.r,
            1 => u,
            _ => u * u / self.r,
        }
    }
    fn dissipated_power(&self, v: &View<'_>) -> f64 {
        let u = self.v(v);
        u * u / self.r
    }
    fn params(&self) -> Vec<(&'static str, f64)> {
        vec![("r", self.r)]
    }
}

// ---------------------------------------------------------------------------

/// Linear capacitor, `q = C·v`.
#[derive(Debug, Clone)]
pub struct Capacitor {
    name: String,
    c: f64,
    ic: Option<f64>,
    g: Option<Conductance>,
    q: Option<StateId>,
}

static C_PARAMS: [ParamSpec; 2] = [
    ParamSpec::new("c", "F", Default::Required, "capacitance")
        .aliases(&["capacitance", "value"])
        .constraint(Constraint::Positive),
    ParamSpec::new("ic", "V", Default::Unset, "initial voltage (used with UIC)"),
];

impl Capacitor {
    /// Type description.
    pub const INFO: ComponentInfo = ComponentInfo {
        type_name: "capacitor",
        letter: Some('C'),
        doc: "linear capacitor: i = C·dv/dt; state: its charge",
        terminals: &TWO_PIN,
        params: &C_PARAMS,
        quantities: &IV,
    };
    /// A capacitor of `c` farads with an optional initial voltage.
    pub fn new(name: &str, c: f64, ic: Option<f64>) -> Result<Self, BuildError> {
        if !(c > 0.0 && c.is_finite()) {
            return Err(bad(name, "c", c, "a positive capacitance"));
        }
        Ok(Capacitor {
            name: name.into(),
            c,
            ic,
            g: None,
            q: None,
        })
    }
    /// From resolved parameters.
    pub fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Self::new(name, p.get("c"), p.opt("ic"))
    }
    /// Resolve and construct from (name, value) pairs.
    pub fn with(name: &str, given: &[(&str, f64)]) -> Result<Self, BuildError> {
        Self::from_params(name, &ParamValues::resolve(&C_PARAMS, name, given)?)
    }
}

impl Component for Capacitor {
    fn needs_rhs_load(&self) -> bool {
        // Its history currents are storage terms the core adds itself.
        false
    }
    fn topology(&self) -> Vec<Branch> {
        vec![Branch::new(0, 1, BranchKind::Capacitive)]
    }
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
        let (a, b) = (s.terminal(0), s.terminal(1));
        self.g = Some(Conductance::reserve(s, a, b));
        // Charge tolerance: SPICE's chgtol.
        self.q = Some(s.linear_storage("charge", 1e-14, &[(a, self.c), (b, -self.c)], &[(a, -1.0), (b, 1.0)]));
        Ok(())
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let g = self.g.expect("set up");
        let st = self.q.expect("set up");

        let v = match (l.mode(), self.ic) {
            (Mode::InitUic, Some(ic)) => ic,
            _ => g.across(l),
        };
        let q = self.c * v;
        let (qdot, a0) = l.integrate(st, q);
        // i = qdot(v) linearised: G = a0·C, b = a0·C·v − qdot.
        g.stamp_linearized(l, qdot, a0 * self.c, v);
        Ok(())
    }
    fn quantities(&self) -> &[QuantityDecl] {
        &IV
    }
    fn quantity(&self, k: usize, v: &View<'_>) -> f64 {
        let st = self.q.expect("set up");
        let i = v.qdot(st, 0);
        let u = v.q(st, 0) / self.c;
        match k {
            0 => i,
            1 => u,
            _ => u * i,
        }
    }
    fn stored_energy(&self, v: &View<'_>) -> f64 {
        let q = v.q(self.q.expect("set up"), 0);
        0.5 * q * q / self.c
    }
    fn params(&self) -> Vec<(&'static str, f64)> {
        vec![("c", self.c)]
    }
}

// ---------------------------------------------------------------------------

/// Linear inductor, `λ = L·i`; its current is an internal unknown.
#[derive(Debug, Clone)]
pub struct Inductor {
    name: String,
    l: f64,
    ic: Option<f64>,
    slots: Option<[Slot; 5]>,
    nodes: (Unknown, Unknown, Unknown),
    flux: Option<StateId>,
}

static L_PARAMS: [ParamSpec; 2] = [
    ParamSpec::new("l", "H", Default::Required, "inductance")
        .aliases(&["inductance", "value"])
        .constraint(Constraint::Positive),
    ParamSpec::new("ic", "A", Default::Unset, "initial current (used with UIC)"),
];

static BRANCH: [InternalDecl; 1] = [InternalDecl {
    name: "i",
    nature: Nature::through(Domain::Electrical),
}];

impl Inductor {
    /// Type description.
    pub const INFO: ComponentInfo = ComponentInfo {
        type_name: "inductor",
        letter: Some('L'),
        doc: "linear inductor: v = L·di/dt; internal unknown: its current; state: its flux",
        terminals: &TWO_PIN,
        params: &L_PARAMS,
        quantities: &IV,
    };
    /// An inductor of `l` henries with an optional initial current.
    pub fn new(name: &str, l: f64, ic: Option<f64>) -> Result<Self, BuildError> {
        if !(l > 0.0 && l.is_finite()) {
            return Err(bad(name, "l", l, "a positive inductance"));
        }
        Ok(Inductor {
            name: name.into(),
            l,
            ic,
            slots: None,
            nodes: (Unknown::GROUND, Unknown::GROUND, Unknown::GROUND),
            flux: None,
        })
    }
    /// From resolved parameters.
    pub fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Self::new(name, p.get("l"), p.opt("ic"))
    }
    /// Resolve and construct from (name, value) pairs.
    pub fn with(name: &str, given: &[(&str, f64)]) -> Result<Self, BuildError> {
        Self::from_params(name, &ParamValues::resolve(&L_PARAMS, name, given)?)
    }
}

impl Component for Inductor {
    fn needs_rhs_load(&self) -> bool {
        // Its history currents are storage terms the core adds itself.
        false
    }
    fn topology(&self) -> Vec<Branch> {
        vec![Branch::new(0, 1, BranchKind::Inductive)]
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn type_name(&self) -> &'static str {
        Self::INFO.type_name
    }
    fn terminals(&self) -> &[TerminalDecl] {
        &TWO_PIN
    }
    fn internals(&self) -> &[InternalDecl] {
        &BRANCH
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        let (a, b, j) = (s.terminal(0), s.terminal(1), s.internal(0));
        self.nodes = (a, b, j);
        self.slots = Some([s.slot(a, j), s.slot(b, j), s.slot(j, a), s.slot(j, b), s.slot(j, j)]);
        self.flux = Some(s.linear_storage("flux", 1e-14, &[(j, self.l)], &[(j, 1.0)]));
        Ok(())
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let s = self.slots.expect("set up");
        let (_, _, j) = self.nodes;

        let i = match (l.mode(), self.ic) {
            (Mode::InitUic, Some(ic)) => ic,
            _ => l.x(j),
        };
        let (lambda_dot, a0) = l.integrate(self.flux.expect("set up"), self.l * i);
        // Terminal rows: the branch current enters p, leaves n.
        l.add_g(s[0], 1.0);
        l.add_g(s[1], -1.0);
        // Branch row: v(p) − v(n) − λ̇ = 0, λ̇ ≈ λ̇₀ + a0·L·(i − i₀).
        l.add_g(s[2], 1.0);
        l.add_g(s[3], -1.0);
        l.add_g(s[4], -a0 * self.l);
        l.add_b(j, lambda_dot - a0 * self.l * i);
        Ok(())
    }
    fn quantities(&self) -> &[QuantityDecl] {
        &IV
    }
    fn quantity(&self, k: usize, v: &View<'_>) -> f64 {
        let (a, b, j) = self.nodes;
        let (u, i) = (v.across(a, b), v.x(j));
        match k {
            0 => i,
            1 => u,
            _ => u * i,
        }
    }
    fn stored_energy(&self, v: &View<'_>) -> f64 {
        let i = v.x(self.nodes.2);
        0.5 * self.l * i * i
    }
    fn params(&self) -> Vec<(&'static str, f64)> {
        vec![("l", self.l)]
    }
}

// ---------------------------------------------------------------------------

/// Mutual coupling `K` between two inductors: `λ₁ += M·i₂`, `λ₂ += M·i₁`
/// with `M = k·√(L₁L₂)`. It adds its own states (the mutual fluxes) so the
/// inductors need not know about it.
#[derive(Debug, Clone)]
pub struct Coupling {
    name: String,
    l1: String,
    l2: String,
    k: f64,
    m: f64,
    j: (Unknown, Unknown),
    slots: Option<[Slot; 2]>,
    states: Option<[StateId; 2]>,
}

static K_PARAMS: [ParamSpec; 1] = [ParamSpec::new("k", "1", Default::Required, "coupling coefficient")
    .aliases(&["value"])
    .constraint(Constraint::Range(-1.0, 1.0))];

impl Coupling {
    /// Type description.
    pub const INFO: ComponentInfo = ComponentInfo {
        type_name: "coupling",
        letter: Some('K'),
        doc: "mutual coupling of two inductors (K L1 L2 k): M = k·sqrt(L1·L2)",
        terminals: &[],
        params: &K_PARAMS,
        quantities: &[],
    };
    /// Couple inductors `l1` and `l2` (by name) with coefficient `k`.
    pub fn new(name: &str, l1: &str, l2: &str, k: f64) -> Result<Self, BuildError> {
        if !(-1.0..=1.0).contains(&k) {
            return Err(bad(name, "k", k, "a coupling coefficient in [-1, 1]"));
        }
        Ok(Coupling {
            name: name.into(),
            l1: l1.into(),
            l2: l2.into(),
            k,
            m: 0.0,
            j: (Unknown::GROUND, Unknown::GROUND),
            slots: None,
            states: None,
        })
    }
}

impl Component for Coupling {
    fn needs_rhs_load(&self) -> bool {
        // Its history currents are storage terms the core adds itself.
        false
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn type_name(&self) -> &'static str {
        Self::INFO.type_name
    }
    fn terminals(&self) -> &[TerminalDecl] {
        &[]
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        let get = |n: &str| -> Result<(Unknown, f64), BuildError> {
            let o = s.component(n).ok_or_else(|| BuildError::Reference {
                component: self.name.clone(),
                message: format!("no inductor named '{n}'"),
            })?;
            match (o.type_name, o.param("l")) {
                ("inductor", Some(l)) => Ok((o.internals[0], l)),
                _ => Err(BuildError::Reference {
                    component: self.name.clone(),
                    message: format!("'{n}' is not an inductor"),
                }),
            }
        };
        let (j1, l1) = get(&self.l1.clone())?;
        let (j2, l2) = get(&self.l2.clone())?;
        self.m = self.k * (l1 * l2).sqrt();
        self.j = (j1, j2);
        self.slots = Some([s.slot(j1, j2), s.slot(j2, j1)]);
        self.states = Some([
            s.linear_storage("mutual flux 1", 1e-14, &[(j2, self.m)], &[(j1, 1.0)]),
            s.linear_storage("mutual flux 2", 1e-14, &[(j1, self.m)], &[(j2, 1.0)]),
        ]);
        Ok(())
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let (j1, j2) = self.j;
        let s = self.slots.expect("set up");
        let st = self.states.expect("set up");
        let (i1, i2) = (l.x(j1), l.x(j2));
        // Row of L1: … − d(M·i2)/dt; row of L2: … − d(M·i1)/dt.
        let (d1, a0) = l.integrate(st[0], self.m * i2);
        let (d2, _) = l.integrate(st[1], self.m * i1);
        l.add_g(s[0], -a0 * self.m);
        l.add_g(s[1], -a0 * self.m);
        l.add_b(j1, d1 - a0 * self.m * i2);
        l.add_b(j2, d2 - a0 * self.m * i1);
        Ok(())
    }
    fn stored_energy(&self, v: &View<'_>) -> f64 {
        self.m * v.x(self.j.0) * v.x(self.j.1)
    }
    fn params(&self) -> Vec<(&'static str, f64)> {
        vec![("k", self.k), ("m", self.m)]
    }
}

// ---------------------------------------------------------------------------

const HR_TERMS: [TerminalDecl; 3] = [
    TerminalDecl::new("p", Domain::Electrical),
    TerminalDecl::new("n", Domain::Electrical),
    TerminalDecl::new("heat", Domain::Thermal),
];
static HR_PARAMS: [ParamSpec; 3] = [
    ParamSpec::new("r", "Ohm", Default::Required, "resistance at T0").constraint(Constraint::Positive),
    ParamSpec::new(
        "alpha",
        "1/K",
        Default::Value(0.0),
        "temperature coefficient: R = r·(1 + alpha·(T − t0))",
    ),
    ParamSpec::new("t0", "K", Default::Value(293.15), "reference temperature"),
];
const HR_Q: [QuantityDecl; 4] = [
    QuantityDecl {
        name: "i",
        unit: "A",
        doc: "current from p through it to n",
    },
    QuantityDecl {
        name: "v",
        unit: "V",
        doc: "voltage p against n",
    },
    QuantityDecl {
        name: "p",
        unit: "W",
        doc: "power dissipated, delivered as heat into the heat port",
    },
    QuantityDecl {
        name: "r",
        unit: "Ohm",
        doc: "resistance at the heat port's temperature",
    },
];

/// A resistor with a heat port (Modelica's `HeatingResistor`): its losses
/// `v²/R(T)` flow into the thermal node, and its resistance depends on that
/// node's temperature, `R = r·(1 + α·(T − T0))`. Electro-thermal coupling
/// in one stamp, linearised in `v` and `T` for Newton.
#[derive(Debug, Clone)]
pub struct HeatingResistor {
    name: String,
    r: f64,
    alpha: f64,
    t0: f64,
    u: (Unknown, Unknown, Unknown),
    slots: Option<[Slot; 9]>,
}

impl HeatingResistor {
    /// Type description.
    pub const INFO: ComponentInfo = ComponentInfo {
        type_name: "heating_resistor",
        letter: None,
        doc: "resistor with a heat port: its losses heat the thermal node, R = r·(1 + alpha·(T − t0))",
        terminals: &HR_TERMS,
        params: &HR_PARAMS,
        quantities: &HR_Q,
    };
    /// A heating resistor.
    pub fn new(name: &str, r: f64, alpha: f64, t0: f64) -> Self {
        HeatingResistor {
            name: name.into(),
            r,
            alpha,
            t0,
            u: (Unknown::GROUND, Unknown::GROUND, Unknown::GROUND),
            slots: None,
        }
    }
    /// From resolved parameters.
    pub fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Ok(Self::new(name, p.get("r"), p.get("alpha"), p.get("t0")))
    }
    fn resistance(&self, t: f64) -> f64 {
        self.r * (1.0 + self.alpha * (t - self.t0))
    }
}

impl Component for HeatingResistor {
    fn name(&self) -> &str {
        &self.name
    }
    fn type_name(&self) -> &'static str {
        Self::INFO.type_name
    }
    fn terminals(&self) -> &[TerminalDecl] {
        &HR_TERMS
    }
    fn topology(&self) -> Vec<rcfsim_core::component::Branch> {
        // Electrically a resistor; the heat port only receives heat.
        vec![rcfsim_core::component::Branch::new(
            0,
            1,
            rcfsim_core::component::BranchKind::Conductive,
        )]
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        let (p, n, h) = (s.terminal(0), s.terminal(1), s.terminal(2));
        self.u = (p, n, h);
        self.slots = Some([
            s.slot(p, p),
            s.slot(p, n),
            s.slot(p, h),
            s.slot(n, p),
            s.slot(n, n),
            s.slot(n, h),
            s.slot(h, p),
            s.slot(h, n),
            s.slot(h, h),
        ]);
        Ok(())
    }
    fn is_linear(&self) -> bool {
        false
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let s = self.slots.expect("set up");
        let (p, n, h) = self.u;
        let (v, t) = (l.x(p) - l.x(n), l.x(h));
        // An iterate far from the solution may put R(T) at or below zero:
        // evaluate at a floor of r/1000 (no temperature slope) and keep
        // iterating.
        let (mut rr, mut dr) = (self.resistance(t), self.r * self.alpha);
        if rr.is_nan() || rr <= 1e-3 * self.r {
            rr = 1e-3 * self.r;
            dr = 0.0;
            l.not_converged();
        }
        // i = v/R(T); heat into the port's terminal q = −v²/R(T).
        let i = v / rr;
        let (di_dv, di_dt) = (1.0 / rr, -v * dr / (rr * rr));
        let q = -v * v / rr;
        let (dq_dv, dq_dt) = (-2.0 * v / rr, v * v * dr / (rr * rr));
        for (k, g) in [di_dv, -di_dv, di_dt, -di_dv, di_dv, -di_dt, dq_dv, -dq_dv, dq_dt]
            .into_iter()
            .enumerate()
        {
            l.add_g(s[k], g);
        }
        // b = J·x₀ − f(x₀) per row.
        let bi = di_dv * v + di_dt * t - i;
        l.add_b(p, bi);
        l.add_b(n, -bi);
        l.add_b(h, dq_dv * v + dq_dt * t - q);
        Ok(())
    }
    fn quantities(&self) -> &[QuantityDecl] {
        &HR_Q
    }
    fn quantity(&self, k: usize, v: &View<'_>) -> f64 {
        let (p, n, h) = self.u;
        let (u, rr) = (v.across(p, n), self.resistance(v.x(h)));
        match k {
            0 => u / rr,
            1 => u,
            2 => u * u / rr,
            _ => rr,
        }
    }
    fn dissipated_power(&self, v: &View<'_>) -> f64 {
        self.quantity(2, v)
    }
    fn params(&self) -> Vec<(&'static str, f64)> {
        vec![("r", self.r), ("alpha", self.alpha), ("t0", self.t0)]
    }
}
