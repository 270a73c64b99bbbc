//! Elements shared by every physical domain, written once and declared per
//! domain by [`domain_element!`]: a conductance between two nodes (a
//! resistor's twin: damper, thermal conductor, convection), a storage to
//! the reference (a capacitor's twin: inertia, mass, heat capacitor), a
//! compliance whose through variable is its state (an inductor's twin:
//! torsional and translational springs), and ideal through and across
//! sources. The stamps are the shared ones of `rcfsim_core::stamp`; the
//! storage and compliance are linear storage elements
//! ([`Setup::linear_storage`](rcfsim_core::component::Setup::linear_storage)).

use rcfsim_core::component::{Load, Mode, Setup, View};
use rcfsim_core::integrate::StateId;
use rcfsim_core::matrix::{Slot, Unknown};
use rcfsim_core::stamp::{linearized_row, through_source, AcrossConstraint, Conductance};

/// `through = g·(x_a − x_b)`: resistor, damper, thermal conductor. Its
/// wiring is the [`Conductance`] stamp.
#[derive(Debug, Clone, Copy)]
pub struct ConductorCore {
    /// Conductance in the domain's units.
    pub g: f64,
}

impl ConductorCore {
    /// Reserve between terminals 0 and 1.
    pub fn setup(s: &mut Setup<'_>) -> Conductance {
        Conductance::reserve(s, s.terminal(0), s.terminal(1))
    }
    /// Load (constant `G`, nothing in `b`).
    #[inline]
    pub fn load(&self, w: &Conductance, l: &mut Load<'_>) {
        w.stamp(l, self.g);
    }
    /// Through variable into the first terminal.
    pub fn through(&self, w: &Conductance, v: &View<'_>) -> f64 {
        self.g * w.across_in(v)
    }
    /// Power dissipated, `g·u²`.
    pub fn dissipated(&self, w: &Conductance, v: &View<'_>) -> f64 {
        let u = w.across_in(v);
        self.g * u * u
    }
}

/// The wiring of a [`StorageCore`].
#[derive(Debug, Clone, Copy)]
pub struct Storage {
    /// The companion conductance between the terminals.
    pub g: Conductance,
    /// The stored quantity `q = c·(x_a − x_b)`.
    pub q: StateId,
}

/// `through = c·d(x_a − x_b)/dt`: capacitor, inertia, mass, heat capacitor
/// (the last three against the reference, `b` = ground). A linear storage
/// element: with the factorisation reused, the core adds its history
/// current itself.
#[derive(Debug, Clone, Copy)]
pub struct StorageCore {
    /// Capacity (capacitance, inertia, mass, heat capacity).
    pub c: f64,
    /// Initial across value with UIC.
    pub ic: Option<f64>,
}

impl StorageCore {
    /// Reserve between `a` and `b` (`abstol` of the state in its unit).
    pub fn setup(&self, s: &mut Setup<'_>, a: Unknown, b: Unknown, name: &'static str, abstol: f64) -> Storage {
        let g = Conductance::reserve(s, a, b);
        let q = s.linear_storage(name, abstol, &[(a, self.c), (b, -self.c)], &[(a, -1.0), (b, 1.0)]);
        Storage { g, q }
    }
    /// Load: `i = q̇(x)` linearised, `G = a₀·c`, `b = a₀·c·x − q̇`.
    pub fn load(&self, w: &Storage, l: &mut Load<'_>) {
        let x = match (l.mode(), self.ic) {
            (Mode::InitUic, Some(ic)) => ic,
            _ => w.g.across(l),
        };
        let (qdot, a0) = l.integrate(w.q, self.c * x);
        w.g.stamp_linearized(l, qdot, a0 * self.c, x);
    }
    /// The across value (from the state, right at `t = 0` of UIC too).
    pub fn across(&self, w: &Storage, v: &View<'_>) -> f64 {
        v.q(w.q, 0) / self.c
    }
    /// Through variable into the first terminal (`c·dx/dt`).
    pub fn through(&self, w: &Storage, v: &View<'_>) -> f64 {
        v.qdot(w.q, 0)
    }
    /// Stored energy `½·c·x²` (kinetic for inertia and mass; for a heat
    /// capacitor this is not an energy and the domain reports `c·T`).
    pub fn energy(&self, w: &Storage, v: &View<'_>) -> f64 {
        let x = self.across(w, v);
        0.5 * self.c * x * x
    }
    /// The stored quantity `c·x`.
    pub fn content(&self, w: &Storage, v: &View<'_>) -> f64 {
        v.q(w.q, 0)
    }
}

