//! Netlist scale (issue 11, item 3): an RC ladder deck of `n` sections
//! (`V1 n0 0 DC 1`, then `Rk n{k-1} n{k} 10` and `Ck n{k} 0 1p`, `.tran 1n
//! 10n`), generated in memory, read three ways:
//!
//! - `netlist/parse`: text to syntax tree (`parse_str`);
//! - `netlist/parse+elaborate`: and on to a `Circuit` (`elaborate`);
//! - `netlist/check`: all that `rcfsim check DECK` does, from the file
//!   (parse, elaborate, the structural checks, the simulator's build with
//!   its symbolic analysis, the output columns).
//!
//! Run: `cargo bench --bench netlist` (figures in docs/performance.md,
//! with the 200k-section deck timed by `/usr/bin/time`).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rcfsim::lib::Registry;
use rcfsim_netlist::elaborate::elaborate;
use rcfsim_netlist::{parse_str, SourceMap};
use std::fmt::Write as _;
use std::time::Duration;

/// The deck of issue 11: an `n`-section RC ladder.
pub fn ladder_deck(n: usize) -> String {
    let mut s = String::with_capacity(48 * n + 64);
    s.push_str("rc ladder\nV1 n0 0 DC 1\n");
    for k in 1..=n {
        let _ = writeln!(s, "R{k} n{} n{k} 10\nC{k} n{k} 0 1p", k - 1);
    }
    s.push_str(".tran 1n 10n\n.end\n");
    s
}

fn bench_netlist(c: &mut Criterion) {
    const N: usize = 20_000;
    let text = ladder_deck(N);
    let registry = Registry::builtin();
    let mut g = c.benchmark_group("netlist");
    g.sample_size(20);
    g.measurement_time(Duration::from_secs(5));
    g.warm_up_time(Duration::from_millis(500));
    // Elements per second: two per section.
    g.throughput(Throughput::Elements(2 * N as u64));
    g.bench_function(BenchmarkId::new("parse", N), |b| {
        b.iter(|| {
            let mut map = SourceMap::new();
            parse_str("ladder.cir", text.as_str(), &mut map).unwrap()
        })
    });
    g.bench_function(BenchmarkId::new("parse+elaborate", N), |b| {
        b.iter(|| {
            let mut map = SourceMap::new();
            let deck = parse_str("ladder.cir", text.as_str(), &mut map).unwrap();
            elaborate(&deck, &map, &registry).unwrap_or_else(|e| panic!("{}", e.render(&map)))
        })
    });
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ladder.cir");
    std::fs::write(&path, &text).unwrap();
    g.bench_function(BenchmarkId::new("check", N), |b| {
        b.iter(|| rcfsim::run::check(&path, &[], &registry).unwrap_or_else(|f| panic!("{}", f.message())))
    });
    g.finish();
}

criterion_group!(benches, bench_netlist);
criterion_main!(benches);
