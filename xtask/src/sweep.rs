//! `cargo xtask sweep`: many variants of a scenario, in parallel, streamed to a CSV table; a shard
//! of them (`--shard I/N`, or a Slurm job array's task); `sweep merge DIR` to join the shards.
//!
//! The sweep itself is [`hri_sweep`]'s: the variants are a base scenario of any study (the
//! paper's adaptive case, or `--config FILE`, planar or an arm in 3-D) with fixed changes (`--set PATH=VALUE`), a grid (`--grid
//! PATH=V1,V2,...`: every combination) and seeded draws (`--vary PATH=LO:HI[:log]`; `--n` draws
//! per grid point). docs/sweeps.md is the user's guide.

use anyhow::{Context, Result, bail};
use hri_arm::ArmScenarioConfig;
use hri_scenarios::StudyConfig;
use hri_scenarios::sweep::Sweepable;
use hri_sweep::{Shard, ShardSet, Summary, SweepInput, SweepSpec, cell};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// `cargo xtask sweep [OPTIONS]` or `cargo xtask sweep merge DIR`.
#[derive(clap::Args, Debug, Clone)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Command {
    /// `merge DIR`: join a directory's shard files into the table.
    #[command(subcommand)]
    pub action: Option<Action>,
    /// The sweep to run.
    #[command(flatten)]
    pub args: Args,
}

/// What `sweep` does besides running one.
#[derive(clap::Subcommand, Debug, Clone)]
pub enum Action {
    /// Join the shard files in DIR (`NAME.shard-I-of-N.csv`) into the table, byte for byte the
    /// unsharded run's. Refuses shards of another sweep, a shard twice, and a shard cut short;
    /// names the missing shards and exits non-zero while any are missing.
    Merge {
        /// The directory of the shard files.
        dir: PathBuf,
        /// The table [default: DIR/NAME.csv].
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// The command line of a sweep.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Random draws (of every `--vary`) per grid point [default: 1000 without `--grid`, 1 with].
    #[arg(long)]
    pub n: Option<u64>,
    /// Final time of each variant (s) [default: 20 for the paper's case, the file's own with
    /// `--config`].
    #[arg(long = "t-final", allow_negative_numbers = true)]
    pub t_final: Option<f64>,
    /// Worker threads (default: the cores this process may use).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Seed of the draws (variant k's draws depend on the seed and k alone).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Results CSV (with `--shard I/N`: the shard's file beside it, `NAME.shard-I-of-N.csv`).
    #[arg(long, default_value = "target/reproduce/sweep.csv")]
    pub out: PathBuf,
    /// Base scenario file, planar or an arm scenario in 3-D (default: the paper's adaptive case).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// `PATH=VALUE`: a change to the base for every variant (VALUE in TOML syntax; a bare word
    /// is a string). A number given for an array of numbers sets every element (`inner.k1=5`
    /// is `inner.k1=[5, 5]`), in --grid and --vary too. Repeatable.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// `PATH=LO:HI`: a number drawn uniformly in [LO, HI] for each variant (`LO:HI:log`:
    /// log-uniform; a whole-number field gets whole numbers). Repeatable.
    #[arg(long = "vary", value_name = "PATH=LO:HI[:log]")]
    pub vary: Vec<String>,
    /// `PATH=V1,V2,...`: the values to combine with every other grid's. Repeatable.
    #[arg(long = "grid", value_name = "PATH=V1,V2,...")]
    pub grid: Vec<String>,
    /// `I/N`: run only shard I of N (the variants k with k mod N = I; I from 0) and write its
    /// file for `sweep merge` [default: from SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT in a
    /// Slurm job array; otherwise the whole sweep].
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
}

impl Args {
    /// The paper's adaptive case, the defaults of the command line.
    #[doc(hidden)]
    pub fn paper(n: u64, t_final: f64) -> Self {
        Self {
            n: Some(n),
            t_final: Some(t_final),
            threads: None,
            seed: 1,
            out: PathBuf::from("target/reproduce/sweep.csv"),
            config: None,
            set: vec![],
            vary: vec![],
            grid: vec![],
            shard: None,
        }
    }
}

/// The sweep of the command line, checked: a planar one (the paper's adaptive case or a planar
/// `--config`).
#[doc(hidden)]
pub fn spec(args: &Args) -> Result<SweepSpec> {
    let base = args
        .config
        .as_deref()
        .map(crate::reproduce::load)
        .transpose()?;
    input(args, base)
}

/// The sweep of `base` (any study's; `None` for the planar study's canonical case) with the
/// command line's changes, checked.
fn input<C: StudyConfig>(args: &Args, base: Option<C>) -> Result<SweepSpec<C>> {
    Ok(SweepInput {
        base,
        base_source: args
            .config
            .as_ref()
            .map(|p| format!("--config {}", p.display())),
        t_final_s: args.t_final,
        set: args.set.clone(),
        grid: args.grid.clone(),
        vary: args.vary.clone(),
        n: args.n,
        seed: args.seed,
    }
    .build()?)
}

/// The shard to run: `--shard`, else a Slurm job array's task, else none (with where it came
/// from, for the log).
fn shard(args: &Args) -> Result<Option<(Shard, String)>> {
    if let Some(text) = &args.shard {
        return Ok(Some((Shard::parse(text)?, "--shard".into())));
    }
    Ok(Shard::from_slurm(|v| std::env::var(v).ok())?.map(|s| {
        let id = std::env::var("SLURM_ARRAY_TASK_ID").unwrap_or_default();
        (s, format!("SLURM_ARRAY_TASK_ID={id}"))
    }))
}

/// `STEM.shard-I-of-N.EXT` beside `out`.
fn shard_path(out: &Path, s: Shard) -> PathBuf {
    let stem = out
        .file_stem()
        .map_or_else(|| "sweep".into(), |s| s.to_string_lossy().into_owned());
    let ext = out
        .extension()
        .map_or_else(|| "csv".into(), |s| s.to_string_lossy().into_owned());
    out.with_file_name(s.file_name(&stem, &ext))
}

/// The peak resident memory of this process (`VmHWM`), where the OS reports it (Linux).
fn peak_memory_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let kb: f64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))?
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()?;
    Some(kb / 1024.0)
}

