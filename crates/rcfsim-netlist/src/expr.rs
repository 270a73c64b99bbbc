//! Parameter expressions: the language of `{…}`, `'…'` and `.param`.
//!
//! Precedence, loosest first (all binary operators are left-associative
//! except `^`):
//!
//! | operators | meaning |
//! | --- | --- |
//! | `c ? a : b` | conditional (right-associative; only the chosen branch is evaluated) |
//! | `\|\|` | logical or |
//! | `&&` | logical and |
//! | `== != < <= > >=` | comparison, 1 for true and 0 for false |
//! | `+ -` | sum, difference |
//! | `* /` | product, quotient |
//! | unary `- + !` | negation, identity, logical not |
//! | `^` or `**` | power, right-associative: `2^3^2` = 2⁹, `-2^2` = −4, `2^-1` = 0.5 |
//!
//! Operands are numbers with SPICE suffixes (`1k`, `4.7u`, `10kohm`, see
//! [`parse_number`]), parameter names (letters, digits and `_`, starting
//! with a letter or `_`, case-insensitive), the constant `pi` (a
//! parameter of that name takes precedence), parenthesised expressions and
//! calls of [`Func`]tions.

use crate::number::parse_number;
use crate::scope::Scope;
use rcfsim_core::suggest::{did_you_mean, suggest};
use std::fmt;
use thiserror::Error;

/// Deepest nesting of parentheses, unary operators and conditionals.
const MAX_NESTING: usize = 64;
/// Deepest expression tree (bounds the recursion of evaluation).
const MAX_DEPTH: usize = 1000;

/// A parsed expression.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    /// A literal.
    Number(f64),
    /// A parameter (or the constant `pi`), name in lower case.
    Param(String),
    /// A unary operation.
    Unary(UnaryOp, Box<Expr>),
    /// A binary operation.
    Binary(BinaryOp, Box<Expr>, Box<Expr>),
    /// `condition ? then : otherwise`.
    Cond(Box<Expr>, Box<Expr>, Box<Expr>),
    /// A function call, its arity already checked.
    Call(Func, Vec<Expr>),
}

/// Unary operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum UnaryOp {
    /// `-x`.
    Neg,
    /// `!x`: 1 when `x` is 0, else 0.
    Not,
}

/// Binary operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BinaryOp {
    /// `+`.
    Add,
    /// `-`.
    Sub,
    /// `*`.
    Mul,
    /// `/`.
    Div,
    /// `^` or `**`.
    Pow,
    /// `==`.
    Eq,
    /// `!=`.
    Ne,
    /// `<`.
    Lt,
    /// `<=`.
    Le,
    /// `>`.
    Gt,
    /// `>=`.
    Ge,
    /// `&&`.
    And,
    /// `||`.
    Or,
}

impl BinaryOp {
    /// The operator as written.
    pub fn symbol(self) -> &'static str {
        use BinaryOp::*;
        match self {
            Add => "+",
            Sub => "-",
            Mul => "*",
            Div => "/",
            Pow => "^",
            Eq => "==",
            Ne => "!=",
            Lt => "<",
            Le => "<=",
            Gt => ">",
            Ge => ">=",
            And => "&&",
            Or => "||",
        }
    }
}

/// The built-in functions. Angles are in radians; `log` is the natural
/// logarithm, as in SPICE.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Func {
    /// `sqrt(x)`.
    Sqrt,
    /// `exp(x)`.
    Exp,
    /// `ln(x)`, also `log(x)`.
    Ln,
    /// `log10(x)`.
    Log10,
    /// `sin(x)`.
    Sin,
    /// `cos(x)`.
    Cos,
    /// `tan(x)`.
    Tan,
    /// `asin(x)`.
    Asin,
    /// `acos(x)`.
    Acos,
    /// `atan(x)`.
    Atan,
    /// `atan2(y, x)`.
    Atan2,
    /// `sinh(x)`.
    Sinh,
    /// `cosh(x)`.
    Cosh,
    /// `tanh(x)`.
    Tanh,
    /// `abs(x)`.
    Abs,
    /// `sgn(x)`: −1, 0 or 1.
    Sgn,
    /// `min(a, b, …)`, two or more arguments.
    Min,
    /// `max(a, b, …)`, two or more arguments.
    Max,
    /// `pow(x, y)` = `x^y`.
    Pow,
    /// `floor(x)`.
    Floor,
    /// `ceil(x)`.
    Ceil,
}

