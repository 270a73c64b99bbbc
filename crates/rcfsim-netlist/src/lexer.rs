//! Tokens and the line structure of a deck.
//!
//! [`tokenize`] splits one physical line into [`Token`]s: words, `=`, `(`,
//! `)`, `,`, `{…}` and `'…'` expressions and `"…"` strings. The crate's
//! line reader joins `+` continuation lines, skips comments and blank
//! lines, and hands the parser one logical line at a time.

use crate::error::ParseError;
use crate::short::ShortStr;
use crate::source::{FileId, Span};

/// What a [`Token`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TokenKind {
    /// Any run of other characters: a name, a node, a number (`10k`), a
    /// directive (`.tran`), an operator-laden word (`2*a`).
    Word,
    /// A `{…}` or `'…'` expression; the token's text is what lies between
    /// the delimiters (braces may nest).
    Expr,
    /// A `"…"` string; the token's text is what lies between the quotes.
    Str,
    /// `=`.
    Equals,
    /// `(`.
    LParen,
    /// `)`.
    RParen,
    /// `,`.
    Comma,
}

/// One token, with its text as written and where it starts.
#[derive(Debug, Clone, PartialEq)]
pub struct Token {
    /// What it is.
    pub kind: TokenKind,
    /// Its text: as written for words and punctuation, without the
    /// delimiters for expressions and strings. Case is kept; compare with
    /// [`Token::is`] or [`Token::lower`].
    pub text: ShortStr,
    /// Its first character (the opening delimiter of an expression or string).
    pub span: Span,
}

impl Token {
    /// True when this is a word equal to `word`, ignoring ASCII case.
    pub fn is(&self, word: &str) -> bool {
        self.kind == TokenKind::Word && self.text.eq_ignore_ascii_case(word)
    }

    /// The text in ASCII lower case (how names and keywords compare).
    pub fn lower(&self) -> String {
        self.text.to_ascii_lowercase()
    }

    /// The token as it appears in the source, delimiters included
    /// (`'…'` expressions are shown in braces).
    pub fn source_text(&self) -> String {
        match self.kind {
            TokenKind::Expr => format!("{{{}}}", self.text),
            TokenKind::Str => format!("\"{}\"", self.text),
            _ => self.text.to_string(),
        }
    }
}

/// How an error message names a token (or its absence).
pub(crate) fn describe(token: Option<&Token>) -> String {
    match token {
        None => "end of line".to_string(),
        Some(t) => format!("'{}'", t.source_text()),
    }
}

/// Split one physical line (`line_no` of `file`) into tokens.
///
/// White space separates tokens; `=`, `(`, `)` and `,` are tokens of their
/// own wherever they appear (`r=10` and `r = 10` give the same three
/// tokens). `;` starts a comment that runs to the end of the line, and so
/// does a `$` at the start of a token (ngspice's inline comment). A `{`
/// runs to its matching `}`, a `'` or `"` to the next one of its kind, all
/// on the same line.
pub fn tokenize(line: &str, file: FileId, line_no: usize) -> Result<Vec<Token>, ParseError> {
    lex(line, 0, file, line_no).map(|(tokens, _)| tokens)
}

/// Characters that end a word.
fn ends_word(c: char) -> bool {
    c.is_whitespace() || matches!(c, '=' | '(' | ')' | ',' | '{' | '}' | '\'' | '"' | ';')
}

/// [`ends_word`] for the ASCII characters, by code (`char::is_whitespace`
/// in ASCII is tab to carriage return and the space).
const ENDS_WORD_ASCII: [bool; 128] = {
    let mut t = [false; 128];
    let mut i = 0;
    while i < 128 {
        t[i] = matches!(
            i as u8,
            b'\t'..=b'\r' | b' ' | b'=' | b'(' | b')' | b',' | b'{' | b'}' | b'\'' | b'"' | b';'
        );
        i += 1;
    }
    t
};

