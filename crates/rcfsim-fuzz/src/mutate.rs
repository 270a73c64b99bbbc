//! The mutations: each takes a deck's text and changes it in one way,
//! chosen with [`mutate`]. They know a little of the language (lines,
//! white-space separated words, numbers, `{…}` expressions, `.include`,
//! `.subckt`), so that most mutants get past the lexer, and the
//! [`Dictionary`] holds the words the elaborator reacts to: directives,
//! keywords, function names, and every component type, parameter and
//! quantity name of the registry.

use crate::{Corpus, Rng};
use rcfsim_lib::Registry;

/// Largest mutant, in bytes: a mutation that would grow the text beyond it
/// is undone.
pub const MAX_LEN: usize = 4 << 20;

/// Words worth inserting.
#[derive(Debug, Clone)]
pub struct Dictionary {
    /// Directives, keywords, functions, node names, and the registry's
    /// type, parameter and quantity names.
    pub words: Vec<String>,
}

const KEYWORDS: &[&str] = &[
    ".tran",
    ".op",
    ".ic",
    ".param",
    ".subckt",
    ".ends",
    ".model",
    ".include",
    ".inc",
    ".options",
    ".option",
    ".opt",
    ".print",
    ".end",
    ".lib",
    ".ac",
    ".dc",
    ".func",
    ".global",
    ".temp",
    ".control",
    ".endc",
    ".meas",
    ".measure",
    ".stop",
    ".step",
    "when",
    "param",
    "list",
    "dec",
    "oct",
    "find",
    "at=",
    "rise=",
    "fall=",
    "cross=",
    "last",
    "td=",
    "from=",
    "to=",
    "trig",
    "targ",
    "val=",
    "max",
    "min",
    "pp",
    "avg",
    "rms",
    "integ",
    ">",
    "<",
    ">=",
    "params:",
    "tran",
    "uic",
    "dc",
    "ac",
    "PULSE",
    "PWL",
    "SIN",
    "EXP",
    "SFFM",
    "AM",
    "file=",
    "table",
    "method=gear",
    "method=gear2",
    "method=trap",
    "method=euler",
    "stepping=adaptive",
    "stepping=fixed",
    "reltol=0",
    "abstol=-1",
    "vntol=1e308",
    "gmin=0",
    "itl4=0",
    "itl1=1",
    "maxord=3",
    "trtol=0",
    "damping=1",
    "solver=dense",
    "solver=sparse",
    "energy",
    "ic=0",
    "ic=1e308",
    "m=0",
    "m=-1",
    "m=1e9",
    "0",
    "gnd",
    "GND",
    "ground",
    "a",
    "b",
    "in",
    "out",
    "n1",
    "x1.n",
    "V1",
    "R1",
    "C1",
    "L1",
    "K1",
    "X1",
    "Xa",
    "Aveh",
    "i(V1)",
    "v(a)",
    "v(a,b)",
    "v(in1,ac2)",
    "v()",
    "i()",
    "veh.speed",
    "bat.soc",
    "=",
    "(",
    ")",
    ",",
    "{",
    "}",
    "'",
    "\"",
    "+",
    "-",
    "*",
    ";",
    "$",
    "sqrt",
    "exp",
    "ln",
    "log",
    "log10",
    "sin",
    "cos",
    "tan",
    "asin",
    "acos",
    "atan",
    "atan2",
    "sinh",
    "cosh",
    "tanh",
    "abs",
    "sgn",
    "min",
    "max",
    "pow",
    "floor",
    "ceil",
    "pi",
    "e",
    "?",
    ":",
    "==",
    "!=",
    "<=",
    ">=",
    "&&",
    "||",
    "!",
    "^",
    "**",
    "temper",
    "time",
    "hertz",
];

