//! The parallel sweep's speed-up (issue 12): a 16-case study of the bus
//! (4 battery sizes × 4 SOC gains, CBD14 at its 10 ms step) run by the
//! release binary with `--jobs 1` and `--jobs 2`, interleaved, three times
//! each; prints the wall times and their ratio (docs/performance.md).
//!
//!     cargo bench --bench sweep_jobs
//!
//! A harness of its own rather than criterion: one sample is a minute of
//! wall time, and the number wanted is a ratio of two wall times.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().expect("a temporary directory");
    let deck = dir.path().join("sweep16.cir");
    let bus = root.join("netlists/bus");
    std::fs::write(
        &deck,
        format!(
            "16 cases of the bus\nAcyc vref timetable file=\"{}\" x=time_s y=speed_mps\n.include {}\n\
             .options method=gear2\n.tran 0.01 570\n.print tran veh.distance eng.fuel bat.soc\n\
             .step param np LIST 3 4 5 8\n.step param k_soc LIST 250e3 500e3 750e3 1e6\n\
             .meas tran fuel_l MAX eng.fuel\n.end\n",
            bus.join("../data/cbd14_0p1s.csv").display(),
            bus.join("powertrain.inc").display()
        ),
    )
    .expect("write the deck");
    let bin = env!("CARGO_BIN_EXE_rcfsim");
    let mut times = [Vec::new(), Vec::new()];
    for _ in 0..3 {
        for (k, jobs) in ["1", "2"].iter().enumerate() {
            let out = dir.path().join(format!("j{jobs}.csv"));
            let t0 = Instant::now();
            let o = Command::new(bin)
                .arg("run")
                .arg(&deck)
                .args(["--jobs", jobs, "--quiet", "-o"])
                .arg(&out)
                .output()
                .expect("run rcfsim");
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            times[k].push(t0.elapsed().as_secs_f64());
        }
    }
    let best = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    let (one, two) = (best(&times[0]), best(&times[1]));
    println!(
        "16-case bus sweep: --jobs 1 {:?} s, --jobs 2 {:?} s",
        times[0], times[1]
    );
    println!("best: {one:.2} s / {two:.2} s = {:.2}x", one / two);
}
