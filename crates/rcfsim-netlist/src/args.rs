//! Structured views of a token list: positional [`Value`]s, `key=value`
//! [`Pair`]s and parenthesised [`Group`]s such as `PULSE(0 1 1n)`.
//!
//! The syntax layer does not know what the fields of an element mean (that
//! depends on its letter), so [`ArgList`] only classifies:
//!
//! ```text
//! V1 in 0 DC 5 PULSE(0 5 1n 1n 1n 5u 10u) ic=0
//!    ^^ ^ ^^ ^ ^^^^^^^^^^^^^^^^^^^^^^^^^^^^ ^^^^
//!    value…    group PULSE, 7 inner values  pair
//! ```

use crate::error::ParseError;
use crate::expr::{EvalError, Expr, ExprError};
use crate::lexer::{describe, Token, TokenKind};
use crate::number::{looks_numeric, parse_number};
use crate::scope::Scope;
use crate::short::ShortStr;
use crate::source::Span;
use rcfsim_core::suggest::suggest;

/// Deepest nesting of parenthesised groups.
const MAX_GROUP_DEPTH: usize = 16;

/// What a [`Value`] holds.
#[derive(Debug, Clone, PartialEq)]
pub enum ValueKind {
    /// A word that is a SPICE number (`10k`, `1uF`, `0`), already parsed.
    /// Its text is kept too, as the same word may be a node name.
    Number(f64),
    /// Any other word: a name (`out`, `DC`, `dmod`, `trap`), or something
    /// the elaborator will reject.
    Word,
    /// A `{…}` or `'…'` expression, already parsed (boxed: most values
    /// are numbers and names).
    Expr(Box<Expr>),
    /// A `"…"` string.
    Str,
}

/// One value: a word, number, expression or string, with its source text.
#[derive(Debug, Clone, PartialEq)]
pub struct Value {
    /// What it is.
    pub kind: ValueKind,
    /// The text as written (inside the delimiters for expressions and
    /// strings).
    pub text: ShortStr,
    /// Where it starts.
    pub span: Span,
}

impl Value {
    /// The value of a word, expression or string token. Expressions are
    /// parsed here, so a bad one is an error pointing into it.
    pub fn from_token(token: &Token) -> Result<Value, ParseError> {
        let kind = match token.kind {
            TokenKind::Word => match parse_number(&token.text) {
                Some(v) => ValueKind::Number(v),
                None => ValueKind::Word,
            },
            TokenKind::Expr => ValueKind::Expr(Box::new(
                Expr::parse(&token.text).map_err(|e| expr_error(token.span.shifted(1), e))?,
            )),
            TokenKind::Str => ValueKind::Str,
            _ => {
                return Err(ParseError::Expected {
                    span: token.span,
                    context: "value",
                    expected: "a number, a name, a {expression} or a \"string\"".into(),
                    found: describe(Some(token)),
                })
            }
        };
        Ok(Value {
            kind,
            text: token.text.clone(),
            span: token.span,
        })
    }

    /// The number, when the value is a literal number.
    pub fn as_number(&self) -> Option<f64> {
        match self.kind {
            ValueKind::Number(v) => Some(v),
            _ => None,
        }
    }

    /// True when the value is a word or number written `word`, ignoring
    /// ASCII case (`DC`, `uic`, `0`).
    pub fn is(&self, word: &str) -> bool {
        matches!(self.kind, ValueKind::Word | ValueKind::Number(_)) && self.text.eq_ignore_ascii_case(word)
    }

    /// The text in ASCII lower case.
    pub fn lower(&self) -> String {
        self.text.to_ascii_lowercase()
    }

    /// The value as written, delimiters included.
    pub fn source_text(&self) -> String {
        match self.kind {
            ValueKind::Expr(_) => format!("{{{}}}", self.text),
            ValueKind::Str => format!("\"{}\"", self.text),
            _ => self.text.to_string(),
        }
    }

