"""The wrist sensor's pipeline and the momentum observer from Python (beyond the paper), and
scenarios with `[sensing]`: the Rust library's objects, translated."""

import pickle

import numpy as np
import pytest

import hri_impedance as hri


def test_the_sensor_removes_the_tool_and_zeroes_its_bias():
    s = hri.ForceSensor(
        rate_hz=1000,
        bias={"kind": "zero_at", "t_s": 0.0},
        tool_mass_kg=0.8,
        tool_com_m=[0.0, 0.01, 0.05],
    )
    weight = np.array([0.0, 0.0, -9.81 * 0.8])
    torque = np.cross([0.0, 0.01, 0.05], weight)
    offset = np.array([0.3, -0.2, 0.1, 0.01, 0.0, 0.02])
    resting = np.concatenate([weight, torque]) + offset
    w, zeroed = s.step(0.0, resting, np.eye(3))
    assert zeroed and np.abs(w).max() < 1e-12
    # A push at another orientation (a quarter turn about z): the weight in the sensor frame
    # turns with it, the push comes through in the base frame.
    r = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    push = np.array([3.0, -4.0, 5.0])
    f_s = r.T @ (push + weight)
    reading = np.concatenate([f_s, np.cross([0.0, 0.01, 0.05], r.T @ weight)]) + offset
    w, _ = s.step(0.001, reading, r)
    assert np.allclose(w[:3], push, atol=1e-12)
    state = s.state()
    assert state.shape == (14,)
    back = pickle.loads(pickle.dumps(s))
    assert np.array_equal(back.state(), state)
    with pytest.raises(hri.ConfigError, match="rotation"):
        s.step(0.002, reading, np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(hri.ShapeError, match="reading"):
        s.step(0.002, reading[:5], r)
    with pytest.raises(hri.ConfigError, match="cutoff_hz"):
        hri.ForceSensor(rate_hz=1000, bias={"kind": "zero_at", "t_s": 0.0}, tool_mass_kg=0.0,
                        tool_com_m=[0, 0, 0], cutoff_hz=600.0)
    with pytest.raises(hri.ConfigError, match="cutof"):
        hri.ForceSensor(rate_hz=1000, bias={"kind": "zero_at", "t_s": 0.0}, tool_mass_kg=0.0,
                        tool_com_m=[0, 0, 0], cutof_hz=6.0)


def test_the_observer_sees_a_constant_external_torque_as_its_first_order_lag():
    arm = hri.Arm.bundled("panda")
    o = hri.MomentumObserver(arm, 50.0, torque_quadrature="held", singular_below=1e-3)
    q = np.array([0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8])
    ext = np.array([1.0, -0.5, 0.4, 0.3, -0.2, 0.1, 0.05])
    tau = arm.gravity(q) - ext
    zero = np.zeros(7)
    for k in range(201):
        r = o.step(k * 1e-3, q, zero, tau)
    assert np.allclose(r, ext * (1.0 - np.exp(-50.0 * 0.2)), atol=1e-9)
    # The wrench a known wrench's torques stand for is that wrench.
    w = np.array([2.0, -1.0, 3.0, 0.2, 0.1, -0.3])
    got, singular = o.wrench(q, arm.jacobian6(q).T @ w, six=True)
    assert not singular and np.allclose(got, w, atol=1e-9)
    back = pickle.loads(pickle.dumps(o))
    assert np.array_equal(back.state(), o.state())
    with pytest.raises(hri.ShapeError, match="q: 6 values"):
        o.step(0.3, q[:6], zero, tau)
    with pytest.raises(hri.ConfigError, match="gain_per_s"):
        hri.MomentumObserver(arm, 0.0)


def test_a_scenario_with_sensing_reports_the_estimate():
    text = hri.Scenario.paper("adaptive").to_toml()
    text = text.replace('kind = "continuous"', 'kind = "sampled"\nrate_hz = 1000.0', 1)
    text += '\n[sensing]\nkind = "joint_torques"\ngain_per_s = 50.0\n'
    s = hri.Scenario.from_toml(text).with_values({"time.t_final_s": 2.0, "time.settle_time_s": 1.0})
    run = s.run()
    assert run.completed
    est = run.metrics["sensing"]
    assert est["kind"] == "joint_torques" and 0.0 < est["rms_error_n"] < est["rms_force_n"]
