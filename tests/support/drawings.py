"""The human drawings of AnimatedDrawings (``char_cfg.yaml``: joints in pixels) as requests.

One mapping, the package's (``sketchpose.evaluate.drawings``: the bundled demo's), used by
the acceptance test and by the measurements in the report.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from sketchpose.evaluate.drawings import LIMBS, ORIENT, read_char_cfg

__all__ = ["LIMBS", "ORIENT", "drawing_request", "read_char_cfg"]


def drawing_request(path: Path, **options: Any) -> dict[str, Any]:
    """The request v1 for the drawing whose ``char_cfg.yaml`` is ``path``."""
    width, height, joints = read_char_cfg(path)

    def mark(theirs: str, ours: str) -> dict[str, Any]:
        return {"joint": ours, "xy": list(joints[theirs])}

    return {
        "version": 1,
        "actor": "default",
        "image": {"width": width, "height": height},
        "orient": [mark(theirs, ours) for theirs, ours in ORIENT.items()],
        "targets": [{**mark(*target), "via": [mark(*via)]} for target, via in LIMBS],
        **options,
    }