/// The wiring of a [`ComplianceCore`].
#[derive(Debug, Clone, Copy)]
pub struct Compliance {
    /// First terminal.
    pub a: Unknown,
    /// Second terminal.
    pub b: Unknown,
    /// The through variable, an internal unknown.
    pub j: Unknown,
    /// `(a, j)`, `(b, j)`, `(j, a)`, `(j, b)`, `(j, j)`.
    slots: [Slot; 5],
    /// `λ = l·j`.
    pub flux: StateId,
}

/// `x_a − x_b = d(l·y)/dt` with the through variable `y` an internal
/// unknown: an inductor (`l` = L) or a spring (`l` = 1/k, its compliance).
#[derive(Debug, Clone, Copy)]
pub struct ComplianceCore {
    /// Inductance or compliance.
    pub l: f64,
    /// Initial through value with UIC.
    pub ic: Option<f64>,
}

impl ComplianceCore {
    /// Reserve between terminals 0 and 1, with internal 0 as the through
    /// variable.
    pub fn setup(&self, s: &mut Setup<'_>, name: &'static str, abstol: f64) -> Compliance {
        let (a, b, j) = (s.terminal(0), s.terminal(1), s.internal(0));
        let slots = [s.slot(a, j), s.slot(b, j), s.slot(j, a), s.slot(j, b), s.slot(j, j)];
        let flux = s.linear_storage(name, abstol, &[(j, self.l)], &[(j, 1.0)]);
        Compliance { a, b, j, slots, flux }
    }
    /// Load: the through variable enters a and leaves b; on its own row
    /// `x_a − x_b − λ̇ = 0`, `λ̇ ≈ λ̇₀ + a₀·l·(y − y₀)`.
    pub fn load(&self, w: &Compliance, l: &mut Load<'_>) {
        let s = w.slots;
        let y = match (l.mode(), self.ic) {
            (Mode::InitUic, Some(ic)) => ic,
            _ => l.x(w.j),
        };
        let (d, a0) = l.integrate(w.flux, self.l * y);
        l.add_g(s[0], 1.0);
        l.add_g(s[1], -1.0);
        l.add_g(s[2], 1.0);
        l.add_g(s[3], -1.0);
        l.add_g(s[4], -a0 * self.l);
        l.add_b(w.j, d - a0 * self.l * y);
    }
    /// Through variable (into the first terminal).
    pub fn through(w: &Compliance, v: &View<'_>) -> f64 {
        v.x(w.j)
    }
    /// Across value.
    pub fn across(w: &Compliance, v: &View<'_>) -> f64 {
        v.across(w.a, w.b)
    }
}

/// The two terminals of a through source.
#[derive(Debug, Clone, Copy)]
pub struct Pair {
    /// First terminal.
    pub a: Unknown,
    /// Second terminal.
    pub b: Unknown,
}

impl Pair {
    /// Terminals 0 and 1.
    pub fn setup(s: &Setup<'_>) -> Pair {
        Pair {
            a: s.terminal(0),
            b: s.terminal(1),
        }
    }
}

/// An ideal through source: `value` leaves the first terminal's node and
/// enters the second's (SPICE's current-source convention).
#[derive(Debug, Clone, Copy)]
pub struct ThroughSourceCore {
    /// The value.
    pub value: f64,
}

