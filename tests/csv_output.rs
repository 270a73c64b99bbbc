//! The CSV a user reads (issue 11, item 2): RFC 4180 (a header field with a
//! comma is quoted, so a CSV reader sees as many header fields as data
//! fields), times from the step counter without float noise, no `-0`.
//! Checked with the `csv` crate's reader, independent of our writer.

use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_rcfsim");

fn run_deck(tag: &str, deck: &str) -> String {
    let dir = std::env::temp_dir().join(format!("rcfsim-csv-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("deck.cir");
    std::fs::write(&path, deck).unwrap();
    let out = Command::new(BIN)
        .args(["run", path.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap();
    std::fs::remove_dir_all(&dir).ok();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn a_header_with_a_comma_is_quoted_and_reads_back() {
    let text = run_deck(
        "quote",
        "Divider\nV1 in1 0 DC 2\nR1 in1 ac2 1k\nR2 ac2 0 1k\n.tran 1m 5m\n.print tran v(in1,ac2) v(ac2)\n.end\n",
    );
    assert!(text.starts_with("time,\"v(in1,ac2)\",v(ac2)\n"), "{text}");
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
    assert_eq!(header, ["time", "v(in1,ac2)", "v(ac2)"]);
    let mut n = 0;
    for rec in r.records() {
        let rec = rec.unwrap();
        assert_eq!(rec.len(), header.len());
        // v(in1) − v(ac2) = 1 V, the divider's half; within 1e-8 V: the
        // operating point's gmin (1e-12 S at each node) moves the t = 0 row
        // by 5e-10 V.
        assert!((rec[1].parse::<f64>().unwrap() - 1.0).abs() < 1e-8, "{rec:?}");
        n += 1;
    }
    assert_eq!(n, 6);
}

/// Every output time of a 0.1 ms grid is the decimal k·10⁻⁴ (what the
/// parser reads from "k e-4"), written in its shortest form: `0.0525`,
/// never `0.052500000000000005`; and every row is there.
#[test]
fn output_times_are_the_decimal_multiples_of_the_step() {
    let text = run_deck(
        "times",
        "RC\nV1 a 0 PULSE(0 1 0 0.5m 0.5m 0 1m)\nR1 a b 1k\nC1 b 0 1u\n.tran 0.1m 60m\n.print tran v(b)\n.end\n",
    );
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let mut k = 0u64;
    for rec in r.records() {
        let rec = rec.unwrap();
        let want: f64 = format!("{k}e-4").parse().unwrap();
        assert_eq!(rec[0].parse::<f64>().unwrap(), want, "row {k}: {}", &rec[0]);
        assert!(rec[0].len() <= 7, "row {k}: '{}' is not the short decimal", &rec[0]);
        assert!(!rec[1].starts_with("-0") || rec[1].parse::<f64>().unwrap() != 0.0);
        k += 1;
    }
    assert_eq!(k, 601, "every row from 0 to 60 ms");
    assert!(text.contains("\n0.0525,"), "the 525th row");
}
