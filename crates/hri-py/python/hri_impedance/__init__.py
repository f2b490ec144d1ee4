"""Neuro-adaptive impedance control for physical human-robot interaction, from Python.

The scheme of "Neural Impedance Adaption for Assistive Human-Robot Interaction": the inner
loop's barrier-Lyapunov law (24) with the weight law (16), the reference model (2) and the
outer loop's impedance adaptation (28)-(34), in cascade (Algorithm 1). The Rust crates do the
work (the native module `hri_impedance._native`); the traces come back as numpy arrays.
`hri_impedance.dask` runs a `Sweep` on a Dask cluster; `replay` writes a run as one HTML file
to watch offline (and shows it inline in Jupyter).
"""

from ._native import (
    FAULTS,
    Arm,
    Cascade,
    ConfigError,
    FaultError,
    ForceSensor,
    HriError,
    ImpedanceLoop,
    InnerLoop,
    MomentumObserver,
    Replay,
    Run,
    RunError,
    Scenario,
    ShapeError,
    Supervised,
    Sweep,
    __version__,
    arm_study,
    paper_replay,
    paper_study,
    replay,
    run_many,
)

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
