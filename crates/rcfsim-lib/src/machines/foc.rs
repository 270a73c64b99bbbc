//! [`Foc`]: field-oriented control of a [`Pmsm`](super::Pmsm): MTPA
//! current references for a torque command, dq current PIs tuned by a
//! bandwidth, decoupling feed-forward, the inverter's voltage limit with
//! back-calculation anti-windup.

use rcfsim_core::component::{
    Branch, BranchKind, Descriptor, FromParams, Hooks, InternalDecl, Load, Mode, QuantityDecl, Setup, TerminalDecl,
    View,
};
use rcfsim_core::domain::{Domain, Nature};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::integrate::StateId;
use rcfsim_core::matrix::{Slot, Unknown};
use rcfsim_core::param::{check_param, Constraint, ParamDefault, ParamSpec, ParamValues};
use rcfsim_core::Component;

const fn sig(name: &'static str) -> TerminalDecl {
    TerminalDecl::new(name, Domain::Signal)
}

/// Inputs: torque command, measured dq currents, shaft speed, bus voltage;
/// outputs: the dq voltage commands.
const TERMS: [TerminalDecl; 7] = [
    sig("tref"),
    sig("id"),
    sig("iq"),
    sig("w"),
    sig("vdc"),
    sig("vd"),
    sig("vq"),
];
static PARAMS: [ParamSpec; 8] = [
    ParamSpec::new("rs", "Ohm", ParamDefault::Required, "the machine's stator resistance")
        .constraint(Constraint::NonNegative),
    ParamSpec::new("ld", "H", ParamDefault::Required, "the machine's d-axis inductance")
        .constraint(Constraint::Positive),
    ParamSpec::new("lq", "H", ParamDefault::Required, "the machine's q-axis inductance")
        .constraint(Constraint::Positive),
    ParamSpec::new("psi", "Wb", ParamDefault::Required, "the machine's magnet flux linkage")
        .constraint(Constraint::NonNegative),
    ParamSpec::new("pp", "1", ParamDefault::Required, "the machine's pole pairs").constraint(Constraint::Positive),
    ParamSpec::new(
        "wc",
        "rad/s",
        ParamDefault::Required,
        "current-loop bandwidth: kp = wc·L, ki = wc·Rs (closed loop 1/(1 + s/wc))",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new("i_max", "A", ParamDefault::Required, "current limit |i_dq| ≤ i_max")
        .constraint(Constraint::Positive),
    ParamSpec::new(
        "kt",
        "1/s",
        ParamDefault::Unset,
        "back-calculation anti-windup gain, dx/dt = ki·e + kt·(v − u) (default wc)",
    )
    .constraint(Constraint::Positive),
];
const QUANTITIES: [QuantityDecl; 8] = [
    QuantityDecl::new("id_ref", "A", "MTPA d-axis current reference"),
    QuantityDecl::new("iq_ref", "A", "MTPA q-axis current reference"),
    QuantityDecl::new("t_ref", "N*m", "torque of the references (the command within i_max)"),
    QuantityDecl::new(
        "ud",
        "V",
        "d-axis PI output with feed-forward, before the voltage limit",
    ),
    QuantityDecl::new(
        "uq",
        "V",
        "q-axis PI output with feed-forward, before the voltage limit",
    ),
    QuantityDecl::new("v_max", "V", "voltage limit v_dc/√3"),
    QuantityDecl::new("xd", "V", "d-axis integral part"),
    QuantityDecl::new("xq", "V", "q-axis integral part"),
];

/// MTPA current references for a torque command and their derivatives
/// with respect to it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MtpaRefs {
    /// d-axis current reference (A).
    pub id: f64,
    /// q-axis current reference (A).
    pub iq: f64,
    /// `∂id*/∂τ*`.
    pub did_dt: f64,
    /// `∂iq*/∂τ*`.
    pub diq_dt: f64,
    /// The command asked for more than `i_max` gives: the references sit on
    /// the current limit.
    pub limited: bool,
}

