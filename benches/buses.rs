//! The bus decks of `netlists/` (issue 14: each CBD14 run within 2 s at
//! the decks' own 10 ms step): the whole transient without output (results
//! to a `NullSink`, the `.meas` not taken), each run on a freshly prepared
//! simulator, so a figure is the run a user waits for less the writing.
//!
//! `bus_dynamic`: the bus with dynamic machines and power electronics
//! (`netlists/bus/series_hybrid_bus_dynamic.cir`, issue 15: CBD14 within
//! 30 s) at its own steps (truncation-error control up to 1 ms), likewise.
//!
//! Run: `cargo bench --bench buses` (figures in docs/performance.md).

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use rcfsim::core::prelude::*;
use rcfsim::lib::Registry;
use rcfsim::run::{prepare, Overrides};
use std::time::Duration;

/// The decks, relative to the workspace root.
const DECKS: [&str; 4] = [
    "netlists/series_hybrid_bus.cir",
    "netlists/bus/electric_bus.cir",
    "netlists/bus/conventional_bus.cir",
    "netlists/bus/parallel_hybrid_bus.cir",
];

fn bench_buses(c: &mut Criterion) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let registry = Registry::builtin();
    let ov = Overrides {
        quiet: true,
        ..Overrides::default()
    };
    let mut g = c.benchmark_group("bus_10ms");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(15));
    g.warm_up_time(Duration::from_millis(100));
    for deck in DECKS {
        bench_deck(&mut g, &root.join(deck), &ov, &registry);
    }
    g.finish();
    let mut g = c.benchmark_group("bus_dynamic");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(100));
    g.warm_up_time(Duration::from_millis(100));
    bench_deck(&mut g, &root.join(DYNAMIC), &ov, &registry);
    g.finish();
}

/// The dynamic bus, relative to the workspace root.
const DYNAMIC: &str = "netlists/bus/series_hybrid_bus_dynamic.cir";

/// One deck's whole transient, on a freshly prepared simulator per run.
fn bench_deck(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    path: &std::path::Path,
    ov: &Overrides,
    registry: &Registry,
) {
    if !path.exists() {
        return;
    }
    let name = path.file_stem().unwrap().to_string_lossy().into_owned();
    g.bench_function(name, |b| {
        b.iter_batched(
            || prepare(path, ov, registry).unwrap_or_else(|f| panic!("{}", f.message())),
            |mut p| {
                let (spec, _) = p.deck.analyses.tran.clone().expect("a .tran");
                p.sim.tran(&spec, &p.columns, &mut NullSink).unwrap()
            },
            BatchSize::PerIteration,
        )
    });
}

criterion_group!(benches, bench_buses);
criterion_main!(benches);
