//! Linear controlled sources: `E` (VCVS), `G` (VCCS), `F` (CCCS), `H`
//! (CCVS). `F` and `H` are controlled by the current of a named voltage
//! source (SPICE's convention), read from its branch unknown.

use super::sources::VoltageSource;
use super::{FOUR_PIN, TWO_PIN};
use rcfsim_core::component::{Branch, BranchKind, Descriptor, FromParams, InternalDecl, Load, Setup};
use rcfsim_core::domain::{Domain, Nature};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::matrix::{Slot, Unknown};
use rcfsim_core::param::{ParamDefault, ParamSpec, ParamValues};
use rcfsim_core::Component;

static BRANCH: [InternalDecl; 1] = [InternalDecl::new("i", Nature::through(Domain::Electrical))];

static GAIN: [ParamSpec; 1] =
    [ParamSpec::new("gain", "1, S, A/A or V/A", ParamDefault::Required, "gain").aliases(&["value"])];

/// The branch current of voltage source `name`, which component `me`
/// senses: found by name, and a voltage source by its type.
fn control_branch(s: &Setup<'_>, me: &str, name: &str) -> Result<Unknown, BuildError> {
    let o = s.component(name).ok_or_else(|| BuildError::Reference {
        component: me.into(),
        message: format!("no voltage source named '{name}' to sense the current of"),
    })?;
    if o.get::<VoltageSource>().is_none() {
        return Err(BuildError::Reference {
            component: me.into(),
            message: format!("'{name}' is not a voltage source; current control needs one"),
        });
    }
    // A voltage source's one internal unknown is its current.
    Ok(o.internals[0])
}

/// Add `values[k]` to `slots[k]`, in order.
fn add_all<const N: usize>(l: &mut Load<'_>, slots: &[Slot; N], values: [f64; N]) {
    for (k, g) in values.into_iter().enumerate() {
        l.add_g(slots[k], g);
    }
}

// ---------------------------------------------------------------------------

/// `E`: `v(p) − v(n) = gain·(v(cp) − v(cn))`.
#[derive(Debug, Clone)]
pub struct Vcvs {
    name: String,
    gain: f64,
}

/// The wiring of a [`Vcvs`].
#[derive(Debug, Clone, Copy)]
pub struct VcvsWiring {
    /// `(p, j)`, `(n, j)`, `(j, p)`, `(j, n)`, `(j, cp)`, `(j, cn)`, with
    /// `j` the output current.
    slots: [Slot; 6],
}

impl FromParams for Vcvs {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "vcvs",
        letter: Some('E'),
        doc: "voltage-controlled voltage source: v(p,n) = gain·v(cp,cn)",
        terminals: &FOUR_PIN,
        internals: &BRANCH,
        params: &GAIN,
        quantities: &[],
    };
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Ok(Self::new(name, p.get("gain")))
    }
}

impl Vcvs {
    /// A VCVS.
    pub fn new(name: &str, gain: f64) -> Self {
        Vcvs {
            name: name.into(),
            gain,
        }
    }
}

impl Component for Vcvs {
    type Wiring = VcvsWiring;
    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn topology(&self) -> Vec<Branch> {
        vec![Branch::new(0, 1, BranchKind::AcrossSource)]
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<VcvsWiring, BuildError> {
        let (p, n, cp, cn, j) = (
            s.terminal(0),
            s.terminal(1),
            s.terminal(2),
            s.terminal(3),
            s.internal(0),
        );
        Ok(VcvsWiring {
            slots: [
                s.slot(p, j),
                s.slot(n, j),
                s.slot(j, p),
                s.slot(j, n),
                s.slot(j, cp),
                s.slot(j, cn),
            ],
        })
    }
    fn load(&mut self, w: &VcvsWiring, l: &mut Load<'_>) -> Result<(), ComponentError> {
        // j enters p and leaves n; its row: v(p) − v(n) − gain·v(cp, cn) = 0.
        add_all(l, &w.slots, [1.0, -1.0, 1.0, -1.0, -self.gain, self.gain]);
        Ok(())
    }
}

// ---------------------------------------------------------------------------

/// `G`: a current `gm·(v(cp) − v(cn))` from `p` through the source to `n`.
#[derive(Debug, Clone)]
pub struct Vccs {
    name: String,
    gm: f64,
}

/// The wiring of a [`Vccs`].
#[derive(Debug, Clone, Copy)]
pub struct VccsWiring {
    /// `(p, cp)`, `(p, cn)`, `(n, cp)`, `(n, cn)`.
    slots: [Slot; 4],
}

impl FromParams for Vccs {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "vccs",
        letter: Some('G'),
        doc: "voltage-controlled current source: gain·v(cp,cn) flows from p through the source to n",
        terminals: &FOUR_PIN,
        internals: &[],
        params: &GAIN,
        quantities: &[],
    };
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Ok(Self::new(name, p.get("gain")))
    }
}

