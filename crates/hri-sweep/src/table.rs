//! The table of a sweep: one CSV row per variant, streamed to a writer as the variants finish.

use crate::{Shard, SweepError, SweepSpec};
use hri_scenarios::sweep::SweepResult;
use hri_scenarios::sweep::Sweepable;
use hri_scenarios::toml;
use rayon::prelude::*;
use std::io::{self, Write};

/// Variants run together before their rows are written: enough to keep every core busy, few
/// enough that memory stays flat (a row is ~0.5 kB).
pub const CHUNK: usize = 1024;

/// A value for a CSV cell: numbers as they are, strings bare, anything else in TOML syntax
/// (commas replaced, so that the row keeps its columns).
pub fn cell(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.replace(',', ";"),
        v => v.to_string().replace(',', ";"),
    }
}

/// The outcome of one variant, as its row says it.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The variant's name (`variant-KKKKK`, its configuration's).
    pub name: String,
    /// The CSV line, without its newline.
    pub line: String,
    /// The run completed (valid and not stopped early).
    pub completed: bool,
    /// Why not, when it did not: the configuration's error or the run's failure.
    pub error: Option<String>,
    /// The configuration was invalid.
    pub invalid: bool,
    /// `C` of a completed run (N²·s).
    pub cost_c_n2s: Option<f64>,
    /// Wall time of the integration (s).
    pub sim_wall_s: f64,
}

/// What a run of (part of) a sweep saw, gathered as the rows stream past.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Summary {
    /// Rows written.
    pub rows: u64,
    /// Of them, completed.
    pub completed: u64,
    /// Invalid configurations.
    pub invalid: u64,
    /// Runs that stopped early.
    pub stopped: u64,
    /// The first variant that did not complete, and why (`variant-00012: ...`).
    pub first_error: Option<String>,
    /// The least `C` among the completed, with the variant's index.
    pub least_cost: Option<(f64, u64)>,
    /// Summed integration wall time (s).
    pub sim_wall_s: f64,
}

impl Summary {
    fn add(&mut self, index: u64, row: &Row) {
        self.rows += 1;
        self.sim_wall_s += row.sim_wall_s;
        if row.completed {
            self.completed += 1;
        } else if row.invalid {
            self.invalid += 1;
        } else {
            self.stopped += 1;
        }
        if let (None, Some(e)) = (&self.first_error, &row.error) {
            self.first_error = Some(format!("{}: {e}", row.name));
        }
        if let Some(c) = row.cost_c_n2s.filter(|c| c.is_finite())
            && self.least_cost.is_none_or(|(best, _)| c < best)
        {
            self.least_cost = Some((c, index));
        }
    }
}

impl<C: Sweepable> SweepSpec<C> {
    /// The table's columns: `index`, `name`, each dimension's path, `completed`, every figure of
    /// merit of the study's runs ([`Sweepable::metric_columns`]), `error`.
    pub fn columns(&self) -> Vec<String> {
        let mut cols = vec!["index".to_string(), "name".to_string()];
        cols.extend(self.dims().iter().map(|d| d.path().to_string()));
        cols.push("completed".into());
        cols.extend(self.base().metric_columns());
        cols.push("over_limits".into());
        cols.push("error".into());
        cols
    }

    /// The table's header line, with its newline.
    pub fn header(&self) -> String {
        format!("{}\n", self.columns().join(","))
    }

    /// Run variant `k` and make its row.
    pub fn run_row(&self, k: u64) -> Result<Row, SweepError> {
        let v = self.variant(k)?;
        // The result's own index is not used: the row carries `k`.
        let r = v
            .config
            .run_variant(usize::try_from(k).unwrap_or(usize::MAX));
        Ok(row(&r, k, &v.values, self.base().metric_columns().len()))
    }

