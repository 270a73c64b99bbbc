//! One input through every layer that reads a deck, as `rcfsim run` does
//! (`rcfsim::run::prepare`, which takes a file; this takes the text, so no
//! file is written per input): the lexer on every physical line, every
//! number and `{…}` expression on its own, the parser, every element value
//! evaluated in the deck's global scope, elaboration, the structural
//! checks, the build of the simulator, `.ic` and `.print` resolution, and,
//! when asked, a short simulation (the `.tran` cut to a few output steps,
//! or the `.op`).
//!
//! Bad input must come back as a `ParseError`, `DeckError` or
//! `BuildError` value; the caller treats a panic (or a process that dies)
//! as a finding. Some error values are still worth reporting — an error
//! that points at no line, a message that shows `NaN`, a `Display` of an
//! expression that does not parse back, a finished run with a non-finite
//! value — and come back as [`Outcome::notes`].

use rcfsim_core::error::SimError;
use rcfsim_core::record::{Column, Sink};
use rcfsim_lib::Registry;
use rcfsim_netlist::elaborate::{self, DeckError};
use rcfsim_netlist::names::ColumnByName;
use rcfsim_netlist::{
    looks_numeric, parse_number, parse_str, tokenize, Arg, Expr, FileId, Scope, SourceFile, SourceMap, Statement,
    TokenKind, Value, ValueKind,
};
use std::path::Path;

/// How far an input got.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Stage {
    /// Rejected by the parser.
    Parse,
    /// Rejected by elaboration.
    Elaborate,
    /// Rejected by the structural checks (`Elaborated::check`).
    Check,
    /// Rejected when the simulator was built (`Circuit::build`).
    Build,
    /// Rejected by `.ic` or `.print` resolution.
    Outputs,
    /// Accepted; not simulated.
    Accepted,
    /// Simulated; the simulation failed with an error value.
    SimError,
    /// Simulated to the end of its (shortened) run.
    SimOk,
}

impl Stage {
    /// Every stage, in order.
    pub const ALL: [Stage; 8] = [
        Stage::Parse,
        Stage::Elaborate,
        Stage::Check,
        Stage::Build,
        Stage::Outputs,
        Stage::Accepted,
        Stage::SimError,
        Stage::SimOk,
    ];

    /// A one-letter code (the worker protocol).
    pub fn code(self) -> char {
        match self {
            Stage::Parse => 'p',
            Stage::Elaborate => 'e',
            Stage::Check => 'c',
            Stage::Build => 'b',
            Stage::Outputs => 'o',
            Stage::Accepted => 'a',
            Stage::SimError => 'f',
            Stage::SimOk => 's',
        }
    }

    /// The stage of a [`code`](Stage::code).
    pub fn from_code(c: char) -> Option<Stage> {
        Stage::ALL.into_iter().find(|s| s.code() == c)
    }

    /// Its name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Parse => "parse error",
            Stage::Elaborate => "elaboration error",
            Stage::Check => "structural check error",
            Stage::Build => "build error",
            Stage::Outputs => ".ic/.print error",
            Stage::Accepted => "accepted (not simulated)",
            Stage::SimError => "simulated: simulation error",
            Stage::SimOk => "simulated: finished",
        }
    }
}

/// What one input gave.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// How far it got.
    pub stage: Stage,
    /// Soft findings: classes of suspicious but non-fatal behaviour
    /// (short, without the input's own numbers and names).
    pub notes: Vec<String>,
    /// The error, as `rcfsim` would print it (empty when there was none).
    pub message: String,
}

/// What to run beyond the checks.
#[derive(Debug, Clone, Copy)]
pub struct Settings {
    /// Run the simulation of an accepted deck.
    pub simulate: bool,
    /// Output steps the `.tran` is cut to.
    pub sim_steps: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            simulate: false,
            sim_steps: 20,
        }
    }
}

/// A message without its input-specific parts (numbers, quoted names), to
/// group notes into classes.
pub fn message_class(message: &str) -> String {
    let mut out = String::new();
    let mut quoted = false;
    let mut last_digit = false;
    for c in message.chars().take(200) {
        if c == '\'' {
            quoted = !quoted;
            if quoted {
                out.push_str("'_'");
            }
            continue;
        }
        if quoted {
            continue;
        }
        if c.is_ascii_digit() {
            if !last_digit {
                out.push('#');
            }
            last_digit = true;
            continue;
        }
        last_digit = false;
        out.push(c);
    }
    out
}

/// The part of [`run`] an input is in, told to the observer of
/// [`run_observed`] as it enters it (a hang or a crash is then located).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// The lexer, numbers and expressions on their own.
    Lex,
    /// The parser (with its includes) and the walk over its values.
    Parse,
    /// Elaboration.
    Elaborate,
    /// The structural checks.
    Check,
    /// The simulator's build.
    Build,
    /// `.ic` and `.print` resolution.
    Outputs,
    /// The (shortened) simulation.
    Simulate,
}

