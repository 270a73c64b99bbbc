//! The wheels: [`SlipWheel`] (wheel dynamics 4-12 with the tyre's magic
//! formula of a regularised slip) and [`RollingWheel`] (no slip, `v = r·ω`).
//! Both have a rotational `hub` and a translational `body` terminal, and
//! share their hub: its inertia, the speed it starts from under UIC and its
//! angular momentum ([`Hub`]).

use super::tyre::{slip, Pacejka};
use rcfsim_core::component::{
    Branch, BranchKind, Descriptor, FromParams, InternalDecl, Load, Mode, QuantityDecl, Setup, TerminalDecl, View,
};
use rcfsim_core::domain::{Domain, Nature};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::integrate::StateId;
use rcfsim_core::matrix::{Slot, Unknown};
use rcfsim_core::param::{check_param, Constraint, ParamDefault, ParamSpec, ParamValues};
use rcfsim_core::Component;

const WHEEL_T: [TerminalDecl; 2] = [
    TerminalDecl::new("hub", Domain::Rotational),
    TerminalDecl::new("body", Domain::Translational),
];

// ---------------------------------------------------------------------------
// The hub

/// The hub both wheels share: inertia `j` (its angular momentum `j·ω` a
/// linear state when `j > 0`) and the speed `wic` it starts from under UIC.
#[derive(Debug, Clone, Copy)]
struct Hub {
    /// Inertia (kg·m²).
    j: f64,
    /// Initial speed under UIC.
    wic: Option<f64>,
}

/// The wiring of a [`Hub`].
#[derive(Debug, Clone, Copy)]
struct HubWiring {
    /// The hub node.
    node: Unknown,
    /// Its angular momentum, when the hub has inertia.
    momentum: Option<StateId>,
}

impl Hub {
    /// Declare the momentum state of the hub at `node`, if it has inertia.
    fn setup(&self, s: &mut Setup<'_>, node: Unknown) -> HubWiring {
        let j = self.j;
        HubWiring {
            node,
            momentum: (j > 0.0).then(|| s.linear_state("angular momentum", j * 1e-6, &[(node, j)])),
        }
    }

    /// Integrate the hub's momentum at its speed: `(ω, dL/dt, a₀)`; `None`
    /// in the UIC load, which only sets the state (from `wic` when given).
    fn momentum(&self, w: &HubWiring, l: &mut Load<'_>) -> Option<(f64, f64, f64)> {
        let h = w.node;
        let uic = l.mode() == Mode::InitUic;
        let w0 = if uic { self.wic.unwrap_or(l.x(h)) } else { l.x(h) };
        let (dmom, a0) = match w.momentum {
            Some(m) => l.integrate(m, self.j * w0),
            None => (0.0, 0.0),
        };
        (!uic).then_some((w0, dmom, a0))
    }

    /// The hub speed: from the momentum when the hub has inertia (right at
    /// `t = 0` of a UIC run too), else the hub node.
    fn speed(&self, w: &HubWiring, v: &View<'_>) -> f64 {
        match w.momentum {
            Some(m) => v.q(m, 0) / self.j,
            None => v.x(w.node),
        }
    }

    /// `dL/dt` (0 without inertia).
    fn torque(&self, w: &HubWiring, v: &View<'_>) -> f64 {
        w.momentum.map_or(0.0, |m| v.qdot(m, 0))
    }

    /// Kinetic energy `½·J·ω²` at speed `w`.
    fn energy(&self, w: f64) -> f64 {
        0.5 * self.j * w * w
    }

    /// The topology: with inertia, the hub also stores against the reference.
    fn topology(&self, mut b: Vec<Branch>) -> Vec<Branch> {
        if self.j > 0.0 {
            b.push(Branch::new(0, Branch::REFERENCE, BranchKind::Capacitive));
        }
        b
    }
}

// ---------------------------------------------------------------------------
// Wheel with tyre slip

