"""The Python in the docs runs as written: docs/simulators.md's loop, for the fixed and the
adaptive case (its stand-in simulator in place of a user's)."""

import pathlib
import re

import numpy as np

import hri_impedance as hri

ROOT = pathlib.Path(__file__).resolve().parents[3]


def python_blocks(doc):
    return re.findall(r"```python\n(.*?)```", (ROOT / "docs" / doc).read_text(), re.S)


def test_the_simulator_loop_of_the_docs_runs_for_both_cases():
    (block,) = python_blocks("simulators.md")
    namespace = {}
    exec(compile(block, "docs/simulators.md", "exec"), namespace)
    s = hri.Scenario.arm("panda", "adaptive")
    arm = hri.Arm.from_scenario(s)
    for case in ("fixed", "adaptive"):
        cascade, q = namespace["run"](case, t_final=0.5)
        assert np.all(np.isfinite(q))
        # The tool follows the reference model within the barrier: x_m = x_d + x_b.
        x_b = np.array(cascade.state()["outer"][:3])
        x_m = s.desired(0.5 - 1e-3)[0] + x_b
        assert np.linalg.norm(x_m - arm.tool_position(q)) < s.value("inner.kappa_e_m")
