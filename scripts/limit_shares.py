"""How often real motion lies within the limits an actor maps onto its rig.

Over sampled frames of every BVH clip given, each limb joint's true rotation from rest
(``delta``, in the joint's rest frame, as the limits read it) is tested with the core's
``limit_admits``. Three shares per role (left and right together):

- ``rotation``: the whole ``delta`` is admitted;
- ``direction``: the bone's direction ``delta * bone`` is (the minimal turn onto it is
  admitted), so the joint's twist about its own bone is left out: the twist moves no joint
  centre, only the frames below;
- ``twist``: the twist of ``delta`` about the bone lies within ``--twist`` (the forearm's
  or shin's own range in degrees, ``role=lo,hi``, e.g. ``elbow=-85,80``), if given.

For a hinge (elbow, knee) a second table splits ``delta`` into its turn about the hinge
axis and the rest (swing-twist about the axis): the share whose hinge angle lies in the
range, the share bent the wrong way (below its low end), the share within ``--slack``
degrees of the hinge (angle within the range widened by it, off-axis part at most it),
and the off-axis part's median and 90th percentile in degrees. A hinge admits no
off-axis part at all (to 1e-7 rad), which is why ``rotation`` is low for them.

A third table asks what matters for posing: can the limb's two bones point where the
truth's do, its root turned anyhow within its limit (so the upper bone keeps its
direction and only its twist about it is free: the swivel) and its hinge within its
range? ``reach`` is the angle by which the best such pose misses the truth's lower bone
(its hinge plane's miss plus the range's), over root twists 2 degrees apart; the shares
within 2 and 5 degrees and its median and 90th percentile are listed. The ``direction``
share of a hinge is low because it keeps the clip's own twist of the upper bone; the
swivel undoes that.

Clips are split in two halves (sorted by path, alternating): anything chosen by these
numbers is chosen on half ``A`` and reported on ``B``. A measurement tool, not part of the
product: ``.venv/bin/python scripts/limit_shares.py ../shared/data/bvh --frames 30``.
"""

from __future__ import annotations

import argparse
import math
from collections import defaultdict
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from sketchpose import Actor, _native
from sketchpose.evaluate.mocap import sample_frames
from sketchpose.rigs import frame_placement

ROLES = ("shoulder", "elbow", "wrist", "hip", "knee", "ankle")


def twist_deg(delta: Rotation, bone: np.ndarray) -> float:
    """The twist of ``delta`` about ``bone`` (swing-twist), degrees, right-hand rule."""
    x, y, z, w = delta.as_quat()
    along = float(np.dot([x, y, z], bone))
    return math.degrees(2.0 * math.atan2(along, w)) if w >= 0 else math.degrees(2.0 * math.atan2(-along, -w))


def hinge_parts(delta: Rotation, axis: np.ndarray) -> tuple[float, float]:
    """``delta``'s angle about the hinge ``axis`` and the angle of what is left (swing),
    both in degrees."""
    x, y, z, w = delta.as_quat()
    along = float(np.dot([x, y, z], axis))
    angle = 2.0 * math.atan2(along, w)
    angle = (angle + math.pi) % (2 * math.pi) - math.pi
    swing = delta * Rotation.from_rotvec(-angle * np.asarray(axis))
    return math.degrees(angle), math.degrees(swing.magnitude())


_SWIVELS = np.radians(np.arange(0.0, 360.0, 2.0))


def reach_deg(
    root: dict, hinge: dict, bones: tuple[np.ndarray, np.ndarray], upper: np.ndarray, lower: np.ndarray
) -> float:
    """How far, in degrees, the best pose with ``root`` turned within its limit so that its
    bone points along ``upper`` (any twist about it) and ``hinge`` within its range puts
    the hinge's bone from ``lower``; both directions in the frame ``root``'s rest
    rotation is relative to, the joint dicts as the actor has them."""
    upper_bone, lower_bone = (b / np.linalg.norm(b) for b in bones)
    u = upper / np.linalg.norm(upper)
    onto = Rotation.from_quat(
        _native.rotation_between(upper_bone, Rotation.from_quat(root["rest_rotation"]).inv().apply(u))
    )
    rest_root = Rotation.from_quat(root["rest_rotation"])
    # Twist about the upper bone's rest direction, then onto it: every delta that points it.
    deltas = onto * Rotation.from_rotvec(_SWIVELS[:, None] * upper_bone[None, :])
    admitted = np.array([_native.limit_admits(root["limit"], q, upper_bone) for q in deltas.as_quat()])
    if not admitted.any():
        return 180.0
    to_hinge = (rest_root * deltas[admitted] * Rotation.from_quat(hinge["rest_rotation"])).inv()
    g = to_hinge.apply(lower / np.linalg.norm(lower))
    axis = np.asarray(hinge["limit"]["axis"], float)
    off = np.degrees(np.arcsin(np.clip(g @ axis, -1.0, 1.0)))
    flat = g - np.outer(g @ axis, axis)
    angle = np.arctan2(np.cross(lower_bone, flat) @ axis, flat @ lower_bone)
    lo, hi = hinge["limit"]["range"]
    beyond = np.degrees(np.abs(angle - np.clip(angle, lo, hi)))
    return float(np.min(np.abs(off) + beyond))


