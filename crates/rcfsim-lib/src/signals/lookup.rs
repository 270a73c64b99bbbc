//! Lookup tables from CSV data files: `y = f(u)` by linear interpolation,
//! `y = f(u1, u2)` by bilinear interpolation, linearised for Newton with
//! the table's slopes. Beyond the axes they hold the end values, or with
//! `extrapolate=1` continue the end segments; an accepted point beyond an
//! axis is reported once after the run, per input (`Hooks::warnings`).

use super::{drives, table_error, Miso, Siso, T_MISO, T_SISO, Y};
use rcfsim_core::component::{Branch, Descriptor, FromParams, Hooks, Load, Setup, View};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::param::{Constraint, ParamDefault, ParamSpec, ParamValues};
use rcfsim_core::table::{AxisWatch, CsvData, Extrapolation, Table1, Table2};
use rcfsim_core::Component;
use std::path::Path;

/// The `file` parameter of a table.
const fn file(doc: &'static str) -> ParamSpec {
    ParamSpec::new("file", "path", ParamDefault::Required, doc).constraint(Constraint::File)
}

/// The `extrapolate` switch of a table.
const fn extrapolate(doc: &'static str) -> ParamSpec {
    ParamSpec::new("extrapolate", "0|1", ParamDefault::Value(0.0), doc).constraint(Constraint::Range(0.0, 1.0))
}

/// The data file named by `file`.
fn read(name: &str, p: &ParamValues) -> Result<CsvData, BuildError> {
    let path = p.text("file").unwrap_or_default();
    CsvData::read(Path::new(path)).map_err(|e| table_error(name, e))
}

/// `extrapolate=1` continues the end segments; else the end values hold.
fn extrapolation(p: &ParamValues) -> Option<Extrapolation> {
    (p.get("extrapolate") >= 0.5).then_some(Extrapolation::Linear)
}

/// `y = f(u)` by linear interpolation in a table from a CSV file.
#[derive(Debug, Clone)]
pub struct Lookup1d {
    name: String,
    t: Table1,
    /// The input at the accepted points.
    watch: AxisWatch,
}

/// Report the warnings of `watches`, once each.
fn report<'a>(watches: impl IntoIterator<Item = &'a AxisWatch>, report: &mut dyn FnMut(String)) {
    for w in watches {
        if let Some(m) = w.warning() {
            report(m);
        }
    }
}

impl FromParams for Lookup1d {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "lookup1d",
        letter: None,
        doc: "1-D lookup table y = f(u) from a CSV file, linear interpolation",
        terminals: &T_SISO,
        internals: &[],
        params: &[
            file("CSV data file (header line, then rows)"),
            ParamSpec::new("x", "column", ParamDefault::Unset, "input column (default: the first)")
                .constraint(Constraint::Text),
            ParamSpec::new(
                "y",
                "column",
                ParamDefault::Unset,
                "output column (default: the second)",
            )
            .constraint(Constraint::Text),
            extrapolate("1: continue the end segments; 0: hold the end values"),
        ],
        quantities: &Y,
    };
    /// Reads the file.
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        let data = read(name, p)?;
        let mut t = data
            .table1(p.text("x"), p.text("y"))
            .map_err(|e| table_error(name, e))?;
        if let Some(e) = extrapolation(p) {
            t.extrapolation = e;
        }
        // The input named by its column (the first when x is not given).
        let input = p.text("x").unwrap_or(&data.headers[0]);
        Ok(Self::with_input(name, t, input))
    }
}

impl Lookup1d {
    /// A 1-D table block.
    pub fn new(name: &str, t: Table1) -> Self {
        Self::with_input(name, t, "u")
    }
    /// A 1-D table block whose input the warnings name `input`.
    fn with_input(name: &str, t: Table1, input: &str) -> Self {
        let watch = t.watch("table", input, "");
        Lookup1d {
            name: name.into(),
            t,
            watch,
        }
    }
    /// Observe hook: the input at an accepted point.
    fn observe(&mut self, w: &Siso, v: &View<'_>) {
        self.watch.see(v.x(w.u), v.time());
    }
    /// Warnings hook.
    fn warnings(&self, r: &mut dyn FnMut(String)) {
        report([&self.watch], r);
    }
}

