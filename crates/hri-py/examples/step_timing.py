"""How long one controller step takes from Python, call included: the paper's two loops at
1 kHz over the replayed measurements of the paper's run, with float64 arrays and with tuples.

    python crates/hri-py/examples/step_timing.py
"""

import time

import numpy as np

import hri_impedance as hri

r = hri.paper_replay(10.0)
n = len(r["t"])
keys = ("x", "x_dot", "x_d", "x_d_dot", "x_d_ddot", "f_h")
arrays = [[np.ascontiguousarray(r[k][i]) for k in keys] for i in range(n)]
tuples = [[tuple(r[k][i]) for k in keys] for i in range(n)]
t = [float(v) for v in r["t"]]

for label, inputs in (("float64 arrays", arrays), ("tuples", tuples)):
    best = float("inf")
    for _ in range(5):
        c = hri.Cascade.from_scenario(hri.Scenario.paper("adaptive"))
        start = time.perf_counter()
        for i in range(n):
            c.step(t[i], *inputs[i])
        best = min(best, (time.perf_counter() - start) / n)
    print(f"Cascade.step with {label}: {best * 1e6:.2f} µs per step (best of 5 passes of {n})")
