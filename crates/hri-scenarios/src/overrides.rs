//! One value of a [`ScenarioConfig`] changed by its path in the scenario file's layout
//! (`inner.kappa_e_m`, `outer.mode.eta`, `simulation.integrator.dt_s`): what sweeps and
//! command-line overrides are made of.
//!
//! The configuration is written into TOML's data model, the value at the path replaced, and the
//! result read back exactly as a scenario file is read: an unknown key or a value of the wrong
//! type is refused with the path, and the ranges are checked, as for any configuration, when the
//! [`crate::Scenario`] is built.

use crate::ScenarioConfig;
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
    #[error("`{path}`: this scenario has no table `{at}`")]
    NoTable {
        /// The path as given.
        path: String,
        /// The prefix that is not a table.
        at: String,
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

impl ScenarioConfig {
    /// The value at `path` (dotted keys, as in a scenario file), as the file would hold it;
    /// `None` for a path this configuration does not have (or an optional field it leaves out).
    pub fn value_at(&self, path: &str) -> Option<toml::Value> {
        value_at_in(self, path)
    }

    /// This configuration with the value at `path` (dotted keys, as in a scenario file) set to
    /// `value`. A key missing from its table is added (an optional field, e.g.
    /// `disturbances.force_limit_n`); a number given where the configuration holds an array of
    /// numbers sets every element (both axes of a per-axis gain, e.g. `outer.mode.eta`). The
    /// ranges are not checked here but by [`crate::Scenario::new`], as for a file.
    ///
    /// ```
    /// use hri_scenarios::{Scenario, paper_adaptive_config, toml::Value};
    ///
    /// let cfg = paper_adaptive_config()
    ///     .with_value("outer.mode.eta", Value::Float(0.3))? // both axes
    ///     .with_value("time.t_final_s", Value::Float(5.0))?;
    /// assert!(Scenario::new(cfg).is_ok());
    /// let e = paper_adaptive_config().with_value("inner.kapa_e_m", Value::Float(1.0));
    /// assert!(e.unwrap_err().to_string().contains("inner.kapa_e_m"));
    /// # Ok::<(), hri_scenarios::OverrideError>(())
    /// ```
    pub fn with_value(&self, path: &str, value: toml::Value) -> Result<Self, OverrideError> {
        with_value_in(self, path, value)
    }

    /// This configuration with every `(path, value)` set as [`Self::with_value`] sets one, in
    /// order, with one write and one read of the whole configuration instead of one per value
    /// (what a sweep's variant is built with). An error is the first value's that
    /// [`Self::with_value`] would refuse, applied one after the other.
    pub fn with_values<'a>(
        &self,
        values: impl IntoIterator<Item = (&'a str, toml::Value)> + Clone,
    ) -> Result<Self, OverrideError> {
        with_values_in(self, values)
    }
}

/// Any scenario configuration `config` with the value at `path` set to `value`, as
/// [`ScenarioConfig::with_value`] sets one of a planar scenario (for scenario kinds of other
/// crates, `hri-arm`'s).
pub fn with_value_in<T: serde::Serialize + serde::de::DeserializeOwned>(
    config: &T,
    path: &str,
    value: toml::Value,
) -> Result<T, OverrideError> {
    let mut root = to_value_of(config, path, &value)?;
    set_in(&mut root, path, &value)?;
    read_back(root, path, &value)
}

/// The value at `path` of any scenario configuration, as [`ScenarioConfig::value_at`] finds it.
pub(crate) fn value_at_in<T: serde::Serialize>(config: &T, path: &str) -> Option<toml::Value> {
    let root = toml::Value::try_from(config).ok()?;
    path.split('.').try_fold(&root, |v, k| v.get(k)).cloned()
}

/// Any scenario configuration with every `(path, value)` set, as
/// [`ScenarioConfig::with_values`] sets them on a planar one.
pub(crate) fn with_values_in<'a, T: serde::Serialize + serde::de::DeserializeOwned + Clone>(
    config: &T,
    values: impl IntoIterator<Item = (&'a str, toml::Value)> + Clone,
) -> Result<T, OverrideError> {
    let mut iter = values.clone().into_iter().peekable();
    let Some((first_path, first_value)) = iter.peek().cloned() else {
        return Ok(config.clone());
    };
    let mut root = to_value_of(config, first_path, &first_value)?;
    for (path, value) in iter {
        set_in(&mut root, path, &value)?;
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
            _ => {
                return Err(OverrideError::NoTable {
                    path: path.into(),
                    at: keys[..=i].join("."),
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
        Err(ReadError::Shape(crate::ScenarioError::Shape {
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

#[cfg(test)]
mod tests {
    use crate::{Scenario, paper_adaptive_config, paper_fixed_config};
    use hri_impedance::ImpedanceMode;

    #[test]
    fn the_paper_configurations_survive_the_round_trip() {
        for c in [paper_adaptive_config(), paper_fixed_config()] {
            let same = c
                .with_value("inner.kappa_e_m", toml::Value::Float(c.inner.kappa_e_m))
                .unwrap();
            assert_eq!(same, c);
        }
    }

    #[test]
    fn scalars_arrays_options_and_strings_are_set() {
        let c = paper_adaptive_config();
        let d = c
            .with_value("inner.kappa_e_m", toml::Value::Float(0.8))
            .unwrap();
        assert_eq!(d.inner.kappa_e_m, 0.8);
        // A number for an array of numbers: every axis.
        let d = c
            .with_value("outer.mode.eta", toml::Value::Float(0.3))
            .unwrap();
        let ImpedanceMode::Adaptive { eta, .. } = &d.outer.mode else {
            panic!("adaptive")
        };
        assert_eq!(eta, &vec![0.3, 0.3]);
        // An integer where a float is expected, as in a file.
        let d = c.with_value("inner.k1", toml::Value::Integer(7)).unwrap();
        assert_eq!(d.inner.k1, vec![7.0, 7.0]);
        // An array sets the array.
        let arr = toml::Value::Array(vec![toml::Value::Float(0.1), toml::Value::Float(0.2)]);
        let d = c.with_value("outer.mode.eta", arr).unwrap();
        let ImpedanceMode::Adaptive { eta, .. } = &d.outer.mode else {
            panic!("adaptive")
        };
        assert_eq!(eta, &vec![0.1, 0.2]);
        // An optional field absent from the file.
        let d = c
            .with_value("disturbances.force_limit_n", toml::Value::Float(50.0))
            .unwrap();
        assert_eq!(d.disturbances.force_limit_n, Some(50.0));
        // A string.
        let d = c
            .with_value("inner.law", toml::Value::String("quadratic".into()))
            .unwrap();
        assert_ne!(d.inner.law, c.inner.law);
        assert!(Scenario::new(d).is_ok());
    }

    #[test]
    fn many_values_at_once_are_the_values_one_after_the_other() {
        let c = paper_adaptive_config();
        let values = [
            ("inner.kappa_e_m", toml::Value::Float(0.8)),
            ("outer.mode.eta", toml::Value::Float(0.3)),
            ("inner.law", toml::Value::String("quadratic".into())),
            ("disturbances.force_limit_n", toml::Value::Float(50.0)),
        ];
        let one_by_one = values
            .iter()
            .cloned()
            .try_fold(c.clone(), |c, (p, v)| c.with_value(p, v))
            .unwrap();
        assert_eq!(c.with_values(values.iter().cloned()).unwrap(), one_by_one);
        assert_eq!(c.with_values(std::iter::empty()).unwrap(), c);
        // The error is the refused value's own, wherever it comes.
        let bad = [
            ("inner.kappa_e_m", toml::Value::Float(0.8)),
            ("inner.law", toml::Value::String("nosuch".into())),
        ];
        let e = c.with_values(bad.iter().cloned()).unwrap_err();
        assert_eq!(e, c.with_value(bad[1].0, bad[1].1.clone()).unwrap_err());
        let e = c
            .with_values([("inner.nosuch.x", toml::Value::Float(1.0))])
            .unwrap_err();
        assert!(matches!(e, super::OverrideError::NoTable { .. }), "{e:?}");
    }

    #[test]
    fn values_are_read_by_their_path() {
        let c = paper_adaptive_config();
        assert_eq!(
            c.value_at("inner.network.nodes"),
            Some(toml::Value::Integer(20))
        );
        assert_eq!(c.value_at("inner.kappa_e_m"), Some(toml::Value::Float(1.0)));
        assert_eq!(
            c.value_at("outer.mode.kind"),
            Some(toml::Value::String("adaptive".into()))
        );
        assert_eq!(c.value_at("inner.nosuch"), None);
        assert_eq!(c.value_at("disturbances.force_limit_n"), None);
        assert_eq!(c.value_at(""), None);
    }

    #[test]
    fn bad_paths_and_values_name_the_path() {
        let c = paper_adaptive_config();
        let f = toml::Value::Float(1.0);
        for (path, value, want) in [
            ("", f.clone(), "not a path"),
            ("inner..k1", f.clone(), "not a path"),
            ("inner.kappa_e_m.x", f.clone(), "no table `inner.kappa_e_m`"),
            ("nosuch.key", f.clone(), "no table `nosuch`"),
            ("inner.kappa_typo", f.clone(), "kappa_typo"),
            (
                "inner.kappa_e_m",
                toml::Value::String("big".into()),
                "inner.kappa_e_m",
            ),
            ("inner.law", f.clone(), "inner.law"),
        ] {
            let e = c.with_value(path, value).unwrap_err().to_string();
            assert!(e.contains(want), "{path}: {e}");
            assert!(e.contains(&format!("`{path}`")), "{path}: {e}");
        }
        // Ranges are the scenario's to check, with the field's name.
        let d = c
            .with_value("inner.kappa_e_m", toml::Value::Float(-1.0))
            .unwrap();
        let e = Scenario::new(d).unwrap_err();
        assert!(
            matches!(&e, crate::ScenarioError::Inner(hri_blf::ConfigError::Value(v))
                if v.field == "kappa_e_m"),
            "{e:?}"
        );
    }
}
