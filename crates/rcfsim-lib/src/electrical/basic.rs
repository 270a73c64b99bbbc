//! Basic elements: resistor, capacitor, inductor, coupled inductors.
//!
//! Companion forms (see `docs/formulation.md`): with the step's formula
//! `q̇ = a₀·q + hist`,
//! - capacitor `q = C·v`: `i = a₀C·v + hist` — a conductance `a₀C` and a
//!   current `−hist`;
//! - inductor `λ = L·i` with its current as internal unknown:
//!   `v − a₀L·i = hist` on its own row.

use super::{IV, TWO_PIN};
use crate::generic::{Compliance, ComplianceCore, ConductorCore, Storage, StorageCore};
use rcfsim_core::component::{
    Branch, BranchKind, Descriptor, FromParams, InternalDecl, Load, Setup, TerminalDecl, View,
};
use rcfsim_core::domain::{Domain, Nature};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::integrate::StateId;
use rcfsim_core::matrix::{Slot, Unknown};
use rcfsim_core::param::{check_opt, check_param, Constraint, ParamDefault, ParamSpec, ParamValues};
use rcfsim_core::stamp::Conductance;
use rcfsim_core::Component;

// ---------------------------------------------------------------------------

/// Linear resistor on the shared conductor core, `g = 1/r`.
#[derive(Debug, Clone)]
pub struct Resistor {
    name: String,
    r: f64,
    core: ConductorCore,
}

impl FromParams for Resistor {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "resistor",
        letter: Some('R'),
        doc: "linear resistor: i = (v(p) − v(n)) / r",
        terminals: &TWO_PIN,
        internals: &[],
        params: &[ParamSpec::new(
            "r",
            "Ohm",
            ParamDefault::Required,
            "resistance (non-zero; negative allowed)",
        )
        .aliases(&["resistance", "value"])
        .constraint(Constraint::NonZero)],
        quantities: &IV,
    };
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Self::new(name, p.get("r"))
    }
}

impl Resistor {
    /// A resistor of `r` ohms.
    pub fn new(name: &str, r: f64) -> Result<Self, BuildError> {
        let r = check_param(Self::DESCRIPTOR.params, name, "r", r)?;
        Ok(Resistor {
            name: name.into(),
            r,
            core: ConductorCore { g: 1.0 / r },
        })
    }
    /// Resolve and construct from (name, value) pairs.
    pub fn with(name: &str, given: &[(&str, f64)]) -> Result<Self, BuildError> {
        Self::from_params(name, &ParamValues::resolve(Self::DESCRIPTOR.params, name, given)?)
    }
}

impl Component for Resistor {
    type Wiring = Conductance;
    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<Conductance, BuildError> {
        Ok(ConductorCore::setup(s))
    }
    fn load(&mut self, w: &Conductance, l: &mut Load<'_>) -> Result<(), ComponentError> {
        self.core.load(w, l);
        Ok(())
    }
    fn needs_rhs_load(&self) -> bool {
        false
    }
    fn quantity(&self, w: &Conductance, k: usize, v: &View<'_>) -> f64 {
        let u = w.across_in(v);
        match k {
            0 => u / self.r,
            1 => u,
            _ => u * u / self.r,
        }
    }
    fn dissipated_power(&self, w: &Conductance, v: &View<'_>) -> f64 {
        let u = w.across_in(v);
        u * u / self.r
    }
}

// ---------------------------------------------------------------------------

/// Linear capacitor, `q = C·v`, on the shared storage core.
#[derive(Debug, Clone)]
pub struct Capacitor {
    name: String,
    core: StorageCore,
}

impl FromParams for Capacitor {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "capacitor",
        letter: Some('C'),
        doc: "linear capacitor: i = C·dv/dt; state: its charge",
        terminals: &TWO_PIN,
        internals: &[],
        params: &[
            ParamSpec::new("c", "F", ParamDefault::Required, "capacitance")
                .aliases(&["capacitance", "value"])
                .constraint(Constraint::Positive),
            ParamSpec::new("ic", "V", ParamDefault::Unset, "initial voltage (used with UIC)"),
        ],
        quantities: &IV,
    };
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Self::new(name, p.get("c"), p.opt("ic"))
    }
}

