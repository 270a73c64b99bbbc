//! The `rcfsim` command line (see `../shared/CONTRACT.md` and `docs/cli.md`)
//! over the built-in component library; `rcfsim::cli::main_with` runs the
//! same command line over a registry extended by a user's crate.

use std::process::ExitCode;

fn main() -> ExitCode {
    rcfsim::cli::main_with(rcfsim::lib::Registry::builtin())
}
