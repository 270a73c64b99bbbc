//! The command line end to end, through the built binary: the corpus of
//! malformed decks in `tests/malformed/` (its README.md describes the
//! expectation line), the `-o` guarantees on failure, and the good path
//! (`run` in CSV and JSON with overrides, `check`, `components`,
//! `--version`).

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_rcfsim");
/// Longest a single invocation may take before it counts as a hang.
const TIMEOUT: Duration = Duration::from_secs(60);

/// The workspace root: every command runs there, so that decks are named
/// by relative paths (`tests/malformed/x.cir`) in messages.
fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn corpus_dir() -> PathBuf {
    Path::new("tests").join("malformed")
}

/// What one invocation gave.
struct Run {
    /// The exit code; `None` when killed by a signal (a stack overflow
    /// aborts) or by the timeout.
    code: Option<i32>,
    stdout: String,
    stderr: String,
    timed_out: bool,
}

impl Run {
    fn describe(&self) -> String {
        format!(
            "exit {:?}{}\n--- stderr ---\n{}--- stdout (first 300 bytes) ---\n{}",
            self.code,
            if self.timed_out { " (timed out)" } else { "" },
            self.stderr,
            self.stdout.chars().take(300).collect::<String>()
        )
    }
}

/// Run the binary with `args` in the workspace root, with a timeout.
fn rcfsim(args: &[&str]) -> Run {
    let mut child = Command::new(BIN)
        .args(args)
        .current_dir(root())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start rcfsim");
    let mut out = child.stdout.take().expect("stdout");
    let mut err = child.stderr.take().expect("stderr");
    let t_out = std::thread::spawn(move || {
        let mut s = Vec::new();
        let _ = out.read_to_end(&mut s);
        s
    });
    let t_err = std::thread::spawn(move || {
        let mut s = Vec::new();
        let _ = err.read_to_end(&mut s);
        s
    });
    let start = Instant::now();
    let mut timed_out = false;
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait for rcfsim") {
            break s;
        }
        if start.elapsed() > TIMEOUT {
            timed_out = true;
            let _ = child.kill();
            break child.wait().expect("wait for rcfsim");
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    let stdout = String::from_utf8_lossy(&t_out.join().expect("stdout reader")).into_owned();
    let stderr = String::from_utf8_lossy(&t_err.join().expect("stderr reader")).into_owned();
    Run {
        code: if timed_out { None } else { status.code() },
        stdout,
        stderr,
        timed_out,
    }
}

fn panic_free(r: &Run) -> Result<(), String> {
    for bad in ["panicked", "overflowed its stack", "RUST_BACKTRACE"] {
        if r.stderr.contains(bad) {
            return Err(format!("standard error shows a panic ('{bad}')"));
        }
    }
    if r.timed_out {
        return Err(format!("no answer within {TIMEOUT:?}"));
    }
    if r.code.is_none() {
        return Err("killed by a signal".into());
    }
    Ok(())
}

// ---------------------------------------------------------------------
// The expectation line
// ---------------------------------------------------------------------

/// A case's expectation (see tests/malformed/README.md).
#[derive(Debug, Default)]
struct Expect {
    exit: i32,
    line: Option<usize>,
    file: Option<String>,
    messages: Vec<String>,
    check: Option<i32>,
    bug: Option<String>,
}

/// `key=value` fields; values bare or double-quoted with `\"`, `\\`.
fn parse_fields(text: &str) -> Result<Expect, String> {
    let mut e = Expect {
        exit: -1,
        ..Expect::default()
    };
    let mut chars = text.trim().chars().peekable();
    loop {
        while chars.peek().is_some_and(|c| c.is_whitespace()) {
            chars.next();
        }
        if chars.peek().is_none() {
            break;
        }
        let mut key = String::new();
        for c in chars.by_ref() {
            if c == '=' {
                break;
            }
            if c.is_whitespace() {
                return Err(format!("field '{key}' has no '='"));
            }
            key.push(c);
        }
        let mut value = String::new();
        if chars.peek() == Some(&'"') {
            chars.next();
            let mut closed = false;
            while let Some(c) = chars.next() {
                match c {
                    '"' => {
                        closed = true;
                        break;
                    }
                    '\\' => match chars.next() {
                        Some(n @ ('"' | '\\')) => value.push(n),
                        other => return Err(format!("bad escape '\\{}' in {key}=", other.unwrap_or(' '))),
                    },
                    c => value.push(c),
                }
            }
            if !closed {
                return Err(format!("unterminated quoted value of {key}="));
            }
        } else {
            while let Some(&c) = chars.peek() {
                if c.is_whitespace() {
                    break;
                }
                value.push(c);
                chars.next();
            }
        }
        let int = |v: &str| v.parse::<i64>().map_err(|_| format!("{key}={v}: expected an integer"));
        match key.as_str() {
            "exit" => e.exit = int(&value)? as i32,
            "check" => e.check = Some(int(&value)? as i32),
            "line" => {
                let n = int(&value)?;
                if n < 1 {
                    return Err(format!("line={n}: lines count from 1"));
                }
                e.line = Some(n as usize)
            }
            "file" => e.file = Some(value),
            "message" => {
                if value.is_empty() {
                    return Err("message=\"\" checks nothing".into());
                }
                e.messages.push(value)
            }
            "bug" => e.bug = Some(value),
            other => return Err(format!("unknown field '{other}'")),
        }
    }
    if !matches!(e.exit, 1 | 2) {
        return Err("exit=1 or exit=2 is required".into());
    }
    if let Some(c) = e.check {
        if !matches!(c, 0..=2) {
            return Err(format!("check={c}: expected 0, 1 or 2"));
        }
    }
    if e.file.is_some() && e.line.is_none() {
        return Err("file= without line=".into());
    }
    Ok(e)
}