/// Function names as written, with what they call and how many arguments
/// they take (`None`: two or more).
const FUNCS: &[(&str, Func, Option<usize>)] = &[
    ("sqrt", Func::Sqrt, Some(1)),
    ("exp", Func::Exp, Some(1)),
    ("ln", Func::Ln, Some(1)),
    ("log", Func::Ln, Some(1)),
    ("log10", Func::Log10, Some(1)),
    ("sin", Func::Sin, Some(1)),
    ("cos", Func::Cos, Some(1)),
    ("tan", Func::Tan, Some(1)),
    ("asin", Func::Asin, Some(1)),
    ("acos", Func::Acos, Some(1)),
    ("atan", Func::Atan, Some(1)),
    ("atan2", Func::Atan2, Some(2)),
    ("sinh", Func::Sinh, Some(1)),
    ("cosh", Func::Cosh, Some(1)),
    ("tanh", Func::Tanh, Some(1)),
    ("abs", Func::Abs, Some(1)),
    ("sgn", Func::Sgn, Some(1)),
    ("min", Func::Min, None),
    ("max", Func::Max, None),
    ("pow", Func::Pow, Some(2)),
    ("floor", Func::Floor, Some(1)),
    ("ceil", Func::Ceil, Some(1)),
];

impl Func {
    /// The function's name (`ln` for both `ln` and `log`).
    pub fn name(self) -> &'static str {
        FUNCS.iter().find(|f| f.1 == self).map_or("?", |f| f.0)
    }

    /// The function called `name` (case-insensitive), if any.
    pub fn from_name(name: &str) -> Option<Func> {
        FUNCS.iter().find(|f| f.0.eq_ignore_ascii_case(name)).map(|f| f.1)
    }

    fn apply(self, a: &[f64]) -> f64 {
        let x = a.first().copied().unwrap_or(f64::NAN);
        let y = a.get(1).copied().unwrap_or(f64::NAN);
        match self {
            Func::Sqrt => x.sqrt(),
            Func::Exp => x.exp(),
            Func::Ln => x.ln(),
            Func::Log10 => x.log10(),
            Func::Sin => x.sin(),
            Func::Cos => x.cos(),
            Func::Tan => x.tan(),
            Func::Asin => x.asin(),
            Func::Acos => x.acos(),
            Func::Atan => x.atan(),
            Func::Atan2 => x.atan2(y),
            Func::Sinh => x.sinh(),
            Func::Cosh => x.cosh(),
            Func::Tanh => x.tanh(),
            Func::Abs => x.abs(),
            Func::Sgn => {
                if x > 0.0 {
                    1.0
                } else if x < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            }
            Func::Min => a.iter().copied().fold(f64::INFINITY, f64::min),
            Func::Max => a.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            Func::Pow => x.powf(y),
            Func::Floor => x.floor(),
            Func::Ceil => x.ceil(),
        }
    }
}

/// An expression that does not parse. Converted to
/// [`ParseError::Expr`](crate::ParseError::Expr) with a span by the parser.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
#[error("{message} (at character {})", .offset + 1)]
pub struct ExprError {
    /// Character offset (0-based) into the expression text.
    pub offset: usize,
    /// What is wrong and what was expected.
    pub message: String,
}

