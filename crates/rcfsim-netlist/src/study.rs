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
pub use crate::signal::Signal;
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
        text: text.into(),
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

const MEAS_USAGE: &str = ".meas tran NAME FIND ITEM AT=T | FIND ITEM WHEN ITEM=V [RISE|FALL|CROSS=N|LAST] [TD=T] | \
                          WHEN ITEM=V [...] | MAX|MIN|PP|AVG|RMS|INTEG ITEM [FROM=T] [TO=T] | TRIG ITEM VAL=V [...] \
                          TARG ITEM VAL=V [...] | PARAM='EXPRESSION'; ITEM a .print item or an {expression} of \
                          items";

/// A crossing as written: `ITEM=VALUE` (or `VAL=VALUE` after TRIG/TARG)
/// and its counting options.
#[derive(Debug, Clone, PartialEq)]
pub struct Crossing {
    /// The level.
    pub level: Value,
    /// RISE, FALL or CROSS (CROSS when none is given).
    pub edge: rcfsim_core::measure::Edge,
    /// Which one: a number (`RISE=2`) or `LAST`; the first when none.
    pub nth: Option<Value>,
    /// `TD=`: crossings before this time do not count.
    pub td: Option<Value>,
}

/// What a `.meas` line computes, as written.
#[derive(Debug, Clone, PartialEq)]
pub enum MeasKind {
    /// `FIND ITEM AT=T`.
    FindAt(Signal, Value),
    /// `FIND ITEM WHEN ITEM2=V …`.
    FindWhen(Signal, Signal, Crossing),
    /// `WHEN ITEM=V …`.
    When(Signal, Crossing),
    /// `MAX|MIN|PP|AVG|RMS|INTEG ITEM [FROM=] [TO=]`.
    Stat(rcfsim_core::measure::Stat, Signal, Option<Value>, Option<Value>),
    /// `TRIG ITEM VAL=V … TARG ITEM VAL=V …` (boxed: the largest).
    TrigTarg(Box<(Signal, Crossing, Signal, Crossing)>),
    /// `PARAM='EXPRESSION'` of parameters and earlier measures.
    Param(Value),
}

/// `.meas tran NAME …` (also `.measure`).
#[derive(Debug, Clone, PartialEq)]
pub struct Meas {
    /// The measure's name (lower case: it is a name in expressions).
    pub name: String,
    /// What it computes.
    pub kind: MeasKind,
    /// The directive.
    pub span: Span,
}

/// A cursor over a `.meas` line's tokens.
struct Cursor<'a> {
    tokens: &'a [Token],
    at: usize,
    end: Span,
}

