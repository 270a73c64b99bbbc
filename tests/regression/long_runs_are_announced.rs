//! Guards the step estimate of `rcfsim run` and `check` (`run::step_count`):
//! the steps are TSTOP over the smaller of TSTEP and TMAX plus one for each
//! breakpoint of the busiest component, so a PULSE much faster than TSTEP
//! counts. Beyond 10⁹ steps the deck is bad input at its `.tran` line,
//! naming the source; beyond 10⁷ a warning gives the count before the run.
//! Found by rcfsim-fuzz (docs/fuzzing.md, classes C and D): a 10 µs PWM
//! under `.tran 1 10000` was 4·10⁹ steps of silence, `.tran 1u 1m 0 1p`
//! 10⁹ steps (hours) without a word.

use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_rcfsim");

fn check(deck: &str) -> (Output, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("deck.cir");
    std::fs::write(&path, deck).unwrap();
    let o = Command::new(BIN).arg("check").arg(&path).output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    (o, e)
}

/// A PULSE of period `per` with rise and fall of 1 ns has four breakpoints a
/// period (delay + 0, + TR, + TR + PW, + TR + PW + TF): over TSTOP that is
/// 4·TSTOP/per, which the estimate must reproduce to the walk's resolution
/// (it extrapolates the first 10,000 exactly, so to one period in 2,500).
fn pwm(per: &str, tran: &str) -> String {
    format!("A PWM\nV1 a 0 PULSE(0 1 0 1n 1n 5u {per})\nR1 a 0 1k\n.tran {tran}\n.end\n")
}

#[test]
fn breakpoints_beyond_the_step_limit_are_bad_input_naming_the_source() {
    let (o, e) = check(&pwm("10u", "1 10000"));
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("deck.cir:4:1:"), "not at the .tran line: {e}");
    // 4 × 10⁴ s / 10⁻⁵ s = 4·10⁹.
    assert!(e.contains("'V1' has about 4.000e9 breakpoints"), "{e}");
    assert!(e.contains("at most 1e9 steps"), "{e}");
}

#[test]
fn ten_million_steps_or_more_are_announced() {
    // Breakpoints: 4 × 30 s / 10 µs = 1.2·10⁷ (TSTOP / TSTEP is only 3,000).
    let (o, e) = check(&pwm("10u", "10m 30"));
    assert_eq!(o.status.code(), Some(0), "{e}");
    assert!(e.contains("'V1' has about 1.200e7 breakpoints"), "{e}");
    assert!(e.contains("1.200e7 in all: a long run"), "{e}");
    // TMAX: 10⁻³ / 10⁻¹² = 10⁹ steps, at the limit: runs, but not silently.
    let (o, e) = check("R\nV1 a 0 DC 1\nR1 a 0 1k\n.tran 1u 1m 0 1p\n.end\n");
    assert_eq!(o.status.code(), Some(0), "{e}");
    assert!(
        e.contains("TSTOP / TMAX = 1e-3 / 1e-12 = 1.000e9 steps: a long run"),
        "{e}"
    );
}

#[test]
fn ordinary_runs_say_nothing() {
    // 4 × 10 s / 10 µs = 4·10⁶ breakpoints: below the announcement.
    let (o, e) = check(&pwm("10u", "10m 10"));
    assert_eq!(o.status.code(), Some(0), "{e}");
    assert!(!e.contains("warning"), "{e}");
}
