//! The controllers at a run-time task dimension (2: the planar arm; 3: an arm's tool point),
//! over slices: the cascade of Algorithm 1 ([`Cascade`]), behind its watchdog ([`Supervised`]),
//! and each loop on its own ([`InnerLoop`], [`ImpedanceLoop`]). Each holds its validated loops
//! and its state; `step` allocates nothing; the state saves into and restores from a flat
//! buffer whose parts [`StateLayout`] names.

use crate::error::{ApiError, sized};
use crate::fault::{Fault, Faulted};
use hri_cascade::nalgebra::SVector;
use hri_cascade::{
    CascadeFault, CascadeState, ControlLoop, ImpedanceConfig, InnerFault, InnerLoopConfig,
    InnerSignals, InnerWorkspace, OuterFault, OuterSignals, OuterWorkspace, Period,
    SupervisedState, WatchdogConfig, WatchdogMemory,
};
use hri_loop::ScenarioError;

/// The task dimensions the controllers take.
pub const TASK_DIMS: [usize; 3] = [2, 3, 6];

/// The measured and planned signals of a sample, in the order every `step` takes them:
/// `x` (m), `x_dot` (m/s), `x_d` (m), `x_d_dot` (m/s), `x_d_ddot` (m/s²), `f_h` (N).
pub const SIGNALS: [&str; 6] = ["x", "x_dot", "x_d", "x_d_dot", "x_d_ddot", "f_h"];

/// The inner loop's signals, in the order [`InnerLoop::step`] takes them: `x`, `x_dot`, `x_d`,
/// and the reference `x_m`, `x_m_dot`, `x_m_ddot`, and `f_h`.
pub const INNER_SIGNALS: [&str; 7] = ["x", "x_dot", "x_d", "x_m", "x_m_dot", "x_m_ddot", "f_h"];

/// The outer loop's outputs, in the order [`ImpedanceLoop::step`] writes them (each of the
/// task's dimension): `x_m` (m), `x_m_dot` (m/s), `x_m_ddot` (m/s²), `b_r`, `k_r` (per kg of
/// `M_r`).
pub const OUTER_OUTPUTS: [&str; 5] = ["x_m", "x_m_dot", "x_m_ddot", "b_r", "k_r"];

/// A pose task's coordinates `[p; log(R R_cᵀ)]` of a tool at `position` with the rotation
/// `rotation` (row-major) in the chart centred at `centre` (the identity when `None`):
/// [`ControllerSpec::pose_coordinates`], refused for a task of `task_dim ≠ 6` axes.
pub(crate) fn pose_coordinates(
    task_dim: usize,
    centre: Option<&[[f64; 3]; 3]>,
    position: &[f64],
    rotation: &[f64],
) -> Result<[f64; 6], ApiError> {
    if task_dim != 6 {
        return Err(ApiError::invalid(
            "rotation",
            format!(
                "a task of {task_dim} axes has no orientation: pose coordinates are the pose \
                 task's (six axes)"
            ),
        ));
    }
    let p = crate::error::finite("position", sized("position", position, 3, "x, y, z")?)?;
    let r = sized("rotation", rotation, 9, "a 3 × 3 matrix by rows")?;
    let rows = std::array::from_fn(|i| std::array::from_fn(|j| r[3 * i + j]));
    let r = hri_so3::rotation("rotation", rows).map_err(ApiError::config)?;
    let centre = match centre {
        Some(c) => nalgebra::Matrix3::from_fn(|i, j| c[i][j]),
        None => nalgebra::Matrix3::identity(),
    };
    let o = hri_so3::chart(&r, &centre);
    Ok([p[0], p[1], p[2], o.x, o.y, o.z])
}

/// `task_dim` if the controllers take it.
pub fn check_task_dim(task_dim: usize) -> Result<usize, ApiError> {
    if TASK_DIMS.contains(&task_dim) {
        Ok(task_dim)
    } else {
        Err(ApiError::Choice(format!(
            "task_dim = {task_dim}: the controllers take 2 axes (the planar arm), 3 (an arm's tool point) or 6 (its whole pose: position, then orientation)"
        )))
    }
}

/// The signals of a sample from six slices of `M` values (lengths checked before).
#[inline]
pub fn outer_signals<const M: usize>(v: [&[f64]; 6]) -> OuterSignals<M> {
    let at = |k: usize| SVector::<f64, M>::from_column_slice(v[k]);
    OuterSignals {
        x: at(0),
        x_dot: at(1),
        x_d: at(2),
        x_d_dot: at(3),
        x_d_ddot: at(4),
        f_h: at(5),
    }
}

