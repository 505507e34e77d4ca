"""`sketchpose batch`: each item as `sketchpose pose` writes it, resumable after a kill,
failures recorded while the batch goes on, a bad manifest refused in one line.

Most tests run on a LocalCluster of one thread worker (``processes=False``): quick to
start. One runs the command as a user does (worker processes), one an existing
scheduler (``--scheduler``)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import sketchpose as sp
from sketchpose import cli
from sketchpose.batch import run_batch

SET = ("overlay.png", "result.json", "views.png")


def fast(manifest: Path, out: Path, **kwargs):
    return run_batch(manifest, out, workers=1, processes=False, progress=False, **kwargs)


def untimed(node):
    """result.json without the measured times (everything else is deterministic)."""
    if isinstance(node, dict):
        return {k: untimed(v) for k, v in node.items() if k != "time_us"}
    if isinstance(node, list):
        return [untimed(v) for v in node]
    return node


def pixels(path: Path) -> np.ndarray:
    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"))


@pytest.fixture
def requests(tmp_path, demo_json) -> dict[str, Path]:
    """Three request files beside their picture: the demo, the demo with its right hand's
    target moved, and the demo through CCD with one solution."""
    folder = tmp_path / "requests"
    folder.mkdir()
    (folder / "texture.png").write_bytes(Path(sp.demo.demo_image()).read_bytes())
    moved = json.loads(json.dumps(demo_json))
    moved["targets"][0]["xy"] = [moved["targets"][0]["xy"][0] + 12.0, moved["targets"][0]["xy"][1] - 20.0]
    variants = {"demo": demo_json, "moved": moved, "ccd": dict(demo_json, method="ccd", solutions=1)}
    paths = {}
    for name, req in variants.items():
        paths[name] = folder / f"{name}.json"
        paths[name].write_text(json.dumps(req))
    return paths


def manifest_of(tmp_path: Path, lines: list) -> Path:
    path = tmp_path / "manifest.jsonl"
    path.write_text("\n".join(line if isinstance(line, str) else json.dumps(line) for line in lines) + "\n")
    return path


def test_each_item_is_what_pose_writes(tmp_path, requests, demo_json, capsys):
    inline = dict(demo_json, image={"width": 216, "height": 475})  # no picture: drawn on white
    manifest = manifest_of(
        tmp_path, [{"id": name, "request": str(path)} for name, path in requests.items()] + [inline]
    )
    summary = fast(manifest, tmp_path / "out")
    assert (summary.done, summary.skipped, summary.failed, summary.items) == (4, 0, 0, 4)
    (tmp_path / "inline.json").write_text(json.dumps(inline))
    expected = {**requests, "4": tmp_path / "inline.json"}  # an inline request's id: its line
    results = set()
    for name, request in expected.items():
        cli.main(["pose", str(request), "-o", str(tmp_path / "pose" / name)])
        got, want = tmp_path / "out" / name, tmp_path / "pose" / name
        assert sorted(p.name for p in got.iterdir()) == list(SET)
        got_json = untimed(json.loads((got / "result.json").read_text()))
        assert got_json == untimed(json.loads((want / "result.json").read_text()))
        for picture in ("overlay.png", "views.png"):
            assert np.array_equal(pixels(got / picture), pixels(want / picture)), (name, picture)
        results.add(json.dumps(got_json["solutions"][0]["joints"]))
    assert len(results) == 3  # the moved target and CCD pose differently; inline is the demo
    capsys.readouterr()


def test_pose_files_asked_for_are_written_and_counted_in_a_whole_set(tmp_path, requests):
    manifest = manifest_of(tmp_path, [{"id": "d", "request": str(requests["demo"])}])
    assert fast(manifest, tmp_path / "out").done == 1
    # the set without pose.json is not whole for a batch that asks for it: done again
    summary = fast(manifest, tmp_path / "out", formats=["json"])
    assert (summary.done, summary.skipped) == (1, 0)
    assert sorted(p.name for p in (tmp_path / "out" / "d").iterdir()) == sorted([*SET, "pose.json"])


def test_a_rerun_redoes_only_the_missing_item(tmp_path, requests):
    manifest = manifest_of(tmp_path, [{"id": n, "request": str(p)} for n, p in requests.items()])
    out = tmp_path / "out"
    first = fast(manifest, out)
    assert (first.done, first.skipped) == (3, 0)
    stamps = {n: (out / n / "result.json").stat().st_ino for n in requests}
    for f in (out / "moved").iterdir():
        f.unlink()
    (out / "moved").rmdir()
    second = fast(manifest, out)
    assert (second.done, second.skipped, second.failed) == (1, 2, 0)
    summary = json.loads((out / "summary.json").read_text())
    assert (summary["done"], summary["skipped"], summary["failed"]) == (1, 2, 0)
    assert (out / "moved" / "result.json").is_file()
    for n in ("demo", "ccd"):  # the done sets were left as they were, not rewritten
        assert (out / n / "result.json").stat().st_ino == stamps[n]


def dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def test_a_killed_batch_finishes_the_rest_and_its_leftovers_go(tmp_path, requests):
    manifest = manifest_of(tmp_path, [{"id": n, "request": str(p)} for n, p in requests.items()])
    out = tmp_path / "out"
    fast(manifest_of(tmp_path / "requests", [{"id": "demo", "request": str(requests["demo"])}]), out)
    # what a batch killed while writing 'moved' leaves: a half-written set beside it
    half = out / f".sketchpose-moved.{dead_pid()}.0123456789ab"
    half.mkdir()
    (half / "result.json").write_text('{"version": 1, "orien')
    summary = fast(manifest, out)
    assert (summary.done, summary.skipped, summary.failed) == (2, 1, 0)
    assert not half.exists()
    assert sorted(p.name for p in out.iterdir()) == ["ccd", "demo", "failures.jsonl", "moved", "summary.json"]
    assert json.loads((out / "moved" / "result.json").read_text())["version"] == 1


def test_failures_are_recorded_and_the_batch_goes_on(tmp_path, requests, demo_json):
    bad_joint = json.loads(json.dumps(demo_json))
    bad_joint["targets"][1]["joint"] = "LeftHnad"
    demo = str(requests["demo"])
    lines = [
        {"id": "good", "request": demo},  # 1
        "{not json",  # 2
        {"id": "x", "reqest": demo},  # 3
        {"id": "gone", "request": "nowhere/req.json"},  # 4
        {"id": "photo", "image": "photo.jpg"},  # 5
        {"id": "clip", "video": "clip.mp4"},  # 6
        dict(bad_joint, image={"width": 216, "height": 475}),  # 7
        {"id": "good", "request": demo},  # 8
        {"id": "../up", "request": demo},  # 9
        "",  # 10: blank, not an item
        {"id": 11, "request": str(requests["ccd"])},  # 11
    ]
    out = tmp_path / "out"
    summary = fast(manifest_of(tmp_path, lines), out)
    assert (summary.items, summary.done, summary.failed) == (10, 2, 8)
    assert sorted(p.name for p in out.iterdir() if p.is_dir()) == ["11", "good"]
    recorded = [json.loads(line) for line in (out / "failures.jsonl").read_text().splitlines()]
    by_line = {f["line"]: f for f in recorded}
    assert sorted(by_line) == [2, 3, 4, 5, 6, 7, 8, 9]
    fields = {n: by_line[n]["field"] for n in by_line}
    assert fields == {
        2: "manifest",
        3: "reqest",
        4: "request",
        5: "image",
        6: "video",
        7: "targets[1].joint",
        8: "id",
        9: "id",
    }
    for n, f in by_line.items():
        assert f["error"].startswith(f"line {n}: {f['field']}: ") and "\n" not in f["error"]
    assert "photo" in by_line[5]["error"] and "video" in by_line[6]["error"]
    assert "did you mean 'request'" in by_line[3]["error"]
    assert "did you mean 'LeftHand'" in by_line[7]["error"]
    assert "nowhere/req.json" in by_line[4]["error"]
    assert [f.line for f in summary.failures] == sorted(by_line)
    written = json.loads((out / "summary.json").read_text())
    assert [f["line"] for f in written["failures"]] == sorted(by_line)
    assert written["items_per_second"] > 0


def test_a_manifest_that_cannot_be_read_exits_2_with_one_line(tmp_path, capsys):
    (tmp_path / "empty.jsonl").write_text("\n\n")
    (tmp_path / "binary.jsonl").write_bytes(b"\xff\xfe{}")
    for manifest, words in (
        (tmp_path / "missing.jsonl", "cannot read"),
        (tmp_path, "cannot read"),  # a folder
        (tmp_path / "empty.jsonl", "holds no items"),
        (tmp_path / "binary.jsonl", "not UTF-8"),
    ):
        with pytest.raises(SystemExit) as exit_:
            cli.main(["batch", str(manifest), "-o", str(tmp_path / "out")])
        assert exit_.value.code == 2
        err = capsys.readouterr().err
        assert err.startswith("sketchpose: error: manifest: ") and words in err and err.count("\n") == 1
    assert not (tmp_path / "out").exists()


def test_workers_and_scheduler_are_refused_together(tmp_path, requests, capsys):
    manifest = manifest_of(tmp_path, [{"request": str(requests["demo"])}])
    for argv in (["--workers", "0"], ["--workers", "2", "--scheduler", "tcp://127.0.0.1:8786"]):
        with pytest.raises(SystemExit) as exit_:
            cli.main(["batch", str(manifest), "-o", str(tmp_path / "out"), *argv])
        assert exit_.value.code == 2
        assert capsys.readouterr().err.startswith("sketchpose: error: --workers: ")


def test_an_existing_scheduler_runs_the_batch(tmp_path, requests):
    from distributed import LocalCluster

    manifest = manifest_of(tmp_path, [{"id": n, "request": str(p)} for n, p in requests.items()])
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=":0") as cluster:
        summary = run_batch(manifest, tmp_path / "out", scheduler=cluster.scheduler_address, progress=False)
    assert (summary.done, summary.workers, summary.scheduler) == (3, 2, cluster.scheduler_address)
    assert all((tmp_path / "out" / n / "result.json").is_file() for n in requests)


def test_the_command_runs_on_local_worker_processes(tmp_path, requests):
    manifest = manifest_of(tmp_path, [{"request": str(p)} for p in requests.values()] + ["oops"])
    out = tmp_path / "out"
    r = subprocess.run(
        [sys.executable, "-m", "sketchpose", "batch", str(manifest), "-o", str(out), "--workers", "2"],
        capture_output=True,
        text=True,
        timeout=120,
        env=dict(os.environ, COLUMNS="80"),
    )
    assert r.returncode == 0, r.stderr
    assert "3 done, 0 skipped, 1 failed" in r.stdout
    assert "batch: 2 workers on a local cluster" in r.stderr and "3/3" in r.stderr  # the bar
    assert sorted(p.name for p in out.iterdir() if p.is_dir()) == ["1", "2", "3"]
    assert json.loads((out / "summary.json").read_text())["workers"] == 2


def test_a_task_that_fails_whole_fails_its_items_and_the_batch_goes_on(tmp_path, requests, monkeypatch):
    from sketchpose.batch import run as batch_run

    real = batch_run.run_chunk

    def dies_on_ccd(items, options):  # as a worker that dies: the whole task fails
        if any(i.id == "ccd" for i in items):
            raise RuntimeError("worker lost")
        return real(items, options)

    monkeypatch.setattr(batch_run, "run_chunk", dies_on_ccd)
    monkeypatch.setattr(batch_run, "MAX_CHUNK", 1)
    manifest = manifest_of(tmp_path, [{"id": n, "request": str(p)} for n, p in requests.items()])
    summary = fast(manifest, tmp_path / "out")
    assert (summary.done, summary.failed) == (2, 1)
    (failure,) = summary.failures
    assert (failure.id, failure.field, failure.line) == ("ccd", None, 3)
    assert "RuntimeError: worker lost" in failure.error


def test_a_video_item_writes_what_sketchpose_video_writes(tmp_path, monkeypatch):
    """A ``video`` item is ``sketchpose video`` with its defaults: the same animation and
    poses, beside the marks it detected (a stand-in detector: frame k's grey level names
    its marks, taken from a real clip)."""
    pytest.importorskip("imageio_ffmpeg")
    from support.fake_detector import detector
    from test_video_frames import _clip_lines, _greys, _write_video

    from sketchpose.sequence import frames

    lines = _clip_lines(6)
    monkeypatch.setattr(frames, "photo_detector", lambda actor: detector(lines))
    _write_video(tmp_path / "clip.mp4", _greys(6), fps=10)
    summary = fast(manifest_of(tmp_path, [{"id": "clip", "video": "clip.mp4"}]), tmp_path / "out")
    assert (summary.done, summary.failed) == (1, 0), summary.failures
    cli.main(["video", str(tmp_path / "clip.mp4"), "-o", str(tmp_path / "alone"), "-q"])
    got, alone = tmp_path / "out" / "clip", tmp_path / "alone"
    assert sorted(p.name for p in got.iterdir()) == sorted(p.name for p in alone.iterdir())
    assert (got / "animation.bvh").read_text() == (alone / "animation.bvh").read_text()
    poses = lambda d: [untimed(json.loads(x)) for x in (d / "result.jsonl").read_text().splitlines()]  # noqa: E731
    assert poses(got) == poses(alone) and len(poses(got)) == 6
    # a rerun finds the whole set and redoes nothing
    again = fast(manifest_of(tmp_path, [{"id": "clip", "video": "clip.mp4"}]), tmp_path / "out")
    assert (again.skipped, again.done) == (1, 0)


SKIER = Path(__file__).resolve().parents[3] / "shared" / "data" / "photos" / "coco_000000000785_skier.jpg"


@pytest.mark.skipif(not SKIER.is_file(), reason="needs ../shared/data/photos (the COCO skier)")
def test_an_image_item_writes_what_sketchpose_photo_writes(tmp_path):
    pytest.importorskip("mediapipe")
    (tmp_path / "skier.jpg").write_bytes(SKIER.read_bytes())
    summary = fast(manifest_of(tmp_path, [{"id": "skier", "image": "skier.jpg"}]), tmp_path / "out")
    assert (summary.done, summary.failed) == (1, 0), summary.failures
    cli.main(["photo", str(tmp_path / "skier.jpg"), "-o", str(tmp_path / "alone")])
    got, alone = tmp_path / "out" / "skier", tmp_path / "alone"
    assert sorted(p.name for p in got.iterdir()) == sorted(SET)
    assert untimed(json.loads((got / "result.json").read_text())) == untimed(
        json.loads((alone / "result.json").read_text())
    )
    assert np.array_equal(pixels(got / "overlay.png"), pixels(alone / "overlay.png"))
