//! One transient step, the same for both drivers: Newton at the target
//! time, retried at ⅛ of the step when it fails; events located inside the
//! step and the step redone onto them; the truncation-error test (adaptive
//! stepping); then the accepted point recorded and committed.

use crate::component::{Accept, Mode};
use crate::error::SimError;
use crate::group::Components;
use crate::instance::Instance;
use crate::integrate::Coeffs;
use crate::record::Column;
use crate::sim::newton::{Fail, Point};
use crate::sim::Simulator;

/// The step controller aims at this fraction of the tolerance, so that
/// few steps are rejected and the accepted ones keep a margin.
pub(super) const STEP_AIM: f64 = 0.5;

/// Attempts to land on one event before the step is accepted as it is.
const EVENT_RETRIES: usize = 50;

/// The components with each optional hook, so that the driver calls only
/// those (a large linear circuit pays nothing for hooks it does not use).
#[derive(Debug, Default)]
pub(crate) struct Hooks {
    breakpoints: Vec<usize>,
    events: Vec<usize>,
    accept: Vec<usize>,
    max_step: Vec<usize>,
}

impl Hooks {
    pub(crate) fn new(comps: &Components) -> Self {
        let which = |f: &dyn Fn(&dyn Instance) -> bool| -> Vec<usize> {
            (0..comps.len()).filter(|&i| f(comps.get(i))).collect()
        };
        Hooks {
            breakpoints: which(&|c| c.has_breakpoints()),
            events: which(&|c| c.has_events()),
            accept: which(&|c| c.has_accept()),
            max_step: which(&|c| c.has_max_step()),
        }
    }
}

/// How a driver has its steps tried.
pub(super) struct Rules {
    /// Fixed stepping's nominal step: a step within `snap` of it is taken
    /// as exactly it (so the coefficients, and with them the
    /// factorisation, do not jitter by rounding).
    pub nominal: Option<f64>,
    /// Times this close count as equal.
    pub snap: f64,
    /// Smallest step.
    pub hmin: f64,
    /// How close after an event a redone step must end (s).
    pub event_tol: f64,
    /// Test the truncation error (adaptive stepping).
    pub lte: bool,
    /// What a step below `hmin` is blamed on.
    pub too_small: &'static str,
}

/// An accepted step.
pub(super) struct Taken {
    /// Its length.
    pub h: f64,
    /// The order of its formula.
    pub order: usize,
    /// Truncation error over tolerance (adaptive stepping).
    pub ratio: Option<f64>,
    /// A component reported a discontinuity on accepting it.
    pub disc: bool,
    /// The step length the last Newton failure cut to, if Newton failed.
    pub newton_cut: Option<f64>,
}

/// What the driver does with a step after looking for events in it.
enum EventRedo {
    /// No event inside: keep it.
    Accept,
    /// Redo it to end at this time, just past the event.
    To(f64),
    /// Redo it as it was, from the state switched at its start.
    Same,
}

impl Simulator {
    /// Step from the accepted point at `t` to `target`, until a step is
    /// accepted: a Newton failure cuts the step to ⅛ (`at_bp` cleared, as
    /// the step no longer ends on its breakpoint), an event inside moves
    /// `target` onto it, a truncation error above the tolerance shrinks it.
    /// The accepted point's probes are evaluated into the recorder, then
    /// the components accept it. `target` is where the step ended.
    pub(super) fn take_step(
        &mut self,
        t: f64,
        target: &mut f64,
        at_bp: &mut bool,
        cda: usize,
        rules: &Rules,
        cols: &[Column],
    ) -> Result<Taken, SimError> {
        let method = self.opts.method;
        let mut event_retries = 0;
        let mut newton_cut = None;
        loop {
            let mut h = *target - t;
            if let Some(h_nom) = rules.nominal {
                if (h - h_nom).abs() <= rules.snap {
                    h = h_nom;
                }
            }
            if h < rules.hmin {
                return Err(SimError::StepTooSmall {
                    time: t,
                    step: h,
                    hmin: rules.hmin,
                    cause: rules.too_small.into(),
                });
            }
            let order = self.order_for_step(cda);
            let coeffs = Coeffs::new(method, order, h, self.h_last.max(f64::MIN_POSITIVE));
            self.time = *target;
            match self.solve(&Point::step(coeffs, *target, t, self.opts.itl_tran)) {
                Ok(_) => {}
                Err(f @ Fail::NoConv { .. }) => {
                    self.stats.rejected_newton += 1;
                    if h / 8.0 < rules.hmin {
                        return Err(self.fail(f, *target));
                    }
                    self.sol.restore_prev();
                    newton_cut = Some(h / 8.0);
                    *target = t + h / 8.0;
                    *at_bp = false;
                    continue;
                }
                Err(f) => return Err(self.fail(f, *target)),
            }
            match self.locate_event(*target, t, rules.event_tol, rules.hmin, &mut event_retries) {
                EventRedo::Accept => {}
                EventRedo::Same => continue,
                EventRedo::To(te) => {
                    *target = te;
                    *at_bp = false;
                    continue;
                }
            }
            let ratio = if rules.lte {
                self.lte_ratio(&coeffs, *target)
            } else {
                None
            };
            if let Some(r) = ratio {
                if r > 1.0 && h > rules.hmin * 1.01 {
                    self.stats.rejected_lte += 1;
                    // error ∝ h^(order+1): the step that would meet STEP_AIM.
                    let f = (STEP_AIM / r).powf(1.0 / (coeffs.order as f64 + 1.0)).clamp(0.1, 0.9);
                    self.sol.restore_prev();
                    *target = t + (h * f).max(rules.hmin);
                    *at_bp = false;
                    continue;
                }
            }
            self.rec
                .eval(cols, &self.sol.view(self.time, self.times[0], Mode::Tran), &self.comps);
            let disc = self.accept(h);
            return Ok(Taken {
                h,
                order: coeffs.order,
                ratio,
                disc,
                newton_cut,
            });
        }
    }

