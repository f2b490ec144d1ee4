//! The files a run writes, safe against interruption and against a second run. Beyond the
//! paper: this is the project's output discipline, used by every command that writes results.
//!
//! Three guarantees, each kept by one mechanism:
//!
//! * **A complete name means a complete file.** [`write_atomic`] writes into a temporary file in
//!   the same directory (`.NAME.tmp-PID-SEQ.EXT`), flushes it to disk and renames it into place.
//!   A run killed at any instant leaves either the previous file, the new one whole, or no file
//!   under the final name; never a truncated one. (A leftover temporary is hidden, and removed
//!   by the next run that writes the same name.)
//! * **One run at a time per output.** [`RunOutputs::begin`] takes an exclusive lock
//!   (`.MANIFEST.lock`, an OS advisory lock: released by the OS when the process ends, however it
//!   ends, so a killed run never leaves a stale lock behind). A second run into the same outputs
//!   is refused with [`OutputError::InUse`] before it does any work.
//! * **The manifest, written last, says what belongs to the run.** [`RunOutputs::begin`] removes
//!   the previous manifest, [`RunOutputs::finish`] writes the new one ([`Manifest`]: every file
//!   with its size and SHA-256, the command line, the times) after every file is in place. A
//!   directory without a manifest holds an unfinished (or interrupted) run; a file that the
//!   manifest does not list is not of the last run; [`verify`] checks sizes and checksums.
//!
//! Everything a run plans to write is checked before the run starts: the directory is created
//! and a probe file written in it, and no planned name may be a directory or appear twice.
//!
//! ```
//! use hri_output::{RunOutputs, verify};
//! use std::io::Write;
//!
//! let dir = std::env::temp_dir().join(format!("hri-output-doc-{}", std::process::id()));
//! let out = RunOutputs::begin(&dir, "manifest.json", &["table.csv"])?; // before the work
//! // ... the work ...
//! out.write("table.csv", |w| writeln!(w, "t,x\n0,1"))?;
//! out.finish("example", "0.1.0")?;
//! let manifest = verify(&dir, "manifest.json")?;
//! assert_eq!(manifest.files[0].name, "table.csv");
//! # std::fs::remove_dir_all(&dir).ok();
//! # Ok::<(), hri_output::OutputError>(())
//! ```

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{SystemTime, UNIX_EPOCH};

