//! A scenario of any study (the planar arm of the paper, or an arm in 3-D), its kind found once
//! from its text; its runs, its sweeps, the pair of a study (fixed against adaptive), and the
//! controller and arm it describes.

use crate::arm::Arm;
use crate::controller::ControllerSpec;
use crate::error::ApiError;
use hri_arm::{
    ArmScenario, ArmScenarioConfig, ArmStudyOptions, BundledArm, DerivedStudy, PoseScenario,
};
use hri_loop::sweep::{AnyMetrics, SweepResult, Sweepable};
use hri_loop::{JointPeaks, Metrics, RunFailure, ScenarioRun, Study, StudyConfig, Trace};
use hri_scenarios::{Scenario as PlanarScenario, ScenarioConfig};
use hri_sweep::SweepInput;
use std::sync::Arc;

/// Which study a scenario file is: the one rule, read from the text once.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StudyKind {
    /// The paper's planar two-link arm (`[robot.arm]`): a 2-axis task.
    Planar,
    /// An arm in 3-D (`[robot]` names a `model` or a `urdf`): a 3-axis task, the tool point.
    Arm,
    /// An arm in 3-D with `[pose]`: a 6-axis task, the tool's whole pose (beyond the paper).
    Pose,
}

impl StudyKind {
    /// The kind of a scenario file's text.
    pub fn of(text: &str) -> Self {
        if hri_arm::is_pose_scenario(text) {
            StudyKind::Pose
        } else if hri_arm::is_arm_scenario(text) {
            StudyKind::Arm
        } else {
            StudyKind::Planar
        }
    }

    /// The kind of an arm scenario's configuration.
    pub fn of_arm(config: &ArmScenarioConfig) -> Self {
        if config.pose.is_some() {
            StudyKind::Pose
        } else {
            StudyKind::Arm
        }
    }

    /// Whether it is an arm's (the tool point or the whole pose).
    pub fn is_arm(self) -> bool {
        self != StudyKind::Planar
    }

    /// The task's dimension.
    pub fn task_dim(self) -> usize {
        match self {
            StudyKind::Planar => 2,
            StudyKind::Arm => 3,
            StudyKind::Pose => 6,
        }
    }
}

/// The two cases of every study.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Case {
    /// The fixed-impedance baseline.
    Fixed,
    /// The adaptive impedance of the outer loop.
    Adaptive,
}

impl Case {
    /// `"fixed"` or `"adaptive"`.
    pub fn parse(case: &str) -> Result<Self, ApiError> {
        match case {
            "fixed" => Ok(Case::Fixed),
            "adaptive" => Ok(Case::Adaptive),
            other => Err(ApiError::Choice(format!(
                "case `{other}`: the cases are \"adaptive\" and \"fixed\""
            ))),
        }
    }

    /// Its case of a study's pair `[fixed, adaptive]`.
    pub fn of<T>(self, [fixed, adaptive]: [T; 2]) -> T {
        match self {
            Case::Fixed => fixed,
            Case::Adaptive => adaptive,
        }
    }
}

/// The configuration of a scenario of study `S` with the study that runs it, so that every
/// operation is written once for any study.
/// A scenario's configuration, and its study when it was validated (a sweep's variant is not,
/// until it runs: an invalid variant is a row with its reason).
struct Of<S: Study<M>, const M: usize>(S::Config, Option<S>);

