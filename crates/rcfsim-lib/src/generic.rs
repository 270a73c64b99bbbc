//! Elements shared by every physical domain, written once and declared per
//! domain by [`domain_elements!`]: a conductance between two nodes (a
//! resistor's twin: damper, thermal conductor, convection), a storage to
//! the reference (a capacitor's twin: inertia, mass, heat capacitor), a
//! compliance whose through variable is its state (an inductor's twin:
//! torsional and translational springs), and ideal through and across
//! sources. The stamps are the shared ones of `rcfsim_core::stamp`; the
//! storage and compliance are linear storage elements
//! ([`Setup::linear_storage`](rcfsim_core::component::Setup::linear_storage)).

use rcfsim_core::component::{Load, Setup, View};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::integrate::StateId;
use rcfsim_core::matrix::{Slot, Unknown};
use rcfsim_core::stamp::{through_source, AcrossConstraint, Conductance};

/// `through = g·(x_a − x_b)`.
#[derive(Debug, Clone)]
pub struct ConductorCore {
    /// Conductance in the domain's units.
    pub g: f64,
    c: Option<Conductance>,
}

impl ConductorCore {
    /// With conductance `g`.
    pub fn new(g: f64) -> Self {
        ConductorCore { g, c: None }
    }
    /// Reserve.
    pub fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        self.c = Some(Conductance::reserve(s, s.terminal(0), s.terminal(1)));
        Ok(())
    }
    /// Load.
    pub fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        if l.matrix_wanted() {
            self.c.expect("set up").stamp(l, self.g);
        }
        Ok(())
    }
    /// Across value `x_a − x_b`.
    pub fn across(&self, v: &View<'_>) -> f64 {
        let c = self.c.expect("set up");
        v.across(c.a, c.b)
    }
    /// Through variable into the first terminal.
    pub fn through(&self, v: &View<'_>) -> f64 {
        self.g * self.across(v)
    }
    /// Power dissipated.
    pub fn dissipated(&self, v: &View<'_>) -> f64 {
        let u = self.across(v);
        self.g * u * u
    }
}

/// `through = c·dx/dt` from a node to the reference: `q = c·x`.
#[derive(Debug, Clone)]
pub struct StorageCore {
    /// Capacity (inertia, mass, heat capacity).
    pub c: f64,
    /// Initial across value with UIC.
    pub ic: Option<f64>,
    g: Option<Conductance>,
    q: Option<StateId>,
}

impl StorageCore {
    /// With capacity `c` and an optional initial value.
    pub fn new(c: f64, ic: Option<f64>) -> Self {
        StorageCore {
            c,
            ic,
            g: None,
            q: None,
        }
    }
    /// Reserve (`abstol` of the state in its unit).
    pub fn setup(&mut self, s: &mut Setup<'_>, name: &'static str, abstol: f64) -> Result<(), BuildError> {
        let a = s.terminal(0);
        self.g = Some(Conductance::reserve(s, a, Unknown::GROUND));
        self.q = Some(s.linear_storage(name, abstol, &[(a, self.c)], &[(a, -1.0)]));
        Ok(())
    }
    /// Load.
    pub fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let g = self.g.expect("set up");
        let x = match (l.mode(), self.ic) {
            (rcfsim_core::component::Mode::InitUic, Some(ic)) => ic,
            _ => l.x(g.a),
        };
        let (qdot, a0) = l.integrate(self.q.expect("set up"), self.c * x);
        g.stamp_linearized(l, qdot, a0 * self.c, x);
        Ok(())
    }
    /// The across value (from the state, right at `t = 0` of UIC too).
    pub fn across(&self, v: &View<'_>) -> f64 {
        v.q(self.q.expect("set up"), 0) / self.c
    }
    /// Through variable into the terminal (`c·dx/dt`).
    pub fn through(&self, v: &View<'_>) -> f64 {
        v.qdot(self.q.expect("set up"), 0)
    }
    /// Stored energy `½·c·x²` (kinetic for inertia and mass; for a heat
    /// capacitor this is not an energy and the domain reports `c·T`).
    pub fn energy(&self, v: &View<'_>) -> f64 {
        let x = self.across(v);
        0.5 * self.c * x * x
    }
    /// The stored quantity `c·x`.
    pub fn content(&self, v: &View<'_>) -> f64 {
        v.q(self.q.expect("set up"), 0)
    }
}