/// Why an output could not be written or checked.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OutputError {
    /// Another run holds the lock of these outputs.
    #[error(
        "{}: another run is writing these outputs (it holds the lock {}); wait for it to finish or write elsewhere",
        dir.display(),
        lock.display()
    )]
    InUse {
        /// The output directory.
        dir: PathBuf,
        /// The lock file.
        lock: PathBuf,
    },
    /// A file-system operation failed.
    #[error("{}: {op}", path.display())]
    Io {
        /// The path operated on.
        path: PathBuf,
        /// What was being done.
        op: &'static str,
        /// The error.
        #[source]
        source: io::Error,
    },
    /// A planned output's path exists and is not a regular file (a directory, say).
    #[error(
        "{} exists and is not a regular file, so the run could not write it: move it away or write elsewhere",
        path.display()
    )]
    NotAFile {
        /// The path.
        path: PathBuf,
    },
    /// An output name is not a plain file name (empty, `.`, `..`, a path separator, a leading
    /// `.` that would hide it).
    #[error("`{name}` is not a plain file name inside the output directory")]
    BadName {
        /// The name.
        name: String,
    },
    /// Two outputs of one run have the same name (compared without case, as some file systems
    /// do), so one would overwrite the other.
    #[error("`{name}` is among this run's outputs twice (as `{first}` before)")]
    Duplicate {
        /// The second name.
        name: String,
        /// The first.
        first: String,
    },
    /// The directory to check does not exist.
    #[error("{}: no such directory", dir.display())]
    NoDirectory {
        /// The directory.
        dir: PathBuf,
    },
    /// A manifest's entry is not a plain file name inside its directory (`../x`, an absolute
    /// path), or names a file twice.
    #[error(
        "{}: entry `{name}` is not a plain file name inside the directory (or is listed twice): \
         not a manifest this project writes",
        path.display()
    )]
    BadEntry {
        /// The manifest's path.
        path: PathBuf,
        /// The entry.
        name: String,
    },
    /// A manifest that lists no file: no run of this project finishes with none.
    #[error("{}: lists no files, so it is not of a finished run", path.display())]
    EmptyManifest {
        /// The manifest's path.
        path: PathBuf,
    },
    /// An output of the run is one of its inputs: writing it would destroy what the run reads.
    #[error("{}", overwrites(output, input))]
    OverwritesInput {
        /// The output's path.
        output: PathBuf,
        /// The input, as given.
        input: PathBuf,
    },
    /// The directory has no manifest: its run never finished (or was never made).
    #[error(
        "{}: no manifest, so the files there are not a finished run (interrupted, still running, or of an older version)",
        path.display()
    )]
    NoManifest {
        /// The manifest's path.
        path: PathBuf,
    },
    /// The manifest did not parse.
    #[error("{}: not a manifest", path.display())]
    BadManifest {
        /// The manifest's path.
        path: PathBuf,
        /// The error.
        #[source]
        source: serde_json::Error,
    },
    /// A file listed in the manifest differs from what the run wrote.
    #[error(
        "{}: {what} is {found}, the manifest says {expected}: the file was changed or replaced after the run",
        path.display()
    )]
    Changed {
        /// The file.
        path: PathBuf,
        /// `size` or `SHA-256`.
        what: &'static str,
        /// The manifest's value.
        expected: String,
        /// The file's.
        found: String,
    },
    /// A file the run read (its scenario, an arm's URDF) differs from what the run read: the
    /// results no longer belong to it.
    #[error(
        "{}: the run read this file with the SHA-256 {recorded}, it now has {now}: it was \
         changed after the run, whose results belong to the file as it was",
        path.display()
    )]
    InputChanged {
        /// The file, as the run named it.
        path: PathBuf,
        /// Its SHA-256 when the run began.
        recorded: String,
        /// Its SHA-256 now.
        now: String,
    },
}

fn overwrites(output: &Path, input: &Path) -> String {
    let same = if output == input {
        String::new()
    } else {
        format!(" (as {})", input.display())
    };
    format!(
        "{} is one of this run's inputs{same}: writing it would overwrite what the run reads; \
         write elsewhere",
        output.display()
    )
}

/// One file of a run, as the manifest lists it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FileRecord {
    /// The file's name in the output directory.
    pub name: String,
    /// Its size (bytes).
    pub bytes: u64,
    /// Its SHA-256, in lower-case hex.
    pub sha256: String,
}

/// A file a run read, as it was when the run began.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct InputRecord {
    /// The file, as the run named it (absolute when it was given so).
    pub path: String,
    /// Its size (bytes).
    pub bytes: u64,
    /// Its SHA-256, in lower-case hex.
    pub sha256: String,
}

/// The largest input whose digest the manifest records (bytes): the inputs are text files
/// (scenarios, URDF), far below it.
const MAX_INPUT_BYTES: u64 = 1 << 26;

/// The records of the regular files among `inputs` (a directory or a device is not recorded).
fn input_records(inputs: &[&Path]) -> Vec<InputRecord> {
    inputs
        .iter()
        .filter(|p| fs::metadata(p).is_ok_and(|m| m.is_file() && m.len() <= MAX_INPUT_BYTES))
        .filter_map(|p| {
            let (bytes, sha256) = hash_file(p).ok()?;
            Some(InputRecord {
                path: p.display().to_string(),
                bytes,
                sha256,
            })
        })
        .collect()
}