/// The expectation of the deck at `path` (relative to the root).
fn expectation(path: &Path) -> Result<Expect, String> {
    let sidecar = root().join(path.with_extension("expect"));
    if sidecar.exists() {
        let text = std::fs::read_to_string(&sidecar).map_err(|e| format!("{}: {e}", sidecar.display()))?;
        return parse_fields(&text).map_err(|m| format!("{}: {m}", sidecar.display()));
    }
    let text = std::fs::read_to_string(root().join(path)).map_err(|e| format!("{}: {e}", path.display()))?;
    let line = text
        .lines()
        .enumerate()
        .skip(1)
        .find(|(_, l)| l.trim_start().starts_with('*'))
        .ok_or_else(|| format!("{}: no comment line after the title", path.display()))?;
    let rest = line
        .1
        .trim_start()
        .strip_prefix('*')
        .map(str::trim_start)
        .and_then(|l| l.strip_prefix("expect:"))
        .ok_or_else(|| {
            format!(
                "{}:{}: the first comment line after the title must be '* expect: …'",
                path.display(),
                line.0 + 1
            )
        })?;
    parse_fields(rest).map_err(|m| format!("{}:{}: {m}", path.display(), line.0 + 1))
}

/// Every case: its path relative to the root, sorted.
fn cases() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join(corpus_dir()))
        .expect("tests/malformed")
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "cir"))
        .map(|p| corpus_dir().join(p.file_name().expect("file name")))
        .collect();
    v.sort();
    v
}

// ---------------------------------------------------------------------
// Checking a case
// ---------------------------------------------------------------------

/// The problems of `r` as the outcome of an erroneous command.
fn error_problems(r: &Run, code: i32, ex: &Expect, deck: &Path) -> Vec<String> {
    let mut p = Vec::new();
    if let Err(m) = panic_free(r) {
        p.push(m);
    }
    if r.code != Some(code) {
        p.push(format!("exit code {:?}, expected {code}", r.code));
    }
    // A failed run prints its components' warnings before the error.
    let skip = |l: &&str| code == 1 && l.starts_with("warning: ");
    let Some(first) = r.stderr.lines().find(|l| !skip(l)) else {
        p.push("standard error is empty".into());
        return p;
    };
    let Some(after) = first.strip_prefix("error: ") else {
        p.push(format!("standard error does not start with 'error: ': {first:?}"));
        return p;
    };
    if code == 2 {
        match ex.line {
            Some(line) => {
                let file = match &ex.file {
                    Some(f) => corpus_dir().join(f),
                    None => deck.to_path_buf(),
                };
                let want = format!("{}:{line}:", file.display());
                if !after.starts_with(&want) {
                    p.push(format!("the error does not point at {want}: {first:?}"));
                }
            }
            None => {
                // Some FILE:LINE all the same (FILE:LINE:COL as rendered).
                let loc = after.split(": ").next().unwrap_or("");
                let parts: Vec<&str> = loc.split(':').collect();
                let digits = |s: &&str| !s.is_empty() && s.chars().all(|c| c.is_ascii_digit());
                let located = parts.len() >= 2 && parts[1..].iter().all(digits);
                if !located {
                    p.push(format!("the error has no FILE:LINE location: {first:?}"));
                }
            }
        }
    }
    if code == 1 && !r.stderr.contains("t = ") {
        p.push("a simulation failure must name the simulation time ('t = ')".into());
    }
    for m in &ex.messages {
        if !r.stderr.contains(m.as_str()) {
            p.push(format!("standard error lacks {m:?}"));
        }
    }
    p
}

