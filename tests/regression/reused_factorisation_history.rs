//! Guards the fast path of a linear circuit at a fixed step: the
//! factorisation is reused, the linear components are not called, and the
//! storage elements' history currents come from the state store
//! (`StateStore::add_storage_rhs`, the states refreshed from the solution
//! by `StateStore::refresh_linear`). Forcing a numeric
//! refactorisation every step (`always_refactor`) loads every component
//! instead, an independent path: both must give the same waveform to
//! round-off, through breakpoints (PULSE corners cut the step and change
//! the coefficients) and with every method.

use rcfsim::core::prelude::*;
use rcfsim::lib::electrical::basic::{Capacitor, Inductor, Resistor};
use rcfsim::lib::electrical::sources::{VoltageSource, Waveform};
use rcfsim::ColumnByName;

fn circuit() -> Circuit {
    let mut c = Circuit::new();
    let w = Waveform::Pulse {
        v1: 0.0,
        v2: 1.0,
        td: 1.3e-4,
        tr: 7e-5,
        tf: 9e-5,
        pw: 3.1e-4,
        per: 1e-3,
    };
    c.add(VoltageSource::new("V1", w).unwrap(), &["in", "0"]).unwrap();
    c.add(Resistor::new("R1", 50.0).unwrap(), &["in", "a"]).unwrap();
    c.add(Inductor::new("L1", 1e-3, None).unwrap(), &["a", "b"]).unwrap();
    c.add(Capacitor::new("C1", 1e-6, None).unwrap(), &["b", "0"]).unwrap();
    for k in 0..20 {
        let (p, q) = (format!("n{k}"), format!("n{}", k + 1));
        let p = if k == 0 { "b".to_string() } else { p };
        c.add(Resistor::new(&format!("Rl{k}"), 10.0).unwrap(), &[&p, &q])
            .unwrap();
        c.add(Capacitor::new(&format!("Cl{k}"), 1e-7, None).unwrap(), &[&q, "0"])
            .unwrap();
    }
    c
}

#[test]
fn reused_factorisation_matches_refactoring_every_step() {
    for m in Method::ALL {
        let run = |refactor: bool| {
            let mut sim = circuit()
                .build(Options {
                    method: m,
                    always_refactor: refactor,
                    ..Options::default()
                })
                .unwrap();
            let cols = vec![
                sim.column("v(b)").unwrap(),
                sim.column("v(n20)").unwrap(),
                sim.column("i(l1)").unwrap(),
            ];
            let mut s = MemorySink::default();
            sim.tran(&TranSpec::fixed(1e-5, 3e-3), &cols, &mut s).unwrap();
            (s, sim.stats().factorizations)
        };
        let ((fast, f1), (slow, f2)) = (run(false), run(true));
        // Refactored only where a breakpoint changes the step or the order.
        assert!(f1 < f2 / 4, "{m}: the fast path factors rarely ({f1} vs {f2})");
        assert_eq!(fast.time, slow.time);
        let worst = fast
            .data
            .iter()
            .zip(&slow.data)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        println!("{m}: worst difference {worst:.2e}");
        // Round-off of two summation orders over ~300 steps.
        assert!(worst < 1e-12, "{m}: {worst}");
    }
}
