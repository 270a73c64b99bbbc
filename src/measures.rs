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
use rcfsim_netlist::elaborate::{DeckError, Elaborated};
use rcfsim_netlist::names::ColumnByName;
use rcfsim_netlist::study::MeasureKind;
use rcfsim_netlist::{Expr, Scope, SourceMap};

/// What one measure computes.
enum What {
    /// Over the rows: the computation and the columns of its items (boxed:
    /// a measurement's running state is large).
    Rows(Box<Measurement>, [usize; 2]),
    /// After the run.
    Param(Expr),
}

/// One measure.
struct Measure {
    name: String,
    what: What,
}

/// The measures of a run.
#[derive(Default)]
pub struct Measures {
    list: Vec<Measure>,
    /// The columns written to the results (the `.print` ones); the hidden
    /// columns of the measures follow them.
    printed: usize,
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
        let mut list = Vec::new();
        for m in &el.measures {
            let what = match &m.kind {
                MeasureKind::Param(e) => What::Param(e.clone()),
                MeasureKind::Rows(kind, items) => {
                    let mut cols = [0usize; 2];
                    for (k, item) in items.iter().enumerate() {
                        let c = sim.print_column(&item.text).map_err(|msg| {
                            Failure::Input(
                                DeckError::At {
                                    span: item.span,
                                    message: format!("in .meas {}: {msg}", m.name),
                                }
                                .render(map),
                            )
                        })?;
                        cols[k] = columns.len();
                        columns.push(c);
                    }
                    What::Rows(Box::new(Measurement::new(*kind)), cols)
                }
            };
            list.push(Measure {
                name: m.name.clone(),
                what,
            });
        }
        if !list.is_empty() && el.analyses.tran.is_none() {
            return Err(Failure::Input(
                DeckError::At {
                    span: el.measures[0].span,
                    message: ".meas tran needs a transient: expected a .tran line".into(),
                }
                .render(map),
            ));
        }
        Ok(Measures { list, printed })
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
            let v = match &m.what {
                What::Rows(meas, _) => meas.finish().map_err(|e| e.to_string()),
                What::Param(e) => e.eval(&scope).map_err(|e| e.to_string()),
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
        for m in &mut self.m.list {
            if let What::Rows(meas, [a, b]) = &mut m.what {
                let y = [values[*a], values.get(*b).copied().unwrap_or(f64::NAN)];
                meas.push(time, &y);
            }
        }
        self.inner.row(time, &values[..self.m.printed])
    }

    fn end(&mut self) -> Result<(), SimError> {
        self.inner.end()
    }
}
