//! Shards of a sweep and their merge.
//!
//! Shard `I` of `N` holds the variants `k` with `k mod N = I` (interleaved, not contiguous
//! blocks): a grid varies its last path fastest, so a dimension that changes the cost of a run
//! (a node count, a final time) spreads evenly over the shards instead of loading the last ones.
//!
//! A shard's file is the table's header and its rows between two comment lines:
//!
//! ```text
//! # hri-sweep shard=3/7 sweep=<SHA-256 of the definition> variants=1000 version=0.1.0 format=1
//! index,name,...                      (the table's header)
//! 3,variant-00003,...                 (rows 3, 10, 17, ...)
//! # end shard=3/7 rows=143 sha256=<SHA-256 of every line above>
//! ```
//!
//! The closing line is written after the last row: a file without it (a job killed while its
//! output was being copied, a truncated transfer) is named as cut short; a file whose rows were
//! removed or edited after it was written no longer matches the count or the digest its closing
//! line recorded (nor the SHA-256 of its manifest, `STEM.shard-I-of-N.manifest.json`, checked
//! too when it is beside the file), and is named as changed. [`ShardSet::scan`]
//! checks a directory's shard files before anything is written; [`ShardSet::write`] interleaves
//! their rows back into the table, byte for byte the unsharded run's.

use crate::{FORMAT, SweepError, SweepSpec, VERSION};
use std::collections::BTreeMap;
use std::fmt;
use std::fs::File;
use std::io::{self, BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

/// Shard `index` of `count` (`index < count`, counted from 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Shard {
    index: u64,
    count: u64,
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// The Slurm job-array variables a shard is found from.
pub const SLURM_VARIABLES: [&str; 4] = [
    "SLURM_ARRAY_TASK_ID",
    "SLURM_ARRAY_TASK_COUNT",
    "SLURM_ARRAY_TASK_MIN",
    "SLURM_ARRAY_TASK_STEP",
];

impl Shard {
    /// Shard `index` of `count`.
    pub fn new(index: u64, count: u64) -> Result<Self, SweepError> {
        if count == 0 || index >= count {
            return Err(SweepError::Shard {
                text: format!("{index}/{count}"),
                problem: "I counts from 0 and must be below N (N ≥ 1)",
            });
        }
        Ok(Self { index, count })
    }

    /// `I/N` (the command line's `--shard`).
    pub fn parse(text: &str) -> Result<Self, SweepError> {
        let bad = |problem| SweepError::Shard {
            text: text.into(),
            problem,
        };
        let (i, n) = text
            .split_once('/')
            .ok_or(bad("expected I/N, e.g. 0/8 (shard I of N, I from 0)"))?;
        let i = i
            .trim()
            .parse()
            .map_err(|_| bad("I is not a whole number"))?;
        let n = n
            .trim()
            .parse()
            .map_err(|_| bad("N is not a whole number"))?;
        Self::new(i, n).map_err(|_| bad("I counts from 0 and must be below N (N ≥ 1)"))
    }

    /// The shard of a Slurm job-array task, from `SLURM_ARRAY_TASK_ID`, `_COUNT`, `_MIN` and
    /// `_STEP` (`var` reads a variable): `(ID − MIN) / STEP` of `COUNT`, so `--array=0-6`,
    /// `--array=1-7` and `--array=0-12:2` each give shards 0..7. `None` outside a job array.
    /// A task id outside that range (an array given as a list, `--array=1,4,9`) is refused.
    pub fn from_slurm(var: impl Fn(&str) -> Option<String>) -> Result<Option<Self>, SweepError> {
        let (id, count) = match (var(SLURM_VARIABLES[0]), var(SLURM_VARIABLES[1])) {
            (Some(id), Some(count)) => (id, count),
            (None, None) => return Ok(None),
            // Half a job array is not none: running the whole sweep in each task would be
            // silently wrong.
            (Some(id), None) => {
                return Err(SweepError::SlurmIncomplete {
                    given: SLURM_VARIABLES[0],
                    value: id,
                    missing: SLURM_VARIABLES[1],
                });
            }
            (None, Some(count)) => {
                return Err(SweepError::SlurmIncomplete {
                    given: SLURM_VARIABLES[1],
                    value: count,
                    missing: SLURM_VARIABLES[0],
                });
            }
        };
        let number = |name: &'static str, text: Option<String>, default: u64| match text {
            None => Ok(default),
            Some(t) => t.trim().parse::<u64>().map_err(|_| SweepError::Slurm {
                variable: name,
                value: t,
                problem: "not a whole number",
            }),
        };
        let id = number(SLURM_VARIABLES[0], Some(id), 0)?;
        let count = number(SLURM_VARIABLES[1], Some(count), 0)?;
        let min = number(SLURM_VARIABLES[2], var(SLURM_VARIABLES[2]), 0)?;
        let step = number(SLURM_VARIABLES[3], var(SLURM_VARIABLES[3]), 1)?;
        if step == 0 {
            return Err(SweepError::Slurm {
                variable: SLURM_VARIABLES[3],
                value: "0".into(),
                problem: "a job array's step is at least 1 (Slurm sets it from --array=A-B:STEP)",
            });
        }
        let out_of_range = || SweepError::Slurm {
            variable: SLURM_VARIABLES[0],
            value: id.to_string(),
            problem: "not MIN + j·STEP with j below SLURM_ARRAY_TASK_COUNT: give the array as \
                      a range (--array=0-N) or pass --shard I/N",
        };
        let offset = id.checked_sub(min).ok_or_else(out_of_range)?;
        if offset % step != 0 {
            return Err(out_of_range());
        }
        Self::new(offset / step, count)
            .map(Some)
            .map_err(|_| out_of_range())
    }

    /// The shard's index, from 0.
    pub fn index(self) -> u64 {
        self.index
    }

    /// The number of shards.
    pub fn count(self) -> u64 {
        self.count
    }

    /// The shard's variants of a sweep of `len`: `index`, `index + count`, ... below `len`.
    pub fn indices(self, len: u64) -> impl Iterator<Item = u64> {
        let step = self.count;
        std::iter::successors(Some(self.index).filter(|&i| i < len), move |&i| {
            i.checked_add(step).filter(|&j| j < len)
        })
    }

    /// How many variants of a sweep of `len` the shard holds.
    pub fn rows(self, len: u64) -> u64 {
        if self.index >= len {
            0
        } else {
            (len - self.index - 1) / self.count + 1
        }
    }

    /// The shard's file name beside the table `STEM.EXT`: `STEM.shard-III-of-N.EXT`, the index
    /// padded to the digits of `N − 1` so that the files sort in order.
    pub fn file_name(self, stem: &str, ext: &str) -> String {
        let width = (self.count - 1).to_string().len();
        format!(
            "{stem}.shard-{:0width$}-of-{}.{ext}",
            self.index, self.count
        )
    }
}