    /// The numeric value in `scope`: a number as is, an expression
    /// evaluated, and a word looked up as a parameter name (HSPICE style).
    /// Use [`EvalError::at`] with [`Value::span`] to locate an error.
    pub fn eval(&self, scope: &Scope<'_>) -> Result<f64, EvalError> {
        match &self.kind {
            ValueKind::Number(v) => Ok(*v),
            ValueKind::Expr(e) => e.eval(scope),
            ValueKind::Word if looks_numeric(&self.text) => Err(EvalError::BadNumber {
                text: self.text.to_string(),
            }),
            ValueKind::Word => scope.get(&self.text).ok_or_else(|| EvalError::NotANumber {
                text: self.text.to_string(),
                suggestion: suggest(&self.text, scope.names()).map(str::to_string),
            }),
            ValueKind::Str => Err(EvalError::NotANumber {
                text: self.source_text(),
                suggestion: None,
            }),
        }
    }

    /// An error when the value is a word that starts like a number but is
    /// not one (`1..5`, `2*a` outside braces), or a string.
    pub(crate) fn check_numeric(&self) -> Result<(), ParseError> {
        match self.kind {
            ValueKind::Word if looks_numeric(&self.text) => Err(bad_number(&self.text, self.span)),
            ValueKind::Str => Err(ParseError::Expected {
                span: self.span,
                context: "value",
                expected: "a number, a parameter name or a {expression}".into(),
                found: format!("the string {}", self.source_text()),
            }),
            _ => Ok(()),
        }
    }
}

/// A [`ParseError::BadNumber`] for `text`, with a hint when it looks like
/// an expression written without braces.
pub(crate) fn bad_number(text: &str, span: Span) -> ParseError {
    let body = text.strip_prefix(['+', '-']).unwrap_or(text);
    let hint = if body.contains(['*', '/', '+', '-', '^']) {
        "; write expressions in braces, e.g. {2*a}"
    } else {
        ""
    };
    ParseError::BadNumber {
        span,
        text: text.to_string(),
        hint,
    }
}

/// A syntax error in an expression whose first character is at `start`.
pub(crate) fn expr_error(start: Span, e: ExprError) -> ParseError {
    ParseError::Expr {
        span: start.shifted(e.offset),
        message: e.message,
    }
}

/// `key=value`.
#[derive(Debug, Clone, PartialEq)]
pub struct Pair {
    /// The key as written; compare with [`Pair::is`].
    pub key: ShortStr,
    /// Where the key is.
    pub span: Span,
    /// The value.
    pub value: Value,
}

impl Pair {
    /// True when the key is `key`, ignoring ASCII case.
    pub fn is(&self, key: &str) -> bool {
        self.key.eq_ignore_ascii_case(key)
    }
}

/// A parenthesised group, usually named by the word before it:
/// `PULSE(0 1 1n)`, `V(a,b)`, `D(IS=1e-14 N=1)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// The word before `(` (with or without space between), if any.
    pub name: Option<ShortStr>,
    /// Where the group starts (its name, or the `(`).
    pub span: Span,
    /// What is inside; commas only separate.
    pub args: ArgList,
}

impl Group {
    /// True when the group is named `name`, ignoring ASCII case.
    pub fn is(&self, name: &str) -> bool {
        self.name.as_ref().is_some_and(|n| n.eq_ignore_ascii_case(name))
    }

    /// The inner positional values (`PULSE(0 1 1n)` → `0`, `1`, `1n`).
    pub fn values(&self) -> impl Iterator<Item = &Value> {
        self.args.positional()
    }
}

/// One argument of an [`ArgList`].
#[derive(Debug, Clone, PartialEq)]
pub enum Arg {
    /// A positional value.
    Value(Value),
    /// `key=value` (boxed: the largest argument and the rarest).
    Pair(Box<Pair>),
    /// `name(…)` or `(…)`.
    Group(Group),
}

