//! `rcfsim-fuzz`: the mutation fuzzer's command line (see
//! `docs/fuzzing.md`).
//!
//! - `run`: the fuzzer. It spawns worker processes (itself, `worker`) over
//!   disjoint ranges of input indices, each in a thread of a fixed stack
//!   size and, on Unix, under a virtual-memory limit. A worker catches
//!   panics itself and reports them; a worker that dies (a stack overflow
//!   aborts, an allocation failure aborts) or stops making progress (a
//!   hang) is restarted after the input it was running, which is known
//!   because the worker announces every input before running it. Findings
//!   are saved under `--out` with their origin deck and mutations.
//! - `exec`: one file through the target, without catching anything (for
//!   reproducing a finding and for `minimize`).
//! - `show`: print input INDEX of seed SEED.
//! - `minimize`: shrink a finding (lines, then words) while it keeps its
//!   class (the same panic location, a stack overflow, a hang …).

use clap::{Parser, Subcommand};
use rcfsim_fuzz::mutate::Dictionary;
use rcfsim_fuzz::target::{self, Phase, Settings, Stage};
use rcfsim_fuzz::{find_root, generate, Corpus, DEFAULT_DIRS};
use rcfsim_lib::Registry;
use std::collections::BTreeMap;
use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitCode, Stdio};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{mpsc, Arc, Mutex};
use std::time::{Duration, Instant};

#[derive(Parser)]
#[command(name = "rcfsim-fuzz", about = "Mutation fuzzer for rcfsim decks (stable toolchain)")]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(clap::Args, Clone)]
struct CorpusArgs {
    /// The workspace root (default: found from the current directory).
    #[arg(long)]
    root: Option<PathBuf>,
    /// Corpus directories relative to the root (default: netlists and
    /// tests/malformed); repeatable.
    #[arg(long = "corpus")]
    dirs: Vec<PathBuf>,
}

#[derive(clap::Args, Clone)]
struct TargetArgs {
    /// Simulate the accepted inputs whose index is a multiple of N (1: every
    /// accepted input; 0: none).
    #[arg(long, default_value_t = 1)]
    sim_every: u64,
    /// Output steps a simulated `.tran` is cut to.
    #[arg(long, default_value_t = 20)]
    sim_steps: usize,
    /// Stack of the thread that runs the inputs, in MiB (the main thread of
    /// `rcfsim` has the system's default, usually 8 MiB).
    #[arg(long, default_value_t = 8)]
    stack_mb: usize,
}