/// The first of `names` whose slice has not `dim` values.
#[inline]
fn wrong_length(names: &[&'static str], v: &[&[f64]], dim: usize) -> Option<StepError> {
    names
        .iter()
        .zip(v)
        .find(|(_, s)| s.len() != dim)
        .map(|(name, s)| StepError::Shape {
            signal: name,
            len: s.len(),
            expected: dim,
        })
}

/// What a controller is made from: the loops' tables, the reference model's start, the task
/// dimension and, for a `fixed_at_start` outer loop, the signals at `t = 0` it freezes the
/// impedance at.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerSpec {
    /// `[inner]`.
    pub inner: InnerLoopConfig,
    /// `[outer]`.
    pub outer: ImpedanceConfig,
    /// `x_b(0)` (m), `task_dim` values.
    pub x_b0: Vec<f64>,
    /// `ẋ_b(0)` (m/s), `task_dim` values.
    pub x_b_dot0: Vec<f64>,
    /// 2, 3 or 6 (the whole pose: position rows, then orientation rows).
    pub task_dim: usize,
    /// The six signals at `t = 0` ([`SIGNALS`], flattened), for a `fixed_at_start` outer loop.
    pub start: Option<Vec<f64>>,
    /// On the pose task (`task_dim = 6`, beyond the paper): the chart's centre `R_c` whose
    /// coordinates the orientation rows of `x`, `x_d` are ([`Self::pose_coordinates`]); the
    /// identity when `None` (`x_o = log(R)`). A pose scenario's spec holds its plan's.
    pub chart_centre: Option<[[f64; 3]; 3]>,
}

impl ControllerSpec {
    /// The loops of `task_dim` axes, starting on the plan (`x_b = 0`).
    pub fn new(
        inner: InnerLoopConfig,
        outer: ImpedanceConfig,
        task_dim: usize,
    ) -> Result<Self, ApiError> {
        check_task_dim(task_dim)?;
        Ok(Self {
            inner,
            outer,
            x_b0: vec![0.0; task_dim],
            x_b_dot0: vec![0.0; task_dim],
            task_dim,
            start: None,
            chart_centre: None,
        })
    }

    /// With the chart's centre `R_c` of a pose task (9 values, row-major): a rotation, checked
    /// as [`hri_so3::rotation`] checks one, and kept as given (a spec's own centre, saved and
    /// restored, gives the same coordinates bit for bit).
    pub fn with_chart_centre(mut self, centre: &[f64]) -> Result<Self, ApiError> {
        let c = sized("chart_centre", centre, 9, "a 3 × 3 matrix by rows")?;
        let rows: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| c[3 * i + j]));
        hri_so3::rotation("chart_centre", rows).map_err(ApiError::config)?;
        self.chart_centre = Some(rows);
        Ok(self)
    }

    /// The task coordinates `[p; log(R R_cᵀ)]` of a pose task's tool at `position` (m, 3
    /// values) with the rotation `rotation` (9 values, row-major: the tool's axes in the base
    /// frame, as libfranka's `O_T_EE`'s upper-left block read by rows), `R_c` the
    /// [`Self::chart_centre`]: what `x` and `x_d` of a step hold on six axes (their rates are
    /// `[v; ω]`, the angular velocity in the base frame). `rotation` must be a rotation (within
    /// [`hri_so3::ROTATION_TOLERANCE`], determinant +1), else refused naming it.
    pub fn pose_coordinates(
        &self,
        position: &[f64],
        rotation: &[f64],
    ) -> Result<[f64; 6], ApiError> {
        pose_coordinates(
            self.task_dim,
            self.chart_centre.as_ref(),
            position,
            rotation,
        )
    }

    /// From the TOML of an `[inner]` and an `[outer]` table (without their headers; the
    /// paper's tables where `None`).
    pub fn from_tables(
        inner_toml: Option<&str>,
        outer_toml: Option<&str>,
        task_dim: usize,
    ) -> Result<Self, ApiError> {
        let parse = |e: toml::de::Error| ApiError::config(ScenarioError::Parse(e));
        let inner = match inner_toml {
            Some(t) => toml::from_str(t).map_err(parse)?,
            None => InnerLoopConfig::paper(),
        };
        let outer = match outer_toml {
            Some(t) => toml::from_str(t).map_err(parse)?,
            None => ImpedanceConfig::paper_adaptive(),
        };
        Self::new(inner, outer, task_dim)
    }

    /// With the reference model's start `x_b(0)`, `ẋ_b(0)` (lengths checked).
    pub fn with_reference_start(
        mut self,
        x_b0: &[f64],
        x_b_dot0: &[f64],
    ) -> Result<Self, ApiError> {
        let d = self.task_dim;
        self.x_b0 = sized("x_b0", x_b0, d, "one per task axis")?.to_vec();
        self.x_b_dot0 = sized("x_b_dot0", x_b_dot0, d, "one per task axis")?.to_vec();
        Ok(self)
    }

    /// With the signals at `t = 0` that a `fixed_at_start` outer loop freezes its impedance at:
    /// `6 · task_dim` values, [`SIGNALS`] in order.
    pub fn with_start(mut self, start: &[f64]) -> Result<Self, ApiError> {
        let n = 6 * self.task_dim;
        self.start = Some(sized("start", start, n, "six vectors of the task's axes")?.to_vec());
        Ok(self)
    }

    /// The outer loop, frozen at the start's signals in the `fixed_at_start` mode (the rule of
    /// every study: [`hri_loop::outer_loop`]).
    fn outer_loop<const M: usize>(&self) -> Result<hri_cascade::ImpedanceLoop<M>, ApiError> {
        hri_loop::outer_loop::<M>(&self.outer, &self.x_b0, &self.x_b_dot0, || {
            let Some(v) = &self.start else {
                return Err(ScenarioError::Invalid {
                    field: "outer.mode.kind".into(),
                    message: "\"fixed_at_start\" freezes the impedance at the start's signals: \
                              pass start= (x, x_dot, x_d, x_d_dot, x_d_ddot, f_h at t = 0)"
                        .into(),
                });
            };
            let part = |k: usize| &v[k * M..(k + 1) * M];
            Ok(outer_signals::<M>(std::array::from_fn(part)))
        })
        .map_err(ApiError::from)
    }

    fn inner_loop<const M: usize>(&self) -> Result<hri_cascade::InnerLoop<M>, ApiError> {
        hri_cascade::InnerLoop::<M>::new(&self.inner)
            .map_err(|e| ApiError::config(ScenarioError::Inner(e)))
    }

    fn cascade<const M: usize>(&self, period: Period) -> Result<CascadeOf<M>, ApiError> {
        let cascade =
            hri_cascade::Cascade::new(self.outer_loop::<M>()?, self.inner_loop::<M>()?, period);
        let state = cascade
            .initial_state(&self.x_b0, &self.x_b_dot0)
            .map_err(|e| ApiError::config(ScenarioError::OuterStart(e)))?;
        Ok(CascadeOf {
            cascade,
            state,
            last: None,
        })
    }
}