/// Run one case (`run` with `-o` into an empty directory, then `check`);
/// the problems found, each prefixed with the command.
fn check_case(deck: &Path, ex: &Expect) -> Vec<String> {
    let mut problems = Vec::new();
    let dir = tempfile::tempdir().expect("temporary directory");
    let out = dir.path().join("out.csv");
    let d = deck.to_str().expect("UTF-8 path");
    let r = rcfsim(&["run", d, "-o", out.to_str().expect("UTF-8 path")]);
    for m in error_problems(&r, ex.exit, ex, deck) {
        problems.push(format!("run: {m}"));
    }
    let left: Vec<String> = std::fs::read_dir(dir.path())
        .expect("read temporary directory")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    if !left.is_empty() {
        problems.push(format!(
            "run -o: files in the output directory after the run (a failed run must leave none): {left:?}"
        ));
    }
    if !problems.is_empty() {
        problems.push(format!("run: {}", r.describe()));
    }

    let check_code = ex.check.unwrap_or(if ex.exit == 2 { 2 } else { 0 });
    let c = rcfsim(&["check", d]);
    let mut cp = Vec::new();
    if check_code == 0 {
        if let Err(m) = panic_free(&c) {
            cp.push(m);
        }
        if c.code != Some(0) || !c.stdout.contains("ok: the deck can run") {
            cp.push(format!(
                "expected exit 0 and 'ok: the deck can run', got exit {:?}",
                c.code
            ));
        }
    } else {
        cp = error_problems(&c, check_code, ex, deck);
    }
    if !cp.is_empty() {
        cp.push(c.describe());
    }
    problems.extend(cp.into_iter().map(|m| format!("check: {m}")));
    problems
}

/// Run the cases with (`bugs`) or without a `bug=` mark; the failures.
fn run_corpus(bugs: bool) -> (usize, Vec<String>, Vec<String>) {
    let mut count = 0;
    let mut failures = Vec::new();
    let mut fixed = Vec::new();
    for deck in cases() {
        let ex = match expectation(&deck) {
            Ok(ex) => ex,
            Err(m) => {
                if !bugs {
                    failures.push(format!("{}: bad expectation: {m}", deck.display()));
                }
                continue;
            }
        };
        if ex.bug.is_some() != bugs {
            continue;
        }
        count += 1;
        let problems = check_case(&deck, &ex);
        match (&ex.bug, problems.is_empty()) {
            (Some(_), true) => fixed.push(deck.display().to_string()),
            (_, true) => {}
            (bug, false) => failures.push(format!(
                "{}{}:\n  {}",
                deck.display(),
                bug.as_ref().map(|b| format!(" [known bug: {b}]")).unwrap_or_default(),
                problems
                    .iter()
                    .map(|m| m.replace('\n', "\n      "))
                    .collect::<Vec<_>>()
                    .join("\n  ")
            )),
        }
    }
    (count, failures, fixed)
}