static WHEEL_P: [ParamSpec; 11] = [
    ParamSpec::new("r", "m", ParamDefault::Required, "effective wheel radius r_d").constraint(Constraint::Positive),
    ParamSpec::new(
        "j",
        "kg*m^2",
        ParamDefault::Required,
        "wheel inertia J_w (must be > 0 for the wheel to spin up)",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "b",
        "N*m*s/rad",
        ParamDefault::Value(0.0),
        "viscous friction at the hub (F_w·r_d = b·ω)",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "fz",
        "N",
        ParamDefault::Required,
        "normal load on the wheel (or axle) P",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "road",
        "text",
        ParamDefault::Unset,
        "road preset of table 4-3 (default dry)",
    )
    .constraint(Constraint::Text),
    ParamSpec::new(
        "pac_b",
        "1",
        ParamDefault::Unset,
        "magic formula B (overrides the preset)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "pac_c",
        "1",
        ParamDefault::Unset,
        "magic formula C (overrides the preset)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "pac_d",
        "1",
        ParamDefault::Unset,
        "magic formula D, the peak friction (overrides the preset)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "pac_e",
        "1",
        ParamDefault::Unset,
        "magic formula E ≤ 1 (overrides the preset)",
    )
    .constraint(Constraint::Range(-100.0, 1.0)),
    ParamSpec::new(
        "v_min",
        "m/s",
        ParamDefault::Value(0.5),
        "slip regularisation: the slip's denominator is √(max(|r·ω|,|v|)² + v_min²)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new("wic", "rad/s", ParamDefault::Unset, "initial wheel speed (with UIC)"),
];

const WHEEL_Q: [QuantityDecl; 11] = [
    QuantityDecl::new("w", "rad/s", "wheel speed ω"),
    QuantityDecl::new("v_wheel", "m/s", "circumferential speed r·ω"),
    QuantityDecl::new(
        "slip",
        "1",
        "slip s: (rω − v)/(rω) driving (4-9), −(v − rω)/v braking (4-10), regularised",
    ),
    QuantityDecl::new("mu", "1", "friction coefficient μ(s) (4-15)"),
    QuantityDecl::new("fx", "N", "tractive force on the body F_x = μ·F_z (4-11)"),
    QuantityDecl::new("fz", "N", "normal load"),
    QuantityDecl::new("fx_max", "N", "traction limit: the peak friction times the normal load"),
    QuantityDecl::new("torque_road", "N*m", "road reaction torque r·F_x"),
    QuantityDecl::new("p_slip", "W", "power lost in slip, F_x·(r·ω − v)"),
    QuantityDecl::new("energy", "J", "kinetic energy ½·J·ω²"),
    QuantityDecl::new(
        "spinning",
        "0|1",
        "1 when the slip is past the friction peak (|s| > s_peak)",
    ),
];

/// The wiring of a [`SlipWheel`].
#[derive(Debug, Clone, Copy)]
pub struct SlipWheelWiring {
    hub: HubWiring,
    /// The body node.
    body: Unknown,
    /// `(hub, hub)`.
    hh: Slot,
    /// `(hub, body)`.
    hb: Slot,
    /// `(body, hub)`.
    bh: Slot,
    /// `(body, body)`.
    bb: Slot,
}

/// A wheel with tyre slip: wheel dynamics (4-12) and the tractive force by
/// Pacejka's magic formula (4-15) of a regularised slip.
#[derive(Debug, Clone)]
pub struct SlipWheel {
    name: String,
    r: f64,
    hub: Hub,
    b: f64,
    fz: f64,
    pac: Pacejka,
    /// The slip and the friction at the peak of `pac`.
    peak: (f64, f64),
    v_min: f64,
}

impl FromParams for SlipWheel {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "slip_wheel",
        letter: None,
        doc: "wheel and tyre: J·dω/dt = τ − b·ω − r·F_x (4-12), F_x = μ(s)·F_z by the magic formula \
              (4-15), road presets dry|wet|snow|ice (table 4-3), slip regularised by a speed floor v_min",
        terminals: &WHEEL_T,
        internals: &[],
        params: &WHEEL_P,
        quantities: &WHEEL_Q,
    };

    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        let road = p.text("road").unwrap_or("dry");
        let mut pac = Pacejka::road(road).ok_or_else(|| BuildError::BadParameter {
            component: name.into(),
            param: "road".into(),
            value: f64::NAN,
            expected: format!("expected dry, wet, snow or ice, not '{road}'"),
        })?;
        pac.b = p.opt("pac_b").unwrap_or(pac.b);
        pac.c = p.opt("pac_c").unwrap_or(pac.c);
        pac.d = p.opt("pac_d").unwrap_or(pac.d);
        pac.e = p.opt("pac_e").unwrap_or(pac.e);
        let mut w = Self::new(
            name,
            p.get("r"),
            p.get("j"),
            p.get("b"),
            p.get("fz"),
            pac,
            p.get("v_min"),
        )?;
        w.hub.wic = p.opt("wic");
        Ok(w)
    }
}

impl SlipWheel {
    /// A wheel with the given tyre (each value checked against the
    /// parameter table: the tyre's as `pac_b` … `pac_e`).
    pub fn new(name: &str, r: f64, j: f64, b: f64, fz: f64, pac: Pacejka, v_min: f64) -> Result<Self, BuildError> {
        let check = |param: &str, value: f64| check_param(Self::DESCRIPTOR.params, name, param, value);
        let (r, j, b, fz) = (check("r", r)?, check("j", j)?, check("b", b)?, check("fz", fz)?);
        let pac = Pacejka {
            b: check("pac_b", pac.b)?,
            c: check("pac_c", pac.c)?,
            d: check("pac_d", pac.d)?,
            e: check("pac_e", pac.e)?,
        };
        let v_min = check("v_min", v_min)?;
        Ok(SlipWheel {
            name: name.into(),
            r,
            hub: Hub { j, wic: None },
            b,
            fz,
            pac,
            peak: pac.peak(),
            v_min,
        })
    }