impl Phase {
    /// Every phase, in order.
    pub const ALL: [Phase; 7] = [
        Phase::Lex,
        Phase::Parse,
        Phase::Elaborate,
        Phase::Check,
        Phase::Build,
        Phase::Outputs,
        Phase::Simulate,
    ];

    /// A one-letter code (the worker protocol).
    pub fn code(self) -> char {
        match self {
            Phase::Lex => 'l',
            Phase::Parse => 'p',
            Phase::Elaborate => 'e',
            Phase::Check => 'c',
            Phase::Build => 'b',
            Phase::Outputs => 'o',
            Phase::Simulate => 's',
        }
    }

    /// The phase of a [`code`](Phase::code).
    pub fn from_code(c: char) -> Option<Phase> {
        Phase::ALL.into_iter().find(|p| p.code() == c)
    }

    /// Its name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Lex => "lexing",
            Phase::Parse => "parsing",
            Phase::Elaborate => "elaboration",
            Phase::Check => "the structural checks",
            Phase::Build => "the build",
            Phase::Outputs => ".ic/.print resolution",
            Phase::Simulate => "the simulation",
        }
    }
}

/// Run one input. `path` names the deck: its directory is where its
/// `.include`s and data files are looked for.
pub fn run(text: &str, path: &Path, registry: &Registry, settings: Settings) -> Outcome {
    run_observed(text, path, registry, settings, &mut |_| {})
}

/// [`run`], telling `enter` each [`Phase`] as it starts.
pub fn run_observed(
    text: &str,
    path: &Path,
    registry: &Registry,
    settings: Settings,
    enter: &mut dyn FnMut(Phase),
) -> Outcome {
    let mut notes = Vec::new();
    enter(Phase::Lex);
    lex_lines(text, &mut notes);
    enter(Phase::Parse);
    let mut map = SourceMap::new();
    let deck = match parse_str(path, text, &mut map) {
        Ok(deck) => deck,
        Err(e) => {
            let rendered = e.render(&map);
            if e.span().is_none() {
                notes.push(format!("parse error without a location: {}", message_class(&rendered)));
            }
            note_message(&rendered, &mut notes);
            return Outcome {
                stage: Stage::Parse,
                notes,
                message: rendered,
            };
        }
    };
    let scope = deck.global_scope().unwrap_or_default();
    walk(&deck.statements, &scope);
    let fail = |stage: Stage, e: DeckError, map: &SourceMap, mut notes: Vec<String>| {
        let rendered = e.render(map);
        if let DeckError::Plain(m) = &e {
            notes.push(format!("{} without a location: {}", stage.name(), message_class(m)));
        }
        note_message(&rendered, &mut notes);
        Outcome {
            stage,
            notes,
            message: rendered,
        }
    };
    enter(Phase::Elaborate);
    let mut el = match elaborate::elaborate(&deck, &map, registry) {
        Ok(el) => el,
        Err(e) => return fail(Stage::Elaborate, e, &map, notes),
    };
    enter(Phase::Check);
    if let Err(e) = el.check() {
        return fail(Stage::Check, e, &map, notes);
    }
    let circuit = std::mem::take(&mut el.circuit);
    enter(Phase::Build);
    let mut sim = match circuit.build(el.options.clone()) {
        Ok(sim) => sim,
        Err(e) => {
            let e = el.locate(e);
            return fail(Stage::Build, e, &map, notes);
        }
    };
    // `rcfsim run`'s step estimate: a deck of more than 10⁹ steps is bad
    // input at its `.tran` line (breakpoints counted), not a run.
    if let Some((spec, span)) = &el.analyses.tran {
        if let Err(message) = elaborate::step_count(&sim, spec) {
            return fail(Stage::Build, DeckError::At { span: *span, message }, &map, notes);
        }
    }
    enter(Phase::Outputs);
    for (node, v, _) in &el.ics {
        match sim.node(node) {
            Some(u) => sim.set_ic(u, *v),
            None => {
                return Outcome {
                    stage: Stage::Outputs,
                    notes,
                    message: format!("unknown node '{node}' in .ic"),
                }
            }
        }
    }
    let columns = if el.prints.is_empty() {
        sim.all_node_columns()
    } else {
        let mut cols = Vec::new();
        for p in &el.prints {
            match sim.print_column(&p.text) {
                Ok(mut c) => {
                    c.name = p.column_name();
                    cols.push(c);
                }
                Err(m) => {
                    note_message(&m, &mut notes);
                    return Outcome {
                        stage: Stage::Outputs,
                        notes,
                        message: format!("in .print: {m}"),
                    };
                }
            }
        }
        cols
    };
    if !settings.simulate {
        return Outcome {
            stage: Stage::Accepted,
            notes,
            message: String::new(),
        };
    }
    enter(Phase::Simulate);
    let result = if let Some((mut spec, _)) = el.analyses.tran.clone() {
        let cut = spec.start + settings.sim_steps as f64 * spec.step;
        if cut > spec.start && cut < spec.stop {
            spec.stop = cut;
        }
        let mut sink = Bounded {
            rows: 0,
            limit: settings.sim_steps + 2,
            non_finite: false,
        };
        let r = sim.tran(&spec, &columns, &mut sink);
        if sink.non_finite && r.is_ok() {
            notes.push("a finished run with a non-finite value".into());
        }
        r.map(|_| ())
    } else {
        // `rcfsim run` checks the row it writes: a non-finite value is a
        // numerical failure (exit 1), as it is in a transient's recorder.
        sim.op()
            .and_then(|()| match columns.iter().find(|c| !sim.probe(c).is_finite()) {
                Some(c) => Err(SimError::NonFinite {
                    time: 0.0,
                    unknown: c.name.clone(),
                }),
                None => Ok(()),
            })
    };
    let (stage, message) = match result {
        Ok(()) | Err(SimError::Output(_)) => (Stage::SimOk, String::new()),
        Err(e) => {
            let m = e.to_string();
            if !m.contains("t = ") && !matches!(e, SimError::OperatingPoint { .. }) {
                notes.push(format!("a simulation error without its time: {}", message_class(&m)));
            }
            (Stage::SimError, m)
        }
    };
    Outcome { stage, notes, message }
}

