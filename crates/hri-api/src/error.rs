//! The boundary's error: one enum whose variants say what kind of mistake it is (each front end
//! maps a kind to its own form: a Python exception class, a C status), each keeping the
//! library's error as its source.

use hri_config::ValueError;
use hri_loop::ScenarioError;

/// Why a call of the boundary was refused. The message of the whole chain (field and value
/// included) is [`hri_config::chain`].
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ApiError {
    /// A scenario, a table or an option was refused: the source names the field and the value.
    #[error(transparent)]
    Config(Box<dyn std::error::Error + Send + Sync + 'static>),
    /// A value given directly (not in a file) is out of its range: the field and the value.
    #[error(transparent)]
    Value(#[from] ValueError),
    /// The study of an arm could not be derived from its file: the source names the option.
    #[error(transparent)]
    Derive(#[from] hri_arm::DeriveError),
    /// A file could not be read (missing, not a regular file, too large, not UTF-8).
    #[error(transparent)]
    Read(ScenarioError),
    /// An array of the wrong length.
    #[error("{name}: {len} values, expected {expected} ({what})")]
    Shape {
        /// The argument.
        name: String,
        /// Its length.
        len: usize,
        /// The length expected.
        expected: usize,
        /// What the values are (e.g. "one per joint").
        what: &'static str,
    },
    /// A value that must be finite is not.
    #[error("{name}[{index}] = {value} is not finite")]
    NonFinite {
        /// The argument.
        name: String,
        /// The element.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// The arm is singular here (no operational space, no forward dynamics).
    #[error("{what}: {detail}")]
    Singular {
        /// The function.
        what: &'static str,
        /// Why, with the values.
        detail: String,
    },
    /// An argument given directly is not one of its choices (a case, a bundled arm, a task
    /// dimension): the message names the argument, the value and the choices.
    #[error("{0}")]
    Choice(String),
    /// A run could not be done or read (an unknown trace channel, a sweep's rows).
    #[error("{0}")]
    Run(String),
}

impl ApiError {
    /// The option of the derived study that would avoid a [`ApiError::Derive`] refusal
    /// ([`hri_arm::DeriveError::option`]), for a front end to name in its own words (a flag,
    /// a keyword argument).
    pub fn option(&self) -> Option<&'static str> {
        match self {
            ApiError::Derive(e) => e.option(),
            _ => None,
        }
    }

    /// A configuration error of any library crate, kept as the source.
    pub fn config(e: impl std::error::Error + Send + Sync + 'static) -> Self {
        Self::Config(Box::new(e))
    }

    /// A rule of the boundary's own (which options go together), naming the field.
    pub fn invalid(field: &str, message: impl Into<String>) -> Self {
        Self::config(ScenarioError::Invalid {
            field: field.to_string(),
            message: message.into(),
        })
    }
}

impl From<ScenarioError> for ApiError {
    fn from(e: ScenarioError) -> Self {
        match e {
            ScenarioError::Read { .. } => Self::Read(e),
            e => Self::config(e),
        }
    }
}

/// The `N` values of `name` (its length checked; `what` says what they are in the message).
pub fn sized<'a>(
    name: &str,
    v: &'a [f64],
    expected: usize,
    what: &'static str,
) -> Result<&'a [f64], ApiError> {
    if v.len() == expected {
        Ok(v)
    } else {
        Err(ApiError::Shape {
            name: name.to_string(),
            len: v.len(),
            expected,
            what,
        })
    }
}

/// `v` if every value is finite, else the first that is not, named.
pub fn finite<'a>(name: &str, v: &'a [f64]) -> Result<&'a [f64], ApiError> {
    match v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        None => Ok(v),
        Some((index, &value)) => Err(ApiError::NonFinite {
            name: name.to_string(),
            index,
            value,
        }),
    }
}