/// The first line of shard `s`'s file, with its newline.
pub(crate) fn opening<C: hri_scenarios::sweep::Sweepable>(spec: &SweepSpec<C>, s: Shard) -> String {
    format!(
        "# hri-sweep shard={s} sweep={} variants={} version={VERSION} format={FORMAT}\n",
        spec.hash(),
        spec.len()
    )
}

/// The last line of shard `s`'s file, with its newline: its row count and the SHA-256 of
/// every line before it.
pub(crate) fn closing(s: Shard, rows: u64, sha256: &str) -> String {
    format!("# end shard={s} rows={rows} sha256={sha256}\n")
}

/// What a closing line says: the shard, the rows and the digest.
fn parse_closing(line: &str) -> Option<(Shard, u64, String)> {
    let rest = line.trim_end().strip_prefix("# end ")?;
    let field = |key: &str| {
        rest.split_whitespace()
            .find_map(|kv| kv.strip_prefix(key).and_then(|v| v.strip_prefix('=')))
    };
    Some((
        Shard::parse(field("shard")?).ok()?,
        field("rows")?.parse().ok()?,
        field("sha256")?.to_string(),
    ))
}

/// What a shard file's first line says.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Opening {
    shard: Shard,
    sweep: String,
    variants: u64,
}

fn parse_opening(line: &str) -> Result<Opening, String> {
    let rest = line
        .strip_prefix("# hri-sweep ")
        .ok_or("the first line is not `# hri-sweep shard=I/N sweep=...`: not a shard file")?;
    let field = |key: &str| {
        rest.split_whitespace()
            .find_map(|kv| kv.strip_prefix(key).and_then(|v| v.strip_prefix('=')))
            .ok_or(format!("the first line has no `{key}=`"))
    };
    let format = field("format")?;
    if format != FORMAT.to_string() {
        return Err(format!(
            "format {format}, this version reads format {FORMAT}"
        ));
    }
    let shard = Shard::parse(field("shard")?).map_err(|e| e.to_string())?;
    let variants = field("variants")?
        .parse()
        .map_err(|_| "`variants=` is not a whole number".to_string())?;
    Ok(Opening {
        shard,
        sweep: field("sweep")?.to_string(),
        variants,
    })
}