/// An expression that parses but cannot be evaluated.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum EvalError {
    /// A name that is no parameter in scope.
    #[error("unknown parameter '{name}'{}", did_you_mean(.suggestion))]
    UnknownParam {
        /// The name, lower case.
        name: String,
        /// The closest parameter in scope.
        suggestion: Option<String>,
    },
    /// A value written as a word that is neither a number nor a parameter.
    #[error("'{text}' is neither a number nor a known parameter{}", did_you_mean(.suggestion))]
    NotANumber {
        /// The word.
        text: String,
        /// The closest parameter in scope.
        suggestion: Option<String>,
    },
    /// A word that starts like a number but is not one (`1..5`).
    #[error("bad number '{text}': expected a SPICE number such as 10k, 4.7u or 2.5e-3")]
    BadNumber {
        /// The word.
        text: String,
    },
    /// A quotient with a zero divisor.
    #[error("division by zero in {numerator} / 0")]
    DivisionByZero {
        /// The dividend.
        numerator: f64,
    },
    /// An operation without a finite result (`sqrt(-1)`, `ln(0)`, `10^400`).
    #[error("{operation} has no finite value")]
    Domain {
        /// The operation with its operands (`sqrt(-1)`).
        operation: String,
    },
    /// Parameters defined in terms of each other.
    #[error("parameters defined in a cycle: {}", .names.join(" -> "))]
    Cycle {
        /// The cycle, first and last the same.
        names: Vec<String>,
    },
}

impl EvalError {
    /// Attach a place in the deck.
    pub fn at(self, span: crate::Span) -> crate::ParseError {
        crate::ParseError::Eval { span, error: self }
    }
}

impl Expr {
    /// Parse an expression (the text inside `{…}`).
    ///
    /// ```
    /// use rcfsim_netlist::{Expr, Scope};
    /// let e = Expr::parse("2 * max(R, 1k) + 10k / 4").unwrap();
    /// let mut scope = Scope::new();
    /// scope.set("r", 500.0);
    /// assert_eq!(e.eval(&scope).unwrap(), 4500.0);
    /// ```
    pub fn parse(text: &str) -> Result<Expr, ExprError> {
        let toks = lex(text)?;
        let mut p = Parser {
            toks: &toks,
            pos: 0,
            nesting: 0,
        };
        let (e, _) = p.ternary()?;
        match p.peek() {
            Tok::End => Ok(e),
            t => Err(p.error(format!(
                "expected an operator or the end of the expression, found {}",
                t.describe()
            ))),
        }
    }

    /// Evaluate in `scope`.
    pub fn eval(&self, scope: &Scope<'_>) -> Result<f64, EvalError> {
        match self {
            Expr::Number(v) => Ok(*v),
            Expr::Param(name) => scope.get(name).or_else(|| constant(name)).ok_or_else(|| {
                let names = scope.names();
                EvalError::UnknownParam {
                    name: name.clone(),
                    suggestion: suggest(name, names.iter().copied().chain(["pi"])).map(str::to_string),
                }
            }),
            Expr::Unary(op, x) => {
                let x = x.eval(scope)?;
                Ok(match op {
                    UnaryOp::Neg => -x,
                    UnaryOp::Not => bool_value(x == 0.0),
                })
            }
            Expr::Binary(op, a, b) => binary(*op, a, b, scope),
            Expr::Cond(c, a, b) => {
                if c.eval(scope)? != 0.0 {
                    a.eval(scope)
                } else {
                    b.eval(scope)
                }
            }
            Expr::Call(f, args) => {
                // The arguments on the stack: a `.meas` expression is
                // evaluated at every output row.
                let mut stack = [0.0; 8];
                let mut heap = Vec::new();
                let values = if args.len() <= stack.len() {
                    &mut stack[..args.len()]
                } else {
                    heap.resize(args.len(), 0.0);
                    &mut heap[..]
                };
                for (v, a) in values.iter_mut().zip(args) {
                    *v = a.eval(scope)?;
                }
                let values = &*values;
                let r = f.apply(values);
                if r.is_finite() {
                    Ok(r)
                } else {
                    let list: Vec<String> = values.iter().map(f64::to_string).collect();
                    Err(EvalError::Domain {
                        operation: format!("{}({})", f.name(), list.join(", ")),
                    })
                }
            }
        }
    }

    /// The parameter names the expression refers to (lower case, each once,
    /// in order of appearance; `pi` included when used).
    pub fn params(&self) -> Vec<&str> {
        let mut out = Vec::new();
        self.collect_params(&mut out);
        out
    }

