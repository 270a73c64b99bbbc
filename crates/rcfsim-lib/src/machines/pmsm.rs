//! [`Pmsm`]: the permanent-magnet synchronous machine in the rotor's dq
//! frame, fed by an averaged inverter that balances the DC-side power.

use super::inverter::InverterLosses;
use crate::generic::HeatPort;
use rcfsim_core::component::{
    Branch, BranchKind, Descriptor, FromParams, InternalDecl, Load, Mode, QuantityDecl, Setup, TerminalDecl, View,
};
use rcfsim_core::domain::{Domain, Nature};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::integrate::StateId;
use rcfsim_core::matrix::{Slot, Unknown};
use rcfsim_core::param::{check_param, Constraint, ParamDefault, ParamSpec, ParamValues};
use rcfsim_core::Component;

/// Terminals of the PMSM with its averaged inverter; the heat port last.
const TERMS: [TerminalDecl; 8] = [
    TerminalDecl::new("p", Domain::Electrical),
    TerminalDecl::new("n", Domain::Electrical),
    TerminalDecl::new("shaft", Domain::Rotational),
    TerminalDecl::new("vd", Domain::Signal),
    TerminalDecl::new("vq", Domain::Signal),
    TerminalDecl::new("id", Domain::Signal),
    TerminalDecl::new("iq", Domain::Signal),
    TerminalDecl::conditional("heat", Domain::Thermal, "heat"),
];
static PARAMS: [ParamSpec; 20] = [
    ParamSpec::new("rs", "Ohm", ParamDefault::Required, "stator resistance per phase")
        .constraint(Constraint::NonNegative),
    ParamSpec::new("ld", "H", ParamDefault::Required, "d-axis inductance").constraint(Constraint::Positive),
    ParamSpec::new("lq", "H", ParamDefault::Required, "q-axis inductance").constraint(Constraint::Positive),
    ParamSpec::new("psi", "Wb", ParamDefault::Required, "permanent-magnet flux linkage")
        .constraint(Constraint::NonNegative),
    ParamSpec::new("pp", "1", ParamDefault::Required, "pole pairs").constraint(Constraint::Positive),
    ParamSpec::new("j", "kg*m^2", ParamDefault::Required, "rotor inertia").constraint(Constraint::Positive),
    ParamSpec::new("b", "N*m*s/rad", ParamDefault::Value(0.0), "viscous friction").constraint(Constraint::NonNegative),
    ParamSpec::new(
        "vlimit",
        "1",
        ParamDefault::Value(1.0),
        "1: the inverter limits |v_dq| to v_dc/√3 (space-vector modulation's linear range), scaling the command; \
         0: no limit",
    )
    .constraint(Constraint::Range(0.0, 1.0)),
    ParamSpec::new(
        "v_min",
        "V",
        ParamDefault::Value(1.0),
        "bus voltage below which the DC current is computed at v_min",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new("wic", "rad/s", ParamDefault::Unset, "initial shaft speed (with UIC)"),
    ParamSpec::flag("heat", "1: the heat port is present (losses flow out of it)"),
    ParamSpec::new(
        "vce0",
        "V",
        ParamDefault::Value(0.0),
        "inverter IGBT threshold voltage (conduction loss; 0 with the other loss parameters: a lossless inverter)",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new("rce", "Ohm", ParamDefault::Value(0.0), "inverter IGBT slope resistance")
        .constraint(Constraint::NonNegative),
    ParamSpec::new("vf0", "V", ParamDefault::Value(0.0), "inverter diode threshold voltage")
        .constraint(Constraint::NonNegative),
    ParamSpec::new("rf", "Ohm", ParamDefault::Value(0.0), "inverter diode slope resistance")
        .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "fsw",
        "Hz",
        ParamDefault::Value(0.0),
        "inverter switching frequency (0: no switching loss)",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "e_sw",
        "J",
        ParamDefault::Value(0.0),
        "IGBT turn-on + turn-off energy at (v_sw_ref, i_sw_ref), scaled linearly with current and bus voltage",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "e_rr",
        "J",
        ParamDefault::Value(0.0),
        "diode reverse-recovery energy at (v_sw_ref, i_sw_ref), scaled linearly",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "v_sw_ref",
        "V",
        ParamDefault::Value(600.0),
        "bus voltage of the data sheet's switching-energy test point",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "i_sw_ref",
        "A",
        ParamDefault::Value(600.0),
        "current of the switching-energy test point; the losses' peak current is smoothed as \
         √(id² + iq² + ε²) − ε with ε = 1e-3·i_sw_ref",
    )
    .constraint(Constraint::Positive),
];
const QUANTITIES: [QuantityDecl; 12] = [
    QuantityDecl::new("id", "A", "d-axis current (amplitude-invariant)"),
    QuantityDecl::new("iq", "A", "q-axis current"),
    QuantityDecl::new("w", "rad/s", "shaft speed (mechanical)"),
    QuantityDecl::new(
        "torque",
        "N*m",
        "electromagnetic torque 1.5·pp·(ψ·iq + (Ld − Lq)·id·iq)",
    ),
    QuantityDecl::new(
        "vd",
        "V",
        "d-axis voltage applied (the command within the inverter's limit)",
    ),
    QuantityDecl::new("vq", "V", "q-axis voltage applied"),
    QuantityDecl::new("p_dc", "W", "power drawn from the DC bus = 1.5·(vd·id + vq·iq) + p_inv"),
    QuantityDecl::new(
        "p_mech",
        "W",
        "mechanical power out at the shaft, (torque − B·ω − J·dω/dt)·ω",
    ),
    QuantityDecl::new("losses", "W", "1.5·Rs·(id² + iq²) + B·ω² + p_inv"),
    QuantityDecl::new(
        "p_cond",
        "W",
        "inverter conduction loss (six IGBTs, six diodes; sine PWM)",
    ),
    QuantityDecl::new("p_sw", "W", "inverter switching loss"),
    QuantityDecl::new("p_inv", "W", "inverter loss p_cond + p_sw"),
];

/// Permanent-magnet synchronous machine in the rotor's dq frame
/// (amplitude-invariant Park transform), fed by an averaged inverter.
///
/// ```text
/// vd = Rs·id + Ld·did/dt − ωe·Lq·iq          ωe = pp·ω
/// vq = Rs·iq + Lq·diq/dt + ωe·(Ld·id + ψ)
/// τe = 1.5·pp·(ψ·iq + (Ld − Lq)·id·iq)
/// τ_shaft = J·dω/dt + B·ω − τe                (torque into the shaft terminal)
/// i_dc = (1.5·(vd·id + vq·iq) + p_inv) / v_dc (into p)
/// ```
///
/// The inverter's losses `p_inv = p_cond + p_sw` are the averaged losses of
/// a two-level three-phase IGBT bridge (six IGBTs, six antiparallel
/// diodes) under sine PWM (Graovac & Pürschel, Infineon 2009; Semikron
/// Application Manual 2015), with the phase peak current `Î = |i_dq|`,
/// the modulation index `m = 2·|v_dq|/v_dc` and the power factor
/// `cosφ = v·i/(|v|·|i|)`, where `m·cosφ·Î = k = 2·(vd·id + vq·iq)/v_dc`:
///
/// ```text
/// P_T  = vce0·(Î/(2π) + k/8) + rce·(Î²/8 + Î·k/(3π))          one IGBT
/// P_D  = vf0 ·(Î/(2π) − k/8) + rf ·(Î²/8 − Î·k/(3π))          one diode
/// P_sw = fsw·(e_sw + e_rr)·(Î/π)/i_sw_ref·(v_dc/v_sw_ref)     one IGBT and its diode
/// p_cond = 6·(P_T + P_D)      p_sw = 6·P_sw
/// ```
///
/// `Î` where it appears to the first power is smoothed to
/// `Î_s = √(id² + iq² + ε²) − ε`, `ε = 1e-3·i_sw_ref` (`0 ≤ Î − Î_s ≤ ε`),
/// so that the losses have no cone at zero current for Newton to cycle
/// on; `Î²` and `k` are exact. Below `v_min` the inverter is evaluated at
/// `v_min`, as the DC current is. The defaults (all loss parameters 0)
/// are the lossless inverter.
///
/// The dq voltages come from the signal inputs `vd`, `vq` (a current
/// controller built from the signal blocks, or constants); with `vlimit=1`
/// a command beyond the linear modulation range `|v| ≤ v_dc/√3` is scaled
/// back onto it. The currents are reported on the signal outputs `id`,
/// `iq` for such a controller. Energy: `0.75·(Ld·id² + Lq·iq²) + ½·J·ω²`
/// stored, `1.5·Rs·(id² + iq²) + B·ω² + p_inv` dissipated. With `heat=1`
/// the conditional heat port `heat` takes the losses (the inverter's
/// included).
#[derive(Debug, Clone)]
pub struct Pmsm {
    name: String,
    rs: f64,
    ld: f64,
    lq: f64,
    psi: f64,
    pp: f64,
    j: f64,
    b: f64,
    vlimit: bool,
    v_min: f64,
    wic: Option<f64>,
    /// The conditional heat port is present: the copper and friction
    /// losses (and the inverter's) flow out of it.
    heat: bool,
    inv: InverterLosses,
}

/// The heat port: over `[id, iq, ω]` for the lossless inverter, over
/// `[p, n, vd*, vq*, id, iq, ω]` with the inverter's losses (which depend
/// on the bus and the commands as well).
#[derive(Debug, Clone, Copy)]
enum Heat {
    Machine(HeatPort<3>),
    WithInverter(HeatPort<7>),
}

/// The wiring of a [`Pmsm`].
#[derive(Debug, Clone, Copy)]
pub struct PmsmWiring {
    p: Unknown,
    n: Unknown,
    shaft: Unknown,
    /// The voltage commands (signal inputs).
    vd_cmd: Unknown,
    vq_cmd: Unknown,
    /// The dq currents (internals).
    id: Unknown,
    iq: Unknown,
    /// The Jacobian's slots: rows p, n, id, iq, shaft × columns p, n,
    /// vd*, vq*, id, iq, shaft (written in one loop).
    jac: [[Slot; 7]; 5],
    /// The rows of the current outputs (signal terminals `id`, `iq`):
    /// `(id_out, id_out)`, `(id_out, id)`, `(iq_out, iq_out)`, `(iq_out, iq)`.
    out: [Slot; 4],
    /// `Ld·id`, `Lq·iq`, `J·ω`.
    flux_d: StateId,
    flux_q: StateId,
    momentum: StateId,
    heat: Option<Heat>,
}

/// Applied dq voltages and their partial derivatives with respect to
/// (vd*, vq*, v_dc).
struct Applied {
    v: [f64; 2],
    dv: [[f64; 3]; 2],
}

impl FromParams for Pmsm {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "pmsm",
        letter: None,
        doc: "PMSM dq model (Rs, Ld, Lq, ψ, pole pairs, J, B) fed by an averaged inverter that balances DC-side \
              power, with optional averaged IGBT/diode conduction and switching losses (sine PWM; peak current \
              smoothed by ε = 1e-3·i_sw_ref); dq voltage commands in, dq currents out",
        terminals: &TERMS,
        internals: &[
            InternalDecl::new("id", Nature::through(Domain::Electrical)),
            InternalDecl::new("iq", Nature::through(Domain::Electrical)),
        ],
        params: &PARAMS,
        quantities: &QUANTITIES,
    };
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        let mut m = Self::new(
            name,
            p.get("rs"),
            p.get("ld"),
            p.get("lq"),
            p.get("psi"),
            p.get("pp"),
            p.get("j"),
            p.get("b"),
        )?;
        m.vlimit = p.get("vlimit") != 0.0;
        m.v_min = p.get("v_min");
        m.wic = p.opt("wic");
        let m = m
            .with_igbt(p.get("vce0"), p.get("rce"))?
            .with_diode(p.get("vf0"), p.get("rf"))?
            .with_switching(
                p.get("fsw"),
                p.get("e_sw"),
                p.get("e_rr"),
                p.get("v_sw_ref"),
                p.get("i_sw_ref"),
            )?;
        Ok(m.with_heat_port(p.flag("heat")))
    }
}