#[test]
fn malformed_corpus_is_well_formed() {
    let cases = cases();
    assert!(cases.len() >= 45, "only {} cases in tests/malformed", cases.len());
    let mut bad = Vec::new();
    for deck in &cases {
        match expectation(deck) {
            Ok(ex) => {
                if let Some(f) = &ex.file {
                    if !root().join(corpus_dir()).join(f).exists() {
                        bad.push(format!("{}: file={f} does not exist", deck.display()));
                    }
                }
                if ex.exit == 2 && ex.line.is_none() && ex.messages.is_empty() {
                    bad.push(format!("{}: neither line= nor message=", deck.display()));
                }
            }
            Err(m) => bad.push(m),
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

/// Every unmarked case behaves as its expectation line says.
#[test]
fn malformed_decks() {
    let (count, failures, _) = run_corpus(false);
    assert!(count > 0);
    assert!(
        failures.is_empty(),
        "{} of {count} malformed decks misbehave:\n\n{}",
        failures.len(),
        failures.join("\n\n")
    );
}

/// The cases marked `bug=`: run, not skipped; this test fails until every
/// one of them behaves as its expectation line says.
#[test]
fn malformed_decks_with_known_bugs() {
    let (count, failures, fixed) = run_corpus(true);
    for f in &fixed {
        eprintln!("{f} now behaves as expected: remove its bug= field");
    }
    assert!(
        failures.is_empty(),
        "{} of {count} decks marked bug= still misbehave:\n\n{}",
        failures.len(),
        failures.join("\n\n")
    );
}

// ---------------------------------------------------------------------
// Failures and the -o file
// ---------------------------------------------------------------------

#[test]
fn missing_deck_file_is_bad_input() {
    let deck = corpus_dir().join("no_such_deck.cir");
    let d = deck.to_str().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.csv");
    for args in [vec!["run", d, "-o", out.to_str().unwrap()], vec!["check", d]] {
        let r = rcfsim(&args);
        panic_free(&r).unwrap_or_else(|m| panic!("{args:?}: {m}\n{}", r.describe()));
        assert_eq!(r.code, Some(2), "{args:?}: {}", r.describe());
        assert!(
            r.stderr.starts_with("error: ") && r.stderr.contains("no_such_deck.cir"),
            "{args:?}: {}",
            r.describe()
        );
    }
    assert!(!out.exists());
}

/// A failed run neither creates OUT nor touches an existing one: bad input
/// found while reading, bad input found after OUT was opened (no
/// analysis), a simulation that fails after rows were written.
#[test]
fn failed_run_leaves_output_file_alone() {
    for (case, code) in [
        ("unknown_model.cir", 2),
        ("no_analysis.cir", 2),
        ("runaway_negative_resistance.cir", 1),
        ("singular_vcvs_feedback.cir", 1),
    ] {
        let deck = corpus_dir().join(case);
        let d = deck.to_str().unwrap();
        for format in ["csv", "json"] {
            // No file before: none after.
            let dir = tempfile::tempdir().unwrap();
            let out = dir.path().join("out.csv");
            let r = rcfsim(&["run", d, "-o", out.to_str().unwrap(), "--format", format]);
            assert_eq!(r.code, Some(code), "{case}: {}", r.describe());
            assert!(
                !out.exists(),
                "{case} ({format}): the failed run created {}",
                out.display()
            );
            assert_eq!(
                std::fs::read_dir(dir.path()).unwrap().count(),
                0,
                "{case}: files left behind"
            );

            // A file before: the same file after.
            std::fs::write(&out, "precious results\n").unwrap();
            let r = rcfsim(&["run", d, "-o", out.to_str().unwrap(), "--format", format]);
            assert_eq!(r.code, Some(code), "{case}: {}", r.describe());
            assert_eq!(
                std::fs::read_to_string(&out).unwrap(),
                "precious results\n",
                "{case} ({format}): the failed run overwrote the existing file"
            );
            assert_eq!(
                std::fs::read_dir(dir.path()).unwrap().count(),
                1,
                "{case}: files left behind"
            );
        }
    }
}

#[test]
fn output_into_missing_directory_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("no").join("such").join("out.csv");
    let r = rcfsim(&["run", "netlists/spice/rc_ladder.cir", "-o", out.to_str().unwrap()]);
    panic_free(&r).unwrap();
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert!(r.stderr.starts_with("error: "), "{}", r.describe());
    assert!(!out.exists());
}

#[test]
fn bad_command_line_values_are_bad_input() {
    for args in [
        vec!["run", "netlists/spice/rc_ladder.cir", "--step", "0"],
        vec!["run", "netlists/spice/rc_ladder.cir", "--stop", "1..5u"],
        vec!["run", "netlists/spice/rc_ladder.cir", "--method", "rk4"],
        vec!["run", "netlists/spice/rc_ladder.cir", "--format", "xml"],
        vec!["frobnicate"],
    ] {
        let r = rcfsim(&args);
        panic_free(&r).unwrap();
        assert_eq!(r.code, Some(2), "{args:?}: {}", r.describe());
        assert!(r.stderr.starts_with("error: "), "{args:?}: {}", r.describe());
    }
}

#[test]
fn stop_override_below_step_points_at_tran() {
    let r = rcfsim(&["run", "netlists/spice/rc_ladder.cir", "--stop", "0.01u"]);
    panic_free(&r).unwrap();
    assert_eq!(r.code, Some(2), "{}", r.describe());
    let want = format!(
        "error: {}:15:",
        Path::new("netlists").join("spice").join("rc_ladder.cir").display()
    );
    assert!(r.stderr.starts_with(&want), "{}", r.describe());
    assert!(r.stderr.contains("exceeds TSTOP"), "{}", r.describe());
}

#[test]
fn step_override_without_tran_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let deck = dir.path().join("op.cir");
    std::fs::write(&deck, "Operating point only\nV1 a 0 DC 1\nR1 a 0 1k\n.op\n.end\n").unwrap();
    let r = rcfsim(&["run", deck.to_str().unwrap(), "--step", "1u"]);
    panic_free(&r).unwrap();
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert!(
        r.stderr.starts_with("error: ") && r.stderr.contains(".tran"),
        "{}",
        r.describe()
    );
}

/// SPICE options that rcfsim does not implement are warnings, not errors;
/// `--quiet` silences them. A name that is no option at all is an error
/// (`tests/malformed/options_unknown_name.cir`).
#[test]
fn spice_options_rcfsim_ignores_are_warnings() {
    let dir = tempfile::tempdir().unwrap();
    let deck = dir.path().join("opts.cir");
    std::fs::write(
        &deck,
        "SPICE options\nV1 a 0 DC 1\nR1 a 0 1k\n.options itl5=5000 noacct\n.op\n.end\n",
    )
    .unwrap();
    let d = deck.to_str().unwrap();
    let r = rcfsim(&["run", d]);
    panic_free(&r).unwrap();
    assert_eq!(r.code, Some(0), "{}", r.describe());
    assert!(
        r.stderr.starts_with("warning: ") && r.stderr.contains("itl5"),
        "{}",
        r.describe()
    );
    assert!(
        !r.stderr.contains("noacct"),
        "noacct is a known, ignored SPICE option: {}",
        r.describe()
    );
    assert_eq!(r.stdout.lines().next(), Some("time,v(a)"), "{}", r.describe());
    let q = rcfsim(&["run", d, "--quiet"]);
    assert_eq!(q.code, Some(0), "{}", q.describe());
    assert_eq!(q.stderr, "", "--quiet must silence warnings");
}

/// Issue 11, item 7: a table looked up beyond its axis says so once — one
/// line `warning: DECK: 'NAME': …` on standard error however many steps
/// were beyond it, the same text in `meta.warnings` — and `--quiet`
/// silences the line, not the meta. A run that fails still prints its
/// warnings, before the error (they often explain it).
#[test]
fn component_warnings_go_to_stderr_once_and_to_the_meta() {
    let dir = tempfile::tempdir().unwrap();
    let data = root().join("netlists/data");
    let deck = dir.path().join("lookup.cir");
    std::fs::write(
        &deck,
        format!(
            "beyond a table\nAu u ramp duration=1 height=1200\nAt u y lookup1d file=\"{}\" x=speed_rad_s \
             y=torque_max_motoring_nm\n.tran 10m 2\n.print tran v(y)\n.end\n",
            data.join("motor_max_torque_MC_AC75.csv").display()
        ),
    )
    .unwrap();
    let d = deck.to_str().unwrap();
    let r = ok(&["run", d, "--format", "json"]);
    let lines: Vec<&str> = r.stderr.lines().collect();
    assert_eq!(
        lines.len(),
        1,
        "one line for 113 steps beyond the table: {}",
        r.describe()
    );
    let prefix = format!("warning: {d}: 'At': table (motor_max_torque_MC_AC75.csv) lookup at speed_rad_s 1200 outside");
    assert!(lines[0].starts_with(&prefix), "{}", r.describe());
    let meta = &parse_json(&r.stdout)["meta"];
    let said = lines[0].strip_prefix(&format!("warning: {d}: ")).unwrap();
    assert_eq!(meta["warnings"], serde_json::json!([said]));
    let q = ok(&["run", d, "--format", "json", "--quiet"]);
    assert_eq!(q.stderr, "", "--quiet silences warnings");
    assert_eq!(parse_json(&q.stdout)["meta"]["warnings"], meta["warnings"]);

    // A cell at 45 °C (its tables end at 41 °C) discharged at 100 A past
    // empty: exit 1, the warnings first, then the error.
    let deck = dir.path().join("hot.cir");
    std::fs::write(
        &deck,
        format!(
            "hot cell run past empty\nAb p 0 amb battery ocv_file=\"{0}/li_cell_voc.csv\" \
             r_file=\"{0}/li_cell_r.csv\" cap_file=\"{0}/li_cell_capacity.csv\" mcp=100 ha=100 soc0=0.5 t0=318.15\n\
             Aa amb 0 temperature_source value=318.15\nI1 p 0 100\n.tran 1 400\n.end\n",
            data.display()
        ),
    )
    .unwrap();
    let r = rcfsim(&["run", deck.to_str().unwrap()]);
    panic_free(&r).unwrap();
    assert_eq!(r.code, Some(1), "{}", r.describe());
    let lines: Vec<&str> = r.stderr.lines().collect();
    let (error, warnings) = lines.split_last().unwrap();
    assert!(
        error.starts_with("error: ") && error.contains("empty"),
        "{}",
        r.describe()
    );
    assert!(
        warnings
            .iter()
            .all(|l| l.starts_with("warning: ") && l.contains("'Ab': ")),
        "{}",
        r.describe()
    );
    // The OCV, the discharge resistance and the capacity over temperature
    // from t = 0, and the SOC of the last accepted step, below 0.
    assert!(
        warnings.iter().filter(|l| l.contains("°C")).count() == 3,
        "{}",
        r.describe()
    );
    assert!(
        warnings.iter().any(|l| l.contains("at state of charge -")),
        "{}",
        r.describe()
    );
}

/// Issue 11: a chain of 3,000 nested subcircuit instances overflowed the
/// stack (exit 134); now exit 2 at the instance of level 101, at once. The
/// harness's timeout is the hang guard.
#[test]
fn thousands_of_nested_subcircuits_are_bad_input_not_a_crash() {
    let dir = tempfile::tempdir().unwrap();
    let deck = dir.path().join("nested.cir");
    let mut text = String::from("3000 nested instances\n.subckt s1 a b\nR1 a b 1k\n.ends\n");
    for k in 2..=3000 {
        text += &format!(".subckt s{k} a b\nX1 a b s{}\n.ends\n", k - 1);
    }
    text += "V1 in 0 DC 1\nX1 in 0 s3000\n.op\n.end\n";
    std::fs::write(&deck, text).unwrap();
    for cmd in ["run", "check"] {
        let r = rcfsim(&[cmd, deck.to_str().unwrap()]);
        panic_free(&r).unwrap();
        assert_eq!(r.code, Some(2), "{}", r.describe());
        // s2901's X1 (line 3 · 2901) instantiates s2900 at level 101.
        let first = r.stderr.lines().next().unwrap_or_default();
        assert!(
            first.contains("nested.cir:8703:1: 'X1' is at level 101 of nested subcircuit instances")
                && first.contains("rcfsim expands at most 100 levels"),
            "{}",
            r.describe()
        );
    }
}

/// Issue 11: 4,000 `.param` lines, each referring to the one before, took
/// 48 s in a release build (the resolution was cubic); the debug binary
/// would take far longer than the harness's timeout. Now linear.
#[test]
fn a_long_param_chain_runs_within_the_timeout() {
    let dir = tempfile::tempdir().unwrap();
    let deck = dir.path().join("params.cir");
    let mut text = String::from("4000 chained parameters\n.param p1=1\n");
    for k in 2..=4000 {
        text += &format!(".param p{k}={{p{}+1}}\n", k - 1);
    }
    text += "V1 a 0 {p4000}\nR1 a 0 1k\n.op\n.end\n";
    std::fs::write(&deck, text).unwrap();
    let r = rcfsim(&["run", deck.to_str().unwrap()]);
    panic_free(&r).unwrap();
    assert_eq!(r.code, Some(0), "{}", r.describe());
    assert_eq!(r.stdout, "time,v(a)\n0,4000\n", "{}", r.describe());
}

/// The integration method is spelt the same in `.options method=` and in
/// `--method`: `gear` and `gear2` (and `bdf2`) are Gear-2, `euler` is
/// backward Euler, `trapezoidal` is the trapezoidal rule.
#[test]
fn method_spellings_agree_in_deck_and_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let run_with = |method: &str| {
        let deck = dir.path().join(format!("{method}.cir"));
        let text = std::fs::read_to_string(root().join(LADDER)).unwrap();
        assert!(text.contains(".options method=trap\n"));
        let text = text.replace(".options method=trap\n", &format!(".options method={method}\n"));
        std::fs::write(&deck, text).unwrap();
        ok(&["run", deck.to_str().unwrap()]).stdout
    };
    for (spellings, canonical) in [
        (&["gear", "gear2", "bdf2"][..], "gear2"),
        (&["be", "euler"][..], "be"),
        (&["trap", "trapezoidal"][..], "trap"),
    ] {
        let reference = ok(&["run", LADDER, "--method", canonical]).stdout;
        for m in spellings {
            assert!(ok(&["run", LADDER, "--method", m]).stdout == reference, "--method {m}");
            assert!(run_with(m) == reference, ".options method={m}");
        }
    }
}

