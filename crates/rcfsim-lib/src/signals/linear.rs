//! Linear blocks: a gain, a weighted sum, an integrator, a first-order lag.

use super::{drives, Miso, Siso, T_MISO, T_SISO, Y};
use rcfsim_core::component::{Branch, Descriptor, FromParams, Load, Mode, Setup, View};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::integrate::StateId;
use rcfsim_core::param::{check_param, Constraint, ParamDefault, ParamSpec, ParamValues};
use rcfsim_core::Component;

/// `y = k·u`.
#[derive(Debug, Clone)]
pub struct Gain {
    name: String,
    k: f64,
}

impl FromParams for Gain {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "gain",
        letter: None,
        doc: "y = k·u",
        terminals: &T_SISO,
        internals: &[],
        params: &[ParamSpec::new("k", "1", ParamDefault::Required, "gain")],
        quantities: &Y,
    };
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Ok(Gain {
            name: name.into(),
            k: p.get("k"),
        })
    }
}

impl Gain {
    /// A gain.
    pub fn new(name: &str, k: f64) -> Result<Self, BuildError> {
        Ok(Gain {
            name: name.into(),
            k: check_param(Self::DESCRIPTOR.params, name, "k", k)?,
        })
    }
}

impl Component for Gain {
    type Wiring = Siso;
    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn topology(&self) -> Vec<Branch> {
        drives(1)
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<Siso, BuildError> {
        Ok(Siso::setup(s))
    }
    fn load(&mut self, w: &Siso, l: &mut Load<'_>) -> Result<(), ComponentError> {
        // y − k·u = 0.
        l.add_g(w.diag, 1.0);
        l.add_g(w.su, -self.k);
        Ok(())
    }
    fn needs_rhs_load(&self) -> bool {
        false
    }
    fn quantity(&self, w: &Siso, _k: usize, v: &View<'_>) -> f64 {
        w.output(v)
    }
}

// ---------------------------------------------------------------------------

/// `y = k1·u1 + k2·u2`.
#[derive(Debug, Clone)]
pub struct Sum {
    name: String,
    k1: f64,
    k2: f64,
}

impl FromParams for Sum {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "sum",
        letter: None,
        doc: "y = k1·u1 + k2·u2",
        terminals: &T_MISO,
        internals: &[],
        params: &[
            ParamSpec::new("k1", "1", ParamDefault::Value(1.0), "weight of u1"),
            ParamSpec::new(
                "k2",
                "1",
                ParamDefault::Value(1.0),
                "weight of u2 (−1 for a difference)",
            ),
        ],
        quantities: &Y,
    };
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Ok(Sum {
            name: name.into(),
            k1: p.get("k1"),
            k2: p.get("k2"),
        })
    }
}

impl Sum {
    /// A weighted sum of two inputs.
    pub fn new(name: &str, k1: f64, k2: f64) -> Result<Self, BuildError> {
        let check = |param: &str, v: f64| check_param(Self::DESCRIPTOR.params, name, param, v);
        Ok(Sum {
            name: name.into(),
            k1: check("k1", k1)?,
            k2: check("k2", k2)?,
        })
    }
}

impl Component for Sum {
    type Wiring = Miso;
    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn topology(&self) -> Vec<Branch> {
        drives(2)
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<Miso, BuildError> {
        Ok(Miso::setup(s))
    }
    fn load(&mut self, w: &Miso, l: &mut Load<'_>) -> Result<(), ComponentError> {
        // y − k1·u1 − k2·u2 = 0.
        l.add_g(w.diag, 1.0);
        l.add_g(w.su1, -self.k1);
        l.add_g(w.su2, -self.k2);
        Ok(())
    }
    fn needs_rhs_load(&self) -> bool {
        false
    }
    fn quantity(&self, w: &Miso, _k: usize, v: &View<'_>) -> f64 {
        w.output(v)
    }
}

// ---------------------------------------------------------------------------

/// The wiring of an [`Integrator`] or a [`FirstOrder`] lag: the output row
/// and the stored quantity (`y`, or `T·y`), a linear storage whose history
/// enters `y`'s row with −1.
#[derive(Debug, Clone, Copy)]
pub struct DynamicWiring {
    row: Siso,
    q: StateId,
}

impl DynamicWiring {
    /// The row, and the state `q = c·y`.
    fn setup(s: &mut Setup<'_>, c: f64) -> DynamicWiring {
        let row = Siso::setup(s);
        let q = s.linear_storage("output", 1e-12, &[(row.y, c)], &[(row.y, -1.0)]);
        DynamicWiring { row, q }
    }
}

/// `dy/dt = k·u`; `y = y0` at the operating point and at the start.
#[derive(Debug, Clone)]
pub struct Integrator {
    name: String,
    k: f64,
    y0: f64,
}

impl FromParams for Integrator {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "integrator",
        letter: None,
        doc: "dy/dt = k·u; y = y0 at the operating point and at the start",
        terminals: &T_SISO,
        internals: &[],
        params: &[
            ParamSpec::new("k", "1/s", ParamDefault::Value(1.0), "gain"),
            ParamSpec::new(
                "y0",
                "1",
                ParamDefault::Value(0.0),
                "initial output (also the operating point's)",
            ),
        ],
        quantities: &Y,
    };
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Ok(Integrator {
            name: name.into(),
            k: p.get("k"),
            y0: p.get("y0"),
        })
    }
}