/// Notes on a rendered error message.
fn note_message(rendered: &str, notes: &mut Vec<String>) {
    let first = rendered.lines().next().unwrap_or("");
    // Without the location (FILE:LINE:COL: ) and the quoted words (the
    // deck's own text, which may say NaN).
    let m = message_class(first.split_once(": ").map_or(first, |(_, m)| m));
    if m.contains("NaN") {
        notes.push(format!("a message showing NaN: {m}"));
    }
}

/// The lexer on every physical line, and every word that looks like a
/// number and every expression on its own: evaluation, `Display` and the
/// round trip of `Display` through the parser.
fn lex_lines(text: &str, notes: &mut Vec<String>) {
    let mut map = SourceMap::new();
    let id: FileId = map.add(SourceFile::new("lex.cir", ""));
    let empty = Scope::new();
    for (n, line) in text.lines().enumerate() {
        let Ok(tokens) = tokenize(line, id, n + 1) else {
            continue;
        };
        for t in tokens {
            match t.kind {
                TokenKind::Word if looks_numeric(&t.text) => {
                    let _ = parse_number(&t.text);
                }
                TokenKind::Expr => {
                    if let Ok(e) = Expr::parse(&t.text) {
                        let _ = e.eval(&empty);
                        let _ = e.params();
                        let shown = e.to_string();
                        match Expr::parse(&shown) {
                            Ok(again) if again == e => {}
                            Ok(_) => notes.push("an expression whose Display parses to another tree".into()),
                            Err(_) => notes.push("an expression whose Display does not parse".into()),
                        }
                    }
                }
                _ => {}
            }
        }
    }
}

/// Every number and expression of a parsed deck evaluated in its scope,
/// whether or not the elaborator gets to it. Words are left alone: most
/// are node and type names, and a failed lookup's did-you-mean costs a pass
/// over every parameter name (the elaborator stops at its first error; a
/// walk evaluating every node name would be quadratic where rcfsim is not).
fn walk(statements: &[Statement], scope: &Scope<'_>) {
    let eval = |v: &Value| {
        if !matches!(v.kind, ValueKind::Word) {
            let _ = v.eval(scope);
        }
    };
    for s in statements {
        let _ = s.span();
        match s {
            Statement::Element(e) => {
                let _ = e.letter();
                for arg in &e.args {
                    let _ = arg.source_text();
                    match arg {
                        Arg::Value(v) => eval(v),
                        Arg::Pair(p) => eval(&p.value),
                        Arg::Group(g) => g.values().for_each(eval),
                    }
                }
            }
            Statement::Subckt(sub) => {
                let mut inner = scope.child();
                let _ = inner.define_all(&sub.params);
                walk(&sub.body, &inner);
            }
            Statement::Tran(t) => drop(t.tstep.eval(scope)),
            _ => {}
        }
    }
}

/// Stops a run after `limit` rows; remembers a non-finite value.
struct Bounded {
    rows: usize,
    limit: usize,
    non_finite: bool,
}

impl Sink for Bounded {
    fn begin(&mut self, _: &[Column]) -> Result<(), SimError> {
        Ok(())
    }
    fn row(&mut self, _: f64, values: &[f64]) -> Result<(), SimError> {
        self.rows += 1;
        self.non_finite |= values.iter().any(|v| !v.is_finite());
        if self.rows > self.limit {
            return Err(SimError::Output("fuzz: row budget spent".into()));
        }
        Ok(())
    }
}
