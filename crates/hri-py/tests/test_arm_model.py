"""hri_impedance.Arm, an arm's model for another simulator's loop: held against the Pinocchio
fixtures of the bundled arms, the task command's joint torques with the null-space posture task
and the drives' limits, and the errors."""

import json
import pathlib

import numpy as np
import pytest

import hri_impedance as hri

ROOT = pathlib.Path(__file__).resolve().parents[3]
URDF = ROOT / "crates" / "hri-urdf"
FIXTURES = URDF / "tests" / "fixtures"


def fixture(name):
    return json.loads((FIXTURES / f"pinocchio_{name}.json").read_text())


def close(a, b, rel=1e-9):
    a, b = np.asarray(a), np.asarray(b)
    return np.max(np.abs(a - b)) <= rel * max(1.0, np.max(np.abs(b)))


@pytest.mark.parametrize("name", ["panda", "ur5", "ur10", "kinova"])
def test_the_model_equals_pinocchio_on_the_fixtures(name):
    f = fixture(name)
    arm = hri.Arm.from_urdf(
        URDF / "robots" / f["urdf"],
        f["end_link"],
        locked_joints=f["locked_joints"],
        tool_offset_m=f["tool_offset_m"],
    )
    assert arm.joint_names == f["joints"] and arm.joints == len(f["joints"])
    for s in f["states"]:
        q, v, a, tau = (np.array(s[k]) for k in ("q", "v", "a", "tau"))
        m = arm.mass_matrix(q)
        assert m.shape == (arm.joints, arm.joints) and m.dtype == np.float64
        assert close(m, s["mass_matrix"])
        assert close(arm.nle(q, v), s["nonlinear_effects"])
        assert close(arm.gravity(q), s["gravity"])
        assert close(arm.rnea(q, v, a), s["rnea"])
        assert close(arm.aba(q, v, tau), s["aba"], 1e-8)
        assert close(arm.tool_position(q), s["tool_position"])
        j = arm.jacobian(q)
        assert j.shape == (3, arm.joints) and close(j, s["jacobian"])
        assert close(arm.jacobian_dot_qdot(q, v), s["jdot_qd"])
        # The whole tool frame (beyond the paper).
        r = arm.tool_rotation(q)
        assert r.shape == (3, 3) and close(r, s["tool_rotation"])
        j6 = arm.jacobian6(q)
        assert j6.shape == (6, arm.joints) and close(j6, s["jacobian6"])
        assert close(arm.jacobian6_dot_qdot(q, v), s["jdot_qd6"])


def test_a_task_command_becomes_joint_torques_as_the_plant_applies_it():
    arm = hri.Arm.from_scenario(hri.Scenario.arm("panda", "adaptive"))
    assert arm.name == "panda" and arm.joints == 7
    rng = np.random.default_rng(7)
    lower, upper = (np.array(b) for b in arm.limits)
    for _ in range(20):
        q = lower + (upper - lower) * rng.uniform(0.2, 0.8, 7)
        qd = rng.normal(size=7)
        tau = rng.normal(size=3) * 10
        out = arm.joint_torques(q, qd, tau)
        t, j, m = out["torque"], arm.jacobian(q), arm.mass_matrix(q)
        assert not out["limited"]
        # The null-space part does no work at the tool: the tool's acceleration from the
        # torques is the task force's alone, J M⁻¹ τ̄ = J M⁻¹ Jᵀ τ.
        assert close(j @ np.linalg.solve(m, t), j @ np.linalg.solve(m, j.T @ tau), 1e-9)
        # The posture task is there: τ̄ differs from Jᵀτ off the home posture.
        assert np.max(np.abs(t - j.T @ tau)) > 1e-6
    # Without a posture task, τ̄ = Jᵀτ.
    bare = hri.Arm.bundled("panda")
    q = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
    tau = np.array([1.0, -2.0, 3.0])
    assert close(bare.joint_torques(q, np.zeros(7), tau)["torque"], bare.jacobian(q).T @ tau)
    # The drives limit the torque and its rate, and say which joints they held and the force
    # the held torques still deliver.
    bare.set_drives([5.0] * 7, [1000.0] * 7)
    big = np.array([100.0, 0.0, 0.0])
    out = bare.joint_torques(q, np.zeros(7), big, previous=np.zeros(7), period_s=1e-3)
    assert out["limited"] and np.max(np.abs(out["torque"])) <= 1.0 + 1e-12  # 1000 N·m/s · 1 ms
    assert any(out["at_rate_limit"]) and len(out["task_force"]) == 3
    bare.set_drives(None)
    assert not bare.joint_torques(q, np.zeros(7), big)["limited"]


def test_bad_input_names_the_argument():
    arm = hri.Arm.bundled("ur5")
    assert arm.joints == 6 and repr(arm) == 'Arm(name="ur5", joints=6)'
    with pytest.raises(hri.ShapeError, match="q: 7 values, expected 6 .one per joint"):
        arm.mass_matrix(np.zeros(7))
    with pytest.raises(hri.ConfigError, match=r"q_dot\[2\] = NaN"):
        arm.nle(np.zeros(6), [0, 0, float("nan"), 0, 0, 0])
    with pytest.raises(hri.ShapeError, match="tau_task: 2 values, expected 3"):
        arm.joint_torques(np.zeros(6), np.zeros(6), [1.0, 2.0])
    with pytest.raises(hri.ConfigError, match="kuka"):
        hri.Arm.bundled("kuka")
    with pytest.raises(hri.ConfigError, match="planar"):
        hri.Arm.from_scenario(hri.Scenario.paper("adaptive"))
    with pytest.raises(hri.ConfigError, match="panda_finger_joint"):
        hri.Arm.from_urdf(URDF / "robots" / "panda" / "panda.urdf", "panda_hand_tcp")
    with pytest.raises(hri.ConfigError, match="2 movable joints"):
        hri.Arm.from_urdf(URDF / "robots" / "panda" / "panda.urdf", "panda_link2")
    with pytest.raises(hri.ConfigError, match="posture"):
        arm.set_posture([0.0] * 5, 1.0, 1.0)
    with pytest.raises(hri.ConfigError, match="drive"):
        arm.set_drives([-1.0] * 6)
