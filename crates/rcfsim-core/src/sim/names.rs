//! Lookups by name (nodes, components, unknowns), case-insensitive as the
//! netlist is. A `.print` of every node of a large circuit is one lookup
//! per column: by a linear search that is N² (200,000 columns of a
//! 200,000-node ladder took two minutes). The first few lookups search
//! linearly; then an index sorted by name is built once and searched by
//! bisection.

use std::cmp::Ordering;
use std::sync::atomic::{AtomicUsize, Ordering as AtomicOrdering};
use std::sync::OnceLock;

/// Lookups answered by a linear search before the index is built.
const LINEAR_LOOKUPS: usize = 16;

/// `a` against `b`, ASCII case ignored.
fn cmp_ignore_case(a: &str, b: &str) -> Ordering {
    a.bytes()
        .map(|c| c.to_ascii_lowercase())
        .cmp(b.bytes().map(|c| c.to_ascii_lowercase()))
}

/// An index over the items `0..n` that have a name (`key(i)`), built at
/// the first lookup past [`LINEAR_LOOKUPS`].
#[derive(Debug, Default)]
pub(crate) struct NameIndex {
    sorted: OnceLock<Vec<u32>>,
    lookups: AtomicUsize,
}

impl NameIndex {
    /// The first item (lowest index) among `0..n` whose name is `name`,
    /// case ignored — and with `exact`, also spelt exactly so. `key(i)` is
    /// item `i`'s name, or `None` for an item that is not a candidate.
    pub(crate) fn find<'a>(
        &self,
        n: usize,
        key: impl Fn(usize) -> Option<&'a str>,
        name: &str,
        exact: bool,
    ) -> Option<usize> {
        let hit = |k: &str| {
            if exact {
                k == name
            } else {
                k.eq_ignore_ascii_case(name)
            }
        };
        let sorted = match self.sorted.get() {
            Some(s) => s,
            None if self.lookups.fetch_add(1, AtomicOrdering::Relaxed) < LINEAR_LOOKUPS => {
                return (0..n).find(|&i| key(i).is_some_and(hit));
            }
            None => self.sorted.get_or_init(|| {
                let mut s: Vec<u32> = (0..n).filter(|&i| key(i).is_some()).map(|i| i as u32).collect();
                // Equal names keep their order: the first is the lowest index.
                s.sort_by(|&a, &b| {
                    let (ka, kb) = (key(a as usize).unwrap_or(""), key(b as usize).unwrap_or(""));
                    cmp_ignore_case(ka, kb).then(a.cmp(&b))
                });
                s
            }),
        };
        let name_of = |i: u32| key(i as usize).unwrap_or("");
        let from = sorted.partition_point(|&i| cmp_ignore_case(name_of(i), name) == Ordering::Less);
        sorted[from..]
            .iter()
            .take_while(|&&i| name_of(i).eq_ignore_ascii_case(name))
            .find(|&&i| hit(name_of(i)))
            .map(|&i| i as usize)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The index gives the linear search's answers: the first match,
    /// case ignored or exact, none for a missing name or a non-candidate.
    #[test]
    fn indexed_lookups_agree_with_the_linear_search() {
        let names = ["out", "In", "mid", "in", "x.i", "skip", "MID", "b"];
        let key = |i: usize| (names[i] != "skip").then(|| names[i]);
        let linear = |name: &str, exact: bool| {
            (0..names.len())
                .find(|&i| key(i).is_some_and(|k| if exact { k == name } else { k.eq_ignore_ascii_case(name) }))
        };
        let idx = NameIndex::default();
        let queries = [
            "in", "IN", "In", "mid", "Mid", "MID", "out", "x.i", "X.I", "skip", "nowhere", "", "b",
        ];
        // Past LINEAR_LOOKUPS the index answers.
        for round in 0..3 {
            for q in queries {
                for exact in [false, true] {
                    assert_eq!(
                        idx.find(names.len(), key, q, exact),
                        linear(q, exact),
                        "{q} {exact} {round}"
                    );
                }
            }
        }
        assert!(idx.sorted.get().is_some());
    }
}
