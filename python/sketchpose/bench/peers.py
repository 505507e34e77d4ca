"""``sketchpose bench peers``: placeholder until written."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any


def run_peers(
    out: Path, experiments: int = 100, seed: int = 0, log: Callable[[str], None] = print
) -> dict[str, Any]:
    raise NotImplementedError
