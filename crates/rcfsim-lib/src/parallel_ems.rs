//! Energy management of a parallel hybrid (seed thesis figs. 2-7/2-8):
//! engine and traction motor on one shaft, the engine through a clutch.
//!
//! [`ParallelEms`]: signal block with inputs `t_dem` (the torque asked for
//! at the gearbox input shaft, N·m, braking negative), `w` (the shaft
//! speed, rad/s) and `soc` (0…1), and outputs `t_eng` (engine torque
//! command, ≥ 0), `t_mot` (motor torque command, signed) and `clutch`
//! (clutch capacity command, 0 open, `c_max` closed).
//!
//! Rule-based "electric assist" after ADVISOR's `PTC_PAR`, in three modes
//! changed at located events:
//!
//! ```text
//! braking  (t_dem < 0):   t_mot = max(t_dem, −L_m),  t_eng = 0, clutch = 0
//! electric (engine off):  t_mot = clamp(t_dem, ±L_m), t_eng = 0, clutch = 0
//! engine:                 t_lev = clamp(k_soc·(soc_target − soc)/w, ±L_m)
//!                         t_eng = clamp(t_dem + t_lev, 0, L_e)
//!                         t_mot = clamp(t_dem − t_eng, −L_m, L_a), clutch = c_max
//! L_a = L_m·clamp((soc − soc_min)/(soc_assist − soc_min), 0, 1)   (L_m with soc_assist = 0)
//! L_e = min(t_eng_max, p_eng_max/w),  L_m = min(t_mot_max, p_mot_max/|w|)
//! engine on  ⇔ t_dem ≥ 0, w > w_launch and (t_dem·w > p_on  or soc < soc_min)
//! engine off ⇔ t_dem < 0, w < w_off   or  (t_dem·w < p_off and soc ≥ soc_min)
//! ```
//!
//! A start or a stop decided on power or SOC waits until `t_dwell` has
//! passed since the last one (braking and the speed falling below `w_off`
//! do not wait: the clutch must open).

use rcfsim_core::component::{
    switch_state, Accept, Branch, BranchKind, Descriptor, FromParams, Hooks, Load, QuantityDecl, Setup, TerminalDecl,
    View,
};
use rcfsim_core::domain::Domain;
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::matrix::{Slot, Unknown};
use rcfsim_core::param::{Constraint, ParamDefault, ParamSpec, ParamValues};
use rcfsim_core::Component;

const TERMS: [TerminalDecl; 6] = [
    TerminalDecl::new("t_dem", Domain::Signal),
    TerminalDecl::new("w", Domain::Signal),
    TerminalDecl::new("soc", Domain::Signal),
    TerminalDecl::new("t_eng", Domain::Signal),
    TerminalDecl::new("t_mot", Domain::Signal),
    TerminalDecl::new("clutch", Domain::Signal),
];

static PARAMS: [ParamSpec; 16] = [
    ParamSpec::new(
        "c_max",
        "N*m",
        ParamDefault::Required,
        "clutch capacity commanded when closed",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "w_launch",
        "rad/s",
        ParamDefault::Required,
        "the engine may start only above this shaft speed (electric launch below)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "w_off",
        "rad/s",
        ParamDefault::Unset,
        "the engine is declutched below this shaft speed (≤ w_launch; default w_launch)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "p_on",
        "W",
        ParamDefault::Required,
        "the engine starts above this demand t_dem·w",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "p_off",
        "W",
        ParamDefault::Required,
        "and stops again below this one (≤ p_on)",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "soc_target",
        "1",
        ParamDefault::Value(0.6),
        "SOC the load levelling drives toward (within [soc_min, soc_max])",
    )
    .constraint(Constraint::Range(0.0, 1.0)),
    ParamSpec::new(
        "k_soc",
        "W",
        ParamDefault::Value(0.0),
        "load levelling: engine power added per unit of SOC below the target",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "soc_min",
        "1",
        ParamDefault::Value(0.4),
        "below this SOC the engine runs whenever w > w_launch",
    )
    .constraint(Constraint::Range(0.0, 1.0)),
    ParamSpec::new(
        "soc_max",
        "1",
        ParamDefault::Value(0.8),
        "above this SOC the engine does not charge (> soc_min)",
    )
    .constraint(Constraint::Range(0.0, 1.0)),
    ParamSpec::new("t_eng_max", "N*m", ParamDefault::Required, "largest engine torque")
        .constraint(Constraint::Positive),
    ParamSpec::new(
        "p_eng_max",
        "W",
        ParamDefault::Value(f64::INFINITY),
        "largest engine power: the limit is min(t_eng_max, p_eng_max/w)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "t_mot_max",
        "N*m",
        ParamDefault::Required,
        "largest motor torque, either sign",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "p_mot_max",
        "W",
        ParamDefault::Value(f64::INFINITY),
        "largest motor power: the limit is min(t_mot_max, p_mot_max/ω), either sign of ω",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "t_dwell",
        "s",
        ParamDefault::Value(0.0),
        "least time between an engine start and stop decided on power or SOC",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "w_min",
        "rad/s",
        ParamDefault::Value(1.0),
        "the levelling and power limits use max(w, w_min) (no division by zero)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "soc_assist",
        "1",
        ParamDefault::Value(0.0),
        "engine mode: the motor's assist tapers linearly from this SOC to none at soc_min (charge sustaining; \
         0: full assist at any SOC)",
    )
    .constraint(Constraint::Range(0.0, 1.0)),
];

