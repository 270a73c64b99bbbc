//! # rcfsim-netlist: the netlist language
//!
//! Deck text to a runnable circuit, in two layers. The **syntax layer**
//! turns text into a syntax tree without knowing what the elements mean;
//! the **elaborator** ([`elaborate`]) gives them their meaning: SPICE's own
//! letters built from the component library (`rcfsim-lib`, a dependency of
//! this crate), every other line an `A` element of a type found in a
//! [`Registry`](rcfsim_lib::Registry) it is given, subcircuits flattened,
//! analyses, options, `.print` and `.ic` read. [`names`] resolves output
//! names (`v(a,b)`, `i(x)`, `x.q`) through the simulator's structured
//! lookups. The syntax layer's stages:
//!
//! 1. [`source`]: files ([`SourceFile`]) in a [`SourceMap`], positions as
//!    [`Span`]s (file, 1-based line and column).
//! 2. [`lexer`]: physical lines into [`Token`]s; `+` continuations joined,
//!    comments dropped.
//! 3. [`parser`]: logical lines into a [`Deck`] of [`Statement`]s
//!    (directives read into their own structs, element lines kept as
//!    tokens), with `.subckt` nesting and `.include` resolution.
//! 4. [`args`], [`expr`], [`scope`]: what the elaborator reads with: token
//!    lists classified into positional values, `key=value` pairs and
//!    `NAME(…)` groups ([`ArgList`]); expressions ([`Expr`]) evaluated in a
//!    chain of parameter scopes ([`Scope`]).
//!
//! ```
//! use rcfsim_netlist::{parse_str, SourceMap, Statement};
//!
//! let text = "\
//! RC low-pass
//! .param r=1k c={1/(2*pi*r*1k)}   ; corner at 1 kHz
//! V1 in 0 PULSE(0 1 0 1n 1n 5m 10m)
//! R1 in out {r}
//! C1 out 0 {c} ic=0
//! .tran 10u 20m uic
//! .print tran v(out) i(V1)
//! .end
//! ";
//! let mut map = SourceMap::new();
//! let deck = parse_str("rc.cir", text, &mut map).map_err(|e| e.render(&map)).unwrap();
//! assert_eq!(deck.title, "RC low-pass");
//! let scope = deck.global_scope().unwrap();
//! let c1 = deck.elements().find(|e| e.name == "C1").unwrap();
//! let value = c1.args.positional().nth(2).unwrap();
//! assert!((value.eval(&scope).unwrap() - 159.15494e-9).abs() < 1e-13);
//! assert_eq!(c1.args.pair("ic").unwrap().value.as_number(), Some(0.0));
//! assert!(matches!(deck.statements.last(), Some(Statement::Print(p)) if p.items[1].column_name() == "i(v1)"));
//! ```
//!
//! ## Lines
//!
//! - The first line of the deck is its title, whatever it holds (an
//!   included file has no title line).
//! - A line whose first non-blank character is `*` is a comment; `;`
//!   starts a comment to the end of the line, and so does a `$` at the
//!   start of a word (ngspice). Blank lines are ignored.
//! - A line whose first non-blank character is `+` continues the previous
//!   statement, also across comment and blank lines in between. Tokens keep
//!   the line and column of their own physical line.
//! - `.end` ends the file: nothing after it is read (not even lexed).
//! - Names and keywords are case-insensitive: tokens keep their text as
//!   written, comparisons ([`Token::is`], [`Value::is`], [`Pair::is`],
//!   [`Scope`] lookups) ignore ASCII case.
//!
//! ## Tokens
//!
//! White space separates words. `=`, `(`, `)` and `,` are tokens of their
//! own, so `r = 10` reads as `r=10` and `PULSE(0 1)` as `PULSE ( 0 1 )`.
//! `{…}` (braces may nest) and `'…'` are single [`TokenKind::Expr`]
//! tokens, `"…"` a [`TokenKind::Str`]; all three end on their own line.
//! Every other run of characters is a [`TokenKind::Word`]: `R1`, `10k`,
//! `.tran`, `bat1.soc`, `-5`.
//!
//! ## Numbers
//!
//! [`parse_number`]: SPICE numbers with exponents, the suffixes
//! `f p n u m k meg g t` and `mil` (case-insensitive), and letters after
//! the suffix ignored as a unit: `10kohm` = 1e4, `1uF` = 1e-6, `5V` = 5,
//! `1MEGohm` = 1e6, `1ms` = 1e-3. A word in a value position that starts
//! like a number but is not one (`1..5`) is a [`ParseError::BadNumber`].
//!
//! ## Statements
//!
//! | statement | tree |
//! | --- | --- |
//! | element line `R1 a b 10k …` | [`Element`]: name, [`ArgList`] |
//! | `.tran TSTEP TSTOP [TSTART [TMAX]] [UIC]` | [`Tran`] |
//! | `.op` | [`Op`] |
//! | `.ic V(node)=value …` | [`Ic`] |
//! | `.param name=value …` | [`Params`] of [`ParamDef`]s |
//! | `.subckt NAME PORT… [params:] [name=value …]` … `.ends [NAME]` | [`Subckt`], nesting allowed |
//! | `.model NAME TYPE(key=value …)`, `.model NAME TYPE key=value …` | [`Model`] |
//! | `.include FILE`, `.include "FILE"` (also `.inc`) | the file's statements, spliced in |
//! | `.options key=value \| flag …` (also `.option`, `.opt`) | [`Options`] |
//! | `.print tran ITEM…` | [`Print`] of [`PrintItem`]s kept as text |
//! | `.end` | stops reading |
//!
//! `.tran`, `.op`, `.ic`, `.options` and `.print` are not allowed inside
//! a `.subckt`. An include path is relative to the directory of the file
//! that includes it; missing files and include loops are errors located
//! at the file name on the `.include` line. Another directive is an error
//! with a "did you mean" among the known ones (or "not supported" for
//! SPICE directives such as `.ac` or `.lib`).
//!
//! ## Element arguments
//!
//! [`Element::args`] holds the tokens after the name read with
//! [`ArgList::parse`], in order:
//!
//! - [`Arg::Value`]: a positional [`Value`]: a word ([`ValueKind::Word`]),
//!   a number ([`ValueKind::Number`], with its text kept since node `1` is
//!   a number too), an expression ([`ValueKind::Expr`], parsed) or a
//!   string; [`ArgList::positional`] iterates them;
//! - [`Arg::Pair`]: `key=value` ([`ArgList::pairs`], [`ArgList::pair`]);
//! - [`Arg::Group`]: `NAME(…)` or `(…)`, with its inner arguments, e.g.
//!   `PULSE(0 1 1n)` ([`ArgList::groups`], [`ArgList::group`],
//!   [`Group::values`]).
//!
//! A bare `params:` is skipped, commas only separate.
//!
//! ## Parameters
//!
//! `.param` and `.subckt` defaults are [`Expr`]s (see [`expr`] for the
//! operators and functions): `a=1k`, `b={2*a}`, `c='a+b'`, or bare with
//! spaces, `d = a * 2`. [`Scope::define_all`] evaluates a list of
//! definitions in dependency order (so the order in the deck does not
//! matter; the last definition of a name wins; cycles are errors);
//! [`Scope::child`] chains a subcircuit instance's scope over the global
//! one. [`Value::eval`] evaluates an element value: a number, an
//! expression, or a word looked up as a parameter name.
//!
//! ## Errors
//!
//! Parsing stops at the first error, a [`ParseError`] whose every variant
//! but [`ParseError::ReadFile`] (the deck itself unreadable) carries a
//! [`Span`]. [`ParseError::render`] gives `FILE:LINE:COL: message`, then
//! the line quoted with a caret under the column. [`Expr::eval`] returns
//! an [`EvalError`] without a position; [`EvalError::at`] attaches one.
//! No input makes the parser panic: nesting of parentheses and
//! expressions is bounded, and every index is checked.
#![warn(missing_docs)]

pub mod args;
pub mod deck;
pub mod elaborate;
pub mod error;
pub mod expr;
pub mod lexer;
pub mod names;
pub mod number;
pub mod parser;
pub mod scope;
pub mod short;
pub mod signal;
pub mod source;
pub mod study;

pub use args::{Arg, ArgList, Group, Pair, Value, ValueKind};
pub use deck::{
    Deck, Element, Ic, IcEntry, Ident, Model, Op, OptionItem, Options, ParamDef, Params, Print, PrintItem, Statement,
    Subckt, Tran,
};
pub use error::ParseError;
pub use expr::{BinaryOp, EvalError, Expr, ExprError, Func, UnaryOp};
pub use lexer::{tokenize, Token, TokenKind};
pub use number::{looks_numeric, parse_number};
pub use parser::{parse_file, parse_str, DIRECTIVES};
pub use scope::Scope;
pub use short::ShortStr;
pub use source::{FileId, SourceFile, SourceMap, Span};
