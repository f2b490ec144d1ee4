//! One study abstraction over one closed loop: a study (the planar arm of the paper, or an arm
//! in 3-D of `hri-arm`) validates its configuration and assembles a [`ClosedLoop`] (plant,
//! both controllers, interface, start, times), and the one runner here runs it, pauses it at a
//! [`Checkpoint`] and resumes it bit for bit, whichever the study and the loop kind. What the
//! front ends (xtask, the sweeps, Python) need of any study is the [`Study`] trait.

use crate::OverrideError;
use crate::closed_loop::LoopFault;
use crate::config::{IntegratorConfig, LoopConfig, SimulationConfig, TimeConfig};
use crate::coupled::{
    ContinuousClosedLoop, Interface, SampledClosedLoop, SampledState, StateRanges, trace_for,
};
use crate::error::ScenarioError;
use crate::metrics::Tracker;
use crate::plant::Plant;
use crate::run::ScenarioRun;
use hri_blf::InnerLoop;
use hri_cascade::{Cascade, Period};
use hri_impedance::ImpedanceLoop;
use hri_sim::{
    Dopri5, Integrator, Rk4, Segment, SimError, Stats, Trace, run_continuous_segment,
    run_sampled_segment,
};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// A fault within this many of a run's longest steps ([`loop_step_s`]) is a fault at its
/// start ([`explain_start_fault`]).
pub const START_STEPS: f64 = 10.0;

/// The longest step of a run's loop (s): the larger of the RK4 step and the controller's
/// sample period; `None` for a continuous loop integrated by DOPRI5 (whose step adapts).
pub fn loop_step_s(simulation: &SimulationConfig) -> Option<f64> {
    let dt = match simulation.integrator {
        IntegratorConfig::Rk4 { dt_s } => Some(dt_s),
        IntegratorConfig::Dopri5 { .. } => None,
    };
    let period = match simulation.loop_kind {
        LoopConfig::Sampled { rate_hz } => Some(1.0 / rate_hz),
        LoopConfig::Continuous => None,
    };
    match (dt, period) {
        (Some(a), Some(b)) => Some(a.max(b)),
        (a, b) => a.or(b),
    }
}

/// A run that stopped at a fault within its first `window_s` (s), its message completed with
/// the values that set its first samples (`drivers`, in words), so that a fault at the start
/// names the inputs behind it and not only the controller's state that overflowed.
pub fn explain_start_fault<const M: usize>(
    run: &mut ScenarioRun<M>,
    window_s: f64,
    drivers: impl FnOnce() -> String,
) {
    if let Some(f) = &mut run.failure {
        if f.t_s <= window_s {
            f.message = format!(
                "{} (at the start of the run: its first samples are set by {})",
                f.message,
                drivers()
            );
        }
    }
}

/// The integrator a simulation configuration names, for a state of `dim` components (its
/// values checked by [`crate::check_run`]).
pub fn integrator_for(integrator: &IntegratorConfig, dim: usize) -> Integrator {
    match *integrator {
        // Validated by `check_run`: these constructors cannot fail.
        IntegratorConfig::Rk4 { dt_s } => Integrator::Rk4(Rk4::new(dim, dt_s).expect("validated")),
        // `dopri()` is `Some` for this variant, and its tolerances were validated: cannot fail.
        ic @ IntegratorConfig::Dopri5 { .. } => {
            Integrator::Dopri5(Dopri5::new(dim, ic.dopri().expect("dopri5")).expect("validated"))
        }
    }
}

/// The simulator's times of a run from the scenario's (starting at 0).
pub fn run_times(t: &TimeConfig) -> hri_sim::RunTimes {
    hri_sim::RunTimes {
        t0_s: 0.0,
        t_final_s: t.t_final_s,
        output_interval_s: t.output_interval_s,
    }
}

/// A run saved mid-way: the state, the integrator (step size, caches, counters), the metrics so
/// far, the trace so far, the plant's own state (the torques its drives hold) and, in the
/// sampled loop, the controller's state and noise generator. Serde-serialisable;
/// [`Checkpoint::to_toml`] gives a text form that keeps NaN and infinities.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Checkpoint<const M: usize = 2> {
    /// The scenario's name (checked on resume).
    pub scenario: String,
    /// The next output index (continuous) or controller tick (sampled).
    pub next: u64,
    /// The flat state.
    pub y: Vec<f64>,
    integrator: Integrator,
    tracker: Tracker<M>,
    trace: Trace,
    sampled: Option<SampledState<M>>,
    /// What the plant keeps besides the integrated state ([`Plant::save`]).
    #[serde(default)]
    plant: Vec<f64>,
    samples: u64,
    /// Wall time of the integration so far (s).
    pub sim_wall_s: f64,
}

