//! `rcfsim._rcfsim`: the Rust side of the Python package `rcfsim`
//! (`python/rcfsim/__init__.py` wraps it; `docs/python.md`). Every call
//! runs with the interpreter released (`Python::detach`), so Python
//! threads, and Dask's threaded workers, run cases side by side; a
//! failure comes back as `rcfsim.DeckError` (bad input: file, line,
//! column, message) or `rcfsim.SimulationError` (time, component,
//! unknown, message), never as a crash of the interpreter.

use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyTuple};
use rcfsim::memory::Recorded;
use rcfsim::output::Format;
use rcfsim::run::{Failure, Overrides};

use rcfsim_core::integrate::Method;
use rcfsim_lib::Registry;
use rcfsim_netlist::elaborate::ParamOverride;
use rcfsim_netlist::study::StepSpec;
use std::path::PathBuf;

create_exception!(_rcfsim, RcfsimError, PyException, "A failure of rcfsim.");
create_exception!(
    _rcfsim,
    DeckError,
    RcfsimError,
    "Bad input: .file, .line, .column (None when the error has no place) and .message."
);
create_exception!(
    _rcfsim,
    SimulationError,
    RcfsimError,
    "A failed simulation: .time (s), .component and .unknown (None when not known) and .message."
);

/// The Python exception for `f`, its fields set (setting an attribute of
/// a fresh exception instance cannot fail).
fn to_py(py: Python<'_>, f: Failure) -> PyErr {
    match f {
        Failure::Input(i) => {
            let e = DeckError::new_err(i.message.clone());
            let v = e.value(py);
            let place = i.place.as_ref();
            let _ = v.setattr("file", place.map(|p| p.file.display().to_string()));
            let _ = v.setattr("line", place.map(|p| p.line));
            let _ = v.setattr("column", place.map(|p| p.column));
            let _ = v.setattr("message", place.map_or(i.message.as_str(), |p| p.what.as_str()));
            e
        }
        Failure::Simulation(s) => {
            let e = SimulationError::new_err(s.message.clone());
            let v = e.value(py);
            let _ = v.setattr("time", s.time);
            let _ = v.setattr("component", s.component.as_deref());
            let _ = v.setattr("unknown", s.unknown.as_deref());
            let _ = v.setattr("message", s.message.as_str());
            e
        }
    }
}

/// The overrides of a call: `params` as `(name, value)` pairs, the value a
/// number or an expression as text (`-p NAME=VALUE`'s rules).
#[allow(clippy::too_many_arguments)]
fn overrides(
    text: Option<String>,
    params: Vec<(String, String)>,
    step: Option<f64>,
    stop: Option<f64>,
    tmax: Option<f64>,
    method: Option<String>,
    energy: bool,
) -> PyResult<Overrides> {
    let method = match method.as_deref().map(str::to_ascii_lowercase).as_deref() {
        None => None,
        Some("be" | "euler") => Some(Method::BackwardEuler),
        Some("trap" | "trapezoidal") => Some(Method::Trapezoidal),
        Some("gear" | "gear2" | "bdf2") => Some(Method::Gear2),
        Some(m) => {
            return Err(PyValueError::new_err(format!(
                "method '{m}': expected 'be' (or 'euler'), 'trap' (or 'trapezoidal') or 'gear2' (or 'gear', 'bdf2')"
            )))
        }
    };
    let params = params
        .iter()
        .map(|(n, v)| ParamOverride::parse(&format!("{n}={v}")).map_err(PyValueError::new_err))
        .collect::<PyResult<Vec<_>>>()?;
    Ok(Overrides {
        method,
        step,
        stop,
        tmax,
        params,
        quiet: true,
        energy,
        text: text.map(Into::into),
        ..Overrides::default()
    })
}

