//! `.step` sweeps (issue 12, item 2): every case of the nested `.step`
//! lines is a whole elaboration of the deck with its parameters given as
//! overrides (so a case may change a table file, a component count or a
//! subcircuit), run on its own, its waveforms written to a file of its
//! own, its measures and its end in one row of the results table.
//!
//! Files, for `-o OUT.EXT` (docs/cli.md, "Sweeps"): case `k` of `n` writes
//! `OUT.caseK.EXT` (K zero-padded to the width of `n`, so that the files
//! sort in case order) exactly as `rcfsim run DECK -p NAME=VALUE …` would
//! write `OUT.EXT`; the results table goes to `OUT.results.csv` (or
//! `.json` with `--format json`), or to `--results FILE`. Without `-o`
//! no waveforms are written and the table goes to standard output.

use crate::output::{Format, Target};
use crate::run::{prepare, run_into, run_prepared, Failure, Outcome, Overrides};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use rcfsim_core::record::{write_csv_field, write_f64, NullSink};
use rcfsim_lib::Registry;
use rcfsim_netlist::elaborate::{Elaborated, ParamOverride};
use rcfsim_netlist::study::{cases, StepSpec, MAX_CASES, MAX_STEP_LEVELS};
use rcfsim_netlist::Expr;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};

/// One case's row of the results table.
pub struct Row {
    /// The stepped parameters' values, in the steps' order.
    pub values: Vec<(String, f64)>,
    /// How the case ended.
    pub result: Result<Outcome, Failure>,
}

/// Run every case of `steps` (the deck's `.step` lines, elaborated on its
/// base parameters) and write the results table. The error is the first
/// bad input (exit 2) before any case ran, or, after all ran, a summary
/// of the cases that failed (exit 1 when any did).
pub fn sweep(
    deck: &Path,
    out: Option<&PathBuf>,
    format: Format,
    ov: &Overrides,
    registry: &Registry,
    steps: &[StepSpec],
) -> Result<(), Failure> {
    check_overrides(ov, steps)?;
    let to_file = out.filter(|o| o.as_os_str() != "-");
    let rows = run_cases(deck, ov, registry, steps, to_file, format)?;
    let table = match (&ov.results, to_file) {
        (Some(r), _) => Some(r.clone()),
        (None, Some(o)) => Some(results_path(o, format)),
        (None, None) => None,
    };
    write_table(table.as_deref(), format, steps, &rows)?;
    let failed: Vec<usize> = (0..rows.len())
        .filter(|&k| rows[k].result.is_err())
        .map(|k| k + 1)
        .collect();
    if failed.is_empty() {
        return Ok(());
    }
    let message = format!(
        "{} of {} cases failed (case {}): see the results table",
        failed.len(),
        rows.len(),
        failed.iter().map(usize::to_string).collect::<Vec<_>>().join(", ")
    );
    // The exit code of the worst: bad input (2) over a failed simulation (1).
    if rows.iter().any(|r| matches!(r.result, Err(Failure::Input(_)))) {
        Err(Failure::input(message))
    } else {
        Err(Failure::simulation(message))
    }
}

/// A parameter given by `-p` must not be stepped too.
pub fn check_overrides(ov: &Overrides, steps: &[StepSpec]) -> Result<(), Failure> {
    match ov
        .params
        .iter()
        .find(|p| steps.iter().any(|s| s.name.eq_ignore_ascii_case(&p.name)))
    {
        Some(p) => Err(Failure::input(format!(
            "-p {}: the parameter is stepped by the deck's .step; expected one or the other",
            p.name
        ))),
        None => Ok(()),
    }
}

