//! Guards reproducibility: two runs of one deck write the same bytes. The
//! studies of issue 12 rely on it (a case run in parallel must equal the
//! case run alone), and so does `tools/golden.sh`. Nothing in a run may
//! depend on addresses, hash-map order, the clock or threads: the flagship
//! (every component family, tables, events, Newton) and a 10,000-element
//! RC ladder under adaptive stepping (the truncation-error controller and
//! the sparse LU's ordering) are each run twice and compared byte for byte.

use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_rcfsim");

fn run_twice(deck: &Path, args: &[&str]) -> (Vec<u8>, Vec<u8>) {
    let dir = tempfile::tempdir().unwrap();
    let mut outs = Vec::new();
    for k in 0..2 {
        let out = dir.path().join(format!("out{k}"));
        let o = Command::new(BIN)
            .arg("run")
            .arg(deck)
            .arg("-o")
            .arg(&out)
            .args(args)
            .arg("--quiet")
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
        outs.push(std::fs::read(&out).unwrap());
    }
    let b = outs.pop().unwrap();
    (outs.pop().unwrap(), b)
}

#[test]
fn the_flagship_twice_is_the_same_bytes() {
    let deck = Path::new(env!("CARGO_MANIFEST_DIR")).join("netlists/series_hybrid_bus.cir");
    let (a, b) = run_twice(&deck, &["--format", "json", "--energy"]);
    assert!(a.len() > 1_000_000, "{} bytes", a.len());
    assert!(a == b, "two runs of the flagship differ");
}

#[test]
fn a_ten_thousand_element_ladder_twice_is_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let deck = dir.path().join("ladder.cir");
    let mut text = String::from("RC ladder, 5,000 sections\nV1 n0 0 PULSE(0 1 0 1u 1u 20u 50u)\n");
    for k in 1..=5_000 {
        text += &format!("R{k} n{} n{k} 10\nC{k} n{k} 0 1p\n", k - 1);
    }
    text += ".options stepping=adaptive\n.tran 1u 100u\n.print tran v(n1) v(n100) v(n5000)\n.end\n";
    std::fs::write(&deck, text).unwrap();
    let (a, b) = run_twice(&deck, &[]);
    assert_eq!(String::from_utf8_lossy(&a).lines().count(), 102);
    assert!(a == b, "two runs of the ladder differ");
}