    /// The tyre.
    pub fn tyre(&self) -> Pacejka {
        self.pac
    }

    /// `(F_x, ∂F_x/∂ω, ∂F_x/∂v, s, μ)`.
    fn force(&self, w: f64, v: f64) -> (f64, f64, f64, f64, f64) {
        let (s, ds_dw, ds_dv) = slip(self.r, w, v, self.v_min);
        let (mu, dmu) = self.pac.mu(s);
        let k = self.fz * dmu;
        (self.fz * mu, k * ds_dw, k * ds_dv, s, mu)
    }

    /// (ω, v) at the present point.
    fn speeds(&self, w: &SlipWheelWiring, v: &View<'_>) -> (f64, f64) {
        (self.hub.speed(&w.hub, v), v.x(w.body))
    }
}

impl Component for SlipWheel {
    type Wiring = SlipWheelWiring;

    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn is_linear(&self) -> bool {
        false
    }
    fn topology(&self) -> Vec<Branch> {
        self.hub.topology(vec![Branch::new(0, 1, BranchKind::Conductive)])
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<SlipWheelWiring, BuildError> {
        let (h, y) = (s.terminal(0), s.terminal(1));
        let (hh, hb, bh, bb) = (s.slot(h, h), s.slot(h, y), s.slot(y, h), s.slot(y, y));
        Ok(SlipWheelWiring {
            hub: self.hub.setup(s, h),
            body: y,
            hh,
            hb,
            bh,
            bb,
        })
    }
    fn load(&mut self, w: &SlipWheelWiring, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let (h, y) = (w.hub.node, w.body);
        let Some((w0, dmom, a0)) = self.hub.momentum(&w.hub, l) else {
            return Ok(());
        };
        let v0 = l.x(y);
        let (fx, dfw, dfv, _, _) = self.force(w0, v0);
        let r = self.r;
        // Hub row: τ = dL/dt + b·ω + r·F_x.
        let ghh = a0 * self.hub.j + self.b + r * dfw;
        let ghy = r * dfv;
        l.add_g(w.hh, ghh);
        l.add_g(w.hb, ghy);
        l.add_b(h, ghh * w0 + ghy * v0 - (dmom + self.b * w0 + r * fx));
        // Body row: the wheel pushes the body, F = −F_x into this terminal.
        l.add_g(w.bh, -dfw);
        l.add_g(w.bb, -dfv);
        l.add_b(y, -dfw * w0 - dfv * v0 + fx);
        Ok(())
    }
    fn quantity(&self, w: &SlipWheelWiring, k: usize, v: &View<'_>) -> f64 {
        let (om, vb) = self.speeds(w, v);
        let (fx, _, _, s, mu) = self.force(om, vb);
        match k {
            0 => om,
            1 => self.r * om,
            2 => s,
            3 => mu,
            4 => fx,
            5 => self.fz,
            6 => self.peak.1 * self.fz,
            7 => self.r * fx,
            8 => fx * (self.r * om - vb),
            9 => self.hub.energy(om),
            _ => f64::from(u8::from(s.abs() > self.peak.0)),
        }
    }
    fn stored_energy(&self, w: &SlipWheelWiring, v: &View<'_>) -> f64 {
        self.hub.energy(self.speeds(w, v).0)
    }
    fn dissipated_power(&self, w: &SlipWheelWiring, v: &View<'_>) -> f64 {
        // Hub friction b·ω² and the slip losses F_x·(r·ω − v).
        let (om, vb) = self.speeds(w, v);
        let fx = self.force(om, vb).0;
        self.b * om * om + fx * (self.r * om - vb)
    }
}

// ---------------------------------------------------------------------------
// Rolling (no-slip) wheel

static ROLL_P: [ParamSpec; 4] = [
    ParamSpec::new("r", "m", ParamDefault::Required, "wheel radius").constraint(Constraint::Positive),
    ParamSpec::new("j", "kg*m^2", ParamDefault::Value(0.0), "wheel inertia").constraint(Constraint::NonNegative),
    ParamSpec::new(
        "b",
        "N*m*s/rad",
        ParamDefault::Value(0.0),
        "viscous friction at the hub",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new("wic", "rad/s", ParamDefault::Unset, "initial wheel speed (with UIC)"),
];
const FORCE: [InternalDecl; 1] = [InternalDecl::new("f", Nature::through(Domain::Translational))];
const ROLL_Q: [QuantityDecl; 5] = [
    QuantityDecl::new("w", "rad/s", "wheel speed ω = v/r"),
    QuantityDecl::new("fx", "N", "tractive force on the body"),
    QuantityDecl::new("torque", "N*m", "torque into the hub"),
    QuantityDecl::new("p", "W", "power into the hub"),
    QuantityDecl::new("energy", "J", "kinetic energy ½·J·ω²"),
];

/// The wiring of a [`RollingWheel`].
#[derive(Debug, Clone, Copy)]
pub struct RollingWheelWiring {
    hub: HubWiring,
    /// The tractive force, the internal unknown.
    force: Unknown,
    /// `(hub, hub)`.
    hh: Slot,
    /// `(hub, force)`.
    hf: Slot,
    /// `(body, force)`.
    bf: Slot,
    /// `(force, hub)`.
    fh: Slot,
    /// `(force, body)`.
    fb: Slot,
}

/// A wheel that rolls without slip: `v = r·ω` (eq. 4-20 at the wheel), an
/// ideal transformer from the hub to the body; inertia and viscous
/// friction at the hub.
#[derive(Debug, Clone)]
pub struct RollingWheel {
    name: String,
    r: f64,
    hub: Hub,
    b: f64,
}

impl FromParams for RollingWheel {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "rolling_wheel",
        letter: None,
        doc: "no-slip wheel: v = r·ω (an ideal transformer hub → body), τ = J·dω/dt + b·ω + r·F_x; internal \
              unknown: the tractive force F_x",
        terminals: &WHEEL_T,
        internals: &FORCE,
        params: &ROLL_P,
        quantities: &ROLL_Q,
    };

    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        let mut w = Self::new(name, p.get("r"), p.get("j"), p.get("b"))?;
        w.hub.wic = p.opt("wic");
        Ok(w)
    }
}