/// Why a sample was not stepped (real-time: `Copy`, allocation-free).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StepError {
    /// A signal has another length than the task's axes (a programming error of the caller).
    #[error("{signal}: {len} values, expected {expected} (one per task axis)")]
    Shape {
        /// The signal.
        signal: &'static str,
        /// Its length.
        len: usize,
        /// The task's dimension.
        expected: usize,
    },
    /// The sample's time is not finite, or not later than the last stepped sample's.
    #[error("t = {t} s: {}", match last {
        Some(l) => format!("not later than the last sample at {l} s"),
        None => "not finite".to_string(),
    })]
    Time {
        /// The time (s).
        t: f64,
        /// The last stepped sample's time (s), when it is not later.
        last: Option<f64>,
    },
    /// A loop refused the sample (the state is as before).
    #[error("t = {t} s: {fault}")]
    Fault {
        /// The time (s).
        t: f64,
        /// The loop's fault.
        fault: CascadeFault,
    },
}

impl StepError {
    /// The fault in the one list ([`Fault`]), for a loop's fault.
    pub fn fault(&self) -> Option<Fault> {
        match self {
            StepError::Fault { fault, .. } => Some(Fault::of_cascade(fault)),
            _ => None,
        }
    }
}

/// Why a saved state was refused (nothing changed).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StateError {
    /// The buffer's length is not the state's.
    #[error("state: {got} values, expected {expected}")]
    Length {
        /// The state's length.
        expected: usize,
        /// The buffer's.
        got: usize,
    },
    /// A value of a part is not finite (where `NaN` does not mean "none").
    #[error("state `{part}[{index}]` = {value} is not finite")]
    NonFinite {
        /// The part ([`StateLayout`]).
        part: &'static str,
        /// The element.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// The watchdog's count of faulty samples is not a whole number `≥ 0`.
    #[error("state `faulty_since_good` = {value} is not a count (a whole number ≥ 0)")]
    Count {
        /// Its value.
        value: f64,
    },
}

/// The parts of a controller's flat state, in order, with their lengths: `outer` (`[x_b, ẋ_b,
/// Ŵ2]`), `w1` (`Ŵ1`, axis-major); a supervised controller's then `last_t` (s, `NaN`: none
/// yet), `faulty_since_good`, `last_tau` (N, all `NaN`: none yet).
pub type StateLayout = Vec<(&'static str, usize)>;

fn check_finite(part: &'static str, v: &[f64]) -> Result<(), StateError> {
    match v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        None => Ok(()),
        Some((index, &value)) => Err(StateError::NonFinite { part, index, value }),
    }
}

/// A value for a 2-axis task, a 3-axis one or the 6-axis pose task.
#[derive(Debug, Clone)]
enum ByDim<A, B, C> {
    Two(A),
    Three(B),
    Six(C),
}

/// `$body` with `$x` the value of whichever task dimension `$e` holds, `$m` its dimension.
macro_rules! by_dim {
    ($e:expr, $x:ident => $body:expr) => {
        match $e {
            ByDim::Two($x) => $body,
            ByDim::Three($x) => $body,
            ByDim::Six($x) => $body,
        }
    };
}

/// `f::<2>()`, `f::<3>()` or `f::<6>()` by `task_dim`, refused when it is none of
/// [`TASK_DIMS`].
macro_rules! of_dim {
    ($task_dim:expr, $f:ident($($a:expr),*)) => {
        match check_task_dim($task_dim)? {
            2 => ByDim::Two($f::<2>($($a),*)?),
            3 => ByDim::Three($f::<3>($($a),*)?),
            _ => ByDim::Six($f::<6>($($a),*)?),
        }
    };
}

