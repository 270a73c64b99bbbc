//! The transient drivers: the start (operating point or UIC), then steps
//! chosen on a fixed grid or by the truncation error. Both pick a target
//! time (breakpoints, output times, the components' maximum step, the half
//! steps of damping) and hand it to the one step routine
//! ([`Simulator::take_step`]); they differ only in how they choose the
//! target and how rows reach the sink.

use crate::component::Mode;
use crate::error::SimError;
use crate::fpenv::FlushSubnormals;
use crate::integrate::{Coeffs, Method};
use crate::record::{Column, Sink};
use crate::sim::columns::non_finite_output;
use crate::sim::grid::Grid;
use crate::sim::ledger::Ledger;
use crate::sim::newton::Point;
use crate::sim::ringing::RingWatch;
use crate::sim::step::{Rules, Stall, STEP_AIM};
use crate::sim::{Simulator, Stats, Stepping, TranSpec};

impl Simulator {
    /// Run a transient analysis, streaming `cols` at the output times
    /// (every `spec.step` from `spec.start`) to `sink`. The caller ends the
    /// sink ([`Sink::end`]) once it has added what it wants (run metadata).
    pub fn tran(&mut self, spec: &TranSpec, cols: &[Column], sink: &mut dyn Sink) -> Result<Stats, SimError> {
        let _fp = FlushSubnormals::new();
        let bad = |m: &str| Err(SimError::Settings(m.to_string()));
        if !(spec.step > 0.0 && spec.step.is_finite()) {
            return bad("TSTEP must be positive");
        }
        if !(spec.stop > 0.0 && spec.stop.is_finite()) {
            return bad("TSTOP must be positive");
        }
        if spec.step > spec.stop {
            return bad("TSTEP must not exceed TSTOP");
        }
        if !(spec.start >= 0.0 && spec.start < spec.stop) {
            return bad("TSTART must lie in [0, TSTOP)");
        }
        if let Some(m) = spec.max_step {
            if m.is_nan() || m <= 0.0 {
                return bad("TMAX must be positive");
            }
        }
        self.initial_state(spec.uic, spec.nominal_step())?;
        self.observe(Mode::Tran);
        if self.opts.energy {
            self.ledger = Ledger::start(&self.comps, &self.view());
        }
        sink.begin(cols)?;
        self.rec.begin(cols.len());
        let v = self.sol.view(self.time, self.times[0], Mode::Tran);
        if let Err(k) = self.rec.eval(cols, &v, &self.comps) {
            return Err(non_finite_output(self.time, &cols[k], &self.unknowns, &self.comps));
        }
        if spec.start <= 0.0 {
            sink.row(0.0, self.rec.row())?;
        }
        self.rec.push(0.0);
        self.stats.stopped = None;
        if let Some(k) = self.stops_start() {
            // The condition holds at the start: the run is its first row.
            self.stopped_at(0.0, k);
            return Ok(self.stats.clone());
        }
        self.stall = Stall::default();
        self.ring = if self.opts.method == Method::Trapezoidal {
            RingWatch::new(self.sol.store.len())
        } else {
            RingWatch::default()
        };
        match spec.stepping {
            Stepping::Fixed => self.run_fixed(spec, cols, sink)?,
            Stepping::Adaptive => self.run_adaptive(spec, cols, sink)?,
        }
        Ok(self.stats.clone())
    }

    /// Record that stop condition `k` ended the run at `t`.
    fn stopped_at(&mut self, t: f64, k: usize) {
        self.stats.stopped = Some(crate::sim::Stopped {
            time: t,
            index: k,
            text: self.stops.when[k].text.clone(),
        });
    }