impl<'a> Cursor<'a> {
    fn peek(&self) -> Option<&'a Token> {
        self.tokens.get(self.at)
    }

    fn span(&self) -> Span {
        self.peek().map_or(self.end, |t| t.span)
    }

    fn error(&self, what: &str) -> ParseError {
        ParseError::Expected {
            span: self.span(),
            context: ".meas",
            expected: format!("{what} (usage: {MEAS_USAGE})"),
            found: describe(self.peek()),
        }
    }

    /// The next word, if it is `word` (any case).
    fn eat(&mut self, word: &str) -> bool {
        if self.peek().is_some_and(|t| t.is(word)) {
            self.at += 1;
            true
        } else {
            false
        }
    }

    /// A `.print` item: a word, or `name(args)`.
    fn item(&mut self) -> Result<Signal, ParseError> {
        // `{expr}`, `'expr'`, ngspice's `par('expr')`.
        let t = &self.tokens[self.at.min(self.tokens.len())..];
        match t {
            [e, ..] if e.kind == TokenKind::Expr => {
                self.at += 1;
                return Ok(Signal::Expr(Box::new(crate::signal::parse(e)?)));
            }
            [p, open, e, close, ..]
                if p.is("par")
                    && open.kind == TokenKind::LParen
                    && e.kind == TokenKind::Expr
                    && close.kind == TokenKind::RParen =>
            {
                self.at += 4;
                return Ok(Signal::Expr(Box::new(crate::signal::parse(e)?)));
            }
            _ => {}
        }
        let Some(first) = self.peek().filter(|t| t.kind == TokenKind::Word) else {
            return Err(self.error("a .print item (v(node), i(name), name.quantity) or an {expression} of items"));
        };
        let start = self.at;
        self.at += 1;
        if self.peek().is_some_and(|t| t.kind == TokenKind::LParen) {
            let close = self.tokens[self.at..].iter().position(|t| t.kind == TokenKind::RParen);
            let Some(close) = close else {
                return Err(self.error("')' closing the item"));
            };
            self.at += close + 1;
        }
        Ok(Signal::Item(PrintItem {
            text: self.tokens[start..self.at].iter().map(|t| t.source_text()).collect(),
            span: first.span,
        }))
    }

    /// `=` then a value.
    fn equals_value(&mut self) -> Result<Value, ParseError> {
        if self.peek().is_none_or(|t| t.kind != TokenKind::Equals) {
            return Err(self.error("'='"));
        }
        self.at += 1;
        match self.peek() {
            Some(t) if matches!(t.kind, TokenKind::Word | TokenKind::Expr) => {
                self.at += 1;
                Value::from_token(t)
            }
            _ => Err(self.error("a value after '='")),
        }
    }

    /// `KEY=VALUE` for one of `keys`: the key (lower case) and the value.
    fn option(&mut self, keys: &[&str]) -> Result<Option<(String, Value)>, ParseError> {
        let Some(t) = self.peek() else { return Ok(None) };
        let Some(key) = keys.iter().find(|k| t.is(k)) else {
            return Ok(None);
        };
        self.at += 1;
        Ok(Some((key.to_string(), self.equals_value()?)))
    }

    /// The counting options of a crossing: `RISE=n`, `FALL=n`, `CROSS=n`
    /// (`n` or `LAST`), `TD=t`.
    fn crossing(&mut self, level: Value) -> Result<Crossing, ParseError> {
        use rcfsim_core::measure::Edge;
        let mut c = Crossing {
            level,
            edge: Edge::Cross,
            nth: None,
            td: None,
        };
        while let Some((key, v)) = self.option(&["rise", "fall", "cross", "td"])? {
            match key.as_str() {
                "td" => c.td = Some(v),
                _ if c.nth.is_some() => return Err(self.error("one of RISE, FALL and CROSS")),
                k => {
                    c.edge = match k {
                        "rise" => Edge::Rise,
                        "fall" => Edge::Fall,
                        _ => Edge::Cross,
                    };
                    c.nth = Some(v);
                }
            }
        }
        Ok(c)
    }
}

/// Parse the rest of a `.meas` line.
pub(crate) fn meas(head: &Token, rest: &[Token], end: Span) -> Result<Meas, ParseError> {
    use rcfsim_core::measure::Stat;
    let mut c = Cursor {
        tokens: rest,
        at: 0,
        end,
    };
    if !c.eat("tran") {
        return Err(c.error("the analysis 'tran'"));
    }
    let name = match c.peek() {
        Some(t) if t.kind == TokenKind::Word && t.text.starts_with(|ch: char| ch.is_ascii_alphabetic()) => {
            c.at += 1;
            t.text.to_ascii_lowercase()
        }
        _ => return Err(c.error("the measure's name")),
    };
    let stat = |w: &str| match w {
        "max" => Some(Stat::Max),
        "min" => Some(Stat::Min),
        "pp" => Some(Stat::Pp),
        "avg" => Some(Stat::Avg),
        "rms" => Some(Stat::Rms),
        "integ" | "integral" => Some(Stat::Integ),
        _ => None,
    };
    let Some(word) = c.peek().filter(|t| t.kind == TokenKind::Word).map(|t| t.lower()) else {
        return Err(c.error("FIND, WHEN, MAX, MIN, PP, AVG, RMS, INTEG, TRIG or PARAM"));
    };
    c.at += 1;
    let kind = if word == "find" {
        let y = c.item()?;
        if let Some((_, at)) = c.option(&["at"])? {
            MeasKind::FindAt(y, at)
        } else if c.eat("when") {
            let z = c.item()?;
            let level = c.equals_value()?;
            MeasKind::FindWhen(y, z, c.crossing(level)?)
        } else {
            return Err(c.error("AT=T or WHEN ITEM=V after FIND ITEM"));
        }
    } else if word == "when" {
        let y = c.item()?;
        let level = c.equals_value()?;
        MeasKind::When(y, c.crossing(level)?)
    } else if let Some(s) = stat(&word) {
        let y = c.item()?;
        let (mut from, mut to) = (None, None);
        while let Some((key, v)) = c.option(&["from", "to"])? {
            if key == "from" {
                from = Some(v);
            } else {
                to = Some(v);
            }
        }
        MeasKind::Stat(s, y, from, to)
    } else if word == "trig" {
        let trig = c.item()?;
        let Some((_, tv)) = c.option(&["val"])? else {
            return Err(c.error("VAL=V after TRIG ITEM"));
        };
        let tc = c.crossing(tv)?;
        if !c.eat("targ") {
            return Err(c.error("TARG ITEM VAL=V"));
        }
        let targ = c.item()?;
        let Some((_, gv)) = c.option(&["val"])? else {
            return Err(c.error("VAL=V after TARG ITEM"));
        };
        let gc = c.crossing(gv)?;
        MeasKind::TrigTarg(Box::new((trig, tc, targ, gc)))
    } else if word == "param" {
        MeasKind::Param(c.equals_value()?)
    } else {
        c.at -= 1;
        return Err(c.error("FIND, WHEN, MAX, MIN, PP, AVG, RMS, INTEG, TRIG or PARAM"));
    };
    if c.peek().is_some() {
        return Err(c.error("the end of the line"));
    }
    Ok(Meas {
        name,
        kind,
        span: head.span,
    })
}

