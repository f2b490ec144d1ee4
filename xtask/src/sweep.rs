//! `cargo xtask sweep`: many variants of a scenario, in parallel.
//!
//! The variants are a base scenario (the paper's adaptive case, or `--config FILE`) with fixed
//! changes (`--set PATH=VALUE`), a grid (`--grid PATH=V1,V2,...`: every combination) and seeded
//! draws (`--vary PATH=LO:HI[:log]`: uniform, log-uniform, or whole numbers for a whole-number
//! field; `--n` draws per grid point). Paths are the scenario file's dotted keys
//! ([`ScenarioConfig::with_value`]).

use anyhow::{Context, Result, anyhow, bail};
use hri_scenarios::{Noise, Scenario, ScenarioConfig, paper_adaptive_config, sweep};
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

/// The command line of `cargo xtask sweep`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Random draws (of every `--vary`) per grid point [default: 1000 without `--grid`, 1 with].
    #[arg(long)]
    pub n: Option<usize>,
    /// Final time of each variant (s) [default: 20 for the paper's case, the file's own with
    /// `--config`].
    #[arg(long = "t-final", allow_negative_numbers = true)]
    pub t_final: Option<f64>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Seed of the draws.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Results CSV.
    #[arg(long, default_value = "target/reproduce/sweep.csv")]
    pub out: PathBuf,
    /// Base scenario file (default: the paper's adaptive case).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// `PATH=VALUE`: a change to the base for every variant (VALUE in TOML syntax; a bare word
    /// is a string). Repeatable.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// `PATH=LO:HI`: a number drawn uniformly in [LO, HI] for each variant (`LO:HI:log`:
    /// log-uniform; a whole-number field gets whole numbers). Repeatable.
    #[arg(long = "vary", value_name = "PATH=LO:HI[:log]")]
    pub vary: Vec<String>,
    /// `PATH=V1,V2,...`: the values to combine with every other grid's. Repeatable.
    #[arg(long = "grid", value_name = "PATH=V1,V2,...")]
    pub grid: Vec<String>,
}

impl Args {
    /// The paper's adaptive case, the defaults of the command line.
    #[doc(hidden)]
    pub fn paper(n: usize, t_final: f64) -> Self {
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
        }
    }
}

/// What changes from one variant to the next.
#[derive(Debug, Clone, PartialEq)]
#[doc(hidden)]
pub enum Dim {
    /// Drawn in `[lo, hi]` on the given scale.
    Vary {
        path: String,
        lo: f64,
        hi: f64,
        scale: Scale,
    },
    /// Each of these values, combined with every other grid's.
    Grid {
        path: String,
        values: Vec<toml::Value>,
    },
}

/// How a `--vary` value is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
#[doc(hidden)]
pub enum Scale {
    /// Uniform in `[lo, hi]`.
    Linear,
    /// Log-uniform in `[lo, hi]` (`LO:HI:log`, `lo > 0`): every decade equally likely.
    Log,
    /// A whole number, uniform over those in `[lo, hi]`: for a field that holds one (a node
    /// count), found from the base scenario's value.
    Whole,
}

impl Dim {
    fn path(&self) -> &str {
        match self {
            Dim::Vary { path, .. } | Dim::Grid { path, .. } => path,
        }
    }
}

/// Without `--vary` and `--grid`, the paper's case varies its learning rate, cost weights, the
/// human's gain scale and `κ_e`, each uniformly over a range around the paper's value.
const DEFAULT_VARY: [(&str, f64, f64); 5] = [
    ("outer.mode.eta", 0.05, 0.95),
    ("outer.mode.r1", 0.2, 2.2),
    ("outer.mode.r2", 0.0, 10.0),
    ("human.gains.gain_scale", 0.5, 2.5),
    ("inner.kappa_e_m", 0.7, 2.7),
];

/// The most variants one sweep builds (their configurations are held in memory, ~2 KB each).
const MAX_VARIANTS: usize = 1_000_000;

/// `PATH=REST`, with the option's name for the error.
fn split_assignment<'a>(option: &str, text: &'a str) -> Result<(&'a str, &'a str)> {
    match text.split_once('=') {
        Some((p, v)) if !p.trim().is_empty() && !v.trim().is_empty() => Ok((p.trim(), v.trim())),
        _ => bail!("{option} `{text}`: expected PATH=VALUE, e.g. inner.kappa_e_m=1.2"),
    }
}

