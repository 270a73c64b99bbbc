//! The diode: Shockley's law with series resistance and SPICE's junction
//! voltage limiting, or an ideal piecewise-linear diode (two resistances,
//! switched at a located event) as used in the thesis battery model.

use super::{IV, TWO_PIN};
use rcfsim_core::component::{switch_state, Accept, Descriptor, FromParams, Hooks, InternalDecl, Load, Setup, View};
use rcfsim_core::domain::{Domain, Nature};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::matrix::Unknown;
use rcfsim_core::param::{check_param, Constraint, ParamDefault, ParamSpec, ParamValues};
use rcfsim_core::stamp::Conductance;
use rcfsim_core::Component;

/// Thermal voltage kT/q at SPICE's nominal 27 °C.
pub const VT_27C: f64 = 1.380649e-23 * 300.15 / 1.602176634e-19;
/// Conductance in parallel with every junction (SPICE `gmin`).
const GMIN: f64 = 1e-12;

static D_PARAMS: [ParamSpec; 7] = [
    ParamSpec::new("is", "A", ParamDefault::Value(1e-14), "saturation current").constraint(Constraint::Positive),
    ParamSpec::new("n", "1", ParamDefault::Value(1.0), "emission coefficient").constraint(Constraint::Positive),
    ParamSpec::new("rs", "Ohm", ParamDefault::Value(0.0), "series resistance").constraint(Constraint::NonNegative),
    ParamSpec::new(
        "ideal",
        "0|1",
        ParamDefault::Value(0.0),
        "1: ideal piecewise-linear diode (RON, ROFF, VF)",
    )
    .constraint(Constraint::Range(0.0, 1.0)),
    ParamSpec::new("ron", "Ohm", ParamDefault::Value(1e-3), "ideal diode: on resistance")
        .constraint(Constraint::Positive),
    ParamSpec::new("roff", "Ohm", ParamDefault::Value(1e9), "ideal diode: off resistance")
        .constraint(Constraint::Positive),
    ParamSpec::new(
        "vf",
        "V",
        ParamDefault::Value(0.0),
        "ideal diode: forward threshold voltage",
    ),
];

/// The internal anode node of a diode with series resistance.
static INNER_ANODE: [InternalDecl; 1] = [InternalDecl::new("a", Nature::across(Domain::Electrical))];

const DOC: &str = "diode, anode p, cathode n: Shockley i = IS·(exp(v/(N·Vt)) − 1) with RS, \
                   or ideal piecewise linear";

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
    /// The junction voltage of the last iteration (for limiting).
    vd_last: f64,
    /// The ideal diode's region.
    on: bool,
}

/// The wiring of a [`Diode`].
#[derive(Debug, Clone, Copy)]
pub struct DiodeWiring {
    anode: Unknown,
    /// From the inner anode (the anode without series resistance) to the
    /// cathode.
    junction: Conductance,
    /// The series resistance, anode to inner anode, when `rs > 0`.
    series: Option<Conductance>,
}

impl FromParams for Diode {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "diode",
        letter: Some('D'),
        doc: DOC,
        terminals: &TWO_PIN,
        internals: &[],
        params: &D_PARAMS,
        quantities: &IV,
    };
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        if p.get("ideal") >= 0.5 {
            Self::ideal(name, p.get("ron"), p.get("roff"), p.get("vf"))
        } else {
            Self::shockley(name, p.get("is"), p.get("n"), p.get("rs"))
        }
    }
}