/// What the outer loop gave at a controller's last sample (beyond the paper's interface: a
/// driver records it beside its own signals, e.g. for a replay), borrowed from the controller.
/// Each slice has the task's dimension.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Adapted<'a> {
    /// The time of the sample (s).
    pub t_s: f64,
    /// The reference trajectory `x_m = x_d + x_b` (m), eq. (2); on a pose task's rotational
    /// rows the reference orientation in the signals' chart (rad).
    pub x_m: &'a [f64],
    /// The damping `B_r` in use, per task axis (N·s/m per kg of `M_r`; N·m·s/rad per kg·m²
    /// on rotational rows): `B̂_r = Ŵ2ᵀh2` of eq. (30) after any limits, `B_r = 2λ2` of (29).
    pub b_r: &'a [f64],
    /// The stiffness `K_r = B_r²/(4 M_r)` (or the fixed one), per task axis (N/m per kg;
    /// N·m/rad per kg·m² on rotational rows), `K_r = λ2²` of (29).
    pub k_r: &'a [f64],
}

/// The outer loop's output of a sample, kept by value (no allocation).
#[derive(Debug, Clone, Copy)]
struct LastOuter<const M: usize> {
    t: f64,
    x_m: SVector<f64, M>,
    b_r: SVector<f64, M>,
    k_r: SVector<f64, M>,
}

impl<const M: usize> LastOuter<M> {
    fn of(t: f64, o: &hri_cascade::OuterOutput<M>) -> Self {
        Self {
            t,
            x_m: o.x_m,
            b_r: o.b_r,
            k_r: o.k_r,
        }
    }

    fn view(&self) -> Adapted<'_> {
        Adapted {
            t_s: self.t,
            x_m: self.x_m.as_slice(),
            b_r: self.b_r.as_slice(),
            k_r: self.k_r.as_slice(),
        }
    }
}

/// The cascade of one task dimension and its state.
#[derive(Debug, Clone)]
struct CascadeOf<const M: usize> {
    cascade: hri_cascade::Cascade<M>,
    state: CascadeState,
    last: Option<LastOuter<M>>,
}

impl<const M: usize> CascadeOf<M> {
    #[inline]
    fn step(&mut self, t: f64, v: [&[f64]; 6], tau: &mut [f64]) -> Result<(), StepError> {
        let s = outer_signals::<M>(v);
        let (oo, io) = self
            .cascade
            .step(t, &s, &mut self.state)
            .map_err(|fault| StepError::Fault { t, fault })?;
        tau.copy_from_slice(io.tau.as_slice());
        self.last = Some(LastOuter::of(t, &oo));
        Ok(())
    }
}

fn save_cascade(st: &CascadeState, out: &mut [f64]) -> usize {
    let (o, w) = (st.outer(), st.w1());
    out[..o.len()].copy_from_slice(o);
    out[o.len()..o.len() + w.len()].copy_from_slice(w);
    o.len() + w.len()
}

/// The cascade's part of `from` checked; its length.
fn check_cascade(st: &CascadeState, from: &[f64]) -> Result<usize, StateError> {
    let (no, nw) = (st.outer().len(), st.w1().len());
    check_finite("outer", &from[..no])?;
    check_finite("w1", &from[no..no + nw])?;
    Ok(no + nw)
}

fn restore_cascade(st: &mut CascadeState, from: &[f64]) {
    let no = st.outer().len();
    let nw = st.w1().len();
    st.outer_mut().copy_from_slice(&from[..no]);
    st.w1_mut().copy_from_slice(&from[no..no + nw]);
}

fn cascade_layout(st: &CascadeState) -> StateLayout {
    vec![("outer", st.outer().len()), ("w1", st.w1().len())]
}

/// The paper's two loops in cascade (Algorithm 1) at a sample period, for a 2- or 3-axis task,
/// with its state: `step` writes the command and advances the state by one period. A sample's
/// time must be finite and later than the last stepped one ([`StepError::Time`]); a fault
/// leaves the state as it was.
#[derive(Debug, Clone)]
pub struct Cascade {
    by: ByDim<CascadeOf<2>, CascadeOf<3>, CascadeOf<6>>,
    spec: ControllerSpec,
    period: Period,
    last_t: Option<f64>,
}

impl Cascade {
    /// The cascade of `spec`, stepped every `period_s`.
    pub fn new(spec: ControllerSpec, period_s: f64) -> Result<Self, ApiError> {
        let period = Period::new(period_s)?;
        let by = of_dim!(spec.task_dim, cascade_of(&spec, period));
        Ok(Self {
            by,
            spec,
            period,
            last_t: None,
        })
    }

    /// What it was made from.
    pub fn spec(&self) -> &ControllerSpec {
        &self.spec
    }

    /// The sample period.
    pub fn period(&self) -> Period {
        self.period
    }