/// A value in TOML syntax (`1.5`, `[1, 2]`, `"barrier"`), or a bare word as a string.
fn parse_value(option: &str, path: &str, text: &str) -> Result<toml::Value> {
    let parsed = format!("v = {text}")
        .parse::<toml::Table>()
        .ok()
        .and_then(|mut t| t.remove("v"));
    match parsed {
        Some(v) => Ok(v),
        None if !text.is_empty()
            && text
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') =>
        {
            Ok(toml::Value::String(text.into()))
        }
        None => bail!("{option} {path}=`{text}`: not a TOML value"),
    }
}

/// `V1,V2,...` split at the commas outside brackets and quotes (`[0.2, 0.3],0.4` is two values).
fn split_top_level(list: &str) -> Vec<&str> {
    let (mut parts, mut depth, mut quoted, mut start) = (Vec::new(), 0i32, false, 0);
    for (i, c) in list.char_indices() {
        match c {
            '"' => quoted = !quoted,
            '[' | '{' if !quoted => depth += 1,
            ']' | '}' if !quoted => depth -= 1,
            ',' if !quoted && depth == 0 => {
                parts.push(&list[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    parts.push(&list[start..]);
    parts
}

fn parse_number(option: &str, path: &str, text: &str) -> Result<f64> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => bail!("{option} {path}: `{text}` is not a finite number"),
    }
}

/// The dimensions of the sweep from the command line (the default variation when none is given).
fn dims(args: &Args) -> Result<Vec<Dim>> {
    let mut dims = Vec::new();
    for text in &args.grid {
        let (path, list) = split_assignment("--grid", text)?;
        let values = split_top_level(list)
            .into_iter()
            .map(|v| parse_value("--grid", path, v.trim()))
            .collect::<Result<Vec<_>>>()?;
        dims.push(Dim::Grid {
            path: path.into(),
            values,
        });
    }
    for text in &args.vary {
        let (path, range) = split_assignment("--vary", text)?;
        let parts: Vec<&str> = range.split(':').collect();
        let (lo, hi, scale) = match parts[..] {
            [lo, hi] => (lo, hi, Scale::Linear),
            [lo, hi, "log"] => (lo, hi, Scale::Log),
            _ => bail!("--vary {path}=`{range}`: expected LO:HI or LO:HI:log, e.g. 0.1:0.9"),
        };
        let (lo, hi) = (
            parse_number("--vary", path, lo)?,
            parse_number("--vary", path, hi)?,
        );
        if !(lo <= hi) {
            bail!("--vary {path}={range}: LO must not exceed HI");
        }
        if scale == Scale::Log && !(lo > 0.0) {
            bail!("--vary {path}={range}: a log scale needs LO > 0");
        }
        dims.push(Dim::Vary {
            path: path.into(),
            lo,
            hi,
            scale,
        });
    }
    if let Some(d) = dims
        .iter()
        .enumerate()
        .find(|(i, d)| dims[..*i].iter().any(|e| e.path() == d.path()))
    {
        bail!(
            "`{}` is given twice in --grid/--vary: give each path once",
            d.1.path()
        );
    }
    if dims.is_empty() {
        if args.config.is_some() {
            bail!(
                "--config without --vary or --grid: say what varies (the default variation is \
                 of the paper's adaptive case)"
            );
        }
        dims = DEFAULT_VARY
            .iter()
            .map(|&(p, lo, hi)| Dim::Vary {
                path: p.into(),
                lo,
                hi,
                scale: Scale::Linear,
            })
            .collect();
    }
    Ok(dims)
}

/// The base scenario: the file or the paper's case, `--t-final`, then every `--set`.
fn base(args: &Args, dims: &[Dim]) -> Result<ScenarioConfig> {
    let mut c = match &args.config {
        Some(p) => crate::reproduce::load(p)?,
        None => paper_adaptive_config(),
    };
    if let Some(t) = args.t_final.or(args.config.is_none().then_some(20.0)) {
        c.time.t_final_s = t;
        // The metrics "after settling" need a settle time below the final time: a short run
        // keeps its second half, and says so.
        if t.is_finite() && t > 0.0 && c.time.settle_time_s >= t {
            c.time.settle_time_s = 0.5 * t;
            println!(
                "note: time.settle_time_s lowered to {} s, below --t-final",
                0.5 * t
            );
        }
    }
    for (path, value) in parse_sets(&args.set)? {
        if dims.iter().any(|d| d.path() == path) {
            bail!("--set {path}: also varied (--grid/--vary); give it once");
        }
        c = c
            .with_value(&path, value)
            .map_err(|e| anyhow!("--set: {e}"))?;
    }
    Ok(c)
}

/// Every `--set PATH=VALUE`, parsed: `(path, value)` in order.
pub(crate) fn parse_sets(set: &[String]) -> Result<Vec<(String, toml::Value)>> {
    set.iter()
        .map(|text| {
            let (path, v) = split_assignment("--set", text)?;
            Ok((path.to_string(), parse_value("--set", path, v)?))
        })
        .collect()
}

/// Every variant's values, one per dimension: the grid's combinations (the last grid fastest),
/// each with `draws` seeded uniform draws of the `--vary` dimensions.
fn points(dims: &[Dim], draws: usize, seed: u64) -> Vec<Vec<toml::Value>> {
    let mut combos: Vec<Vec<toml::Value>> = vec![vec![]];
    for d in dims {
        if let Dim::Grid { values, .. } = d {
            combos = combos
                .into_iter()
                .flat_map(|c| {
                    values.iter().map(move |v| {
                        let mut c = c.clone();
                        c.push(v.clone());
                        c
                    })
                })
                .collect();
        }
    }
    let mut rng = Noise::new(seed);
    let mut out = Vec::with_capacity(combos.len() * draws);
    for combo in combos {
        for _ in 0..draws {
            let mut grid = combo.iter();
            out.push(
                dims.iter()
                    .map(|d| match d {
                        Dim::Grid { .. } => grid.next().cloned().unwrap_or(toml::Value::Float(0.0)),
                        Dim::Vary { lo, hi, scale, .. } => draw(*lo, *hi, *scale, &mut rng),
                    })
                    .collect(),
            );
        }
    }
    out
}

/// One draw in `[lo, hi]` on `scale`.
fn draw(lo: f64, hi: f64, scale: Scale, rng: &mut Noise) -> toml::Value {
    // `uniform` is in (0, 1]: 1 − u is in [0, 1).
    let u = 1.0 - rng.uniform();
    match scale {
        Scale::Linear => toml::Value::Float(lo + (hi - lo) * u),
        Scale::Log => toml::Value::Float((lo.ln() + (hi.ln() - lo.ln()) * u).exp().clamp(lo, hi)),
        Scale::Whole => {
            // Checked in `variants`: a whole number lies in [lo, hi], and both ends fit in i64.
            let (a, b) = (lo.ceil() as i64, hi.floor() as i64);
            let k = a.saturating_add((u * (b - a + 1) as f64) as i64);
            toml::Value::Integer(k.min(b))
        }
    }
}

/// A sweep: its dimensions, every variant's configuration, and the values (one per dimension)
/// each variant took.
#[doc(hidden)]
pub type Variants = (Vec<Dim>, Vec<ScenarioConfig>, Vec<Vec<toml::Value>>);

/// The variants of the command line.
#[doc(hidden)]
pub fn variants(args: &Args) -> Result<Variants> {
    let mut dims = dims(args)?;
    let has_grid = dims.iter().any(|d| matches!(d, Dim::Grid { .. }));
    let has_vary = dims.iter().any(|d| matches!(d, Dim::Vary { .. }));
    if has_grid && !has_vary && args.n.is_some() {
        bail!("--n with --grid and no --vary: the grid alone sets the number of variants");
    }
    let draws = args.n.unwrap_or(if has_grid { 1 } else { 1000 });
    if draws == 0 {
        bail!("--n 0: a sweep needs at least one variant");
    }
    // Every variant's configuration is built before the runs: refuse a count that would not
    // fit in memory (~2 KB each) before building any.
    let count = dims
        .iter()
        .filter_map(|d| match d {
            Dim::Grid { values, .. } => Some(values.len()),
            Dim::Vary { .. } => None,
        })
        .try_fold(draws, usize::checked_mul);
    match count {
        Some(c) if c <= MAX_VARIANTS => {}
        _ => bail!(
            "{} variants (the grids' combinations times --n {draws}): at most {MAX_VARIANTS} in one sweep",
            count.map_or("too many".to_string(), |c| c.to_string())
        ),
    }
    let base = base(args, &dims)?;
    // A field that holds a whole number (a node count) gets whole-number draws.
    for d in &mut dims {
        if let Dim::Vary {
            path,
            lo,
            hi,
            scale,
        } = d
        {
            if let Some(toml::Value::Integer(_)) = base.value_at(path) {
                if *scale == Scale::Log {
                    bail!("--vary {path}: a whole-number field takes LO:HI, not a log scale");
                }
                if !(lo.ceil() <= hi.floor() && hi.abs() < 9e15 && lo.abs() < 9e15) {
                    bail!(
                        "--vary {path}={lo}:{hi}: no whole number in the range (`{path}` holds one)"
                    );
                }
                *scale = Scale::Whole;
            }
        }
    }
    let pts = points(&dims, draws, args.seed);
    let configs = pts
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let mut c = base.clone();
            c.name = format!("variant-{i:05}");
            for (d, v) in dims.iter().zip(p) {
                c = c
                    .with_value(d.path(), v.clone())
                    .map_err(|e| anyhow!("variant {i}: {e}"))?;
            }
            Ok(c)
        })
        .collect::<Result<Vec<_>>>()?;
    Ok((dims, configs, pts))
}

/// A value for a CSV cell: numbers as they are, strings bare, anything else in TOML syntax
/// (commas replaced, so that the row keeps its columns).
fn cell(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.replace(',', ";"),
        v => v.to_string().replace(',', ";"),
    }
}

