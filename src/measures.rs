//! `.meas tran` on a run: each measure's items are recorded as hidden
//! columns beside the `.print` ones, the rows stream through
//! [`MeasureSink`] (the printed columns go on to the results, every
//! measure sees its items), and after the run the values are finished
//! ([`rcfsim_core::measure`]) and the `PARAM=` expressions evaluated in
//! order, over the deck's parameters and the measures before them.

use crate::run::Failure;
use rcfsim_core::error::SimError;
use rcfsim_core::measure::Measurement;
use rcfsim_core::record::{Column, Sink};
use rcfsim_core::sim::Simulator;
use rcfsim_netlist::deck::PrintItem;
use rcfsim_netlist::elaborate::{DeckError, Elaborated};
use rcfsim_netlist::names::ColumnByName;
use rcfsim_netlist::signal::{item_name, Signal};
use rcfsim_netlist::study::MeasureKind;
use rcfsim_netlist::{Expr, Scope, SourceMap};

/// How a row gives one input of a measure.
enum Input {
    /// A hidden column.
    Column(usize),
    /// An expression over hidden columns: item `k` of the expression, the
    /// parameter `names[k]`, is column `columns[k]`.
    Expr {
        expr: Expr,
        columns: Vec<usize>,
        names: Vec<String>,
    },
}

/// What one measure computes.
enum What {
    /// Over the rows: the computation and its one or two inputs (boxed: a
    /// measurement's running state is large).
    Rows(Box<Measurement>, Vec<Input>),
    /// After the run.
    Param(Expr),
}

/// One measure.
struct Measure {
    name: String,
    what: What,
    /// The first row at which an input's expression could not be
    /// evaluated: the measure's error.
    failed: Option<String>,
}

/// The measures of a run.
#[derive(Default)]
pub struct Measures {
    list: Vec<Measure>,
    /// The columns written to the results (the `.print` ones); the hidden
    /// columns of the measures follow them.
    printed: usize,
    /// The deck's parameters and every expression item's parameter, which
    /// each row updates before it evaluates the expressions.
    scope: Scope<'static>,
}

/// A measure's result.
pub type Value = Result<f64, String>;

impl Measures {
    /// The deck's measures, their items resolved and appended to `columns`
    /// as hidden columns (an unknown item is bad input at its place).
    pub fn resolve(
        el: &Elaborated,
        sim: &Simulator,
        map: &SourceMap,
        columns: &mut Vec<Column>,
    ) -> Result<Measures, Failure> {
        let printed = columns.len();
        let mut scope = Scope::new();
        for (n, v) in &el.params {
            scope.set(n, *v);
        }
        let mut list = Vec::new();
        for m in &el.measures {
            let bad = |span, message: String| {
                Failure::deck(
                    DeckError::At {
                        span,
                        message: format!("in .meas {}: {message}", m.name),
                    },
                    map,
                )
            };
            let mut column = |item: &PrintItem| -> Result<usize, Failure> {
                let c = sim.print_column(&item.text).map_err(|msg| bad(item.span, msg))?;
                columns.push(c);
                Ok(columns.len() - 1)
            };
            let what = match &m.kind {
                MeasureKind::Param(e) => What::Param(e.clone()),
                MeasureKind::Rows(kind, signals) => {
                    let mut inputs = Vec::with_capacity(signals.len());
                    for s in signals {
                        inputs.push(match s {
                            Signal::Item(item) => Input::Column(column(item)?),
                            Signal::Expr(e) => {
                                let mut cols = Vec::with_capacity(e.items.len());
                                for item in &e.items {
                                    cols.push(column(item)?);
                                }
                                // Expressions share the item names: a row
                                // sets an expression's items just before it
                                // evaluates that expression.
                                let names: Vec<String> = (0..cols.len()).map(item_name).collect();
                                let expr = e.expr.clone();
                                for n in &names {
                                    scope.set(n, f64::NAN);
                                }
                                for p in expr.params() {
                                    if !names.iter().any(|n| n == p) {
                                        Expr::Param(p.to_string())
                                            .eval(&scope)
                                            .map_err(|err| bad(e.span, format!("'{}': {err}", e.text)))?;
                                    }
                                }
                                Input::Expr {
                                    expr,
                                    columns: cols,
                                    names,
                                }
                            }
                        });
                    }
                    What::Rows(Box::new(Measurement::new(*kind)), inputs)
                }
            };
            list.push(Measure {
                name: m.name.clone(),
                what,
                failed: None,
            });
        }
        if !list.is_empty() && el.analyses.tran.is_none() {
            return Err(Failure::deck(
                DeckError::At {
                    span: el.measures[0].span,
                    message: ".meas tran needs a transient: expected a .tran line".into(),
                },
                map,
            ));
        }
        Ok(Measures { list, printed, scope })
    }

    /// No measures.
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// The values after the run, in the deck's order; `params` are the
    /// deck's parameters, which `PARAM=` expressions see with the measures
    /// before them (a failed one is not defined there).
    pub fn finish(&self, params: &[(String, f64)]) -> Vec<(String, Value)> {
        let mut scope = Scope::new();
        for (n, v) in params {
            scope.set(n, *v);
        }
        let mut out = Vec::with_capacity(self.list.len());
        for m in &self.list {
            let v = match (&m.what, &m.failed) {
                (_, Some(e)) => Err(e.clone()),
                (What::Rows(meas, _), None) => meas.finish().map_err(|e| e.to_string()),
                (What::Param(e), None) => e.eval(&scope).map_err(|e| e.to_string()),
            };
            if let Ok(x) = v {
                scope.set(&m.name, x);
            }
            out.push((m.name.clone(), v));
        }
        out
    }

    /// A sink that writes the printed columns to `inner` and feeds the
    /// measures.
    pub fn sink<'a>(&'a mut self, inner: &'a mut dyn Sink) -> MeasureSink<'a> {
        MeasureSink { inner, m: self }
    }
}

/// See [`Measures::sink`].
pub struct MeasureSink<'a> {
    inner: &'a mut dyn Sink,
    m: &'a mut Measures,
}

impl Sink for MeasureSink<'_> {
    fn begin(&mut self, columns: &[Column]) -> Result<(), SimError> {
        self.inner.begin(&columns[..self.m.printed])
    }

    fn row(&mut self, time: f64, values: &[f64]) -> Result<(), SimError> {
        let scope = &mut self.m.scope;
        for m in &mut self.m.list {
            let What::Rows(meas, inputs) = &mut m.what else {
                continue;
            };
            if m.failed.is_some() {
                continue;
            }
            let mut y = [f64::NAN; 2];
            for (y, input) in y.iter_mut().zip(inputs.iter()) {
                *y = match input {
                    Input::Column(c) => values[*c],
                    Input::Expr { expr, columns, names } => {
                        for (n, c) in names.iter().zip(columns) {
                            scope.update(n, values[*c]);
                        }
                        match expr.eval(scope) {
                            Ok(v) => v,
                            Err(e) => {
                                m.failed = Some(format!("at t = {time} s: {e}"));
                                break;
                            }
                        }
                    }
                };
            }
            if m.failed.is_none() {
                meas.push(time, &y);
            }
        }
        self.inner.row(time, &values[..self.m.printed])
    }

    fn end(&mut self) -> Result<(), SimError> {
        self.inner.end()
    }
}
