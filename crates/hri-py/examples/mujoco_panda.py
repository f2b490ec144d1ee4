"""The paper's scheme on the Franka Panda inside MuJoCo: MuJoCo integrates the arm, the
project's Rust controller (the cascade of Algorithm 1) is stepped at 1 kHz from Python, its
task-space command reaches the joints through `hri_impedance.Arm`'s map (with the scenario's
null-space posture task), and the human of eq. (4) pushes at the tool point. The cost
C = ∫‖f_H‖² dt of each case is printed beside the project's own sampled-data Panda run of the
same scenario. With `--pose` the task is the tool's whole pose (six axes, beyond the paper):
the controller gets the tool's rotation in its scenario's chart (`Scenario.pose_coordinates`),
the human also twists the tool, and the torque's C is printed beside the force's.

With `--observer` the controller is given the human's force as the momentum observer
estimates it from MuJoCo's joints and the joints' torques (beyond the paper), beside the
project's run of the same scenario with `[sensing] kind = "joint_torques"`.

    python crates/hri-py/examples/mujoco_panda.py [T_FINAL_S] [--pose | --observer]

The MuJoCo model is the bundled Panda URDF with its <visual> and <collision> elements
stripped (nothing is downloaded), its finger joints fixed at 0 (the project locks them), no
joint damping, armature or friction, and no gravity: the Panda's own controller compensates
gravity, as the scenario says (`robot.gravity_compensation = true`).
"""

import pathlib
import sys
import tempfile
import xml.etree.ElementTree as ET
from typing import Any

import mujoco
import numpy as np

import hri_impedance as hri

ROOT = pathlib.Path(__file__).resolve().parents[3]
PANDA_URDF = ROOT / "crates" / "hri-urdf" / "robots" / "panda" / "panda.urdf"
FINGERS = ("panda_finger_joint1", "panda_finger_joint2")


def panda_model(keep_damping: bool = False) -> mujoco.MjModel:
    """The bundled Panda as MuJoCo loads it offline: meshes stripped, fingers fixed, no damping
    (unless `keep_damping`: the URDF's, which MuJoCo imports), RK4 at 1 ms, no gravity
    (compensated by the robot)."""
    robot = ET.parse(PANDA_URDF).getroot()
    for link in robot.findall("link"):
        for tag in ("visual", "collision"):
            for e in link.findall(tag):
                link.remove(e)
    for joint in robot.findall("joint"):
        if joint.get("name") in FINGERS:
            joint.set("type", "fixed")
            for tag in ("mimic", "limit", "axis", "dynamics"):
                for e in joint.findall(tag):
                    joint.remove(e)
    with tempfile.TemporaryDirectory() as d:
        path = pathlib.Path(d) / "panda.urdf"
        ET.ElementTree(robot).write(path)
        model = mujoco.MjModel.from_xml_path(str(path))
    assert model.nq == 7 and model.nv == 7, (model.nq, model.nv)
    model.opt.timestep = 1e-3
    model.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    model.opt.gravity[:] = 0.0
    if not keep_damping:
        model.dof_damping[:] = 0.0
    model.dof_armature[:] = 0.0
    model.dof_frictionloss[:] = 0.0
    return model


def sampled(s: hri.Scenario, t_final: float) -> hri.Scenario:
    """`s` as the project's sampled-data study at 1 kHz over [0, t_final]."""
    s = s.with_value("time.settle_time_s", min(s.value("time.settle_time_s"), t_final / 2))
    s = s.with_value("time.t_final_s", t_final)
    return s.with_value("simulation.loop", {"kind": "sampled", "rate_hz": 1000.0})


def task_state(s: hri.Scenario, arm: hri.Arm, q: Any, qd: Any) -> tuple[Any, Any, Any]:
    """The tool's task coordinates, their rate and the task's Jacobian at `(q, q̇)`: the tool
    point's, or on a pose scenario the whole pose's (`[p; log(R R_cᵀ)]`, `[v; ω]`, 6 × 7)."""
    if s.task_dim == 6:
        j = arm.jacobian6(q)
        x = s.pose_coordinates(arm.tool_position(q), arm.tool_rotation(q))
    else:
        j = arm.jacobian(q)
        x = arm.tool_position(q)
    return x, j @ qd, j


