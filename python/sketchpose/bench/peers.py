"""``sketchpose bench peers``: the paper's arm tasks through widely used IK libraries (the
optional ``bench`` extra: ikpy, pybullet; and Blender's IK through ``bpy``, installed apart)
beside sketchpose's own methods, in the same run.

The libraries solve to points, not rays, so they get the ray's point nearest the effector
at the start (the closest-point method's target). Their arm is the same: the shoulder's
ball joint as three revolute joints about its frame's x, y, z (ikpy and pybullet have no
ball joint), the elbow hinge with its range. Their limits are boxes on those angles, not
our cones, so only time per solve and success (the effector within the same threshold of
the ray, by our forward kinematics of their angles) are compared. Times include each
library's Python call; ours are given both inside Rust and as the Python call.

Blender's arm is an armature of two connected bones, the upper arm (a ball joint: its twist
limited as ours, about the bone; its swing free, as Blender's swing limit is an ellipse about
the bone's rest direction and ours is a cone about a tilted axis) and the forearm (the hinge:
locked to the bone's x axis, which is the hinge axis, within its range), with an IK
constraint towards an empty. ``bpy`` is about 1 GB and for Python 3.11 only, so it is not in
the ``bench`` extra.
"""

from __future__ import annotations

import importlib.util
import math
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from tqdm import tqdm

from .. import _native
from ..actor import Actor
from ..atomic import write_atomic, write_json_atomic
from ..errors import InputError
from ..request import METHODS
from .experiments import Experiment, make_experiments, qmul, rotate
from .paper import MAX_ITERATIONS, TOLERANCE

if TYPE_CHECKING:
    from .._native import _ChainProblem

PEERS = ("ikpy", "pybullet", "blender")
PEER_MODULES = {"ikpy": "ikpy", "pybullet": "pybullet", "blender": "bpy"}
INSTALL = {
    "ikpy": "pip install 'sketchpose[bench]'",
    "pybullet": "pip install 'sketchpose[bench]'",
    "blender": "pip install bpy: Blender as a Python module, about 1 GB, Python 3.11 only",
}
PYBULLET_DAMPING = 0.01
"""pybullet's jointDamping for the tuned call (its default call misses most targets)."""


def _euler_xyz(q: np.ndarray) -> np.ndarray:
    """Angles (a, b, c) with q = Rx(a) Ry(b) Rz(c), ``[x, y, z, w]``."""
    x, y, z, w = q
    m = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )
    b = math.asin(max(-1.0, min(1.0, m[0, 2])))
    return np.array([math.atan2(-m[1, 2], m[2, 2]), b, math.atan2(-m[0, 1], m[0, 0])])


def _axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    return np.array([*(np.asarray(axis) * math.sin(angle / 2)), math.cos(angle / 2)])


class ArmTask:
    """One arm experiment in the libraries' terms: the chain's base frame, its offsets, the
    start angles and the target point, all in the base frame."""

    def __init__(self, actor: Actor, e: Experiment) -> None:
        arm, fore = e.chain
        positions, rotations = actor.forward(e.start, e.root_rotation, e.root_translation)
        parent = actor.parents[arm]
        self.base_p, self.base_q = positions[arm], rotations[parent]
        inv = self.base_q * np.array([-1, -1, -1, 1])
        self.fore_offset = np.asarray(actor.joints[fore]["offset"])
        self.hand_offset = np.asarray(actor.joints[e.effector]["offset"])
        self.twist_range = tuple(actor.joints[arm]["limit"].get("twist", (-math.pi, math.pi)))
        limit = actor.joints[fore]["limit"]
        self.hinge_axis, self.hinge_range = np.asarray(limit["axis"]), tuple(limit["range"])
        self.start = [*_euler_xyz(e.start[arm]), self._hinge_angle(e.start[fore])]
        self.length = float(np.linalg.norm(self.fore_offset) + np.linalg.norm(self.hand_offset))
        ray = _ray(e)
        world_target = ray[0] + ray[1] * np.dot(positions[e.effector] - ray[0], ray[1])
        self.ray = ray
        self.target = rotate(inv, world_target - self.base_p)

    def _hinge_angle(self, q: np.ndarray) -> float:
        return 2 * math.atan2(float(np.dot(q[:3], self.hinge_axis)), float(q[3]))

    def effector_world(self, angles: np.ndarray) -> np.ndarray:
        a, b, c, elbow = angles
        shoulder = qmul(
            qmul(_axis_angle(np.array([1.0, 0, 0]), a), _axis_angle(np.array([0, 1.0, 0]), b)),
            _axis_angle(np.array([0, 0, 1.0]), c),
        )
        hand = rotate(
            shoulder, self.fore_offset + rotate(_axis_angle(self.hinge_axis, elbow), self.hand_offset)
        )
        return self.base_p + rotate(self.base_q, hand)

    def success(self, angles: np.ndarray) -> bool:
        p = self.effector_world(angles)
        o, d = self.ray
        return bool(np.linalg.norm((p - o) - d * np.dot(p - o, d)) < TOLERANCE * self.length)