// ---------------------------------------------------------------------
// The good path
// ---------------------------------------------------------------------

const LADDER: &str = "netlists/spice/rc_ladder.cir";

fn ok(args: &[&str]) -> Run {
    let r = rcfsim(args);
    panic_free(&r).unwrap_or_else(|m| panic!("{args:?}: {m}\n{}", r.describe()));
    assert_eq!(r.code, Some(0), "{args:?}: {}", r.describe());
    r
}

/// Header and rows of a CSV result, every value parsed.
fn parse_csv(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .expect("a header line")
        .split(',')
        .map(String::from)
        .collect();
    let rows: Vec<Vec<f64>> = lines
        .enumerate()
        .map(|(i, l)| {
            let row: Vec<f64> = l
                .split(',')
                .map(|x| {
                    x.parse::<f64>()
                        .unwrap_or_else(|_| panic!("row {}: '{x}' is not a number", i + 1))
                })
                .collect();
            assert_eq!(row.len(), header.len(), "row {}: {l}", i + 1);
            assert!(row.iter().all(|v| v.is_finite()), "row {}: {l}", i + 1);
            row
        })
        .collect();
    (header, rows)
}

fn parse_json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap_or_else(|e| {
        let tail: String = text
            .chars()
            .rev()
            .take(400)
            .collect::<Vec<_>>()
            .into_iter()
            .rev()
            .collect();
        panic!("--format json is not valid JSON: {e}\n... {tail}")
    })
}

