//! The vehicle body (seed thesis eq. 4-7): a mass with aerodynamic drag
//! (with wind), rolling resistance and grade against the ground frame; the
//! normal axle loads (4-13) and the traction limits (4-16, 4-17) it
//! implies. The grade and the wind are parameters, or signal inputs on the
//! conditional terminals `grade` (`grade_in=1`) and `wind` (`wind_in=1`).

use rcfsim_core::component::{
    Accept, Branch, BranchKind, Descriptor, FromParams, Hooks, Load, Mode, QuantityDecl, Setup, TerminalDecl, View,
};
use rcfsim_core::domain::Domain;
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::integrate::StateId;
use rcfsim_core::matrix::{Slot, Unknown};
use rcfsim_core::param::{Constraint, ParamDefault, ParamSpec, ParamValues};
use rcfsim_core::Component;

/// The speed node, then the two conditional inputs in declaration order.
const BODY_T: [TerminalDecl; 3] = [
    TerminalDecl::new("v", Domain::Translational),
    TerminalDecl::conditional("grade", Domain::Signal, "grade_in"),
    TerminalDecl::conditional("wind", Domain::Signal, "wind_in"),
];
/// The speed node and the wind input (the grade from its parameter).
const BODY_T_WIND: [TerminalDecl; 2] = [BODY_T[0], BODY_T[2]];