impl Pmsm {
    /// A machine from its constants (inverter limit on; values checked
    /// against the parameter table).
    #[allow(clippy::too_many_arguments)]
    pub fn new(name: &str, rs: f64, ld: f64, lq: f64, psi: f64, pp: f64, j: f64, b: f64) -> Result<Self, BuildError> {
        let params = Self::DESCRIPTOR.params;
        Ok(Pmsm {
            name: name.into(),
            rs: check_param(params, name, "rs", rs)?,
            ld: check_param(params, name, "ld", ld)?,
            lq: check_param(params, name, "lq", lq)?,
            psi: check_param(params, name, "psi", psi)?,
            pp: check_param(params, name, "pp", pp)?,
            j: check_param(params, name, "j", j)?,
            b: check_param(params, name, "b", b)?,
            vlimit: true,
            v_min: 1.0,
            wic: None,
            heat: false,
            inv: InverterLosses::LOSSLESS,
        })
    }

    /// The inverter's IGBTs: threshold voltage `vce0` (V) and slope
    /// resistance `rce` (Ω).
    pub fn with_igbt(mut self, vce0: f64, rce: f64) -> Result<Self, BuildError> {
        let params = Self::DESCRIPTOR.params;
        self.inv.vce0 = check_param(params, &self.name, "vce0", vce0)?;
        self.inv.rce = check_param(params, &self.name, "rce", rce)?;
        Ok(self)
    }