/// What the boundary does with a scenario of any study.
trait AnyScenario: Send + Sync + 'static {
    fn name(&self) -> &str;
    fn to_toml(&self) -> String;
    fn kind(&self) -> StudyKind;
    fn value_at(&self, path: &str) -> Option<toml::Value>;
    fn with_values(&self, values: &[(&str, toml::Value)]) -> Result<Scenario, ApiError>;
    fn with_final_time(&self, t_final_s: f64) -> Result<Scenario, ApiError>;
    fn run(&self) -> Result<RunRecord, ApiError>;
    fn run_variant(&self, index: usize) -> SweepResult;
    fn planar(&self) -> Option<&ScenarioConfig>;
    fn arm(&self) -> Option<&ArmScenarioConfig>;
    fn controller_parts(&self) -> ControllerParts;
    fn sweep(&self, input: SweepInput<()>) -> Result<Sweep, ApiError>;
    fn desired_at(&self, t: f64) -> Result<Desired, ApiError>;
    fn human_force(&self, t: f64, s: [&[f64]; 4]) -> Result<Vec<f64>, ApiError>;
    fn chart_centre(&self) -> Option<[[f64; 3]; 3]>;
}

/// The plan at one time, flat (`task_dim` values each): `x_d`, `ẋ_d`, `ẍ_d` (m, m/s, m/s²).
#[derive(Debug, Clone, PartialEq)]
pub struct Desired {
    /// `x_d(t)` (m).
    pub p: Vec<f64>,
    /// `ẋ_d(t)` (m/s).
    pub v: Vec<f64>,
    /// `ẍ_d(t)` (m/s²).
    pub a: Vec<f64>,
}

/// The parts of a scenario's configuration the controllers are made from: `[inner]`,
/// `[outer]`, `x_b(0)`, `ẋ_b(0)`.
type ControllerParts = (
    hri_cascade::InnerLoopConfig,
    hri_cascade::ImpedanceConfig,
    Vec<f64>,
    Vec<f64>,
);

/// The parts of a scenario's configuration the controllers are made from.
trait Loops {
    fn loops(&self) -> ControllerParts;
}

/// Both studies' configurations hold the loops' tables and the reference model's start under
/// the same names.
macro_rules! loops_of {
    ($($config:ty),*) => {$(
        impl Loops for $config {
            fn loops(&self) -> ControllerParts {
                (
                    self.inner.clone(),
                    self.outer.clone(),
                    self.initial.x_b_m.to_vec(),
                    self.initial.x_b_dot_m_s.to_vec(),
                )
            }
        }
    )*};
}

loops_of!(ScenarioConfig);

impl Loops for ArmScenarioConfig {
    fn loops(&self) -> ControllerParts {
        let (x_b0, x_b_dot0) = self.reference_start();
        (self.inner.clone(), self.outer.clone(), x_b0, x_b_dot0)
    }
}

impl<S: Study<M>, const M: usize> Of<S, M>
where
    S::Config: Sweepable + Loops,
    AnyMetrics: From<Metrics<M>>,
{
    /// The scenario of a configuration, validated.
    fn validated(config: S::Config) -> Result<Scenario, ApiError> {
        let study = S::new(config.clone())?;
        Ok(Scenario(Arc::new(Self(config, Some(study)))))
    }

    /// The scenario not validated yet (a sweep's variant).
    fn unchecked(config: S::Config) -> Scenario {
        Scenario(Arc::new(Self(config, None)))
    }

    /// `f` of the validated study (validated now if it was not).
    fn with_study<T>(&self, f: impl FnOnce(&S) -> T) -> Result<T, ApiError> {
        match &self.1 {
            Some(s) => Ok(f(s)),
            None => Ok(f(&S::new(self.0.clone())?)),
        }
    }
}

