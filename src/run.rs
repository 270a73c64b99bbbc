//! `rcfsim run` and `rcfsim check`: a deck from file to results.

use crate::measures::Measures;
use crate::output::{self, Format, Target};
use indicatif::{ProgressBar, ProgressStyle};
use rcfsim_core::error::SimError;
use rcfsim_core::integrate::Method;
use rcfsim_core::record::{Column, Sink};
use rcfsim_core::sim::{Compare, Side, Simulator, StopWhen};
use rcfsim_lib::Registry;
use rcfsim_netlist::elaborate::{self, DeckError, Elaborated, ParamOverride};
use rcfsim_netlist::names::ColumnByName;
use rcfsim_netlist::study::{Comparison, StopOperand};
use rcfsim_netlist::SourceMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Why a command failed, with its exit code. Each keeps its message as the
/// command line prints it and, for the library and Python, its parts.
#[derive(Debug)]
pub enum Failure {
    /// Bad input (exit 2).
    Input(Box<InputFailure>),
    /// The simulation failed (exit 1).
    Simulation(Box<SimFailure>),
}

/// Bad input: the message, and where in which file when it is at a place.
#[derive(Debug, Clone)]
pub struct InputFailure {
    /// As printed: `FILE:LINE:COL: what`, the line and a caret.
    pub message: String,
    /// The place, when there is one.
    pub place: Option<Place>,
}

/// A place in a deck and what is wrong there.
#[derive(Debug, Clone)]
pub struct Place {
    /// The file (as given, or as an include resolved it).
    pub file: PathBuf,
    /// Line, from 1.
    pub line: u32,
    /// Column, from 1, in characters.
    pub column: u32,
    /// What is wrong, without the place.
    pub what: String,
}

/// A failed simulation: the message, the time and the component or
/// unknown it names (from the [`SimError`], when it came from one).
#[derive(Debug, Clone)]
pub struct SimFailure {
    /// As printed.
    pub message: String,
    /// The simulation time.
    pub time: Option<f64>,
    /// The component to blame.
    pub component: Option<String>,
    /// The node or branch unknown.
    pub unknown: Option<String>,
}

impl Failure {
    /// Bad input with no place in a file (a command-line option, a
    /// missing file).
    pub fn input(message: impl Into<String>) -> Failure {
        Failure::Input(Box::new(InputFailure {
            message: message.into(),
            place: None,
        }))
    }

    /// Bad input at a place of the deck.
    pub fn deck(e: DeckError, map: &SourceMap) -> Failure {
        let place = e.span().map(|s| Place {
            file: map.path(s.file).map(Path::to_path_buf).unwrap_or_default(),
            line: s.line,
            column: s.col,
            what: e.message(),
        });
        Failure::Input(Box::new(InputFailure {
            message: e.render(map),
            place,
        }))
    }

    /// A failed simulation with only a message (a summary of cases).
    pub fn simulation(message: impl Into<String>) -> Failure {
        Failure::Simulation(Box::new(SimFailure {
            message: message.into(),
            time: None,
            component: None,
            unknown: None,
        }))
    }

    /// The simulator's error.
    pub fn sim(e: &SimError) -> Failure {
        Failure::Simulation(Box::new(SimFailure {
            message: e.to_string(),
            time: e.time(),
            component: e.component().map(str::to_string),
            unknown: e.unknown().map(str::to_string),
        }))
    }

    /// The process exit code.
    pub fn code(&self) -> u8 {
        match self {
            Failure::Input(_) => 2,
            Failure::Simulation(_) => 1,
        }
    }

    /// The message (without the `error:` prefix).
    pub fn message(&self) -> &str {
        match self {
            Failure::Input(f) => &f.message,
            Failure::Simulation(f) => &f.message,
        }
    }
}

