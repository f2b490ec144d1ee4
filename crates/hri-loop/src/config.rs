//! The configuration every study shares: the run's times, the simulation (integrator, loop
//! kind), the human limb, and the strict reader of a study's TOML.

use hri_human::PaperGains;
use hri_sim::Dopri5Config;
use serde::{Deserialize, Serialize};

/// Times of a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeConfig {
    /// Final time `t_f` (s), `> 0`. The paper does not state it; canonical 50 s.
    pub t_final_s: f64,
    /// Trace output interval (s).
    pub output_interval_s: f64,
    /// Metrics "after settling" are taken from the first output time at or after this (s).
    #[serde(default = "default_settle")]
    pub settle_time_s: f64,
}

fn default_settle() -> f64 {
    2.0
}

impl TimeConfig {
    /// Set the final time to `t_final_s` (a short look, a sweep's runs). The metrics "after
    /// settling" need a settle time below the final time: a settle time at or past a finite,
    /// positive `t_final_s` is lowered to half of it (the run keeps its second half), and the
    /// lowered value is returned so that the caller says so. The values are checked later, with
    /// the rest of the scenario.
    pub fn set_final_time(&mut self, t_final_s: f64) -> Option<f64> {
        self.t_final_s = t_final_s;
        let t = t_final_s;
        (t.is_finite() && t > 0.0 && self.settle_time_s >= t).then(|| {
            self.settle_time_s = 0.5 * t;
            self.settle_time_s
        })
    }
}

/// The integrator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum IntegratorConfig {
    /// Fixed-step RK4.
    Rk4 {
        /// Step (s).
        dt_s: f64,
    },
    /// Adaptive Dormand-Prince 5(4).
    Dopri5 {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
        /// Largest step (s).
        #[serde(default)]
        h_max_s: Option<f64>,
        /// The most steps (accepted and rejected) the run may take before it stops with a
        /// named failure; none: 10⁸.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        max_steps: Option<u64>,
    },
}

impl IntegratorConfig {
    pub(crate) fn dopri(&self) -> Option<Dopri5Config> {
        match *self {
            IntegratorConfig::Rk4 { .. } => None,
            IntegratorConfig::Dopri5 {
                rtol,
                atol,
                h_max_s,
                max_steps,
            } => {
                let mut c = Dopri5Config::with_tolerances(rtol, atol);
                c.h_max_s = h_max_s;
                if let Some(n) = max_steps {
                    c.max_steps = n;
                }
                Some(c)
            }
        }
    }
}

/// Continuous (the paper's setting) or sampled-data (a real robot's).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum LoopConfig {
    /// Plant, reference model and both networks integrated together.
    Continuous,
    /// Controllers evaluated at `rate_hz`, torque held between samples (zero-order hold),
    /// controller states advanced by forward Euler at the controller rate; the plant is
    /// integrated by the configured integrator within each period.
    Sampled {
        /// Controller rate (Hz), `> 0`.
        rate_hz: f64,
    },
}

/// How the loop is simulated.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationConfig {
    /// Continuous or sampled-data.
    #[serde(rename = "loop")]
    pub loop_kind: LoopConfig,
    /// The integrator.
    pub integrator: IntegratorConfig,
}

/// The human limb, in `M` task axes (2 for the planar study, 3 for an arm in space: model (4)
/// per Cartesian axis).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum HumanConfig<const M: usize = 2> {
    /// Eq. (4) with the paper's time-varying gains, the same on every axis.
    Paper {
        /// The gain schedule (`[human.gains]`).
        gains: PaperGains,
        /// Interval during which the human lets go (`f_H = 0`), `[start, end]` (s).
        #[serde(default)]
        release_s: Option<[f64; 2]>,
        /// Diagonal limb mass `M_H` of the full model (3) (kg), engaged with the same onset ramp
        /// `K_in` as the gains; zero (the default) is model (4). Needs the sampled loop.
        #[serde(default = "crate::arrays::zeros", with = "crate::arrays")]
        limb_mass_kg: [f64; M],
    },
    /// Eq. (4) with constant diagonal gains.
    Constant {
        /// Diagonal of `C_H` (N·s/m).
        #[serde(with = "crate::arrays")]
        damping_n_s_m: [f64; M],
        /// Diagonal of `G_H` (N/m).
        #[serde(with = "crate::arrays")]
        stiffness_n_m: [f64; M],
        /// Interval during which the human lets go (`f_H = 0`), `[start, end]` (s).
        #[serde(default)]
        release_s: Option<[f64; 2]>,
        /// Diagonal limb mass `M_H` of the full model (3) (kg); zero (the default) is model (4).
        /// Needs the sampled loop.
        #[serde(default = "crate::arrays::zeros", with = "crate::arrays")]
        limb_mass_kg: [f64; M],
    },
}

