//! A run's results held in memory, for the library and Python's
//! `rcfsim.run`: the same rows and meta entries the CSV and JSON sinks
//! write, column by column (each a contiguous array, as NumPy wants it).

use crate::output::MetaSink;
use rcfsim_core::error::SimError;
use rcfsim_core::record::{Column, Sink};

/// The recorded results.
#[derive(Debug, Default, Clone)]
pub struct Recorded {
    /// The column names, `time` first (as the CSV header).
    pub names: Vec<String>,
    /// The values, a vector per column, `time` first.
    pub columns: Vec<Vec<f64>>,
    /// What the JSON meta would hold.
    pub meta: serde_json::Map<String, serde_json::Value>,
}

impl Sink for Recorded {
    fn begin(&mut self, columns: &[Column]) -> Result<(), SimError> {
        self.names = std::iter::once("time".to_string())
            .chain(columns.iter().map(|c| c.name.clone()))
            .collect();
        self.columns = vec![Vec::new(); self.names.len()];
        Ok(())
    }

    fn row(&mut self, time: f64, values: &[f64]) -> Result<(), SimError> {
        // The CSV writes no `-0`; neither does this (bit-identical columns).
        let clean = |v: f64| if v == 0.0 { 0.0 } else { v };
        self.columns[0].push(clean(time));
        for (c, v) in self.columns[1..].iter_mut().zip(values) {
            c.push(clean(*v));
        }
        Ok(())
    }
}

impl MetaSink for Recorded {
    fn set_meta(&mut self, key: &str, value: serde_json::Value) {
        self.meta.insert(key.to_string(), value);
    }

    fn as_sink(&mut self) -> &mut dyn Sink {
        self
    }
}