    /// The inverter's diodes: threshold voltage `vf0` (V) and slope
    /// resistance `rf` (Ω).
    pub fn with_diode(mut self, vf0: f64, rf: f64) -> Result<Self, BuildError> {
        let params = Self::DESCRIPTOR.params;
        self.inv.vf0 = check_param(params, &self.name, "vf0", vf0)?;
        self.inv.rf = check_param(params, &self.name, "rf", rf)?;
        Ok(self)
    }

    /// The inverter's switching: frequency `fsw` (Hz), the IGBT's turn-on
    /// plus turn-off energy `e_sw` and the diode's reverse-recovery energy
    /// `e_rr` (J) at the test point (`v_ref` V, `i_ref` A).
    pub fn with_switching(
        mut self,
        fsw: f64,
        e_sw: f64,
        e_rr: f64,
        v_ref: f64,
        i_ref: f64,
    ) -> Result<Self, BuildError> {
        let params = Self::DESCRIPTOR.params;
        self.inv.fsw = check_param(params, &self.name, "fsw", fsw)?;
        self.inv.e_sw = check_param(params, &self.name, "e_sw", e_sw)?;
        self.inv.e_rr = check_param(params, &self.name, "e_rr", e_rr)?;
        self.inv.v_sw_ref = check_param(params, &self.name, "v_sw_ref", v_ref)?;
        self.inv.i_sw_ref = check_param(params, &self.name, "i_sw_ref", i_ref)?;
        Ok(self)
    }

