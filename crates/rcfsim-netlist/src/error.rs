//! [`ParseError`]: everything that can be wrong with a deck's syntax, each
//! case pointing at a [`Span`], and [`ParseError::render`] to show it the
//! way compilers do.

use crate::expr::EvalError;
use crate::source::{SourceMap, Span};
use rcfsim_core::suggest::did_you_mean;
use std::fmt::Write as _;
use std::path::PathBuf;
use thiserror::Error;

/// A syntax error in a deck (or an evaluation error attached to a place in
/// it). `Display` gives the message alone; [`ParseError::render`] adds the
/// `FILE:LINE:COL:` location and quotes the line.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ParseError {
    /// The top-level deck could not be read (the one case without a span:
    /// there is no line to point at).
    #[error("cannot read deck '{}': {message}", path.display())]
    ReadFile {
        /// The path given.
        path: PathBuf,
        /// The operating system's reason.
        message: String,
    },
    /// The deck holds nothing but white space.
    #[error("empty deck: expected a title line")]
    EmptyDeck {
        /// Line 1, column 1 of the deck.
        span: Span,
    },
    /// A `{…}` expression or a quoted string does not end on its line, or a
    /// `(` group does not close before the end of its statement.
    #[error("unterminated {what}: expected {expected}")]
    Unterminated {
        /// Where the construct opens.
        span: Span,
        /// What it is (`'{' expression`).
        what: &'static str,
        /// The missing delimiter and where it should be.
        expected: &'static str,
    },
    /// A character that cannot appear where it does.
    #[error("unexpected '{found}': {expected}")]
    UnexpectedChar {
        /// Where.
        span: Span,
        /// The character.
        found: char,
        /// What would have been right.
        expected: &'static str,
    },
    /// A statement does not have the shape its kind requires.
    #[error("{context}: expected {expected}, found {found}")]
    Expected {
        /// Where the unexpected token (or the end of the line) is.
        span: Span,
        /// The statement or construct being read (`.tran`).
        context: &'static str,
        /// What it needs there, often with its usage.
        expected: String,
        /// What is there instead (a quoted token or `end of line`).
        found: String,
    },
    /// A value that starts like a number but is not one.
    #[error(
        "bad number '{text}': expected digits with an optional exponent and SPICE suffix \
         (f p n u m k meg g t), such as 10k, 4.7u or 2.5e-3{hint}"
    )]
    BadNumber {
        /// Where the value starts.
        span: Span,
        /// The value as written.
        text: String,
        /// Extra advice, possibly empty.
        hint: &'static str,
    },
    /// A `{…}`, `'…'` or `.param` expression does not parse.
    #[error("bad expression: {message}")]
    Expr {
        /// Where in the expression the problem is.
        span: Span,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A directive rcfsim does not know.
    #[error(
        "unknown directive '.{name}'{}; expected one of {}",
        did_you_mean(.suggestion),
        crate::parser::DIRECTIVES_LIST
    )]
    UnknownDirective {
        /// Where.
        span: Span,
        /// Its name as written, without the dot.
        name: String,
        /// The closest known directive.
        suggestion: Option<String>,
    },
    /// A SPICE directive rcfsim does not support (`.ac`, `.lib`, …).
    #[error(
        "directive '.{name}' is not supported by rcfsim; supported are {}",
        crate::parser::DIRECTIVES_LIST
    )]
    UnsupportedDirective {
        /// Where.
        span: Span,
        /// Its name as written, without the dot.
        name: String,
    },
    /// A `+` line with no statement before it to continue.
    #[error("continuation line '+' has no statement before it to continue")]
    OrphanContinuation {
        /// The `+`.
        span: Span,
    },
    /// A `.subckt` whose `.ends` never comes (in the same file).
    #[error(".subckt {name} has no matching .ends before the end of its file")]
    UnterminatedSubckt {
        /// The `.subckt` line.
        span: Span,
        /// The subcircuit.
        name: String,
    },
    /// A `.ends` outside any `.subckt`.
    #[error(".ends{} without an open .subckt", .name.as_ref().map(|n| format!(" {n}")).unwrap_or_default())]
    UnmatchedEnds {
        /// The `.ends` line.
        span: Span,
        /// The name it gives, if any.
        name: Option<String>,
    },
    /// A `.ends NAME` whose name is not that of the open `.subckt`.
    #[error(".ends {found} does not match the open .subckt {open} (line {open_line}): expected .ends {open} or .ends")]
    EndsMismatch {
        /// The `.ends` line.
        span: Span,
        /// The name `.ends` gives.
        found: String,
        /// The open subcircuit.
        open: String,
        /// Line of its `.subckt`.
        open_line: usize,
    },
    /// A directive that only makes sense at the top level of the deck.
    #[error(
        ".{directive} is not allowed inside .subckt {subckt} (opened at line {open_line}): is its .ends missing? \
         expected .{directive} outside the subcircuit"
    )]
    NotInSubckt {
        /// The directive.
        span: Span,
        /// Its name, lower case, without the dot.
        directive: String,
        /// The innermost open subcircuit.
        subckt: String,
        /// Line of its `.subckt`.
        open_line: usize,
    },
    /// An included file could not be read.
    #[error("cannot include '{}': {message}", path.display())]
    Include {
        /// The `.include` line.
        span: Span,
        /// The path as resolved against the including file's directory.
        path: PathBuf,
        /// The operating system's reason.
        message: String,
    },
    /// A file includes itself, directly or through others.
    #[error(
        "include loop: {}",
        .chain.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(" includes ")
    )]
    IncludeLoop {
        /// The `.include` line that closes the loop.
        span: Span,
        /// The files of the loop, first and last the same.
        chain: Vec<PathBuf>,
    },
    /// A parameter defined twice in one scope (a second `.param` would
    /// otherwise silently win).
    #[error(
        "parameter '{name}' is defined twice (first at line {}{}): expected one definition per name (a study \
         changes a parameter with -p NAME=VALUE or .step)",
        .first.line,
        if .first.file == .span.file { "" } else { " of another file" }
    )]
    DuplicateParam {
        /// The second definition.
        span: Span,
        /// The name as written there.
        name: String,
        /// The first definition.
        first: Span,
    },
    /// A value or parameter could not be evaluated.
    #[error("{error}")]
    Eval {
        /// The value or parameter definition.
        span: Span,
        /// What went wrong.
        #[source]
        error: EvalError,
    },
}

