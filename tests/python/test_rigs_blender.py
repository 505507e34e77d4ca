"""Blender opens the exported BVH and GLB with the same pose (only when ``bpy`` is
importable: it is not installed by ``make test``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import sketchpose as sp
from sketchpose.rigs import frame_placement
from sketchpose.rigs.export import Posed, export_bvh
from sketchpose.rigs.gltf import export_glb

bpy = pytest.importorskip("bpy", reason="Blender's bpy module is not installed (optional)")

CLIP = Path(__file__).resolve().parents[2] / "testdata" / "rigs" / "cmu_jumping_jacks_excerpt_30fps.bvh"


def _distances(points: np.ndarray) -> np.ndarray:
    return np.linalg.norm(points[:, None] - points[None], axis=-1)


def _heads(names: list[str]) -> np.ndarray:
    armature = next(o for o in bpy.context.scene.objects if o.type == "ARMATURE")
    bpy.context.scene.frame_set(1)
    bpy.context.view_layer.update()
    return np.array([list(armature.matrix_world @ armature.pose.bones[n].head) for n in names])


@pytest.mark.parametrize("fmt", ["bvh", "glb"])
def test_blender_sees_the_exported_pose(tmp_path: Path, fmt: str) -> None:
    actor = sp.Actor.load(CLIP)
    binding = actor.binding
    assert binding is not None
    local, shift = frame_placement(binding, *binding.rig.source.frame(60))
    positions, _ = actor.forward(local, None, shift)
    posed = Posed(local, positions[0])
    path = tmp_path / f"pose.{fmt}"
    bpy.ops.wm.read_factory_settings(use_empty=True)
    if fmt == "bvh":
        path.write_text(export_bvh(actor, posed))
        bpy.ops.import_anim.bvh(filepath=str(path), global_scale=binding.unit_m, frame_start=1)
    else:
        actor.binding = None  # the capsule-bone GLB, in metres
        path.write_bytes(export_glb(actor, posed))
        bpy.ops.import_scene.gltf(filepath=str(path))
    names = ["Hips", "LeftWrist", "RightWrist", "LeftAnkle", "RightAnkle", "Head"]
    heads = _heads(names)
    ours = positions[[actor.names.index(n) for n in names]]
    # Axis conventions differ between the tools; the distances between joints do not.
    np.testing.assert_allclose(_distances(heads), _distances(ours), atol=2e-3)
