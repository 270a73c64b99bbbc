//! From logical lines to a [`Deck`]: directive grammar, `.subckt` nesting
//! and `.include` resolution.

use crate::args::{bad_number, expr_error, Arg, ArgList, Group, Value, ValueKind};
use crate::deck::*;
use crate::error::ParseError;
use crate::expr::Expr;
use crate::lexer::{describe, LineReader, Token, TokenKind};
use crate::number::looks_numeric;
use crate::source::{FileId, SourceFile, SourceMap, Span};
use rcfsim_core::suggest::suggest;
use std::path::{Path, PathBuf};

/// The directives rcfsim reads, without the dot (`.inc`, `.option` and
/// `.opt` are accepted as aliases).
pub const DIRECTIVES: &[&str] = &[
    "tran", "op", "ic", "param", "subckt", "ends", "model", "include", "options", "print", "stop", "meas", "step",
    "end",
];

/// [`DIRECTIVES`] for messages.
pub(crate) const DIRECTIVES_LIST: &str =
    ".tran, .op, .ic, .param, .subckt, .ends, .model, .include, .options, .print, .stop, .meas, .step, .end";

/// SPICE directives rcfsim knows of but does not support.
const UNSUPPORTED: &[&str] = &[
    "ac",
    "dc",
    "noise",
    "tf",
    "pz",
    "disto",
    "sens",
    "four",
    "fft",
    "meas",
    "measure",
    "lib",
    "endl",
    "global",
    "temp",
    "save",
    "plot",
    "probe",
    "graph",
    "func",
    "nodeset",
    "control",
    "endc",
    "if",
    "elseif",
    "else",
    "endif",
    "data",
    "enddata",
    "alter",
    "step",
    "width",
    "csparam",
    "title",
    "hdl",
    "osdi",
    "spiceinit",
    "alias",
    "connect",
];

/// Directives that belong to the whole deck, not inside a `.subckt`.
const TOP_LEVEL_ONLY: &[&str] = &[
    "tran", "op", "ic", "options", "option", "opt", "print", "stop", "meas", "measure",
];

/// Deepest nesting of `.subckt` definitions, and of `.include`s.
const MAX_NESTING: usize = 64;

const TRAN_USAGE: &str = ".tran TSTEP TSTOP [TSTART [TMAX]] [UIC]";
const SUBCKT_USAGE: &str = ".subckt NAME NODE... [params: NAME=VALUE ...]";
const MODEL_USAGE: &str = ".model NAME TYPE(KEY=VALUE ...)";
const PRINT_ITEM: &str = "an output item such as v(out), v(a,b), i(v1) or bat1.soc";
const PRINT_ANALYSES: &[&str] = &["tran"];

/// Read and parse the deck at `path`, with its includes; every file read
/// is added to `map`, which the caller keeps to [render](ParseError::render)
/// errors.
pub fn parse_file(path: impl AsRef<Path>, map: &mut SourceMap) -> Result<Deck, ParseError> {
    let path = path.as_ref();
    let file = SourceFile::read(path).map_err(|e| ParseError::ReadFile {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    parse_source(file, map)
}

/// Parse a deck held in memory. `path` names it in messages and is the
/// base for its relative `.include`s (relative to the current directory
/// when `path` has no directory part).
pub fn parse_str(path: impl Into<PathBuf>, text: impl Into<String>, map: &mut SourceMap) -> Result<Deck, ParseError> {
    parse_source(SourceFile::new(path, text), map)
}

fn parse_source(file: SourceFile, map: &mut SourceMap) -> Result<Deck, ParseError> {
    let shown = file.path.clone();
    let id = map.add(file);
    let text = map.get(id).map(|f| f.text.clone()).unwrap_or_default();
    let mut parser = Parser {
        map,
        open: vec![(canonical_or_same(&shown), shown)],
    };
    parser.deck(id, &text)
}

fn canonical_or_same(path: &Path) -> PathBuf {
    std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf())
}

struct Parser<'m> {
    map: &'m mut SourceMap,
    /// The chain of files being read, outermost first: (canonical path for
    /// loop detection, path for messages).
    open: Vec<(PathBuf, PathBuf)>,
}

