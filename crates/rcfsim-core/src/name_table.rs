//! [`NameTable`]: names numbered in order of first appearance, looked up
//! with ASCII case ignored, without a string allocated per name.
//!
//! The names are kept back to back in one string; the index maps a keyed
//! hash of the lower-case name to the last number with that hash, and
//! numbers of equal hashes are chained, so a lookup compares the names
//! themselves and a collision costs a comparison, never a wrong answer.

use std::collections::hash_map::Entry;
use std::collections::HashMap;
use std::hash::{BuildHasher, BuildHasherDefault, Hasher, RandomState};

const NONE: u32 = u32::MAX;

/// Case-insensitive names numbered `0..len()` in insertion order.
#[derive(Debug, Clone)]
pub struct NameTable {
    /// Every name as first written, back to back.
    text: String,
    /// End of name `i` in `text` (its start is the end of `i - 1`).
    ends: Vec<usize>,
    /// Hash of a lower-case name → its last number with that hash.
    heads: HashMap<u32, u32, BuildHasherDefault<Prehashed>>,
    /// The previous number with the same hash as number `i`, or `NONE`.
    next: Vec<u32>,
    /// The hash's keys.
    seed: [u64; 2],
    /// The numbers inserted or found last, by the low bits of their hash:
    /// decks name a node on neighbouring lines (a ladder's `n5` on `R5`,
    /// `C5` and `R6`), and this spares the probe of a cold index.
    recent: [u32; RECENT],
}

/// Entries of [`NameTable::recent`] (a power of two).
const RECENT: usize = 64;

impl Default for NameTable {
    fn default() -> Self {
        let keys = RandomState::new();
        NameTable {
            text: String::new(),
            ends: Vec::new(),
            heads: HashMap::default(),
            next: Vec::new(),
            seed: [keys.hash_one(0u8), keys.hash_one(1u8)],
            recent: [NONE; RECENT],
        }
    }
}

/// Name `i` of `text` split at `ends`.
fn name_of<'a>(text: &'a str, ends: &[usize], i: usize) -> &'a str {
    let start = if i == 0 { 0 } else { ends[i - 1] };
    &text[start..ends[i]]
}

impl NameTable {
    /// An empty table.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of names.
    pub fn len(&self) -> usize {
        self.ends.len()
    }

    /// True when the table holds no name.
    pub fn is_empty(&self) -> bool {
        self.ends.is_empty()
    }

    /// Name `i` as first written.
    pub fn name(&self, i: usize) -> &str {
        name_of(&self.text, &self.ends, i)
    }

    /// The number of `name` (ASCII case ignored), if present.
    pub fn get(&self, name: &str) -> Option<usize> {
        let mut i = *self.heads.get(&self.hash(name))?;
        while i != NONE {
            if self.name(i as usize).eq_ignore_ascii_case(name) {
                return Some(i as usize);
            }
            i = self.next[i as usize];
        }
        None
    }

    /// The number of `name`, added at the end when absent; true when added.
    pub fn insert(&mut self, name: &str) -> (usize, bool) {
        let h = self.hash(name);
        let slot = &mut self.recent[h as usize % RECENT];
        if *slot != NONE && name_of(&self.text, &self.ends, *slot as usize).eq_ignore_ascii_case(name) {
            return (*slot as usize, false);
        }
        let new = self.ends.len() as u32;
        let previous = match self.heads.entry(h) {
            Entry::Occupied(mut e) => {
                let mut i = *e.get();
                while i != NONE {
                    if name_of(&self.text, &self.ends, i as usize).eq_ignore_ascii_case(name) {
                        *slot = i;
                        return (i as usize, false);
                    }
                    i = self.next[i as usize];
                }
                e.insert(new)
            }
            Entry::Vacant(e) => {
                e.insert(new);
                NONE
            }
        };
        *slot = new;
        self.text.push_str(name);
        self.ends.push(self.text.len());
        self.next.push(previous);
        (new as usize, true)
    }

    /// Remove the last name (a component whose connection failed).
    pub fn pop(&mut self) {
        let Some(i) = self.ends.len().checked_sub(1) else {
            return;
        };
        let h = self.hash(self.name(i));
        match self.next[i] {
            NONE => self.heads.remove(&h),
            previous => self.heads.insert(h, previous),
        };
        for r in &mut self.recent {
            if *r == i as u32 {
                *r = NONE;
            }
        }
        self.ends.pop();
        self.next.pop();
        self.text.truncate(self.ends.last().copied().unwrap_or(0));
    }