    /// The step's truncation error over its tolerance: the states' estimate
    /// (divided by `trtol`) and the components' own, the larger.
    fn lte_ratio(&self, coeffs: &Coeffs, target: f64) -> Option<f64> {
        let times = [target, self.times[0], self.times[1], self.times[2]];
        let mut ratio = self
            .sol
            .store
            .lte_ratio(coeffs, &times, self.depth + 1, self.opts.reltol)
            .map(|(r, _)| r / self.opts.trtol);
        let v = self.view();
        for c in self.comps.iter() {
            if let Some(r) = c.truncation_error(&v) {
                ratio = Some(ratio.map_or(r, |x: f64| x.max(r)));
            }
        }
        ratio
    }

    /// Backward Euler for the half steps after a discontinuity (`cda > 0`),
    /// else the method's order, limited by the accepted points since the
    /// last discontinuity.
    pub(super) fn order_for_step(&self, cda: usize) -> usize {
        if cda > 0 {
            1
        } else {
            self.opts.method.order().min(self.depth)
        }
    }

    /// The smallest step: `Options::hmin`, else 10⁻⁹ of the nominal one.
    pub(super) fn hmin(&self, h_nom: f64) -> f64 {
        self.opts.hmin.unwrap_or(1e-9 * h_nom)
    }

    /// The components' first breakpoint strictly after `t` (∞ if none).
    pub(super) fn next_breakpoint(&self, t: f64) -> f64 {
        let mut bp = f64::INFINITY;
        for &i in &self.hooks.breakpoints {
            if let Some(b) = self.comps.get(i).next_breakpoint(t) {
                if b > t && b < bp {
                    bp = b;
                }
            }
        }
        bp
    }

    /// The largest next step the components allow (∞ if none limits it).
    pub(super) fn comps_max_step(&self) -> f64 {
        let v = self.view();
        self.hooks
            .max_step
            .iter()
            .filter_map(|&i| self.comps.get(i).max_step(&v))
            .fold(f64::INFINITY, f64::min)
    }

    /// The earliest event the components report in the step just solved,
    /// clamped to the step.
    fn event_time(&self, t_new: f64, t_prev: f64) -> Option<f64> {
        if self.hooks.events.is_empty() {
            return None;
        }
        let v = self.sol.view(t_new, t_prev, Mode::Tran);
        let mut te: Option<f64> = None;
        for &i in &self.hooks.events {
            if let Some(t) = self.comps.get(i).event_time(&v) {
                let t = t.clamp(t_prev, t_new);
                te = Some(te.map_or(t, |e: f64| e.min(t)));
            }
        }
        te
    }

    /// After a step to `target` from `t` solved: does a component report
    /// an event inside it? Then the step is redone, ending just past the
    /// event (`To`), or, for an event at its very start, from the switched
    /// state (`Same`); `Accept` otherwise (or after 50 attempts). The
    /// solution is restored to the step's start for a redo.
    fn locate_event(&mut self, target: f64, t: f64, tol: f64, hmin: f64, retries: &mut usize) -> EventRedo {
        let Some(te) = self.event_time(target, t) else {
            return EventRedo::Accept;
        };
        if te >= target - tol || *retries >= EVENT_RETRIES {
            return EventRedo::Accept;
        }
        self.stats.rejected_event += 1;
        *retries += 1;
        if te - t > hmin {
            self.sol.restore_prev();
            return EventRedo::To((te + 0.5 * tol).min(target));
        }
        if self.switch_at_step_start(target, t) {
            self.sol.restore_prev();
            return EventRedo::Same;
        }
        EventRedo::Accept
    }

    /// An event located at the very start of the step just tried (the
    /// previous solution sits on a threshold, say a PI output reaching its
    /// limit exactly on a grid point): the discrete state changes at `t_prev`
    /// itself. The event components settle their state to the one the
    /// trial solution calls for ([`Component::settle`]); if any changed, the
    /// step is redone from a discontinuity. Returns whether it changed.
    fn switch_at_step_start(&mut self, t_new: f64, t_prev: f64) -> bool {
        let v = self.sol.view(t_new, t_prev, Mode::Tran);
        let mut changed = false;
        for &i in &self.hooks.events {
            changed |= self.comps.get_mut(i).settle(&v);
        }
        if changed {
            self.newton.discrete_state_changed();
            self.depth = 1;
            self.stats.events += 1;
        }
        changed
    }

    /// Accept the present solution at `self.time` after a step of `h`: the
    /// ledger advances, components accept (a switch toggles), the states
    /// rotate and the solution becomes the previous one. Returns whether a
    /// component reported a discontinuity.
    fn accept(&mut self, h: f64) -> bool {
        let v = self.sol.view(self.time, self.times[0], Mode::Tran);
        if self.opts.energy {
            self.ledger.advance(&self.comps, &v, h);
        }
        let mut a = Accept {
            view: v,
            discontinuity: false,
        };
        for &i in &self.hooks.accept {
            self.comps.get_mut(i).accept(&mut a);
        }
        let disc = a.discontinuity;
        self.sol.store.rotate();
        self.sol.x_prev.copy_from_slice(&self.sol.x);
        self.times = [self.time, self.times[0], self.times[1], self.times[2]];
        self.depth += 1;
        self.h_last = h;
        self.stats.accepted += 1;
        self.stats.min_step = self.stats.min_step.min(h);
        self.stats.max_step = self.stats.max_step.max(h);
        if disc {
            self.stats.events += 1;
            self.newton.discrete_state_changed();
            self.depth = 1;
        }
        disc
    }
}