impl Parser<'_> {
    fn deck(&mut self, id: FileId, text: &str) -> Result<Deck, ParseError> {
        if text.trim().is_empty() {
            return Err(ParseError::EmptyDeck {
                span: Span::new(id, 1, 1),
            });
        }
        let first = text.lines().next().unwrap_or("");
        let indent = first.chars().take_while(|c| c.is_whitespace()).count();
        Ok(Deck {
            title: first.trim().to_string(),
            title_span: Span::new(id, 1, indent + 1),
            statements: self.body(id, text, 1)?,
        })
    }

    /// The statements of file `id` from physical line `first` (0-based) on.
    fn body(&mut self, id: FileId, text: &str, first: usize) -> Result<Vec<Statement>, ParseError> {
        let mut reader = LineReader::new(text, id, first);
        let mut top = Vec::new();
        // Open `.subckt`s, innermost last, with their bodies so far.
        let mut open: Vec<Subckt> = Vec::new();
        while let Some(line) = reader.next_line() {
            let line = line?;
            let Some((head, rest)) = line.tokens.split_first() else {
                continue; // only an inline comment
            };
            if head.kind == TokenKind::Word && head.text.starts_with('.') {
                let name = head.text[1..].to_ascii_lowercase();
                if let Some(sub) = open.last() {
                    if TOP_LEVEL_ONLY.contains(&name.as_str()) {
                        return Err(ParseError::NotInSubckt {
                            span: head.span,
                            directive: name,
                            subckt: sub.name.clone(),
                            open_line: sub.span.line as usize,
                        });
                    }
                }
                let statement = match name.as_str() {
                    "end" => break,
                    "subckt" => {
                        if open.len() >= MAX_NESTING {
                            return Err(too_deep(head, ".subckt definitions"));
                        }
                        open.push(subckt_header(head, rest, line.end)?);
                        continue;
                    }
                    "ends" => {
                        let sub = ends(head, rest, &mut open)?;
                        target(&mut top, &mut open, Statement::Subckt(Box::new(sub)));
                        continue;
                    }
                    "include" | "inc" => {
                        if self.open.len() >= MAX_NESTING {
                            return Err(too_deep(head, ".include files"));
                        }
                        for s in self.include(id, rest, line.end)? {
                            target(&mut top, &mut open, s);
                        }
                        continue;
                    }
                    "tran" => Statement::Tran(Box::new(tran(head, rest, line.end)?)),
                    "op" => Statement::Op(op(head, rest)?),
                    "ic" => Statement::Ic(ic(head, rest, line.end)?),
                    "param" => Statement::Param(Params {
                        defs: param_defs(rest, ".param", line.end, true)?,
                        span: head.span,
                    }),
                    "model" => Statement::Model(Box::new(model(head, rest, line.end)?)),
                    "options" | "option" | "opt" => Statement::Options(options(head, rest)?),
                    "print" => Statement::Print(print(head, rest, line.end)?),
                    "stop" => Statement::Stop(crate::study::stop(head, rest, line.end)?),
                    "step" => Statement::Step(crate::study::step(head, rest, line.end)?),
                    "meas" | "measure" => Statement::Meas(Box::new(crate::study::meas(head, rest, line.end)?)),
                    _ => return Err(unknown_directive(head, &name)),
                };
                target(&mut top, &mut open, statement);
            } else if head.kind == TokenKind::Word && head.text.starts_with(|c: char| c.is_ascii_alphabetic()) {
                let element = Element {
                    name: head.text.clone(),
                    args: ArgList::parse(rest)?,
                    span: head.span,
                };
                target(&mut top, &mut open, Statement::Element(element));
            } else {
                return Err(ParseError::Expected {
                    span: head.span,
                    context: "statement",
                    expected: "an element (a name starting with a letter, such as R1 or X1) \
                               or a directive (such as .tran or .param)"
                        .into(),
                    found: describe(Some(head)),
                });
            }
        }
        match open.pop() {
            Some(sub) => Err(ParseError::UnterminatedSubckt {
                span: sub.span,
                name: sub.name,
            }),
            None => Ok(top),
        }
    }

    /// The statements of the file an `.include` line names.
    fn include(&mut self, from: FileId, rest: &[Token], end: Span) -> Result<Vec<Statement>, ParseError> {
        let arg = match rest {
            [t] if matches!(t.kind, TokenKind::Word | TokenKind::Str | TokenKind::Expr) => t,
            _ => {
                return Err(ParseError::Expected {
                    span: rest.get(1).or(rest.first()).map_or(end, |t| t.span),
                    context: ".include",
                    expected: "one file name (quote a name with spaces: .include \"my models.lib\")".into(),
                    found: describe(rest.get(1).or(rest.first())),
                })
            }
        };
        let written = Path::new(arg.text.as_str());
        let path = match self.map.path(from).and_then(Path::parent) {
            Some(dir) if written.is_relative() => dir.join(written),
            _ => written.to_path_buf(),
        };
        let io_error = |e: std::io::Error| ParseError::Include {
            span: arg.span,
            path: path.clone(),
            message: e.to_string(),
        };
        let canonical = std::fs::canonicalize(&path).map_err(io_error)?;
        if let Some(k) = self.open.iter().position(|(c, _)| *c == canonical) {
            let mut chain: Vec<PathBuf> = self.open[k..].iter().map(|(_, shown)| shown.clone()).collect();
            chain.push(path.clone());
            return Err(ParseError::IncludeLoop { span: arg.span, chain });
        }
        let file = SourceFile::read(&path).map_err(io_error)?;
        let id = self.map.add(file);
        let text = self.map.get(id).map(|f| f.text.clone()).unwrap_or_default();
        self.open.push((canonical, path));
        let statements = self.body(id, &text, 0);
        self.open.pop();
        statements
    }
}

