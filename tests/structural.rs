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

/// Two nodes joined to the rest only by a capacitor: no DC path, so no
/// operating point (the error names the island and the capacitor); under
/// UIC no operating point is solved and the circuit may run.
#[test]
fn an_island_behind_a_capacitor_has_no_dc_path() {
    let mk = || {
        let mut c = Circuit::new();
        c.add(v("V1"), &["a", "0"]).unwrap();
        c.add(Resistor::new("R1", 1.0).unwrap(), &["a", "0"]).unwrap();
        c.add(Capacitor::new("C1", 1e-6, None).unwrap(), &["a", "m"]).unwrap();
        c.add(Resistor::new("R2", 1e3).unwrap(), &["m", "x"]).unwrap();
        c
    };
    let e = mk().check(CheckOptions::default()).unwrap_err().to_string();
    assert!(
        e.contains("no DC path to the reference node 0 from 'm' and 'x': only through the capacitive branches of 'C1'"),
        "{e}"
    );
    assert!(mk().check(CheckOptions { uic: true }).is_ok());
    // A resistor to the reference gives the island its DC path.
    let mut c = mk();
    c.add(Resistor::new("R3", 1e6).unwrap(), &["x", "0"]).unwrap();
    assert!(c.check(CheckOptions::default()).is_ok());
}

/// A shaft with only an inertia on it has no DC speed; a machine's viscous
/// friction (`b > 0`) holds it, as its topology declares.
#[test]
fn a_free_shaft_needs_friction_for_an_operating_point() {
    let deck = |b: &str| {
        format!("shaft\nV1 a 0 12\nAm1 a 0 shaft dc_machine r=1 l=1m k=0.1 j=1e-3 b={b}\n.tran 1m 10m\n.end\n")
    };
    let dir = tempfile::tempdir().unwrap();
    let check = |text: String| {
        let p = dir.path().join("shaft.cir");
        std::fs::write(&p, text).unwrap();
        std::process::Command::new(env!("CARGO_BIN_EXE_rcfsim"))
            .arg("check")
            .arg(&p)
            .output()
            .unwrap()
    };
    let o = check(deck("0"));
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("shaft.cir:3:") && e.contains("from 'shaft'") && e.contains("of 'Am1'"),
        "{e}"
    );
    let o = check(deck("1e-5"));
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
}
