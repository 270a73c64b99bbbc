//! Cross-check against ngspice: every deck in `netlists/spice/` runs
//! through both, and the waveforms are compared on the print grid. For
//! equal method and step (ngspice's largest step is set to TSTEP), the
//! largest difference of each signal must stay within 1e-3 of its range.
//! ngspice's own time points are interpolated onto rcfsim's grid by a
//! monotone cubic (Fritsch–Carlson), third-order where the waveform is
//! smooth and free of overshoot at its corners (ngspice 39's
//! `.options interp` labels its interpolated rows with shifted times, so it
//! is not used; linear interpolation alone adds up to 1e-3 of the range on
//! the fast modes of the RC ladder).
//!
//! ngspice is installed by `.ci/run`. Without it the test fails, unless
//! `RCFSIM_SKIP_NGSPICE=1` says to skip it on purpose.

use rcfsim::core::record::MemorySink;
use rcfsim::lib::Registry;
use rcfsim::run::{prepare, Overrides};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The tolerance of the issue: 1e-3 of each signal's range.
const REL_TOL: f64 = 1e-3;

fn decks() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("netlists/spice");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "cir"))
        .collect();
    v.sort();
    v
}

/// ngspice's copy of a deck: `.print` lines dropped, `.tran` given TMAX =
/// TSTEP, results written with `wrdata`.
fn ngspice_deck(text: &str, items: &[String], out: &Path) -> String {
    let mut lines = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let l = line.trim().to_ascii_lowercase();
        if k > 0 && (l.starts_with(".print") || l == ".end") {
            continue;
        }
        if k > 0 && l.starts_with(".tran") {
            let w: Vec<&str> = line.split_whitespace().collect();
            let uic = w.iter().any(|x| x.eq_ignore_ascii_case("uic"));
            lines.push(format!(
                "{} {} {} 0 {}{}",
                w[0],
                w[1],
                w[2],
                w[1],
                if uic { " uic" } else { "" }
            ));
            continue;
        }
        lines.push(line.to_string());
    }
    lines.push(".control".into());
    lines.push("set wr_singlescale".into());
    lines.push("set wr_vecnames".into());
    lines.push("run".into());
    lines.push(format!("wrdata {} {}", out.display(), items.join(" ")));
    lines.push("quit".into());
    lines.push(".endc".into());
    lines.push(".end".into());
    lines.join("\n") + "\n"
}

/// Fritsch–Carlson slopes of a monotone piecewise-cubic interpolant.
fn pchip_slopes(t: &[f64], y: &[f64]) -> Vec<f64> {
    let n = t.len();
    let d: Vec<f64> = (0..n.saturating_sub(1))
        .map(|k| (y[k + 1] - y[k]) / (t[k + 1] - t[k]))
        .collect();
    let mut m = vec![0.0; n];
    if n < 2 {
        return m;
    }
    m[0] = d[0];
    m[n - 1] = d[n - 2];
    for k in 1..n - 1 {
        if d[k - 1] * d[k] > 0.0 {
            let (h0, h1) = (t[k] - t[k - 1], t[k + 1] - t[k]);
            let (w1, w2) = (2.0 * h1 + h0, h1 + 2.0 * h0);
            m[k] = (w1 + w2) / (w1 / d[k - 1] + w2 / d[k]);
        }
    }
    m
}

/// The interpolant at `x` in `[t[k-1], t[k]]`.
fn pchip_eval(t: &[f64], y: &[f64], m: &[f64], k: usize, x: f64) -> f64 {
    let (t0, t1) = (t[k - 1], t[k]);
    let h = t1 - t0;
    let s = (x - t0) / h;
    let (h00, h10, h01, h11) = (
        (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s),
        s * (1.0 - s) * (1.0 - s),
        s * s * (3.0 - 2.0 * s),
        s * s * (s - 1.0),
    );
    h00 * y[k - 1] + h10 * h * m[k - 1] + h01 * y[k] + h11 * h * m[k]
}

