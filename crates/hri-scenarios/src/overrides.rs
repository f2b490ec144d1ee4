//! A planar configuration's values by path ([`hri_loop::with_value_in`] and its kin, on
//! [`ScenarioConfig`]).

use crate::ScenarioConfig;
use hri_loop::{OverrideError, value_at_in, with_value_in, with_values_in};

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
