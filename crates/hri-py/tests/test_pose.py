"""The pose task from Python (the tool's whole pose, six axes; beyond the paper): the
controller of the Panda's pose scenario against the Rust sampled-data pose run, the tool's
rotation as the controller's coordinates, a wrench to joint torques, and the orientation's
barrier as its own named fault."""

import pickle

import numpy as np
import pytest

import hri_impedance as hri


def sampled_pose(case="adaptive", t_final=1.0):
    s = hri.Scenario.arm_pose("panda", case).with_value("time.settle_time_s", t_final / 2)
    s = s.with_value("time.t_final_s", t_final).with_value("time.output_interval_s", 1e-3)
    return s.with_value("simulation.loop", {"kind": "sampled", "rate_hz": 1000.0})


def test_the_pose_scenario_is_a_six_axis_task_with_both_costs():
    s = hri.Scenario.arm_pose("panda", "adaptive")
    assert s.is_pose and s.is_arm and s.task_dim == 6
    assert not hri.Scenario.arm("panda", "adaptive").is_pose
    m = sampled_pose(t_final=0.5).run().metrics
    assert m["cost_c_n2s"] > 0 and m["orientation"]["cost_torque_n2m2s"] > 0
    assert len(m["final_b_r"]) == 6
    assert "orientation_barrier_reached" in hri.FAULTS


def test_the_six_axis_controller_from_python_is_the_rust_pose_runs_controller():
    s = sampled_pose()
    run = s.run()
    assert run.completed
    axes = lambda p: np.stack([run.trace(f"{p}{i}") for i in range(1, 7)], axis=1)
    t, x, v, f, tau = run.trace("t"), axes("x"), axes("x_dot"), axes("f_h"), axes("tau")
    c = hri.Supervised.from_scenario(s)
    assert c.task_dim == 6
    worst = 0.0
    for k in range(len(t)):
        xd, xdd, xddd = s.desired(t[k])
        out = c.step(t[k], x[k], v[k], xd, xdd, xddd, f[k])
        assert out["fault"] is None, out
        worst = max(worst, float(np.max(np.abs(out["tau"] - tau[k]) / (1 + np.abs(tau[k])))))
    assert worst <= 1e-12, worst
    # Pickled with its chart: the same coordinates and the same next command.
    back = pickle.loads(pickle.dumps(c))
    arm = hri.Arm.from_scenario(s)
    q = np.array(s.start_posture)
    p, r = arm.tool_position(q), arm.tool_rotation(q)
    assert np.array_equal(back.pose_coordinates(p, r), c.pose_coordinates(p, r))


def test_a_tools_rotation_becomes_the_controllers_coordinates():
    s = sampled_pose(t_final=0.01)
    x0 = np.array([s.run().trace(f"x{i}")[0] for i in range(1, 7)])
    arm = hri.Arm.from_scenario(s)
    q = np.array(s.start_posture)
    p, r = arm.tool_position(q), arm.tool_rotation(q)
    assert r.shape == (3, 3)
    cascade = hri.Cascade.from_scenario(s)
    for x in (s.pose_coordinates(p, r), cascade.pose_coordinates(p, r.ravel())):
        assert np.max(np.abs(x - x0)) < 1e-12, (x, x0)
    # The plan starts 0.1 rad from the tool about y: the orientation's coordinates say so.
    assert abs(x0[4] + 0.1) < 1e-9
    with pytest.raises(hri.ConfigError, match="rotation"):
        s.pose_coordinates(p, 1.1 * r)
    with pytest.raises(hri.ConfigError, match="rotation"):
        s.pose_coordinates(p, np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(hri.ConfigError, match="rotation"):
        s.pose_coordinates(p, r.ravel()[:8])
    with pytest.raises(hri.ConfigError, match="no orientation"):
        hri.Scenario.arm("panda", "adaptive").pose_coordinates(p, r)


def test_a_wrench_maps_to_joint_torques_through_the_tool_frames_jacobian():
    s = hri.Scenario.arm_pose("ur5", "adaptive")
    arm = hri.Arm.from_scenario(s)
    q = np.array(s.start_posture)
    w = np.array([3.0, -2.0, 1.5, 0.4, -0.3, 0.2])
    out = arm.joint_torques(q, np.zeros(6), w)
    # Six joints, six axes: no null space, the torques are exactly J6ᵀw.
    assert np.max(np.abs(out["torque"] - arm.jacobian6(q).T @ w)) < 1e-12


def test_the_orientations_barrier_is_its_own_fault():
    s = hri.Scenario.arm_pose("panda", "adaptive")
    c = hri.Supervised.from_scenario(s)
    xd, xdd, xddd = s.desired(0.0)
    x = np.array(xd, dtype=float)
    x[4] += 0.6  # beyond κ_o = 0.5 rad from the plan (and its reference)
    out = c.step(0.0, x, np.zeros(6), xd, xdd, xddd, np.zeros(6))
    assert out["fault"] == "orientation_barrier_reached", out
    assert np.all(np.isfinite(out["tau"]))


def test_the_pose_study_pair_and_an_own_arms_pose_study():
    r = hri.arm_study("panda", pose=True, t_final_s=2.0)
    assert 0 < r["ratio"] and 0 < r["ratio_torque"]
    assert "ratio_torque" not in hri.arm_study("panda", t_final_s=0.5)
    import pathlib

    ur5 = pathlib.Path(__file__).resolve().parents[3] / "crates/hri-urdf/robots/ur5/ur5_robot.urdf"
    h = np.pi / 2
    s = hri.Scenario.from_urdf(ur5, "tool0", pose=True, start_posture_rad=[0, -h, h, -h, -h, 0])
    assert s.is_pose and s.value("robot.posture") is None
    # The mid-range start (every joint at 0) is a wrist singularity: refused, naming the keyword.
    with pytest.raises(hri.ConfigError, match="start_posture_rad"):
        hri.Scenario.from_urdf(ur5, "tool0", pose=True)