impl<S: Study<M>, const M: usize> AnyScenario for Of<S, M>
where
    S::Config: Sweepable + Loops,
    AnyMetrics: From<Metrics<M>>,
{
    fn name(&self) -> &str {
        self.0.name()
    }

    fn to_toml(&self) -> String {
        self.0.to_toml()
    }

    fn kind(&self) -> StudyKind {
        match M {
            2 => StudyKind::Planar,
            6 => StudyKind::Pose,
            _ => StudyKind::Arm,
        }
    }

    fn value_at(&self, path: &str) -> Option<toml::Value> {
        self.0.value_at(path)
    }

    fn with_values(&self, values: &[(&str, toml::Value)]) -> Result<Scenario, ApiError> {
        let changed = self
            .0
            .with_values(values.iter().map(|(p, v)| (*p, v.clone())))
            .map_err(ApiError::config)?;
        Self::validated(changed)
    }

    fn with_final_time(&self, t_final_s: f64) -> Result<Scenario, ApiError> {
        let mut c = self.0.clone();
        c.time_and_simulation_mut().0.set_final_time(t_final_s);
        Self::validated(c)
    }

    fn run(&self) -> Result<RunRecord, ApiError> {
        self.with_study(|s| RunRecord::of(s.run()))
    }

    fn run_variant(&self, index: usize) -> SweepResult {
        self.0.clone().run_variant(index)
    }

    fn planar(&self) -> Option<&ScenarioConfig> {
        (&self.0 as &dyn std::any::Any).downcast_ref()
    }

    fn arm(&self) -> Option<&ArmScenarioConfig> {
        (&self.0 as &dyn std::any::Any).downcast_ref()
    }

    fn controller_parts(&self) -> ControllerParts {
        self.0.loops()
    }

    fn sweep(&self, input: SweepInput<()>) -> Result<Sweep, ApiError> {
        Swept::<S, M>::build(Some(self.0.clone()), input)
    }

    fn desired_at(&self, t: f64) -> Result<Desired, ApiError> {
        let d = self.with_study(|s| s.desired_at(t))?;
        Ok(Desired {
            p: d.p.as_slice().to_vec(),
            v: d.v.as_slice().to_vec(),
            a: d.a.as_slice().to_vec(),
        })
    }

    /// A validated pose scenario's chart centre ([`PoseScenario::chart_centre`]).
    fn chart_centre(&self) -> Option<[[f64; 3]; 3]> {
        let pose = (self.1.as_ref()? as &dyn std::any::Any).downcast_ref::<PoseScenario>()?;
        let c = pose.chart_centre();
        Some(std::array::from_fn(|i| std::array::from_fn(|j| c[(i, j)])))
    }

    /// The signals' lengths were checked by [`Scenario::human_force`].
    fn human_force(
        &self,
        t: f64,
        [x, x_dot, x_ddot, x_d]: [&[f64]; 4],
    ) -> Result<Vec<f64>, ApiError> {
        let v = |s: &[f64]| nalgebra::SVector::<f64, M>::from_column_slice(s);
        let s = hri_loop::HumanSignals {
            t,
            x: v(x),
            x_dot: v(x_dot),
            x_ddot: v(x_ddot),
            x_d: v(x_d),
        };
        self.with_study(|study| study.human_force(&s).as_slice().to_vec())
    }
}

type Planar = Of<PlanarScenario, 2>;
type Spatial = Of<ArmScenario, 3>;
type Pose = Of<PoseScenario, 6>;

/// An arm's configuration, validated as its kind's (the tool point, or the whole pose).
fn arm_validated(config: ArmScenarioConfig) -> Result<Scenario, ApiError> {
    match StudyKind::of_arm(&config) {
        StudyKind::Pose => Pose::validated(config),
        _ => Spatial::validated(config),
    }
}

/// A scenario: the parameters of one run, read and validated (every error names the field and
/// the value), of the planar study or an arm's. Immutable: the changes give a changed copy.
#[derive(Clone)]
pub struct Scenario(Arc<dyn AnyScenario>);

impl std::fmt::Debug for Scenario {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Scenario({:?}, {:?})", self.name(), self.kind())
    }
}

impl Scenario {
    /// A scenario from TOML text (planar or arm, found from the text).
    pub fn from_toml(text: &str) -> Result<Self, ApiError> {
        match StudyKind::of(text) {
            StudyKind::Planar => Planar::validated(ScenarioConfig::from_toml(text)?),
            _ => arm_validated(ArmScenarioConfig::from_toml(text)?),
        }
    }