impl Diode {
    /// The descriptor of a Shockley diode with series resistance (`rs > 0`):
    /// [`Diode::DESCRIPTOR`] with the inner anode node as internal unknown.
    pub const SERIES_DESCRIPTOR: &'static Descriptor = &Descriptor {
        internals: &INNER_ANODE,
        ..*Self::DESCRIPTOR
    };

    /// A Shockley diode.
    pub fn shockley(name: &str, is: f64, n: f64, rs: f64) -> Result<Self, BuildError> {
        let params = Self::DESCRIPTOR.params;
        let (is, n, rs) = (
            check_param(params, name, "is", is)?,
            check_param(params, name, "n", n)?,
            check_param(params, name, "rs", rs)?,
        );
        let nvt = n * VT_27C;
        Ok(Self::with_model(
            name,
            Model::Shockley {
                is,
                nvt,
                vcrit: nvt * (nvt / (std::f64::consts::SQRT_2 * is)).ln(),
                rs,
            },
        ))
    }

    /// An ideal piecewise-linear diode: `i = v/roff` below `vf`,
    /// `vf/roff + (v − vf)/ron` above.
    pub fn ideal(name: &str, ron: f64, roff: f64, vf: f64) -> Result<Self, BuildError> {
        let params = Self::DESCRIPTOR.params;
        let (ron, roff, vf) = (
            check_param(params, name, "ron", ron)?,
            check_param(params, name, "roff", roff)?,
            check_param(params, name, "vf", vf)?,
        );
        Ok(Self::with_model(
            name,
            Model::Ideal {
                gon: 1.0 / ron,
                goff: 1.0 / roff,
                vf,
            },
        ))
    }

    fn with_model(name: &str, model: Model) -> Self {
        Diode {
            name: name.into(),
            model,
            vd_last: 0.0,
            on: false,
        }
    }

    /// Resolve and construct from (name, value) pairs.
    pub fn with(name: &str, given: &[(&str, f64)]) -> Result<Self, BuildError> {
        Self::from_params(name, &ParamValues::resolve(Self::DESCRIPTOR.params, name, given)?)
    }

    fn has_series(&self) -> bool {
        matches!(self.model, Model::Shockley { rs, .. } if rs > 0.0)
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

    fn vd(w: &DiodeWiring, v: &View<'_>) -> f64 {
        w.junction.across_in(v)
    }

    /// Hook: the ideal diode's junction voltage crossing `vf` within the
    /// step (a Shockley diode has no events).
    fn event(&self, w: &DiodeWiring, v: &View<'_>) -> Option<f64> {
        let Model::Ideal { vf, .. } = self.model else {
            return None;
        };
        let j = w.junction;
        let (v0, v1) = (v.x_prev(j.a) - v.x_prev(j.b), v.across(j.a, j.b));
        let crossed = if self.on { v1 < vf } else { v1 > vf };
        if !crossed {
            return None;
        }
        Some(v.crossing_time(v0, v1, vf))
    }

    /// Hook: the ideal diode takes the region of the accepted solution.
    fn accept_step(&mut self, w: &DiodeWiring, a: &mut Accept<'_>) {
        if let Model::Ideal { vf, .. } = self.model {
            let vd = Self::vd(w, a.view());
            a.switch(&mut self.on, vd > vf);
        }
    }

    /// Hook: the ideal diode's region from the solution.
    fn settle_region(&mut self, w: &DiodeWiring, v: &View<'_>) -> bool {
        if let Model::Ideal { vf, .. } = self.model {
            let on = Self::vd(w, v) > vf;
            return switch_state(&mut self.on, on);
        }
        false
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
    type Wiring = DiodeWiring;
    const HOOKS: Hooks<Self> = Hooks {
        accept: Some(Self::accept_step),
        settle: Some(Self::settle_region),
        event_time: Some(Self::event),
        ..Hooks::NONE
    };
    fn descriptor(&self) -> &'static Descriptor {
        if self.has_series() {
            Self::SERIES_DESCRIPTOR
        } else {
            Self::DESCRIPTOR
        }
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<DiodeWiring, BuildError> {
        let (a, k) = (s.terminal(0), s.terminal(1));
        let (inner, series) = if self.has_series() {
            let ai = s.internal(0);
            (ai, Some(Conductance::reserve(s, a, ai)))
        } else {
            (a, None)
        };
        Ok(DiodeWiring {
            anode: a,
            junction: Conductance::reserve(s, inner, k),
            series,
        })
    }
    fn load(&mut self, w: &DiodeWiring, l: &mut Load<'_>) -> Result<(), ComponentError> {
        if let (Some(sr), Model::Shockley { rs, .. }) = (w.series, self.model) {
            sr.stamp(l, 1.0 / rs);
        }
        let j = w.junction;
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
    fn quantity(&self, w: &DiodeWiring, k: usize, v: &View<'_>) -> f64 {
        let vd = Self::vd(w, v);
        let (i, _) = self.current(vd);
        let u = v.across(w.anode, w.junction.b);
        match k {
            0 => i,
            1 => u,
            _ => u * i,
        }
    }
    fn dissipated_power(&self, w: &DiodeWiring, v: &View<'_>) -> f64 {
        self.quantity(w, 2, v)
    }
}
