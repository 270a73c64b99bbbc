//! The diode: Shockley's law with series resistance and SPICE's junction
//! voltage limiting, or an ideal piecewise-linear diode (two resistances,
//! switched at a located event) as used in the thesis battery model.

use super::{IV, TWO_PIN};
use rcfsim_core::component::{switch_state, Accept, InternalDecl, Load, QuantityDecl, Setup, TerminalDecl, View};
use rcfsim_core::domain::{Domain, Nature};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::matrix::Unknown;
use rcfsim_core::param::{ComponentInfo, Constraint, Default, ParamSpec, ParamValues};
use rcfsim_core::stamp::Conductance;
use rcfsim_core::Component;

/// Thermal voltage kT/q at SPICE's nominal 27 °C.
pub const VT_27C: f64 = 1.380649e-23 * 300.15 / 1.602176634e-19;
/// Conductance in parallel with every junction (SPICE `gmin`).
const GMIN: f64 = 1e-12;

static D_PARAMS: [ParamSpec; 7] = [
    ParamSpec::new("is", "A", Default::Value(1e-14), "saturation current").constraint(Constraint::Positive),
    ParamSpec::new("n", "1", Default::Value(1.0), "emission coefficient").constraint(Constraint::Positive),
    ParamSpec::new("rs", "Ohm", Default::Value(0.0), "series resistance").constraint(Constraint::NonNegative),
    ParamSpec::new(
        "ideal",
        "0|1",
        Default::Value(0.0),
        "1: ideal piecewise-linear diode (RON, ROFF, VF)",
    )
    .constraint(Constraint::Range(0.0, 1.0)),
    ParamSpec::new("ron", "Ohm", Default::Value(1e-3), "ideal diode: on resistance").constraint(Constraint::Positive),
    ParamSpec::new("roff", "Ohm", Default::Value(1e9), "ideal diode: off resistance").constraint(Constraint::Positive),
    ParamSpec::new("vf", "V", Default::Value(0.0), "ideal diode: forward threshold voltage"),
];

#[derive(Debug, Clone, Copy)]
enum Model {
    Shockley { is: f64, nvt: f64, vcrit: f64, rs: f64 },
    Ideal { gon: f64, goff: f64, vf: f64 },
}

/// A diode from anode `p` to cathode `n`.
#[derive(Debug, Clone)]
pub struct Diode {
    name: String,
    model: Model,
    junction: Option<Conductance>,
    series: Option<Conductance>,
    anode: Unknown,
    vd_last: f64,
    on: bool,
}

static INTERNAL: [InternalDecl; 1] = [InternalDecl {
    name: "a",
    nature: Nature::across(Domain::Electrical),
}];

impl Diode {
    /// Type description.
    pub const INFO: ComponentInfo = ComponentInfo {
        type_name: "diode",
        letter: Some('D'),
        doc: "diode, anode p, cathode n: Shockley i = IS·(exp(v/(N·Vt)) − 1) with RS, or ideal piecewise linear",
        terminals: &TWO_PIN,
        params: &D_PARAMS,
        quantities: &IV,
    };

    /// A Shockley diode.
    pub fn shockley(name: &str, is: f64, n: f64, rs: f64) -> Self {
        let nvt = n * VT_27C;
        Diode {
            name: name.into(),
            model: Model::Shockley {
                is,
                nvt,
                vcrit: nvt * (nvt / (std::f64::consts::SQRT_2 * is)).ln(),
                rs,
            },
            junction: None,
            series: None,
            anode: Unknown::GROUND,
            vd_last: 0.0,
            on: false,
        }
    }

    /// An ideal piecewise-linear diode: `i = v/roff` below `vf`,
    /// `vf/roff + (v − vf)/ron` above.
    pub fn ideal(name: &str, ron: f64, roff: f64, vf: f64) -> Self {
        Diode {
            name: name.into(),
            model: Model::Ideal {
                gon: 1.0 / ron,
                goff: 1.0 / roff,
                vf,
            },
            junction: None,
            series: None,
            anode: Unknown::GROUND,
            vd_last: 0.0,
            on: false,
        }
    }