/// [`tokenize`] from character `skip` on (past a continuation `+`); also
/// returns the span just after the last token, for "found end of line".
pub(crate) fn lex(line: &str, skip: usize, file: FileId, line_no: usize) -> Result<(Vec<Token>, Span), ParseError> {
    let mut tokens = Vec::new();
    let end = lex_into(line, skip, file, line_no, &mut tokens)?;
    Ok((tokens, end))
}

/// A cursor over a line: the byte offset and the character column (spans
/// count characters, the text is sliced by bytes).
#[derive(Clone, Copy)]
struct Cursor<'a> {
    line: &'a str,
    byte: usize,
    col: usize,
}

impl Cursor<'_> {
    fn peek(&self) -> Option<char> {
        match self.line.as_bytes().get(self.byte) {
            Some(&b) if b.is_ascii() => Some(char::from(b)),
            Some(_) => self.line[self.byte..].chars().next(),
            None => None,
        }
    }
    fn bump(&mut self, c: char) {
        self.byte += c.len_utf8();
        self.col += 1;
    }
    /// Past the rest of a word (ASCII a byte at a time, the rest decoded).
    fn skip_word(&mut self) {
        let bytes = self.line.as_bytes();
        while let Some(&b) = bytes.get(self.byte) {
            if b.is_ascii() {
                if ENDS_WORD_ASCII[usize::from(b)] {
                    return;
                }
                self.byte += 1;
                self.col += 1;
            } else {
                match self.peek() {
                    Some(c) if !ends_word(c) => self.bump(c),
                    _ => return,
                }
            }
        }
    }
}

/// [`lex`], appending to `tokens`.
fn lex_into(
    line: &str,
    skip: usize,
    file: FileId,
    line_no: usize,
    tokens: &mut Vec<Token>,
) -> Result<Span, ParseError> {
    let at = |col: usize| Span::new(file, line_no, col + 1);
    let mut cur = Cursor { line, byte: 0, col: 0 };
    while cur.col < skip {
        match cur.peek() {
            Some(c) => cur.bump(c),
            None => break,
        }
    }
    let mut end = at(skip);
    while let Some(c) = cur.peek() {
        let start = cur;
        let kind = match c {
            c if c.is_whitespace() => {
                cur.bump(c);
                continue;
            }
            ';' | '$' => break,
            '=' | '(' | ')' | ',' => {
                cur.bump(c);
                match c {
                    '=' => TokenKind::Equals,
                    '(' => TokenKind::LParen,
                    ')' => TokenKind::RParen,
                    _ => TokenKind::Comma,
                }
            }
            '{' => {
                let mut depth = 0usize;
                let mut closed = false;
                while let Some(c) = cur.peek() {
                    cur.bump(c);
                    match c {
                        '{' => depth += 1,
                        '}' => depth -= 1,
                        _ => {}
                    }
                    if depth == 0 {
                        closed = true;
                        break;
                    }
                }
                if !closed {
                    return Err(ParseError::Unterminated {
                        span: at(start.col),
                        what: "'{' expression",
                        expected: "a closing '}' on the same line",
                    });
                }
                TokenKind::Expr
            }
            '\'' | '"' => {
                cur.bump(c);
                let mut closed = false;
                while let Some(q) = cur.peek() {
                    cur.bump(q);
                    if q == c {
                        closed = true;
                        break;
                    }
                }
                if !closed {
                    return Err(ParseError::Unterminated {
                        span: at(start.col),
                        what: if c == '"' { "string" } else { "quoted expression" },
                        expected: if c == '"' {
                            "a closing '\"' on the same line"
                        } else {
                            "a closing quote (') on the same line"
                        },
                    });
                }
                if c == '"' {
                    TokenKind::Str
                } else {
                    TokenKind::Expr
                }
            }
            '}' => {
                return Err(ParseError::UnexpectedChar {
                    span: at(start.col),
                    found: '}',
                    expected: "a '}' without an opening '{'",
                });
            }
            _ => {
                cur.skip_word();
                TokenKind::Word
            }
        };
        // Expressions and strings without their (one-byte) delimiters.
        let text = match kind {
            TokenKind::Expr | TokenKind::Str => &line[start.byte + 1..cur.byte - 1],
            _ => &line[start.byte..cur.byte],
        };
        tokens.push(Token {
            kind,
            text: ShortStr::new(text),
            span: at(start.col),
        });
        end = at(cur.col);
    }
    Ok(end)
}

