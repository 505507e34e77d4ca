"""The local web server: the built web app and a JSON API over request/response v1.

``sketchpose serve`` runs :func:`create_app` on uvicorn. The API:

- ``GET  /api/health``           liveness and version
- ``GET  /api/actors/default``   the default actor (``Actor.to_json()``) and its posable chains
- ``POST /api/actors``           upload a rig file (multipart field ``file``: .bvh, .glb, .gltf)
- ``POST /api/pose``             a v1 request in, the v1 response out
- ``POST /api/export?format=``   a pose the page shows (``sketchpose-pose`` JSON) out as a
                                 ``bvh``, ``glb`` or ``json`` file in the actor's own layout
- ``GET  /api/demo``             the bundled drawing's request; ``/api/demo/texture.png`` its picture
- ``GET  /api/openapi.json``     the OpenAPI description

Security: the server never reads a path it is sent (``image.path`` is ignored and an actor
is ``"default"`` or the id of an upload); request bodies are capped (50 MB by default);
uploads are checked by suffix and content; every error is ``{"error": {"type", "message"}}``
with a 4xx status for bad input; every response carries a Content-Security-Policy that
allows only this origin, and nothing is loaded from elsewhere.
"""

from __future__ import annotations

import contextlib
import functools
import json
import logging
import re
import secrets
import shutil
import socket
import subprocess
import sys
import tempfile
import threading
from collections.abc import Iterator
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import uvicorn
from fastapi import FastAPI, File, Query, Request, UploadFile
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, HTMLResponse, JSONResponse, Response
from fastapi.routing import APIRoute
from fastapi.staticfiles import StaticFiles
from starlette.concurrency import run_in_threadpool
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.routing import BaseRoute, Match
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from . import __version__
from .actor import Actor
from .api import pose
from .demo import DEMO_DIR
from .request import PoseRequest, parse_request
from .result import PoseResult
from .rigs.export import FORMATS, Posed, export_bvh, export_pose_json
from .rigs.roles import assign_roles

__all__ = [
    "DEFAULT_MAX_UPLOAD_BYTES",
    "RIG_SUFFIXES",
    "WEBAPP_DIR",
    "ApiError",
    "create_app",
    "serve_in_thread",
]

log = logging.getLogger("sketchpose.server")

DEFAULT_MAX_UPLOAD_BYTES = 50 * 1024 * 1024
"""The largest request body accepted, uploads included."""

RIG_SUFFIXES = (".bvh", ".glb", ".gltf")
"""Rig files ``POST /api/actors`` accepts (``Actor.load`` reads them once the rigs land)."""

MAX_UPLOADED_ACTORS = 16
"""Uploaded actors kept in memory; the oldest is dropped first."""

WEBAPP_DIR = Path(str(resources.files("sketchpose") / "webapp"))
"""The built web app (``web/``, built by vite into the package)."""

CONTENT_SECURITY_POLICY = (
    "default-src 'self'; script-src 'self'; style-src 'self'; img-src 'self' data: blob:; "
    "connect-src 'self'; font-src 'self'; object-src 'none'; base-uri 'none'; "
    "form-action 'self'; frame-ancestors 'none'"
)


class ApiError(Exception):
    """A request the API refuses: ``status`` (4xx), ``type`` and a one-line ``message``."""

    def __init__(self, status: int, type_: str, message: str, field: str | None = None) -> None:
        super().__init__(message)
        self.status, self.type, self.message, self.field = status, type_, message, field


def _error(status: int, type_: str, message: str, field: str | None = None) -> JSONResponse:
    body: dict[str, Any] = {"type": type_, "message": message}
    if field is not None:
        body["field"] = field
    return JSONResponse({"error": body}, status_code=status)


def _one_line(text: str) -> str:
    return " ".join(text.split())