impl Capacitor {
    /// A capacitor of `c` farads with an optional initial voltage.
    pub fn new(name: &str, c: f64, ic: Option<f64>) -> Result<Self, BuildError> {
        let params = Self::DESCRIPTOR.params;
        Ok(Capacitor {
            name: name.into(),
            core: StorageCore {
                c: check_param(params, name, "c", c)?,
                ic: check_opt(params, name, "ic", ic)?,
            },
        })
    }
    /// Resolve and construct from (name, value) pairs.
    pub fn with(name: &str, given: &[(&str, f64)]) -> Result<Self, BuildError> {
        Self::from_params(name, &ParamValues::resolve(Self::DESCRIPTOR.params, name, given)?)
    }
}

impl Component for Capacitor {
    type Wiring = Storage;
    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn needs_rhs_load(&self) -> bool {
        // Its history currents are storage terms the core adds itself.
        false
    }
    fn topology(&self) -> Vec<Branch> {
        vec![Branch::new(0, 1, BranchKind::Capacitive)]
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<Storage, BuildError> {
        // Charge tolerance: SPICE's chgtol.
        let (a, b) = (s.terminal(0), s.terminal(1));
        Ok(self.core.setup(s, a, b, "charge", 1e-14))
    }
    fn load(&mut self, w: &Storage, l: &mut Load<'_>) -> Result<(), ComponentError> {
        self.core.load(w, l);
        Ok(())
    }
    fn quantity(&self, w: &Storage, k: usize, v: &View<'_>) -> f64 {
        let i = self.core.through(w, v);
        let u = self.core.across(w, v);
        match k {
            0 => i,
            1 => u,
            _ => u * i,
        }
    }
    fn stored_energy(&self, w: &Storage, v: &View<'_>) -> f64 {
        // ½·q²/C.
        let q = self.core.content(w, v);
        0.5 * q * q / self.core.c
    }
}

// ---------------------------------------------------------------------------

/// Linear inductor, `λ = L·i`, its current an internal unknown: the shared
/// compliance core with `l` = L.
#[derive(Debug, Clone)]
pub struct Inductor {
    name: String,
    core: ComplianceCore,
}

static BRANCH: [InternalDecl; 1] = [InternalDecl::new("i", Nature::through(Domain::Electrical))];

impl FromParams for Inductor {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "inductor",
        letter: Some('L'),
        doc: "linear inductor: v = L·di/dt; internal unknown: its current; state: its flux",
        terminals: &TWO_PIN,
        internals: &BRANCH,
        params: &[
            ParamSpec::new("l", "H", ParamDefault::Required, "inductance")
                .aliases(&["inductance", "value"])
                .constraint(Constraint::Positive),
            ParamSpec::new("ic", "A", ParamDefault::Unset, "initial current (used with UIC)"),
        ],
        quantities: &IV,
    };
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Self::new(name, p.get("l"), p.opt("ic"))
    }
}

impl Inductor {
    /// An inductor of `l` henries with an optional initial current.
    pub fn new(name: &str, l: f64, ic: Option<f64>) -> Result<Self, BuildError> {
        let params = Self::DESCRIPTOR.params;
        Ok(Inductor {
            name: name.into(),
            core: ComplianceCore {
                l: check_param(params, name, "l", l)?,
                ic: check_opt(params, name, "ic", ic)?,
            },
        })
    }
    /// Resolve and construct from (name, value) pairs.
    pub fn with(name: &str, given: &[(&str, f64)]) -> Result<Self, BuildError> {
        Self::from_params(name, &ParamValues::resolve(Self::DESCRIPTOR.params, name, given)?)
    }
    /// The inductance (H), for a coupling.
    pub fn inductance(&self) -> f64 {
        self.core.l
    }
}