/// Field-oriented current control of a PMSM (amplitude-invariant dq, the
/// same frame and parameters as [`Pmsm`](super::Pmsm)).
///
/// ```text
/// (id*, iq*) = MTPA(τ*) within |i| ≤ i_max
/// ud = kp_d·(id* − id) + xd − ωe·Lq·iq          ωe = pp·ω, kp_d = wc·Ld
/// uq = kp_q·(iq* − iq) + xq + ωe·(Ld·id + ψ)    kp_q = wc·Lq
/// (vd, vq) = u·min(1, (v_dc/√3)/|u|)
/// dx/dt = ki·e + kt·(v − u)                     ki = wc·Rs (back-calculation)
/// ```
///
/// The PI zero `ki/kp = Rs/L` cancels the stator pole, so with exact
/// decoupling each axis closes to `1/(1 + s/wc)`. At the operating point
/// the integrals are 0.
#[derive(Debug, Clone)]
pub struct Foc {
    name: String,
    rs: f64,
    ld: f64,
    lq: f64,
    psi: f64,
    pp: f64,
    wc: f64,
    i_max: f64,
    kt: f64,
    /// Seen at an accepted point (observe hook): the torque command beyond
    /// the current limit (the largest), the voltage limit engaged (first time).
    over_current: Option<(f64, f64)>,
    over_voltage: Option<f64>,
}

/// The wiring of a [`Foc`].
#[derive(Debug, Clone, Copy)]
pub struct FocWiring {
    /// tref, id, iq, w, vdc, xd, xq, vd, vq.
    cols: [Unknown; 9],
    /// Rows vd, vq, xd, xq × the columns.
    jac: [[Slot; 9]; 4],
    qd: StateId,
    qq: StateId,
}

/// The controller's evaluation at a point: values and partials of the
/// rows' functions over the nine columns.
struct Eval {
    refs: MtpaRefs,
    u: [f64; 2],
    v: [f64; 2],
    du: [[f64; 9]; 2],
    dv: [[f64; 9]; 2],
    vmax: f64,
}

impl FromParams for Foc {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "foc",
        letter: None,
        doc: "field-oriented control of a PMSM: MTPA references within i_max, dq current PIs of bandwidth wc with \
              decoupling, voltage limit v_dc/√3 with back-calculation anti-windup; torque command in, vd vq out",
        terminals: &TERMS,
        internals: &[
            InternalDecl::new("xd", Nature::across(Domain::Signal)),
            InternalDecl::new("xq", Nature::across(Domain::Signal)),
        ],
        params: &PARAMS,
        quantities: &QUANTITIES,
    };
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        let c = Self::new(
            name,
            [p.get("rs"), p.get("ld"), p.get("lq"), p.get("psi"), p.get("pp")],
            p.get("wc"),
            p.get("i_max"),
        )?;
        match p.opt("kt") {
            Some(kt) => c.with_tracking(kt),
            None => Ok(c),
        }
    }
}

impl Foc {
    /// A controller for the machine `[rs, ld, lq, psi, pp]` with current
    /// bandwidth `wc` and current limit `i_max` (anti-windup gain `wc`).
    pub fn new(name: &str, machine: [f64; 5], wc: f64, i_max: f64) -> Result<Self, BuildError> {
        let check = |param: &str, v: f64| check_param(Self::DESCRIPTOR.params, name, param, v);
        let [rs, ld, lq, psi, pp] = machine;
        let c = Foc {
            name: name.into(),
            rs: check("rs", rs)?,
            ld: check("ld", ld)?,
            lq: check("lq", lq)?,
            psi: check("psi", psi)?,
            pp: check("pp", pp)?,
            wc: check("wc", wc)?,
            i_max: check("i_max", i_max)?,
            kt: wc,
            over_current: None,
            over_voltage: None,
        };
        if c.psi == 0.0 && c.ld == c.lq {
            // No magnet and no saliency: the machine makes no torque.
            return Err(BuildError::BadParameter {
                component: name.into(),
                param: "psi".into(),
                value: psi,
                expected: "expected a magnet flux above 0 or ld ≠ lq (else the machine makes no torque)".into(),
            });
        }
        Ok(c)
    }

