//! Vehicle: the body's longitudinal dynamics, a wheel with tyre slip
//! (Pacejka's magic formula) and a no-slip (rolling) wheel. Equations,
//! parameters and choices: `docs/vehicle.md` (seed thesis chapter 4).
//!
//! [`VehicleBody`]: one translational terminal `v`, the vehicle's speed
//! node, where the wheels' tractive forces act. The force drawn from that
//! node (the tractive force at the road, eq. 4-7) is
//!
//! ```text
//! F_t = M·dv/dt + F_aero + F_roll + F_grade
//! F_aero  = ½·ρ·A·Cd·(v + v_w)·|v + v_w|                       (4-5)
//! F_roll  = M·g·cos α·(cr + cr_v·|v|)·tanh(v/v_reg)            (4-3, 4-4)
//! F_grade = M·g·sin α                                          (4-6)
//! ```
//!
//! [`SlipWheel`]: a rotational hub and a translational terminal to the body;
//! `J·dω/dt = τ − b·ω − r·F_x` (4-12), `F_x = μ(s)·F_z` (4-11) by the magic
//! formula (4-15), with the slip `s = (r·ω − v)/√(max(|r·ω|, |v|)² + v_min²)`
//! (4-9 when driving, −(4-10) when braking, regularised by the floor
//! `v_min` near standstill).
//!
//! [`RollingWheel`]: the rolling constraint `v = r·ω`, an ideal transformer
//! between the hub and the body, with optional inertia and viscous friction.

use rcfsim_core::component::{
    Accept, Branch, BranchKind, InternalDecl, Load, Mode, QuantityDecl, Setup, TerminalDecl, View,
};
use rcfsim_core::domain::{Domain, Nature};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::integrate::StateId;
use rcfsim_core::matrix::{Slot, Unknown};
use rcfsim_core::param::{ComponentInfo, Constraint, Default, ParamSpec, ParamValues};
use rcfsim_core::Component;

fn bad(component: &str, param: &str, value: f64, expected: &str) -> BuildError {
    BuildError::BadParameter {
        component: component.into(),
        param: param.into(),
        value,
        expected: expected.into(),
    }
}

// ---------------------------------------------------------------------------
// Vehicle body

const BODY_T: [TerminalDecl; 3] = [
    TerminalDecl::new("v", Domain::Translational),
    TerminalDecl::optional("grade", Domain::Signal),
    TerminalDecl::optional("wind", Domain::Signal),
];

