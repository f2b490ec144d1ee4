//! The checks and the parts every study builds its loop from: the scenario's name, the run's
//! times and steps, a path's rate, Theorem 2's start, the outer loop of `[outer]`, the human
//! of `[human]`.

use crate::config::{HumanConfig, IntegratorConfig, LoopConfig, SimulationConfig, TimeConfig};
use crate::error::ScenarioError;
use crate::study::{loop_step_s, run_times};
use hri_blf::ControlLaw;
use hri_config::{Problem, ValueError, non_negative, positive};
use hri_human::{ConstantGains, HumanLimb, HumanSignals, PaperGains, SimplifiedLimb};
use hri_impedance::{ImpedanceLoop, ImpedanceMode, OuterSignals, StartError};
use nalgebra::SVector;

/// The most integration steps (RK4 steps, DOPRI5 steps implied by `h_max_s`, controller
/// samples) a run may take: 10⁹, hours of computation (the paper's study takes 5 × 10⁴).
pub const MAX_STEPS: u64 = 1_000_000_000;

fn invalid(field: impl Into<String>, message: impl ToString) -> ScenarioError {
    ScenarioError::Invalid {
        field: field.into(),
        message: message.to_string(),
    }
}

/// The human limb a configuration describes: eq. (4) with paper or constant gains, optionally
/// letting go during an interval, in `M` task axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConfiguredHuman<const M: usize = 2> {
    model: HumanModel<M>,
    release: Option<[f64; 2]>,
    mass: SVector<f64, M>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum HumanModel<const M: usize> {
    Paper(SimplifiedLimb<PaperGains>),
    Constant(SimplifiedLimb<ConstantGains<M>>),
}

impl<const M: usize> ConfiguredHuman<M> {
    /// Validate `[human]` (`loop_kind`: a limb mass needs the sampled loop).
    pub fn new(c: &HumanConfig<M>, loop_kind: LoopConfig) -> Result<Self, ScenarioError> {
        Ok(match *c {
            HumanConfig::Paper {
                gains,
                release_s,
                limb_mass_kg,
            } => {
                gains.validate().map_err(ScenarioError::Human)?;
                check_interval("human.release_s", release_s)?;
                Self {
                    model: HumanModel::Paper(SimplifiedLimb::new(gains)),
                    release: release_s,
                    mass: limb_mass(limb_mass_kg, loop_kind)?,
                }
            }
            HumanConfig::Constant {
                damping_n_s_m,
                stiffness_n_m,
                release_s,
                limb_mass_kg,
            } => {
                let g = hri_human::constant_gains::<M>(&damping_n_s_m, &stiffness_n_m)
                    .map_err(ScenarioError::Human)?;
                check_interval("human.release_s", release_s)?;
                Self {
                    model: HumanModel::Constant(SimplifiedLimb::new(g)),
                    release: release_s,
                    mass: limb_mass(limb_mass_kg, loop_kind)?,
                }
            }
        })
    }
}

impl<const M: usize> HumanLimb<M> for ConfiguredHuman<M> {
    #[inline]
    fn force_static(&self, s: &HumanSignals<M>) -> SVector<f64, M> {
        if let Some([a, b]) = self.release {
            if s.t >= a && s.t < b {
                return SVector::zeros();
            }
        }
        match &self.model {
            HumanModel::Paper(h) => h.force_static(s),
            HumanModel::Constant(h) => h.force_static(s),
        }
    }

    /// `M_H` of (3). With the paper's gains the mass engages with the same onset ramp `K_in`
    /// as the damping and stiffness (the grasp tightens gradually); with constant gains it is
    /// constant. Zero while the human has let go.
    #[inline]
    fn limb_inertia(&self, t: f64) -> nalgebra::SMatrix<f64, M, M> {
        if let Some([a, b]) = self.release {
            if t >= a && t < b {
                return nalgebra::SMatrix::zeros();
            }
        }
        // Model (4) (no limb mass, the continuous loop's only case): skip the ramp's expm1.
        if self.mass == SVector::<f64, M>::zeros() {
            return nalgebra::SMatrix::zeros();
        }
        let k = match &self.model {
            HumanModel::Paper(h) => hri_human::onset_ramp(h.gains.ramp_rate_per_s, t),
            HumanModel::Constant(_) => 1.0,
        };
        nalgebra::SMatrix::from_diagonal(&(self.mass * k))
    }
}