/// `cargo xtask sweep ...`.
pub fn main(cmd: &Command) -> Result<()> {
    match &cmd.action {
        None => run(&cmd.args),
        Some(Action::Merge { dir, out }) => merge(dir, out.as_deref()),
    }
}

/// Run the sweep (or its shard) and stream one CSV row per variant.
pub fn run(args: &Args) -> Result<()> {
    if args.threads == Some(0) {
        bail!("--threads 0: give at least one worker thread (or omit it for all cores)");
    }
    if let Some(p) = &args.config {
        let text =
            hri_api::read_scenario_file(p).map_err(|e| anyhow::anyhow!(hri_config::chain(&e)))?;
        if hri_api::StudyKind::of(&text).is_arm() {
            let base =
                ArmScenarioConfig::from_file(p).with_context(|| format!("in {}", p.display()))?;
            return run_spec(args, input(args, Some(base))?);
        }
    }
    run_spec(args, spec(args)?)
}

/// Run a checked sweep of any study.
fn run_spec<C: Sweepable>(args: &Args, spec: SweepSpec<C>) -> Result<()> {
    for note in spec.notes() {
        println!("note: {note}");
    }
    let shard = shard(args)?;
    // A sweep in which no variant is valid (a bad --t-final or --set, a base file out of range)
    // is one clear error before anything runs, not n invalid rows.
    spec.first_valid()?;
    // The output is created (and locked) before the runs, so that a path that cannot be written
    // fails at once instead of after the whole sweep.
    let out = match shard {
        Some((s, _)) => shard_path(&args.out, s),
        None => args.out.clone(),
    };
    let inputs: Vec<&Path> = args.config.iter().map(PathBuf::as_path).collect();
    let (outputs, out_name) = crate::begin_single_reading(&out, &inputs)?;
    let pool = {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(t) = args.threads {
            b = b.num_threads(t);
        }
        b.build().context("building the thread pool")?
    };
    let n = spec.len();
    println!("{n} variants: {}", spec.describe());
    let runs = match &shard {
        Some((s, from)) => {
            let m = s.rows(n);
            println!(
                "shard {s} (from {from}): {m} of the {n} variants, k mod {} = {}",
                s.count(),
                s.index()
            );
            m
        }
        None => n,
    };
    let bar = crate::progress(runs);
    let start = Instant::now();
    let mut summary = None;
    outputs.write(&out_name, |w| {
        let s = spec.write_on(Some(&pool), shard.map(|s| s.0), w, &|| bar.inc(1))?;
        summary = Some(s);
        Ok(())
    })?;
    let wall = start.elapsed().as_secs_f64();
    bar.finish();
    let summary = summary.context("the table was not written")?;
    report(&spec, &summary, runs, wall, pool.current_num_threads());
    outputs.finish("xtask sweep", crate::VERSION)?;
    println!("wrote {}", out.display());
    least_cost(&spec, &summary)?;
    if summary.completed == 0 && summary.rows > 0 {
        bail!("no variant completed (see {})", out.display());
    }
    Ok(())
}

