"""The FastAPI application: the JSON API under ``/api`` and the built web app at ``/``.

- ``GET  /api/health``           liveness and version
- ``GET  /api/actors/default``   the default actor (``Actor.to_json()``) and its posable chains
- ``POST /api/actors``           upload a rig file (multipart field ``file``: .bvh, .glb, .gltf;
                                 optional ``roles``: a role mapping's JSON, as ``--roles`` reads)
- ``POST /api/rigs/joints``      a rig file's joints, rest positions and the roles found, for
                                 mapping its roles by hand (multipart field ``file``)
- ``POST /api/pose``             a v1 request in, the v1 response out
- ``POST /api/export?format=``   a pose the page shows (``sketchpose-pose`` JSON) out as a
                                 ``bvh``, ``glb`` or ``json`` file in the actor's own layout
- ``POST /api/reference``        a pose to compare with (multipart ``file``: a session, a pose
                                 file, or a ``.bvh`` with ``?frame=``), as names, local
                                 rotations and positions of ``?actor=``'s joints
- ``GET  /api/demo``             the bundled drawing's request; ``/api/demo/texture.png`` its picture
- ``GET  /api/openapi.json``     the OpenAPI description

Security: the server never reads a path it is sent (``image.path`` is ignored and an actor
is ``"default"`` or the id of an upload); request bodies are capped (50 MB by default);
uploads are checked by suffix and content; errors follow :mod:`.errors`; every response
carries a Content-Security-Policy that allows only this origin (:mod:`.middleware`).
"""

from __future__ import annotations

import asyncio
import json
from collections.abc import Callable
from importlib import resources
from pathlib import Path
from typing import Annotated, Any, TypeVar

from fastapi import FastAPI, File, Form, Query, Request, UploadFile
from fastapi.responses import FileResponse, HTMLResponse, Response
from fastapi.staticfiles import StaticFiles
from starlette.concurrency import run_in_threadpool
from starlette.types import ASGIApp

from .. import __version__
from ..actor import Actor
from ..api import pose
from ..demo import DEMO_DIR
from ..request import parse_request
from . import exports
from .actors import ActorStore, actor_json, read_upload
from .detect import detect_upload
from .errors import ApiError, add_error_handlers
from .middleware import Guard
from .openapi import POSE_OPENAPI, add_pose_schemas, pose_query
from .references import read_reference
from .responses import JSONBytes, pose_body
from .rig_joints import read_rig_joints

__all__ = ["DEFAULT_MAX_UPLOAD_BYTES", "WEBAPP_DIR", "create_app"]

DEFAULT_MAX_UPLOAD_BYTES = 50 * 1024 * 1024
"""The largest request body accepted, uploads included."""

WEBAPP_DIR = Path(str(resources.files("sketchpose") / "webapp"))
"""The built web app (``web/``, built by vite into the package)."""


T = TypeVar("T")

WORK_DEADLINE_S = 30.0
"""How long a pose or an export may take before the answer is a 503; the bounds on what a
request may hold keep real ones far below it (the fuzzed slowest: 2.7 s)."""


async def _within_deadline(work: Callable[..., T], *args: Any, **kwargs: Any) -> T:
    """``work`` in the thread pool, answered with a 503 after ``WORK_DEADLINE_S``: a thread
    cannot be stopped, but the client is not kept waiting (the pool's thread finishes)."""
    try:
        return await asyncio.wait_for(run_in_threadpool(work, *args, **kwargs), WORK_DEADLINE_S)
    except asyncio.TimeoutError:  # the builtin TimeoutError only from Python 3.11
        raise ApiError(
            503,
            "TooSlow",
            "request",
            f"not done within {WORK_DEADLINE_S:g} s; the server is busy or the work too large",
        ) from None


def _require_json(request: Request) -> None:
    kind = request.headers.get("content-type", "").split(";")[0].strip().lower()
    if kind != "application/json":
        raise ApiError(
            415,
            "UnsupportedMediaType",
            "request",
            f"expected Content-Type application/json, got {kind or 'none'!r}",
        )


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
        default_response_class=JSONBytes,
    )
    add_error_handlers(app)
    actors = ActorStore(Actor.default())

    # FastAPI runs a plain `def` endpoint in its thread pool and an `async def` one on the
    # event loop. Parsing files (uploads, exports) goes to the pool; a pose, about 0.1 ms,
    # is answered on the loop, where the hop to a thread would cost more than the solve.

    @app.get("/api/health")
    async def health() -> dict[str, str]:
        return {"status": "ok", "version": __version__}

    @app.get("/api/actors/default")
    def default_actor() -> dict[str, Any]:
        return actor_json(actors.default)

    @app.post("/api/actors", status_code=201)
    def upload_actor(
        file: Annotated[UploadFile, File(description="a .bvh, .glb or .gltf rig")],
        roles: Annotated[
            str | None, Form(description='a role mapping, JSON {"joint name": "role", ...}')
        ] = None,
    ) -> dict[str, Any]:
        actor = read_upload(file.filename or "upload", file.file, roles)
        return {"id": actors.add(actor), "actor": actor_json(actor)}

    @app.post("/api/rigs/joints")
    def rig_joints(
        file: Annotated[UploadFile, File(description="a .bvh, .glb or .gltf rig")],
    ) -> dict[str, Any]:
        return read_rig_joints(file.filename or "upload", file.file).to_json()

    @app.post("/api/pose", openapi_extra=POSE_OPENAPI)
    async def pose_request(request: Request) -> Response:
        # The query is read here, not through FastAPI's parameters, whose resolution cost
        # more per request than the pose (POSE_OPENAPI describes them).
        limb_poses, view = pose_query(request.query_params)
        _require_json(request)
        req = parse_request(await request.body())
        # The solve leaves the event loop (it releases the GIL): under load /api/health and
        # the other requests' reading go on beside it, instead of queueing behind every pose.
        result = await _within_deadline(pose, actors.get(req.actor), req, view=view)
        return Response(pose_body(result, limb_poses), media_type="application/json")

    @app.post("/api/export")
    async def export_pose(
        request: Request,
        asked: Annotated[str, Query(alias="format", description="bvh, glb or json")] = "bvh",
    ) -> Response:
        fmt = exports.check_format(asked)
        _require_json(request)
        content = await _within_deadline(exports.export, actors, await request.body(), fmt)
        headers = {"Content-Disposition": f'attachment; filename="pose.{fmt}"'}
        return Response(content, media_type=exports.EXPORT_TYPES[fmt], headers=headers)

    @app.post("/api/reference")
    def reference(
        file: Annotated[UploadFile, File(description="a session or pose .json, or a .bvh clip")],
        actor: Annotated[str, Query(description="the actor whose joints a .json names")] = "default",
        frame: Annotated[int | None, Query(description="a .bvh clip's frame, from 0")] = None,
        rig_sha256: Annotated[str | None, Query(description="the SHA-256 of the rig the page poses")] = None,
    ) -> dict[str, Any]:
        return read_reference(actors, file.filename or "reference", file.file, actor, frame, rig_sha256)

    @app.post("/api/detect")
    def detect_marks(
        file: Annotated[UploadFile, File(description="a photo, or a drawing with kind=drawing")],
        kind: Annotated[str, Query(description="photo, drawing or auto")] = "photo",
        person: Annotated[int | None, Query(description="which person, 1 the largest")] = None,
    ) -> dict[str, Any]:
        return detect_upload(file.filename or "picture", file.file, kind, person)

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

    add_pose_schemas(app)
    return Guard(app, max_upload_bytes)
