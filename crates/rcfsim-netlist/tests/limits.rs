//! The elaborator's limits (issue 11): subcircuit nesting and flattened
//! size are errors located at a deck line, counted before anything is
//! expanded, and the expansion does not recurse on the native stack; a long
//! chain of `.param`s costs linear time; `.tran` values and step counts are
//! checked at elaboration; a deck needs an element.

use rcfsim_lib::Registry;
use rcfsim_netlist::elaborate::{self, DeckError, Elaborated, MAX_ELEMENTS, MAX_SUBCKT_DEPTH};
use rcfsim_netlist::{parse_str, SourceMap};

/// Elaborate `text` (and run the structural checks), the error rendered.
fn elab(text: &str) -> Result<Elaborated, String> {
    let mut map = SourceMap::new();
    let deck = parse_str("t.cir", text, &mut map).map_err(|e| e.render(&map))?;
    let el = elaborate::elaborate(&deck, &map, &Registry::builtin()).map_err(|e| e.render(&map))?;
    el.check().map_err(|e: DeckError| e.render(&map))?;
    Ok(el)
}

/// The error of a deck that must not elaborate.
fn err(text: &str) -> String {
    match elab(text) {
        Ok(_) => panic!(
            "the deck elaborated:\n{}",
            text.lines().take(20).collect::<Vec<_>>().join("\n")
        ),
        Err(e) => e,
    }
}

/// `X1 in 0 sN` over `.subckt sK a b` / `X1 a b s(K-1)` … `R1 a b 1k`.
fn chain(levels: usize) -> String {
    let mut t = String::from("chain\n.subckt s1 a b\nR1 a b 1k\n.ends\n");
    for k in 2..=levels {
        t += &format!(".subckt s{k} a b\nX1 a b s{}\n.ends\n", k - 1);
    }
    t + &format!("V1 in 0 DC 1\nX1 in 0 s{levels}\n.op\n.end\n")
}

/// `levels` levels of two instances each: 2^(levels-1) resistors.
fn tree(levels: usize) -> String {
    let mut t = String::from("tree\n.subckt t1 a b\nR1 a b 1k\n.ends\n");
    for k in 2..=levels {
        t += &format!(".subckt t{k} a b\nX1 a m t{0}\nX2 m b t{0}\n.ends\n", k - 1);
    }
    t + &format!("V1 in 0 DC 1\nX1 in 0 t{levels}\n.op\n.end\n")
}

/// Run `f` on a thread with a small stack (256 KiB): elaboration must not
/// need the stack in proportion to the nesting depth. Before the expansion
/// was iterative, 100 levels took more than 2 MiB in a debug build.
fn on_small_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new()
        .stack_size(256 * 1024)
        .spawn(f)
        .unwrap()
        .join()
        .expect("elaboration overflowed a small stack or panicked")
}

#[test]
fn the_deepest_allowed_nesting_elaborates_on_a_small_stack() {
    let el = on_small_stack(|| elab(&chain(MAX_SUBCKT_DEPTH)).map(|e| e.circuit.component_count()));
    assert_eq!(el, Ok(2));
    // The innermost element's name holds every level.
    let el = elab(&chain(MAX_SUBCKT_DEPTH)).unwrap();
    let inner = format!("{}R1", "X1.".repeat(MAX_SUBCKT_DEPTH));
    assert!(el.comp_span(&inner).is_some());
}

#[test]
fn one_level_too_deep_is_an_error_at_the_instance_that_crosses_it() {
    let e = err(&chain(MAX_SUBCKT_DEPTH + 1));
    // The X1 inside s2 (line 6) is the 101st level.
    assert!(
        e.starts_with("t.cir:6:1: 'X1' is at level 101 of nested subcircuit instances"),
        "{e}"
    );
    assert!(e.contains("(s101 -> s100 -> s99 -> … (96 more) … -> s2 -> s1)"), "{e}");
    assert!(e.contains("rcfsim expands at most 100 levels"), "{e}");
}

/// The fuzzer's stack overflow (exit 134): 3,000 nested instances, and
/// 30,000, now an error, found from the definitions without expanding them.
#[test]
fn thousands_of_nested_instances_are_an_error_not_a_stack_overflow() {
    for levels in [3_000, 30_000] {
        let e = on_small_stack(move || err(&chain(levels)));
        assert!(e.contains("is at level 101 of nested subcircuit instances"), "{e}");
        assert!(e.contains(&format!("(s{levels} -> s{} ->", levels - 1)), "{e}");
    }
}

/// The fuzzer's out-of-memory: 40 levels of two instances each. The count
/// comes from the definitions (memoised), so it is immediate.
#[test]
fn an_exponential_tree_is_an_error_before_it_is_expanded() {
    // An instance counts as one, with what it expands to: s(1) = 1 resistor,
    // s(k) = 2·(s(k−1) + 1), so s(k) = 3·2^(k−1) − 2.
    let e = err(&tree(40));
    let s40 = 3 * (1u64 << 39) - 2;
    assert!(
        e.contains(&format!(
            "'X1' (subcircuit 't40') flattens to {s40} elements and instances (1 elaborated before it)"
        )),
        "{e}"
    );
    assert!(
        e.contains(&format!(
            "at most {MAX_ELEMENTS} elements and instances after flattening"
        )),
        "{e}"
    );
    // 2^100 elements: the count saturates rather than overflows.
    let e = err(&tree(100));
    assert!(e.contains("flattens to more than 18446744073709551615 elements"), "{e}");
    // A tree that fits is expanded in full.
    let el = elab(&tree(8)).unwrap();
    assert_eq!(el.circuit.component_count(), 1 + 128);
}