#[derive(Subcommand)]
enum Cmd {
    /// Fuzz: run inputs START..START+ITERS of SEED.
    Run {
        #[command(flatten)]
        corpus: CorpusArgs,
        #[command(flatten)]
        target: TargetArgs,
        /// The run's seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Number of inputs.
        #[arg(long, default_value_t = 100_000)]
        iters: u64,
        /// First input index.
        #[arg(long, default_value_t = 0)]
        start: u64,
        /// Worker processes.
        #[arg(long, default_value_t = 1)]
        jobs: u64,
        /// Stop after this many seconds (0: no limit).
        #[arg(long, default_value_t = 0)]
        time: u64,
        /// An input running longer than this many seconds is a hang.
        #[arg(long, default_value_t = 10)]
        timeout: u64,
        /// An input running longer than this many milliseconds is slow.
        #[arg(long, default_value_t = 2000)]
        slow_ms: u64,
        /// Virtual-memory limit of a worker in MiB (Unix, through `ulimit
        /// -v`; 0: none).
        #[arg(long, default_value_t = 4096)]
        mem_mb: u64,
        /// Where findings and the summary go (default: ROOT/target/fuzz).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// (internal) Run inputs FROM..TO and report on standard output.
    #[command(hide = true)]
    Worker {
        #[command(flatten)]
        corpus: CorpusArgs,
        #[command(flatten)]
        target: TargetArgs,
        #[arg(long)]
        seed: u64,
        #[arg(long)]
        from: u64,
        #[arg(long)]
        to: u64,
        /// The supervisor's corpus fingerprint.
        #[arg(long)]
        fingerprint: Option<u64>,
    },
    /// Run one file through the target, catching nothing.
    Exec {
        /// The file.
        file: PathBuf,
        /// Parse it as if it were this path (its includes and data files
        /// resolve from there); default the file itself.
        #[arg(long = "as")]
        as_path: Option<PathBuf>,
        /// Simulate it when it is accepted.
        #[arg(long)]
        simulate: bool,
        /// Output steps a simulated `.tran` is cut to.
        #[arg(long, default_value_t = 20)]
        sim_steps: usize,
        /// Stack of the thread that runs it, in MiB.
        #[arg(long, default_value_t = 8)]
        stack_mb: usize,
    },
    /// Print input INDEX of SEED (to standard output, or to --output).
    Show {
        #[command(flatten)]
        corpus: CorpusArgs,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        #[arg(long)]
        index: u64,
        #[arg(long, short)]
        output: Option<PathBuf>,
    },
    /// Shrink a finding while it keeps its class.
    Minimize {
        /// The finding.
        file: PathBuf,
        /// Parse it as if it were this path (see `exec`).
        #[arg(long = "as")]
        as_path: Option<PathBuf>,
        /// Simulate (when the finding needs the simulation).
        #[arg(long)]
        simulate: bool,
        /// A hang after this many seconds.
        #[arg(long, default_value_t = 10)]
        timeout: u64,
        /// Slow after this many milliseconds (a slow finding stays slow).
        #[arg(long, default_value_t = 2000)]
        slow_ms: u64,
        /// Virtual-memory limit in MiB (0: none).
        #[arg(long, default_value_t = 4096)]
        mem_mb: u64,
        /// Stack of the thread that runs it, in MiB.
        #[arg(long, default_value_t = 8)]
        stack_mb: usize,
        /// Where the result goes (default FILE.min.cir).
        #[arg(long, short)]
        output: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let r = match cli.command {
        Cmd::Run {
            corpus,
            target,
            seed,
            iters,
            start,
            jobs,
            time,
            timeout,
            slow_ms,
            mem_mb,
            out,
        } => run(RunArgs {
            corpus,
            target,
            seed,
            iters,
            start,
            jobs: jobs.max(1),
            time,
            timeout: Duration::from_secs(timeout.max(1)),
            slow_ms,
            mem_mb,
            out,
        }),
        Cmd::Worker {
            corpus,
            target,
            seed,
            from,
            to,
            fingerprint,
        } => worker(&corpus, &target, seed, (from, to), fingerprint),
        Cmd::Exec {
            file,
            as_path,
            simulate,
            sim_steps,
            stack_mb,
        } => exec(&file, as_path.as_deref(), simulate, sim_steps, stack_mb),
        Cmd::Show {
            corpus,
            seed,
            index,
            output,
        } => show(&corpus, seed, index, output.as_deref()),
        Cmd::Minimize {
            file,
            as_path,
            simulate,
            timeout,
            slow_ms,
            mem_mb,
            stack_mb,
            output,
        } => minimize(Probe {
            file,
            as_path,
            simulate,
            timeout: Duration::from_secs(timeout.max(1)),
            slow: Duration::from_millis(slow_ms),
            mem_mb,
            stack_mb,
            output,
        }),
    };
    match r {
        Ok(code) => code,
        Err(m) => {
            eprintln!("error: {m}");
            ExitCode::from(2)
        }
    }
}

fn load_corpus(args: &CorpusArgs) -> Result<(PathBuf, Corpus), String> {
    let root = match &args.root {
        Some(r) => r.clone(),
        None => {
            let here = std::env::current_dir().map_err(|e| e.to_string())?;
            find_root(&here)
                .ok_or("no workspace root (a directory with netlists/ and tests/malformed/) here; use --root")?
        }
    };
    let dirs: Vec<PathBuf> = if args.dirs.is_empty() {
        DEFAULT_DIRS.iter().map(PathBuf::from).collect()
    } else {
        args.dirs.clone()
    };
    let corpus = Corpus::load(&root, &dirs).map_err(|e| format!("reading the corpus under {}: {e}", root.display()))?;
    if corpus.seeds.is_empty() {
        return Err("the corpus is empty".into());
    }
    Ok((root, corpus))
}

/// Whether input `index` is simulated.
fn simulated(index: u64, every: u64) -> bool {
    every > 0 && index % every == 0
}

fn one_line(s: &str) -> String {
    let mut out: String = s.chars().take(400).collect();
    out = out.replace(['\n', '\r'], " ");
    out
}

/// The worker: announce, run, report, for every input of FROM..TO.
fn worker(
    corpus: &CorpusArgs,
    t: &TargetArgs,
    seed: u64,
    (from, to): (u64, u64),
    fingerprint: Option<u64>,
) -> Result<ExitCode, String> {
    let (_, corpus) = load_corpus(corpus)?;
    if fingerprint.is_some_and(|f| f != corpus.fingerprint()) {
        println!("corpus-changed");
        return Ok(ExitCode::from(3));
    }
    let t = t.clone();
    let stack = t.stack_mb.max(1) << 20;
    let handle = std::thread::Builder::new()
        .name("fuzz".into())
        .stack_size(stack)
        .spawn(move || worker_loop(&corpus, &t, seed, from, to))
        .map_err(|e| e.to_string())?;
    handle.join().map_err(|_| "the worker thread panicked".to_string())?;
    Ok(ExitCode::SUCCESS)
}

thread_local! {
    static LAST_PANIC: std::cell::RefCell<Option<(String, String)>> = const { std::cell::RefCell::new(None) };
}

fn payload_text(p: &dyn std::any::Any) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "(non-string payload)".into()
    }
}