/// One statement's worth of tokens: a line and its `+` continuations.
#[derive(Debug, Clone)]
pub(crate) struct LogicalLine {
    /// All tokens, continuation lines included.
    pub tokens: Vec<Token>,
    /// Just after the last token, for errors about what is missing.
    pub end: Span,
}

/// What a physical line is, by its first non-blank character.
enum LineKind {
    Blank,
    Comment,
    /// A `+` at this character index.
    Continuation(usize),
    Content,
}

fn classify(line: &str) -> LineKind {
    match line.chars().enumerate().find(|(_, c)| !c.is_whitespace()) {
        None => LineKind::Blank,
        Some((_, '*')) => LineKind::Comment,
        Some((i, '+')) => LineKind::Continuation(i),
        Some(_) => LineKind::Content,
    }
}

/// Reads the logical lines of one file, lexing each physical line only
/// when it is reached (so that whatever follows `.end` is never lexed).
pub(crate) struct LineReader<'t> {
    lines: Vec<&'t str>,
    /// Index of the next physical line to look at.
    next: usize,
    file: FileId,
}

impl<'t> LineReader<'t> {
    /// A reader over `text`, starting at physical line `first` (0-based;
    /// 1 skips the title line).
    pub fn new(text: &'t str, file: FileId, first: usize) -> Self {
        LineReader {
            lines: text.lines().collect(),
            next: first,
            file,
        }
    }