static BODY_P: [ParamSpec; 16] = [
    ParamSpec::new("m", "kg", Default::Required, "total vehicle mass M").constraint(Constraint::Positive),
    ParamSpec::new("cd", "1", Default::Value(0.0), "aerodynamic drag coefficient Cd")
        .constraint(Constraint::NonNegative),
    ParamSpec::new("area", "m^2", Default::Value(0.0), "frontal area A")
        .aliases(&["af"])
        .constraint(Constraint::NonNegative),
    ParamSpec::new("rho", "kg/m^3", Default::Value(1.225), "air density").constraint(Constraint::NonNegative),
    ParamSpec::new(
        "cr",
        "1",
        Default::Value(0.0),
        "rolling resistance coefficient (at zero speed)",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "cr_v",
        "s/m",
        Default::Value(0.0),
        "speed-dependent rolling resistance: Cr(v) = cr + cr_v·|v| (eq. 4-4: cr = 0.01, cr_v = 3.6e-4)",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "v_reg",
        "m/s",
        Default::Value(0.01),
        "rolling resistance goes through zero speed as tanh(v/v_reg)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "grade",
        "rad",
        Default::Value(0.0),
        "road grade angle α, uphill positive (when the grade input is not connected)",
    )
    .constraint(Constraint::Range(-1.5, 1.5)),
    ParamSpec::new(
        "wind",
        "m/s",
        Default::Value(0.0),
        "head-wind speed v_w, positive against the motion (when the wind input is not connected)",
    ),
    ParamSpec::new("g", "m/s^2", Default::Value(9.80665), "gravity (standard)").constraint(Constraint::Positive),
    ParamSpec::new(
        "la",
        "m",
        Default::Value(1.0),
        "centre of gravity behind the front axle (axle loads only)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "lb",
        "m",
        Default::Value(1.0),
        "centre of gravity ahead of the rear axle (axle loads only)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "hg",
        "m",
        Default::Value(0.5),
        "height of the centre of gravity (axle loads only)",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "rd",
        "m",
        Default::Value(0.5),
        "wheel radius in the load transfer and traction limits (4-13, 4-16, 4-17)",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "mu",
        "1",
        Default::Value(1.0),
        "peak tyre-road friction in the traction limits (4-16, 4-17); 1 = dry tarmac",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new("ic", "m/s", Default::Unset, "initial speed (with UIC)"),
];

macro_rules! q {
    ($n:expr, $u:expr, $d:expr) => {
        QuantityDecl {
            name: $n,
            unit: $u,
            doc: $d,
        }
    };
}

const BODY_Q: [QuantityDecl; 19] = [
    q!("speed", "m/s", "vehicle speed v"),
    q!("distance", "m", "distance travelled, ∫v dt"),
    q!("f_aero", "N", "aerodynamic drag ½ρACd(v+v_w)|v+v_w| (4-5)"),
    q!("f_roll", "N", "rolling resistance M·g·Cr(v)·cos α (4-3, 4-4)"),
    q!("f_grade", "N", "grade resistance M·g·sin α (4-6)"),
    q!("f_inertia", "N", "inertial force M·dv/dt"),
    q!(
        "f_tract",
        "N",
        "tractive force at the road (drawn from the node), eq. 4-7"
    ),
    q!(
        "p_road",
        "W",
        "traction (> 0) or braking (< 0) power at the road, F_t·v"
    ),
    q!("e_traction", "J", "∫ road work over the steps where it is positive"),
    q!(
        "e_braking",
        "J",
        "∫ road work over the steps where it is negative (≤ 0)"
    ),
    q!("load_front", "N", "normal load on the front axle W_f (4-13)"),
    q!("load_rear", "N", "normal load on the rear axle W_r (4-13)"),
    q!("ft_max_front", "N", "traction limit of front-wheel drive μ·W_f (4-16)"),
    q!(
        "ft_max_rear",
        "N",
        "traction limit of rear-wheel drive μ·W_r (4-17, sign-corrected)"
    ),
    q!("energy", "J", "kinetic energy ½·M·v²"),
    q!("e_pot", "J", "potential energy gained, ∫F_grade·v dt"),
    q!("grade", "rad", "road grade angle α"),
    q!("wind", "m/s", "head-wind speed"),
    q!("a", "m/s^2", "acceleration dv/dt"),
];

#[derive(Debug, Clone, Copy)]
struct BodyParams {
    m: f64,
    ka: f64,
    cr: f64,
    cr_v: f64,
    v_reg: f64,
    grade: f64,
    wind: f64,
    g: f64,
    la: f64,
    lb: f64,
    hg: f64,
    rd: f64,
    mu: f64,
}

/// The resistive forces at one point and their derivatives.
#[derive(Debug, Clone, Copy, Default)]
struct Forces {
    aero: f64,
    roll: f64,
    grade: f64,
    /// ∂(aero + roll)/∂v
    dv: f64,
    /// ∂(roll + grade)/∂α
    da: f64,
    /// ∂aero/∂v_w
    dw: f64,
}

impl BodyParams {
    fn forces(&self, v: f64, alpha: f64, wind: f64) -> Forces {
        let u = v + wind;
        let aero = self.ka * u * u.abs();
        let daero = 2.0 * self.ka * u.abs();
        let (sa, ca) = alpha.sin_cos();
        let n = self.m * self.g;
        let crv = self.cr + self.cr_v * v.abs();
        let th = (v / self.v_reg).tanh();
        let roll = n * ca * crv * th;
        let droll_dv = n * ca * (self.cr_v * v.signum() * th + crv * (1.0 - th * th) / self.v_reg);
        Forces {
            aero,
            roll,
            grade: n * sa,
            dv: daero + droll_dv,
            da: -n * sa * crv * th + n * ca,
            dw: daero,
        }
    }
}

#[derive(Debug, Clone, Copy, Default)]
struct BodyAcc {
    distance: f64,
    e_pot: f64,
    e_trac: f64,
    e_brake: f64,
}

/// Longitudinal vehicle dynamics (seed thesis eq. 4-7): a mass with
/// aerodynamic drag (with wind), rolling resistance and grade, against the
/// ground frame. Optional signal inputs for the grade angle (rad) and the
/// head-wind speed (m/s); normal axle loads and traction limits reported.
#[derive(Debug, Clone)]
pub struct VehicleBody {
    name: String,
    p: BodyParams,
    ic: Option<f64>,
    inputs: usize,
    u: [Unknown; 3],
    slots: Option<[Slot; 3]>,
    mom: Option<StateId>,
    acc: BodyAcc,
}

impl VehicleBody {
    /// Type description.
    pub const INFO: ComponentInfo = ComponentInfo {
        type_name: "vehicle_body",
        letter: None,
        doc:
            "vehicle body, eq. 4-7: M·dv/dt = F_t − F_aero − F_roll − F_grade; optional signal inputs grade (rad) and \
              head wind (m/s); axle loads with load transfer (4-13), traction limits (4-16, 4-17)",
        terminals: &BODY_T,
        params: &BODY_P,
        quantities: &BODY_Q,
    };

    /// From resolved parameters.
    pub fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        let b = BodyParams {
            m: p.get("m"),
            ka: 0.5 * p.get("rho") * p.get("area") * p.get("cd"),
            cr: p.get("cr"),
            cr_v: p.get("cr_v"),
            v_reg: p.get("v_reg"),
            grade: p.get("grade"),
            wind: p.get("wind"),
            g: p.get("g"),
            la: p.get("la"),
            lb: p.get("lb"),
            hg: p.get("hg"),
            rd: p.get("rd"),
            mu: p.get("mu"),
        };
        Ok(VehicleBody {
            name: name.into(),
            p: b,
            ic: p.opt("ic"),
            inputs: 0,
            u: [Unknown::GROUND; 3],
            slots: None,
            mom: None,
            acc: BodyAcc::default(),
        })
    }

    /// A body from its main constants (the rest at their defaults):
    /// mass, `½·ρ·A·Cd` is formed from `rho`, `area`, `cd`; rolling `cr`.
    pub fn new(name: &str, m: f64, cd: f64, area: f64, rho: f64, cr: f64) -> Result<Self, BuildError> {
        let p = ParamValues::resolve(
            &BODY_P,
            name,
            &[("m", m), ("cd", cd), ("area", area), ("rho", rho), ("cr", cr)],
        )?;
        Self::from_params(name, &p)
    }

    /// With `n` (0, 1 or 2) signal inputs connected: the grade, then the wind.
    pub fn with_inputs(mut self, n: usize) -> Self {
        self.inputs = n.min(2);
        self
    }

    /// (v, α, v_w) at the present point.
    fn point(&self, v: &View<'_>, prev: bool) -> (f64, f64, f64) {
        let mom = self.mom.expect("set up");
        let x = |u: Unknown| if prev { v.x_prev(u) } else { v.x(u) };
        let speed = v.q(mom, usize::from(prev)) / self.p.m;
        let alpha = if self.inputs >= 1 { x(self.u[1]) } else { self.p.grade };
        let wind = if self.inputs >= 2 { x(self.u[2]) } else { self.p.wind };
        (speed, alpha, wind)
    }

    /// The increments of the accumulated quantities over the step that
    /// ends at the view's present point: distance, potential energy, road work.
    fn increments(&self, v: &View<'_>) -> BodyAcc {
        let h = v.time() - v.time_prev();
        if h <= 0.0 || v.mode() != Mode::Tran {
            return BodyAcc::default();
        }
        let (v1, a1, w1) = self.point(v, false);
        let (v0, a0, w0) = self.point(v, true);
        let (f1, f0) = (self.p.forces(v1, a1, w1), self.p.forces(v0, a0, w0));
        let e_pot = 0.5 * h * (f0.grade * v0 + f1.grade * v1);
        let res = 0.5 * h * ((f0.aero + f0.roll) * v0 + (f1.aero + f1.roll) * v1);
        let work = 0.5 * self.p.m * (v1 * v1 - v0 * v0) + res + e_pot;
        BodyAcc {
            distance: 0.5 * h * (v0 + v1),
            e_pot,
            e_trac: work.max(0.0),
            e_brake: work.min(0.0),
        }
    }

    fn accumulated(&self, v: &View<'_>) -> BodyAcc {
        let d = self.increments(v);
        BodyAcc {
            distance: self.acc.distance + d.distance,
            e_pot: self.acc.e_pot + d.e_pot,
            e_trac: self.acc.e_trac + d.e_trac,
            e_brake: self.acc.e_brake + d.e_brake,
        }
    }

    /// Axle loads (W_f, W_r), eq. 4-13, with the inertial force `fi`.
    fn axle_loads(&self, f: &Forces, alpha: f64, fi: f64) -> (f64, f64) {
        let p = &self.p;
        let l = p.la + p.lb;
        let w = p.m * p.g * alpha.cos();
        let transfer = (p.hg * (f.aero + f.grade + fi) + p.rd * f.roll) / l;
        (p.lb / l * w - transfer, p.la / l * w + transfer)
    }

    /// Traction limits of front- and rear-wheel drive (4-16, 4-17).
    fn traction_limits(&self, speed: f64, alpha: f64) -> (f64, f64) {
        let p = &self.p;
        let l = p.la + p.lb;
        let w = p.m * p.g * alpha.cos();
        let cr = p.cr + p.cr_v * speed.abs();
        let front = p.mu * w * (p.lb + cr * (p.hg - p.rd)) / l / (1.0 + p.mu * p.hg / l);
        let den = 1.0 - p.mu * p.hg / l;
        let rear = if den > 0.0 {
            p.mu * w * (p.la - cr * (p.hg - p.rd)) / l / den
        } else {
            f64::INFINITY
        };
        (front, rear)
    }
}