def _ray(e: Experiment) -> tuple[np.ndarray, np.ndarray]:
    from .experiments import PRINCIPAL_PX

    u, v = e.pixel[0] - PRINCIPAL_PX[0], PRINCIPAL_PX[1] - e.pixel[1]
    if e.camera == "weak-perspective":
        return np.array([u / e.intrinsic, v / e.intrinsic, 0.0]), np.array([0.0, 0.0, -1.0])
    d = np.array([u / e.intrinsic, v / e.intrinsic, -1.0])
    return np.zeros(3), d / np.linalg.norm(d)


def _ikpy_solver(task: ArmTask) -> Callable[[], np.ndarray]:
    from ikpy.chain import Chain
    from ikpy.link import OriginLink, URDFLink

    zero = np.zeros(3)
    limit = (-math.pi, math.pi)
    links = [
        OriginLink(),
        URDFLink("arm_x", zero, zero, rotation=np.array([1.0, 0, 0]), bounds=limit),
        URDFLink("arm_y", zero, zero, rotation=np.array([0, 1.0, 0]), bounds=limit),
        URDFLink("arm_z", zero, zero, rotation=np.array([0, 0, 1.0]), bounds=limit),
        URDFLink("elbow", task.fore_offset, zero, rotation=task.hinge_axis, bounds=task.hinge_range),
        URDFLink("hand", task.hand_offset, zero, joint_type="fixed"),
    ]
    chain = Chain(links, active_links_mask=[False, True, True, True, True, False])
    initial = np.array([0.0, *task.start, 0.0])
    return lambda: chain.inverse_kinematics(task.target, initial_position=initial)[1:5]


_URDF = """<?xml version="1.0"?>
<robot name="arm">
{links}
  <joint name="ax" type="revolute"><parent link="base"/><child link="lx"/><axis xyz="1 0 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="1" velocity="1"/></joint>
  <joint name="ay" type="revolute"><parent link="lx"/><child link="ly"/><axis xyz="0 1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="1" velocity="1"/></joint>
  <joint name="az" type="revolute"><parent link="ly"/><child link="lz"/><axis xyz="0 0 1"/>
    <limit lower="-3.1416" upper="3.1416" effort="1" velocity="1"/></joint>
  <joint name="elbow" type="revolute"><parent link="lz"/><child link="fore"/><origin xyz="{fore}"/>
    <axis xyz="{axis}"/><limit lower="{lo}" upper="{hi}" effort="1" velocity="1"/></joint>
  <joint name="wrist" type="fixed"><parent link="fore"/><child link="hand"/><origin xyz="{hand}"/></joint>
</robot>
"""


# Inertia only to keep pybullet's URDF importer quiet: the base is fixed and IK ignores it.
_LINKS = "\n".join(
    f'  <link name="{n}"><inertial><mass value="1"/>'
    '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>'
    for n in ("base", "lx", "ly", "lz", "fore", "hand")
)