/// What a sweep's runs took and gave: the time, the rate, the memory, the invalid and stopped
/// rows.
fn report<C: Sweepable>(
    spec: &SweepSpec<C>,
    summary: &Summary,
    runs: u64,
    wall: f64,
    threads: usize,
) {
    println!(
        "{runs} variants of {} s on {threads} thread{}: {wall:.2} s wall ({:.1} runs/s, {:.2} ms \
         per variant-thread), {} completed; summed integration time {:.2} s (parallel efficiency \
         {:.2}){}",
        spec.base().time().t_final_s,
        if threads == 1 { "" } else { "s" },
        runs as f64 / wall,
        1e3 * wall * threads as f64 / runs as f64,
        summary.completed,
        summary.sim_wall_s,
        summary.sim_wall_s / wall / threads as f64,
        peak_memory_mb().map_or(String::new(), |m| format!("; peak memory {m:.0} MB")),
    );
    if summary.invalid + summary.stopped > 0 {
        println!(
            "{} invalid, {} stopped early (first: {})",
            summary.invalid,
            summary.stopped,
            summary.first_error.as_deref().unwrap_or("")
        );
    }
}

/// The variant of least C among the completed, with its values.
fn least_cost<C: Sweepable>(spec: &SweepSpec<C>, summary: &Summary) -> Result<()> {
    if let Some((c, k)) = summary.least_cost {
        let v = spec.variant(k)?;
        let at: Vec<String> = spec
            .dims()
            .iter()
            .zip(&v.values)
            .map(|(d, v)| format!("{} = {}", d.path(), cell(v)))
            .collect();
        println!(
            "least C among the completed: {} (C = {c:.1} N²·s) at {}",
            v.config.name(),
            at.join(", ")
        );
    }
    Ok(())
}

/// `cargo xtask sweep merge DIR`: check the shards, then write the table and its manifest.
fn merge(dir: &Path, out: Option<&Path>) -> Result<()> {
    let set = ShardSet::scan(dir)?;
    let out = out.map_or_else(
        || dir.join(format!("{}.csv", set.stem())),
        Path::to_path_buf,
    );
    // The shards and their manifests are read: the table (and its manifest) may be none of them.
    let inputs = set.inputs();
    let inputs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    let (outputs, name) = crate::begin_single_reading(&out, &inputs)?;
    let mut rows = 0;
    outputs.write(&name, |w| {
        // A failed merge leaves no table behind (the write is abandoned), its error kept.
        rows = set.write(w).map_err(std::io::Error::other)?;
        Ok(())
    })?;
    outputs.finish("xtask sweep merge", crate::VERSION)?;
    println!(
        "merged {} shards of sweep {} ({rows} variants) into {}",
        set.shards(),
        &set.sweep()[..12],
        out.display()
    );
    Ok(())
}