def run_in_mujoco(
    s: hri.Scenario,
    human_at_stages: bool = True,
    keep_damping: bool = False,
    observer_gain_per_s: float | None = None,
    record: bool = False,
) -> dict[str, Any]:
    """One case in MuJoCo: C (and a pose task's C of the torque) and the largest ‖e1‖ of the
    position. `human_at_stages`: the human's force at each of RK4's stages, as the project
    integrates it (else held over the step from the sample, as `qfrc_applied` would hold it);
    `keep_damping`: the URDF's joint damping left in. `observer_gain_per_s`: the controller
    given the momentum observer's estimate of the human's force (beyond the paper; from
    MuJoCo's joints and the joints' total torques a torque sensor would read, the drives' held
    command and the robot's gravity compensation) instead of the force MuJoCo applies, whose
    RMS error against that force is returned as `rms_error_n`. `record`: also the run's traces
    at the scenario's output interval, as `traces` ({channel: array}: t, x, x_d, x_m, f_h, B_r
    from `Cascade.adapted`, q), for `hri.replay((s, traces))`."""
    model = panda_model(keep_damping)
    data = mujoco.MjData(model)
    arm = hri.Arm.from_scenario(s)  # the chain, its posture task
    h = model.opt.timestep
    steps = round(s.value("time.t_final_s") / h)
    data.qpos[:] = s.start_posture
    data.qvel[:] = 0.0

    def measure(t: float, q: Any, qd: Any) -> tuple[Any, ...]:
        x, x_dot, _ = task_state(s, arm, q, qd)
        # The scenario's plan and human, as its own runs have them.
        x_d, x_d_dot, x_d_ddot = s.desired(t)
        return x, x_dot, x_d, x_d_dot, x_d_ddot, s.human_force(t, x, x_dot, x_d)

    # The controller: a fixed-at-start baseline freezes its impedance at the start's signals.
    start = measure(0.0, data.qpos.copy(), data.qvel.copy())
    cascade = hri.Cascade.from_scenario(s, period_s=h, start=start)
    held = {"tau": np.zeros(s.task_dim), "stage": 0, "cost": 0.0, "torque": 0.0, "f_h": start[5]}
    observer = None
    if observer_gain_per_s is not None:
        # Each reading is the torque the drives held since the sample before.
        observer = hri.MomentumObserver(arm, observer_gain_per_s, torque_quadrature="held")
    if record and observer is not None:
        raise ValueError("record a run with the force MuJoCo applies (no observer)")

    def row(t: float, sig: tuple[Any, ...], adapted: Any, q: Any) -> list[float]:
        # The sample's signals, and what the outer loop gave at it: x_m and B_r.
        return [t, *sig[0][:3], *sig[2][:3], *adapted["x_m"][:3], *sig[5], *adapted["b_r"], *q]

    error_sq = 0.0
    weights = np.array([1.0, 2.0, 2.0, 1.0]) * h / 6.0  # RK4's, over MuJoCo's four stages
    every = max(1, round(s.value("time.output_interval_s") / h))
    rows: list[list[float]] = []

    def passive(m: Any, d: Any) -> None:
        # Called at each of RK4's four stages: the human acts continuously at the tool, the
        # held task command reaches the joints through the map at the stage's state.
        q, qd = d.qpos.copy(), d.qvel.copy()
        x, x_dot, j = task_state(s, arm, q, qd)
        if human_at_stages:
            f_h = s.human_force(d.time, x, x_dot, s.desired(d.time)[0])
        else:
            f_h = held["f_h"]
        tau_joint = arm.joint_torques(q, qd, held["tau"])["torque"]
        d.qfrc_passive[:] += tau_joint + j.T @ f_h
        w = weights[held["stage"] % 4]
        held["cost"] += w * float(f_h[:3] @ f_h[:3])
        held["torque"] += w * float(f_h[3:] @ f_h[3:])
        held["stage"] += 1

    mujoco.set_mjcb_passive(passive)
    try:
        worst_e1 = 0.0
        for k in range(steps):
            t = k * h
            q, qd = data.qpos.copy(), data.qvel.copy()
            sig = measure(t, q, qd)
            # e1 = x_m − x with x_m = x_d + x_b, the reference model's state before the step.
            x_b = np.array(cascade.state()["outer"][:3])
            worst_e1 = max(worst_e1, float(np.linalg.norm(sig[2][:3] + x_b - sig[0][:3])))
            seen = sig
            if observer is not None:
                # The drives hold the command over the step, the robot's compensation follows
                # G(q(t)): of the reading τ_J = command + G(q), the held rule takes the command
                # whole and G by the trapezoid (its mean over the step), as the project does.
                g = arm.gravity(q)
                g_mean = 0.5 * (g + held.get("g", g))
                held["g"] = g
                tau_j = arm.joint_torques(q, qd, held["tau"])["torque"] + g_mean
                f_hat, _ = observer.wrench(q, observer.step(t, q, qd, tau_j), six=s.task_dim == 6)
                error_sq += float((f_hat[:3] - sig[5][:3]) @ (f_hat[:3] - sig[5][:3]))
                seen = (*sig[:5], f_hat)
            held["tau"], held["f_h"] = cascade.step(t, *seen), sig[5]
            if record and k % every == 0:
                rows.append(row(t, sig, cascade.adapted(), q))
            mujoco.mj_step(model, data)
        outer = cascade.state()["outer"]
        if record:
            # The last row at the final time, as the project's trace ends: the loops' output
            # at the final state (a sample whose command nothing applies).
            q = data.qpos.copy()
            sig = measure(steps * h, q, data.qvel.copy())
            cascade.step(steps * h, *sig)
            rows.append(row(steps * h, sig, cascade.adapted(), q))
    finally:
        mujoco.set_mjcb_passive(None)
    assert held["stage"] == 4 * steps, held["stage"]
    out = {"cost_c_n2s": held["cost"], "max_e1_m": worst_e1, "outer": outer}
    if observer is not None:
        out["rms_error_n"] = (error_sq / steps) ** 0.5
    if s.task_dim == 6:
        out["cost_torque_n2m2s"] = held["torque"]
    if record:
        names = ["t", "x1", "x2", "x3", "x_d1", "x_d2", "x_d3", "x_m1", "x_m2", "x_m3"]
        names += [f"f_h{i + 1}" for i in range(s.task_dim)] + [f"b_r{i + 1}" for i in range(s.task_dim)]
        names += [f"q{i + 1}" for i in range(7)]
        table = np.array(rows)
        out["traces"] = {n: table[:, k].copy() for k, n in enumerate(names)}
    return out


