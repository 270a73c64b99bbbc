//! Guards the cleanup on a signal: `rcfsim run DECK -o OUT` writes its
//! results to a temporary `.rcfsim-XXXX.part` beside OUT; SIGINT, SIGTERM
//! or SIGHUP during the run removes it and exits with 128 + the signal
//! (130, 143, 129), and an existing OUT is left as it was. Before, the
//! signal killed the process and the temporary stayed.

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_rcfsim");

/// A transient of 10⁸ steps: far longer than the test waits.
const LONG_DECK: &str = "A long RC run, interrupted\nV1 a 0 SIN(0 1 1k)\nR1 a b 1k\nC1 b 0 1u\n.tran 1u 100\n.end\n";

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Wait for `child` to exit, at most `limit`; kill it and fail past that.
fn wait(child: &mut Child, limit: Duration, what: &str) -> std::process::ExitStatus {
    let start = Instant::now();
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return s;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what}: still running after {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Start the long run on `out` in `dir`, wait for its temporary to exist,
/// send `signal` and return the exit status.
fn interrupt(dir: &Path, out: &Path, signal: &str) -> std::process::ExitStatus {
    let deck = dir.join("long.cir");
    std::fs::write(&deck, LONG_DECK).unwrap();
    let mut child = Command::new(BIN)
        .args(["run", deck.to_str().unwrap(), "-o", out.to_str().unwrap()])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !names(dir).iter().any(|n| n.ends_with(".part")) {
        if let Some(s) = child.try_wait().unwrap() {
            panic!("{signal}: the run ended ({s}) before its temporary was seen");
        }
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "{signal}: no temporary after 60 s"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    // Rows are being written into the temporary.
    std::thread::sleep(Duration::from_millis(200));
    let pid = child.id().to_string();
    let k = Command::new("kill")
        .args([&format!("-{signal}"), &pid])
        .status()
        .unwrap();
    assert!(k.success(), "kill -{signal} {pid}");
    wait(&mut child, Duration::from_secs(30), signal)
}

#[test]
fn a_signal_removes_the_temporary_and_keeps_the_old_output() {
    for (signal, code) in [("INT", 130), ("TERM", 143), ("HUP", 129)] {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out.csv");
        std::fs::write(&out, "the previous results\n").unwrap();
        let status = interrupt(dir.path(), &out, signal);
        assert_eq!(status.code(), Some(code), "SIG{signal}: {status}");
        assert_eq!(names(dir.path()), ["long.cir", "out.csv"], "SIG{signal}");
        assert_eq!(
            std::fs::read_to_string(&out).unwrap(),
            "the previous results\n",
            "SIG{signal}"
        );
    }
}

#[test]
fn a_signal_leaves_no_output_where_there_was_none() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("new.csv");
    let status = interrupt(dir.path(), &out, "INT");
    assert_eq!(status.code(), Some(130), "{status}");
    assert_eq!(names(dir.path()), ["long.cir"]);
}
