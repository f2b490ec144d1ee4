//! The error of reading or building a scenario of any study, and the error of another crate
//! it shares.

/// Errors of reading or building a scenario: one variant per part of the scenario, each keeping
/// the error of the crate that refused the value as its [`std::error::Error::source`]. The
/// message of the whole chain, field and value included, is [`hri_config::chain`] (or `{:#}`
/// through `anyhow`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The TOML did not parse: bad syntax, a wrong type, a missing or unknown key (the source
    /// names it).
    #[error("scenario file")]
    Parse(#[source] toml::de::Error),
    /// A checkpoint could not be written as TOML.
    #[error("writing the checkpoint")]
    Write(#[source] toml::ser::Error),
    /// An array of the scenario has another number of elements than the field holds (a
    /// fixed-size array given too long or too short), from a file or from
    /// `with_value` alike.
    #[error("`{field}`: expected an array of {expected} elements, found {found}")]
    Shape {
        /// The array's dotted path, e.g. `robot.arm.link_masses_kg`.
        field: String,
        /// The length the field holds.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// A value of the scenario's own tables (`time`, `simulation`, `initial`, `desired`,
    /// `disturbances`, `name`) is out of its range.
    #[error(transparent)]
    Value(#[from] hri_config::ValueError),
    /// A rule across fields does not hold (the message names the fields and their values).
    #[error("invalid `{field}`: {message}")]
    Invalid {
        /// The field (TOML path).
        field: String,
        /// What is wrong, with the values.
        message: String,
    },
    /// The times give a trace larger than the simulator allows.
    #[error("`time.t_final_s` / `time.output_interval_s`")]
    Times(#[source] hri_sim::SimConfigError),
    /// The robot's parameters (`[robot.arm]`).
    #[error("in `robot.arm`")]
    Robot(#[source] hri_manipulator::ConfigError),
    /// No start posture of an arm puts its tool at the plan's start (`robot.start_posture_rad`,
    /// `initial.offset_m`): out of reach, or outside the joint limits (the source says which).
    #[error("`robot.start_posture_rad` / `initial.offset_m`: no start posture")]
    StartPosture(#[source] hri_manipulator::IkError),
    /// The arm cannot start at `initial.x_m` with `initial.x_dot_m_s`.
    #[error("`initial.x_m` / `initial.x_dot_m_s`: not a state the arm can start in")]
    Start(#[source] hri_manipulator::KinematicsError),
    /// The human limb (`[human]`).
    #[error("in `human`")]
    Human(#[source] hri_human::HumanConfigError),
    /// The inner loop (`[inner]`).
    #[error("in `inner`")]
    Inner(#[source] hri_blf::ConfigError),
    /// The reference model and outer loop (`[outer]`).
    #[error("in `outer`")]
    Outer(#[source] hri_impedance::ConfigError),
    /// The reference model's start (`initial.x_b_m`, `initial.x_b_dot_m_s`).
    #[error("`initial.x_b_m` / `initial.x_b_dot_m_s`")]
    OuterStart(#[source] hri_impedance::ConfigError),
    /// The fixed-at-start mode could not freeze the impedance at `t = 0`.
    #[error("in `outer`: the impedance frozen at t = 0")]
    Frozen(#[source] hri_impedance::StartError),
    /// A scenario file could not be read.
    #[error("cannot read the scenario file {path}")]
    Read {
        /// The file.
        path: String,
        /// Why (an `std::io::Error`).
        #[source]
        source: SharedError,
    },
    /// The arm's robot description (a study's own format, e.g. URDF) does not give the chain
    /// the scenario asks for: the source names the file, link, joint or value.
    #[error("`{field}` (robot description {description})")]
    Description {
        /// The field that chose the description (`robot.urdf`, `robot.model`, ...).
        field: String,
        /// The description: its file, or the bundled model's name.
        description: String,
        /// Why (the description crate's error).
        #[source]
        source: SharedError,
    },
}

/// The text of a scenario file ([`ScenarioError::Read`] when it cannot be read).
pub fn read_scenario_file(path: &std::path::Path) -> Result<String, ScenarioError> {
    hri_config::read_text_file(path, hri_config::MAX_TEXT_FILE_BYTES).map_err(|e| {
        ScenarioError::Read {
            path: path.display().to_string(),
            source: SharedError::new(e),
        }
    })
}

/// An error of a crate this one does not depend on (a robot description's), shared so that
/// [`ScenarioError`] stays `Clone`. It shows as the error it holds, keeps that error's
/// sources, and equals another when both hold the same message.
#[derive(Debug, Clone)]
pub struct SharedError(std::sync::Arc<dyn std::error::Error + Send + Sync + 'static>);

impl SharedError {
    /// Share `error`.
    pub fn new(error: impl std::error::Error + Send + Sync + 'static) -> Self {
        Self(std::sync::Arc::new(error))
    }

    /// The error held.
    pub fn get(&self) -> &(dyn std::error::Error + Send + Sync + 'static) {
        &*self.0
    }
}

impl std::fmt::Display for SharedError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}

impl std::error::Error for SharedError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.0.source()
    }
}

impl PartialEq for SharedError {
    fn eq(&self, other: &Self) -> bool {
        self.0.to_string() == other.0.to_string()
    }
}