/// `d(through)/dt = k·(x_a − x_b)`, the through variable an internal
/// unknown `y` (flux `λ = y/k`): the inductor's twin.
#[derive(Debug, Clone)]
pub struct ComplianceCore {
    /// Stiffness.
    pub k: f64,
    /// Initial through value with UIC.
    pub ic: Option<f64>,
    slots: Option<[Slot; 5]>,
    nodes: (Unknown, Unknown, Unknown),
    flux: Option<StateId>,
}

impl ComplianceCore {
    /// With stiffness `k`.
    pub fn new(k: f64, ic: Option<f64>) -> Self {
        ComplianceCore {
            k,
            ic,
            slots: None,
            nodes: (Unknown::GROUND, Unknown::GROUND, Unknown::GROUND),
            flux: None,
        }
    }
    /// Reserve.
    pub fn setup(&mut self, s: &mut Setup<'_>, abstol: f64) -> Result<(), BuildError> {
        let (a, b, j) = (s.terminal(0), s.terminal(1), s.internal(0));
        self.nodes = (a, b, j);
        self.slots = Some([s.slot(a, j), s.slot(b, j), s.slot(j, a), s.slot(j, b), s.slot(j, j)]);
        let lk = 1.0 / self.k;
        self.flux = Some(s.linear_storage("deflection", abstol, &[(j, lk)], &[(j, 1.0)]));
        Ok(())
    }
    /// Load: `x_a − x_b − d(y/k)/dt = 0` on the internal row.
    pub fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let s = self.slots.expect("set up");
        let (_, _, j) = self.nodes;
        let lk = 1.0 / self.k;
        let y = match (l.mode(), self.ic) {
            (rcfsim_core::component::Mode::InitUic, Some(ic)) => ic,
            _ => l.x(j),
        };
        let (d, a0) = l.integrate(self.flux.expect("set up"), lk * y);
        l.add_g(s[0], 1.0);
        l.add_g(s[1], -1.0);
        l.add_g(s[2], 1.0);
        l.add_g(s[3], -1.0);
        l.add_g(s[4], -a0 * lk);
        l.add_b(j, d - a0 * lk * y);
        Ok(())
    }
    /// Through variable (into the first terminal).
    pub fn through(&self, v: &View<'_>) -> f64 {
        v.x(self.nodes.2)
    }
    /// Across value.
    pub fn across(&self, v: &View<'_>) -> f64 {
        v.across(self.nodes.0, self.nodes.1)
    }
    /// Stored energy `½·y²/k`.
    pub fn energy(&self, v: &View<'_>) -> f64 {
        let y = self.through(v);
        0.5 * y * y / self.k
    }
}

/// An ideal through source: `value` leaves the first terminal's node and
/// enters the second's (SPICE's current-source convention).
#[derive(Debug, Clone)]
pub struct ThroughSourceCore {
    /// The value.
    pub value: f64,
    nodes: (Unknown, Unknown),
}

impl ThroughSourceCore {
    /// A constant source.
    pub fn new(value: f64) -> Self {
        ThroughSourceCore {
            value,
            nodes: (Unknown::GROUND, Unknown::GROUND),
        }
    }
    /// Reserve.
    pub fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        self.nodes = (s.terminal(0), s.terminal(1));
        Ok(())
    }
    /// Load.
    pub fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        through_source(l, self.nodes.0, self.nodes.1, self.value * l.source_factor());
        Ok(())
    }
    /// Power delivered into the system.
    pub fn supplied(&self, v: &View<'_>) -> f64 {
        self.value * v.across(self.nodes.1, self.nodes.0)
    }
    /// Across value.
    pub fn across(&self, v: &View<'_>) -> f64 {
        v.across(self.nodes.0, self.nodes.1)
    }
}

/// An ideal across source `x_a − x_b = value` with its through variable as
/// internal unknown.
#[derive(Debug, Clone)]
pub struct AcrossSourceCore {
    /// The value.
    pub value: f64,
    c: Option<AcrossConstraint>,
}