/// Overrides of the deck from the command line.
#[derive(Debug, Clone, Default)]
pub struct Overrides {
    /// `--method`.
    pub method: Option<Method>,
    /// `--step`.
    pub step: Option<f64>,
    /// `--stop`.
    pub stop: Option<f64>,
    /// `--tmax`.
    pub tmax: Option<f64>,
    /// `-p NAME=VALUE`.
    pub params: Vec<ParamOverride>,
    /// `--results FILE`: where a sweep's results table goes.
    pub results: Option<PathBuf>,
    /// `--jobs N`: a sweep's worker threads (default: every core).
    pub jobs: Option<usize>,
    /// `--step-param NAME=V1,V2,…`: sweeps nested inside the deck's `.step`s.
    pub steps: Vec<(String, Vec<f64>)>,
    /// `--quiet`: no warnings.
    pub quiet: bool,
    /// `--energy`: keep the energy ledger and report it.
    pub energy: bool,
    /// The deck's text when it is held in memory (the library's and
    /// Python's `run(text)`): the deck's path then only names it in
    /// messages and is the base of its relative includes and data files.
    pub text: Option<std::sync::Arc<str>>,
}

fn load(deck: &Path, ov: &Overrides, registry: &Registry) -> Result<(Elaborated, SourceMap), Failure> {
    let mut map = SourceMap::new();
    let el = match &ov.text {
        Some(text) => rcfsim_netlist::parse_str(deck, &**text, &mut map)
            .map_err(DeckError::from)
            .and_then(|d| elaborate::elaborate_with(&d, &map, registry, &ov.params)),
        None if !deck.exists() => return Err(Failure::input(format!("{}: no such file", deck.display()))),
        None => elaborate::load_with(deck, &mut map, registry, &ov.params),
    }
    .map_err(|e| Failure::deck(e, &map))?;
    el.check().map_err(|e| Failure::deck(e, &map))?;
    Ok((el, map))
}

/// A prepared simulation: the simulator and its output columns.
pub struct Prepared {
    /// The elaborated deck (title, analyses …).
    pub deck: Elaborated,
    /// The simulator.
    pub sim: Simulator,
    /// Output columns: the `.print` ones, then the measures' hidden ones.
    pub columns: Vec<Column>,
    /// The `.meas` of the deck.
    pub measures: Measures,
    /// The source map, for messages.
    pub map: SourceMap,
}

/// Parse, elaborate, check and build a deck.
pub fn prepare(deck: &Path, ov: &Overrides, registry: &Registry) -> Result<Prepared, Failure> {
    let (mut el, map) = load(deck, ov, registry)?;
    if !ov.quiet {
        for w in &el.warnings {
            eprintln!("warning: {}: {w}", deck.display());
        }
    }
    if let Some(m) = ov.method {
        el.options.method = m;
    }
    if ov.energy {
        el.options.energy = true;
    }
    if let Some((t, span)) = el.analyses.tran.as_mut() {
        if let Some(h) = ov.step {
            t.step = h;
        }
        if let Some(s) = ov.stop {
            t.stop = s;
        }
        if let Some(m) = ov.tmax {
            t.max_step = Some(m);
        }
        let bad = |message: String| {
            Failure::deck(
                DeckError::At {
                    span: *span,
                    message: format!("{message} (after the command-line overrides)"),
                },
                &map,
            )
        };
        for (what, v) in [("--step", ov.step), ("--stop", ov.stop), ("--tmax", ov.tmax)] {
            if let Some(v) = v.filter(|v| !v.is_normal()) {
                return Err(bad(format!(
                    "{what} {v:e}: expected a time of at least {:e} s (a smaller number is subnormal, which the \
                     simulator counts as 0)",
                    f64::MIN_POSITIVE
                )));
            }
        }
        if t.step > t.stop {
            return Err(bad(format!("TSTEP = {} exceeds TSTOP = {}", t.step, t.stop)));
        }
        if ov.stop.is_some() && t.start >= t.stop {
            return Err(bad(format!("TSTART = {} is not before TSTOP = {}", t.start, t.stop)));
        }
        if ov.step.is_some() || ov.stop.is_some() || ov.tmax.is_some() {
            elaborate::check_step_count(t).map_err(bad)?;
        }
    } else if ov.step.is_some() || ov.stop.is_some() || ov.tmax.is_some() {
        return Err(Failure::input(format!(
            "{}: --step/--stop/--tmax given, but the deck has no .tran analysis",
            deck.display()
        )));
    }
    let circuit = std::mem::take(&mut el.circuit);
    let mut sim = circuit
        .build(el.options.clone())
        .map_err(|e| Failure::deck(el.locate(e), &map))?;
    for (node, v, span) in &el.ics {
        let u = sim.node(node).ok_or_else(|| {
            Failure::deck(
                DeckError::At {
                    span: *span,
                    message: format!("unknown node '{node}' in .ic"),
                },
                &map,
            )
        })?;
        sim.set_ic(u, *v);
    }
    let columns = if el.prints.is_empty() {
        sim.all_node_columns()
    } else {
        let mut cols = Vec::new();
        for p in &el.prints {
            let mut c = sim.print_column(&p.text).map_err(|m| {
                Failure::deck(
                    DeckError::At {
                        span: p.span,
                        message: format!("in .print: {m}"),
                    },
                    &map,
                )
            })?;
            c.name = p.column_name();
            cols.push(c);
        }
        cols
    };
    let mut columns = columns;
    let measures = Measures::resolve(&el, &sim, &map, &mut columns)?;
    let stops = stop_conditions(&el, &sim, &map)?;
    sim.set_stop_conditions(stops);
    if let Some((t, span)) = &el.analyses.tran {
        let long = elaborate::step_count(&sim, t)
            .map_err(|message| Failure::deck(DeckError::At { span: *span, message }, &map))?;
        if !ov.quiet {
            let size = output_size_warning(t.step, t.start, t.stop, columns.len() + 1);
            for w in long.iter().chain(size.iter()) {
                eprintln!("warning: {}: {w}", deck.display());
            }
        }
    }
    Ok(Prepared {
        deck: el,
        sim,
        columns,
        measures,
        map,
    })
}