    /// The state at `t = 0`: the operating point, or under UIC the initial
    /// conditions; then the history starts there.
    fn initial_state(&mut self, uic: bool, h_nom: f64) -> Result<(), SimError> {
        if uic {
            self.initial_guess();
            for &(u, v) in &self.newton.node_ic {
                self.sol.x[u.0 as usize] = v;
            }
            self.settle(Mode::InitUic);
            let p = Point {
                mode: Mode::InitUic,
                ..Point::dc(1.0, 0.0, 0)
            };
            self.newton
                .load(&mut self.comps, &mut self.sol, &p, 0, false, None)
                .map_err(|f| f.into_error(0.0, &self.unknowns, &self.comps))?;
        } else {
            self.solve_op()?;
        }
        self.stats = Stats {
            min_step: f64::INFINITY,
            ..Stats::default()
        };
        self.sol.store.rotate();
        self.sol.store.seed_present();
        self.sol.x_prev.copy_from_slice(&self.sol.x);
        self.time = 0.0;
        self.times = [0.0; 4];
        self.depth = 1;
        self.newton.forget_factorisation();
        if uic {
            self.consistent_uic_start(h_nom);
        }
        Ok(())
    }

    /// Under UIC the states start where the user put them (a capacitor's
    /// `ic=`, an inductor's current, `.ic` node values), but the unknowns
    /// that merely follow from them — the voltage of a node that only a
    /// capacitor with `ic=` defines, a source's current — are still the
    /// zeros Newton starts from. The `t = 0` row, the energy ledger's
    /// starting point and the first step's previous solution should show
    /// the circuit as it stands at `0⁺`: so solve one backward-Euler step of
    /// a vanishing length (10⁻⁹ of the step, i.e. the states held at their
    /// initial values, the algebraic unknowns consistent with them), keep
    /// its solution as the unknowns at t = 0 and throw its states away.
    /// If that Newton fails, the zeros stay (as before, and as ngspice).
    fn consistent_uic_start(&mut self, h_nom: f64) {
        let h = 1e-9 * h_nom;
        let coeffs = Coeffs::new(Method::BackwardEuler, 1, h, h);
        let saved = self.sol.x.clone();
        let stats = self.stats.clone();
        let point = Point::step(coeffs, h, 0.0, self.opts.itl_tran);
        if self.solve(&point).is_err() {
            self.sol.x.copy_from_slice(&saved);
        } else if self.settle(Mode::InitUic) && self.solve(&point).is_err() {
            // The discrete states settle on the consistent start (a rate
            // limiter whose input starts far from its output starts on its
            // limit), and the start is solved again in them.
            self.sol.x.copy_from_slice(&saved);
        }
        // The states of the trial step are not the initial ones.
        self.sol.store.seed_present();
        self.sol.x_prev.copy_from_slice(&self.sol.x);
        self.newton.forget_factorisation();
        self.stats = stats;
    }

