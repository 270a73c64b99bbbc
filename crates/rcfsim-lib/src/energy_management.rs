//! Energy management of a series hybrid (seed thesis sections 7.7 and
//! 8.2): the engine covers the traction power and charges the battery
//! toward a state-of-charge target.
//!
//! [`Ems`]: signal block with inputs `p_trac` (the traction power drawn
//! from the DC bus, W), `soc` (0…1) and `w` (the engine speed, rad/s), and
//! outputs `w_ref` (the engine speed reference, rad/s, for the
//! generator's speed controller) and `t_ref` (the engine torque command,
//! N·m).
//!
//! Power-follower strategy (`strategy=follower`, the thesis's):
//!
//! ```text
//! p_ref = clamp(p_trac + p_aux + k_soc·(soc_target − soc), 0, p_max)
//! on    ⇔ p_ref > p_on, off again when p_ref < p_off    (hysteresis, events)
//! w_ref = w_on when on, else w_idle
//! t_ref = p_ref / max(w, w_idle) when on, else 0
//! ```
//!
//! Thermostat strategy (`strategy=thermostat`): the engine switches on
//! when `soc < soc_low` and off when `soc > soc_high` (events), and while
//! on delivers the constant `p_set` (W).

use rcfsim_core::component::{switch_state, Accept, Branch, BranchKind, Load, QuantityDecl, Setup, TerminalDecl, View};
use rcfsim_core::domain::Domain;
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::matrix::{Slot, Unknown};
use rcfsim_core::param::{ComponentInfo, Constraint, Default, ParamSpec, ParamValues};
use rcfsim_core::Component;

const TERMS: [TerminalDecl; 5] = [
    TerminalDecl::new("p_trac", Domain::Signal),
    TerminalDecl::new("soc", Domain::Signal),
    TerminalDecl::new("w", Domain::Signal),
    TerminalDecl::new("w_ref", Domain::Signal),
    TerminalDecl::new("t_ref", Domain::Signal),
];