const Q: [QuantityDecl; 5] = [
    QuantityDecl::new("mode", "1", "0 electric, 1 engine, 2 braking"),
    QuantityDecl::new("p_dem", "W", "the power demand t_dem·w"),
    QuantityDecl::new("t_eng", "N*m", "the engine torque command"),
    QuantityDecl::new("t_mot", "N*m", "the motor torque command"),
    QuantityDecl::new("clutch", "N*m", "the clutch capacity command"),
];

/// The operating mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Engine off and declutched, the motor alone.
    Electric,
    /// Engine on through the closed clutch, the motor the rest.
    Engine,
    /// Regeneration by the motor, engine off, clutch open.
    Braking,
}

/// The wiring of a [`ParallelEms`].
#[derive(Debug, Clone, Copy)]
pub struct ParallelEmsWiring {
    /// The inputs t_dem, w, soc.
    inp: [Unknown; 3],
    /// The outputs t_eng, t_mot, clutch.
    out: [Unknown; 3],
    /// Rows t_eng, t_mot, clutch against columns t_dem, w, soc, then the
    /// row's own output.
    slots: [[Slot; 4]; 3],
}

/// A value with its derivatives over (t_dem, w, soc): forward-mode
/// differentiation of the split, so that every clamp has its Jacobian.
#[derive(Debug, Clone, Copy)]
struct D(f64, [f64; 3]);

impl D {
    fn c(v: f64) -> D {
        D(v, [0.0; 3])
    }
    fn add(self, o: D) -> D {
        D(self.0 + o.0, std::array::from_fn(|k| self.1[k] + o.1[k]))
    }
    fn sub(self, o: D) -> D {
        D(self.0 - o.0, std::array::from_fn(|k| self.1[k] - o.1[k]))
    }
    fn scale(self, a: f64) -> D {
        D(a * self.0, self.1.map(|d| a * d))
    }
    fn mul(self, o: D) -> D {
        D(self.0 * o.0, std::array::from_fn(|k| self.1[k] * o.0 + self.0 * o.1[k]))
    }
    fn min(self, o: D) -> D {
        if o.0 < self.0 {
            o
        } else {
            self
        }
    }
    fn max(self, o: D) -> D {
        if o.0 > self.0 {
            o
        } else {
            self
        }
    }
    fn clamp(self, lo: D, hi: D) -> D {
        self.max(lo).min(hi)
    }
}

/// The torque split of one mode: (t_eng, t_mot).
struct Split {
    t_eng: D,
    t_mot: D,
}

/// Parallel-hybrid energy management.
#[derive(Debug, Clone)]
pub struct ParallelEms {
    name: String,
    c_max: f64,
    w_launch: f64,
    w_off: f64,
    p_on: f64,
    p_off: f64,
    soc_target: f64,
    k_soc: f64,
    soc_min: f64,
    t_eng_max: f64,
    p_eng_max: f64,
    t_mot_max: f64,
    p_mot_max: f64,
    t_dwell: f64,
    w_min: f64,
    /// The SOC from which the assist tapers to none at `soc_min` (0: no taper).
    soc_assist: f64,
    mode: Mode,
    /// Time of the last engine start or stop.
    t_change: f64,
    /// Traction demand beyond what engine and motor can give.
    unmet: Unmet,
}

