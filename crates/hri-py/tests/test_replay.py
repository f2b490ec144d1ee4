"""The replay from Python: of runs done here, of a run folder, written whole, refused clearly."""

import json
import pathlib
import subprocess

import numpy as np
import pytest

import hri_impedance as hri

ROOT = pathlib.Path(__file__).resolve().parents[3]


def short(s, t_final=1.0):
    return s.with_value("time.settle_time_s", t_final / 2).with_value("time.t_final_s", t_final)


def scene_of(html):
    text = html.split('id="scene">', 1)[1].split("</script>", 1)[0]
    return json.loads(text.replace("<\\/", "</"))


def test_a_pair_of_runs_replays_with_the_adaptive_run_solid(tmp_path):
    runs = [short(hri.Scenario.paper(c)).run() for c in ("fixed", "adaptive")]
    out = tmp_path / "replay.html"
    r = hri.replay(runs, out)
    assert r.title == "paper"
    assert out.read_text() == r.html
    assert r.html.startswith("<!doctype html>")
    scene = scene_of(r.html)
    assert [c["name"] for c in scene["cases"]] == ["paper-fixed", "paper-adaptive"]
    assert [c["role"] for c in scene["cases"]] == ["ghost", "primary"]
    assert scene["cases"][1]["frames"] == 101 and scene["planar"]
    # Jupyter's view: the file in a frame, its quotes escaped.
    inline = r._repr_html_()
    assert inline.startswith("<iframe srcdoc=") and "&quot;" in inline
    assert "Replay(title=" in repr(r)
    # Nothing left beside it.
    assert sorted(p.name for p in tmp_path.iterdir()) == ["replay.html"]


def test_a_pose_run_replays_with_the_tool_frame():
    run = short(hri.Scenario.arm_pose("panda", "adaptive"), 0.3).run()
    scene = scene_of(hri.replay(run, title="mine").html)
    assert scene["title"] == "mine"
    case = scene["cases"][0]
    assert case["rotation"] and case["torque"] and case["points"] == 9
    assert len(case["b_r_rotational"]) == 3


def test_a_run_folder_replays_and_a_missing_one_is_named(tmp_path):
    cargo = subprocess.run(
        ["cargo", "xtask", "reproduce", "--t-final", "1", "--no-plots", "--no-accuracy-check",
         "--no-replay", "--out", str(tmp_path / "run")],
        cwd=ROOT, capture_output=True, text=True,
    )
    if cargo.returncode != 0:
        pytest.skip(f"cargo xtask not available here: {cargo.stderr[-300:]}")
    from_dir = hri.replay(tmp_path / "run")
    runs = [short(hri.Scenario.paper(c)).run() for c in ("fixed", "adaptive")]
    assert scene_of(from_dir.html) == scene_of(hri.replay(runs).html)
    (tmp_path / "run" / "paper-fixed.csv").unlink()
    with pytest.raises(hri.RunError, match="paper-fixed.incomplete.csv"):
        hri.replay(tmp_path / "run")
    with pytest.raises(hri.RunError, match="summary.json"):
        hri.replay(tmp_path / "nowhere")


def test_anything_else_is_refused_by_type():
    for bad in (42, [42], [("not a scenario", {})]):
        with pytest.raises(TypeError, match=r"give a Run, a \(Scenario"):
            hri.replay(bad)
    with pytest.raises(hri.ConfigError, match="at least one run"):
        hri.replay([])


def test_a_run_driven_elsewhere_replays_from_its_traces():
    s = short(hri.Scenario.arm("panda", "adaptive"), 0.5)
    run = s.run()
    # What a MuJoCo loop would hand over: its own arrays by channel name.
    traces = {k: v.copy() for k, v in run.traces().items()}
    assert scene_of(hri.replay((s, traces)).html) == scene_of(hri.replay(run).html)
    stopped = scene_of(hri.replay((s, traces, (0.25, "stopped by hand"))).html)
    assert stopped["cases"][0]["stopped"] == {"t_s": 0.25, "message": "stopped by hand"}
    del traces["q3"]
    with pytest.raises(hri.HriError, match="q3"):
        hri.replay((s, traces))
    traces["q3"] = np.zeros(3)
    with pytest.raises(hri.ShapeError, match="q3"):
        hri.replay((s, traces))


def test_a_run_driven_elsewhere_needs_no_b_r_or_c():
    s = short(hri.Scenario.arm("panda", "adaptive"), 0.5)
    run = s.run()
    traces = {k: v for k, v in run.traces().items() if not k.startswith(("b_r", "cost_c"))}
    case = scene_of(hri.replay((s, traces)).html)["cases"][0]
    assert case["b_r"] == []
    # C from the force by the trapezoid rule: the run's own C (RK4's quadrature) within 1 %.
    c = [ch for ch in case["channels"] if ch["name"] == "c"][0]
    c_end = c["offset"] + c["scale"] * 65535
    assert c_end == pytest.approx(run.metrics["cost_c_n2s"], rel=1e-2)