/// Numbers at the edges: overflow, underflow, subnormals, zero, signs,
/// not-a-number spellings, integer boundaries, malformed numbers.
pub const EXTREME_NUMBERS: &[&str] = &[
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "1e309",
    "-1e309",
    "1e-308",
    "4.9e-324",
    "1e-320",
    "1e-321",
    "1e-400",
    "0",
    "-0",
    "0.0",
    "-1",
    "-1e-30",
    "1e30",
    "1e-30",
    "1e19",
    "1.8e19",
    "NaN",
    "nan",
    "inf",
    "-inf",
    "Infinity",
    "18446744073709551616",
    "9223372036854775808",
    "4294967296",
    "2147483648",
    "65536",
    "1meg",
    "1MEG",
    "1t",
    "1f",
    "1mil",
    "1e",
    "1e+",
    ".",
    "-",
    "+",
    "1..5",
    "1.2.3",
    "0x10",
    "1_000",
    "1e3k",
    "1k2",
    "1e-5u",
    "1ms",
    "999999999999999999999999999999999999999",
    "0.000000000000000000000000000000000000001",
    "1E308MEG",
    "-.5",
    "+.5e-3",
    "5.",
    "1",
    "2",
    "3",
    "1e6",
    "1e9",
    "1e12",
    "1e15",
    "100000",
    "1e-9",
    "1e-15",
];

/// Expressions at the edges of the evaluator.
const EXPRESSIONS: &[&str] = &[
    "{1/0}",
    "{0/0}",
    "{-1/0}",
    "{sqrt(-1)}",
    "{log(0)}",
    "{ln(-1)}",
    "{exp(1000)}",
    "{1e308*10}",
    "{2**1024}",
    "{2^2^2^2^2^2}",
    "{pow(-8,1/3)}",
    "{pow(0,-1)}",
    "{atan2(0,0)}",
    "{max()}",
    "{min(1)}",
    "{max(1,2,3,4,5,6,7,8,9)}",
    "{1?2:3}",
    "{0?1/0:2}",
    "{1?2}",
    "{(1}",
    "{1)}",
    "{}",
    "''",
    "'1+'",
    "'1+2'",
    "{-(-(-1))}",
    "{!!!!1}",
    "{1<2<3}",
    "{pi*1e308}",
    "{abs(-0)}",
    "{floor(1e300)}",
    "{ceil(-1e-320)}",
    "{x}",
    "{undefined_parameter}",
    "{1,2}",
    "{r*2}",
    "{{1}}",
    "{1e-320/1e10}",
    "{sin(1e308)}",
    "{tanh(1e3)}",
    "{sgn(0/0)}",
    "{asin(2)}",
    "{acos(-2)}",
    "{cosh(1e3)}",
    "{1 == 1}",
    "{1 != 1}",
    "{1 && 0 || 1}",
    "{sqrt(sqrt(sqrt(sqrt(2))))}",
    "{a+b}",
    "{p1*p2}",
    "{temper}",
    "{time}",
];

/// Characters and short strings outside plain ASCII words, including
/// those whose case mapping changes their length (`İ`, `ß`, the Kelvin
/// sign that lower-cases to ASCII `k`) and invisible ones.
const UNICODE: &[&str] = &[
    "µ",
    "Ω",
    "ö",
    "\u{feff}",
    "\u{200b}",
    "\u{202e}",
    "\u{2028}",
    "\u{85}",
    "\u{a0}",
    "\u{3000}",
    "😀",
    "e\u{301}",
    "\u{0}",
    "\u{7f}",
    "\u{1b}[31m",
    "\r",
    "\t",
    "\u{b}",
    "\u{c}",
    "ｒ１",
    "İ",
    "ß",
    "ﬀ",
    "\u{212a}",
    "ı",
    "\u{10ffff}",
    "\u{fffd}",
    "€",
    "∞",
    "−",
    "×",
];

/// Bytes that matter to the lexer.
const BYTES: &[u8] = b"(){}'\"=,+*;$.\n\r\t 09e-_:?!<>&|^/\\@#%[]~`\x00\xff\xc3\xe2";

impl Dictionary {
    /// The dictionary of `registry`: the keywords plus every type,
    /// parameter, alias, terminal and quantity name it declares.
    pub fn new(registry: &Registry) -> Self {
        let mut words: Vec<String> = KEYWORDS.iter().map(|s| s.to_string()).collect();
        for e in registry.entries() {
            let d = e.descriptor;
            words.push(d.type_name.to_string());
            for p in d.params {
                words.push(p.name.to_string());
                words.push(format!("{}=", p.name));
                words.push(format!("{}=0", p.name));
                words.push(format!("{}=-1", p.name));
                words.push(format!("{}=1e308", p.name));
                words.extend(p.aliases.iter().map(|a| a.to_string()));
            }
            for t in d.terminals {
                words.push(t.name.to_string());
            }
            for q in d.quantities {
                words.push(q.name.to_string());
            }
        }
        words.sort();
        words.dedup();
        Dictionary { words }
    }
}

