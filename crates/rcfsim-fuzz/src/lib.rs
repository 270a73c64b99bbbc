//! # rcfsim-fuzz: a mutation fuzzer for decks, on the stable toolchain
//!
//! `cargo fuzz` needs libFuzzer's sanitizer coverage, a nightly compiler
//! flag; this crate is the fuzzer that CI and every developer can run with
//! the one stable toolchain. It takes the decks of the repository
//! ([`Corpus`]: every `*.cir` and `*.inc` under `netlists/` and
//! `tests/malformed/`), changes them ([`mutate`]: byte flips, token and line
//! edits, extreme numbers, deep nesting, splices from other decks, unicode,
//! very long lines …) and feeds each mutant through the lexer, the parser,
//! the expression evaluator, the elaborator, the structural checks, the
//! build of the simulator and, for a fraction of them, a short bounded
//! simulation ([`target`]). Bad input must come back as an error value; a
//! panic, a stack overflow, an allocation failure or a hang is a finding.
//!
//! Every input is a pure function of the seed, its index and the corpus
//! ([`generate`]): input 123456 of seed 7 is the same text on every machine
//! with the same corpus, so a finding is reproduced from two numbers, and
//! the command-line driver (`src/main.rs`, see `docs/fuzzing.md`) can run
//! worker processes over disjoint index ranges, restart one after a crash
//! and still say which input crashed it.

pub mod mutate;
pub mod target;

use std::path::{Path, PathBuf};

/// SplitMix64: small, fast, deterministic, good enough for mutation choices.
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }

    /// The generator of input `index` of run `seed`: independent streams.
    pub fn for_input(seed: u64, index: u64) -> Self {
        let mut r = Rng(seed ^ 0x6a09_e667_f3bc_c908);
        let a = r.next_u64();
        Rng(a ^ index.wrapping_mul(0x9e37_79b9_7f4a_7c15))
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `0..n` (`0` when `n` is 0).
    pub fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next_u64() % n as u64) as usize
        }
    }

    /// True with probability `1/n`.
    pub fn one_in(&mut self, n: usize) -> bool {
        self.below(n) == 0
    }

    /// One of `items` (which must not be empty).
    pub fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }

    /// A size spread over orders of magnitude: mostly small, sometimes up
    /// to `max` (log-uniform).
    pub fn size(&mut self, max: usize) -> usize {
        let bits = usize::BITS - max.max(1).leading_zeros();
        let b = self.below(bits as usize + 1);
        let top = (1usize << b).min(max.max(1));
        1 + self.below(top)
    }
}

/// One corpus file.
#[derive(Debug, Clone)]
pub struct Seed {
    /// Its path relative to the root the corpus was read from
    /// (`netlists/bus/acceleration.cir`).
    pub rel: PathBuf,
    /// Its absolute path: a mutant is parsed under this name, so that its
    /// `.include` lines and data files resolve beside the original.
    pub path: PathBuf,
    /// Its text.
    pub text: String,
}

/// The decks mutations start from, sorted by path (the order is part of
/// what makes an input index reproducible).
#[derive(Debug, Clone, Default)]
pub struct Corpus {
    /// The files.
    pub seeds: Vec<Seed>,
}

/// The directories, relative to the workspace root, the corpus is read
/// from by default.
pub const DEFAULT_DIRS: &[&str] = &["netlists", "tests/malformed"];

impl Corpus {
    /// Every `*.cir` and `*.inc` file under `dirs` (relative to `root`),
    /// recursively, sorted by relative path.
    pub fn load(root: &Path, dirs: &[PathBuf]) -> std::io::Result<Corpus> {
        let root = std::fs::canonicalize(root)?;
        let mut files = Vec::new();
        for d in dirs {
            collect(&root.join(d), &mut files)?;
        }
        files.sort();
        files.dedup();
        let mut seeds = Vec::new();
        for path in files {
            let bytes = std::fs::read(&path)?;
            let rel = path.strip_prefix(&root).unwrap_or(&path).to_path_buf();
            seeds.push(Seed {
                rel,
                path,
                text: String::from_utf8_lossy(&bytes).into_owned(),
            });
        }
        Ok(Corpus { seeds })
    }

    /// A hash of every file's path and text (FNV-1a): workers check that
    /// they read the corpus their supervisor did, since an input index
    /// means something only with one corpus.
    pub fn fingerprint(&self) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for s in &self.seeds {
            for b in s
                .rel
                .to_string_lossy()
                .bytes()
                .chain([0])
                .chain(s.text.bytes())
                .chain([0])
            {
                h ^= u64::from(b);
                h = h.wrapping_mul(0x0100_0000_01b3);
            }
        }
        h
    }

    /// The seed whose path ends in `rel` (for `--as`).
    pub fn find(&self, rel: &Path) -> Option<&Seed> {
        self.seeds.iter().find(|s| s.rel == rel || s.path == rel)
    }
}

fn collect(dir: &Path, out: &mut Vec<PathBuf>) -> std::io::Result<()> {
    for entry in std::fs::read_dir(dir)? {
        let path = entry?.path();
        if path.is_dir() {
            collect(&path, out)?;
        } else if matches!(path.extension().and_then(|e| e.to_str()), Some("cir" | "inc")) {
            out.push(path);
        }
    }
    Ok(())
}

/// The workspace root: the nearest ancestor of `start` holding both
/// `netlists/` and `tests/malformed/`.
pub fn find_root(start: &Path) -> Option<PathBuf> {
    let start = std::fs::canonicalize(start).ok()?;
    start
        .ancestors()
        .find(|p| p.join("netlists").is_dir() && p.join("tests").join("malformed").is_dir())
        .map(Path::to_path_buf)
}

/// One generated input.
#[derive(Debug, Clone)]
pub struct Input {
    /// Its index in the run.
    pub index: u64,
    /// The corpus file it was made from.
    pub seed: usize,
    /// The mutated text.
    pub text: String,
    /// The mutations applied, in order.
    pub mutations: Vec<&'static str>,
}

/// Input `index` of run `seed`: a corpus file chosen at random, with one to
/// eight mutations stacked (fewer more often).
pub fn generate(corpus: &Corpus, dict: &mutate::Dictionary, seed: u64, index: u64) -> Input {
    let mut rng = Rng::for_input(seed, index);
    let s = rng.below(corpus.seeds.len());
    let mut text = corpus.seeds[s].text.clone();
    let mut mutations = Vec::new();
    let count = match rng.below(16) {
        0..=7 => 1,
        8..=11 => 2,
        12..=13 => 3,
        _ => 4 + rng.below(5),
    };
    for _ in 0..count {
        let name = mutate::mutate(&mut text, &mut rng, corpus, s, dict);
        mutations.push(name);
    }
    Input {
        index,
        seed: s,
        text,
        mutations,
    }
}