/// The manifest of a finished run: written last, so its presence means every file it lists was
/// complete under its final name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// What wrote the run (e.g. `xtask reproduce`).
    pub tool: String,
    /// The version of what wrote it.
    pub version: String,
    /// The command line of the process that wrote it.
    pub command: Vec<String>,
    /// When the run took its lock (s since the Unix epoch).
    pub started_unix_s: f64,
    /// When it wrote the manifest (s since the Unix epoch).
    pub finished_unix_s: f64,
    /// Every file of the run, by name.
    pub files: Vec<FileRecord>,
    /// What of the run did not complete (a simulation that stopped at a fault, with the fault):
    /// its files are whole, but they hold a partial result. Empty for a run that completed.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub incomplete: Vec<String>,
    /// The files the run read (its scenario files, an arm's URDF), as they were when it began;
    /// [`verify`] checks those it finds.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub inputs: Vec<InputRecord>,
}

/// A writer that hashes (SHA-256) and counts what passes through it to `inner`: the record of
/// a file as it is written, or a digest that a format keeps in its own text (a sweep's shard
/// closes with the SHA-256 of the lines before its last).
pub struct HashingWriter<W: Write> {
    inner: W,
    hasher: Sha256,
    bytes: u64,
}

impl<W: Write> HashingWriter<W> {
    /// A writer into `inner`, nothing hashed yet.
    pub fn new(inner: W) -> Self {
        Self {
            inner,
            hasher: Sha256::new(),
            bytes: 0,
        }
    }

    /// The bytes written so far.
    pub fn bytes(&self) -> u64 {
        self.bytes
    }

    /// The SHA-256 of what was written so far, in lower-case hex; writing may go on.
    pub fn sha256_hex(&self) -> String {
        hex(&self.hasher.clone().finalize())
    }

    /// The inner writer (what is written to it directly is not hashed).
    pub fn get_mut(&mut self) -> &mut W {
        &mut self.inner
    }
}

impl<W: Write> Write for HashingWriter<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.hasher.update(&buf[..n]);
        self.bytes += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.inner.flush()
    }
}

/// The SHA-256 of `data` in lower-case hex (64 digits), as the manifest records a file's.
pub fn sha256_hex(data: &[u8]) -> String {
    hex(&Sha256::digest(data))
}

fn hex(bytes: &[u8]) -> String {
    use std::fmt::Write as _;
    bytes.iter().fold(String::with_capacity(64), |mut s, b| {
        // Writing into a String cannot fail.
        let _ = write!(s, "{b:02x}");
        s
    })
}

fn io_err(path: &Path, op: &'static str) -> impl FnOnce(io::Error) -> OutputError {
    let path = path.to_path_buf();
    move |source| OutputError::Io { path, op, source }
}

/// A temporary name beside `path`, hidden, unique in this process, with `path`'s extension kept
/// (writers such as image encoders choose the format by it).
fn temp_path(path: &Path) -> PathBuf {
    static SEQ: AtomicU64 = AtomicU64::new(0);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = path
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    let seq = SEQ.fetch_add(1, Ordering::Relaxed);
    path.with_file_name(format!(
        ".{name}{TEMP_MARK}{}-{seq}{ext}",
        std::process::id()
    ))
}

/// What every temporary name holds after the final name.
const TEMP_MARK: &str = ".tmp-";

/// Refuse to write over a directory (or anything else that is not a file).
fn check_target(path: &Path) -> Result<(), OutputError> {
    match fs::symlink_metadata(path) {
        Ok(m) if !m.is_file() => Err(OutputError::NotAFile {
            path: path.to_path_buf(),
        }),
        _ => Ok(()),
    }
}

/// Move a finished temporary file into place, removing it if that fails.
fn commit(tmp: &Path, path: &Path) -> Result<(), OutputError> {
    fs::rename(tmp, path).map_err(|e| {
        let _ = fs::remove_file(tmp);
        io_err(path, "moving the finished file into place")(e)
    })
}

