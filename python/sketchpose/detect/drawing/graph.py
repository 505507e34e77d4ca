"""The stroke graph: the figure's skeleton as a graph of pixels, its ends, and the paths
between them.

The figure's holes are filled before it is skeletonised, so its skeleton is a tree: the
path between two ends is unique, and the path lengths between ends are a tree metric.
Everything the matcher needs (where a limb leaves the spine, how long each limb is) is read
from that metric (``attachment``), with no explicit junction tracing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

__all__ = ["SPUR", "StrokeGraph", "stroke_graph"]

SPUR = 0.04
"""A branch is a spur of the outline (a bump, a finger, a tuft of hair) and pruned when it
reaches less than this share of the figure's larger extent beyond the width of the stroke
or body it leaves: the medial axis sends a short branch to every bump of an outline."""

_MAX_ENDS = 16  # the ends kept for matching, the farthest-reaching first


@dataclass(frozen=True)
class StrokeGraph:
    """Skeleton pixels ``xy`` (``(n, 2)``, pixel centres, x right, y down), ``width`` (the
    distance to the background at each, px), its ``ends`` (pixel indices of the kept
    ends), ``dist`` (``(len(ends), n)`` path lengths from each end) and ``pred`` (the
    previous pixel on the path from each end), and ``length`` (the whole skeleton's)."""

    xy: npt.NDArray[np.float64]
    width: npt.NDArray[np.float64]
    ends: npt.NDArray[np.intp]
    dist: npt.NDArray[np.float64]
    pred: npt.NDArray[np.int32]
    length: float

    def between(self) -> npt.NDArray[np.float64]:
        """``(k, k)`` path lengths between the ends."""
        return self.dist[:, self.ends]

    def path(self, a: int, b: int) -> npt.NDArray[np.intp]:
        """The pixels from end ``a`` to end ``b`` (indices into ``ends``)."""
        out = [int(self.ends[b])]
        start = int(self.ends[a])
        while out[-1] != start:
            out.append(int(self.pred[a, out[-1]]))
        return np.array(out[::-1], dtype=np.intp)

    def toward(self, a: int, b: int, s: float) -> int:
        """The pixel at path length ``s`` from end ``a`` on its way to end ``b``."""
        x, start = int(self.ends[a]), self.dist[a]
        target = int(self.ends[b])
        while x != target and start[x] < s:
            x = int(self.pred[b, x])  # the next pixel from x towards b
        return x


def attachment(d: npt.NDArray[np.float64]) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.intp]]:
    """For each end of the tree metric ``d`` (``(k, k)``, k >= 3): the length of its own
    branch (to where it meets the tree of the others: the least Gromov product
    ``(d(i,m) + d(i,j) - d(m,j)) / 2`` over pairs of others) and one other end past that point."""
    k = len(d)
    g = (d[:, :, None] + d[:, None, :] - d[None, :, :]) / 2
    idx = np.arange(k)
    g[idx, idx, :] = np.inf
    g[idx, :, idx] = np.inf
    same = idx[:, None] == idx[None, :]
    g[:, same] = np.inf
    flat = g.reshape(k, -1)
    best = flat.argmin(axis=1)
    return flat[idx, best], (best // k).astype(np.intp)


def _ends(on: npt.NDArray[np.bool_]) -> npt.NDArray[np.bool_]:
    """Skeleton pixels with one neighbour, after the diagonal steps of a staircase (two
    pixels joined both diagonally and through a shared side neighbour) count once."""
    p = np.pad(on, 1)
    side = p[:-2, 1:-1].astype(int) + p[2:, 1:-1] + p[1:-1, :-2] + p[1:-1, 2:]
    diag = 0
    for dy, dx in ((-1, -1), (-1, 1), (1, -1), (1, 1)):
        corner = p[1 + dy : p.shape[0] - 1 + dy, 1 + dx : p.shape[1] - 1 + dx]
        via = p[1 + dy : p.shape[0] - 1 + dy, 1:-1] | p[1:-1, 1 + dx : p.shape[1] - 1 + dx]
        diag = diag + (corner & ~via)
    return on & (side + diag <= 1)


def stroke_graph(mask: npt.NDArray[np.bool_]) -> StrokeGraph:
    """The skeleton of ``mask`` as a graph, its outline spurs pruned (``SPUR``)."""
    from scipy import ndimage as ndi
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra
    from skimage.morphology import skeletonize

    on = skeletonize(mask)
    rows, cols = np.nonzero(on)
    n = len(rows)
    index = np.full(on.shape, -1, dtype=np.int64)
    index[rows, cols] = np.arange(n)
    padded = np.pad(index, 1, constant_values=-1)
    src, dst, w = [], [], []
    for dy, dx in ((0, 1), (1, 0), (1, 1), (1, -1)):
        other = padded[1 + rows + dy, 1 + cols + dx]
        keep = other >= 0
        if dy and dx:  # a diagonal step that a side neighbour already joins is left out
            via = (padded[1 + rows + dy, 1 + cols] >= 0) | (padded[1 + rows, 1 + cols + dx] >= 0)
            keep &= ~via
        src.append(np.nonzero(keep)[0])
        dst.append(other[keep])
        w.append(np.full(int(keep.sum()), np.hypot(dy, dx)))
    s, t, weights = np.concatenate(src), np.concatenate(dst), np.concatenate(w)
    graph = coo_matrix((weights, (s, t)), shape=(n, n)).tocsr()
    width = ndi.distance_transform_edt(mask)[rows, cols]
    xy = np.column_stack([cols + 0.5, rows + 0.5]).astype(float)
    ends = np.nonzero(_ends(on)[rows, cols])[0]
    dist, pred = dijkstra(graph, directed=False, indices=ends, return_predecessors=True)
    full = StrokeGraph(xy, width, ends, dist, pred, float(weights.sum()))
    kept = _prune(full, SPUR * float(max(np.ptp(rows), np.ptp(cols)) + 1))
    return StrokeGraph(xy, width, ends[kept], dist[kept], pred[kept], full.length)


def _prune(g: StrokeGraph, reach: float) -> npt.NDArray[np.intp]:
    """The ends kept: the end whose branch reaches least beyond the width where it leaves
    the tree is dropped while that is under ``reach`` (and more than five remain), then the
    ``_MAX_ENDS`` farthest-reaching."""
    alive = np.arange(len(g.ends))
    d = g.between()
    beyond = np.zeros(0)
    while len(alive) >= 3:
        own, past = attachment(d[np.ix_(alive, alive)])
        beyond = np.array(
            [own[i] - g.width[g.toward(a, int(alive[past[i]]), own[i])] for i, a in enumerate(alive)]
        )
        worst = int(beyond.argmin())
        if len(alive) <= 5 or beyond[worst] >= reach:
            break
        alive = np.delete(alive, worst)
    if len(alive) > _MAX_ENDS:
        alive = alive[np.argsort(-beyond)[:_MAX_ENDS]]
    return alive
