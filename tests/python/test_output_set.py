"""`pose` and `demo` write their outputs as one set: a reader of the folder sees the old set
or the new one, whole, after a fault between the file switches or a kill at any moment,
and the next run leaves no temporaries behind."""

from __future__ import annotations

import errno
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import sketchpose as sp
from sketchpose import atomic, cli, outputs, render
from sketchpose.api import pose


def visible_set(out: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in out.iterdir() if not p.name.startswith(".")}


def temporaries(out: Path) -> list[str]:
    places = [out.parent, out] if out.is_dir() else [out.parent]
    return sorted(p.name for place in places for p in place.iterdir() if p.name.startswith(".sketchpose-"))


@pytest.fixture(scope="module")
def poses():
    """The arguments of write_outputs for two different sets: A (with pose.bvh and .json)
    and B (only pose.json). (No GLB: its capsules take 90 ms a set.)"""
    req = sp.demo_request()
    image = sp.demo.demo_image()
    args = {}
    for key, stature, formats in (("A", 1.75, ["bvh", "json"]), ("B", 1.5, ["json"])):
        actor = sp.Actor.default(stature)
        args[key] = (pose(actor, req), req, actor, image, formats)
    return args


@pytest.fixture
def sets(poses, tmp_path, monkeypatch):
    """``poses`` and the bytes that each set writes into a folder alone. The pictures are
    stand-ins (the title and the positions as bytes): Matplotlib would take 0.25 s a set,
    and test_cli checks the real ones. Nor is anything flushed to the disk."""

    def picture(path, title, **kwargs):
        atomic.write_atomic(path, title + repr(kwargs))

    monkeypatch.setattr(render, "overlay_png", picture)
    monkeypatch.setattr(render, "views_png", picture)
    monkeypatch.setattr(atomic, "_fsync", lambda path: None)  # for a power cut, not a kill; slow
    expected = {}
    for key in poses:
        folder = tmp_path / "expected" / key
        write((poses, {}), key, folder)
        expected[key] = visible_set(folder)
    assert expected["A"].keys() - expected["B"].keys() == {"pose.bvh"}
    assert all(expected["A"][n] != expected["B"][n] for n in expected["B"])  # a mix is visible
    return poses, expected


def write(sets, key: str, out: Path) -> None:
    result, req, actor, image, formats = sets[0][key]
    outputs.write_outputs(result, req, actor, out, image, formats)


def which_set(sets, out: Path, others: dict[str, bytes]) -> str:
    """'A' or 'B', whichever the folder holds whole (besides ``others``); fails on a mix."""
    found = visible_set(out)
    assert {n: found.pop(n) for n in others} == others
    for key, expected in sets[1].items():
        if found == expected:
            return key
    names = {n: [k for k, e in sets[1].items() if e.get(n) == b] for n, b in found.items()}
    raise AssertionError(f"a mixed set: {names}")


def one_fault(monkeypatch, out: Path) -> list[str]:
    """Makes the second rename of a file into ``out`` fail, once."""
    calls: list[str] = []

    def faulty(real):
        def rename(src, dst, *args, **kwargs):
            if Path(dst).parent == out.resolve():
                calls.append(Path(dst).name)
                if len(calls) == 2:
                    raise OSError(errno.EIO, "injected fault", str(dst))
            return real(src, dst, *args, **kwargs)

        return rename

    monkeypatch.setattr(os, "replace", faulty(os.replace))
    monkeypatch.setattr(os, "rename", faulty(os.rename))
    monkeypatch.setattr(Path, "replace", faulty(Path.replace))
    monkeypatch.setattr(Path, "rename", faulty(Path.rename))
    return calls


def no_exchange(*args):
    raise OSError(errno.EINVAL, "Invalid argument")


@pytest.mark.parametrize("case", ["own folder", "other files in the folder", "no RENAME_EXCHANGE"])
def test_a_fault_between_the_file_switches_leaves_one_whole_set(sets, tmp_path, monkeypatch, case):
    out = tmp_path / "out"
    write(sets, "A", out)
    others = {"notes.txt": b"mine"} if case == "other files in the folder" else {}
    for name, data in others.items():
        (out / name).write_bytes(data)
    with monkeypatch.context() as m:
        if case == "no RENAME_EXCHANGE":
            m.setattr(atomic, "_exchange", no_exchange)
        calls = one_fault(m, out)
        try:
            write(sets, "B", out)
        except OSError as e:
            assert "injected fault" in str(e)
            assert which_set(sets, out, others) == "A"
        else:  # the folders were swapped in one step: no file was renamed into `out`
            assert case == "own folder" and calls == []
            assert which_set(sets, out, others) == "B"
        assert temporaries(out) == []
    write(sets, "B", out)  # and the next run (no fault) switches to B whole
    assert which_set(sets, out, others) == "B"