/// Apply one mutation to `text`, chosen at random; its name. `own` is the
/// corpus index of the deck being mutated (splices take from the others).
pub fn mutate(text: &mut String, rng: &mut Rng, corpus: &Corpus, own: usize, dict: &Dictionary) -> &'static str {
    let before = text.clone();
    let name = match rng.below(100) {
        0..=5 => bit_flip(text, rng),
        6..=9 => byte_set(text, rng),
        10..=13 => char_insert(text, rng),
        14..=16 => char_delete(text, rng),
        17..=23 => token_delete(text, rng),
        24..=28 => token_duplicate(text, rng),
        29..=32 => token_swap(text, rng),
        33..=42 => number_replace(text, rng),
        43..=48 => dict_replace(text, rng, dict),
        49..=53 => dict_insert(text, rng, dict),
        54..=57 => expression_replace(text, rng),
        58..=61 => nest(text, rng),
        62..=66 => line_duplicate(text, rng),
        67..=70 => line_delete(text, rng),
        71..=73 => line_swap(text, rng),
        74..=79 => splice_lines(text, rng, corpus, own),
        80..=81 => long_line(text, rng),
        82..=83 => case_change(text, rng),
        84..=85 => truncate(text, rng),
        86..=88 => inline_include(text, rng, corpus, own),
        89..=90 => continuation(text, rng),
        91..=92 => comment_toggle(text, rng),
        93 => line_endings(text, rng),
        94 => structure(text, rng),
        _ => unicode_replace(text, rng),
    };
    if text.len() > MAX_LEN {
        *text = before;
    }
    name
}

/// The byte offset of a random character boundary in `text` (`0..=len`).
fn boundary(text: &str, rng: &mut Rng) -> usize {
    let mut i = rng.below(text.len() + 1);
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn bit_flip(text: &mut String, rng: &mut Rng) -> &'static str {
    let mut bytes = std::mem::take(text).into_bytes();
    if !bytes.is_empty() {
        for _ in 0..rng.size(4) {
            let i = rng.below(bytes.len());
            bytes[i] ^= 1 << rng.below(8);
        }
    }
    *text = String::from_utf8_lossy(&bytes).into_owned();
    "bit_flip"
}

fn byte_set(text: &mut String, rng: &mut Rng) -> &'static str {
    let mut bytes = std::mem::take(text).into_bytes();
    let b = *rng.pick(BYTES);
    if bytes.is_empty() || rng.one_in(3) {
        let i = rng.below(bytes.len() + 1);
        bytes.insert(i, b);
    } else {
        let i = rng.below(bytes.len());
        bytes[i] = b;
    }
    *text = String::from_utf8_lossy(&bytes).into_owned();
    "byte_set"
}

fn char_insert(text: &mut String, rng: &mut Rng) -> &'static str {
    let i = boundary(text, rng);
    let s = *rng.pick(UNICODE);
    text.insert_str(i, s);
    "char_insert"
}

fn char_delete(text: &mut String, rng: &mut Rng) -> &'static str {
    let i = boundary(text, rng);
    let n = rng.size(16);
    let end = text[i..].char_indices().nth(n).map_or(text.len(), |(k, _)| i + k);
    text.replace_range(i..end, "");
    "char_delete"
}

/// The byte ranges of the white-space separated words of `text`.
fn words(text: &str) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, c) in text.char_indices() {
        if c.is_whitespace() {
            if let Some(s) = start.take() {
                out.push((s, i));
            }
        } else if start.is_none() {
            start = Some(i);
        }
    }
    if let Some(s) = start {
        out.push((s, text.len()));
    }
    out
}

/// The byte ranges of the lines of `text` (without their `\n`).
fn lines(text: &str) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = 0;
    for (i, b) in text.bytes().enumerate() {
        if b == b'\n' {
            out.push((start, i));
            start = i + 1;
        }
    }
    if start < text.len() {
        out.push((start, text.len()));
    }
    out
}

/// A random line that has words, preferring lines that are not comments;
/// its range.
fn statement_line(text: &str, rng: &mut Rng) -> Option<(usize, usize)> {
    let ls = lines(text);
    if ls.is_empty() {
        return None;
    }
    for _ in 0..8 {
        let (a, b) = *rng.pick(&ls);
        let l = text[a..b].trim_start();
        if !l.is_empty() && (!l.starts_with('*') || rng.one_in(8)) {
            return Some((a, b));
        }
    }
    Some(*rng.pick(&ls))
}