fn check_interval(field: &str, iv: Option<[f64; 2]>) -> Result<(), ScenarioError> {
    if let Some([a, b]) = iv {
        if !(a.is_finite() && b.is_finite() && a >= 0.0 && a < b) {
            return Err(invalid(
                field,
                format!("need 0 <= start < end, got [{a}, {b}]"),
            ));
        }
    }
    Ok(())
}

/// The longest scenario name: a file stem that fits every file system with room for suffixes.
pub const MAX_NAME_LEN: usize = 64;

/// A scenario's name is the stem of the files written for it, so it must be a plain file name:
/// 1 to [`MAX_NAME_LEN`] ASCII letters, digits, `-`, `_` and `.`, starting with a letter or digit,
/// without `..`, not ending in `.` or `.incomplete` (the suffix of a partial trace), and not a
/// device name that Windows reserves (`CON`, `PRN`, `AUX`, `NUL`, `COM0`-`COM9`, `LPT0`-`LPT9`,
/// in any case, with or without an extension).
pub fn check_name(name: &str) -> Result<(), ScenarioError> {
    let bad = |why: &str| Err(invalid("name", format!("{name:?} {why}")));
    if name.is_empty() {
        return bad("is empty: give a file stem such as \"my-run\"");
    }
    if name.len() > MAX_NAME_LEN {
        return bad(&format!(
            "is {} characters long, more than {MAX_NAME_LEN}",
            name.len()
        ));
    }
    if let Some(ch) = name
        .chars()
        .find(|ch| !(ch.is_ascii_alphanumeric() || matches!(ch, '-' | '_' | '.')))
    {
        return bad(&format!(
            "holds {ch:?}: a name is a file stem of ASCII letters, digits, `-`, `_` and `.` \
             (no path separators)"
        ));
    }
    if !name.starts_with(|ch: char| ch.is_ascii_alphanumeric()) {
        return bad("must start with a letter or digit");
    }
    if name.contains("..") || name.ends_with('.') {
        return bad("must not contain `..` or end in `.`");
    }
    if name.ends_with(".incomplete") {
        return bad("must not end in `.incomplete`, the suffix of a partial trace");
    }
    let stem = name.split('.').next().unwrap_or(name).to_ascii_uppercase();
    let reserved = matches!(stem.as_str(), "CON" | "PRN" | "AUX" | "NUL")
        || ((stem.starts_with("COM") || stem.starts_with("LPT"))
            && stem.len() == 4
            && stem.as_bytes()[3].is_ascii_digit());
    if reserved {
        return bad("is a device name reserved on Windows");
    }
    Ok(())
}

/// Whether `span` is a whole number (at least one) of `step`s, to a millionth of a step: the
/// grids the loops run on (RK4 steps per output interval or per controller period, periods per
/// run) are honoured exactly only then.
fn whole_multiple(span: f64, step: f64) -> bool {
    let ratio = span / step;
    let n = ratio.round();
    n >= 1.0 && (ratio - n).abs() <= 1e-6
}

/// The limb mass of model (3): finite, non-negative, and only with the sampled loop.
fn limb_mass<const M: usize>(
    m: [f64; M],
    loop_kind: LoopConfig,
) -> Result<SVector<f64, M>, ScenarioError> {
    for (i, &v) in m.iter().enumerate() {
        non_negative(&format!("human.limb_mass_kg[{i}]"), v)?;
    }
    if m.iter().any(|&v| v > 0.0) && matches!(loop_kind, LoopConfig::Continuous) {
        return Err(invalid(
            "human.limb_mass_kg",
            "a limb mass (model (3)) needs simulation.loop.kind = \"sampled\": in the continuous loop the measured force would depend on the acceleration it causes (an algebraic loop)",
        ));
    }
    Ok(SVector::from(m))
}

/// The most a path's phase may advance in one step of the run (rad): 0.1, at least 63 steps a
/// revolution (**beyond the paper**; a bound of this project's, documented in
/// docs/robustness.md). A path faster than that is not resolved by the run's own step: its
/// first samples would jump the plan by a sizeable part of a revolution, the loop would fault
/// within milliseconds and the fault would name a controller state, not the path.
pub const MAX_PATH_PHASE_PER_STEP_RAD: f64 = 0.1;