impl Component for VehicleBody {
    fn name(&self) -> &str {
        &self.name
    }
    fn type_name(&self) -> &'static str {
        Self::INFO.type_name
    }
    fn terminals(&self) -> &[TerminalDecl] {
        &BODY_T[..1 + self.inputs]
    }
    fn is_linear(&self) -> bool {
        false
    }
    fn topology(&self) -> Vec<Branch> {
        vec![
            Branch::new(0, Branch::REFERENCE, BranchKind::Capacitive),
            Branch::new(0, Branch::REFERENCE, BranchKind::Conductive),
        ]
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        let v = s.terminal(0);
        let grade = if self.inputs >= 1 {
            s.terminal(1)
        } else {
            Unknown::GROUND
        };
        let wind = if self.inputs >= 2 {
            s.terminal(2)
        } else {
            Unknown::GROUND
        };
        self.u = [v, grade, wind];
        self.slots = Some([s.slot(v, v), s.slot(v, grade), s.slot(v, wind)]);
        self.mom = Some(s.linear_state("momentum", self.p.m * 1e-6, &[(v, self.p.m)]));
        self.acc = BodyAcc::default();
        Ok(())
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let s = self.slots.expect("set up");
        let [v, grade, wind] = self.u;
        let uic = l.mode() == Mode::InitUic;
        let v0 = if uic { self.ic.unwrap_or(l.x(v)) } else { l.x(v) };
        let (dmom, a0) = l.integrate(self.mom.expect("set up"), self.p.m * v0);
        if uic {
            return Ok(());
        }
        let al = if self.inputs >= 1 { l.x(grade) } else { self.p.grade };
        let w0 = if self.inputs >= 2 { l.x(wind) } else { self.p.wind };
        let f = self.p.forces(v0, al, w0);
        let gv = a0 * self.p.m + f.dv;
        l.add_g(s[0], gv);
        let mut b = gv * v0 - (dmom + f.aero + f.roll + f.grade);
        if self.inputs >= 1 {
            l.add_g(s[1], f.da);
            b += f.da * al;
        }
        if self.inputs >= 2 {
            l.add_g(s[2], f.dw);
            b += f.dw * w0;
        }
        l.add_b(v, b);
        Ok(())
    }
    fn has_accept(&self) -> bool {
        true
    }
    fn accept(&mut self, a: &mut Accept<'_>) {
        self.acc = self.accumulated(a.view());
    }
    fn settle(&mut self, _v: &View<'_>) -> bool {
        // The start of a run: the accumulated quantities begin at zero.
        self.acc = BodyAcc::default();
        false
    }
    fn quantities(&self) -> &[QuantityDecl] {
        &BODY_Q
    }
    fn quantity(&self, k: usize, v: &View<'_>) -> f64 {
        let (speed, alpha, wind) = self.point(v, false);
        let f = self.p.forces(speed, alpha, wind);
        let fi = v.qdot(self.mom.expect("set up"), 0);
        let ft = fi + f.aero + f.roll + f.grade;
        match k {
            0 => speed,
            1 => self.accumulated(v).distance,
            2 => f.aero,
            3 => f.roll,
            4 => f.grade,
            5 => fi,
            6 => ft,
            7 => ft * speed,
            8 => self.accumulated(v).e_trac,
            9 => self.accumulated(v).e_brake,
            10 => self.axle_loads(&f, alpha, fi).0,
            11 => self.axle_loads(&f, alpha, fi).1,
            12 => self.traction_limits(speed, alpha).0,
            13 => self.traction_limits(speed, alpha).1,
            14 => 0.5 * self.p.m * speed * speed,
            15 => self.accumulated(v).e_pot,
            16 => alpha,
            17 => wind,
            _ => fi / self.p.m,
        }
    }
    fn stored_energy(&self, v: &View<'_>) -> f64 {
        let speed = self.point(v, false).0;
        0.5 * self.p.m * speed * speed + self.accumulated(v).e_pot
    }
    fn dissipated_power(&self, v: &View<'_>) -> f64 {
        let (speed, alpha, wind) = self.point(v, false);
        let f = self.p.forces(speed, alpha, wind);
        (f.aero + f.roll) * speed
    }
    fn params(&self) -> Vec<(&'static str, f64)> {
        let p = &self.p;
        vec![
            ("m", p.m),
            ("cr", p.cr),
            ("cr_v", p.cr_v),
            ("grade", p.grade),
            ("wind", p.wind),
            ("g", p.g),
            ("la", p.la),
            ("lb", p.lb),
            ("hg", p.hg),
            ("rd", p.rd),
            ("mu", p.mu),
        ]
    }
}