impl RollingWheel {
    /// A rolling wheel (values checked against the parameter table).
    pub fn new(name: &str, r: f64, j: f64, b: f64) -> Result<Self, BuildError> {
        let check = |param: &str, value: f64| check_param(Self::DESCRIPTOR.params, name, param, value);
        let (r, j, b) = (check("r", r)?, check("j", j)?, check("b", b)?);
        Ok(RollingWheel {
            name: name.into(),
            r,
            hub: Hub { j, wic: None },
            b,
        })
    }

    /// (ω, F_x) at the present point.
    fn vals(&self, w: &RollingWheelWiring, v: &View<'_>) -> (f64, f64) {
        (self.hub.speed(&w.hub, v), v.x(w.force))
    }
}

impl Component for RollingWheel {
    type Wiring = RollingWheelWiring;

    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn topology(&self) -> Vec<Branch> {
        self.hub.topology(vec![Branch::new(0, 1, BranchKind::AcrossSource)])
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<RollingWheelWiring, BuildError> {
        let (h, y, f) = (s.terminal(0), s.terminal(1), s.internal(0));
        let (hh, hf, bf, fh, fb) = (s.slot(h, h), s.slot(h, f), s.slot(y, f), s.slot(f, h), s.slot(f, y));
        Ok(RollingWheelWiring {
            hub: self.hub.setup(s, h),
            force: f,
            hh,
            hf,
            bf,
            fh,
            fb,
        })
    }
    fn load(&mut self, w: &RollingWheelWiring, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let Some((w0, dmom, a0)) = self.hub.momentum(&w.hub, l) else {
            return Ok(());
        };
        // Hub: τ = dL/dt + b·ω + r·f; body: −f; constraint: r·ω − v = 0.
        let g = a0 * self.hub.j + self.b;
        l.add_g(w.hh, g);
        l.add_g(w.hf, self.r);
        l.add_b(w.hub.node, g * w0 - dmom - self.b * w0);
        l.add_g(w.bf, -1.0);
        l.add_g(w.fh, self.r);
        l.add_g(w.fb, -1.0);
        Ok(())
    }
    fn quantity(&self, w: &RollingWheelWiring, k: usize, v: &View<'_>) -> f64 {
        let (om, f) = self.vals(w, v);
        let tau = self.hub.torque(&w.hub, v) + self.b * om + self.r * f;
        match k {
            0 => om,
            1 => f,
            2 => tau,
            3 => tau * om,
            _ => self.hub.energy(om),
        }
    }
    fn stored_energy(&self, w: &RollingWheelWiring, v: &View<'_>) -> f64 {
        self.hub.energy(self.vals(w, v).0)
    }
    fn dissipated_power(&self, w: &RollingWheelWiring, v: &View<'_>) -> f64 {
        let om = self.vals(w, v).0;
        self.b * om * om
    }
}
