//! Guards the consistent start of a UIC transient: the states start where
//! the user put them, and the unknowns that follow from them (a node
//! voltage only a capacitor's `ic=` defines, the voltage an inductor's
//! initial current drives through a resistor) must show at t = 0 too — in
//! the first output row and in the energy ledger's starting point — not the
//! zeros Newton starts from.
//!
//! Circuit: C = 1 µF with ic = 5 V parallel to R1 = 1 kΩ (node a), and
//! L = 1 mH with ic = 2 A parallel to R2 = 10 Ω (node b). At t = 0⁺:
//! v(a) = 5 V, v(b) = −R2·i_L = −20 V (the inductor's current, positive
//! from b through L to 0, returns through R2), stored energy
//! ½·C·5² + ½·L·2² = 12.5 µJ + 2 mJ. The start is one backward-Euler step
//! of 1e-9 of the step, so the values hold to ~1e-9 relative (bound 1e-8).

use rcfsim::core::prelude::*;
use rcfsim::lib::electrical::basic::{Capacitor, Inductor, Resistor};
use rcfsim::ColumnByName;

#[test]
fn a_uic_start_shows_the_initial_conditions_at_t0() {
    let mut c = Circuit::new();
    c.add(Capacitor::new("C1", 1e-6, Some(5.0)).unwrap(), &["a", "0"])
        .unwrap();
    c.add(Resistor::new("R1", 1e3).unwrap(), &["a", "0"]).unwrap();
    c.add(Inductor::new("L1", 1e-3, Some(2.0)).unwrap(), &["b", "0"])
        .unwrap();
    c.add(Resistor::new("R2", 10.0).unwrap(), &["b", "0"]).unwrap();
    let opts = Options {
        energy: true,
        ..Options::default()
    };
    let mut sim = c.build(opts).unwrap();
    let cols = vec![
        sim.column("v(a)").unwrap(),
        sim.column("v(b)").unwrap(),
        sim.column("i(L1)").unwrap(),
    ];
    let mut s = MemorySink::default();
    sim.tran(&TranSpec::fixed(1e-6, 1e-4).uic(), &cols, &mut s).unwrap();
    let first = |n: &str| s.column(n).unwrap()[0];
    let close = |got: f64, want: f64, what: &str| {
        assert!(
            (got - want).abs() <= 1e-8 * want.abs(),
            "{what} at t = 0: {got}, expected {want}"
        );
    };
    close(first("v(a)"), 5.0, "v(a)");
    close(first("v(b)"), -20.0, "v(b)");
    close(first("i(L1)"), 2.0, "i(L1)");
    close(
        sim.ledger().stored_start,
        0.5 * 1e-6 * 25.0 + 0.5 * 1e-3 * 4.0,
        "stored energy",
    );
    // And the run itself still follows the exact decay of the RC.
    let (t, va) = (&s.time, s.column("v(a)").unwrap());
    let k = t.len() - 1;
    let exact = 5.0 * (-t[k] / 1e-3).exp();
    assert!(
        (va[k] - exact).abs() < 1e-3 * exact,
        "v(a) at {}: {} vs {exact}",
        t[k],
        va[k]
    );
}