    /// A scenario from TOML text whose relative paths (an arm's `robot.urdf`) are taken
    /// relative to `dir` (the directory of the file the text came from).
    pub fn from_toml_in(text: &str, dir: &std::path::Path) -> Result<Self, ApiError> {
        match StudyKind::of(text) {
            StudyKind::Planar => Planar::validated(ScenarioConfig::from_toml(text)?),
            _ => {
                let mut c = ArmScenarioConfig::from_toml(text)?;
                c.resolve_paths(dir);
                arm_validated(c)
            }
        }
    }

    /// A scenario file (a regular file of at most [`hri_config::MAX_TEXT_FILE_BYTES`]); an
    /// arm's relative `robot.urdf` is taken relative to the file.
    pub fn from_file(path: &std::path::Path) -> Result<Self, ApiError> {
        let text = hri_loop::read_scenario_file(path)?;
        Self::from_toml_in(&text, path.parent().unwrap_or(std::path::Path::new("")))
    }

    /// A planar configuration, validated.
    pub fn planar(config: ScenarioConfig) -> Result<Self, ApiError> {
        Planar::validated(config)
    }

    /// An arm's configuration, validated (a pose scenario's with `[pose]`).
    pub fn of_arm(config: ArmScenarioConfig) -> Result<Self, ApiError> {
        arm_validated(config)
    }

    /// The paper's study, one case (Section 4).
    pub fn paper(case: Case) -> Result<Self, ApiError> {
        Planar::validated(case.of(paper_pair()))
    }

    /// The shipped 3-D study of a bundled arm, one case (beyond the paper).
    pub fn bundled(arm: BundledArm, case: Case) -> Result<Self, ApiError> {
        Spatial::validated(case.of(arm.study()))
    }

    /// The shipped pose study of a bundled arm, one case (beyond the paper).
    pub fn bundled_pose(arm: BundledArm, case: Case) -> Result<Self, ApiError> {
        Pose::validated(case.of(arm.pose_study()))
    }

    /// The scenario's name.
    pub fn name(&self) -> &str {
        self.0.name()
    }

    /// Its study.
    pub fn kind(&self) -> StudyKind {
        self.0.kind()
    }

    /// The task's dimension: 2 planar, 3 an arm's tool point, 6 its whole pose.
    pub fn task_dim(&self) -> usize {
        self.kind().task_dim()
    }

    /// The whole scenario as TOML text.
    pub fn to_toml(&self) -> String {
        self.0.to_toml()
    }

    /// The value at `path` (dotted, as in the file and `--set`), `None` where there is none.
    pub fn value_at(&self, path: &str) -> Option<toml::Value> {
        self.0.value_at(path)
    }

    /// A copy with the value at `path` replaced, validated.
    pub fn with_value(&self, path: &str, value: toml::Value) -> Result<Self, ApiError> {
        self.0.with_values(&[(path, value)])
    }

    /// A copy with every change made, then validated together (so that changes that hold only
    /// together, such as a shorter `time.t_final_s` with its `time.settle_time_s`, are taken).
    pub fn with_values(&self, values: &[(&str, toml::Value)]) -> Result<Self, ApiError> {
        self.0.with_values(values)
    }

    /// A copy with the final time `t_final_s`, the settle time lowered to half of it when it
    /// is not below ([`hri_loop::TimeConfig::set_final_time`]).
    pub fn with_final_time(&self, t_final_s: f64) -> Result<Self, ApiError> {
        self.0.with_final_time(t_final_s)
    }

    /// Run it.
    pub fn run(&self) -> Result<RunRecord, ApiError> {
        self.0.run()
    }

    /// Run it as variant `index` of a set (an invalid scenario is a result with its reason).
    pub fn run_variant(&self, index: usize) -> SweepResult {
        self.0.run_variant(index)
    }

    /// The planar configuration, if planar.
    pub fn planar_config(&self) -> Option<&ScenarioConfig> {
        self.0.planar()
    }

