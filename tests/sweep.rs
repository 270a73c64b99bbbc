//! `.step` sweeps (issue 12, items 2 and 5): the full grid of nested
//! `.step` lines, each case a whole run with its parameters, written to a
//! file of its own exactly as `rcfsim run -p …` writes it, one row of the
//! results table each; the cases run on worker threads, and the files are
//! the same bytes whatever `--jobs` says.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_rcfsim");

/// An RC charge whose R and C are stepped (3 × 2 cases), measured: the
/// time to half the supply is r·c·ln 2.
const DECK: &str = "RC sweep\n.param r=1k\n.param c=1u\nV1 in 0 DC 1\nR1 in out {r}\nC1 out 0 {c}\n\
.ic v(out)=0\n.tran 10u 20m uic\n.print tran v(out)\n.step param r LIST 1k 2k 4k\n.step param c 1u 2u 1u\n\
.meas tran thalf WHEN v(out)=0.5\n.meas tran tau PARAM='thalf/ln(2)'\n.end\n";

fn rcfsim(dir: &Path, args: &[&str]) -> Output {
    Command::new(BIN).current_dir(dir).args(args).output().unwrap()
}

fn setup(deck: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sweep.cir");
    std::fs::write(&path, deck).unwrap();
    (dir, path)
}

#[test]
fn every_case_is_the_single_run_with_its_parameters() {
    let (dir, _) = setup(DECK);
    let o = rcfsim(dir.path(), &["run", "sweep.cir", "-o", "out.csv", "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    // The first .step varies slowest.
    let grid = [
        (1e3, 1e-6),
        (1e3, 2e-6),
        (2e3, 1e-6),
        (2e3, 2e-6),
        (4e3, 1e-6),
        (4e3, 2e-6),
    ];
    let single = DECK
        .replace(".step param r LIST 1k 2k 4k\n", "")
        .replace(".step param c 1u 2u 1u\n", "");
    std::fs::write(dir.path().join("single.cir"), single).unwrap();
    for (k, (r, c)) in grid.iter().enumerate() {
        let (pr, pc) = (format!("r={r}"), format!("c={c}"));
        let o = rcfsim(
            dir.path(),
            &["run", "single.cir", "-p", &pr, "-p", &pc, "-o", "one.csv", "--quiet"],
        );
        assert_eq!(o.status.code(), Some(0));
        let case = std::fs::read(dir.path().join(format!("out.case{}.csv", k + 1))).unwrap();
        assert!(
            case == std::fs::read(dir.path().join("one.csv")).unwrap(),
            "case {} differs from -p {pr} -p {pc}",
            k + 1
        );
    }
    // The results table: one row per case, the parameters, the status, the
    // measures; thalf = r·c·ln 2 to the 5e-5 of tests/meas.rs.
    let mut t = csv::Reader::from_path(dir.path().join("out.results.csv")).unwrap();
    let header: Vec<String> = t.headers().unwrap().iter().map(str::to_string).collect();
    assert_eq!(
        header,
        ["case", "r", "c", "status", "stop_time", "thalf", "tau", "error"]
    );
    let rows: Vec<csv::StringRecord> = t.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 6);
    for (k, row) in rows.iter().enumerate() {
        let f = |i: usize| row[i].parse::<f64>().unwrap();
        assert_eq!(row[0].parse::<usize>().unwrap(), k + 1);
        assert_eq!((f(1), f(2)), grid[k]);
        assert_eq!(&row[3], "ok");
        assert!(row[4].is_empty() && row[7].is_empty());
        let exact = grid[k].0 * grid[k].1 * 2f64.ln();
        assert!(
            (f(5) - exact).abs() < 5e-5 * exact,
            "case {}: {} vs {exact}",
            k + 1,
            f(5)
        );
    }
}

#[test]
fn one_worker_or_two_write_the_same_bytes() {
    let (dir, _) = setup(DECK);
    for (jobs, out) in [("1", "a.csv"), ("2", "b.csv")] {
        let o = rcfsim(dir.path(), &["run", "sweep.cir", "-o", out, "--jobs", jobs, "--quiet"]);
        assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    }
    for name in ["case1", "case2", "case3", "case4", "case5", "case6", "results"] {
        let a = std::fs::read(dir.path().join(format!("a.{name}.csv"))).unwrap();
        let b = std::fs::read(dir.path().join(format!("b.{name}.csv"))).unwrap();
        assert!(a == b, "{name} differs between --jobs 1 and --jobs 2");
    }
}

/// dec/oct/linear values, without -o: the table alone on standard output.
#[test]
fn log_and_linear_grids_and_the_table_on_standard_output() {
    let deck = DECK
        .replace(".step param r LIST 1k 2k 4k", ".step dec param r 1k 100k 1")
        .replace(".step param c 1u 2u 1u", ".step oct param c 1u 4u 2");
    let (dir, _) = setup(&deck);
    let o = rcfsim(dir.path(), &["run", "sweep.cir", "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let mut t = csv::Reader::from_reader(&o.stdout[..]);
    let rc: Vec<(f64, f64)> = t
        .records()
        .map(|r| {
            let r = r.unwrap();
            (r[1].parse().unwrap(), r[2].parse().unwrap())
        })
        .collect();
    // r: 1k, 10k, 100k (one a decade); c: 1u·2^(k/2) up to 4u (two an octave).
    assert_eq!(rc.len(), 3 * 5);
    let cs = [1e-6, 1e-6 * 2f64.sqrt(), 2e-6, 2e-6 * 2f64.sqrt(), 4e-6];
    for (k, (r, c)) in rc.iter().enumerate() {
        assert!((r / [1e3, 1e4, 1e5][k / 5] - 1.0).abs() < 1e-12, "{r}");
        assert!((c / cs[k % 5] - 1.0).abs() < 1e-12, "{c}");
    }
    assert!(
        std::fs::read_dir(dir.path()).unwrap().count() == 1,
        "waveform files without -o"
    );
}

/// A case that fails is reported in its row and does not stop the others;
/// the exit code says so. A negative resistance is a SPICE element, but
/// with C it makes v grow as e^(t/|RC|): non-finite within the run (exit 1).
#[test]
fn a_failing_case_is_a_row_not_the_end() {
    let deck = DECK.replace(".step param r LIST 1k 2k 4k", ".step param r LIST 1k -1 4k");
    let (dir, _) = setup(&deck);
    let o = rcfsim(dir.path(), &["run", "sweep.cir", "-o", "out.csv"]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.contains("error: case 3 (r=-1, c=0.000001): non-finite value"), "{e}");
    assert!(e.contains("2 of 6 cases failed (case 3, 4)"), "{e}");
    let mut t = csv::Reader::from_path(dir.path().join("out.results.csv")).unwrap();
    let status: Vec<String> = t.records().map(|r| r.unwrap()[3].to_string()).collect();
    assert_eq!(status, ["ok", "ok", "failed", "failed", "ok", "ok"]);
    assert!(dir.path().join("out.case5.csv").exists() && !dir.path().join("out.case3.csv").exists());
}

#[test]
fn a_stepped_parameter_is_not_also_an_override() {
    let (dir, _) = setup(DECK);
    let o = rcfsim(dir.path(), &["run", "sweep.cir", "-p", "r=3k"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("-p r: the parameter is stepped"));
}

/// `--step-param NAME=V1,V2,…` is a `.step LIST` nested inside the deck's:
/// the same table, byte for byte, as the deck with the line written in.
#[test]
fn a_command_line_step_is_a_nested_step_list() {
    let (dir, _) = setup(DECK);
    let without = DECK.replace(".step param c 1u 2u 1u\n", "");
    std::fs::write(dir.path().join("part.cir"), without).unwrap();
    let a = rcfsim(dir.path(), &["run", "sweep.cir", "--quiet"]);
    let b = rcfsim(dir.path(), &["run", "part.cir", "--step-param", "c=1u,2u", "--quiet"]);
    assert_eq!(b.status.code(), Some(0), "{}", String::from_utf8_lossy(&b.stderr));
    assert!(
        a.stdout == b.stdout,
        "{}\n{}",
        String::from_utf8_lossy(&a.stdout),
        String::from_utf8_lossy(&b.stdout)
    );
    let o = rcfsim(dir.path(), &["run", "part.cir", "--step-param", "cc=1u", "--quiet"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--step-param cc: the deck has no top-level .param 'cc'"));
}

/// The results table as Python's csv module reads it (what pandas and
/// polars users start from): one header, one row per case, every field
/// of a case that ran a float but status and error.
#[test]
fn pythons_csv_module_reads_the_table() {
    let (dir, _) = setup(DECK);
    let o = rcfsim(dir.path(), &["run", "sweep.cir", "-o", "out.csv", "--quiet"]);
    assert_eq!(o.status.code(), Some(0));
    let script = "import csv, sys\n\
                  rows = list(csv.reader(open(sys.argv[1], newline='')))\n\
                  head, body = rows[0], rows[1:]\n\
                  assert len(body) == 6 and all(len(r) == len(head) for r in body), rows\n\
                  for r in body:\n\
                  \x20   d = dict(zip(head, r))\n\
                  \x20   assert d['status'] == 'ok' and d['error'] == '' and d['stop_time'] == '', d\n\
                  \x20   [float(d[k]) for k in ('case', 'r', 'c', 'thalf', 'tau')]\n\
                  print(len(body))\n";
    let py = Command::new("python3")
        .arg("-c")
        .arg(script)
        .arg(dir.path().join("out.results.csv"))
        .output()
        .expect("python3 (installed by .ci/run)");
    assert!(py.status.success(), "{}", String::from_utf8_lossy(&py.stderr));
    assert_eq!(String::from_utf8_lossy(&py.stdout).trim(), "6");
}

/// A case a `.stop` ended is `stopped` in the table, with its instant:
/// r·c·ln 2 for the RC stopped at half its supply.
#[test]
fn stopped_cases_carry_their_stop_time() {
    let deck = DECK.replace(".end", ".stop when v(out) > 0.5\n.end");
    let (dir, _) = setup(&deck);
    let o = rcfsim(dir.path(), &["run", "sweep.cir", "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let mut t = csv::Reader::from_reader(&o.stdout[..]);
    for row in t.records() {
        let row = row.unwrap();
        let (r, c): (f64, f64) = (row[1].parse().unwrap(), row[2].parse().unwrap());
        assert_eq!(&row[3], "stopped");
        let stop: f64 = row[4].parse().unwrap();
        assert!((stop - r * c * 2f64.ln()).abs() < 1e-5 * r * c, "{r} {c}: {stop}");
    }
}
