//! Guards the Newton rule of the no-progress stop (formulation.md §7):
//! runs whose Newton iteration fails at every step, the step regrowing
//! between the failures, end with exit 1 naming the time and the unknown,
//! and write no result. Before, the chattering rule (consecutive cut steps)
//! was reset by each uncut regrowing step, and both decks crawled on for
//! ever (rcfsim-fuzz, docs/fuzzing.md classes B and E).
//!
//! The reference is ngspice, which gives up on the bridge too ("Timestep
//! too small; time = 7.24938e-05"): rcfsim must stop in the same place, to
//! within the 25 µs of one nominal step, not finish with a made-up answer.

use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_rcfsim");

fn run(deck: &str) -> (Option<i32>, String, bool) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.csv");
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/regression/decks")
        .join(deck);
    let o = Command::new(BIN)
        .arg("run")
        .arg(&path)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        out.exists(),
    )
}

/// The time of "no progress at t = T s".
fn time(e: &str) -> f64 {
    let rest = e.split("no progress at t = ").nth(1).unwrap_or_else(|| panic!("{e}"));
    rest.split(" s").next().unwrap().parse().unwrap()
}

#[test]
fn a_bridge_into_a_huge_capacitor_stops_where_ngspice_does() {
    let (code, e, written) = run("diode_bridge_huge_filter_capacitor.cir");
    assert_eq!(code, Some(1), "{e}");
    assert!(!written, "a failed run left a result");
    assert!(e.contains("Newton failures (worst at 'd"), "{e}");
    let t = time(&e);
    assert!(
        (t - 7.24938e-5).abs() < 25.4e-6,
        "stopped at {t:e} s, ngspice at 7.24938e-5 s"
    );
}

#[test]
fn an_island_behind_a_capacitor_under_uic_stops_naming_it() {
    let (code, e, written) = run("floating_island_behind_capacitor_uic.cir");
    assert_eq!(code, Some(1), "{e}");
    assert!(!written, "a failed run left a result");
    assert!(
        e.contains("worst at node 'neg'") || e.contains("worst at node 'x'"),
        "{e}"
    );
    // Before TSTOP = 60 ms: the run stopped, it did not finish.
    assert!(time(&e) < 60e-3, "{e}");
}