static BODY_P: [ParamSpec; 18] = [
    ParamSpec::new("m", "kg", ParamDefault::Required, "total vehicle mass M").constraint(Constraint::Positive),
    ParamSpec::new("cd", "1", ParamDefault::Value(0.0), "aerodynamic drag coefficient Cd")
        .constraint(Constraint::NonNegative),
    ParamSpec::new("area", "m^2", ParamDefault::Value(0.0), "frontal area A")
        .aliases(&["af"])
        .constraint(Constraint::NonNegative),
    ParamSpec::new("rho", "kg/m^3", ParamDefault::Value(1.225), "air density").constraint(Constraint::NonNegative),
    ParamSpec::new(
        "cr",
        "1",
        ParamDefault::Value(0.0),
        "rolling resistance coefficient (at zero speed)",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "cr_v",
        "s/m",
        ParamDefault::Value(0.0),
        "speed-dependent rolling resistance: Cr(v) = cr + cr_v·|v| (eq. 4-4: cr = 0.01, cr_v = 3.6e-4)",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "v_reg",
        "m/s",
        ParamDefault::Value(0.01),
        "rolling resistance goes through zero speed as tanh(v/v_reg)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "grade",
        "rad",
        ParamDefault::Value(0.0),
        "road grade angle α, uphill positive (when the grade input is not connected)",
    )
    .constraint(Constraint::Range(-1.5, 1.5)),
    ParamSpec::new(
        "wind",
        "m/s",
        ParamDefault::Value(0.0),
        "head-wind speed v_w, positive against the motion (when the wind input is not connected)",
    ),
    ParamSpec::flag(
        "grade_in",
        "1: the grade input terminal `grade` (rad) is present and replaces the parameter",
    ),
    ParamSpec::flag(
        "wind_in",
        "1: the wind input terminal `wind` (m/s) is present and replaces the parameter",
    ),
    ParamSpec::new("g", "m/s^2", ParamDefault::Value(9.80665), "gravity (standard)").constraint(Constraint::Positive),
    ParamSpec::new(
        "la",
        "m",
        ParamDefault::Value(1.0),
        "centre of gravity behind the front axle (axle loads only)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "lb",
        "m",
        ParamDefault::Value(1.0),
        "centre of gravity ahead of the rear axle (axle loads only)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "hg",
        "m",
        ParamDefault::Value(0.5),
        "height of the centre of gravity (axle loads only)",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "rd",
        "m",
        ParamDefault::Value(0.5),
        "wheel radius in the load transfer and traction limits (4-13, 4-16, 4-17)",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "mu",
        "1",
        ParamDefault::Value(1.0),
        "peak tyre-road friction in the traction limits (4-16, 4-17); 1 = dry tarmac",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new("ic", "m/s", ParamDefault::Unset, "initial speed (with UIC)"),
];

const BODY_Q: [QuantityDecl; 19] = [
    QuantityDecl::new("speed", "m/s", "vehicle speed v"),
    QuantityDecl::new("distance", "m", "distance travelled, ∫v dt"),
    QuantityDecl::new("f_aero", "N", "aerodynamic drag ½ρACd(v+v_w)|v+v_w| (4-5)"),
    QuantityDecl::new("f_roll", "N", "rolling resistance M·g·Cr(v)·cos α (4-3, 4-4)"),
    QuantityDecl::new("f_grade", "N", "grade resistance M·g·sin α (4-6)"),
    QuantityDecl::new("f_inertia", "N", "inertial force M·dv/dt"),
    QuantityDecl::new(
        "f_tract",
        "N",
        "tractive force at the road (drawn from the node), eq. 4-7",
    ),
    QuantityDecl::new(
        "p_road",
        "W",
        "traction (> 0) or braking (< 0) power at the road, F_t·v",
    ),
    QuantityDecl::new("e_traction", "J", "∫ road work over the steps where it is positive"),
    QuantityDecl::new(
        "e_braking",
        "J",
        "∫ road work over the steps where it is negative (≤ 0)",
    ),
    QuantityDecl::new("load_front", "N", "normal load on the front axle W_f (4-13)"),
    QuantityDecl::new("load_rear", "N", "normal load on the rear axle W_r (4-13)"),
    QuantityDecl::new("ft_max_front", "N", "traction limit of front-wheel drive μ·W_f (4-16)"),
    QuantityDecl::new(
        "ft_max_rear",
        "N",
        "traction limit of rear-wheel drive μ·W_r (4-17, sign-corrected)",
    ),
    QuantityDecl::new("energy", "J", "kinetic energy ½·M·v²"),
    QuantityDecl::new("e_pot", "J", "potential energy gained, ∫F_grade·v dt"),
    QuantityDecl::new("grade", "rad", "road grade angle α"),
    QuantityDecl::new("wind", "m/s", "head-wind speed"),
    QuantityDecl::new("a", "m/s^2", "acceleration dv/dt"),
];

/// The body's constants.
#[derive(Debug, Clone, Copy)]
struct BodyParams {
    m: f64,
    /// ½·ρ·A·Cd.
    ka: f64,
    cr: f64,
    cr_v: f64,
    v_reg: f64,
    /// The grade when the `grade` input is absent.
    grade: f64,
    /// The wind when the `wind` input is absent.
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
    /// The forces of 4-3 to 4-6 at speed `v`, grade `alpha`, wind `wind`.
    fn forces(&self, v: f64, alpha: f64, wind: f64) -> Forces {
        let u = v + wind;
        let aero = self.ka * u * u.abs();
        let daero = 2.0 * self.ka * u.abs();
        let (sa, ca) = crate::generic::sin_cos(alpha);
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

/// The quantities accumulated over the accepted steps.
#[derive(Debug, Clone, Copy, Default)]
struct BodyAcc {
    distance: f64,
    e_pot: f64,
    e_trac: f64,
    e_brake: f64,
}

/// A signal input of the body (the grade or the wind): its node and the
/// slot of the speed row against it.
#[derive(Debug, Clone, Copy)]
struct Input {
    node: Unknown,
    slot: Slot,
}

/// The wiring of a [`VehicleBody`].
#[derive(Debug, Clone, Copy)]
pub struct BodyWiring {
    /// The speed node.
    v: Unknown,
    /// `(v, v)`.
    vv: Slot,
    /// The grade input, when its terminal is present.
    grade: Option<Input>,
    /// The wind input, when its terminal is present.
    wind: Option<Input>,
    /// The momentum `M·v`.
    momentum: StateId,
}

/// Longitudinal vehicle dynamics (seed thesis eq. 4-7): a mass with
/// aerodynamic drag (with wind), rolling resistance and grade, against the
/// ground frame. Conditional signal inputs for the grade angle (rad) and
/// the head-wind speed (m/s); normal axle loads and traction limits
/// reported.
#[derive(Debug, Clone)]
pub struct VehicleBody {
    name: String,
    p: BodyParams,
    ic: Option<f64>,
    /// The `grade` terminal is present.
    grade_in: bool,
    /// The `wind` terminal is present.
    wind_in: bool,
    acc: BodyAcc,
}

impl FromParams for VehicleBody {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "vehicle_body",
        letter: None,
        doc: "vehicle body, eq. 4-7: M·dv/dt = F_t − F_aero − F_roll − F_grade; conditional signal inputs \
              grade (rad, grade_in=1) and head wind (m/s, wind_in=1); axle loads with load transfer (4-13), traction \
              limits (4-16, 4-17)",
        terminals: &BODY_T,
        internals: &[],
        params: &BODY_P,
        quantities: &BODY_Q,
    };

    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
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
            grade_in: p.flag("grade_in"),
            wind_in: p.flag("wind_in"),
            acc: BodyAcc::default(),
        })
    }
}