// ---------------------------------------------------------------------------
// Tyre: Pacejka's magic formula

/// Pacejka's magic formula `μ(s) = D·sin(C·atan(B·s − E·(B·s − atan(B·s))))`
/// (seed thesis eq. 4-15).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pacejka {
    /// Stiffness factor B.
    pub b: f64,
    /// Shape factor C.
    pub c: f64,
    /// Peak factor D.
    pub d: f64,
    /// Curvature factor E.
    pub e: f64,
}

impl Pacejka {
    /// The road presets of the seed thesis's table 4-3.
    pub const PRESETS: [(&'static str, Pacejka); 4] = [
        (
            "dry",
            Pacejka {
                b: 10.0,
                c: 1.9,
                d: 1.0,
                e: 0.97,
            },
        ),
        (
            "wet",
            Pacejka {
                b: 12.0,
                c: 2.3,
                d: 0.82,
                e: 1.0,
            },
        ),
        (
            "snow",
            Pacejka {
                b: 5.0,
                c: 2.0,
                d: 0.3,
                e: 1.0,
            },
        ),
        (
            "ice",
            Pacejka {
                b: 4.0,
                c: 2.0,
                d: 0.1,
                e: 1.0,
            },
        ),
    ];

    /// The preset named `road` (`dry`, `wet`, `snow`, `ice`; case-insensitive).
    pub fn road(road: &str) -> Option<Pacejka> {
        Self::PRESETS
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(road))
            .map(|(_, p)| *p)
    }

