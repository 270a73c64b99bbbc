//! "Did you mean" suggestions, the one implementation every message uses
//! (parameter names, component types, nodes, directives): the closest
//! candidate by edit distance, at most `max(2, len/3)` edits, and a
//! candidate must keep something of the name (fewer edits than the longer
//! of the two has characters), so `a` does not suggest `r`.

/// Names longer than this get no suggestion (keeps garbage input cheap).
const MAX_LEN: usize = 64;

/// The closest candidate to `name` by edit distance, if reasonably close.
/// Case-insensitive; ties go to the first candidate.
pub fn suggest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    if name.chars().count() > MAX_LEN {
        return None;
    }
    let name = name.to_ascii_lowercase();
    candidates
        .into_iter()
        .filter(|c| c.chars().count() <= MAX_LEN)
        .map(|c| (levenshtein(&name, &c.to_ascii_lowercase()), c))
        .filter(|&(d, c)| d <= 2.max(c.len() / 3) && d < name.chars().count().max(c.chars().count()))
        .min_by_key(|&(d, _)| d)
        .map(|(_, c)| c)
}

/// `", did you mean 'x'?"`, or nothing.
pub fn did_you_mean(suggestion: &Option<String>) -> String {
    suggestion
        .as_ref()
        .map(|s| format!(", did you mean '{s}'?"))
        .unwrap_or_default()
}

fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, &cb) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + usize::from(ca != cb)).min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggests_close_names_only() {
        assert_eq!(suggest("trn", ["tran", "op"]), Some("tran"));
        assert_eq!(suggest("SUBCKT", ["subckt"]), Some("subckt"));
        assert_eq!(suggest("xyzzy", ["tran", "op"]), None);
        assert_eq!(suggest("a", ["r"]), None);
        assert_eq!(suggest("rr", ["r"]), Some("r"));
        assert_eq!(suggest(&"a".repeat(100), ["a"]), None);
    }
}
