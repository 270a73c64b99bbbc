//! One transient step, the same for both drivers: Newton at the target
//! time, retried at ⅛ of the step when it fails; events located inside the
//! step and the step redone onto them; the truncation-error test (adaptive
//! stepping); then the accepted point recorded and committed. A run of
//! accepted steps that events or Newton failures keep cutting to a sliver
//! of the nominal step is stopped as making no progress ([`Stall`]).

use crate::component::{Accept, Mode};
use crate::error::SimError;
use crate::group::Components;
use crate::instance::Instance;
use crate::integrate::{Coeffs, Method};
use crate::record::Column;
use crate::sim::columns::non_finite_output;
use crate::sim::newton::{Fail, Point};
use crate::sim::stop::StopCheck;
use crate::sim::Simulator;

/// The step controller aims at this fraction of the tolerance, so that
/// few steps are rejected and the accepted ones keep a margin.
pub(super) const STEP_AIM: f64 = 0.5;

/// Attempts to land on one event before the step is accepted as it is.
pub(super) const EVENT_RETRIES: usize = 50;

/// Consecutive stalled steps (see [`STALL_FRACTION`]) after which the run
/// is stopped as making no progress.
pub(crate) const STALL_STEPS: usize = 10_000;

/// An accepted step is stalled when something cut it short — an event
/// redone onto, a Newton failure, a discrete state switched at its start,
/// a discontinuity reported on accepting it — and it is shorter than this
/// fraction of the nominal step (100 event tolerances at the default
/// `event_tol`). [`STALL_STEPS`] of them in a row advance the time by
/// less than one nominal step: a state switching back and forth at every
/// step (chattering), which would otherwise crawl on for ever above the
/// minimum step.
pub(crate) const STALL_FRACTION: f64 = 1e-4;

/// What cut a step short.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Blame {
    /// An event, a switch at the step's start or a discontinuity reported
    /// by this component.
    Event(usize),
    /// A Newton failure, worst at this unknown (and failing this
    /// component's own test, if that was the reason).
    Newton(usize, Option<usize>),
}

/// A run of stalled steps: how many, since when, and which cause cut most
/// of them (a majority vote, in constant memory).
#[derive(Debug, Default)]
struct StallRun {
    steps: usize,
    since: f64,
    candidate: Option<Blame>,
    votes: usize,
}

impl StallRun {
    /// Count a stalled step from `t` cut by `b`; the count so far.
    fn push(&mut self, t: f64, b: Blame) -> usize {
        if self.steps == 0 {
            self.since = t;
            self.votes = 0;
        }
        self.steps += 1;
        if self.votes == 0 {
            self.candidate = Some(b);
        }
        if self.candidate == Some(b) {
            self.votes += 1;
        } else {
            self.votes -= 1;
        }
        self.steps
    }
}

/// The watch over stalled steps, two rules:
/// - **chattering**: [`STALL_STEPS`] consecutive steps, each cut short (by
///   an event, a switch or a Newton failure) and shorter than
///   [`STALL_FRACTION`] of the nominal step; a step nothing cut starts
///   again (a switched converter's steps between its edges are not cut);
/// - **Newton**: [`STALL_STEPS`] steps cut by Newton failures with no step
///   of [`STALL_FRACTION`] of the nominal one or more between them; the
///   uncut short steps between them, as the step regrows from each cut,
///   do not start again (a healthy run's rare failures are followed by a
///   step of normal length).
#[derive(Debug, Default)]
pub(super) struct Stall {
    chatter: StallRun,
    newton: StallRun,
    /// The run that fired.
    fired: (usize, f64),
}

impl Stall {
    /// After a step from `t` of length `h` accepted: count it when it was
    /// cut short (`blame`) to less than `below`. Returns the cause to blame
    /// once a rule fires.
    fn record(&mut self, t: f64, h: f64, below: f64, blame: Option<Blame>) -> Option<Blame> {
        if h >= below {
            self.chatter.steps = 0;
            self.newton.steps = 0;
            return None;
        }
        let Some(b) = blame else {
            self.chatter.steps = 0;
            return None;
        };
        let newton = matches!(b, Blame::Newton(..));
        let fired = if self.chatter.push(t, b) >= STALL_STEPS {
            Some(&self.chatter)
        } else if newton && self.newton.push(t, b) >= STALL_STEPS {
            Some(&self.newton)
        } else {
            None
        }?;
        self.fired = (fired.steps, fired.since);
        fired.candidate
    }
}