    /// The arm's configuration, if an arm's.
    pub fn arm_config(&self) -> Option<&ArmScenarioConfig> {
        self.0.arm()
    }

    /// What its controller is made from: its `[inner]` and `[outer]` tables, the reference
    /// model's start (`initial.x_b_m`, `initial.x_b_dot_m_s`), its task dimension and, on a
    /// pose scenario, its chart's centre.
    pub fn controller_spec(&self) -> ControllerSpec {
        let (inner, outer, x_b0, x_b_dot0) = self.0.controller_parts();
        ControllerSpec {
            inner,
            outer,
            x_b0,
            x_b_dot0,
            task_dim: self.task_dim(),
            start: None,
            chart_centre: self.0.chart_centre(),
        }
    }

    /// A pose scenario's task coordinates `[p; log(R R_cᵀ)]` of a tool at `position` with the
    /// rotation `rotation` (9 values, row-major), in its plan's chart
    /// ([`ControllerSpec::pose_coordinates`]); refused for a position task.
    pub fn pose_coordinates(
        &self,
        position: &[f64],
        rotation: &[f64],
    ) -> Result<[f64; 6], ApiError> {
        let centre = self.0.chart_centre();
        crate::controller::pose_coordinates(self.task_dim(), centre.as_ref(), position, rotation)
    }

    /// The arm of an arm scenario (with its posture task, drives and start posture).
    pub fn arm(&self) -> Result<Arm, ApiError> {
        match self.arm_config() {
            Some(c) => Arm::from_scenario(c),
            None => Err(ApiError::invalid(
                "robot",
                format!(
                    "scenario `{}` is planar: an arm needs an arm scenario",
                    self.name()
                ),
            )),
        }
    }

    /// An arm scenario's start posture `q(0)`, where its inverse kinematics places the tool
    /// (rad, root to tool; the arm at rest) — not `robot.start_posture_rad`, the iteration's
    /// seed; `None` for the planar arm.
    pub fn start_posture(&self) -> Result<Option<Vec<f64>>, ApiError> {
        Ok(self
            .arm_config()
            .map(ArmScenarioConfig::start_posture)
            .transpose()?)
    }

    /// A sweep of this scenario.
    pub fn sweep(&self, input: SweepInput<()>) -> Result<Sweep, ApiError> {
        self.0.sweep(input)
    }

    /// The plan `x_d`, `ẋ_d`, `ẍ_d` at time `t` (s) that the scenario's runs follow: what a
    /// simulator outside the library hands the controllers (`t` finite, else named).
    pub fn desired_at(&self, t: f64) -> Result<Desired, ApiError> {
        crate::error::finite("t", &[t])?;
        self.0.desired_at(t)
    }

    /// The human's force on the tool (N) as the scenario's runs apply it, at time `t` with the
    /// tool at `x`, `ẋ`, `ẍ` and the plan at `x_d` (`task_dim` values each, finite): `f_0 −
    /// M_H ẍ` of (3), `f_0` of (4) with the scenario's gains and release (`ẍ` enters only with
    /// a limb mass).
    pub fn human_force(
        &self,
        t: f64,
        x: &[f64],
        x_dot: &[f64],
        x_ddot: &[f64],
        x_d: &[f64],
    ) -> Result<Vec<f64>, ApiError> {
        crate::error::finite("t", &[t])?;
        let n = self.task_dim();
        let mut signals = [x, x_dot, x_ddot, x_d];
        for (name, s) in ["x", "x_dot", "x_ddot", "x_d"]
            .into_iter()
            .zip(&mut signals)
        {
            *s = crate::error::finite(name, crate::error::sized(name, s, n, "one per task axis")?)?;
        }
        let f = self.0.human_force(t, signals)?;
        // Finite signals far out of any workspace can overflow the limb's spring.
        crate::error::finite("f_h (the human's force at these signals)", &f)?;
        Ok(f)
    }
}