/// The watch of an unmet traction demand (`t_dem > L_e + L_m`, or `> L_m`
/// while the engine is off): plain fields, noted at accepted points.
#[derive(Debug, Clone, Copy, Default)]
struct Unmet {
    /// Time of the last accepted point seen.
    t_last: Option<f64>,
    /// Total time with the demand unmet (s).
    time: f64,
    /// First instant and the largest shortfall (N·m), with its time.
    first: Option<f64>,
    worst: (f64, f64),
}

impl FromParams for ParallelEms {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "parallel_ems",
        letter: None,
        doc: "parallel-hybrid energy management (ADVISOR's electric assist): electric launch, engine on above a \
              power threshold through the clutch with SOC load levelling, motor assist and regeneration",
        terminals: &TERMS,
        internals: &[],
        params: &PARAMS,
        quantities: &Q,
    };

    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        let bad = |param: &str, value: f64, expected: String| BuildError::BadParameter {
            component: name.into(),
            param: param.into(),
            value,
            expected,
        };
        let w_launch = p.get("w_launch");
        let w_off = p.opt("w_off").unwrap_or(w_launch);
        let (p_on, p_off) = (p.get("p_on"), p.get("p_off"));
        let (soc_min, soc_max, soc_target) = (p.get("soc_min"), p.get("soc_max"), p.get("soc_target"));
        // Checks between parameters (each alone is checked by the table).
        if w_off > w_launch {
            return Err(bad("w_off", w_off, format!("a speed ≤ w_launch = {w_launch}")));
        }
        if p_off > p_on {
            return Err(bad("p_off", p_off, format!("a power ≤ p_on = {p_on}")));
        }
        if soc_min >= soc_max {
            return Err(bad("soc_min", soc_min, format!("an SOC < soc_max = {soc_max}")));
        }
        let soc_assist = p.get("soc_assist");
        if soc_assist != 0.0 && soc_assist <= soc_min {
            return Err(bad(
                "soc_assist",
                soc_assist,
                format!("0 (no taper) or an SOC above soc_min = {soc_min}"),
            ));
        }
        if !(soc_min..=soc_max).contains(&soc_target) {
            return Err(bad(
                "soc_target",
                soc_target,
                format!("an SOC within [soc_min, soc_max] = [{soc_min}, {soc_max}]"),
            ));
        }
        Ok(ParallelEms {
            name: name.into(),
            c_max: p.get("c_max"),
            w_launch,
            w_off,
            p_on,
            p_off,
            soc_target,
            k_soc: p.get("k_soc"),
            soc_min,
            t_eng_max: p.get("t_eng_max"),
            p_eng_max: p.get("p_eng_max"),
            t_mot_max: p.get("t_mot_max"),
            p_mot_max: p.get("p_mot_max"),
            t_dwell: p.get("t_dwell"),
            w_min: p.get("w_min"),
            soc_assist,
            mode: Mode::Electric,
            t_change: f64::NEG_INFINITY,
            unmet: Unmet::default(),
        })
    }
}

