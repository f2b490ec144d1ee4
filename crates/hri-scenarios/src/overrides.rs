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