class _Limits:
    """ASGI middleware: caps the request body (by Content-Length and while streaming) and
    adds the security headers to every response."""

    def __init__(self, app: ASGIApp, max_bytes: int) -> None:
        self.app, self.max_bytes = app, max_bytes

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return

        async def send_with_headers(message: Message) -> None:
            if message["type"] == "http.response.start":
                headers = list(message.get("headers", []))
                headers += [
                    (b"content-security-policy", CONTENT_SECURITY_POLICY.encode()),
                    (b"x-content-type-options", b"nosniff"),
                    (b"referrer-policy", b"no-referrer"),
                ]
                message = {**message, "headers": headers}
            await send(message)

        message = f"request: the body is larger than the {self.max_bytes / 2**20:g} MiB limit"
        length = dict(scope.get("headers", [])).get(b"content-length")
        if length is not None and length.isdigit() and int(length) > self.max_bytes:
            await _error(413, "PayloadTooLarge", message)(scope, receive, send_with_headers)
            return

        seen = 0

        async def counting_receive() -> Message:
            nonlocal seen
            received = await receive()
            if received["type"] == "http.request":
                seen += len(received.get("body", b""))
                if seen > self.max_bytes:
                    raise ApiError(413, "PayloadTooLarge", message)
            return received

        await self.app(scope, counting_receive, send_with_headers)


@dataclass
class _Actors:
    """The default actor and the uploaded ones, by id (never by path)."""

    default: Actor
    uploaded: dict[str, Actor]
    lock: threading.Lock

    def get(self, name: str) -> Actor:
        if name == "default":
            return self.default
        with self.lock:
            actor = self.uploaded.get(name)
        if actor is None:
            raise ApiError(
                400,
                "UnknownActor",
                f"actor: unknown actor {name!r}; use 'default' or the id POST /api/actors returned",
                "actor",
            )
        return actor

    def add(self, actor: Actor) -> str:
        key = f"upload-{secrets.token_hex(8)}"
        with self.lock:
            while len(self.uploaded) >= MAX_UPLOADED_ACTORS:
                self.uploaded.pop(next(iter(self.uploaded)))
            self.uploaded[key] = actor
        return key


def _actor_json(actor: Actor) -> dict[str, Any]:
    """``Actor.to_json()`` plus ``chains``: for each joint that can be a target, the joints
    that pose it (root first) and the joints that may carry its via marks; and
    ``marks_as``: the actor's joint for each default-actor joint, by role, so that a page
    marking the default actor's joints can pose any rig."""
    chains: dict[str, dict[str, list[str]]] = {}
    for name in actor.names:
        try:
            chain = actor.chain(name)
        except ValueError:
            continue
        chains[name] = {"chain": chain, "via": chain[1:]}
    return {**actor.to_json(), "chains": chains, "marks_as": _marks_as(actor)}


def _marks_as(actor: Actor) -> dict[str, str]:
    if actor.binding is None:
        return {name: name for name in actor.names}
    # Roles several joints share (spine, neck) go to the one nearest the root: the neck
    # mark is where the neck meets the chest. Actor joints are listed parents first.
    by_role: dict[str, str] = {}
    for name in actor.names:
        role = actor.binding.roles.get(name)
        if role is not None:
            by_role.setdefault(role, name)
    return {name: by_role[role] for name, role in _default_roles().items() if role in by_role}


@functools.cache
def _default_roles() -> dict[str, str]:
    """The default actor's joint names with their roles."""
    default = Actor.default()
    roles = assign_roles(default.names, default.parents)
    return {default.names[i]: role for i, role in sorted(roles.items())}


def _check_rig(name: str, head: bytes) -> str:
    """The upload's suffix, after checking that the content looks like that format."""
    suffix = Path(name).suffix.lower()
    if suffix not in RIG_SUFFIXES:
        raise ApiError(
            415,
            "UnsupportedMediaType",
            f"file: {name!r} is not a rig file; expected one of {', '.join(RIG_SUFFIXES)}",
            "file",
        )
    text = head.lstrip()
    looks_right = {
        ".bvh": text[:9].upper() == b"HIERARCHY",
        ".glb": head[:4] == b"glTF",
        ".gltf": text[:1] == b"{",
    }[suffix]
    if not looks_right:
        expected = {
            ".bvh": "a BVH file starts with HIERARCHY",
            ".glb": "a GLB file starts with the bytes 'glTF'",
            ".gltf": "a glTF file is a JSON object",
        }[suffix]
        raise ApiError(
            415, "UnsupportedMediaType", f"file: {name!r} is not a valid {suffix} file ({expected})", "file"
        )
    return suffix