/// The deck's `.stop` conditions with their items resolved to columns
/// (an unknown item is bad input at its place).
fn stop_conditions(el: &Elaborated, sim: &Simulator, map: &SourceMap) -> Result<Vec<StopWhen>, Failure> {
    if let (Some(s), None) = (el.stops.first(), &el.analyses.tran) {
        return Err(Failure::deck(
            DeckError::At {
                span: s.span,
                message: ".stop needs a transient: expected a .tran line".into(),
            },
            map,
        ));
    }
    let side = |o: &StopOperand| match o {
        StopOperand::Value(v) => Ok(Side::Value(*v)),
        StopOperand::Item(item) => sim.print_column(&item.text).map(Side::Column).map_err(|m| {
            Failure::deck(
                DeckError::At {
                    span: item.span,
                    message: format!("in .stop: {m}"),
                },
                map,
            )
        }),
    };
    el.stops
        .iter()
        .map(|s| {
            Ok(StopWhen {
                text: s.text.clone(),
                lhs: side(&s.lhs)?,
                compare: match s.compare {
                    Comparison::Above => Compare::Above,
                    Comparison::Below => Compare::Below,
                    Comparison::Crosses => Compare::Crosses,
                },
                rhs: side(&s.rhs)?,
            })
        })
        .collect()
}

/// Results of more values than this (rows × columns) are announced by a
/// warning before the run: about 2 GB of CSV.
pub const LARGE_OUTPUT_VALUES: f64 = 1e8;

/// The warning for a transient whose results hold more than
/// [`LARGE_OUTPUT_VALUES`] values: its rows (every `step` from `start` to
/// `stop`) times its `columns` (`time` included), and the size as CSV.
pub fn output_size_warning(step: f64, start: f64, stop: f64, columns: usize) -> Option<String> {
    let rows = ((stop - start) / step).floor() + 1.0;
    let values = rows * columns as f64;
    (values > LARGE_OUTPUT_VALUES).then(|| {
        // A value takes about 20 bytes of CSV (17 digits, sign, exponent, comma).
        let gb = values * 20.0 / 1e9;
        format!(
            "the results will hold {rows:.0} rows × {columns} columns = {values:.3e} values (about {gb:.0} GB as \
             CSV): a larger TSTEP or fewer .print items make them smaller"
        )
    })
}

/// `rcfsim check`: a one-screen summary.
pub fn check(deck: &Path, params: &[ParamOverride], registry: &Registry) -> Result<String, Failure> {
    let ov = Overrides {
        params: params.to_vec(),
        ..Overrides::default()
    };
    check_with(deck, &ov, registry)
}