/// Run a deck: `(names, data, rows, meta)`, `data` the columns back to back
/// as native f64 (`time` first), `meta` the JSON meta as text.
#[pyfunction]
#[pyo3(signature = (path, text=None, params=Vec::new(), step=None, stop=None, tmax=None, method=None, energy=false))]
#[allow(clippy::too_many_arguments)]
fn run<'py>(
    py: Python<'py>,
    path: PathBuf,
    text: Option<String>,
    params: Vec<(String, String)>,
    step: Option<f64>,
    stop: Option<f64>,
    tmax: Option<f64>,
    method: Option<String>,
    energy: bool,
) -> PyResult<Bound<'py, PyTuple>> {
    let ov = overrides(text, params, step, stop, tmax, method, energy)?;
    let result = py.detach(|| -> Result<Recorded, Failure> {
        let start = std::time::Instant::now();
        let registry = Registry::builtin();
        let mut p = rcfsim::run::prepare(&path, &ov, &registry)?;
        if !p.deck.steps.is_empty() {
            return Err(Failure::input(format!(
                "{}: the deck has .step lines: run it with rcfsim.sweep",
                path.display()
            )));
        }
        let mut rec = Recorded::default();
        rcfsim::run::run_into(&mut p, &path, &mut rec, true, &[])?;
        // The wall time of the call (elaboration included): Python's meta
        // only, so that the command line's JSON stays reproducible.
        rec.meta
            .insert("wall_time_s".into(), serde_json::json!(start.elapsed().as_secs_f64()));
        Ok(rec)
    });
    let rec = result.map_err(|f| to_py(py, f))?;
    let rows = rec.columns.first().map_or(0, Vec::len);
    let data = PyBytes::new_with(py, rows * rec.columns.len() * 8, |buf| {
        for (chunk, v) in buf.chunks_exact_mut(8).zip(rec.columns.iter().flatten()) {
            chunk.copy_from_slice(&v.to_ne_bytes());
        }
        Ok(())
    })?;
    let meta = serde_json::Value::Object(rec.meta).to_string();
    (rec.names, data, rows, meta).into_pyobject(py)
}

fn nothing_to_sweep(path: &std::path::Path) -> Failure {
    Failure::input(format!(
        "{}: nothing to sweep: the deck has no .step and the grid is empty",
        path.display()
    ))
}

/// Run the cases of the deck's `.step`s and of `grid` (`[(name, values)]`,
/// nested inside them, as `--step-param`) on `jobs` threads: the results
/// table as the JSON text `--format json` writes.
#[pyfunction]
#[pyo3(signature = (
    path, text=None, params=Vec::new(), grid=Vec::new(), jobs=None, step=None, stop=None, tmax=None, method=None
))]
#[allow(clippy::too_many_arguments)]
fn sweep(
    py: Python<'_>,
    path: PathBuf,
    text: Option<String>,
    params: Vec<(String, String)>,
    grid: Vec<(String, Vec<f64>)>,
    jobs: Option<usize>,
    step: Option<f64>,
    stop: Option<f64>,
    tmax: Option<f64>,
    method: Option<String>,
) -> PyResult<String> {
    let mut ov = overrides(text, params, step, stop, tmax, method, false)?;
    ov.steps = grid;
    ov.jobs = jobs;
    let result = py.detach(|| -> Result<String, Failure> {
        let registry = Registry::builtin();
        let p = rcfsim::run::prepare(&path, &ov, &registry)?;
        let steps = rcfsim::sweep::all_steps(&p.deck, &ov.steps)?;
        drop(p);
        if steps.is_empty() {
            return Err(nothing_to_sweep(&path));
        }
        rcfsim::sweep::check_overrides(&ov, &steps)?;
        let rows = rcfsim::sweep::run_cases(&path, &ov, &registry, &steps, None, Format::Csv)?;
        Ok(rcfsim::sweep::table(&steps, &rows).to_string())
    });
    result.map_err(|f| to_py(py, f))
}