impl<const M: usize> Checkpoint<M> {
    /// The trace recorded up to the pause.
    pub fn trace(&self) -> &Trace {
        &self.trace
    }

    /// As TOML text (NaN and infinities survive, unlike JSON).
    pub fn to_toml(&self) -> Result<String, ScenarioError> {
        toml::to_string(self).map_err(ScenarioError::Write)
    }

    /// From [`Self::to_toml`]'s text.
    pub fn from_toml(text: &str) -> Result<Self, ScenarioError> {
        toml::from_str(text).map_err(ScenarioError::Parse)
    }
}

/// The outcome of a run that may pause ([`Study::run_until`], [`Study::resume`]).
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)]
pub enum Progress<const M: usize = 2> {
    /// The run paused; continue it with [`Study::resume`].
    Paused(Checkpoint<M>),
    /// The run ended (at `t_final` or at a fault).
    Finished(ScenarioRun<M>),
}

fn invalid(field: impl Into<String>, message: impl ToString) -> ScenarioError {
    ScenarioError::Invalid {
        field: field.into(),
        message: message.to_string(),
    }
}

/// A pause time must be a finite number (a NaN would pause at the start).
fn check_pause(t_pause_s: Option<f64>) -> Result<(), ScenarioError> {
    match t_pause_s {
        Some(t) if !t.is_finite() => Err(invalid(
            "t_pause_s",
            format!("must be a finite time, got {t}"),
        )),
        _ => Ok(()),
    }
}

/// What a study assembles from its validated configuration for [`ClosedLoop::new`].
#[derive(Debug, Clone)]
pub struct LoopParts<P, const M: usize> {
    /// The run's name (the trace's file stem, the checkpoint's owner).
    pub name: String,
    /// The plant, as at the start of a run.
    pub plant: P,
    /// The plant's start state (`[q(0), q̇(0)]` for an arm).
    pub plant0: Vec<f64>,
    /// The inner loop.
    pub inner: InnerLoop<M>,
    /// The outer loop (frozen in the fixed-at-start mode).
    pub outer: ImpedanceLoop<M>,
    /// The sensors' and the actuator's imperfections.
    pub interface: Interface<M>,
    /// The reference model's start `x_b(0)`, `ẋ_b(0)`.
    pub x_b0: [f64; M],
    /// See [`Self::x_b0`].
    pub x_b_dot0: [f64; M],
    /// The run's times.
    pub time: TimeConfig,
    /// The integrator and the loop kind (checked by [`crate::check_run`]).
    pub simulation: SimulationConfig,
    /// The values that set a run's first samples, in words (the file's fields): said with a
    /// fault at the start ([`explain_start_fault`]).
    pub start_drivers: String,
}

/// The closed loop of any study, ready to run any number of times (each run starts from the
/// same state): continuous (plant and both loops integrated together) or sampled (the cascade
/// stepped at its period), as the simulation configuration says, with pauses and resumes.
#[derive(Debug, Clone)]
pub struct ClosedLoop<P, const M: usize> {
    parts: LoopParts<P, M>,
}

impl<P: Plant<M> + Clone, const M: usize> ClosedLoop<P, M> {
    /// The loop of `parts`; the reference model's start and the plant's start state are
    /// checked against the loops and the plant.
    pub fn new(parts: LoopParts<P, M>) -> Result<Self, ScenarioError> {
        parts
            .outer
            .initial_state(&parts.x_b0, &parts.x_b_dot0)
            .map_err(ScenarioError::OuterStart)?;
        if parts.plant0.len() != parts.plant.state_len() {
            return Err(invalid(
                "initial",
                format!(
                    "the plant's start state has {} values, the plant {}",
                    parts.plant0.len(),
                    parts.plant.state_len()
                ),
            ));
        }
        Period::from_rate_hz(match parts.simulation.loop_kind {
            LoopConfig::Sampled { rate_hz } => rate_hz,
            LoopConfig::Continuous => 1.0,
        })
        .map_err(|e| ScenarioError::Value(e.within("simulation.loop")))?;
        Ok(Self { parts })
    }