/// The files a deck reads: the deck (unless it is held in memory), its
/// `.include`s and its data files, each once, as resolved (relative to the
/// current directory when the deck's path is relative).
pub fn files(deck: &Path, ov: &Overrides, registry: &Registry) -> Result<Vec<PathBuf>, Failure> {
    let (el, map) = load(deck, ov, registry)?;
    let mut out: Vec<PathBuf> = Vec::new();
    let read = map.files().map(|f| f.path.clone()).skip(usize::from(ov.text.is_some()));
    for p in read.chain(el.data_files) {
        if !out.contains(&p) {
            out.push(p);
        }
    }
    Ok(out)
}

/// [`check`] with every override (a deck held in memory among them).
pub fn check_with(deck: &Path, ov: &Overrides, registry: &Registry) -> Result<String, Failure> {
    let p = prepare(deck, ov, registry)?;
    let s = p.sim.summary();
    let mut out = format!("{}: {}\n", deck.display(), p.deck.title);
    out += "nodes:";
    for d in rcfsim_core::domain::Domain::ALL {
        let n = p
            .sim
            .unknowns()
            .iter()
            .filter(|u| matches!(u.kind, rcfsim_core::sim::UnknownKind::Node(_)) && u.nature.domain == d)
            .count();
        if n > 0 {
            out += &format!(" {n} {d}");
        }
    }
    out += "\n";
    out += &format!(
        "components: {}\nunknowns: {}\nnon-zeros: {}\nstates: {}\nlinear: {}\nsolver: {}\n",
        s.components,
        s.unknowns,
        s.nonzeros,
        s.states,
        if s.linear { "yes" } else { "no" },
        s.solver
    );
    let a = &p.deck.analyses;
    if a.op {
        out += "analysis: .op\n";
    }
    if let Some((t, _)) = &a.tran {
        out += &format!(
            "analysis: .tran step {:e} s stop {:e} s{} ({:?} stepping, {})\n",
            t.step,
            t.stop,
            if t.uic { " uic" } else { "" },
            t.stepping,
            p.deck.options.method
        );
    }
    out += "ok: the deck can run\n";
    Ok(out)
}

/// Reports progress on standard error for long runs on a terminal.
struct Progress<'a> {
    inner: &'a mut dyn Sink,
    bar: Option<ProgressBar>,
    start: Instant,
    stop: f64,
    last: Instant,
}

impl Sink for Progress<'_> {
    fn begin(&mut self, c: &[Column]) -> Result<(), SimError> {
        self.inner.begin(c)
    }
    fn row(&mut self, t: f64, v: &[f64]) -> Result<(), SimError> {
        let now = Instant::now();
        if now.duration_since(self.last) > Duration::from_millis(100) {
            self.last = now;
            if self.bar.is_none() && now.duration_since(self.start) > Duration::from_secs(1) {
                let b = ProgressBar::new(1000);
                b.set_style(
                    ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {percent}% t = {msg}")
                        .unwrap_or_else(|_| ProgressStyle::default_bar()),
                );
                self.bar = Some(b);
            }
            if let Some(b) = &self.bar {
                b.set_position((t / self.stop * 1000.0) as u64);
                b.set_message(format!("{t:.4e} s"));
            }
        }
        self.inner.row(t, v)
    }
    fn end(&mut self) -> Result<(), SimError> {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
        self.inner.end()
    }
}

/// `rcfsim run`.
pub fn run(
    deck: &Path,
    out: Option<&PathBuf>,
    format: Format,
    ov: &Overrides,
    registry: &Registry,
) -> Result<(), Failure> {
    let p = prepare(deck, ov, registry)?;
    if !p.deck.steps.is_empty() || !ov.steps.is_empty() {
        let steps = crate::sweep::all_steps(&p.deck, &ov.steps)?;
        return crate::sweep::sweep(deck, out, format, ov, registry, &steps);
    }
    let outcome = run_prepared(p, deck, out, format, ov.quiet, &[])?;
    report_measures(&outcome.measures, out.is_none_or(|o| o.as_os_str() == "-"), ov.quiet);
    Ok(())
}

/// What a finished run reports beyond its results file.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The measures, in the deck's order.
    pub measures: Vec<(String, crate::measures::Value)>,
    /// The `.stop` that ended it.
    pub stopped: Option<rcfsim_core::sim::Stopped>,
}