    /// From resolved parameters.
    pub fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Ok(if p.get("ideal") >= 0.5 {
            Self::ideal(name, p.get("ron"), p.get("roff"), p.get("vf"))
        } else {
            Self::shockley(name, p.get("is"), p.get("n"), p.get("rs"))
        })
    }

    /// Resolve and construct from (name, value) pairs.
    pub fn with(name: &str, given: &[(&str, f64)]) -> Result<Self, BuildError> {
        Self::from_params(name, &ParamValues::resolve(&D_PARAMS, name, given)?)
    }

    fn current(&self, vd: f64) -> (f64, f64) {
        match self.model {
            Model::Shockley { is, nvt, .. } => {
                // Beyond 80·nVt continue the exponential linearly: no overflow.
                let x = vd / nvt;
                let (e, de) = if x > 80.0 {
                    let e80 = 80f64.exp();
                    (e80 * (1.0 + x - 80.0), e80)
                } else {
                    let e = x.exp();
                    (e, e)
                };
                (is * (e - 1.0) + GMIN * vd, is * de / nvt + GMIN)
            }
            Model::Ideal { gon, goff, vf } => {
                if self.on {
                    (vf * goff + (vd - vf) * gon, gon)
                } else {
                    (vd * goff, goff)
                }
            }
        }
    }

    fn vd(&self, v: &View<'_>) -> f64 {
        let j = self.junction.expect("set up");
        v.across(j.a, j.b)
    }
}

/// SPICE's junction-voltage limiting (`DEVpnjlim`).
fn pnjlim(vnew: f64, vold: f64, nvt: f64, vcrit: f64) -> (f64, bool) {
    if vnew > vcrit && (vnew - vold).abs() > 2.0 * nvt {
        if vold > 0.0 {
            let arg = 1.0 + (vnew - vold) / nvt;
            if arg > 0.0 {
                (vold + nvt * arg.ln(), true)
            } else {
                (vcrit, true)
            }
        } else {
            (nvt * (vnew / nvt).ln(), true)
        }
    } else {
        (vnew, false)
    }
}

impl Component for Diode {
    fn name(&self) -> &str {
        &self.name
    }
    fn type_name(&self) -> &'static str {
        Self::INFO.type_name
    }
    fn terminals(&self) -> &[TerminalDecl] {
        &TWO_PIN
    }
    fn internals(&self) -> &[InternalDecl] {
        match self.model {
            Model::Shockley { rs, .. } if rs > 0.0 => &INTERNAL,
            _ => &[],
        }
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        let (a, k) = (s.terminal(0), s.terminal(1));
        self.anode = a;
        let inner = match self.model {
            Model::Shockley { rs, .. } if rs > 0.0 => {
                let ai = s.internal(0);
                self.series = Some(Conductance::reserve(s, a, ai));
                ai
            }
            _ => a,
        };
        self.junction = Some(Conductance::reserve(s, inner, k));
        Ok(())
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        if let (Some(sr), Model::Shockley { rs, .. }) = (self.series, self.model) {
            sr.stamp(l, 1.0 / rs);
        }
        let j = self.junction.expect("set up");
        let mut vd = j.across(l);
        if let Model::Shockley { nvt, vcrit, .. } = self.model {
            if l.iteration() != usize::MAX {
                let (v, limited) = pnjlim(vd, self.vd_last, nvt, vcrit);
                if limited {
                    l.not_converged();
                }
                vd = v;
                self.vd_last = vd;
            }
        }
        let (id, gd) = self.current(vd);
        j.stamp_linearized(l, id, gd, vd);
        Ok(())
    }
    fn is_linear(&self) -> bool {
        matches!(self.model, Model::Ideal { .. })
    }
    fn has_events(&self) -> bool {
        matches!(self.model, Model::Ideal { .. })
    }
    fn event_time(&self, v: &View<'_>) -> Option<f64> {
        let Model::Ideal { vf, .. } = self.model else {
            return None;
        };
        let j = self.junction.expect("set up");
        let (v0, v1) = (v.x_prev(j.a) - v.x_prev(j.b), v.across(j.a, j.b));
        let crossed = if self.on { v1 < vf } else { v1 > vf };
        if !crossed {
            return None;
        }
        Some(v.crossing_time(v0, v1, vf))
    }
    fn has_accept(&self) -> bool {
        true
    }
    fn accept(&mut self, a: &mut Accept<'_>) {
        if let Model::Ideal { vf, .. } = self.model {
            let vd = self.vd(a.view());
            a.switch(&mut self.on, vd > vf);
        }
    }
    fn settle(&mut self, v: &View<'_>) -> bool {
        if let Model::Ideal { vf, .. } = self.model {
            let on = self.vd(v) > vf;
            return switch_state(&mut self.on, on);
        }
        false
    }
    fn quantities(&self) -> &[QuantityDecl] {
        &IV
    }
    fn quantity(&self, k: usize, v: &View<'_>) -> f64 {
        let vd = self.vd(v);
        let (i, _) = self.current(vd);
        let u = v.across(self.anode, self.junction.expect("set up").b);
        match k {
            0 => i,
            1 => u,
            _ => u * i,
        }
    }
    fn dissipated_power(&self, v: &View<'_>) -> f64 {
        self.quantity(2, v)
    }
}
