//! The syntax tree: a [`Deck`] of [`Statement`]s.
//!
//! Values are kept unevaluated ([`Value`], [`Expr`]): they may refer to
//! parameters whose values depend on the subcircuit instance. Included
//! files are spliced in place of their `.include` line; each statement's
//! span says which file it came from.

use crate::args::{ArgList, Pair, Value};
use crate::error::ParseError;
use crate::expr::Expr;
use crate::scope::Scope;
use crate::short::ShortStr;
use crate::source::Span;

/// A parsed deck.
#[derive(Debug, Clone, PartialEq)]
pub struct Deck {
    /// The first line of the deck, trimmed.
    pub title: String,
    /// Where the title is (line 1).
    pub title_span: Span,
    /// The statements in order, up to `.end`.
    pub statements: Vec<Statement>,
}

impl Deck {
    /// The top-level elements (not those inside `.subckt` bodies).
    pub fn elements(&self) -> impl Iterator<Item = &Element> {
        self.statements.iter().filter_map(|s| match s {
            Statement::Element(e) => Some(e),
            _ => None,
        })
    }

    /// The top-level `.param` definitions, in order.
    pub fn params(&self) -> impl Iterator<Item = &ParamDef> {
        self.statements.iter().flat_map(|s| match s {
            Statement::Param(p) => p.defs.as_slice(),
            _ => &[],
        })
    }

    /// The top-level `.model`s.
    pub fn models(&self) -> impl Iterator<Item = &Model> {
        self.statements.iter().filter_map(|s| match s {
            Statement::Model(m) => Some(&**m),
            _ => None,
        })
    }

    /// The top-level `.subckt` definitions.
    pub fn subckts(&self) -> impl Iterator<Item = &Subckt> {
        self.statements.iter().filter_map(|s| match s {
            Statement::Subckt(s) => Some(&**s),
            _ => None,
        })
    }

    /// The top-level subcircuit named `name` (ASCII case ignored).
    pub fn subckt(&self, name: &str) -> Option<&Subckt> {
        self.subckts().find(|s| s.name.eq_ignore_ascii_case(name))
    }

    /// A scope holding the top-level `.param`s, evaluated with
    /// [`Scope::define_all`].
    pub fn global_scope(&self) -> Result<Scope<'static>, ParseError> {
        let mut scope = Scope::new();
        scope.define_all(self.params())?;
        Ok(scope)
    }
}

/// One statement: an element line or a directive.
#[derive(Debug, Clone, PartialEq)]
pub enum Statement {
    /// An element line (`R1 a b 10k`, `X1 in out filter`).
    Element(Element),
    /// `.tran` (boxed: its four values make it the largest statement).
    Tran(Box<Tran>),
    /// `.op`.
    Op(Op),
    /// `.ic`.
    Ic(Ic),
    /// `.param`.
    Param(Params),
    /// `.subckt` … `.ends` (boxed, as `.model`: element lines, the
    /// bulk of a large deck, are a third of their size).
    Subckt(Box<Subckt>),
    /// `.model`.
    Model(Box<Model>),
    /// `.options` (also `.option`, `.opt`).
    Options(Options),
    /// `.print`.
    Print(Print),
    /// `.stop when …`.
    Stop(crate::study::Stop),
    /// `.meas tran …` (boxed: a TRIG/TARG measure is large).
    Meas(Box<crate::study::Meas>),
    /// `.step param …`.
    Step(crate::study::Step),
}

impl Statement {
    /// Where the statement starts (its name or directive).
    pub fn span(&self) -> Span {
        match self {
            Statement::Element(s) => s.span,
            Statement::Tran(s) => s.span,
            Statement::Op(s) => s.span,
            Statement::Ic(s) => s.span,
            Statement::Param(s) => s.span,
            Statement::Subckt(s) => s.span,
            Statement::Model(s) => s.span,
            Statement::Options(s) => s.span,
            Statement::Print(s) => s.span,
            Statement::Stop(s) => s.span,
            Statement::Meas(s) => s.span,
            Statement::Step(s) => s.span,
        }
    }
}

/// A name with its position (a subcircuit port).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Ident {
    /// As written.
    pub name: String,
    /// Where.
    pub span: Span,
}

