//! The energy reports of the components close the whole-circuit balance:
//! ∫ supplied power = ∫ dissipated power + Δ stored energy.

use rcfsim::core::prelude::*;
use rcfsim::lib::electrical::basic::*;
use rcfsim::lib::electrical::sources::*;
use rcfsim::lib::electrical::switches::TimeSwitch;
use rcfsim::ColumnByName;

/// A damped RLC driven by a pulse, with a switch that opens mid-run: every
/// kind of report (source, resistor, capacitor, inductor, switch) takes
/// part. The ledger integrates power by the trapezoidal rule over the steps,
/// the same rule as the circuit's own integration, so the balance closes to
/// round-off plus the O(h²) difference between the power samples and the
/// integrated states: 1e-6 relative at 2,000 steps per time constant.
#[test]
fn rlc_with_switch_closes_its_energy_balance() {
    let mut c = Circuit::new();
    let w = Waveform::Pulse {
        v1: 0.0,
        v2: 5.0,
        td: 1e-5,
        tr: 1e-6,
        tf: 1e-6,
        pw: 2e-4,
        per: 1.0,
    };
    c.add(VoltageSource::new("V1", w).unwrap(), &["in", "0"]).unwrap();
    c.add(Resistor::new("R1", 10.0).unwrap(), &["in", "a"]).unwrap();
    c.add(Inductor::new("L1", 1e-3, None).unwrap(), &["a", "b"]).unwrap();
    c.add(Capacitor::new("C1", 1e-6, None).unwrap(), &["b", "0"]).unwrap();
    c.add(Resistor::new("R2", 100.0).unwrap(), &["b", "s"]).unwrap();
    c.add(
        TimeSwitch::new("S1", 1.0, 1e6, None, Some(1.5e-4)).unwrap(),
        &["s", "0"],
    )
    .unwrap();
    let mut sim = c
        .build(Options {
            energy: true,
            ..Options::default()
        })
        .unwrap();
    let cols = vec![sim.column("v(b)").unwrap()];
    sim.tran(&TranSpec::fixed(1e-8, 4e-4), &cols, &mut NullSink).unwrap();
    let l = sim.ledger().clone();
    println!("{l:?}, closure {:e}", l.closure_error());
    assert!(l.supplied > 1e-5, "the source must have delivered energy: {l:?}");
    assert!(l.dissipated > 0.0 && l.stored > 0.0);
    assert!(l.closure_error().abs() < 1e-6, "closure {}", l.closure_error());
}

/// A DC motor fed through a source resistance drives an inertia and a
/// damper: the electrical, magnetic, kinetic and dissipated energies close
/// the balance to 1e-6 (the ledger's trapezoidal sums against the
/// trapezoidal integration of the states).
#[test]
fn dc_motor_drive_closes_its_energy_balance() {
    use rcfsim::lib::machines::DcMachine;
    use rcfsim::lib::rotational::{Damper, Inertia};
    let mut c = Circuit::new();
    c.add(VoltageSource::dc("V1", 24.0).unwrap(), &["bat", "0"]).unwrap();
    c.add(Resistor::new("Rs", 0.2).unwrap(), &["bat", "a"]).unwrap();
    c.add(
        DcMachine::new("M1", 0.5, 2e-3, 0.12, 2e-4, 1e-5).unwrap(),
        &["a", "0", "shaft"],
    )
    .unwrap();
    c.add(Inertia::new("Jl", 1e-3, None).unwrap(), &["shaft"]).unwrap();
    c.add(Damper::new("Dl", 5e-4).unwrap(), &["shaft", "0"]).unwrap();
    let mut sim = c
        .build(Options {
            energy: true,
            ..Options::default()
        })
        .unwrap();
    let cols = vec![sim.column("m1.w").unwrap()];
    sim.tran(&TranSpec::fixed(1e-5, 0.2).uic(), &cols, &mut NullSink)
        .unwrap();
    let l = sim.ledger().clone();
    println!("{l:?}, closure {:e}", l.closure_error());
    assert!(l.supplied > 1.0 && l.stored > 0.1, "{l:?}");
    assert!(l.closure_error().abs() < 1e-6, "closure {}", l.closure_error());
}