impl Arg {
    /// Where the argument starts.
    pub fn span(&self) -> Span {
        match self {
            Arg::Value(v) => v.span,
            Arg::Pair(p) => p.span,
            Arg::Group(g) => g.span,
        }
    }

    /// The argument as written, without spaces: `10k`, `ic=0`,
    /// `PULSE(0,1,1n)`, `v(a,b)`.
    pub fn source_text(&self) -> String {
        match self {
            Arg::Value(v) => v.source_text(),
            Arg::Pair(p) => format!("{}={}", p.key, p.value.source_text()),
            Arg::Group(g) => {
                let inner: Vec<String> = g.args.iter().map(Arg::source_text).collect();
                format!("{}({})", g.name.as_deref().unwrap_or(""), inner.join(","))
            }
        }
    }
}

/// A token list read as arguments, in source order.
///
/// Rules: `WORD = VALUE` is a [`Pair`] (the value a word, number,
/// expression or string; a word that starts like a number must be one);
/// `WORD ( … )` and `( … )` are [`Group`]s, read recursively; commas only
/// separate; a bare `params:` keyword (as on `.subckt` and `X` lines) is
/// skipped; every other word, expression or string is a positional
/// [`Value`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ArgList(pub Vec<Arg>);

impl ArgList {
    /// Read `tokens` as arguments.
    pub fn parse(tokens: &[Token]) -> Result<ArgList, ParseError> {
        let mut pos = 0;
        read_args(tokens, &mut pos, None, 0)
    }

    /// All arguments in order.
    pub fn iter(&self) -> std::slice::Iter<'_, Arg> {
        self.0.iter()
    }

    /// Number of arguments.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The positional values, in order (node names, `DC`, `5`, a model
    /// name…), skipping pairs and groups.
    pub fn positional(&self) -> impl Iterator<Item = &Value> {
        self.0.iter().filter_map(|a| match a {
            Arg::Value(v) => Some(v),
            _ => None,
        })
    }

    /// The `key=value` pairs, in order.
    pub fn pairs(&self) -> impl Iterator<Item = &Pair> {
        self.0.iter().filter_map(|a| match a {
            Arg::Pair(p) => Some(&**p),
            _ => None,
        })
    }

    /// The parenthesised groups, in order.
    pub fn groups(&self) -> impl Iterator<Item = &Group> {
        self.0.iter().filter_map(|a| match a {
            Arg::Group(g) => Some(g),
            _ => None,
        })
    }

    /// The last pair with key `key` (ASCII case ignored): as in SPICE, a
    /// repeated key overrides.
    pub fn pair(&self, key: &str) -> Option<&Pair> {
        self.pairs().filter(|p| p.is(key)).last()
    }

    /// The first group named `name` (ASCII case ignored).
    pub fn group(&self, name: &str) -> Option<&Group> {
        self.groups().find(|g| g.is(name))
    }
}

impl<'a> IntoIterator for &'a ArgList {
    type Item = &'a Arg;
    type IntoIter = std::slice::Iter<'a, Arg>;
    fn into_iter(self) -> Self::IntoIter {
        self.0.iter()
    }
}

/// Read a group whose `(` (`paren`, after the optional `name`) was just
/// consumed.
fn read_group(
    tokens: &[Token],
    pos: &mut usize,
    name: Option<&Token>,
    paren: &Token,
    depth: usize,
) -> Result<Group, ParseError> {
    if depth >= MAX_GROUP_DEPTH {
        return Err(ParseError::Expected {
            span: paren.span,
            context: "arguments",
            expected: format!("at most {MAX_GROUP_DEPTH} levels of parentheses"),
            found: "deeper nesting".into(),
        });
    }
    let args = read_args(tokens, pos, Some(paren), depth + 1)?;
    Ok(Group {
        name: name.map(|n| n.text.clone()),
        span: name.unwrap_or(paren).span,
        args,
    })
}

