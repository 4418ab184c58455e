//! The `bitbounce` binary: parses the command line, hands it to the
//! library's commands, and turns their outcome into an exit code (0 success,
//! 2 bad input, 1 failure while running).

use bitbounce::commands;
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "bitbounce", version, about = "Drill-string axial vibration: bit bounce, hook load and WOB")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Time-domain run: writes an HDF5 file and prints a summary.
    Run {
        /// Config file (TOML).
        config: PathBuf,
        /// Output file; default: the config's name with .h5, in the current directory.
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Override a config key: --set bit.rpm=100 --set "string.sections.0.length=8000 ft".
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
        /// No progress bar and no summary.
        #[arg(short, long)]
        quiet: bool,
    },
    /// Validates a config and prints derived quantities and warnings.
    Check {
        config: PathBuf,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
        /// Machine-readable output.
        #[arg(long)]
        json: bool,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run { config, output, overrides, quiet } => commands::run::run(&config, output, &overrides, quiet),
        Command::Check { config, overrides, json } => commands::check::check(&config, &overrides, json),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => {
            eprintln!("error: {}", failure.message());
            ExitCode::from(failure.exit_code())
        }
    }
}