impl Vccs {
    /// A VCCS of transconductance `gm`.
    pub fn new(name: &str, gm: f64) -> Self {
        Vccs { name: name.into(), gm }
    }
}

impl Component for Vccs {
    type Wiring = VccsWiring;
    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn topology(&self) -> Vec<Branch> {
        vec![Branch::new(0, 1, BranchKind::ThroughSource)]
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<VccsWiring, BuildError> {
        let (p, n, cp, cn) = (s.terminal(0), s.terminal(1), s.terminal(2), s.terminal(3));
        Ok(VccsWiring {
            slots: [s.slot(p, cp), s.slot(p, cn), s.slot(n, cp), s.slot(n, cn)],
        })
    }
    fn load(&mut self, w: &VccsWiring, l: &mut Load<'_>) -> Result<(), ComponentError> {
        // gm·v(cp, cn) leaves p's node (into the terminal) and enters n's.
        let g = self.gm;
        add_all(l, &w.slots, [g, -g, -g, g]);
        Ok(())
    }
}

// ---------------------------------------------------------------------------

/// `F`: a current `gain·i(Vctl)` from `p` through the source to `n`.
#[derive(Debug, Clone)]
pub struct Cccs {
    name: String,
    control: String,
    gain: f64,
}

/// The wiring of a [`Cccs`].
#[derive(Debug, Clone, Copy)]
pub struct CccsWiring {
    /// `(p, jc)`, `(n, jc)`, with `jc` the controlling source's current.
    slots: [Slot; 2],
}

impl Cccs {
    /// The descriptor (`F p n VCTL gain` has SPICE's own syntax).
    pub const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "cccs",
        letter: Some('F'),
        doc: "current-controlled current source (F p n VCTL gain): gain·i(VCTL) flows from p through the source to n",
        terminals: &TWO_PIN,
        internals: &[],
        params: &GAIN,
        quantities: &[],
    };
    /// A CCCS sensing voltage source `control`.
    pub fn new(name: &str, control: &str, gain: f64) -> Self {
        Cccs {
            name: name.into(),
            control: control.into(),
            gain,
        }
    }
}

impl Component for Cccs {
    type Wiring = CccsWiring;
    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn topology(&self) -> Vec<Branch> {
        vec![Branch::new(0, 1, BranchKind::ThroughSource)]
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<CccsWiring, BuildError> {
        let jc = control_branch(s, &self.name, &self.control)?;
        Ok(CccsWiring {
            slots: [s.slot(s.terminal(0), jc), s.slot(s.terminal(1), jc)],
        })
    }
    fn load(&mut self, w: &CccsWiring, l: &mut Load<'_>) -> Result<(), ComponentError> {
        l.add_g(w.slots[0], self.gain);
        l.add_g(w.slots[1], -self.gain);
        Ok(())
    }
}

// ---------------------------------------------------------------------------

/// `H`: `v(p) − v(n) = gain·i(Vctl)`.
#[derive(Debug, Clone)]
pub struct Ccvs {
    name: String,
    control: String,
    gain: f64,
}

/// The wiring of a [`Ccvs`].
#[derive(Debug, Clone, Copy)]
pub struct CcvsWiring {
    /// `(p, j)`, `(n, j)`, `(j, p)`, `(j, n)`, `(j, jc)`, with `j` the
    /// output current and `jc` the controlling source's.
    slots: [Slot; 5],
}

impl Ccvs {
    /// The descriptor (`H p n VCTL gain` has SPICE's own syntax).
    pub const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "ccvs",
        letter: Some('H'),
        doc: "current-controlled voltage source (H p n VCTL gain): v(p,n) = gain·i(VCTL)",
        terminals: &TWO_PIN,
        internals: &BRANCH,
        params: &GAIN,
        quantities: &[],
    };
    /// A CCVS sensing voltage source `control`.
    pub fn new(name: &str, control: &str, gain: f64) -> Self {
        Ccvs {
            name: name.into(),
            control: control.into(),
            gain,
        }
    }
}

impl Component for Ccvs {
    type Wiring = CcvsWiring;
    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn topology(&self) -> Vec<Branch> {
        vec![Branch::new(0, 1, BranchKind::AcrossSource)]
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<CcvsWiring, BuildError> {
        let jc = control_branch(s, &self.name, &self.control)?;
        let (p, n, j) = (s.terminal(0), s.terminal(1), s.internal(0));
        Ok(CcvsWiring {
            slots: [s.slot(p, j), s.slot(n, j), s.slot(j, p), s.slot(j, n), s.slot(j, jc)],
        })
    }
    fn load(&mut self, w: &CcvsWiring, l: &mut Load<'_>) -> Result<(), ComponentError> {
        // j enters p and leaves n; its row: v(p) − v(n) − gain·i(VCTL) = 0.
        add_all(l, &w.slots, [1.0, -1.0, 1.0, -1.0, -self.gain]);
        Ok(())
    }
}