fn worker_loop(corpus: &Corpus, t: &TargetArgs, seed: u64, from: u64, to: u64) {
    let registry = Registry::builtin();
    let dict = Dictionary::new(&registry);
    std::panic::set_hook(Box::new(|info| {
        let loc = info
            .location()
            .map_or("?".into(), |l| format!("{}:{}:{}", l.file(), l.line(), l.column()));
        let msg = payload_text(info.payload());
        LAST_PANIC.with(|p| *p.borrow_mut() = Some((loc, msg)));
    }));
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    for i in from..to {
        let input = generate(corpus, &dict, seed, i);
        let path = &corpus.seeds[input.seed].path;
        let settings = Settings {
            simulate: simulated(i, t.sim_every),
            sim_steps: t.sim_steps,
        };
        // The supervisor must know the input before it runs; without a
        // supervisor to tell, stop.
        if writeln!(out, "b {i}").and_then(|()| out.flush()).is_err() {
            return;
        }
        let start = Instant::now();
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let mut enter = |ph: Phase| {
                let _ = writeln!(out, "s {i} {}", ph.code());
                let _ = out.flush();
            };
            target::run_observed(&input.text, path, &registry, settings, &mut enter)
        }));
        let us = start.elapsed().as_micros();
        match r {
            Ok(o) => {
                for n in &o.notes {
                    let _ = writeln!(out, "n {i} {}", one_line(n));
                }
                let _ = writeln!(out, "d {i} {} {us}", o.stage.code());
            }
            Err(_) => {
                let (loc, msg) = LAST_PANIC
                    .with(|p| p.borrow_mut().take())
                    .unwrap_or(("?".into(), "?".into()));
                let _ = writeln!(out, "p {i} {loc} {}", one_line(&msg));
                let _ = writeln!(out, "d {i} x {us}");
            }
        }
    }
    let _ = writeln!(out, "end");
    let _ = out.flush();
}

struct RunArgs {
    corpus: CorpusArgs,
    target: TargetArgs,
    seed: u64,
    iters: u64,
    start: u64,
    jobs: u64,
    time: u64,
    timeout: Duration,
    slow_ms: u64,
    mem_mb: u64,
    out: Option<PathBuf>,
}

/// A class of findings.
#[derive(Default)]
struct Class {
    count: u64,
    examples: Vec<u64>,
}

#[derive(Default)]
struct Tally {
    stages: BTreeMap<char, u64>,
    /// Crashes, hangs and slow inputs, by class.
    findings: BTreeMap<String, Class>,
    /// Soft findings, by class.
    notes: BTreeMap<String, Class>,
    /// The slowest inputs: (µs, index).
    slowest: Vec<(u128, u64)>,
    restarts: u64,
}

struct Shared {
    tally: Mutex<Tally>,
    done: AtomicU64,
    stop: AtomicBool,
    corpus: Corpus,
    dict: Dictionary,
    seed: u64,
    out: PathBuf,
    root: PathBuf,
}

const EXAMPLES: usize = 5;

impl Shared {
    /// Count a finding; save its input when it is one of the first of its
    /// class.
    fn finding(&self, class: &str, index: u64) {
        let save = {
            let mut t = self.tally.lock().unwrap_or_else(|e| e.into_inner());
            let c = t.findings.entry(class.to_string()).or_default();
            c.count += 1;
            if c.examples.len() < EXAMPLES {
                c.examples.push(index);
                true
            } else {
                false
            }
        };
        if save {
            self.save(class, index);
        }
        let input = generate(&self.corpus, &self.dict, self.seed, index);
        let line = format!(
            "{class}\t{index}\t{}\t{}\n",
            self.corpus.seeds[input.seed].rel.display(),
            input.mutations.join(",")
        );
        let log = self.out.join(format!("findings-s{}.log", self.seed));
        if let Ok(mut f) = std::fs::OpenOptions::new().create(true).append(true).open(log) {
            let _ = f.write_all(line.as_bytes());
        }
    }