    /// Fixed stepping: the grid `k·h_nom`, cut to land on output times and
    /// breakpoints and by the components' maximum step; after a Newton
    /// failure the cut step doubles back to the grid.
    fn run_fixed(&mut self, spec: &TranSpec, cols: &[Column], sink: &mut dyn Sink) -> Result<(), SimError> {
        let h_nom = spec.nominal_step();
        let snap = 1e-9 * h_nom;
        let rules = Rules {
            nominal: Some(h_nom),
            snap,
            hmin: self.hmin(h_nom),
            event_tol: self.opts.event_tol * h_nom,
            lte: false,
            too_small: "Newton failures or events closer than the minimum step",
            h_nom,
        };
        self.rec.grid(spec.step, spec.start, spec.stop, snap);
        // The step grid k·h_nom from the step counter (never accumulated).
        let grid = Grid::new(h_nom);
        let mut k_grid = 1u64;
        let mut t_k = grid.at(k_grid);
        let mut t = 0.0f64;
        let mut cut: Option<f64> = None;
        let mut cda = 0usize;
        let method = self.opts.method;
        while t < spec.stop - Grid::tol(snap, spec.stop) {
            let t_grid = t_k.min(spec.stop);
            let t_out = self.rec.next_output();
            let tol = Grid::tol(snap, t_grid);
            let bp = self.next_breakpoint(t + Grid::tol(snap, t));
            let mut target = t_grid.min(t_out);
            let mut at_bp = false;
            if bp <= target + tol {
                // Snap a breakpoint onto a grid or output time that close.
                if (target - bp).abs() > tol {
                    target = bp;
                }
                at_bp = true;
            }
            if let Some(c) = cut {
                if t + c < target - snap {
                    target = t + c;
                    at_bp = false;
                }
            }
            let hmax = self.comps_max_step();
            if t + hmax < target - snap {
                target = t + hmax;
                at_bp = false;
            }
            if cda == 2 {
                target = t + 0.5 * (target - t);
                at_bp = false;
            } else if self.depth == 1 && cda == 0 && target - t > method.restart_fraction() * h_nom * 1.5 {
                // The first-order step after a start or a discontinuity is
                // short for the trapezoidal rule (see `Method::restart_fraction`);
                // the step then returns to the grid.
                target = t + method.restart_fraction() * h_nom;
                at_bp = false;
            }
            let taken = self.take_step(t, &mut target, &mut at_bp, cda, &rules, cols)?;
            if taken.newton_cut.is_some() {
                cut = taken.newton_cut;
            }
            self.rec.write_landed(target, sink)?;
            if let Some(k) = taken.stop {
                self.rec.write_stop(target, sink)?;
                self.stopped_at(target, k);
                return Ok(());
            }
            t = target;
            let tol = Grid::tol(snap, t);
            if (t - t_k.min(spec.stop)).abs() <= tol {
                k_grid += 1;
                t_k = grid.at(k_grid);
            }
            // A step cut by a breakpoint returns to the grid afterwards.
            while t_k <= t + tol {
                k_grid += 1;
                t_k = grid.at(k_grid);
            }
            self.rec.skip_passed(t);
            if let Some(c) = cut {
                let c2 = 2.0 * c;
                cut = if c2 >= h_nom { None } else { Some(c2) };
            }
            cda = cda.saturating_sub(1);
            if at_bp {
                self.stats.breakpoints += 1;
            }
            if taken.disc || at_bp {
                self.depth = 1;
                if self.opts.damping {
                    cda = 2;
                }
            }
        }
        Ok(())
    }