    /// What it was assembled from.
    pub fn parts(&self) -> &LoopParts<P, M> {
        &self.parts
    }

    /// The continuous closed loop of these parts as an [`hri_sim::OdeSystem`], with its
    /// initial state, for users who drive the integration themselves.
    pub fn continuous_system(&self) -> (ContinuousClosedLoop<P, M>, Vec<f64>) {
        let p = &self.parts;
        let sys = ContinuousClosedLoop::new(
            p.plant.clone(),
            p.inner.clone(),
            p.outer.clone(),
            p.interface,
            p.time.settle_time_s,
        );
        let y0 = sys
            .initial_state(&p.plant0, &p.x_b0, &p.x_b_dot0)
            // The start was checked in `new`: cannot fail.
            .expect("the checked start");
        (sys, y0)
    }

    /// The sampled-data loop of these parts at `period`, with its initial state.
    pub fn sampled_system(&self, period: Period) -> (SampledClosedLoop<P, M>, Vec<f64>) {
        let p = &self.parts;
        let cascade = Cascade::new(p.outer.clone(), p.inner.clone(), period);
        let state = cascade
            .initial_state(&p.x_b0, &p.x_b_dot0)
            // The start was checked in `new`: cannot fail.
            .expect("the checked start");
        let sys = SampledClosedLoop::new(
            p.plant.clone(),
            cascade,
            state,
            p.interface,
            p.time.settle_time_s,
        );
        let y0 = sys.initial_state(&p.plant0);
        (sys, y0)
    }

    /// The length of the integrated state of the configured loop kind.
    pub fn state_len(&self) -> usize {
        let p = &self.parts;
        let plant = p.plant.state_len();
        match p.simulation.loop_kind {
            LoopConfig::Continuous => StateRanges::continuous(
                plant,
                p.outer.state_len(),
                p.outer.weight_len(),
                p.inner.weight_len(),
                M,
            )
            .len(),
            LoopConfig::Sampled { .. } => StateRanges::sampled(plant, M).len(),
        }
    }

    /// Run to `t_final` (or the first fault; one at the start names the inputs that set the
    /// first samples).
    pub fn run(&self) -> ScenarioRun<M> {
        match self.drive(None, None) {
            Progress::Finished(r) => r,
            // Without a pause time the drive always finishes.
            Progress::Paused(_) => unreachable!("no pause requested"),
        }
    }

    /// Run from the start and pause at the first output time (continuous loop) or controller
    /// tick (sampled loop) at or after `t_pause_s`, returning a [`Checkpoint`] that
    /// [`Self::resume`] continues bit for bit. A run that ends (or faults) first is returned as
    /// finished. A pause time that is not a number (NaN, an infinity) is refused.
    pub fn run_until(&self, t_pause_s: f64) -> Result<Progress<M>, ScenarioError> {
        check_pause(Some(t_pause_s))?;
        Ok(self.drive(None, Some(t_pause_s)))
    }

    /// Continue a paused run, to the end or to the next pause (as [`Self::run_until`]). Fails if
    /// the checkpoint belongs to another scenario, loop kind or state layout, or the pause time
    /// is not a number.
    pub fn resume(
        &self,
        ck: Checkpoint<M>,
        t_pause_s: Option<f64>,
    ) -> Result<Progress<M>, ScenarioError> {
        check_pause(t_pause_s)?;
        let p = &self.parts;
        if ck.scenario != p.name {
            return Err(invalid(
                "checkpoint.scenario",
                format!("belongs to `{}`, not `{}`", ck.scenario, p.name),
            ));
        }
        let sampled = matches!(p.simulation.loop_kind, LoopConfig::Sampled { .. });
        let fits = ck
            .sampled
            .as_ref()
            .is_none_or(|st| st.fits(p.outer.state_len(), p.inner.weight_len()));
        let plant_fits = p.plant.clone().restore(&ck.plant);
        if sampled != ck.sampled.is_some() || ck.y.len() != self.state_len() || !fits || !plant_fits
        {
            return Err(invalid(
                "checkpoint",
                "was saved from a different loop kind or state layout",
            ));
        }
        Ok(self.drive(Some(ck), t_pause_s))
    }

