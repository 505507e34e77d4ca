"""The figure in a drawing: ink (and colour) told from the paper, closed strokes filled.

The paper's colour is the median of the image's border; a pixel's ink is its largest
channel difference from it (so a yellow fill on grey paper counts as much as black ink),
split from the paper by Otsu's threshold. A small closing joins strokes that almost meet,
holes are filled (a head drawn as a circle becomes a disc, a body drawn as an outline
becomes its silhouette), and the largest connected piece is the figure. An outline with a
gap (a skirt whose hem does not quite close) is filled too: what a wider closing encloses
is added, but not the closing's bridges themselves, so limbs that nearly touch stay apart.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

__all__ = ["BORDER", "CLOSING", "GAP", "MIN_CONTRAST", "Figure", "figure_mask"]

BORDER = 0.02
"""The band of the image, as a share of its smaller side, whose median colour is the paper's."""

CLOSING = 1 / 150
"""The closing disc's radius as a share of the image's smaller side (at least 1 px): it
bridges gaps of about a stroke's width, not the gaps between limbs."""

GAP = 1 / 80
"""The wider closing's radius, as a share of the image's smaller side, for the regions an
outline with a gap encloses (chosen on the AnimatedDrawings masks: 1/150 leaves char2's
skirt open, 1/30 starts to join regions the masks keep apart)."""

MIN_CONTRAST = 12.0
"""The least ink difference (0-255) between the two sides of Otsu's split: below it the
image is one tone and holds no figure."""


@dataclass(frozen=True, slots=True)
class Figure:
    """The figure's ``mask`` (``(h, w)`` bool), its share of the ink found (the rest was in
    other pieces: text, smudges, a second drawing) and the ink contrast of the split."""

    mask: npt.NDArray[np.bool_]
    ink_share: float
    contrast: float


def figure_mask(rgb: npt.NDArray[np.uint8]) -> Figure | None:
    """The figure in ``rgb``, or ``None`` when the image is one tone (no ink to split)."""
    from scipy import ndimage as ndi
    from skimage import filters, morphology

    h, w = rgb.shape[:2]
    b = max(1, round(BORDER * min(h, w)))
    border = np.concatenate(
        [
            rgb[:b].reshape(-1, 3),
            rgb[-b:].reshape(-1, 3),
            rgb[:, :b].reshape(-1, 3),
            rgb[:, -b:].reshape(-1, 3),
        ]
    )
    paper = np.median(border, axis=0)
    ink = filters.gaussian(np.abs(rgb.astype(float) - paper).max(axis=2), sigma=1, preserve_range=True)
    if float(ink.max() - ink.min()) < MIN_CONTRAST:
        return None
    threshold = filters.threshold_otsu(ink)
    fg = ink > threshold
    contrast = float(ink[fg].mean() - ink[~fg].mean()) if fg.any() and (~fg).any() else 0.0
    if contrast < MIN_CONTRAST:
        return None
    wide = morphology.closing(fg, morphology.disk(max(1, round(GAP * min(h, w)))))
    fg = morphology.closing(fg, morphology.disk(max(1, round(CLOSING * min(h, w)))))
    fg = ndi.binary_fill_holes(fg) | (ndi.binary_fill_holes(wide) & ~wide)
    labels, n = ndi.label(fg, structure=np.ones((3, 3)))
    if n == 0:
        return None
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    largest = int(sizes.argmax())
    return Figure(labels == largest, float(sizes[largest] / sizes.sum()), contrast)