impl Component for Inductor {
    type Wiring = Compliance;
    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn needs_rhs_load(&self) -> bool {
        // Its history currents are storage terms the core adds itself.
        false
    }
    fn topology(&self) -> Vec<Branch> {
        vec![Branch::new(0, 1, BranchKind::Inductive)]
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<Compliance, BuildError> {
        Ok(self.core.setup(s, "flux", 1e-14))
    }
    fn load(&mut self, w: &Compliance, l: &mut Load<'_>) -> Result<(), ComponentError> {
        self.core.load(w, l);
        Ok(())
    }
    fn quantity(&self, w: &Compliance, k: usize, v: &View<'_>) -> f64 {
        let (u, i) = (ComplianceCore::across(w, v), ComplianceCore::through(w, v));
        match k {
            0 => i,
            1 => u,
            _ => u * i,
        }
    }
    fn stored_energy(&self, w: &Compliance, v: &View<'_>) -> f64 {
        let i = ComplianceCore::through(w, v);
        0.5 * self.core.l * i * i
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
}

/// The wiring of a [`Coupling`]: the inductors' currents, the
/// mutual inductance found at setup, the off-diagonal slots and the mutual
/// fluxes.
#[derive(Debug, Clone, Copy)]
pub struct CouplingWiring {
    j1: Unknown,
    j2: Unknown,
    m: f64,
    /// `(j1, j2)`, `(j2, j1)`.
    slots: [Slot; 2],
    flux1: StateId,
    flux2: StateId,
}

impl Coupling {
    /// The descriptor (`K L1 L2 k` has SPICE's own syntax, not `key=value`s).
    pub const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "coupling",
        letter: Some('K'),
        doc: "mutual coupling of two inductors (K L1 L2 k): M = k·sqrt(L1·L2)",
        terminals: &[],
        internals: &[],
        params: &[ParamSpec::new("k", "1", ParamDefault::Required, "coupling coefficient")
            .aliases(&["value"])
            .constraint(Constraint::Range(-1.0, 1.0))],
        quantities: &[],
    };
    /// Couple inductors `l1` and `l2` (by name) with coefficient `k`.
    pub fn new(name: &str, l1: &str, l2: &str, k: f64) -> Result<Self, BuildError> {
        Ok(Coupling {
            name: name.into(),
            l1: l1.into(),
            l2: l2.into(),
            k: check_param(Self::DESCRIPTOR.params, name, "k", k)?,
        })
    }
}

impl Component for Coupling {
    type Wiring = CouplingWiring;
    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn needs_rhs_load(&self) -> bool {
        // Its history currents are storage terms the core adds itself.
        false
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<CouplingWiring, BuildError> {
        let get = |n: &str| -> Result<(Unknown, f64), BuildError> {
            let o = s.component(n).ok_or_else(|| BuildError::Reference {
                component: self.name.clone(),
                message: format!("no inductor named '{n}'"),
            })?;
            let ind = o.get::<Inductor>().ok_or_else(|| BuildError::Reference {
                component: self.name.clone(),
                message: format!("'{n}' is not an inductor"),
            })?;
            Ok((o.internals[0], ind.inductance()))
        };
        let (j1, l1) = get(&self.l1)?;
        let (j2, l2) = get(&self.l2)?;
        let m = self.k * (l1 * l2).sqrt();
        Ok(CouplingWiring {
            j1,
            j2,
            m,
            slots: [s.slot(j1, j2), s.slot(j2, j1)],
            flux1: s.linear_storage("mutual flux 1", 1e-14, &[(j2, m)], &[(j1, 1.0)]),
            flux2: s.linear_storage("mutual flux 2", 1e-14, &[(j1, m)], &[(j2, 1.0)]),
        })
    }
    fn load(&mut self, w: &CouplingWiring, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let (i1, i2) = (l.x(w.j1), l.x(w.j2));
        // Row of L1: … − d(M·i2)/dt; row of L2: … − d(M·i1)/dt.
        let (d1, a0) = l.integrate(w.flux1, w.m * i2);
        let (d2, _) = l.integrate(w.flux2, w.m * i1);
        l.add_g(w.slots[0], -a0 * w.m);
        l.add_g(w.slots[1], -a0 * w.m);
        l.add_b(w.j1, d1 - a0 * w.m * i2);
        l.add_b(w.j2, d2 - a0 * w.m * i1);
        Ok(())
    }
    fn stored_energy(&self, w: &CouplingWiring, v: &View<'_>) -> f64 {
        w.m * v.x(w.j1) * v.x(w.j2)
    }
}

// ---------------------------------------------------------------------------

const HR_TERMS: [TerminalDecl; 3] = [
    TerminalDecl::new("p", Domain::Electrical),
    TerminalDecl::new("n", Domain::Electrical),
    TerminalDecl::new("heat", Domain::Thermal),
];
static HR_PARAMS: [ParamSpec; 3] = [
    ParamSpec::new("r", "Ohm", ParamDefault::Required, "resistance at T0").constraint(Constraint::Positive),
    ParamSpec::new(
        "alpha",
        "1/K",
        ParamDefault::Value(0.0),
        "temperature coefficient: R = r·(1 + alpha·(T − t0))",
    ),
    ParamSpec::new("t0", "K", ParamDefault::Value(293.15), "reference temperature"),
];
const HR_Q: [rcfsim_core::component::QuantityDecl; 4] = [
    rcfsim_core::component::QuantityDecl {
        name: "i",
        unit: "A",
        doc: "current from p through it to n",
    },
    rcfsim_core::component::QuantityDecl {
        name: "v",
        unit: "V",
        doc: "voltage p against n",
    },
    rcfsim_core::component::QuantityDecl {
        name: "p",
        unit: "W",
        doc: "power dissipated, delivered as heat into the heat port",
    },
    rcfsim_core::component::QuantityDecl {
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
}

/// The wiring of a [`HeatingResistor`].
#[derive(Debug, Clone, Copy)]
pub struct HeatingResistorWiring {
    p: Unknown,
    n: Unknown,
    heat: Unknown,
    /// Rows p, n, heat against columns p, n, heat.
    slots: [Slot; 9],
}

impl FromParams for HeatingResistor {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "heating_resistor",
        letter: None,
        doc: "resistor with a heat port: its losses heat the thermal node, R = r·(1 + alpha·(T − t0))",
        terminals: &HR_TERMS,
        internals: &[],
        params: &HR_PARAMS,
        quantities: &HR_Q,
    };
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Self::new(name, p.get("r"), p.get("alpha"), p.get("t0"))
    }
}

impl HeatingResistor {
    /// A heating resistor.
    pub fn new(name: &str, r: f64, alpha: f64, t0: f64) -> Result<Self, BuildError> {
        let params = Self::DESCRIPTOR.params;
        Ok(HeatingResistor {
            name: name.into(),
            r: check_param(params, name, "r", r)?,
            alpha: check_param(params, name, "alpha", alpha)?,
            t0: check_param(params, name, "t0", t0)?,
        })
    }
    fn resistance(&self, t: f64) -> f64 {
        self.r * (1.0 + self.alpha * (t - self.t0))
    }
}

impl Component for HeatingResistor {
    type Wiring = HeatingResistorWiring;
    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn topology(&self) -> Vec<Branch> {
        // Electrically a resistor; the heat port only receives heat.
        vec![Branch::new(0, 1, BranchKind::Conductive)]
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<HeatingResistorWiring, BuildError> {
        let (p, n, h) = (s.terminal(0), s.terminal(1), s.terminal(2));
        let slots = [
            s.slot(p, p),
            s.slot(p, n),
            s.slot(p, h),
            s.slot(n, p),
            s.slot(n, n),
            s.slot(n, h),
            s.slot(h, p),
            s.slot(h, n),
            s.slot(h, h),
        ];
        Ok(HeatingResistorWiring { p, n, heat: h, slots })
    }
    fn is_linear(&self) -> bool {
        false
    }
    fn load(&mut self, w: &HeatingResistorWiring, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let (s, p, n, h) = (w.slots, w.p, w.n, w.heat);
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
    fn quantity(&self, w: &HeatingResistorWiring, k: usize, v: &View<'_>) -> f64 {
        let (u, rr) = (v.across(w.p, w.n), self.resistance(v.x(w.heat)));
        match k {
            0 => u / rr,
            1 => u,
            2 => u * u / rr,
            _ => rr,
        }
    }
    fn dissipated_power(&self, w: &HeatingResistorWiring, v: &View<'_>) -> f64 {
        self.quantity(w, 2, v)
    }
}