impl ThroughSourceCore {
    /// Load.
    pub fn load(&self, w: &Pair, l: &mut Load<'_>) {
        through_source(l, w.a, w.b, self.value * l.source_factor());
    }
    /// Power delivered into the system.
    pub fn supplied(&self, w: &Pair, v: &View<'_>) -> f64 {
        self.value * v.across(w.b, w.a)
    }
    /// Across value.
    pub fn across(w: &Pair, v: &View<'_>) -> f64 {
        v.across(w.a, w.b)
    }
}

/// An ideal across source `x_a − x_b = value` with its through variable as
/// internal unknown; its wiring is the [`AcrossConstraint`] stamp.
#[derive(Debug, Clone, Copy)]
pub struct AcrossSourceCore {
    /// The value.
    pub value: f64,
}

impl AcrossSourceCore {
    /// Reserve between terminals 0 and 1 with internal 0.
    pub fn setup(s: &mut Setup<'_>) -> AcrossConstraint {
        AcrossConstraint::reserve(s, s.terminal(0), s.terminal(1), s.internal(0))
    }
    /// Load.
    pub fn load(&self, w: &AcrossConstraint, l: &mut Load<'_>) {
        w.stamp(l, self.value * l.source_factor());
    }
    /// Through variable into the first terminal.
    pub fn through(w: &AcrossConstraint, v: &View<'_>) -> f64 {
        v.x(w.j)
    }
    /// Power delivered into the system.
    pub fn supplied(w: &AcrossConstraint, v: &View<'_>) -> f64 {
        -v.across(w.a, w.b) * v.x(w.j)
    }
}