/// What an elaborated measure needs.
#[derive(Debug, Clone, PartialEq)]
pub enum MeasureKind {
    /// A computation over the output rows of these signals (one or two).
    Rows(rcfsim_core::measure::Kind, Vec<Signal>),
    /// An expression of parameters and earlier measures, after the run.
    Param(crate::expr::Expr),
}

/// An elaborated `.meas`: its numbers evaluated in the deck's scope.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasSpec {
    /// The name (lower case).
    pub name: String,
    /// What it computes.
    pub kind: MeasureKind,
    /// The directive.
    pub span: Span,
}

/// Evaluate the numbers of a `.meas` in `scope`.
pub(crate) fn elaborate_meas(m: &Meas, scope: &crate::scope::Scope<'_>) -> Result<MeasSpec, DeckError> {
    use rcfsim_core::measure::{Kind, Nth, When};
    let num = |v: &Value, what: &str| {
        v.eval(scope).map_err(|e| DeckError::At {
            span: v.span,
            message: format!(".meas {}: {what}: {e}", m.name),
        })
    };
    let when = |c: &Crossing| -> Result<When, DeckError> {
        let nth = match &c.nth {
            None => Nth::Number(1),
            Some(v) if v.is("last") => Nth::Last,
            Some(v) => {
                let n = num(v, "RISE/FALL/CROSS")?;
                if !(n >= 1.0 && n.fract() == 0.0 && n <= f64::from(u32::MAX)) {
                    return Err(DeckError::At {
                        span: v.span,
                        message: format!(
                            ".meas {}: RISE/FALL/CROSS = {n}: expected a count 1, 2, … or LAST",
                            m.name
                        ),
                    });
                }
                Nth::Number(n as u32)
            }
        };
        Ok(When {
            level: num(&c.level, "the level")?,
            edge: c.edge,
            nth,
            td: c.td.as_ref().map(|v| num(v, "TD")).transpose()?.unwrap_or(0.0),
        })
    };
    let opt = |v: &Option<Value>, what: &str| v.as_ref().map(|v| num(v, what)).transpose();
    let kind = match &m.kind {
        MeasKind::FindAt(y, at) => MeasureKind::Rows(Kind::FindAt(num(at, "AT")?), vec![y.clone()]),
        MeasKind::FindWhen(y, z, c) => MeasureKind::Rows(Kind::FindWhen(when(c)?), vec![y.clone(), z.clone()]),
        MeasKind::When(y, c) => MeasureKind::Rows(Kind::When(when(c)?), vec![y.clone()]),
        MeasKind::Stat(stat, y, from, to) => MeasureKind::Rows(
            Kind::Stat {
                stat: *stat,
                from: opt(from, "FROM")?,
                to: opt(to, "TO")?,
            },
            vec![y.clone()],
        ),
        MeasKind::TrigTarg(t) => {
            let (a, ca, b, cb) = &**t;
            MeasureKind::Rows(Kind::TrigTarg(when(ca)?, when(cb)?), vec![a.clone(), b.clone()])
        }
        MeasKind::Param(v) => match &v.kind {
            crate::args::ValueKind::Expr(e) => MeasureKind::Param((**e).clone()),
            crate::args::ValueKind::Number(x) => MeasureKind::Param(crate::expr::Expr::Number(*x)),
            _ => MeasureKind::Param(crate::expr::Expr::Param(v.lower())),
        },
    };
    Ok(MeasSpec {
        name: m.name.clone(),
        kind,
        span: m.span,
    })
}