    /// The first variant whose configuration is valid, or the error of variant 0 when none is
    /// (a bad final time or `set` for every variant: one clear error before anything runs).
    /// Checks variants in order until a valid one, so this costs one check in the usual case.
    pub fn first_valid(&self) -> Result<u64, SweepError> {
        let mut first = None;
        for k in 0..self.len() {
            match self.variant(k)?.config.check() {
                Ok(_) => return Ok(k),
                Err(e) if first.is_none() => first = Some(hri_config::chain(&e)),
                Err(_) => {}
            }
        }
        Err(SweepError::AllInvalid {
            given: self.given(),
            first: first.unwrap_or_default(),
        })
    }

    /// What the user gave for every variant, for messages.
    fn given(&self) -> String {
        let i = self.input();
        let mut given: Vec<String> = i.base_source.iter().cloned().collect();
        given.extend(i.t_final_s.map(|t| format!("--t-final {t}")));
        given.extend(i.set.iter().map(|s| format!("--set {s}")));
        given.extend(i.grid.iter().map(|s| format!("--grid {s}")));
        given.extend(i.vary.iter().map(|s| format!("--vary {s}")));
        if given.is_empty() {
            given.push("the paper's case".into());
        }
        given.join(", ")
    }

    /// Run the variants `indices` (in order) on `pool` (rayon's current pool if `None`), [`CHUNK`] at a time, and
    /// write each one's row with its newline to `out` in that order; `progress` is called after
    /// each run, from the worker threads. Memory stays flat in the number of variants.
    pub fn stream_rows(
        &self,
        pool: Option<&rayon::ThreadPool>,
        indices: impl Iterator<Item = u64>,
        out: &mut dyn Write,
        progress: &(dyn Fn() + Sync),
        summary: &mut Summary,
    ) -> io::Result<()> {
        let mut indices = indices.peekable();
        let mut chunk: Vec<u64> = Vec::with_capacity(CHUNK);
        while indices.peek().is_some() {
            chunk.clear();
            chunk.extend(indices.by_ref().take(CHUNK));
            let run = || -> Vec<Result<Row, SweepError>> {
                chunk
                    .par_iter()
                    .map(|&k| {
                        let r = self.run_row(k);
                        progress();
                        r
                    })
                    .collect()
            };
            let rows = match pool {
                Some(p) => p.install(run),
                None => run(),
            };
            for (k, r) in chunk.iter().zip(rows) {
                let row = r.map_err(io::Error::other)?;
                out.write_all(row.line.as_bytes())?;
                out.write_all(b"\n")?;
                summary.add(*k, &row);
            }
        }
        Ok(())
    }

    /// The whole table (header and every row), or shard `shard`'s file
    /// ([`crate::shard`]): streamed to `out`, the variants run on rayon's current pool.
    pub fn write(
        &self,
        shard: Option<Shard>,
        out: &mut dyn Write,
        progress: &(dyn Fn() + Sync),
    ) -> io::Result<Summary> {
        self.write_on(None, shard, out, progress)
    }

    /// [`Self::write`] with the variants run on `pool` (rayon's current pool if `None`).
    pub fn write_on(
        &self,
        pool: Option<&rayon::ThreadPool>,
        shard: Option<Shard>,
        out: &mut dyn Write,
        progress: &(dyn Fn() + Sync),
    ) -> io::Result<Summary> {
        let mut summary = Summary::default();
        match shard {
            None => {
                out.write_all(self.header().as_bytes())?;
                self.stream_rows(pool, 0..self.len(), out, progress, &mut summary)?;
            }
            Some(s) => {
                // The closing line records the digest of every line before it, so that a
                // merge finds a shard edited after it was written, with or without its
                // manifest.
                let mut w = hri_output::HashingWriter::new(&mut *out);
                w.write_all(crate::shard::opening(self, s).as_bytes())?;
                w.write_all(self.header().as_bytes())?;
                self.stream_rows(pool, s.indices(self.len()), &mut w, progress, &mut summary)?;
                let digest = w.sha256_hex();
                out.write_all(crate::shard::closing(s, summary.rows, &digest).as_bytes())?;
            }
        }
        Ok(summary)
    }
}