impl AcrossSourceCore {
    /// A constant source.
    pub fn new(value: f64) -> Self {
        AcrossSourceCore { value, c: None }
    }
    /// Reserve.
    pub fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        self.c = Some(AcrossConstraint::reserve(
            s,
            s.terminal(0),
            s.terminal(1),
            s.internal(0),
        ));
        Ok(())
    }
    /// Load.
    pub fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        self.c.expect("set up").stamp(l, self.value * l.source_factor());
        Ok(())
    }
    /// Through variable into the first terminal.
    pub fn through(&self, v: &View<'_>) -> f64 {
        v.x(self.c.expect("set up").j)
    }
    /// Power delivered into the system.
    pub fn supplied(&self, v: &View<'_>) -> f64 {
        let c = self.c.expect("set up");
        -v.across(c.a, c.b) * v.x(c.j)
    }
}

/// Declare a domain's element types on the shared cores. Each arm makes a
/// struct with a `pub const INFO`, `new`, `from_params` and its
/// `Component` implementation.
#[macro_export]
macro_rules! domain_element {
    // A conductance between two nodes.
    (conductor $T:ident, $tname:literal, $doc:literal, $terms:expr, param $p:literal [$aliases:expr] $unit:literal $pdoc:literal,
     energy $energy:literal, quantities $q:expr) => {
        #[doc = $doc]
        #[derive(Debug, Clone)]
        pub struct $T {
            name: String,
            core: $crate::generic::ConductorCore,
        }
        impl $T {
            /// Type description.
            pub const INFO: rcfsim_core::param::ComponentInfo = rcfsim_core::param::ComponentInfo {
                type_name: $tname,
                letter: None,
                doc: $doc,
                terminals: &$terms,
                params: &[
                    rcfsim_core::param::ParamSpec::new($p, $unit, rcfsim_core::param::Default::Required, $pdoc)
                        .aliases(&[$aliases])
                        .constraint(rcfsim_core::param::Constraint::Positive),
                ],
                quantities: &$q,
            };
            /// An element of the given coefficient.
            pub fn new(name: &str, value: f64) -> Result<Self, rcfsim_core::error::BuildError> {
                if !(value > 0.0 && value.is_finite()) {
                    return Err(rcfsim_core::error::BuildError::BadParameter {
                        component: name.into(),
                        param: $p.into(),
                        value,
                        expected: "a positive value".into(),
                    });
                }
                Ok($T {
                    name: name.into(),
                    core: $crate::generic::ConductorCore::new(value),
                })
            }
            /// From resolved parameters.
            pub fn from_params(
                name: &str,
                p: &rcfsim_core::param::ParamValues,
            ) -> Result<Self, rcfsim_core::error::BuildError> {
                Self::new(name, p.get($p))
            }
        }
        impl rcfsim_core::Component for $T {
            fn name(&self) -> &str {
                &self.name
            }
            fn type_name(&self) -> &'static str {
                $tname
            }
            fn terminals(&self) -> &[rcfsim_core::component::TerminalDecl] {
                &$terms
            }
            fn setup(
                &mut self,
                s: &mut rcfsim_core::component::Setup<'_>,
            ) -> Result<(), rcfsim_core::error::BuildError> {
                self.core.setup(s)
            }
            fn load(
                &mut self,
                l: &mut rcfsim_core::component::Load<'_>,
            ) -> Result<(), rcfsim_core::error::ComponentError> {
                self.core.load(l)
            }
            fn needs_rhs_load(&self) -> bool {
                false
            }
            fn quantities(&self) -> &[rcfsim_core::component::QuantityDecl] {
                &$q
            }
            fn quantity(&self, k: usize, v: &rcfsim_core::component::View<'_>) -> f64 {
                match k {
                    0 => self.core.through(v),
                    1 => self.core.across(v),
                    _ => self.core.dissipated(v),
                }
            }
            fn dissipated_power(&self, v: &rcfsim_core::component::View<'_>) -> f64 {
                // A thermal conductor's G·ΔT² is not a power either.
                if $energy {
                    self.core.dissipated(v)
                } else {
                    0.0
                }
            }
            fn params(&self) -> Vec<(&'static str, f64)> {
                vec![($p, self.core.g)]
            }
        }
    };
    // A storage from one node to the reference.
    (storage $T:ident, $tname:literal, $doc:literal, $terms:expr, param $p:literal $unit:literal $pdoc:literal,
     ic $icunit:literal $icdoc:literal, state $state:literal $abstol:expr, energy $is_energy:literal, quantities $q:expr) => {
        #[doc = $doc]
        #[derive(Debug, Clone)]
        pub struct $T {
            name: String,
            core: $crate::generic::StorageCore,
        }
        impl $T {
            /// Type description.
            pub const INFO: rcfsim_core::param::ComponentInfo = rcfsim_core::param::ComponentInfo {
                type_name: $tname,
                letter: None,
                doc: $doc,
                terminals: &$terms,
                params: &[
                    rcfsim_core::param::ParamSpec::new($p, $unit, rcfsim_core::param::Default::Required, $pdoc)
                        .constraint(rcfsim_core::param::Constraint::Positive),
                    rcfsim_core::param::ParamSpec::new("ic", $icunit, rcfsim_core::param::Default::Unset, $icdoc),
                ],
                quantities: &$q,
            };
            /// An element of capacity `value` and optional initial value.
            pub fn new(name: &str, value: f64, ic: Option<f64>) -> Result<Self, rcfsim_core::error::BuildError> {
                if !(value > 0.0 && value.is_finite()) {
                    return Err(rcfsim_core::error::BuildError::BadParameter {
                        component: name.into(),
                        param: $p.into(),
                        value,
                        expected: "a positive value".into(),
                    });
                }
                Ok($T {
                    name: name.into(),
                    core: $crate::generic::StorageCore::new(value, ic),
                })
            }
            /// From resolved parameters.
            pub fn from_params(
                name: &str,
                p: &rcfsim_core::param::ParamValues,
            ) -> Result<Self, rcfsim_core::error::BuildError> {
                Self::new(name, p.get($p), p.opt("ic"))
            }
        }
        impl rcfsim_core::Component for $T {
            fn name(&self) -> &str {
                &self.name
            }
            fn type_name(&self) -> &'static str {
                $tname
            }
            fn terminals(&self) -> &[rcfsim_core::component::TerminalDecl] {
                &$terms
            }
            fn topology(&self) -> Vec<rcfsim_core::component::Branch> {
                vec![rcfsim_core::component::Branch::new(
                    0,
                    rcfsim_core::component::Branch::REFERENCE,
                    rcfsim_core::component::BranchKind::Capacitive,
                )]
            }
            fn setup(
                &mut self,
                s: &mut rcfsim_core::component::Setup<'_>,
            ) -> Result<(), rcfsim_core::error::BuildError> {
                self.core.setup(s, $state, $abstol)
            }
            fn load(
                &mut self,
                l: &mut rcfsim_core::component::Load<'_>,
            ) -> Result<(), rcfsim_core::error::ComponentError> {
                self.core.load(l)
            }
            fn needs_rhs_load(&self) -> bool {
                false
            }
            fn quantities(&self) -> &[rcfsim_core::component::QuantityDecl] {
                &$q
            }
            fn quantity(&self, k: usize, v: &rcfsim_core::component::View<'_>) -> f64 {
                match k {
                    0 => self.core.across(v),
                    1 => self.core.through(v),
                    _ => {
                        if $is_energy {
                            self.core.energy(v)
                        } else {
                            self.core.content(v)
                        }
                    }
                }
            }
            fn stored_energy(&self, v: &rcfsim_core::component::View<'_>) -> f64 {
                if $is_energy {
                    self.core.energy(v)
                } else {
                    0.0
                }
            }
            fn params(&self) -> Vec<(&'static str, f64)> {
                vec![($p, self.core.c)]
            }
        }
    };
    // A compliance (spring) between two nodes.
    (compliance $T:ident, $tname:literal, $doc:literal, $terms:expr, $internal:expr, param $p:literal $unit:literal $pdoc:literal,
     ic $icunit:literal $icdoc:literal, abstol $abstol:expr, quantities $q:expr) => {
        #[doc = $doc]
        #[derive(Debug, Clone)]
        pub struct $T {
            name: String,
            core: $crate::generic::ComplianceCore,
        }
        impl $T {
            /// Type description.
            pub const INFO: rcfsim_core::param::ComponentInfo = rcfsim_core::param::ComponentInfo {
                type_name: $tname,
                letter: None,
                doc: $doc,
                terminals: &$terms,
                params: &[
                    rcfsim_core::param::ParamSpec::new($p, $unit, rcfsim_core::param::Default::Required, $pdoc)
                        .constraint(rcfsim_core::param::Constraint::Positive),
                    rcfsim_core::param::ParamSpec::new("ic", $icunit, rcfsim_core::param::Default::Unset, $icdoc),
                ],
                quantities: &$q,
            };
            /// A spring of stiffness `k` and optional initial through value.
            pub fn new(name: &str, k: f64, ic: Option<f64>) -> Result<Self, rcfsim_core::error::BuildError> {
                if !(k > 0.0 && k.is_finite()) {
                    return Err(rcfsim_core::error::BuildError::BadParameter {
                        component: name.into(),
                        param: $p.into(),
                        value: k,
                        expected: "a positive stiffness".into(),
                    });
                }
                Ok($T {
                    name: name.into(),
                    core: $crate::generic::ComplianceCore::new(k, ic),
                })
            }
            /// From resolved parameters.
            pub fn from_params(
                name: &str,
                p: &rcfsim_core::param::ParamValues,
            ) -> Result<Self, rcfsim_core::error::BuildError> {
                Self::new(name, p.get($p), p.opt("ic"))
            }
        }
        impl rcfsim_core::Component for $T {
            fn name(&self) -> &str {
                &self.name
            }
            fn type_name(&self) -> &'static str {
                $tname
            }
            fn terminals(&self) -> &[rcfsim_core::component::TerminalDecl] {
                &$terms
            }
            fn internals(&self) -> &[rcfsim_core::component::InternalDecl] {
                &$internal
            }
            fn topology(&self) -> Vec<rcfsim_core::component::Branch> {
                vec![rcfsim_core::component::Branch::new(
                    0,
                    1,
                    rcfsim_core::component::BranchKind::Inductive,
                )]
            }
            fn setup(
                &mut self,
                s: &mut rcfsim_core::component::Setup<'_>,
            ) -> Result<(), rcfsim_core::error::BuildError> {
                self.core.setup(s, $abstol)
            }
            fn load(
                &mut self,
                l: &mut rcfsim_core::component::Load<'_>,
            ) -> Result<(), rcfsim_core::error::ComponentError> {
                self.core.load(l)
            }
            fn needs_rhs_load(&self) -> bool {
                false
            }
            fn quantities(&self) -> &[rcfsim_core::component::QuantityDecl] {
                &$q
            }
            fn quantity(&self, k: usize, v: &rcfsim_core::component::View<'_>) -> f64 {
                match k {
                    0 => self.core.through(v),
                    1 => self.core.across(v),
                    _ => self.core.energy(v),
                }
            }
            fn stored_energy(&self, v: &rcfsim_core::component::View<'_>) -> f64 {
                self.core.energy(v)
            }
            fn params(&self) -> Vec<(&'static str, f64)> {
                vec![($p, self.core.k)]
            }
        }
    };
    // An ideal through source (constant).
    (through_source $T:ident, $tname:literal, $doc:literal, $terms:expr, $unit:literal, energy $energy:literal, quantities $q:expr) => {
        #[doc = $doc]
        #[derive(Debug, Clone)]
        pub struct $T {
            name: String,
            core: $crate::generic::ThroughSourceCore,
        }
        impl $T {
            /// Type description.
            pub const INFO: rcfsim_core::param::ComponentInfo = rcfsim_core::param::ComponentInfo {
                type_name: $tname,
                letter: None,
                doc: $doc,
                terminals: &$terms,
                params: &[rcfsim_core::param::ParamSpec::new(
                    "value",
                    $unit,
                    rcfsim_core::param::Default::Required,
                    "the through value, leaving the first node and entering the second",
                )],
                quantities: &$q,
            };
            /// A constant source.
            pub fn new(name: &str, value: f64) -> Self {
                $T {
                    name: name.into(),
                    core: $crate::generic::ThroughSourceCore::new(value),
                }
            }
            /// From resolved parameters.
            pub fn from_params(
                name: &str,
                p: &rcfsim_core::param::ParamValues,
            ) -> Result<Self, rcfsim_core::error::BuildError> {
                Ok(Self::new(name, p.get("value")))
            }
        }
        impl rcfsim_core::Component for $T {
            fn name(&self) -> &str {
                &self.name
            }
            fn type_name(&self) -> &'static str {
                $tname
            }
            fn terminals(&self) -> &[rcfsim_core::component::TerminalDecl] {
                &$terms
            }
            fn topology(&self) -> Vec<rcfsim_core::component::Branch> {
                vec![rcfsim_core::component::Branch::new(
                    0,
                    1,
                    rcfsim_core::component::BranchKind::ThroughSource,
                )]
            }
            fn setup(
                &mut self,
                s: &mut rcfsim_core::component::Setup<'_>,
            ) -> Result<(), rcfsim_core::error::BuildError> {
                self.core.setup(s)
            }
            fn load(
                &mut self,
                l: &mut rcfsim_core::component::Load<'_>,
            ) -> Result<(), rcfsim_core::error::ComponentError> {
                self.core.load(l)
            }
            fn quantities(&self) -> &[rcfsim_core::component::QuantityDecl] {
                &$q
            }
            fn quantity(&self, k: usize, v: &rcfsim_core::component::View<'_>) -> f64 {
                match k {
                    0 => self.core.value,
                    1 => self.core.across(v),
                    _ => self.core.supplied(v),
                }
            }
            fn supplied_power(&self, v: &rcfsim_core::component::View<'_>) -> f64 {
                // A thermal source's across × through is K·W, not a power:
                // such domains stay out of the energy ledger.
                if $energy {
                    self.core.supplied(v)
                } else {
                    0.0
                }
            }
        }
    };
    // An ideal across source (constant).
    (across_source $T:ident, $tname:literal, $doc:literal, $terms:expr, $internal:expr, $unit:literal, energy $energy:literal, quantities $q:expr) => {
        #[doc = $doc]
        #[derive(Debug, Clone)]
        pub struct $T {
            name: String,
            core: $crate::generic::AcrossSourceCore,
        }
        impl $T {
            /// Type description.
            pub const INFO: rcfsim_core::param::ComponentInfo = rcfsim_core::param::ComponentInfo {
                type_name: $tname,
                letter: None,
                doc: $doc,
                terminals: &$terms,
                params: &[rcfsim_core::param::ParamSpec::new(
                    "value",
                    $unit,
                    rcfsim_core::param::Default::Required,
                    "the across value of the first node against the second",
                )],
                quantities: &$q,
            };
            /// A constant source.
            pub fn new(name: &str, value: f64) -> Self {
                $T {
                    name: name.into(),
                    core: $crate::generic::AcrossSourceCore::new(value),
                }
            }
            /// From resolved parameters.
            pub fn from_params(
                name: &str,
                p: &rcfsim_core::param::ParamValues,
            ) -> Result<Self, rcfsim_core::error::BuildError> {
                Ok(Self::new(name, p.get("value")))
            }
        }
        impl rcfsim_core::Component for $T {
            fn name(&self) -> &str {
                &self.name
            }
            fn type_name(&self) -> &'static str {
                $tname
            }
            fn terminals(&self) -> &[rcfsim_core::component::TerminalDecl] {
                &$terms
            }
            fn internals(&self) -> &[rcfsim_core::component::InternalDecl] {
                &$internal
            }
            fn topology(&self) -> Vec<rcfsim_core::component::Branch> {
                vec![rcfsim_core::component::Branch::new(
                    0,
                    1,
                    rcfsim_core::component::BranchKind::AcrossSource,
                )]
            }
            fn setup(
                &mut self,
                s: &mut rcfsim_core::component::Setup<'_>,
            ) -> Result<(), rcfsim_core::error::BuildError> {
                self.core.setup(s)
            }
            fn load(
                &mut self,
                l: &mut rcfsim_core::component::Load<'_>,
            ) -> Result<(), rcfsim_core::error::ComponentError> {
                self.core.load(l)
            }
            fn quantities(&self) -> &[rcfsim_core::component::QuantityDecl] {
                &$q
            }
            fn quantity(&self, k: usize, v: &rcfsim_core::component::View<'_>) -> f64 {
                match k {
                    0 => self.core.through(v),
                    1 => self.core.value,
                    _ => self.core.supplied(v),
                }
            }
            fn supplied_power(&self, v: &rcfsim_core::component::View<'_>) -> f64 {
                // A thermal source's across × through is K·W, not a power:
                // such domains stay out of the energy ledger.
                if $energy {
                    self.core.supplied(v)
                } else {
                    0.0
                }
            }
        }
    };
}