/// Why a directory's shard files cannot be merged (yet).
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum ShardProblem {
    /// Not a readable shard file.
    Malformed {
        /// The file.
        path: PathBuf,
        /// What is wrong, with the line.
        problem: String,
    },
    /// A shard of another sweep (another definition, or another version of the project).
    Foreign {
        /// The file.
        path: PathBuf,
        /// Its sweep's hash.
        sweep: String,
        /// The hash of the sweep most files are of.
        expected: String,
    },
    /// A shard of the same sweep split another number of ways.
    OtherCount {
        /// The file.
        path: PathBuf,
        /// Its shard.
        shard: Shard,
        /// The number of shards most files say.
        expected: u64,
    },
    /// The same shard twice.
    Duplicate {
        /// The shard.
        shard: Shard,
        /// One file.
        first: PathBuf,
        /// The other.
        second: PathBuf,
    },
    /// A file without its closing line or with fewer rows than its shard holds.
    CutShort {
        /// The file.
        path: PathBuf,
        /// Its shard.
        shard: Shard,
        /// Complete rows found.
        rows: u64,
        /// Rows the shard holds.
        expected: u64,
    },
    /// A file whose closing line is whole but whose rows are not those it recorded: rows
    /// removed, or a row edited, after the file was written.
    Changed {
        /// The file.
        path: PathBuf,
        /// Its shard.
        shard: Shard,
        /// What differs.
        problem: String,
    },
    /// A file that differs from what its manifest recorded when it was written, or a manifest
    /// beside it that cannot be read.
    Unverified {
        /// The file.
        path: PathBuf,
        /// Its manifest.
        manifest: PathBuf,
        /// What differs, or why the manifest cannot be read.
        problem: String,
    },
    /// Shards not found.
    Missing {
        /// Their indices.
        shards: Vec<u64>,
        /// The number of shards.
        count: u64,
    },
}

/// `3, 5, 10-19`: indices as Slurm's `--array` takes them.
fn ranges(indices: &[u64]) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < indices.len() {
        let mut j = i;
        while j + 1 < indices.len() && indices[j + 1] == indices[j] + 1 {
            j += 1;
        }
        out.push(if j == i {
            indices[i].to_string()
        } else {
            format!("{}-{}", indices[i], indices[j])
        });
        i = j + 1;
    }
    out.join(",")
}

impl fmt::Display for ShardProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ShardProblem::Malformed { path, problem } => {
                write!(f, "{}: {problem}", path.display())
            }
            ShardProblem::Foreign {
                path,
                sweep,
                expected,
            } => write!(
                f,
                "{}: a shard of another sweep (sweep={sweep}, the others' is {expected}): \
                 move it away",
                path.display()
            ),
            ShardProblem::OtherCount {
                path,
                shard,
                expected,
            } => write!(
                f,
                "{}: shard {shard}, the others are of {expected}: move it away",
                path.display()
            ),
            ShardProblem::Duplicate {
                shard,
                first,
                second,
            } => write!(
                f,
                "shard {shard} twice: {} and {}: keep one",
                first.display(),
                second.display()
            ),
            ShardProblem::CutShort {
                path,
                shard,
                rows,
                expected,
            } => write!(
                f,
                "{}: shard {shard} cut short ({rows} of {expected} rows, no closing line): \
                 rerun it",
                path.display()
            ),
            ShardProblem::Changed {
                path,
                shard,
                problem,
            } => write!(
                f,
                "{}: shard {shard} changed after it was written ({problem}): rerun it",
                path.display()
            ),
            ShardProblem::Unverified {
                path,
                manifest,
                problem,
            } => write!(
                f,
                "{}: does not match its manifest {} ({problem}): rerun it, or copy the shard \
                 and its manifest again",
                path.display(),
                manifest.display()
            ),
            ShardProblem::Missing { shards, count } => write!(
                f,
                "{} of {count} shards missing: {} (rerun them: --shard I/{count} for each, or \
                 sbatch --array={})",
                shards.len(),
                ranges(shards),
                ranges(shards)
            ),
        }
    }
}