#[test]
fn run_writes_csv_to_stdout() {
    let r = ok(&["run", LADDER]);
    let (header, rows) = parse_csv(&r.stdout);
    assert_eq!(header.join(","), "time,v(n1),v(n5),i(v1)");
    // .tran 0.1u 80u: t = 0, 0.1u, …, 80u.
    assert_eq!(rows.len(), 801);
    assert_eq!(rows[0][0], 0.0);
    assert!((rows[800][0] - 80e-6).abs() < 1e-15, "last time {}", rows[800][0]);
    assert!(rows.windows(2).all(|w| w[1][0] > w[0][0]), "times must increase");
    // The pulse charges the ladder: v(n1) rises, v(n5) lags behind it.
    let peak1 = rows.iter().map(|r| r[1]).fold(f64::MIN, f64::max);
    let peak5 = rows.iter().map(|r| r[2]).fold(f64::MIN, f64::max);
    assert!(
        peak1 > 0.5 && peak1 <= 1.0 + 1e-9 && peak5 > 0.0 && peak5 < peak1,
        "{peak1} {peak5}"
    );
    assert_eq!(
        r.stderr, "",
        "a successful run without a terminal prints nothing on stderr"
    );
}

#[test]
fn run_writes_json() {
    let r = ok(&["run", LADDER, "--format", "json"]);
    let v = parse_json(&r.stdout);
    let columns: Vec<&str> = v["columns"]
        .as_array()
        .expect("columns")
        .iter()
        .map(|c| c.as_str().expect("a column name"))
        .collect();
    assert_eq!(columns, ["time", "v(n1)", "v(n5)", "i(v1)"]);
    let rows = v["rows"].as_array().expect("rows");
    assert_eq!(rows.len(), 801);
    for row in rows {
        let row = row.as_array().expect("a row");
        assert_eq!(row.len(), 4);
        assert!(row.iter().all(|x| x.as_f64().is_some_and(f64::is_finite)), "{row:?}");
    }
    let meta = v["meta"].as_object().expect("meta");
    assert_eq!(meta["analysis"], "tran");
    assert_eq!(
        meta["warnings"],
        serde_json::json!([]),
        "always there, empty when nothing warned"
    );
    assert_eq!(meta["method"], "trap", "the deck's .options method=trap");
    assert_eq!(meta["title"], "RC ladder, 5 sections, driven by a pulse");
    assert!(meta["accepted_steps"].as_u64().is_some_and(|n| n >= 800), "{meta:?}");
    // The same through -o.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ladder.json");
    let w = ok(&["run", LADDER, "--format", "json", "-o", out.to_str().unwrap()]);
    assert_eq!(w.stdout, "");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), r.stdout);
    // The CSV and the JSON carry the same numbers.
    let (_, csv) = parse_csv(&ok(&["run", LADDER]).stdout);
    for (a, b) in csv.iter().zip(rows) {
        let b: Vec<f64> = b.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        assert_eq!(a, &b);
    }
}

