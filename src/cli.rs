//! The `rcfsim` command line as a library function (see
//! `../shared/CONTRACT.md` and `docs/cli.md`): [`main_with`] takes the
//! [`Registry`] of component types, so a crate that adds its own components
//! gets the whole command line with them (`examples/thermistor.rs`).

use crate::output::Format;
use crate::run::{Failure, Overrides};
use clap::{Parser, Subcommand, ValueEnum};
use rcfsim_core::integrate::Method;
use rcfsim_lib::Registry;
use rcfsim_netlist::elaborate::ParamOverride;
use std::ffi::OsString;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "rcfsim",
    version,
    about = "Transient simulation of vehicular power systems in resistive companion form"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// The integration methods, spelt as `.options method=` spells them.
#[derive(Clone, Copy, ValueEnum)]
enum MethodArg {
    /// Backward Euler (also: euler).
    #[value(alias = "euler")]
    Be,
    /// Trapezoidal (also: trapezoidal).
    #[value(alias = "trapezoidal")]
    Trap,
    /// Gear-2 (also: gear, bdf2).
    #[value(aliases = ["gear", "bdf2"])]
    Gear2,
}

#[derive(Subcommand)]
enum Command {
    /// Elaborate DECK and run its analyses (.op, .tran).
    Run {
        /// The netlist.
        deck: PathBuf,
        /// Results file (default: standard output).
        #[arg(short = 'o', long = "output")]
        out: Option<PathBuf>,
        /// Results format.
        #[arg(long, value_enum, default_value = "csv")]
        format: Format,
        /// Integration method (overrides .options method=).
        #[arg(long, value_enum)]
        method: Option<MethodArg>,
        /// Output step, and the fixed step (overrides the .tran TSTEP).
        #[arg(long, value_parser = parse_number)]
        step: Option<f64>,
        /// End time (overrides the .tran TSTOP).
        #[arg(long, value_parser = parse_number)]
        stop: Option<f64>,
        /// Largest internal step (overrides the .tran TMAX; the output step
        /// stays TSTEP).
        #[arg(long, value_parser = parse_number)]
        tmax: Option<f64>,
        /// Override a top-level .param: NAME=VALUE (a number or an
        /// expression of other parameters); repeatable.
        #[arg(short = 'p', long = "param", value_name = "NAME=VALUE", value_parser = parse_param)]
        params: Vec<ParamOverride>,
        /// Where a .step sweep's results table goes (default OUT.results.csv,
        /// or standard output without -o).
        #[arg(long, value_name = "FILE")]
        results: Option<PathBuf>,
        /// Sweep a top-level .param over values, as a .step LIST nested
        /// inside the deck's .step lines: NAME=V1,V2,…; repeatable.
        #[arg(long = "step-param", value_name = "NAME=V1,V2,…", value_parser = parse_step)]
        step_params: Vec<(String, Vec<f64>)>,
        /// Cases of a .step sweep run at once (default: every core).
        #[arg(long, short = 'j', value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
        jobs: Option<u16>,
        /// Print nothing but errors.
        #[arg(long)]
        quiet: bool,
        /// Keep the whole-system energy ledger: a per-component table on
        /// standard error (unless --quiet) and `meta.energy` in JSON.
        #[arg(long)]
        energy: bool,
    },
    /// Parse, elaborate and check DECK; print a summary.
    Check {
        /// The netlist.
        deck: PathBuf,
        /// Override a top-level .param: NAME=VALUE; repeatable.
        #[arg(short = 'p', long = "param", value_name = "NAME=VALUE", value_parser = parse_param)]
        params: Vec<ParamOverride>,
    },
    /// List the registered components, or show one in full.
    Components {
        /// A type name (`resistor`) or SPICE letter (`R`).
        name: Option<String>,
        /// Print the Markdown reference (docs/components.md).
        #[arg(long)]
        markdown: bool,
    },
}

fn parse_number(s: &str) -> Result<f64, String> {
    match rcfsim_netlist::parse_number(s) {
        Some(v) if v > 0.0 && v.is_finite() => Ok(v),
        Some(v) => Err(format!("{v}: expected a positive time")),
        None => Err(format!("'{s}': expected a number such as 1e-6, 10u or 5m")),
    }
}

fn parse_step(s: &str) -> Result<(String, Vec<f64>), String> {
    let (name, list) = s
        .split_once('=')
        .ok_or_else(|| format!("'{s}': expected NAME=V1,V2,… (numbers with SPICE suffixes)"))?;
    let values = list
        .split(',')
        .map(|v| rcfsim_netlist::parse_number(v.trim()).ok_or_else(|| format!("'{v}' in '{s}': expected a number")))
        .collect::<Result<Vec<f64>, String>>()?;
    if name.trim().is_empty() {
        return Err(format!("'{s}': expected a parameter name before '='"));
    }
    Ok((name.trim().to_string(), values))
}

fn parse_param(s: &str) -> Result<ParamOverride, String> {
    ParamOverride::parse(s)
}

fn fail(f: Failure) -> ExitCode {
    eprintln!("error: {}", f.message());
    ExitCode::from(f.code())
}

/// The `rcfsim` command line over `registry`, with the process's arguments.
pub fn main_with(registry: Registry) -> ExitCode {
    run_args(&registry, std::env::args_os())
}

/// The command line over `registry` with `args` (the first is the program
/// name), as a process would run it: the exit code, the results on standard
/// output or the `-o` file, messages on standard error.
pub fn run_args(registry: &Registry, args: impl IntoIterator<Item = impl Into<OsString> + Clone>) -> ExitCode {
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            // Help and version exit 0, usage errors 2 (clap's codes).
            let _ = e.print();
            return ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(2));
        }
    };
    match cli.command {
        Command::Run {
            deck,
            out,
            format,
            method,
            step,
            stop,
            tmax,
            params,
            results,
            step_params,
            jobs,
            quiet,
            energy,
        } => {
            let ov = Overrides {
                method: method.map(|m| match m {
                    MethodArg::Be => Method::BackwardEuler,
                    MethodArg::Trap => Method::Trapezoidal,
                    MethodArg::Gear2 => Method::Gear2,
                }),
                step,
                stop,
                tmax,
                params,
                results,
                jobs: jobs.map(usize::from),
                steps: step_params,
                quiet,
                energy,
                text: None,
            };
            match crate::run::run(&deck, out.as_ref(), format, &ov, registry) {
                Ok(()) => ExitCode::SUCCESS,
                Err(f) => fail(f),
            }
        }
        Command::Check { deck, params } => match crate::run::check(&deck, &params, registry) {
            Ok(s) => {
                print!("{s}");
                ExitCode::SUCCESS
            }
            Err(f) => fail(f),
        },
        Command::Components { name, markdown } => {
            if markdown {
                print!("{}", crate::catalogue::markdown(registry));
                return ExitCode::SUCCESS;
            }
            match name {
                None => print!("{}", crate::catalogue::list(registry)),
                Some(n) => match crate::catalogue::show(registry, &n) {
                    Some(s) => print!("{s}"),
                    None => {
                        let hint = rcfsim_core::suggest::suggest(&n, registry.type_names())
                            .map(|s| format!("; did you mean '{s}'?"))
                            .unwrap_or_default();
                        return fail(Failure::input(format!(
                            "unknown component '{n}'{hint} (see `rcfsim components`)"
                        )));
                    }
                },
            }
            ExitCode::SUCCESS
        }
    }
}
