//! The energy ledger (with [`Options::energy`](crate::sim::Options::energy)):
//! per component, `∫ supplied power dt` and `∫ dissipated power dt` by the
//! trapezoidal rule over the accepted steps, and the stored energy at the
//! start and now. Closure: `supplied − dissipated = stored − stored_start`.

use crate::component::View;
use crate::group::Components;

/// The energy ledger of a run (with [`Options::energy`](crate::sim::Options::energy)).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Ledger {
    /// ∫ supplied power dt (J).
    pub supplied: f64,
    /// ∫ dissipated power dt (J).
    pub dissipated: f64,
    /// Stored energy at the start (J).
    pub stored_start: f64,
    /// Stored energy now (J).
    pub stored: f64,
    /// The same four terms per component, in the circuit's order; the
    /// totals above are their sums.
    pub components: Vec<ComponentEnergy>,
}

/// One component's terms of the [`Ledger`] (J).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ComponentEnergy {
    /// ∫ supplied power dt.
    pub supplied: f64,
    /// ∫ dissipated power dt.
    pub dissipated: f64,
    /// Stored energy at the start.
    pub stored_start: f64,
    /// Stored energy now.
    pub stored: f64,
    /// Supplied and dissipated power at the last accepted point (W), for
    /// the trapezoidal sums.
    power: (f64, f64),
}

impl Ledger {
    /// `supplied − dissipated − Δstored`, relative to the largest term.
    pub fn closure_error(&self) -> f64 {
        let d = self.stored - self.stored_start;
        let scale = self
            .supplied
            .abs()
            .max(self.dissipated.abs())
            .max(d.abs())
            .max(f64::MIN_POSITIVE);
        (self.supplied - self.dissipated - d) / scale
    }

    /// The ledger at the start of a run: stored energies and powers at the
    /// initial solution `v`, nothing supplied or dissipated yet.
    pub(crate) fn start(comps: &Components, v: &View<'_>) -> Ledger {
        let components: Vec<ComponentEnergy> = comps
            .iter()
            .map(|c| {
                let e = c.stored_energy(v);
                ComponentEnergy {
                    stored_start: e,
                    stored: e,
                    power: (c.supplied_power(v), c.dissipated_power(v)),
                    ..ComponentEnergy::default()
                }
            })
            .collect();
        let s = components.iter().map(|e| e.stored).sum();
        Ledger {
            supplied: 0.0,
            dissipated: 0.0,
            stored_start: s,
            stored: s,
            components,
        }
    }

    /// Advance every component's terms over an accepted step of length `h`
    /// ending at the solution `v`: `∫ p dt += h·(p + p_prev)/2`.
    pub(crate) fn advance(&mut self, comps: &Components, v: &View<'_>, h: f64) {
        let (mut supplied, mut dissipated, mut stored) = (0.0, 0.0, 0.0);
        for (c, e) in comps.iter().zip(self.components.iter_mut()) {
            let (p_in, p_d) = (c.supplied_power(v), c.dissipated_power(v));
            e.supplied += 0.5 * h * (p_in + e.power.0);
            e.dissipated += 0.5 * h * (p_d + e.power.1);
            e.stored = c.stored_energy(v);
            e.power = (p_in, p_d);
            supplied += e.supplied;
            dissipated += e.dissipated;
            stored += e.stored;
        }
        self.supplied = supplied;
        self.dissipated = dissipated;
        self.stored = stored;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::component::Mode;
    use crate::instance::Wired;
    use crate::integrate::StateStore;
    use crate::sim::testkit::PowerRamp;
    use crate::sim::Solution;

    /// A source whose supplied power is `a·t + b` and whose dissipated
    /// power is `t²`, stepped by hand over uneven steps: the trapezoidal
    /// sums are exact for the linear power (`a·T²/2 + b·T`) and, for `t²`,
    /// off by the rule's known error `Σ h³·f''/12 = Σ h³/6` (the rule
    /// overestimates a convex integrand).
    #[test]
    fn trapezoidal_sums_over_accepted_steps() {
        let (a, b) = (3.0, 0.5);
        let mut comps = Components::default();
        comps.push(Wired {
            component: PowerRamp::new("p1", a, b),
            wiring: (),
        });
        let sol = Solution::new(0, StateStore::new());
        let mut ledger = Ledger::start(&comps, &sol.view(0.0, 0.0, Mode::Tran));
        let times = [0.0, 0.1, 0.25, 0.3, 0.7, 1.0];
        let mut h3 = 0.0;
        for w in times.windows(2) {
            let h = w[1] - w[0];
            h3 += h * h * h;
            ledger.advance(&comps, &sol.view(w[1], w[0], Mode::Tran), h);
        }
        let t = 1.0;
        assert!(
            (ledger.supplied - (a * t * t / 2.0 + b * t)).abs() < 1e-14,
            "{ledger:?}"
        );
        let exact = t * t * t / 3.0;
        assert!((ledger.dissipated - exact - h3 / 6.0).abs() < 1e-14, "{ledger:?}");
        assert_eq!(ledger.components[0].supplied, ledger.supplied);
        // Stored energy: the component reports t, so it rose from 0 to 1.
        assert_eq!((ledger.stored_start, ledger.stored), (0.0, 1.0));
        // supplied − dissipated − Δstored = 2 − (1/3 + Σh³/6) − 1, over 2.
        let want = (2.0 - exact - h3 / 6.0 - 1.0) / 2.0;
        assert!((ledger.closure_error() - want).abs() < 1e-14);
    }

    /// Closure relative to the largest term; an empty ledger closes (the
    /// scale guard keeps 0/0 out).
    #[test]
    fn closure_error_is_relative() {
        let l = Ledger {
            supplied: 10.0,
            dissipated: 6.0,
            stored_start: 1.0,
            stored: 4.0,
            components: Vec::new(),
        };
        assert!((l.closure_error() - 0.1).abs() < 1e-15);
        assert_eq!(Ledger::default().closure_error(), 0.0);
    }
}
