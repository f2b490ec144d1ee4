//! Project automation. `cargo xtask <command>` (the binary is `src/main.rs`, which calls
//! [`main`]).
//!
//! * `reproduce` — the paper's Section 4 study: runs, table, CSV, `summary.json`, figures.
//! * `sensitivity` — C and the adaptive/fixed ratio under each unstated choice of the paper.
//! * `robustness` — seeded fault scenarios around the paper's adaptive case.
//! * `sweep` — many variants of a scenario in parallel, results as CSV; a shard of them for a
//!   cluster's job array, and `sweep merge` to join the shards.
//! * `bench` — the criterion benchmarks and a summary of their medians.
//! * `verify` — a finished run's files checked against its manifest.
//! * `fuzz` — the libFuzzer targets (nightly, cargo-fuzz) for a time each.
//! * `install-c` — the C library installed under a prefix (header, static and shared library
//!   with its SONAME, pkg-config and CMake files).
//!
//! Every command writes its files whole or not at all, under a lock, with a manifest written
//! last ([`hri_output`]; docs/robustness.md, "Outputs that survive interruption").

mod arm_study;

/// The manifest of a study's output directory ([`hri_output::Manifest`]), written last.
pub const MANIFEST: &str = "manifest.json";

mod bench;
mod browser;
mod fuzz;
mod install_c;
mod measured_force;
mod pinocchio;
mod plot;

mod pose_study;
mod replay;
pub mod reproduce;
mod robustness;
mod sensitivity;
mod study;
pub mod sweep;

use anyhow::Result;
use clap::{Parser, Subcommand};
use hri_output::RunOutputs;
use std::path::{Path, PathBuf};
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
        /// Instead: the chain's RNEA, CRBA, ABA and tool Jacobian beside Pinocchio's C++ on the
        /// Panda, in one run (needs `pip install pin cmeel-eigen==3.4.1`; says so otherwise).
        #[arg(long)]
        against_pinocchio: bool,
        /// With --against-pinocchio: random states per run.
        #[arg(long, default_value_t = 200_000, requires = "against_pinocchio")]
        states: usize,
        /// With --against-pinocchio: rounds of both sides in turn.
        #[arg(long, default_value_t = 2, requires = "against_pinocchio")]
        rounds: usize,
    },
    /// Many variants of a scenario in parallel (rayon), with a progress bar: a grid
    /// (`--grid`), seeded draws (`--vary`) and fixed changes (`--set`) of any of its values.
    Sweep(sweep::Command),
    /// Run the fuzz targets (scenario TOML, the supervised controller step, URDF) for a time
    /// each; inputs that break a property are kept in crates/hri-fuzz/regressions (needs a
    /// nightly toolchain and cargo-fuzz).
    Fuzz {
        /// Seconds per target.
        #[arg(long, default_value_t = 30)]
        seconds: u64,
        /// Only this target.
        #[arg(long)]
        target: Option<String>,
    },
    /// Build the C library (crates/hri-c) in release and install it under a prefix: include/hri.h,
    /// lib/libhri.a, lib/libhri.so.X.Y.Z with its SONAME link, lib/pkgconfig/hri.pc and
    /// lib/cmake/hri (find_package(hri): hri::hri, hri::hri_static).
    InstallC {
        /// The prefix (created if absent), e.g. /usr/local or $HOME/.local.
        #[arg(long)]
        prefix: PathBuf,
    },
    /// Check a finished run's files against its manifest (sizes and SHA-256): exit 2 if the run
    /// did not finish or a file changed since, 1 if the files are whole but hold a run that
    /// stopped at a fault (each named), 0 otherwise.
    Verify {
        /// The output directory.
        dir: PathBuf,
        /// The manifest's name in it (`STEM.manifest.json` for a command that writes one file,
        /// e.g. `sweep.manifest.json`).
        #[arg(long, default_value = MANIFEST)]
        manifest: String,
    },
}

/// Parse the command line and run the command; the process's exit code.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let res: Result<bool> = match cli.command {
        Command::Reproduce(args) => reproduce::run(args),
        Command::Sensitivity { out } => sensitivity::run(&out).map(|()| true),
        Command::Robustness { out } => robustness::run(&out).map(|()| true),
        Command::Bench {
            against_pinocchio: true,
            states,
            rounds,
            ..
        } => pinocchio::run(states, 5, rounds).map(|()| true),
        Command::Bench {
            summary_only,
            filter,
            out,
            ..
        } => bench::run(summary_only, filter, &out).map(|()| true),
        Command::Sweep(cmd) => sweep::main(&cmd).map(|()| true),
        Command::Verify { dir, manifest } => verify(&dir, &manifest),
        Command::Fuzz { seconds, target } => fuzz::run(seconds, target.as_deref()),
        Command::InstallC { prefix } => install_c::run(&prefix).map(|()| true),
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

/// `cargo xtask verify`: the manifest's files, each checked; `Ok(false)` (exit 1) when the
/// files are whole but the run they hold did not complete.
fn verify(dir: &Path, manifest: &str) -> Result<bool> {
    let m = hri_output::verify(dir, manifest)?;
    for f in &m.files {
        println!("ok  {:>10} B  {}  {}", f.bytes, f.sha256, f.name);
    }
    println!(
        "{}: {} files of `{}` ({}), all as written",
        dir.join(manifest).display(),
        m.files.len(),
        m.command.join(" "),
        m.tool
    );
    for what in &m.incomplete {
        eprintln!("incomplete: {what}");
    }
    if !m.incomplete.is_empty() {
        eprintln!(
            "the files are as written, but they hold a run that did not complete ({} part{})",
            m.incomplete.len(),
            if m.incomplete.len() == 1 { "" } else { "s" }
        );
    }
    Ok(m.incomplete.is_empty())
}

/// A progress bar over `n` runs (drawn on stderr; hidden when that is not a terminal).
pub(crate) fn progress(n: impl TryInto<u64>) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(n.try_into().unwrap_or(u64::MAX));
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} runs ({per_sec}, eta {eta})",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

/// The project's version, recorded in every manifest.
pub(crate) const VERSION: &str = env!("CARGO_PKG_VERSION");

/// Start a run whose one output is the file `out`, before its work: the file's directory is
/// created and locked against a second run, the path checked ([`RunOutputs::single`]).
pub(crate) fn begin_single(out: &Path) -> Result<(RunOutputs, String)> {
    begin_single_reading(out, &[])
}

/// [`begin_single`] for a run that reads `inputs`: refused when `out` (or its manifest) is
/// one of them.
pub(crate) fn begin_single_reading(out: &Path, inputs: &[&Path]) -> Result<(RunOutputs, String)> {
    Ok(RunOutputs::single_reading(out, inputs)?)
}

/// Write `text` as the run's one file, atomically, then its manifest (`STEM.manifest.json`).
pub(crate) fn finish_single(outputs: RunOutputs, name: &str, text: &str, tool: &str) -> Result<()> {
    outputs.write(name, |w| w.write_all(text.as_bytes()))?;
    outputs.finish(tool, VERSION)?;
    Ok(())
}
