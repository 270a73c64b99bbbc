//! Signal sources: a constant, a step, a ramp, a time table. Each drives
//! its output row `y = value(t)`, scaled in source stepping.

use super::{drives, table_error, Row, T_OUT, Y};
use rcfsim_core::component::{Branch, Descriptor, FromParams, Hooks, Load, Mode, Setup, View};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::param::{check_param, Constraint, ParamDefault, ParamSpec, ParamValues};
use rcfsim_core::table::{AxisWatch, CsvData, Table1};
use rcfsim_core::Component;
use std::path::Path;

/// Load the source row `y = value`, scaled in source stepping.
fn load_source(w: &Row, l: &mut Load<'_>, value: f64) {
    l.add_g(w.diag, 1.0);
    l.add_b(w.y, value * l.source_factor());
}

// ---------------------------------------------------------------------------

/// `y = value`.
#[derive(Debug, Clone)]
pub struct Constant {
    name: String,
    value: f64,
}

impl FromParams for Constant {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "constant",
        letter: None,
        doc: "signal source: y = value",
        terminals: &T_OUT,
        internals: &[],
        params: &[ParamSpec::new("value", "1", ParamDefault::Required, "the constant")],
        quantities: &Y,
    };
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Ok(Constant {
            name: name.into(),
            value: p.get("value"),
        })
    }
}

impl Constant {
    /// A constant.
    pub fn new(name: &str, value: f64) -> Result<Self, BuildError> {
        Ok(Constant {
            name: name.into(),
            value: check_param(Self::DESCRIPTOR.params, name, "value", value)?,
        })
    }
}

impl Component for Constant {
    type Wiring = Row;
    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn topology(&self) -> Vec<Branch> {
        drives(0)
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<Row, BuildError> {
        Ok(Row::setup(s))
    }
    fn load(&mut self, w: &Row, l: &mut Load<'_>) -> Result<(), ComponentError> {
        load_source(w, l, self.value);
        Ok(())
    }
    fn quantity(&self, w: &Row, _k: usize, v: &View<'_>) -> f64 {
        w.output(v)
    }
}

// ---------------------------------------------------------------------------

/// `y = before` until `t0`, `after` from then on (the step ending on `t0`
/// still sees `before`; a step at `t0 = 0` is `after` from the first
/// transient step, the operating point sees `before`). `t0` is a
/// breakpoint.
#[derive(Debug, Clone)]
pub struct Step {
    name: String,
    t0: f64,
    before: f64,
    after: f64,
}

impl FromParams for Step {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "step",
        letter: None,
        doc: "signal source: a step from BEFORE to AFTER at T0 (a breakpoint)",
        terminals: &T_OUT,
        internals: &[],
        params: &[
            ParamSpec::new("t0", "s", ParamDefault::Value(0.0), "step time").constraint(Constraint::NonNegative),
            ParamSpec::new("before", "1", ParamDefault::Value(0.0), "value before t0"),
            ParamSpec::new("after", "1", ParamDefault::Value(1.0), "value from t0 on"),
        ],
        quantities: &Y,
    };
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Ok(Step {
            name: name.into(),
            t0: p.get("t0"),
            before: p.get("before"),
            after: p.get("after"),
        })
    }
}

impl Step {
    /// A step from `before` to `after` at `t0`.
    pub fn new(name: &str, t0: f64, before: f64, after: f64) -> Result<Self, BuildError> {
        let check = |param: &str, v: f64| check_param(Self::DESCRIPTOR.params, name, param, v);
        Ok(Step {
            name: name.into(),
            t0: check("t0", t0)?,
            before: check("before", before)?,
            after: check("after", after)?,
        })
    }
    fn value(&self, t: f64, mode: Mode) -> f64 {
        if t > self.t0 || (self.t0 == 0.0 && mode == Mode::Tran) {
            self.after
        } else {
            self.before
        }
    }
    /// The step time, until it is passed.
    fn breakpoint(&self, t: f64) -> Option<f64> {
        (self.t0 > t).then_some(self.t0)
    }
}

impl Component for Step {
    type Wiring = Row;
    const HOOKS: Hooks<Self> = Hooks {
        next_breakpoint: Some(Self::breakpoint),
        ..Hooks::NONE
    };
    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn topology(&self) -> Vec<Branch> {
        drives(0)
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<Row, BuildError> {
        Ok(Row::setup(s))
    }
    fn load(&mut self, w: &Row, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let v = self.value(l.time(), l.mode());
        load_source(w, l, v);
        Ok(())
    }
    fn quantity(&self, w: &Row, _k: usize, v: &View<'_>) -> f64 {
        w.output(v)
    }
}

// ---------------------------------------------------------------------------

/// From `offset` at `t0` linearly to `offset + height` at `t0 + duration`,
/// then constant; both corners are breakpoints.
#[derive(Debug, Clone)]
pub struct Ramp {
    name: String,
    t0: f64,
    duration: f64,
    /// `offset`.
    start: f64,
    /// `offset + height`.
    end: f64,
}

impl FromParams for Ramp {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "ramp",
        letter: None,
        doc: "signal source: from OFFSET at T0 linearly to OFFSET + HEIGHT at T0 + DURATION (breakpoints)",
        terminals: &T_OUT,
        internals: &[],
        params: &[
            ParamSpec::new("t0", "s", ParamDefault::Value(0.0), "start of the ramp")
                .constraint(Constraint::NonNegative),
            ParamSpec::new("duration", "s", ParamDefault::Required, "duration of the ramp")
                .constraint(Constraint::Positive),
            ParamSpec::new("offset", "1", ParamDefault::Value(0.0), "value before t0"),
            ParamSpec::new("height", "1", ParamDefault::Value(1.0), "rise over the ramp"),
        ],
        quantities: &Y,
    };
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        Ok(Self::build(
            name,
            p.get("t0"),
            p.get("duration"),
            p.get("offset"),
            p.get("height"),
        ))
    }
}