def measure(
    path: Path, frames: int, twist: dict[str, tuple[float, float]]
) -> tuple[
    dict[str, list[list[bool]]], dict[str, list[tuple[float, float, float, float]]], dict[str, list[float]]
]:
    actor = Actor.load(path)
    binding = actor.binding
    assert binding is not None
    bvh = binding.rig.source
    bones = actor.skeleton.bones()
    role_of = binding.roles
    out: dict[str, list[list[bool]]] = defaultdict(list)
    # Per hinge role: (hinge angle, off-axis angle, range low, range high), degrees.
    hinges: dict[str, list[tuple[float, float, float, float]]] = defaultdict(list)
    reach: dict[str, list[float]] = defaultdict(list)
    index = {role: i for i, j in enumerate(actor.joints) if (role := role_of.get(j["name"]))}
    parents = actor.skeleton.parents
    picks = sample_frames(len(bvh.motion), frames, binding.rig.extra.get("rest") == "frame 0")
    for k in picks:
        local, _ = frame_placement(binding, *bvh.frame(k))
        _, world = actor.skeleton.forward(local)
        for s in "lr":
            for top, middle in (("shoulder", "elbow"), ("hip", "knee")):
                i, j = index.get(f"{s}_{top}"), index.get(f"{s}_{middle}")
                if i is None or j is None or actor.joints[j]["limit"]["type"] != "hinge":
                    continue
                above = Rotation.from_quat(world[parents[i]]).inv()
                upper = above.apply(Rotation.from_quat(world[i]).apply(bones[i]))
                lower = above.apply(Rotation.from_quat(world[j]).apply(bones[j]))
                reach[middle].append(
                    reach_deg(actor.joints[i], actor.joints[j], (bones[i], bones[j]), upper, lower)
                )
        for i, joint in enumerate(actor.joints):
            role = role_of.get(joint["name"])
            if role is None or role[2:] not in ROLES:
                continue
            rest = Rotation.from_quat(joint["rest_rotation"])
            delta = rest.inv() * Rotation.from_quat(local[i])
            bone = bones[i]
            limit = joint["limit"]
            q = delta.as_quat()
            whole = _native.limit_admits(limit, q, bone)
            turn = _native.rotation_between(bone, delta.apply(bone))
            direction = _native.limit_admits(limit, turn, bone)
            lo, hi = twist.get(role[2:], (-180.0, 180.0))
            t = twist_deg(delta, bone)
            out[role[2:]].append([whole, direction, lo <= t <= hi])
            if limit["type"] == "hinge":
                angle, off = hinge_parts(delta, np.asarray(limit["axis"], float))
                low, high = (math.degrees(v) for v in limit["range"])
                hinges[role[2:]].append((angle, off, low, high))
    return out, hinges, reach


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path)
    parser.add_argument("--frames", type=int, default=30)
    parser.add_argument("--twist", action="append", default=[], help="role=lo,hi in degrees")
    parser.add_argument("--slack", type=float, default=5.0, help="hinge tolerance, degrees (5)")
    args = parser.parse_args()
    twist = {}
    for t in args.twist:
        role, rng = t.split("=")
        lo, hi = (float(v) for v in rng.split(","))
        twist[role] = (lo, hi)
    paths = sorted(args.folder.rglob("*.bvh"))
    halves = {"A": paths[0::2], "B": paths[1::2]}
    print(f"{len(paths)} clips, {args.frames} frames each; share of joint-frames (left and right) within")
    for half, clips in (*halves.items(), ("all", paths)):
        totals: dict[str, list[list[bool]]] = defaultdict(list)
        hinge_totals: dict[str, list[tuple[float, float, float, float]]] = defaultdict(list)
        reach_totals: dict[str, list[float]] = defaultdict(list)
        for p in clips:
            shares, hinges, reach = measure(p, args.frames, twist)
            for role, rows in shares.items():
                totals[role].extend(rows)
            for role, parts in hinges.items():
                hinge_totals[role].extend(parts)
            for role, misses in reach.items():
                reach_totals[role].extend(misses)
        print(f"\nhalf {half} ({len(clips)} clips)")
        print(f"{'role':10} {'n':>5} {'rotation':>9} {'direction':>10} {'twist':>7}")
        for role in ROLES:
            rows = np.array(totals.get(role, []), dtype=bool).reshape(-1, 3)
            if len(rows):
                share = rows.mean(axis=0) * 100
                print(f"{role:10} {len(rows):5d} {share[0]:8.1f}% {share[1]:9.1f}% {share[2]:6.1f}%")
        slack = f"<={args.slack:g} deg"
        head = f"{'hinge':10} {'n':>5} {'in range':>9} {'backwards':>10}"
        print(f"{head} {slack:>10} {'off p50':>8} {'off p90':>8}")
        for role, parts in sorted(hinge_totals.items()):
            a = np.array(parts)
            inside = ((a[:, 0] >= a[:, 2]) & (a[:, 0] <= a[:, 3])).mean() * 100
            backwards = (a[:, 0] < a[:, 2]).mean() * 100
            near = (
                (a[:, 0] >= a[:, 2] - args.slack)
                & (a[:, 0] <= a[:, 3] + args.slack)
                & (a[:, 1] <= args.slack)
            ).mean() * 100
            p50, p90 = np.percentile(a[:, 1], [50, 90])
            print(
                f"{role:10} {len(a):5d} {inside:8.1f}% {backwards:9.1f}% {near:9.1f}% {p50:7.1f}° {p90:7.1f}°"
            )
        print(f"{'reach':10} {'n':>5} {'<=2 deg':>9} {'<=5 deg':>9} {'p50':>7} {'p90':>7}")
        for role, misses in sorted(reach_totals.items()):
            m = np.array(misses)
            p50, p90 = np.percentile(m, [50, 90])
            print(
                f"{role:10} {len(m):5d} {(m <= 2).mean() * 100:8.1f}% {(m <= 5).mean() * 100:8.1f}%"
                f" {p50:6.1f}° {p90:6.1f}°"
            )
    if halves:
        print("\nhalf A:", " ".join(p.stem for p in halves["A"]))


if __name__ == "__main__":
    main()
