//! The fuzzer, bounded, in CI: a fixed number of mutants of the corpus
//! (`netlists/` and `tests/malformed/`) from a fixed seed, in process,
//! through the lexer, parser, expressions, elaboration, checks, build and
//! (for the accepted mutants of index a multiple of 4) a simulation cut to
//! ten output steps. No
//! mutant may panic. The long runs are `rcfsim-fuzz run` (docs/fuzzing.md).
//!
//! `RCFSIM_FUZZ_ITERS` and `RCFSIM_FUZZ_SEED` change the count and the
//! seed. The inputs depend on the corpus too: a deck added to
//! `tests/malformed/` changes them (reproduce one with `rcfsim-fuzz show`).

use rcfsim_fuzz::mutate::Dictionary;
use rcfsim_fuzz::target::{self, Settings, Stage};
use rcfsim_fuzz::{generate, Corpus, DEFAULT_DIRS};
use rcfsim_lib::Registry;
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

const ITERS: u64 = 8_000;
const SEED: u64 = 20_260_520;
/// Stack of the thread the mutants run on: the test build is unoptimised
/// (its frames are several times those of the release build the
/// `rcfsim-fuzz` runs and `rcfsim` use, at 8 MiB). A stack overflow aborts
/// the test process without naming the input:
/// `rcfsim-fuzz run --seed 20260520 --iters 8000 --sim-every 4 --sim-steps 10`
/// runs the same inputs with the same settings and names it.
const STACK: usize = 64 << 20;
/// One mutant running longer than this is a hang: the test fails naming it
/// (the thread stuck in it ends with the test process).
const HANG: Duration = Duration::from_secs(120);

fn env_u64(name: &str, default: u64) -> u64 {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

thread_local! {
    static LAST_PANIC: RefCell<Option<String>> = const { RefCell::new(None) };
}

struct Report {
    stages: BTreeMap<Stage, u64>,
    stage_time: BTreeMap<Stage, Duration>,
    gen_time: Duration,
    panics: Vec<String>,
    slowest: Vec<(Duration, u64, String)>,
    total: Duration,
}

/// The input being run (`u64::MAX` between inputs).
type Current = Arc<AtomicU64>;

fn fuzz(corpus: &Corpus, seed: u64, iters: u64, current: &Current) -> Report {
    let registry = Registry::builtin();
    let dict = Dictionary::new(&registry);
    let mut report = Report {
        stages: BTreeMap::new(),
        stage_time: BTreeMap::new(),
        gen_time: Duration::ZERO,
        panics: Vec::new(),
        slowest: Vec::new(),
        total: Duration::ZERO,
    };
    let started = Instant::now();
    for i in 0..iters {
        let g0 = Instant::now();
        let input = generate(corpus, &dict, seed, i);
        report.gen_time += g0.elapsed();
        let origin = &corpus.seeds[input.seed];
        let settings = Settings {
            simulate: i % 4 == 0,
            sim_steps: 10,
        };
        let t0 = Instant::now();
        current.store(i, Ordering::SeqCst);
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            target::run(&input.text, &origin.path, &registry, settings)
        }));
        let took = t0.elapsed();
        current.store(u64::MAX, Ordering::SeqCst);
        let what = format!("{} ({})", origin.rel.display(), input.mutations.join(", "));
        match r {
            Ok(o) => {
                *report.stages.entry(o.stage).or_default() += 1;
                *report.stage_time.entry(o.stage).or_default() += took;
            }
            Err(_) => {
                let m = LAST_PANIC.with(|p| p.borrow_mut().take()).unwrap_or_default();
                report.panics.push(format!(
                    "input {i}: {what}: {m}\n  reproduce: cargo run --release -p rcfsim-fuzz -- show --seed {seed} \
                     --index {i} -o mutant.cir && rcfsim-fuzz exec mutant.cir --as {}",
                    origin.rel.display()
                ));
            }
        }
        report.slowest.push((took, i, what));
        if report.slowest.len() > 40 {
            report.slowest.sort_by_key(|s| std::cmp::Reverse(s.0));
            report.slowest.truncate(5);
        }
    }
    report.total = started.elapsed();
    report.slowest.sort_by_key(|s| std::cmp::Reverse(s.0));
    report.slowest.truncate(5);
    report
}

#[test]
fn mutants_of_the_corpus_never_panic() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join("..");
    let dirs: Vec<PathBuf> = DEFAULT_DIRS.iter().map(PathBuf::from).collect();
    let corpus = Corpus::load(&root, &dirs).expect("read the corpus");
    assert!(corpus.seeds.len() > 100, "only {} corpus files", corpus.seeds.len());
    let seed = env_u64("RCFSIM_FUZZ_SEED", SEED);
    let iters = env_u64("RCFSIM_FUZZ_ITERS", ITERS);
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(|info| {
        let loc = info
            .location()
            .map_or("?".into(), |l| format!("{}:{}", l.file(), l.line()));
        let p = info.payload();
        let msg = p
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| p.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        LAST_PANIC.with(|l| *l.borrow_mut() = Some(format!("panicked at {loc}: {msg}")));
    }));
    let current: Current = Arc::new(AtomicU64::new(u64::MAX));
    let watched = Arc::clone(&current);
    let handle = std::thread::Builder::new()
        .name("fuzz".into())
        .stack_size(STACK)
        .spawn(move || fuzz(&corpus, seed, iters, &watched))
        .expect("spawn");
    // A watchdog: an input that does not end fails the test instead of
    // hanging CI.
    let (mut last, mut since) = (u64::MAX, Instant::now());
    while !handle.is_finished() {
        std::thread::sleep(Duration::from_millis(100));
        let now = current.load(Ordering::SeqCst);
        if now != last {
            (last, since) = (now, Instant::now());
        } else if now != u64::MAX && since.elapsed() > HANG {
            std::panic::set_hook(previous);
            panic!(
                "input {now} of seed {seed} has run for {} s: a hang (reproduce: cargo run --release -p \
                 rcfsim-fuzz -- show --seed {seed} --index {now})",
                HANG.as_secs()
            );
        }
    }
    let report = handle.join();
    std::panic::set_hook(previous);
    let report = report.expect("the fuzz thread");
    eprintln!(
        "{iters} mutants of seed {seed} in {:.1} s: {:?}",
        report.total.as_secs_f64(),
        report.stages
    );
    eprintln!("generation {:?}, by stage {:?}", report.gen_time, report.stage_time);
    for (t, i, what) in &report.slowest {
        eprintln!("  slowest: input {i}, {:.0} ms: {what}", t.as_secs_f64() * 1e3);
    }
    // Most mutants are rejected, but a fair share gets through to the
    // simulator: the mutations keep enough of the language.
    let accepted: u64 = report
        .stages
        .iter()
        .filter(|(s, _)| **s >= Stage::Accepted)
        .map(|(_, n)| n)
        .sum();
    assert!(accepted * 50 > iters, "only {accepted} of {iters} mutants accepted");
    assert!(
        report.panics.is_empty(),
        "{} of {iters} mutants panicked:\n{}",
        report.panics.len(),
        report.panics.join("\n")
    );
}
