//! No input makes the parser panic: hundreds of decks of random lines, from
//! a deterministic generator, are parsed, rendered and evaluated.

use rcfsim_netlist::*;

/// xorshift64*: deterministic and dependency-free.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    fn pick<'a>(&mut self, items: &[&'a str]) -> &'a str {
        items[self.below(items.len())]
    }
}

/// Fragments that exercise every corner of the grammar, valid or not.
const FRAGMENTS: &[&str] = &[
    "R1",
    "C2",
    "V1",
    "X1",
    "a",
    "b",
    "0",
    "gnd",
    "10k",
    "1uF",
    "1..5",
    "-",
    "+",
    "*",
    ";",
    "$",
    "=",
    "==",
    "(",
    ")",
    ",",
    "{",
    "}",
    "{2*a}",
    "{(((",
    "}}",
    "'",
    "'a+1'",
    "\"",
    "\"f\"",
    ".tran",
    ".op",
    ".ic",
    "v(a)=1",
    ".param",
    "a=1k",
    "b={2*a}",
    "c",
    "=",
    ".subckt",
    ".ends",
    "params:",
    ".model",
    "D(IS=1",
    ".include",
    "missing.inc",
    ".options",
    "method=trap",
    ".print",
    "tran",
    "v(a,b)",
    "i(v1)",
    "bat1.soc",
    ".end",
    ".foo",
    ".ac",
    "PULSE(0",
    "1n",
    "max(",
    "sqrt(-1)",
    "1/0",
    "?",
    ":",
    "^",
    "**",
    "\t",
    "µ",
    "ö",
    "1e999",
    "1e-999",
    "",
    "uic",
    "SIN(0 1 1k)",
    "{a ? b : c}",
    "{1 +}",
    "{pi}",
    "{sqr(2)}",
    "..",
    ".",
    "(((((((((((((((((((",
    "[",
    "]",
    "\u{feff}",
    "\r",
];

const CHARS: &[char] = &[
    'a', 'Z', '0', '9', '.', '+', '-', '*', '/', '^', '(', ')', '{', '}', '\'', '"', '=', ',', ';', '$', ' ', '\t',
    'µ', '€', '\u{0}', '!', '<', '>', '&', '|', '?', ':', 'e', 'k', 'm',
];

fn random_line(rng: &mut Rng) -> String {
    if rng.below(8) == 0 {
        // Raw characters.
        return (0..rng.below(40)).map(|_| CHARS[rng.below(CHARS.len())]).collect();
    }
    let mut line = String::new();
    if rng.below(6) == 0 {
        line.push(if rng.below(2) == 0 { '+' } else { '*' });
    }
    for _ in 0..rng.below(10) {
        line.push_str(rng.pick(FRAGMENTS));
        line.push_str(rng.pick(&[" ", " ", "", "\t"]));
    }
    line
}

/// Exercise everything the elaborator would call on a parsed deck.
fn walk(statements: &[Statement], scope: &Scope<'_>) {
    for s in statements {
        let _ = s.span();
        match s {
            Statement::Element(e) => {
                let _ = e.letter();
                for arg in &e.args {
                    let _ = arg.source_text();
                    match arg {
                        Arg::Value(v) => drop(v.eval(scope)),
                        Arg::Pair(p) => drop(p.value.eval(scope)),
                        Arg::Group(g) => g.values().for_each(|v| drop(v.eval(scope))),
                    }
                }
            }
            Statement::Subckt(sub) => {
                let mut inner = scope.child();
                let _ = inner.define_all(&sub.params);
                walk(&sub.body, &inner);
            }
            Statement::Tran(t) => drop(t.tstep.eval(scope)),
            _ => {}
        }
    }
}

#[test]
fn random_decks_never_panic() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let (mut parsed, mut failed) = (0, 0);
    for _ in 0..400 {
        let lines: Vec<String> = (0..1 + rng.below(25)).map(|_| random_line(&mut rng)).collect();
        let text = lines.join(if rng.below(4) == 0 { "\r\n" } else { "\n" });
        let mut map = SourceMap::new();
        match parse_str("fuzz.cir", text.clone(), &mut map) {
            Ok(deck) => {
                parsed += 1;
                let scope = deck.global_scope().unwrap_or_default();
                walk(&deck.statements, &scope);
            }
            Err(e) => {
                failed += 1;
                let rendered = e.render(&map);
                assert!(rendered.starts_with("fuzz.cir:") || e.span().is_none(), "{rendered}");
            }
        }
    }
    // The generator reaches both outcomes.
    assert!(parsed > 10 && failed > 10, "parsed {parsed}, failed {failed}");
}

#[test]
fn random_expressions_never_panic() {
    let pieces = [
        "1", "2.5", "1k", "1..2", "a", "b", "pi", "+", "-", "*", "/", "^", "**", "(", ")", ",", "?", ":", "==", "!=",
        "<", ">=", "&&", "||", "!", "sqrt(", "max(", "atan2(", "min(", "1e308", "0", " ", "=", "@", "µ",
    ];
    let mut rng = Rng(42);
    let mut scope = Scope::new();
    scope.set("a", 3.0);
    scope.set("b", -1.0);
    for _ in 0..3000 {
        let text: String = (0..rng.below(16)).map(|_| rng.pick(&pieces)).collect();
        if let Ok(e) = Expr::parse(&text) {
            let _ = e.eval(&scope);
            let _ = e.params();
            // Display gives text that parses back to the same tree.
            let again = Expr::parse(&e.to_string()).unwrap_or_else(|err| panic!("{text} -> {e}: {err}"));
            assert_eq!(again, e, "{text}");
        }
    }
}

#[test]
fn pathological_lines() {
    let long_word = "x".repeat(100_000);
    let deep_parens = format!("V1 a 0 {}1{}", "(".repeat(10_000), ")".repeat(10_000));
    let deep_expr = format!("R1 a b {{{}1{}}}", "(".repeat(10_000), ")".repeat(10_000));
    let long_sum = format!(".param p={}", vec!["1"; 20_000].join("+"));
    let many_subckts = format!("{}{}", ".subckt s a\n".repeat(5_000), ".ends\n".repeat(5_000));
    let bad_directive = format!(".{long_word}");
    for body in [
        long_word.as_str(),
        &deep_parens,
        &deep_expr,
        &long_sum,
        &many_subckts,
        &bad_directive,
    ] {
        let text = format!("title\n{body}\n");
        let mut map = SourceMap::new();
        if let Err(e) = parse_str("p.cir", text, &mut map) {
            let _ = e.render(&map);
        }
    }
}