/// A path's angular rate `rate_rad_s` (at `field`) that the run's step resolves:
/// `|ω| · step ≤` [`MAX_PATH_PHASE_PER_STEP_RAD`] for the step of [`loop_step_s`].
pub fn check_path_rate(
    field: &str,
    rate_rad_s: f64,
    simulation: &SimulationConfig,
) -> Result<(), ScenarioError> {
    let Some(step) = loop_step_s(simulation) else {
        return Ok(());
    };
    let limit = MAX_PATH_PHASE_PER_STEP_RAD / step;
    if rate_rad_s.abs() > limit {
        return Err(ScenarioError::Value(ValueError::new(
            field,
            Problem::Implausible {
                value: rate_rad_s,
                limit,
                reason: format!(
                    "a step of {step} s (the RK4 step or the controller period) resolves a path \
                     of at most {MAX_PATH_PHASE_PER_STEP_RAD} rad per step: give a slower path \
                     or a shorter step"
                ),
            },
        )));
    }
    Ok(())
}

/// The checks of `[time]` and `[simulation]` every scenario shares: positive times that fit
/// together, a step or a controller period that divides them into whole steps, and no more
/// steps than a run may take.
pub fn check_run(time: &TimeConfig, simulation: &SimulationConfig) -> Result<(), ScenarioError> {
    check_times(time)?;
    let step = check_integrator(time, &simulation.integrator)?;
    if let LoopConfig::Sampled { rate_hz } = simulation.loop_kind {
        check_sampled(time, rate_hz, step)?;
    } else if let Some(dt) = step {
        if !whole_multiple(time.output_interval_s, dt) {
            return Err(invalid(
                "simulation.integrator.dt_s",
                format!(
                    "{dt} s does not divide time.output_interval_s = {} s into whole steps: \
                         the trace is recorded on the step grid, so the step used would not be \
                         {dt} s; give the output interval or a whole fraction of it (or set \
                         time.output_interval_s to a whole multiple of the step)",
                    time.output_interval_s
                ),
            ));
        }
    }
    if let Some(dt) = step {
        if !whole_multiple(time.t_final_s, dt) {
            return Err(invalid(
                "simulation.integrator.dt_s",
                format!(
                    "{dt} s does not divide time.t_final_s = {} s into whole steps: the last \
                         step would be cut short",
                    time.t_final_s
                ),
            ));
        }
    }
    Ok(())
}

/// `[time]`: positive times that fit together, within the trace's row limit.
fn check_times(time: &TimeConfig) -> Result<(), ScenarioError> {
    positive("time.t_final_s", time.t_final_s)?;
    positive("time.output_interval_s", time.output_interval_s)?;
    if time.output_interval_s > time.t_final_s {
        return Err(invalid(
            "time.output_interval_s",
            format!(
                "{} s exceeds time.t_final_s = {} s",
                time.output_interval_s, time.t_final_s
            ),
        ));
    }
    // The times are valid by now; what the simulator's own check adds is the trace's row
    // limit (the trace is allocated up front).
    run_times(time).validate().map_err(ScenarioError::Times)?;
    non_negative("time.settle_time_s", time.settle_time_s)?;
    if time.settle_time_s >= time.t_final_s {
        return Err(invalid(
            "time.settle_time_s",
            format!(
                "{} s must be below time.t_final_s = {} s",
                time.settle_time_s, time.t_final_s
            ),
        ));
    }
    Ok(())
}

/// A count of steps (or samples) over the run, refused above [`MAX_STEPS`]: a step so small that
/// the run would never end (a typo such as `dt_s = 1e-12`) would otherwise hang the caller.
fn too_many(time: &TimeConfig, field: &str, count: f64, what: &str) -> Result<(), ScenarioError> {
    if count > MAX_STEPS as f64 {
        Err(invalid(
            field,
            format!(
                "gives {count:.3e} {what} over time.t_final_s = {} s, more than the {:e} a \
                     run may take",
                time.t_final_s, MAX_STEPS as f64
            ),
        ))
    } else {
        Ok(())
    }
}

/// `[simulation.integrator]`: its tolerances and step; the fixed step, if it has one.
fn check_integrator(
    time: &TimeConfig,
    integrator: &IntegratorConfig,
) -> Result<Option<f64>, ScenarioError> {
    match *integrator {
        IntegratorConfig::Rk4 { dt_s } => {
            positive("simulation.integrator.dt_s", dt_s)?;
            if dt_s > time.t_final_s {
                return Err(invalid(
                    "simulation.integrator.dt_s",
                    format!("{dt_s} s exceeds time.t_final_s = {} s", time.t_final_s),
                ));
            }
            let count = time.t_final_s / dt_s;
            too_many(
                time,
                "simulation.integrator.dt_s",
                count,
                "integration steps",
            )?;
            Ok(Some(dt_s))
        }
        IntegratorConfig::Dopri5 {
            rtol,
            atol,
            h_max_s,
            max_steps,
        } => {
            positive("simulation.integrator.rtol", rtol)?;
            positive("simulation.integrator.atol", atol)?;
            if max_steps == Some(0) {
                return Err(invalid(
                    "simulation.integrator.max_steps",
                    "must be at least 1, got 0",
                ));
            }
            if let Some(h) = h_max_s {
                positive("simulation.integrator.h_max_s", h)?;
                let count = time.t_final_s / h;
                too_many(
                    time,
                    "simulation.integrator.h_max_s",
                    count,
                    "steps at least",
                )?;
            }
            Ok(None)
        }
    }
}

