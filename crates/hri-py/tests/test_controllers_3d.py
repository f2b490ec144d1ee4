"""The controllers for a 3-axis task from Python (an arm's tool point): the cascade of an arm
scenario against the Rust sampled-data Panda run, each loop on its own, pickling, and the
watchdog's named faults as status values."""

import pickle

import numpy as np
import pytest

import hri_impedance as hri


def sampled_panda(t_final=2.0):
    s = hri.Scenario.arm("panda", "adaptive").with_value("time.settle_time_s", t_final / 2)
    s = s.with_value("time.t_final_s", t_final).with_value("time.output_interval_s", 1e-3)
    return s.with_value("simulation.loop", {"kind": "sampled", "rate_hz": 1000.0})


def samples(s):
    """(t, x, x_dot, x_d, x_d_dot, x_d_ddot, f_h, tau) at every sample of the run of `s`, a
    circle: x_d_ddot = -w^2 (x_d - c)."""
    run = s.run()
    assert run.completed
    axes = lambda p: np.stack([run.trace(f"{p}{i}") for i in (1, 2, 3)], axis=1)
    c, w = np.array(s.value("desired.centre_m")), s.value("desired.angular_rate_rad_s")
    x_d = axes("x_d")
    return (run.trace("t"), axes("x"), axes("x_dot"), x_d, axes("x_d_dot"), -w * w * (x_d - c),
            axes("f_h"), axes("tau"))


def test_the_3_axis_cascade_from_python_is_the_rust_panda_runs_controller():
    s = sampled_panda()
    t, x, v, xd, xdd, xddd, f, tau = samples(s)
    c = hri.Cascade.from_scenario(s)
    assert c.task_dim == 3 and c.period_s == 1e-3
    worst = max(
        float(np.max(np.abs(c.step(t[k], x[k], v[k], xd[k], xdd[k], xddd[k], f[k]) - tau[k])))
        for k in range(len(t))
    )
    assert worst <= 1e-12, worst


def test_what_the_outer_loop_adapted_is_the_runs_own_b_r_at_every_sample():
    s = sampled_panda(0.5)
    run = s.run()
    t, x, v, xd, xdd, xddd, f, _ = samples(s)
    axes = lambda p: np.stack([run.trace(f"{p}{i}") for i in (1, 2, 3)], axis=1)
    b_r, k_r, x_m = axes("b_r"), axes("k_r"), axes("x_m")
    for c in (hri.Cascade.from_scenario(s), hri.Supervised.from_scenario(s)):
        assert c.adapted() is None
        for k in range(len(t)):
            c.step(t[k], x[k], v[k], xd[k], xdd[k], xddd[k], f[k])
            a = c.adapted()
            assert a["t_s"] == t[k]
            for got, want in ((a["b_r"], b_r[k]), (a["k_r"], k_r[k]), (a["x_m"], x_m[k])):
                assert np.max(np.abs(got - want)) <= 1e-12
        # B_r adapted during the run, and a reset forgets the last sample.
        assert np.ptp(b_r[:, 0]) > 0
        c.reset()
        assert c.adapted() is None
    # A faulted sample of the supervised controller gives no outer output.
    w = hri.Supervised.from_scenario(s)
    w.step(1.0, x[0], v[0], xd[0], xdd[0], xddd[0], f[0])
    assert w.step(0.5, x[0], v[0], xd[0], xdd[0], xddd[0], f[0])["fault"] == "not_later"
    assert w.adapted() is None


def test_the_3_axis_loops_on_their_own_equal_the_cascade_and_pickle_with_their_state():
    s = sampled_panda(0.5)
    t, x, v, xd, xdd, xddd, f, _ = samples(s)
    cascade = hri.Cascade.from_scenario(s)
    outer, inner = hri.ImpedanceLoop(scenario=s), hri.InnerLoop(scenario=s)
    assert outer.task_dim == inner.task_dim == 3
    for k in range(200):
        o = outer.step(t[k], x[k], v[k], xd[k], xdd[k], xddd[k], f[k])
        tau = inner.step(t[k], x[k], v[k], xd[k], o["x_m"], o["x_m_dot"], o["x_m_ddot"], f[k])
        assert np.array_equal(tau, cascade.step(t[k], x[k], v[k], xd[k], xdd[k], xddd[k], f[k]))
    assert len(inner.state()["w1"]) == 3 * 20 and len(outer.state()["outer"]) == 6 + 3 * 20
    # Pickled mid-run, each goes on exactly as the original.
    for ctl in (cascade, outer, inner):
        back = pickle.loads(pickle.dumps(ctl))
        assert back.state() == ctl.state() and back.task_dim == 3
    twin = pickle.loads(pickle.dumps(cascade))
    for k in range(200, 300):
        a = cascade.step(t[k], x[k], v[k], xd[k], xdd[k], xddd[k], f[k])
        assert np.array_equal(a, twin.step(t[k], x[k], v[k], xd[k], xdd[k], xddd[k], f[k]))