def _pose_json(result: PoseResult, limb_poses: bool) -> dict[str, Any]:
    body = result.to_json()
    if limb_poses:
        # Outside v1: each limb solution's chain rotations, so a client can combine limb
        # choices that no full-body solution holds. Index [limb][rank - 1][joint].
        body["limb_poses"] = [
            [
                {joint: q.tolist() for joint, q in zip(limb.chain[:-1], s.local_rotations, strict=True)}
                for s in limb.solutions
            ]
            for limb in result.limbs
        ]
    return body


# /api/pose reads its body itself (so errors follow request v1); the OpenAPI description
# still shows the request's JSON schema.
_REQUEST_SCHEMA = PoseRequest.model_json_schema(ref_template="#/components/schemas/{model}")
_REQUEST_DEFS = _REQUEST_SCHEMA.pop("$defs", {})
_REQUEST_DEFS["PoseRequest"] = _REQUEST_SCHEMA
_REQUEST_BODY = {
    "required": True,
    "content": {"application/json": {"schema": {"$ref": "#/components/schemas/PoseRequest"}}},
}


_EXPORT_TYPES = {"bvh": "text/plain; charset=utf-8", "glb": "model/gltf-binary", "json": "application/json"}


def _number_list(value: Any, length: int, field: str) -> list[float]:
    ok = (
        isinstance(value, list)
        and len(value) == length
        and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
    )
    if not ok or not np.all(np.isfinite(value)):
        raise ApiError(
            400, "InvalidPose", f"{field}: expected {length} finite numbers, got {value!r:.60}", field
        )
    return [float(v) for v in value]


def _posed(actor: Actor, body: Any) -> Posed:
    """The pose of a ``sketchpose-pose`` document (the web page's "Export pose": every
    joint's ``local_rotation``, the root's ``world_rotation`` and ``position``), checked."""
    if not isinstance(body, dict) or body.get("format") != "sketchpose-pose" or body.get("version") != 1:
        raise ApiError(
            400, "InvalidPose", "request: expected a sketchpose-pose document (format, version 1, joints)"
        )
    joints = body.get("joints")
    if not isinstance(joints, dict):
        raise ApiError(400, "InvalidPose", "joints: expected an object of joint poses", "joints")
    rotations = []
    for i, name in enumerate(actor.names):
        joint = joints.get(name)
        if not isinstance(joint, dict):
            raise ApiError(
                400,
                "InvalidPose",
                f"joints.{name}: missing; the pose needs every joint of the actor",
                f"joints.{name}",
            )
        key = "world_rotation" if i == 0 else "local_rotation"
        q = np.array(_number_list(joint.get(key), 4, f"joints.{name}.{key}"))
        if np.linalg.norm(q) < 1e-6:
            raise ApiError(
                400, "InvalidPose", f"joints.{name}.{key}: a rotation cannot be zero", f"joints.{name}.{key}"
            )
        rotations.append(q / np.linalg.norm(q))
    root = actor.names[0]
    position = _number_list(joints[root].get("position"), 3, f"joints.{root}.position")
    return Posed(np.array(rotations), np.array(position))


def _require_json(request: Request) -> None:
    kind = request.headers.get("content-type", "").split(";")[0].strip().lower()
    if kind != "application/json":
        raise ApiError(
            415,
            "UnsupportedMediaType",
            f"request: expected Content-Type application/json, got {kind or 'none'!r}",
        )


def _method_only_differs(route: BaseRoute, request: Request) -> bool:
    return isinstance(route, APIRoute) and route.matches(request.scope)[0] == Match.PARTIAL