#[test]
fn run_writes_the_output_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ladder.csv");
    let o = out.to_str().unwrap();
    let r = ok(&["run", LADDER, "-o", o]);
    assert_eq!(r.stdout, "", "with -o nothing goes to standard output");
    let written = std::fs::read_to_string(&out).expect("the -o file");
    assert_eq!(written, ok(&["run", LADDER]).stdout);
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "no temporary left behind"
    );
    // A successful run replaces an existing file.
    std::fs::write(&out, "old\n").unwrap();
    ok(&["run", LADDER, "-o", o, "--method", "be"]);
    let again = std::fs::read_to_string(&out).unwrap();
    assert!(
        again.starts_with("time,v(n1),v(n5),i(v1)\n") && again != written,
        "not replaced"
    );
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "no temporary left behind"
    );
}

#[test]
fn step_and_stop_overrides_change_the_rows() {
    let rows = |extra: &[&str]| {
        let mut args = vec!["run", LADDER];
        args.extend_from_slice(extra);
        let (_, rows) = parse_csv(&ok(&args).stdout);
        rows
    };
    let r = rows(&["--step", "0.2u"]);
    assert_eq!(r.len(), 401);
    assert!((r[400][0] - 80e-6).abs() < 1e-15 && (r[1][0] - 0.2e-6).abs() < 1e-18);
    let r = rows(&["--stop", "40u"]);
    assert_eq!(r.len(), 401);
    assert!((r[400][0] - 40e-6).abs() < 1e-15);
    let r = rows(&["--step", "0.4u", "--stop", "20u"]);
    assert_eq!(r.len(), 51);
    assert!((r[50][0] - 20e-6).abs() < 1e-15);
}

