"""``sketchpose bench``: a small run of each benchmark into a temporary folder, checked for
its files, the summary's schema and invariants that follow from the definitions."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

import sketchpose as sp
from sketchpose.bench.paper import OUTPUTS, TABLE1_CAPS
from sketchpose.bench.scaling import fit_exponent

SUMMARY_KEYS = {
    "success_rate",
    "work_mean",
    "work_std",
    "error_mean",
    "iterations_median",
    "time_us_median",
    "time_us_p95",
}


def _bench(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "sketchpose", "bench", *args], capture_output=True, text=True, timeout=300
    )


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    done = _bench("paper", "--experiments", "10", "--seed", "3", "-o", str(out))
    assert done.returncode == 0, done.stderr
    return out, done


def test_paper_writes_every_output(paper_run):
    out, done = paper_run
    for name in OUTPUTS:
        assert (out / name).stat().st_size > 0, name
    for name in OUTPUTS:
        if name.endswith(".png"):
            assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "bench paper" in done.stderr  # the progress bar goes to stderr


def test_paper_summary_schema_and_invariants(paper_run):
    out, _ = paper_run
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary["methods"]) == set(sp.METHODS)
    assert summary["experiments"] == 10
    for name, s in summary["methods"].items():
        assert set(s) >= SUMMARY_KEYS, name
        assert 0.0 <= s["success_rate"] <= 1.0
        assert s["error_mean"] >= 0.0
        assert s["time_us_p95"] >= s["time_us_median"] >= 0.0
        if s["success_rate"] > 0:
            assert s["work_mean"] >= 0.0 and s["work_std"] >= 0.0
            assert 1 <= s["iterations_median"] <= summary["max_iterations"]
        else:
            assert s["work_mean"] is None
    rows = (out / "table1.csv").read_text().splitlines()
    assert rows[0].startswith("iterations,posechain_work_mean,posechain_work_std")
    assert [int(r.split(",")[0]) for r in rows[1:]] == list(TABLE1_CAPS)
    # The main solves run with the cap of 100: Table 1's row at cap 100 is the same success rate.
    row100 = next(r for r in summary["table1"] if r["iterations"] == 100)
    for name, s in summary["methods"].items():
        assert row100[f"{name}_success_rate"] == pytest.approx(s["success_rate"])


def test_paper_same_seed_same_numbers(paper_run, tmp_path):
    out, _ = paper_run
    done = _bench("paper", "--experiments", "10", "--seed", "3", "-o", str(tmp_path))
    assert done.returncode == 0, done.stderr

    def untimed(d):
        if isinstance(d, dict):
            return {k: untimed(v) for k, v in d.items() if "time" not in k}
        return d

    a = json.loads((out / "summary.json").read_text())
    b = json.loads((tmp_path / "summary.json").read_text())
    assert untimed(a) == untimed(b)


def test_bad_arguments_exit_2_with_one_line(tmp_path):
    done = _bench("paper", "--experiments", "0", "-o", str(tmp_path))
    assert done.returncode == 2
    assert done.stderr.strip().count("\n") == 0 and "--experiments" in done.stderr


def test_exponent_of_a_power_law_is_recovered():
    lengths = [2, 4, 8, 16, 30]
    assert fit_exponent(lengths, [3.0 * n**2 for n in lengths]) == pytest.approx(2.0)
    assert fit_exponent(lengths, [5.0 * math.sqrt(n) for n in lengths]) == pytest.approx(0.5)


def test_scaling_and_peers_run_small(tmp_path):
    done = _bench("scaling", "--trials", "1", "-o", str(tmp_path / "s"))
    assert done.returncode == 0, done.stderr
    scaling = json.loads((tmp_path / "s" / "scaling.json").read_text())
    assert set(scaling["methods"]) == set(sp.METHODS)
    for s in scaling["methods"].values():
        assert [r["joints"] for r in s["by_length"]] == scaling["lengths"]
        assert all(0.0 <= r["success_rate"] <= 1.0 for r in s["by_length"])
    done = _bench("peers", "--experiments", "2", "-o", str(tmp_path / "p"))
    assert done.returncode == 0, done.stderr
    peers = json.loads((tmp_path / "p" / "peers.json").read_text())
    assert set(sp.METHODS) <= set(peers["methods"])
    for lib in peers["skipped"]:  # a library that is not installed is named, not an error
        assert f"{lib} is not installed" in done.stdout
    assert all(0.0 <= s["success_rate"] <= 1.0 for s in peers["methods"].values())


def test_peers_skips_libraries_that_are_not_installed(tmp_path, monkeypatch):
    import importlib.util

    from sketchpose.bench import peers

    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util,
        "find_spec",
        lambda name, *a: None if name in peers.PEER_MODULES.values() else real(name, *a),
    )
    lines: list[str] = []
    summary = peers.run_peers(tmp_path, experiments=2, progress=False, log=lines.append)
    assert summary["skipped"] == list(peers.PEERS)
    assert set(summary["methods"]) == set(sp.METHODS)
    assert any("ikpy is not installed" in line for line in lines)
    assert any("blender is not installed, skipped (pip install bpy" in line for line in lines)
    assert "Not installed, skipped: ikpy, pybullet, blender." in (tmp_path / "peers.md").read_text()


def test_blender_pose_is_the_arm_of_the_angles_read_back():
    """Blender's posed hand is where our forward kinematics puts the angles read back from its
    bones (an independent check of the conversion), the bones keep their lengths and stay
    connected, the elbow stays within its range, the hand ends no farther from the target than
    it started, and a task solved again after others gives the same angles (tasks are
    independent)."""
    bpy = pytest.importorskip("bpy", reason="bpy (Blender as a Python module) is not installed")
    import numpy as np

    from sketchpose.bench import peers
    from sketchpose.bench.experiments import make_experiments, rotate

    actor = sp.Actor.default()
    arm = [e for e in make_experiments(actor, 60, 0) if e.chain_name == "arm"][:6]
    tasks = [peers.ArmTask(actor, e) for e in arm]
    peers.blender_reset()
    solved = []
    for task in tasks:
        angles = peers._blender_solver(task)()
        bones = bpy.data.objects["arm"].pose.bones
        upper, fore = bones["upper"], bones["fore"]
        hand = task.base_p + rotate(task.base_q, np.array(fore.tail))
        np.testing.assert_allclose(hand, task.effector_world(angles), atol=1e-5)
        np.testing.assert_allclose(upper.head, np.zeros(3), atol=1e-6)
        np.testing.assert_allclose(upper.tail, fore.head, atol=1e-6)
        assert (upper.tail - upper.head).length == pytest.approx(np.linalg.norm(task.fore_offset), abs=1e-5)
        assert (fore.tail - fore.head).length == pytest.approx(np.linalg.norm(task.hand_offset), abs=1e-5)
        lo, hi = task.hinge_range
        assert lo - 1e-4 <= angles[3] <= hi + 1e-4
        start = task.effector_world(np.array(task.start))
        target = task.base_p + rotate(task.base_q, task.target)
        assert np.linalg.norm(hand - target) <= np.linalg.norm(start - target) + 1e-6
        solved.append(angles)
    assert any(task.success(a) for task, a in zip(tasks, solved, strict=True))
    np.testing.assert_allclose(peers._blender_solver(tasks[0])(), solved[0], atol=1e-6)
