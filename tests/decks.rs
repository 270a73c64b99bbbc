//! Every example deck under `netlists/` elaborates, passes the structural
//! checks, builds, and runs its first 100 output steps without error.

use rcfsim::core::record::NullSink;
use rcfsim::lib::Registry;
use rcfsim::run::{prepare, Overrides};
use std::path::{Path, PathBuf};

fn decks(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            decks(&p, out);
        } else if p.extension().is_some_and(|e| e == "cir") {
            out.push(p);
        }
    }
}

#[test]
fn every_example_deck_checks_and_starts() {
    let mut all = Vec::new();
    decks(&Path::new(env!("CARGO_MANIFEST_DIR")).join("netlists"), &mut all);
    all.sort();
    assert!(all.len() >= 14, "{} decks", all.len());
    for deck in all {
        let mut p = prepare(&deck, &Overrides::default(), &Registry::builtin())
            .unwrap_or_else(|f| panic!("{}: {}", deck.display(), f.message()));
        if let Some((mut spec, _)) = p.deck.analyses.tran.clone() {
            spec.stop = spec.stop.min(100.0 * spec.step);
            p.sim
                .tran(&spec, &p.columns, &mut NullSink)
                .unwrap_or_else(|e| panic!("{}: {e}", deck.display()));
        }
    }
}
