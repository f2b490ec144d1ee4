"""What the package gets from the library's one boundary (hri-api), tried as a numpy or MuJoCo
user would: the fault names of one list, times that must advance, arrays of any real dtype and
layout that convert without loss, changes checked together, the arm pickled, and the C ABI's
and the commands' rules seen from Python."""

import pickle

import numpy as np
import pytest

import hri_impedance as hri


def paper_signals():
    x, z = np.array([1.25, 0.5]), np.zeros(2)  # exact in float32
    return x, z, np.array([1.5, 1.0]), z, z, z


def test_the_fault_names_are_the_librarys_one_list():
    assert hri.FAULTS[:5] == ["not_later", "gap", "non_finite", "controller", "non_finite_command"]
    assert "barrier_reached" in hri.FAULTS and "hurwitz_lost" in hri.FAULTS
    w = hri.Supervised.from_scenario(hri.Scenario.paper("adaptive"))
    x, z, xd, *_ = paper_signals()
    # The tool 1.2 m from the plan: beyond the barrier κ_e = 1 m, named as such, not "controller".
    out = w.step(0.0, xd + np.array([1.2, 0.0]), z, xd, z, z, z)
    assert out["fault"] == "barrier_reached", out
    assert out["action"] == "zero_force" and np.all(np.isfinite(out["tau"]))
    assert all(f in hri.FAULTS for f in ["not_later", "gap"])


def test_a_cascade_refuses_times_that_do_not_advance():
    c = hri.Cascade.from_scenario(hri.Scenario.paper("adaptive"))
    sig = paper_signals()
    first = c.step(0.0, *sig)
    for bad in [0.0, -1e-3, float("nan"), float("inf")]:
        with pytest.raises(hri.ConfigError, match="t = "):
            c.step(bad, *sig)
    c.step(1e-3, *sig)
    # A reset starts again at the beginning, time included.
    c.reset()
    assert np.array_equal(c.step(0.0, *sig), first)


def test_arrays_of_any_real_dtype_and_layout_convert_without_loss():
    sig = paper_signals()
    ref = hri.Cascade.from_scenario(hri.Scenario.paper("adaptive")).step(0.0, *sig)
    variants = [
        [s.astype(np.float32) for s in sig],
        [s.reshape(2, 1) for s in sig],
        [s.reshape(1, 2) for s in sig],
        [np.stack([s, s], axis=1)[:, 0] for s in sig],  # strided views
        [list(map(float, s)) for s in sig],
    ]
    for v in variants:
        c = hri.Cascade.from_scenario(hri.Scenario.paper("adaptive"))
        assert np.array_equal(c.step(0.0, *v), ref)
    ints = hri.Cascade.from_scenario(hri.Scenario.paper("adaptive"))
    xi, zi = np.array([1, 1]), np.zeros(2, dtype=np.int64)
    tau_i = ints.step(0.0, xi, zi, xi, np.array([1, -1]), zi, np.array([3, -2]))
    tau_f = hri.Cascade.from_scenario(hri.Scenario.paper("adaptive")).step(
        0.0, [1.0, 1.0], [0.0, 0.0], [1.0, 1.0], [1.0, -1.0], [0.0, 0.0], [3.0, -2.0]
    )
    assert np.array_equal(tau_i, tau_f)
    # The arm's functions take them too.
    arm = hri.Arm.bundled("panda")
    q = np.array([0.1, -0.7, 0.2, -2.3, 0.1, 1.6, 0.7])
    assert np.array_equal(arm.mass_matrix(q.reshape(7, 1)), arm.mass_matrix(q))
    with pytest.raises(hri.ShapeError, match="q: 6 values, expected 7 .one per joint"):
        arm.gravity(q[:6])


def test_changes_checked_together_are_taken_where_one_at_a_time_is_refused():
    s = hri.Scenario.paper("adaptive")
    with pytest.raises(hri.ConfigError, match="settle"):
        s.with_value("time.t_final_s", 1.0)
    short = s.with_values({"time.settle_time_s": 0.5, "time.t_final_s": 1.0})
    assert short.value("time.t_final_s") == 1.0 and short.run().completed


def test_the_arm_pickles_with_its_scenarios_posture_drives_and_start():
    s = hri.Scenario.arm("panda", "adaptive")
    arm = hri.Arm.from_scenario(s)
    back = pickle.loads(pickle.dumps(arm))
    q = np.array(arm.start_posture)
    assert back.start_posture == arm.start_posture == s.start_posture
    assert back.gravity_compensation and arm.joint_names == back.joint_names
    tau = np.array([1.0, -2.0, 0.5])
    a, b = arm.joint_torques(q, np.zeros(7), tau), back.joint_torques(q, np.zeros(7), tau)
    assert np.array_equal(a["torque"], b["torque"]) and np.array_equal(a["total"], b["total"])


