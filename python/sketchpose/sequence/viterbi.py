"""The cheapest path through a sequence of discrete choices (Viterbi's dynamic programme)."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

__all__ = ["viterbi"]

FloatArray = npt.NDArray[np.float64]


def viterbi(unary: npt.ArrayLike, pairwise: npt.ArrayLike) -> tuple[list[int], float]:
    """The choice per frame that minimises ``sum_t unary[t, c_t] + sum_t
    pairwise[t - 1, c_{t-1}, c_t]``, and that total. ``unary`` is ``(frames, choices)``
    (``inf`` for a choice a frame does not have, as frames may have fewer); ``pairwise``
    ``(frames - 1, choices, choices)`` holds the costs from frame ``t - 1``'s choices (rows)
    to frame ``t``'s (columns), finite everywhere. Ties go to the lower index.

    >>> viterbi([[0.0, 1.0], [1.0, 0.0]], [[[0.0, 5.0], [5.0, 0.0]]])
    ([0, 0], 1.0)
    >>> viterbi([[0.0, 1.0], [1.0, 0.0]], [[[0.0, 0.5], [0.5, 0.0]]])
    ([0, 1], 0.5)
    """
    u = np.asarray(unary, dtype=np.float64)
    if len(u) == 0:
        return [], 0.0
    pair = np.asarray(pairwise, dtype=np.float64).reshape(len(u) - 1, u.shape[1], u.shape[1])
    columns = np.arange(u.shape[1])
    cost = u[0]
    back = np.empty((len(u) - 1, u.shape[1]), dtype=np.intp)
    for t in range(1, len(u)):
        total = cost[:, None] + pair[t - 1]
        best = np.argmin(total, axis=0)
        back[t - 1] = best
        cost = total[best, columns] + u[t]
    path = [int(np.argmin(cost))]
    for b in back[::-1]:
        path.append(int(b[path[-1]]))
    path.reverse()
    return path, float(cost.min())
