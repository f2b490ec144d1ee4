//! What a sweep is: a base scenario, what varies, how many draws, the seed; and variant `k` of it,
//! found from `k` alone.

use crate::SweepError;
use hri_scenarios::{Noise, ScenarioConfig, StudyConfig, toml};
use serde::Serialize;

/// The version of the table's layout, of a shard file's and of the hash's input: a change to
/// any bumps it (3: the `over_limits` column before `error`).
pub const FORMAT: u32 = 3;

/// The project's version, part of every sweep's hash (another version may compute other figures).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// What changes from one variant to the next.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Dim {
    /// Drawn in `[lo, hi]` on the given scale.
    Vary {
        /// The scenario file's dotted path.
        path: String,
        /// The lower end.
        lo: f64,
        /// The upper end.
        hi: f64,
        /// How the draw is spread.
        scale: Scale,
    },
    /// Each of these values, combined with every other grid's.
    Grid {
        /// The scenario file's dotted path.
        path: String,
        /// The values, as TOML values.
        values: Vec<toml::Value>,
    },
}

/// How a [`Dim::Vary`] value is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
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
    /// The dotted path this dimension sets.
    pub fn path(&self) -> &str {
        match self {
            Dim::Vary { path, .. } | Dim::Grid { path, .. } => path,
        }
    }

    /// `PATH=V1,V2,...` (the command line's `--grid`): the values in TOML syntax, a bare word as a
    /// string, split at the commas outside brackets and quotes (`[0.2, 0.3],0.4` is two values).
    pub fn parse_grid(text: &str) -> Result<Self, SweepError> {
        let (path, list) = split_assignment("--grid", text)?;
        let values = split_top_level(list)
            .into_iter()
            .map(|v| parse_value("--grid", path, v.trim()))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Dim::Grid {
            path: path.into(),
            values,
        })
    }

    /// `PATH=LO:HI` or `PATH=LO:HI:log` (the command line's `--vary`).
    pub fn parse_vary(text: &str) -> Result<Self, SweepError> {
        let (path, range) = split_assignment("--vary", text)?;
        let parts: Vec<&str> = range.split(':').collect();
        let (lo, hi, scale) = match parts[..] {
            [lo, hi] => (lo, hi, Scale::Linear),
            [lo, hi, "log"] => (lo, hi, Scale::Log),
            _ => {
                return Err(SweepError::VaryForm {
                    path: path.into(),
                    range: range.into(),
                });
            }
        };
        let (lo, hi) = (parse_number(path, lo)?, parse_number(path, hi)?);
        let range_error = |problem| SweepError::Range {
            path: path.into(),
            lo,
            hi,
            problem,
        };
        if !(lo <= hi) {
            return Err(range_error("LO must not exceed HI"));
        }
        if scale == Scale::Log && !(lo > 0.0) {
            return Err(range_error("a log scale needs LO > 0"));
        }
        Ok(Dim::Vary {
            path: path.into(),
            lo,
            hi,
            scale,
        })
    }
}

/// `PATH=VALUE` (the command line's `--set`): the path and the value (TOML syntax, a bare word is
/// a string).
pub fn parse_set(text: &str) -> Result<(String, toml::Value), SweepError> {
    let (path, v) = split_assignment("--set", text)?;
    Ok((path.to_string(), parse_value("--set", path, v)?))
}

/// `PATH=REST`, with the option's name for the error.
fn split_assignment<'a>(
    option: &'static str,
    text: &'a str,
) -> Result<(&'a str, &'a str), SweepError> {
    match text.split_once('=') {
        Some((p, v)) if !p.trim().is_empty() && !v.trim().is_empty() => Ok((p.trim(), v.trim())),
        _ => Err(SweepError::Assignment {
            option,
            text: text.into(),
        }),
    }
}

/// A value in TOML syntax (`1.5`, `[1, 2]`, `"barrier"`), or a bare word as a string.
fn parse_value(option: &'static str, path: &str, text: &str) -> Result<toml::Value, SweepError> {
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
        None => Err(SweepError::NotAValue {
            option,
            path: path.into(),
            text: text.into(),
        }),
    }
}