static PARAMS: [ParamSpec; 13] = [
    ParamSpec::new(
        "strategy",
        "follower|thermostat",
        Default::Unset,
        "power follower (default) or thermostat",
    )
    .constraint(Constraint::Text),
    ParamSpec::new(
        "soc_target",
        "1",
        Default::Value(0.65),
        "SOC the follower charges toward",
    )
    .constraint(Constraint::Range(0.0, 1.0)),
    ParamSpec::new(
        "k_soc",
        "W",
        Default::Value(0.0),
        "charging power per unit of SOC below the target",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "p_aux",
        "W",
        Default::Value(0.0),
        "auxiliary electrical load the engine also covers",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new("p_max", "W", Default::Required, "largest engine power asked for").constraint(Constraint::Positive),
    ParamSpec::new(
        "p_on",
        "W",
        Default::Value(1000.0),
        "follower: the engine starts delivering above this power",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "p_off",
        "W",
        Default::Value(500.0),
        "follower: and idles again below this (≤ p_on)",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new("w_on", "rad/s", Default::Required, "engine speed while delivering")
        .constraint(Constraint::Positive),
    ParamSpec::new("w_idle", "rad/s", Default::Required, "engine idle speed").constraint(Constraint::Positive),
    ParamSpec::new("t_max", "N*m", Default::Value(f64::INFINITY), "largest torque command")
        .constraint(Constraint::Positive),
    ParamSpec::new("soc_low", "1", Default::Value(0.6), "thermostat: on below this SOC")
        .constraint(Constraint::Range(0.0, 1.0)),
    ParamSpec::new("soc_high", "1", Default::Value(0.7), "thermostat: off above this SOC")
        .constraint(Constraint::Range(0.0, 1.0)),
    ParamSpec::new("p_set", "W", Default::Value(0.0), "thermostat: engine power while on")
        .constraint(Constraint::NonNegative),
];

const Q: [QuantityDecl; 2] = [
    QuantityDecl {
        name: "p_ref",
        unit: "W",
        doc: "engine power asked for",
    },
    QuantityDecl {
        name: "on",
        unit: "1",
        doc: "1 while the engine delivers power, 0 while it idles",
    },
];

/// Series-hybrid energy management.
#[derive(Debug, Clone)]
pub struct Ems {
    name: String,
    thermostat: bool,
    soc_target: f64,
    k_soc: f64,
    p_aux: f64,
    p_max: f64,
    p_on: f64,
    p_off: f64,
    w_on: f64,
    w_idle: f64,
    t_max: f64,
    soc_low: f64,
    soc_high: f64,
    p_set: f64,
    on: bool,
    /// p_trac, soc, w, w_ref, t_ref.
    u: [Unknown; 5],
    /// (w_ref, w_ref), (t_ref, t_ref), (t_ref, p_trac), (t_ref, soc), (t_ref, w).
    slots: Option<[Slot; 5]>,
}

impl Ems {
    /// Type description.
    pub const INFO: ComponentInfo = ComponentInfo {
        type_name: "ems",
        letter: None,
        doc: "series-hybrid energy management: engine speed and torque references from the traction power and the SOC (power follower or thermostat)",
        terminals: &TERMS,
        params: &PARAMS,
        quantities: &Q,
    };

    /// From resolved parameters.
    pub fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        let bad = |param: &str, value: f64, expected: &str| BuildError::BadParameter {
            component: name.into(),
            param: param.into(),
            value,
            expected: expected.into(),
        };
        let thermostat = match p.text("strategy").unwrap_or("follower") {
            "follower" => false,
            "thermostat" => true,
            _ => return Err(bad("strategy", f64::NAN, "follower or thermostat")),
        };
        let e = Ems {
            name: name.into(),
            thermostat,
            soc_target: p.get("soc_target"),
            k_soc: p.get("k_soc"),
            p_aux: p.get("p_aux"),
            p_max: p.get("p_max"),
            p_on: p.get("p_on"),
            p_off: p.get("p_off"),
            w_on: p.get("w_on"),
            w_idle: p.get("w_idle"),
            t_max: p.get("t_max"),
            soc_low: p.get("soc_low"),
            soc_high: p.get("soc_high"),
            p_set: p.get("p_set"),
            on: false,
            u: [Unknown::GROUND; 5],
            slots: None,
        };
        if e.p_off > e.p_on {
            return Err(bad("p_off", e.p_off, &format!("a power ≤ p_on = {}", e.p_on)));
        }
        if e.soc_low > e.soc_high {
            return Err(bad(
                "soc_low",
                e.soc_low,
                &format!("an SOC ≤ soc_high = {}", e.soc_high),
            ));
        }
        Ok(e)
    }

    /// `(p_ref, ∂/∂p_trac, ∂/∂soc)`.
    fn p_ref(&self, p_trac: f64, soc: f64) -> (f64, f64, f64) {
        if self.thermostat {
            return (self.p_set.min(self.p_max), 0.0, 0.0);
        }
        let p = self.p_trac_sum(p_trac, soc);
        if p <= 0.0 {
            (0.0, 0.0, 0.0)
        } else if p >= self.p_max {
            (self.p_max, 0.0, 0.0)
        } else {
            (p, 1.0, -self.k_soc)
        }
    }

    /// Whether the engine delivers, for the inputs in `v` (hysteresis).
    fn next_on(&self, v: &View<'_>) -> bool {
        let [pt, soc, ..] = self.u;
        if self.thermostat {
            let s = v.x(soc);
            return if self.on { s <= self.soc_high } else { s < self.soc_low };
        }
        let p = self.p_ref(v.x(pt), v.x(soc)).0;
        if self.on {
            p >= self.p_off
        } else {
            p > self.p_on
        }
    }

    /// The signal whose crossing switches the state, and its threshold.
    fn switch_signal(&self, v: &View<'_>, prev: bool) -> (f64, f64) {
        let [pt, soc, ..] = self.u;
        let get = |u: Unknown| if prev { v.x_prev(u) } else { v.x(u) };
        if self.thermostat {
            (get(soc), if self.on { self.soc_high } else { self.soc_low })
        } else {
            let p = self.p_trac_sum(get(pt), get(soc));
            (p, if self.on { self.p_off } else { self.p_on })
        }
    }

    /// The unclamped follower power (continuous, for locating a crossing).
    fn p_trac_sum(&self, p_trac: f64, soc: f64) -> f64 {
        p_trac + self.p_aux + self.k_soc * (self.soc_target - soc)
    }
}

impl Component for Ems {
    fn name(&self) -> &str {
        &self.name
    }
    fn type_name(&self) -> &'static str {
        Self::INFO.type_name
    }
    fn terminals(&self) -> &[TerminalDecl] {
        &TERMS
    }
    fn topology(&self) -> Vec<Branch> {
        vec![
            Branch::new(3, Branch::REFERENCE, BranchKind::AcrossSource),
            Branch::new(4, Branch::REFERENCE, BranchKind::AcrossSource),
        ]
    }
    fn is_linear(&self) -> bool {
        false
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        let t: Vec<Unknown> = (0..5).map(|k| s.terminal(k)).collect();
        self.u = [t[0], t[1], t[2], t[3], t[4]];
        let [pt, soc, w, wr, tr] = self.u;
        self.slots = Some([
            s.slot(wr, wr),
            s.slot(tr, tr),
            s.slot(tr, pt),
            s.slot(tr, soc),
            s.slot(tr, w),
        ]);
        Ok(())
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let s = self.slots.expect("set up");
        let [pt, soc, w, wr, tr] = self.u;
        l.add_g(s[0], 1.0);
        l.add_b(wr, if self.on { self.w_on } else { self.w_idle });
        l.add_g(s[1], 1.0);
        if !self.on {
            return Ok(());
        }
        // t_ref = p_ref/max(w, w_idle), within t_max.
        let (pv, sv, wv) = (l.x(pt), l.x(soc), l.x(w));
        let (p, dp_t, dp_s) = self.p_ref(pv, sv);
        let (wd, dwd) = if wv > self.w_idle {
            (wv, 1.0)
        } else {
            (self.w_idle, 0.0)
        };
        let t = p / wd;
        let (t, g) = if t > self.t_max {
            (self.t_max, [0.0; 3])
        } else {
            (t, [dp_t / wd, dp_s / wd, -p * dwd / (wd * wd)])
        };
        // Row: t_ref − t(x) = 0 → G = [1, −∂t], b = −∂t·x₀ + t(x₀).
        l.add_g(s[2], -g[0]);
        l.add_g(s[3], -g[1]);
        l.add_g(s[4], -g[2]);
        l.add_b(tr, t - g[0] * pv - g[1] * sv - g[2] * wv);
        Ok(())
    }
    fn has_events(&self) -> bool {
        true
    }
    fn event_time(&self, v: &View<'_>) -> Option<f64> {
        if self.next_on(v) == self.on {
            return None;
        }
        let ((a, thr), (b, _)) = (self.switch_signal(v, true), self.switch_signal(v, false));
        Some(v.crossing_time(a, b, thr))
    }
    fn has_accept(&self) -> bool {
        true
    }
    fn accept(&mut self, a: &mut Accept<'_>) {
        let next = self.next_on(a.view());
        a.switch(&mut self.on, next);
    }
    fn settle(&mut self, v: &View<'_>) -> bool {
        let next = self.next_on(v);
        switch_state(&mut self.on, next)
    }
    fn quantities(&self) -> &[QuantityDecl] {
        &Q
    }
    fn quantity(&self, k: usize, v: &View<'_>) -> f64 {
        let [pt, soc, ..] = self.u;
        match k {
            0 => {
                if self.on {
                    self.p_ref(v.x(pt), v.x(soc)).0
                } else {
                    0.0
                }
            }
            _ => f64::from(u8::from(self.on)),
        }
    }
}
