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

/// Write `v` in the shortest form that reads back as the same `f64`:
/// plain decimals from 1e-4 to 1e15 (`0.5`, `230`, `0.0001`), exponent
/// notation outside (`1e-5`, `2.5e16`).
///
/// The plain range — nearly every number a run writes — goes through
/// `ryu`, several times faster than the standard library's `Display` (a
/// 1 ms bus run writes 7.4 million numbers), with its `.0` on whole numbers
/// dropped. Both write the shortest digits that round-trip; they differ
/// only where the value lies exactly halfway between two shortest
/// candidates (`603303813187461.25`: ryu rounds to even, `.2`, the
/// standard library up, `.3`), and both read back as the same `f64`. The
/// test `matches_the_standard_formatting` holds them to that.
pub fn write_f64(out: &mut impl Write, v: f64) -> std::io::Result<()> {
    if v == 0.0 {
        // −0 is written as 0: the sign of a zero is noise to the reader.
        return out.write_all(b"0");
    }
    let a = v.abs();
    if !v.is_finite() || (a != 0.0 && !(1e-4..1e15).contains(&a)) {
        write!(out, "{v:e}")
    } else {
        let mut buf = ryu::Buffer::new();
        let s = buf.format_finite(v);
        out.write_all(s.strip_suffix(".0").unwrap_or(s).as_bytes())
    }
}

impl<W: Write> Sink for CsvSink<W> {
    fn begin(&mut self, c: &[Column]) -> Result<(), SimError> {
        write!(self.out, "time").map_err(io_err)?;
        for col in c {
            self.out.write_all(b",").map_err(io_err)?;
            write_csv_field(&mut self.out, &col.name).map_err(io_err)?;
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

/// A CSV field as RFC 4180 writes it: in double quotes (inner quotes
/// doubled) when it holds a comma, a quote or a line break (`"v(a,b)"`),
/// else as it is.
pub fn write_csv_field(out: &mut impl Write, field: &str) -> std::io::Result<()> {
    if field.contains([',', '"', '\n', '\r']) {
        write!(out, "\"{}\"", field.replace('"', "\"\""))
    } else {
        out.write_all(field.as_bytes())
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

#[cfg(test)]
mod tests {
    use super::write_f64;

    fn std_text(v: f64) -> String {
        let a = v.abs();
        if a != 0.0 && !(1e-4..1e15).contains(&a) {
            format!("{v:e}")
        } else {
            format!("{v}")
        }
    }

    /// The text reads back as the same number and is as short as the
    /// standard library's, and it is the standard library's digit for digit
    /// except at exact ties (then the two differ in the last digit, by
    /// one): edge cases and 200,000 pseudo-random values spread over every
    /// binary exponent of the plain range and beyond.
    #[test]
    fn matches_the_standard_formatting() {
        let mut cases = vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.5,
            0.1,
            1e-4,
            9.999999999999999e-5,
            1e15,
            999999999999999.9,
            230.0,
            4.999999999949999,
            1e-5,
            2.5e16,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            f64::INFINITY,
            f64::NAN,
        ];
        let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
        for _ in 0..200_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            // Exponents 2^-20 .. 2^60, any mantissa, either sign.
            let e = 1023 - 20 + (x >> 56) % 81;
            cases.push(f64::from_bits((x & 0x800f_ffff_ffff_ffff) | (e << 52)));
        }
        let mut ties = 0;
        for v in cases {
            let mut out = Vec::new();
            write_f64(&mut out, v).unwrap();
            let (text, want) = (String::from_utf8(out).unwrap(), std_text(v));
            if !v.is_finite() {
                assert_eq!(text, want);
                continue;
            }
            if v == 0.0 {
                // −0 and 0 are both written `0`: the sign of a zero is noise.
                assert_eq!(text, "0", "{v:?}");
                continue;
            }
            assert_eq!(text.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{text} reads back");
            if text != want {
                // A tie: same length, same digits but the last.
                assert_eq!(text.len(), want.len(), "{text} against {want}");
                let common = text.bytes().zip(want.bytes()).take_while(|(a, b)| a == b).count();
                assert_eq!(common, text.len() - 1, "{text} against {want}");
                ties += 1;
            }
        }
        // Ties need a value with few significant bits beyond the digits:
        // rare among random mantissas.
        assert!(ties < 2_000, "{ties} ties");
    }
}