    /// The inverter's `(p_cond, p_sw)` at the values of a view.
    fn inverter_losses(&self, vals: [f64; 6]) -> (f64, f64) {
        if !self.inv.any() {
            return (0.0, 0.0);
        }
        let [vdc, cd, cq, id, iq, _] = vals;
        let a = self.applied(cd, cq, vdc);
        let e = self.inv.eval(id, iq, a.v[0], a.v[1], vdc.max(self.v_min));
        (e.cond, e.sw)
    }

    /// With the heat port: the eighth terminal `heat` (`heat=1`).
    pub fn with_heat_port(mut self, on: bool) -> Self {
        self.heat = on;
        self
    }

    /// Switch the inverter's voltage limit on or off.
    pub fn with_voltage_limit(mut self, on: bool) -> Self {
        self.vlimit = on;
        self
    }

    /// The inverter's output for commands `(cd, cq)` on a bus `vdc`.
    fn applied(&self, cd: f64, cq: f64, vdc: f64) -> Applied {
        let m = cd.hypot(cq);
        let vmax = vdc.max(0.0) / 3f64.sqrt();
        if !self.vlimit || m <= vmax {
            return Applied {
                v: [cd, cq],
                dv: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            };
        }
        // v = c·vmax/|c|.
        let s = vmax / m;
        let m3 = m * m * m;
        let dvdc = if vdc > 0.0 { 1.0 / (3f64.sqrt() * m) } else { 0.0 };
        let ds = [-vmax * cd / m3, -vmax * cq / m3, dvdc];
        Applied {
            v: [cd * s, cq * s],
            dv: [
                [s + cd * ds[0], cd * ds[1], cd * ds[2]],
                [cq * ds[0], s + cq * ds[1], cq * ds[2]],
            ],
        }
    }