    fn drive(&self, ck: Option<Checkpoint<M>>, pause: Option<f64>) -> Progress<M> {
        let mut progress = match self.parts.simulation.loop_kind {
            LoopConfig::Continuous => self.drive_continuous(ck, pause),
            LoopConfig::Sampled { rate_hz } => self.drive_sampled(rate_hz, ck, pause),
        };
        if let Progress::Finished(run) = &mut progress {
            let p = &self.parts;
            let window =
                START_STEPS * loop_step_s(&p.simulation).unwrap_or(p.time.output_interval_s);
            explain_start_fault(run, window, || p.start_drivers.clone());
        }
        progress
    }

    /// The continuous loop from the start or a checkpoint, to the end or the next pause.
    fn drive_continuous(&self, ck: Option<Checkpoint<M>>, pause: Option<f64>) -> Progress<M> {
        let lc = run_times(&self.parts.time);
        let (mut sys, y0) = self.continuous_system();
        let (mut y, mut integ, mut trace, from, wall0) = match ck {
            Some(ck) => {
                sys.tracker = ck.tracker;
                // Checked in `resume`: the plant's own.
                let _ = sys.plant.restore(&ck.plant);
                (ck.y, ck.integrator, ck.trace, ck.next, ck.sim_wall_s)
            }
            None => {
                let integ = integrator_for(&self.parts.simulation.integrator, y0.len());
                let trace = trace_for(M, sys.plant.trace_channels(), lc.output_rows());
                // Metrics include the initial point.
                let mut dy = vec![0.0; y0.len()];
                if let Err(fault) = hri_sim::OdeSystem::rhs(&mut sys, lc.t0_s, &y0, &mut dy) {
                    let stats = integ.stats();
                    return Progress::Finished(self.finish(
                        trace,
                        (&sys.tracker, crate::coupled::PlantReport::of(&sys.plant)),
                        Err(SimError::Fault { t: lc.t0_s, fault }),
                        (lc.t0_s, stats, 0, 0.0),
                        y0,
                        |i| sys.state_name(i),
                        |f| sys.plant.describe(f),
                        sys.ranges().quad,
                    ));
                }
                let s = sys.last;
                sys.tracker.update(&s);
                (y0, integ, trace, 0, 0.0)
            }
        };
        let to = pause.map(|tp| {
            ((tp - lc.t0_s) / lc.output_interval_s - 1e-9)
                .ceil()
                .max(0.0) as u64
        });
        let start = Instant::now();
        let (report, next) = run_continuous_segment(
            &mut sys,
            &mut integ,
            &mut y,
            &lc,
            &mut trace,
            Segment { from, to },
        );
        let wall = wall0 + start.elapsed().as_secs_f64();
        let tracker = sys.tracker;
        self.conclude(
            report,
            next,
            (y, integ, tracker, trace),
            (
                None,
                sys.plant.save(),
                crate::coupled::PlantReport::of(&sys.plant),
            ),
            0,
            wall,
            (|i| sys.state_name(i), |f| sys.plant.describe(f)),
            sys.ranges().quad,
        )
    }

    /// The sampled-data loop at `rate_hz` from the start or a checkpoint, to the end or the
    /// next pause.
    fn drive_sampled(
        &self,
        rate_hz: f64,
        ck: Option<Checkpoint<M>>,
        pause: Option<f64>,
    ) -> Progress<M> {
        let lc = run_times(&self.parts.time);
        let controller_period = Period::from_rate_hz(rate_hz)
            // The rate was checked in `new`: cannot fail.
            .expect("validated in ClosedLoop::new");
        let period = controller_period.seconds();
        let (mut sys, y0) = self.sampled_system(controller_period);
        let (mut y, mut integ, mut trace, from, wall0, samples0) = match ck {
            Some(ck) => {
                sys.tracker = ck.tracker;
                if let Some(st) = ck.sampled {
                    // Sizes checked in `resume`: the loop's own.
                    let _ = sys.restore(st);
                }
                let _ = sys.plant.restore(&ck.plant);
                (
                    ck.y,
                    ck.integrator,
                    ck.trace,
                    ck.next,
                    ck.sim_wall_s,
                    ck.samples,
                )
            }
            None => {
                let integ = integrator_for(&self.parts.simulation.integrator, y0.len());
                let trace = trace_for(M, sys.plant.trace_channels(), lc.output_rows());
                (y0, integ, trace, 0, 0.0, 0)
            }
        };
        let to = pause.map(|tp| ((tp - lc.t0_s) / period - 1e-9).ceil().max(0.0) as u64);
        let start = Instant::now();
        let (report, next) = run_sampled_segment(
            &mut sys,
            &mut integ,
            &mut y,
            &lc,
            period,
            &mut trace,
            Segment { from, to },
        )
        // The period and the output interval were checked to fit (`check_run`): cannot fail.
        .expect("validated by check_run");
        let wall = wall0 + start.elapsed().as_secs_f64();
        let samples = samples0 + report.samples;
        let tracker = sys.tracker;
        let saved = sys.save();
        self.conclude(
            report,
            next,
            (y, integ, tracker, trace),
            (
                Some(saved),
                sys.plant.save(),
                crate::coupled::PlantReport::of(&sys.plant),
            ),
            samples,
            wall,
            (|i| sys.state_name(i), |f| sys.plant.describe(f)),
            sys.ranges().quad,
        )
    }

