//! `.meas tran` (issue 12, item 3): every kind on waveforms with closed
//! forms, printed as `NAME = VALUE` and carried by the JSON meta. The
//! measures read the output rows (as ngspice's do), linearly interpolated
//! between them; each tolerance below is that interpolation's error, or the
//! trapezoidal rule's over the rows, at the deck's 10 µs grid.

use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_rcfsim");

/// An RC charge (τ = 1 ms, from 0 towards 1 V) and a 50 Hz sine of
/// amplitude 1, with one measure of each kind.
const DECK: &str = "measured\n.param tau=1m\nV1 in 0 DC 1\nR1 in out 1k\nC1 out 0 1u\n.ic v(out)=0\n\
V2 s 0 SIN(0 1 50)\nR2 s 0 1k\n.tran 10u 40m uic\n.print tran v(out)\n\
.meas tran thalf WHEN v(out)=0.5\n\
.meas tran v_at FIND v(out) AT=1m\n\
.meas tran s_when FIND v(s) WHEN v(out)=0.5\n\
.meas tran smax MAX v(s)\n.meas tran smin MIN v(s)\n.meas tran spp PP v(s)\n\
.meas tran srms RMS v(s) FROM=0 TO=20m\n\
.meas tran sint INTEG v(s) FROM=0 TO=10m\n\
.meas tran savg AVG v(s) FROM=5m TO=15m\n\
.meas tran fall2 WHEN v(s)=0 FALL=2\n\
.meas tran last WHEN v(s)=0.5 RISE=LAST\n\
.meas tran period TRIG v(s) VAL=0.5 RISE=1 TARG v(s) VAL=0.5 RISE=2\n\
.meas tran ratio PARAM='thalf/tau'\n\
.meas tran never WHEN v(out)=2\n.end\n";

fn run(deck: &str, args: &[&str]) -> Output {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("deck.cir");
    std::fs::write(&path, deck).unwrap();
    Command::new(BIN).arg("run").arg(&path).args(args).output().unwrap()
}