/// The paper's pair `[fixed, adaptive]`.
pub fn paper_pair() -> [ScenarioConfig; 2] {
    [
        hri_scenarios::paper_fixed_config(),
        hri_scenarios::paper_adaptive_config(),
    ]
}

/// The study of your own arm derived from its URDF file (`cargo xtask reproduce --urdf`).
pub fn derive(options: &ArmStudyOptions) -> Result<DerivedStudy, ApiError> {
    Ok(hri_arm::study_of(options)?)
}

/// The pairs a study's runs form by their names, `<stem>-fixed` and `<stem>-adaptive`:
/// `(stem, index of the fixed run, index of the adaptive run)`, in the adaptive runs' order.
pub fn study_pairs(names: &[&str]) -> Vec<(String, usize, usize)> {
    names
        .iter()
        .enumerate()
        .filter_map(|(a, n)| {
            let stem = n.strip_suffix("-adaptive")?;
            let f = names.iter().position(|m| *m == format!("{stem}-fixed"))?;
            Some((stem.to_string(), f, a))
        })
        .collect()
}

/// The result of a run of any study.
#[derive(Debug, Clone)]
pub struct RunRecord {
    /// The scenario's name.
    pub name: String,
    /// Every channel.
    pub trace: Trace,
    /// Why the run stopped before its final time, if it did.
    pub failure: Option<RunFailure>,
    /// The figures of merit up to its end or its fault.
    pub metrics: AnyMetrics,
    /// An arm's joints: speed and effort against the description's limits (empty for the
    /// planar arm, which has none).
    pub joints: Vec<JointPeaks>,
    /// Wall time of the integration (s).
    pub sim_wall_s: f64,
}

/// The figures of merit a C caller reads of a run, flat.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Figures {
    /// `C = ∫‖f_H‖² dt` (N²·s), up to the end or the fault.
    pub cost_c_n2s: f64,
    /// `max ‖e1‖` (m).
    pub max_e1_m: f64,
    /// `max ‖e1‖` after settling (m).
    pub max_e1_settled_m: f64,
    /// `B_r` at the end, per axis (`task_dim` used of 6; NaN beyond).
    pub final_b_r: [f64; 6],
    /// The task's dimension (2 planar, 3 an arm's position, 6 its whole pose).
    pub task_dim: usize,
    /// A pose run's `∫‖τ_H‖² dt` of the human's torque (N²·m²·s); NaN on a position task.
    pub cost_torque_n2m2s: f64,
    /// A pose run's `max ‖e1_o‖` (rad); NaN on a position task.
    pub max_e1_o_rad: f64,
    /// A pose run's `max ‖e1_o‖` after settling (rad); NaN on a position task.
    pub max_e1_o_settled_rad: f64,
    /// Whether the run reached its final time.
    pub completed: bool,
    /// When it stopped at a fault (s), `NaN` when it completed.
    pub failure_t_s: f64,
    /// The joints' excursions over their description's speed and effort limits (at most one
    /// per joint and limit; [`RunRecord::limit_excursions`] says them).
    pub limit_excursions: u32,
}

impl RunRecord {
    fn of<const M: usize>(r: ScenarioRun<M>) -> Self
    where
        AnyMetrics: From<Metrics<M>>,
    {
        Self {
            name: r.name,
            trace: r.trace,
            failure: r.failure,
            metrics: r.metrics.into(),
            joints: r.joints,
            sim_wall_s: r.sim_wall_s,
        }
    }

    /// The joints' excursions over their description's limits, in words (empty when none).
    pub fn limit_excursions(&self) -> Vec<String> {
        hri_loop::limit_excursions(&self.joints)
    }

    /// Whether it reached its final time.
    pub fn completed(&self) -> bool {
        self.failure.is_none()
    }