const STEP_USAGE: &str = ".step param NAME LIST V1 V2 … | .step param NAME START STOP INCR | .step dec|oct param NAME \
                          START STOP N";

/// Most `.step` lines in a deck (LTspice's three levels of nesting).
pub const MAX_STEP_LEVELS: usize = 3;

/// Most cases a sweep may have.
pub const MAX_CASES: usize = 100_000;

/// How a `.step` line spreads its values.
#[derive(Debug, Clone, PartialEq)]
pub enum StepValues {
    /// `LIST v1 v2 …`.
    List(Vec<Value>),
    /// `START STOP INCR`: start + k·incr up to stop.
    Linear(Value, Value, Value),
    /// `dec`/`oct START STOP N`: N points a decade (a factor 10) or an
    /// octave (a factor 2), from start up to stop.
    Log {
        /// 10 for `dec`, 2 for `oct`.
        base: f64,
        /// First value.
        start: Value,
        /// Last value (included when it falls on the grid).
        stop: Value,
        /// Points per decade or octave.
        per: Value,
    },
}

/// `.step …` as written.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// The parameter.
    pub name: String,
    /// Its values.
    pub values: StepValues,
    /// The directive.
    pub span: Span,
}

/// Parse the rest of a `.step` line.
pub(crate) fn step(head: &Token, rest: &[Token], end: Span) -> Result<Step, ParseError> {
    let err = |t: Option<&Token>, what: &str| ParseError::Expected {
        span: t.map_or(end, |t| t.span),
        context: ".step",
        expected: format!("{what} (usage: {STEP_USAGE})"),
        found: describe(t),
    };
    let mut at = 0;
    let base = match rest.first() {
        Some(t) if t.is("dec") => Some(10.0),
        Some(t) if t.is("oct") => Some(2.0),
        Some(t) if t.is("lin") => None,
        _ => None,
    };
    if rest.first().is_some_and(|t| t.is("dec") || t.is("oct") || t.is("lin")) {
        at += 1;
    }
    if !rest.get(at).is_some_and(|t| t.is("param")) {
        return Err(err(
            rest.get(at),
            "'param' (rcfsim steps parameters only: write the swept value as {NAME})",
        ));
    }
    at += 1;
    let name = match rest.get(at) {
        Some(t) if t.kind == TokenKind::Word && t.text.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_') => {
            t.text.to_ascii_lowercase()
        }
        other => return Err(err(other, "the parameter's name")),
    };
    at += 1;
    let value = |t: &Token| -> Result<Value, ParseError> {
        if matches!(t.kind, TokenKind::Word | TokenKind::Expr) {
            Value::from_token(t)
        } else {
            Err(err(Some(t), "a number or an {expression}"))
        }
    };
    let args = &rest[at..];
    let values = if args.first().is_some_and(|t| t.is("list")) {
        if base.is_some() {
            return Err(err(args.first(), "START STOP N after dec or oct"));
        }
        let list = args[1..].iter().map(value).collect::<Result<Vec<_>, _>>()?;
        if list.is_empty() {
            return Err(err(None, "at least one value after LIST"));
        }
        StepValues::List(list)
    } else {
        if args.len() != 3 {
            return Err(err(
                args.get(3).or(if args.len() < 3 { None } else { args.last() }),
                "START STOP INCR",
            ));
        }
        let (a, b, c) = (value(&args[0])?, value(&args[1])?, value(&args[2])?);
        match base {
            Some(base) => StepValues::Log {
                base,
                start: a,
                stop: b,
                per: c,
            },
            None => StepValues::Linear(a, b, c),
        }
    };
    Ok(Step {
        name,
        values,
        span: head.span,
    })
}