    /// A keyed hash of `name` in lower case, eight bytes at a time (a
    /// folded multiply, as in foldhash): the keys are random per table, so
    /// a deck cannot be written to collide.
    fn hash(&self, name: &str) -> u32 {
        const K: u64 = 0x9e37_79b9_7f4a_7c15;
        let fold = |a: u64, b: u64| {
            let p = u128::from(a) * u128::from(b);
            (p as u64) ^ ((p >> 64) as u64)
        };
        let mut h = self.seed[0] ^ name.len() as u64;
        let mut chunks = name.as_bytes().chunks_exact(8);
        for c in &mut chunks {
            let w = u64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]);
            h = fold(h ^ lower8(w), self.seed[1] | 1);
        }
        let rest = chunks.remainder();
        if !rest.is_empty() {
            let w = rest.iter().rev().fold(0u64, |w, &b| (w << 8) | u64::from(b));
            h = fold(h ^ lower8(w), self.seed[1] | 1);
        }
        let h = fold(h, K);
        (h ^ (h >> 32)) as u32
    }
}

/// The eight bytes of `w` in ASCII lower case: 0x20 added to each byte in
/// `A..=Z` (a byte is upper case when adding 0x3f carries into its high bit
/// and adding 0x25 does not, for bytes below 0x80).
fn lower8(w: u64) -> u64 {
    const LOW7: u64 = 0x7f7f_7f7f_7f7f_7f7f;
    const HIGH: u64 = 0x8080_8080_8080_8080;
    let low = w & LOW7;
    let from_a = low.wrapping_add(0x3f3f_3f3f_3f3f_3f3f);
    let past_z = low.wrapping_add(0x2525_2525_2525_2525);
    let upper = from_a & !past_z & !w & HIGH;
    w | (upper >> 2)
}

/// The hasher of keys that are hashes already: spread over the high bits,
/// which the table's probe reads.
#[derive(Default)]
struct Prehashed(u64);

impl Hasher for Prehashed {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = self.0.rotate_left(8) ^ u64::from(b);
        }
    }
    fn write_u32(&mut self, v: u32) {
        self.0 = u64::from(v).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    }
    fn finish(&self) -> u64 {
        self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_numbered_once_case_ignored() {
        let mut t = NameTable::new();
        assert_eq!(t.insert("In"), (0, true));
        assert_eq!(t.insert("out"), (1, true));
        assert_eq!(t.insert("IN"), (0, false));
        let long = "a_name_longer_than_the_thirty_two_bytes_of_one_chunk";
        assert_eq!(t.insert(long), (2, true));
        assert_eq!(t.get(&long.to_ascii_uppercase()), Some(2));
        assert_eq!(t.get("in"), Some(0));
        assert_eq!(t.get("mid"), None);
        assert_eq!(t.name(0), "In");
        assert_eq!(t.name(2), long);
        assert_eq!(t.len(), 3);
    }

    #[test]
    fn lower8_lowers_ascii_letters_only() {
        let all: Vec<u8> = (0..=255u8).collect();
        for c in all.chunks(8) {
            let w = u64::from_le_bytes(c.try_into().unwrap());
            let want: Vec<u8> = c.iter().map(u8::to_ascii_lowercase).collect();
            assert_eq!(lower8(w).to_le_bytes().to_vec(), want);
        }
    }

    #[test]
    fn colliding_hashes_are_told_apart_by_the_names() {
        let mut t = NameTable::new();
        for i in 0..1000 {
            t.insert(&format!("n{i}"));
        }
        // Every hash leads to one chain of all names: lookups compare names.
        let hashes: Vec<u32> = (0..=1000).map(|i| t.hash(&format!("n{i}"))).collect();
        t.heads.clear();
        for (i, n) in t.next.iter_mut().enumerate() {
            *n = if i == 0 { NONE } else { i as u32 - 1 };
        }
        for h in hashes {
            t.heads.insert(h, 999);
        }
        assert_eq!(t.get("N500"), Some(500));
        assert_eq!(t.get("n0"), Some(0));
        assert_eq!(t.get("n1000"), None);
        assert_eq!(t.insert("N1000"), (1000, true));
        assert_eq!(t.get("n1000"), Some(1000));
        assert_eq!(t.get("n999"), Some(999));
        t.pop();
        assert_eq!(t.get("n1000"), None);
        assert_eq!(t.get("n999"), Some(999));
        assert_eq!(t.len(), 1000);
    }
}