    /// 2, 3 or 6 (the whole pose: position rows, then orientation rows).
    pub fn task_dim(&self) -> usize {
        self.spec.task_dim
    }

    /// One sample at `t` (s) with the six signals ([`SIGNALS`]): the command (N, task space)
    /// into `tau`, then the state advanced. Allocation-free.
    #[inline]
    pub fn step(&mut self, t: f64, v: [&[f64]; 6], tau: &mut [f64]) -> Result<(), StepError> {
        let d = self.spec.task_dim;
        by_dim!(&mut self.by, c => c.last = None);
        if let Some(e) = wrong_length(&SIGNALS, &v, d).or(wrong_length(&["tau"], &[tau], d)) {
            return Err(e);
        }
        if !t.is_finite() || self.last_t.is_some_and(|l| !(t > l)) {
            return Err(StepError::Time {
                t,
                last: self.last_t.filter(|_| t.is_finite()),
            });
        }
        by_dim!(&mut self.by, c => c.step(t, v, tau))?;
        self.last_t = Some(t);
        Ok(())
    }

    /// What the outer loop gave at the last sample: `x_m`, `B_r`, `K_r` ([`Adapted`]);
    /// `None` before the first sample, after a refused or faulted one, a [`Self::restore`] or
    /// a [`Self::reset`]. Allocation-free.
    pub fn adapted(&self) -> Option<Adapted<'_>> {
        by_dim!(&self.by, c => c.last.as_ref().map(LastOuter::view))
    }

    /// The state's parts.
    pub fn layout(&self) -> StateLayout {
        by_dim!(&self.by, c => cascade_layout(&c.state))
    }

    /// The state's length (doubles).
    pub fn state_len(&self) -> usize {
        by_dim!(&self.by, c => c.state.outer().len() + c.state.w1().len())
    }

    /// The state into `out` ([`Self::state_len`] values).
    pub fn save(&self, out: &mut [f64]) -> Result<(), StateError> {
        check_len(self.state_len(), out.len())?;
        by_dim!(&self.by, c => save_cascade(&c.state, out));
        Ok(())
    }

    /// Restore a saved state (checked first; nothing changes on an error). The clock is
    /// forgotten: the next sample may have any finite time.
    pub fn restore(&mut self, from: &[f64]) -> Result<(), StateError> {
        check_len(self.state_len(), from.len())?;
        by_dim!(&mut self.by, c => {
            check_cascade(&c.state, from)?;
            restore_cascade(&mut c.state, from);
            c.last = None;
        });
        self.last_t = None;
        Ok(())
    }

    /// Back to the start: the initial state, no sample stepped yet.
    pub fn reset(&mut self) {
        let (spec, period) = (&self.spec, self.period);
        // The spec was validated when the cascade was made: this cannot fail.
        if let Ok(by) = (|| Ok::<_, ApiError>(of_dim!(spec.task_dim, cascade_of(spec, period))))() {
            self.by = by;
        }
        self.last_t = None;
    }
}

fn cascade_of<const M: usize>(
    spec: &ControllerSpec,
    period: Period,
) -> Result<CascadeOf<M>, ApiError> {
    spec.cascade::<M>(period)
}

fn check_len(expected: usize, got: usize) -> Result<(), StateError> {
    if expected == got {
        Ok(())
    } else {
        Err(StateError::Length { expected, got })
    }
}

/// The supervised cascade of one task dimension and its state.
#[derive(Debug, Clone)]
struct SupervisedOf<const M: usize> {
    supervised: hri_cascade::Supervised<M>,
    state: SupervisedState<M>,
    last: Option<LastOuter<M>>,
}

fn supervised_of<const M: usize>(
    spec: &ControllerSpec,
    period: Period,
    watchdog: &WatchdogConfig,
) -> Result<SupervisedOf<M>, ApiError> {
    let CascadeOf { cascade, state, .. } = spec.cascade::<M>(period)?;
    let supervised = hri_cascade::Supervised::new(cascade, watchdog)
        .map_err(|e| ApiError::Value(e.within("watchdog")))?;
    let mut st = supervised
        .initial_state(&spec.x_b0, &spec.x_b_dot0)
        .map_err(|e| ApiError::config(ScenarioError::OuterStart(e)))?;
    st.cascade = state;
    Ok(SupervisedOf {
        supervised,
        state: st,
        last: None,
    })
}

impl<const M: usize> SupervisedOf<M> {
    #[inline]
    fn step(&mut self, t: f64, v: [&[f64]; 6], tau: &mut [f64]) -> Result<(), Faulted> {
        let c = self
            .supervised
            .step(t, &outer_signals::<M>(v), &mut self.state);
        tau.copy_from_slice(c.tau.as_slice());
        match c.status {
            Ok((oo, _)) => {
                self.last = Some(LastOuter::of(t, &oo));
                Ok(())
            }
            Err((detail, action)) => Err(Faulted {
                fault: Fault::of_watchdog(&detail),
                action,
                detail,
            }),
        }
    }