    /// Adaptive stepping: the step the truncation error allows (aiming at
    /// `STEP_AIM` of the tolerance, growing at most ×2), up to `TMAX`,
    /// stretched or cut to land on breakpoints; rows interpolated at the
    /// output times the steps pass.
    fn run_adaptive(&mut self, spec: &TranSpec, cols: &[Column], sink: &mut dyn Sink) -> Result<(), SimError> {
        let tmax = spec.max_step.unwrap_or(spec.step).min(spec.stop);
        let hmin = self.hmin(tmax.min(spec.step));
        let snap = 1e-9 * tmax.min(spec.step);
        let rules = Rules {
            nominal: None,
            snap,
            hmin,
            event_tol: self.opts.event_tol * spec.step.min(tmax),
            lte: true,
            too_small: "truncation error, Newton failures or events",
            h_nom: tmax.min(spec.step),
        };
        self.rec.grid(spec.step, spec.start, spec.stop, snap);
        let mut h = tmax.min(spec.step) / 10.0;
        let mut t = 0.0f64;
        let mut cda = 0usize;
        let mut last_disc_t = 0.0f64;
        while t < spec.stop - snap {
            let bp = self.next_breakpoint(t + snap);
            h = h.min(tmax).min(self.comps_max_step());
            let mut target = (t + h).min(spec.stop);
            let mut at_bp = false;
            if bp <= target + snap || bp - target < hmin.max(0.1 * h) {
                // Land on the breakpoint (stretching slightly rather than
                // leaving a sliver).
                if bp <= t + h * 1.1 {
                    target = bp.min(spec.stop);
                    at_bp = true;
                }
            }
            if cda == 2 {
                target = t + 0.5 * (target - t);
                at_bp = false;
            }
            let taken = self.take_step(t, &mut target, &mut at_bp, cda, &rules, cols)?;
            // Outputs in (t, target] by interpolation.
            self.rec.push(target);
            let names = (cols, &self.unknowns[..], &self.comps);
            self.rec.write_interpolated(target, last_disc_t, sink, names)?;
            if let Some(k) = taken.stop {
                self.rec.write_stop(target, sink)?;
                self.stopped_at(target, k);
                return Ok(());
            }
            t = target;
            cda = cda.saturating_sub(1);
            // error ∝ h^(order+1): grow towards the step that meets STEP_AIM.
            let grow = match taken.ratio {
                Some(r) if r > 0.0 => (STEP_AIM / r).powf(1.0 / (taken.order as f64 + 1.0)).clamp(0.2, 2.0),
                _ => 2.0,
            };
            h = (taken.h * grow).min(tmax);
            if at_bp {
                self.stats.breakpoints += 1;
            }
            if taken.disc || at_bp {
                self.depth = 1;
                last_disc_t = t;
                h = h.min(taken.h).max(hmin * 10.0) * 0.1;
                h = h.max((tmax.min(spec.step)) * 1e-3);
                if self.opts.damping {
                    cda = 2;
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::integrate::Method;
    use crate::record::MemorySink;
    use crate::sim::testkit::{Capacitor, Resistor, StepSource, Stiffening, Watcher};
    use crate::sim::{Options, TranSpec};
    use crate::Circuit;

    /// `v1` steps from 0 to 1 V at `t_step` into R = 1 kΩ, C = 1 µF
    /// (τ = 1 ms); recorded `v(out)`.
    fn rc(t_step: f64, opts: Options, spec: &TranSpec) -> (MemorySink, crate::Simulator) {
        let mut c = Circuit::new();
        c.add(StepSource::new("v1", 1.0, t_step), &["in", "0"]).unwrap();
        c.add(Resistor::new("r1", 1e3), &["in", "out"]).unwrap();
        c.add(Capacitor::new("c1", 1e-6), &["out", "0"]).unwrap();
        let mut sim = c.build(opts).unwrap();
        let cols = vec![sim.node_column("out").unwrap()];
        let mut sink = MemorySink::default();
        sim.tran(spec, &cols, &mut sink).unwrap();
        (sink, sim)
    }

    fn rc_exact(t: f64, t_step: f64) -> f64 {
        if t <= t_step {
            0.0
        } else {
            1.0 - (-(t - t_step) / 1e-3).exp()
        }
    }

    /// Fixed steps of τ/100 by the trapezoidal rule, the step at 0.35 ms
    /// between grid points: the driver lands on the breakpoint, and every
    /// output matches `1 − e^{−(t − t₀)/τ}` to the rule's O(h²) error
    /// (h²/12τ² ≈ 8e-6; the BE restart steps add a little).
    #[test]
    fn fixed_steps_follow_the_rc_step_response() {
        let spec = TranSpec::fixed(1e-5, 5e-3);
        let (out, sim) = rc(0.355e-3, Options::default(), &spec);
        assert_eq!(out.rows(), 501);
        assert_eq!(sim.stats().breakpoints, 1);
        let v = out.column("v(out)").unwrap();
        let worst = out
            .time
            .iter()
            .zip(&v)
            .map(|(&t, &v)| (v - rc_exact(t, 0.355e-3)).abs())
            .fold(0.0, f64::max);
        assert!(worst < 2e-5, "worst error {worst}");
    }

    /// Adaptive steps (Gear-2, reltol 1e-4) on the same response: the
    /// interpolated outputs stay within ten local tolerances (global error
    /// accumulates over the steps) of the exact values, and the steps grow past the output interval once the
    /// exponential flattens.
    #[test]
    fn adaptive_steps_follow_the_rc_step_response() {
        let opts = Options {
            method: Method::Gear2,
            reltol: 1e-4,
            ..Options::default()
        };
        let spec = TranSpec::adaptive(1e-4, 1e-2, 1e-3);
        let (out, sim) = rc(0.355e-3, opts, &spec);
        assert_eq!(out.rows(), 101);
        let v = out.column("v(out)").unwrap();
        let worst = out
            .time
            .iter()
            .zip(&v)
            .map(|(&t, &v)| (v - rc_exact(t, 0.355e-3)).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-3, "worst error {worst}");
        assert!(sim.stats().max_step > 1e-4, "{:?}", sim.stats());
        assert!(sim.stats().accepted < 100, "{:?}", sim.stats());
    }

    /// The observe hook sees every accepted point once — the start at 0,
    /// then each accepted step, in order, never a rejected trial — and the
    /// warnings come after the run, prefixed with the component's name: a
    /// watcher across the capacitor of the RC step response notes the
    /// first accepted point above 0.5 V, the grid point after
    /// `t₀ + τ·ln 2`.
    #[test]
    fn observe_sees_each_accepted_point_and_warnings_follow_the_run() {
        for spec in [TranSpec::fixed(1e-5, 5e-3), TranSpec::adaptive(1e-5, 5e-3, 1e-4)] {
            let mut c = Circuit::new();
            c.add(StepSource::new("v1", 1.0, 0.355e-3), &["in", "0"]).unwrap();
            c.add(Resistor::new("r1", 1e3), &["in", "out"]).unwrap();
            c.add(Capacitor::new("c1", 1e-6), &["out", "0"]).unwrap();
            c.add(Watcher::new("w1", 0.5), &["out", "0"]).unwrap();
            let mut sim = c.build(Options::default()).unwrap();
            let cols = vec![sim.node_column("out").unwrap()];
            sim.tran(&spec, &cols, &mut MemorySink::default()).unwrap();
            let w = sim.component(3).as_any().downcast_ref::<Watcher>().unwrap();
            assert_eq!(w.seen, sim.stats().accepted + 1, "{spec:?}");
            assert_eq!(w.times[0], 0.0);
            assert!(w.times.windows(2).all(|p| p[1] > p[0]), "{spec:?}: in order, once each");
            let ws = sim.warnings();
            assert_eq!(ws.len(), 1, "{ws:?}");
            assert_eq!(ws[0].component, "w1");
            let msg = ws[0].message.strip_prefix("above 0.5 V from t = ").unwrap();
            let t: f64 = msg.trim_end_matches(" s").parse().unwrap();
            // v(out) = 1 − e^{−(t − t₀)/τ} crosses 0.5 V at t₀ + τ·ln 2; the
            // first accepted point after it is at most a step later.
            let t_cross = 0.355e-3 + 1e-3 * std::f64::consts::LN_2;
            let h = spec.max_step.unwrap_or(spec.step);
            assert!(
                t > t_cross - 1e-9 && t <= t_cross + h,
                "{spec:?}: {t} against {t_cross}"
            );
            assert_eq!(ws[0].to_string(), format!("'w1': {}", ws[0].message));
        }
    }

    /// A component whose Newton fails for steps longer than 2.5 µs (with a
    /// nominal 10 µs): both drivers retry at ⅛ of the step through the one
    /// shared path, count the rejections, and still follow the RC response.
    #[test]
    fn newton_failures_cut_the_step_in_both_drivers() {
        for spec in [TranSpec::fixed(1e-5, 1e-3), TranSpec::adaptive(1e-5, 1e-3, 1e-5)] {
            let mut c = Circuit::new();
            c.add(StepSource::new("v1", 1.0, 0.0), &["in", "0"]).unwrap();
            c.add(Resistor::new("r1", 1e3), &["in", "out"]).unwrap();
            c.add(Capacitor::new("c1", 1e-6), &["out", "0"]).unwrap();
            c.add(Stiffening::new("x1", 2.5e-6), &["out", "0"]).unwrap();
            let mut sim = c.build(Options::default()).unwrap();
            let cols = vec![sim.node_column("out").unwrap()];
            let mut sink = MemorySink::default();
            sim.tran(&spec, &cols, &mut sink).unwrap();
            let s = sim.stats();
            assert!(s.rejected_newton > 0, "{spec:?}: {s:?}");
            assert!(s.max_step <= 2.5e-6 * (1.0 + 1e-9), "{spec:?}: {s:?}");
            let v = *sink.column("v(out)").unwrap().last().unwrap();
            assert!((v - rc_exact(1e-3, 0.0)).abs() < 1e-5, "{spec:?}: {v}");
        }
    }
}
