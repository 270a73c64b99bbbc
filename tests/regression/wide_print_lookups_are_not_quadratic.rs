//! Guards the lookups of `.print` items by name: one per column, each a
//! linear search over the unknowns before, so a `.print` of every node of
//! a large circuit was quadratic (200,000 columns of a 200,000-node ladder:
//! 2 min 12 s in a release build, 5 s now). 30,000 columns of a
//! 30,000-node ladder, every node voltage and every resistor current, are
//! looked up (`rcfsim check`) well within the time the linear searches
//! alone took in a test build.

use rcfsim::lib::Registry;
use std::fmt::Write;
use std::time::{Duration, Instant};

#[test]
fn a_print_of_every_node_of_a_large_ladder_is_looked_up_quickly() {
    let n = 30_000;
    let mut deck = String::from("ladder printed whole\nV1 n0 0 1\n");
    for i in 0..n {
        let _ = writeln!(deck, "R{i} n{i} n{} 1\nC{i} n{} 0 1u", i + 1, i + 1);
    }
    deck.push_str(".tran 1u 10u\n.print tran");
    for i in (0..n).rev() {
        let _ = write!(deck, " v(N{}) i(r{i})", i + 1);
    }
    deck.push_str("\n.end\n");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ladder.cir");
    std::fs::write(&path, deck).unwrap();
    let start = Instant::now();
    let p = rcfsim::run::prepare(&path, &rcfsim::run::Overrides::default(), &Registry::builtin())
        .unwrap_or_else(|f| panic!("{}", f.message()));
    let took = start.elapsed();
    assert_eq!(p.columns.len(), 2 * n);
    assert_eq!(p.columns[0].name, format!("v(n{n})"));
    assert_eq!(p.columns[2 * n - 1].name, "i(r0)");
    assert!(took < Duration::from_secs(30), "{n} + {n} lookups took {took:?}");
}