/// An efficiency lost in the direction the power flows, with that direction
/// as a discrete state: the lossy gear and the ideal DC/DC share it. The
/// through variable on the output side is scaled by [`factor`](Self::factor):
/// `η` while power enters at the input, `1/η` while it enters at the output.
#[derive(Debug, Clone, Copy)]
pub struct DirectedEfficiency {
    /// The efficiency.
    pub eta: f64,
    forward: bool,
}

impl DirectedEfficiency {
    /// Starting in the forward direction.
    pub fn new(eta: f64) -> Self {
        DirectedEfficiency { eta, forward: true }
    }
    /// `η` forward, `1/η` in reverse.
    pub fn factor(&self) -> f64 {
        if self.forward {
            self.eta
        } else {
            1.0 / self.eta
        }
    }
    /// True when there is a loss, so direction changes matter.
    pub fn is_lossy(&self) -> bool {
        self.eta < 1.0
    }
    /// The time within the step at which the input power goes from `p0` to
    /// `p1` through zero against the present direction, if it does.
    pub fn event_time(&self, v: &View<'_>, p0: f64, p1: f64) -> Option<f64> {
        if p1 == 0.0 || (p1 > 0.0) == self.forward {
            return None;
        }
        Some(v.crossing_time(p0, p1, 0.0))
    }
    /// Take the direction of input power `p`; true if it changed.
    pub fn update(&mut self, p: f64) -> bool {
        if p != 0.0 && (p > 0.0) != self.forward {
            self.forward = p > 0.0;
            true
        } else {
            false
        }
    }
}