/// Run a prepared deck, writing its results to `out` (standard output when
/// `None` or `-`), `meta` added to the JSON meta. Warnings go to standard
/// error unless `quiet`.
pub fn run_prepared(
    mut p: Prepared,
    deck: &Path,
    out: Option<&PathBuf>,
    format: Format,
    quiet: bool,
    meta: &[(&str, serde_json::Value)],
) -> Result<Outcome, Failure> {
    let target = Target::open(out.map(|p| p.as_path())).map_err(|e| {
        Failure::input(format!(
            "{}: cannot write: {e}",
            out.map_or("-".into(), |p| p.display().to_string())
        ))
    })?;
    let outcome = {
        let writer = target
            .writer()
            .map_err(|e| Failure::input(format!("cannot write results: {e}")))?;
        let mut sink = output::sink(format, writer);
        run_into(&mut p, deck, &mut *sink, quiet, meta)?
    };
    target
        .commit()
        .map_err(|e| Failure::input(format!("cannot write results: {e}")))?;
    Ok(outcome)
}

/// Run a prepared deck into `sink` (a file's writer, or
/// [`crate::memory::Recorded`]): the simulation, then the measures, the
/// warnings and the run's statistics as meta entries, `meta` first.
/// Warnings also go to standard error unless `quiet`.
pub fn run_into(
    p: &mut Prepared,
    deck: &Path,
    sink: &mut dyn output::MetaSink,
    quiet: bool,
    meta: &[(&str, serde_json::Value)],
) -> Result<Outcome, Failure> {
    let mut measures = Vec::new();
    sink.set_meta("title", serde_json::json!(p.deck.title));
    sink.set_meta("deck", serde_json::json!(deck.display().to_string()));
    for (k, v) in meta {
        sink.set_meta(k, v.clone());
    }
    let r = simulate(p, sink, quiet);
    if r.is_ok() && !p.measures.is_empty() {
        measures = p.measures.finish(&p.deck.params);
        let (ok, failed) = measures_json(&measures);
        sink.set_meta("measures", ok);
        if let Some(f) = failed {
            sink.set_meta("measure_errors", f);
        }
    }
    // What the components noted, and the simulator's ringing watch, also
    // when the run failed (a table left, a load derated: often the
    // failure's cause), before the error.
    let mut warnings: Vec<String> = p.sim.warnings().iter().map(ToString::to_string).collect();
    warnings.extend(p.sim.ringing_warning());
    if !quiet {
        for w in &warnings {
            eprintln!("warning: {}: {w}", deck.display());
        }
    }
    if let Ok(stats) = &r {
        for (k, v) in stats {
            sink.set_meta(k, v.clone());
        }
        sink.set_meta("warnings", serde_json::json!(warnings));
    }
    r.and_then(|_| sink.end().map_err(|e| Failure::sim(&e)))?;
    Ok(Outcome {
        measures,
        stopped: p.sim.stats().stopped.clone(),
    })
}