impl Integrator {
    /// An integrator of gain `k` starting from `y0`.
    pub fn new(name: &str, k: f64, y0: f64) -> Result<Self, BuildError> {
        let check = |param: &str, v: f64| check_param(Self::DESCRIPTOR.params, name, param, v);
        Ok(Integrator {
            name: name.into(),
            k: check("k", k)?,
            y0: check("y0", y0)?,
        })
    }
}

impl Component for Integrator {
    type Wiring = DynamicWiring;
    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn topology(&self) -> Vec<Branch> {
        drives(1)
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<DynamicWiring, BuildError> {
        Ok(DynamicWiring::setup(s, 1.0))
    }
    fn load(&mut self, w: &DynamicWiring, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let (r, q) = (&w.row, w.q);
        match l.mode() {
            Mode::Dc | Mode::InitUic => {
                // y = y0: the integrator holds its initial output.
                l.integrate(q, self.y0);
                l.add_g(r.diag, 1.0);
                l.add_b(r.y, self.y0);
            }
            Mode::Tran => {
                // a0·y + hist − k·u = 0.
                let yv = l.x(r.y);
                let (qd, a0) = l.integrate(q, yv);
                l.add_g(r.diag, a0);
                l.add_g(r.su, -self.k);
                l.add_b(r.y, a0 * yv - qd);
            }
        }
        Ok(())
    }
    fn needs_rhs_load(&self) -> bool {
        false
    }
    fn quantity(&self, w: &DynamicWiring, _k: usize, v: &View<'_>) -> f64 {
        w.row.output(v)
    }
}

// ---------------------------------------------------------------------------

/// First-order lag `T·dy/dt + y = k·u`.
#[derive(Debug, Clone)]
pub struct FirstOrder {
    name: String,
    k: f64,
    /// The time constant `T`.
    t: f64,
}

impl FromParams for FirstOrder {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "first_order",
        letter: None,
        doc: "first-order lag: T·dy/dt + y = k·u",
        terminals: &T_SISO,
        internals: &[],
        params: &[
            ParamSpec::new("k", "1", ParamDefault::Value(1.0), "static gain"),
            ParamSpec::new("t", "s", ParamDefault::Required, "time constant").constraint(Constraint::Positive),
        ],
        quantities: &Y,
    };
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Ok(FirstOrder {
            name: name.into(),
            k: p.get("k"),
            t: p.get("t"),
        })
    }
}

impl FirstOrder {
    /// A lag of static gain `k` and time constant `t`.
    pub fn new(name: &str, k: f64, t: f64) -> Result<Self, BuildError> {
        let check = |param: &str, v: f64| check_param(Self::DESCRIPTOR.params, name, param, v);
        Ok(FirstOrder {
            name: name.into(),
            k: check("k", k)?,
            t: check("t", t)?,
        })
    }
}

impl Component for FirstOrder {
    type Wiring = DynamicWiring;
    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn topology(&self) -> Vec<Branch> {
        drives(1)
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<DynamicWiring, BuildError> {
        Ok(DynamicWiring::setup(s, self.t))
    }
    fn load(&mut self, w: &DynamicWiring, l: &mut Load<'_>) -> Result<(), ComponentError> {
        // T·dy/dt + y − k·u = 0, T·ẏ = a0·T·y + hist.
        let r = &w.row;
        let yv = l.x(r.y);
        let (qd, a0) = l.integrate(w.q, self.t * yv);
        l.add_g(r.diag, a0 * self.t + 1.0);
        l.add_g(r.su, -self.k);
        l.add_b(r.y, a0 * self.t * yv - qd);
        Ok(())
    }
    fn needs_rhs_load(&self) -> bool {
        false
    }
    fn quantity(&self, w: &DynamicWiring, _k: usize, v: &View<'_>) -> f64 {
        w.row.output(v)
    }
}