    fn save(&self, out: &mut [f64]) {
        let n = save_cascade(&self.state.cascade, out);
        let m = self.state.memory();
        let rest = &mut out[n..];
        rest[0] = m.last_t.unwrap_or(f64::NAN);
        rest[1] = f64::from(m.faulty_since_good);
        match m.last_tau {
            Some(tau) => rest[2..].copy_from_slice(tau.as_slice()),
            None => rest[2..].fill(f64::NAN),
        }
    }

    fn restore(&mut self, from: &[f64]) -> Result<(), StateError> {
        let n = check_cascade(&self.state.cascade, from)?;
        let rest = &from[n..];
        let last_t = match rest[0] {
            t if t.is_nan() => None,
            t if t.is_finite() => Some(t),
            value => {
                return Err(StateError::NonFinite {
                    part: "last_t",
                    index: 0,
                    value,
                });
            }
        };
        let count = rest[1];
        if !(count >= 0.0 && count <= f64::from(u32::MAX) && count.fract() == 0.0) {
            return Err(StateError::Count { value: count });
        }
        let tau = &rest[2..];
        let last_tau = if tau.iter().all(|x| x.is_nan()) {
            None
        } else {
            check_finite("last_tau", tau)?;
            Some(SVector::from_column_slice(tau))
        };
        restore_cascade(&mut self.state.cascade, from);
        self.last = None;
        self.state.set_memory(WatchdogMemory {
            last_t,
            last_tau,
            faulty_since_good: count as u32,
        });
        Ok(())
    }
}

/// Why a supervised sample's command is the safe one, or the call was wrong.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum SampleError {
    /// A signal or the command's buffer has another length than the task's axes: nothing
    /// was written.
    #[error("{signal}: {len} values, expected {expected} (one per task axis)")]
    Shape {
        /// The signal.
        signal: &'static str,
        /// Its length.
        len: usize,
        /// The task's dimension.
        expected: usize,
    },
    /// The sample faulted: the safe command was written.
    #[error("{}", .0.detail)]
    Faulted(Faulted),
}

/// The cascade behind its watchdog (beyond the paper), for a robot's loop: `step` always writes
/// a finite command, and a late, repeated or non-finite sample, a gap of lost samples or a
/// fault of the loops is named ([`Fault`]) with the safe command (the last one held once,
/// then zero force).
#[derive(Debug, Clone)]
pub struct Supervised {
    by: ByDim<SupervisedOf<2>, SupervisedOf<3>, SupervisedOf<6>>,
    spec: ControllerSpec,
    period: Period,
    watchdog: WatchdogConfig,
}

impl Supervised {
    /// The cascade of `spec` every `period_s`, behind a watchdog that calls more than
    /// `max_gap_periods` periods between accepted samples a gap.
    pub fn new(
        spec: ControllerSpec,
        period_s: f64,
        max_gap_periods: f64,
    ) -> Result<Self, ApiError> {
        let period = Period::new(period_s)?;
        let watchdog = WatchdogConfig { max_gap_periods };
        let by = of_dim!(spec.task_dim, supervised_of(&spec, period, &watchdog));
        Ok(Self {
            by,
            spec,
            period,
            watchdog,
        })
    }

    /// A cascade with its state at this moment, behind a watchdog.
    pub fn of_cascade(cascade: &Cascade, max_gap_periods: f64) -> Result<Self, ApiError> {
        let mut s = Self::new(
            cascade.spec.clone(),
            cascade.period.seconds(),
            max_gap_periods,
        )?;
        match (&mut s.by, &cascade.by) {
            (ByDim::Two(s), ByDim::Two(c)) => s.state.cascade = c.state.clone(),
            (ByDim::Three(s), ByDim::Three(c)) => s.state.cascade = c.state.clone(),
            (ByDim::Six(s), ByDim::Six(c)) => s.state.cascade = c.state.clone(),
            _ => unreachable!("the same spec gives the same dimension"),
        }
        Ok(s)
    }

    /// What it was made from.
    pub fn spec(&self) -> &ControllerSpec {
        &self.spec
    }

    /// The sample period.
    pub fn period(&self) -> Period {
        self.period
    }

    /// The watchdog's gap (periods).
    pub fn max_gap_periods(&self) -> f64 {
        self.watchdog.max_gap_periods
    }

    /// 2, 3 or 6 (the whole pose: position rows, then orientation rows).
    pub fn task_dim(&self) -> usize {
        self.spec.task_dim
    }

    /// One sample at `t` (s) with the six signals ([`SIGNALS`]): the command (N) into `tau`,
    /// finite whenever the lengths are right — the cascade's, or the safe one with the fault.
    /// Allocation-free.
    #[inline]
    pub fn step(&mut self, t: f64, v: [&[f64]; 6], tau: &mut [f64]) -> Result<(), SampleError> {
        let d = self.spec.task_dim;
        by_dim!(&mut self.by, s => s.last = None);
        if let Some(StepError::Shape {
            signal,
            len,
            expected,
        }) = wrong_length(&SIGNALS, &v, d).or(wrong_length(&["tau"], &[tau], d))
        {
            return Err(SampleError::Shape {
                signal,
                len,
                expected,
            });
        }
        by_dim!(&mut self.by, s => s.step(t, v, tau)).map_err(SampleError::Faulted)
    }

