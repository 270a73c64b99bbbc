//! Small components for the simulator's unit tests (the component library
//! lives in another crate, above this one).

use crate::component::{Component, Descriptor, Hooks, InternalDecl, Load, Mode, Setup, TerminalDecl, View};
use crate::domain::{Domain, Nature};
use crate::error::{BuildError, ComponentError};
use crate::integrate::StateId;
use crate::matrix::Unknown;
use crate::stamp::{through_source, AcrossConstraint, Conductance};

const TWO: [TerminalDecl; 2] = [
    TerminalDecl::new("p", Domain::Electrical),
    TerminalDecl::new("n", Domain::Electrical),
];
const BRANCH: [InternalDecl; 1] = [InternalDecl::new("i", Nature::through(Domain::Electrical))];

/// Every two-terminal test component.
static TWO_PIN: Descriptor = Descriptor {
    type_name: "test",
    terminals: &TWO,
    ..Descriptor::EMPTY
};
/// The test voltage source: two terminals and a branch current.
static SOURCE: Descriptor = Descriptor {
    type_name: "test",
    terminals: &TWO,
    internals: &BRANCH,
    ..Descriptor::EMPTY
};
/// No terminals.
static NONE: Descriptor = Descriptor {
    type_name: "test",
    ..Descriptor::EMPTY
};

macro_rules! named {
    ($d:expr) => {
        fn name(&self) -> &str {
            self.name
        }
        fn descriptor(&self) -> &'static Descriptor {
            &$d
        }
    };
}

/// A linear resistor.
pub struct Resistor {
    name: &'static str,
    g: f64,
}

impl Resistor {
    pub fn new(name: &'static str, r: f64) -> Self {
        Resistor { name, g: 1.0 / r }
    }
}

impl Component for Resistor {
    type Wiring = Conductance;
    named!(TWO_PIN);
    fn setup(&self, s: &mut Setup<'_>) -> Result<Conductance, BuildError> {
        Ok(Conductance::reserve(s, s.terminal(0), s.terminal(1)))
    }
    fn load(&mut self, c: &Conductance, l: &mut Load<'_>) -> Result<(), ComponentError> {
        c.stamp(l, self.g);
        Ok(())
    }
}

/// A current source of `i`, scaled in source stepping, from `p` through
/// the source to `n`.
pub struct CurrentSource {
    name: &'static str,
    i: f64,
}

impl CurrentSource {
    pub fn new(name: &'static str, i: f64) -> Self {
        CurrentSource { name, i }
    }
}

impl Component for CurrentSource {
    type Wiring = (Unknown, Unknown);
    named!(TWO_PIN);
    fn setup(&self, s: &mut Setup<'_>) -> Result<(Unknown, Unknown), BuildError> {
        Ok((s.terminal(0), s.terminal(1)))
    }
    fn load(&mut self, ends: &(Unknown, Unknown), l: &mut Load<'_>) -> Result<(), ComponentError> {
        let sf = l.source_factor();
        through_source(l, ends.0, ends.1, self.i * sf);
        Ok(())
    }
}

/// A voltage source stepping from 0 to `v` just after `t_step` (a
/// breakpoint); `t_step < 0` is a DC source. Scaled in source stepping.
pub struct StepSource {
    name: &'static str,
    v: f64,
    t_step: f64,
}

impl StepSource {
    pub fn new(name: &'static str, v: f64, t_step: f64) -> Self {
        StepSource { name, v, t_step }
    }
    fn breakpoint(&self, t: f64) -> Option<f64> {
        (self.t_step >= 0.0 && t < self.t_step).then_some(self.t_step)
    }
}

/// A DC voltage source.
pub struct VoltageSource;

impl VoltageSource {
    #[allow(clippy::new_ret_no_self)]
    pub fn new(name: &'static str, v: f64) -> StepSource {
        StepSource::new(name, v, -1.0)
    }
}

