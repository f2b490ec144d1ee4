//! One value of a [`ScenarioConfig`] changed by its path in the scenario file's layout
//! (`inner.kappa_e_m`, `outer.mode.eta`, `simulation.integrator.dt_s`): what sweeps and
//! command-line overrides are made of.
//!
//! The configuration is written into TOML's data model, the value at the path replaced, and the
//! result read back exactly as a scenario file is read: an unknown key or a value of the wrong
//! type is refused with the path, and the ranges are checked, as for any configuration, when the
//! [`crate::Scenario`] is built.

use crate::config::ReadError;

/// Why a value could not be set.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum OverrideError {
    /// The path is empty or has an empty component (`a..b`).
    #[error("`{path}`: not a path (give dotted keys, e.g. `inner.kappa_e_m`)")]
    BadPath {
        /// The path as given.
        path: String,
    },
    /// A component before the last does not name a table of this configuration.
    #[error("`{path}`: this scenario has no table `{at}`{}", whole.as_ref().map_or(String::new(), |w| format!(": it is absent (an optional table); set it whole, e.g. `{w}`")))]
    NoTable {
        /// The path as given.
        path: String,
        /// The prefix that is not a table.
        at: String,
        /// For a table that is absent (not a value in its place), the assignment that sets it
        /// whole with this value (`robot.locked_joints={J=0}`).
        whole: Option<String>,
    },
    /// An array was given with another number of elements than the configuration holds.
    #[error("`{path}` = {value}: expected an array of {expected} elements, found {found}")]
    Shape {
        /// The array's path (the path set, or an element inside it).
        path: String,
        /// The value, in TOML syntax.
        value: String,
        /// The length the configuration holds.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// The configuration read back with the new value was refused (unknown key, wrong type).
    #[error("`{path}` = {value}: {message}")]
    Rejected {
        /// The path as given.
        path: String,
        /// The value, in TOML syntax.
        value: String,
        /// The reader's reason.
        message: String,
    },
}

/// Any scenario configuration `config` with the value at `path` (dotted keys, as in a scenario
/// file) set to `value`: a key missing from its table is added (an optional field); a number
/// given where the configuration holds an array of numbers sets every element (every axis of a
/// per-axis gain). The ranges are not checked here but when the study is built, as for a file.
/// [`crate::StudyConfig::with_value`] of every study.
pub fn with_value_in<T: serde::Serialize + serde::de::DeserializeOwned>(
    config: &T,
    path: &str,
    value: toml::Value,
) -> Result<T, OverrideError> {
    let mut root = to_value_of(config, path, &value)?;
    set_in(&mut root, path, &value).map_err(|e| hint_only_where_taken(config, e, &value))?;
    read_back(root, path, &value)
}

/// A [`OverrideError::NoTable`]'s hint (set the table whole) kept only where the
/// configuration takes the table whole: an absent optional table, not a misspelt key.
fn hint_only_where_taken<T: serde::Serialize + serde::de::DeserializeOwned>(
    config: &T,
    e: OverrideError,
    value: &toml::Value,
) -> OverrideError {
    let OverrideError::NoTable {
        path,
        at,
        whole: Some(w),
    } = e
    else {
        return e;
    };
    let table = path[at.len() + 1..]
        .rsplit('.')
        .fold(value.clone(), |v, k| {
            toml::Value::Table(toml::map::Map::from_iter([(k.to_owned(), v)]))
        });
    let takes_it = with_value_in(config, &at, table).is_ok();
    OverrideError::NoTable {
        path,
        at,
        whole: takes_it.then_some(w),
    }
}

/// The value at `path` (dotted keys) of any scenario configuration, as the file would hold it;
/// `None` for a path it does not have ([`crate::StudyConfig::value_at`]).
pub fn value_at_in<T: serde::Serialize>(config: &T, path: &str) -> Option<toml::Value> {
    let root = toml::Value::try_from(config).ok()?;
    path.split('.').try_fold(&root, |v, k| v.get(k)).cloned()
}

