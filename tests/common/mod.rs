//! Shared test harness: run a circuit with every method and compare it
//! with an exact solution.
#![allow(dead_code)]

use rcfsim::core::prelude::*;
use rcfsim::core::sim::Stepping;
use rcfsim::ColumnByName;

/// An analytic fixture: a circuit, the probes to compare and their exact
/// values as functions of time.
pub struct Fixture {
    pub name: &'static str,
    pub build: fn() -> Circuit,
    pub probes: Vec<&'static str>,
    pub exact: Box<dyn Fn(f64) -> Vec<f64>>,
    pub tstop: f64,
    /// The coarsest step of the order study.
    pub h: f64,
    pub uic: bool,
}

/// Simulate `f` with `method` at fixed step `h`; returns (times, values per probe).
pub fn simulate(f: &Fixture, method: Method, h: f64, damping: bool) -> MemorySink {
    let opts = Options {
        method,
        damping,
        ..Options::default()
    };
    let mut sim = f.build_sim(opts);
    let cols: Vec<Column> = f.probes.iter().map(|p| sim.column(p).unwrap()).collect();
    let mut spec = TranSpec::fixed(h, f.tstop);
    spec.uic = f.uic;
    let mut sink = MemorySink::default();
    sim.tran(&spec, &cols, &mut sink).unwrap();
    sink
}

impl Fixture {
    pub fn build_sim(&self, opts: Options) -> Simulator {
        (self.build)().build(opts).unwrap()
    }
}

/// Max absolute error over all output points and probes, relative to the
/// largest exact magnitude.
pub fn max_error(f: &Fixture, sink: &MemorySink) -> f64 {
    let w = f.probes.len();
    let mut err = 0.0f64;
    let mut scale = 0.0f64;
    for (k, &t) in sink.time.iter().enumerate() {
        let ex = (f.exact)(t);
        for (got, want) in sink.data[k * w..(k + 1) * w].iter().zip(&ex) {
            err = err.max((got - want).abs());
            scale = scale.max(want.abs());
        }
    }
    err / scale
}

/// Errors at h, h/2, h/4 and the least-squares slope of log(error) against log(h).
pub fn observed_order(f: &Fixture, method: Method) -> (f64, [f64; 3]) {
    let hs = [f.h, f.h / 2.0, f.h / 4.0];
    let errs = hs.map(|h| max_error(f, &simulate(f, method, h, false)));
    let xs = hs.map(f64::ln);
    let ys = errs.map(f64::ln);
    let (mx, my) = (xs.iter().sum::<f64>() / 3.0, ys.iter().sum::<f64>() / 3.0);
    let num: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let den: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
    (num / den, errs)
}

/// Every method's observed order is its nominal one within ±0.1 (BE 1,
/// trapezoidal and Gear-2 2), the accuracy suite's bound.
pub fn assert_order_for_every_method(f: &Fixture) {
    for m in Method::ALL {
        let (p, errs) = observed_order(f, m);
        println!(
            "{m}: order {p:.3}, errors {:.2e} {:.2e} {:.2e}",
            errs[0], errs[1], errs[2]
        );
        assert!((p - m.order() as f64).abs() < 0.1, "{m}: order {p}");
    }
}

/// Run adaptively with `reltol`; returns the sink and the stats.
pub fn simulate_adaptive(f: &Fixture, method: Method, reltol: f64, out_step: f64, tmax: f64) -> (MemorySink, Stats) {
    let opts = Options {
        method,
        reltol,
        ..Options::default()
    };
    let mut sim = f.build_sim(opts);
    let cols: Vec<Column> = f.probes.iter().map(|p| sim.column(p).unwrap()).collect();
    let mut spec = TranSpec::adaptive(out_step, f.tstop, tmax);
    spec.uic = f.uic;
    assert_eq!(spec.stepping, Stepping::Adaptive);
    let mut sink = MemorySink::default();
    let st = sim.tran(&spec, &cols, &mut sink).unwrap();
    (sink, st)
}

/// Run the `.tran` of the deck at `deck` with the command line's
/// overrides `ov`, into memory; a failure panics naming the deck.
pub fn run_deck_with(deck: &std::path::Path, ov: &rcfsim::run::Overrides) -> MemorySink {
    let mut p = rcfsim::run::prepare(deck, ov, &rcfsim::lib::Registry::builtin())
        .unwrap_or_else(|f| panic!("{}: {}", deck.display(), f.message()));
    let (spec, _) = p.deck.analyses.tran.clone().expect("a .tran");
    let mut s = MemorySink::default();
    p.sim
        .tran(&spec, &p.columns, &mut s)
        .unwrap_or_else(|e| panic!("{}: {e}", deck.display()));
    s
}

/// [`run_deck_with`] for a deck named relative to the workspace root, as
/// it stands.
pub fn run_deck(path: &str) -> MemorySink {
    let deck = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    run_deck_with(&deck, &rcfsim::run::Overrides::default())
}
