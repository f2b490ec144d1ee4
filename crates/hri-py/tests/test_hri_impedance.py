"""The Python package against the Rust runs: the study's C, the traces, the errors, the
controller stepped from Python against the Rust cascade, state save and restore, sweeps."""

import json
import pathlib

import numpy as np
import pytest

import hri_impedance as hri

ROOT = pathlib.Path(__file__).resolve().parents[3]
EXPECTED = json.loads((ROOT / "xtask" / "expected.json").read_text())["scenarios"]


INNER_TOML = """
law = "barrier"
k1 = [10.0, 10.0]
ks = [200.0, 200.0]
gamma = [1.0, 1.0]
sigma = [0.02, 0.02]
kappa_e_m = 1.0
[network]
nodes = 20
centre_range = [-1.5, 1.5]
width = 1.0
initial_weight = 0.0
inputs = ["e1", "e2", "e1_dot", "xr_dot", "xr_ddot", "es"]
"""


def short(case="adaptive", t_final=2.0):
    s = hri.Scenario.paper(case).with_value("time.settle_time_s", t_final / 2)
    return s.with_value("time.t_final_s", t_final)


def test_the_paper_study_gives_the_rust_figures():
    study = hri.paper_study()
    for case in ("fixed", "adaptive"):
        want = EXPECTED[f"paper-{case}"]["cost_c_n2s"]
        got = study[case]["cost_c_n2s"]
        assert abs(got - want["value"]) <= want["rel_tol"] * want["value"], (case, got)
    assert study["ratio"] == pytest.approx(
        study["adaptive"]["cost_c_n2s"] / study["fixed"]["cost_c_n2s"], rel=1e-15
    )
    # One scenario run alone gives the same C as the study.
    run = hri.Scenario.paper("fixed").run()
    assert run.completed and run.failure is None
    assert run.metrics["cost_c_n2s"] == study["fixed"]["cost_c_n2s"]


def test_every_channel_is_a_float64_array_of_the_run_length():
    s = short()
    run = s.run()
    rows = round(s.value("time.t_final_s") / s.value("time.output_interval_s")) + 1
    names = [n for n, _ in run.channels]
    assert names[0] == "t" and "f_h1" in names and "cost_c" in names
    traces = run.traces()
    assert list(traces) == names
    for name, a in traces.items():
        assert isinstance(a, np.ndarray) and a.dtype == np.float64 and a.shape == (rows,), name
    assert np.array_equal(run.trace("t"), traces["t"])
    with pytest.raises(hri.RunError, match="no trace channel `f_x`"):
        run.trace("f_x")


def test_bad_configs_raise_named_errors():
    with pytest.raises(hri.ConfigError, match="kappa_e_m"):
        hri.Scenario.paper("adaptive").with_value("inner.kappa_e_m", -1.0)
    with pytest.raises(hri.ConfigError, match="link_masses_kg"):
        hri.Scenario.paper("adaptive").with_value("robot.arm.link_masses_kg", [3.0, 3.0, 3.0])
    with pytest.raises(hri.ConfigError):
        hri.Scenario.from_toml("name = 'x'\n[time]\nt_final_s = 'soon'")
    with pytest.raises(hri.ConfigError, match="case `half`"):
        hri.Scenario.paper("half")
    with pytest.raises(hri.RunError):
        hri.Scenario.from_file("/no/such/scenario.toml")
    assert issubclass(hri.ShapeError, hri.ConfigError)
    assert issubclass(hri.ConfigError, hri.HriError) and issubclass(hri.FaultError, hri.HriError)


def signals_at(r, k):
    return [r[key][k] for key in ("x", "x_dot", "x_d", "x_d_dot", "x_d_ddot", "f_h")]


def test_bad_arrays_raise_named_errors():
    c = hri.Cascade.from_scenario(hri.Scenario.paper("adaptive"))
    good = [np.array([1.5, 1.0])] * 6
    with pytest.raises(hri.ShapeError, match="x_dot: 3 values, expected 2"):
        c.step(0.0, good[0], np.zeros(3), *good[2:])
    with pytest.raises(hri.ShapeError, match="f_h: an array of dtype complex128"):
        c.step(0.0, *good[:5], np.array([1 + 1j, 2]))
    with pytest.raises(hri.ShapeError, match=r"f_h: an array of shape \[2, 2\]"):
        c.step(0.0, *good[:5], np.zeros((2, 2)))
    with pytest.raises(hri.ShapeError, match="beyond 2\\^53"):
        c.step(0.0, *good[:5], np.array([2**62, 0]))
    with pytest.raises(hri.ShapeError, match="x: expected 2 numbers"):
        c.step(0.0, "ab", *good[1:])
    before = c.state()
    with pytest.raises(hri.FaultError, match="f_h"):
        c.step(0.0, *good[:5], np.array([np.nan, 0.0]))
    assert c.state() == before, "a fault leaves the state as it was"
    # Plain sequences work as well as arrays.
    tau = c.step(0.0, [1.5, 1.0], [0, 0], [1.5, 1.0], [0, 0.5], [0, 0], [0.1, 0.2])
    assert tau.dtype == np.float64 and tau.shape == (2,)


