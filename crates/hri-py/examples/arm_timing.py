"""How long a call of the arm's model takes from Python, call and result array included: the
bundled Panda's aba, mass matrix, nle, Jacobian and the task command's joint torques, at random
states, float64 arrays in and out.

    python crates/hri-py/examples/arm_timing.py
"""

import time
from typing import Any, Callable

import numpy as np

import hri_impedance as hri

arm = hri.Arm.from_scenario(hri.Scenario.arm("panda", "adaptive"))
rng = np.random.default_rng(1)
lower, upper = (np.array(b) for b in arm.limits)
n = 20_000
q = [lower + (upper - lower) * rng.uniform(0.2, 0.8, 7) for _ in range(n)]
qd = [rng.normal(size=7) for _ in range(n)]
tau = [rng.normal(size=7) for _ in range(n)]
f = [rng.normal(size=3) for _ in range(n)]

calls: dict[str, Callable[[int], Any]] = {
    "aba(q, q_dot, tau)": lambda i: arm.aba(q[i], qd[i], tau[i]),
    "mass_matrix(q)": lambda i: arm.mass_matrix(q[i]),
    "nle(q, q_dot)": lambda i: arm.nle(q[i], qd[i]),
    "jacobian(q)": lambda i: arm.jacobian(q[i]),
    "joint_torques(q, q_dot, tau_task)": lambda i: arm.joint_torques(q[i], qd[i], f[i]),
}
for label, call in calls.items():
    best = float("inf")
    for _ in range(5):
        start = time.perf_counter()
        for i in range(n):
            call(i)
        best = min(best, (time.perf_counter() - start) / n)
    print(f"Arm.{label}: {best * 1e6:.2f} µs per call (best of 5 passes of {n})")
