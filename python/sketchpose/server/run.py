"""``sketchpose serve``: the app on uvicorn, on a socket bound here, with deadlines for
slow clients."""

from __future__ import annotations

import asyncio
import socket
from typing import Any

import uvicorn
from starlette.types import ASGIApp
from uvicorn.protocols.http.httptools_impl import HttpToolsProtocol

from .routes import DEFAULT_MAX_UPLOAD_BYTES, create_app

__all__ = ["BODY_TIMEOUT_S", "HEADER_TIMEOUT_S", "MAX_CONNECTIONS", "bind", "config", "run", "url_of"]

HEADER_TIMEOUT_S = 10.0
"""How long a request's line and headers may take to arrive, from the connection (or the
request's first byte); a slower client is disconnected (nginx's ``client_header_timeout``)."""

BODY_TIMEOUT_S = 120.0
"""How long a request's body may take to arrive after its headers: a 50 MB rig at 3 Mbit/s."""

MAX_CONNECTIONS = 1000
"""Connections and requests at once; beyond, uvicorn answers 503."""


def _timed(header_s: float, body_s: float) -> type[asyncio.Protocol]:
    """uvicorn's httptools protocol with a deadline for a request's headers and one for its
    body: uvicorn's own keep-alive timeout restarts at every byte, so a client sending a
    byte every few seconds, or nothing after connecting, would hold its connection forever."""

    class TimedProtocol(HttpToolsProtocol):
        _deadline: asyncio.TimerHandle | None = None

        def _arm(self, seconds: float) -> None:
            self._disarm()
            self._deadline = self.loop.call_later(seconds, self._too_slow)

        def _disarm(self) -> None:
            if self._deadline is not None:
                self._deadline.cancel()
                self._deadline = None

        def _too_slow(self) -> None:
            self._deadline = None
            if not self.transport.is_closing():
                self.transport.close()

        def connection_made(self, transport: asyncio.Transport) -> None:  # type: ignore[override]
            super().connection_made(transport)
            self._arm(header_s)

        def on_message_begin(self) -> None:
            super().on_message_begin()
            if self._deadline is None:  # a later request on the connection
                self._arm(header_s)

        def on_headers_complete(self) -> None:
            super().on_headers_complete()
            self._arm(body_s)

        def on_message_complete(self) -> None:
            super().on_message_complete()
            self._disarm()  # the app answers; between requests uvicorn's keep-alive applies

        def connection_lost(self, exc: Exception | None) -> None:
            self._disarm()
            super().connection_lost(exc)

    return TimedProtocol


def config(
    app: ASGIApp, *, header_timeout_s: float = HEADER_TIMEOUT_S, body_timeout_s: float = BODY_TIMEOUT_S
) -> uvicorn.Config:
    """The server's uvicorn configuration: the deadlines above, the connection bound, a
    5 s keep-alive, no lifespan."""
    options: dict[str, Any] = {
        "http": _timed(header_timeout_s, body_timeout_s),
        "limit_concurrency": MAX_CONNECTIONS,
        "timeout_keep_alive": 5,
        "log_level": "warning",
        "lifespan": "off",
    }
    return uvicorn.Config(app, **options)


def bind(host: str, port: int) -> socket.socket:
    """A listening TCP socket on ``host:port``."""
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    # Accepted connections inherit this: without it a response's headers and body, written
    # apart, wait for the client's delayed ACK (about 40 ms a request on loopback).
    sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    sock.bind((host, port))
    sock.listen(128)
    return sock


def url_of(sock: socket.socket) -> str:
    host, port = sock.getsockname()[:2]
    return f"http://[{host}]:{port}/" if ":" in host else f"http://{host}:{port}/"


def run(host: str = "127.0.0.1", port: int = 8000, max_upload_bytes: int = DEFAULT_MAX_UPLOAD_BYTES) -> None:
    """Serves until interrupted; prints the URL first (``sketchpose serve``)."""
    sock = bind(host, port)
    print(f"sketchpose: serving on {url_of(sock)} (Ctrl+C to stop)", flush=True)
    uvicorn.Server(config(create_app(max_upload_bytes=max_upload_bytes))).run(sockets=[sock])