/// Read arguments from `tokens[*pos..]` up to the `)` closing `open` (or
/// the end when `open` is `None`).
fn read_args(tokens: &[Token], pos: &mut usize, open: Option<&Token>, depth: usize) -> Result<ArgList, ParseError> {
    // A statement's own list is kept in the deck: sized for its tokens (an
    // upper bound, exact for a line of plain values) rather than by doubling.
    let mut args = match open {
        None => Vec::with_capacity(tokens.len().saturating_sub(*pos)),
        Some(_) => Vec::new(),
    };
    while let Some(t) = tokens.get(*pos) {
        let next = tokens.get(*pos + 1).map(|t| t.kind);
        match t.kind {
            TokenKind::Comma => *pos += 1,
            TokenKind::RParen => {
                if open.is_some() {
                    *pos += 1;
                    return Ok(ArgList(args));
                }
                return Err(ParseError::UnexpectedChar {
                    span: t.span,
                    found: ')',
                    expected: "a ')' without an opening '('",
                });
            }
            TokenKind::Equals => {
                return Err(ParseError::Expected {
                    span: t.span,
                    context: "key=value",
                    expected: "a name before '='".into(),
                    found: describe(Some(t)),
                })
            }
            TokenKind::Word if next == Some(TokenKind::Equals) => {
                let value_token = tokens.get(*pos + 2);
                let value = match value_token {
                    Some(v) if matches!(v.kind, TokenKind::Word | TokenKind::Expr | TokenKind::Str) => {
                        Value::from_token(v)?
                    }
                    _ => {
                        return Err(ParseError::Expected {
                            span: value_token.map_or(tokens[*pos + 1].span.shifted(1), |v| v.span),
                            context: "key=value",
                            expected: format!("a value after '{}='", t.text),
                            found: describe(value_token),
                        })
                    }
                };
                // A word value may be a name (`method=trap`), but not a mistyped number.
                if value.kind == ValueKind::Word && looks_numeric(&value.text) {
                    return Err(bad_number(&value.text, value.span));
                }
                args.push(Arg::Pair(Box::new(Pair {
                    key: t.text.clone(),
                    span: t.span,
                    value,
                })));
                *pos += 3;
            }
            TokenKind::LParen => {
                *pos += 1;
                args.push(Arg::Group(read_group(tokens, pos, None, t, depth)?));
            }
            TokenKind::Word if next == Some(TokenKind::LParen) => {
                *pos += 2;
                let group = read_group(tokens, pos, Some(t), &tokens[*pos - 1], depth)?;
                args.push(Arg::Group(group));
            }
            TokenKind::Word if t.text.eq_ignore_ascii_case("params:") => *pos += 1,
            TokenKind::Word | TokenKind::Expr | TokenKind::Str => {
                args.push(Arg::Value(Value::from_token(t)?));
                *pos += 1;
            }
        }
    }
    match open {
        Some(paren) => Err(ParseError::Unterminated {
            span: paren.span,
            what: "'(' group",
            expected: "a closing ')' before the end of the statement",
        }),
        None => {
            args.shrink_to_fit();
            Ok(ArgList(args))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lexer::tokenize;
    use crate::source::{SourceFile, SourceMap};

    fn args(line: &str) -> Result<ArgList, ParseError> {
        let id = SourceMap::new().add(SourceFile::new("t", ""));
        ArgList::parse(&tokenize(line, id, 1)?)
    }

    #[test]
    fn classifies_positional_groups_and_pairs() {
        let a = args("in 0 DC 5 PULSE(0 5 1n 1n 1n 5u 10u) ic = 0 tc1={2*x}").unwrap();
        let pos: Vec<_> = a.positional().map(|v| v.text.as_str()).collect();
        assert_eq!(pos, ["in", "0", "DC", "5"]);
        assert_eq!(a.positional().nth(3).unwrap().as_number(), Some(5.0));
        assert!(a.positional().nth(2).unwrap().is("dc"));
        let g = a.group("pulse").unwrap();
        let inner: Vec<_> = g.values().map(|v| v.as_number().unwrap()).collect();
        assert_eq!(inner, [0.0, 5.0, 1e-9, 1e-9, 1e-9, 5e-6, 10e-6]);
        assert_eq!(a.pair("IC").unwrap().value.as_number(), Some(0.0));
        assert!(matches!(a.pair("tc1").unwrap().value.kind, ValueKind::Expr(_)));
        assert_eq!(a.len(), 7);
        let texts: Vec<_> = a.iter().map(Arg::source_text).collect();
        assert_eq!(
            texts,
            ["in", "0", "DC", "5", "PULSE(0,5,1n,1n,1n,5u,10u)", "ic=0", "tc1={2*x}"]
        );
    }

    #[test]
    fn groups_with_space_commas_and_pairs_inside() {
        let a = args("D (IS=1e-14, N=1.5) v(a,b) (1 2)").unwrap();
        let groups: Vec<_> = a.groups().collect();
        assert_eq!(groups.len(), 3);
        assert!(groups[0].is("d"));
        assert_eq!(groups[0].args.pair("is").unwrap().value.as_number(), Some(1e-14));
        assert_eq!(
            groups[1].values().map(|v| v.text.as_str()).collect::<Vec<_>>(),
            ["a", "b"]
        );
        assert_eq!(groups[2].name, None);
        assert_eq!(a.positional().count(), 0);
    }

    #[test]
    fn params_keyword_is_skipped_and_repeated_keys_override() {
        let a = args("a b sub params: r=1 r=2").unwrap();
        assert_eq!(a.positional().count(), 3);
        assert_eq!(a.pair("r").unwrap().value.as_number(), Some(2.0));
    }

    #[test]
    fn errors() {
        let e = args("a b )").unwrap_err();
        assert!(
            matches!(e, ParseError::UnexpectedChar { found: ')', span, .. } if span.col == 5),
            "{e:?}"
        );
        let e = args("PULSE(0 1").unwrap_err();
        assert!(
            matches!(e, ParseError::Unterminated { span, .. } if span.col == 6),
            "{e:?}"
        );
        let e = args("= 1").unwrap_err();
        assert!(matches!(e, ParseError::Expected { .. }), "{e:?}");
        let e = args("ic=").unwrap_err();
        assert!(e.to_string().contains("expected a value after 'ic='"), "{e}");
        let e = args("ic=1..2").unwrap_err();
        assert!(
            matches!(e, ParseError::BadNumber { span, .. } if span.col == 4),
            "{e:?}"
        );
        let e = args("r=2*a").unwrap_err();
        assert!(e.to_string().contains("braces"), "{e}");
        let e = args("r={2*}").unwrap_err();
        assert!(matches!(e, ParseError::Expr { span, .. } if span.col == 6), "{e:?}");
        let deep = format!("{}1{}", "(".repeat(100), ")".repeat(100));
        assert!(args(&deep).is_err());
    }

    #[test]
    fn value_eval() {
        let mut s = Scope::new();
        s.set("vdd", 5.0);
        let a = args("10k {vdd/2} VDD vdx 1..2 \"s\"").unwrap();
        let v: Vec<_> = a.positional().map(|v| v.eval(&s)).collect();
        assert_eq!(v[0], Ok(1e4));
        assert_eq!(v[1], Ok(2.5));
        assert_eq!(v[2], Ok(5.0));
        assert_eq!(
            v[3],
            Err(EvalError::NotANumber {
                text: "vdx".into(),
                suggestion: Some("vdd".into())
            })
        );
        assert!(matches!(v[4], Err(EvalError::BadNumber { .. })));
        assert!(v[5].is_err());
    }
}
