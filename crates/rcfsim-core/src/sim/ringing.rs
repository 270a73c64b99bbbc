//! The watch for trapezoidal ringing. The trapezoidal rule is A-stable but
//! not L-stable: a mode whose time constant τ is far below the step decays
//! by `(1 − h/2τ)/(1 + h/2τ) → −1` a step, so any error in it (a start from
//! inconsistent values, an inductor interrupted, a forcing that moves each
//! step) alternates sign from step to step for as long as the run lasts.
//! A state then zig-zags: either its value (a motor's armature flux `L·i`
//! around its slowly moving solution) or its rate (an interrupted
//! inductor's voltage `dψ/dt`, while `ψ` itself stays put, since the rule's
//! `qₙ − qₙ₋₁ = h/2·(q̇ₙ + q̇ₙ₋₁)` cancels alternating rates). [`RING_STEPS`]
//! trapezoidal steps in a row whose changes alternate in sign, each larger
//! than the tolerance, make the run report the state once (formulation.md
//! §7, "Trapezoidal ringing"); the results are what the method computed.

use crate::integrate::{StateId, StateStore};
use crate::sim::Simulator;

/// Consecutive trapezoidal steps whose changes alternate in sign before a
/// state is reported as ringing.
pub(crate) const RING_STEPS: u32 = 20;

/// Accepted steps between two windows of the watch.
pub(crate) const RING_PERIOD: u64 = 500;

/// Steps a window lasts (unless a count is under way).
const WINDOW: u32 = RING_STEPS + 2;

/// A change counts when it exceeds this fraction of the largest magnitude
/// of the value (or of the rate) seen so far in the run: ringing a user
/// would see in a plot, not the 10⁻⁷-of-range zig-zag of a switched
/// converter's inductor in discontinuous conduction.
pub(crate) const RING_FRACTION: f64 = 1e-2;

/// The first state found ringing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ringing {
    /// When its zig-zag began.
    pub since: f64,
    /// The state (see [`StateStore`]).
    pub state: usize,
    /// Its rate zig-zags (else its value).
    pub rate: bool,
}

/// One zig-zag count: the last change and how many alternations in a row.
#[derive(Debug, Clone, Copy, Default)]
struct ZigZag {
    last: f64,
    count: u32,
    since: f64,
}

impl ZigZag {
    /// Count `change` (ignored below `tol`) of the step from `t`; true once
    /// [`RING_STEPS`] changes in a row alternated.
    fn push(&mut self, change: f64, tol: f64, t: f64) -> bool {
        let big = change.abs() > tol;
        if big && change * self.last < 0.0 {
            if self.count == 0 {
                self.since = t;
            }
            self.count += 1;
        } else {
            self.count = 0;
        }
        self.last = if big { change } else { 0.0 };
        self.count >= RING_STEPS
    }
}

/// Per state: the zig-zag of its value and of its rate, and the largest
/// magnitudes of each seen (their scales). Sized once per transient; nothing is
/// allocated per step.
#[derive(Debug, Default)]
pub(crate) struct RingWatch {
    value: Vec<ZigZag>,
    rate: Vec<ZigZag>,
    value_max: Vec<f64>,
    rate_max: Vec<f64>,
    /// Steps left in the present window.
    window: u32,
    /// Accepted steps observed or skipped.
    steps: u64,
    pub(crate) found: Option<Ringing>,
}

impl RingWatch {
    /// A watch over `n` states.
    pub(crate) fn new(n: usize) -> Self {
        RingWatch {
            value: vec![ZigZag::default(); n],
            rate: vec![ZigZag::default(); n],
            value_max: vec![0.0; n],
            rate_max: vec![0.0; n],
            window: WINDOW,
            steps: 0,
            found: None,
        }
    }

