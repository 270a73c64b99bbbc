//! Guards the ringing watch (`sim/ringing.rs`, formulation.md §7): a mode
//! far faster than the step rings under the trapezoidal rule at a fixed
//! step, and the run says so once, naming the component and its state,
//! while the L-stable methods and the damping option give the solution.
//! Before, both cases ran to exit 0 without a word (issue 11, item 8).

use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_rcfsim");

/// Runs `deck` with `args`; standard error and the CSV rows.
fn run(deck: &str, args: &[&str]) -> (String, Vec<Vec<f64>>) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("deck.cir");
    let out = dir.path().join("out.csv");
    std::fs::write(&path, deck).unwrap();
    let o = Command::new(BIN)
        .arg("run")
        .arg(&path)
        .arg("-o")
        .arg(&out)
        .args(args)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(0), "{e}");
    let text = std::fs::read_to_string(&out).unwrap();
    let rows = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (e, rows)
}

/// A DC motor with τe = L/R = 1 µs, started from rest at a 1 ms step. With
/// τe ≪ h the armature is quasi-static, i = (V − kω)/R, and the shaft obeys
/// J·ω̇ = k·i − b·ω − TL: ω(t) = ω∞·(1 − e^(−t/τm)) with
/// τm = J/(k²/R + b) and ω∞ = (kV/R − TL)/(k²/R + b).
const MOTOR: &str = "DC motor, tiny inductance\nV1 a 0 DC 24\n\
Am1 a 0 shaft dc_machine r=1 l=1u k=0.1 j=1e-4 b=1e-5 ic=0 wic=0\n\
Aload shaft 0 torque_source value=0.1\n.tran 1m 100m uic\n.print tran am1.i am1.w\n.end\n";

#[test]
fn a_stiff_armature_rings_under_trap_and_is_named() {
    let (v, r, k, j, b, tl) = (24.0, 1.0, 0.1, 1e-4, 1e-5, 0.1);
    let g = k * k / r + b;
    let (tau, w_inf) = (j / g, (k * v / r - tl) / g);
    let exact_i = |t: f64| (v - k * w_inf * (1.0 - (-t / tau).exp())) / r;
    let (e, rows) = run(MOTOR, &[]);
    assert_eq!(e.matches("trapezoidal ringing").count(), 1, "{e}");
    assert!(
        e.contains("the value of state 'armature flux' of component 'Am1' alternates at every step"),
        "{e}"
    );
    // The trapezoidal current is off by more than 10 % somewhere after the
    // start (it zig-zags around the solution) ...
    let worst = rows
        .iter()
        .filter(|row| row[0] > 5e-3)
        .map(|row| (row[1] - exact_i(row[0])).abs() / exact_i(row[0]))
        .fold(0.0, f64::max);
    assert!(worst > 0.1, "trap's worst relative current error {worst}");
    // ... while Gear-2 follows it, to the step's O((h/τm)²) = 1 % (and says
    // nothing).
    let (e, rows) = run(MOTOR, &["--method", "gear2"]);
    assert!(!e.contains("ringing"), "{e}");
    for row in rows.iter().filter(|row| row[0] > 5e-3) {
        let exact = exact_i(row[0]);
        assert!(
            (row[1] - exact).abs() < 0.02 * exact + 1e-3,
            "gear2 at {}: {} vs {exact}",
            row[0],
            row[1]
        );
    }
}

/// 1 A through 10 mH interrupted by a switch of 1 GΩ at 5 ms: the current
/// falls to 10 V / (10 Ω + 1 GΩ) ≈ 1e-8 A within picoseconds, so the
/// switch node returns to v(c) = 10·1e9/(1e9 + 10) V; the trapezoidal rule
/// carries the backward-Euler step's inductor voltage on, alternating.
const SWITCH: &str = "Interrupted inductor\nV1 a 0 DC 10\nR1 a b 10\nL1 b c 10m\n\
Asw c 0 tswitch ton=0 toff=5m\n.tran 100u 10m\n.print tran v(c) i(l1)\n.end\n";

#[test]
fn an_interrupted_inductor_rings_under_trap_unless_damped() {
    let v_open = 10.0 * 1e9 / (1e9 + 10.0);
    let (e, rows) = run(SWITCH, &[]);
    assert_eq!(e.matches("trapezoidal ringing").count(), 1, "{e}");
    assert!(e.contains("the rate of state 'flux' of component 'L1'"), "{e}");
    let last = rows.last().unwrap();
    assert!(
        (last[1] - v_open).abs() > 1e3,
        "trap's switch node at the end: {}",
        last[1]
    );
    // The critical damping adjustment (two half steps of backward Euler at
    // the switching instant) leaves a residue of 4e-6 of the value.
    let deck = SWITCH.replace(".end", ".options damping=1\n.end");
    let (e, rows) = run(&deck, &[]);
    assert!(!e.contains("ringing"), "{e}");
    for row in rows.iter().filter(|row| row[0] > 5.05e-3) {
        assert!(
            (row[1] - v_open).abs() < 1e-5 * v_open,
            "damped at {}: {}",
            row[0],
            row[1]
        );
    }
}

/// The JSON meta carries the warning.
#[test]
fn the_json_meta_carries_the_warning() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("deck.cir");
    let out = dir.path().join("out.json");
    std::fs::write(&path, SWITCH).unwrap();
    let o = Command::new(BIN)
        .args([
            "run",
            path.to_str().unwrap(),
            "--format",
            "json",
            "--quiet",
            "-o",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    assert!(
        o.stderr.is_empty(),
        "--quiet printed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let w = json["meta"]["warnings"][0].as_str().unwrap();
    assert!(
        w.starts_with("trapezoidal ringing: the rate of state 'flux' of component 'L1'"),
        "{w}"
    );
}