    /// The next logical line, `None` at the end of the file. Comment and
    /// blank lines are skipped, also between a line and its continuations.
    pub fn next_line(&mut self) -> Option<Result<LogicalLine, ParseError>> {
        // Find the start of the next statement.
        let (start, skip) = loop {
            let line = *self.lines.get(self.next)?;
            let n = self.next;
            self.next += 1;
            match classify(line) {
                LineKind::Blank | LineKind::Comment => {}
                LineKind::Continuation(i) => {
                    return Some(Err(ParseError::OrphanContinuation {
                        span: Span::new(self.file, n + 1, i + 1),
                    }));
                }
                LineKind::Content => break (n, 0),
            }
        };
        let mut logical = match lex(self.lines[start], skip, self.file, start + 1) {
            Ok((tokens, end)) => LogicalLine { tokens, end },
            Err(e) => return Some(Err(e)),
        };
        // Append continuation lines, looking past comments and blank lines.
        let mut look = self.next;
        while let Some(&line) = self.lines.get(look) {
            match classify(line) {
                LineKind::Blank | LineKind::Comment => look += 1,
                LineKind::Continuation(i) => {
                    let before = logical.tokens.len();
                    match lex_into(line, i + 1, self.file, look + 1, &mut logical.tokens) {
                        Ok(end) => {
                            if logical.tokens.len() > before {
                                logical.end = end;
                            }
                        }
                        Err(e) => return Some(Err(e)),
                    }
                    look += 1;
                    self.next = look;
                }
                LineKind::Content => break,
            }
        }
        Some(Ok(logical))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::source::SourceFile;
    use crate::source::SourceMap;

    fn file() -> FileId {
        SourceMap::new().add(SourceFile::new("t", ""))
    }

    fn kinds_and_texts(line: &str) -> Vec<(TokenKind, String)> {
        tokenize(line, file(), 1)
            .unwrap()
            .into_iter()
            .map(|t| (t.kind, t.text.to_string()))
            .collect()
    }

    fn texts(line: &str) -> Vec<String> {
        kinds_and_texts(line).into_iter().map(|(_, t)| t).collect()
    }

    #[test]
    fn the_ascii_table_agrees_with_ends_word() {
        for b in 0..128u8 {
            assert_eq!(ENDS_WORD_ASCII[usize::from(b)], ends_word(char::from(b)), "{b:#x}");
        }
    }

    #[test]
    fn separators_and_groups() {
        assert_eq!(
            texts("V1 in 0 PULSE(0 1 1n 1n 1n 5n 10n)"),
            ["V1", "in", "0", "PULSE", "(", "0", "1", "1n", "1n", "1n", "5n", "10n", ")"]
        );
        assert_eq!(
            texts(".print tran V(a,b) i(v1)"),
            [".print", "tran", "V", "(", "a", ",", "b", ")", "i", "(", "v1", ")"]
        );
        assert_eq!(texts("r = 10"), texts("r=10"));
        assert_eq!(texts("C1 a b 1u ic=0"), ["C1", "a", "b", "1u", "ic", "=", "0"]);
    }

    #[test]
    fn expressions_and_strings_are_single_tokens() {
        use TokenKind::*;
        assert_eq!(
            kinds_and_texts("R1 a b {2 * max(r, 1k)} '3 + x' \"my file.cir\""),
            [
                (Word, "R1".into()),
                (Word, "a".into()),
                (Word, "b".into()),
                (Expr, "2 * max(r, 1k)".into()),
                (Expr, "3 + x".into()),
                (Str, "my file.cir".into()),
            ]
        );
        assert_eq!(kinds_and_texts("{a{b}c}"), [(Expr, "a{b}c".to_string())]);
    }

    #[test]
    fn inline_comments() {
        assert_eq!(texts("R1 a b 10k ; a comment (with parens"), ["R1", "a", "b", "10k"]);
        assert_eq!(texts("R1 a b 10k;comment"), ["R1", "a", "b", "10k"]);
        assert_eq!(texts("R1 a b 10k $ ngspice comment"), ["R1", "a", "b", "10k"]);
        assert_eq!(texts("R1 a$b c 1"), ["R1", "a$b", "c", "1"]);
    }

    #[test]
    fn columns_count_characters() {
        let t = tokenize("Rµ\tä  10k", file(), 4).unwrap();
        assert_eq!((t[0].span.line, t[0].span.col), (4, 1));
        assert_eq!(t[1].span.col, 4);
        assert_eq!(t[2].span.col, 7);
    }

    #[test]
    fn unterminated_and_stray() {
        let e = tokenize("R1 a b {2*x", file(), 1).unwrap_err();
        assert!(
            matches!(e, ParseError::Unterminated { span, .. } if span.col == 8),
            "{e:?}"
        );
        let e = tokenize("R1 a b 'x", file(), 1).unwrap_err();
        assert!(matches!(e, ParseError::Unterminated { .. }), "{e:?}");
        let e = tokenize(".include \"x", file(), 1).unwrap_err();
        assert!(matches!(e, ParseError::Unterminated { .. }), "{e:?}");
        let e = tokenize("R1 a b x}", file(), 1).unwrap_err();
        assert!(
            matches!(e, ParseError::UnexpectedChar { found: '}', span, .. } if span.col == 9),
            "{e:?}"
        );
    }

    #[test]
    fn logical_lines_join_continuations_across_comments() {
        let text = "title\n\nR1 a\n* comment\n\n+ b ; note\n  + 10k\nC1 b 0 1u\n+\n";
        let mut r = LineReader::new(text, file(), 1);
        let l = r.next_line().unwrap().unwrap();
        let got: Vec<_> = l
            .tokens
            .iter()
            .map(|t| (t.text.as_str(), t.span.line, t.span.col))
            .collect();
        assert_eq!(got, [("R1", 3, 1), ("a", 3, 4), ("b", 6, 3), ("10k", 7, 5)]);
        assert_eq!((l.end.line, l.end.col), (7, 8));
        let l = r.next_line().unwrap().unwrap();
        assert_eq!(l.tokens.len(), 4);
        assert_eq!((l.end.line, l.end.col), (8, 10));
        assert!(r.next_line().is_none());
    }

    #[test]
    fn orphan_continuation() {
        let mut r = LineReader::new("title\n* c\n+ 1 2\n", file(), 1);
        let e = r.next_line().unwrap().unwrap_err();
        assert!(matches!(e, ParseError::OrphanContinuation { span } if span.line == 3 && span.col == 1));
    }
}
