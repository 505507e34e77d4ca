"""``sketchpose serve``: the app on uvicorn, on a socket bound here."""

from __future__ import annotations

import socket

import uvicorn

from .routes import DEFAULT_MAX_UPLOAD_BYTES, create_app

__all__ = ["bind", "run", "url_of"]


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
    config = uvicorn.Config(
        create_app(max_upload_bytes=max_upload_bytes), log_level="warning", lifespan="off"
    )
    uvicorn.Server(config).run(sockets=[sock])
