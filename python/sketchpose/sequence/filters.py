"""Smoothing over time: the One-Euro filter (Casiez, Roussel and Vogel 2012), for marks,
root positions and, sign-aligned, for quaternions.

The One-Euro filter is a first-order low-pass whose cut-off rises with the signal's
speed: ``fc = min_cutoff + beta * |dx/dt|``. Slow motion is smoothed hard (jitter
goes), fast motion lags little. ``min_cutoff`` (Hz) and ``beta`` (s/unit) are the two
knobs; ``d_cutoff`` (Hz) smooths the speed estimate. A ``min_cutoff`` of ``inf`` passes
the signal through unchanged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

__all__ = ["OneEuro", "align_hemispheres", "one_euro", "smooth_quaternions"]

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class OneEuro:
    """The filter's settings: cut-offs in Hz, ``beta`` in seconds per unit of the signal."""

    min_cutoff: float = 1.0
    beta: float = 0.0
    d_cutoff: float = 1.0
    two_way: bool = False
    """filter forwards, then the result backwards (offline, as a whole sequence allows):
    the two passes' lags cancel, so fast motion is not delayed"""

    @property
    def passes(self) -> bool:
        """Whether the filter leaves every signal unchanged."""
        return math.isinf(self.min_cutoff)


def _alpha(cutoff: FloatArray | float, rate_hz: float) -> FloatArray:
    tau = 1.0 / (2.0 * math.pi * np.asarray(cutoff, dtype=np.float64))
    return np.asarray(1.0 / (1.0 + tau * rate_hz), dtype=np.float64)


def one_euro(x: npt.ArrayLike, rate_hz: float, settings: OneEuro) -> FloatArray:
    """``x`` ``(frames, ...)`` filtered along its first axis, sampled at ``rate_hz``.

    NaN marks a missing sample: the filter restarts after it (the output is NaN there).

    >>> y = one_euro([0.0, 1.0, 1.0, 1.0], 30.0, OneEuro(min_cutoff=1.0))
    >>> bool(y[0] == 0.0 and 0 < y[1] < y[2] < y[3] < 1)
    True
    """
    x = np.asarray(x, dtype=np.float64)
    if settings.passes or len(x) == 0:
        return x.copy()
    out = _one_way(x, rate_hz, settings)
    return _one_way(out[::-1], rate_hz, settings)[::-1].copy() if settings.two_way else out


def _one_way(x: FloatArray, rate_hz: float, settings: OneEuro) -> FloatArray:
    out = np.empty_like(x)
    a_d = float(_alpha(settings.d_cutoff, rate_hz))
    two_pi = 2.0 * math.pi  # _alpha spelled out, to spare a call per frame
    prev = x[0].copy()
    dx = np.zeros_like(prev)
    out[0] = prev
    gaps = bool(np.isnan(x).any())
    for t in range(1, len(x)):
        cur = x[t]
        raw_dx = (cur - prev) * rate_hz
        dx = dx + a_d * (raw_dx - dx)
        a = 1.0 / (1.0 + (1.0 / (two_pi * (settings.min_cutoff + settings.beta * np.abs(dx)))) * rate_hz)
        step = prev + a * (cur - prev)
        if gaps:
            restart = np.isnan(prev) & ~np.isnan(cur)
            dx = np.where(restart, 0.0, dx)
            step = np.where(restart, cur, step)
        prev = step
        out[t] = prev
    return out


def align_hemispheres(q: npt.ArrayLike) -> FloatArray:
    """Quaternions ``(frames, ..., 4)`` with signs flipped so that each is within 90
    degrees, in 4-D, of the one before: ``q`` and ``-q`` are one rotation, and averaging
    across a sign change would pass through zero."""
    q = np.array(q, dtype=np.float64)
    for t in range(1, len(q)):
        dot = np.sum(q[t] * q[t - 1], axis=-1, keepdims=True)
        q[t] = np.where(dot < 0, -q[t], q[t])
    return q


def smooth_quaternions(q: npt.ArrayLike, rate_hz: float, settings: OneEuro) -> FloatArray:
    """Unit quaternions ``(frames, ..., 4)`` filtered over time: sign-aligned, each
    component One-Euro filtered, then normalised again (for the small steps between frames
    this is the rotation average's first-order form).

    >>> q = [[0, 0, 0, 1], [0, 0, 0, -1], [0, 0, 0, 1]]
    >>> smooth_quaternions(q, 30.0, OneEuro()).round(6).tolist()
    [[0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0, 1.0]]
    """
    aligned = align_hemispheres(q)
    if settings.passes:
        return aligned
    out = one_euro(aligned, rate_hz, settings)
    return np.asarray(out / np.linalg.norm(out, axis=-1, keepdims=True), dtype=np.float64)
