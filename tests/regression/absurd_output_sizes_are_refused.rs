//! Guards the size checks of `rcfsim run` on the command line: `--step`
//! and `--stop` that make more than 10⁹ steps (`TSTOP / min(TSTEP, TMAX)`),
//! a subnormal `--step`, a `--stop` before TSTART are bad input (exit 2) at
//! the `.tran` line, naming the count; results of more than 10⁸ values are
//! announced by a warning naming the rows and the columns before the run.
//! Before, `--stop 1e308` ran silently for ever, `--step 1e-320` failed
//! with exit 1 and no location, and the size of the results was not said.

use rcfsim::run::output_size_warning;
use std::path::Path;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_rcfsim");

const RC: &str = "An RC\nV1 a 0 1\nR1 a b 1k\nC1 b 0 1u\n.tran 1m 10m 2m\n.end\n";

fn run(dir: &Path, deck: &str, args: &[&str]) -> Output {
    let path = dir.join("deck.cir");
    std::fs::write(&path, deck).unwrap();
    let out = dir.join("out.csv");
    let mut a = vec!["run", path.to_str().unwrap(), "-o", out.to_str().unwrap()];
    a.extend_from_slice(args);
    let o = Command::new(BIN).args(&a).output().unwrap();
    if o.status.code() != Some(0) {
        assert!(!out.exists(), "{args:?}: a failed run left {}", out.display());
    }
    o
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn command_line_overrides_beyond_the_step_limit_are_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let deck = dir.path().join("deck.cir");
    let at_line = format!("error: {}:5:", deck.display());
    for (args, fragment) in [
        (["--stop", "1e308"], "1e9 steps"),
        (["--step", "1e-15"], "1.000e13 steps"),
        (["--step", "1e-320"], "subnormal"),
        (["--stop", "1.5m"], "TSTART = 0.002 is not before TSTOP = 0.0015"),
    ] {
        let o = run(dir.path(), RC, &args);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.starts_with(&at_line), "{args:?}: {e}");
        assert!(e.contains(fragment), "{args:?}: {e}");
        assert!(e.contains("(after the command-line overrides)"), "{args:?}: {e}");
    }
    // Within the limit the overrides run.
    let o = run(dir.path(), RC, &["--step", "1u", "--stop", "20m"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn large_results_are_announced_with_their_rows_and_columns() {
    let w = output_size_warning(1e-3, 0.0, 10.0, 200_001).unwrap();
    assert!(w.contains("10001 rows × 200001 columns = 2.000e9 values"), "{w}");
    assert!(output_size_warning(1e-3, 0.0, 10.0, 5).is_none());
    // 10⁶ + 1 rows of 101 columns: the warning comes before the run, which
    // then fails at t = 0 (an overflowing difference), so the test is quick.
    let dir = tempfile::tempdir().unwrap();
    let mut deck =
        String::from("Wide\nV1 a 0 1e308\nV2 b 0 -1e308\nR1 a 0 1k\nR2 b 0 1k\n.tran 1u 1\n.print tran v(a,b)");
    for _ in 0..99 {
        deck.push_str(" v(a)");
    }
    deck.push_str("\n.end\n");
    let o = run(dir.path(), &deck, &[]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(
        e.contains("warning: ") && e.contains("1000001 rows × 101 columns = 1.010e8 values"),
        "{e}"
    );
    // --quiet silences the warning, not the error.
    let o = run(dir.path(), &deck, &["--quiet"]);
    assert_eq!(stderr(&o).lines().next().map(|l| l.starts_with("error: ")), Some(true));
}
