//! Project automation. `cargo xtask <command>`; the alias builds this binary with optimisation.
//!
//! * `reproduce` — the paper's Section 4 study: runs, table, CSV, `summary.json`, figures.
//! * `sensitivity` — C and the adaptive/fixed ratio under each unstated choice of the paper.

mod plot;
mod reproduce;
mod robustness;
mod sensitivity;

use anyhow::Result;
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "xtask", about = "hri-impedance project tasks")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Reproduce the paper's fixed-versus-adaptive study (Section 4).
    Reproduce(reproduce::Args),
    /// Sensitivity of C and of the ratio adaptive/fixed to the paper's unstated choices.
    Sensitivity {
        /// Write the markdown table here (also printed).
        #[arg(long, default_value = "target/reproduce/sensitivity.md")]
        out: PathBuf,
    },
    /// Seeded fault scenarios: noise, bias, spikes, saturation, release, stiffening, payload,
    /// controller rates, learning rates, long runs.
    Robustness {
        /// Write the markdown table here (also printed).
        #[arg(long, default_value = "target/reproduce/robustness.md")]
        out: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let res: Result<bool> = match cli.command {
        Command::Reproduce(args) => reproduce::run(args),
        Command::Sensitivity { out } => sensitivity::run(&out).map(|()| true),
        Command::Robustness { out } => robustness::run(&out).map(|()| true),
    };
    match res {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