def _pybullet_solver(task: ArmTask, client: int, folder: Path, tuned: bool) -> Callable[[], np.ndarray]:
    import pybullet as pb

    path = folder / "arm.urdf"
    xyz = lambda v: " ".join(f"{x:.9g}" for x in v)  # noqa: E731
    path.write_text(
        _URDF.format(
            links=_LINKS,
            fore=xyz(task.fore_offset),
            hand=xyz(task.hand_offset),
            axis=xyz(task.hinge_axis),
            lo=task.hinge_range[0],
            hi=task.hinge_range[1],
        )
    )
    body = pb.loadURDF(str(path), [0, 0, 0], [0, 0, 0, 1], useFixedBase=True, physicsClientId=client)
    lower = [-math.pi] * 3 + [task.hinge_range[0]]
    upper = [math.pi] * 3 + [task.hinge_range[1]]

    def solve() -> np.ndarray:
        for i, a in enumerate(task.start):
            pb.resetJointState(body, i, a, physicsClientId=client)
        if tuned:
            angles = pb.calculateInverseKinematics(
                body,
                4,
                list(task.target),
                jointDamping=[PYBULLET_DAMPING] * 4,
                maxNumIterations=MAX_ITERATIONS,
                residualThreshold=TOLERANCE * task.length * 0.1,
                physicsClientId=client,
            )
            # Its null-space variant (limits given) leaves a straight arm straight; the
            # plain call and a clamp to the limits afterwards reach far more targets.
            angles = np.clip(angles[:4], lower, upper)
        else:
            angles = pb.calculateInverseKinematics(body, 4, list(task.target), physicsClientId=client)
        return np.array(angles[:4])

    return solve


def _bone_rest(along: np.ndarray, x: np.ndarray) -> np.ndarray:
    """A Blender bone's rest rotation in the base frame (columns x, y, z): y along the bone,
    x the given axis made perpendicular to it."""
    y = along / np.linalg.norm(along)
    x = x - y * np.dot(x, y)
    x = x / np.linalg.norm(x)
    return np.column_stack([x, y, np.cross(x, y)])


def _blender_range(lo: float, hi: float) -> tuple[float, float]:
    # Blender's IK limits hold the rest pose: its minimum is in [-pi, 0], its maximum in [0, pi].
    return max(-math.pi, min(0.0, lo)), min(math.pi, max(0.0, hi))


def _quat_from_matrix(m: np.ndarray) -> np.ndarray:
    from mathutils import Matrix

    w, x, y, z = Matrix(m.tolist()).to_quaternion()
    return np.array([x, y, z, w])


def blender_reset() -> None:
    """Blender's empty factory state: no scene objects, no preferences, no add-ons."""
    import bpy

    bpy.ops.wm.read_factory_settings(use_empty=True)


def _blender_solver(task: ArmTask) -> Callable[[], np.ndarray]:
    """Blender's IK on an armature built for the task in the base frame: bones "upper"
    (shoulder to elbow) and "fore" (elbow to hand), an IK constraint on "fore" towards the
    empty "target". The previous task's objects are removed first."""
    import bpy

    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o)
    for a in list(bpy.data.armatures):
        bpy.data.armatures.remove(a)
    if abs(np.dot(task.hinge_axis, task.hand_offset)) > 1e-9 * np.linalg.norm(task.hand_offset):
        raise ValueError("blender: the elbow's hinge axis must be perpendicular to the forearm")
    rig = bpy.data.objects.new("arm", bpy.data.armatures.new("arm"))
    target = bpy.data.objects.new("target", None)
    bpy.context.scene.collection.objects.link(rig)
    bpy.context.scene.collection.objects.link(target)
    bpy.context.view_layer.objects.active = rig
    bpy.ops.object.mode_set(mode="EDIT")
    parent = None
    for name, head, offset in (
        ("upper", np.zeros(3), task.fore_offset),
        ("fore", task.fore_offset, task.hand_offset),
    ):
        bone = rig.data.edit_bones.new(name)
        bone.head, bone.tail = head, head + offset
        # The roll puts the bone's x on the hinge axis, so the forearm's hinge is its x.
        bone.align_roll(_bone_rest(offset, task.hinge_axis)[:, 2])
        bone.parent, bone.use_connect = parent, parent is not None
        parent = bone
    bpy.ops.object.mode_set(mode="OBJECT")
    upper, fore = rig.pose.bones["upper"], rig.pose.bones["fore"]
    upper_rest = np.array(rig.data.bones["upper"].matrix_local)[:3, :3]
    fore_rest = np.array(rig.data.bones["fore"].matrix_local)[:3, :3]
    upper.use_ik_limit_y = True
    upper.ik_min_y, upper.ik_max_y = _blender_range(*task.twist_range)
    fore.lock_ik_y = fore.lock_ik_z = True
    fore.use_ik_limit_x = True
    fore.ik_min_x, fore.ik_max_x = _blender_range(*task.hinge_range)
    ik = fore.constraints.new("IK")
    ik.target, ik.chain_count, ik.iterations = target, 2, MAX_ITERATIONS
    # The start pose: a joint rotation S in the base frame is R S R^T in a bone of rest R.
    a, b, c, elbow = task.start
    shoulder = qmul(
        qmul(_axis_angle(np.eye(3)[0], a), _axis_angle(np.eye(3)[1], b)), _axis_angle(np.eye(3)[2], c)
    )
    x, y, z, w = _quat_from_matrix(upper_rest.T @ _matrix(shoulder) @ upper_rest)
    upper.rotation_quaternion = (w, x, y, z)
    fore.rotation_quaternion = (math.cos(elbow / 2), math.sin(elbow / 2), 0.0, 0.0)

    def solve() -> np.ndarray:
        target.location = task.target
        bpy.context.view_layer.update()
        # Back to joint rotations: the shoulder M R^T, the elbow the rest relative to it.
        s = np.array(upper.matrix)[:3, :3] @ upper_rest.T
        h = s.T @ np.array(fore.matrix)[:3, :3] @ fore_rest.T
        return np.array([*_euler_xyz(_quat_from_matrix(s)), task._hinge_angle(_quat_from_matrix(h))])

    return solve


