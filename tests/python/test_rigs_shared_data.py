"""Every rig in ../shared/data loads, or fails with a message naming what is unsupported."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import sketchpose as sp
from sketchpose.rigs import RigError

SHARED = Path(__file__).resolve().parents[3] / "shared" / "data"
FILES = sorted([*SHARED.glob("bvh/**/*.bvh"), *SHARED.glob("gltf/**/*.gl*")]) if SHARED.is_dir() else []


@pytest.mark.skipif(not FILES, reason=f"{SHARED} is absent (the shared data set is not on this machine)")
@pytest.mark.parametrize("path", FILES, ids=[p.name for p in FILES])
def test_every_shared_rig_loads_or_says_why(path: Path) -> None:
    try:
        actor = sp.Actor.load(path)
    except RigError as e:
        message = str(e)
        assert "unsupported" in message and "\n" not in message
        return
    assert actor.binding is not None and len(actor) >= 1
    positions = actor.rest_positions()
    assert np.all(np.isfinite(positions))
    if len(actor.binding.roles) >= 10:  # a humanoid: it stands up (BVH: about human size, by unit detection)
        assert 0.9 < actor.binding.stature_m < (2.5 if actor.binding.rig.kind == "bvh" else 10.0)
        head = actor.names.index(next(n for n, r in actor.binding.roles.items() if r == "head"))
        assert positions[head, 1] > positions[0, 1]
