//! Stop conditions (`.stop when v(out) > 12`, ngspice's `stop when`): a
//! transient ends cleanly at the instant a condition first holds. Each is
//! `g = lhs − rhs` compared with 0, evaluated on the probes at every
//! accepted point; a step across which it becomes true is redone to end at
//! the crossing, found by the secant of `g` over the step (as a
//! component's event: `event_tol` of the nominal step, at most 50 redos),
//! and the run ends there with its last row at that time.

use crate::component::{Mode, View};
use crate::group::Components;
use crate::record::{eval, Column};
use crate::sim::Simulator;

/// How the two sides compare.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Compare {
    /// `lhs > rhs`.
    Above,
    /// `lhs < rhs`.
    Below,
    /// `lhs = rhs`: the first crossing, either way.
    Crosses,
}

/// One side of a condition.
#[derive(Debug, Clone)]
pub enum Side {
    /// A column's value.
    Column(Column),
    /// A constant.
    Value(f64),
}

impl Side {
    fn value(&self, v: &View<'_>, comps: &Components) -> f64 {
        match self {
            Side::Column(c) => eval(&c.probe, v, comps),
            Side::Value(x) => *x,
        }
    }
}

/// A stop condition.
#[derive(Debug, Clone)]
pub struct StopWhen {
    /// Its text, for the reason recorded (`abat.soc < 0.2`).
    pub text: String,
    /// Left side.
    pub lhs: Side,
    /// How they compare.
    pub compare: Compare,
    /// Right side.
    pub rhs: Side,
}

impl StopWhen {
    /// `lhs − rhs` at the solution `v`.
    fn g(&self, v: &View<'_>, comps: &Components) -> f64 {
        self.lhs.value(v, comps) - self.rhs.value(v, comps)
    }

    /// Whether the condition holds for `g`, after `g_prev` at the last
    /// accepted point (a crossing needs both).
    fn holds(&self, g_prev: f64, g: f64) -> bool {
        match self.compare {
            Compare::Above => g > 0.0,
            Compare::Below => g < 0.0,
            Compare::Crosses => g == 0.0 || (g_prev != 0.0 && g.signum() != g_prev.signum()),
        }
    }
}

/// Why and when a run was stopped.
#[derive(Debug, Clone, PartialEq)]
pub struct Stopped {
    /// The instant.
    pub time: f64,
    /// The condition's index among those set.
    pub index: usize,
    /// Its text.
    pub text: String,
}

/// The conditions of a run and `g` at the last accepted point.
#[derive(Debug, Default)]
pub(crate) struct Stops {
    pub(crate) when: Vec<StopWhen>,
    g_prev: Vec<f64>,
}

/// Where a step stands against the conditions.
pub(super) enum StopCheck {
    /// None holds at the step's end.
    Clear,
    /// One becomes true inside the step: redo it to end here.
    RedoTo(f64),
    /// One holds at the step's end (within the tolerance): stop there.
    Stop(usize),
}

impl Simulator {
    /// Set the stop conditions of the next transients (replacing any).
    pub fn set_stop_conditions(&mut self, when: Vec<StopWhen>) {
        self.stops = Stops {
            g_prev: vec![0.0; when.len()],
            when,
        };
    }

    /// At the start of a transient: `g` at the initial point, and the first
    /// condition that already holds there (the run then stops at once).
    pub(super) fn stops_start(&mut self) -> Option<usize> {
        let v = self.sol.view(self.time, self.times[0], Mode::Tran);
        let mut first = None;
        for (k, s) in self.stops.when.iter().enumerate() {
            let g = s.g(&v, &self.comps);
            self.stops.g_prev[k] = g;
            let holds = match s.compare {
                Compare::Crosses => g == 0.0,
                _ => s.holds(g, g),
            };
            if holds && first.is_none() {
                first = Some(k);
            }
        }
        first
    }

    /// After a step from `t` to `target` is solved (and its events and
    /// truncation error accepted): the first condition that becomes true
    /// in it. `tol` is how close to the crossing the step must end.
    pub(super) fn stops_check(&self, target: f64, t: f64, tol: f64, retries: usize) -> StopCheck {
        if self.stops.when.is_empty() {
            return StopCheck::Clear;
        }
        let v = self.sol.view(target, t, Mode::Tran);
        let mut first: Option<(f64, usize)> = None;
        for (k, s) in self.stops.when.iter().enumerate() {
            let (g0, g1) = (self.stops.g_prev[k], s.g(&v, &self.comps));
            if !s.holds(g0, g1) {
                continue;
            }
            // The secant's zero of g over the step (the end if g0 is 0 or
            // the two do not bracket it).
            let te = if g0 != g1 && g0 * g1 <= 0.0 {
                t + (target - t) * (g0 / (g0 - g1)).clamp(0.0, 1.0)
            } else {
                target
            };
            if first.is_none_or(|(f, _)| te < f) {
                first = Some((te, k));
            }
        }
        match first {
            None => StopCheck::Clear,
            Some((te, k)) if te >= target - tol || retries >= super::step::EVENT_RETRIES => StopCheck::Stop(k),
            Some((te, _)) => StopCheck::RedoTo((te + 0.5 * tol).min(target)),
        }
    }

    /// After a step is accepted: `g` there becomes the previous value.
    pub(super) fn stops_accept(&mut self) {
        if self.stops.when.is_empty() {
            return;
        }
        let v = self.sol.view(self.time, self.times[0], Mode::Tran);
        for (k, s) in self.stops.when.iter().enumerate() {
            self.stops.g_prev[k] = s.g(&v, &self.comps);
        }
    }

    /// The stop of the last transient, if a condition ended it.
    pub fn stopped(&self) -> Option<&Stopped> {
        self.stats.stopped.as_ref()
    }
}
