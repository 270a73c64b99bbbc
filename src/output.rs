//! Result files: CSV and JSON sinks, and the [`Target`] they go to.
//!
//! What the user named is never damaged (`docs/cli.md`, "Output targets"):
//! - `-` (or no `-o`) is standard output;
//! - a regular file (or a new path) is written to a temporary file beside
//!   it and renamed over it only when the run succeeded, so a failed run
//!   leaves no result file and never a truncated one;
//! - a symbolic link is followed: its target is replaced that way, the
//!   link kept;
//! - anything else that exists (a character device such as `/dev/null`, a
//!   FIFO, a socket) is opened and written directly, never replaced by a
//!   regular file.
//!
//! A run ended by SIGINT, SIGTERM or SIGHUP leaves no temporary either:
//! the first temporary opened installs a handler (a thread waiting on the
//! signals) that removes every temporary still pending, then exits with
//! `128 +` the signal (130, 143, 129) as shells do. The list of pending
//! temporaries is locked while a temporary is renamed onto its target, so
//! a signal then either finds it pending (removed, the target untouched)
//! or already renamed (the complete result kept).

use rcfsim_core::error::SimError;
use rcfsim_core::record::{write_f64, Column, CsvSink, Sink};
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
#[cfg(unix)]
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

/// The temporaries not yet renamed onto their targets nor removed.
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn pending_list() -> MutexGuard<'static, Vec<PathBuf>> {
    PENDING.lock().unwrap_or_else(|e| e.into_inner())
}

/// A temporary's place in [`PENDING`], from its creation until it is
/// renamed or dropped.
pub struct Pending(PathBuf);

impl Pending {
    fn new(path: &Path) -> Self {
        pending_list().push(path.to_path_buf());
        Pending(path.to_path_buf())
    }
}

impl Drop for Pending {
    fn drop(&mut self) {
        pending_list().retain(|p| *p != self.0);
    }
}

/// Install, once, the handler that removes the pending temporaries when a
/// signal ends the process (see the module's documentation). Where it
/// cannot be installed the signals keep their default action.
fn remove_on_signal() {
    #[cfg(unix)]
    {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
        static ONCE: std::sync::Once = std::sync::Once::new();
        ONCE.call_once(|| {
            let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
                return;
            };
            let spawned = std::thread::Builder::new()
                .name("rcfsim-signals".into())
                .spawn(move || {
                    if let Some(sig) = signals.forever().next() {
                        // Held until the exit: no rename can follow.
                        let list = pending_list();
                        for p in list.iter() {
                            let _ = std::fs::remove_file(p);
                        }
                        std::process::exit(128 + sig);
                    }
                });
            drop(spawned);
        });
    }
}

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

/// A number as JSON has it: `null` for a value that is not finite (JSON
/// has no NaN or infinity; a run that computes one fails before it is
/// written, so this is the last guard, not a result).
fn write_json_number(out: &mut impl Write, v: f64) -> std::io::Result<()> {
    if v.is_finite() {
        write_f64(out, v)
    } else {
        out.write_all(b"null")
    }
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
        write_json_number(&mut self.out, time).map_err(io_err)?;
        for v in values {
            self.out.write_all(b", ").map_err(io_err)?;
            write_json_number(&mut self.out, *v).map_err(io_err)?;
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

/// Where results go.
pub enum Target {
    /// A temporary file to be renamed onto `path` (a regular file, or a
    /// path that does not exist yet; a symlink's resolved target).
    File {
        /// The temporary.
        tmp: tempfile::NamedTempFile,
        /// The final path.
        path: PathBuf,
        /// The permissions to give it (the replaced file's, else 0644).
        mode: u32,
        /// Its entry in the list a signal removes.
        pending: Pending,
    },
    /// A device, FIFO or socket, written directly.
    Direct(File),
    /// Standard output.
    Stdout,
}

/// `path` with its symbolic links followed to the file they name (which
/// need not exist yet); the path itself when it is not a link.
fn resolve_links(path: &Path) -> std::io::Result<PathBuf> {
    let mut p = path.to_path_buf();
    // A chain of links, bounded as the kernel bounds it (ELOOP at 40).
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let target = std::fs::read_link(&p)?;
                p = match p.parent() {
                    Some(dir) if target.is_relative() => dir.join(target),
                    _ => target,
                };
            }
            _ => return Ok(p),
        }
    }
    Err(std::io::Error::other("too many levels of symbolic links"))
}

impl Target {
    /// Open `path` (standard output for `None` or `-`).
    pub fn open(path: Option<&Path>) -> std::io::Result<Self> {
        let p = match path {
            None => return Ok(Target::Stdout),
            Some(p) if p.as_os_str() == "-" => return Ok(Target::Stdout),
            Some(p) => resolve_links(p)?,
        };
        let mut mode = 0o644;
        match std::fs::metadata(&p) {
            Ok(m) if m.is_dir() => {
                return Err(std::io::Error::other("is a directory"));
            }
            Ok(m) if !m.is_file() => {
                // A device, a FIFO or a socket: written in place.
                return Ok(Target::Direct(OpenOptions::new().write(true).open(&p)?));
            }
            #[cfg(unix)]
            Ok(m) => mode = m.permissions().mode() & 0o7777,
            #[cfg(not(unix))]
            Ok(_) => {}
            Err(_) => {}
        }
        let dir = match p.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        // The handler is in place before the temporary exists, and the
        // temporary is listed before it is written to.
        remove_on_signal();
        let tmp = tempfile::Builder::new()
            .prefix(".rcfsim-")
            .suffix(".part")
            .tempfile_in(dir)?;
        let pending = Pending::new(tmp.path());
        Ok(Target::File {
            tmp,
            path: p,
            mode,
            pending,
        })
    }

    /// A buffered writer on the target.
    pub fn writer(&self) -> std::io::Result<Box<dyn Write + '_>> {
        Ok(match self {
            Target::File { tmp, .. } => Box::new(BufWriter::with_capacity(1 << 16, tmp.as_file())),
            Target::Direct(f) => Box::new(BufWriter::with_capacity(1 << 16, f)),
            Target::Stdout => Box::new(BufWriter::new(std::io::stdout().lock())),
        })
    }

    /// Rename the temporary onto the target (success).
    pub fn commit(self) -> std::io::Result<()> {
        match self {
            Target::File {
                tmp,
                path,
                mode,
                pending,
            } => {
                // A results file is an ordinary file (a temporary is 0600).
                #[cfg(unix)]
                tmp.as_file().set_permissions(std::fs::Permissions::from_mode(mode))?;
                #[cfg(not(unix))]
                let _ = mode;
                // No signal removes it while it is renamed.
                let mut list = pending_list();
                let r = tmp.persist(&path).map(|_| ()).map_err(|e| e.error);
                list.retain(|p| *p != pending.0);
                drop(list);
                r
            }
            Target::Direct(_) | Target::Stdout => Ok(()),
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

/// Discards rows and meta (a sweep's case without a file).
impl MetaSink for rcfsim_core::record::NullSink {
    fn as_sink(&mut self) -> &mut dyn Sink {
        self
    }
}