def _matrix(q: np.ndarray) -> np.ndarray:
    return np.column_stack([rotate(q, e) for e in np.eye(3)])


def _timed(solve: Callable[[], Any], repeats: int = 3) -> tuple[Any, float]:
    times, out = [], None
    for _ in range(repeats):
        t = time.perf_counter()
        out = solve()
        times.append((time.perf_counter() - t) * 1e6)
    return out, float(np.median(times))


def _ours(actor: Actor, problem: _ChainProblem, method: str, repeats: int = 3) -> dict[str, Any]:
    """One of our methods on one task: the solve's time inside Rust (median of ``repeats``)
    and, as the libraries are timed, the Python call that makes one solve (median of
    ``repeats`` calls); the binding's overhead is a call's time less its solve's."""
    r = _native.solve_chain(actor.skeleton, problem, method=method, repeats=repeats)
    calls, overheads = [], []
    for _ in range(repeats):
        t = time.perf_counter()
        one = _native.solve_chain(actor.skeleton, problem, method=method)
        calls.append((time.perf_counter() - t) * 1e6)
        overheads.append(calls[-1] - one["time_us"])
    return {
        "converged": r["converged"],
        "time_us": r["time_us"],
        "call_us": float(np.median(calls)),
        "overhead_us": float(np.median(overheads)),
    }