    fn phi(&self, s: f64) -> (f64, f64) {
        let bs = self.b * s;
        let phi = bs - self.e * (bs - bs.atan());
        let dphi = self.b - self.e * (self.b - self.b / (1.0 + bs * bs));
        (phi, dphi)
    }

    /// `(μ(s), dμ/ds)`.
    pub fn mu(&self, s: f64) -> (f64, f64) {
        let (phi, dphi) = self.phi(s);
        let arg = self.c * phi.atan();
        (
            self.d * arg.sin(),
            self.d * arg.cos() * self.c / (1.0 + phi * phi) * dphi,
        )
    }

    /// The slip in [0, 1] where |μ| is largest, and that μ: where
    /// `C·atan(φ) = π/2` (then μ = D) if that happens below full slip, else 1.
    pub fn peak(&self) -> (f64, f64) {
        let target = if self.c > 1.0 {
            (std::f64::consts::FRAC_PI_2 / self.c).tan()
        } else {
            f64::INFINITY
        };
        if self.phi(1.0).0 <= target {
            return (1.0, self.mu(1.0).0);
        }
        // φ(s) increases for E ≤ 1: bisection.
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if self.phi(mid).0 < target {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let s = 0.5 * (lo + hi);
        (s, self.mu(s).0)
    }
}

// ---------------------------------------------------------------------------
// Wheel with tyre slip

const WHEEL_T: [TerminalDecl; 2] = [
    TerminalDecl::new("hub", Domain::Rotational),
    TerminalDecl::new("body", Domain::Translational),
];

static WHEEL_P: [ParamSpec; 11] = [
    ParamSpec::new("r", "m", Default::Required, "effective wheel radius r_d").constraint(Constraint::Positive),
    ParamSpec::new(
        "j",
        "kg*m^2",
        Default::Required,
        "wheel inertia J_w (must be > 0 for the wheel to spin up)",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "b",
        "N*m*s/rad",
        Default::Value(0.0),
        "viscous friction at the hub (F_w·r_d = b·ω)",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new("fz", "N", Default::Required, "normal load on the wheel (or axle) P")
        .constraint(Constraint::Positive),
    ParamSpec::new("road", "text", Default::Unset, "road preset of table 4-3 (default dry)")
        .constraint(Constraint::Text),
    ParamSpec::new("pac_b", "1", Default::Unset, "magic formula B (overrides the preset)")
        .constraint(Constraint::Positive),
    ParamSpec::new("pac_c", "1", Default::Unset, "magic formula C (overrides the preset)")
        .constraint(Constraint::Positive),
    ParamSpec::new(
        "pac_d",
        "1",
        Default::Unset,
        "magic formula D, the peak friction (overrides the preset)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "pac_e",
        "1",
        Default::Unset,
        "magic formula E ≤ 1 (overrides the preset)",
    )
    .constraint(Constraint::Range(-100.0, 1.0)),
    ParamSpec::new(
        "v_min",
        "m/s",
        Default::Value(0.5),
        "slip regularisation: the slip's denominator is √(max(|r·ω|,|v|)² + v_min²)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new("wic", "rad/s", Default::Unset, "initial wheel speed (with UIC)"),
];

const WHEEL_Q: [QuantityDecl; 11] = [
    q!("w", "rad/s", "wheel speed ω"),
    q!("v_wheel", "m/s", "circumferential speed r·ω"),
    q!(
        "slip",
        "1",
        "slip s: (rω − v)/(rω) driving (4-9), −(v − rω)/v braking (4-10), regularised"
    ),
    q!("mu", "1", "friction coefficient μ(s) (4-15)"),
    q!("fx", "N", "tractive force on the body F_x = μ·F_z (4-11)"),
    q!("fz", "N", "normal load"),
    q!("fx_max", "N", "traction limit: the peak friction times the normal load"),
    q!("torque_road", "N*m", "road reaction torque r·F_x"),
    q!("p_slip", "W", "power lost in slip, F_x·(r·ω − v)"),
    q!("energy", "J", "kinetic energy ½·J·ω²"),
    q!(
        "spinning",
        "0|1",
        "1 when the slip is past the friction peak (|s| > s_peak)"
    ),
];

// The hub of both wheels: inertia `j` (its angular momentum a linear state
// when j > 0), the speed `wic` it starts from under UIC.

/// The hub's angular momentum `j·ω` as a state, when the hub has inertia.
fn hub_state(s: &mut Setup<'_>, h: Unknown, j: f64) -> Option<StateId> {
    (j > 0.0).then(|| s.linear_state("angular momentum", j * 1e-6, &[(h, j)]))
}

/// Integrate the hub's momentum at its speed: `(ω, dL/dt, a₀)`; `None` in
/// the UIC load, which only sets the state (from `wic` when given).
fn hub_momentum(
    l: &mut Load<'_>,
    h: Unknown,
    j: f64,
    wic: Option<f64>,
    mom: Option<StateId>,
) -> Option<(f64, f64, f64)> {
    let uic = l.mode() == Mode::InitUic;
    let w0 = if uic { wic.unwrap_or(l.x(h)) } else { l.x(h) };
    let (dmom, a0) = match mom {
        Some(m) => l.integrate(m, j * w0),
        None => (0.0, 0.0),
    };
    (!uic).then_some((w0, dmom, a0))
}

/// The hub speed: from the momentum when the hub has inertia (right at
/// `t = 0` of a UIC run too), else the hub node.
fn hub_speed(v: &View<'_>, h: Unknown, j: f64, mom: Option<StateId>) -> f64 {
    match mom {
        Some(m) => v.q(m, 0) / j,
        None => v.x(h),
    }
}

/// A wheel with tyre slip: wheel dynamics (4-12) and the tractive force by
/// Pacejka's magic formula (4-15) of a regularised slip.
#[derive(Debug, Clone)]
pub struct SlipWheel {
    name: String,
    r: f64,
    j: f64,
    b: f64,
    fz: f64,
    pac: Pacejka,
    peak: (f64, f64),
    v_min: f64,
    wic: Option<f64>,
    u: (Unknown, Unknown),
    slots: Option<[Slot; 4]>,
    mom: Option<StateId>,
}

/// `(s, ∂s/∂ω, ∂s/∂v)` of the regularised slip.
fn slip(r: f64, w: f64, v: f64, v_min: f64) -> (f64, f64, f64) {
    let a = r * w;
    let d = a - v;
    let (m, dm_da, dm_dv) = if a.abs() >= v.abs() {
        (a.abs(), a.signum(), 0.0)
    } else {
        (v.abs(), 0.0, v.signum())
    };
    let den = (m * m + v_min * v_min).sqrt();
    let dden = m / den;
    let s = d / den;
    let ds_da = 1.0 / den - d / (den * den) * dden * dm_da;
    let ds_dv = -1.0 / den - d / (den * den) * dden * dm_dv;
    (s, r * ds_da, ds_dv)
}

impl SlipWheel {
    /// Type description.
    pub const INFO: ComponentInfo = ComponentInfo {
        type_name: "slip_wheel",
        letter: None,
        doc: "wheel and tyre: J·dω/dt = τ − b·ω − r·F_x (4-12), F_x = μ(s)·F_z by the magic formula (4-15), road \
              presets dry|wet|snow|ice (table 4-3), slip regularised by a speed floor v_min",
        terminals: &WHEEL_T,
        params: &WHEEL_P,
        quantities: &WHEEL_Q,
    };

    /// A wheel with the given tyre.
    pub fn new(name: &str, r: f64, j: f64, b: f64, fz: f64, pac: Pacejka, v_min: f64) -> Result<Self, BuildError> {
        for (p, v, ok) in [
            ("r", r, r > 0.0),
            ("j", j, j >= 0.0),
            ("b", b, b >= 0.0),
            ("fz", fz, fz > 0.0),
            ("pac_b", pac.b, pac.b > 0.0),
            ("pac_c", pac.c, pac.c > 0.0),
            ("pac_d", pac.d, pac.d > 0.0),
            ("pac_e", pac.e, pac.e <= 1.0),
            ("v_min", v_min, v_min > 0.0),
        ] {
            if !ok || !v.is_finite() {
                return Err(bad(
                    name,
                    p,
                    v,
                    "expected a finite value in range (see `rcfsim components slip_wheel`)",
                ));
            }
        }
        Ok(SlipWheel {
            name: name.into(),
            r,
            j,
            b,
            fz,
            pac,
            peak: pac.peak(),
            v_min,
            wic: None,
            u: (Unknown::GROUND, Unknown::GROUND),
            slots: None,
            mom: None,
        })
    }

    /// From resolved parameters.
    pub fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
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
        w.wic = p.opt("wic");
        Ok(w)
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

    fn speeds(&self, v: &View<'_>) -> (f64, f64) {
        (hub_speed(v, self.u.0, self.j, self.mom), v.x(self.u.1))
    }
}

impl Component for SlipWheel {
    fn name(&self) -> &str {
        &self.name
    }
    fn type_name(&self) -> &'static str {
        Self::INFO.type_name
    }
    fn terminals(&self) -> &[TerminalDecl] {
        &WHEEL_T
    }
    fn is_linear(&self) -> bool {
        false
    }
    fn topology(&self) -> Vec<Branch> {
        let mut b = vec![Branch::new(0, 1, BranchKind::Conductive)];
        if self.j > 0.0 {
            b.push(Branch::new(0, Branch::REFERENCE, BranchKind::Capacitive));
        }
        b
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        let (h, y) = (s.terminal(0), s.terminal(1));
        self.u = (h, y);
        self.slots = Some([s.slot(h, h), s.slot(h, y), s.slot(y, h), s.slot(y, y)]);
        self.mom = hub_state(s, h, self.j);
        Ok(())
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let s = self.slots.expect("set up");
        let (h, y) = self.u;
        let Some((w0, dmom, a0)) = hub_momentum(l, h, self.j, self.wic, self.mom) else {
            return Ok(());
        };
        let v0 = l.x(y);
        let (fx, dfw, dfv, _, _) = self.force(w0, v0);
        let r = self.r;
        // Hub row: τ = dL/dt + b·ω + r·F_x.
        let ghh = a0 * self.j + self.b + r * dfw;
        let ghy = r * dfv;
        l.add_g(s[0], ghh);
        l.add_g(s[1], ghy);
        l.add_b(h, ghh * w0 + ghy * v0 - (dmom + self.b * w0 + r * fx));
        // Body row: the wheel pushes the body, F = −F_x into this terminal.
        l.add_g(s[2], -dfw);
        l.add_g(s[3], -dfv);
        l.add_b(y, -dfw * w0 - dfv * v0 + fx);
        Ok(())
    }
    fn quantities(&self) -> &[QuantityDecl] {
        &WHEEL_Q
    }
    fn quantity(&self, k: usize, v: &View<'_>) -> f64 {
        let (w, vb) = self.speeds(v);
        let (fx, _, _, s, mu) = self.force(w, vb);
        match k {
            0 => w,
            1 => self.r * w,
            2 => s,
            3 => mu,
            4 => fx,
            5 => self.fz,
            6 => self.peak.1 * self.fz,
            7 => self.r * fx,
            8 => fx * (self.r * w - vb),
            9 => 0.5 * self.j * w * w,
            _ => f64::from(u8::from(s.abs() > self.peak.0)),
        }
    }
    fn stored_energy(&self, v: &View<'_>) -> f64 {
        let w = self.speeds(v).0;
        0.5 * self.j * w * w
    }
    fn dissipated_power(&self, v: &View<'_>) -> f64 {
        let (w, vb) = self.speeds(v);
        let fx = self.force(w, vb).0;
        self.b * w * w + fx * (self.r * w - vb)
    }
    fn params(&self) -> Vec<(&'static str, f64)> {
        vec![
            ("r", self.r),
            ("j", self.j),
            ("b", self.b),
            ("fz", self.fz),
            ("pac_b", self.pac.b),
            ("pac_c", self.pac.c),
            ("pac_d", self.pac.d),
            ("pac_e", self.pac.e),
            ("v_min", self.v_min),
        ]
    }
}

// ---------------------------------------------------------------------------
// Rolling (no-slip) wheel

static ROLL_P: [ParamSpec; 4] = [
    ParamSpec::new("r", "m", Default::Required, "wheel radius").constraint(Constraint::Positive),
    ParamSpec::new("j", "kg*m^2", Default::Value(0.0), "wheel inertia").constraint(Constraint::NonNegative),
    ParamSpec::new("b", "N*m*s/rad", Default::Value(0.0), "viscous friction at the hub")
        .constraint(Constraint::NonNegative),
    ParamSpec::new("wic", "rad/s", Default::Unset, "initial wheel speed (with UIC)"),
];
const FORCE: [InternalDecl; 1] = [InternalDecl {
    name: "f",
    nature: Nature::through(Domain::Translational),
}];
const ROLL_Q: [QuantityDecl; 5] = [
    q!("w", "rad/s", "wheel speed ω = v/r"),
    q!("fx", "N", "tractive force on the body"),
    q!("torque", "N*m", "torque into the hub"),
    q!("p", "W", "power into the hub"),
    q!("energy", "J", "kinetic energy ½·J·ω²"),
];

/// A wheel that rolls without slip: `v = r·ω` (eq. 4-20 at the wheel), an
/// ideal transformer from the hub to the body; inertia and viscous
/// friction at the hub.
#[derive(Debug, Clone)]
pub struct RollingWheel {
    name: String,
    r: f64,
    j: f64,
    b: f64,
    wic: Option<f64>,
    u: (Unknown, Unknown, Unknown),
    slots: Option<[Slot; 5]>,
    mom: Option<StateId>,
}

impl RollingWheel {
    /// Type description.
    pub const INFO: ComponentInfo = ComponentInfo {
        type_name: "rolling_wheel",
        letter: None,
        doc: "no-slip wheel: v = r·ω (an ideal transformer hub → body), τ = J·dω/dt + b·ω + r·F_x; internal \
              unknown: the tractive force F_x",
        terminals: &WHEEL_T,
        params: &ROLL_P,
        quantities: &ROLL_Q,
    };

    /// A rolling wheel.
    pub fn new(name: &str, r: f64, j: f64, b: f64) -> Result<Self, BuildError> {
        for (p, v, ok) in [("r", r, r > 0.0), ("j", j, j >= 0.0), ("b", b, b >= 0.0)] {
            if !ok || !v.is_finite() {
                return Err(bad(name, p, v, "expected a finite value in range"));
            }
        }
        Ok(RollingWheel {
            name: name.into(),
            r,
            j,
            b,
            wic: None,
            u: (Unknown::GROUND, Unknown::GROUND, Unknown::GROUND),
            slots: None,
            mom: None,
        })
    }

    /// From resolved parameters.
    pub fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        let mut w = Self::new(name, p.get("r"), p.get("j"), p.get("b"))?;
        w.wic = p.opt("wic");
        Ok(w)
    }

    fn vals(&self, v: &View<'_>) -> (f64, f64) {
        (hub_speed(v, self.u.0, self.j, self.mom), v.x(self.u.2))
    }
}

impl Component for RollingWheel {
    fn name(&self) -> &str {
        &self.name
    }
    fn type_name(&self) -> &'static str {
        Self::INFO.type_name
    }
    fn terminals(&self) -> &[TerminalDecl] {
        &WHEEL_T
    }
    fn internals(&self) -> &[InternalDecl] {
        &FORCE
    }
    fn topology(&self) -> Vec<Branch> {
        let mut b = vec![Branch::new(0, 1, BranchKind::AcrossSource)];
        if self.j > 0.0 {
            b.push(Branch::new(0, Branch::REFERENCE, BranchKind::Capacitive));
        }
        b
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        let (h, y, f) = (s.terminal(0), s.terminal(1), s.internal(0));
        self.u = (h, y, f);
        self.slots = Some([s.slot(h, h), s.slot(h, f), s.slot(y, f), s.slot(f, h), s.slot(f, y)]);
        self.mom = hub_state(s, h, self.j);
        Ok(())
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let s = self.slots.expect("set up");
        let (h, _, _) = self.u;
        let Some((w0, dmom, a0)) = hub_momentum(l, h, self.j, self.wic, self.mom) else {
            return Ok(());
        };
        // Hub: τ = dL/dt + b·ω + r·f; body: −f; constraint: r·ω − v = 0.
        let g = a0 * self.j + self.b;
        l.add_g(s[0], g);
        l.add_g(s[1], self.r);
        l.add_b(h, g * w0 - dmom - self.b * w0);
        l.add_g(s[2], -1.0);
        l.add_g(s[3], self.r);
        l.add_g(s[4], -1.0);
        Ok(())
    }
    fn quantities(&self) -> &[QuantityDecl] {
        &ROLL_Q
    }
    fn quantity(&self, k: usize, v: &View<'_>) -> f64 {
        let (w, f) = self.vals(v);
        let dmom = self.mom.map_or(0.0, |m| v.qdot(m, 0));
        let tau = dmom + self.b * w + self.r * f;
        match k {
            0 => w,
            1 => f,
            2 => tau,
            3 => tau * w,
            _ => 0.5 * self.j * w * w,
        }
    }
    fn stored_energy(&self, v: &View<'_>) -> f64 {
        let w = self.vals(v).0;
        0.5 * self.j * w * w
    }
    fn dissipated_power(&self, v: &View<'_>) -> f64 {
        let w = self.vals(v).0;
        self.b * w * w
    }
    fn params(&self) -> Vec<(&'static str, f64)> {
        vec![("r", self.r), ("j", self.j), ("b", self.b)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The traction limits (4-16, 4-17) are the fixed points of
    /// `F_t = μ·W(F_t)` with the axle loads of 4-13 in quasi-steady motion
    /// (`M·a + F_aero + F_grade = F_t − F_roll`): 1e-9 relative (round-off).
    #[test]
    fn traction_limits_are_mu_times_the_axle_load_they_imply() {
        let given = [
            ("m", 19_500.0),
            ("cr", 0.012),
            ("la", 4.3),
            ("lb", 2.9),
            ("hg", 1.2),
            ("rd", 0.47),
            ("mu", 0.82),
        ];
        let p = ParamValues::resolve(&BODY_P, "veh", &given).unwrap();
        let b = VehicleBody::from_params("veh", &p).unwrap();
        for alpha in [0.0, 0.04, -0.03] {
            let (front, rear) = b.traction_limits(0.0, alpha);
            let f = b.p.forces(5.0, alpha, 0.0);
            let roll = b.p.m * b.p.g * b.p.cr * alpha.cos();
            let forces = Forces { aero: 0.0, roll, ..f };
            for (ft, axle) in [(front, 0), (rear, 1)] {
                let fi = ft - roll - forces.grade;
                let (wf, wr) = b.axle_loads(&forces, alpha, fi);
                let w = if axle == 0 { wf } else { wr };
                assert!(
                    (b.p.mu * w - ft).abs() < 1e-9 * ft,
                    "α {alpha}, axle {axle}: {ft} vs μ·W {}",
                    b.p.mu * w
                );
                assert!((wf + wr - b.p.m * b.p.g * alpha.cos()).abs() < 1e-9 * wf);
            }
            assert!(rear > front, "a rear-engined layout (la > lb) grips better at the rear");
        }
    }
}