    /// The figures of merit, flat.
    pub fn figures(&self) -> Figures {
        let mut final_b_r = [f64::NAN; 6];
        let (c, e1, e1s, task_dim) = match &self.metrics {
            AnyMetrics::Planar(m) => {
                final_b_r[..2].copy_from_slice(&m.final_b_r);
                (m.cost_c_n2s, m.max_e1_m, m.max_e1_settled_m, 2)
            }
            AnyMetrics::Spatial(m) => {
                final_b_r[..3].copy_from_slice(&m.final_b_r);
                (m.cost_c_n2s, m.max_e1_m, m.max_e1_settled_m, 3)
            }
            AnyMetrics::Pose(m) => {
                final_b_r.copy_from_slice(&m.final_b_r);
                (m.cost_c_n2s, m.max_e1_m, m.max_e1_settled_m, 6)
            }
        };
        let o = self.metrics.orientation();
        let of = |f: fn(&hri_loop::OrientationMetrics) -> f64| o.map_or(f64::NAN, f);
        Figures {
            cost_c_n2s: c,
            max_e1_m: e1,
            max_e1_settled_m: e1s,
            final_b_r,
            task_dim,
            cost_torque_n2m2s: of(|o| o.cost_torque_n2m2s),
            max_e1_o_rad: of(|o| o.max_e1_rad),
            max_e1_o_settled_rad: of(|o| o.max_e1_settled_rad),
            completed: self.completed(),
            failure_t_s: self.failure.as_ref().map_or(f64::NAN, |f| f.t_s),
            limit_excursions: self.limit_excursions().len() as u32,
        }
    }
}

/// A study's pair run: both cases, and the ratio of their `C` when both completed.
#[derive(Debug, Clone)]
pub struct PairResult {
    /// The fixed case.
    pub fixed: RunRecord,
    /// The adaptive case.
    pub adaptive: RunRecord,
}

impl PairResult {
    /// `C_adaptive / C_fixed`, only when both runs reached their final time (a ratio of runs
    /// that stopped at different times compares different spans).
    pub fn ratio(&self) -> Option<f64> {
        hri_loop::cost_ratio(
            (
                self.adaptive.metrics.cost_c_n2s(),
                self.adaptive.completed(),
            ),
            (self.fixed.metrics.cost_c_n2s(), self.fixed.completed()),
        )
    }

    /// A pose study's `C_adaptive / C_fixed` of the torque, under the same rule as
    /// [`Self::ratio`]; `None` for a position task.
    pub fn torque_ratio(&self) -> Option<f64> {
        let torque = |r: &RunRecord| {
            let o = r.metrics.orientation()?;
            Some((o.cost_torque_n2m2s, r.completed()))
        };
        hri_loop::cost_ratio(torque(&self.adaptive)?, torque(&self.fixed)?)
    }
}

/// Run a study's pair `[fixed, adaptive]` on two threads.
pub fn run_pair([fixed, adaptive]: [&Scenario; 2]) -> Result<PairResult, ApiError> {
    let (f, a) = rayon::join(|| fixed.run(), || adaptive.run());
    Ok(PairResult {
        fixed: f?,
        adaptive: a?,
    })
}

/// Run many scenarios on rayon's current pool: one result per scenario, in order.
pub fn run_many(scenarios: &[Scenario]) -> Vec<SweepResult> {
    use rayon::prelude::*;
    scenarios
        .par_iter()
        .enumerate()
        .map(|(index, s)| s.run_variant(index))
        .collect()
}

/// A sweep of study `S`.
struct Swept<S: Study<M>, const M: usize>(hri_sweep::SweepSpec<S::Config>);

/// What the boundary does with a sweep of any study.
trait AnySweep: Send + Sync + 'static {
    fn spec(&self) -> &dyn hri_sweep::AnySpec;
    fn variant(&self, k: u64) -> Result<Scenario, ApiError>;
    fn input(&self) -> (Option<Scenario>, SweepInput<()>);
}

