//! Guards a UIC start of a slew-rate limiter whose input starts far from
//! its output: `dy/dt = clamp((u − y)/td, falling, rising)` is on its
//! rising limit from t = 0, so the output ramps, `y = rising·t`. It used to
//! start in the tracking region (the discrete state was not settled on the
//! consistent start) and jump most of the way to `u` in the first step,
//! which started the dynamic bus's engine at 72 000 rad/s² instead of its
//! 40 rad/s² ramp.
//!
//! u = 10 (constant), y starts at 0, rising 2/s, td = 1 ms: y(t) = 2·t
//! until 2·t = 10 − 2·td. Every method; step 1 ms. Bound 1e-6: the ramp is
//! exact for every method (the rate is constant on the limit); the UIC
//! start's 1e-9 backward-Euler step leaves ~1e-6 at most.

use rcfsim::core::prelude::*;
use rcfsim::lib::signals::{Constant, RateLimiter};
use rcfsim::ColumnByName;

#[test]
fn a_rate_limiter_starts_on_its_limit_under_uic() {
    for m in Method::ALL {
        let mut c = Circuit::new();
        c.add(Constant::new("U", 10.0).unwrap(), &["u"]).unwrap();
        c.add(RateLimiter::new("L1", 2.0, -2.0, 1e-3).unwrap(), &["u", "y"])
            .unwrap();
        let mut sim = c
            .build(Options {
                method: m,
                ..Options::default()
            })
            .unwrap();
        let cols = vec![sim.column("v(y)").unwrap()];
        let mut s = MemorySink::default();
        sim.tran(&TranSpec::fixed(1e-3, 2.0).uic(), &cols, &mut s).unwrap();
        let y = s.column("v(y)").unwrap();
        let worst = s
            .time
            .iter()
            .zip(&y)
            .map(|(&t, v)| (v - 2.0 * t).abs())
            .fold(0.0, f64::max);
        println!("{m}: worst {worst:.2e}");
        assert!(worst < 1e-6, "{m}: y departs from the ramp 2·t by {worst}");
    }
}