fn too_deep(head: &Token, what: &str) -> ParseError {
    ParseError::Expected {
        span: head.span,
        context: "nesting",
        expected: format!("at most {MAX_NESTING} nested {what}"),
        found: "deeper nesting".into(),
    }
}

/// Add `s` to the innermost open subcircuit, or to the top level.
fn target(top: &mut Vec<Statement>, open: &mut [Subckt], s: Statement) {
    match open.last_mut() {
        Some(sub) => sub.body.push(s),
        None => top.push(s),
    }
}

fn unknown_directive(head: &Token, name: &str) -> ParseError {
    let written = head.text[1..].to_string();
    if UNSUPPORTED.contains(&name) {
        return ParseError::UnsupportedDirective {
            span: head.span,
            name: written,
        };
    }
    let aliases = ["inc", "option", "opt"];
    let suggestion = suggest(name, DIRECTIVES.iter().chain(&aliases).copied()).map(|s| match s {
        "inc" => "include".to_string(),
        "option" | "opt" => "options".to_string(),
        s => s.to_string(),
    });
    ParseError::UnknownDirective {
        span: head.span,
        name: written,
        suggestion: suggestion.map(|s| format!(".{s}")),
    }
}

fn expected(span: Span, context: &'static str, expected: impl Into<String>, found: Option<&Token>) -> ParseError {
    ParseError::Expected {
        span,
        context,
        expected: expected.into(),
        found: describe(found),
    }
}

/// An error about `arg`, which should have been something else.
fn unexpected_arg(arg: &Arg, context: &'static str, wanted: impl Into<String>) -> ParseError {
    ParseError::Expected {
        span: arg.span(),
        context,
        expected: wanted.into(),
        found: format!("'{}'", arg.source_text()),
    }
}

fn is_ident(name: &str) -> bool {
    let mut chars = name.chars();
    chars.next().is_some_and(|c| c.is_alphabetic() || c == '_') && chars.all(|c| c.is_alphanumeric() || c == '_')
}

fn tran(head: &Token, rest: &[Token], end: Span) -> Result<Tran, ParseError> {
    let args = ArgList::parse(rest)?;
    let mut values = Vec::new();
    let mut uic = false;
    for (i, arg) in args.iter().enumerate() {
        match arg {
            Arg::Value(v) if v.is("uic") && i + 1 == args.len() => uic = true,
            Arg::Value(v) if v.is("uic") => return Err(unexpected_arg(arg, ".tran", "UIC as the last argument")),
            Arg::Value(_) if values.len() == 4 => {
                return Err(unexpected_arg(
                    arg,
                    ".tran",
                    format!("UIC or the end of the line after TMAX (usage: {TRAN_USAGE})"),
                ));
            }
            Arg::Value(v) => {
                v.check_numeric()?;
                values.push(v.clone());
            }
            _ => return Err(unexpected_arg(arg, ".tran", format!("a time (usage: {TRAN_USAGE})"))),
        }
    }
    let mut values = values.into_iter();
    let missing = |what: &str| expected(end, ".tran", format!("{what} (usage: {TRAN_USAGE})"), None);
    let tstep = values.next().ok_or_else(|| missing("TSTEP"))?;
    let tstop = values.next().ok_or_else(|| missing("TSTOP"))?;
    Ok(Tran {
        tstep,
        tstop,
        tstart: values.next(),
        tmax: values.next(),
        uic,
        span: head.span,
    })
}