/// Write a file so that `path` holds either its old content or the whole new one, never a part:
/// `content` writes into a temporary file beside it, which is flushed to disk and renamed onto
/// `path`. On any error the temporary file is removed and `path` is untouched. Returns the
/// file's record (size and SHA-256 of what was written).
pub fn write_atomic(
    path: &Path,
    content: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> Result<FileRecord, OutputError> {
    check_target(path)?;
    let tmp = temp_path(path);
    let file = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&tmp)
        .map_err(io_err(path, "creating a temporary file beside it"))?;
    let mut w = HashingWriter::new(BufWriter::new(file));
    let written = content(&mut w).and_then(|()| w.flush());
    let synced = written.and_then(|()| w.inner.get_ref().sync_all());
    if let Err(e) = synced {
        drop(w);
        let _ = fs::remove_file(&tmp);
        return Err(io_err(path, "writing")(e));
    }
    let HashingWriter {
        inner,
        hasher,
        bytes,
    } = w;
    drop(inner);
    let record = FileRecord {
        name: file_name(path),
        bytes,
        sha256: hex(&hasher.finalize()),
    };
    commit(&tmp, path)?;
    Ok(record)
}

/// [`write_atomic`] for a writer that wants a path rather than a stream (an image encoder, say):
/// `content` writes the file at the temporary path it is given, which keeps `path`'s extension.
pub fn write_atomic_via(
    path: &Path,
    content: impl FnOnce(&Path) -> io::Result<()>,
) -> Result<FileRecord, OutputError> {
    check_target(path)?;
    let tmp = temp_path(path);
    let fail = |e: io::Error, tmp: &Path| {
        let _ = fs::remove_file(tmp);
        io_err(path, "writing")(e)
    };
    if let Err(e) = content(&tmp) {
        return Err(fail(e, &tmp));
    }
    let (bytes, sha256) = match hash_file(&tmp) {
        Ok(h) => h,
        Err(e) => return Err(fail(e, &tmp)),
    };
    if let Err(e) = File::open(&tmp).and_then(|f| f.sync_all()) {
        return Err(fail(e, &tmp));
    }
    commit(&tmp, path)?;
    Ok(FileRecord {
        name: file_name(path),
        bytes,
        sha256,
    })
}

fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Size and SHA-256 of a file.
fn hash_file(path: &Path) -> io::Result<(u64, String)> {
    let mut f = File::open(path)?;
    let mut hasher = Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    let mut bytes = 0u64;
    loop {
        let n = f.read(&mut buf)?;
        if n == 0 {
            break;
        }
        hasher.update(&buf[..n]);
        bytes += n as u64;
    }
    Ok((bytes, hex(&hasher.finalize())))
}

/// A plain file name: not empty, not `.`/`..`, no separator, not hidden (a leading `.` is the
/// mark of temporaries and locks).
fn check_name(name: &str) -> Result<(), OutputError> {
    let plain = !name.is_empty()
        && !name.starts_with('.')
        && !name.contains(['/', '\\', '\0'])
        && Path::new(name).file_name().is_some_and(|n| n == name);
    if plain {
        Ok(())
    } else {
        Err(OutputError::BadName { name: name.into() })
    }
}

/// `path` made absolute and free of `.`, `..` and links as far as it exists: its longest
/// existing ancestor canonicalised, the rest joined on.
fn resolved(path: &Path) -> PathBuf {
    let abs = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir().unwrap_or_default().join(path)
    };
    let mut rest = Vec::new();
    let mut base = abs.as_path();
    loop {
        if let Ok(c) = base.canonicalize() {
            return rest.iter().rev().fold(c, |p, n| p.join(n));
        }
        match (base.parent(), base.file_name()) {
            (Some(parent), Some(name)) => {
                rest.push(name.to_os_string());
                base = parent;
            }
            _ => return abs,
        }
    }
}

/// No name of `names` in `dir` is one of `inputs`.
fn check_inputs<'a>(
    dir: &Path,
    names: impl Iterator<Item = &'a &'a str>,
    inputs: &[&Path],
) -> Result<(), OutputError> {
    if inputs.is_empty() {
        return Ok(());
    }
    let inputs: Vec<(PathBuf, &Path)> = inputs.iter().map(|p| (resolved(p), *p)).collect();
    for name in names {
        let output = resolved(&dir.join(name));
        if let Some((_, input)) = inputs.iter().find(|(i, _)| *i == output) {
            return Err(OutputError::OverwritesInput {
                output: dir.join(name),
                input: input.to_path_buf(),
            });
        }
    }
    Ok(())
}