// ---------------------------------------------------------------------------

/// A heat port: the component's losses flow out of its thermal terminal
/// into the thermal node (Modelica's `HeatPort` of a conditional heat
/// port). With `loss(x)` a function of `N` unknowns, the port's row gets
/// the through variable `−loss` (heat leaves the component), linearised:
/// `G[h, xₖ] = −∂loss/∂xₖ`, `b = G·x₀ + loss(x₀)`. Shared by the machines
/// and the converters; a component without the optional terminal has no
/// port and this does nothing.
#[derive(Debug, Clone, Copy)]
pub struct HeatPort<const N: usize> {
    /// Whether the component was given its heat terminal.
    wanted: bool,
    node: Option<Unknown>,
    slots: Option<[Slot; N]>,
}

impl<const N: usize> Default for HeatPort<N> {
    fn default() -> Self {
        HeatPort {
            wanted: false,
            node: None,
            slots: None,
        }
    }
}

impl<const N: usize> HeatPort<N> {
    /// Connect the port or not (the optional heat terminal given or not).
    pub fn set_wanted(&mut self, on: bool) {
        self.wanted = on;
    }
    /// Whether the heat terminal is connected.
    pub fn is_wanted(&self) -> bool {
        self.wanted
    }
    /// Reserve the port's row against the unknowns the losses depend on;
    /// `terminal` is the thermal terminal's index, used when the port is
    /// wanted.
    pub fn setup(&mut self, s: &mut Setup<'_>, terminal: usize, deps: [Unknown; N]) {
        if !self.wanted {
            return;
        }
        let h = s.terminal(terminal);
        self.node = Some(h);
        self.slots = Some(deps.map(|u| s.slot(h, u)));
    }
    /// Load `loss(x₀)` and its gradient at `x0` (the values of the
    /// dependencies).
    pub fn load(&self, l: &mut Load<'_>, loss: f64, grad: [f64; N], x0: [f64; N]) {
        let (Some(h), Some(slots)) = (self.node, self.slots) else {
            return;
        };
        let mut gx = 0.0;
        for k in 0..N {
            l.add_g(slots[k], -grad[k]);
            gx -= grad[k] * x0[k];
        }
        l.add_b(h, gx + loss);
    }
}