/// An element line. Its fields mean what its letter says, which is the
/// elaborator's business: the syntax layer offers its tokens classified.
#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    /// The element's name as written (`R1`, `vin`); its first letter is its kind.
    pub name: ShortStr,
    /// The tokens after the name, continuation lines included, read with
    /// [`ArgList::parse`].
    pub args: ArgList,
    /// The name's position.
    pub span: Span,
}

impl Element {
    /// The element letter in lower case (`'r'` for `R1`).
    pub fn letter(&self) -> char {
        self.name.chars().next().map_or(' ', |c| c.to_ascii_lowercase())
    }
}

/// `.tran TSTEP TSTOP [TSTART [TMAX]] [UIC]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Tran {
    /// Output (and default fixed) step.
    pub tstep: Value,
    /// End time.
    pub tstop: Value,
    /// Start of output.
    pub tstart: Option<Value>,
    /// Largest step.
    pub tmax: Option<Value>,
    /// `UIC`: skip the operating point, start from the initial conditions.
    pub uic: bool,
    /// The directive.
    pub span: Span,
}

/// `.op`.
#[derive(Debug, Clone, PartialEq)]
pub struct Op {
    /// The directive.
    pub span: Span,
}

/// `.ic V(node)=value …`.
#[derive(Debug, Clone, PartialEq)]
pub struct Ic {
    /// The conditions, in order.
    pub entries: Vec<IcEntry>,
    /// The directive.
    pub span: Span,
}

/// One `V(node)=value` of `.ic`.
#[derive(Debug, Clone, PartialEq)]
pub struct IcEntry {
    /// The node as written.
    pub node: String,
    /// Where the node name is.
    pub node_span: Span,
    /// The value.
    pub value: Value,
    /// Where the entry (its `V`) is.
    pub span: Span,
}

/// `.param name=value …`.
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    /// The definitions, in order.
    pub defs: Vec<ParamDef>,
    /// The directive.
    pub span: Span,
}

/// One parameter definition, of `.param` or of a `.subckt`'s defaults.
/// The value is an expression: `a=1k`, `b={2*a}`, `c='a+b'`, and also
/// bare `d = a * 2` (spaces allowed; comparisons and `?:` need braces).
#[derive(Debug, Clone, PartialEq)]
pub struct ParamDef {
    /// The name as written.
    pub name: String,
    /// The value.
    pub expr: Expr,
    /// Where the name is.
    pub span: Span,
    /// Where the value starts (evaluation errors point here).
    pub value_span: Span,
}

/// `.subckt NAME PORT… [params: NAME=VALUE …]` … `.ends [NAME]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Subckt {
    /// The name as written.
    pub name: String,
    /// The port nodes, in order.
    pub ports: Vec<Ident>,
    /// Parameters with their defaults (instances may override them).
    pub params: Vec<ParamDef>,
    /// The statements of the body, nested `.subckt`s included.
    pub body: Vec<Statement>,
    /// The `.subckt` directive.
    pub span: Span,
}

/// `.model NAME TYPE(key=value …)` or `.model NAME TYPE key=value …`.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// The name as written.
    pub name: String,
    /// The model type as written (`D`, `SW`).
    pub model_type: String,
    /// The parameters, in order.
    pub params: Vec<Pair>,
    /// The directive.
    pub span: Span,
}

/// `.options key=value | flag …`.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// The options, in order.
    pub items: Vec<OptionItem>,
    /// The directive.
    pub span: Span,
}

/// One option: `method=trap`, or a flag such as `nopage`.
#[derive(Debug, Clone, PartialEq)]
pub struct OptionItem {
    /// The name as written.
    pub name: String,
    /// The value; `None` for a flag.
    pub value: Option<Value>,
    /// Where the name is.
    pub span: Span,
}

/// `.print ANALYSIS ITEM…`.
#[derive(Debug, Clone, PartialEq)]
pub struct Print {
    /// The analysis, lower case (`tran`).
    pub analysis: String,
    /// The output items, in order.
    pub items: Vec<PrintItem>,
    /// The directive.
    pub span: Span,
}

/// One `.print` item: `v(out)`, `v(a,b)`, `i(v1)`, `bat1.soc`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PrintItem {
    /// As written, without spaces (`V(a,b)` for `V(a, b)`).
    pub text: String,
    /// Where it is.
    pub span: Span,
}

impl PrintItem {
    /// The result column's name: the text in lower case (`v(a,b)`).
    pub fn column_name(&self) -> String {
        self.text.to_ascii_lowercase()
    }
}