/// Run every case of `steps` on `ov.jobs` threads (default every core), in
/// any order, and give their rows in case order; case `k`'s waveforms go to
/// `OUT.caseK.EXT` in `format` when `to_file` is given, else nowhere. A
/// failed case is its row's error, not the function's (that is only a
/// pool that cannot start).
pub fn run_cases(
    deck: &Path,
    ov: &Overrides,
    registry: &Registry,
    steps: &[StepSpec],
    to_file: Option<&PathBuf>,
    format: Format,
) -> Result<Vec<Row>, Failure> {
    let all = cases(steps);
    let width = all.len().to_string().len();
    let jobs = ov
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .map_err(|e| Failure::input(format!("--jobs {jobs}: cannot start the threads: {e}")))?;
    let bar = (!ov.quiet && std::io::stderr().is_terminal()).then(|| {
        let b = ProgressBar::new(all.len() as u64);
        if let Ok(style) = ProgressStyle::with_template("{bar:40} {pos}/{len} cases, {elapsed} ({eta} left)") {
            b.set_style(style);
        }
        b
    });
    // Each case in a worker, its own elaboration, simulator and files; the
    // rows come back in case order whatever the threads did.
    let run_case = |k: usize, values: &Vec<(String, f64)>| {
        let case = k + 1;
        let mut case_ov = ov.clone();
        case_ov.params.extend(values.iter().map(|(n, v)| ParamOverride {
            name: n.clone(),
            expr: Expr::Number(*v),
        }));
        let meta = [
            ("case", serde_json::json!(case)),
            (
                "step",
                serde_json::Value::Object(values.iter().map(|(n, v)| (n.clone(), serde_json::json!(v))).collect()),
            ),
        ];
        // Without files, the rows go nowhere (not to a null device, which
        // some machines have as a plain file).
        let result = prepare(deck, &case_ov, registry).and_then(|mut p| match to_file {
            Some(o) => run_prepared(p, deck, Some(&case_path(o, case, width)), format, ov.quiet, &meta),
            None => run_into(&mut p, deck, &mut NullSink, ov.quiet, &meta),
        });
        if let (Err(e), false) = (&result, ov.quiet) {
            eprintln!("error: case {case} ({}): {}", describe(values), e.message());
        }
        if let Some(b) = &bar {
            b.inc(1);
        }
        Row {
            values: values.clone(),
            result,
        }
    };
    let rows: Vec<Row> = pool.install(|| all.par_iter().enumerate().map(|(k, v)| run_case(k, v)).collect());
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    Ok(rows)
}

/// The deck's `.step`s, then the command line's `--step-param`s (nested
/// inside them): each must name a top-level `.param` not stepped already,
/// three levels in all.
pub fn all_steps(el: &Elaborated, extra: &[(String, Vec<f64>)]) -> Result<Vec<StepSpec>, Failure> {
    let mut steps = el.steps.clone();
    for (name, values) in extra {
        let bad = |m: String| Err(Failure::input(format!("--step-param {name}: {m}")));
        if !el.params.iter().any(|(n, _)| n.eq_ignore_ascii_case(name)) {
            return bad(format!("the deck has no top-level .param '{name}'"));
        }
        if steps.iter().any(|s| s.name.eq_ignore_ascii_case(name)) {
            return bad("the parameter is stepped already".into());
        }
        if steps.len() == MAX_STEP_LEVELS {
            return bad(format!(
                "expected at most {MAX_STEP_LEVELS} nested steps, the deck's included"
            ));
        }
        let span = el.title_span;
        steps.push(StepSpec {
            name: name.to_ascii_lowercase(),
            values: values.clone(),
            span,
        });
    }
    let total: usize = steps.iter().map(|s| s.values.len()).product();
    if total > MAX_CASES {
        return Err(Failure::input(format!(
            "the steps make {total} cases: expected at most {MAX_CASES}"
        )));
    }
    Ok(steps)
}

