//! Nonlinear and discrete blocks: saturation, product, hysteresis relay.

use super::{drives, Miso, Siso, T_MISO, T_SISO, Y};
use rcfsim_core::component::{switch_state, Accept, Branch, Descriptor, FromParams, Hooks, Load, Setup, View};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::param::{check_param, ParamDefault, ParamSpec, ParamValues};
use rcfsim_core::Component;

/// Saturation `y = min(max(u, min), max)`: the row follows the input inside
/// the limits and holds the limit outside.
#[derive(Debug, Clone)]
pub struct Saturation {
    name: String,
    min: f64,
    max: f64,
}

impl FromParams for Saturation {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "saturation",
        letter: None,
        doc: "y = u limited to [min, max]",
        terminals: &T_SISO,
        internals: &[],
        params: &[
            ParamSpec::new("min", "1", ParamDefault::Required, "lower limit"),
            ParamSpec::new("max", "1", ParamDefault::Required, "upper limit"),
        ],
        quantities: &Y,
    };
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Self::build(name, p.get("min"), p.get("max"))
    }
}

impl Saturation {
    /// A saturation to `[min, max]` (`min < max`).
    pub fn new(name: &str, min: f64, max: f64) -> Result<Self, BuildError> {
        let check = |param: &str, v: f64| check_param(Self::DESCRIPTOR.params, name, param, v);
        Self::build(name, check("min", min)?, check("max", max)?)
    }
    /// With the check of the pair (no table constraint relates two values).
    fn build(name: &str, min: f64, max: f64) -> Result<Self, BuildError> {
        if min >= max {
            return Err(BuildError::BadParameter {
                component: name.into(),
                param: "max".into(),
                value: max,
                expected: format!("a value above min = {min}"),
            });
        }
        Ok(Saturation {
            name: name.into(),
            min,
            max,
        })
    }
}

impl Component for Saturation {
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
    fn is_linear(&self) -> bool {
        false
    }
    fn load(&mut self, w: &Siso, l: &mut Load<'_>) -> Result<(), ComponentError> {
        l.add_g(w.diag, 1.0);
        let u = l.x(w.u);
        if u < self.min {
            l.add_b(w.y, self.min);
        } else if u > self.max {
            l.add_b(w.y, self.max);
        } else {
            l.add_g(w.su, -1.0);
        }
        Ok(())
    }
    fn quantity(&self, w: &Siso, _k: usize, v: &View<'_>) -> f64 {
        w.output(v)
    }
}

// ---------------------------------------------------------------------------

/// Product `y = u1·u2`, linearised for Newton.
#[derive(Debug, Clone)]
pub struct Product {
    name: String,
}

impl FromParams for Product {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "product",
        letter: None,
        doc: "y = u1·u2",
        terminals: &T_MISO,
        internals: &[],
        params: &[],
        quantities: &Y,
    };
    fn from_params(name: &str, _p: &ParamValues) -> Result<Self, BuildError> {
        Ok(Self::new(name))
    }
}

impl Product {
    /// A product of the two inputs.
    pub fn new(name: &str) -> Self {
        Product { name: name.into() }
    }
}

impl Component for Product {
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
    fn is_linear(&self) -> bool {
        false
    }
    fn load(&mut self, w: &Miso, l: &mut Load<'_>) -> Result<(), ComponentError> {
        // y − u1·u2 ≈ y − u2₀·u1 − u1₀·u2 + u1₀·u2₀ = 0.
        l.add_g(w.diag, 1.0);
        let (a, b) = (l.x(w.u1), l.x(w.u2));
        l.add_g(w.su1, -b);
        l.add_g(w.su2, -a);
        l.add_b(w.y, -a * b);
        Ok(())
    }
    fn quantity(&self, w: &Miso, _k: usize, v: &View<'_>) -> f64 {
        w.output(v)
    }
}

// ---------------------------------------------------------------------------

/// Hysteresis relay (a comparator with `on = off`): `y = high` from
/// `u > on` until `u < off`, then `low`. It switches at located events and
/// is linear between them.
#[derive(Debug, Clone)]
pub struct Relay {
    name: String,
    on: f64,
    off: f64,
    high: f64,
    low: f64,
    /// On (`high`) or off (`low`).
    state: bool,
}

impl FromParams for Relay {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "relay",
        letter: None,
        doc: "hysteresis relay / comparator: HIGH from u > ON until u < OFF, then LOW (event-located)",
        terminals: &T_SISO,
        internals: &[],
        params: &[
            ParamSpec::new("on", "1", ParamDefault::Required, "switch on when u rises above this"),
            ParamSpec::new(
                "off",
                "1",
                ParamDefault::Required,
                "switch off when u falls below this (≤ on)",
            ),
            ParamSpec::new("high", "1", ParamDefault::Value(1.0), "output when on"),
            ParamSpec::new("low", "1", ParamDefault::Value(0.0), "output when off"),
        ],
        quantities: &Y,
    };
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Self::build(name, p.get("on"), p.get("off"), p.get("high"), p.get("low"))
    }
}

impl Relay {
    /// A relay switching on above `on`, off below `off` (≤ `on`), with
    /// outputs `high` and `low`; it starts off.
    pub fn new(name: &str, on: f64, off: f64, high: f64, low: f64) -> Result<Self, BuildError> {
        let check = |param: &str, v: f64| check_param(Self::DESCRIPTOR.params, name, param, v);
        Self::build(
            name,
            check("on", on)?,
            check("off", off)?,
            check("high", high)?,
            check("low", low)?,
        )
    }
    /// With the check of the pair (no table constraint relates two values).
    fn build(name: &str, on: f64, off: f64, high: f64, low: f64) -> Result<Self, BuildError> {
        if off > on {
            return Err(BuildError::BadParameter {
                component: name.into(),
                param: "off".into(),
                value: off,
                expected: format!("a value ≤ on = {on}"),
            });
        }
        Ok(Relay {
            name: name.into(),
            on,
            off,
            high,
            low,
            state: false,
        })
    }
    /// The state input `u` calls for.
    fn next(&self, u: f64) -> bool {
        if self.state {
            u >= self.off
        } else {
            u > self.on
        }
    }
    fn event(&self, w: &Siso, v: &View<'_>) -> Option<f64> {
        let (u0, u1) = (v.x_prev(w.u), v.x(w.u));
        if self.next(u1) == self.state {
            return None;
        }
        let thr = if self.state { self.off } else { self.on };
        Some(v.crossing_time(u0, u1, thr))
    }
    fn accept_step(&mut self, w: &Siso, a: &mut Accept<'_>) {
        let next = self.next(a.view().x(w.u));
        a.switch(&mut self.state, next);
    }
    fn settle_state(&mut self, w: &Siso, v: &View<'_>) -> bool {
        let next = self.next(v.x(w.u));
        switch_state(&mut self.state, next)
    }
}

impl Component for Relay {
    type Wiring = Siso;
    const HOOKS: Hooks<Self> = Hooks {
        accept: Some(Self::accept_step),
        settle: Some(Self::settle_state),
        event_time: Some(Self::event),
        ..Hooks::NONE
    };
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
    fn is_linear(&self) -> bool {
        // Linear within a step: its state changes at events.
        true
    }
    fn load(&mut self, w: &Siso, l: &mut Load<'_>) -> Result<(), ComponentError> {
        l.add_g(w.diag, 1.0);
        l.add_b(w.y, if self.state { self.high } else { self.low });
        Ok(())
    }
    fn quantity(&self, w: &Siso, _k: usize, v: &View<'_>) -> f64 {
        w.output(v)
    }
}