    fn collect_params<'a>(&'a self, out: &mut Vec<&'a str>) {
        match self {
            Expr::Number(_) => {}
            Expr::Param(n) => {
                if !out.contains(&n.as_str()) {
                    out.push(n);
                }
            }
            Expr::Unary(_, x) => x.collect_params(out),
            Expr::Binary(_, a, b) => {
                a.collect_params(out);
                b.collect_params(out);
            }
            Expr::Cond(c, a, b) => {
                c.collect_params(out);
                a.collect_params(out);
                b.collect_params(out);
            }
            Expr::Call(_, args) => args.iter().for_each(|a| a.collect_params(out)),
        }
    }
}

impl fmt::Display for Expr {
    /// Fully parenthesised, parseable form (`(2 * r)`).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Expr::Number(v) => write!(f, "{v:e}"),
            Expr::Param(n) => f.write_str(n),
            Expr::Unary(UnaryOp::Neg, x) => write!(f, "(-{x})"),
            Expr::Unary(UnaryOp::Not, x) => write!(f, "(!{x})"),
            Expr::Binary(op, a, b) => write!(f, "({a} {} {b})", op.symbol()),
            Expr::Cond(c, a, b) => write!(f, "({c} ? {a} : {b})"),
            Expr::Call(func, args) => {
                write!(f, "{}(", func.name())?;
                for (i, a) in args.iter().enumerate() {
                    if i > 0 {
                        f.write_str(", ")?;
                    }
                    write!(f, "{a}")?;
                }
                f.write_str(")")
            }
        }
    }
}

fn constant(name: &str) -> Option<f64> {
    (name == "pi").then_some(std::f64::consts::PI)
}

fn bool_value(b: bool) -> f64 {
    if b {
        1.0
    } else {
        0.0
    }
}

fn binary(op: BinaryOp, a: &Expr, b: &Expr, scope: &Scope<'_>) -> Result<f64, EvalError> {
    use BinaryOp::*;
    let x = a.eval(scope)?;
    // Logical operators short-circuit.
    match op {
        And if x == 0.0 => return Ok(0.0),
        Or if x != 0.0 => return Ok(1.0),
        _ => {}
    }
    let y = b.eval(scope)?;
    let r = match op {
        Add => x + y,
        Sub => x - y,
        Mul => x * y,
        Div if y == 0.0 => return Err(EvalError::DivisionByZero { numerator: x }),
        Div => x / y,
        Pow => x.powf(y),
        Eq => bool_value(x == y),
        Ne => bool_value(x != y),
        Lt => bool_value(x < y),
        Le => bool_value(x <= y),
        Gt => bool_value(x > y),
        Ge => bool_value(x >= y),
        And | Or => bool_value(y != 0.0),
    };
    if r.is_finite() {
        Ok(r)
    } else {
        Err(EvalError::Domain {
            operation: format!("{x} {} {y}", op.symbol()),
        })
    }
}

// ---------------------------------------------------------------- lexing

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Num(f64),
    Ident(String),
    /// An operator or punctuation, as written (`**` is kept as `**`).
    Op(&'static str),
    End,
}

impl Tok {
    fn describe(&self) -> String {
        match self {
            Tok::Num(v) => format!("the number {v}"),
            Tok::Ident(n) => format!("'{n}'"),
            Tok::Op(o) => format!("'{o}'"),
            Tok::End => "the end of the expression".to_string(),
        }
    }
}

/// Operators, longest first so that `**` wins over `*`.
const OPS: &[&str] = &[
    "**", "==", "!=", "<=", ">=", "&&", "||", "+", "-", "*", "/", "^", "(", ")", ",", "?", ":", "<", ">", "!",
];

/// True when a number starts at `chars[i]` (a digit, or a point before one).
pub(crate) fn starts_number(chars: &[char], i: usize) -> bool {
    chars.get(i).is_some_and(char::is_ascii_digit)
        || (chars.get(i) == Some(&'.') && chars.get(i + 1).is_some_and(char::is_ascii_digit))
}