fn unix_s(t: SystemTime) -> f64 {
    t.duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// The outputs of one run in one directory: locked against a second run from
/// [`RunOutputs::begin`] until the value is dropped, each file written atomically, and the
/// manifest written by [`RunOutputs::finish`] after the last file. Files may be written from
/// several threads at once (`&self`).
#[derive(Debug)]
pub struct RunOutputs {
    dir: PathBuf,
    manifest: String,
    started: SystemTime,
    command: Vec<String>,
    /// Names taken by a write, finished or not.
    claimed: Mutex<Vec<String>>,
    /// The files written, in the order they were finished.
    files: Mutex<Vec<FileRecord>>,
    /// What did not complete ([`Manifest::incomplete`]).
    incomplete: Mutex<Vec<String>>,
    /// The files the run reads, as they were when it began ([`Manifest::inputs`]).
    inputs: Vec<InputRecord>,
    // Held for the lock; released when the value (or the process) goes.
    _lock: File,
}

impl RunOutputs {
    /// Start a run whose manifest is `dir/manifest`, before any of its work: create `dir`, take
    /// the lock `dir/.MANIFEST.lock` (refused with [`OutputError::InUse`] while another run holds
    /// it), check that each `planned` name is a plain file name, named once, not a directory
    /// there, and that the directory can be written (a probe file), remove the previous manifest
    /// (the directory holds no finished run until [`Self::finish`]) and the temporaries that an
    /// interrupted run left for the planned names.
    pub fn begin(
        dir: impl AsRef<Path>,
        manifest: &str,
        planned: &[&str],
    ) -> Result<Self, OutputError> {
        Self::begin_reading(dir, manifest, planned, &[])
    }

    /// [`Self::begin`] for a run that reads `inputs` (files or directories): refused with
    /// [`OutputError::OverwritesInput`], before anything is touched, when a planned file or the
    /// manifest is one of them (the same file by any path: they are compared canonicalised).
    pub fn begin_reading(
        dir: impl AsRef<Path>,
        manifest: &str,
        planned: &[&str],
        inputs: &[&Path],
    ) -> Result<Self, OutputError> {
        let dir = dir.as_ref().to_path_buf();
        check_name(manifest)?;
        check_inputs(
            &dir,
            planned.iter().chain(std::iter::once(&manifest)),
            inputs,
        )?;
        let mut names: Vec<&str> = Vec::with_capacity(planned.len() + 1);
        for &name in planned.iter().chain(std::iter::once(&manifest)) {
            check_name(name)?;
            if let Some(first) = names.iter().find(|n| n.eq_ignore_ascii_case(name)) {
                return Err(OutputError::Duplicate {
                    name: name.into(),
                    first: (*first).into(),
                });
            }
            names.push(name);
        }
        fs::create_dir_all(&dir).map_err(io_err(&dir, "creating the output directory"))?;
        let lock_path = dir.join(format!(".{manifest}.lock"));
        let lock = OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&lock_path)
            .map_err(io_err(&lock_path, "opening the lock file"))?;
        match lock.try_lock() {
            Ok(()) => {}
            Err(fs::TryLockError::WouldBlock) => {
                return Err(OutputError::InUse {
                    dir,
                    lock: lock_path,
                });
            }
            Err(fs::TryLockError::Error(e)) => {
                return Err(io_err(&lock_path, "locking")(e));
            }
        }
        for name in &names {
            check_target(&dir.join(name))?;
        }
        let probe = temp_path(&dir.join(manifest));
        File::create_new(&probe)
            .and_then(|f| f.sync_all())
            .map_err(io_err(
                &dir,
                "writing a probe file (is the directory writable?)",
            ))?;
        fs::remove_file(&probe).map_err(io_err(&probe, "removing the probe file"))?;
        let old = dir.join(manifest);
        if old.exists() {
            fs::remove_file(&old).map_err(io_err(&old, "removing the previous manifest"))?;
        }
        remove_temporaries(&dir, &names)?;
        Ok(Self {
            dir,
            manifest: manifest.into(),
            started: SystemTime::now(),
            command: std::env::args().collect(),
            claimed: Mutex::new(Vec::new()),
            files: Mutex::new(Vec::new()),
            incomplete: Mutex::new(Vec::new()),
            inputs: input_records(inputs),
            _lock: lock,
        })
    }

    /// [`Self::begin`] for a run whose one output is the file `path`; its manifest is
    /// `STEM.manifest.json` beside it. Returns the outputs and the file's name.
    pub fn single(path: &Path) -> Result<(Self, String), OutputError> {
        Self::single_reading(path, &[])
    }

    /// [`Self::single`] for a run that reads `inputs` ([`Self::begin_reading`]).
    pub fn single_reading(path: &Path, inputs: &[&Path]) -> Result<(Self, String), OutputError> {
        let name = file_name(path);
        check_name(&name)?;
        let stem = Path::new(&name)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| name.clone());
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let outputs = Self::begin_reading(dir, &format!("{stem}.manifest.json"), &[&name], inputs)?;
        Ok((outputs, name))
    }

    /// The output directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The path of output `name`.
    pub fn path(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    /// The files written so far, in the order they were finished.
    pub fn files(&self) -> Vec<FileRecord> {
        lock(&self.files).clone()
    }

    /// Take `name` for a write: refused if this run has taken it (or the manifest's name).
    fn claim(&self, name: &str) -> Result<PathBuf, OutputError> {
        check_name(name)?;
        let mut claimed = lock(&self.claimed);
        if let Some(first) = claimed
            .iter()
            .map(String::as_str)
            .chain(std::iter::once(self.manifest.as_str()))
            .find(|n| n.eq_ignore_ascii_case(name))
        {
            return Err(OutputError::Duplicate {
                name: name.into(),
                first: first.into(),
            });
        }
        claimed.push(name.into());
        Ok(self.path(name))
    }

    /// Write output `name` with [`write_atomic`] and list it. Returns its path.
    pub fn write(
        &self,
        name: &str,
        content: impl FnOnce(&mut dyn Write) -> io::Result<()>,
    ) -> Result<PathBuf, OutputError> {
        let path = self.claim(name)?;
        let record = write_atomic(&path, content)?;
        lock(&self.files).push(record);
        Ok(path)
    }

    /// Write output `name` with [`write_atomic_via`] and list it. Returns its path.
    pub fn write_via(
        &self,
        name: &str,
        content: impl FnOnce(&Path) -> io::Result<()>,
    ) -> Result<PathBuf, OutputError> {
        let path = self.claim(name)?;
        let record = write_atomic_via(&path, content)?;
        lock(&self.files).push(record);
        Ok(path)
    }

    /// Record that part of the run did not complete (`what`: which part and why, e.g. a
    /// simulation's fault), for the manifest: [`verify`] reports it, so that whole files of a
    /// partial result are not taken for a finished run's.
    pub fn mark_incomplete(&self, what: impl Into<String>) {
        lock(&self.incomplete).push(what.into());
    }

    /// Remove `name` if an earlier run left it and this run writes its content under another
    /// name (a complete trace replacing a partial one, say), so the directory never holds both.
    pub fn remove_stale(&self, name: &str) -> Result<(), OutputError> {
        check_name(name)?;
        let path = self.path(name);
        match fs::remove_file(&path) {
            Err(e) if e.kind() != io::ErrorKind::NotFound => {
                Err(io_err(&path, "removing an earlier run's file")(e))
            }
            _ => Ok(()),
        }
    }

    /// Write the manifest, last, and release the lock. Returns the manifest's path.
    pub fn finish(self, tool: &str, version: &str) -> Result<PathBuf, OutputError> {
        let manifest = Manifest {
            tool: tool.into(),
            version: version.into(),
            command: self.command.clone(),
            started_unix_s: unix_s(self.started),
            finished_unix_s: unix_s(SystemTime::now()),
            files: {
                let mut files = self.files();
                files.sort_by(|a, b| a.name.cmp(&b.name));
                files
            },
            incomplete: lock(&self.incomplete).clone(),
            inputs: self.inputs.clone(),
        };
        let path = self.path(&self.manifest);
        write_atomic(&path, |w| {
            serde_json::to_writer_pretty(&mut *w, &manifest)?;
            writeln!(w)
        })?;
        // Make the renames durable too. Directories cannot be opened for syncing everywhere
        // (Windows), and the files themselves are already on disk, so this is best effort.
        if let Ok(d) = File::open(&self.dir) {
            let _ = d.sync_all();
        }
        Ok(path)
    }
}