/// An elaborated `.step`: the parameter and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct StepSpec {
    /// The parameter (lower case).
    pub name: String,
    /// Its values, in order.
    pub values: Vec<f64>,
    /// The directive.
    pub span: Span,
}

/// Evaluate a `.step`'s values in `scope`.
pub(crate) fn elaborate_step(s: &Step, scope: &crate::scope::Scope<'_>) -> Result<StepSpec, DeckError> {
    let at = |span: Span, message: String| DeckError::At { span, message };
    let num = |v: &Value| v.eval(scope).map_err(|e| at(v.span, format!(".step {}: {e}", s.name)));
    let too_many = |n: f64| {
        at(
            s.span,
            format!(".step {}: {n:.0} values: expected at most {MAX_CASES}", s.name),
        )
    };
    let values = match &s.values {
        StepValues::List(list) => list.iter().map(num).collect::<Result<Vec<_>, _>>()?,
        StepValues::Linear(a, b, c) => {
            let (start, stop, incr) = (num(a)?, num(b)?, num(c)?);
            if incr == 0.0 || (stop - start) * incr < 0.0 {
                return Err(at(
                    c.span,
                    format!(".step {}: INCR = {incr} does not lead from {start} to {stop}", s.name),
                ));
            }
            // k·incr from the count, never accumulated; the stop is in
            // when it lies on the grid to rounding.
            let n = ((stop - start) / incr * (1.0 + 1e-12)).floor() + 1.0;
            if n > MAX_CASES as f64 {
                return Err(too_many(n));
            }
            (0..n as usize).map(|k| start + k as f64 * incr).collect()
        }
        StepValues::Log { base, start, stop, per } => {
            let (a, b, n) = (num(start)?, num(stop)?, num(per)?);
            if !(a > 0.0 && b >= a) {
                return Err(at(
                    start.span,
                    format!(".step {}: START = {a}, STOP = {b}: expected 0 < START ≤ STOP", s.name),
                ));
            }
            if !(n >= 1.0 && n.fract() == 0.0) {
                return Err(at(
                    per.span,
                    format!(".step {}: N = {n}: expected a whole number of points", s.name),
                ));
            }
            let count = ((b / a).log(*base) * n * (1.0 + 1e-12)).floor() + 1.0;
            if count > MAX_CASES as f64 {
                return Err(too_many(count));
            }
            (0..count as usize).map(|k| a * base.powf(k as f64 / n)).collect()
        }
    };
    Ok(StepSpec {
        name: s.name.clone(),
        values,
        span: s.span,
    })
}

/// The cases of nested `.step`s: every combination, the first line's
/// parameter varying slowest (its values in order, each with every
/// combination of the lines below). No steps: one case, with no values.
pub fn cases(steps: &[StepSpec]) -> Vec<Vec<(String, f64)>> {
    let mut out: Vec<Vec<(String, f64)>> = vec![Vec::new()];
    for s in steps {
        out = out
            .into_iter()
            .flat_map(|prefix| {
                s.values.iter().map(move |&v| {
                    let mut c = prefix.clone();
                    c.push((s.name.clone(), v));
                    c
                })
            })
            .collect();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(name: &str, values: &[f64]) -> StepSpec {
        let id = crate::source::SourceMap::new().add(crate::source::SourceFile::new("t", ""));
        StepSpec {
            name: name.into(),
            values: values.to_vec(),
            span: Span::new(id, 1, 1),
        }
    }

    /// The full grid, the first line slowest: 2 × 3 cases in row-major order.
    #[test]
    fn nested_steps_give_the_full_grid_first_slowest() {
        let c = cases(&[spec("a", &[1.0, 2.0]), spec("b", &[10.0, 20.0, 30.0])]);
        let flat: Vec<(f64, f64)> = c.iter().map(|c| (c[0].1, c[1].1)).collect();
        assert_eq!(
            flat,
            [
                (1.0, 10.0),
                (1.0, 20.0),
                (1.0, 30.0),
                (2.0, 10.0),
                (2.0, 20.0),
                (2.0, 30.0)
            ]
        );
        assert_eq!(cases(&[]), vec![Vec::<(String, f64)>::new()]);
    }
}
