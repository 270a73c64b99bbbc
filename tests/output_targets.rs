//! `-o` never damages what the user named (issue 11, item 1;
//! `docs/cli.md`, "Output targets"): standard output for `-`, a device or a
//! FIFO written in place, a symlink's target replaced with the link kept,
//! a regular file replaced only by a complete result.

use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_rcfsim");

/// An RC low-pass: 11 rows, `time,v(out)`.
const DECK: &str = "RC low-pass\nV1 in 0 DC 1\nR1 in out 1k\nC1 out 0 1u\n.tran 0.1m 1m\n.print tran v(out)\n.end\n";
/// A deck that fails numerically (exit 1): cascaded gains overflow.
const FAILING: &str = "Overflow\nV1 a 0 DC 1\nE1 b 0 a 0 1e300\nE2 c 0 b 0 1e300\nR1 c 0 1k\n.tran 1m 10m\n.end\n";

struct Dir(PathBuf);

impl Dir {
    fn new(tag: &str) -> Dir {
        let d = std::env::temp_dir().join(format!("rcfsim-out-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        Dir(d)
    }
    fn file(&self, name: &str, text: &str) -> PathBuf {
        let p = self.0.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }
    /// Names in the directory (a `.part` temporary left behind shows here).
    fn names(&self) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }
}

impl Drop for Dir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn run(cwd: &Path, args: &[&str]) -> Output {
    Command::new(BIN).current_dir(cwd).args(args).output().unwrap()
}

fn rows(csv: &str) -> usize {
    csv.lines().count()
}

#[test]
fn dash_is_standard_output_not_a_file() {
    let d = Dir::new("dash");
    d.file("rc.cir", DECK);
    let out = run(&d.0, &["run", "rc.cir", "-o", "-", "--quiet"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.starts_with("time,v(out)\n"), "{text}");
    assert_eq!(rows(&text), 12);
    assert_eq!(d.names(), ["rc.cir"], "no file named '-' and no temporary");
}

#[test]
fn a_fifo_is_written_in_place() {
    let d = Dir::new("fifo");
    d.file("rc.cir", DECK);
    let fifo = d.0.join("pipe.csv");
    let st = Command::new("mkfifo").arg(&fifo).status().expect("mkfifo runs");
    assert!(st.success());
    // The reader must be there for the writer's open to return.
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    let out = run(&d.0, &["run", "rc.cir", "-o", "pipe.csv", "--quiet"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = reader.join().unwrap();
    assert_eq!(rows(&text), 12, "{text}");
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo(), "still a FIFO");
    assert_eq!(d.names(), ["pipe.csv", "rc.cir"]);
}

/// A character device: one made here when the machine allows `mknod`
/// (CI runs as root), else the machine's own `/dev/null` or `/dev/zero`.
#[test]
fn a_character_device_is_written_in_place() {
    let d = Dir::new("dev");
    d.file("rc.cir", DECK);
    let made = d.0.join("null");
    let dev = if Command::new("mknod")
        .arg(&made)
        .args(["c", "1", "3"])
        .status()
        .is_ok_and(|s| s.success())
    {
        made
    } else {
        ["/dev/null", "/dev/zero"]
            .iter()
            .map(PathBuf::from)
            .find(|p| std::fs::metadata(p).is_ok_and(|m| m.file_type().is_char_device()))
            .expect("a character device to write to: mknod refused and /dev/null, /dev/zero are not devices")
    };
    let out = run(&d.0, &["run", "rc.cir", "-o", dev.to_str().unwrap(), "--quiet"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let m = std::fs::metadata(&dev).unwrap();
    assert!(
        m.file_type().is_char_device(),
        "{} is still a character device",
        dev.display()
    );
    assert!(!d.names().iter().any(|n| n.ends_with(".part")), "{:?}", d.names());
}

#[test]
fn a_symlink_keeps_its_link_and_its_target_gets_the_result() {
    let d = Dir::new("link");
    d.file("rc.cir", DECK);
    std::fs::create_dir(d.0.join("results")).unwrap();
    let target = d.file("results/rc.csv", "stale\n");
    std::os::unix::fs::symlink("results/rc.csv", d.0.join("link.csv")).unwrap();
    let out = run(&d.0, &["run", "rc.cir", "-o", "link.csv", "--quiet"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let link = std::fs::symlink_metadata(d.0.join("link.csv")).unwrap();
    assert!(link.file_type().is_symlink(), "the link is kept");
    let text = std::fs::read_to_string(&target).unwrap();
    assert!(text.starts_with("time,v(out)\n") && rows(&text) == 12, "{text}");
    // A link to a file that does not exist yet: the file is created.
    std::os::unix::fs::symlink("results/new.csv", d.0.join("dangling.csv")).unwrap();
    let out = run(&d.0, &["run", "rc.cir", "-o", "dangling.csv", "--quiet"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(rows(&std::fs::read_to_string(d.0.join("results/new.csv")).unwrap()), 12);
    assert!(std::fs::symlink_metadata(d.0.join("dangling.csv"))
        .unwrap()
        .file_type()
        .is_symlink());
}

#[test]
fn a_failed_run_leaves_a_regular_file_as_it_was() {
    let d = Dir::new("fail");
    d.file("bad.cir", FAILING);
    let old = d.file("out.csv", "previous results\n");
    let out = run(&d.0, &["run", "bad.cir", "-o", "out.csv", "--quiet"]);
    assert_eq!(out.status.code(), Some(1), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(std::fs::read_to_string(&old).unwrap(), "previous results\n");
    assert_eq!(d.names(), ["bad.cir", "out.csv"], "no temporary left");
}

#[test]
fn a_directory_is_refused_as_bad_input() {
    let d = Dir::new("dir");
    d.file("rc.cir", DECK);
    std::fs::create_dir(d.0.join("out")).unwrap();
    let out = run(&d.0, &["run", "rc.cir", "-o", "out", "--quiet"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("out: cannot write") && err.contains("directory"), "{err}");
}
