//! Per-step cost at a fixed step: an RC ladder and a 2-D RC mesh (10 Ω
//! between neighbours, 1 pF to ground), 1k to 100k unknowns, with the
//! factorisation reused ("factored once") and redone every step
//! ("refactored"); and the dense against the sparse LU on small systems.
//!
//! The time of one step is measured as the difference of two runs of `2m`
//! and `m` steps, so the operating point and the start-up factorisations
//! cancel.
//!
//! `bus/1ms`: the flagship deck (`netlists/series_hybrid_bus.cir`, 570 s
//! of CBD14) at a 1 ms step, the whole transient without output (results
//! to a `NullSink`), each run on a freshly prepared simulator;
//! `bus/1ms_rows_10ms` the same steps with the deck's 10 ms rows.
//!
//! Run: `cargo bench --bench step` (figures in docs/performance.md).

use criterion::{criterion_group, criterion_main, BatchSize, BenchmarkId, Criterion};
use rcfsim::core::prelude::*;
use rcfsim::lib::electrical::basic::*;
use rcfsim::lib::electrical::sources::*;
use rcfsim::lib::Registry;
use rcfsim::run::{prepare, Overrides};
use std::time::{Duration, Instant};

const H: f64 = 1e-10;

fn source() -> VoltageSource {
    VoltageSource::new(
        "V1",
        Waveform::Sin {
            vo: 0.0,
            va: 1.0,
            freq: 1e8,
            td: 0.0,
            theta: 0.0,
            phase: 0.0,
        },
    )
    .unwrap()
}

/// RC ladder with `n` nodes after the source node.
pub fn ladder(n: usize) -> Circuit {
    let mut c = Circuit::new();
    c.add(source(), &["n0", "0"]).unwrap();
    for k in 1..=n {
        let (a, b) = (format!("n{}", k - 1), format!("n{k}"));
        c.add(Resistor::new(&format!("R{k}"), 10.0).unwrap(), &[&a, &b])
            .unwrap();
        c.add(Capacitor::new(&format!("C{k}"), 1e-12, None).unwrap(), &[&b, "0"])
            .unwrap();
    }
    c
}

/// `side × side` RC mesh, driven through 10 Ω at one corner.
pub fn mesh(side: usize) -> Circuit {
    let mut c = Circuit::new();
    let node = |i: usize, j: usize| format!("m{i}_{j}");
    c.add(source(), &["src", "0"]).unwrap();
    c.add(Resistor::new("Rsrc", 10.0).unwrap(), &["src", &node(0, 0)])
        .unwrap();
    for i in 0..side {
        for j in 0..side {
            let here = node(i, j);
            c.add(
                Capacitor::new(&format!("C{i}_{j}"), 1e-12, None).unwrap(),
                &[&here, "0"],
            )
            .unwrap();
            if i + 1 < side {
                c.add(
                    Resistor::new(&format!("Rv{i}_{j}"), 10.0).unwrap(),
                    &[&here, &node(i + 1, j)],
                )
                .unwrap();
            }
            if j + 1 < side {
                c.add(
                    Resistor::new(&format!("Rh{i}_{j}"), 10.0).unwrap(),
                    &[&here, &node(i, j + 1)],
                )
                .unwrap();
            }
        }
    }
    c
}

fn sim(c: Circuit, refactor: bool, solver: SolverKind) -> (Simulator, Vec<Column>) {
    let s = c
        .build(Options {
            always_refactor: refactor,
            solver,
            ..Options::default()
        })
        .unwrap();
    let cols = vec![s.all_node_columns().remove(0)];
    (s, cols)
}

fn run(s: &mut Simulator, cols: &[Column], steps: u64) -> Duration {
    let t = Instant::now();
    s.tran(&TranSpec::fixed(H, H * steps as f64), cols, &mut NullSink)
        .unwrap();
    t.elapsed()
}

