//! The directives of studies, parsed: `.stop when CONDITION` (ngspice's
//! `stop when`). (`.step` and `.meas` join it here.)
//!
//! A condition is `SIDE OP SIDE` with `OP` one of `>`, `<`, `>=`, `<=`,
//! `=`: `.stop when abat.soc < 0.2`, `.stop when v(out) > 12`,
//! `.stop when v(a) = v(b)`. A side is a `.print` item (`v(out)`,
//! `v(a,b)`, `i(l1)`, `abat.soc`, a node name) or a value: a number or a
//! `{expression}` of parameters (`{soc_min}`).

use crate::args::Value;
use crate::deck::PrintItem;
use crate::elaborate::DeckError;
use crate::error::ParseError;
use crate::lexer::{describe, Token, TokenKind};
use crate::source::Span;

const STOP_USAGE: &str = ".stop when ITEM > VALUE (or <, >=, <=, =; ITEM a .print item, VALUE a number, a \
                          {expression} or another item)";

/// How the sides of a condition compare (`>=` is `>`: a crossing is
/// located to an instant, where the two are equal).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Comparison {
    /// `>` or `>=`.
    Above,
    /// `<` or `<=`.
    Below,
    /// `=`: the first crossing, either way.
    Crosses,
}

/// One side of a condition.
#[derive(Debug, Clone, PartialEq)]
pub enum Operand {
    /// A `.print` item.
    Item(PrintItem),
    /// A number or an `{expression}`.
    Value(Value),
}

/// `.stop when LHS OP RHS`.
#[derive(Debug, Clone, PartialEq)]
pub struct Stop {
    /// Left side.
    pub lhs: Operand,
    /// The comparison.
    pub compare: Comparison,
    /// Right side.
    pub rhs: Operand,
    /// The condition as written, without the blanks (`abat.soc<0.2`).
    pub text: String,
    /// The directive.
    pub span: Span,
}

/// Parse the rest of a `.stop` line (`head` is `.stop`, `end` the line's
/// end).
pub(crate) fn stop(head: &Token, rest: &[Token], end: Span) -> Result<Stop, ParseError> {
    let expected = |span: Span, found: Option<&Token>, what: &str| ParseError::Expected {
        span,
        context: ".stop",
        expected: format!("{what} (usage: {STOP_USAGE})"),
        found: describe(found),
    };
    let Some((when, cond)) = rest.split_first().filter(|(w, _)| w.is("when")) else {
        return Err(expected(rest.first().map_or(end, |t| t.span), rest.first(), "'when'"));
    };
    let cond_span = cond.first().map_or(end, |t| t.span);
    let Some((lhs, compare, rhs)) = split_comparison(cond) else {
        return Err(expected(cond_span, cond.first(), "a comparison"));
    };
    let lhs = match operand(&lhs) {
        Some(r) => r?,
        None => return Err(expected(when.span, None, "an item or a value before the comparison")),
    };
    let rhs = match operand(&rhs) {
        Some(r) => r?,
        None => return Err(expected(end, None, "an item or a value after the comparison")),
    };
    let text = cond.iter().map(|t| t.source_text()).collect::<String>();
    Ok(Stop {
        lhs,
        compare,
        rhs,
        text,
        span: head.span,
    })
}

/// Split the tokens of a condition at its comparison (outside parentheses):
/// the tokens before, the comparison, the tokens after. A word holding the
/// operator (`v(out)>12`, `>=12`) is split around it.
fn split_comparison(tokens: &[Token]) -> Option<(Vec<Token>, Comparison, Vec<Token>)> {
    let mut depth = 0usize;
    for (k, t) in tokens.iter().enumerate() {
        match t.kind {
            TokenKind::LParen => depth += 1,
            TokenKind::RParen => depth = depth.saturating_sub(1),
            TokenKind::Equals if depth == 0 => {
                let before = tokens[..k].to_vec();
                return Some((before, Comparison::Crosses, tokens[k + 1..].to_vec()));
            }
            TokenKind::Word if depth == 0 => {
                let Some(at) = t.text.find(['<', '>']) else { continue };
                let op = if t.text[at..].starts_with('>') {
                    Comparison::Above
                } else {
                    Comparison::Below
                };
                let mut before = tokens[..k].to_vec();
                if at > 0 {
                    before.push(word(t, 0, &t.text[..at]));
                }
                // `>=`: the `=` is a token of its own, or a word's first
                // character after the operator.
                let mut after_text = &t.text[at + 1..];
                let mut skip = 0;
                if after_text.is_empty() && tokens.get(k + 1).is_some_and(|n| n.kind == TokenKind::Equals) {
                    skip = 1;
                } else if let Some(r) = after_text.strip_prefix('=') {
                    after_text = r;
                }
                let mut after = Vec::new();
                if !after_text.is_empty() {
                    after.push(word(t, t.text.len() - after_text.len(), after_text));
                }
                after.extend_from_slice(&tokens[k + 1 + skip..]);
                return Some((before, op, after));
            }
            _ => {}
        }
    }
    None
}

