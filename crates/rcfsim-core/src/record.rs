//! Recording: probes evaluated at the output times, streamed to a sink.
//! Nothing is kept in memory unless the sink keeps it ([`MemorySink`]).

use crate::component::View;
use crate::error::SimError;
use crate::matrix::Unknown;
use std::io::Write;

/// What a column records.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Probe {
    /// An unknown (a node's across variable or an internal unknown).
    Unknown(Unknown),
    /// The difference of two unknowns, `v(a,b)`.
    Difference(Unknown, Unknown),
    /// Quantity `k` of component `c`.
    Quantity {
        /// Component index.
        component: usize,
        /// Quantity index.
        quantity: usize,
    },
}

/// A named probe.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// Column name as written in the output header.
    pub name: String,
    /// What it records.
    pub probe: Probe,
}

/// Receives the recorded rows.
pub trait Sink {
    /// Called once with the column names (without `time`).
    fn begin(&mut self, columns: &[Column]) -> Result<(), SimError>;
    /// One output row.
    fn row(&mut self, time: f64, values: &[f64]) -> Result<(), SimError>;
    /// Called once by the owner of the sink when the run succeeded
    /// (flush, close a JSON document).
    fn end(&mut self) -> Result<(), SimError> {
        Ok(())
    }
}

/// Discards everything.
#[derive(Debug, Default)]
pub struct NullSink;

impl Sink for NullSink {
    fn begin(&mut self, _c: &[Column]) -> Result<(), SimError> {
        Ok(())
    }
    fn row(&mut self, _t: f64, _v: &[f64]) -> Result<(), SimError> {
        Ok(())
    }
}

/// Keeps the whole history in memory, flat (row-major).
#[derive(Debug, Default, Clone)]
pub struct MemorySink {
    /// Column names (without `time`).
    pub names: Vec<String>,
    /// Output times.
    pub time: Vec<f64>,
    /// Values, `time.len() × names.len()`, row-major.
    pub data: Vec<f64>,
}

impl MemorySink {
    /// A sink with room for `rows` rows of `cols` columns (no allocation
    /// while recording within that size).
    pub fn with_capacity(rows: usize, cols: usize) -> Self {
        MemorySink {
            names: Vec::new(),
            time: Vec::with_capacity(rows),
            data: Vec::with_capacity(rows * cols),
        }
    }
    /// Column `name`, or `None`.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let k = self.names.iter().position(|n| n.eq_ignore_ascii_case(name))?;
        let w = self.names.len();
        Some(self.data.chunks(w).map(|r| r[k]).collect())
    }
    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.time.len()
    }
}

impl Sink for MemorySink {
    fn begin(&mut self, c: &[Column]) -> Result<(), SimError> {
        self.names = c.iter().map(|c| c.name.clone()).collect();
        Ok(())
    }
    fn row(&mut self, t: f64, v: &[f64]) -> Result<(), SimError> {
        self.time.push(t);
        self.data.extend_from_slice(v);
        Ok(())
    }
}

/// Streams CSV: a header `time,<names>`, one row per output time, values
/// in the shortest form that round-trips an `f64`.
pub struct CsvSink<W: Write> {
    out: W,
}

impl<W: Write> CsvSink<W> {
    /// A CSV sink over `out` (wrap a file in a `BufWriter`).
    pub fn new(out: W) -> Self {
        CsvSink { out }
    }
    /// The writer back.
    pub fn into_inner(self) -> W {
        self.out
    }
}

fn io_err(e: std::io::Error) -> SimError {
    SimError::Output(e.to_string())
}

/// Write `v` in the shortest form that reads back as the same `f64`.
pub fn write_f64(out: &mut impl Write, v: f64) -> std::io::Result<()> {
    let a = v.abs();
    if a != 0.0 && !(1e-4..1e15).contains(&a) {
        write!(out, "{v:e}")
    } else {
        write!(out, "{v}")
    }
}

impl<W: Write> Sink for CsvSink<W> {
    fn begin(&mut self, c: &[Column]) -> Result<(), SimError> {
        write!(self.out, "time").map_err(io_err)?;
        for col in c {
            write!(self.out, ",{}", col.name).map_err(io_err)?;
        }
        writeln!(self.out).map_err(io_err)
    }
    fn row(&mut self, t: f64, v: &[f64]) -> Result<(), SimError> {
        write_f64(&mut self.out, t).map_err(io_err)?;
        for x in v {
            self.out.write_all(b",").map_err(io_err)?;
            write_f64(&mut self.out, *x).map_err(io_err)?;
        }
        self.out.write_all(b"\n").map_err(io_err)
    }
    fn end(&mut self) -> Result<(), SimError> {
        self.out.flush().map_err(io_err)
    }
}

/// Evaluate one probe.
pub(crate) fn eval(p: &Probe, v: &View<'_>, comps: &crate::group::Components) -> f64 {
    match *p {
        Probe::Unknown(u) => v.x(u),
        Probe::Difference(a, b) => v.x(a) - v.x(b),
        Probe::Quantity { component, quantity } => comps.get(component).quantity(quantity, v),
    }
}
