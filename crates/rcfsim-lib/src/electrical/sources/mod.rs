//! Independent sources with SPICE waveforms ([`Waveform`]).

mod waveform;

pub use waveform::Waveform;

use super::{IV, TWO_PIN};
use crate::generic::Pair;
use rcfsim_core::component::{Branch, BranchKind, Descriptor, Hooks, InternalDecl, Load, Setup, View};
use rcfsim_core::domain::{Domain, Nature};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::param::{ParamDefault, ParamSpec};
use rcfsim_core::stamp::{through_source, AcrossConstraint};
use rcfsim_core::Component;

static SRC_PARAMS: [ParamSpec; 1] = [ParamSpec::new(
    "dc",
    "V or A",
    ParamDefault::Value(0.0),
    "DC value (or a waveform)",
)];

/// Check a waveform for component `name` (its numbers depend on one
/// another, so the check is the waveform's, not the parameter table's).
fn checked(name: &str, wave: Waveform) -> Result<Waveform, BuildError> {
    wave.validate().map_err(|m| BuildError::Reference {
        component: name.into(),
        message: m,
    })?;
    Ok(wave)
}

// ---------------------------------------------------------------------------

/// Independent voltage source; its current is an internal unknown.
#[derive(Debug, Clone)]
pub struct VoltageSource {
    name: String,
    wave: Waveform,
}

static BRANCH: [InternalDecl; 1] = [InternalDecl::new("i", Nature::through(Domain::Electrical))];

impl VoltageSource {
    /// The descriptor (`V p n <waveform>` has SPICE's own syntax).
    pub const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "vsource",
        letter: Some('V'),
        doc: "independent voltage source: v(p) − v(n) = value(t); DC, PULSE, SIN, PWL, EXP",
        terminals: &TWO_PIN,
        internals: &BRANCH,
        params: &SRC_PARAMS,
        quantities: &IV,
    };
    /// A source with waveform `wave`.
    pub fn new(name: &str, wave: Waveform) -> Result<Self, BuildError> {
        Ok(VoltageSource {
            name: name.into(),
            wave: checked(name, wave)?,
        })
    }
    /// A DC source.
    pub fn dc(name: &str, v: f64) -> Result<Self, BuildError> {
        Self::new(name, Waveform::Dc(v))
    }
    /// The waveform.
    pub fn waveform(&self) -> &Waveform {
        &self.wave
    }
    /// The waveform's corners (none for DC).
    fn breakpoint(&self, t: f64) -> Option<f64> {
        self.wave.next_breakpoint(t)
    }
}

impl Component for VoltageSource {
    type Wiring = AcrossConstraint;
    const HOOKS: Hooks<Self> = Hooks {
        next_breakpoint: Some(Self::breakpoint),
        ..Hooks::NONE
    };
    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn topology(&self) -> Vec<Branch> {
        vec![Branch::new(0, 1, BranchKind::AcrossSource)]
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<AcrossConstraint, BuildError> {
        Ok(AcrossConstraint::reserve(
            s,
            s.terminal(0),
            s.terminal(1),
            s.internal(0),
        ))
    }
    fn load(&mut self, w: &AcrossConstraint, l: &mut Load<'_>) -> Result<(), ComponentError> {
        // v(p) − v(n) = value(t), scaled in source stepping.
        let v = self.wave.value(l.time()) * l.source_factor();
        w.stamp(l, v);
        Ok(())
    }
    fn quantity(&self, w: &AcrossConstraint, k: usize, v: &View<'_>) -> f64 {
        let (u, i) = (v.across(w.a, w.b), v.x(w.j));
        match k {
            0 => i,
            1 => u,
            _ => u * i,
        }
    }
    fn supplied_power(&self, w: &AcrossConstraint, v: &View<'_>) -> f64 {
        -self.quantity(w, 2, v)
    }
}

// ---------------------------------------------------------------------------

/// Independent current source: `value(t)` flows from `p` through the
/// source to `n`.
#[derive(Debug, Clone)]
pub struct CurrentSource {
    name: String,
    wave: Waveform,
}

impl CurrentSource {
    /// The descriptor (`I p n <waveform>` has SPICE's own syntax).
    pub const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "isource",
        letter: Some('I'),
        doc: "independent current source: value(t) flows from p through the source to n",
        terminals: &TWO_PIN,
        internals: &[],
        params: &SRC_PARAMS,
        quantities: &IV,
    };
    /// A source with waveform `wave`.
    pub fn new(name: &str, wave: Waveform) -> Result<Self, BuildError> {
        Ok(CurrentSource {
            name: name.into(),
            wave: checked(name, wave)?,
        })
    }
    /// A DC source.
    pub fn dc(name: &str, i: f64) -> Result<Self, BuildError> {
        Self::new(name, Waveform::Dc(i))
    }
    fn value_at(&self, t: f64) -> f64 {
        self.wave.value(t)
    }
    /// The waveform's corners (none for DC).
    fn breakpoint(&self, t: f64) -> Option<f64> {
        self.wave.next_breakpoint(t)
    }
}

impl Component for CurrentSource {
    type Wiring = Pair;
    const HOOKS: Hooks<Self> = Hooks {
        next_breakpoint: Some(Self::breakpoint),
        ..Hooks::NONE
    };
    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn topology(&self) -> Vec<Branch> {
        vec![Branch::new(0, 1, BranchKind::ThroughSource)]
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<Pair, BuildError> {
        Ok(Pair::setup(s))
    }
    fn load(&mut self, w: &Pair, l: &mut Load<'_>) -> Result<(), ComponentError> {
        // value(t) leaves p and enters n, scaled in source stepping.
        let i = self.value_at(l.time()) * l.source_factor();
        through_source(l, w.a, w.b, i);
        Ok(())
    }
    fn quantity(&self, w: &Pair, k: usize, v: &View<'_>) -> f64 {
        let (u, i) = (v.across(w.a, w.b), self.value_at(v.time()));
        match k {
            0 => i,
            1 => u,
            _ => u * i,
        }
    }
    fn supplied_power(&self, w: &Pair, v: &View<'_>) -> f64 {
        -self.quantity(w, 2, v)
    }
}