impl VehicleBody {
    /// A body from its main constants (the rest at their defaults):
    /// mass, `½·ρ·A·Cd` is formed from `rho`, `area`, `cd`; rolling `cr`.
    pub fn new(name: &str, m: f64, cd: f64, area: f64, rho: f64, cr: f64) -> Result<Self, BuildError> {
        let p = ParamValues::resolve(
            Self::DESCRIPTOR.params,
            name,
            &[("m", m), ("cd", cd), ("area", area), ("rho", rho), ("cr", cr)],
        )?;
        Self::from_params(name, &p)
    }

    /// With the `grade` input terminal (`grade_in=1`) or without.
    pub fn with_grade(mut self, on: bool) -> Self {
        self.grade_in = on;
        self
    }

    /// With the `wind` input terminal (`wind_in=1`) or without.
    pub fn with_wind(mut self, on: bool) -> Self {
        self.wind_in = on;
        self
    }

    /// With the first `n` of the two inputs (0, 1 or 2): the grade, then
    /// the wind.
    pub fn with_inputs(self, n: usize) -> Self {
        self.with_grade(n >= 1).with_wind(n >= 2)
    }

    /// (v, α, v_w) at the present point, or at the last accepted one.
    fn point(&self, w: &BodyWiring, v: &View<'_>, prev: bool) -> (f64, f64, f64) {
        let x = |u: Unknown| if prev { v.x_prev(u) } else { v.x(u) };
        let speed = v.q(w.momentum, usize::from(prev)) / self.p.m;
        let alpha = w.grade.map_or(self.p.grade, |g| x(g.node));
        let wind = w.wind.map_or(self.p.wind, |i| x(i.node));
        (speed, alpha, wind)
    }