/// The limit counts what the deck holds after flattening: an instance's
/// elements and those elaborated before it.
#[test]
fn the_element_limit_counts_elements_elaborated_before() {
    // `big` flattens to 1000 × 1000 = 1,000,000 resistors and 1000
    // instances: beyond the limit.
    let mut text = String::from("limit\n.subckt thousand a\n");
    for k in 0..1000 {
        text += &format!("R{k} a 0 1k\n");
    }
    text += ".ends\n.subckt big a\n";
    for k in 0..1000 {
        text += &format!("X{k} a thousand\n");
    }
    text += ".ends\nV1 in 0 DC 1\nR0 in 0 1k\nXbig in big\n.op\n.end\n";
    let e = err(&text);
    assert!(
        e.starts_with(
            "t.cir:2008:1: 'Xbig' (subcircuit 'big') flattens to 1001000 elements and instances (2 elaborated \
             before it)"
        ),
        "{e}"
    );
}

#[test]
fn recursion_is_still_reported_as_recursion() {
    let e = err("r\n.subckt a p\nX1 p b\n.ends\n.subckt b p\nX1 p a\n.ends\nX1 n a\nR1 n 0 1\n.op\n.end\n");
    assert!(
        e.contains("recursive subcircuit: 'a' instantiates itself (a -> b -> a)"),
        "{e}"
    );
}

/// A chain of 4,000 `.param` lines took 48 s (every round of the old
/// resolution scanned every pending definition); now linear. 20,000 lines
/// would have taken the old code hours: finishing at all is the test.
#[test]
fn a_long_param_chain_resolves_in_linear_time() {
    let n = 20_000;
    let mut text = String::from("params\n");
    // Written last to first: every definition refers to the next line.
    for k in (2..=n).rev() {
        text += &format!(".param p{k}={{p{}+1}}\n", k - 1);
    }
    text += &format!(".param p1=1\nV1 a 0 {{p{n}}}\nR1 a 0 1k\n.op\n.end\n");
    let mut map = SourceMap::new();
    let deck = parse_str("t.cir", &text, &mut map).unwrap();
    let scope = deck.global_scope().unwrap();
    assert_eq!(scope.get(&format!("p{n}")), Some(n as f64));
    // A cycle through all of them is found as fast.
    let text = text.replace(".param p1=1", &format!(".param p1={{p{n}}}"));
    let deck = parse_str("t.cir", &text, &mut map).unwrap();
    let e = deck.global_scope().unwrap_err().to_string();
    assert!(e.starts_with("parameters defined in a cycle: "), "{e}");
    assert_eq!(e.matches("->").count(), n, "{e}");
}

#[test]
fn tran_values_are_checked_where_they_are_written() {
    let deck = |tran: &str| format!("t\nV1 a 0 DC 1\nR1 a 0 1k\n.tran {tran}\n.end\n");
    let cases = [
        (
            "1u 1m 0 1e-320",
            "t.cir:4:15: TMAX = 1e-320: expected a positive step of at least 2.2250738585072014e-308 s",
        ),
        (
            "1e-321 1e-320",
            "t.cir:4:7: TSTEP = 1e-321: expected a positive step of at least",
        ),
        (
            "1e-30 1m",
            "t.cir:4:1: TSTOP / TSTEP = 1e-3 / 1e-30 = 1.000e27 steps: rcfsim runs at most 1e9 steps",
        ),
        (
            "1u 1m 0 1e-16",
            "t.cir:4:1: TSTOP / TMAX = 1e-3 / 1e-16 = 1.000e13 steps",
        ),
        ("1u 1001", "t.cir:4:1: TSTOP / TSTEP = 1.001e3 / 1e-6 = 1.001e9 steps"),
        ("0 1m", "t.cir:4:7: TSTEP = 0: expected a positive step"),
        ("1u -1", "t.cir:4:10: TSTOP = -1: expected a positive end time"),
    ];
    for (tran, expected) in cases {
        let e = err(&deck(tran));
        assert!(e.starts_with(expected), ".tran {tran}: {e}");
    }
    // At the limit: 1e9 steps is allowed (and elaborating it is instant).
    assert!(elab(&deck("1u 1000")).is_ok());
    assert!(elab(&deck("1u 1m 0 1u")).is_ok());
}

#[test]
fn a_deck_without_elements_is_an_error_at_its_title() {
    let e = err("Nothing here\n.tran 1u 1m\n.end\n");
    assert!(e.starts_with("t.cir:1:1: the deck has no elements"), "{e}");
    let e = err("Only a definition\n.subckt s a b\nR1 a b 1\n.ends\n.op\n.end\n");
    assert!(e.starts_with("t.cir:1:1: the deck has no elements"), "{e}");
}