    /// What the outer loop gave at the last sample ([`Adapted`]); `None` before the first
    /// sample, after one that faulted (its command is the safe one, not the loops'), a
    /// [`Self::restore`] or a [`Self::reset`]. Allocation-free.
    pub fn adapted(&self) -> Option<Adapted<'_>> {
        by_dim!(&self.by, s => s.last.as_ref().map(LastOuter::view))
    }

    /// The state's parts ([`StateLayout`]).
    pub fn layout(&self) -> StateLayout {
        let d = self.spec.task_dim;
        let mut l = by_dim!(&self.by, s => cascade_layout(&s.state.cascade));
        l.extend([("last_t", 1), ("faulty_since_good", 1), ("last_tau", d)]);
        l
    }

    /// The state's length (doubles): the cascade's, then the watchdog's memory.
    pub fn state_len(&self) -> usize {
        let st = by_dim!(&self.by, s => &s.state.cascade);
        st.outer().len() + st.w1().len() + 2 + self.spec.task_dim
    }

    /// The state into `out` ([`Self::state_len`] values). Allocation-free.
    pub fn save(&self, out: &mut [f64]) -> Result<(), StateError> {
        check_len(self.state_len(), out.len())?;
        by_dim!(&self.by, s => s.save(out));
        Ok(())
    }

    /// Restore a saved state (checked first; nothing changes on an error). Allocation-free.
    pub fn restore(&mut self, from: &[f64]) -> Result<(), StateError> {
        check_len(self.state_len(), from.len())?;
        by_dim!(&mut self.by, s => s.restore(from))
    }

    /// A new run of the robot's clock (a second libfranka `control()` starts again at
    /// `t = 0`): the watchdog forgets the last sample's time, the command it held and its
    /// count of faults; the loops' state (the impedance learned, the weights) is kept.
    pub fn restart_clock(&mut self) {
        by_dim!(&mut self.by, s => s.state.set_memory(WatchdogMemory {
            last_t: None,
            last_tau: None,
            faulty_since_good: 0,
        }));
    }

    /// Back to the start: the loops' initial state and a watchdog that has seen no sample.
    pub fn reset(&mut self) {
        let (spec, period, w) = (&self.spec, self.period, &self.watchdog);
        // The spec and the watchdog were validated when this was made: this cannot fail.
        if let Ok(by) =
            (|| Ok::<_, ApiError>(of_dim!(spec.task_dim, supervised_of(spec, period, w))))()
        {
            self.by = by;
        }
    }
}

/// The inner loop of one task dimension with its weights.
#[derive(Debug, Clone)]
struct InnerOf<const M: usize> {
    inner: hri_cascade::InnerLoop<M>,
    w1: Vec<f64>,
    ws: InnerWorkspace,
}

fn inner_of<const M: usize>(spec: &ControllerSpec) -> Result<InnerOf<M>, ApiError> {
    let inner = spec.inner_loop::<M>()?;
    Ok(InnerOf {
        w1: inner.initial_weights(),
        ws: inner.workspace(),
        inner,
    })
}

impl<const M: usize> InnerOf<M> {
    fn step(
        &mut self,
        t: f64,
        p: Period,
        v: [&[f64]; 7],
        tau: &mut [f64],
    ) -> Result<(), StepError> {
        let at = |k: usize| SVector::<f64, M>::from_column_slice(v[k]);
        let s = InnerSignals {
            x: at(0),
            x_dot: at(1),
            x_d: at(2),
            x_m: at(3),
            x_m_dot: at(4),
            x_m_ddot: at(5),
            f_h: at(6),
        };
        let out = self
            .inner
            .step(t, &mut self.w1, &s, &mut self.ws, p)
            .map_err(|e: InnerFault| StepError::Fault {
                t,
                fault: CascadeFault::Inner(e),
            })?;
        tau.copy_from_slice(out.tau.as_slice());
        Ok(())
    }
}

/// The inner loop on its own (Section 3.2: the law (14) or (24), the weight law (16)) for a 2-
/// or 3-axis task, with its weights `Ŵ1`, stepped every period by forward Euler.
#[derive(Debug, Clone)]
pub struct InnerLoop {
    by: ByDim<InnerOf<2>, InnerOf<3>, InnerOf<6>>,
    spec: ControllerSpec,
    period: Period,
}

impl InnerLoop {
    /// The inner loop of `spec` (its `[inner]`), stepped every `period_s`.
    pub fn new(spec: ControllerSpec, period_s: f64) -> Result<Self, ApiError> {
        let period = Period::new(period_s)?;
        let by = of_dim!(spec.task_dim, inner_of(&spec));
        Ok(Self { by, spec, period })
    }

    /// What it was made from.
    pub fn spec(&self) -> &ControllerSpec {
        &self.spec
    }

    /// The sample period.
    pub fn period(&self) -> Period {
        self.period
    }