impl<S: Study<M>, const M: usize> Swept<S, M>
where
    S::Config: Sweepable + Loops,
    AnyMetrics: From<Metrics<M>>,
{
    fn build(base: Option<S::Config>, input: SweepInput<()>) -> Result<Sweep, ApiError> {
        let spec = input.with_base(base).build().map_err(ApiError::config)?;
        Ok(Sweep(Arc::new(Self(spec))))
    }
}

impl<S: Study<M>, const M: usize> AnySweep for Swept<S, M>
where
    S::Config: Sweepable + Loops,
    AnyMetrics: From<Metrics<M>>,
{
    fn spec(&self) -> &dyn hri_sweep::AnySpec {
        &self.0
    }

    fn variant(&self, k: u64) -> Result<Scenario, ApiError> {
        let v = self.0.variant(k).map_err(ApiError::config)?;
        Ok(Of::<S, M>::unchecked(v.config))
    }

    fn input(&self) -> (Option<Scenario>, SweepInput<()>) {
        let i = self.0.input();
        let base = i.base.clone().map(Of::<S, M>::unchecked);
        (base, i.clone().with_base(None))
    }
}

/// A sweep: many variants of a scenario ([`hri_sweep`]'s description and table), of any study.
#[derive(Clone)]
pub struct Sweep(Arc<dyn AnySweep>);

impl Sweep {
    /// The sweep of `base` (`None`: the planar study's canonical case) with `input`'s
    /// arguments (`input.base` is ignored).
    pub fn new(base: Option<&Scenario>, input: SweepInput<()>) -> Result<Self, ApiError> {
        match base {
            Some(b) => b.sweep(input),
            None => Swept::<PlanarScenario, 2>::build(None, input),
        }
    }

    /// The sweep's description and table ([`hri_sweep::AnySpec`]).
    pub fn spec(&self) -> &dyn hri_sweep::AnySpec {
        self.0.spec()
    }

    /// Variant `k` as a scenario (not validated: an invalid variant is a row with its reason).
    pub fn variant(&self, k: u64) -> Result<Scenario, ApiError> {
        self.0.variant(k)
    }

    /// What it was built from: the base (`None`: the canonical case) and the other arguments.
    pub fn input(&self) -> (Option<Scenario>, SweepInput<()>) {
        self.0.input()
    }
}

/// The measurements of the paper's adaptive run sampled at 1 kHz over `[0, t_final_s]`, with
/// the commands of the library's cascade over them, flat: every signal `2 · n` values,
/// sample-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Replay {
    /// The sample times (s).
    pub t: Vec<f64>,
    /// `x`, `x_dot`, `x_d`, `x_d_dot`, `x_d_ddot`, `f_h`, then the command `tau`.
    pub signals: [Vec<f64>; 7],
}

/// The names of [`Replay::signals`], in order.
pub const REPLAY_SIGNALS: [&str; 7] = ["x", "x_dot", "x_d", "x_d_dot", "x_d_ddot", "f_h", "tau"];

/// The paper's adaptive run replayed through the cascade ([`hri_scenarios::replay`]).
pub fn paper_replay(t_final_s: f64) -> Result<Replay, ApiError> {
    let (cascade, mut st, samples) =
        hri_scenarios::replay::paper_replay(t_final_s).map_err(ApiError::config)?;
    let n = samples.len();
    let mut signals: [Vec<f64>; 7] = std::array::from_fn(|_| Vec::with_capacity(2 * n));
    let mut t = Vec::with_capacity(n);
    for (ti, s) in &samples {
        let (_, io) = cascade
            .step(*ti, s, &mut st)
            .map_err(|e| ApiError::Run(format!("t = {ti} s: {e}")))?;
        t.push(*ti);
        for (c, v) in signals
            .iter_mut()
            .zip([s.x, s.x_dot, s.x_d, s.x_d_dot, s.x_d_ddot, s.f_h, io.tau])
        {
            c.extend_from_slice(v.as_slice());
        }
    }
    Ok(Replay { t, signals })
}