/// Read any scenario configuration `T` from TOML text (each study's
/// [`crate::StudyConfig::from_toml`]): strictly (an array must have exactly its field's length), an error naming the
/// key, or the array whose length alone is wrong with its lengths
/// ([`crate::error::ScenarioError::Shape`]). For scenario kinds of other crates (`hri-arm`'s).
pub fn read_config<T: serde::de::DeserializeOwned>(
    text: &str,
) -> Result<T, crate::error::ScenarioError> {
    let parse = crate::error::ScenarioError::Parse;
    let given: toml::Table = toml::from_str(text).map_err(parse)?;
    read_strict(given).map_err(|e| match e {
        ReadError::Shape(e) => e,
        ReadError::Toml(e) => parse(e),
    })
}

/// The one reader behind every way into a configuration (a file, `with_value`), so that both
/// accept and refuse the same values with the same words: it reads the table strictly (an
/// array must have exactly the length of its field: TOML's reader of text would drop extra
/// elements silently); when it refuses, the array whose length alone is wrong, if there is
/// one, is named with its expected and found lengths.
pub(crate) fn read_strict<T: serde::de::DeserializeOwned>(
    given: toml::Table,
) -> Result<T, ReadError> {
    // Kept for the error path only: reading consumes the table.
    let copy = given.clone();
    toml::Value::Table(given).try_into::<T>().map_err(|e| {
        // Only a refusal of an array's length is looked for among the arrays: another error
        // (an unknown name in a list, say) may also vanish when its array is emptied, and
        // would be misnamed as a length.
        if e.message().contains("invalid length") {
            locate_shape_error::<T>(&copy).map_or(ReadError::Toml(e), ReadError::Shape)
        } else if let Some(path) = unknown_key_path(e.message(), &copy)
            .filter(|p| !e.to_string().contains(&format!("in `{}`", parent(p))))
        {
            // The reader names the table of an unknown key inside a tagged enum's table by the
            // enum's (`outer.mode` for `outer.mode.network.bogus`): the key's own path says it.
            ReadError::Shape(crate::error::ScenarioError::Invalid {
                field: path,
                message: e.message().trim_end().to_string(),
            })
        } else {
            ReadError::Toml(e)
        }
    })
}

/// The table a dotted path is in (`""` for a top-level key).
fn parent(path: &str) -> &str {
    path.rsplit_once('.').map_or("", |(p, _)| p)
}

/// The one path of `table` that ends in the key an "unknown field" refusal names.
fn unknown_key_path(message: &str, table: &toml::Table) -> Option<String> {
    let key = message.strip_prefix("unknown field `")?.split('`').next()?;
    fn find(prefix: &str, t: &toml::Table, key: &str, out: &mut Vec<String>) {
        for (k, v) in t {
            let path = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            if k == key {
                out.push(path.clone());
            }
            if let toml::Value::Table(inner) = v {
                find(&path, inner, key, out);
            }
        }
    }
    let mut paths = Vec::new();
    find("", table, key, &mut paths);
    (paths.len() == 1).then(|| paths.remove(0))
}

/// Why [`read_strict`] refused a configuration.
pub(crate) enum ReadError {
    /// An array of the wrong length ([`crate::error::ScenarioError::Shape`]).
    Shape(crate::error::ScenarioError),
    /// Anything else the TOML reader refused.
    Toml(toml::de::Error),
}

/// Every array of `table` (outside arrays), by dotted path.
fn array_paths(prefix: &str, table: &toml::Table, out: &mut Vec<(String, usize)>) {
    for (k, v) in table {
        let path = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            toml::Value::Table(t) => array_paths(&path, t, out),
            toml::Value::Array(a) => out.push((path, a.len())),
            _ => {}
        }
    }
}

/// For a configuration the reader refused: the array whose length alone is wrong, found by
/// reading `given` again with that array shortened or lengthened (its first element repeated).
/// Only on the error path, and cheap there (a few dozen reads of a small table).
fn locate_shape_error<T: serde::de::DeserializeOwned>(
    given: &toml::Table,
) -> Option<crate::error::ScenarioError> {
    let mut arrays = Vec::new();
    array_paths("", given, &mut arrays);
    for (path, found) in arrays {
        for expected in (0..=found + 8).filter(|&n| n != found) {
            let mut t = given.clone();
            let mut v = t.get_mut(path.split('.').next()?)?;
            for k in path.split('.').skip(1) {
                v = v.get_mut(k)?;
            }
            let toml::Value::Array(a) = v else {
                return None;
            };
            let Some(first) = a.first().cloned() else {
                break;
            };
            a.resize(expected, first);
            if toml::Value::Table(t).try_into::<T>().is_ok() {
                return Some(crate::error::ScenarioError::Shape {
                    field: path,
                    expected,
                    found,
                });
            }
        }
    }
    None
}
