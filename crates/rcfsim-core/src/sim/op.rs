//! The DC operating point: plain Newton, then gmin stepping, then source
//! stepping; switches and regions settled on the solution until they agree.

use crate::component::Mode;
use crate::domain::Variable;
use crate::error::SimError;
use crate::fpenv::FlushSubnormals;
use crate::sim::newton::{Fail, Point};
use crate::sim::{Simulator, Stats, UnknownKind};

/// gmin stepping starts at this conductance and divides it by 10 per
/// solve down to `Options::gmin`.
const GMIN_START: f64 = 1e-2;

impl Simulator {
    /// Compute the DC operating point (sources at `t = 0`). Falls back to
    /// gmin stepping, then source stepping. Switches and regions are then
    /// settled on the solution and it is solved again until they agree.
    /// The components observe the solution ([`Simulator::warnings`]).
    pub fn op(&mut self) -> Result<(), SimError> {
        self.solve_op()?;
        self.observe(Mode::Dc);
        Ok(())
    }

    /// [`Simulator::op`] without the observation (the start of a transient
    /// observes its own `t = 0` point).
    pub(super) fn solve_op(&mut self) -> Result<(), SimError> {
        let _fp = FlushSubnormals::new();
        self.stats = Stats::default();
        self.time = 0.0;
        self.initial_guess();
        for &(u, v) in &self.newton.node_ic {
            self.sol.x[u.0 as usize] = v;
        }
        self.op_solve()?;
        for _ in 0..20 {
            if !self.settle(Mode::Dc) {
                return Ok(());
            }
            self.op_solve()?;
        }
        Err(SimError::OperatingPoint {
            reason: "switch and diode states do not settle (they change on every solve)".into(),
        })
    }

    /// The operating point's starting iterate: each node at its domain's
    /// initial guess, internal unknowns at 0.
    pub(crate) fn initial_guess(&mut self) {
        for (x, u) in self.sol.x.iter_mut().zip(&self.unknowns) {
            *x = match (&u.kind, u.nature.variable) {
                (UnknownKind::Node(_), Variable::Across) => u.nature.domain.initial_guess(),
                _ => 0.0,
            };
        }
        self.sol.x[self.sol.n] = 0.0;
    }

    /// Every component makes its discrete state consistent with the DC
    /// solution (`Mode::Dc`) or, under UIC, with the initial conditions
    /// before anything is solved (`Mode::InitUic`: a node without `.ic` is
    /// only the initial guess there); returns whether any changed.
    pub(crate) fn settle(&mut self, mode: Mode) -> bool {
        let mut changed = false;
        let v = self.sol.view(0.0, 0.0, mode);
        for i in 0..self.comps.len() {
            changed |= self.comps.get_mut(i).settle(&v);
        }
        if changed {
            self.newton.discrete_state_changed();
        }
        changed
    }

    fn op_solve(&mut self) -> Result<(), SimError> {
        let itl = self.opts.itl_dc;
        let gmin = self.opts.gmin;
        let first = match self.solve(&Point::dc(1.0, gmin, itl)) {
            Ok(_) => return Ok(()),
            Err(f) => f,
        };
        if matches!(first, Fail::Component(..)) {
            return Err(self.fail(first, 0.0));
        }
        let first_msg = self.fail(first, 0.0).to_string();
        // gmin stepping: each solve starts from the previous one's solution.
        self.initial_guess();
        let mut ok = true;
        let mut g = GMIN_START;
        while g > gmin {
            if self.solve(&Point::dc(1.0, g, itl)).is_err() {
                ok = false;
                break;
            }
            g /= 10.0;
        }
        if ok && self.solve(&Point::dc(1.0, gmin, itl)).is_ok() {
            return Ok(());
        }
        // Source stepping: the sources ramp from 0, the increment doubling
        // on success (up to ¼) and quartered on failure (down to 10⁻⁴).
        self.initial_guess();
        let (mut sf, mut ds) = (0.0f64, 0.1f64);
        let mut last_err = None;
        while sf < 1.0 {
            let next = (sf + ds).min(1.0);
            let saved = self.sol.x.clone();
            match self.solve(&Point::dc(next, gmin, itl)) {
                Ok(_) => {
                    sf = next;
                    ds = (ds * 2.0).min(0.25);
                }
                Err(f) => {
                    self.sol.x = saved;
                    ds /= 4.0;
                    if ds < 1e-4 {
                        last_err = Some(self.fail(f, 0.0));
                        break;
                    }
                }
            }
        }
        if sf >= 1.0 {
            return Ok(());
        }
        // Limit relaxation: the components' output limits lifted (their
        // flat Jacobians can trap Newton in a cycle), then the operating
        // point again with them, from that solution.
        self.initial_guess();
        let relaxed = Point {
            relax_limits: true,
            ..Point::dc(1.0, gmin, itl)
        };
        if self.solve(&relaxed).is_ok() && self.solve(&Point::dc(1.0, gmin, itl)).is_ok() {
            return Ok(());
        }
        Err(SimError::OperatingPoint {
            reason: format!(
                "{first_msg}; gmin stepping, source stepping and limit relaxation failed too{}",
                last_err.map(|e| format!(" (last: {e})")).unwrap_or_default()
            ),
        })
    }
}

