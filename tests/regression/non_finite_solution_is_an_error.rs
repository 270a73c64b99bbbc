//! Guards the check for a non-finite solution (a vectorised probe, then
//! the search for the first bad unknown): a capacitor driven by its own
//! voltage through a VCCS (`dv/dt = 10·v`) grows as e^{10t} and overflows
//! near t = 71 s; the run must stop with `NonFinite` naming the node and a
//! time before the end, not write infinities.

use rcfsim::core::error::SimError;
use rcfsim::core::prelude::*;
use rcfsim::lib::electrical::basic::Capacitor;
use rcfsim::lib::electrical::controlled::Vccs;
use rcfsim::ColumnByName;

#[test]
fn an_overflowing_solution_stops_the_run_with_the_node_named() {
    let mut c = Circuit::new();
    c.add(Capacitor::new("C1", 1.0, Some(1.0)).unwrap(), &["a", "0"])
        .unwrap();
    // The current 10·v(a) flows from 0 through the source into a.
    c.add(Vccs::new("G1", 10.0), &["0", "a", "a", "0"]).unwrap();
    let mut sim = c.build(Options::default()).unwrap();
    let cols = vec![sim.column("v(a)").unwrap()];
    let mut s = MemorySink::default();
    match sim.tran(&TranSpec::fixed(0.01, 200.0).uic(), &cols, &mut s) {
        Err(SimError::NonFinite { time, unknown }) => {
            assert!(time > 60.0 && time < 80.0, "overflow at {time}");
            assert!(unknown.contains('a'), "{unknown}");
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
    assert!(s.data.iter().all(|v| v.is_finite()), "no infinity was recorded");
}