    /// One sample with the seven signals ([`INNER_SIGNALS`]): the command `τ` (N) into `tau`,
    /// then `Ŵ1` advanced; a fault leaves `Ŵ1` as it was.
    pub fn step(&mut self, t: f64, v: [&[f64]; 7], tau: &mut [f64]) -> Result<(), StepError> {
        let d = self.spec.task_dim;
        if let Some(e) = wrong_length(&INNER_SIGNALS, &v, d).or(wrong_length(&["tau"], &[tau], d)) {
            return Err(e);
        }
        let p = self.period;
        by_dim!(&mut self.by, l => l.step(t, p, v, tau))
    }

    /// `[("w1", n)]`.
    pub fn layout(&self) -> StateLayout {
        vec![("w1", by_dim!(&self.by, l => l.w1.len()))]
    }

    /// `Ŵ1`.
    pub fn state(&self) -> &[f64] {
        by_dim!(&self.by, l => &l.w1)
    }

    /// Restore `Ŵ1` (checked first).
    pub fn restore(&mut self, w1: &[f64]) -> Result<(), StateError> {
        by_dim!(&mut self.by, l => {
            check_len(l.w1.len(), w1.len())?;
            check_finite("w1", w1)?;
            l.w1.copy_from_slice(w1);
        });
        Ok(())
    }
}

/// The outer loop of one task dimension with its state.
#[derive(Debug, Clone)]
struct OuterOf<const M: usize> {
    outer: hri_cascade::ImpedanceLoop<M>,
    state: Vec<f64>,
    ws: OuterWorkspace,
}

fn outer_of<const M: usize>(spec: &ControllerSpec) -> Result<OuterOf<M>, ApiError> {
    let outer = spec.outer_loop::<M>()?;
    Ok(OuterOf {
        state: outer
            .initial_state(&spec.x_b0, &spec.x_b_dot0)
            .map_err(|e| ApiError::config(ScenarioError::OuterStart(e)))?,
        ws: outer.workspace(),
        outer,
    })
}

impl<const M: usize> OuterOf<M> {
    fn step(
        &mut self,
        t: f64,
        p: Period,
        v: [&[f64]; 6],
        out: &mut [f64],
    ) -> Result<(), StepError> {
        let s = outer_signals::<M>(v);
        let o = self
            .outer
            .step(t, &mut self.state, &s, &mut self.ws, p)
            .map_err(|e: OuterFault| StepError::Fault {
                t,
                fault: CascadeFault::Outer(e),
            })?;
        for (k, v) in [o.x_m, o.x_m_dot, o.x_m_ddot, o.b_r, o.k_r]
            .iter()
            .enumerate()
        {
            out[k * M..(k + 1) * M].copy_from_slice(v.as_slice());
        }
        Ok(())
    }
}

/// The reference model (2) with the outer loop's impedance adaptation (28)-(34) on its own, for
/// a 2- or 3-axis task, with its state `[x_b, ẋ_b, Ŵ2]`, stepped every period by forward Euler.
#[derive(Debug, Clone)]
pub struct ImpedanceLoop {
    by: ByDim<OuterOf<2>, OuterOf<3>, OuterOf<6>>,
    spec: ControllerSpec,
    period: Period,
}

impl ImpedanceLoop {
    /// The outer loop of `spec` (its `[outer]` and reference start), stepped every `period_s`.
    pub fn new(spec: ControllerSpec, period_s: f64) -> Result<Self, ApiError> {
        let period = Period::new(period_s)?;
        let by = of_dim!(spec.task_dim, outer_of(&spec));
        Ok(Self { by, spec, period })
    }

    /// What it was made from.
    pub fn spec(&self) -> &ControllerSpec {
        &self.spec
    }

    /// The sample period.
    pub fn period(&self) -> Period {
        self.period
    }

    /// One sample with the six signals ([`SIGNALS`]): the outputs ([`OUTER_OUTPUTS`], `5 ·
    /// task_dim` values) into `out`, then the state advanced; a fault leaves it as it was.
    pub fn step(&mut self, t: f64, v: [&[f64]; 6], out: &mut [f64]) -> Result<(), StepError> {
        let d = self.spec.task_dim;
        if let Some(e) = wrong_length(&SIGNALS, &v, d).or(wrong_length(&["out"], &[out], 5 * d)) {
            return Err(e);
        }
        let p = self.period;
        by_dim!(&mut self.by, l => l.step(t, p, v, out))
    }

    /// `[("outer", n)]`.
    pub fn layout(&self) -> StateLayout {
        vec![("outer", by_dim!(&self.by, l => l.state.len()))]
    }

    /// `[x_b, ẋ_b, Ŵ2]`.
    pub fn state(&self) -> &[f64] {
        by_dim!(&self.by, l => &l.state)
    }

    /// Restore the state (checked first).
    pub fn restore(&mut self, state: &[f64]) -> Result<(), StateError> {
        by_dim!(&mut self.by, l => {
            check_len(l.state.len(), state.len())?;
            check_finite("outer", state)?;
            l.state.copy_from_slice(state);
        });
        Ok(())
    }
}