impl Component for StepSource {
    type Wiring = AcrossConstraint;
    const HOOKS: Hooks<Self> = Hooks {
        next_breakpoint: Some(Self::breakpoint),
        ..Hooks::NONE
    };
    named!(SOURCE);
    fn setup(&self, s: &mut Setup<'_>) -> Result<AcrossConstraint, BuildError> {
        Ok(AcrossConstraint::reserve(
            s,
            s.terminal(0),
            s.terminal(1),
            s.internal(0),
        ))
    }
    fn load(&mut self, c: &AcrossConstraint, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let on = self.t_step < 0.0 || (l.mode() == Mode::Tran && l.time() > self.t_step);
        let v = if on { self.v * l.source_factor() } else { 0.0 };
        c.stamp(l, v);
        Ok(())
    }
}

/// A linear capacitor (a storage element: the core adds its history
/// currents when the factorisation is reused).
pub struct Capacitor {
    name: &'static str,
    c: f64,
}

impl Capacitor {
    pub fn new(name: &'static str, c: f64) -> Self {
        Capacitor { name, c }
    }
}

impl Component for Capacitor {
    type Wiring = (Conductance, StateId);
    named!(TWO_PIN);
    fn needs_rhs_load(&self) -> bool {
        false
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<(Conductance, StateId), BuildError> {
        let (a, b) = (s.terminal(0), s.terminal(1));
        let g = Conductance::reserve(s, a, b);
        let q = s.linear_storage("charge", 1e-14, &[(a, self.c), (b, -self.c)], &[(a, -1.0), (b, 1.0)]);
        Ok((g, q))
    }
    fn load(&mut self, &(g, q): &(Conductance, StateId), l: &mut Load<'_>) -> Result<(), ComponentError> {
        let v = g.across(l);
        let (qdot, a0) = l.integrate(q, self.c * v);
        // i = q̇(v) linearised: G = a₀·C, b = a₀·C·v − q̇.
        g.stamp_linearized(l, qdot, a0 * self.c, v);
        Ok(())
    }
}

/// A nonlinear conductance `i = k·(v³ + v)`.
pub struct Cubic {
    name: &'static str,
    k: f64,
}

impl Cubic {
    pub fn new(name: &'static str, k: f64) -> Self {
        Cubic { name, k }
    }
}

impl Component for Cubic {
    type Wiring = Conductance;
    named!(TWO_PIN);
    fn is_linear(&self) -> bool {
        false
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<Conductance, BuildError> {
        Ok(Conductance::reserve(s, s.terminal(0), s.terminal(1)))
    }
    fn load(&mut self, c: &Conductance, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let v = c.across(l);
        c.stamp_linearized(l, self.k * (v * v * v + v), self.k * (3.0 * v * v + 1.0), v);
        Ok(())
    }
}

/// A junction diode `i = Iₛ·(e^{v/Vₜ} − 1)`, without voltage limiting.
pub struct Diode {
    name: &'static str,
    is: f64,
    vt: f64,
}

impl Diode {
    pub fn new(name: &'static str, is: f64, vt: f64) -> Self {
        Diode { name, is, vt }
    }
}

impl Component for Diode {
    type Wiring = Conductance;
    named!(TWO_PIN);
    fn is_linear(&self) -> bool {
        false
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<Conductance, BuildError> {
        Ok(Conductance::reserve(s, s.terminal(0), s.terminal(1)))
    }
    fn load(&mut self, c: &Conductance, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let v = c.across(l);
        let e = (v / self.vt).exp();
        c.stamp_linearized(l, self.is * (e - 1.0), self.is * e / self.vt, v);
        Ok(())
    }
}

/// Stamps nothing and never lets Newton converge.
pub struct Stubborn {
    name: &'static str,
}

impl Stubborn {
    pub fn new(name: &'static str) -> Self {
        Stubborn { name }
    }
}

impl Component for Stubborn {
    type Wiring = ();
    named!(TWO_PIN);
    fn is_linear(&self) -> bool {
        false
    }
    fn setup(&self, _s: &mut Setup<'_>) -> Result<(), BuildError> {
        Ok(())
    }
    fn load(&mut self, _: &(), l: &mut Load<'_>) -> Result<(), ComponentError> {
        l.not_converged();
        Ok(())
    }
}

/// Stamps nothing; Newton does not converge in a time step longer than
/// `h_max` (a model that needs short steps, found only by failing).
pub struct Stiffening {
    name: &'static str,
    h_max: f64,
}

impl Stiffening {
    pub fn new(name: &'static str, h_max: f64) -> Self {
        Stiffening { name, h_max }
    }
}

impl Component for Stiffening {
    type Wiring = ();
    named!(TWO_PIN);
    fn is_linear(&self) -> bool {
        false
    }
    fn setup(&self, _s: &mut Setup<'_>) -> Result<(), BuildError> {
        Ok(())
    }
    fn load(&mut self, _: &(), l: &mut Load<'_>) -> Result<(), ComponentError> {
        if l.mode() == Mode::Tran && l.time() - l.time_prev() > self.h_max {
            l.not_converged();
        }
        Ok(())
    }
}

/// No terminals; supplies `a·t + b` W, dissipates `t²` W, stores `t` J.
pub struct PowerRamp {
    name: &'static str,
    a: f64,
    b: f64,
}

impl PowerRamp {
    pub fn new(name: &'static str, a: f64, b: f64) -> Self {
        PowerRamp { name, a, b }
    }
}

impl Component for PowerRamp {
    type Wiring = ();
    named!(NONE);
    fn setup(&self, _s: &mut Setup<'_>) -> Result<(), BuildError> {
        Ok(())
    }
    fn load(&mut self, _: &(), _l: &mut Load<'_>) -> Result<(), ComponentError> {
        Ok(())
    }
    fn supplied_power(&self, _: &(), v: &View<'_>) -> f64 {
        self.a * v.time() + self.b
    }
    fn dissipated_power(&self, _: &(), v: &View<'_>) -> f64 {
        v.time() * v.time()
    }
    fn stored_energy(&self, _: &(), v: &View<'_>) -> f64 {
        v.time()
    }
}

/// A resistor that watches its voltage at the accepted points: how many it
/// saw, and the first time the voltage exceeded `limit` (its warning).
pub struct Watcher {
    name: &'static str,
    limit: f64,
    pub seen: usize,
    pub times: Vec<f64>,
    first_above: Option<f64>,
}

impl Watcher {
    pub fn new(name: &'static str, limit: f64) -> Self {
        Watcher {
            name,
            limit,
            seen: 0,
            times: Vec::new(),
            first_above: None,
        }
    }
    fn observe(&mut self, c: &Conductance, v: &View<'_>) {
        self.seen += 1;
        self.times.push(v.time());
        if self.first_above.is_none() && v.across(c.a, c.b) > self.limit {
            self.first_above = Some(v.time());
        }
    }
    fn warnings(&self, report: &mut dyn FnMut(String)) {
        if let Some(t) = self.first_above {
            report(format!("above {} V from t = {t} s", self.limit));
        }
    }
}

impl Component for Watcher {
    type Wiring = Conductance;
    const HOOKS: Hooks<Self> = Hooks {
        observe: Some(Self::observe),
        warnings: Some(Self::warnings),
        ..Hooks::NONE
    };
    named!(TWO_PIN);
    fn setup(&self, s: &mut Setup<'_>) -> Result<Conductance, BuildError> {
        Ok(Conductance::reserve(s, s.terminal(0), s.terminal(1)))
    }
    fn load(&mut self, c: &Conductance, l: &mut Load<'_>) -> Result<(), ComponentError> {
        // 1 TΩ: nothing the RC circuit it watches would notice.
        c.stamp(l, 1e-12);
        Ok(())
    }
}