    /// Pause (returning a checkpoint) or finish, after a run segment.
    #[allow(clippy::too_many_arguments)]
    fn conclude(
        &self,
        report: hri_sim::RunReport<LoopFault>,
        next: u64,
        (y, integrator, tracker, trace): (Vec<f64>, Integrator, Tracker<M>, Trace),
        (sampled, plant, joints): (
            Option<SampledState<M>>,
            Vec<f64>,
            crate::coupled::PlantReport,
        ),
        samples: u64,
        wall: f64,
        (state_name, describe): (impl Fn(usize) -> String, impl Fn(&LoopFault) -> String),
        quad: usize,
    ) -> Progress<M> {
        if report.status.is_ok() && report.t_end < self.parts.time.t_final_s {
            return Progress::Paused(Checkpoint {
                scenario: self.parts.name.clone(),
                next,
                y,
                integrator,
                tracker,
                trace,
                sampled,
                plant,
                samples,
                sim_wall_s: wall,
            });
        }
        Progress::Finished(self.finish(
            trace,
            (&tracker, joints),
            report.status,
            (report.t_end, report.stats, samples, wall),
            y,
            state_name,
            describe,
            quad,
        ))
    }

    #[allow(clippy::too_many_arguments)]
    fn finish(
        &self,
        trace: Trace,
        (tracker, joints): (&Tracker<M>, crate::coupled::PlantReport),
        status: Result<(), SimError<LoopFault>>,
        (t_end, stats, samples, sim_wall_s): (f64, Stats, u64, f64),
        y: Vec<f64>,
        state_name: impl Fn(usize) -> String,
        describe: impl Fn(&LoopFault) -> String,
        quad: usize,
    ) -> ScenarioRun<M> {
        crate::coupled::assemble(
            self.parts.name.clone(),
            (tracker, run_times(&self.parts.time).t0_s, quad, joints),
            trace,
            hri_sim::RunReport {
                t_end,
                stats,
                samples,
                status,
            },
            sim_wall_s,
            y,
            state_name,
            describe,
        )
    }
}

