//! Reading a large deck costs a few allocations per element, not one per
//! word (issue 11, item 3): a counting global allocator watches parse and
//! elaborate of RC ladders of 2,000 and 4,000 sections, and the difference
//! per element added is held under a bound. Time is left to the benchmark
//! (`benches/netlist.rs`); this catches a per-token `String`, a per-node
//! `Vec` or a per-element `format!` coming back.

use rcfsim::lib::Registry;
use rcfsim_netlist::elaborate::elaborate;
use rcfsim_netlist::{parse_str, SourceMap};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::fmt::Write as _;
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

fn ladder_deck(n: usize) -> String {
    let mut s = String::from("rc ladder\nV1 n0 0 DC 1\n");
    for k in 1..=n {
        let _ = writeln!(s, "R{k} n{} n{k} 10\nC{k} n{k} 0 1p", k - 1);
    }
    s.push_str(".tran 1n 10n\n.end\n");
    s
}

/// Allocations of parse + elaborate of an `n`-section ladder (the deck's
/// text made beforehand).
fn allocations(n: usize, registry: &Registry) -> usize {
    let text = ladder_deck(n);
    let before = ALLOCS.load(Ordering::Relaxed);
    let mut map = SourceMap::new();
    let deck = parse_str("ladder.cir", text, &mut map).unwrap();
    let el = elaborate(&deck, &map, registry).unwrap_or_else(|e| panic!("{}", e.render(&map)));
    let count = ALLOCS.load(Ordering::Relaxed) - before;
    assert_eq!(el.circuit.component_count(), 2 * n + 1);
    count
}

#[test]
fn a_deck_costs_a_few_allocations_per_element() {
    COUNTED.with(|c| c.set(true));
    let registry = Registry::builtin();
    let (a, b) = (allocations(2_000, &registry), allocations(4_000, &registry));
    // Per element of the 4,000 added by the larger deck.
    let per_element = (b - a) as f64 / 4_000.0;
    // An element line is its argument list; a component its box, its name,
    // its positional values and resolved parameters (values, given flags),
    // and the growth of the circuit's tables: about 7, so one more String
    // or Vec per element fails.
    assert!(
        per_element <= 7.5,
        "{per_element:.2} allocations per element ({a} for 2,000 sections, {b} for 4,000)"
    );
    eprintln!("{per_element:.2} allocations per element");
}