/// `V1,V2,...` split at the commas outside brackets and quotes.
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

fn parse_number(path: &str, text: &str) -> Result<f64, SweepError> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(SweepError::NotANumber {
            path: path.into(),
            text: text.into(),
        }),
    }
}

/// Without a base scenario and without anything to vary, the paper's adaptive case varies its
/// learning rate, cost weights, the human's gain scale and `κ_e`, each uniformly over a range
/// around the paper's value.
pub const DEFAULT_VARY: [(&str, f64, f64); 5] = [
    ("outer.mode.eta", 0.05, 0.95),
    ("outer.mode.r1", 0.2, 2.2),
    ("outer.mode.r2", 0.0, 10.0),
    ("human.gains.gain_scale", 0.5, 2.5),
    ("inner.kappa_e_m", 0.7, 2.7),
];

/// The final time of the paper's case in a sweep unless one is given (s): a fifth of the paper's
/// 100 s run, which keeps a sweep of 1000 variants to about a minute on two cores.
pub const PAPER_SWEEP_T_FINAL_S: f64 = 20.0;

/// A sweep as its user describes it: the command line's options, or the Python package's
/// arguments, in the same syntax.
///
/// `C` is the configuration of the study swept: the planar study's by default, or any other
/// ([`StudyConfig`], e.g. `hri_arm::ArmScenarioConfig`).
#[derive(Debug, Clone, PartialEq)]
pub struct SweepInput<C = ScenarioConfig> {
    /// The base scenario; `None` for the study's canonical one ([`StudyConfig::canonical`],
    /// the paper's adaptive case for the planar study: final time [`PAPER_SWEEP_T_FINAL_S`]
    /// unless `t_final_s` is given, and [`DEFAULT_VARY`] when nothing else varies). A study
    /// without a canonical scenario (an arm's) needs one.
    pub base: Option<C>,
    /// Where the base came from, for messages (`--config FILE`); `None` for the paper's case.
    pub base_source: Option<String>,
    /// The final time of every variant (s); `None` keeps the base's.
    pub t_final_s: Option<f64>,
    /// `PATH=VALUE` changes to the base for every variant, in order.
    pub set: Vec<String>,
    /// `PATH=V1,V2,...`: the grids, combined (the last fastest).
    pub grid: Vec<String>,
    /// `PATH=LO:HI[:log]`: the draws, in this order from each variant's own generator.
    pub vary: Vec<String>,
    /// Draws per grid point; `None` for 1 with a grid, 1000 without.
    pub n: Option<u64>,
    /// The seed of the draws.
    pub seed: u64,
}

/// A validated sweep: every variant's configuration is found from its index alone
/// ([`SweepSpec::variant`]), so that nothing is built ahead and any subset of the variants (a
/// shard, a chunk of a Dask task) is the same as in the whole sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec<C = ScenarioConfig> {
    base: C,
    dims: Vec<Dim>,
    draws: u64,
    seed: u64,
    len: u64,
    notes: Vec<String>,
    input: SweepInput<C>,
    hash: String,
}

/// The planar study's empty input: the paper's adaptive case, varied by [`DEFAULT_VARY`].
impl Default for SweepInput<ScenarioConfig> {
    fn default() -> Self {
        Self::empty(None)
    }
}

impl<C> SweepInput<C> {
    /// The input of a sweep of `base` (any study's) with nothing else given yet: fill in what
    /// varies (`SweepInput { vary: ..., ..SweepInput::of(base) }`).
    pub fn of(base: C) -> Self {
        Self::empty(Some(base))
    }

    /// The same arguments with another base (of another study's configuration, or none).
    pub fn with_base<D>(self, base: Option<D>) -> SweepInput<D> {
        SweepInput {
            base,
            base_source: self.base_source,
            t_final_s: self.t_final_s,
            set: self.set,
            grid: self.grid,
            vary: self.vary,
            n: self.n,
            seed: self.seed,
        }
    }