impl ParseError {
    /// Where the error is; `None` only for [`ParseError::ReadFile`].
    pub fn span(&self) -> Option<Span> {
        use ParseError::*;
        match self {
            ReadFile { .. } => None,
            EmptyDeck { span }
            | Unterminated { span, .. }
            | UnexpectedChar { span, .. }
            | Expected { span, .. }
            | BadNumber { span, .. }
            | Expr { span, .. }
            | UnknownDirective { span, .. }
            | UnsupportedDirective { span, .. }
            | OrphanContinuation { span }
            | UnterminatedSubckt { span, .. }
            | UnmatchedEnds { span, .. }
            | EndsMismatch { span, .. }
            | NotInSubckt { span, .. }
            | Include { span, .. }
            | IncludeLoop { span, .. }
            | DuplicateParam { span, .. }
            | Eval { span, .. } => Some(*span),
        }
    }

    /// The error as `FILE:LINE:COL: message`, then the source line quoted
    /// with a caret under the column:
    ///
    /// ```text
    /// deck.cir:3:8: bad number '1..5': expected digits …
    ///   |
    /// 3 | R1 a b 1..5
    ///   |        ^
    /// ```
    pub fn render(&self, map: &SourceMap) -> String {
        let Some(span) = self.span() else {
            return self.to_string();
        };
        let mut out = format!("{}: {self}", map.location(span));
        if let Some(text) = map.line_at(span) {
            let number = span.line.to_string();
            let pad = " ".repeat(number.len());
            // Copy tabs so that the caret lines up however tabs are shown.
            let mut caret: String = text
                .chars()
                .take(span.col.saturating_sub(1) as usize)
                .map(|c| if c == '\t' { '\t' } else { ' ' })
                .collect();
            let short = (span.col.saturating_sub(1) as usize).saturating_sub(caret.chars().count());
            caret.extend(std::iter::repeat_n(' ', short.min(1000)));
            caret.push('^');
            let _ = write!(out, "\n{pad} |\n{number} | {text}\n{pad} | {caret}");
        }
        out
    }
}