/// Why a merge did not happen.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MergeError {
    /// No file in the directory is named as a shard.
    #[error("{}: no shard files (NAME.shard-I-of-N.csv) in it", dir.display())]
    NoShards {
        /// The directory.
        dir: PathBuf,
    },
    /// The shard files are not the complete set of one sweep.
    #[error("the shards cannot be merged:\n  {}", .problems.iter().map(ToString::to_string).collect::<Vec<_>>().join("\n  "))]
    Problems {
        /// Every problem found.
        problems: Vec<ShardProblem>,
    },
    /// A file-system operation failed.
    #[error("{}: {op}", path.display())]
    Io {
        /// The path.
        path: PathBuf,
        /// What was being done.
        op: &'static str,
        /// The error.
        #[source]
        source: io::Error,
    },
    /// A shard file changed between the scan and the merge.
    #[error("{}: changed since it was checked (expected row {expected}): merge again", path.display())]
    Changed {
        /// The file.
        path: PathBuf,
        /// The row expected next.
        expected: u64,
    },
}

/// One checked shard file.
#[derive(Debug, Clone, PartialEq, Eq)]
struct ShardFile {
    path: PathBuf,
    shard: Shard,
}

/// A directory's shard files, checked: the complete set of one sweep, each file whole. Only a
/// checked set can be written ([`ShardSet::write`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ShardSet {
    files: Vec<ShardFile>,
    header: String,
    sweep: String,
    variants: u64,
    stem: String,
}

/// Is `name` a shard file's name (`STEM.shard-I-of-N.csv`)? Its stem if so.
fn shard_stem(name: &str) -> Option<&str> {
    let base = name.strip_suffix(".csv")?;
    let (stem, rest) = base.rsplit_once(".shard-")?;
    let (i, n) = rest.split_once("-of-")?;
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    (digits(i) && digits(n) && !stem.is_empty()).then_some(stem)
}

/// Read one line with its newline; `None` at the end, `Some(false)` for a last line without its
/// newline (a cut).
fn read_line(r: &mut impl BufRead, buf: &mut String) -> io::Result<Option<bool>> {
    buf.clear();
    if r.read_line(buf)? == 0 {
        return Ok(None);
    }
    Ok(Some(buf.ends_with('\n')))
}

/// The variant a row is of (its first cell), if it is a number.
fn row_index(line: &str) -> Option<u64> {
    line.split(',').next()?.parse().ok()
}

/// Check one file: its opening, header and rows in order, its closing line and the digest that
/// line recorded, and the file against its manifest when one is beside it. The opening and
/// header when it reads, or the problem.
fn check_file(path: &Path) -> Result<(Opening, String, Option<ShardProblem>), ShardProblem> {
    let malformed = |problem: String| ShardProblem::Malformed {
        path: path.to_path_buf(),
        problem,
    };
    let file = File::open(path).map_err(|e| malformed(format!("cannot be read: {e}")))?;
    let mut r = BufReader::new(file);
    let mut line = String::new();
    let read = |r: &mut BufReader<File>, line: &mut String| {
        read_line(r, line).map_err(|e| malformed(format!("cannot be read: {e}")))
    };
    let mut digest = hri_output::HashingWriter::new(io::sink());
    if read(&mut r, &mut line)? != Some(true) {
        return Err(malformed("empty or without a first line".into()));
    }
    let opening = parse_opening(line.trim_end()).map_err(|p| malformed(format!("line 1: {p}")))?;
    // Hashing into a sink cannot fail.
    let _ = digest.write_all(line.as_bytes());
    if read(&mut r, &mut line)? != Some(true) || !line.starts_with("index,") {
        return Err(malformed("line 2 is not the table's header".into()));
    }
    let _ = digest.write_all(line.as_bytes());
    let header = line.clone();
    let mut rows = RowCheck::new(&opening);
    loop {
        match read(&mut r, &mut line)? {
            None | Some(false) => {
                let cut = rows.cut_short(path);
                return Ok((opening, header, Some(cut)));
            }
            Some(true) if line.starts_with("# end ") => {
                let closing = line.clone();
                if read(&mut r, &mut line)?.is_some() {
                    return Err(malformed("text after the closing line".into()));
                }
                let problem = rows
                    .closing(&closing, &digest.sha256_hex())
                    .map_err(malformed)?
                    .map(|problem| ShardProblem::Changed {
                        path: path.to_path_buf(),
                        shard: opening.shard,
                        problem,
                    });
                let problem = problem.or_else(|| check_manifest(path).err());
                return Ok((opening, header, problem));
            }
            Some(true) => {
                rows.row(&line).map_err(malformed)?;
                let _ = digest.write_all(line.as_bytes());
            }
        }
    }
}