    fn empty(base: Option<C>) -> Self {
        Self {
            base,
            base_source: None,
            t_final_s: None,
            set: Vec::new(),
            grid: Vec::new(),
            vary: Vec::new(),
            n: None,
            seed: 0,
        }
    }
}

/// A dimension tried on the base: every grid value and both ends of every range are set on it,
/// so that building a variant cannot fail later; a field that holds a whole number (a node
/// count) gets whole-number draws.
fn check_on_base<C: StudyConfig>(d: &mut Dim, base: &C) -> Result<(), SweepError> {
    match d {
        Dim::Vary {
            path,
            lo,
            hi,
            scale,
        } => {
            check_drawable(path, base)?;
            if let Some(toml::Value::Integer(_)) = base.value_at(path) {
                *scale = whole_scale(path, *lo, *hi, *scale)?;
            }
            for end in [*lo, *hi] {
                let v = draw_at(end, *lo, *hi, *scale);
                base.with_value(path, v)
                    .map_err(|source| SweepError::Override {
                        option: "--vary",
                        source,
                    })?;
            }
        }
        Dim::Grid { path, values } => {
            for v in values.iter() {
                base.with_value(path, v.clone())
                    .map_err(|source| SweepError::Override {
                        option: "--grid",
                        source,
                    })?;
            }
        }
    }
    Ok(())
}

/// A field drawn from a range must hold a number or a list of numbers.
fn check_drawable<C: StudyConfig>(path: &str, base: &C) -> Result<(), SweepError> {
    let not_drawable = |what, current: &toml::Value| SweepError::NotDrawable {
        path: path.to_string(),
        what,
        hint: if what == "a list of names" {
            "give a whole list with --set"
        } else {
            "list the values to try with --grid PATH=V1,V2,..."
        },
        current: current.to_string(),
    };
    match base.value_at(path) {
        Some(v @ toml::Value::String(_)) => Err(not_drawable("a choice or a name", &v)),
        Some(v @ toml::Value::Boolean(_)) => Err(not_drawable("true or false", &v)),
        Some(toml::Value::Array(a))
            if a.iter()
                .any(|v| !matches!(v, toml::Value::Float(_) | toml::Value::Integer(_))) =>
        {
            Err(not_drawable("a list of names", &toml::Value::Array(a)))
        }
        _ => Ok(()),
    }
}

/// The scale of whole-number draws of a range over a whole-number field.
fn whole_scale(path: &str, lo: f64, hi: f64, scale: Scale) -> Result<Scale, SweepError> {
    let range_error = |problem| SweepError::Range {
        path: path.to_string(),
        lo,
        hi,
        problem,
    };
    if scale == Scale::Log {
        return Err(range_error(
            "a whole-number field takes LO:HI, not a log scale",
        ));
    }
    if !(lo.ceil() <= hi.floor() && hi.abs() < 9e15 && lo.abs() < 9e15) {
        return Err(range_error("no whole number in the range"));
    }
    Ok(Scale::Whole)
}

/// What the hash of a sweep covers: everything that decides its table.
#[derive(Serialize)]
struct Definition<'a, C> {
    format: u32,
    version: &'a str,
    base: &'a C,
    dims: &'a [Dim],
    draws: u64,
    seed: u64,
}

impl<C: StudyConfig> SweepInput<C> {
    /// Check everything and build the sweep. Refused before anything runs: a malformed option, a
    /// path the scenario does not have or a value of the wrong type (each grid value and each
    /// range end is tried on the base), a path given twice, no variant at all.
    pub fn build(self) -> Result<SweepSpec<C>, SweepError> {
        let mut dims = self.dims()?;
        let (draws, len) = self.draws_and_len(&dims)?;
        let (base, notes) = self.base_of(&dims)?;
        for d in &mut dims {
            check_on_base(d, &base)?;
        }
        let definition = serde_json::to_string(&Definition {
            format: FORMAT,
            version: VERSION,
            base: &base,
            dims: &dims,
            draws,
            seed: self.seed,
        })
        .map_err(|e| SweepError::Definition {
            message: e.to_string(),
        })?;
        let hash = hri_output::sha256_hex(definition.as_bytes());
        Ok(SweepSpec {
            base,
            dims,
            draws,
            seed: self.seed,
            len,
            notes,
            input: self,
            hash,
        })
    }

