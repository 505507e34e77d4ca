"""The actors the server poses: the default one and uploaded rigs, named by id (never by
path), and the JSON that describes one to the web app."""

from __future__ import annotations

import contextlib
import functools
import secrets
import shutil
import tempfile
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any, BinaryIO

from ..actor import Actor
from ..errors import BadTargetError, InputError
from ..rigs import RIG_EXTENSIONS
from ..rigs.gltf_uri import embedded_only
from ..rigs.roles import assign_roles, parse_mapping
from .errors import ApiError

__all__ = [
    "MAX_PARSES",
    "MAX_UPLOADED_ACTORS",
    "MAX_UPLOADED_BYTES",
    "PARSE_WAIT_S",
    "ActorStore",
    "actor_json",
    "footprint",
    "read_upload",
    "saved_upload",
]

MAX_UPLOADED_ACTORS = 16
"""Uploaded actors kept in memory; the oldest is dropped first."""
MAX_PARSES = 2
"""Rig files read at once: a 45 MB BVH takes about 1 GiB to parse, so twenty at once took
7.5 GiB and answered 500s; the others wait their turn."""
PARSE_WAIT_S = 30.0
"""How long an upload waits for a turn before the answer is a 503 (busy, try again)."""

_parsing = threading.BoundedSemaphore(MAX_PARSES)
MAX_UPLOADED_BYTES = 256 * 1024 * 1024
"""The memory the uploaded actors may hold together (by ``footprint``); the oldest are
dropped first. One upload (50 MB by default) always fits."""


def footprint(actor: Actor) -> int:
    """An estimate of the bytes an uploaded actor holds: its rig's clip or buffer and about
    4 kB a joint and 1 kB a glTF item (node, accessor, ...); measured with tracemalloc, a
    1000-joint BVH holds 2.2 MB and a 45 MB clip 40 MB."""
    size = 4096 * len(actor)
    if actor.binding is None:
        return size
    rig = actor.binding.rig
    size += 4096 * len(rig)
    source = rig.source
    if rig.kind == "bvh":
        return size + source.motion.nbytes
    if rig.kind == "gltf":
        items = [
            getattr(source, k) or [] for k in ("nodes", "accessors", "bufferViews", "meshes", "materials")
        ]
        uris = [x.uri or "" for x in [*(source.buffers or []), *(source.images or [])]]
        return size + len(source.binary_blob() or b"") + 1024 * sum(map(len, items)) + sum(map(len, uris))
    return size


class ActorStore:
    """The default actor and the uploaded ones, by id; safe to use from several threads."""

    def __init__(self, default: Actor) -> None:
        self.default = default
        self._uploaded: dict[str, tuple[Actor, int]] = {}  # oldest first, with its footprint
        self._bytes = 0
        self._lock = threading.Lock()

    def get(self, name: str) -> Actor:
        if name == "default":
            return self.default
        with self._lock:
            actor, _ = self._uploaded.get(name, (None, 0))
        if actor is None:
            raise ApiError(
                400,
                "UnknownActor",
                "actor",
                f"unknown actor {name!r}; use 'default' or the id POST /api/actors returned",
            )
        return actor

    def add(self, actor: Actor) -> str:
        key = f"upload-{secrets.token_hex(8)}"
        size = footprint(actor)
        with self._lock:
            while self._uploaded and (
                len(self._uploaded) >= MAX_UPLOADED_ACTORS or self._bytes + size > MAX_UPLOADED_BYTES
            ):
                oldest = next(iter(self._uploaded))  # dicts keep insertion order
                self._bytes -= self._uploaded.pop(oldest)[1]
            self._uploaded[key] = (actor, size)
            self._bytes += size
        return key


