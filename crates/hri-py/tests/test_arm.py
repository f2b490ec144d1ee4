"""Arm scenarios in 3-D from Python: the shipped Panda and UR5 studies, their traces and
metrics per axis, files, values by path, pickling, run_many and sweeps of them, and the two-axis
controllers refusing them."""

import pathlib
import pickle

import numpy as np
import pytest

import hri_impedance as hri

ROOT = pathlib.Path(__file__).resolve().parents[3]
SCENARIOS = ROOT / "crates" / "hri-arm" / "scenarios"


def short(s, t_final=1.0):
    return s.with_value("time.settle_time_s", t_final / 2).with_value("time.t_final_s", t_final)


def test_the_panda_study_lowers_c_with_three_axes():
    study = hri.arm_study("panda")
    assert 0.0 < study["ratio"] < 1.0
    assert study["adaptive"]["cost_c_n2s"] < study["fixed"]["cost_c_n2s"]
    assert len(study["adaptive"]["final_b_r"]) == 3
    # The numbers of `cargo xtask reproduce --study panda` (docs/reproduction.md).
    assert study["fixed"]["cost_c_n2s"] == pytest.approx(192.356431, rel=1e-6)
    assert study["adaptive"]["cost_c_n2s"] == pytest.approx(185.603232, rel=1e-6)


def test_an_arm_run_has_every_channel_of_three_axes():
    s = short(hri.Scenario.arm("ur5", "adaptive"))
    assert s.is_arm and s.name == "ur5-adaptive"
    run = s.run()
    assert run.completed and run.failure is None
    names = [n for n, _ in run.channels]
    for ch in ("x3", "x_d3", "e1_3", "f_h3", "tau3", "b_r3", "k_r3", "saturated3"):
        assert ch in names
    x = run.trace("x3")
    assert x.dtype == np.float64 and x.shape == (101,)
    assert np.all(np.isfinite(x))
    assert len(run.metrics["min_b_r"]) == 3


def test_files_values_and_pickles_of_arm_scenarios():
    s = hri.Scenario.from_file(SCENARIOS / "panda-fixed.toml")
    assert s.is_arm
    assert s.value("robot.model") == "panda"
    assert s.value("desired.normal") == [1.0, 0.0, 1.0]
    t = s.with_value("inner.kappa_e_m", 0.25)
    assert t.value("inner.kappa_e_m") == 0.25
    back = pickle.loads(pickle.dumps(t))
    assert back.is_arm and back.to_toml() == t.to_toml()
    assert not hri.Scenario.paper("adaptive").is_arm


def test_arm_errors_name_the_field():
    with pytest.raises(hri.ConfigError, match="robot.posture"):
        hri.Scenario.arm("panda", "adaptive").with_value("robot.posture.damping_nms_per_rad", -1.0)
    with pytest.raises(hri.ConfigError, match="kuka"):
        hri.Scenario.arm("kuka", "adaptive")
    with pytest.raises(hri.ConfigError, match="robot.drive"):
        hri.Scenario.arm("panda", "adaptive").with_value(
            "robot.drive", {"torque_nm": [87.0] * 7}
        )  # drives need the sampled loop
    # The controllers of an arm scenario have its three axes, and say so of a mismatch.
    arm = hri.Scenario.arm("panda", "adaptive")
    assert hri.Cascade.from_scenario(arm).task_dim == 3
    with pytest.raises(hri.ConfigError, match="task_dim = 2.*3 axes"):
        hri.InnerLoop(scenario=arm, task_dim=2)


def test_run_many_and_sweeps_take_arm_scenarios():
    arm = short(hri.Scenario.arm("ur5", "adaptive"), 0.2)
    assert arm.task_dim == 3 and hri.Scenario.paper("fixed").task_dim == 2
    # Mixed studies in one call, each with its own figures.
    rows = hri.run_many([arm, short(hri.Scenario.paper("fixed"), 0.2)])
    assert [len(r["metrics"]["final_b_r"]) for r in rows] == [3, 2]
    assert all(r["failure"] is None and r["invalid"] is None for r in rows)
    assert rows[0]["metrics"]["cost_c_n2s"] == arm.run().metrics["cost_c_n2s"]
    sweep = hri.Sweep(base=arm, vary=["inner.kappa_e_m=0.05:0.2"], n=3)
    assert len(sweep) == 3 and "final_b_r3" in sweep.columns
    assert sweep.variant(1).is_arm
    table = sweep.table()
    assert table.startswith(sweep.header()) and table.count(",true,") == 3
    # Pickled as its arguments, the arm base included; the rows are the same.
    back = pickle.loads(pickle.dumps(sweep))
    assert back.hash == sweep.hash and back.rows(1, 2) == sweep.rows(1, 2)


def test_a_joint_past_its_limit_is_named():
    # Without the robot's own gravity compensation the Panda sags until joint 2 leaves its range.
    s = short(hri.Scenario.arm("panda", "adaptive"), 5.0)
    s = s.with_value("robot.gravity_compensation", False)
    run = s.run()
    assert not run.completed
    t, message = run.failure
    assert 0.5 < t < 5.0 and "panda_joint2" in message


def test_a_posture_target_outside_the_limits_is_refused_before_the_run():
    s = hri.Scenario.arm("panda", "adaptive")
    with pytest.raises(hri.ConfigError, match=r"posture_rad\[6\].*panda_joint7.*outside its limits"):
        s.with_value(
            "robot.posture.posture_rad", [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 3.5]
        ).run()


def test_the_joints_speed_and_effort_are_reported_against_the_descriptions_limits(tmp_path):
    run = short(hri.Scenario.arm("panda", "adaptive"), 0.5).run()
    joints = run.joint_limits
    assert [j["joint"] for j in joints] == [f"panda_joint{i}" for i in range(1, 8)]
    assert joints[0]["speed_limit"] == 2.175 and joints[4]["effort_limit"] == 12.0
    assert all(0.0 < j["peak_effort"] < j["effort_limit"] for j in joints)
    assert run.limit_excursions == []
    # The same arm from its file with joint 2's effort limit at 20 N·m (it needs ~48 N·m,
    # gravity included): reported, or the run stopped there with "stop".
    panda = ROOT / "crates" / "hri-urdf" / "robots" / "panda" / "panda.urdf"
    text = panda.read_text()
    i = text.index('<joint name="panda_joint2"')
    j = i + text[i:].index('effort="87.0"')
    weak = tmp_path / "panda.urdf"
    weak.write_text(text[:j] + 'effort="20.0"' + text[j + len('effort="87.0"') :])
    scenario = (SCENARIOS / "panda-adaptive.toml").read_text().replace(
        'model = "panda"',
        f'urdf = "{weak}"\nend_link = "panda_hand_tcp"\n'
        "locked_joints = { panda_finger_joint1 = 0.0, panda_finger_joint2 = 0.0 }",
    )
    s = short(hri.Scenario.from_toml(scenario), 0.5)
    over = s.run()
    assert over.completed and len(over.limit_excursions) == 1
    assert "panda_joint2" in over.limit_excursions[0] and "effort" in over.limit_excursions[0]
    assert over.joint_limits[1]["effort_limit"] == 20.0
    t0 = over.joint_limits[1]["effort_over_from_s"]
    stopped = s.with_value("robot.speed_effort_limits", "stop").run()
    t, message = stopped.failure
    assert t == t0 and "panda_joint2" in message and 'effort="20"' in message
    # The planar arm has no such limits.
    assert short(hri.Scenario.paper("adaptive"), 0.2).run().joint_limits == []