fn op(head: &Token, rest: &[Token]) -> Result<Op, ParseError> {
    match rest.first() {
        None => Ok(Op { span: head.span }),
        Some(t) => Err(expected(
            t.span,
            ".op",
            "the end of the line (.op takes no arguments)",
            Some(t),
        )),
    }
}

fn ic(head: &Token, rest: &[Token], end: Span) -> Result<Ic, ParseError> {
    const WANT: &str = "V(node)=value";
    let mut entries = Vec::new();
    let mut i = 0;
    let at = |i: usize| rest.get(i).map_or(end, |t| t.span);
    while i < rest.len() {
        if rest[i].kind == TokenKind::Comma {
            i += 1;
            continue;
        }
        let v = &rest[i];
        if !v.is("v") {
            return Err(expected(v.span, ".ic", WANT, Some(v)));
        }
        let kinds = [TokenKind::LParen, TokenKind::Word, TokenKind::RParen, TokenKind::Equals];
        for (k, kind) in kinds.into_iter().enumerate() {
            if rest.get(i + 1 + k).map(|t| t.kind) != Some(kind) {
                let what = match kind {
                    TokenKind::LParen => "'(' after V (usage: V(node)=value)",
                    TokenKind::Word => "a node name in V(…)",
                    TokenKind::RParen => "')' after the node name (one node per V(…))",
                    _ => "'=' after V(node)",
                };
                return Err(expected(at(i + 1 + k), ".ic", what, rest.get(i + 1 + k)));
            }
        }
        let node = &rest[i + 2];
        let value_token = rest.get(i + 5);
        let value = match value_token {
            Some(t) if matches!(t.kind, TokenKind::Word | TokenKind::Expr) => Value::from_token(t)?,
            _ => return Err(expected(at(i + 5), ".ic", "a value after V(node)=", value_token)),
        };
        value.check_numeric()?;
        entries.push(IcEntry {
            node: node.text.to_string(),
            node_span: node.span,
            value,
            span: v.span,
        });
        i += 6;
    }
    if entries.is_empty() {
        return Err(expected(end, ".ic", WANT, None));
    }
    Ok(Ic {
        entries,
        span: head.span,
    })
}

/// Parameter definitions `NAME=VALUE …` (of `.param` or a `.subckt`
/// header). A value runs up to the next `NAME =` or the end, so it may
/// contain spaces; it is parsed as an expression. `required`: at least one.
fn param_defs(tokens: &[Token], context: &'static str, end: Span, required: bool) -> Result<Vec<ParamDef>, ParseError> {
    const WANT: &str = "NAME=VALUE";
    let starts_def = |k: usize| {
        tokens.get(k).is_some_and(|t| t.kind == TokenKind::Word)
            && tokens.get(k + 1).is_some_and(|t| t.kind == TokenKind::Equals)
    };
    let mut defs = Vec::new();
    let mut i = 0;
    while let Some(t) = tokens.get(i) {
        if t.kind == TokenKind::Comma {
            i += 1;
            continue;
        }
        if !starts_def(i) {
            return Err(expected(t.span, context, WANT, Some(t)));
        }
        if !is_ident(&t.text) {
            return Err(expected(
                t.span,
                context,
                "a parameter name (a letter or _, then letters, digits or _)",
                Some(t),
            ));
        }
        let start = i + 2;
        let mut stop = start;
        while stop < tokens.len() && !starts_def(stop) {
            stop += 1;
        }
        let mut value = &tokens[start..stop];
        while let [head @ .., last] = value {
            if last.kind != TokenKind::Comma {
                break;
            }
            value = head;
        }
        if value.is_empty() {
            let at = tokens.get(start).map_or(tokens[i + 1].span.shifted(1), |t| t.span);
            return Err(expected(
                at,
                context,
                format!("a value after '{}='", t.text),
                tokens.get(start),
            ));
        }
        defs.push(ParamDef {
            name: t.text.to_string(),
            expr: joined_expr(value, context)?,
            span: t.span,
            value_span: value[0].span,
        });
        i = stop;
    }
    if required && defs.is_empty() {
        return Err(expected(end, context, WANT, None));
    }
    Ok(defs)
}