impl ParallelEms {
    /// The present mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// The split in mode `m` at inputs (t_dem, w, soc).
    fn split(&self, m: Mode, x: [f64; 3]) -> Split {
        let td = D(x[0], [1.0, 0.0, 0.0]);
        // |w| floored at w_min, for the power limits and the levelling.
        let wa = if x[1].abs() > self.w_min {
            D(x[1].abs(), [0.0, x[1].signum(), 0.0])
        } else {
            D::c(self.w_min)
        };
        // lim = min(t_max, p_max/|w|), d/dw(p/w) = −p/w².
        let lim = |t_max: f64, p_max: f64| {
            let tp = if p_max.is_finite() {
                D(p_max / wa.0, wa.1.map(|d| -p_max / (wa.0 * wa.0) * d))
            } else {
                D::c(f64::INFINITY)
            };
            tp.min(D::c(t_max))
        };
        let lm = lim(self.t_mot_max, self.p_mot_max);
        let zero = D::c(0.0);
        match m {
            Mode::Braking => Split {
                t_eng: zero,
                t_mot: td.max(lm.scale(-1.0)),
            },
            Mode::Electric => Split {
                t_eng: zero,
                t_mot: td.clamp(lm.scale(-1.0), lm),
            },
            Mode::Engine => {
                // t_lev = k_soc·(soc_target − soc)/w, within the motor's
                // limits so that the motor can absorb or supply it.
                let e = D(self.soc_target - x[2], [0.0, 0.0, -1.0]);
                let lev = D(
                    self.k_soc * e.0 / wa.0,
                    std::array::from_fn(|k| self.k_soc * (e.1[k] / wa.0 - e.0 * wa.1[k] / (wa.0 * wa.0))),
                );
                let lev = lev.clamp(lm.scale(-1.0), lm);
                let t_eng = td.add(lev).clamp(zero, lim(self.t_eng_max, self.p_eng_max));
                // The assist's limit: L_m, tapered from soc_assist to none
                // at soc_min, f = clamp((soc − soc_min)/(soc_assist − soc_min), 0, 1).
                let la = if self.soc_assist > 0.0 {
                    let span = self.soc_assist - self.soc_min;
                    let f = D((x[2] - self.soc_min) / span, [0.0, 0.0, 1.0 / span]).clamp(zero, D::c(1.0));
                    lm.mul(f)
                } else {
                    lm
                };
                Split {
                    t_eng,
                    t_mot: td.sub(t_eng).clamp(lm.scale(-1.0), la),
                }
            }
        }
    }

    /// The mode the inputs `x` call for at time `t`, from the present one
    /// (hysteresis and dwell).
    fn mode_for(&self, x: [f64; 3], t: f64) -> Mode {
        let [td, w, soc] = x;
        if td < 0.0 {
            return Mode::Braking;
        }
        let p = td * w;
        let low = soc < self.soc_min;
        let held = t < self.t_change + self.t_dwell;
        if self.mode == Mode::Engine {
            if w < self.w_off {
                return Mode::Electric;
            }
            if p >= self.p_off || low || held {
                Mode::Engine
            } else {
                Mode::Electric
            }
        } else if w > self.w_launch && (p > self.p_on || low) && !held {
            Mode::Engine
        } else {
            Mode::Electric
        }
    }

    fn inputs(w: &ParallelEmsWiring, v: &View<'_>, prev: bool) -> [f64; 3] {
        w.inp.map(|u| if prev { v.x_prev(u) } else { v.x(u) })
    }

    fn next_mode(&self, w: &ParallelEmsWiring, v: &View<'_>) -> Mode {
        self.mode_for(Self::inputs(w, v, false), v.time())
    }

    /// The margins whose sign change can switch the mode, from the present
    /// one: t_dem, p − p_thr, w − w_thr, soc − soc_min.
    fn margins(&self, x: [f64; 3]) -> [f64; 4] {
        let on = self.mode == Mode::Engine;
        let (p_thr, w_thr) = if on {
            (self.p_off, self.w_off)
        } else {
            (self.p_on, self.w_launch)
        };
        [x[0], x[0] * x[1] - p_thr, x[1] - w_thr, x[2] - self.soc_min]
    }

    /// Event hook: the earliest crossing of a margin in the step, not
    /// before the dwell ends for a start or stop that waits for it.
    fn switch_time(&self, w: &ParallelEmsWiring, v: &View<'_>) -> Option<f64> {
        let next = self.next_mode(w, v);
        if next == self.mode {
            return None;
        }
        let (x0, x1) = (Self::inputs(w, v, true), Self::inputs(w, v, false));
        let (m0, m1) = (self.margins(x0), self.margins(x1));
        let mut te = v.time();
        let mut any = false;
        for k in 0..4 {
            if (m0[k] < 0.0) != (m1[k] < 0.0) {
                te = te.min(v.crossing_time(m0[k], m1[k], 0.0));
                any = true;
            }
        }
        if !any {
            // Held by the dwell at the previous point: the dwell's end.
            te = v.time_prev();
        }
        // Braking and the speed below w_off stop the engine at once; the
        // other starts and stops wait for the dwell.
        let engine_change = (next == Mode::Engine) != (self.mode == Mode::Engine);
        let forced = next == Mode::Braking || x1[1] < self.w_off;
        if engine_change && !forced {
            te = te.max(self.t_change + self.t_dwell);
        }
        Some(te)
    }