/// A random word of the deck, as a byte range.
fn word(text: &str, rng: &mut Rng) -> Option<(usize, usize)> {
    let (a, b) = statement_line(text, rng)?;
    let ws = words(&text[a..b]);
    if ws.is_empty() {
        return None;
    }
    let (s, e) = *rng.pick(&ws);
    Some((a + s, a + e))
}

fn token_delete(text: &mut String, rng: &mut Rng) -> &'static str {
    if let Some((s, e)) = word(text, rng) {
        text.replace_range(s..e, "");
    }
    "token_delete"
}

fn token_duplicate(text: &mut String, rng: &mut Rng) -> &'static str {
    if let Some((s, e)) = word(text, rng) {
        let w = format!(" {}", &text[s..e]);
        let n = if rng.one_in(20) { rng.size(5000) } else { rng.size(3) };
        text.insert_str(e, &w.repeat(n));
    }
    "token_duplicate"
}

fn token_swap(text: &mut String, rng: &mut Rng) -> &'static str {
    let (Some(x), Some(y)) = (word(text, rng), word(text, rng)) else {
        return "token_swap";
    };
    let (first, second) = if x.0 <= y.0 { (x, y) } else { (y, x) };
    if first.1 <= second.0 {
        let a = text[first.0..first.1].to_string();
        let b = text[second.0..second.1].to_string();
        text.replace_range(second.0..second.1, &a);
        text.replace_range(first.0..first.1, &b);
    }
    "token_swap"
}

/// The byte ranges of number-like runs: a digit (or `.digit`) not preceded
/// by a word character, with the letters, digits, dots and exponent signs
/// that follow.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let word_byte = |c: u8| c.is_ascii_alphanumeric() || c == b'_' || c >= 0x80;
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit() || (b[i] == b'.' && b.get(i + 1).is_some_and(u8::is_ascii_digit));
        if starts && (i == 0 || !word_byte(b[i - 1]) && b[i - 1] != b'.') {
            let mut j = i;
            while j < b.len() {
                let c = b[j];
                let sign = matches!(c, b'+' | b'-') && j > i && matches!(b[j - 1], b'e' | b'E');
                if c.is_ascii_alphanumeric() || c == b'.' || sign {
                    j += 1;
                } else {
                    break;
                }
            }
            // Keep a leading sign with the number.
            let s = if i > 0 && b[i - 1] == b'-' { i - 1 } else { i };
            out.push((s, j));
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

fn number_replace(text: &mut String, rng: &mut Rng) -> &'static str {
    let ns = numbers(text);
    if ns.is_empty() {
        return dict_insert_number(text, rng);
    }
    for _ in 0..rng.size(4) {
        let ns = numbers(text);
        if ns.is_empty() {
            break;
        }
        let (s, e) = *rng.pick(&ns);
        let new = if rng.one_in(4) {
            // A neighbour of the old value: scaled by a power of ten.
            let exp = [-300, -30, -9, -3, -1, 1, 3, 9, 30, 300][rng.below(10)];
            format!("{}e{exp}", &text[s..e].trim_end_matches(|c: char| c.is_alphabetic()))
        } else {
            rng.pick(EXTREME_NUMBERS).to_string()
        };
        text.replace_range(s..e, &new);
    }
    "number_replace"
}

fn dict_insert_number(text: &mut String, rng: &mut Rng) -> &'static str {
    let i = boundary(text, rng);
    text.insert_str(i, &format!(" {} ", rng.pick(EXTREME_NUMBERS)));
    "number_insert"
}

fn dict_replace(text: &mut String, rng: &mut Rng, dict: &Dictionary) -> &'static str {
    if let Some((s, e)) = word(text, rng) {
        let w = rng.pick(&dict.words).clone();
        text.replace_range(s..e, &w);
    }
    "dict_replace"
}

fn dict_insert(text: &mut String, rng: &mut Rng, dict: &Dictionary) -> &'static str {
    let w = rng.pick(&dict.words).clone();
    match word(text, rng) {
        Some((s, e)) if !rng.one_in(4) => {
            let at = if rng.one_in(2) { s } else { e };
            text.insert_str(at, &format!(" {w} "));
        }
        _ => {
            let i = boundary(text, rng);
            text.insert_str(i, &w);
        }
    }
    "dict_insert"
}