/// Any scenario configuration with every `(path, value)` set as [`with_value_in`] sets one, in
/// order, with one write and one read of the whole configuration instead of one per value;
/// an error is the first value's that [`with_value_in`] would refuse
/// ([`crate::StudyConfig::with_values`]).
pub fn with_values_in<'a, T: serde::Serialize + serde::de::DeserializeOwned + Clone>(
    config: &T,
    values: impl IntoIterator<Item = (&'a str, toml::Value)> + Clone,
) -> Result<T, OverrideError> {
    let mut iter = values.clone().into_iter().peekable();
    let Some((first_path, first_value)) = iter.peek().cloned() else {
        return Ok(config.clone());
    };
    let mut root = to_value_of(config, first_path, &first_value)?;
    for (path, value) in iter {
        set_in(&mut root, path, &value).map_err(|e| hint_only_where_taken(config, e, &value))?;
    }
    read_back(root, first_path, &first_value).or_else(|_| {
        // Which value was refused: apply them one at a time for its own error.
        values
            .into_iter()
            .try_fold(config.clone(), |c, (path, value)| {
                with_value_in(&c, path, value)
            })
    })
}

/// A configuration in TOML's data model (the error, unexpected, names `path`).
fn to_value_of<T: serde::Serialize>(
    config: &T,
    path: &str,
    value: &toml::Value,
) -> Result<toml::Value, OverrideError> {
    toml::Value::try_from(config).map_err(|e| OverrideError::Rejected {
        path: path.into(),
        value: value.to_string(),
        message: format!("writing: {e}"),
    })
}

/// Set `value` at `path` in the configuration's TOML (a number for an array of numbers sets
/// every element).
fn set_in(root: &mut toml::Value, path: &str, value: &toml::Value) -> Result<(), OverrideError> {
    let keys: Vec<&str> = path.split('.').collect();
    if keys.iter().any(|k| k.is_empty()) {
        return Err(OverrideError::BadPath { path: path.into() });
    }
    let (last, parents) = keys
        .split_last()
        .ok_or_else(|| OverrideError::BadPath { path: path.into() })?;
    let mut table = root;
    for (i, k) in parents.iter().enumerate() {
        table = match table.get_mut(*k) {
            Some(t @ toml::Value::Table(_)) => t,
            found => {
                let at = keys[..=i].join(".");
                let whole = found
                    .is_none()
                    .then(|| format!("{at}={{{}={value}}}", keys[i + 1..].join(".")));
                return Err(OverrideError::NoTable {
                    path: path.into(),
                    at,
                    whole,
                });
            }
        };
    }
    let toml::Value::Table(t) = table else {
        // Only the root can get here without being a table, and a configuration is one.
        return Err(OverrideError::Rejected {
            path: path.into(),
            value: value.to_string(),
            message: "the configuration is not a table".into(),
        });
    };
    let new = match (t.get(*last), value) {
        (Some(toml::Value::Array(old)), toml::Value::Float(_) | toml::Value::Integer(_))
            if !old.is_empty()
                && old
                    .iter()
                    .all(|v| matches!(v, toml::Value::Float(_) | toml::Value::Integer(_))) =>
        {
            toml::Value::Array(vec![value.clone(); old.len()])
        }
        _ => value.clone(),
    };
    t.insert((*last).to_string(), new);
    Ok(())
}

/// Read the changed TOML back exactly as a file is read (the same reader and the same shape
/// check), so a value is accepted if and only if it would be accepted in a file; an error names
/// `path` and `value`.
fn read_back<T: serde::de::DeserializeOwned>(
    root: toml::Value,
    path: &str,
    value: &toml::Value,
) -> Result<T, OverrideError> {
    let rejected = |message: String| OverrideError::Rejected {
        path: path.into(),
        value: value.to_string(),
        message,
    };
    let toml::Value::Table(given) = root else {
        return Err(rejected("the configuration is not a table".into()));
    };
    match crate::config::read_strict::<T>(given) {
        Ok(config) => Ok(config),
        Err(ReadError::Shape(crate::error::ScenarioError::Shape {
            field,
            expected,
            found,
        })) => Err(OverrideError::Shape {
            path: field,
            value: value.to_string(),
            expected,
            found,
        }),
        Err(ReadError::Shape(e)) => Err(rejected(e.to_string())),
        Err(ReadError::Toml(e)) => Err(rejected(e.message().trim_end().to_string())),
    }
}