def test_the_drives_bound_the_total_with_the_robots_gravity():
    arm = hri.Arm.from_scenario(hri.Scenario.arm("panda", "adaptive"))
    arm.set_drives(torque_nm=[5.0] * 7)
    q = np.array([0.1, -0.7, 0.2, -2.3, 0.1, 1.6, 0.7])
    out = arm.joint_torques(q, np.zeros(7), np.zeros(3))
    g = arm.gravity(q)
    assert np.all(np.abs(out["total"]) <= 5.0 + 1e-12)
    assert np.allclose(out["torque"], out["total"] - g, atol=1e-12)
    assert out["limited"] and any(out["at_torque_limit"])
    with pytest.raises(hri.ConfigError, match="period_s = 0"):
        arm.joint_torques(q, np.zeros(7), np.zeros(3), period_s=0.0)


def test_a_file_that_is_not_a_regular_file_is_refused_naming_why():
    with pytest.raises(hri.RunError, match="not a regular file"):
        hri.Scenario.from_file("/dev/zero")


def test_a_ceiling_mount_is_a_scenario_value():
    floor = hri.Scenario.arm("ur5", "adaptive").with_value("robot.gravity_compensation", False)
    ceiling = floor.with_value("robot.gravity_m_s2", [0.0, 0.0, 9.81])
    q = np.array([0.3, -1.2, 1.5, -1.9, -1.6, 0.4])
    g_floor = hri.Arm.from_scenario(floor).gravity(q)
    assert np.allclose(hri.Arm.from_scenario(ceiling).gravity(q), -g_floor, atol=1e-12)
    assert np.max(np.abs(g_floor)) > 1.0
    with pytest.raises(hri.ConfigError, match="robot.gravity_m_s2"):
        floor.with_value("robot.gravity_m_s2", [0.0, float("inf"), 0.0])


def test_a_value_out_of_range_is_a_value_error_too():
    # `except ValueError` code catches the package's refusals of values (and their subclass
    # ShapeError); the package's own base still catches them all.
    assert issubclass(hri.ConfigError, ValueError) and issubclass(hri.ShapeError, ValueError)
    assert issubclass(hri.ConfigError, hri.HriError)
    assert not issubclass(hri.RunError, ValueError)
    with pytest.raises(ValueError, match="kappa_e_m"):
        hri.Scenario.paper("adaptive").with_value("inner.kappa_e_m", float("nan"))
    with pytest.raises(hri.HriError):
        hri.Scenario.paper("adaptive").with_value("inner.kappa_e_m", float("nan")).run()


def test_a_simulator_gets_the_scenarios_own_plan_and_human():
    # What MuJoCo (or a robot) needs to drive the controllers itself: the plan x_d(t) and the
    # human's force, equal to the scenario's own run at its output times.
    for s in (hri.Scenario.paper("adaptive"), hri.Scenario.arm("ur5", "adaptive")):
        s = s.with_values({"time.settle_time_s": 0.5, "time.t_final_s": 1.0})
        run = s.run()
        n = s.task_dim
        tr = run.traces()
        axes = lambda what, k: np.array([tr[f"{what}{i}"][k] for i in range(1, n + 1)])
        for k in range(0, len(tr["t"]), 9):
            t = float(tr["t"][k])
            x_d, x_d_dot, x_d_ddot = s.desired(t)
            assert x_d.shape == (n,) and x_d_dot.shape == (n,) and x_d_ddot.shape == (n,)
            np.testing.assert_allclose(x_d, axes("x_d", k), rtol=0, atol=1e-12)
            f = s.human_force(t, axes("x", k), axes("x_dot", k), x_d)
            np.testing.assert_allclose(f, axes("f_h", k), rtol=1e-12, atol=1e-12)
    with pytest.raises(hri.ShapeError, match="x_dot"):
        s.human_force(0.0, np.zeros(n), np.zeros(n + 1), np.zeros(n))
    with pytest.raises(hri.HriError, match="t"):
        s.desired(float("nan"))


def test_the_plan_is_a_tuple_of_three_arrays():
    d = hri.Scenario.paper("fixed").desired(0.25)
    assert isinstance(d, tuple) and len(d) == 3
    assert all(isinstance(a, np.ndarray) and a.dtype == np.float64 for a in d)