    /// After a step of length `h` from `t` is computed (level 0) and before
    /// it is accepted: `trapezoidal` when the step used the trapezoidal rule
    /// (order 2; the backward-Euler steps after a breakpoint or a
    /// discontinuity start every count again). A change counts above
    /// [`RING_FRACTION`] of the largest magnitude seen plus the state's
    /// `abstol` (for the rate, `abstol/h`). Stops watching once a state is
    /// found.
    pub(crate) fn observe(&mut self, store: &StateStore, trapezoidal: bool, t: f64, h: f64) {
        if self.found.is_some() || self.value.len() != store.len() {
            return;
        }
        self.steps += 1;
        if !trapezoidal || self.steps % RING_PERIOD == 0 {
            self.window = WINDOW;
        }
        if self.window == 0 {
            return;
        }
        self.window -= 1;
        let mut counting = false;
        for (i, d) in store.decls.iter().enumerate() {
            let id = StateId(i as u32);
            let (q0, q1) = (store.q(id, 0), store.q(id, 1));
            let (r0, r1) = (store.qdot(id, 0), store.qdot(id, 1));
            self.value_max[i] = self.value_max[i].max(q0.abs());
            self.rate_max[i] = self.rate_max[i].max(r0.abs());
            if !trapezoidal {
                self.value[i] = ZigZag::default();
                self.rate[i] = ZigZag::default();
                continue;
            }
            let value_tol = RING_FRACTION * self.value_max[i] + d.abstol;
            let rate_tol = RING_FRACTION * self.rate_max[i] + d.abstol / h;
            let by_value = self.value[i].push(q0 - q1, value_tol, t);
            let by_rate = self.rate[i].push(r0 - r1, rate_tol, t);
            counting |= self.value[i].count > 0 || self.rate[i].count > 0;
            if by_value || by_rate {
                let z = if by_value { self.value[i] } else { self.rate[i] };
                self.found = Some(Ringing {
                    since: z.since,
                    state: i,
                    rate: !by_value,
                });
                return;
            }
        }
        if counting && self.window == 0 {
            self.window = 1;
        }
    }
}

impl Simulator {
    /// The first state found ringing in the last transient, if any.
    pub fn ringing(&self) -> Option<Ringing> {
        self.ring.found
    }

    /// [`ringing`](Simulator::ringing) as a warning for the user: the
    /// component, its state, since when, and the remedies.
    pub fn ringing_warning(&self) -> Option<String> {
        let r = self.ring.found?;
        let d = &self.sol.store.decls[r.state];
        Some(format!(
            "trapezoidal ringing: the {} of state '{}' of component '{}' alternates at every step from t = {:e} s \
             ({RING_STEPS} steps in a row): a time constant far below the step, which the trapezoidal rule does \
             not damp, so the results oscillate around the solution (expected .options method=gear2, \
             stepping=adaptive or a smaller step; .options damping=1 after switching events)",
            if r.rate { "rate" } else { "value" },
            d.name,
            self.comps.get(d.owner).name(),
            r.since
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The test equation q̇ = −q/τ at h = 1000 τ under the trapezoidal rule:
    /// q̇ alternates, so its changes alternate, and the watch fires after
    /// RING_STEPS; a smooth decay (h = τ/10) never fires.
    #[test]
    fn a_stiff_mode_under_the_trapezoidal_rule_is_found() {
        for (h, rings) in [(1000.0, true), (0.1, false)] {
            let tau = 1.0;
            let mut store = StateStore::new();
            let id = store.declare(0, "q", 1e-12);
            let mut watch = RingWatch::new(1);
            let (mut q, mut t) = (1.0, 0.0);
            let mut found_at = None;
            for k in 0..200 {
                // Trapezoidal: q' = q·(1 − h/2τ)/(1 + h/2τ).
                let next = q * (1.0 - h / (2.0 * tau)) / (1.0 + h / (2.0 * tau));
                store.set_for_test(id, next, -next / tau, q, -q / tau);
                watch.observe(&store, true, t, h);
                if watch.found.is_some() && found_at.is_none() {
                    found_at = Some(k);
                }
                q = next;
                t += h;
            }
            assert_eq!(watch.found.is_some(), rings, "h = {h}: {watch:?}");
            if rings {
                // The first change has nothing to alternate with.
                assert_eq!(found_at, Some(RING_STEPS as usize));
            }
        }
    }
}
