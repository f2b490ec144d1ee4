//! Why a sweep could not be built or run.

use hri_scenarios::OverrideError;

/// A sweep refused before anything runs, with the option and the value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SweepError {
    /// Not `PATH=VALUE`.
    #[error("{option} `{text}`: expected PATH=VALUE, e.g. inner.kappa_e_m=1.2")]
    Assignment {
        /// The option (`--set`, `--grid`, `--vary`).
        option: &'static str,
        /// What was given.
        text: String,
    },
    /// A value that is neither TOML nor a bare word.
    #[error(
        "{option} {path}=`{text}`: not a TOML value (a text with characters beyond letters, digits, `-` and `_` is quoted: {option} '{path}=\"{text}\"')"
    )]
    NotAValue {
        /// The option.
        option: &'static str,
        /// The path.
        path: String,
        /// The value as given.
        text: String,
    },
    /// A range not of the form `LO:HI[:log]`.
    #[error("--vary {path}=`{range}`: expected LO:HI or LO:HI:log, e.g. 0.1:0.9")]
    VaryForm {
        /// The path.
        path: String,
        /// The range as given.
        range: String,
    },
    /// A range end that is not a finite number.
    #[error("--vary {path}: `{text}` is not a finite number")]
    NotANumber {
        /// The path.
        path: String,
        /// The end as given.
        text: String,
    },
    /// A range that cannot be drawn from.
    #[error("--vary {path}={lo}:{hi}: {problem}")]
    Range {
        /// The path.
        path: String,
        /// The lower end.
        lo: f64,
        /// The upper end.
        hi: f64,
        /// What is wrong.
        problem: &'static str,
    },
    /// A range given for a value that is not a number (a choice, a switch, a name).
    #[error(
        "--vary {path}: `{path}` is {what} (now {current}), not a number, so it cannot be drawn \
         from a range: {hint}"
    )]
    NotDrawable {
        /// The path.
        path: String,
        /// What the value is (`a choice`, `true or false`).
        what: &'static str,
        /// What to give instead.
        hint: &'static str,
        /// Its value in the base, in TOML syntax.
        current: String,
    },
    /// A path varied twice.
    #[error("`{path}` is given twice in --grid/--vary: give each path once")]
    Twice {
        /// The path.
        path: String,
    },
    /// A path both set and varied.
    #[error("--set {path}: also varied (--grid/--vary); give it once")]
    SetAndVaried {
        /// The path.
        path: String,
    },
    /// A base scenario of the user's with nothing to vary.
    #[error(
        "a scenario file without --vary or --grid: say what varies (the default variation is \
         of the paper's adaptive case)"
    )]
    NothingVaries,
    /// No base scenario for a study that has no canonical one (an arm's).
    #[error(
        "no base scenario: this study has no canonical scenario to vary (the planar study's is \
         the paper's adaptive case); give one (--config FILE)"
    )]
    NoBase,
    /// Draws asked for where nothing is drawn.
    #[error("--n with --grid and no --vary: the grid alone sets the number of variants")]
    DrawsWithGridOnly,
    /// No variant at all.
    #[error("--n 0 or an empty grid: a sweep needs at least one variant")]
    NoDraws,
    /// More variants than a 64-bit count holds.
    #[error("more than 2^64 variants (the grids' combinations times --n)")]
    TooMany,
    /// A value the scenario does not take at its path (the path, the value and the reason are
    /// the source's).
    #[error("{option}")]
    Override {
        /// The option.
        option: &'static str,
        /// The scenario's reason, with the path and value.
        #[source]
        source: OverrideError,
    },
    /// A variant's value the scenario does not take (cannot happen after the checks of
    /// [`crate::SweepInput::build`]; kept for a complete answer).
    #[error("variant {k}")]
    Variant {
        /// The variant.
        k: u64,
        /// The scenario's reason.
        #[source]
        source: OverrideError,
    },
    /// A variant beyond the sweep.
    #[error("variant {k}: the sweep has {len} (0 to {})", len.saturating_sub(1))]
    NoSuchVariant {
        /// The index asked for.
        k: u64,
        /// The sweep's length.
        len: u64,
    },
    /// Every variant's configuration is invalid.
    #[error("every variant is invalid ({given}); the first: {first}")]
    AllInvalid {
        /// What was given for every variant.
        given: String,
        /// The first variant's error, field and value.
        first: String,
    },
    /// A shard that is not `I/N` with `I < N`.
    #[error("--shard {text}: {problem}")]
    Shard {
        /// What was given.
        text: String,
        /// What is wrong.
        problem: &'static str,
    },
    /// A Slurm job-array variable that a shard needs is not set while another is.
    #[error(
        "{given}={value} is set but {missing} is not: a job array's task needs both to know its \
         shard; pass --shard I/N to say it, or unset {given} to run the whole sweep"
    )]
    SlurmIncomplete {
        /// The variable that is set.
        given: &'static str,
        /// Its value.
        value: String,
        /// The one that is missing.
        missing: &'static str,
    },
    /// A Slurm job-array variable that does not give a shard.
    #[error("{variable}={value}: {problem}")]
    Slurm {
        /// The variable.
        variable: &'static str,
        /// Its value.
        value: String,
        /// What is wrong.
        problem: &'static str,
    },
    /// The definition could not be serialised for its hash (a non-finite number in it).
    #[error("the sweep's definition cannot be hashed: {message}")]
    Definition {
        /// The serialiser's reason.
        message: String,
    },
}