    fn torque(&self, id: f64, iq: f64) -> f64 {
        1.5 * self.pp * (self.psi * iq + (self.ld - self.lq) * id * iq)
    }

    /// (v_dc, vd*, vq*, id, iq, ω) from a view.
    fn vals(w: &PmsmWiring, v: &View<'_>) -> [f64; 6] {
        [
            v.across(w.p, w.n),
            v.x(w.vd_cmd),
            v.x(w.vq_cmd),
            v.x(w.id),
            v.x(w.iq),
            v.x(w.shaft),
        ]
    }
}

impl Component for Pmsm {
    type Wiring = PmsmWiring;
    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn terminals(&self) -> &[TerminalDecl] {
        // The heat port is the last terminal.
        &TERMS[..7 + usize::from(self.heat)]
    }
    fn topology(&self) -> Vec<Branch> {
        // The DC side draws a controlled current; the shaft has its inertia;
        // the current outputs are driven; the commands are only read.
        // Viscous friction b·ω is a DC path for the shaft.
        let mut b = vec![
            Branch::new(0, 1, BranchKind::ThroughSource),
            Branch::new(2, Branch::REFERENCE, BranchKind::Capacitive),
            Branch::new(5, Branch::REFERENCE, BranchKind::AcrossSource),
            Branch::new(6, Branch::REFERENCE, BranchKind::AcrossSource),
        ];
        if self.b > 0.0 {
            b.push(Branch::new(2, Branch::REFERENCE, BranchKind::Conductive));
        }
        b
    }
    fn is_linear(&self) -> bool {
        false
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<PmsmWiring, BuildError> {
        let (p, n, shaft) = (s.terminal(0), s.terminal(1), s.terminal(2));
        let (vd_cmd, vq_cmd, id_out, iq_out) = (s.terminal(3), s.terminal(4), s.terminal(5), s.terminal(6));
        let (id, iq) = (s.internal(0), s.internal(1));
        let rows = [p, n, id, iq, shaft];
        let cols = [p, n, vd_cmd, vq_cmd, id, iq, shaft];
        let jac = rows.map(|row| cols.map(|col| s.slot(row, col)));
        let out = [
            s.slot(id_out, id_out),
            s.slot(id_out, id),
            s.slot(iq_out, iq_out),
            s.slot(iq_out, iq),
        ];
        let flux_d = s.linear_state("d-axis flux", 1e-12, &[(id, self.ld)]);
        let flux_q = s.linear_state("q-axis flux", 1e-12, &[(iq, self.lq)]);
        let momentum = s.linear_state("angular momentum", 1e-9, &[(shaft, self.j)]);
        let heat = if self.inv.any() {
            HeatPort::setup(s, [p, n, vd_cmd, vq_cmd, id, iq, shaft]).map(Heat::WithInverter)
        } else {
            HeatPort::setup(s, [id, iq, shaft]).map(Heat::Machine)
        };
        Ok(PmsmWiring {
            p,
            n,
            shaft,
            vd_cmd,
            vq_cmd,
            id,
            iq,
            jac,
            out,
            flux_d,
            flux_q,
            momentum,
            heat,
        })
    }
    fn load(&mut self, wr: &PmsmWiring, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let (g, out) = (wr.jac, wr.out);
        let x0 = [
            l.x(wr.p),
            l.x(wr.n),
            l.x(wr.vd_cmd),
            l.x(wr.vq_cmd),
            l.x(wr.id),
            l.x(wr.iq),
            l.x(wr.shaft),
        ];
        let [_, _, cd, cq, id, iq, w0] = x0;
        let w = if l.mode() == Mode::InitUic {
            self.wic.unwrap_or(w0)
        } else {
            w0
        };
        let vdc = x0[0] - x0[1];
        let (dfd, a0) = l.integrate(wr.flux_d, self.ld * id);
        let (dfq, _) = l.integrate(wr.flux_q, self.lq * iq);
        let (dmom, _) = l.integrate(wr.momentum, self.j * w);
        // The operating point's limit relaxation lifts the inverter's limit.
        let a = self.applied(cd, cq, if l.limits_relaxed() { f64::INFINITY } else { vdc });
        let [vd, vq] = a.v;
        let we = self.pp * w0;
        // Columns: p, n, vd*, vq*, id, iq, ω. F and ∂F/∂x per row.
        let mut jac = [[0.0f64; 7]; 5];
        let mut f = [0.0f64; 5];
        // The applied voltages' partials over the columns.
        let dv = |k: usize| -> [f64; 7] { [a.dv[k][2], -a.dv[k][2], a.dv[k][0], a.dv[k][1], 0.0, 0.0, 0.0] };
        let (dvd, dvq) = (dv(0), dv(1));
        // DC current into p: i = P/v_dc, P = 1.5·(vd·id + vq·iq).
        let p_ac = 1.5 * (vd * id + vq * iq);
        let vc = vdc.max(self.v_min);
        f[0] = p_ac / vc;
        for c in 0..7 {
            let dp = 1.5 * (dvd[c] * id + dvq[c] * iq);
            jac[0][c] = dp / vc;
        }
        jac[0][4] += 1.5 * vd / vc;
        jac[0][5] += 1.5 * vq / vc;
        if vdc > self.v_min {
            jac[0][0] -= p_ac / (vc * vc);
            jac[0][1] += p_ac / (vc * vc);
        }
        // The inverter's losses, drawn from the bus as well: i += p_inv/v_c,
        // with p_inv's partials over the columns through (id, iq, vd, vq, vc).
        let mut inv = None;
        if self.inv.any() {
            let e = self.inv.eval(id, iq, vd, vq, vc);
            let p_inv = e.cond + e.sw;
            let dvc = if vdc > self.v_min { [1.0, -1.0] } else { [0.0, 0.0] };
            let mut dp = [0.0f64; 7];
            for (c, d) in dp.iter_mut().enumerate() {
                let part = |k: usize| e.d_cond[k] + e.d_sw[k];
                *d = part(2) * dvd[c] + part(3) * dvq[c];
                if c < 2 {
                    *d += part(4) * dvc[c];
                }
            }
            dp[4] += e.d_cond[0] + e.d_sw[0];
            dp[5] += e.d_cond[1] + e.d_sw[1];
            f[0] += p_inv / vc;
            for c in 0..7 {
                jac[0][c] += dp[c] / vc;
            }
            jac[0][0] -= p_inv / (vc * vc) * dvc[0];
            jac[0][1] -= p_inv / (vc * vc) * dvc[1];
            inv = Some((p_inv, dp));
        }
        f[1] = -f[0];
        jac[1] = jac[0].map(|g| -g);
        // d axis: vd − Rs·id − dλd/dt + ωe·Lq·iq = 0.
        f[2] = vd - self.rs * id - dfd + we * self.lq * iq;
        jac[2] = dvd;
        jac[2][4] -= self.rs + a0 * self.ld;
        jac[2][5] += we * self.lq;
        jac[2][6] += self.pp * self.lq * iq;
        // q axis: vq − Rs·iq − dλq/dt − ωe·(Ld·id + ψ) = 0.
        f[3] = vq - self.rs * iq - dfq - we * (self.ld * id + self.psi);
        jac[3] = dvq;
        jac[3][5] -= self.rs + a0 * self.lq;
        jac[3][4] -= we * self.ld;
        jac[3][6] -= self.pp * (self.ld * id + self.psi);
        // Shaft: τ into the terminal = dJω/dt + B·ω − τe.
        f[4] = dmom + self.b * w0 - self.torque(id, iq);
        jac[4][6] = a0 * self.j + self.b;
        jac[4][4] = -1.5 * self.pp * (self.ld - self.lq) * iq;
        jac[4][5] = -1.5 * self.pp * (self.psi + (self.ld - self.lq) * id);
        // b = J·x₀ − F per row.
        let rows = [wr.p, wr.n, wr.id, wr.iq, wr.shaft];
        for r in 0..5 {
            let mut gx = 0.0;
            for c in 0..7 {
                l.add_g(g[r][c], jac[r][c]);
                gx += jac[r][c] * x0[c];
            }
            l.add_b(rows[r], gx - f[r]);
        }
        // Outputs: y_d = id, y_q = iq.
        l.add_g(out[0], 1.0);
        l.add_g(out[1], -1.0);
        l.add_g(out[2], 1.0);
        l.add_g(out[3], -1.0);
        // Heat port: 1.5·Rs·(id² + iq²) + B·ω² (+ p_inv) flow out.
        let loss = 1.5 * self.rs * (id * id + iq * iq) + self.b * w0 * w0;
        let grad = [3.0 * self.rs * id, 3.0 * self.rs * iq, 2.0 * self.b * w0];
        match (&wr.heat, inv) {
            (Some(Heat::Machine(heat)), _) => heat.load(l, loss, grad, [id, iq, w0]),
            (Some(Heat::WithInverter(heat)), Some((p_inv, dp))) => {
                let mut g7 = dp;
                g7[4] += grad[0];
                g7[5] += grad[1];
                g7[6] += grad[2];
                heat.load(l, loss + p_inv, g7, x0);
            }
            (Some(Heat::WithInverter(_)), None) => {
                unreachable!("the inverter's heat port is set up only when the inverter has losses")
            }
            (None, _) => {}
        }
        Ok(())
    }
    fn quantity(&self, wr: &PmsmWiring, k: usize, v: &View<'_>) -> f64 {
        let [vdc, cd, cq, id, iq, w] = Self::vals(wr, v);
        let a = self.applied(cd, cq, vdc);
        match k {
            0 => id,
            1 => iq,
            2 => w,
            3 => self.torque(id, iq),
            4 => a.v[0],
            5 => a.v[1],
            6 if self.inv.any() => {
                let (c, s) = self.inverter_losses([vdc, cd, cq, id, iq, w]);
                1.5 * (a.v[0] * id + a.v[1] * iq) + c + s
            }
            6 => 1.5 * (a.v[0] * id + a.v[1] * iq),
            7 => (self.torque(id, iq) - self.b * w - v.qdot(wr.momentum, 0)) * w,
            8 if self.inv.any() => {
                let (c, s) = self.inverter_losses([vdc, cd, cq, id, iq, w]);
                1.5 * self.rs * (id * id + iq * iq) + self.b * w * w + c + s
            }
            8 => 1.5 * self.rs * (id * id + iq * iq) + self.b * w * w,
            9 => self.inverter_losses([vdc, cd, cq, id, iq, w]).0,
            10 => self.inverter_losses([vdc, cd, cq, id, iq, w]).1,
            _ => {
                let (c, s) = self.inverter_losses([vdc, cd, cq, id, iq, w]);
                c + s
            }
        }
    }
    fn stored_energy(&self, wr: &PmsmWiring, v: &View<'_>) -> f64 {
        let [_, _, _, id, iq, w] = Self::vals(wr, v);
        0.75 * (self.ld * id * id + self.lq * iq * iq) + 0.5 * self.j * w * w
    }
    fn dissipated_power(&self, wr: &PmsmWiring, v: &View<'_>) -> f64 {
        self.quantity(wr, 8, v)
    }
}