/// The sampled loop: a controller period that divides the output interval and the run into
/// whole periods, and a fixed step that divides the period.
fn check_sampled(time: &TimeConfig, rate_hz: f64, step: Option<f64>) -> Result<(), ScenarioError> {
    positive("simulation.loop.rate_hz", rate_hz)?;
    let count = time.t_final_s * rate_hz;
    too_many(time, "simulation.loop.rate_hz", count, "controller samples")?;
    let period = 1.0 / rate_hz;
    if period > time.t_final_s {
        return Err(invalid(
            "simulation.loop.rate_hz",
            format!("period {period} s exceeds time.t_final_s"),
        ));
    }
    let ratio = time.output_interval_s / period;
    if ratio.round() < 1.0 || (ratio - ratio.round()).abs() > 1e-6 * ratio {
        return Err(invalid(
            "time.output_interval_s",
            format!(
                "{} s is not a whole multiple of the controller period {period} s",
                time.output_interval_s
            ),
        ));
    }
    if !whole_multiple(time.t_final_s, period) {
        return Err(invalid(
            "time.t_final_s",
            format!(
                "{} s is not a whole multiple of the controller period {period} s \
                     (simulation.loop.rate_hz = {rate_hz}): the last period would be cut short",
                time.t_final_s
            ),
        ));
    }
    if let Some(dt) = step {
        if !whole_multiple(period, dt) {
            return Err(invalid(
                "simulation.integrator.dt_s",
                format!(
                    "{dt} s does not divide the controller period {period} s \
                         (simulation.loop.rate_hz = {rate_hz}) into whole steps: the plant is \
                         integrated in equal steps over each period, so the step used would \
                         not be {dt} s; give the period or a whole fraction of it"
                ),
            ));
        }
    }
    Ok(())
}

/// Theorem 2's precondition `‖e1(0)‖ < κ_e` for the barrier law (24): `e10` is `‖e1(0)‖`,
/// `what` says what it is made of, for the message.
pub fn check_barrier_start(
    inner: &hri_blf::InnerLoopConfig,
    e10: f64,
    what: impl FnOnce() -> String,
) -> Result<(), ScenarioError> {
    if inner.law == ControlLaw::Barrier && !(e10 < inner.kappa_e_m) {
        return Err(invalid(
            "inner.kappa_e_m",
            format!(
                "κ_e = {} m must exceed ‖e1(0)‖ = {e10} m (Theorem 2), ‖e1(0)‖ = {}",
                inner.kappa_e_m,
                what()
            ),
        ));
    }
    Ok(())
}

/// The outer loop of `[outer]`, its start `[x_b, ẋ_b]` checked: adaptive or fixed as
/// configured; the fixed-at-start mode frozen at the signals `start` gives for `t = 0` (called
/// only in that mode).
pub fn outer_loop<const M: usize>(
    c: &hri_impedance::ImpedanceConfig,
    x_b: &[f64],
    x_b_dot: &[f64],
    start: impl FnOnce() -> Result<OuterSignals<M>, ScenarioError>,
) -> Result<ImpedanceLoop<M>, ScenarioError> {
    let outer = if matches!(c.mode, ImpedanceMode::FixedAtStart { .. }) {
        ImpedanceLoop::<M>::fixed_at_start(c, 0.0, x_b, x_b_dot, &start()?).map_err(
            |e| match e {
                StartError::Config(e) => ScenarioError::Outer(e),
                other => ScenarioError::Frozen(other),
            },
        )?
    } else {
        ImpedanceLoop::<M>::new(c).map_err(ScenarioError::Outer)?
    };
    // The start is checked here, once: the loops' start states are built from it later.
    outer
        .initial_state(x_b, x_b_dot)
        .map_err(ScenarioError::OuterStart)?;
    Ok(outer)
}
