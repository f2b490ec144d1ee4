"""The Rust controller driving a plant written in numpy: the paper's two-link arm (Section 4)
and its human, in a 1 kHz loop, against the same scenario run in Rust as a sampled-data loop.

    python crates/hri-py/examples/numpy_plant.py [T_FINAL_S]

The plant: point masses at the link ends (the scenario's `mass_distribution`), eq. (1) in joint
space, the human of eq. (4) with the paper's gains, the circle x_d(t), RK4 over each period with
the command held, and C = ∫‖f_H‖² dt integrated with the state.
"""

import sys
from typing import Callable

import numpy as np
import numpy.typing as npt

import hri_impedance as hri

T_FINAL = float(sys.argv[1]) if len(sys.argv) > 1 else 50.0
DT = 1e-3
L1 = L2 = 1.0
M1 = M2 = 3.0
G = 9.81

Array = npt.NDArray[np.float64]


def arm(q: Array, qd: Array) -> tuple[Array, Array, Callable[[Array], Array]]:
    """x, J, and the joint accelerations as a function of the task force u = τ + f_H."""
    s1, c1, s12, c12 = np.sin(q[0]), np.cos(q[0]), np.sin(q[0] + q[1]), np.cos(q[0] + q[1])
    x = np.array([L1 * c1 + L2 * c12, L1 * s1 + L2 * s12])
    j = np.array([[-L1 * s1 - L2 * s12, -L2 * s12], [L1 * c1 + L2 * c12, L2 * c12]])
    a, b, d = (M1 + M2) * L1**2 + M2 * L2**2, M2 * L1 * L2, M2 * L2**2
    c2, s2 = np.cos(q[1]), np.sin(q[1])
    m = np.array([[a + 2 * b * c2, d + b * c2], [d + b * c2, d]])
    h = -b * s2
    cqd = np.array([h * qd[1] * qd[0] + h * (qd[0] + qd[1]) * qd[1], -h * qd[0] ** 2])
    g = np.array([(M1 * L1 + M2 * L1) * G * c1 + M2 * L2 * G * c12, M2 * L2 * G * c12])
    return x, j, lambda u: np.linalg.solve(m, j.T @ u - cqd - g)


def desired(t: float) -> tuple[Array, Array, Array]:
    return (np.array([1 + 0.5 * np.cos(t), 1 + 0.5 * np.sin(t)]),
            np.array([-0.5 * np.sin(t), 0.5 * np.cos(t)]),
            np.array([-0.5 * np.cos(t), -0.5 * np.sin(t)]))


def human(t: float, x: Array, xd: Array, x_d: Array) -> Array:
    """Eq. (4) with C_H = K_in (21 − 20 sin ẋ), G_H = K_in (201 − 200 sin ẋ), K_in = 1 − e^{−m²t²}."""
    k = float(-np.expm1(-(0.3 * t) ** 2))
    s = np.sin(xd)
    f: Array = -(k * (21 - 20 * s) * xd + k * (201 - 200 * s) * (x - x_d))
    return f


def rhs(t: float, y: Array, tau: Array) -> Array:
    q, qd = y[0:2], y[2:4]
    x, j, accel = arm(q, qd)
    f_h = human(t, x, j @ qd, desired(t)[0])
    return np.concatenate([qd, accel(tau + f_h), [f_h @ f_h]])


def start_posture(x: Array) -> Array:
    """Inverse kinematics on the elbow-up branch (q2 < 0), the scenario's `robot.elbow`."""
    c2 = (x @ x - L1**2 - L2**2) / (2 * L1 * L2)
    q2 = -np.arccos(c2)
    return np.array([np.arctan2(x[1], x[0]) - np.arctan2(L2 * np.sin(q2), L1 + L2 * np.cos(q2)), q2])


scenario = hri.Scenario.paper("adaptive").with_value("time.t_final_s", T_FINAL)
sampled = scenario.with_value("simulation.loop", {"kind": "sampled", "rate_hz": 1.0 / DT})
rust = sampled.run().metrics["cost_c_n2s"]

cascade = hri.Cascade.from_scenario(scenario, period_s=DT)
y = np.concatenate([start_posture(np.array([1.1, 0.6])), [0.0, 0.0], [0.0]])
steps = round(T_FINAL / DT)
for k in range(steps):
    t = k * DT
    x, j, _ = arm(y[0:2], y[2:4])
    xd = j @ y[2:4]
    x_d, x_d_dot, x_d_ddot = desired(t)
    tau = cascade.step(t, x, xd, x_d, x_d_dot, x_d_ddot, human(t, x, xd, x_d))
    k1 = rhs(t, y, tau)
    k2 = rhs(t + DT / 2, y + DT / 2 * k1, tau)
    k3 = rhs(t + DT / 2, y + DT / 2 * k2, tau)
    k4 = rhs(t + DT, y + DT * k3, tau)
    y = y + DT / 6 * (k1 + 2 * k2 + 2 * k3 + k4)

print(f"C over {T_FINAL:g} s: numpy plant {y[4]:.9f} N²·s, Rust sampled loop {rust:.9f} N²·s, "
      f"relative difference {abs(y[4] - rust) / rust:.1e}")
assert abs(y[4] - rust) <= 1e-6 * rust