    /// The increments of the accumulated quantities over the step that
    /// ends at the view's present point: distance, potential energy, road
    /// work (trapezoidal in the step).
    fn increments(&self, w: &BodyWiring, v: &View<'_>) -> BodyAcc {
        let h = v.time() - v.time_prev();
        if h <= 0.0 || v.mode() != Mode::Tran {
            return BodyAcc::default();
        }
        let (v1, a1, w1) = self.point(w, v, false);
        let (v0, a0, w0) = self.point(w, v, true);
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

    /// The accumulated quantities at the view's present point.
    fn accumulated(&self, w: &BodyWiring, v: &View<'_>) -> BodyAcc {
        let d = self.increments(w, v);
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

    /// Accept hook: add the step's increments to the accumulated quantities.
    fn accept_step(&mut self, w: &BodyWiring, a: &mut Accept<'_>) {
        self.acc = self.accumulated(w, a.view());
    }

    /// Settle hook: the start of a run, the accumulated quantities begin at
    /// zero.
    fn start_run(&mut self, _w: &BodyWiring, _v: &View<'_>) -> bool {
        self.acc = BodyAcc::default();
        false
    }
}

impl Component for VehicleBody {
    type Wiring = BodyWiring;
    const HOOKS: Hooks<Self> = Hooks {
        accept: Some(Self::accept_step),
        settle: Some(Self::start_run),
        ..Hooks::NONE
    };

    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn terminals(&self) -> &[TerminalDecl] {
        match (self.grade_in, self.wind_in) {
            (false, false) => &BODY_T[..1],
            (true, false) => &BODY_T[..2],
            (false, true) => &BODY_T_WIND,
            (true, true) => &BODY_T,
        }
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
    fn setup(&self, s: &mut Setup<'_>) -> Result<BodyWiring, BuildError> {
        let v = s.terminal(0);
        let vv = s.slot(v, v);
        let mut input = |name: &str| {
            let node = s.port(name)?;
            Some(Input {
                node,
                slot: s.slot(v, node),
            })
        };
        let (grade, wind) = (input("grade"), input("wind"));
        let momentum = s.linear_state("momentum", self.p.m * 1e-6, &[(v, self.p.m)]);
        Ok(BodyWiring {
            v,
            vv,
            grade,
            wind,
            momentum,
        })
    }
    fn load(&mut self, w: &BodyWiring, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let v = w.v;
        let uic = l.mode() == Mode::InitUic;
        let v0 = if uic { self.ic.unwrap_or(l.x(v)) } else { l.x(v) };
        let (dmom, a0) = l.integrate(w.momentum, self.p.m * v0);
        if uic {
            return Ok(());
        }
        let al = w.grade.map_or(self.p.grade, |g| l.x(g.node));
        let w0 = w.wind.map_or(self.p.wind, |i| l.x(i.node));
        let f = self.p.forces(v0, al, w0);
        // Speed row: F_t = dL/dt + F_aero + F_roll + F_grade, linearised
        // in v and the inputs.
        let gv = a0 * self.p.m + f.dv;
        l.add_g(w.vv, gv);
        let mut b = gv * v0 - (dmom + f.aero + f.roll + f.grade);
        if let Some(g) = w.grade {
            l.add_g(g.slot, f.da);
            b += f.da * al;
        }
        if let Some(i) = w.wind {
            l.add_g(i.slot, f.dw);
            b += f.dw * w0;
        }
        l.add_b(v, b);
        Ok(())
    }
    fn quantity(&self, w: &BodyWiring, k: usize, v: &View<'_>) -> f64 {
        let (speed, alpha, wind) = self.point(w, v, false);
        let f = self.p.forces(speed, alpha, wind);
        let fi = v.qdot(w.momentum, 0);
        let ft = fi + f.aero + f.roll + f.grade;
        match k {
            0 => speed,
            1 => self.accumulated(w, v).distance,
            2 => f.aero,
            3 => f.roll,
            4 => f.grade,
            5 => fi,
            6 => ft,
            7 => ft * speed,
            8 => self.accumulated(w, v).e_trac,
            9 => self.accumulated(w, v).e_brake,
            10 => self.axle_loads(&f, alpha, fi).0,
            11 => self.axle_loads(&f, alpha, fi).1,
            12 => self.traction_limits(speed, alpha).0,
            13 => self.traction_limits(speed, alpha).1,
            14 => 0.5 * self.p.m * speed * speed,
            15 => self.accumulated(w, v).e_pot,
            16 => alpha,
            17 => wind,
            _ => fi / self.p.m,
        }
    }
    fn stored_energy(&self, w: &BodyWiring, v: &View<'_>) -> f64 {
        let speed = self.point(w, v, false).0;
        0.5 * self.p.m * speed * speed + self.accumulated(w, v).e_pot
    }
    fn dissipated_power(&self, w: &BodyWiring, v: &View<'_>) -> f64 {
        let (speed, alpha, wind) = self.point(w, v, false);
        let f = self.p.forces(speed, alpha, wind);
        (f.aero + f.roll) * speed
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

    /// Each combination of the flags presents the descriptor's terminals
    /// whose flag is on, in declaration order.
    #[test]
    fn present_terminals_follow_the_flags() {
        let b = VehicleBody::new("veh", 1000.0, 0.0, 0.0, 1.2, 0.0).unwrap();
        for (grade, wind) in [(false, false), (true, false), (false, true), (true, true)] {
            let b = b.clone().with_grade(grade).with_wind(wind);
            let expect = VehicleBody::DESCRIPTOR.present_terminals(|f| match f {
                "grade_in" => grade,
                "wind_in" => wind,
                _ => unreachable!("no other flag"),
            });
            assert_eq!(b.terminals(), &expect[..], "grade {grade}, wind {wind}");
        }
        let p = ParamValues::resolve(&BODY_P, "veh", &[("m", 1000.0), ("wind_in", 1.0)]).unwrap();
        let names: Vec<_> = VehicleBody::from_params("veh", &p)
            .unwrap()
            .terminals()
            .iter()
            .map(|t| t.name)
            .collect();
        assert_eq!(names, ["v", "wind"]);
    }
}