fn measures() -> serde_json::Value {
    let o = run(DECK, &["--format", "json", "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    j["meta"].clone()
}

#[test]
fn every_kind_against_its_closed_form() {
    use std::f64::consts::{PI, SQRT_2};
    let meta = measures();
    let m = &meta["measures"];
    let get = |n: &str| m[n].as_f64().unwrap_or_else(|| panic!("{n}: {m}"));
    let close = |n: &str, exact: f64, rel: f64| {
        let v = get(n);
        assert!(
            (v - exact).abs() <= rel * exact.abs().max(1e-300),
            "{n} = {v}, expected {exact} (rel {rel})"
        );
    };
    let (tau, w) = (1e-3, 2.0 * PI * 50.0);
    // 1 − e^(−t/τ) = 0.5: the rows' linear interpolation (h²/8·v''/v' ≈ 1e-8 s)
    // and the trapezoidal rule's own error (≈ (h/τ)²/12) are below 5e-5.
    close("thalf", tau * 2f64.ln(), 5e-5);
    close("v_at", 1.0 - (-1.0f64).exp(), 1e-5);
    close("s_when", (w * tau * 2f64.ln()).sin(), 1e-4);
    // The sine's extremes at 5 ms and 15 ms are rows.
    close("smax", 1.0, 1e-12);
    close("smin", -1.0, 1e-12);
    close("spp", 2.0, 1e-12);
    // RMS over a period 1/√2, integral over a half period 2/ω, both by
    // the trapezoidal rule over the rows: relative error (ωh)²/12 ≈ 8e-7.
    close("srms", 1.0 / SQRT_2, 1e-5);
    close("sint", 2.0 / w, 1e-5);
    // Mean over 5..15 ms, a half period centred on the zero at 10 ms: 0.
    assert!(get("savg").abs() < 1e-6, "{}", get("savg"));
    // Falling through 0 at 10 ms and 30 ms: the second.
    close("fall2", 30e-3, 1e-9);
    // Rising through 0.5 at asin(0.5)/ω + k·20 ms: the last one is in the
    // second period.
    close("last", 20e-3 + (0.5f64).asin() / w, 1e-6);
    close("period", 20e-3, 1e-9);
    assert_eq!(get("ratio"), get("thalf") / tau);
    // A measure that cannot be taken is null, with its reason.
    assert!(m["never"].is_null());
    assert!(
        meta["measure_errors"]["never"]
            .as_str()
            .unwrap()
            .contains("never crossed"),
        "{meta}"
    );
}

#[test]
fn measures_are_printed_where_the_results_are_not() {
    // Results on standard output: the measures on standard error.
    let o = run(DECK, &[]);
    let (out, err) = (String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(out.starts_with("time,v(out)\n") && !out.contains("thalf"), "{out}");
    assert!(err.starts_with("thalf = 6.93") && err.contains("\nperiod = 2"), "{err}");
    assert!(
        err.contains("never = failed: signal never crossed 2e0 as asked"),
        "{err}"
    );
    // Results in a file: the measures on standard output, one a line.
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("o.csv");
    let o = run(DECK, &["-o", csv.to_str().unwrap()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(out.lines().count(), 14, "{out}");
    assert!(out.lines().next().unwrap().starts_with("thalf = 6.93"), "{out}");
    // The hidden columns of the measures are not in the results.
    assert!(std::fs::read_to_string(&csv).unwrap().starts_with("time,v(out)\n"));
    // --quiet: nothing.
    let o = run(DECK, &["-o", csv.to_str().unwrap(), "--quiet"]);
    assert!(o.stdout.is_empty() && o.stderr.is_empty());
}

/// With `.stop`, the measures see the rows up to the stop.
#[test]
fn measures_end_where_the_run_stops() {
    let deck = DECK.replace(".end", ".stop when v(out) > 0.5\n.end");
    let o = run(&deck, &["--format", "json", "--quiet"]);
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let stop = j["meta"]["stopped"]["time"].as_f64().unwrap();
    let smax = j["meta"]["measures"]["smax"].as_f64().unwrap();
    // The sine up to the stop (≈0.69 ms) peaks at its end.
    assert!(
        (smax - (2.0 * std::f64::consts::PI * 50.0 * stop).sin()).abs() < 1e-9,
        "{smax} at {stop}"
    );
}

/// Expressions of items (issue 12, item 3: "expressions see every
/// `.print`-able name"), in braces, quotes or ngspice's `par('…')`, with
/// the deck's parameters; each against a closed form or the same measure
/// of a plain item.
#[test]
fn expressions_of_items() {
    let deck = DECK.replace(
        ".end\n",
        ".param k2=3\n\
.meas tran e_r INTEG {v(in,out)^2/1k}\n\
.meas tran e_p INTEG r1.p\n\
.meas tran e_q INTEG 'r1.i * v(in, out)'\n\
.meas tran p_max MAX par('v(s)*v(s)/1k')\n\
.meas tran t_eq WHEN {v(out) - 0.5*v(in)}=0\n\
.meas tran s3 FIND {k2*v(s)} WHEN {v(out)}=0.5\n\
.meas tran root MIN {sqrt(v(s))}\n.end\n",
    );
    let o = run(&deck, &["--format", "json", "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let m = &j["meta"]["measures"];
    let get = |n: &str| m[n].as_f64().unwrap_or_else(|| panic!("{n}: {m}"));
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    // The resistor's heat while C = 1 µF charges to 1 V: C·V²/2 (the
    // charge is complete after 40 τ). The trapezoidal rule over the rows
    // errs by (2h/τ)²/12 ≈ 3e-5, the solver's own trapezoidal steps alike.
    assert!(rel(get("e_r"), 0.5e-6) < 1e-4, "{}", get("e_r"));
    // The same heat as the resistor's power quantity and as i·v: rounding.
    assert!(rel(get("e_p"), get("e_r")) < 1e-9, "{} {}", get("e_p"), get("e_r"));
    assert!(rel(get("e_q"), get("e_r")) < 1e-9, "{} {}", get("e_q"), get("e_r"));
    // The sine's peak is a row: (1 V)²/1 kΩ.
    assert!(rel(get("p_max"), 1e-3) < 1e-12, "{}", get("p_max"));
    // v(out) − v(in)/2 crosses 0 where v(out) crosses 0.5; FIND of 3·v(s).
    assert!(rel(get("t_eq"), get("thalf")) < 1e-12);
    assert!(rel(get("s3"), 3.0 * get("s_when")) < 1e-12);
    // √v(s) once the sine turns negative, the row after 10 ms: the
    // measure fails, naming the row, and the others stand.
    assert!(m["root"].is_null(), "{m}");
    let why = j["meta"]["measure_errors"]["root"].as_str().unwrap();
    assert!(why.starts_with("at t = 0.01001") && why.contains("sqrt"), "{why}");
}