/// A variant's row: `index,name,values...,completed,figures...,over_limits,error` (the joints'
/// excursions over their description's limits, and why it did not complete, as text).
fn row(r: &SweepResult, k: u64, values: &[toml::Value], metrics: usize) -> Row {
    let error = r
        .invalid
        .clone()
        .or_else(|| r.failure.as_ref().map(|f| f.message.clone()));
    let completed = r.invalid.is_none() && r.failure.is_none();
    let figures: Vec<String> = match &r.metrics {
        // The sensing figures come last: a variant whose `[sensing]` is not the base's has
        // them undefined (NaN), or dropped where the base has none.
        Some(m) => m
            .columns()
            .into_iter()
            .map(|(_, v)| v.to_string())
            .chain(std::iter::repeat(f64::NAN.to_string()))
            .take(metrics)
            .collect(),
        // An invalid variant's figures are undefined (NaN), as an unfinished metric is.
        None => vec![f64::NAN.to_string(); metrics],
    };
    let vals: Vec<String> = values.iter().map(cell).collect();
    let text = |s: &str| s.replace(['\n', '\r'], " ").replace(',', ";");
    let line = format!(
        "{k},{},{},{completed},{},{},{}",
        r.name,
        vals.join(","),
        figures.join(","),
        text(&r.limit_excursions.join(" | ")),
        text(error.as_deref().unwrap_or("")),
    );
    Row {
        name: r.name.clone(),
        line,
        completed,
        invalid: r.invalid.is_some(),
        cost_c_n2s: r.metrics.filter(|_| completed).map(|m| m.cost_c_n2s()),
        error,
        sim_wall_s: r.sim_wall_s,
    }
}

/// A sweep of any study behind one type, for what holds sweeps of several studies (the front
/// ends' boundary): the table's description and its rows, as [`SweepSpec`]'s own methods give
/// them.
pub trait AnySpec: Send + Sync {
    /// [`SweepSpec::len`].
    fn len(&self) -> u64;
    /// [`SweepSpec::is_empty`].
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// [`SweepSpec::hash`].
    fn hash(&self) -> &str;
    /// [`SweepSpec::columns`].
    fn columns(&self) -> Vec<String>;
    /// [`SweepSpec::header`].
    fn header(&self) -> String;
    /// [`SweepSpec::notes`].
    fn notes(&self) -> &[String];
    /// [`SweepSpec::describe`].
    fn describe(&self) -> String;
    /// [`SweepSpec::write_on`].
    fn write_on(
        &self,
        pool: Option<&rayon::ThreadPool>,
        shard: Option<Shard>,
        out: &mut dyn Write,
        progress: &(dyn Fn() + Sync),
    ) -> io::Result<Summary>;
    /// [`SweepSpec::stream_rows`] of the variants `rows`.
    fn stream_range(
        &self,
        pool: Option<&rayon::ThreadPool>,
        rows: std::ops::Range<u64>,
        out: &mut dyn Write,
        progress: &(dyn Fn() + Sync),
        summary: &mut Summary,
    ) -> io::Result<()>;
}

impl<C: Sweepable> AnySpec for SweepSpec<C> {
    fn len(&self) -> u64 {
        SweepSpec::len(self)
    }

    fn hash(&self) -> &str {
        SweepSpec::hash(self)
    }

    fn columns(&self) -> Vec<String> {
        SweepSpec::columns(self)
    }

    fn header(&self) -> String {
        SweepSpec::header(self)
    }

    fn notes(&self) -> &[String] {
        SweepSpec::notes(self)
    }

    fn describe(&self) -> String {
        SweepSpec::describe(self)
    }

    fn write_on(
        &self,
        pool: Option<&rayon::ThreadPool>,
        shard: Option<Shard>,
        out: &mut dyn Write,
        progress: &(dyn Fn() + Sync),
    ) -> io::Result<Summary> {
        SweepSpec::write_on(self, pool, shard, out, progress)
    }

    fn stream_range(
        &self,
        pool: Option<&rayon::ThreadPool>,
        rows: std::ops::Range<u64>,
        out: &mut dyn Write,
        progress: &(dyn Fn() + Sync),
        summary: &mut Summary,
    ) -> io::Result<()> {
        SweepSpec::stream_rows(self, pool, rows, out, progress, summary)
    }
}
