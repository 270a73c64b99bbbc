//! The hot loop allocates nothing: a counting global allocator watches
//! 1,000 fixed steps of an RC ladder after warm-up, factored once and
//! refactored every step, and 20 s of the bus on CBD14 (and of its
//! ultracapacitor variant, and 1.3 s of the FOC drive).

use rcfsim::core::prelude::*;
use rcfsim::lib::electrical::basic::*;
use rcfsim::lib::electrical::sources::*;
use rcfsim::ColumnByName;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Set on the thread under test: only its allocations are counted. The
    /// test harness's main thread, waiting for the result, sets up its
    /// channel's context (an allocation) at a moment that may fall inside
    /// the window counted.
    static COUNTED: Cell<bool> = const { Cell::new(false) };
}

fn count() {
    if COUNTED.with(Cell::get) {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Reads the allocation counter at two output rows; nothing else.
struct Probe {
    rows: usize,
    at: [usize; 2],
    marks: [usize; 2],
    last: f64,
}

impl Sink for Probe {
    fn begin(&mut self, _c: &[Column]) -> Result<(), SimError> {
        Ok(())
    }
    fn row(&mut self, _t: f64, v: &[f64]) -> Result<(), SimError> {
        self.rows += 1;
        for k in 0..2 {
            if self.rows == self.at[k] {
                self.marks[k] = ALLOCS.load(Ordering::Relaxed);
            }
        }
        self.last = v[0];
        Ok(())
    }
}

fn ladder(n: usize, method: Method, solver: SolverKind) -> Simulator {
    ladder_with(n, method, solver, false)
}

fn ladder_with(n: usize, method: Method, solver: SolverKind, always_refactor: bool) -> Simulator {
    let mut c = Circuit::new();
    let w = Waveform::Sin {
        vo: 0.0,
        va: 1.0,
        freq: 1e4,
        td: 0.0,
        theta: 0.0,
        phase: 0.0,
    };
    c.add(VoltageSource::new("V1", w).unwrap(), &["n0", "0"]).unwrap();
    for k in 1..=n {
        let (a, b) = (format!("n{}", k - 1), format!("n{k}"));
        c.add(Resistor::new(&format!("R{k}"), 10.0).unwrap(), &[&a, &b])
            .unwrap();
        c.add(Capacitor::new(&format!("C{k}"), 1e-9, None).unwrap(), &[&b, "0"])
            .unwrap();
    }
    c.build(Options {
        method,
        solver,
        always_refactor,
        ..Options::default()
    })
    .unwrap()
}

/// Run 1,200 steps of 10 ns and count the allocations between output rows
/// 101 and 1,101: after a warm-up of 100 steps (the start-up BE step, the
/// first factorisations), over 1,000 steps.
fn allocations_in_1000_steps_after_warm_up(sim: &mut Simulator, cols: &[Column]) -> usize {
    let mut p = Probe {
        rows: 0,
        at: [101, 1101],
        marks: [0; 2],
        last: 0.0,
    };
    sim.tran(&TranSpec::fixed(1e-8, 1.2e-5), cols, &mut p).unwrap();
    assert!(p.last.is_finite() && p.rows == 1201, "{} rows, last {}", p.rows, p.last);
    p.marks[1] - p.marks[0]
}

#[test]
fn thousand_fixed_steps_after_warm_up_allocate_nothing() {
    COUNTED.with(|c| c.set(true));
    for method in Method::ALL {
        for solver in [SolverKind::Sparse, SolverKind::Dense] {
            let n = if solver == SolverKind::Dense { 10 } else { 500 };
            let mut sim = ladder(n, method, solver);
            let cols = vec![sim.column(&format!("v(n{n})")).unwrap(), sim.column("c1.i").unwrap()];
            let allocs = allocations_in_1000_steps_after_warm_up(&mut sim, &cols);
            println!(
                "{method} {solver:?}: {allocs} allocations in 1000 steps, {} factorisations",
                sim.stats().factorizations
            );
            assert_eq!(allocs, 0, "{method} {solver:?}: the step loop allocated");
            // Linear circuit at a fixed step: factored for the start-up BE
            // step and once for the method, then only solves.
            assert!(sim.stats().factorizations <= 3, "{:?}", sim.stats());
        }
    }
    thousand_refactored_steps_after_warm_up_allocate_nothing();
    the_bus_drive_cycle_allocates_nothing_per_step();
}

/// The refactoring path (every nonlinear circuit takes it every Newton
/// iteration): with a numeric factorisation forced every step, the
/// fixed-order refactorisation and its solves allocate nothing either.
/// (Called from the test above, on the one thread counted.)
fn thousand_refactored_steps_after_warm_up_allocate_nothing() {
    for solver in [SolverKind::Sparse, SolverKind::Dense] {
        let n = if solver == SolverKind::Dense { 10 } else { 500 };
        let mut sim = ladder_with(n, Method::Gear2, solver, true);
        let cols = vec![sim.column(&format!("v(n{n})")).unwrap()];
        let allocs = allocations_in_1000_steps_after_warm_up(&mut sim, &cols);
        assert_eq!(allocs, 0, "{solver:?}: the refactoring step loop allocated");
        assert!(
            sim.stats().factorizations >= 1200,
            "refactored every step: {:?}",
            sim.stats()
        );
    }
}

/// The flagship, nonlinear in every component (maps, tyres, limits, the
/// battery's direction events, the chord iterations of its
/// `jacobian=reuse`): 20 s of CBD14 after a 5 s warm-up allocate nothing;
/// so do its ultracapacitor variant (the bank, the half bridge, the power
/// split), the FOC drive (`foc` on the PMSM) and the dynamic bus (adaptive
/// steps), after their warm-ups.
/// (Called from the test above, for the reason given there.)
fn the_bus_drive_cycle_allocates_nothing_per_step() {
    deck_allocates_nothing("netlists/series_hybrid_bus.cir", Some(30.0), [501, 2501], 3001);
    deck_allocates_nothing("netlists/bus/series_hybrid_bus_ucap.cir", Some(30.0), [501, 2501], 3001);
    // 1.5 s at 0.2 ms: 0.1 s of warm-up, then 1.3 s counted.
    deck_allocates_nothing("netlists/machines/pmsm_foc_step.cir", None, [501, 7001], 7501);
    // The dynamic bus (both machines under FOC with inverter losses, the
    // converter's loops) on truncation-error control: 25 s of CBD14 counted,
    // the first acceleration and braking among them.
    deck_allocates_nothing(
        "netlists/bus/series_hybrid_bus_dynamic.cir",
        Some(40.0),
        [501, 3001],
        4001,
    );
}

/// No allocation between output rows `at[0]` and `at[1]` of `deck` (run to
/// `stop`, giving `rows` rows).
fn deck_allocates_nothing(deck: &str, stop: Option<f64>, at: [usize; 2], rows: usize) {
    use rcfsim::lib::Registry;
    use rcfsim::run::{prepare, Overrides};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(deck);
    let ov = Overrides {
        stop,
        quiet: true,
        ..Overrides::default()
    };
    let mut p = prepare(&path, &ov, &Registry::builtin()).unwrap_or_else(|f| panic!("{}", f.message()));
    let (spec, _) = p.deck.analyses.tran.clone().unwrap();
    let mut probe = Probe {
        rows: 0,
        at,
        marks: [0; 2],
        last: 0.0,
    };
    p.sim.tran(&spec, &p.columns, &mut probe).unwrap();
    assert_eq!(probe.rows, rows, "{deck}: rows");
    let allocs = probe.marks[1] - probe.marks[0];
    assert_eq!(allocs, 0, "{deck}: the step loop allocated");
}