/// A study's configuration, as a file holds it: what the front ends read, change by path and
/// write back of any study.
pub trait StudyConfig:
    Clone + std::fmt::Debug + Serialize + serde::de::DeserializeOwned + Send + Sync + 'static
{
    /// Parse (the shape of the file only; the values are checked by [`Study::new`]).
    fn from_toml(text: &str) -> Result<Self, ScenarioError>;

    /// Read a scenario file: [`StudyConfig::from_toml`] of its text, with the paths it names
    /// (an arm's URDF file) resolved against the file's directory.
    fn from_file(path: impl AsRef<std::path::Path>) -> Result<Self, ScenarioError> {
        Self::from_toml(&crate::error::read_scenario_file(path.as_ref())?)
    }

    /// As a scenario file.
    fn to_toml(&self) -> String;

    /// The files the configuration names and a run reads (an arm's `robot.urdf`): recorded
    /// with a run's results as its inputs. None by default.
    fn files_read(&self) -> Vec<std::path::PathBuf> {
        Vec::new()
    }

    /// The scenario's name (its files' stem).
    fn name(&self) -> &str;

    /// Its times.
    fn time(&self) -> &TimeConfig;

    /// Its simulation: the integrator and the loop kind.
    fn simulation(&self) -> &SimulationConfig;

    /// Its times and its simulation, to change (`--t-final`, `--dt`, the accuracy check).
    fn time_and_simulation_mut(&mut self) -> (&mut TimeConfig, &mut SimulationConfig);

    /// What the controller is given of the human's force (`[sensing]`).
    fn sensing(&self) -> &crate::sensing::SensingConfig;

    /// The same, to change (the exact-force run a measured-force run is compared with).
    fn sensing_mut(&mut self) -> &mut crate::sensing::SensingConfig;

    /// Rename (its files' stem).
    fn set_name(&mut self, name: String);

    /// The study's canonical configuration, if it has one (the planar study's: the paper's
    /// adaptive case): what a sweep varies when it is given none.
    fn canonical() -> Option<Self> {
        None
    }

    /// The value at `path` (dotted keys), as the file would hold it; `None` for a path the
    /// configuration does not have (or an optional field it leaves out).
    fn value_at(&self, path: &str) -> Option<toml::Value> {
        crate::overrides::value_at_in(self, path)
    }

    /// The value at `path` set to `value`: a key missing from its table added, a number where
    /// an array of numbers is held set on every element ([`crate::with_value_in`]'s rules).
    fn with_value(&self, path: &str, value: toml::Value) -> Result<Self, OverrideError> {
        crate::with_value_in(self, path, value)
    }

    /// Every `(path, value)` set in order, with one write and one read of the whole
    /// configuration ([`crate::with_values_in`]).
    fn with_values<'a>(
        &self,
        values: impl IntoIterator<Item = (&'a str, toml::Value)> + Clone,
    ) -> Result<Self, OverrideError> {
        crate::overrides::with_values_in(self, values)
    }
}

/// A study with an `M`-dimensional task: a configuration validated once into a runnable
/// scenario, whose closed loop the one runner of this module runs, pauses and resumes. The
/// planar study of the paper (`hri_scenarios::Scenario`, `M = 2`) and the arms in 3-D
/// (`hri_arm::ArmScenario`, `M = 3`) implement it; xtask's study pipeline, the sweeps and the
/// Python package take any.
pub trait Study<const M: usize>: Sized + Clone + Send + Sync + 'static {
    /// Its configuration.
    type Config: StudyConfig;

    /// The study's kind in messages (`"planar"`, `"arm"`).
    const KIND: &'static str;

    /// Validate a configuration. Every error names the field and the value.
    fn new(config: Self::Config) -> Result<Self, ScenarioError>;

    /// Parse and validate.
    fn from_toml(text: &str) -> Result<Self, ScenarioError> {
        Self::new(Self::Config::from_toml(text)?)
    }

    /// The configuration.
    fn config(&self) -> &Self::Config;

    /// The scenario's name.
    fn name(&self) -> &str {
        self.config().name()
    }

    /// The task's dimension `M`.
    fn task_dim(&self) -> usize {
        M
    }

    /// The barrier's bound `κ_e` (m), for the figures.
    fn kappa_e_m(&self) -> f64;

    /// Run to `t_final` (or the first fault).
    fn run(&self) -> ScenarioRun<M>;

    /// Run and pause at `t_pause_s` ([`ClosedLoop::run_until`]).
    fn run_until(&self, t_pause_s: f64) -> Result<Progress<M>, ScenarioError>;

    /// Continue a paused run ([`ClosedLoop::resume`]).
    fn resume(
        &self,
        ck: Checkpoint<M>,
        t_pause_s: Option<f64>,
    ) -> Result<Progress<M>, ScenarioError>;

    /// The plan `x_d(t)`, `ẋ_d(t)`, `ẍ_d(t)` the scenario's runs follow: what a simulator
    /// outside the library (MuJoCo, a robot) hands the controllers.
    fn desired_at(&self, t: f64) -> crate::Desired<M>;

    /// The human's force on the tool at the signals `s` as the scenario's runs apply it:
    /// `f_H = f_0 − M_H ẍ` of (3) (`f_0` of (4) with the scenario's gains and release;
    /// `s.x_ddot` enters only with a limb mass).
    fn human_force(&self, s: &crate::HumanSignals<M>) -> nalgebra::SVector<f64, M>;
}