    /// Back-calculation gain `kt` > 0.
    pub fn with_tracking(mut self, kt: f64) -> Result<Self, BuildError> {
        self.kt = check_param(Self::DESCRIPTOR.params, &self.name, "kt", kt)?;
        Ok(self)
    }

    /// Along the MTPA curve at current magnitude `i`: (id, iq ≥ 0, τ) and
    /// `dτ/di`, `did/di`, `diq/di`. With `Δ = Lq − Ld`, `S = √(ψ² + 8Δ²i²)`:
    /// `id = (ψ − S)/(4Δ) = −2Δi²/(ψ + S)` (the second form exact at Δ = 0,
    /// id = 0 for a surface machine), `iq = √(i² − id²)`.
    fn on_curve(&self, i: f64) -> ([f64; 3], [f64; 3]) {
        let dl = self.lq - self.ld;
        let s = (self.psi * self.psi + 8.0 * dl * dl * i * i).sqrt();
        let id = if i == 0.0 {
            0.0
        } else {
            -2.0 * dl * i * i / (self.psi + s)
        };
        let iq = (i * i - id * id).max(0.0).sqrt();
        let did = if i == 0.0 { 0.0 } else { -2.0 * dl * i / s };
        let diq = if iq > 1e-12 * self.i_max {
            (i - id * did) / iq
        } else if self.psi > 0.0 {
            1.0
        } else {
            std::f64::consts::FRAC_1_SQRT_2
        };
        let k = 1.5 * self.pp;
        let t = k * iq * (self.psi - dl * id);
        let dt = k * (diq * (self.psi - dl * id) - dl * did * iq);
        ([id, iq, t], [dt, did, diq])
    }

    /// MTPA references for the torque command `t`: the least current
    /// magnitude that makes `|t|` (solved on the curve by safeguarded
    /// Newton), capped at `i_max`. No allocation.
    pub fn mtpa(&self, t: f64) -> MtpaRefs {
        let target = t.abs();
        let (lim, dlim) = self.on_curve(self.i_max);
        let (i, limited) = if target >= lim[2] {
            (self.i_max, true)
        } else {
            let (mut lo, mut hi) = (0.0, self.i_max);
            let mut i = (target / lim[2]) * self.i_max;
            for _ in 0..100 {
                let (v, d) = self.on_curve(i);
                let f = v[2] - target;
                if f > 0.0 {
                    hi = i;
                } else {
                    lo = i;
                }
                if f == 0.0 {
                    break;
                }
                let mut next = if d[0] > 0.0 { i - f / d[0] } else { 0.5 * (lo + hi) };
                if !(next >= lo && next <= hi) {
                    next = 0.5 * (lo + hi);
                }
                let done = (next - i).abs() <= 1e-14 * self.i_max;
                i = next;
                if done || hi - lo <= 1e-15 * self.i_max {
                    break;
                }
            }
            (i, false)
        };
        let (v, d) = if limited { (lim, dlim) } else { self.on_curve(i) };
        // di/d|τ| on the curve (0 on the limit); d|τ|/dτ = sign(τ).
        let di = if limited || d[0] <= 0.0 { 0.0 } else { 1.0 / d[0] };
        let sg = if t < 0.0 { -1.0 } else { 1.0 };
        MtpaRefs {
            id: v[0],
            iq: sg * v[1],
            did_dt: sg * d[1] * di,
            diq_dt: d[2] * di,
            limited,
        }
    }

    fn torque(&self, id: f64, iq: f64) -> f64 {
        1.5 * self.pp * (self.psi * iq + (self.ld - self.lq) * id * iq)
    }