    fn note(&self, class: &str, index: u64) {
        let mut t = self.tally.lock().unwrap_or_else(|e| e.into_inner());
        let c = t.notes.entry(class.to_string()).or_default();
        c.count += 1;
        if c.examples.len() < EXAMPLES {
            c.examples.push(index);
        }
    }

    fn save(&self, class: &str, index: u64) {
        let input = generate(&self.corpus, &self.dict, self.seed, index);
        let slug: String = class
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() {
                    c.to_ascii_lowercase()
                } else {
                    '_'
                }
            })
            .collect::<String>()
            .split('_')
            .filter(|s| !s.is_empty())
            .take(8)
            .collect::<Vec<_>>()
            .join("_");
        let dir = self.out.join("findings");
        let _ = std::fs::create_dir_all(&dir);
        let name = format!("{slug}-s{}-i{index}", self.seed);
        let seed = &self.corpus.seeds[input.seed];
        let _ = std::fs::write(dir.join(format!("{name}.cir")), &input.text);
        let info = format!(
            "class: {class}\nseed: {}\nindex: {index}\norigin: {}\nmutations: {}\n\
             reproduce: rcfsim-fuzz exec {} --as {}\n\
             or: cp {} {}/fuzz_{name}.cir && rcfsim check {}/fuzz_{name}.cir\n",
            self.seed,
            seed.rel.display(),
            input.mutations.join(", "),
            dir.join(format!("{name}.cir")).display(),
            seed.path.display(),
            dir.join(format!("{name}.cir")).display(),
            seed.path.parent().unwrap_or(&self.root).display(),
            seed.path.parent().unwrap_or(&self.root).display(),
        );
        let _ = std::fs::write(dir.join(format!("{name}.txt")), info);
    }
}

fn spawn_worker(a: &RunArgs, root: &Path, (from, to): (u64, u64), fingerprint: u64) -> std::io::Result<Child> {
    let exe = std::env::current_exe()?;
    let mut args: Vec<String> = vec![
        "worker".into(),
        "--root".into(),
        root.display().to_string(),
        "--seed".into(),
        a.seed.to_string(),
        "--from".into(),
        from.to_string(),
        "--to".into(),
        to.to_string(),
        "--sim-every".into(),
        a.target.sim_every.to_string(),
        "--sim-steps".into(),
        a.target.sim_steps.to_string(),
        "--stack-mb".into(),
        a.target.stack_mb.to_string(),
        "--fingerprint".into(),
        fingerprint.to_string(),
    ];
    for d in &a.corpus.dirs {
        args.push("--corpus".into());
        args.push(d.display().to_string());
    }
    limited(&exe, &args, a.mem_mb)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
}

/// `exe args…`, under a virtual-memory limit of `mem_mb` MiB on Unix.
fn limited(exe: &Path, args: &[String], mem_mb: u64) -> Command {
    if cfg!(unix) && mem_mb > 0 {
        let mut c = Command::new("/bin/sh");
        c.arg("-c")
            .arg("ulimit -v \"$0\" && exec \"$@\"")
            .arg((mem_mb * 1024).to_string())
            .arg(exe)
            .args(args);
        c
    } else {
        let mut c = Command::new(exe);
        c.args(args);
        c
    }
}

enum Line {
    Text(String),
    Eof,
}

/// The class of a worker's death, from its standard error.
fn death_class(stderr: &str, status: Option<std::process::ExitStatus>) -> String {
    if stderr.contains("overflowed its stack") {
        "stack overflow".into()
    } else if stderr.contains("memory allocation of") || stderr.contains("capacity overflow") {
        "out of memory (allocation failed)".into()
    } else {
        let last = stderr.lines().rev().find(|l| !l.trim().is_empty()).unwrap_or("");
        format!(
            "process died ({}): {}",
            status.map_or("unknown status".into(), |s| s.to_string()),
            target::message_class(last)
        )
    }
}