def test_shapes_and_dimensions_are_checked_with_names():
    c = hri.Cascade.from_scenario(sampled_panda(0.5))
    three = [np.zeros(3)] * 6
    with pytest.raises(hri.ShapeError, match="x_d: 2 values, expected 3"):
        c.step(0.0, *three[:2], np.zeros(2), *three[3:])
    inner = hri.Scenario.arm("panda", "adaptive").to_toml().split("[inner]")[1].split("[outer")[0]
    inner = inner.replace("[inner.network]", "[network]")
    with pytest.raises(hri.ConfigError, match="k1"):
        hri.InnerLoop(inner_toml=inner)  # three gains, two axes by default
    assert hri.InnerLoop(inner_toml=inner, task_dim=3).task_dim == 3
    with pytest.raises(hri.ConfigError, match="task_dim = 4"):
        hri.InnerLoop(inner_toml=inner, task_dim=4)
    # The 2-axis cascade is the default of the TOML constructor, as before.
    assert hri.Cascade.from_scenario(hri.Scenario.paper("adaptive")).task_dim == 2


def test_the_watchdog_names_its_faults_and_always_commands_a_finite_force():
    s = sampled_panda(0.5)
    t, x, v, xd, xdd, xddd, f, tau = samples(s)
    w = hri.Supervised.from_scenario(s)
    assert w.task_dim == 3 and w.period_s == 1e-3
    sig = lambda k: (x[k], v[k], xd[k], xdd[k], xddd[k], f[k])
    for k in range(10):
        out = w.step(t[k], *sig(k))
        assert out["fault"] is None and out["action"] is None
        assert np.max(np.abs(out["tau"] - tau[k])) <= 1e-12
    # A non-finite measurement: named, the last command held, then zero force.
    bad = list(sig(10))
    bad[5] = np.array([0.0, np.nan, 0.0])
    out = w.step(t[10], *bad)
    assert out["fault"] == "non_finite" and "f_h[1]" in out["message"]
    assert out["action"] == "hold_last" and np.all(np.isfinite(out["tau"]))
    out = w.step(t[11], *bad)
    assert out["action"] == "zero_force" and np.array_equal(out["tau"], np.zeros(3))
    # A repeated timestamp, then a gap of lost samples.
    w.step(t[12], *sig(12))
    assert w.step(t[12], *sig(12))["fault"] == "not_later"
    assert w.step(t[20], *sig(20))["fault"] == "gap"
    assert w.step(t[21], *sig(21))["fault"] is None
    # Its state (the cascade's and the watchdog's memory) saves, restores and pickles.
    saved = w.state()
    assert saved["last_t"] == t[21] and len(saved["last_tau"]) == 3
    twin = pickle.loads(pickle.dumps(w))
    a, b = w.step(t[22], *sig(22)), twin.step(t[22], *sig(22))
    assert np.array_equal(a["tau"], b["tau"])
    w.set_state(saved)
    assert np.array_equal(w.step(t[22], *sig(22))["tau"], a["tau"])
    with pytest.raises(hri.ShapeError, match="last_tau"):
        w.set_state({**saved, "last_tau": [0.0, 0.0]})
    # Behind a cascade built elsewhere, with its state.
    c = hri.Cascade.from_scenario(s)
    c.step(t[0], *sig(0))
    assert hri.Supervised(c).state()["w1"] == c.state()["w1"]


def test_the_fixed_baseline_freezes_its_impedance_at_the_start_given():
    s = sampled_panda(0.5)
    fixed = s.with_value("outer.mode.kind", "fixed_at_start")
    t, x, v, xd, xdd, xddd, f, _ = samples(fixed)
    with pytest.raises(hri.ConfigError, match="start="):
        hri.Cascade.from_scenario(fixed)
    with pytest.raises(hri.ShapeError, match="start: 2 vectors"):
        hri.Cascade.from_scenario(fixed, start=(x[0], v[0]))
    start = (x[0], v[0], xd[0], xdd[0], xddd[0], f[0])
    c = hri.Cascade.from_scenario(fixed, start=start)
    run = fixed.run()
    tau = np.stack([run.trace(f"tau{i}") for i in (1, 2, 3)], axis=1)
    for k in range(len(t)):
        assert np.max(np.abs(c.step(t[k], x[k], v[k], xd[k], xdd[k], xddd[k], f[k]) - tau[k])) <= 1e-12
    # Pickled with its start: the same impedance.
    twin = pickle.loads(pickle.dumps(c))
    assert twin.state() == c.state()


def test_the_layers_beyond_the_paper_come_with_the_scenarios_tables():
    s = sampled_panda(0.5)
    t, x, v, xd, xdd, xddd, f, tau = samples(s)
    limited = s.with_value("inner.command_limit_n", [5.0, 5.0, 5.0])
    c = hri.Cascade.from_scenario(limited)
    out = c.step(t[0], x[0], v[0], xd[0], xdd[0], xddd[0], f[0])
    assert np.max(np.abs(tau[0])) > 5.0 and np.max(np.abs(out)) <= 5.0 + 1e-12