/// The end of the number starting at `start`: it runs over digits, points,
/// an exponent with its sign and letters (suffix and unit); `parse_number`
/// judges the whole run.
pub(crate) fn number_end(chars: &[char], start: usize) -> usize {
    let is_word = |c: char| c.is_alphanumeric() || c == '_';
    let mut i = start;
    while let Some(&d) = chars.get(i) {
        let exponent_sign = matches!(d, '+' | '-')
            && matches!(chars.get(i.wrapping_sub(1)), Some('e' | 'E'))
            && chars.get(i + 1).is_some_and(char::is_ascii_digit)
            && chars[start..i - 1].iter().all(|c| c.is_ascii_digit() || *c == '.');
        if is_word(d) || d == '.' || exponent_sign {
            i += 1;
        } else {
            break;
        }
    }
    i
}

fn lex(text: &str) -> Result<Vec<(Tok, usize)>, ExprError> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    let is_word = |c: char| c.is_alphanumeric() || c == '_';
    while let Some(&c) = chars.get(i) {
        let start = i;
        if c.is_whitespace() {
            i += 1;
            continue;
        }
        if starts_number(&chars, i) {
            i = number_end(&chars, i);
            let word: String = chars[start..i].iter().collect();
            let value = parse_number(&word).ok_or_else(|| ExprError {
                offset: start,
                message: format!("bad number '{word}': expected a SPICE number such as 10k, 4.7u or 2.5e-3"),
            })?;
            out.push((Tok::Num(value), start));
        } else if c.is_alphabetic() || c == '_' {
            while chars.get(i).is_some_and(|&c| is_word(c)) {
                i += 1;
            }
            out.push((Tok::Ident(chars[start..i].iter().collect()), start));
        } else if let Some(op) = OPS
            .iter()
            .find(|op| op.chars().enumerate().all(|(k, oc)| chars.get(i + k) == Some(&oc)))
        {
            i += op.chars().count();
            out.push((Tok::Op(op), start));
        } else {
            let message = match c {
                '=' => "unexpected '=': expected '==' for a comparison".to_string(),
                '&' | '|' => format!("unexpected '{c}': expected '{c}{c}'"),
                _ => format!("unexpected character '{c}': expected a number, a name, an operator or a parenthesis"),
            };
            return Err(ExprError { offset: start, message });
        }
    }
    out.push((Tok::End, chars.len()));
    Ok(out)
}

// --------------------------------------------------------------- parsing

/// Recursive-descent parser. Every production returns the expression and
/// the depth of its tree.
struct Parser<'t> {
    toks: &'t [(Tok, usize)],
    pos: usize,
    nesting: usize,
}

type Parsed = Result<(Expr, usize), ExprError>;