fn read_wrdata(path: &Path) -> (Vec<f64>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut t = Vec::new();
    let mut cols: Vec<Vec<f64>> = Vec::new();
    for line in text.lines().skip(1) {
        let v: Vec<f64> = line.split_whitespace().map(|x| x.parse().unwrap()).collect();
        if v.is_empty() {
            continue;
        }
        if cols.is_empty() {
            cols = vec![Vec::new(); v.len() - 1];
        }
        t.push(v[0]);
        for (c, x) in cols.iter_mut().zip(&v[1..]) {
            c.push(*x);
        }
    }
    (t, cols)
}

#[test]
fn every_spice_deck_matches_ngspice() {
    if Command::new("ngspice").arg("--version").output().is_err() {
        if std::env::var("RCFSIM_SKIP_NGSPICE").is_ok_and(|v| v == "1") {
            eprintln!("ngspice not installed: skipped on request (RCFSIM_SKIP_NGSPICE=1)");
            return;
        }
        panic!("ngspice is not installed (apt-get install -y ngspice; .ci/run does it)");
    }
    let tmp = std::env::temp_dir().join(format!("rcfsim-ngspice-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let mut failures = Vec::new();
    let all = decks();
    assert!(
        all.len() >= 8,
        "expected the SPICE decks in netlists/spice, found {}",
        all.len()
    );
    for deck in all {
        let name = deck.file_name().unwrap().to_string_lossy().to_string();
        let mut p = prepare(&deck, &Overrides::default(), &Registry::builtin())
            .unwrap_or_else(|f| panic!("{name}: {}", f.message()));
        let (spec, _) = p.deck.analyses.tran.clone().expect("cross-check decks have a .tran");
        let mut ours = MemorySink::default();
        p.sim
            .tran(&spec, &p.columns, &mut ours)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let items: Vec<String> = p.columns.iter().map(|c| c.name.clone()).collect();
        let out = tmp.join(format!("{name}.data"));
        let ng_deck = tmp.join(&name);
        let text = std::fs::read_to_string(&deck).unwrap();
        std::fs::write(&ng_deck, ngspice_deck(&text, &items, &out)).unwrap();
        let run = Command::new("ngspice")
            .arg("-b")
            .arg(&ng_deck)
            .current_dir(&tmp)
            .output()
            .unwrap();
        assert!(
            out.exists(),
            "{name}: ngspice wrote no data:\n{}\n{}",
            String::from_utf8_lossy(&run.stdout),
            String::from_utf8_lossy(&run.stderr)
        );
        let (tn, cols) = read_wrdata(&out);
        assert_eq!(cols.len(), items.len(), "{name}: columns");
        for (j, item) in items.iter().enumerate() {
            let mine = ours.column(item).unwrap();
            let theirs = &cols[j];
            let (lo, hi) = theirs
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
            let range = (hi - lo).max(1e-12);
            let slopes = pchip_slopes(&tn, theirs);
            let mut worst = (0.0f64, 0.0f64);
            let mut compared = 0;
            for (i, &t) in ours.time.iter().enumerate() {
                // ngspice's value at our grid time, linearly interpolated.
                let k = tn.partition_point(|&x| x < t);
                let v = if k < tn.len() && (tn[k] - t).abs() <= 1e-12 * spec.step {
                    theirs[k]
                } else if k == 0 || k == tn.len() {
                    continue;
                } else {
                    pchip_eval(&tn, theirs, &slopes, k, t)
                };
                compared += 1;
                let d = (mine[i] - v).abs();
                if d > worst.0 {
                    worst = (d, t);
                }
            }
            let rel = worst.0 / range;
            println!(
                "{name:<24} {item:<12} range {range:.4e}  max |diff| {:.3e} = {rel:.2e} of range \
                 at t = {:.4e} ({compared} points)",
                worst.0, worst.1
            );
            if compared + 2 < ours.time.len() {
                failures.push(format!(
                    "{name} {item}: only {compared} of {} grid times compared",
                    ours.time.len()
                ));
            }
            if rel > REL_TOL {
                failures.push(format!(
                    "{name} {item}: max difference {rel:.2e} of the range at t = {:e}",
                    worst.1
                ));
            }
        }
    }
    let _ = std::fs::remove_dir_all(&tmp);
    assert!(failures.is_empty(), "{failures:#?}");
}