/// The completed variant with the least interaction effort C (the paper's criterion): its C and
/// its position in `results`.
#[doc(hidden)]
pub fn least_cost(results: &[sweep::SweepResult]) -> Option<(f64, usize)> {
    results
        .iter()
        .enumerate()
        .filter(|(_, r)| r.invalid.is_none() && r.failure.is_none())
        .filter_map(|(i, r)| r.metrics.map(|m| (m.cost_c_n2s, i)))
        .filter(|(c, _)| c.is_finite())
        .min_by(|a, b| a.0.total_cmp(&b.0))
}

/// The figures of merit as `(column, value)` pairs: the fields of [`hri_scenarios::Metrics`]
/// (through serde, so a new field becomes a new column), the per-axis arrays as one column per
/// axis (`min_b_r1`, `min_b_r2`), a NaN figure (a settled figure of a run that ended before its
/// settle time) as NaN.
fn metric_columns(m: &hri_scenarios::Metrics) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    let Ok(serde_json::Value::Object(fields)) = serde_json::to_value(m) else {
        return out;
    };
    let num = |v: &serde_json::Value| v.as_f64().unwrap_or(f64::NAN);
    for (name, v) in fields {
        match v {
            serde_json::Value::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    out.push((format!("{name}{}", i + 1), num(x)));
                }
            }
            v => out.push((name, num(&v))),
        }
    }
    out
}