    /// The dimensions: the grids, then the draws, each path once; the default variation of
    /// the canonical case when none is given and no base is.
    fn dims(&self) -> Result<Vec<Dim>, SweepError> {
        let dims = self
            .grid
            .iter()
            .map(|g| Dim::parse_grid(g))
            .chain(self.vary.iter().map(|v| Dim::parse_vary(v)))
            .collect::<Result<Vec<_>, _>>()?;
        if let Some(d) = dims
            .iter()
            .enumerate()
            .find(|(i, d)| dims[..*i].iter().any(|e| e.path() == d.path()))
        {
            return Err(SweepError::Twice {
                path: d.1.path().into(),
            });
        }
        if !dims.is_empty() {
            return Ok(dims);
        }
        if self.base.is_some() {
            return Err(SweepError::NothingVaries);
        }
        Ok(DEFAULT_VARY
            .iter()
            .map(|&(p, lo, hi)| Dim::Vary {
                path: p.into(),
                lo,
                hi,
                scale: Scale::Linear,
            })
            .collect())
    }

    /// The draws per grid point and the number of variants.
    fn draws_and_len(&self, dims: &[Dim]) -> Result<(u64, u64), SweepError> {
        let has_grid = dims.iter().any(|d| matches!(d, Dim::Grid { .. }));
        let has_vary = dims.iter().any(|d| matches!(d, Dim::Vary { .. }));
        if has_grid && !has_vary && self.n.is_some() {
            return Err(SweepError::DrawsWithGridOnly);
        }
        let draws = self.n.unwrap_or(if has_grid { 1 } else { 1000 });
        if draws == 0 {
            return Err(SweepError::NoDraws);
        }
        let len = dims
            .iter()
            .filter_map(|d| match d {
                Dim::Grid { values, .. } => Some(values.len() as u64),
                Dim::Vary { .. } => None,
            })
            .try_fold(draws, u64::checked_mul)
            .ok_or(SweepError::TooMany)?;
        if len == 0 {
            return Err(SweepError::NoDraws);
        }
        Ok((draws, len))
    }

    /// The base every variant starts from (the final time and the `--set` changes made) and
    /// what was changed without being asked.
    fn base_of(&self, dims: &[Dim]) -> Result<(C, Vec<String>), SweepError> {
        let mut notes = Vec::new();
        let mut base = match self.base.clone().or_else(C::canonical) {
            Some(b) => b,
            None => return Err(SweepError::NoBase),
        };
        let t_final = self
            .t_final_s
            .or(self.base.is_none().then_some(PAPER_SWEEP_T_FINAL_S));
        if let Some(t) = t_final {
            if let Some(settle) = base.time_and_simulation_mut().0.set_final_time(t) {
                notes.push(format!(
                    "time.settle_time_s lowered to {settle} s, below the final time"
                ));
            }
        }
        for text in &self.set {
            let (path, value) = parse_set(text)?;
            if dims.iter().any(|d| d.path() == path) {
                return Err(SweepError::SetAndVaried { path });
            }
            base = base
                .with_value(&path, value)
                .map_err(|source| SweepError::Override {
                    option: "--set",
                    source,
                })?;
        }
        Ok((base, notes))
    }
}

/// The value of a draw at `end` of its range (used to try the range's ends on the base).
fn draw_at(end: f64, lo: f64, hi: f64, scale: Scale) -> toml::Value {
    match scale {
        Scale::Whole => toml::Value::Integer(end.clamp(lo.ceil(), hi.floor()) as i64),
        _ => toml::Value::Float(end),
    }
}

