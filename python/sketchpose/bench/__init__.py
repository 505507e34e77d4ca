"""``sketchpose bench``: the paper's experiments (§5) against the baselines, the scaling
with chain length, and peer IK libraries. See ``docs/performance.md``."""

from .paper import run_paper
from .peers import run_peers
from .scaling import run_scaling

__all__ = ["run_paper", "run_peers", "run_scaling"]
