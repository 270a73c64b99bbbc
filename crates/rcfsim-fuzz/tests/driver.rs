//! The `rcfsim-fuzz` command line keeps working: a short `run` (worker
//! processes, summary, exit code), `show` of one input and `exec` of it,
//! and the same input for the same seed and index.

use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_rcfsim-fuzz");

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join("..")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rcfsim-fuzz-driver-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn a_short_run_reports_every_input() {
    let out = scratch("run");
    let r = Command::new(BIN)
        .args([
            "run",
            "--seed",
            "3",
            "--iters",
            "150",
            "--jobs",
            "2",
            "--sim-every",
            "2",
            "--out",
        ])
        .arg(&out)
        .current_dir(root())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&r.stdout);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(
        r.status.code() == Some(0) || r.status.code() == Some(1),
        "{stdout}\n{stderr}"
    );
    assert!(
        stdout.contains("inputs 0..150 asked, 150 run, 2 job(s)"),
        "{stdout}\n{stderr}"
    );
    assert!(stdout.contains("| parse error |"), "{stdout}");
    assert!(out.join("summary-s3-0-150.md").is_file());
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn show_gives_the_same_input_and_exec_runs_it() {
    let dir = scratch("show");
    let show = |name: &str| {
        let f = dir.join(name);
        let r = Command::new(BIN)
            .args(["show", "--seed", "9", "--index", "1234", "-o"])
            .arg(&f)
            .current_dir(root())
            .output()
            .unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let origin = String::from_utf8_lossy(&r.stderr)
            .split(" (")
            .next()
            .and_then(|s| s.rsplit(' ').next())
            .unwrap()
            .to_string();
        (std::fs::read(&f).unwrap(), origin)
    };
    let (a, origin) = show("a.cir");
    let (b, _) = show("b.cir");
    assert_eq!(a, b);
    let r = Command::new(BIN)
        .arg("exec")
        .arg(dir.join("a.cir"))
        .arg("--as")
        .arg(&origin)
        .arg("--simulate")
        .current_dir(root())
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let _ = std::fs::remove_dir_all(&dir);
}