/// The cases of a sweep, in case order: the deck's `.step`s with `grid`
/// nested inside them, each case its `(name, value)` pairs.
#[pyfunction]
#[pyo3(signature = (path, text=None, params=Vec::new(), grid=Vec::new()))]
fn plan(
    py: Python<'_>,
    path: PathBuf,
    text: Option<String>,
    params: Vec<(String, String)>,
    grid: Vec<(String, Vec<f64>)>,
) -> PyResult<Vec<Vec<(String, f64)>>> {
    let mut ov = overrides(text, params, None, None, None, None, false)?;
    ov.steps = grid;
    let result = py.detach(|| -> Result<_, Failure> {
        let p = rcfsim::run::prepare(&path, &ov, &Registry::builtin())?;
        let steps = rcfsim::sweep::all_steps(&p.deck, &ov.steps)?;
        if steps.is_empty() {
            return Err(nothing_to_sweep(&path));
        }
        rcfsim::sweep::check_overrides(&ov, &steps)?;
        Ok(rcfsim_netlist::study::cases(&steps))
    });
    result.map_err(|f| to_py(py, f))
}

/// One case of a sweep, its parameters `values`: the results table of that
/// case alone as JSON text (its row as the whole sweep's, but for `case`).
#[pyfunction]
#[pyo3(signature = (
    path, text=None, params=Vec::new(), values=Vec::new(), step=None, stop=None, tmax=None, method=None
))]
#[allow(clippy::too_many_arguments)]
fn case(
    py: Python<'_>,
    path: PathBuf,
    text: Option<String>,
    params: Vec<(String, String)>,
    values: Vec<(String, f64)>,
    step: Option<f64>,
    stop: Option<f64>,
    tmax: Option<f64>,
    method: Option<String>,
) -> PyResult<String> {
    let mut ov = overrides(text, params, step, stop, tmax, method, false)?;
    ov.jobs = Some(1);
    let result = py.detach(|| -> Result<String, Failure> {
        let registry = Registry::builtin();
        let span = rcfsim::run::prepare(&path, &ov, &registry)?.deck.title_span;
        let steps: Vec<StepSpec> = values
            .into_iter()
            .map(|(name, v)| StepSpec {
                name: name.to_ascii_lowercase(),
                values: vec![v],
                span,
            })
            .collect();
        let rows = rcfsim::sweep::run_cases(&path, &ov, &registry, &steps, None, Format::Csv)?;
        Ok(rcfsim::sweep::table(&steps, &rows).to_string())
    });
    result.map_err(|f| to_py(py, f))
}

/// `rcfsim check`'s summary of a deck.
#[pyfunction]
#[pyo3(signature = (path, text=None, params=Vec::new()))]
fn check(py: Python<'_>, path: PathBuf, text: Option<String>, params: Vec<(String, String)>) -> PyResult<String> {
    let ov = overrides(text, params, None, None, None, None, false)?;
    py.detach(|| rcfsim::run::check_with(&path, &ov, &Registry::builtin()))
        .map_err(|f| to_py(py, f))
}

/// The files a deck reads (the deck, its includes, its data files).
#[pyfunction]
#[pyo3(signature = (path, text=None, params=Vec::new()))]
fn files(py: Python<'_>, path: PathBuf, text: Option<String>, params: Vec<(String, String)>) -> PyResult<Vec<PathBuf>> {
    let ov = overrides(text, params, None, None, None, None, false)?;
    py.detach(|| rcfsim::run::files(&path, &ov, &Registry::builtin()))
        .map_err(|f| to_py(py, f))
}

/// The component catalogue as JSON text.
#[pyfunction]
fn components() -> String {
    rcfsim::catalogue::data(&Registry::builtin()).to_string()
}

#[pymodule]
fn _rcfsim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(components, m)?)?;
    m.add_function(wrap_pyfunction!(files, m)?)?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(case, m)?)?;
    m.add("RcfsimError", py.get_type::<RcfsimError>())?;
    m.add("DeckError", py.get_type::<DeckError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
