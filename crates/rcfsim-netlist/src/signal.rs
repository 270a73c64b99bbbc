//! What a `.meas` reads at each output row: a `.print` item (`veh.speed`,
//! `v(a,b)`), or an expression of items and parameters, written
//! `{v(a)*i(v1)}`, `'…'` or ngspice's `par('…')`.
//!
//! In an expression, `v(…)`, `i(…)` and dotted names (`eng.fuel`,
//! `x1.r1.i`) are items, read from the row; a bare name is a parameter, as
//! in `.param` (a node is written `v(node)`). Each item becomes the
//! parameter [`item_name`]`(k)` of an ordinary [`Expr`], so evaluating it
//! is the evaluator of `.param`s, over a scope holding the row's values.

use crate::deck::PrintItem;
use crate::error::ParseError;
use crate::expr::Expr;
use crate::lexer::Token;
use crate::source::Span;

/// A measure's input.
#[derive(Debug, Clone, PartialEq)]
pub enum Signal {
    /// A `.print` item.
    Item(PrintItem),
    /// An expression of items (boxed: rare, and larger).
    Expr(Box<SignalExpr>),
}

/// An expression of `.print` items and parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct SignalExpr {
    /// The expression; item `k` is the parameter [`item_name`]`(k)`.
    pub expr: Expr,
    /// The items, each once, in order of appearance (spans point into the
    /// expression).
    pub items: Vec<PrintItem>,
    /// As written, without its delimiters.
    pub text: String,
    /// The expression's token.
    pub span: Span,
}

impl Signal {
    /// Where it is written.
    pub fn span(&self) -> Span {
        match self {
            Signal::Item(i) => i.span,
            Signal::Expr(e) => e.span,
        }
    }
}

/// The parameter that stands for item `k` of an expression (no deck's
/// name: `.param` names start with a letter).
pub fn item_name(k: usize) -> String {
    format!("__item{k}")
}