#[test]
fn method_override_shows_in_meta() {
    let methods = ["be", "trap", "gear2"];
    let csv: Vec<String> = methods
        .iter()
        .map(|m| ok(&["run", LADDER, "--method", m]).stdout)
        .collect();
    assert_ne!(csv[0], csv[1], "backward Euler and trapezoidal give the same numbers");
    assert_ne!(csv[1], csv[2], "trapezoidal and Gear-2 give the same numbers");
    assert_eq!(csv[1], ok(&["run", LADDER]).stdout, "the deck's method is trap");
    for method in methods {
        let v = parse_json(&ok(&["run", LADDER, "--format", "json", "--method", method]).stdout);
        assert_eq!(v["meta"]["method"], method, "{}", v["meta"]);
    }
}

#[test]
fn check_prints_a_summary() {
    let r = ok(&["check", LADDER]);
    for want in [
        "RC ladder, 5 sections",
        "nodes:",
        "components: 11",
        "unknowns:",
        "non-zeros:",
        ".tran",
        "ok: the deck can run",
    ] {
        assert!(r.stdout.contains(want), "no '{want}' in:\n{}", r.stdout);
    }
}

#[test]
fn every_spice_deck_checks() {
    let dir = root().join("netlists").join("spice");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "cir") {
            let rel = Path::new("netlists").join("spice").join(p.file_name().unwrap());
            let r = ok(&["check", rel.to_str().unwrap()]);
            assert!(r.stdout.contains("unknowns:"), "{}", r.stdout);
            n += 1;
        }
    }
    assert!(n >= 8);
}

#[test]
fn components_lists_and_shows() {
    let r = ok(&["components"]);
    let resistor = r
        .stdout
        .lines()
        .find(|l| l.split_whitespace().next() == Some("resistor"));
    assert!(
        resistor.is_some_and(|l| l.split_whitespace().nth(1) == Some("R")),
        "{}",
        r.stdout
    );
    for name in ["capacitor", "inductor", "vsource", "diode"] {
        assert!(r.stdout.contains(name), "no {name} in:\n{}", r.stdout);
    }
    for arg in ["R", "resistor", "r"] {
        let r = ok(&["components", arg]);
        assert!(r.stdout.starts_with("resistor"), "{arg}: {}", r.stdout);
        let table = r
            .stdout
            .split("parameters:")
            .nth(1)
            .unwrap_or_else(|| panic!("no parameter table: {}", r.stdout));
        let header = table.lines().find(|l| !l.trim().is_empty()).unwrap_or("");
        for col in ["name", "unit", "default", "meaning"] {
            assert!(header.contains(col), "parameter table header {header:?}");
        }
        assert!(
            table.lines().any(|l| {
                let w: Vec<&str> = l.split_whitespace().collect();
                w.first() == Some(&"r") && w.get(1) == Some(&"Ohm")
            }),
            "no row for r in:\n{table}"
        );
    }
}

#[test]
fn unknown_component_is_bad_input() {
    let r = rcfsim(&["components", "nosuch"]);
    panic_free(&r).unwrap();
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert!(
        r.stderr.starts_with("error: ") && r.stderr.contains("unknown component 'nosuch'"),
        "{}",
        r.describe()
    );
    assert_eq!(r.stdout, "");
    let r = rcfsim(&["components", "resistr"]);
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert!(r.stderr.contains("did you mean 'resistor'?"), "{}", r.describe());
}

#[test]
fn version_and_help() {
    let r = ok(&["--version"]);
    assert_eq!(r.stdout.trim(), format!("rcfsim {}", env!("CARGO_PKG_VERSION")));
    let r = ok(&["--help"]);
    for cmd in ["run", "check", "components"] {
        assert!(r.stdout.contains(cmd), "no {cmd} in --help:\n{}", r.stdout);
    }
    let r = ok(&["run", "--help"]);
    for opt in ["--output", "--format", "--method", "--step", "--stop", "--quiet"] {
        assert!(r.stdout.contains(opt), "no {opt} in run --help:\n{}", r.stdout);
    }
}