    /// Values and partials at `x` = (tref, id, iq, w, vdc, xd, xq, ·, ·).
    fn eval(&self, x: &[f64; 9]) -> Eval {
        self.eval_limited(x, true)
    }

    /// [`Foc::eval`], with the voltage limit lifted when `limit` is false
    /// (the operating point's limit relaxation).
    fn eval_limited(&self, x: &[f64; 9], limit: bool) -> Eval {
        let [t, id, iq, w, vdc, xd, xq, _, _] = *x;
        let refs = self.mtpa(t);
        let (kd, kq) = (self.wc * self.ld, self.wc * self.lq);
        let we = self.pp * w;
        let u = [
            kd * (refs.id - id) + xd - we * self.lq * iq,
            kq * (refs.iq - iq) + xq + we * (self.ld * id + self.psi),
        ];
        let mut du = [[0.0; 9]; 2];
        du[0][..6].copy_from_slice(&[kd * refs.did_dt, -kd, -we * self.lq, -self.pp * self.lq * iq, 0.0, 1.0]);
        du[1][..7].copy_from_slice(&[
            kq * refs.diq_dt,
            we * self.ld,
            -kq,
            self.pp * (self.ld * id + self.psi),
            0.0,
            0.0,
            1.0,
        ]);
        // Voltage limit: v = u·vmax/|u| beyond vmax = v_dc/√3.
        let vmax = vdc.max(0.0) / 3f64.sqrt();
        let m = u[0].hypot(u[1]);
        if m <= vmax || !limit {
            return Eval {
                refs,
                u,
                v: u,
                du,
                dv: du,
                vmax,
            };
        }
        let s = vmax / m;
        let m3 = m * m * m;
        let dsdu = [-vmax * u[0] / m3, -vmax * u[1] / m3];
        let dsdvdc = if vdc > 0.0 { 1.0 / (3f64.sqrt() * m) } else { 0.0 };
        let mut dv = [[0.0; 9]; 2];
        for k in 0..2 {
            for c in 0..9 {
                // ∂(u_k·s)/∂c = s·∂u_k/∂c + u_k·(∂s/∂u · ∂u/∂c + ∂s/∂vdc·δ).
                let ds = dsdu[0] * du[0][c] + dsdu[1] * du[1][c] + if c == 4 { dsdvdc } else { 0.0 };
                dv[k][c] = s * du[k][c] + u[k] * ds;
            }
        }
        Eval {
            refs,
            u,
            v: [u[0] * s, u[1] * s],
            du,
            dv,
            vmax,
        }
    }

    fn vals(w: &FocWiring, v: &View<'_>) -> [f64; 9] {
        w.cols.map(|c| v.x(c))
    }

    /// Observe hook: note the current and voltage limits engaging.
    fn observe(&mut self, w: &FocWiring, v: &View<'_>) {
        let x = Self::vals(w, v);
        let e = self.eval(&x);
        if e.refs.limited {
            let t = x[0].abs();
            if self.over_current.is_none_or(|(_, t0)| t > t0) {
                self.over_current = Some((v.time(), t));
            }
        }
        if e.u[0].hypot(e.u[1]) > e.vmax * (1.0 + 1e-9) && self.over_voltage.is_none() {
            self.over_voltage = Some(v.time());
        }
    }

    /// Warnings hook: each limit that engaged, once.
    fn warnings(&self, report: &mut dyn FnMut(String)) {
        if let Some((t, cmd)) = self.over_current {
            let lim = self.on_curve(self.i_max).0[2];
            report(format!(
                "torque command {cmd:.4} N·m (at t = {t:.6} s) beyond the {lim:.4} N·m that i_max = {} A gives: \
                 the references sat on the current limit",
                self.i_max
            ));
        }
        if let Some(t) = self.over_voltage {
            report(format!(
                "the voltage limit v_dc/√3 engaged at t = {t:.6} s: the currents do not follow their references \
                 there (no field weakening)"
            ));
        }
    }
}