#[cfg(test)]
mod tests {
    use crate::sim::testkit::{Diode, Resistor, Stubborn, VoltageSource};
    use crate::sim::Options;
    use crate::Circuit;

    /// `V = R·i + v`, `i = Iₛ(e^{v/Vₜ} − 1)`: the diode voltage by bisection.
    fn diode_root(vs: f64, r: f64, is: f64, vt: f64) -> f64 {
        let (mut lo, mut hi) = (0.0f64, vs);
        for _ in 0..200 {
            let m = 0.5 * (lo + hi);
            if is * ((m / vt).exp() - 1.0) > (vs - m) / r {
                hi = m;
            } else {
                lo = m;
            }
        }
        lo
    }

    fn diode_circuit(opts: Options) -> crate::Simulator {
        let mut c = Circuit::new();
        c.add(VoltageSource::new("v1", 5.0), &["in", "0"]).unwrap();
        c.add(Resistor::new("r1", 1e3), &["in", "a"]).unwrap();
        c.add(Diode::new("d1", 1e-14, 0.025), &["a", "0"]).unwrap();
        c.build(opts).unwrap()
    }

    /// A diode behind 1 kΩ from 5 V: plain Newton from 0 V overshoots to
    /// ≈ 5 V and walks down by about Vₜ per iteration (≈ 180 iterations).
    /// With the default 100 iterations plain Newton fails and the
    /// fallbacks must find the root; with 400 plain Newton does. Both
    /// agree with the bisection root within Newton's tolerance.
    #[test]
    fn fallbacks_find_the_diode_operating_point() {
        let want = diode_root(5.0, 1e3, 1e-14, 0.025);
        let tol = 1e-3 * want + 1e-6;
        let mut sim = diode_circuit(Options::default());
        sim.op().unwrap();
        let v = sim.node_value("a").unwrap();
        assert!((v - want).abs() < tol, "fallback: v = {v}, root {want}");
        // More Newton iterations than plain Newton was allowed: the
        // fallbacks ran.
        assert!(sim.stats().newton_iterations > 100, "{:?}", sim.stats());

        let mut sim = diode_circuit(Options {
            itl_dc: 400,
            ..Options::default()
        });
        sim.op().unwrap();
        let v = sim.node_value("a").unwrap();
        assert!((v - want).abs() < tol, "plain: v = {v}, root {want}");
        assert!(sim.stats().newton_iterations <= 400);
    }

    /// A component that never lets Newton converge: every fallback fails
    /// and the error says so, quoting plain Newton's failure first.
    #[test]
    fn every_fallback_failing_is_reported() {
        let mut c = Circuit::new();
        c.add(VoltageSource::new("v1", 1.0), &["a", "0"]).unwrap();
        c.add(Stubborn::new("x1"), &["a", "0"]).unwrap();
        let mut sim = c.build(Options::default()).unwrap();
        let e = sim.op().unwrap_err().to_string();
        assert!(e.contains("Newton"), "{e}");
        assert!(
            e.contains("gmin stepping, source stepping and limit relaxation failed too"),
            "{e}"
        );
    }
}