/// The walk over a shard file's rows: each must be the shard's next variant; a first gap (a
/// later variant of the shard where one belongs) is kept as the file's change, a second
/// mismatch makes the file out of order.
struct RowCheck {
    shard: Shard,
    expected: u64,
    /// The variants of the sweep (the shard's rows are those below it).
    variants: u64,
    /// The variant the next row must be, if the shard has one more.
    next: Option<u64>,
    rows: u64,
    gap: Option<String>,
    first_mismatch: Option<(u64, u64, u64)>,
}

impl RowCheck {
    fn new(opening: &Opening) -> Self {
        let s = opening.shard;
        Self {
            shard: s,
            expected: s.rows(opening.variants),
            variants: opening.variants,
            next: s.indices(opening.variants).next(),
            rows: 0,
            gap: None,
            first_mismatch: None,
        }
    }

    /// The file ends before its closing line.
    fn cut_short(&self, path: &Path) -> ShardProblem {
        ShardProblem::CutShort {
            path: path.to_path_buf(),
            shard: self.shard,
            rows: self.rows,
            expected: self.expected,
        }
    }

    /// One row (the file's line `rows + 3`); the malformation if it is out of order.
    fn row(&mut self, line: &str) -> Result<(), String> {
        let (s, at) = (self.shard, self.rows + 3);
        let found = row_index(line);
        let k = self.next;
        // The variant after `k` in the shard (every `count`-th from its index).
        let after = |k: u64| k.checked_add(s.count()).filter(|&n| n < self.variants);
        self.next = k.and_then(after);
        match (found, k) {
            (Some(f), Some(k)) if f == k => {}
            // A later row of the shard where this one belongs: rows went missing (the first gap
            // is named; a second mismatch is a file out of order).
            (Some(f), Some(k))
                if self.gap.is_none()
                    && f > k
                    && f >= s.index()
                    && (f - s.index()).is_multiple_of(s.count()) =>
            {
                self.first_mismatch = Some((at, k, f));
                self.gap = Some(format!(
                    "line {at} holds variant {f} where variant {k} belongs: rows were removed"
                ));
                // `f` is of the shard: the next row is the one after it.
                self.next = after(f);
            }
            // The first row out of place is the one to name.
            _ => {
                return Err(match self.first_mismatch {
                    Some((at, k, f)) => format!(
                        "line {at}: expected the row of variant {k}, found variant {f} (the rows \
                         are out of order)"
                    ),
                    None => format!(
                        "line {at}: expected the row of variant {}{}",
                        k.map_or("(none: past the shard's last)".into(), |k| k.to_string()),
                        found.map_or(String::new(), |f| format!(", found variant {f}"))
                    ),
                });
            }
        }
        self.rows += 1;
        Ok(())
    }

    /// The closing line against the rows read and the digest of the lines above it: the
    /// malformation (`Err`), or how the file was changed since it was written (`Ok(Some)`).
    fn closing(self, line: &str, sha256_read: &str) -> Result<Option<String>, String> {
        let (s, rows, expected) = (self.shard, self.rows, self.expected);
        let Some((shard, recorded, sha256)) = parse_closing(line) else {
            return Err(format!(
                "line {}: not a closing line `# end shard={s} rows=R sha256=...`",
                rows + 3
            ));
        };
        if shard != s {
            return Err(format!(
                "the closing line is of shard {shard}, the first line of {s}"
            ));
        }
        Ok(if self.gap.is_some() {
            self.gap
        } else if recorded != expected {
            Some(format!(
                "its closing line says {recorded} rows, the shard holds {expected}"
            ))
        } else if rows != recorded {
            Some(format!(
                "{rows} rows, its closing line recorded {recorded}: rows were removed"
            ))
        } else if sha256_read != sha256 {
            Some(format!(
                "the SHA-256 of its lines is {sha256_read}, its closing line recorded {sha256}: a \
                 row was edited"
            ))
        } else {
            None
        })
    }
}