/// The part of word `t` from byte `from` on, as a word of its own.
fn word(t: &Token, from: usize, text: &str) -> Token {
    Token {
        kind: TokenKind::Word,
        text: text.to_string(),
        span: t.span.shifted(t.text[..from].chars().count()),
    }
}

/// One side: a single number or expression token is a value; otherwise the
/// tokens must read as a `.print` item (`name`, `name.q`, `v(a)`, `v(a,b)`).
/// `None` for an empty side.
fn operand(tokens: &[Token]) -> Option<Result<Operand, ParseError>> {
    let first = tokens.first()?;
    if let [t] = tokens {
        if t.kind == TokenKind::Expr || (t.kind == TokenKind::Word && crate::number::parse_number(&t.text).is_some()) {
            return Some(Value::from_token(t).map(Operand::Value));
        }
    }
    let item_like = match tokens {
        [t] => t.kind == TokenKind::Word,
        [name, open, inner @ .., close] => {
            name.kind == TokenKind::Word
                && open.kind == TokenKind::LParen
                && close.kind == TokenKind::RParen
                && !inner.is_empty()
                && inner
                    .iter()
                    .all(|x| matches!(x.kind, TokenKind::Word | TokenKind::Comma))
        }
        _ => false,
    };
    if !item_like {
        return Some(Err(ParseError::Expected {
            span: first.span,
            context: ".stop",
            expected: format!("a .print item or a value (usage: {STOP_USAGE})"),
            found: format!("'{}'", tokens.iter().map(|t| t.source_text()).collect::<String>()),
        }));
    }
    Some(Ok(Operand::Item(PrintItem {
        text: tokens.iter().map(|t| t.source_text()).collect(),
        span: first.span,
    })))
}

/// One side of an elaborated condition: an item, or a value evaluated in
/// the deck's global scope.
#[derive(Debug, Clone, PartialEq)]
pub enum StopOperand {
    /// A `.print` item, resolved against the simulator when it is built.
    Item(PrintItem),
    /// A number.
    Value(f64),
}

/// An elaborated `.stop` condition.
#[derive(Debug, Clone, PartialEq)]
pub struct StopCondition {
    /// Left side.
    pub lhs: StopOperand,
    /// The comparison.
    pub compare: Comparison,
    /// Right side.
    pub rhs: StopOperand,
    /// As written, without blanks.
    pub text: String,
    /// The directive.
    pub span: Span,
}

/// Evaluate the values of `.stop` in `scope`.
pub(crate) fn elaborate_stop(s: &Stop, scope: &crate::scope::Scope<'_>) -> Result<StopCondition, DeckError> {
    let side = |o: &Operand| match o {
        Operand::Item(i) => Ok(StopOperand::Item(i.clone())),
        Operand::Value(v) => v.eval(scope).map(StopOperand::Value).map_err(|e| DeckError::At {
            span: v.span,
            message: format!(".stop: {e}"),
        }),
    };
    if let (Operand::Value(_), Operand::Value(_)) = (&s.lhs, &s.rhs) {
        return Err(DeckError::At {
            span: s.span,
            message: format!(
                ".stop when {}: both sides are values, so the condition never changes; expected a .print item \
                 on one side",
                s.text
            ),
        });
    }
    Ok(StopCondition {
        lhs: side(&s.lhs)?,
        compare: s.compare,
        rhs: side(&s.rhs)?,
        text: s.text.clone(),
        span: s.span,
    })
}