/// One draw in `[lo, hi]` on `scale`.
fn draw(lo: f64, hi: f64, scale: Scale, rng: &mut Noise) -> toml::Value {
    // `uniform` is in (0, 1]: 1 − u is in [0, 1).
    let u = 1.0 - rng.uniform();
    match scale {
        Scale::Linear => toml::Value::Float(lo + (hi - lo) * u),
        Scale::Log => toml::Value::Float((lo.ln() + (hi.ln() - lo.ln()) * u).exp().clamp(lo, hi)),
        Scale::Whole => {
            // Checked in `build`: a whole number lies in [lo, hi], and both ends fit in i64.
            let (a, b) = (lo.ceil() as i64, hi.floor() as i64);
            let k = a.saturating_add((u * (b - a + 1) as f64) as i64);
            toml::Value::Integer(k.min(b))
        }
    }
}

/// One variant: its index, its configuration (named `variant-KKKKK`) and the value it took in
/// each dimension.
#[derive(Debug, Clone, PartialEq)]
pub struct Variant<C = ScenarioConfig> {
    /// The index in the sweep.
    pub index: u64,
    /// The configuration.
    pub config: C,
    /// The value of each dimension, in the order of [`SweepSpec::dims`].
    pub values: Vec<toml::Value>,
}

impl<C: StudyConfig> SweepSpec<C> {
    /// The number of variants: the grids' combinations times the draws per grid point.
    pub fn len(&self) -> u64 {
        self.len
    }

    /// Never: a sweep has at least one variant.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// What varies, in order: the grids (in the order given), then the draws.
    pub fn dims(&self) -> &[Dim] {
        &self.dims
    }

    /// The base every variant starts from (the final time and every `set` applied).
    pub fn base(&self) -> &C {
        &self.base
    }

    /// Draws per grid point.
    pub fn draws(&self) -> u64 {
        self.draws
    }

    /// The seed of the draws.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// What was changed without being asked (a settle time lowered below a short final time).
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// The description this sweep was built from.
    pub fn input(&self) -> &SweepInput<C> {
        &self.input
    }

    /// The SHA-256 (hex) of everything that decides the table: the format, the project's
    /// version, the base configuration, the dimensions with their values or ranges, the draws
    /// per grid point and the seed. Shards of one sweep carry the same hash.
    pub fn hash(&self) -> &str {
        &self.hash
    }

    /// Variant `k` (`k < len`), found from `k` alone: grid point `k / draws` (the last grid
    /// fastest), and the draws of every `vary` dimension, in order, from the generator of stream
    /// `k` of the seed ([`Noise::stream`]).
    pub fn variant(&self, k: u64) -> Result<Variant<C>, SweepError> {
        if k >= self.len {
            return Err(SweepError::NoSuchVariant { k, len: self.len });
        }
        let mut point = k / self.draws;
        let mut grid_values: Vec<&toml::Value> = Vec::new();
        for d in self.dims.iter().rev() {
            if let Dim::Grid { values, .. } = d {
                let n = values.len() as u64;
                // In range: `point < ∏ n` by construction, and `point % n < n`.
                let i = (point % n) as usize;
                grid_values.push(&values[i]);
                point /= n;
            }
        }
        grid_values.reverse();
        let mut grid = grid_values.into_iter();
        let mut rng = Noise::stream(self.seed, k);
        let values: Vec<toml::Value> = self
            .dims
            .iter()
            .map(|d| match d {
                Dim::Grid { .. } => grid.next().cloned().unwrap_or(toml::Value::Float(0.0)),
                Dim::Vary { lo, hi, scale, .. } => draw(*lo, *hi, *scale, &mut rng),
            })
            .collect();
        let mut config = self
            .base
            .with_values(self.dims.iter().map(Dim::path).zip(values.iter().cloned()))
            .map_err(|source| SweepError::Variant { k, source })?;
        config.set_name(format!("variant-{k:05}"));
        Ok(Variant {
            index: k,
            config,
            values,
        })
    }

    /// What varies, in words (`inner.kappa_e_m in [0.7, 2.7], inner.k1 over 3 values`).
    pub fn describe(&self) -> String {
        self.dims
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
            .collect::<Vec<_>>()
            .join(", ")
    }
}
