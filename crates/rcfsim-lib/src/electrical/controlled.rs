//! Linear controlled sources: `E` (VCVS), `G` (VCCS), `F` (CCCS), `H`
//! (CCVS). `F` and `H` are controlled by the current of a named voltage
//! source (SPICE's convention), read from its branch unknown.

use super::{FOUR_PIN, TWO_PIN};
use rcfsim_core::component::{Branch, BranchKind, InternalDecl, Load, Setup, TerminalDecl};
use rcfsim_core::domain::{Domain, Nature};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::matrix::{Slot, Unknown};
use rcfsim_core::param::{ComponentInfo, Default, ParamSpec, ParamValues};
use rcfsim_core::Component;

static BRANCH: [InternalDecl; 1] = [InternalDecl {
    name: "i",
    nature: Nature::through(Domain::Electrical),
}];

static GAIN: [ParamSpec; 1] =
    [ParamSpec::new("gain", "1, S, A/A or V/A", Default::Required, "gain").aliases(&["value"])];

/// Find the branch current of voltage source `name`.
fn control_branch(s: &Setup<'_>, me: &str, name: &str) -> Result<Unknown, BuildError> {
    let o = s.component(name).ok_or_else(|| BuildError::Reference {
        component: me.into(),
        message: format!("no voltage source named '{name}' to sense the current of"),
    })?;
    if o.type_name != "vsource" || o.internals.is_empty() {
        return Err(BuildError::Reference {
            component: me.into(),
            message: format!("'{name}' is not a voltage source; current control needs one"),
        });
    }
    Ok(o.internals[0])
}

macro_rules! common {
    () => {
        fn name(&self) -> &str {
            &self.name
        }
        fn type_name(&self) -> &'static str {
            Self::INFO.type_name
        }
    };
}

/// `E`: `v(p) − v(n) = gain·(v(cp) − v(cn))`.
#[derive(Debug, Clone)]
pub struct Vcvs {
    name: String,
    gain: f64,
    slots: Option<[Slot; 6]>,
}

impl Vcvs {
    /// Type description.
    pub const INFO: ComponentInfo = ComponentInfo {
        type_name: "vcvs",
        letter: Some('E'),
        doc: "voltage-controlled voltage source: v(p,n) = gain·v(cp,cn)",
        terminals: &FOUR_PIN,
        params: &GAIN,
        quantities: &[],
    };
    /// From resolved parameters.
    pub fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Ok(Self::new(name, p.get("gain")))
    }
    /// A VCVS.
    pub fn new(name: &str, gain: f64) -> Self {
        Vcvs {
            name: name.into(),
            gain,
            slots: None,
        }
    }
}

impl Component for Vcvs {
    fn topology(&self) -> Vec<Branch> {
        vec![Branch::new(0, 1, BranchKind::AcrossSource)]
    }
    common!();
    fn terminals(&self) -> &[TerminalDecl] {
        &FOUR_PIN
    }
    fn internals(&self) -> &[InternalDecl] {
        &BRANCH
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        let (p, n, cp, cn, j) = (
            s.terminal(0),
            s.terminal(1),
            s.terminal(2),
            s.terminal(3),
            s.internal(0),
        );
        self.slots = Some([
            s.slot(p, j),
            s.slot(n, j),
            s.slot(j, p),
            s.slot(j, n),
            s.slot(j, cp),
            s.slot(j, cn),
        ]);
        Ok(())
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let s = self.slots.expect("set up");
        for (k, g) in [1.0, -1.0, 1.0, -1.0, -self.gain, self.gain].into_iter().enumerate() {
            l.add_g(s[k], g);
        }
        Ok(())
    }
}

/// `G`: a current `gm·(v(cp) − v(cn))` from `p` through the source to `n`.
#[derive(Debug, Clone)]
pub struct Vccs {
    name: String,
    gm: f64,
    slots: Option<[Slot; 4]>,
}

impl Vccs {
    /// Type description.
    pub const INFO: ComponentInfo = ComponentInfo {
        type_name: "vccs",
        letter: Some('G'),
        doc: "voltage-controlled current source: gain·v(cp,cn) flows from p through the source to n",
        terminals: &FOUR_PIN,
        params: &GAIN,
        quantities: &[],
    };
    /// From resolved parameters.
    pub fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Ok(Self::new(name, p.get("gain")))
    }
    /// A VCCS of transconductance `gm`.
    pub fn new(name: &str, gm: f64) -> Self {
        Vccs {
            name: name.into(),
            gm,
            slots: None,
        }
    }
}

