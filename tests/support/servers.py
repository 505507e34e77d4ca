"""The server run for a test: in a thread of this process or as ``sketchpose serve``; and
a canned-answer server, the floor the benchmarks time beside it."""

from __future__ import annotations

import contextlib
import re
import subprocess
import sys
import threading
from collections.abc import Iterator
from pathlib import Path

import uvicorn
from starlette.types import ASGIApp

from sketchpose.server import bind, config, create_app, url_of


@contextlib.contextmanager
def serve_in_thread(
    app: ASGIApp | None = None, host: str = "127.0.0.1", port: int = 0, **deadlines: float
) -> Iterator[str]:
    """Runs ``app`` on uvicorn in a background thread, configured as ``sketchpose serve``
    is (``deadlines``: ``config``'s timeouts); yields its URL (port 0: any free port)."""
    sock = bind(host, port)
    server = uvicorn.Server(config(app or create_app(), **deadlines))
    thread = threading.Thread(target=server.run, kwargs={"sockets": [sock]}, daemon=True)
    thread.start()
    try:
        while not server.started:
            if not thread.is_alive():
                raise RuntimeError("the server did not start")
            threading.Event().wait(0.01)
        yield url_of(sock)
    finally:
        server.should_exit = True
        thread.join(timeout=10)
        sock.close()


@contextlib.contextmanager
def serve_in_process() -> Iterator[str]:
    """``sketchpose serve --port 0`` as a user runs it, in a child process (so that clients
    in this one do not share its GIL); yields the URL it prints."""
    with serve_child() as (url, _):
        yield url


@contextlib.contextmanager
def serve_child() -> Iterator[tuple[str, int]]:
    """:func:`serve_in_process`, yielding its URL and the server's process id."""
    with _child([sys.executable, "-m", "sketchpose", "serve", "--port", "0"]) as (url, pid):
        yield url, pid


@contextlib.contextmanager
def serve_canned(size: int) -> Iterator[str]:
    """support/canned.py in a child process: every request answered at once with ``size``
    bytes; yields its URL."""
    with _child([sys.executable, str(Path(__file__).with_name("canned.py")), str(size)]) as (url, _):
        yield url


@contextlib.contextmanager
def _child(command: list[str]) -> Iterator[tuple[str, int]]:
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None
        line = proc.stdout.readline()
        match = re.search(r"http://127\.0\.0\.1:\d+/", line)
        if not match:
            raise RuntimeError(f"{command[1:]} printed {line!r}")
        yield match.group(0), proc.pid
    finally:
        proc.terminate()
        proc.wait(timeout=30)