    /// Take `next`, noting the time of an engine start or stop.
    fn take(&mut self, next: Mode, t: f64) -> bool {
        if (next == Mode::Engine) != (self.mode == Mode::Engine) {
            self.t_change = t;
        }
        switch_state(&mut self.mode, next)
    }

    /// Accept hook: the mode of the accepted point.
    fn accept_step(&mut self, w: &ParallelEmsWiring, a: &mut Accept<'_>) {
        let next = self.next_mode(w, a.view());
        if self.take(next, a.view().time()) {
            a.discontinuity();
        }
    }

    /// Settle hook: the mode of the solution.
    fn settle_mode(&mut self, w: &ParallelEmsWiring, v: &View<'_>) -> bool {
        let next = self.next_mode(w, v);
        self.take(next, v.time())
    }

    /// Observe hook: note an unmet traction demand at the accepted point.
    fn observe(&mut self, w: &ParallelEmsWiring, v: &View<'_>) {
        let x = Self::inputs(w, v, false);
        let sp = self.split(self.mode, x);
        let short = x[0] - sp.t_eng.0 - sp.t_mot.0;
        let t = v.time();
        let u = &mut self.unmet;
        // A shortfall beyond rounding (1e-9 of the demand).
        if x[0] > 0.0 && short > 1e-9 * x[0] {
            u.time += t - u.t_last.unwrap_or(t);
            u.first.get_or_insert(t);
            if short > u.worst.0 {
                u.worst = (short, t);
            }
        }
        u.t_last = Some(t);
    }

    /// Warnings hook: the demand was not met.
    fn warnings(&self, report: &mut dyn FnMut(String)) {
        let u = &self.unmet;
        if let Some(t0) = u.first {
            report(format!(
                "the traction demand exceeded the engine's and the motor's limits for {:.3} s (first at t = {t0} s; \
                 largest shortfall {:.1} N·m at t = {} s): the vehicle falls behind its demand",
                u.time, u.worst.0, u.worst.1
            ));
        }
    }

    fn clutch(&self) -> f64 {
        if self.mode == Mode::Engine {
            self.c_max
        } else {
            0.0
        }
    }
}

impl Component for ParallelEms {
    type Wiring = ParallelEmsWiring;
    const HOOKS: Hooks<Self> = Hooks {
        accept: Some(Self::accept_step),
        settle: Some(Self::settle_mode),
        event_time: Some(Self::switch_time),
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
        (3..6)
            .map(|k| Branch::new(k, Branch::REFERENCE, BranchKind::AcrossSource))
            .collect()
    }
    fn is_linear(&self) -> bool {
        false
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<ParallelEmsWiring, BuildError> {
        let inp: [Unknown; 3] = std::array::from_fn(|k| s.terminal(k));
        let out: [Unknown; 3] = std::array::from_fn(|k| s.terminal(3 + k));
        let slots = out.map(|row| {
            [
                s.slot(row, inp[0]),
                s.slot(row, inp[1]),
                s.slot(row, inp[2]),
                s.slot(row, row),
            ]
        });
        Ok(ParallelEmsWiring { inp, out, slots })
    }
    fn load(&mut self, w: &ParallelEmsWiring, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let x = w.inp.map(|u| l.x(u));
        let sp = self.split(self.mode, x);
        // Row y − f(x) = 0: G = [−∂f, 1], b = f(x₀) − ∂f·x₀.
        for (k, f) in [sp.t_eng, sp.t_mot, D::c(self.clutch())].into_iter().enumerate() {
            let row = &w.slots[k];
            let mut b = f.0;
            for c in 0..3 {
                l.add_g(row[c], -f.1[c]);
                b -= f.1[c] * x[c];
            }
            l.add_g(row[3], 1.0);
            l.add_b(w.out[k], b);
        }
        Ok(())
    }
    fn quantity(&self, w: &ParallelEmsWiring, k: usize, v: &View<'_>) -> f64 {
        let x = Self::inputs(w, v, false);
        match k {
            0 => match self.mode {
                Mode::Electric => 0.0,
                Mode::Engine => 1.0,
                Mode::Braking => 2.0,
            },
            1 => x[0] * x[1],
            2 => self.split(self.mode, x).t_eng.0,
            3 => self.split(self.mode, x).t_mot.0,
            _ => self.clutch(),
        }
    }
}
