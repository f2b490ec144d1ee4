"""Your own arm from Python: a scenario of a URDF file, the study derived from the file alone
(as `cargo xtask reproduce --urdf`), and run_many, Sweep and Dask over such scenarios."""

import pathlib
import pickle

import pytest

import hri_impedance as hri

ROOT = pathlib.Path(__file__).resolve().parents[3]
ROBOTS = ROOT / "tests" / "robots"
PANDA = ROOT / "crates" / "hri-urdf" / "robots" / "panda" / "panda.urdf"
FINGERS = {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}


def short(s, t_final=1.0):
    return s.with_value("time.settle_time_s", t_final / 2).with_value("time.t_final_s", t_final)


def test_the_study_of_an_arm_from_its_urdf_in_one_call():
    study = hri.arm_study(urdf=ROBOTS / "ur10_robot.urdf", end_link="tool0", t_final_s=8.0)
    assert study["joints"][0] == "shoulder_pan_joint" and len(study["joints"]) == 6
    assert study["adaptive"]["cost_c_n2s"] > 0 and study["fixed"]["cost_c_n2s"] > 0
    assert study["ratio"] == pytest.approx(
        study["adaptive"]["cost_c_n2s"] / study["fixed"]["cost_c_n2s"]
    )
    fields = [c["field"] for c in study["choices"]]
    for f in ("robot.start_posture_rad", "desired", "inner.kappa_e_m", "robot.posture"):
        assert f in fields
    # The scenarios it ran are given back, and are the ones from_urdf derives.
    adaptive = study["scenarios"]["adaptive"]
    assert adaptive.is_arm and adaptive.name == "ur10-adaptive"
    same = hri.Scenario.from_urdf(ROBOTS / "ur10_robot.urdf", "tool0", "adaptive")
    same = same.with_value("time.t_final_s", 8.0)
    assert same.to_toml() == adaptive.to_toml()
    assert same.run().metrics["cost_c_n2s"] == study["adaptive"]["cost_c_n2s"]


def test_from_urdf_takes_the_commands_options_and_names_the_keyword_to_change():
    s = hri.Scenario.from_urdf(PANDA, "panda_hand_tcp", "fixed", locked_joints=FINGERS, name="mine")
    assert s.name == "mine-fixed" and s.value("robot.end_link") == "panda_hand_tcp"
    assert s.value("robot.locked_joints") == FINGERS
    with pytest.raises(hri.ConfigError, match=r"panda_finger_joint.*keyword `locked_joints`"):
        hri.Scenario.from_urdf(PANDA, "panda_hand_tcp")
    with pytest.raises(hri.ConfigError, match=r"2 movable joints.*keyword `end_link`"):
        hri.Scenario.from_urdf(PANDA, "panda_link2")
    kinova = ROBOTS / "kinova.urdf"
    with pytest.raises(hri.ConfigError, match=r"no circle.*keyword `start_posture_rad`"):
        hri.Scenario.from_urdf(kinova, "j2s6s200_end_effector")
    ok = hri.Scenario.from_urdf(
        kinova, "j2s6s200_end_effector", start_posture_rad=[0.0, 2.9, 1.3, 0.0, 2.0, 0.0]
    )
    assert ok.value("robot.start_posture_rad") == [0.0, 2.9, 1.3, 0.0, 2.0, 0.0]
    with pytest.raises(hri.ConfigError, match="case `both`"):
        hri.Scenario.from_urdf(kinova, "j2s6s200_end_effector", "both")
    with pytest.raises(hri.ConfigError, match="needs end_link"):
        hri.arm_study(urdf=kinova)
    with pytest.raises(hri.ConfigError, match="not both"):
        hri.arm_study("panda", urdf=kinova)
    with pytest.raises(hri.ConfigError, match="no_such.urdf"):
        hri.Scenario.from_urdf(ROBOTS / "no_such.urdf", "tool0")


def test_a_scenario_file_names_its_urdf_relative_to_itself(tmp_path):
    s = hri.Scenario.from_urdf(ROBOTS / "ur10_robot.urdf", "tool0")
    (tmp_path / "robots").mkdir()
    (tmp_path / "robots" / "arm.urdf").write_bytes((ROBOTS / "ur10_robot.urdf").read_bytes())
    path = tmp_path / "arm.toml"
    text = s.to_toml().replace(f'urdf = "{ROBOTS / "ur10_robot.urdf"}"', 'urdf = "robots/arm.urdf"')
    assert 'urdf = "robots/arm.urdf"' in text
    path.write_text(text)
    read = hri.Scenario.from_file(path)
    assert read.value("robot.urdf") == str(tmp_path / "robots" / "arm.urdf")
    assert short(read, 0.5).run().completed
    # Pickled (for multiprocessing and Dask) with the path made absolute.
    back = pickle.loads(pickle.dumps(read))
    assert back.to_toml() == read.to_toml()


def test_run_many_and_sweeps_take_urdf_arms():
    arm = short(hri.Scenario.from_urdf(ROBOTS / "ur10_robot.urdf", "tool0"), 0.2)
    rows = hri.run_many([arm, short(hri.Scenario.arm("panda", "fixed"), 0.2)])
    assert all(r["failure"] is None and r["invalid"] is None for r in rows)
    assert rows[0]["metrics"]["cost_c_n2s"] == arm.run().metrics["cost_c_n2s"]
    sweep = hri.Sweep(base=arm, vary=["robot.posture.stiffness_nm_per_rad=0.2:2"], n=4)
    assert len(sweep) == 4 and sweep.table().count(",true,") == 4
    # Any split of the rows gives the whole table.
    assert sweep.header() + sweep.rows(0, 1) + sweep.rows(1, 4) == sweep.table()


def test_a_dask_sweep_of_a_urdf_arm_gives_the_local_table():
    distributed = pytest.importorskip("dask.distributed")
    from hri_impedance.dask import run_sweep

    arm = short(hri.Scenario.from_urdf(ROBOTS / "ur10_robot.urdf", "tool0"), 0.2)
    sweep = hri.Sweep(base=arm, vary=["inner.kappa_e_m=0.3:0.5"], n=3)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        assert run_sweep(client, sweep, chunk=2) == sweep.table()