def test_kills_at_random_moments_never_leave_a_mix_and_the_next_run_cleans_up(sets, tmp_path):
    """A process that writes A and B over and over is killed (SIGKILL) 20 times at a
    random moment; a forked process keeps the solved poses, so each trial costs no start."""
    out = tmp_path / "out"
    write(sets, "B", out)
    start = time.perf_counter()
    write(sets, "A", out)
    write(sets, "B", out)
    cycle = time.perf_counter() - start
    rng = random.Random(13)
    seen, leftovers = set(), set()
    for _ in range(20):
        pid = os.fork()
        if pid == 0:  # the child: never returns into pytest
            try:
                while True:
                    write(sets, "A", out)
                    write(sets, "B", out)
            finally:
                os._exit(1)
        time.sleep(rng.uniform(0, 4 * cycle))  # a fork starts slower than a loop turns
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        seen.add(which_set(sets, out, {}))
        leftovers.update(temporaries(out))
    write(sets, "B", out)
    assert which_set(sets, out, {}) == "B"
    assert temporaries(out) == []
    # The kills did land while a set was being written (else the test shows nothing).
    assert leftovers and seen == {"A", "B"}


def test_only_the_temporaries_of_dead_runs_are_removed(sets, tmp_path):
    out = tmp_path / "out"
    write(sets, "A", out)
    done = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True)
    dead, alive = int(done.stdout), os.getpid()
    stale = [
        tmp_path / f".sketchpose-out.{dead}.0123456789ab",  # a swapped-out old set
        out / f".sketchpose-set.{dead}.0123456789ab",  # a one-by-one switch's
        out / ".sketchpose-x1y2z3w4",  # an older sketchpose's scratch folder
    ]
    kept = [
        tmp_path / f".sketchpose-out.{alive}.0123456789ab",  # a run still writing
        tmp_path / f".sketchpose-other.{dead}.0123456789ab",  # another folder's
    ]
    for path in stale + kept:
        path.mkdir()
        (path / "overlay.png").write_bytes(b"partial")
    past = time.time() - 60
    os.utime(out / ".sketchpose-x1y2z3w4", (past, past))
    write(sets, "B", out)
    assert [p for p in stale if p.exists()] == [] and all(p.exists() for p in kept)
    assert which_set(sets, out, {}) == "B"


def test_output_problems_are_one_line(tmp_path, capsys):
    request = str(sp.demo.DEMO_DIR / "request.json")
    (tmp_path / "out" / "overlay.png").mkdir(parents=True)
    (tmp_path / "file").write_text("mine")
    for out, problem in [
        (tmp_path / "out", f"output: {tmp_path / 'out' / 'overlay.png'} is a folder, not a file"),
        (tmp_path / "file", f"output: {tmp_path / 'file'} is a file, not a folder"),
    ]:
        with pytest.raises(SystemExit) as info:
            cli.main(["pose", request, "-o", str(out)])
        assert info.value.code == 2
        err = capsys.readouterr().err
        assert err.startswith(f"sketchpose: error: {problem}") and err.count("\n") == 1
    assert (tmp_path / "out" / "overlay.png").is_dir() and (tmp_path / "file").read_text() == "mine"


def test_face_sites_are_points_not_bones() -> None:
    """An actor with face sites (an upper-body photo's) draws its skeleton's bones only:
    one segment per joint below the root, the five sites left out."""
    from sketchpose.outputs import _bone_parents, _bones_px

    actor = sp.Actor.default().with_face_sites("neck")
    result = sp.pose(actor, sp.demo_request())
    assert len(_bones_px(result, actor)) == len(actor) - 1 - 5
    sites = {"Nose", "LeftEye", "RightEye", "LeftEar", "RightEar"}
    assert all(p is None for n, p in zip(actor.names, _bone_parents(actor), strict=True) if n in sites)
