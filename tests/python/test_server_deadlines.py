"""Slow clients are cut off (``server/run.py``): a connection that sends nothing, headers
sent a byte at a time, a body that trickles; a request slower to answer than the header
deadline is not. The deadlines are shortened for the test; the checks are of what the
server does (the connection closed or answered), with generous waits, not of how fast."""

from __future__ import annotations

import asyncio
import socket
import time
from collections.abc import Iterator

import pytest
from starlette.applications import Starlette
from starlette.responses import PlainTextResponse
from starlette.routing import Route
from support.servers import serve_in_thread

SHORT = {"header_timeout_s": 0.5, "body_timeout_s": 0.5}


async def slow(_request: object) -> PlainTextResponse:
    await asyncio.sleep(1.5)  # three header deadlines
    return PlainTextResponse("done")


@pytest.fixture(scope="module")
def url() -> Iterator[str]:
    with serve_in_thread(
        Starlette(routes=[Route("/slow", slow), Route("/upload", slow, methods=["POST"])]), **SHORT
    ) as u:
        yield u


def connect(url: str) -> socket.socket:
    host, port = url.split("//")[1].strip("/").split(":")
    sock = socket.create_connection((host, int(port)))
    sock.settimeout(20)
    return sock


def closed(sock: socket.socket) -> bool:
    """Whether the server closes the connection (reads until it does, or 20 s pass)."""
    try:
        while chunk := sock.recv(4096):
            if b"HTTP/1.1" in chunk:
                return False  # an answer, not a cut
        return True
    except TimeoutError:
        return False
    except ConnectionResetError:
        return True


def test_a_connection_that_sends_nothing_is_closed(url: str) -> None:
    with connect(url) as sock:
        assert closed(sock)


def test_headers_sent_a_byte_at_a_time_are_cut_off(url: str) -> None:
    with connect(url) as sock:
        sent = 0
        try:
            for byte in b"GET /slow HTTP/1.1\r\nHost: x\r\nX-Padding: " + b"a" * 40:
                sock.send(bytes([byte]))
                sent += 1
                time.sleep(0.1)  # 2 bytes a deadline: each byte restarts uvicorn's own timer
        except (BrokenPipeError, ConnectionResetError):
            pass
        assert sent < 50 and closed(sock)


def test_a_body_that_trickles_is_cut_off(url: str) -> None:
    with connect(url) as sock:
        sock.send(b"POST /upload HTTP/1.1\r\nHost: x\r\nContent-Length: 1000\r\n\r\n")
        try:
            for _ in range(40):
                sock.send(b"x")
                time.sleep(0.1)
        except (BrokenPipeError, ConnectionResetError):
            pass
        assert closed(sock)


def test_an_answer_slower_than_the_deadlines_still_comes(url: str) -> None:
    with connect(url) as sock:
        for _ in range(2):  # and again on the same connection
            sock.send(b"GET /slow HTTP/1.1\r\nHost: x\r\n\r\n")
            answer = b""
            while b"done" not in answer:
                chunk = sock.recv(4096)
                assert chunk, "the server closed the connection before answering"
                answer += chunk
            assert answer.startswith(b"HTTP/1.1 200")