impl Component for Lookup1d {
    type Wiring = Siso;
    const HOOKS: Hooks<Self> = Hooks {
        observe: Some(Self::observe),
        warnings: Some(Self::warnings),
        ..Hooks::NONE
    };
    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn topology(&self) -> Vec<Branch> {
        drives(1)
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<Siso, BuildError> {
        Ok(Siso::setup(s))
    }
    fn is_linear(&self) -> bool {
        false
    }
    fn load(&mut self, w: &Siso, l: &mut Load<'_>) -> Result<(), ComponentError> {
        // y − f(u) = 0, linearised: y − f'(u₀)·u = f(u₀) − f'(u₀)·u₀.
        l.add_g(w.diag, 1.0);
        let u0 = l.x(w.u);
        let (f, d) = self.t.eval(u0);
        l.add_g(w.su, -d);
        l.add_b(w.y, f - d * u0);
        Ok(())
    }
    fn quantity(&self, w: &Siso, _k: usize, v: &View<'_>) -> f64 {
        w.output(v)
    }
}

// ---------------------------------------------------------------------------

/// `y = f(u1, u2)` by bilinear interpolation in a table from a CSV file.
#[derive(Debug, Clone)]
pub struct Lookup2d {
    name: String,
    t: Table2,
    /// The inputs at the accepted points.
    watch: [AxisWatch; 2],
}

impl FromParams for Lookup2d {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "lookup2d",
        letter: None,
        doc: "2-D lookup table y = f(u1, u2) from a CSV file, bilinear interpolation",
        terminals: &T_MISO,
        internals: &[],
        params: &[
            file("CSV data file covering a complete (x, y) grid"),
            ParamSpec::new("x", "column", ParamDefault::Required, "first input column").constraint(Constraint::Text),
            ParamSpec::new("y", "column", ParamDefault::Required, "second input column").constraint(Constraint::Text),
            ParamSpec::new("z", "column", ParamDefault::Required, "output column").constraint(Constraint::Text),
            extrapolate("1: continue the edge cells; 0: hold the edge values"),
        ],
        quantities: &Y,
    };
    /// Reads the file.
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        let col = |k: &str| p.text(k).unwrap_or_default();
        let mut t = read(name, p)?
            .table2(col("x"), col("y"), col("z"))
            .map_err(|e| table_error(name, e))?;
        if let Some(e) = extrapolation(p) {
            t.extrapolation = e;
        }
        Ok(Self::with_inputs(name, t, [col("x"), col("y")]))
    }
}

impl Lookup2d {
    /// A 2-D table block.
    pub fn new(name: &str, t: Table2) -> Self {
        Self::with_inputs(name, t, ["u1", "u2"])
    }
    /// A 2-D table block whose inputs the warnings name `inputs`.
    fn with_inputs(name: &str, t: Table2, inputs: [&str; 2]) -> Self {
        let watch = t.watches("table", (inputs[0], ""), (inputs[1], ""));
        Lookup2d {
            name: name.into(),
            t,
            watch,
        }
    }
    /// Observe hook: the inputs at an accepted point.
    fn observe(&mut self, w: &Miso, v: &View<'_>) {
        let t = v.time();
        self.watch[0].see(v.x(w.u1), t);
        self.watch[1].see(v.x(w.u2), t);
    }
    /// Warnings hook.
    fn warnings(&self, r: &mut dyn FnMut(String)) {
        report(&self.watch, r);
    }
}

impl Component for Lookup2d {
    type Wiring = Miso;
    const HOOKS: Hooks<Self> = Hooks {
        observe: Some(Self::observe),
        warnings: Some(Self::warnings),
        ..Hooks::NONE
    };
    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn topology(&self) -> Vec<Branch> {
        drives(2)
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<Miso, BuildError> {
        Ok(Miso::setup(s))
    }
    fn is_linear(&self) -> bool {
        false
    }
    fn load(&mut self, w: &Miso, l: &mut Load<'_>) -> Result<(), ComponentError> {
        // y − f(u1, u2) = 0, linearised at (a, b) with the cell's slopes.
        l.add_g(w.diag, 1.0);
        let (a, b) = (l.x(w.u1), l.x(w.u2));
        let (f, dx, dy) = self.t.eval(a, b);
        l.add_g(w.su1, -dx);
        l.add_g(w.su2, -dy);
        l.add_b(w.y, f - dx * a - dy * b);
        Ok(())
    }
    fn quantity(&self, w: &Miso, _k: usize, v: &View<'_>) -> f64 {
        w.output(v)
    }
}