/// Run the sweep and write one CSV row per variant.
pub fn run(args: &Args) -> Result<()> {
    if args.threads == Some(0) {
        bail!("--threads 0: give at least one worker thread (or omit it for all cores)");
    }
    let (dims, configs, values) = variants(args)?;
    let n = configs.len();
    // A sweep in which no variant is valid (a bad --t-final or --set, a base file out of range)
    // is one clear error before anything runs, not n invalid rows. Variants are checked until
    // the first valid one, so this costs one check in the usual case; a variant whose own values
    // are out of range is a row with the reason.
    if !configs.iter().any(|c| Scenario::new(c.clone()).is_ok()) {
        let e = Scenario::new(configs[0].clone())
            .err()
            .map_or_else(String::new, |e| hri_config::chain(&e));
        // What the user gave for every variant (the error itself names the field).
        let mut given: Vec<String> = args
            .config
            .iter()
            .map(|p| format!("--config {}", p.display()))
            .collect();
        given.extend(args.t_final.map(|t| format!("--t-final {t}")));
        given.extend(args.set.iter().map(|s| format!("--set {s}")));
        given.extend(args.grid.iter().map(|s| format!("--grid {s}")));
        given.extend(args.vary.iter().map(|s| format!("--vary {s}")));
        if given.is_empty() {
            given.push("the paper's case".into());
        }
        bail!(
            "every variant is invalid ({}); the first: {e}",
            given.join(", ")
        );
    }
    // And the output is created before the runs, so that a path that cannot be written fails
    // at once instead of after the whole sweep.
    let (outputs, out_name) = crate::begin_single(&args.out)?;
    let pool = {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(t) = args.threads {
            b = b.num_threads(t);
        }
        b.build().context("building the thread pool")?
    };
    let varied: Vec<String> = dims
        .iter()
        .map(|d| match d {
            Dim::Vary {
                path,
                lo,
                hi,
                scale,
            } => format!(
                "{path} in [{lo}, {hi}]{}",
                match scale {
                    Scale::Linear => "",
                    Scale::Log => " (log-uniform)",
                    Scale::Whole => " (whole numbers)",
                }
            ),
            Dim::Grid { path, values } => format!("{path} over {} values", values.len()),
        })
        .collect();
    println!("{n} variants: {}", varied.join(", "));
    let bar = crate::progress(n);
    let start = Instant::now();
    let results = pool.install(|| sweep::run_many(&configs, || bar.inc(1)));
    let wall = start.elapsed().as_secs_f64();
    bar.finish();
    let completed = results
        .iter()
        .filter(|r| r.invalid.is_none() && r.failure.is_none())
        .count();
    let sim: f64 = results.iter().map(|r| r.sim_wall_s).sum();
    println!(
        "{n} variants of {} s on {} thread{}: {wall:.2} s wall ({:.1} runs/s), {completed} completed; \
         summed integration time {sim:.2} s (parallel efficiency {:.2})",
        configs[0].time.t_final_s,
        pool.current_num_threads(),
        if pool.current_num_threads() == 1 {
            ""
        } else {
            "s"
        },
        n as f64 / wall,
        sim / wall / pool.current_num_threads() as f64
    );
    let invalid = results.iter().filter(|r| r.invalid.is_some()).count();
    let stopped = results.iter().filter(|r| r.failure.is_some()).count();
    if invalid + stopped > 0 {
        let first = results
            .iter()
            .find_map(|r| {
                r.invalid
                    .clone()
                    .or_else(|| r.failure.as_ref().map(|f| f.message.clone()))
                    .map(|m| format!("{}: {m}", r.name))
            })
            .unwrap_or_default();
        println!("{invalid} invalid, {stopped} stopped early (first: {first})");
    }
    let out = &args.out;
    let paths: Vec<&str> = dims.iter().map(Dim::path).collect();
    // Every figure of merit, in the order of `Metrics`' fields as serde names them (the arrays
    // per axis: `final_b_r1`, `final_b_r2`).
    let names = results
        .iter()
        .find_map(|r| r.metrics)
        .map(|m| metric_columns(&m).into_iter().map(|(n, _)| n).collect())
        .unwrap_or_else(Vec::new);
    let table = |f: &mut dyn Write| -> std::io::Result<()> {
        writeln!(
            f,
            "index,name,{},completed,{},error",
            paths.join(","),
            names.join(",")
        )?;
        for (r, vals) in results.iter().zip(&values) {
            let err = r
                .invalid
                .clone()
                .or_else(|| r.failure.as_ref().map(|f| f.message.clone()))
                .unwrap_or_default()
                .replace(',', ";");
            let vals: Vec<String> = vals.iter().map(cell).collect();
            let figures: Vec<String> = match &r.metrics {
                Some(m) => metric_columns(m)
                    .into_iter()
                    .map(|(_, v)| v.to_string())
                    .collect(),
                None => vec!["NaN".to_string(); names.len()],
            };
            writeln!(
                f,
                "{},{},{},{},{},{err}",
                r.index,
                r.name,
                vals.join(","),
                r.invalid.is_none() && r.failure.is_none(),
                figures.join(","),
            )?;
        }
        Ok(())
    };
    outputs.write(&out_name, table)?;
    outputs.finish("xtask sweep", crate::VERSION)?;
    println!("wrote {}", out.display());
    if let Some((c, i)) = least_cost(&results) {
        let (r, v) = (&results[i], &values[i]);
        let at: Vec<String> = paths
            .iter()
            .zip(v)
            .map(|(p, v)| format!("{p} = {}", cell(v)))
            .collect();
        println!(
            "least C among the completed: {} (C = {c:.1} N²·s) at {}",
            r.name,
            at.join(", ")
        );
    }
    if completed == 0 {
        bail!("no variant completed (see {})", out.display());
    }
    Ok(())
}