/// A list behind a mutex. A thread that panicked while holding it left the list whole (every
/// change is one push), so a poisoned lock is used as it is.
fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Remove the temporaries of `names` that a killed run left in `dir`.
fn remove_temporaries(dir: &Path, names: &[&str]) -> Result<(), OutputError> {
    let entries = fs::read_dir(dir).map_err(io_err(dir, "listing the output directory"))?;
    for entry in entries.flatten() {
        let file = entry.file_name();
        let file = file.to_string_lossy();
        let leftover = names.iter().any(|n| {
            file.strip_prefix('.')
                .and_then(|f| f.strip_prefix(n))
                .is_some_and(|rest| rest.starts_with(TEMP_MARK))
        });
        if leftover {
            let p = entry.path();
            fs::remove_file(&p).map_err(io_err(&p, "removing a leftover temporary file"))?;
        }
    }
    Ok(())
}

/// Read the manifest `dir/manifest` and check every file it lists: present, of the listed size
/// and SHA-256, and every input it records that is found here: unchanged since the run
/// ([`OutputError::InputChanged`]). Refused: a directory that does not exist, a manifest that
/// lists no file or an entry that is not a plain name inside the directory. Returns the
/// manifest, whose
/// [`Manifest::incomplete`] says whether the run's result is whole.
pub fn verify(dir: &Path, manifest: &str) -> Result<Manifest, OutputError> {
    check_name(manifest)?;
    if !dir.is_dir() {
        return Err(OutputError::NoDirectory {
            dir: dir.to_path_buf(),
        });
    }
    let path = dir.join(manifest);
    let text = match fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            return Err(OutputError::NoManifest { path });
        }
        Err(e) => return Err(io_err(&path, "reading the manifest")(e)),
    };
    let m: Manifest = serde_json::from_str(&text).map_err(|source| OutputError::BadManifest {
        path: path.clone(),
        source,
    })?;
    if m.files.is_empty() {
        return Err(OutputError::EmptyManifest { path });
    }
    for (i, f) in m.files.iter().enumerate() {
        // Only plain names inside the directory: a hand-made `../elsewhere/file` or `/etc/x`
        // is not of this run, and the manifest itself is not among its files.
        if check_name(&f.name).is_err()
            || f.name == manifest
            || m.files[..i].iter().any(|g| g.name == f.name)
        {
            return Err(OutputError::BadEntry {
                path,
                name: f.name.clone(),
            });
        }
    }
    for f in &m.files {
        let p = dir.join(&f.name);
        let (bytes, sha256) = hash_file(&p).map_err(io_err(&p, "reading a listed file"))?;
        if bytes != f.bytes {
            return Err(OutputError::Changed {
                path: p,
                what: "size",
                expected: f.bytes.to_string(),
                found: bytes.to_string(),
            });
        }
        if sha256 != f.sha256 {
            return Err(OutputError::Changed {
                path: p,
                what: "SHA-256",
                expected: f.sha256.clone(),
                found: sha256,
            });
        }
    }
    // An input not found here (the results moved to another machine) is not checked.
    for i in &m.inputs {
        let p = PathBuf::from(&i.path);
        if fs::metadata(&p).is_ok_and(|m| m.is_file())
            && let Ok((_, now)) = hash_file(&p)
            && now != i.sha256
        {
            return Err(OutputError::InputChanged {
                path: p,
                recorded: i.sha256.clone(),
                now,
            });
        }
    }
    Ok(m)
}

#[cfg(test)]
mod tests;