def create_app(
    *, max_upload_bytes: int = DEFAULT_MAX_UPLOAD_BYTES, webapp_dir: Path | None = None
) -> ASGIApp:
    """The ASGI application: the API under ``/api`` and the web app at ``/``."""
    app = FastAPI(
        title="sketchpose",
        version=__version__,
        description="Pose a rigged 3D character from marks on a 2D picture (request/response v1).",
        openapi_url="/api/openapi.json",
        docs_url=None,  # the interactive docs load scripts from a CDN; the JSON description stays
        redoc_url=None,
    )
    actors = _Actors(Actor.default(), {}, threading.Lock())

    @app.exception_handler(ApiError)
    async def _api_error(_: Request, e: ApiError) -> JSONResponse:
        return _error(e.status, e.type, e.message, e.field)

    @app.exception_handler(ValueError)
    async def _value_error(_: Request, e: ValueError) -> JSONResponse:
        # Every input error of the package is a ValueError subclass with a one-line message.
        field = getattr(e, "field", None)
        return _error(400, type(e).__name__, _one_line(str(e)) or type(e).__name__, field)

    @app.exception_handler(RequestValidationError)
    async def _validation(_: Request, e: RequestValidationError) -> JSONResponse:
        first = e.errors()[0] if e.errors() else {"loc": ["request"], "msg": "invalid request"}
        field = ".".join(str(p) for p in first.get("loc", ()) if p not in ("body", "query"))
        return _error(422, "ValidationError", f"{field or 'request'}: {first.get('msg', 'invalid')}", field)

    @app.exception_handler(StarletteHTTPException)
    async def _http(request: Request, e: StarletteHTTPException) -> JSONResponse:
        status = e.status_code
        if status == 404 and any(_method_only_differs(r, request) for r in app.routes):
            status = 405  # the web app's mount at / would otherwise answer 404 for GET /api/pose
        kind = {404: "NotFound", 405: "MethodNotAllowed"}.get(status, "HTTPError")
        path = request.url.path
        message = {404: f"{path}: no such page or endpoint", 405: f"{path}: {request.method} is not allowed"}
        return _error(status, kind, message.get(status, _one_line(str(e.detail))))

    @app.exception_handler(Exception)
    async def _internal(_: Request, e: Exception) -> JSONResponse:
        log.exception("internal error")
        return _error(500, "InternalError", "the server failed on this request; see its log")

    @app.get("/api/health")
    def health() -> dict[str, str]:
        return {"status": "ok", "version": __version__}

    @app.get("/api/actors/default")
    def default_actor() -> dict[str, Any]:
        return _actor_json(actors.default)

    @app.post("/api/actors", status_code=201)
    def upload_actor(
        file: Annotated[UploadFile, File(description="a .bvh, .glb or .gltf rig")],
    ) -> dict[str, Any]:
        name = Path(file.filename or "upload").name
        head = file.file.read(64)
        suffix = _check_rig(name, head)
        folder = Path(tempfile.mkdtemp(prefix="sketchpose-upload-"))  # mode 0700: private
        try:
            path = folder / f"rig{suffix}"
            with path.open("wb") as out:
                out.write(head)
                shutil.copyfileobj(file.file, out)
            try:
                actor = Actor.load(str(path))
            except ValueError as e:
                # The message may name the private temp file; the user knows it by its name.
                message = _one_line(str(e)).replace(str(path), name)
                raise ApiError(400, type(e).__name__, message, "file") from None
        finally:
            shutil.rmtree(folder, ignore_errors=True)
        key = actors.add(actor)
        return {"id": key, "actor": _actor_json(actor)}

    @app.post("/api/pose", openapi_extra={"requestBody": _REQUEST_BODY})
    async def pose_request(
        request: Request,
        limb_poses: Annotated[
            bool, Query(description="also return each limb solution's chain rotations (outside v1)")
        ] = False,
        view: Annotated[
            int, Query(ge=0, description="0: the chosen orientation; 1: its (depth-mirrored) alternative")
        ] = 0,
    ) -> Response:
        _require_json(request)
        req = parse_request(await request.body())
        actor = actors.get(req.actor)
        # The solve releases the GIL; run it off the event loop.
        result = await run_in_threadpool(lambda: pose(actor, req, view=view))
        return JSONResponse(_pose_json(result, limb_poses))

    @app.post("/api/export")
    async def export_pose(
        request: Request,
        asked: Annotated[str, Query(alias="format", description="bvh, glb or json")] = "bvh",
    ) -> Response:
        fmt = asked.lower()
        if fmt not in FORMATS:
            raise ApiError(
                400,
                "UnknownFormat",
                f"format: unknown format {asked!r}; expected {', '.join(FORMATS)}",
                "format",
            )
        _require_json(request)
        try:
            body = json.loads(await request.body())
        except (ValueError, UnicodeDecodeError) as e:
            raise ApiError(400, "InvalidJson", f"request: not JSON ({_one_line(str(e))})") from None
        name = body.get("actor", "default") if isinstance(body, dict) else "default"
        if not isinstance(name, str):
            raise ApiError(400, "InvalidPose", f"actor: expected an actor id, got {name!r:.60}", "actor")
        actor = actors.get(name)
        posed = _posed(actor, body)
        if fmt == "bvh":
            content: bytes | str = export_bvh(actor, posed)
        elif fmt == "glb":
            from .rigs.gltf import export_glb

            content = export_glb(actor, posed)
        else:
            content = json.dumps(export_pose_json(actor, posed), indent=2, allow_nan=False) + "\n"
        headers = {"Content-Disposition": f'attachment; filename="pose.{fmt}"'}
        return Response(content, media_type=_EXPORT_TYPES[fmt], headers=headers)

    @app.get("/api/demo")
    def demo() -> dict[str, Any]:
        request = json.loads((DEMO_DIR / "request.json").read_text())
        return {"request": request, "image": "/api/demo/texture.png"}

    @app.get("/api/demo/texture.png", response_class=FileResponse)
    def demo_texture() -> FileResponse:
        return FileResponse(DEMO_DIR / "texture.png", media_type="image/png")

    static = webapp_dir or WEBAPP_DIR
    if (static / "index.html").is_file():
        app.mount("/", StaticFiles(directory=static, html=True), name="webapp")
    else:

        @app.get("/", response_class=HTMLResponse, include_in_schema=False)
        def not_built() -> str:
            return (
                "<!doctype html><title>sketchpose</title><p>The web app is not built into this "
                "package. Run <code>make install</code> in the source tree; the API is under /api.</p>"
            )

    plain_openapi = app.openapi

    def openapi() -> dict[str, Any]:
        schema = plain_openapi()  # cached by FastAPI; adding the request's models is idempotent
        schema["components"].setdefault("schemas", {}).update(_REQUEST_DEFS)
        return schema

    app.openapi = openapi  # type: ignore[method-assign]
    return _Limits(app, max_upload_bytes)


@contextlib.contextmanager
def serve_in_thread(app: ASGIApp | None = None, host: str = "127.0.0.1", port: int = 0) -> Iterator[str]:
    """Runs ``app`` on uvicorn in a background thread; yields its URL (port 0: any free port)."""
    sock = bind(host, port)
    server = uvicorn.Server(uvicorn.Config(app or create_app(), log_level="warning", lifespan="off"))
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
    proc = subprocess.Popen(
        [sys.executable, "-m", "sketchpose", "serve", "--port", "0"], stdout=subprocess.PIPE, text=True
    )
    try:
        assert proc.stdout is not None
        line = proc.stdout.readline()
        match = re.search(r"http://127\.0\.0\.1:\d+/", line)
        if not match:
            raise RuntimeError(f"sketchpose serve printed {line!r}")
        yield match.group(0)
    finally:
        proc.terminate()
        proc.wait(timeout=30)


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
