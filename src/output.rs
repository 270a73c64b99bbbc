//! Result files: CSV and JSON sinks, written to a temporary file beside the
//! target and renamed over it only when the run succeeded, so a failed run
//! leaves no result file (and never a truncated one).

use rcfsim_core::error::SimError;
use rcfsim_core::record::{write_f64, Column, CsvSink, Sink};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// Comma-separated values with a header line.
    Csv,
    /// `{"columns": [...], "rows": [[...], ...], "meta": {...}}`.
    Json,
}

fn io_err(e: std::io::Error) -> SimError {
    SimError::Output(e.to_string())
}

/// Streams JSON: the columns, then each row as it comes, then the `meta`
/// object given at the end.
pub struct JsonSink<W: Write> {
    out: W,
    rows: usize,
    meta: serde_json::Map<String, serde_json::Value>,
}

impl<W: Write> JsonSink<W> {
    /// A JSON sink over `out`.
    pub fn new(out: W) -> Self {
        JsonSink {
            out,
            rows: 0,
            meta: serde_json::Map::new(),
        }
    }
    /// Set a `meta` entry (written by `end`).
    pub fn meta(&mut self, key: &str, value: serde_json::Value) {
        self.meta.insert(key.to_string(), value);
    }
}

impl<W: Write> Sink for JsonSink<W> {
    fn begin(&mut self, columns: &[Column]) -> Result<(), SimError> {
        let mut names = vec!["time".to_string()];
        names.extend(columns.iter().map(|c| c.name.clone()));
        let names = serde_json::to_string(&names).map_err(|e| SimError::Output(e.to_string()))?;
        write!(self.out, "{{\"columns\": {names}, \"rows\": [").map_err(io_err)
    }
    fn row(&mut self, time: f64, values: &[f64]) -> Result<(), SimError> {
        let sep = if self.rows == 0 { "\n" } else { ",\n" };
        self.out.write_all(sep.as_bytes()).map_err(io_err)?;
        self.out.write_all(b"[").map_err(io_err)?;
        write_f64(&mut self.out, time).map_err(io_err)?;
        for v in values {
            self.out.write_all(b", ").map_err(io_err)?;
            write_f64(&mut self.out, *v).map_err(io_err)?;
        }
        self.out.write_all(b"]").map_err(io_err)?;
        self.rows += 1;
        Ok(())
    }
    fn end(&mut self) -> Result<(), SimError> {
        let meta = serde_json::to_string(&self.meta).map_err(|e| SimError::Output(e.to_string()))?;
        writeln!(self.out, "\n], \"meta\": {meta}}}").map_err(io_err)?;
        self.out.flush().map_err(io_err)
    }
}

/// Where results go: a file (through a temporary beside it) or standard
/// output.
pub enum Target {
    /// A temporary file to be renamed onto `path`.
    File {
        /// The temporary.
        tmp: tempfile::NamedTempFile,
        /// The final path.
        path: PathBuf,
    },
    /// Standard output.
    Stdout,
}

impl Target {
    /// Open `path` (or standard output for `None`).
    pub fn open(path: Option<&Path>) -> std::io::Result<Self> {
        match path {
            None => Ok(Target::Stdout),
            Some(p) => {
                let dir = match p.parent() {
                    Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
                    _ => PathBuf::from("."),
                };
                let tmp = tempfile::Builder::new()
                    .prefix(".rcfsim-")
                    .suffix(".part")
                    .tempfile_in(dir)?;
                Ok(Target::File {
                    tmp,
                    path: p.to_path_buf(),
                })
            }
        }
    }

    /// A buffered writer on the target.
    pub fn writer(&self) -> std::io::Result<Box<dyn Write + '_>> {
        Ok(match self {
            Target::File { tmp, .. } => Box::new(BufWriter::with_capacity(1 << 16, tmp.as_file())),
            Target::Stdout => Box::new(BufWriter::new(std::io::stdout().lock())),
        })
    }

    /// Rename the temporary onto the target (success).
    pub fn commit(self) -> std::io::Result<()> {
        match self {
            Target::File { tmp, path } => {
                // A results file is an ordinary file (a temporary is 0600).
                #[cfg(unix)]
                {
                    use std::os::unix::fs::PermissionsExt;
                    tmp.as_file().set_permissions(std::fs::Permissions::from_mode(0o644))?;
                }
                tmp.persist(&path).map(|_| ()).map_err(|e| e.error)
            }
            Target::Stdout => Ok(()),
        }
    }
}

/// A sink of the chosen format over a writer.
pub fn sink<'a>(format: Format, w: Box<dyn Write + 'a>) -> Box<dyn MetaSink + 'a> {
    match format {
        Format::Csv => Box::new(CsvSink::new(w)),
        Format::Json => Box::new(JsonSink::new(w)),
    }
}

/// A sink that may also take run metadata.
pub trait MetaSink: Sink {
    /// Add a metadata entry (JSON only; CSV ignores it).
    fn set_meta(&mut self, _key: &str, _value: serde_json::Value) {}
    /// As a plain sink.
    fn as_sink(&mut self) -> &mut dyn Sink;
}

impl<W: Write> MetaSink for CsvSink<W> {
    fn as_sink(&mut self) -> &mut dyn Sink {
        self
    }
}

impl<W: Write> MetaSink for JsonSink<W> {
    fn set_meta(&mut self, key: &str, value: serde_json::Value) {
        self.meta(key, value);
    }
    fn as_sink(&mut self) -> &mut dyn Sink {
        self
    }
}
