"""Neuro-adaptive impedance control for physical human-robot interaction, from Python.

The scheme of "Neural Impedance Adaption for Assistive Human-Robot Interaction": the inner
loop's barrier-Lyapunov law (24) with the weight law (16), the reference model (2) and the
outer loop's impedance adaptation (28)-(34), in cascade (Algorithm 1). The Rust crates do the
work; the traces come back as numpy arrays.
"""

import os
from typing import Any, Mapping, Optional, Sequence, Union, final

import numpy as np
import numpy.typing as npt

__version__: str

_Vector = Union[npt.NDArray[Any], Sequence[float]]

__all__ = [
    "FAULTS",
    "Arm",
    "Cascade",
    "ConfigError",
    "FaultError",
    "ForceSensor",
    "HriError",
    "ImpedanceLoop",
    "InnerLoop",
    "MomentumObserver",
    "Replay",
    "Run",
    "RunError",
    "Scenario",
    "ShapeError",
    "Supervised",
    "Sweep",
    "__version__",
    "arm_study",
    "paper_replay",
    "paper_study",
    "replay",
    "run_many",
]
"""A vector: a real numpy array (float64, float32, integers of at most 53 bits; one axis, a row
or a column; any strides) or a sequence of numbers."""

FAULTS: list[str]
"""The names of a supervised controller's faults, the library's one list (C's
HRI_STATUS_FAULT_* are their codes, in this order from 10, 20 skipped: C's HRI_STATUS_BUSY)."""

class HriError(Exception):
    """The base of every error of hri_impedance."""

class ConfigError(HriError, ValueError):
    """A configuration or input out of its range; the message names the field and the value.
    Also a `ValueError`."""

class ShapeError(ConfigError):
    """An array of the wrong length or dtype; the message names the argument."""

class FaultError(HriError):
    """A real-time fault of a controller (barrier reached, non-finite signal, Hurwitz lost);
    the message names the time and the signal."""

class RunError(HriError):
    """A run that could not be done (a file unreadable, a trace channel unknown)."""