/// The components with each optional hook, so that the driver calls only
/// those (a large linear circuit pays nothing for hooks it does not use).
#[derive(Debug, Default)]
pub(crate) struct Hooks {
    breakpoints: Vec<usize>,
    events: Vec<usize>,
    accept: Vec<usize>,
    max_step: Vec<usize>,
    observe: Vec<usize>,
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
            observe: which(&|c| c.has_observe()),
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
    /// The nominal step ([`STALL_FRACTION`] of it is a stalled step).
    pub h_nom: f64,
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
    /// A stop condition holds at its end (its index): the run ends there.
    pub stop: Option<usize>,
}

/// An event found inside a step.
struct Event {
    /// When (clamped to the step).
    time: f64,
    /// The component that reported it first.
    component: usize,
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

/// The location of an event: what to do with the step, and whom to blame.
struct Located {
    redo: EventRedo,
    /// The component whose event (or switched state) cut the step.
    blame: Option<usize>,
}

impl Simulator {
    /// Step from the accepted point at `t` to `target`, until a step is
    /// accepted: a Newton failure cuts the step to ⅛ (`at_bp` cleared, as
    /// the step no longer ends on its breakpoint), an event inside moves
    /// `target` onto it, a truncation error above the tolerance shrinks it.
    /// The accepted point's probes are evaluated into the recorder, then
    /// the components accept it. `target` is where the step ended. Fails
    /// when the step made no progress ([`Stall`]).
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
        let mut blame: Option<Blame> = None;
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
            // The chord's first iterate from the last two solutions, when
            // both lie on the present smooth stretch (`jacobian=reuse` only:
            // fresh Newton starts from the last solution, as it always has).
            if self.opts.jacobian_reuse && self.depth >= 2 {
                self.sol.predict(h, self.h_last);
            }
            match self.solve(&Point::step(coeffs, *target, t, self.opts.itl_tran)) {
                Ok(_) => {}
                Err(f @ Fail::NoConv { .. }) => {
                    self.stats.rejected_newton += 1;
                    if h / 8.0 < rules.hmin {
                        return Err(self.fail(f, *target));
                    }
                    if let Fail::NoConv { worst, component, .. } = f {
                        blame = Some(Blame::Newton(worst, component));
                    }
                    self.sol.restore_prev();
                    newton_cut = Some(h / 8.0);
                    *target = t + h / 8.0;
                    *at_bp = false;
                    continue;
                }
                Err(f) => return Err(self.fail(f, *target)),
            }
            let located = self.locate_event(*target, t, rules.event_tol, rules.hmin, &mut event_retries);
            if let Some(c) = located.blame {
                blame = Some(Blame::Event(c));
            }
            match located.redo {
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
            let stop = match self.stops_check(*target, t, rules.event_tol, event_retries) {
                StopCheck::Clear => None,
                StopCheck::Stop(k) => Some(k),
                StopCheck::RedoTo(te) => {
                    self.stats.rejected_event += 1;
                    event_retries += 1;
                    self.sol.restore_prev();
                    *target = te;
                    *at_bp = false;
                    continue;
                }
            };
            // The columns at the accepted point: every step when rows are
            // interpolated (adaptive), else only where a row is written
            // (fixed steps land on the output times; a stop writes its row).
            if rules.nominal.is_none() || stop.is_some() || self.rec.lands(self.time) {
                let v = self.sol.view(self.time, self.times[0], Mode::Tran);
                if let Err(k) = self.rec.eval(cols, &v, &self.comps) {
                    return Err(non_finite_output(self.time, &cols[k], &self.unknowns, &self.comps));
                }
            }
            let disc = self.accept(h, coeffs.order);
            if let Some(c) = disc {
                blame = blame.or(Some(Blame::Event(c)));
            }
            if let Some(b) = self.stall.record(t, h, STALL_FRACTION * rules.h_nom, blame) {
                return Err(self.no_progress(b, rules.h_nom));
            }
            let disc = disc.is_some();
            self.stops_accept();
            return Ok(Taken {
                h,
                order: coeffs.order,
                ratio,
                disc,
                newton_cut,
                stop,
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

    /// The component whose breakpoints would cost the most steps over
    /// `[0, stop]`, with their number, exact or estimated: each
    /// component's breakpoints are walked up to `probe` of them, and a
    /// walk cut short is extrapolated linearly (a periodic source's rate is
    /// its first periods' rate). `None` when no component has breakpoints.
    pub fn busiest_breakpoints(&self, stop: f64, probe: usize) -> Option<(usize, f64)> {
        let mut busiest: Option<(usize, f64)> = None;
        for &i in &self.hooks.breakpoints {
            let c = self.comps.get(i);
            let (mut t, mut n) = (0.0_f64, 0usize);
            while n < probe {
                match c.next_breakpoint(t) {
                    Some(b) if b > t && b <= stop => (t, n) = (b, n + 1),
                    _ => break,
                }
            }
            let count = if n == probe && t > 0.0 && t < stop {
                n as f64 * stop / t
            } else {
                n as f64
            };
            if busiest.is_none_or(|(_, m)| count > m) {
                busiest = Some((i, count));
            }
        }
        busiest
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
    /// clamped to the step, and the first component to report it.
    fn event_time(&self, t_new: f64, t_prev: f64) -> Option<Event> {
        if self.hooks.events.is_empty() {
            return None;
        }
        let v = self.sol.view(t_new, t_prev, Mode::Tran);
        let mut first: Option<Event> = None;
        for &i in &self.hooks.events {
            if let Some(t) = self.comps.get(i).event_time(&v) {
                let t = t.clamp(t_prev, t_new);
                if first.as_ref().is_none_or(|e| t < e.time) {
                    first = Some(Event { time: t, component: i });
                }
            }
        }
        first
    }

    /// After a step to `target` from `t` solved: does a component report
    /// an event inside it? Then the step is redone, ending just past the
    /// event (`To`), or, for an event at its very start, from the switched
    /// state (`Same`); `Accept` otherwise (or after 50 attempts). The
    /// solution is restored to the step's start for a redo. The blame is
    /// the component whose event cut the step (none for an event at the
    /// step's end).
    fn locate_event(&mut self, target: f64, t: f64, tol: f64, hmin: f64, retries: &mut usize) -> Located {
        let accept = |blame| Located {
            redo: EventRedo::Accept,
            blame,
        };
        let Some(ev) = self.event_time(target, t) else {
            return accept(None);
        };
        let te = ev.time;
        if te >= target - tol {
            return accept(None);
        }
        let blame = Some(ev.component);
        if *retries >= EVENT_RETRIES {
            return accept(blame);
        }
        self.stats.rejected_event += 1;
        *retries += 1;
        if te - t > hmin {
            self.sol.restore_prev();
            return Located {
                redo: EventRedo::To((te + 0.5 * tol).min(target)),
                blame,
            };
        }
        if let Some(c) = self.switch_at_step_start(target, t) {
            self.sol.restore_prev();
            return Located {
                redo: EventRedo::Same,
                blame: Some(c),
            };
        }
        accept(blame)
    }

    /// An event located at the very start of the step just tried (the
    /// previous solution sits on a threshold, say a PI output reaching its
    /// limit exactly on a grid point): the discrete state changes at `t_prev`
    /// itself. The event components settle their state to the one the
    /// trial solution calls for ([`Component::settle`]); if any changed, the
    /// step is redone from a discontinuity. Returns the first component
    /// that changed, if any.
    fn switch_at_step_start(&mut self, t_new: f64, t_prev: f64) -> Option<usize> {
        let v = self.sol.view(t_new, t_prev, Mode::Tran);
        let mut changed = None;
        for &i in &self.hooks.events {
            if self.comps.get_mut(i).settle(&v) {
                changed = changed.or(Some(i));
            }
        }
        if changed.is_some() {
            self.newton.discrete_state_changed();
            self.depth = 1;
            self.stats.events += 1;
        }
        changed
    }

    /// Accept the present solution at `self.time` after a step of `h`: the
    /// ledger advances, components accept (a switch toggles), the states
    /// rotate and the solution becomes the previous one. Returns the first
    /// component that reported a discontinuity, if any.
    fn accept(&mut self, h: f64, order: usize) -> Option<usize> {
        let trapezoidal = order == 2 && self.opts.method == Method::Trapezoidal;
        self.ring.observe(&self.sol.store, trapezoidal, self.times[0], h);
        // Observed before the components accept: under the discrete state
        // the point was solved with.
        self.observe(Mode::Tran);
        let v = self.sol.view(self.time, self.times[0], Mode::Tran);
        if self.opts.energy {
            self.ledger.advance(&self.comps, &v, h);
        }
        let mut a = Accept {
            view: v,
            discontinuity: false,
        };
        let mut disc = None;
        for &i in &self.hooks.accept {
            self.comps.get_mut(i).accept(&mut a);
            if a.discontinuity && disc.is_none() {
                disc = Some(i);
            }
        }
        self.sol.store.rotate();
        std::mem::swap(&mut self.sol.x_old, &mut self.sol.x_prev);
        self.sol.x_prev.copy_from_slice(&self.sol.x);
        self.times = [self.time, self.times[0], self.times[1], self.times[2]];
        self.depth += 1;
        self.h_last = h;
        self.stats.accepted += 1;
        self.stats.min_step = self.stats.min_step.min(h);
        self.stats.max_step = self.stats.max_step.max(h);
        if disc.is_some() {
            self.stats.events += 1;
            self.newton.discrete_state_changed();
            self.depth = 1;
        }
        disc
    }

    /// The components with [`Hooks::observe`](crate::component::Hooks::observe)
    /// look at the present solution, an accepted point at `self.time`.
    pub(super) fn observe(&mut self, mode: Mode) {
        let v = self.sol.view(self.time, self.times[0], mode);
        for &i in &self.hooks.observe {
            self.comps.get_mut(i).observe(&v);
        }
    }

    /// The error for a run of stalled steps, blamed on `b`, at the present
    /// time.
    fn no_progress(&self, b: Blame, h_nom: f64) -> SimError {
        let comp = |c: usize| format!("component '{}'", self.comps.get(c).name());
        let component = match b {
            Blame::Event(c) | Blame::Newton(_, Some(c)) => Some(self.comps.get(c).name().to_string()),
            Blame::Newton(_, None) => None,
        };
        let culprit = match b {
            Blame::Event(c) => format!("{} is chattering: its events", comp(c)),
            Blame::Newton(u, c) => {
                let at = self.unknowns.get(u).map_or_else(|| "-".to_string(), |u| u.label());
                match c {
                    Some(c) => format!("Newton failures ({}, worst at {at})", comp(c)),
                    None => format!("Newton failures (worst at {at})"),
                }
            }
        };
        SimError::NoProgress {
            time: self.time,
            since: self.stall.fired.1,
            steps: self.stall.fired.0,
            fraction: STALL_FRACTION,
            step: h_nom,
            culprit,
            component,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Blame, Stall, STALL_FRACTION, STALL_STEPS};

    /// The chattering rule: STALL_STEPS consecutive accepted steps, each cut
    /// short and shorter than STALL_FRACTION of the nominal step, blamed on
    /// the cause of most of them; a step of normal length or one that
    /// nothing cut starts the count again.
    #[test]
    fn stalled_steps_in_a_row_stop_the_run() {
        let below = STALL_FRACTION;
        let short = 0.1 * below;
        let (relay, pid) = (Some(Blame::Event(3)), Some(Blame::Newton(7, None)));
        let mut s = Stall::default();
        let mut t = 0.0;
        let mut step = |s: &mut Stall, h: f64, b: Option<Blame>| {
            let r = s.record(t, h, below, b);
            t += h;
            (r, t)
        };
        // Interrupted once by a step nothing cut, once by a long cut step
        // (the Newton failures among them, a third, never reach the count).
        for k in 0..STALL_STEPS - 1 {
            assert_eq!(step(&mut s, short, if k % 3 == 0 { pid } else { relay }).0, None);
        }
        assert_eq!(step(&mut s, short, None).0, None);
        for _ in 0..STALL_STEPS - 1 {
            assert_eq!(step(&mut s, short, relay).0, None);
        }
        let (r, since) = step(&mut s, below, relay);
        assert_eq!(r, None, "not shorter than the fraction");
        // Then a full run: two thirds of it the relay's.
        for k in 0..STALL_STEPS - 1 {
            assert_eq!(step(&mut s, short, if k % 3 == 0 { pid } else { relay }).0, None);
        }
        assert_eq!(step(&mut s, short, pid).0, relay);
        assert_eq!(s.fired, (STALL_STEPS, since));
    }

    /// The Newton rule: STALL_STEPS Newton-cut steps with only short steps
    /// between them (the step regrowing after each cut, not cut itself)
    /// stop the run; one step of normal length starts again.
    #[test]
    fn newton_failures_between_short_steps_stop_the_run() {
        let below = STALL_FRACTION;
        let short = 0.1 * below;
        let cut = Some(Blame::Newton(5, Some(2)));
        let mut s = Stall::default();
        let mut t = 0.0;
        let mut step = |s: &mut Stall, h: f64, b: Option<Blame>| {
            let r = s.record(t, h, below, b);
            t += h;
            (r, t)
        };
        // A cut, then two regrowing steps nothing cut: all short.
        for _ in 0..STALL_STEPS - 1 {
            assert_eq!(step(&mut s, short, cut).0, None);
            assert_eq!(step(&mut s, short, None).0, None);
            assert_eq!(step(&mut s, 2.0 * short, None).0, None);
        }
        // A step of normal length: the count starts again.
        assert_eq!(step(&mut s, below, None).0, None);
        let (_, since) = step(&mut s, short, None);
        for _ in 0..STALL_STEPS - 1 {
            assert_eq!(step(&mut s, short, cut).0, None);
            assert_eq!(step(&mut s, short, None).0, None);
        }
        assert_eq!(step(&mut s, short, cut).0, cut);
        assert_eq!(s.fired, (STALL_STEPS, since));
    }
}