/// One range of inputs, with restarts.
fn supervise(a: &RunArgs, shared: &Shared, from: u64, to: u64) -> Result<(), String> {
    let mut next = from;
    while next < to && !shared.stop.load(Ordering::Relaxed) {
        let mut child = spawn_worker(a, &shared.root, (next, to), shared.corpus.fingerprint())
            .map_err(|e| format!("starting a worker: {e}"))?;
        let stdout = child.stdout.take().ok_or("no worker stdout")?;
        let mut stderr = child.stderr.take().ok_or("no worker stderr")?;
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines() {
                match line {
                    Ok(l) => {
                        if tx.send(Line::Text(l)).is_err() {
                            return;
                        }
                    }
                    Err(_) => break,
                }
            }
            let _ = tx.send(Line::Eof);
        });
        let err_text = std::thread::spawn(move || {
            let mut s = Vec::new();
            let _ = stderr.read_to_end(&mut s);
            let s = String::from_utf8_lossy(&s).into_owned();
            let cut = s.len().saturating_sub(16_384);
            let cut = (cut..=s.len()).find(|&i| s.is_char_boundary(i)).unwrap_or(s.len());
            s[cut..].to_string()
        });
        let mut current: Option<(u64, Instant)> = None;
        let mut phase = Phase::Lex;
        // The worker ended its range, or was ended by this supervisor.
        let mut finished = false;
        loop {
            match rx.recv_timeout(Duration::from_millis(200)) {
                Ok(Line::Text(l)) => {
                    let mut parts = l.splitn(3, ' ');
                    let tag = parts.next().unwrap_or("");
                    let index = parts.next().and_then(|s| s.parse::<u64>().ok());
                    let rest = parts.next().unwrap_or("");
                    match (tag, index) {
                        ("b", Some(i)) => {
                            current = Some((i, Instant::now()));
                            phase = Phase::Lex;
                        }
                        ("s", Some(_)) => {
                            if let Some(p) = rest.chars().next().and_then(Phase::from_code) {
                                phase = p;
                            }
                        }
                        ("d", Some(i)) => {
                            current = None;
                            next = i + 1;
                            shared.done.fetch_add(1, Ordering::Relaxed);
                            let mut f = rest.split(' ');
                            let code = f.next().and_then(|c| c.chars().next()).unwrap_or('?');
                            let us: u128 = f.next().and_then(|u| u.parse().ok()).unwrap_or(0);
                            let slow = us >= u128::from(a.slow_ms) * 1000;
                            {
                                let mut t = shared.tally.lock().unwrap_or_else(|e| e.into_inner());
                                *t.stages.entry(code).or_default() += 1;
                                t.slowest.push((us, i));
                                if t.slowest.len() > 64 {
                                    t.slowest.sort_unstable_by(|x, y| y.cmp(x));
                                    t.slowest.truncate(20);
                                }
                            }
                            if slow {
                                shared.finding(&format!("slow (over {} ms)", a.slow_ms), i);
                            }
                        }
                        ("n", Some(i)) => shared.note(rest, i),
                        ("p", Some(i)) => {
                            let (loc, msg) = rest.split_once(' ').unwrap_or((rest, ""));
                            let loc = loc.rsplit_once(':').map_or(loc, |(l, _)| l);
                            shared.finding(&format!("panic at {loc}: {}", target::message_class(msg)), i);
                        }
                        ("end", _) => finished = true,
                        ("corpus-changed", _) => {
                            let _ = child.wait();
                            shared.stop.store(true, Ordering::Relaxed);
                            return Err("the corpus changed under the run (a worker read other files than the \
                                        supervisor): input indices would not be reproducible"
                                .into());
                        }
                        _ => {}
                    }
                }
                Ok(Line::Eof) | Err(mpsc::RecvTimeoutError::Disconnected) => break,
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    if let Some((i, since)) = current {
                        if since.elapsed() > a.timeout {
                            let _ = child.kill();
                            shared.finding(&format!("hang (over {} s) in {}", a.timeout.as_secs(), phase.name()), i);
                            next = i + 1;
                            current = None;
                            finished = true;
                            break;
                        }
                    }
                    if shared.stop.load(Ordering::Relaxed) {
                        let _ = child.kill();
                        current = None;
                        finished = true;
                        break;
                    }
                }
            }
        }
        let status = child.wait().ok();
        let err = err_text.join().unwrap_or_default();
        if let Some((i, _)) = current {
            shared.finding(&format!("{} in {}", death_class(&err, status), phase.name()), i);
            next = i + 1;
        } else if !finished && next < to && !shared.stop.load(Ordering::Relaxed) {
            // Died between inputs: blame the next one, so as to move on.
            shared.finding(&death_class(&err, status), next);
            next += 1;
        }
        if next < to && !shared.stop.load(Ordering::Relaxed) {
            shared.tally.lock().unwrap_or_else(|e| e.into_inner()).restarts += 1;
        }
    }
    Ok(())
}