def run_peers(
    out: Path,
    experiments: int = 100,
    seed: int = 0,
    progress: bool = True,
    log: Callable[[str], None] = print,
) -> dict[str, Any]:
    """Writes peers.md and peers.json into ``out``; returns the summary. Libraries that are
    not installed are skipped with a message."""
    if experiments < 1:
        raise InputError("--experiments", f"must be at least 1, got {experiments}")
    available = [p for p in PEERS if importlib.util.find_spec(PEER_MODULES[p]) is not None]
    for p in PEERS:
        if p not in available:
            log(f"bench peers: {p} is not installed, skipped ({INSTALL[p]})")
    actor = Actor.default()
    # The arm tasks of `bench paper` with the same seed (every sixth experiment is an arm).
    arm = [e for e in make_experiments(actor, 6 * experiments, seed) if e.chain_name == "arm"][:experiments]
    names = [
        *METHODS,
        *(["ikpy"] if "ikpy" in available else []),
        *(["pybullet-default", "pybullet-tuned"] if "pybullet" in available else []),
        *(["blender"] if "blender" in available else []),
    ]
    results: dict[str, list[dict[str, Any]]] = {n: [] for n in names}
    client = None
    if "pybullet" in available:
        import pybullet as pb

        client = pb.connect(pb.DIRECT)
    if "blender" in available:
        blender_reset()
    with tempfile.TemporaryDirectory() as tmp:
        for e in tqdm(arm, desc="bench peers", unit="task", disable=not progress):
            task = ArmTask(actor, e)
            problem = e.problem(max_iterations=MAX_ITERATIONS, tolerance=TOLERANCE)
            for m in METHODS:
                results[m].append(_ours(actor, problem, m))
            solvers: dict[str, Callable[[], np.ndarray]] = {}
            if "ikpy" in available:
                solvers["ikpy"] = _ikpy_solver(task)
            if client is not None:
                import pybullet as pb

                pb.resetSimulation(physicsClientId=client)
                solvers["pybullet-default"] = _pybullet_solver(task, client, Path(tmp), tuned=False)
                solvers["pybullet-tuned"] = _pybullet_solver(task, client, Path(tmp), tuned=True)
            if "blender" in available:
                solvers["blender"] = _blender_solver(task)
            for n, solve in solvers.items():
                angles, t = _timed(solve)
                results[n].append({"converged": task.success(angles), "time_us": t, "call_us": t})
    if client is not None:
        import pybullet as pb

        pb.disconnect(client)
    summary = {
        "seed": seed,
        "tasks": len(arm),
        "skipped": [p for p in PEERS if p not in available],
        "methods": {
            n: {
                "success_rate": float(np.mean([r["converged"] for r in rs])),
                "time_us_median": float(np.median([r["time_us"] for r in rs])),
                "time_us_p95": float(np.percentile([r["time_us"] for r in rs], 95)),
                "call_us_median": float(np.median([r["call_us"] for r in rs])),
                **(
                    {"overhead_us_median": float(np.median([r["overhead_us"] for r in rs]))}
                    if n in METHODS
                    else {}
                ),
            }
            for n, rs in results.items()
        },
    }
    out.mkdir(parents=True, exist_ok=True)
    write_json_atomic(out / "peers.json", summary)
    write_atomic(out / "peers.md", peers_report(summary))
    log(f"wrote {out / 'peers.md'}, {out / 'peers.json'}")
    return summary


def peers_report(summary: dict[str, Any]) -> str:
    lines = [
        "# sketchpose bench peers",
        "",
        f"{summary['tasks']} arm tasks of `bench paper` (seed {summary['seed']}). The libraries are given "
        "the ray's point nearest the effector at the start (they solve to points, not rays); success is the "
        f"effector within {TOLERANCE:g} x the arm's length of the ray, as for every method. sketchpose's "
        "times: inside Rust (median of 3 solves) and the whole Python call making one solve (median of 3 "
        "calls), and the binding's overhead (a call less its solve); the libraries': their Python call "
        f"(median of 3). pybullet-tuned: jointDamping {PYBULLET_DAMPING}, {MAX_ITERATIONS} "
        "iterations, the angles clamped to the limits afterwards. blender: Blender's IK constraint "
        f"(its standard solver, {MAX_ITERATIONS} iterations) on a two-bone armature, the elbow locked to "
        "its hinge within its range, the shoulder's twist limited and its swing free; a solve is setting the "
        "target empty, one depsgraph update and reading the posed bones back.",
        "",
        "| method | success | time per solve, median / p95 (µs) | Python call, median (µs) "
        "| binding overhead, median (µs) |",
        "|---|---|---|---|---|",
    ]
    for n, s in summary["methods"].items():
        overhead = s.get("overhead_us_median")
        lines.append(
            f"| `{n}` | {100 * s['success_rate']:.1f} % | {s['time_us_median']:.1f} / "
            f"{s['time_us_p95']:.1f} | {s['call_us_median']:.1f} | "
            f"{'-' if overhead is None else f'{overhead:.1f}'} |"
        )
    if summary["skipped"]:
        lines += ["", f"Not installed, skipped: {', '.join(summary['skipped'])}."]
        lines += [f"- {p}: {INSTALL[p]}" for p in summary["skipped"]]
    return "\n".join(lines) + "\n"
