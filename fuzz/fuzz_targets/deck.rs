//! libFuzzer target: the bytes as a deck (lossy UTF-8) through the same
//! layers as the stable fuzzer (`rcfsim_fuzz::target::run`): lexer,
//! parser, expressions, elaboration, checks, build and a simulation cut to
//! ten output steps. The deck is read as if it were
//! `netlists/bus/libfuzzer.cir`, so that the includes and data files of
//! the corpus decks resolve. Run from the repository root (see
//! docs/fuzzing.md).
#![no_main]

use libfuzzer_sys::fuzz_target;
use rcfsim_fuzz::target::{self, Settings};
use rcfsim_lib::Registry;
use std::path::PathBuf;
use std::sync::OnceLock;

fn registry() -> &'static Registry {
    static R: OnceLock<Registry> = OnceLock::new();
    R.get_or_init(Registry::builtin)
}

fn deck_path() -> &'static PathBuf {
    static P: OnceLock<PathBuf> = OnceLock::new();
    P.get_or_init(|| {
        let here = std::env::current_dir().unwrap_or_default();
        here.join("netlists").join("bus").join("libfuzzer.cir")
    })
}

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let settings = Settings {
        simulate: true,
        sim_steps: 10,
    };
    let _ = target::run(&text, deck_path(), registry(), settings);
});