fn run(a: RunArgs) -> Result<ExitCode, String> {
    let (root, corpus) = load_corpus(&a.corpus)?;
    let out = a.out.clone().unwrap_or_else(|| root.join("target").join("fuzz"));
    std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    let registry = Registry::builtin();
    let shared = Arc::new(Shared {
        tally: Mutex::new(Tally::default()),
        done: AtomicU64::new(0),
        stop: AtomicBool::new(false),
        dict: Dictionary::new(&registry),
        corpus,
        seed: a.seed,
        out: out.clone(),
        root: root.clone(),
    });
    eprintln!(
        "rcfsim-fuzz: seed {}, inputs {}..{}, {} job(s), corpus {} files, findings in {}",
        a.seed,
        a.start,
        a.start + a.iters,
        a.jobs,
        shared.corpus.seeds.len(),
        out.display()
    );
    let started = Instant::now();
    let a = Arc::new(a);
    let chunk = a.iters.div_ceil(a.jobs);
    let mut handles = Vec::new();
    for j in 0..a.jobs {
        let from = a.start + j * chunk;
        let to = (from + chunk).min(a.start + a.iters);
        if from >= to {
            continue;
        }
        let (a, shared) = (Arc::clone(&a), Arc::clone(&shared));
        handles.push(std::thread::spawn(move || supervise(&a, &shared, from, to)));
    }
    let mut last = Instant::now();
    let mut last_summary = Instant::now();
    let file = out.join(format!("summary-s{}-{}-{}.md", a.seed, a.start, a.start + a.iters));
    while handles.iter().any(|h| !h.is_finished()) {
        std::thread::sleep(Duration::from_millis(200));
        if a.time > 0 && started.elapsed() > Duration::from_secs(a.time) {
            shared.stop.store(true, Ordering::Relaxed);
        }
        if last.elapsed() > Duration::from_secs(30) {
            last = Instant::now();
            let done = shared.done.load(Ordering::Relaxed);
            let t = shared.tally.lock().unwrap_or_else(|e| e.into_inner());
            eprintln!(
                "  {:>8.0} s: {done} inputs ({:.0}/s), {} finding class(es), {} restart(s)",
                started.elapsed().as_secs_f64(),
                done as f64 / started.elapsed().as_secs_f64(),
                t.findings.len(),
                t.restarts
            );
        }
        if last_summary.elapsed() > Duration::from_secs(300) {
            last_summary = Instant::now();
            let partial = format!("(in progress)\n\n{}", summary(&a, &shared, started.elapsed()));
            let _ = std::fs::write(&file, partial);
        }
    }
    for h in handles {
        h.join().map_err(|_| "a supervisor panicked")??;
    }
    let elapsed = started.elapsed();
    let summary = summary(&a, &shared, elapsed);
    std::fs::write(&file, &summary).map_err(|e| format!("{}: {e}", file.display()))?;
    print!("{summary}");
    eprintln!("summary written to {}", file.display());
    let t = shared.tally.lock().unwrap_or_else(|e| e.into_inner());
    Ok(if t.findings.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn summary(a: &RunArgs, shared: &Shared, elapsed: Duration) -> String {
    use std::fmt::Write as _;
    let t = shared.tally.lock().unwrap_or_else(|e| e.into_inner());
    let done = shared.done.load(Ordering::Relaxed);
    let mut s = String::new();
    let _ = writeln!(s, "# rcfsim-fuzz run\n");
    let _ = writeln!(
        s,
        "- seed {}, inputs {}..{} asked, {done} run, {} job(s), {:.0} s ({:.0} inputs/s)",
        a.seed,
        a.start,
        a.start + a.iters,
        a.jobs,
        elapsed.as_secs_f64(),
        done as f64 / elapsed.as_secs_f64().max(1e-9)
    );
    let _ = writeln!(
        s,
        "- corpus: {} files; simulated: accepted inputs of index multiple of {}, cut to {} steps; \
         stack {} MiB; memory limit {} MiB; hang after {} s; slow after {} ms",
        shared.corpus.seeds.len(),
        a.target.sim_every,
        a.target.sim_steps,
        a.target.stack_mb,
        a.mem_mb,
        a.timeout.as_secs(),
        a.slow_ms
    );
    let _ = writeln!(s, "- worker restarts: {}\n", t.restarts);
    let _ = writeln!(s, "## Where the inputs stopped\n\n| stage | inputs |\n| --- | ---: |");
    for st in Stage::ALL {
        let _ = writeln!(
            s,
            "| {} | {} |",
            st.name(),
            t.stages.get(&st.code()).copied().unwrap_or(0)
        );
    }
    if let Some(x) = t.stages.get(&'x') {
        let _ = writeln!(s, "| panicked | {x} |");
    }
    let _ = writeln!(s, "\n## Findings (panics, deaths, hangs, slow inputs)\n");
    if t.findings.is_empty() {
        let _ = writeln!(s, "none");
    } else {
        let _ = writeln!(s, "| class | inputs | first indices |\n| --- | ---: | --- |");
        for (k, c) in &t.findings {
            let _ = writeln!(s, "| {} | {} | {} |", k.replace('|', "\\|"), c.count, list(&c.examples));
        }
    }
    let _ = writeln!(s, "\n## Notes (error values worth a look)\n");
    if t.notes.is_empty() {
        let _ = writeln!(s, "none");
    } else {
        let mut notes: Vec<_> = t.notes.iter().collect();
        notes.sort_by(|x, y| y.1.count.cmp(&x.1.count).then(x.0.cmp(y.0)));
        let _ = writeln!(s, "| note | inputs | first indices |\n| --- | ---: | --- |");
        for (k, c) in notes.iter().take(60) {
            let _ = writeln!(s, "| {} | {} | {} |", k.replace('|', "\\|"), c.count, list(&c.examples));
        }
    }
    let mut slowest = t.slowest.clone();
    slowest.sort_unstable_by(|x, y| y.cmp(x));
    let _ = writeln!(
        s,
        "\n## Slowest inputs\n\n| index | ms | origin | mutations |\n| ---: | ---: | --- | --- |"
    );
    for (us, i) in slowest.iter().take(10) {
        let input = generate(&shared.corpus, &shared.dict, shared.seed, *i);
        let _ = writeln!(
            s,
            "| {i} | {:.0} | {} | {} |",
            *us as f64 / 1e3,
            shared.corpus.seeds[input.seed].rel.display(),
            input.mutations.join(", ")
        );
    }
    s
}

fn list(v: &[u64]) -> String {
    v.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(", ")
}

fn exec(
    file: &Path,
    as_path: Option<&Path>,
    simulate: bool,
    sim_steps: usize,
    stack_mb: usize,
) -> Result<ExitCode, String> {
    let bytes = std::fs::read(file).map_err(|e| format!("{}: {e}", file.display()))?;
    let text = String::from_utf8_lossy(&bytes).into_owned();
    let path = std::path::absolute(as_path.unwrap_or(file)).map_err(|e| e.to_string())?;
    let settings = Settings { simulate, sim_steps };
    let h = std::thread::Builder::new()
        .name("fuzz".into())
        .stack_size(stack_mb.max(1) << 20)
        .spawn(move || {
            let registry = Registry::builtin();
            let start = Instant::now();
            let o = target::run(&text, &path, &registry, settings);
            (o, start.elapsed())
        })
        .map_err(|e| e.to_string())?;
    match h.join() {
        Ok((o, took)) => {
            let mut out = std::io::stdout().lock();
            let _ = writeln!(out, "{} ({:.1} ms)", o.stage.name(), took.as_secs_f64() * 1e3);
            if !o.message.is_empty() {
                let _ = writeln!(out, "{}", o.message);
            }
            for n in o.notes {
                let _ = writeln!(out, "note: {n}");
            }
            Ok(ExitCode::SUCCESS)
        }
        Err(_) => Ok(ExitCode::from(101)),
    }
}

fn show(corpus: &CorpusArgs, seed: u64, index: u64, output: Option<&Path>) -> Result<ExitCode, String> {
    let (_, corpus) = load_corpus(corpus)?;
    let dict = Dictionary::new(&Registry::builtin());
    let input = generate(&corpus, &dict, seed, index);
    let s = &corpus.seeds[input.seed];
    eprintln!(
        "input {index} of seed {seed}: from {} ({}), mutations: {}",
        s.rel.display(),
        s.path.display(),
        input.mutations.join(", ")
    );
    match output {
        Some(p) => std::fs::write(p, &input.text).map_err(|e| format!("{}: {e}", p.display()))?,
        None => {
            let mut o = std::io::stdout();
            o.write_all(input.text.as_bytes()).map_err(|e| e.to_string())?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

struct Probe {
    file: PathBuf,
    as_path: Option<PathBuf>,
    simulate: bool,
    timeout: Duration,
    slow: Duration,
    mem_mb: u64,
    stack_mb: usize,
    output: Option<PathBuf>,
}

impl Probe {
    /// The class of `text`: `panic at FILE:LINE`, `stack overflow`, `out of
    /// memory`, `slow` (a hang is slow too), or `ok`.
    fn class(&self, text: &str, scratch: &Path) -> Result<String, String> {
        std::fs::write(scratch, text).map_err(|e| format!("{}: {e}", scratch.display()))?;
        let exe = std::env::current_exe().map_err(|e| e.to_string())?;
        let as_path = self.as_path.clone().unwrap_or_else(|| self.file.clone());
        let mut args = vec![
            "exec".to_string(),
            scratch.display().to_string(),
            "--as".into(),
            as_path.display().to_string(),
            "--stack-mb".into(),
            self.stack_mb.to_string(),
        ];
        if self.simulate {
            args.push("--simulate".into());
        }
        let mut child = limited(&exe, &args, self.mem_mb)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| e.to_string())?;
        let mut stderr = child.stderr.take().ok_or("no stderr")?;
        let reader = std::thread::spawn(move || {
            let mut s = Vec::new();
            let _ = stderr.read_to_end(&mut s);
            String::from_utf8_lossy(&s).into_owned()
        });
        let start = Instant::now();
        let status = loop {
            if let Some(s) = child.try_wait().map_err(|e| e.to_string())? {
                break Some(s);
            }
            if start.elapsed() > self.timeout {
                let _ = child.kill();
                let _ = child.wait();
                break None;
            }
            std::thread::sleep(Duration::from_millis(5));
        };
        let took = start.elapsed();
        let err = reader.join().unwrap_or_default();
        Ok(match status {
            None => "slow".into(),
            Some(s) if s.success() => {
                if took >= self.slow {
                    "slow".into()
                } else {
                    "ok".into()
                }
            }
            Some(s) => {
                if let Some(rest) = err.split("panicked at ").nth(1) {
                    let loc = rest.split([':', '\n']).take(2).collect::<Vec<_>>().join(":");
                    format!("panic at {loc}")
                } else {
                    death_class(&err, Some(s))
                }
            }
        })
    }
}

fn minimize(p: Probe) -> Result<ExitCode, String> {
    let bytes = std::fs::read(&p.file).map_err(|e| format!("{}: {e}", p.file.display()))?;
    let text = String::from_utf8_lossy(&bytes).into_owned();
    let scratch = std::env::temp_dir().join(format!("rcfsim-fuzz-min-{}.cir", std::process::id()));
    let class = p.class(&text, &scratch)?;
    if class == "ok" {
        let _ = std::fs::remove_file(&scratch);
        return Err(format!("{}: not a finding (it runs cleanly)", p.file.display()));
    }
    eprintln!("class: {class}");
    let mut tries = 0usize;
    let mut keeps = |cand: &str| -> Result<bool, String> {
        tries += 1;
        Ok(p.class(cand, &scratch)? == class)
    };
    // Lines: remove chunks, halving the chunk size.
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut n = lines.len().div_ceil(2).max(1);
    loop {
        let mut i = 0;
        while i < lines.len() {
            let mut cand = lines.clone();
            cand.drain(i..(i + n).min(lines.len()));
            if !cand.is_empty() && keeps(&(cand.join("\n") + "\n"))? {
                lines = cand;
            } else {
                i += n;
            }
        }
        if n == 1 {
            break;
        }
        n = n.div_ceil(2);
    }
    // Words: within every line, drop words one by one.
    for li in 0..lines.len() {
        let mut words: Vec<String> = lines[li].split_whitespace().map(str::to_string).collect();
        let mut w = 0;
        while w < words.len() && words.len() > 1 {
            let mut cw = words.clone();
            cw.remove(w);
            let mut cand = lines.clone();
            cand[li] = cw.join(" ");
            if keeps(&(cand.join("\n") + "\n"))? {
                words = cw;
                lines = cand;
            } else {
                w += 1;
            }
        }
    }
    let result = lines.join("\n") + "\n";
    let out = p.output.clone().unwrap_or_else(|| p.file.with_extension("min.cir"));
    std::fs::write(&out, &result).map_err(|e| format!("{}: {e}", out.display()))?;
    let _ = std::fs::remove_file(&scratch);
    eprintln!(
        "{} lines, {} bytes after {tries} tries: {}",
        lines.len(),
        result.len(),
        out.display()
    );
    Ok(ExitCode::SUCCESS)
}
