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

use rcfsim_core::component::{
    switch_state, Accept, Branch, BranchKind, Descriptor, FromParams, Hooks, Load, QuantityDecl, Setup, TerminalDecl,
    View,
};
use rcfsim_core::domain::Domain;
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::matrix::{Slot, Unknown};
use rcfsim_core::param::{Constraint, ParamDefault, ParamSpec, ParamValues};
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
        ParamDefault::Unset,
        "power follower (default) or thermostat",
    )
    .constraint(Constraint::Text),
    ParamSpec::new(
        "soc_target",
        "1",
        ParamDefault::Value(0.65),
        "SOC the follower charges toward",
    )
    .constraint(Constraint::Range(0.0, 1.0)),
    ParamSpec::new(
        "k_soc",
        "W",
        ParamDefault::Value(0.0),
        "charging power per unit of SOC below the target",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "p_aux",
        "W",
        ParamDefault::Value(0.0),
        "auxiliary electrical load the engine also covers",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new("p_max", "W", ParamDefault::Required, "largest engine power asked for")
        .constraint(Constraint::Positive),
    ParamSpec::new(
        "p_on",
        "W",
        ParamDefault::Value(1000.0),
        "follower: the engine starts delivering above this power",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "p_off",
        "W",
        ParamDefault::Value(500.0),
        "follower: and idles again below this (≤ p_on)",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new("w_on", "rad/s", ParamDefault::Required, "engine speed while delivering")
        .constraint(Constraint::Positive),
    ParamSpec::new("w_idle", "rad/s", ParamDefault::Required, "engine idle speed").constraint(Constraint::Positive),
    ParamSpec::new(
        "t_max",
        "N*m",
        ParamDefault::Value(f64::INFINITY),
        "largest torque command",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "soc_low",
        "1",
        ParamDefault::Value(0.6),
        "thermostat: on below this SOC",
    )
    .constraint(Constraint::Range(0.0, 1.0)),
    ParamSpec::new(
        "soc_high",
        "1",
        ParamDefault::Value(0.7),
        "thermostat: off above this SOC",
    )
    .constraint(Constraint::Range(0.0, 1.0)),
    ParamSpec::new(
        "p_set",
        "W",
        ParamDefault::Value(0.0),
        "thermostat: engine power while on",
    )
    .constraint(Constraint::NonNegative),
];

const Q: [QuantityDecl; 2] = [
    QuantityDecl::new("p_ref", "W", "engine power asked for"),
    QuantityDecl::new("on", "1", "1 while the engine delivers power, 0 while it idles"),
];

/// The strategy, chosen at construction with its own constants.
#[derive(Debug, Clone, Copy)]
enum Strategy {
    /// Power follower: `p_ref = clamp(p_trac + p_aux + k_soc·(soc_target −
    /// soc), 0, p_max)`; on above `p_on`, off again below `p_off`.
    Follower {
        soc_target: f64,
        k_soc: f64,
        p_aux: f64,
        p_on: f64,
        p_off: f64,
    },
    /// Thermostat: on below `soc_low`, off above `soc_high`, delivering
    /// `p_set` while on.
    Thermostat { soc_low: f64, soc_high: f64, p_set: f64 },
}

/// The wiring of an [`Ems`].
#[derive(Debug, Clone, Copy)]
pub struct EmsWiring {
    p_trac: Unknown,
    soc: Unknown,
    w: Unknown,
    w_ref: Unknown,
    t_ref: Unknown,
    /// `(w_ref, w_ref)`.
    wr_wr: Slot,
    /// `(t_ref, t_ref)`.
    tr_tr: Slot,
    /// `(t_ref, p_trac)`.
    tr_pt: Slot,
    /// `(t_ref, soc)`.
    tr_soc: Slot,
    /// `(t_ref, w)`.
    tr_w: Slot,
}

/// Series-hybrid energy management.
#[derive(Debug, Clone)]
pub struct Ems {
    name: String,
    strategy: Strategy,
    p_max: f64,
    w_on: f64,
    w_idle: f64,
    t_max: f64,
    /// The engine delivers power (else it idles).
    on: bool,
}

impl FromParams for Ems {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "ems",
        letter: None,
        doc: "series-hybrid energy management: engine speed and torque references from the traction power and the \
              SOC (power follower or thermostat)",
        terminals: &TERMS,
        internals: &[],
        params: &PARAMS,
        quantities: &Q,
    };

    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        let bad = |param: &str, value: f64, expected: &str| BuildError::BadParameter {
            component: name.into(),
            param: param.into(),
            value,
            expected: expected.into(),
        };
        let (p_on, p_off) = (p.get("p_on"), p.get("p_off"));
        let (soc_low, soc_high) = (p.get("soc_low"), p.get("soc_high"));
        let strategy = match p.text("strategy").unwrap_or("follower") {
            "follower" => Strategy::Follower {
                soc_target: p.get("soc_target"),
                k_soc: p.get("k_soc"),
                p_aux: p.get("p_aux"),
                p_on,
                p_off,
            },
            "thermostat" => Strategy::Thermostat {
                soc_low,
                soc_high,
                p_set: p.get("p_set"),
            },
            _ => return Err(bad("strategy", f64::NAN, "follower or thermostat")),
        };
        // Checks between parameters (each alone is checked by the table),
        // whatever the strategy.
        if p_off > p_on {
            return Err(bad("p_off", p_off, &format!("a power ≤ p_on = {p_on}")));
        }
        if soc_low > soc_high {
            return Err(bad("soc_low", soc_low, &format!("an SOC ≤ soc_high = {soc_high}")));
        }
        Ok(Ems {
            name: name.into(),
            strategy,
            p_max: p.get("p_max"),
            w_on: p.get("w_on"),
            w_idle: p.get("w_idle"),
            t_max: p.get("t_max"),
            on: false,
        })
    }
}