impl Component for Vccs {
    fn topology(&self) -> Vec<Branch> {
        vec![Branch::new(0, 1, BranchKind::ThroughSource)]
    }
    common!();
    fn terminals(&self) -> &[TerminalDecl] {
        &FOUR_PIN
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        let (p, n, cp, cn) = (s.terminal(0), s.terminal(1), s.terminal(2), s.terminal(3));
        self.slots = Some([s.slot(p, cp), s.slot(p, cn), s.slot(n, cp), s.slot(n, cn)]);
        Ok(())
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let s = self.slots.expect("set up");
        let g = self.gm;
        for (k, v) in [g, -g, -g, g].into_iter().enumerate() {
            l.add_g(s[k], v);
        }
        Ok(())
    }
}

/// `F`: a current `gain·i(Vctl)` from `p` through the source to `n`.
#[derive(Debug, Clone)]
pub struct Cccs {
    name: String,
    control: String,
    gain: f64,
    slots: Option<[Slot; 2]>,
}

impl Cccs {
    /// Type description.
    pub const INFO: ComponentInfo = ComponentInfo {
        type_name: "cccs",
        letter: Some('F'),
        doc: "current-controlled current source (F p n VCTL gain): gain·i(VCTL) flows from p through the source to n",
        terminals: &TWO_PIN,
        params: &GAIN,
        quantities: &[],
    };
    /// A CCCS sensing voltage source `control`.
    pub fn new(name: &str, control: &str, gain: f64) -> Self {
        Cccs {
            name: name.into(),
            control: control.into(),
            gain,
            slots: None,
        }
    }
}

impl Component for Cccs {
    fn topology(&self) -> Vec<Branch> {
        vec![Branch::new(0, 1, BranchKind::ThroughSource)]
    }
    common!();
    fn terminals(&self) -> &[TerminalDecl] {
        &TWO_PIN
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        let jc = control_branch(s, &self.name, &self.control)?;
        self.slots = Some([s.slot(s.terminal(0), jc), s.slot(s.terminal(1), jc)]);
        Ok(())
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let s = self.slots.expect("set up");
        l.add_g(s[0], self.gain);
        l.add_g(s[1], -self.gain);
        Ok(())
    }
}

/// `H`: `v(p) − v(n) = gain·i(Vctl)`.
#[derive(Debug, Clone)]
pub struct Ccvs {
    name: String,
    control: String,
    gain: f64,
    slots: Option<[Slot; 5]>,
}

impl Ccvs {
    /// Type description.
    pub const INFO: ComponentInfo = ComponentInfo {
        type_name: "ccvs",
        letter: Some('H'),
        doc: "current-controlled voltage source (H p n VCTL gain): v(p,n) = gain·i(VCTL)",
        terminals: &TWO_PIN,
        params: &GAIN,
        quantities: &[],
    };
    /// A CCVS sensing voltage source `control`.
    pub fn new(name: &str, control: &str, gain: f64) -> Self {
        Ccvs {
            name: name.into(),
            control: control.into(),
            gain,
            slots: None,
        }
    }
}

impl Component for Ccvs {
    fn topology(&self) -> Vec<Branch> {
        vec![Branch::new(0, 1, BranchKind::AcrossSource)]
    }
    common!();
    fn terminals(&self) -> &[TerminalDecl] {
        &TWO_PIN
    }
    fn internals(&self) -> &[InternalDecl] {
        &BRANCH
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        let jc = control_branch(s, &self.name, &self.control)?;
        let (p, n, j) = (s.terminal(0), s.terminal(1), s.internal(0));
        self.slots = Some([s.slot(p, j), s.slot(n, j), s.slot(j, p), s.slot(j, n), s.slot(j, jc)]);
        Ok(())
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let s = self.slots.expect("set up");
        for (k, g) in [1.0, -1.0, 1.0, -1.0, -self.gain].into_iter().enumerate() {
            l.add_g(s[k], g);
        }
        Ok(())
    }
}