def test_the_cascade_from_python_matches_the_rust_cascade():
    r = hri.paper_replay(10.0)
    n = len(r["t"])
    assert n >= 10_000
    c = hri.Cascade.from_scenario(hri.Scenario.paper("adaptive"), period_s=1e-3)
    worst = 0.0
    for k in range(n):
        tau = c.step(r["t"][k], *signals_at(r, k))
        worst = max(worst, float(np.max(np.abs(tau - r["tau"][k]))))
    assert worst <= 1e-12, worst


def test_state_save_and_restore_repeats_the_commands():
    r = hri.paper_replay(1.0)
    c = hri.Cascade.from_scenario(hri.Scenario.paper("adaptive"))
    for k in range(200):
        c.step(r["t"][k], *signals_at(r, k))
    saved = c.state()
    first = [c.step(r["t"][k], *signals_at(r, k)) for k in range(200, 300)]
    c.set_state(saved)
    again = [c.step(r["t"][k], *signals_at(r, k)) for k in range(200, 300)]
    assert all(np.array_equal(a, b) for a, b in zip(first, again))
    with pytest.raises(hri.ShapeError, match="w1"):
        c.set_state({"outer": saved["outer"], "w1": saved["w1"][:-1]})
    with pytest.raises(hri.ConfigError, match="not finite"):
        c.set_state({"outer": [float("nan")] * len(saved["outer"]), "w1": saved["w1"]})


def test_run_many_equals_the_runs_one_by_one():
    scenarios = [short(t_final=1.0).with_value("inner.kappa_e_m", k) for k in (0.7, 0.8, 0.9)]
    scenarios.append(short(t_final=1.0).with_value("outer.mode.eta", 1e-4))
    results = hri.run_many(scenarios)
    assert [r["index"] for r in results] == [0, 1, 2, 3]
    for s, r in zip(scenarios, results):
        assert r["invalid"] is None and r["failure"] is None
        assert r["metrics"]["cost_c_n2s"] == s.run().metrics["cost_c_n2s"]


def test_with_value_and_value_round_trip():
    s = hri.Scenario.paper("adaptive").with_value("time.t_final_s", 3.0)
    assert s.value("time.t_final_s") == 3.0
    assert s.value("no.such.path") is None
    assert hri.Scenario.from_toml(s.to_toml()).value("time.t_final_s") == 3.0


def test_the_two_loops_on_their_own_equal_the_cascade():
    r = hri.paper_replay(2.0)
    paper = hri.Scenario.paper("adaptive")
    cascade = hri.Cascade.from_scenario(paper)
    outer = hri.ImpedanceLoop(scenario=paper)
    inner = hri.InnerLoop(scenario=paper)
    for k in range(len(r["t"])):
        t = r["t"][k]
        x, x_dot, x_d, x_d_dot, x_d_ddot, f_h = signals_at(r, k)
        o = outer.step(t, x, x_dot, x_d, x_d_dot, x_d_ddot, f_h)
        tau = inner.step(t, x, x_dot, x_d, o["x_m"], o["x_m_dot"], o["x_m_ddot"], f_h)
        assert np.array_equal(tau, cascade.step(t, x, x_dot, x_d, x_d_dot, x_d_ddot, f_h)), k
    assert len(inner.state()["w1"]) == 2 * 20 and len(outer.state()["outer"]) == 4 + 2 * 20
    with pytest.raises(hri.ConfigError, match="exactly one"):
        hri.InnerLoop()
    with pytest.raises(hri.ConfigError, match="period"):
        hri.InnerLoop(scenario=paper, period_s=-1.0)
    with pytest.raises(hri.ConfigError, match="kappa_e_m"):
        hri.InnerLoop(inner_toml=INNER_TOML.replace("kappa_e_m = 1.0", "kappa_e_m = -1.0"))
    # The same loop from TOML text as from the scenario.
    a, b = hri.InnerLoop(inner_toml=INNER_TOML), hri.InnerLoop(scenario=paper)
    args = (0.0, [1.1, 0.6], [0, 0], [1.5, 1.0], [1.5, 1.0], [0, 0.5], [0, 0], [0.1, 0.2])
    assert np.array_equal(a.step(*args), b.step(*args))