/// Parse the text of expression token `t` (its delimiters stripped) as a
/// signal: items replaced by their parameters, then [`Expr::parse`].
pub(crate) fn parse(t: &Token) -> Result<SignalExpr, ParseError> {
    let chars: Vec<char> = t.text.chars().collect();
    // The body starts one character after the token (its `{` or `'`).
    let body = t.span.shifted(1);
    let mut out = String::with_capacity(t.text.len());
    let mut items: Vec<PrintItem> = Vec::new();
    // (offset in `out`, offset in the original) at each replacement, to
    // point an error of the rewritten text at the original.
    let mut map: Vec<(usize, usize)> = Vec::new();
    let is_word = |c: char| c.is_alphanumeric() || c == '_';
    let mut i = 0;
    while let Some(&c) = chars.get(i) {
        let start = i;
        if crate::expr::starts_number(&chars, i) {
            // A number as the expression lexer reads it (`2.5e-3`, `10k`).
            i = crate::expr::number_end(&chars, i);
            out.extend(&chars[start..i]);
            continue;
        }
        if !(c.is_alphabetic() || c == '_') {
            out.push(c);
            i += 1;
            continue;
        }
        while chars.get(i).is_some_and(|&c| is_word(c)) {
            i += 1;
        }
        // `name.q`, `x1.r1.i`: a dotted name is an item.
        let mut dotted = false;
        while chars.get(i) == Some(&'.') && chars.get(i + 1).is_some_and(|&c| is_word(c)) {
            dotted = true;
            i += 1;
            while chars.get(i).is_some_and(|&c| is_word(c)) {
                i += 1;
            }
        }
        let word: String = chars[start..i].iter().collect();
        let mut end = i;
        if !dotted {
            let mut j = i;
            while chars.get(j).is_some_and(|c| c.is_whitespace()) {
                j += 1;
            }
            let probe = word.eq_ignore_ascii_case("v") || word.eq_ignore_ascii_case("i");
            if !(probe && chars.get(j) == Some(&'(')) {
                out.push_str(&word);
                continue;
            }
            let Some(close) = chars[j..].iter().position(|&c| c == ')') else {
                return Err(ParseError::Expr {
                    span: body.shifted(start),
                    message: format!("'{word}(' without its ')': expected {word}(node) or {word}(name)"),
                });
            };
            end = j + close + 1;
        }
        let text: String = chars[start..end].iter().filter(|c| !c.is_whitespace()).collect();
        let k = match items.iter().position(|it| it.text.eq_ignore_ascii_case(&text)) {
            Some(k) => k,
            None => {
                items.push(PrintItem {
                    text,
                    span: body.shifted(start),
                });
                items.len() - 1
            }
        };
        map.push((out.chars().count(), start));
        out.push_str(&item_name(k));
        map.push((out.chars().count(), end));
        i = end;
    }
    let expr = Expr::parse(&out).map_err(|e| {
        // The original offset: the last replacement's before the error,
        // plus the distance from it.
        let (new, old) = map
            .iter()
            .rev()
            .find(|(n, _)| *n <= e.offset)
            .copied()
            .unwrap_or((0, 0));
        ParseError::Expr {
            span: body.shifted(old + (e.offset - new)),
            message: e.message,
        }
    })?;
    if items.is_empty() {
        return Err(ParseError::Expr {
            span: t.span,
            message: format!(
                "'{}' reads no item: expected v(node), i(name) or name.quantity in it (a constant is a PARAM= measure)",
                t.text
            ),
        });
    }
    Ok(SignalExpr {
        expr,
        items,
        text: t.text.to_string(),
        span: t.span,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lexer::{tokenize, TokenKind};
    use crate::scope::Scope;
    use crate::source::{SourceFile, SourceMap};

    /// `text` in braces at column 10 of line 3, through the lexer.
    fn token(text: &str) -> Token {
        let file = SourceMap::new().add(SourceFile::new("t.cir", ""));
        let t = tokenize(&format!("{:9}{{{text}}}", ""), file, 3).unwrap().remove(0);
        assert_eq!((t.kind, t.span), (TokenKind::Expr, Span::new(file, 3, 10)));
        t
    }

    fn at(t: &Token, col: usize) -> Span {
        Span::new(t.span.file, 3, col)
    }

    /// Items are found, each once, and the rest is an ordinary expression
    /// over them and the parameters: 2·3 + 4·5 − 1e-3·1k·2.
    #[test]
    fn items_become_parameters() {
        let t = token("v(a) * i( v1 ) + eng.fuel*x1.r1.i - 1e-3*k*V(A)");
        let s = parse(&t).unwrap();
        let names: Vec<&str> = s.items.iter().map(|i| i.text.as_str()).collect();
        assert_eq!(names, ["v(a)", "i(v1)", "eng.fuel", "x1.r1.i"]);
        let mut scope = Scope::new();
        for (k, v) in [2.0, 3.0, 4.0, 5.0].iter().enumerate() {
            scope.set(&item_name(k), *v);
        }
        scope.set("k", 1e3);
        assert_eq!(s.expr.eval(&scope).unwrap(), 2.0 * 3.0 + 4.0 * 5.0 - 2.0);
        // Columns of the items point into the expression (after `{`).
        assert_eq!(s.items[2].span, at(&t, 11 + 17));
    }

    /// An error of the rewritten text points at the original character;
    /// an expression with no item, or an unclosed probe, is refused.
    #[test]
    fn errors_point_at_the_original() {
        let t = token("veh.distance + ) 1");
        let Err(ParseError::Expr { span, .. }) = parse(&t) else {
            panic!("expected an expression error");
        };
        assert_eq!(span, at(&t, 11 + 15));
        assert!(matches!(parse(&token("2*k")), Err(ParseError::Expr { .. })));
        assert!(matches!(parse(&token("v(a * 2")), Err(ParseError::Expr { .. })));
    }
}
