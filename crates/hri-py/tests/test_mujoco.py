"""The scheme in another physics engine: the Rust controller stepped at 1 kHz from Python in a
MuJoCo Panda (examples/mujoco_panda.py), against the project's own sampled-data Panda study
(the tool point's, and the whole pose's), and MuJoCo's model of the stripped Panda URDF held
against hri_impedance.Arm."""

import pathlib
import sys

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

import hri_impedance as hri  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "examples"))
import mujoco_panda as mp  # noqa: E402


def test_mujocos_panda_is_the_arm_model_to_round_off():
    model = mp.panda_model()
    model.opt.gravity[:] = [0.0, 0.0, -9.81]  # the bias forces with gravity, as Arm.nle has
    data = mujoco.MjData(model)
    arm = hri.Arm.bundled("panda")
    lower, upper = (np.array(b) for b in arm.limits)
    link7 = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "panda_link7")
    rng = np.random.default_rng(11)
    worst = {"M": 0.0, "bias": 0.0, "J": 0.0}
    for _ in range(50):
        q = lower + (upper - lower) * rng.uniform(0.05, 0.95, 7)
        qd = rng.normal(size=7)
        data.qpos[:], data.qvel[:] = q, qd
        mujoco.mj_forward(model, data)
        m = np.zeros((7, 7))
        mujoco.mj_fullM(model, data, m)
        jac = np.zeros((3, 7))
        # The tool point is fused into link 7 (fixed joints are merged): its Jacobian there.
        mujoco.mj_jac(model, data, jac, None, arm.tool_position(q), link7)
        for key, ours, theirs in (
            ("M", arm.mass_matrix(q), m),
            ("bias", arm.nle(q, qd), data.qfrc_bias),
            ("J", arm.jacobian(q), jac),
        ):
            worst[key] = max(worst[key], float(np.max(np.abs(ours - theirs)) / np.max(np.abs(ours))))
    assert all(v <= 1e-13 for v in worst.values()), worst


def test_the_panda_study_in_mujoco_agrees_with_the_projects_sampled_run():
    costs = {}
    for case in ("fixed", "adaptive"):
        s = mp.sampled(hri.Scenario.arm("panda", case), 20.0)
        ours = s.run()
        assert ours.completed
        mj = mp.run_in_mujoco(s)
        c = ours.metrics["cost_c_n2s"]
        # Measured 2.0e-11 (fixed) and 2.1e-11 (adaptive) over 20 s.
        assert abs(mj["cost_c_n2s"] - c) <= 1e-9 * c, (case, mj["cost_c_n2s"], c)
        assert mj["max_e1_m"] < s.value("inner.kappa_e_m")  # the barrier holds
        costs[case] = mj["cost_c_n2s"]
    assert costs["adaptive"] < costs["fixed"]  # the adaptation lowers C in MuJoCo too


def test_the_pose_study_in_mujoco_agrees_with_the_projects_sampled_run():
    # The whole pose (beyond the paper): the tool's rotation in the scenario's chart, the
    # human's torque about the tool, the wrench through J6; both C to 1e-9.
    for case in ("fixed", "adaptive"):
        s = mp.sampled(hri.Scenario.arm_pose("panda", case), 10.0)
        ours = s.run()
        assert ours.completed
        mj = mp.run_in_mujoco(s)
        c, torque = ours.metrics["cost_c_n2s"], ours.metrics["orientation"]["cost_torque_n2m2s"]
        # Measured 9.8e-12 / 9.9e-12 (force) and 3.5e-12 (torque) over 10 s.
        assert abs(mj["cost_c_n2s"] - c) <= 1e-9 * c, (case, mj["cost_c_n2s"], c)
        assert abs(mj["cost_torque_n2m2s"] - torque) <= 1e-9 * torque, (case, mj, torque)
        assert mj["max_e1_m"] < s.value("inner.kappa_e_m")


