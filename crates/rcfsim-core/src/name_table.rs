//! [`NameTable`]: names numbered in order of first appearance, looked up
//! with ASCII case ignored, without a string allocated per name.
//!
//! The names are kept back to back in one string; the index maps a keyed
//! hash of the lower-case name to the first number with that hash, and
//! numbers of equal hashes are chained, so a lookup compares the names
//! themselves and a collision costs a comparison, never a wrong answer.

use std::collections::HashMap;
use std::hash::{BuildHasher, BuildHasherDefault, Hasher, RandomState};

const NONE: u32 = u32::MAX;

/// Case-insensitive names numbered `0..len()` in insertion order.
#[derive(Debug, Default, Clone)]
pub struct NameTable {
    /// Every name as first written, back to back.
    text: String,
    /// End of name `i` in `text` (its start is the end of `i - 1`).
    ends: Vec<usize>,
    /// Hash of a lower-case name → its first number with that hash.
    heads: HashMap<u64, u32, BuildHasherDefault<Prehashed>>,
    /// The next number with the same hash as number `i`, or `NONE`.
    next: Vec<u32>,
    keys: RandomState,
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
        let start = if i == 0 { 0 } else { self.ends[i - 1] };
        &self.text[start..self.ends[i]]
    }

    /// The number of `name` (ASCII case ignored), if present.
    pub fn get(&self, name: &str) -> Option<usize> {
        self.find(self.hash(name), name)
    }

    /// The number of `name`, added at the end when absent; true when added.
    pub fn insert(&mut self, name: &str) -> (usize, bool) {
        let h = self.hash(name);
        if let Some(i) = self.find(h, name) {
            return (i, false);
        }
        let i = self.ends.len();
        self.text.push_str(name);
        self.ends.push(self.text.len());
        let previous = self.heads.insert(h, i as u32);
        self.next.push(previous.unwrap_or(NONE));
        (i, true)
    }

    fn find(&self, h: u64, name: &str) -> Option<usize> {
        let mut i = *self.heads.get(&h)?;
        while i != NONE {
            if self.name(i as usize).eq_ignore_ascii_case(name) {
                return Some(i as usize);
            }
            i = self.next[i as usize];
        }
        None
    }

    /// A keyed hash of `name` in lower case (keyed: a deck cannot be
    /// written to collide on purpose).
    fn hash(&self, name: &str) -> u64 {
        let mut h = self.keys.build_hasher();
        let mut buf = [0u8; 32];
        for chunk in name.as_bytes().chunks(buf.len()) {
            let b = &mut buf[..chunk.len()];
            b.copy_from_slice(chunk);
            b.make_ascii_lowercase();
            h.write(b);
        }
        h.finish()
    }
}

/// The hasher of keys that are hashes already.
#[derive(Default)]
struct Prehashed(u64);

impl Hasher for Prehashed {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = self.0.rotate_left(8) ^ u64::from(b);
        }
    }
    fn write_u64(&mut self, v: u64) {
        self.0 = v;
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
    fn colliding_hashes_are_told_apart_by_the_names() {
        let mut t = NameTable::new();
        for i in 0..1000 {
            t.insert(&format!("n{i}"));
        }
        // Force every name onto one chain: the lookups still compare names.
        let h = t.hash("n0");
        t.heads.clear();
        t.next.iter_mut().for_each(|n| *n = NONE);
        for i in 0..1000u32 {
            let prev = t.heads.insert(h, i);
            t.next[i as usize] = prev.unwrap_or(NONE);
        }
        assert_eq!(t.find(h, "N500"), Some(500));
        assert_eq!(t.find(h, "n1000"), None);
    }
}
