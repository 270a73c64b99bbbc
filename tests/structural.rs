//! Structural checks name the user's objects: floating nodes, loops of
//! ideal sources, cut-sets under UIC.

use rcfsim::core::check::CheckOptions;
use rcfsim::core::prelude::*;
use rcfsim::lib::electrical::basic::*;
use rcfsim::lib::electrical::controlled::*;
use rcfsim::lib::electrical::sources::*;

fn v(name: &str) -> VoltageSource {
    VoltageSource::dc(name, 1.0).unwrap()
}

#[test]
fn node_fed_only_by_a_current_source_is_floating() {
    let mut c = Circuit::new();
    c.add(CurrentSource::dc("I1", 1e-3).unwrap(), &["0", "a"]).unwrap();
    c.add(Capacitor::new("C1", 1e-6, None).unwrap(), &["a", "b"]).unwrap();
    c.add(CurrentSource::dc("I2", 1e-3).unwrap(), &["b", "0"]).unwrap();
    let e = c.check(CheckOptions::default()).unwrap_err().to_string();
    assert!(
        e.contains("floating node 'a'") && e.contains("I1.n") && e.contains("C1.p"),
        "{e}"
    );
}

#[test]
fn sensing_inputs_do_not_connect() {
    let mut c = Circuit::new();
    c.add(v("V1"), &["in", "0"]).unwrap();
    c.add(Vcvs::new("E1", 2.0), &["out", "0", "sense", "0"]).unwrap();
    c.add(Resistor::new("R1", 1.0).unwrap(), &["out", "0"]).unwrap();
    c.add(Resistor::new("R2", 1.0).unwrap(), &["sense", "x"]).unwrap();
    let e = c.check(CheckOptions::default()).unwrap_err().to_string();
    assert!(e.contains("floating node 'sense'"), "{e}");
}

#[test]
fn loop_of_voltage_sources_is_named() {
    let mut c = Circuit::new();
    c.add(v("V1"), &["a", "0"]).unwrap();
    c.add(v("V2"), &["a", "0"]).unwrap();
    let e = c.check(CheckOptions::default()).unwrap_err().to_string();
    assert!(e.contains("'V2' closes a loop of ideal across sources"), "{e}");
}

#[test]
fn inductor_across_a_voltage_source_needs_uic() {
    let mk = || {
        let mut c = Circuit::new();
        c.add(v("V1"), &["a", "0"]).unwrap();
        c.add(Inductor::new("L1", 1e-3, None).unwrap(), &["a", "0"]).unwrap();
        c
    };
    let e = mk().check(CheckOptions::default()).unwrap_err().to_string();
    assert!(e.contains("'L1' closes a loop") && e.contains("inductors"), "{e}");
    assert!(mk().check(CheckOptions { uic: true }).is_ok());
}

#[test]
fn inductor_current_source_cut_set_under_uic() {
    let mk = || {
        let mut c = Circuit::new();
        c.add(CurrentSource::dc("I1", 1.0).unwrap(), &["0", "a"]).unwrap();
        c.add(Inductor::new("L1", 1e-3, Some(0.0)).unwrap(), &["a", "0"])
            .unwrap();
        c
    };
    assert!(mk().check(CheckOptions::default()).is_ok());
    let e = mk().check(CheckOptions { uic: true }).unwrap_err().to_string();
    assert!(
        e.contains("node 'a' is cut off") && e.contains("I1") && e.contains("L1"),
        "{e}"
    );
}

#[test]
fn a_good_circuit_passes() {
    let mut c = Circuit::new();
    c.add(v("V1"), &["in", "0"]).unwrap();
    c.add(Resistor::new("R1", 1.0).unwrap(), &["in", "out"]).unwrap();
    c.add(Capacitor::new("C1", 1e-6, None).unwrap(), &["out", "0"]).unwrap();
    c.add(Inductor::new("L1", 1e-3, None).unwrap(), &["out", "x"]).unwrap();
    c.add(Resistor::new("R2", 1.0).unwrap(), &["x", "0"]).unwrap();
    assert!(c.check(CheckOptions::default()).is_ok());
}