type Meta = Vec<(&'static str, serde_json::Value)>;

/// Print each measure as `NAME = VALUE` (ngspice's form): on standard
/// error when the results go to standard output, else on standard output.
pub(crate) fn report_measures(values: &[(String, crate::measures::Value)], results_on_stdout: bool, quiet: bool) {
    if quiet {
        return;
    }
    for (name, v) in values {
        let line = match v {
            Ok(x) => format!("{name} = {x:e}"),
            Err(e) => format!("{name} = failed: {e}"),
        };
        if results_on_stdout {
            eprintln!("{line}");
        } else {
            println!("{line}");
        }
    }
}

/// The measures for the JSON meta: `{"name": value}`, a failed one `null`
/// with its reason under `measure_errors`.
fn measures_json(values: &[(String, crate::measures::Value)]) -> (serde_json::Value, Option<serde_json::Value>) {
    let (mut m, mut errors) = (serde_json::Map::new(), serde_json::Map::new());
    for (name, v) in values {
        m.insert(
            name.clone(),
            v.as_ref().map_or(serde_json::Value::Null, |x| serde_json::json!(x)),
        );
        if let Err(e) = v {
            errors.insert(name.clone(), serde_json::json!(e));
        }
    }
    let errors = (!errors.is_empty()).then_some(serde_json::Value::Object(errors));
    (serde_json::Value::Object(m), errors)
}

fn simulate(p: &mut Prepared, sink: &mut dyn output::MetaSink, quiet: bool) -> Result<Meta, Failure> {
    let sim_err = |e: SimError| Failure::sim(&e);
    if let Some((spec, _)) = p.deck.analyses.tran.clone() {
        let show = !quiet && std::io::stderr().is_terminal();
        let mut measuring = p.measures.sink(sink.as_sink());
        let mut prog = Progress {
            inner: &mut measuring,
            bar: None,
            start: Instant::now(),
            stop: spec.stop,
            last: Instant::now(),
        };
        let inner: &mut dyn Sink = if show { &mut prog } else { prog.inner };
        let st = p.sim.tran(&spec, &p.columns, inner).map_err(sim_err)?;
        let mut meta = Vec::new();
        if p.deck.options.energy {
            let (report, json) = energy_report(&p.sim);
            if !quiet {
                eprint!("{report}");
            }
            meta.push(("energy", json));
        }
        meta.extend(vec![
            ("analysis", serde_json::json!("tran")),
            ("method", serde_json::json!(p.deck.options.method.name())),
            ("accepted_steps", serde_json::json!(st.accepted)),
            (
                "rejected_steps",
                serde_json::json!(st.rejected_lte + st.rejected_newton + st.rejected_event),
            ),
            ("newton_iterations", serde_json::json!(st.newton_iterations)),
            ("factorizations", serde_json::json!(st.factorizations)),
        ]);
        if let Some(s) = &st.stopped {
            if !quiet {
                eprintln!("stopped at t = {} s: .stop when {}", s.time, s.text);
            }
            meta.push(("stopped", serde_json::json!({"time": s.time, "when": s.text})));
        }
        Ok(meta)
    } else if p.deck.analyses.op {
        p.sim.op().map_err(sim_err)?;
        let s = sink.as_sink();
        s.begin(&p.columns).map_err(sim_err)?;
        let vals = p.sim.probe_row(&p.columns).map_err(sim_err)?;
        s.row(0.0, &vals).map_err(sim_err)?;
        Ok(vec![("analysis", serde_json::json!("op"))])
    } else {
        unreachable!("Elaborated::check rejects a deck without an analysis")
    }
}

/// The energy ledger as a table (kJ) and as JSON (J): every component that
/// supplied, dissipated or stored energy, the totals and the closure error.
pub fn energy_report(sim: &rcfsim_core::Simulator) -> (String, serde_json::Value) {
    use std::fmt::Write;
    let l = sim.ledger();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "energy ledger (kJ): {:<14} {:<16} {:>12} {:>12} {:>12}",
        "component", "type", "supplied", "dissipated", "Δstored"
    );
    let mut rows = Vec::new();
    for (i, e) in l.components.iter().enumerate() {
        let d = e.stored - e.stored_start;
        if e.supplied == 0.0 && e.dissipated == 0.0 && d == 0.0 {
            continue;
        }
        let c = sim.component(i);
        let _ = writeln!(
            s,
            "                    {:<14} {:<16} {:>12.4} {:>12.4} {:>12.4}",
            c.name(),
            c.type_name(),
            e.supplied / 1e3,
            e.dissipated / 1e3,
            d / 1e3
        );
        rows.push(serde_json::json!({
            "component": c.name(),
            "type": c.type_name(),
            "supplied_j": e.supplied,
            "dissipated_j": e.dissipated,
            "stored_start_j": e.stored_start,
            "stored_j": e.stored,
        }));
    }
    let d = l.stored - l.stored_start;
    let _ = writeln!(
        s,
        "                    {:<14} {:<16} {:>12.4} {:>12.4} {:>12.4}\n\
         closure error: {:.3e} (supplied − dissipated − Δstored, relative)",
        "total",
        "",
        l.supplied / 1e3,
        l.dissipated / 1e3,
        d / 1e3,
        l.closure_error()
    );
    let json = serde_json::json!({
        "supplied_j": l.supplied,
        "dissipated_j": l.dissipated,
        "stored_start_j": l.stored_start,
        "stored_j": l.stored,
        "closure_error": l.closure_error(),
        "components": rows,
    });
    (s, json)
}
