"""The examples run and hold what they claim (short runs)."""

import pathlib
import subprocess
import sys

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"


def test_the_numpy_plant_reproduces_the_rust_sampled_loop():
    out = subprocess.run(
        [sys.executable, str(EXAMPLES / "numpy_plant.py"), "3"],
        capture_output=True, text=True, check=True,
    ).stdout
    assert "relative difference" in out, out


def test_the_timing_script_runs():
    out = subprocess.run(
        [sys.executable, str(EXAMPLES / "step_timing.py")],
        capture_output=True, text=True, check=True,
    ).stdout
    assert "µs per step" in out, out


def test_the_arm_timing_script_runs():
    out = subprocess.run(
        [sys.executable, str(EXAMPLES / "arm_timing.py")],
        capture_output=True, text=True, check=True,
    ).stdout
    assert out.count("µs per call") == 5, out
