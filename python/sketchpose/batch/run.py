"""``sketchpose batch``: a manifest's items posed on Dask distributed.

The client (this process) reads the manifest, skips the items whose output folder
already holds a whole set, and hands the rest to the workers in chunks; each worker
poses its items and writes each set atomically (``outputs.write_outputs``). The client
records each failure in ``failures.jsonl`` as it arrives, shows a progress bar, and
writes ``summary.json`` at the end. A run that is killed leaves whole sets and
temporaries; the next run skips the sets and removes the temporaries of dead runs.

With ``scheduler`` it runs on an existing cluster (``dask scheduler``, ``dask worker``):
the manifest's files and the output folder must then be at the same paths on every
worker (a shared file system).
"""

from __future__ import annotations

import json
import logging
import os
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from ..errors import InputError
from .manifest import Failure, Item, read_manifest
from .work import Options, Outcome, is_done, run_chunk, set_names

__all__ = ["BatchSummary", "default_workers", "run_batch"]

MAX_CHUNK = 32
"""The most items in one task: enough that Dask's cost per task (about 1 ms) is small
beside an item's (about 10 ms), few enough that the work spreads and the bar moves."""


def default_workers() -> int:
    """Local workers by default: one per core this process may use, at most 8."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        cores = os.cpu_count() or 1
    return max(1, min(8, cores))


@dataclass(frozen=True, slots=True)
class BatchSummary:
    """What ``summary.json`` holds. ``items`` counts the manifest's items and failed lines;
    ``done + skipped + failed == items``. ``items_per_second`` counts the items that the
    workers ended (done, or failed there) over ``seconds``, the time from the first task
    handed out to the last result (the cluster's start, ``start_seconds``, apart)."""

    manifest: str
    output: str
    scheduler: str
    workers: int
    items: int
    done: int
    skipped: int
    failed: int
    seconds: float
    start_seconds: float
    items_per_second: float
    failures: tuple[Failure, ...]

    def to_json(self) -> dict[str, Any]:
        return {
            "manifest": self.manifest,
            "output": self.output,
            "scheduler": self.scheduler,
            "workers": self.workers,
            "items": self.items,
            "done": self.done,
            "skipped": self.skipped,
            "failed": self.failed,
            "seconds": round(self.seconds, 6),
            "start_seconds": round(self.start_seconds, 6),
            "items_per_second": round(self.items_per_second, 3),
            "failures": [f.to_json() for f in self.failures],
        }


def _chunks(items: Sequence[Item], workers: int) -> list[list[Item]]:
    size = max(1, min(MAX_CHUNK, len(items) // (4 * max(1, workers))))
    return [list(items[i : i + size]) for i in range(0, len(items), size)]


@contextmanager
def _client(scheduler: str | None, workers: int, processes: bool) -> Iterator[tuple[Any, str, int]]:
    """A Dask client, its scheduler's address (or 'local') and its number of workers."""
    from distributed import Client, LocalCluster

    if scheduler is None:
        cluster = LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=processes,
            # its HTTP routes (health, the dashboard) on any free port: 8787, Dask's
            # default, may be another cluster's, and then Dask warns
            dashboard_address="127.0.0.1:0",
            silence_logs=logging.ERROR,
        )
        try:
            with Client(cluster) as client:
                yield client, "local", workers
        finally:
            cluster.close()
        return
    try:
        client = Client(scheduler, timeout="10s")
    except (OSError, TimeoutError, ValueError) as e:
        problem = " ".join(str(e).split()) or type(e).__name__
        raise InputError("--scheduler", f"cannot connect to {scheduler}: {problem:.200}") from None
    try:
        count = len(client.scheduler_info().get("workers", {}))
        if count == 0:
            client.wait_for_workers(1, timeout=30)
            count = len(client.scheduler_info().get("workers", {}))
        yield client, scheduler, count
    finally:
        client.close()


def _outcomes(future: Any, chunk: list[Item]) -> list[Outcome]:
    """The chunk's outcomes; when the task itself failed (its worker died, say, and
    Dask gave up retrying it), a failure for each of its items, and the batch goes on."""
    try:
        outcomes: list[Outcome] = future.result()
        return outcomes
    except Exception as e:
        first = str(e).splitlines()[0] if str(e) else ""
        why = f"internal error: the task failed: {type(e).__name__}: {first}"
        return [
            Outcome(i.line, i.id, Failure(i.line, i.id, None, f"line {i.line}: {why:.300}"), 0.0)
            for i in chunk
        ]


def _record(log: IO[str], failure: Failure) -> None:
    log.write(json.dumps(failure.to_json(), ensure_ascii=False) + "\n")
    log.flush()


def run_batch(
    manifest: Path,
    out: Path,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    formats: Sequence[str] = (),
    image_outside_ok: bool = False,
    processes: bool = True,
    progress: bool = True,
    on_start: Callable[[str, int], None] | None = None,
) -> BatchSummary:
    """Poses every item of ``manifest`` into ``out/<id or line>/`` and returns the summary
    (also written as ``out/summary.json``; failures in ``out/failures.jsonl``).

    ``scheduler`` names an existing Dask scheduler (``tcp://host:8786``); without it a
    LocalCluster of ``workers`` (default :func:`default_workers`) is started in this
    process, with one process per worker unless ``processes`` is false (threads: quick
    to start, for tests). Raises ``InputError`` when the manifest cannot be read, the
    output folder cannot be made, or the scheduler cannot be reached.
    """
    from tqdm import tqdm

    from ..atomic import write_json_atomic

    if workers is not None and workers < 1:
        raise InputError("--workers", f"must be at least 1, got {workers}")
    items, failures = read_manifest(manifest)
    if out.exists() and not out.is_dir():
        raise InputError("output", f"{out} is a file, not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise InputError("output", f"cannot make {out}: {e.strerror or e}") from None
    todo = [item for item in items if not is_done(out / item.id, set_names(item, formats))]
    skipped = len(items) - len(todo)
    options = Options(str(out.resolve()), tuple(formats), image_outside_ok)
    failed: list[Failure] = list(failures)
    done = 0
    started = time.perf_counter()
    where, count, start_seconds, seconds = scheduler or "local", 0, 0.0, 0.0
    with ExitStack() as stack:
        client = None
        if todo:  # nothing to pose: no cluster to start; reached before anything is written
            client, where, count = stack.enter_context(
                _client(scheduler, workers or default_workers(), processes)
            )
            start_seconds = time.perf_counter() - started
            if on_start is not None:
                on_start(where, count)
        log = stack.enter_context(open(out / "failures.jsonl", "w", encoding="utf-8"))
        for f in failures:
            _record(log, f)
        if client is not None:
            from distributed import as_completed

            t0 = time.perf_counter()
            bar = stack.enter_context(
                tqdm(
                    total=len(todo),
                    unit="item",
                    desc="batch",
                    disable=not progress,
                    file=sys.stderr,
                    dynamic_ncols=True,
                )
            )
            if skipped:
                bar.write(f"batch: {skipped} item{'s' * (skipped != 1)} already done, skipped")
            chunks = _chunks(todo, count)
            futures = {client.submit(run_chunk, chunk, options, pure=False): chunk for chunk in chunks}
            for future in as_completed(futures):
                outcomes = _outcomes(future, futures[future])
                for o in outcomes:
                    if o.failure is None:
                        done += 1
                    else:
                        failed.append(o.failure)
                        _record(log, o.failure)
                bar.update(len(outcomes))
                bar.set_postfix(failed=len(failed), refresh=False)
            seconds = time.perf_counter() - t0
    failed.sort(key=lambda f: f.line)
    summary = BatchSummary(
        manifest=str(manifest),
        output=str(out),
        scheduler=where,
        workers=count,
        items=len(items) + len(failures),
        done=done,
        skipped=skipped,
        failed=len(failed),
        seconds=seconds,
        start_seconds=start_seconds,
        items_per_second=(done + len(failed) - len(failures)) / seconds if seconds > 0 else 0.0,
        failures=tuple(failed),
    )
    write_json_atomic(out / "summary.json", summary.to_json())
    return summary