/// Parse the tokens of a parameter value (never empty: the caller checks)
/// as one expression, mapping error offsets back to source columns.
fn joined_expr(tokens: &[Token], context: &'static str) -> Result<Expr, ParseError> {
    // A single word that starts like a number gets the number message.
    if let [t] = tokens {
        if t.kind == TokenKind::Word && looks_numeric(&t.text) && crate::parse_number(&t.text).is_none() {
            if let Err(e) = Expr::parse(&t.text) {
                return Err(if e.offset == 0 {
                    bad_number(&t.text, t.span)
                } else {
                    expr_error(t.span, e)
                });
            }
        }
    }
    let mut text = String::new();
    // (character offset in `text`, source position of that character)
    let mut segments: Vec<(usize, Span)> = Vec::new();
    let mut len = 0;
    for t in tokens {
        if !text.is_empty() {
            text.push(' ');
            len += 1;
        }
        let piece = match t.kind {
            // Same width as `{…}`, so offsets map one to one.
            TokenKind::Expr => format!("({})", t.text),
            TokenKind::Str => {
                return Err(expected(t.span, context, "an expression, not a string", Some(t)));
            }
            _ => t.text.to_string(),
        };
        segments.push((len, t.span));
        len += piece.chars().count();
        text.push_str(&piece);
    }
    Expr::parse(&text).map_err(|e| {
        let (start, span) = segments
            .iter()
            .rev()
            .find(|(s, _)| *s <= e.offset)
            .copied()
            .unwrap_or((0, tokens[0].span));
        ParseError::Expr {
            span: span.shifted(e.offset - start),
            message: e.message,
        }
    })
}

fn subckt_header(head: &Token, rest: &[Token], end: Span) -> Result<Subckt, ParseError> {
    let name = match rest.first() {
        Some(t) if t.kind == TokenKind::Word && !t.is("params:") => t,
        other => {
            return Err(expected(
                other.map_or(end, |t| t.span),
                ".subckt",
                format!("a subcircuit name (usage: {SUBCKT_USAGE})"),
                other,
            ))
        }
    };
    let mut ports = Vec::new();
    let mut i = 1;
    while let Some(t) = rest.get(i) {
        let is_param = rest.get(i + 1).is_some_and(|n| n.kind == TokenKind::Equals);
        if t.is("params:") || is_param {
            break;
        }
        if t.kind != TokenKind::Word {
            return Err(expected(
                t.span,
                ".subckt",
                format!("a port node name or params: (usage: {SUBCKT_USAGE})"),
                Some(t),
            ));
        }
        ports.push(Ident {
            name: t.text.to_string(),
            span: t.span,
        });
        i += 1;
    }
    if rest.get(i).is_some_and(|t| t.is("params:")) {
        i += 1;
    }
    Ok(Subckt {
        name: name.text.to_string(),
        ports,
        params: param_defs(&rest[i..], ".subckt", end, false)?,
        body: Vec::new(),
        span: head.span,
    })
}

/// Close the innermost open subcircuit.
fn ends(head: &Token, rest: &[Token], open: &mut Vec<Subckt>) -> Result<Subckt, ParseError> {
    let name = match rest {
        [] => None,
        [t] if t.kind == TokenKind::Word => Some(t),
        [t, ..] => {
            let extra = if t.kind == TokenKind::Word {
                rest.get(1).unwrap_or(t)
            } else {
                t
            };
            return Err(expected(
                extra.span,
                ".ends",
                "the end of the line or the subcircuit's name (.ends [NAME])",
                Some(extra),
            ));
        }
    };
    let Some(sub) = open.pop() else {
        return Err(ParseError::UnmatchedEnds {
            span: head.span,
            name: name.map(|t| t.text.to_string()),
        });
    };
    if let Some(t) = name {
        if !t.text.eq_ignore_ascii_case(&sub.name) {
            return Err(ParseError::EndsMismatch {
                span: t.span,
                found: t.text.to_string(),
                open: sub.name.clone(),
                open_line: sub.span.line as usize,
            });
        }
    }
    Ok(sub)
}