/// Time of `iters` steady steps: the difference of runs of `2m` and `m`
/// steps (`m ≥ 50`, 5 above 50k unknowns, so the operating point and start-up factorisations,
/// common to both, cancel and their jitter stays small against `m` steps),
/// scaled to `iters`.
fn per_step(s: &mut Simulator, cols: &[Column], iters: u64) -> Duration {
    // Fewer steps where one step is long (the refactored 100k mesh).
    let m = iters.max(if s.summary().unknowns > 50_000 { 5 } else { 50 });
    let short = run(s, cols, m);
    let long = run(s, cols, 2 * m);
    long.saturating_sub(short).mul_f64(iters as f64 / m as f64)
}

/// (kind, unknowns, builder).
type Case = (&'static str, usize, fn() -> Circuit);

fn bench_circuits(c: &mut Criterion) {
    let cases: Vec<Case> = vec![
        ("ladder", 1_000, || ladder(1_000)),
        ("ladder", 10_000, || ladder(10_000)),
        ("ladder", 100_000, || ladder(100_000)),
        ("mesh", 1_024, || mesh(32)),
        ("mesh", 10_000, || mesh(100)),
        ("mesh", 99_856, || mesh(316)),
    ];
    for (kind, n, build) in &cases {
        for refactor in [false, true] {
            let name = format!("{kind}/{}", if refactor { "refactored" } else { "factored-once" });
            let mut g = c.benchmark_group(name);
            g.sample_size(10);
            g.measurement_time(Duration::from_secs(if *n > 50_000 { 20 } else { 5 }));
            g.warm_up_time(Duration::from_millis(500));
            let (mut s, cols) = sim(build(), refactor, SolverKind::Sparse);
            g.bench_function(BenchmarkId::from_parameter(n), |b| {
                b.iter_custom(|iters| per_step(&mut s, &cols, iters))
            });
            g.finish();
        }
    }
}

fn bench_dense_vs_sparse(c: &mut Criterion) {
    let mut g = c.benchmark_group("linear_solvers");
    g.sample_size(20);
    g.measurement_time(Duration::from_secs(2));
    g.warm_up_time(Duration::from_millis(300));
    for n in [1usize, 2, 4, 8, 16, 24, 32, 64] {
        for (label, kind) in [("dense", SolverKind::Dense), ("sparse", SolverKind::Sparse)] {
            let (mut s, cols) = sim(ladder(n), true, kind);
            g.bench_function(BenchmarkId::new(label, n), |b| {
                b.iter_custom(|iters| per_step(&mut s, &cols, iters))
            });
        }
    }
    g.finish();
}

fn bench_bus(c: &mut Criterion) {
    let deck = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("netlists/series_hybrid_bus.cir");
    let registry = Registry::builtin();
    let mut g = c.benchmark_group("bus");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(40));
    g.warm_up_time(Duration::from_millis(100));
    // 1 ms steps with rows every 1 ms (`--step 1m`), and with the deck's
    // rows every 10 ms (`--tmax 1m`).
    for (name, ov) in [
        (
            "1ms",
            Overrides {
                step: Some(1e-3),
                quiet: true,
                ..Overrides::default()
            },
        ),
        (
            "1ms_rows_10ms",
            Overrides {
                tmax: Some(1e-3),
                quiet: true,
                ..Overrides::default()
            },
        ),
    ] {
        g.bench_function(name, |b| {
            b.iter_batched(
                || prepare(&deck, &ov, &registry).unwrap_or_else(|f| panic!("{}", f.message())),
                |mut p| {
                    let (spec, _) = p.deck.analyses.tran.clone().expect("a .tran");
                    p.sim.tran(&spec, &p.columns, &mut NullSink).unwrap()
                },
                BatchSize::PerIteration,
            )
        });
    }
    g.finish();
}

criterion_group!(benches, bench_dense_vs_sparse, bench_circuits, bench_bus);
criterion_main!(benches);