/// `name=value, …`
fn describe(values: &[(String, f64)]) -> String {
    values
        .iter()
        .map(|(n, v)| format!("{n}={v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// `OUT.caseK.EXT`.
fn case_path(out: &Path, case: usize, width: usize) -> PathBuf {
    with_suffix(out, &format!("case{case:0width$}"), None)
}

/// `OUT.results.csv` (or `.json`).
fn results_path(out: &Path, format: Format) -> PathBuf {
    let ext = match format {
        Format::Csv => "csv",
        Format::Json => "json",
    };
    with_suffix(out, "results", Some(ext))
}

/// `dir/stem.SUFFIX.ext`, the extension `ext` or the output's own.
fn with_suffix(out: &Path, suffix: &str, ext: Option<&str>) -> PathBuf {
    let stem = out
        .file_stem()
        .map_or_else(|| "out".into(), |s| s.to_string_lossy().into_owned());
    let ext = ext
        .map(str::to_string)
        .or_else(|| out.extension().map(|e| e.to_string_lossy().into_owned()));
    let name = match ext {
        Some(e) => format!("{stem}.{suffix}.{e}"),
        None => format!("{stem}.{suffix}"),
    };
    out.with_file_name(name)
}

/// The measures' names, in the deck's order (from the first case that ran).
fn measure_names(rows: &[Row]) -> Vec<String> {
    rows.iter()
        .find_map(|r| r.result.as_ref().ok())
        .map(|o| o.measures.iter().map(|(n, _)| n.clone()).collect())
        .unwrap_or_default()
}

/// The results table: one row per case, the step parameters, the status
/// (`ok`, `stopped` or `failed`), the time a `.stop` ended it, the
/// measures, and the error of a failed case.
fn write_table(path: Option<&Path>, format: Format, steps: &[StepSpec], rows: &[Row]) -> Result<(), Failure> {
    let target = Target::open(path).map_err(|e| Failure::input(format!("results table: cannot write: {e}")))?;
    let io = |e: std::io::Error| Failure::input(format!("cannot write the results table: {e}"));
    {
        let mut w = target.writer().map_err(io)?;
        match format {
            Format::Csv => write_csv(&mut w, steps, rows).map_err(io)?,
            Format::Json => write_json(&mut w, steps, rows).map_err(io)?,
        }
        w.flush().map_err(io)?;
    }
    target.commit().map_err(io)
}

fn status(r: &Row) -> &'static str {
    match &r.result {
        Ok(o) if o.stopped.is_some() => "stopped",
        Ok(_) => "ok",
        Err(_) => "failed",
    }
}

fn write_csv(w: &mut impl Write, steps: &[StepSpec], rows: &[Row]) -> std::io::Result<()> {
    let names = measure_names(rows);
    w.write_all(b"case")?;
    for h in steps
        .iter()
        .map(|s| s.name.as_str())
        .chain(["status", "stop_time"])
        .chain(names.iter().map(String::as_str))
    {
        w.write_all(b",")?;
        write_csv_field(w, h)?;
    }
    w.write_all(b",error\n")?;
    for (k, r) in rows.iter().enumerate() {
        write!(w, "{}", k + 1)?;
        for (_, v) in &r.values {
            w.write_all(b",")?;
            write_f64(w, *v)?;
        }
        write!(w, ",{},", status(r))?;
        if let Some(s) = r.result.as_ref().ok().and_then(|o| o.stopped.as_ref()) {
            write_f64(w, s.time)?;
        }
        for n in &names {
            w.write_all(b",")?;
            let v = r
                .result
                .as_ref()
                .ok()
                .and_then(|o| o.measures.iter().find(|(m, _)| m == n));
            if let Some((_, Ok(x))) = v {
                write_f64(w, *x)?;
            }
        }
        w.write_all(b",")?;
        if let Err(e) = &r.result {
            write_csv_field(w, e.message())?;
        }
        w.write_all(b"\n")?;
    }
    Ok(())
}

fn write_json(w: &mut impl Write, steps: &[StepSpec], rows: &[Row]) -> std::io::Result<()> {
    serde_json::to_writer(&mut *w, &table(steps, rows))?;
    w.write_all(b"\n")
}

/// The results table as its JSON document (`--format json`): the
/// parameters' and the measures' names, and a row per case.
pub fn table(steps: &[StepSpec], rows: &[Row]) -> serde_json::Value {
    let names = measure_names(rows);
    let list: Vec<serde_json::Value> = rows
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let mut m = serde_json::Map::new();
            m.insert("case".into(), serde_json::json!(k + 1));
            for (n, v) in &r.values {
                m.insert(n.clone(), serde_json::json!(v));
            }
            m.insert("status".into(), serde_json::json!(status(r)));
            let ok = r.result.as_ref().ok();
            m.insert(
                "stop_time".into(),
                serde_json::json!(ok.and_then(|o| o.stopped.as_ref()).map(|s| s.time)),
            );
            for n in &names {
                let v = ok
                    .and_then(|o| o.measures.iter().find(|(m, _)| m == n))
                    .and_then(|(_, v)| v.clone().ok());
                m.insert(n.clone(), serde_json::json!(v));
            }
            m.insert(
                "error".into(),
                serde_json::json!(r.result.as_ref().err().map(|e| e.message().to_string())),
            );
            serde_json::Value::Object(m)
        })
        .collect();
    serde_json::json!({
        "parameters": steps.iter().map(|s| s.name.clone()).collect::<Vec<_>>(),
        "measures": names,
        "cases": list,
    })
}