fn expression_replace(text: &mut String, rng: &mut Rng) -> &'static str {
    let e = rng.pick(EXPRESSIONS);
    let ns = numbers(text);
    if !ns.is_empty() && !rng.one_in(4) {
        let (s, t) = *rng.pick(&ns);
        text.replace_range(s..t, e);
    } else if let Some((s, t)) = word(text, rng) {
        text.replace_range(s..t, e);
    }
    "expression_replace"
}

/// Wrap a word (or an expression's inside) in many parentheses or braces,
/// balanced or not.
fn nest(text: &mut String, rng: &mut Rng) -> &'static str {
    let Some((s, e)) = word(text, rng) else {
        return "nest";
    };
    let depth = *rng.pick(&[
        2, 8, 31, 32, 33, 63, 64, 65, 100, 127, 128, 129, 255, 256, 1000, 3000, 10_000, 100_000,
    ]);
    let (open, close) = *rng.pick(&[("(", ")"), ("{", "}"), ("{(", ")}"), ("-(", ")"), ("!", ""), ("-", "")]);
    let inner = text[s..e].to_string();
    let left = open.repeat(depth);
    let right = match rng.below(4) {
        0 => String::new(),
        1 => close.repeat(depth / 2),
        _ => close.repeat(depth),
    };
    let wrapped = if rng.one_in(3) {
        format!("{{{left}{inner}{right}}}")
    } else {
        format!("{left}{inner}{right}")
    };
    text.replace_range(s..e, &wrapped);
    "nest"
}

fn line_duplicate(text: &mut String, rng: &mut Rng) -> &'static str {
    let Some((a, b)) = statement_line(text, rng) else {
        return "line_duplicate";
    };
    let line = format!("{}\n", &text[a..b]);
    let n = if rng.one_in(16) { rng.size(5000) } else { rng.size(4) };
    let at = if b < text.len() { b + 1 } else { text.len() };
    let mut block = line.repeat(n);
    if at == text.len() && !text.ends_with('\n') {
        block.insert(0, '\n');
    }
    text.insert_str(at, &block);
    "line_duplicate"
}

fn line_delete(text: &mut String, rng: &mut Rng) -> &'static str {
    let ls = lines(text);
    if ls.is_empty() {
        return "line_delete";
    }
    let i = rng.below(ls.len());
    let n = rng.size(4).min(ls.len() - i);
    let start = ls[i].0;
    let end = (ls[i + n - 1].1 + 1).min(text.len());
    text.replace_range(start..end, "");
    "line_delete"
}

fn line_swap(text: &mut String, rng: &mut Rng) -> &'static str {
    let ls = lines(text);
    if ls.len() < 2 {
        return "line_swap";
    }
    let mut v: Vec<String> = ls.iter().map(|&(a, b)| text[a..b].to_string()).collect();
    let i = rng.below(v.len());
    let j = rng.below(v.len());
    if rng.one_in(2) {
        v.swap(i, j);
    } else {
        let l = v.remove(i);
        v.insert(j, l);
    }
    *text = v.join("\n") + "\n";
    "line_swap"
}

/// Lines (or a block of lines) from another corpus file, inserted or
/// replacing lines here.
fn splice_lines(text: &mut String, rng: &mut Rng, corpus: &Corpus, own: usize) -> &'static str {
    if corpus.seeds.len() < 2 {
        return "splice";
    }
    let mut other = rng.below(corpus.seeds.len());
    if other == own {
        other = (other + 1) % corpus.seeds.len();
    }
    let src = &corpus.seeds[other].text;
    let sl = lines(src);
    if sl.is_empty() {
        return "splice";
    }
    let i = rng.below(sl.len());
    let n = if rng.one_in(3) { rng.size(40) } else { 1 };
    let j = (i + n).min(sl.len()) - 1;
    let block = format!("{}\n", &src[sl[i].0..sl[j].1]);
    let ls = lines(text);
    if ls.is_empty() {
        text.push_str(&block);
        return "splice";
    }
    let k = rng.below(ls.len());
    if rng.one_in(3) {
        let end = (ls[k].1 + 1).min(text.len());
        text.replace_range(ls[k].0..end, &block);
    } else {
        text.insert_str(ls[k].0, &block);
    }
    "splice"
}