impl Component for Foc {
    type Wiring = FocWiring;
    const HOOKS: Hooks<Self> = Hooks {
        observe: Some(Self::observe),
        warnings: Some(Self::warnings),
        ..Hooks::NONE
    };
    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn topology(&self) -> Vec<Branch> {
        vec![
            Branch::new(5, Branch::REFERENCE, BranchKind::AcrossSource),
            Branch::new(6, Branch::REFERENCE, BranchKind::AcrossSource),
        ]
    }
    fn is_linear(&self) -> bool {
        false
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<FocWiring, BuildError> {
        let t: [Unknown; 7] = std::array::from_fn(|k| s.terminal(k));
        let (xd, xq) = (s.internal(0), s.internal(1));
        let cols = [t[0], t[1], t[2], t[3], t[4], xd, xq, t[5], t[6]];
        let rows = [t[5], t[6], xd, xq];
        let jac = rows.map(|r| cols.map(|c| s.slot(r, c)));
        let qd = s.linear_state("d-axis integral", 1e-12, &[(xd, 1.0)]);
        let qq = s.linear_state("q-axis integral", 1e-12, &[(xq, 1.0)]);
        Ok(FocWiring { cols, jac, qd, qq })
    }
    fn load(&mut self, w: &FocWiring, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let x0 = w.cols.map(|c| l.x(c));
        let e = self.eval_limited(&x0, !l.limits_relaxed());
        let tran = l.mode() == Mode::Tran;
        let (dxd, a0) = l.integrate(w.qd, x0[5]);
        let (dxq, _) = l.integrate(w.qq, x0[6]);
        let mut f = [0.0f64; 4];
        let mut jac = [[0.0f64; 9]; 4];
        // Output rows: y − v(x) = 0.
        for k in 0..2 {
            f[k] = x0[7 + k] - e.v[k];
            jac[k] = e.dv[k].map(|d| -d);
            jac[k][7 + k] += 1.0;
        }
        // Integral rows: dx/dt − ki·e − kt·(v − u) = 0; x = 0 at the operating point.
        let ki = self.wc * self.rs;
        let err = [e.refs.id - x0[1], e.refs.iq - x0[2]];
        let derr = [[e.refs.did_dt, -1.0, 0.0], [e.refs.diq_dt, 0.0, -1.0]];
        for k in 0..2 {
            let r = 2 + k;
            if !tran {
                f[r] = x0[5 + k];
                jac[r][5 + k] = 1.0;
                continue;
            }
            f[r] = [dxd, dxq][k] - ki * err[k] - self.kt * (e.v[k] - e.u[k]);
            for (j, (dv, du)) in jac[r].iter_mut().zip(e.dv[k].iter().zip(&e.du[k])) {
                *j = -self.kt * (dv - du);
            }
            for (c, d) in derr[k].iter().enumerate() {
                jac[r][c] -= ki * d;
            }
            jac[r][5 + k] += a0;
        }
        // Newton: J·x = J·x₀ − F.
        let rows = [w.cols[7], w.cols[8], w.cols[5], w.cols[6]];
        for r in 0..4 {
            let mut gx = 0.0;
            for c in 0..9 {
                l.add_g(w.jac[r][c], jac[r][c]);
                gx += jac[r][c] * x0[c];
            }
            l.add_b(rows[r], gx - f[r]);
        }
        Ok(())
    }
    fn quantity(&self, w: &FocWiring, k: usize, v: &View<'_>) -> f64 {
        let x = Self::vals(w, v);
        let e = self.eval(&x);
        match k {
            0 => e.refs.id,
            1 => e.refs.iq,
            2 => self.torque(e.refs.id, e.refs.iq),
            3 => e.u[0],
            4 => e.u[1],
            5 => e.vmax,
            6 => x[5],
            _ => x[6],
        }
    }
}