impl Parser<'_> {
    fn peek(&self) -> &Tok {
        self.toks.get(self.pos).map_or(&Tok::End, |t| &t.0)
    }

    fn offset(&self) -> usize {
        self.toks.get(self.pos).or(self.toks.last()).map_or(0, |t| t.1)
    }

    fn error(&self, message: String) -> ExprError {
        ExprError {
            offset: self.offset(),
            message,
        }
    }

    /// Consume operator `op` if it is next.
    fn eat(&mut self, op: &str) -> bool {
        if matches!(self.peek(), Tok::Op(o) if *o == op) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    fn expect(&mut self, op: &str, why: &str) -> Result<(), ExprError> {
        if self.eat(op) {
            Ok(())
        } else {
            Err(self.error(format!("expected '{op}' {why}, found {}", self.peek().describe())))
        }
    }

    fn enter(&mut self) -> Result<(), ExprError> {
        self.nesting += 1;
        if self.nesting > MAX_NESTING {
            Err(self.error(format!("expression nested too deeply (more than {MAX_NESTING} levels)")))
        } else {
            Ok(())
        }
    }

    fn node(&self, e: Expr, depth: usize) -> Parsed {
        if depth > MAX_DEPTH {
            Err(self.error(format!(
                "expression too large (more than {MAX_DEPTH} levels of operations)"
            )))
        } else {
            Ok((e, depth))
        }
    }

    fn binary(&self, op: BinaryOp, (a, da): (Expr, usize), (b, db): (Expr, usize)) -> Parsed {
        self.node(Expr::Binary(op, Box::new(a), Box::new(b)), da.max(db) + 1)
    }

    fn ternary(&mut self) -> Parsed {
        self.enter()?;
        let cond = self.or()?;
        let r = if self.eat("?") {
            let a = self.ternary()?;
            self.expect(":", "in the conditional 'c ? a : b'")?;
            let b = self.ternary()?;
            let depth = cond.1.max(a.1).max(b.1) + 1;
            self.node(Expr::Cond(Box::new(cond.0), Box::new(a.0), Box::new(b.0)), depth)
        } else {
            Ok(cond)
        };
        self.nesting -= 1;
        r
    }

    /// One left-associative level: operands from `next`, operators from `ops`.
    fn left_assoc(&mut self, ops: &[(&str, BinaryOp)], next: fn(&mut Self) -> Parsed) -> Parsed {
        let mut lhs = next(self)?;
        'outer: loop {
            for &(sym, op) in ops {
                if self.eat(sym) {
                    let rhs = next(self)?;
                    lhs = self.binary(op, lhs, rhs)?;
                    continue 'outer;
                }
            }
            return Ok(lhs);
        }
    }

    fn or(&mut self) -> Parsed {
        self.left_assoc(&[("||", BinaryOp::Or)], Self::and)
    }

    fn and(&mut self) -> Parsed {
        self.left_assoc(&[("&&", BinaryOp::And)], Self::comparison)
    }

    fn comparison(&mut self) -> Parsed {
        use BinaryOp::*;
        self.left_assoc(
            &[("==", Eq), ("!=", Ne), ("<=", Le), (">=", Ge), ("<", Lt), (">", Gt)],
            Self::sum,
        )
    }

    fn sum(&mut self) -> Parsed {
        self.left_assoc(&[("+", BinaryOp::Add), ("-", BinaryOp::Sub)], Self::product)
    }

    fn product(&mut self) -> Parsed {
        self.left_assoc(&[("*", BinaryOp::Mul), ("/", BinaryOp::Div)], Self::unary)
    }

    fn unary(&mut self) -> Parsed {
        let op = if self.eat("-") {
            Some(UnaryOp::Neg)
        } else if self.eat("!") {
            Some(UnaryOp::Not)
        } else if self.eat("+") {
            None
        } else {
            return self.power();
        };
        self.enter()?;
        let (x, d) = self.unary()?;
        self.nesting -= 1;
        match op {
            Some(op) => self.node(Expr::Unary(op, Box::new(x)), d + 1),
            None => Ok((x, d)),
        }
    }

    fn power(&mut self) -> Parsed {
        let base = self.primary()?;
        if self.eat("^") || self.eat("**") {
            self.enter()?;
            // The exponent may carry a sign (`2^-1`) and is right-associative.
            let exponent = self.unary()?;
            self.nesting -= 1;
            self.binary(BinaryOp::Pow, base, exponent)
        } else {
            Ok(base)
        }
    }

    fn primary(&mut self) -> Parsed {
        match self.peek().clone() {
            Tok::Num(v) => {
                self.pos += 1;
                Ok((Expr::Number(v), 1))
            }
            Tok::Ident(name) => {
                let at = self.offset();
                self.pos += 1;
                if self.eat("(") {
                    self.call(&name, at)
                } else {
                    Ok((Expr::Param(name.to_ascii_lowercase()), 1))
                }
            }
            Tok::Op("(") => {
                self.pos += 1;
                let inner = self.ternary()?;
                self.expect(")", "to close '('")?;
                Ok(inner)
            }
            t => Err(self.error(format!(
                "expected a number, a parameter name, a function call or '(', found {}",
                t.describe()
            ))),
        }
    }

    /// A call of `name`, whose `(` was just consumed; `at` is the name's offset.
    fn call(&mut self, name: &str, at: usize) -> Parsed {
        let Some(&(_, func, arity)) = FUNCS.iter().find(|f| f.0.eq_ignore_ascii_case(name)) else {
            let names: Vec<&str> = FUNCS.iter().map(|f| f.0).collect();
            let hint = match suggest(name, names.iter().copied()) {
                Some(s) => format!(", did you mean '{s}'?"),
                None => format!(" (functions: {})", names.join(", ")),
            };
            return Err(ExprError {
                offset: at,
                message: format!("unknown function '{name}'{hint}"),
            });
        };
        let mut args = Vec::new();
        let mut depth = 0;
        if !self.eat(")") {
            loop {
                let (a, d) = self.ternary()?;
                args.push(a);
                depth = depth.max(d);
                if self.eat(")") {
                    break;
                }
                self.expect(",", &format!("or ')' in the arguments of {name}()"))?;
            }
        }
        let ok = match arity {
            Some(n) => args.len() == n,
            None => args.len() >= 2,
        };
        if !ok {
            let wanted = match arity {
                Some(1) => "1 argument".to_string(),
                Some(n) => format!("{n} arguments"),
                None => "2 or more arguments".to_string(),
            };
            return Err(ExprError {
                offset: at,
                message: format!("{name}() takes {wanted}, but {} were given", args.len()),
            });
        }
        self.node(Expr::Call(func, args), depth + 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eval(text: &str) -> f64 {
        let mut s = Scope::new();
        s.set("a", 2.0);
        s.set("b", 3.0);
        s.set("Rload", 1e3);
        Expr::parse(text)
            .unwrap_or_else(|e| panic!("'{text}': {e}"))
            .eval(&s)
            .unwrap_or_else(|e| panic!("'{text}': {e}"))
    }

    fn parse_err(text: &str) -> ExprError {
        Expr::parse(text).expect_err(text)
    }

    fn eval_err(text: &str) -> EvalError {
        Expr::parse(text).unwrap().eval(&Scope::new()).expect_err(text)
    }

    #[test]
    fn precedence_and_associativity() {
        let table: &[(&str, f64)] = &[
            ("1 + 2 * 3", 7.0),
            ("(1 + 2) * 3", 9.0),
            ("10 - 4 - 3", 3.0),
            ("16 / 4 / 2", 2.0),
            ("2 ^ 3 ^ 2", 512.0),
            ("2 ** 3", 8.0),
            ("-2 ^ 2", -4.0),
            ("(-2) ^ 2", 4.0),
            ("2 ^ -1", 0.5),
            ("-a * -b", 6.0),
            ("--a", 2.0),
            ("+a", 2.0),
            ("a * b + 1", 7.0),
            ("1 + a * b ^ 2", 19.0),
            ("1 < 2 + 0", 1.0),
            ("a == 2 && b == 3", 1.0),
            ("a == 3 || b == 3", 1.0),
            ("!0 + !5", 1.0),
            ("a > b ? 10 : 20", 20.0),
            ("a < b ? 10 : 20", 10.0),
            ("1 ? 0 ? 5 : 6 : 7", 6.0),
            ("a >= 2", 1.0),
            ("a <= 1.5", 0.0),
            ("a != 2", 0.0),
        ];
        for &(text, want) in table {
            assert_eq!(eval(text), want, "{text}");
        }
    }

    #[test]
    fn suffixes_names_and_functions() {
        let close = |text: &str, want: f64| {
            let got = eval(text);
            assert!(
                (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                "{text}: {got} vs {want}"
            );
        };
        close("2*1k", 2e3);
        close("1meg/1k", 1e3);
        close("4.7uF * 2", 9.4e-6);
        close("1e-3 + 2.5E+3", 2500.001);
        close("RLOAD / rload", 1.0);
        close("sqrt(16)", 4.0);
        close("exp(0) + ln(1) + log(1)", 1.0);
        close("log10(1k)", 3.0);
        close("sin(pi / 2) + cos(0) + tan(0)", 2.0);
        close("atan(1) * 4", std::f64::consts::PI);
        close("atan2(1, 1)", std::f64::consts::FRAC_PI_4);
        close("abs(-3) + min(a, b) + max(a, b, 7)", 12.0);
        close("pow(2, 10)", 1024.0);
        close("floor(2.7) + ceil(2.2)", 5.0);
        close("sgn(-4) + sgn(0) + sgn(9)", 0.0);
        close("SQRT(A * 8)", 4.0);
        close("  2 * (a + (b - 1)) ", 8.0);
    }

    #[test]
    fn params_lists_references() {
        let e = Expr::parse("a * sqrt(b) + a + pi").unwrap();
        assert_eq!(e.params(), ["a", "b", "pi"]);
    }

    #[test]
    fn display_round_trips() {
        let e = Expr::parse("-a + 2*max(b, 1) ^ 2 > 3 ? 1 : !a").unwrap();
        let again = Expr::parse(&e.to_string()).unwrap();
        assert_eq!(e, again);
    }

    #[test]
    fn syntax_errors_point_at_the_problem() {
        let e = parse_err("1 + * 2");
        assert_eq!(e.offset, 4);
        assert!(e.message.contains("expected a number"), "{e}");
        let e = parse_err("(1 + 2");
        assert_eq!(e.offset, 6);
        assert!(e.message.contains("expected ')'"), "{e}");
        let e = parse_err("1 2");
        assert!(e.message.contains("expected an operator"), "{e}");
        let e = parse_err("sqr(4)");
        assert_eq!(e.offset, 0);
        assert!(e.message.contains("did you mean 'sqrt'"), "{e}");
        let e = parse_err("frobnicate(4)");
        assert!(e.message.contains("functions: sqrt"), "{e}");
        let e = parse_err("sqrt(1, 2)");
        assert!(e.message.contains("takes 1 argument, but 2"), "{e}");
        let e = parse_err("max(1)");
        assert!(e.message.contains("2 or more"), "{e}");
        let e = parse_err("a = 1");
        assert!(e.message.contains("'=='"), "{e}");
        let e = parse_err("2 * 1..5");
        assert_eq!(e.offset, 4);
        assert!(e.message.contains("bad number '1..5'"), "{e}");
        let e = parse_err("a ? b");
        assert!(e.message.contains("':'"), "{e}");
        assert!(parse_err("").message.contains("found the end"));
        assert!(parse_err("@").message.contains("unexpected character '@'"));
    }

    #[test]
    fn exponent_signs_are_part_of_numbers_only_after_a_mantissa() {
        assert_eq!(eval("1e-3*1000"), 1.0);
        assert_eq!(eval("2e+1"), 20.0);
        // `1k-1` is 1k minus 1, not an exponent.
        assert_eq!(eval("1k-1"), 999.0);
    }

    #[test]
    fn eval_errors() {
        let mut s = Scope::new();
        s.set("rload", 1.0);
        let e = Expr::parse("2 * rlaod").unwrap().eval(&s).unwrap_err();
        assert_eq!(
            e,
            EvalError::UnknownParam {
                name: "rlaod".into(),
                suggestion: Some("rload".into())
            }
        );
        assert_eq!(e.to_string(), "unknown parameter 'rlaod', did you mean 'rload'?");
        assert!(matches!(eval_err("1 / 0"), EvalError::DivisionByZero { .. }));
        assert_eq!(eval_err("sqrt(-1)").to_string(), "sqrt(-1) has no finite value");
        assert_eq!(eval_err("ln(0)").to_string(), "ln(0) has no finite value");
        assert!(matches!(eval_err("10 ^ 400"), EvalError::Domain { .. }));
        // Only the chosen branch is evaluated.
        assert_eq!(Expr::parse("1 ? 2 : 1/0").unwrap().eval(&s).unwrap(), 2.0);
        assert_eq!(Expr::parse("0 && 1/0").unwrap().eval(&s).unwrap(), 0.0);
    }

    #[test]
    fn deep_input_is_an_error_not_a_crash() {
        let deep = format!("{}1{}", "(".repeat(5000), ")".repeat(5000));
        assert!(parse_err(&deep).message.contains("nested too deeply"));
        let long = vec!["1"; 5000].join("+");
        assert!(parse_err(&long).message.contains("too large"));
        let minus = format!("{}1", "-".repeat(5000));
        assert!(parse_err(&minus).message.contains("nested too deeply"));
        let fine = vec!["1"; 500].join("+");
        assert_eq!(eval(&fine), 500.0);
    }
}