/// The manifest of a shard file (`STEM.shard-I-of-N.manifest.json` beside it), if there is
/// one: the file must be listed in it with the size and SHA-256 it has.
fn check_manifest(path: &Path) -> Result<(), ShardProblem> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let (Some(stem), Some(name)) = (path.file_stem(), path.file_name()) else {
        return Ok(());
    };
    let manifest = format!("{}.manifest.json", stem.to_string_lossy());
    let manifest_path = dir.join(&manifest);
    if !manifest_path.exists() {
        // A shard made elsewhere (Python's `Sweep.shard`) has none: its closing line's digest
        // is its record.
        return Ok(());
    }
    let unverified = |problem: String| ShardProblem::Unverified {
        path: path.to_path_buf(),
        manifest: manifest_path.clone(),
        problem,
    };
    let m = hri_output::verify(dir, &manifest).map_err(|e| unverified(hri_config::chain(&e)))?;
    if !m.files.iter().any(|f| f.name == name.to_string_lossy()) {
        return Err(unverified("the manifest does not list it".into()));
    }
    Ok(())
}

/// A shard file that read: where it is, its sweep's stem, its opening and its header.
struct ReadShard {
    path: PathBuf,
    stem: String,
    opening: Opening,
    header: String,
}

/// The shard files in `dir` with their stems, in name order; none is an error.
fn shard_paths(dir: &Path) -> Result<Vec<(PathBuf, String)>, MergeError> {
    let io_err = |source| MergeError::Io {
        path: dir.to_path_buf(),
        op: "reading the directory",
        source,
    };
    let mut paths: Vec<(PathBuf, String)> = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io_err)? {
        let entry = entry.map_err(io_err)?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if let Some(stem) = shard_stem(&name) {
            paths.push((entry.path(), stem.to_string()));
        }
    }
    paths.sort();
    if paths.is_empty() {
        return Err(MergeError::NoShards {
            dir: dir.to_path_buf(),
        });
    }
    Ok(paths)
}

/// The value met most often, the first met on a tie; `None` of nothing.
fn most_common(values: impl Iterator<Item = String>) -> Option<String> {
    let mut counts: BTreeMap<String, (usize, usize)> = BTreeMap::new();
    for (i, v) in values.enumerate() {
        counts.entry(v).or_insert((0, i)).0 += 1;
    }
    counts
        .into_iter()
        .max_by(|a, b| a.1.0.cmp(&b.1.0).then(b.1.1.cmp(&a.1.1)))
        .map(|(k, _)| k)
}

impl ShardSet {
    /// Find and check the shard files in `dir` (every `NAME.shard-I-of-N.csv`): all of one
    /// sweep (the hash most of them carry) and one shard count, no shard twice, none missing,
    /// each whole. Every problem is named at once.
    pub fn scan(dir: &Path) -> Result<Self, MergeError> {
        let paths = shard_paths(dir)?;
        let mut problems = Vec::new();
        let mut read: Vec<ReadShard> = Vec::new();
        for (path, stem) in paths {
            match check_file(&path) {
                Err(p) => problems.push(p),
                Ok((opening, header, cut)) => {
                    problems.extend(cut);
                    read.push(ReadShard {
                        path,
                        stem,
                        opening,
                        header,
                    });
                }
            }
        }
        // The sweep most files carry (the first in name order on a tie).
        let Some(sweep) = most_common(read.iter().map(|f| f.opening.sweep.clone())) else {
            return Err(MergeError::Problems { problems });
        };
        let (mine, foreign): (Vec<_>, Vec<_>) =
            read.into_iter().partition(|f| f.opening.sweep == sweep);
        problems.extend(foreign.into_iter().map(|f| ShardProblem::Foreign {
            path: f.path,
            sweep: f.opening.sweep,
            expected: sweep.clone(),
        }));
        let set = Self::of_one_count(mine, sweep, &mut problems);
        if !problems.is_empty() {
            return Err(MergeError::Problems { problems });
        }
        Ok(set)
    }