fn model(head: &Token, rest: &[Token], end: Span) -> Result<Model, ParseError> {
    let name = match rest.first() {
        Some(t) if t.kind == TokenKind::Word && rest.get(1).is_none_or(|n| n.kind != TokenKind::LParen) => t,
        other => {
            return Err(expected(
                other.map_or(end, |t| t.span),
                ".model",
                format!("a model name (usage: {MODEL_USAGE})"),
                other,
            ))
        }
    };
    let args = ArgList::parse(&rest[1..])?;
    let mut iter = args.iter();
    let (model_type, inner) = match iter.next() {
        Some(Arg::Group(Group {
            name: Some(t), args, ..
        })) => (t.clone(), Some(args)),
        Some(Arg::Value(v)) if v.kind == ValueKind::Word => (v.text.clone(), None),
        Some(other) => {
            return Err(unexpected_arg(
                other,
                ".model",
                format!("a model type (usage: {MODEL_USAGE})"),
            ))
        }
        None => {
            return Err(expected(
                end,
                ".model",
                format!("a model type after the name (usage: {MODEL_USAGE})"),
                None,
            ))
        }
    };
    let want = "KEY=VALUE (a model parameter)";
    let mut params = Vec::new();
    for arg in inner.into_iter().flatten().chain(iter) {
        match arg {
            Arg::Pair(p) => params.push((**p).clone()),
            other => return Err(unexpected_arg(other, ".model", want)),
        }
    }
    Ok(Model {
        name: name.text.to_string(),
        model_type: model_type.to_string(),
        params,
        span: head.span,
    })
}

fn options(head: &Token, rest: &[Token]) -> Result<Options, ParseError> {
    let mut items = Vec::new();
    for arg in &ArgList::parse(rest)? {
        let item = match arg {
            Arg::Pair(p) => OptionItem {
                name: p.key.to_string(),
                value: Some(p.value.clone()),
                span: p.span,
            },
            Arg::Value(v) if v.kind == ValueKind::Word => OptionItem {
                name: v.text.to_string(),
                value: None,
                span: v.span,
            },
            other => return Err(unexpected_arg(other, ".options", "KEY=VALUE or a flag name")),
        };
        items.push(item);
    }
    Ok(Options { items, span: head.span })
}

fn print(head: &Token, rest: &[Token], end: Span) -> Result<Print, ParseError> {
    let analysis = match rest.first() {
        Some(t) if PRINT_ANALYSES.iter().any(|a| t.is(a)) => t.lower(),
        other => {
            let hint = other
                .filter(|t| t.kind == TokenKind::Word)
                .and_then(|t| suggest(&t.text, PRINT_ANALYSES.iter().copied()))
                .map(|s| format!(" (did you mean '{s}'?)"))
                .unwrap_or_default();
            return Err(ParseError::Expected {
                span: other.map_or(end, |t| t.span),
                context: ".print",
                expected: "the analysis type 'tran' (usage: .print tran ITEM...)".into(),
                found: describe(other) + &hint,
            });
        }
    };
    let plain = |a: &ArgList| {
        a.iter()
            .all(|x| matches!(x, Arg::Value(v) if matches!(v.kind, ValueKind::Word | ValueKind::Number(_))))
    };
    let mut items = Vec::new();
    for arg in &ArgList::parse(&rest[1..])? {
        match arg {
            Arg::Value(v) if matches!(v.kind, ValueKind::Word) => {}
            Arg::Group(g) if g.name.is_some() && !g.args.is_empty() && plain(&g.args) => {}
            other => return Err(unexpected_arg(other, ".print", PRINT_ITEM)),
        }
        items.push(PrintItem {
            text: arg.source_text(),
            span: arg.span(),
        });
    }
    if items.is_empty() {
        return Err(expected(end, ".print", PRINT_ITEM, None));
    }
    Ok(Print {
        analysis,
        items,
        span: head.span,
    })
}