def observed(t_final: float) -> None:
    """The adaptive Panda with the human's force from the momentum observer, in MuJoCo and in
    the project's sampled run with `[sensing] kind = "joint_torques"`."""
    s = sampled(hri.Scenario.arm("panda", "adaptive"), t_final)
    s = s.with_value("sensing", {"kind": "joint_torques", "gain_per_s": 50.0})
    ours = s.run()
    assert ours.completed, ours.failure
    mj = run_in_mujoco(s, observer_gain_per_s=50.0)
    c_ours, c_mj = ours.metrics["cost_c_n2s"], mj["cost_c_n2s"]
    print(
        f"observed  C MuJoCo = {c_mj:.9f} N²s, project = {c_ours:.9f} N²s, relative difference "
        f"{abs(c_mj - c_ours) / c_ours:.2e}; the estimate's RMS error {mj['rms_error_n']:.4f} N "
        f"(project {ours.metrics['sensing']['rms_error_n']:.4f} N)"
    )


def main(t_final: float, pose: bool, replay: str | None = None) -> None:
    """Both cases in MuJoCo against the project; with `replay`, the MuJoCo runs written there as
    one replay (fixed as the ghost, adaptive solid)."""
    driven = []
    for case in ("fixed", "adaptive"):
        study = hri.Scenario.arm_pose if pose else hri.Scenario.arm
        s = sampled(study("panda", case), t_final)
        ours = s.run()
        assert ours.completed, ours.failure
        mj = run_in_mujoco(s, record=replay is not None)
        if replay is not None:
            driven.append((s, mj["traces"]))
        c_ours, c_mj = ours.metrics["cost_c_n2s"], mj["cost_c_n2s"]
        print(
            f"{case:9s} C MuJoCo = {c_mj:.9f} N²s, project = {c_ours:.9f} N²s, "
            f"relative difference {abs(c_mj - c_ours) / c_ours:.2e}; max ‖e1‖ {mj['max_e1_m']:.4f} m "
            f"(project {ours.metrics['max_e1_m']:.4f} m, κ_e {s.value('inner.kappa_e_m')} m)"
        )
        if pose:
            t_ours, t_mj = ours.metrics["orientation"]["cost_torque_n2m2s"], mj["cost_torque_n2m2s"]
            print(
                f"{'':9s} C of the torque MuJoCo = {t_mj:.9f} N²m²s, project = {t_ours:.9f} "
                f"N²m²s, relative difference {abs(t_mj - t_ours) / t_ours:.2e}"
            )
    if replay is not None:
        r = hri.replay(driven, replay, title="MuJoCo: " + ("panda-pose" if pose else "panda"))
        print(f"replay of the MuJoCo runs: {replay} ({len(r.html) / 1e6:.2f} MB)")


if __name__ == "__main__":
    argv = sys.argv[1:]
    replay_to = None
    if "--replay" in argv:
        k = argv.index("--replay")
        replay_to = argv[k + 1]
        argv = argv[:k] + argv[k + 2 :]
    args = [a for a in argv if a not in ("--pose", "--observer")]
    t_final = float(args[0]) if args else 20.0
    if "--observer" in argv:
        observed(t_final)
    else:
        main(t_final, "--pose" in argv, replay_to)