    /// The set of the shard count most files of the sweep carry (the smallest on a tie), each
    /// shard once and none missing; what is not is added to `problems`.
    fn of_one_count(mine: Vec<ReadShard>, sweep: String, problems: &mut Vec<ShardProblem>) -> Self {
        let counts: Vec<u64> = mine.iter().map(|f| f.opening.shard.count()).collect();
        let count = counts
            .iter()
            .copied()
            .max_by_key(|c| (counts.iter().filter(|d| *d == c).count(), u64::MAX - c))
            .unwrap_or(1);
        let mut by_index: BTreeMap<u64, ShardFile> = BTreeMap::new();
        let (mut header, mut variants, mut stem) = (String::new(), 0, String::new());
        for f in mine {
            let shard = f.opening.shard;
            if shard.count() != count {
                problems.push(ShardProblem::OtherCount {
                    path: f.path,
                    shard,
                    expected: count,
                });
                continue;
            }
            if let Some(first) = by_index.get(&shard.index()) {
                problems.push(ShardProblem::Duplicate {
                    shard,
                    first: first.path.clone(),
                    second: f.path,
                });
                continue;
            }
            if header.is_empty() {
                (header, variants, stem) = (f.header, f.opening.variants, f.stem);
            }
            let path = f.path;
            by_index.insert(shard.index(), ShardFile { path, shard });
        }
        let missing: Vec<u64> = (0..count).filter(|i| !by_index.contains_key(i)).collect();
        if !missing.is_empty() {
            problems.push(ShardProblem::Missing {
                shards: missing,
                count,
            });
        }
        Self {
            files: by_index.into_values().collect(),
            header,
            sweep,
            variants,
            stem,
        }
    }

    /// Every file the merge reads: each shard file and the manifest beside it (whether or not
    /// it exists), so that a merge's output can be checked against them.
    pub fn inputs(&self) -> Vec<PathBuf> {
        self.files
            .iter()
            .flat_map(|f| {
                let manifest = f.path.with_extension("manifest.json");
                [f.path.clone(), manifest]
            })
            .collect()
    }

    /// The sweep's hash.
    pub fn sweep(&self) -> &str {
        &self.sweep
    }

    /// The number of variants (rows of the table).
    pub fn variants(&self) -> u64 {
        self.variants
    }

    /// The number of shards.
    pub fn shards(&self) -> u64 {
        self.files.len() as u64
    }

    /// The table's stem (`sweep` for `sweep.shard-3-of-7.csv`).
    pub fn stem(&self) -> &str {
        &self.stem
    }

    /// Write the table: the header and every row in index order, taken in turn from the shards
    /// (one open file per shard, one line in memory each). Returns the rows written.
    pub fn write(&self, out: &mut dyn Write) -> Result<u64, MergeError> {
        let mut readers = Vec::with_capacity(self.files.len());
        let mut line = String::new();
        for f in &self.files {
            let io_err = |op| {
                let path = f.path.clone();
                move |source| MergeError::Io { path, op, source }
            };
            let mut r = BufReader::new(File::open(&f.path).map_err(io_err("opening"))?);
            for _ in 0..2 {
                read_line(&mut r, &mut line).map_err(io_err("reading"))?;
            }
            readers.push(r);
        }
        let out_err = |source| MergeError::Io {
            path: PathBuf::from("the merged table"),
            op: "writing",
            source,
        };
        out.write_all(self.header.as_bytes()).map_err(out_err)?;
        let n = self.files.len() as u64;
        for k in 0..self.variants {
            let i = (k % n) as usize;
            let (f, r) = (&self.files[i], &mut readers[i]);
            let ok = read_line(r, &mut line)
                .map_err(|source| MergeError::Io {
                    path: f.path.clone(),
                    op: "reading",
                    source,
                })?
                .unwrap_or(false)
                && line
                    .strip_prefix(&k.to_string())
                    .is_some_and(|rest| rest.starts_with(','));
            if !ok {
                return Err(MergeError::Changed {
                    path: f.path.clone(),
                    expected: k,
                });
            }
            out.write_all(line.as_bytes()).map_err(out_err)?;
        }
        Ok(self.variants)
    }
}