/// Declare a domain's element types on the shared cores. Each arm makes a
/// struct with `new`, its [`FromParams`](rcfsim_core::component::FromParams)
/// (the descriptor) and its `Component` implementation.
#[macro_export]
macro_rules! domain_element {
    // The parts every arm shares: the struct, the descriptor, from_params.
    (@common $T:ident, $core:ty, $tname:literal, $doc:literal, $terms:expr, $internals:expr, $params:expr, $q:expr,
     |$n:ident, $p:ident| $build:expr) => {
        #[doc = $doc]
        #[derive(Debug, Clone)]
        pub struct $T {
            name: String,
            core: $core,
        }
        impl rcfsim_core::component::FromParams for $T {
            const DESCRIPTOR: &'static rcfsim_core::component::Descriptor = &rcfsim_core::component::Descriptor {
                type_name: $tname,
                letter: None,
                doc: $doc,
                terminals: &$terms,
                internals: &$internals,
                params: &$params,
                quantities: &$q,
            };
            fn from_params(
                $n: &str,
                $p: &rcfsim_core::param::ParamValues,
            ) -> Result<Self, rcfsim_core::error::BuildError> {
                $build
            }
        }
    };
    // A conductance between two nodes.
    (conductor $T:ident, $tname:literal, $doc:literal, $terms:expr,
     param $p:literal [$aliases:expr] $unit:literal $pdoc:literal,
     energy $energy:literal, quantities $q:expr) => {
        $crate::domain_element!(@common $T, $crate::generic::ConductorCore, $tname, $doc, $terms, [], [
            rcfsim_core::param::ParamSpec::new($p, $unit, rcfsim_core::param::ParamDefault::Required, $pdoc)
                .aliases(&[$aliases])
                .constraint(rcfsim_core::param::Constraint::Positive),
        ], $q, |name, p| Self::new(name, p.get($p)));
        impl $T {
            /// An element of the given coefficient.
            pub fn new(name: &str, value: f64) -> Result<Self, rcfsim_core::error::BuildError> {
                let g = rcfsim_core::param::check_param(
                    <Self as rcfsim_core::component::FromParams>::DESCRIPTOR.params,
                    name,
                    $p,
                    value,
                )?;
                Ok($T {
                    name: name.into(),
                    core: $crate::generic::ConductorCore { g },
                })
            }
        }
        impl rcfsim_core::Component for $T {
            type Wiring = rcfsim_core::stamp::Conductance;
            fn descriptor(&self) -> &'static rcfsim_core::component::Descriptor {
                <Self as rcfsim_core::component::FromParams>::DESCRIPTOR
            }
            fn name(&self) -> &str {
                &self.name
            }
            fn setup(
                &self,
                s: &mut rcfsim_core::component::Setup<'_>,
            ) -> Result<Self::Wiring, rcfsim_core::error::BuildError> {
                Ok($crate::generic::ConductorCore::setup(s))
            }
            fn load(
                &mut self,
                w: &Self::Wiring,
                l: &mut rcfsim_core::component::Load<'_>,
            ) -> Result<(), rcfsim_core::error::ComponentError> {
                self.core.load(w, l);
                Ok(())
            }
            fn needs_rhs_load(&self) -> bool {
                false
            }
            fn quantity(&self, w: &Self::Wiring, k: usize, v: &rcfsim_core::component::View<'_>) -> f64 {
                match k {
                    0 => self.core.through(w, v),
                    1 => w.across_in(v),
                    _ => self.core.dissipated(w, v),
                }
            }
            fn dissipated_power(&self, w: &Self::Wiring, v: &rcfsim_core::component::View<'_>) -> f64 {
                // A thermal conductor's G·ΔT² is not a power either.
                if $energy {
                    self.core.dissipated(w, v)
                } else {
                    0.0
                }
            }
        }
    };
    // A storage from one node to the reference.
    (storage $T:ident, $tname:literal, $doc:literal, $terms:expr, param $p:literal $unit:literal $pdoc:literal,
     ic $icunit:literal $icdoc:literal, state $state:literal $abstol:expr,
     energy $is_energy:literal, quantities $q:expr) => {
        $crate::domain_element!(@common $T, $crate::generic::StorageCore, $tname, $doc, $terms, [], [
            rcfsim_core::param::ParamSpec::new($p, $unit, rcfsim_core::param::ParamDefault::Required, $pdoc)
                .constraint(rcfsim_core::param::Constraint::Positive),
            rcfsim_core::param::ParamSpec::new("ic", $icunit, rcfsim_core::param::ParamDefault::Unset, $icdoc),
        ], $q, |name, p| Self::new(name, p.get($p), p.opt("ic")));
        impl $T {
            /// An element of capacity `value` and optional initial value.
            pub fn new(name: &str, value: f64, ic: Option<f64>) -> Result<Self, rcfsim_core::error::BuildError> {
                let c = rcfsim_core::param::check_param(
                    <Self as rcfsim_core::component::FromParams>::DESCRIPTOR.params,
                    name,
                    $p,
                    value,
                )?;
                let ic = rcfsim_core::param::check_opt(
                    <Self as rcfsim_core::component::FromParams>::DESCRIPTOR.params,
                    name,
                    "ic",
                    ic,
                )?;
                Ok($T {
                    name: name.into(),
                    core: $crate::generic::StorageCore { c, ic },
                })
            }
        }
        impl rcfsim_core::Component for $T {
            type Wiring = $crate::generic::Storage;
            fn descriptor(&self) -> &'static rcfsim_core::component::Descriptor {
                <Self as rcfsim_core::component::FromParams>::DESCRIPTOR
            }
            fn name(&self) -> &str {
                &self.name
            }
            fn topology(&self) -> Vec<rcfsim_core::component::Branch> {
                vec![rcfsim_core::component::Branch::new(
                    0,
                    rcfsim_core::component::Branch::REFERENCE,
                    rcfsim_core::component::BranchKind::Capacitive,
                )]
            }
            fn setup(
                &self,
                s: &mut rcfsim_core::component::Setup<'_>,
            ) -> Result<Self::Wiring, rcfsim_core::error::BuildError> {
                let a = s.terminal(0);
                Ok(self.core.setup(s, a, rcfsim_core::matrix::Unknown::GROUND, $state, $abstol))
            }
            fn load(
                &mut self,
                w: &Self::Wiring,
                l: &mut rcfsim_core::component::Load<'_>,
            ) -> Result<(), rcfsim_core::error::ComponentError> {
                self.core.load(w, l);
                Ok(())
            }
            fn needs_rhs_load(&self) -> bool {
                false
            }
            fn quantity(&self, w: &Self::Wiring, k: usize, v: &rcfsim_core::component::View<'_>) -> f64 {
                match k {
                    0 => self.core.across(w, v),
                    1 => self.core.through(w, v),
                    _ => {
                        if $is_energy {
                            self.core.energy(w, v)
                        } else {
                            self.core.content(w, v)
                        }
                    }
                }
            }
            fn stored_energy(&self, w: &Self::Wiring, v: &rcfsim_core::component::View<'_>) -> f64 {
                if $is_energy {
                    self.core.energy(w, v)
                } else {
                    0.0
                }
            }
        }
    };
    // A compliance (spring) between two nodes.
    (compliance $T:ident, $tname:literal, $doc:literal, $terms:expr, $internal:expr,
     param $p:literal $unit:literal $pdoc:literal,
     ic $icunit:literal $icdoc:literal, abstol $abstol:expr, quantities $q:expr) => {
        #[doc = $doc]
        #[derive(Debug, Clone)]
        pub struct $T {
            name: String,
            /// Stiffness.
            k: f64,
            core: $crate::generic::ComplianceCore,
        }
        impl rcfsim_core::component::FromParams for $T {
            const DESCRIPTOR: &'static rcfsim_core::component::Descriptor = &rcfsim_core::component::Descriptor {
                type_name: $tname,
                letter: None,
                doc: $doc,
                terminals: &$terms,
                internals: &$internal,
                params: &[
                    rcfsim_core::param::ParamSpec::new($p, $unit, rcfsim_core::param::ParamDefault::Required, $pdoc)
                        .constraint(rcfsim_core::param::Constraint::Positive),
                    rcfsim_core::param::ParamSpec::new("ic", $icunit, rcfsim_core::param::ParamDefault::Unset, $icdoc),
                ],
                quantities: &$q,
            };
            fn from_params(
                name: &str,
                p: &rcfsim_core::param::ParamValues,
            ) -> Result<Self, rcfsim_core::error::BuildError> {
                Self::new(name, p.get($p), p.opt("ic"))
            }
        }
        impl $T {
            /// A spring of stiffness `k` and optional initial through value.
            pub fn new(name: &str, k: f64, ic: Option<f64>) -> Result<Self, rcfsim_core::error::BuildError> {
                let k = rcfsim_core::param::check_param(
                    <Self as rcfsim_core::component::FromParams>::DESCRIPTOR.params,
                    name,
                    $p,
                    k,
                )?;
                let ic = rcfsim_core::param::check_opt(
                    <Self as rcfsim_core::component::FromParams>::DESCRIPTOR.params,
                    name,
                    "ic",
                    ic,
                )?;
                Ok($T {
                    name: name.into(),
                    k,
                    core: $crate::generic::ComplianceCore { l: 1.0 / k, ic },
                })
            }
        }
        impl rcfsim_core::Component for $T {
            type Wiring = $crate::generic::Compliance;
            fn descriptor(&self) -> &'static rcfsim_core::component::Descriptor {
                <Self as rcfsim_core::component::FromParams>::DESCRIPTOR
            }
            fn name(&self) -> &str {
                &self.name
            }
            fn topology(&self) -> Vec<rcfsim_core::component::Branch> {
                vec![rcfsim_core::component::Branch::new(
                    0,
                    1,
                    rcfsim_core::component::BranchKind::Inductive,
                )]
            }
            fn setup(
                &self,
                s: &mut rcfsim_core::component::Setup<'_>,
            ) -> Result<Self::Wiring, rcfsim_core::error::BuildError> {
                Ok(self.core.setup(s, "deflection", $abstol))
            }
            fn load(
                &mut self,
                w: &Self::Wiring,
                l: &mut rcfsim_core::component::Load<'_>,
            ) -> Result<(), rcfsim_core::error::ComponentError> {
                self.core.load(w, l);
                Ok(())
            }
            fn needs_rhs_load(&self) -> bool {
                false
            }
            fn quantity(&self, w: &Self::Wiring, k: usize, v: &rcfsim_core::component::View<'_>) -> f64 {
                match k {
                    0 => $crate::generic::ComplianceCore::through(w, v),
                    1 => $crate::generic::ComplianceCore::across(w, v),
                    _ => self.stored_energy(w, v),
                }
            }
            fn stored_energy(&self, w: &Self::Wiring, v: &rcfsim_core::component::View<'_>) -> f64 {
                // ½·y²/k.
                let y = $crate::generic::ComplianceCore::through(w, v);
                0.5 * y * y / self.k
            }
        }
    };
    // An ideal through source (constant).
    (through_source $T:ident, $tname:literal, $doc:literal, $terms:expr, $unit:literal,
     energy $energy:literal, quantities $q:expr) => {
        $crate::domain_element!(@common $T, $crate::generic::ThroughSourceCore, $tname, $doc, $terms, [], [
            rcfsim_core::param::ParamSpec::new(
                "value",
                $unit,
                rcfsim_core::param::ParamDefault::Required,
                "the through value, leaving the first node and entering the second",
            ),
        ], $q, |name, p| Ok(Self::new(name, p.get("value"))));
        impl $T {
            /// A constant source.
            pub fn new(name: &str, value: f64) -> Self {
                $T {
                    name: name.into(),
                    core: $crate::generic::ThroughSourceCore { value },
                }
            }
        }
        impl rcfsim_core::Component for $T {
            type Wiring = $crate::generic::Pair;
            fn descriptor(&self) -> &'static rcfsim_core::component::Descriptor {
                <Self as rcfsim_core::component::FromParams>::DESCRIPTOR
            }
            fn name(&self) -> &str {
                &self.name
            }
            fn topology(&self) -> Vec<rcfsim_core::component::Branch> {
                vec![rcfsim_core::component::Branch::new(
                    0,
                    1,
                    rcfsim_core::component::BranchKind::ThroughSource,
                )]
            }
            fn setup(
                &self,
                s: &mut rcfsim_core::component::Setup<'_>,
            ) -> Result<Self::Wiring, rcfsim_core::error::BuildError> {
                Ok($crate::generic::Pair::setup(s))
            }
            fn load(
                &mut self,
                w: &Self::Wiring,
                l: &mut rcfsim_core::component::Load<'_>,
            ) -> Result<(), rcfsim_core::error::ComponentError> {
                self.core.load(w, l);
                Ok(())
            }
            fn quantity(&self, w: &Self::Wiring, k: usize, v: &rcfsim_core::component::View<'_>) -> f64 {
                match k {
                    0 => self.core.value,
                    1 => $crate::generic::ThroughSourceCore::across(w, v),
                    _ => self.core.supplied(w, v),
                }
            }
            fn supplied_power(&self, w: &Self::Wiring, v: &rcfsim_core::component::View<'_>) -> f64 {
                // A thermal source's across × through is K·W, not a power:
                // such domains stay out of the energy ledger.
                if $energy {
                    self.core.supplied(w, v)
                } else {
                    0.0
                }
            }
        }
    };
    // An ideal across source (constant).
    (across_source $T:ident, $tname:literal, $doc:literal, $terms:expr, $internal:expr, $unit:literal,
     energy $energy:literal, quantities $q:expr) => {
        $crate::domain_element!(@common $T, $crate::generic::AcrossSourceCore, $tname, $doc, $terms, $internal, [
            rcfsim_core::param::ParamSpec::new(
                "value",
                $unit,
                rcfsim_core::param::ParamDefault::Required,
                "the across value of the first node against the second",
            ),
        ], $q, |name, p| Ok(Self::new(name, p.get("value"))));
        impl $T {
            /// A constant source.
            pub fn new(name: &str, value: f64) -> Self {
                $T {
                    name: name.into(),
                    core: $crate::generic::AcrossSourceCore { value },
                }
            }
        }
        impl rcfsim_core::Component for $T {
            type Wiring = rcfsim_core::stamp::AcrossConstraint;
            fn descriptor(&self) -> &'static rcfsim_core::component::Descriptor {
                <Self as rcfsim_core::component::FromParams>::DESCRIPTOR
            }
            fn name(&self) -> &str {
                &self.name
            }
            fn topology(&self) -> Vec<rcfsim_core::component::Branch> {
                vec![rcfsim_core::component::Branch::new(
                    0,
                    1,
                    rcfsim_core::component::BranchKind::AcrossSource,
                )]
            }
            fn setup(
                &self,
                s: &mut rcfsim_core::component::Setup<'_>,
            ) -> Result<Self::Wiring, rcfsim_core::error::BuildError> {
                Ok($crate::generic::AcrossSourceCore::setup(s))
            }
            fn load(
                &mut self,
                w: &Self::Wiring,
                l: &mut rcfsim_core::component::Load<'_>,
            ) -> Result<(), rcfsim_core::error::ComponentError> {
                self.core.load(w, l);
                Ok(())
            }
            fn quantity(&self, w: &Self::Wiring, k: usize, v: &rcfsim_core::component::View<'_>) -> f64 {
                match k {
                    0 => $crate::generic::AcrossSourceCore::through(w, v),
                    1 => self.core.value,
                    _ => $crate::generic::AcrossSourceCore::supplied(w, v),
                }
            }
            fn supplied_power(&self, w: &Self::Wiring, v: &rcfsim_core::component::View<'_>) -> f64 {
                // A thermal source's across × through is K·W, not a power:
                // such domains stay out of the energy ledger.
                if $energy {
                    $crate::generic::AcrossSourceCore::supplied(w, v)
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
/// port, the terminal named `heat`, present with `heat=1`). With `loss(x)`
/// a function of `N` unknowns, the port's row gets the through variable
/// `−loss` (heat leaves the component), linearised
/// ([`linearized_row`]): `G[h, xₖ] = −∂loss/∂xₖ`, `b = G·x₀ + loss(x₀)`.
/// Shared by the machines and the converters; it is the wiring of the
/// port, `None` when the terminal is absent.
#[derive(Debug, Clone, Copy)]
pub struct HeatPort<const N: usize> {
    node: Unknown,
    slots: [Slot; N],
}

impl<const N: usize> HeatPort<N> {
    /// The flag parameter that switches the heat terminal on.
    pub const FLAG: &'static str = "heat";

    /// Reserve the port's row against the unknowns the losses depend on,
    /// if the component has its `heat` terminal.
    pub fn setup(s: &mut Setup<'_>, deps: [Unknown; N]) -> Option<Self> {
        let h = s.port("heat")?;
        Some(HeatPort {
            node: h,
            slots: deps.map(|u| s.slot(h, u)),
        })
    }
    /// Load `loss(x₀)` and its gradient at `x0` (the values of the
    /// dependencies).
    pub fn load(&self, l: &mut Load<'_>, loss: f64, grad: [f64; N], x0: [f64; N]) {
        let terms: [(Slot, f64, f64); N] = std::array::from_fn(|k| (self.slots[k], -grad[k], x0[k]));
        linearized_row(l, self.node, -loss, &terms);
    }
}

/// `(sin α, cos α)`, exactly `(0, 1)` without the library call on the
/// level road most decks drive (a grade of 0 is the common case, and the
/// call was 6 % of the flagship's run).
#[inline]
pub fn sin_cos(alpha: f64) -> (f64, f64) {
    if alpha == 0.0 {
        (alpha, 1.0)
    } else {
        alpha.sin_cos()
    }
}