def test_the_observer_in_mujoco_gives_the_projects_measured_force_run():
    # The controller given the momentum observer's estimate (beyond the paper) from MuJoCo's
    # joints and the torques a torque sensor would read, against the project's sampled run
    # with `[sensing] kind = "joint_torques"`: the same C, the same estimate.
    s = mp.sampled(hri.Scenario.arm("panda", "adaptive"), 5.0)
    s = s.with_value("sensing", {"kind": "joint_torques", "gain_per_s": 50.0})
    ours = s.run()
    assert ours.completed
    mj = mp.run_in_mujoco(s, observer_gain_per_s=50.0)
    c = ours.metrics["cost_c_n2s"]
    # Measured 3.6e-12 over 5 s.
    assert abs(mj["cost_c_n2s"] - c) <= 1e-9 * c, (mj["cost_c_n2s"], c)
    est = ours.metrics["sensing"]["rms_error_n"]
    assert abs(mj["rms_error_n"] - est) <= 1e-6 * est, (mj["rms_error_n"], est)
    # And the estimate is not the truth: the observer's lag shows.
    assert est > 1e-3


def test_what_the_agreement_rests_on():
    s = mp.sampled(hri.Scenario.arm("panda", "adaptive"), 2.0)
    c = s.run().metrics["cost_c_n2s"]
    rel = lambda r: abs(r["cost_c_n2s"] - c) / c
    # The human's force evaluated at each RK4 stage, as the project integrates it: 1.4e-12.
    assert rel(mp.run_in_mujoco(s)) <= 1e-10
    # Held over each step from the sample (as qfrc_applied holds a force): 9.8e-4.
    assert rel(mp.run_in_mujoco(s, human_at_stages=False)) > 1e-4
    # The URDF's joint damping, which MuJoCo imports, left in: 9.2e-5.
    assert rel(mp.run_in_mujoco(s, keep_damping=True)) > 1e-5


def test_the_example_runs():
    import subprocess

    out = subprocess.run(
        [sys.executable, str(pathlib.Path(mp.__file__)), "1"],
        capture_output=True, text=True, check=True,
    ).stdout
    assert out.count("relative difference") == 2, out
    out = subprocess.run(
        [sys.executable, str(pathlib.Path(mp.__file__)), "0.5", "--pose"],
        capture_output=True, text=True, check=True,
    ).stdout
    assert out.count("C of the torque") == 2, out


def test_a_run_driven_in_mujoco_replays_as_the_projects_own(tmp_path):
    """The MuJoCo run's traces, handed to `replay`, draw what the project's own run of the
    scenario draws: the same arm, path and force (the runs agree to 1e-9)."""
    import json

    s = mp.sampled(hri.Scenario.arm("panda", "adaptive"), 0.5)
    mj = mp.run_in_mujoco(s, record=True)
    ours = s.run()

    def case(html):
        text = html.split('id="scene">', 1)[1].split("</script>", 1)[0]
        return json.loads(text.replace("<\\/", "</"))["cases"][0]

    a = case(hri.replay((s, mj["traces"])).html)
    b = case(hri.replay(ours).html)
    assert a["frames"] == b["frames"] == 51 and a["points"] == b["points"] == 9
    # The quantised ranges of the skeleton, the tool's path, the force and B_r agree.
    assert [c["label"] for c in a["b_r"]] == [c["label"] for c in b["b_r"]] == ["B_r,1", "B_r,2", "B_r,3"]
    for ch_a, ch_b in zip(a["channels"], b["channels"]):
        if ch_a["name"].startswith(("s", "x", "f", "br")):
            assert ch_a["name"] == ch_b["name"]
            assert ch_a["offset"] == pytest.approx(ch_b["offset"], abs=1e-6), ch_a["name"]
            assert ch_a["scale"] == pytest.approx(ch_b["scale"], abs=1e-10), ch_a["name"]
    out = tmp_path / "mujoco.html"
    subprocess_out = __import__("subprocess").run(
        [sys.executable, str(pathlib.Path(mp.__file__)), "0.3", "--replay", str(out)],
        capture_output=True, text=True, check=True,
    ).stdout
    assert "replay of the MuJoCo runs" in subprocess_out and out.stat().st_size > 100_000
