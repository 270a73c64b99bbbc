//! `.stop when` (issue 12, item 4): a transient ends at the located instant
//! a condition first holds, exit 0, with its last row there and the reason
//! in the meta. Each stop time is checked against its closed form.

use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_rcfsim");

struct Run {
    code: Option<i32>,
    stderr: String,
    rows: Vec<Vec<f64>>,
    meta: serde_json::Value,
}

/// Runs `deck` (CSV and JSON) with `args`.
fn run(deck: &str, args: &[&str]) -> Run {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("deck.cir");
    std::fs::write(&path, deck).unwrap();
    run_path(&path, args)
}

fn run_path(path: &Path, args: &[&str]) -> Run {
    let dir = tempfile::tempdir().unwrap();
    let (csv, json) = (dir.path().join("out.csv"), dir.path().join("out.json"));
    let o = Command::new(BIN)
        .arg("run")
        .arg(path)
        .arg("-o")
        .arg(&csv)
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    let rows = std::fs::read_to_string(&csv)
        .map(|t| {
            t.lines()
                .skip(1)
                .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
                .collect()
        })
        .unwrap_or_default();
    let oj = Command::new(BIN)
        .arg("run")
        .arg(path)
        .args(["--format", "json", "--quiet", "-o"])
        .arg(&json)
        .args(args)
        .output()
        .unwrap();
    assert_eq!(oj.status.code(), o.status.code());
    let meta = std::fs::read_to_string(&json)
        .map(|t| serde_json::from_str::<serde_json::Value>(&t).unwrap()["meta"].clone())
        .unwrap_or_default();
    Run {
        code: o.status.code(),
        stderr,
        rows,
        meta,
    }
}

/// An RC charge from 0 towards 1 V, τ = RC = 1 ms, stopped at half the
/// supply: v = 1 − e^(−t/τ) = 0.5 at t = τ·ln 2.
const RC: &str = "RC charge\nV1 in 0 DC 1\nR1 in out 1k\nC1 out 0 1u\n.ic v(out)=0\n.tran 10u 5m uic\n\
                  .stop when v(out) > 0.5\n.print tran v(out)\n.end\n";

#[test]
fn an_rc_charge_stops_at_tau_ln_2() {
    let exact = 1e-3 * 2f64.ln();
    for stepping in ["fixed", "adaptive"] {
        let deck = RC.replace(".end", &format!(".options stepping={stepping}\n.end"));
        let r = run(&deck, &[]);
        assert_eq!(r.code, Some(0), "{}", r.stderr);
        let last = r.rows.last().unwrap();
        // The located instant is where the numerical solution crosses: the
        // trapezoidal rule's error at h/τ = 0.01 is about (h/τ)²/12 of the
        // value, so the instant is within 1e-5 of τ·ln 2.
        assert!(
            (last[0] - exact).abs() < 1e-5 * exact,
            "{stepping}: stopped at {}",
            last[0]
        );
        // And it ends on the crossing, to the event tolerance.
        assert!((last[1] - 0.5).abs() < 1e-6, "{stepping}: v = {}", last[1]);
        // The rows before it are on the output grid, none after.
        let before = &r.rows[r.rows.len() - 2];
        assert!(
            before[0] < last[0] && last[0] - before[0] < 10e-6,
            "{before:?} {last:?}"
        );
        assert!(r.stderr.contains("stopped at t = "), "{}", r.stderr);
        assert_eq!(r.meta["stopped"]["when"], "v(out)>0.5");
        assert_eq!(r.meta["stopped"]["time"].as_f64().unwrap(), last[0]);
    }
}

/// `=` stops at the first crossing either way: a 50 Hz sine of amplitude 1
/// rises through 0.5 first, at t = asin(0.5)/ω = 1/(12 f); `< −0.5` holds
/// first as it falls through −0.5, at t = (π + asin 0.5)/ω = 7/(12 f).
#[test]
fn an_equality_stops_at_the_first_crossing_either_way() {
    let deck = "sine\nV1 a 0 SIN(0 1 50)\nR1 a 0 1k\n.tran 20u 40m\n.stop when v(a) = 0.5\n.end\n";
    let r = run(deck, &[]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let t = r.rows.last().unwrap()[0];
    let exact = 1.0 / (12.0 * 50.0);
    assert!((t - exact).abs() < 1e-6, "{t} vs {exact}");
    let deck = deck.replace("= 0.5", "< -0.5");
    let t = run(&deck, &[]).rows.last().unwrap()[0];
    assert!((t - 7.0 / 600.0).abs() < 1e-6, "{t}");
}

/// A condition true at the start ends the run there: one row, at t = 0.
#[test]
fn a_condition_true_at_the_start_stops_at_once() {
    let r = run(&RC.replace("> 0.5", "< 0.5"), &[]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert_eq!(r.rows.len(), 1);
    assert_eq!(r.rows[0][0], 0.0);
    assert_eq!(r.meta["stopped"]["time"].as_f64(), Some(0.0));
}

/// The thesis's constant-current discharge (netlists/battery/cc_discharge_46ah.cir):
/// empty before its 10.5 V cut-off, it stops at SOC 0, at t = Q/I with Q
/// the capacity the model reports (`abat.qmax`, Ah) and I = 6 A.
#[test]
fn the_46_ah_discharge_stops_when_empty_at_q_over_i() {
    let deck = Path::new(env!("CARGO_MANIFEST_DIR")).join("netlists/battery/cc_discharge_46ah.cir");
    let r = run_path(&deck, &[]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let last = r.rows.last().unwrap();
    // Columns: time v(p) abat.soc abat.current abat.ocv abat.temperature abat.heat abat.qmax abat.v_limit.
    let (t, v, soc, q) = (last[0], last[1], last[2], last[7]);
    let exact = q * 3600.0 / 6.0;
    assert!((t - exact).abs() < 1e-6 * exact, "stopped at {t} s, Q/I = {exact} s");
    assert!(soc.abs() < 1e-6 && v > 10.5, "soc {soc}, v {v}");
    assert_eq!(r.meta["stopped"]["when"], "abat.soc<0");
}
