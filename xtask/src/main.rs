//! Project automation. `cargo xtask <command>`; the alias builds this binary with optimisation.
//!
//! * `reproduce` — the paper's Section 4 study: runs, table, CSV, `summary.json`, figures.
//! * `sensitivity` — C and the adaptive/fixed ratio under each unstated choice of the paper.

mod bench;
mod plot;
mod reproduce;
mod robustness;
mod sensitivity;
mod sweep;

use anyhow::{Context, Result};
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
    /// Run the criterion benchmarks and summarise their medians.
    Bench {
        /// Only summarise the results already in target/criterion.
        #[arg(long)]
        summary_only: bool,
        /// Only benchmarks whose name contains this.
        #[arg(long)]
        filter: Option<String>,
        /// Summary file.
        #[arg(long, default_value = "target/criterion/summary.md")]
        out: PathBuf,
    },
    /// Many variants of a scenario in parallel (rayon), with a progress bar: a grid
    /// (`--grid`), seeded draws (`--vary`) and fixed changes (`--set`) of any of its values.
    Sweep(sweep::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let res: Result<bool> = match cli.command {
        Command::Reproduce(args) => reproduce::run(args),
        Command::Sensitivity { out } => sensitivity::run(&out).map(|()| true),
        Command::Robustness { out } => robustness::run(&out).map(|()| true),
        Command::Bench {
            summary_only,
            filter,
            out,
        } => bench::run(summary_only, filter, &out).map(|()| true),
        Command::Sweep(args) => sweep::run(&args).map(|()| true),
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

/// Check, before the work that fills it, that the output file `out` can be written: create
/// its directory, open it for appending (an existing file keeps its contents until
/// [`write_output`] replaces them; a new one is removed again), so that a path that cannot be
/// written fails at once, not after minutes of runs.
pub(crate) fn ensure_writable(out: &std::path::Path) -> Result<()> {
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let existed = out.exists();
    std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(out)
        .with_context(|| format!("opening {} for writing", out.display()))?;
    if !existed {
        std::fs::remove_file(out).with_context(|| format!("removing {}", out.display()))?;
    }
    Ok(())
}

/// Write `text` to `out` (checked by [`ensure_writable`] before the work).
pub(crate) fn write_output(out: &std::path::Path, text: &str) -> Result<()> {
    std::fs::write(out, text).with_context(|| format!("writing {}", out.display()))
}