fn long_line(text: &mut String, rng: &mut Rng) -> &'static str {
    let n = *rng.pick(&[1_000, 10_000, 65_536, 100_000, 300_000]);
    let piece = match rng.below(6) {
        0 => "x".repeat(n),
        1 => format!("R1 a b {}", "1+".repeat(n / 2) + "1"),
        2 => format!(".print tran {}", "v(a) ".repeat(n / 5)),
        3 => format!(
            "V1 a 0 PWL({})",
            (0..n / 8).map(|k| format!("{k} 1 ")).collect::<String>()
        ),
        4 => format!(".param {}", (0..n / 8).map(|k| format!("p{k}=1 ")).collect::<String>()),
        _ => format!("+ {}", "a ".repeat(n / 2)),
    };
    let ls = lines(text);
    let at = if ls.is_empty() { 0 } else { ls[rng.below(ls.len())].0 };
    text.insert_str(at, &format!("{piece}\n"));
    "long_line"
}

fn case_change(text: &mut String, rng: &mut Rng) -> &'static str {
    if let Some((s, e)) = word(text, rng) {
        let w = &text[s..e];
        let new = if rng.one_in(2) {
            w.to_uppercase()
        } else {
            w.to_lowercase()
        };
        text.replace_range(s..e, &new);
    }
    "case_change"
}

fn truncate(text: &mut String, rng: &mut Rng) -> &'static str {
    let i = boundary(text, rng);
    text.truncate(i);
    "truncate"
}

/// Replace an `.include FILE` line by the file's own text (mutated next
/// time), when the file is in the corpus: the mutations then reach the
/// included lines too.
fn inline_include(text: &mut String, rng: &mut Rng, corpus: &Corpus, own: usize) -> &'static str {
    let dir = corpus.seeds[own]
        .path
        .parent()
        .map(|p| p.to_path_buf())
        .unwrap_or_default();
    let ls = lines(text);
    let includes: Vec<(usize, usize)> = ls
        .into_iter()
        .filter(|&(a, b)| text[a..b].trim_start().to_ascii_lowercase().starts_with(".inc"))
        .collect();
    if includes.is_empty() {
        return line_duplicate(text, rng);
    }
    let (a, b) = *rng.pick(&includes);
    let line = text[a..b].to_string();
    let name = line.split_whitespace().nth(1).unwrap_or("").trim_matches('"');
    let path = dir.join(name);
    let found = corpus
        .seeds
        .iter()
        .find(|s| std::fs::canonicalize(&path).is_ok_and(|p| p == s.path));
    if let Some(s) = found {
        let body = s.text.clone();
        text.replace_range(a..b, body.trim_end());
    }
    "inline_include"
}

/// Split a line into `+` continuation lines at a word boundary, or join a
/// continuation to the line before.
fn continuation(text: &mut String, rng: &mut Rng) -> &'static str {
    if rng.one_in(3) {
        if let Some(i) = text.find("\n+") {
            text.replace_range(i..i + 2, " ");
            return "continuation";
        }
    }
    if let Some((s, _)) = word(text, rng) {
        let sep = *rng.pick(&["\n+ ", "\n+", "\n* comment\n+ ", "\n\n+ ", "\n+\n+ "]);
        text.insert_str(s, sep);
    }
    "continuation"
}

fn comment_toggle(text: &mut String, rng: &mut Rng) -> &'static str {
    let Some((a, b)) = statement_line(text, rng) else {
        return "comment";
    };
    let l = &text[a..b];
    if let Some(rest) = l.trim_start().strip_prefix('*') {
        let rest = rest.to_string();
        text.replace_range(a..b, &rest);
    } else {
        let at = match rng.below(3) {
            0 => a,
            _ => {
                let ws = words(l);
                ws.get(rng.below(ws.len().max(1))).map_or(a, |&(s, _)| a + s)
            }
        };
        text.insert_str(at, rng.pick::<&str>(&["*", "; ", "$ ", " $", ";"]));
    }
    "comment"
}

fn line_endings(text: &mut String, rng: &mut Rng) -> &'static str {
    *text = match rng.below(3) {
        0 => text.replace('\n', "\r\n"),
        1 => text.replace('\n', "\r"),
        _ => text.replace("\r\n", "\n").replace('\n', "\n\n"),
    };
    "line_endings"
}