impl Ems {
    /// `(p_ref, ∂/∂p_trac, ∂/∂soc)`.
    fn p_ref(&self, p_trac: f64, soc: f64) -> (f64, f64, f64) {
        match self.strategy {
            Strategy::Thermostat { p_set, .. } => (p_set.min(self.p_max), 0.0, 0.0),
            Strategy::Follower {
                soc_target,
                k_soc,
                p_aux,
                ..
            } => {
                let p = follower_sum(p_trac, soc, soc_target, k_soc, p_aux);
                if p <= 0.0 {
                    (0.0, 0.0, 0.0)
                } else if p >= self.p_max {
                    (self.p_max, 0.0, 0.0)
                } else {
                    (p, 1.0, -k_soc)
                }
            }
        }
    }

    /// Whether the engine delivers, for the inputs in `v` (hysteresis).
    fn next_on(&self, w: &EmsWiring, v: &View<'_>) -> bool {
        match self.strategy {
            Strategy::Thermostat { soc_low, soc_high, .. } => {
                let s = v.x(w.soc);
                if self.on {
                    s <= soc_high
                } else {
                    s < soc_low
                }
            }
            Strategy::Follower { p_on, p_off, .. } => {
                let p = self.p_ref(v.x(w.p_trac), v.x(w.soc)).0;
                if self.on {
                    p >= p_off
                } else {
                    p > p_on
                }
            }
        }
    }

    /// The signal whose crossing switches the state, and its threshold, at
    /// the present point or the last accepted one.
    fn switch_signal(&self, w: &EmsWiring, v: &View<'_>, prev: bool) -> (f64, f64) {
        let get = |u: Unknown| if prev { v.x_prev(u) } else { v.x(u) };
        match self.strategy {
            Strategy::Thermostat { soc_low, soc_high, .. } => (get(w.soc), if self.on { soc_high } else { soc_low }),
            Strategy::Follower {
                soc_target,
                k_soc,
                p_aux,
                p_on,
                p_off,
            } => {
                let p = follower_sum(get(w.p_trac), get(w.soc), soc_target, k_soc, p_aux);
                (p, if self.on { p_off } else { p_on })
            }
        }
    }

    /// Event hook: where in the step the engine switches on or off.
    fn switch_time(&self, w: &EmsWiring, v: &View<'_>) -> Option<f64> {
        if self.next_on(w, v) == self.on {
            return None;
        }
        let ((a, thr), (b, _)) = (self.switch_signal(w, v, true), self.switch_signal(w, v, false));
        Some(v.crossing_time(a, b, thr))
    }

    /// Accept hook: take the state of the accepted point.
    fn accept_step(&mut self, w: &EmsWiring, a: &mut Accept<'_>) {
        let next = self.next_on(w, a.view());
        a.switch(&mut self.on, next);
    }

    /// Settle hook: the state of the solution.
    fn settle_on(&mut self, w: &EmsWiring, v: &View<'_>) -> bool {
        let next = self.next_on(w, v);
        switch_state(&mut self.on, next)
    }
}

/// The unclamped follower power `p_trac + p_aux + k_soc·(soc_target − soc)`
/// (continuous, for locating a crossing).
fn follower_sum(p_trac: f64, soc: f64, soc_target: f64, k_soc: f64, p_aux: f64) -> f64 {
    p_trac + p_aux + k_soc * (soc_target - soc)
}

impl Component for Ems {
    type Wiring = EmsWiring;
    const HOOKS: Hooks<Self> = Hooks {
        accept: Some(Self::accept_step),
        settle: Some(Self::settle_on),
        event_time: Some(Self::switch_time),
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
            Branch::new(3, Branch::REFERENCE, BranchKind::AcrossSource),
            Branch::new(4, Branch::REFERENCE, BranchKind::AcrossSource),
        ]
    }
    fn is_linear(&self) -> bool {
        false
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<EmsWiring, BuildError> {
        let [p_trac, soc, w, w_ref, t_ref] = std::array::from_fn(|k| s.terminal(k));
        Ok(EmsWiring {
            p_trac,
            soc,
            w,
            w_ref,
            t_ref,
            wr_wr: s.slot(w_ref, w_ref),
            tr_tr: s.slot(t_ref, t_ref),
            tr_pt: s.slot(t_ref, p_trac),
            tr_soc: s.slot(t_ref, soc),
            tr_w: s.slot(t_ref, w),
        })
    }
    fn load(&mut self, w: &EmsWiring, l: &mut Load<'_>) -> Result<(), ComponentError> {
        l.add_g(w.wr_wr, 1.0);
        l.add_b(w.w_ref, if self.on { self.w_on } else { self.w_idle });
        l.add_g(w.tr_tr, 1.0);
        if !self.on {
            return Ok(());
        }
        // t_ref = p_ref/max(w, w_idle), within t_max.
        let (pv, sv, wv) = (l.x(w.p_trac), l.x(w.soc), l.x(w.w));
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
        l.add_g(w.tr_pt, -g[0]);
        l.add_g(w.tr_soc, -g[1]);
        l.add_g(w.tr_w, -g[2]);
        l.add_b(w.t_ref, t - g[0] * pv - g[1] * sv - g[2] * wv);
        Ok(())
    }
    fn quantity(&self, w: &EmsWiring, k: usize, v: &View<'_>) -> f64 {
        match k {
            0 => {
                if self.on {
                    self.p_ref(v.x(w.p_trac), v.x(w.soc)).0
                } else {
                    0.0
                }
            }
            _ => f64::from(u8::from(self.on)),
        }
    }
}