def actor_json(actor: Actor) -> dict[str, Any]:
    """``Actor.to_json()`` plus ``chains``: for each joint that can be a target, the joints
    that pose it (root first) and the joints that may carry its via marks; and
    ``marks_as``: the actor's joint for each default-actor joint, by role, so that a page
    marking the default actor's joints can pose any rig; and, for a glTF rig, ``gltf``: the
    file's node for each actor joint, ``model_from_file`` and ``unit_m``, by which the page
    poses the file's own mesh."""
    chains: dict[str, dict[str, list[str]]] = {}
    for name in actor.names:
        try:
            chain = actor.chain(name)
        except BadTargetError:  # the torso's joints: nothing above them moves them alone
            continue
        chains[name] = {"chain": chain, "via": chain[1:]}
    out = {**actor.to_json(), "chains": chains, "marks_as": _marks_as(actor)}
    binding = actor.binding
    if binding is not None and binding.rig.kind == "gltf":
        nodes = binding.rig.extra["nodes"]
        out["gltf"] = {
            "nodes": [nodes[j] for j in binding.joints],
            "model_from_file": [float(v) for v in binding.model_from_file],
            "unit_m": binding.unit_m,
        }
    return out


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


_SIGNATURES = {
    ".bvh": (lambda head: head.lstrip()[:9].upper() == b"HIERARCHY", "a BVH file starts with HIERARCHY"),
    ".glb": (lambda head: head[:4] == b"glTF", "a GLB file starts with the bytes 'glTF'"),
    ".gltf": (lambda head: head.lstrip()[:1] == b"{", "a glTF file is a JSON object"),
}


def _check_rig(name: str, head: bytes) -> str:
    """The upload's suffix, after checking that the content looks like that format."""
    suffix = Path(name).suffix.lower()
    if suffix not in RIG_EXTENSIONS:
        expected = ", ".join(RIG_EXTENSIONS)
        raise ApiError(
            415, "UnsupportedMediaType", "file", f"{name!r} is not a rig file; expected one of {expected}"
        )
    looks_right, signature = _SIGNATURES[suffix]
    if not looks_right(head):
        raise ApiError(
            415, "UnsupportedMediaType", "file", f"{name!r} is not a valid {suffix} file ({signature})"
        )
    return suffix


@contextlib.contextmanager
def saved_upload(name: str, file: BinaryIO) -> Iterator[Path]:
    """An uploaded rig file called ``name`` (its name on the user's machine), checked and
    written to a private temporary file for the readers, which is removed afterwards. An
    ``InputError`` inside is the client's, with the temporary path replaced by ``name``;
    a role mapping's keeps its field (``roles``), any other names ``file``."""
    name = Path(name).name
    head = file.read(64)
    suffix = _check_rig(name, head)
    if not _parsing.acquire(timeout=PARSE_WAIT_S):
        raise ApiError(
            503, "Busy", "file", f"{name}: the server is reading {MAX_PARSES} rigs already; try again shortly"
        )
    try:
        with _private_copy(name, head, suffix, file) as path:
            yield path
    finally:
        _parsing.release()


@contextlib.contextmanager
def _private_copy(name: str, head: bytes, suffix: str, file: BinaryIO) -> Iterator[Path]:
    """``file`` (its first bytes ``head`` already read) in a private temporary folder."""
    folder = Path(tempfile.mkdtemp(prefix="sketchpose-upload-"))  # mode 0700: private
    try:
        path = folder / f"rig{suffix}"
        with path.open("wb") as out:
            out.write(head)
            shutil.copyfileobj(file, out)
        try:
            yield path
        except ApiError:
            raise
        except InputError as e:
            # The problem may name the private temp file; the user knows it by its name.
            problem = e.problem.replace(str(path), name)
            field = "roles" if e.field == "roles" else "file"
            raise ApiError(400, type(e).__name__, field, problem) from None
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def read_upload(name: str, file: BinaryIO, roles: str | None = None) -> Actor:
    """The actor of an uploaded rig file called ``name``, with the role mapping ``roles``
    (the JSON text ``--roles`` reads from a file) when one is sent."""
    with saved_upload(name, file) as path:
        mapping = None if roles is None else parse_mapping(roles)
        actor = Actor.load(str(path), roles=mapping)
        if actor.binding is not None and actor.binding.rig.kind == "gltf":
            # Loading read no reference; exporting would follow them (see rigs/gltf_uri.py).
            embedded_only(actor.binding.rig.source, str(path))
        return actor