/// Insert a generated structure that stresses the elaborator's size and
/// depth limits: nested subcircuit definitions, chains and trees of
/// instances, chains of parameters, many elements.
fn structure(text: &mut String, rng: &mut Rng) -> &'static str {
    let mut s = String::new();
    match rng.below(5) {
        0 => {
            // Nested definitions.
            let d = rng.size(200);
            for k in 0..d {
                s += &format!(".subckt n{k} a b\n");
            }
            s += "R1 a b 1k\n";
            for _ in 0..d {
                s += ".ends\n";
            }
            s += "Xn a 0 n0\n";
        }
        1 => {
            // A chain of instances, each in the next.
            let d = rng.size(4000);
            s += ".subckt c0 a b\nR1 a b 1k\n.ends\n";
            for k in 1..d {
                s += &format!(".subckt c{k} a b\nX1 a b c{}\n.ends\n", k - 1);
            }
            s += &format!("Xc a 0 c{}\n", d - 1);
        }
        2 => {
            // A binary tree of instances.
            let d = rng.size(18);
            s += ".subckt t0 a b\nR1 a b 1k\n.ends\n";
            for k in 1..d {
                s += &format!(".subckt t{k} a b\nX1 a m t{p}\nX2 m b t{p}\n.ends\n", p = k - 1);
            }
            s += &format!("Xt a 0 t{}\n", d - 1);
        }
        3 => {
            // A chain of parameters, in order or reversed.
            let n = rng.size(2000);
            let mut defs: Vec<String> = (1..n).map(|k| format!(".param q{k}={{q{}+1}}\n", k - 1)).collect();
            if rng.one_in(2) {
                defs.reverse();
            }
            s += ".param q0=1\n";
            s += &defs.concat();
            s += &format!("Rq a 0 {{q{}}}\n", n - 1);
        }
        _ => {
            // A ladder of many elements.
            let n = rng.size(20_000);
            for k in 0..n {
                s += &format!("Rl{k} l{k} l{} 1\nCl{k} l{} 0 1n\n", k + 1, k + 1);
            }
            s += "Vl l0 0 1\n";
        }
    }
    let ls = lines(text);
    let at = if ls.len() > 1 {
        ls[1 + rng.below(ls.len() - 1)].0
    } else {
        text.len()
    };
    if at == text.len() && !text.is_empty() && !text.ends_with('\n') {
        s.insert(0, '\n');
    }
    text.insert_str(at, &s);
    "structure"
}

fn unicode_replace(text: &mut String, rng: &mut Rng) -> &'static str {
    if let Some((s, e)) = word(text, rng) {
        let w: Vec<char> = text[s..e].chars().collect();
        let k = rng.below(w.len());
        let mut new: String = w[..k].iter().collect();
        new.push_str(rng.pick::<&str>(UNICODE));
        new.extend(&w[(k + 1).min(w.len())..]);
        text.replace_range(s..e, &new);
    }
    "unicode"
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_found_with_their_suffix_and_sign() {
        let t = "R1 a b 10k\nV1 x 0 -1e-3 .5u {2*p1}";
        let got: Vec<&str> = numbers(t).iter().map(|&(s, e)| &t[s..e]).collect();
        assert_eq!(got, ["10k", "0", "-1e-3", ".5u", "2"]);
    }

    #[test]
    fn words_and_lines() {
        let t = "a  bc\td\n\nx";
        let w: Vec<&str> = words(t).iter().map(|&(s, e)| &t[s..e]).collect();
        assert_eq!(w, ["a", "bc", "d", "x"]);
        let l: Vec<&str> = lines(t).iter().map(|&(s, e)| &t[s..e]).collect();
        assert_eq!(l, ["a  bc\td", "", "x"]);
    }

    #[test]
    fn every_mutation_keeps_valid_utf8_and_the_size_cap() {
        let corpus = Corpus {
            seeds: vec![
                crate::Seed {
                    rel: "a.cir".into(),
                    path: "/nonexistent/a.cir".into(),
                    text: "t\nR1 a 0 1k\n.include b.inc\n.tran 1u 1m\n.end\n".into(),
                },
                crate::Seed {
                    rel: "b.inc".into(),
                    path: "/nonexistent/b.inc".into(),
                    text: "C1 a 0 {1u*2}\n+ ic=0\n".into(),
                },
            ],
        };
        let dict = Dictionary::new(&Registry::builtin());
        for i in 0..3000 {
            let input = crate::generate(&corpus, &dict, 5, i);
            assert!(input.text.len() <= MAX_LEN);
        }
    }
}