@final
class Scenario:
    """The parameters of one run, validated; immutable (`with_value` returns a copy). Either the
    planar arm of the paper's study or a bundled arm in 3-D (a [robot] table with a `model`)."""

    @staticmethod
    def from_toml(text: str) -> "Scenario":
        """A scenario from TOML text (the format of the scenario files)."""
    @staticmethod
    def from_file(path: str | os.PathLike[str]) -> "Scenario":
        """A scenario from a TOML file; an arm's relative robot.urdf is taken relative to the
        file."""
    @staticmethod
    def from_urdf(
        urdf: str | os.PathLike[str],
        end_link: str,
        case: str = "adaptive",
        *,
        locked_joints: Optional[Mapping[str, float]] = None,
        tool_offset_m: Optional[Sequence[float]] = None,
        start_posture_rad: Optional[Sequence[float]] = None,
        gravity_compensation: bool = True,
        name: Optional[str] = None,
        pose: bool = False,
    ) -> "Scenario":
        """One case ("adaptive" or "fixed") of the study of your own arm, derived from its URDF
        file as `cargo xtask reproduce --urdf` derives it (start posture, path, posture task and
        kappa_e from the arm; the rest the shipped Panda study's); pose=True: its pose study
        (`--pose`, six or seven joints). A refusal names the keyword to change."""
    @staticmethod
    def paper(case: str) -> "Scenario":
        """The paper's Section 4 study: case "adaptive" or "fixed" impedance."""
    @staticmethod
    def arm(arm: str, case: str) -> "Scenario":
        """The shipped 3-D study of a bundled arm, "panda" or "ur5", case "adaptive" or "fixed"
        (beyond the paper)."""
    @staticmethod
    def arm_pose(arm: str, case: str) -> "Scenario":
        """The shipped pose study of a bundled arm (beyond the paper), "panda" or "ur5", case
        "adaptive" or "fixed": the tool's whole pose, six axes (position, then orientation)."""
    def pose_coordinates(self, position: _Vector, rotation: Any) -> npt.NDArray[np.float64]:
        """A pose scenario's task coordinates [p; log(R R_c^T)] of a tool at `position` (m)
        with the rotation `rotation` (3 x 3, or 9 values by rows), in its plan's chart: what its
        controller takes as x (its rate is [v; ω], Arm.jacobian6(q) @ q_dot). A matrix that is
        not a rotation is refused."""
    @property
    def is_arm(self) -> bool:
        """Whether this is an arm scenario in 3-D (the tool point or the whole pose; else the
        planar arm)."""
    @property
    def is_pose(self) -> bool:
        """Whether this is a pose scenario (an arm's with [pose]: the tool's whole pose)."""
    @property
    def task_dim(self) -> int:
        """The task's dimension: 2 for the planar arm, 3 for an arm's tool point, 6 for its
        whole pose."""
    def with_value(self, path: str, value: Any) -> "Scenario":
        """A validated copy with the value at a dotted path replaced (the paths of the file and
        of `cargo xtask reproduce --set`, e.g. "inner.kappa_e_m")."""
    def with_values(self, values: Mapping[str, Any]) -> "Scenario":
        """A copy with every change made, then validated together (a shorter t_final_s with
        its settle_time_s)."""
    @property
    def start_posture(self) -> Optional[list[float]]:
        """An arm scenario's start posture q(0), where its inverse kinematics places the tool
        (not robot.start_posture_rad, the iteration's seed); None for the planar arm."""
    def value(self, path: str) -> Any:
        """The value at a dotted path, or None."""
    @property
    def name(self) -> str: ...
    def to_toml(self) -> str:
        """The whole scenario as TOML text."""
    def desired(
        self, t: float
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """The plan (x_d, x_d_dot, x_d_ddot) at t that the scenario's runs follow, task_dim
        values each, for a simulator outside the library."""
    def human_force(
        self,
        t: float,
        x: _Vector,
        x_dot: _Vector,
        x_d: _Vector,
        x_ddot: Optional[_Vector] = None,
    ) -> npt.NDArray[np.float64]:
        """The human's force on the tool (N) as the scenario's runs apply it: eq. (4) with the
        scenario's gains and release, less M_H x_ddot with a limb mass (eq. (3))."""
    def run(self) -> "Run":
        """Run it (the GIL is released while Rust integrates the closed loop)."""

@final
class Run:
    """A run's trace (every channel a float64 array), metrics and failure."""

    @property
    def channels(self) -> list[tuple[str, str]]:
        """(name, unit) of every channel, in column order."""
    def trace(self, name: str) -> npt.NDArray[np.float64]:
        """One channel; RunError naming it when there is no such channel."""
    def traces(self) -> dict[str, npt.NDArray[np.float64]]:
        """Every channel by name."""
    @property
    def metrics(self) -> dict[str, Any]:
        """The figures of merit; "cost_c_n2s" is the paper's C = ∫‖f_H‖² dt (N²·s)."""
    @property
    def completed(self) -> bool: ...
    @property
    def failure(self) -> Optional[tuple[float, str]]:
        """(t_s, message) of the fault that stopped the run, or None."""
    @property
    def sim_wall_s(self) -> float:
        """Wall time of the integration (s)."""
    @property
    def joint_limits(self) -> list[dict[str, Any]]:
        """An arm's joints against its description's speed and effort limits, one dict per
        joint (peak, limit, when, first time over); empty for the planar arm."""
    @property
    def limit_excursions(self) -> list[str]:
        """The joints' excursions over those limits, in words; empty when none."""

@final
class Replay:
    """A run watched offline: one self-contained HTML file (three.js inlined), the arm moving
    with the human's push, the barrier and B_r as it adapts; Jupyter shows it inline."""

    @property
    def html(self) -> str:
        """The whole file's text."""
    @property
    def title(self) -> str:
        """The study's pair stem, or the runs' names."""
    def save(self, path: str | os.PathLike[str]) -> None:
        """Write it to path whole or not at all."""
    def _repr_html_(self) -> str:
        """Jupyter's inline view (the file in a frame)."""

_Driven = Union[
    tuple[Scenario, Mapping[str, npt.ArrayLike]],
    tuple[Scenario, Mapping[str, npt.ArrayLike], tuple[float, str]],
]

def replay(
    runs: Run | _Driven | Sequence[Run | _Driven] | str | os.PathLike[str],
    path: Optional[str | os.PathLike[str]] = None,
    *,
    title: Optional[str] = None,
) -> Replay:
    """The replay of a Run, of a run driven outside the library (a MuJoCo loop) as (Scenario,
    {channel: array}[, (t_s, message) of its stop]) with the channels a Run has (t, x1.., x_d1..,
    x_m1.., f_h1.., b_r1.., cost_c, q1..qN), of a list of them (a study's pair: the adaptive run
    solid, the fixed one as a ghost), or of a run folder `cargo xtask reproduce` wrote; with
    path, also written there whole or not at all. RunError naming a missing summary.json,
    trace or channel."""

def paper_study() -> dict[str, Any]:
    """Both cases of the paper's study on two threads: {"fixed": metrics, "adaptive": metrics,
    "ratio": C_adaptive / C_fixed}, the numbers of `cargo xtask reproduce`."""

def arm_study(
    arm: Optional[str] = None,
    *,
    urdf: Optional[str | os.PathLike[str]] = None,
    end_link: Optional[str] = None,
    locked_joints: Optional[Mapping[str, float]] = None,
    tool_offset_m: Optional[Sequence[float]] = None,
    start_posture_rad: Optional[Sequence[float]] = None,
    gravity_compensation: bool = True,
    name: Optional[str] = None,
    t_final_s: Optional[float] = None,
    pose: bool = False,
) -> dict[str, Any]:
    """The 3-D study of an arm (beyond the paper), both cases on two threads: "panda" or "ur5"
    (the numbers of `cargo xtask reproduce --study ARM`), or your own from urdf= and end_link=
    (as `cargo xtask reproduce --urdf`): {"fixed": metrics, "adaptive": metrics, "ratio":
    C_adaptive / C_fixed}, and for a URDF also "scenarios" ({"fixed", "adaptive"}: Scenario),
    "joints" and "choices" (each derived value as {"field", "value", "why"}). pose=True: the
    pose study (`--study panda-pose`, `--urdf ... --pose`), with "ratio_torque" beside."""

def run_many(scenarios: Sequence[Scenario]) -> list[dict[str, Any]]:
    """Run many scenarios on all cores (GIL released), planar and arm scenarios alike: per
    scenario, in order, a dict with index, name, invalid, metrics, failure, limit_excursions and
    sim_wall_s."""

@final
class Sweep:
    """Many variants of a scenario, described as `cargo xtask sweep` describes them, with the
    same table. `base`: the scenario every variant starts from, planar or an arm in 3-D (None:
    the paper's adaptive case, 20 s, and without grid or vary its default variation); `set`,
    `grid`, `vary`: the command
    line's "PATH=VALUE", "PATH=V1,V2,..." and "PATH=LO:HI[:log]"; `n` draws per grid point;
    `seed`; `t_final_s` for every variant. Variant k depends on k and the seed alone.
    Picklable (sent to Dask workers as its arguments)."""

    def __new__(
        cls,
        base: Optional[Scenario] = None,
        set: Sequence[str] = ...,
        grid: Sequence[str] = ...,
        vary: Sequence[str] = ...,
        n: Optional[int] = None,
        seed: int = 1,
        t_final_s: Optional[float] = None,
    ) -> "Sweep": ...
    def __len__(self) -> int: ...
    @property
    def hash(self) -> str:
        """SHA-256 of the definition (base, dimensions, draws, seed, version)."""
    @property
    def columns(self) -> list[str]:
        """The table's columns."""
    @property
    def notes(self) -> list[str]:
        """What was changed without being asked (a settle time below a short final time)."""
    def header(self) -> str:
        """The table's header line, with its newline."""
    def variant(self, k: int) -> Scenario:
        """Variant k as a scenario."""
    def rows(
        self, start: int = 0, stop: Optional[int] = None, threads: Optional[int] = None
    ) -> str:
        """The CSV rows of variants start..stop, each with its newline (GIL released)."""
    def table(self, threads: Optional[int] = None) -> str:
        """The whole table, byte for byte `cargo xtask sweep`'s."""
    def shard(self, index: int, count: int, threads: Optional[int] = None) -> str:
        """Shard index of count's file, as `cargo xtask sweep --shard index/count` writes it."""

def paper_replay(t_final_s: float = 10.0) -> dict[str, npt.NDArray[np.float64]]:
    """The measurements of the paper's adaptive run at 1 kHz (t, and x, x_dot, x_d, x_d_dot,
    x_d_ddot, f_h as (n, 2) arrays), with "tau", the Rust cascade's commands over them."""

@final
class Cascade:
    """Both loops of the scheme in cascade (Algorithm 1) as a sampled-data controller for a
    2-axis task (the planar arm), a 3-axis one (an arm's tool point) or the 6-axis pose task
    (its whole pose, beyond the paper), with its state. Picklable with its state."""

    @staticmethod
    def from_scenario(
        scenario: Scenario, period_s: float = 1e-3, start: Optional[Sequence[_Vector]] = None
    ) -> "Cascade":
        """The controller of a scenario, planar or an arm's: its inner-loop (14)/(24), (16) and
        outer-loop (2), (28)-(34) settings (with the layers beyond the paper they configure)
        and its reference model's start."""
    @staticmethod
    def from_toml(
        inner_toml: str, outer_toml: str, period_s: float = 1e-3, task_dim: int = 2
    ) -> "Cascade":
        """From the TOML of an [inner] and an [outer] table (without their headers), for
        task_dim axes (2, 3 or 6)."""
    @property
    def period_s(self) -> float: ...
    @property
    def task_dim(self) -> int: ...
    def pose_coordinates(self, position: _Vector, rotation: Any) -> npt.NDArray[np.float64]:
        """A pose task's coordinates [p; log(R R_c^T)] of the tool at `position` (m) with the
        rotation `rotation` (3 x 3, or 9 by rows), in its scenario's chart: what step takes as
        x (and x_d) on six axes; x_dot is [v; ω]. Refused for a position task and for a matrix
        that is not a rotation."""
    def step(
        self,
        t: float,
        x: _Vector,
        x_dot: _Vector,
        x_d: _Vector,
        x_d_dot: _Vector,
        x_d_ddot: _Vector,
        f_h: _Vector,
    ) -> npt.NDArray[np.float64]:
        """One sample at t (finite, later than the last step's): the command τ (N, task space),
        then the state advanced one period. A real-time fault raises FaultError and leaves the
        state as it was; a bad t raises ConfigError."""
    def adapted(self) -> Optional[dict[str, Any]]:
        """What the outer loop gave at the last sample: {"t_s": float, "x_m", "b_r", "k_r":
        arrays of task_dim} (the reference, B_r and K_r in use, per kg of M_r), or None before
        the first sample, after a faulted one, set_state or reset."""
    def state(self) -> dict[str, list[float]]:
        """{"outer": [x_b, ẋ_b, Ŵ2 ...], "w1": [Ŵ1 ...]}."""
    def set_state(self, state: dict[str, list[float]]) -> None:
        """Restore a state from `state()` (lengths and finiteness checked; the clock forgotten)."""
    def reset(self) -> None:
        """Back to the start: the initial state, no sample stepped yet."""

@final
class InnerLoop:
    """The inner loop on its own (Section 3.2): the law (14) or (24) with the weight law (16),
    for a 2- or 3-axis task, with its weights Ŵ1. Picklable with its state."""

    def __new__(
        cls,
        inner_toml: Optional[str] = None,
        scenario: Optional[Scenario] = None,
        period_s: float = 1e-3,
        task_dim: Optional[int] = None,
    ) -> "InnerLoop":
        """From the TOML of an [inner] table (task_dim axes, 2 by default), or a scenario's
        (its own axes; exactly one of the two)."""
    @property
    def task_dim(self) -> int: ...
    def step(
        self,
        t: float,
        x: _Vector,
        x_dot: _Vector,
        x_d: _Vector,
        x_m: _Vector,
        x_m_dot: _Vector,
        x_m_ddot: _Vector,
        f_h: _Vector,
    ) -> npt.NDArray[np.float64]:
        """The command τ (N), then Ŵ1 advanced by (16) over one period."""
    def state(self) -> dict[str, list[float]]: ...
    def set_state(self, state: dict[str, list[float]]) -> None: ...

@final
class ImpedanceLoop:
    """The reference model (2) with the impedance adaptation (28)-(34) on its own, for a 2- or
    3-axis task, with its state [x_b, ẋ_b, Ŵ2]."""

    def __new__(
        cls,
        outer_toml: Optional[str] = None,
        scenario: Optional[Scenario] = None,
        period_s: float = 1e-3,
        task_dim: Optional[int] = None,
        start: Optional[Sequence[_Vector]] = None,
    ) -> "ImpedanceLoop":
        """From the TOML of an [outer] table, or a scenario's (exactly one of the two); a
        fixed_at_start mode freezes its impedance at start, the six signals at t = 0."""
    @property
    def task_dim(self) -> int: ...
    def step(
        self,
        t: float,
        x: _Vector,
        x_dot: _Vector,
        x_d: _Vector,
        x_d_dot: _Vector,
        x_d_ddot: _Vector,
        f_h: _Vector,
    ) -> dict[str, npt.NDArray[np.float64]]:
        """{"x_m", "x_m_dot", "x_m_ddot", "b_r", "k_r"}, then the state advanced one period."""
    def state(self) -> dict[str, list[float]]: ...
    def set_state(self, state: dict[str, list[float]]) -> None: ...

@final
class Supervised:
    """The cascade behind its watchdog (beyond the paper), for a robot's loop: step never raises
    on a sample's values and always returns a finite command with the sample's status (a late,
    repeated or non-finite sample, a gap of lost samples, a fault of the loops), the command
    then the safe one (the last command held once, then zero force). Picklable with its state."""

    def __new__(cls, cascade: Cascade, max_gap_periods: float = 3.0) -> "Supervised":
        """A cascade (its settings and its state now) behind a watchdog."""
    @staticmethod
    def from_scenario(
        scenario: Scenario,
        period_s: float = 1e-3,
        max_gap_periods: float = 3.0,
        start: Optional[Sequence[_Vector]] = None,
    ) -> "Supervised":
        """A scenario's cascade behind a watchdog that calls more than max_gap_periods periods
        between accepted samples a gap."""
    @property
    def period_s(self) -> float: ...
    @property
    def task_dim(self) -> int: ...
    def pose_coordinates(self, position: _Vector, rotation: Any) -> npt.NDArray[np.float64]:
        """Cascade.pose_coordinates: the pose task's x of a tool's position and rotation."""
    def step(
        self,
        t: float,
        x: _Vector,
        x_dot: _Vector,
        x_d: _Vector,
        x_d_dot: _Vector,
        x_d_ddot: _Vector,
        f_h: _Vector,
    ) -> dict[str, Any]:
        """{"tau": the command (finite), "fault": None or a name of FAULTS ("not_later", "gap",
        "non_finite", "barrier_reached", "hurwitz_lost", ...), "message": the fault's text,
        "action": None | "hold_last" | "zero_force"}. Only a wrong array shape raises
        (ShapeError)."""
    def adapted(self) -> Optional[dict[str, Any]]:
        """Cascade.adapted; None also after a sample that faulted (the watchdog's command)."""
    def state(self) -> dict[str, Any]:
        """{"outer", "w1", "last_t", "faulty_since_good", "last_tau"}."""
    def set_state(self, state: dict[str, Any]) -> None: ...
    def restart_clock(self) -> None:
        """A new run of the robot's clock: the watchdog forgets its last time, held command and
        fault count; the loops keep what they learned."""
    def reset(self) -> None:
        """Back to the start: the loops' initial state, a watchdog that has seen no sample."""

@final
class ForceSensor:
    """A wrist force/torque sensor's pipeline (beyond the paper): the bias given or zeroed at a
    moment, the tool's weight removed, the torque moved to the tool point, both rotated to the
    base frame, a first-order low-pass and a dead-band. Keywords are the fields of
    `hri_sensing::WrenchSensorConfig` (`rate_hz`, `bias`, `tool_mass_kg`, `tool_com_m`,
    `tool_point_m`, `gravity_m_s2`, `cutoff_hz`, `dead_band_n`, `dead_band_n_m`)."""

    def __new__(cls, **config: Any) -> ForceSensor: ...
    def step(
        self, t: float, reading: _Vector, rotation: _Vector
    ) -> tuple[npt.NDArray[np.float64], bool]:
        """`(wrench, zeroed)`: the human's wrench at the tool point, base frame (6), from the
        raw reading (6, sensor frame) with the sensor at `rotation` (3 × 3)."""
    def state(self) -> npt.NDArray[np.float64]:
        """The state as 14 values."""
    def set_state(self, state: _Vector) -> None:
        """Restore what `state()` gave."""
    def reset(self) -> None:
        """Back to the state before the first sample."""
    @staticmethod
    def _from_parts(text: str, state: Sequence[float]) -> ForceSensor: ...
    def __reduce__(self) -> tuple[Any, ...]: ...

@final
class MomentumObserver:
    """The generalised-momentum observer of an `Arm` (beyond the paper): `r` follows the
    external joint torques as a first-order lag of gain `gain_per_s`; `tau` are the joints'
    total torques as a robot's torque sensors read them (gravity included). Keywords:
    `pinv_damping_m`, `singular_below`, `torque_quadrature` (`"trapezoid"` or `"held"`)."""

    def __new__(cls, arm: Arm, gain_per_s: float, **config: Any) -> MomentumObserver: ...
    def step(
        self, t: float, q: _Vector, q_dot: _Vector, tau: _Vector
    ) -> npt.NDArray[np.float64]:
        """The external joint torques' estimate `r` (one per joint)."""
    def wrench(
        self, q: _Vector, r: _Vector, six: bool = False
    ) -> tuple[npt.NDArray[np.float64], bool]:
        """`(force, singular)`: the force at the tool point (3), or with `six` the wrench (6)."""
    def state(self) -> npt.NDArray[np.float64]:
        """The state as `3 N + 2` values."""
    def set_state(self, state: _Vector) -> None:
        """Restore what `state()` gave."""
    def reset(self) -> None:
        """Back to the state before the first sample."""
    @staticmethod
    def _from_parts(arm: Arm, text: str, state: Sequence[float]) -> MomentumObserver: ...
    def __reduce__(self) -> tuple[Any, ...]: ...

@final
class Arm:
    """An arm's model for another simulator's loop (beyond the paper): a bundled arm, a URDF
    file, or an arm scenario's arm (with its posture task and drive limits). Joint vectors are
    float64 arrays (or sequences) of `joints` values; results are float64 arrays. Gravity is the
    file's ([0, 0, -9.81] m/s² along the base's z)."""

    @staticmethod
    def bundled(arm: str) -> "Arm":
        """"panda" (7 joints, to the hand's centre point, fingers locked) or "ur5" (6)."""
    @staticmethod
    def from_urdf(
        urdf: str | os.PathLike[str],
        end_link: str,
        *,
        locked_joints: Optional[Mapping[str, float]] = None,
        tool_offset_m: Optional[Sequence[float]] = None,
    ) -> "Arm":
        """The chain of a URDF file from its root to end_link (3 to 7 joints not locked)."""
    @staticmethod
    def from_scenario(scenario: Scenario) -> "Arm":
        """An arm scenario's arm, with its robot.posture, robot.drive and gravity compensation
        for joint_torques, and its start posture."""
    @property
    def name(self) -> str: ...
    @property
    def start_posture(self) -> Optional[list[float]]:
        """The scenario's start posture q(0) (rad), for an arm made from a scenario."""
    @property
    def gravity_compensation(self) -> bool: ...
    @property
    def joints(self) -> int: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def limits(self) -> tuple[list[float], list[float]]:
        """(lower, upper) per joint (rad or m; infinite for a continuous joint)."""
    def set_posture(
        self,
        posture_rad: Optional[Sequence[float]] = None,
        stiffness_nm_per_rad: float = 0.0,
        damping_nms_per_rad: float = 0.0,
    ) -> None:
        """The null-space posture task of joint_torques (None: none)."""
    def set_drives(
        self,
        torque_nm: Optional[Sequence[float]] = None,
        torque_rate_nm_per_s: Optional[Sequence[float]] = None,
    ) -> None:
        """The drives' limits of joint_torques (None: none)."""
    def mass_matrix(self, q: _Vector) -> npt.NDArray[np.float64]:
        """M(q), N × N (CRBA)."""
    def nle(self, q: _Vector, q_dot: _Vector) -> npt.NDArray[np.float64]:
        """C(q, q̇) q̇ + G(q)."""
    def gravity(self, q: _Vector) -> npt.NDArray[np.float64]:
        """G(q)."""
    def aba(self, q: _Vector, q_dot: _Vector, tau: _Vector) -> npt.NDArray[np.float64]:
        """q̈ = M⁻¹(τ − C q̇ − G) by the articulated-body algorithm."""
    def rnea(self, q: _Vector, q_dot: _Vector, q_ddot: _Vector) -> npt.NDArray[np.float64]:
        """τ = M q̈ + C q̇ + G by recursive Newton-Euler."""
    def tool_position(self, q: _Vector) -> npt.NDArray[np.float64]:
        """The tool point in the base frame (m)."""
    def jacobian(self, q: _Vector) -> npt.NDArray[np.float64]:
        """J(q), 3 × N, base frame."""
    def jacobian_dot_qdot(self, q: _Vector, q_dot: _Vector) -> npt.NDArray[np.float64]:
        """J̇ q̇ (m/s², without gravity)."""
    def tool_rotation(self, q: _Vector) -> npt.NDArray[np.float64]:
        """R(q), 3 × 3: the tool frame's (the end link's) axes in the base frame."""
    def jacobian6(self, q: _Vector) -> npt.NDArray[np.float64]:
        """The tool frame's Jacobian, 6 × N: linear rows, then angular (LOCAL_WORLD_ALIGNED)."""
    def jacobian6_dot_qdot(self, q: _Vector, q_dot: _Vector) -> npt.NDArray[np.float64]:
        """J̇₆ q̇: the tool point's and the frame's angular acceleration at q̈ = 0 (6 values)."""
    def forward_dynamics(
        self, q: _Vector, q_dot: _Vector, tau_task: _Vector, f_ext: _Vector
    ) -> npt.NDArray[np.float64]:
        """q̈ of the arm as the project's plant simulates it (the posture task, gravity removed
        when the robot compensates it), with the task force and the external force at the tool."""
    def joint_torques(
        self,
        q: _Vector,
        q_dot: _Vector,
        tau_task: _Vector,
        previous: Optional[_Vector] = None,
        period_s: float = 1e-3,
    ) -> dict[str, Any]:
        """τ̄ = Jᵀτ + (I − JᵀJ̄ᵀ)τ₀ with the posture task (tau_task: 3 values at the tool point,
        or a pose task's 6, force and torque, through the tool frame's 6 × N Jacobian), then
        the drives' limits when set,
        which bound the total with G(q) when the robot compensates gravity; previous is the last
        call's "total": {"torque" (gravity not included), "total", "limited"} and with drives
        "at_torque_limit", "at_rate_limit", "task_force"."""
