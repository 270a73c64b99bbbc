//! `-p NAME=VALUE` and `--tmax` (issue 12, item 1): an override replaces a
//! top-level `.param`'s value (an expression is allowed, and the parameters
//! that depend on it follow); an unknown name is bad input with a
//! did-you-mean; a parameter defined twice in a deck is an error naming both
//! lines (tests/malformed/param_defined_twice.cir); `--tmax` bounds the
//! internal step and leaves the output grid alone.

use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_rcfsim");

/// An RC charge whose time constant is a parameter, stopped at half the
/// supply: t = τ·ln 2 with τ = r·c.
const RC: &str = ".param RC\n.param r=1k\n.param c=1u\n.param tau={r*c}\nV1 in 0 DC 1\nR1 in out {r}\n\
                  C1 out 0 {c}\n.ic v(out)=0\n.tran 10u 20m uic\n.stop when v(out) > 0.5\n.print tran v(out)\n.end\n";

fn run(deck: &str, args: &[&str]) -> (Output, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("deck.cir");
    std::fs::write(&path, deck).unwrap();
    let o = Command::new(BIN)
        .arg("run")
        .arg(&path)
        .args(["--format", "json", "-o", "-", "--quiet"])
        .args(args)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    (o, e)
}

fn json(o: &Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout).unwrap()
}

fn stop_time(args: &[&str]) -> f64 {
    let (o, e) = run(RC, args);
    assert_eq!(o.status.code(), Some(0), "{args:?}: {e}");
    json(&o)["meta"]["stopped"]["time"].as_f64().unwrap()
}

#[test]
fn an_override_changes_the_parameter_and_what_depends_on_it() {
    let ln2 = 2f64.ln();
    // The trapezoidal rule at h/τ ≤ 0.01 places the crossing within 1e-5.
    let close = |t: f64, tau: f64| (t - tau * ln2).abs() < 1e-5 * tau * ln2;
    let t = stop_time(&[]);
    assert!(close(t, 1e-3), "{t}");
    let t = stop_time(&["-p", "r=2k"]);
    assert!(close(t, 2e-3), "{t}");
    // An expression of other parameters, the long spelling, two overrides:
    // r = 3·2µ/1µ·1k = 6 kΩ, τ = 6 kΩ · 2 µF = 12 ms.
    let t = stop_time(&["--param", "r={3*c/1u*1k}", "-p", "c=2u"]);
    assert!(close(t, 12e-3), "{t}");
    // The same case written in the deck gives the same results, bit for bit.
    let (a, _) = run(RC, &["-p", "r=2k"]);
    let (b, _) = run(&RC.replace(".param r=1k", ".param r=2k"), &[]);
    let (a, b) = (json(&a), json(&b));
    assert_eq!(a["columns"], b["columns"]);
    assert_eq!(a["rows"].to_string(), b["rows"].to_string());
}

#[test]
fn bad_overrides_are_bad_input() {
    for (args, fragment) in [
        (
            &["-p", "rr=2"][..],
            "-p rr: the deck has no top-level .param 'rr', did you mean 'r'?",
        ),
        (&["-p", "r=1", "-p", "R=2"], "-p R: the parameter is given twice"),
        (&["-p", "r"], "expected NAME=VALUE"),
        (&["-p", "=3"], "expected a parameter name before '='"),
        (&["-p", "r=(1"], "'r=(1'"),
    ] {
        let (o, e) = run(RC, args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(fragment), "{args:?}: {e}");
        assert!(o.stdout.is_empty(), "{args:?} wrote results");
    }
}

/// `--tmax` bounds the internal step of an adaptive run (at least
/// TSTOP/TMAX steps; without it TMAX is TSTEP), the output stays on the
/// TSTEP grid.
#[test]
fn tmax_bounds_the_internal_step_not_the_output() {
    let deck = RC
        .replace(".stop when v(out) > 0.5\n", "")
        .replace(".end", ".options stepping=adaptive\n.end");
    let steps = |o: &Output| json(o)["meta"]["accepted_steps"].as_u64().unwrap();
    let rows = |o: &Output| json(o)["rows"].as_array().unwrap().len();
    let (free, e) = run(&deck, &[]);
    assert_eq!(free.status.code(), Some(0), "{e}");
    let (bound, e) = run(&deck, &["--tmax", "1u"]);
    assert_eq!(bound.status.code(), Some(0), "{e}");
    assert!(
        steps(&bound) >= 20_000,
        "{} steps under --tmax 1u over 20 ms",
        steps(&bound)
    );
    assert!(steps(&free) < steps(&bound) / 4, "{} steps without", steps(&free));
    assert_eq!(rows(&free), 2001);
    assert_eq!(rows(&bound), 2001);
}

/// A `.param` inside a `.subckt` is local to each instance and sees the
/// instance's parameters: a divider R1 = 1k, R2 = k·1k from 3 V gives
/// 3·k/(1 + k) (it was dropped before).
#[test]
fn a_subcircuit_param_is_local_to_each_instance() {
    let deck = "local\n.subckt div a b params: k=2\n.param r2={k*1k}\nR1 a m 1k\nR2 m b {r2}\n.ends\n\
                V1 in 0 DC 3\nX1 in 0 div\nX2 in 0 div k=3\n.op\n.print tran v(x1.m) v(x2.m)\n.end\n";
    let (o, e) = run(deck, &[]);
    assert_eq!(o.status.code(), Some(0), "{e}");
    let row = &json(&o)["rows"][0];
    for (k, col) in [(2.0, 1), (3.0, 2)] {
        let v = row[col].as_f64().unwrap();
        // The divider through the ideal source, to the solver's gmin (1e-12 S).
        assert!((v - 3.0 * k / (1.0 + k)).abs() < 1e-8, "k = {k}: {v}");
    }
}