impl Ramp {
    /// A ramp from `offset` at `t0` to `offset + height` at `t0 + duration`.
    pub fn new(name: &str, t0: f64, duration: f64, offset: f64, height: f64) -> Result<Self, BuildError> {
        let check = |param: &str, v: f64| check_param(Self::DESCRIPTOR.params, name, param, v);
        Ok(Self::build(
            name,
            check("t0", t0)?,
            check("duration", duration)?,
            check("offset", offset)?,
            check("height", height)?,
        ))
    }
    fn build(name: &str, t0: f64, duration: f64, offset: f64, height: f64) -> Self {
        Ramp {
            name: name.into(),
            t0,
            duration,
            start: offset,
            end: offset + height,
        }
    }
    fn value(&self, t: f64) -> f64 {
        let f = ((t - self.t0) / self.duration).clamp(0.0, 1.0);
        self.start + (self.end - self.start) * f
    }
    /// The corners `t0` and `t0 + duration`.
    fn breakpoint(&self, t: f64) -> Option<f64> {
        [self.t0, self.t0 + self.duration].into_iter().find(|&b| b > t)
    }
}

impl Component for Ramp {
    type Wiring = Row;
    const HOOKS: Hooks<Self> = Hooks {
        next_breakpoint: Some(Self::breakpoint),
        ..Hooks::NONE
    };
    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn topology(&self) -> Vec<Branch> {
        drives(0)
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<Row, BuildError> {
        Ok(Row::setup(s))
    }
    fn load(&mut self, w: &Row, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let v = self.value(l.time());
        load_source(w, l, v);
        Ok(())
    }
    fn quantity(&self, w: &Row, _k: usize, v: &View<'_>) -> f64 {
        w.output(v)
    }
}

// ---------------------------------------------------------------------------

/// A signal source from a time table (a drive cycle): linear between the
/// rows, held beyond the ends; every row is a breakpoint. A run that
/// passes the table's end (or starts before its first row) is reported
/// once after the run (`Hooks::warnings`).
#[derive(Debug, Clone)]
pub struct TimeTable {
    name: String,
    t: Table1,
    /// The time at the accepted points.
    watch: AxisWatch,
}

impl FromParams for TimeTable {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "timetable",
        letter: None,
        doc: "signal source y(t) from a CSV time table (linear between rows, held beyond; rows are breakpoints)",
        terminals: &T_OUT,
        internals: &[],
        params: &[
            ParamSpec::new(
                "file",
                "path",
                ParamDefault::Required,
                "CSV data file: a time column and a value column",
            )
            .constraint(Constraint::File),
            ParamSpec::new("x", "column", ParamDefault::Unset, "time column (default: the first)")
                .constraint(Constraint::Text),
            ParamSpec::new("y", "column", ParamDefault::Unset, "value column (default: the second)")
                .constraint(Constraint::Text),
        ],
        quantities: &Y,
    };
    /// Reads the file.
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        let path = p.text("file").unwrap_or_default();
        let data = CsvData::read(Path::new(path)).map_err(|e| table_error(name, e))?;
        let t = data
            .table1(p.text("x"), p.text("y"))
            .map_err(|e| table_error(name, e))?;
        Ok(Self::new(name, t))
    }
}

impl TimeTable {
    /// A time-table source.
    pub fn new(name: &str, t: Table1) -> Self {
        let watch = t.watch("time table", "time", "s");
        TimeTable {
            name: name.into(),
            t,
            watch,
        }
    }
    /// Observe hook: the time of an accepted point.
    fn observe(&mut self, _w: &Row, v: &View<'_>) {
        self.watch.see(v.time(), v.time());
    }
    /// Warnings hook.
    fn warnings(&self, report: &mut dyn FnMut(String)) {
        if let Some(m) = self.watch.warning() {
            report(m);
        }
    }
    /// The next row's time.
    fn breakpoint(&self, t: f64) -> Option<f64> {
        let xs = self.t.x();
        xs.get(xs.partition_point(|&x| x <= t)).copied()
    }
}

impl Component for TimeTable {
    type Wiring = Row;
    const HOOKS: Hooks<Self> = Hooks {
        next_breakpoint: Some(Self::breakpoint),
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
        drives(0)
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<Row, BuildError> {
        Ok(Row::setup(s))
    }
    fn load(&mut self, w: &Row, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let v = self.t.eval(l.time()).0;
        load_source(w, l, v);
        Ok(())
    }
    fn quantity(&self, w: &Row, _k: usize, v: &View<'_>) -> f64 {
        w.output(v)
    }
}
