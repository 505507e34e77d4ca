"""Pictures of a posing result: the marks, the projected skeleton and the body's silhouette
over the picture (:func:`overlay_png`), and the posed actor seen from the front, the side and the top
(:func:`views_png`).

Both draw with Pillow's ImageDraw, which loads in milliseconds where Matplotlib takes
most of a second, at twice the output size and then reduce it, so that lines and text
are anti-aliased. The PNG is written atomically: a failed render leaves no file.

Conventions: image pixels with the origin at the top-left corner, x to the right, y
down; world metres with +Y up, the camera looking along -Z (front view: X right, Y up).
"""

from __future__ import annotations

import math
import os
import zlib
from collections.abc import Iterable, Mapping, Sequence
from functools import cache
from typing import Any, NamedTuple

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from sketchpose.atomic import atomic_path
from sketchpose.errors import InputError

__all__ = ["MARK_STYLES", "OverlayLayout", "overlay_layout", "overlay_png", "views_png"]

StrPath = str | os.PathLike[str]
Point = tuple[float, float]

SUPERSAMPLE = 2  # drawn this many times larger, then reduced: anti-aliasing
_OVERLAY_LONG_SIDE_PX = 1200  # the overlay's image area aims at this long side ...
_OVERLAY_MAX_SCALE = 3.0  # ... without magnifying a small drawing more than 3x
_OVERLAY_MIN_SCALE = 0.25  # ... nor reduce a large photograph by more than 4x ...
_OVERLAY_MAX_LONG_SIDE_PX = 3000  # ... unless its long side would exceed this: memory stays bounded

MARK_STYLES: dict[str, dict[str, Any]] = {
    "orient": {"label": "orientation mark", "marker": "o", "color": "#1f77b4", "size": 13},
    "target": {"label": "target", "marker": "*", "color": "#d62728", "size": 23},
    "via": {"label": "via mark", "marker": "D", "color": "#ff7f0e", "size": 12},
}
"""Marker (``o`` disc, ``*`` star, ``D`` diamond), colour and size (its width in output
pixels) of each mark kind in :func:`overlay_png`."""

SKELETON_COLOR = "#2ca02c"
BODY_COLOR = "#c8a878"
BODY_ALPHA = 0.45
"""The silhouette's colour and opacity over the picture (the web page's mannequin's wood)."""
LEFT_COLOR = "#1f77b4"
RIGHT_COLOR = "#d62728"
CENTRE_COLOR = "#444444"
FLOOR_COLOR = "#8c6d46"
TEXT_COLOR = "#111111"
REFERENCE_COLOR = "#8e44ad"
"""The reference pose of a comparison, dashed (the web page draws it in the same colour)."""


class OverlayLayout(NamedTuple):
    """Where :func:`overlay_png` puts the picture in its output.

    The output is ``width_px`` x ``height_px`` pixels: a header band ``top_px`` high
    (title and legend) above the picture, which fills the rest, ``scale_x``/``scale_y``
    output pixels per image pixel.
    """

    scale_x: float
    scale_y: float
    top_px: int
    width_px: int
    height_px: int

    def to_output(self, x: float, y: float) -> Point:
        """Maps image pixel coordinates to output pixel coordinates (origin top-left)."""
        return (x * self.scale_x, self.top_px + y * self.scale_y)

    @property
    def legend_columns(self) -> int:
        """Columns of the legend in the header band."""
        return _legend_columns(self.width_px)


def _legend_columns(width_px: int) -> int:
    return 4 if width_px >= 560 else 2


_TITLE_BAND_PX = 26
_LEGEND_ROW_PX = 20


def overlay_layout(width: int, height: int, *, title: str | None = None) -> OverlayLayout:
    """The layout :func:`overlay_png` uses for an image of ``width`` x ``height`` pixels.

    Small drawings are magnified (up to 3x, aiming at a 1200-pixel long side); large
    photographs are reduced to about that size (at most 4x), and the long side never
    exceeds 3000 pixels, whatever the image size.
    """
    if width <= 0 or height <= 0:
        raise ValueError(f"image size must be positive, got {width}x{height}")
    scale = _OVERLAY_LONG_SIDE_PX / max(width, height)
    scale = min(
        _OVERLAY_MAX_SCALE, max(_OVERLAY_MIN_SCALE, scale), _OVERLAY_MAX_LONG_SIDE_PX / max(width, height)
    )
    width_px = max(1, round(width * scale))
    image_px = max(1, round(height * scale))
    rows = math.ceil((len(MARK_STYLES) + 1) / _legend_columns(width_px))  # + skeleton
    top_px = 8 + (_TITLE_BAND_PX if title else 0) + _LEGEND_ROW_PX * rows + 6
    return OverlayLayout(
        scale_x=width_px / width,
        scale_y=image_px / height,
        top_px=top_px,
        width_px=width_px,
        height_px=top_px + image_px,
    )


# --------------------------------------------------------------------------- drawing


@cache
def _font(size_px: float) -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    """Pillow's bundled font (no font file needed), ``size_px`` high in the output."""
    return ImageFont.load_default(size=round(size_px * SUPERSAMPLE))


class _Pen:
    """Draws on a canvas SUPERSAMPLE times the output size, in output pixels."""

    def __init__(self, canvas: Image.Image) -> None:
        self.canvas = canvas
        self.draw = ImageDraw.Draw(canvas)

    @staticmethod
    def _at(x: float, y: float) -> Point:
        return (x * SUPERSAMPLE, y * SUPERSAMPLE)

    def line(self, points: Sequence[Point], colour: Any, width: float) -> None:
        """A polyline with round caps and joints."""
        w = width * SUPERSAMPLE
        scaled = [self._at(*p) for p in points]
        self.draw.line(scaled, fill=colour, width=max(1, round(w)), joint="curve")
        for x, y in (scaled[0], scaled[-1]):
            self.draw.ellipse((x - w / 2, y - w / 2, x + w / 2, y + w / 2), fill=colour)

    def dashed(self, a: Point, b: Point, colour: Any, width: float, dash: float = 6.0) -> None:
        """A straight line of ``dash``-long strokes and gaps."""
        length = math.dist(a, b)
        if length == 0:  # a bone of no length: nothing to draw
            return
        steps = max(1, int(length // dash))
        for k in range(0, steps, 2):
            t0, t1 = k * dash / length, min(1.0, (k + 1) * dash / length)
            p0 = (a[0] + (b[0] - a[0]) * t0, a[1] + (b[1] - a[1]) * t0)
            p1 = (a[0] + (b[0] - a[0]) * t1, a[1] + (b[1] - a[1]) * t1)
            self.draw.line([self._at(*p0), self._at(*p1)], fill=colour, width=round(width * SUPERSAMPLE))

    def marker(
        self, kind: str, centre: Point, size: float, fill: Any, edge: Any = None, edge_width: float = 0
    ) -> None:
        """A disc (``o``), five-pointed star (``*``) or diamond (``D``) ``size`` wide."""
        x, y = self._at(*centre)
        r = size * SUPERSAMPLE / 2
        e = round(edge_width * SUPERSAMPLE)
        if kind == "o":
            self.draw.ellipse((x - r, y - r, x + r, y + r), fill=fill, outline=edge, width=e)
            return
        if kind == "*":  # outer and inner radii alternate; the inner ratio is a regular star's
            inner = r * math.sin(math.radians(18)) / math.sin(math.radians(126))
            corners = [
                (x + rr * math.sin(k * math.pi / 5), y - rr * math.cos(k * math.pi / 5))
                for k, rr in zip(range(10), [r, inner] * 5, strict=True)
            ]
        else:  # "D": a square on its corner
            corners = [(x, y - r), (x + r, y), (x, y + r), (x - r, y)]
        self.draw.polygon(corners, fill=fill, outline=edge, width=e)

    def text(
        self,
        at: Point,
        text: str,
        size: float,
        *,
        fill: Any = TEXT_COLOR,
        anchor: str = "la",
        halo: float = 0,
        bold: bool = False,
    ) -> None:
        """Text ``size`` pixels high; ``halo`` rings it in white; ``bold`` thickens it."""
        stroke, stroke_fill = (halo, "white") if halo else (0.5 if bold else 0, fill)
        self.draw.text(
            self._at(*at),
            text,
            font=_font(size),
            fill=fill,
            anchor=anchor,
            stroke_width=round(stroke * SUPERSAMPLE),
            stroke_fill=stroke_fill,
        )

    def vertical_text(self, centre: Point, text: str, size: float, fill: Any = TEXT_COLOR) -> None:
        """Text read bottom to top, centred on ``centre``."""
        font = _font(size)
        left, top, right, bottom = font.getbbox(text)
        mask = Image.new("L", (math.ceil(right - left) + 2, math.ceil(bottom - top) + 2), 0)
        ImageDraw.Draw(mask).text((1 - left, 1 - top), text, font=font, fill=255)
        mask = mask.transpose(Image.Transpose.ROTATE_90)
        x, y = self._at(*centre)
        self.canvas.paste(fill, (round(x - mask.width / 2), round(y - mask.height / 2)), mask)

    def text_width(self, text: str, size: float) -> float:
        """The width of ``text`` in output pixels."""
        return self.draw.textlength(text, font=_font(size)) / SUPERSAMPLE


def _reduced(canvas: Image.Image) -> Image.Image:
    """The canvas at output size: each output pixel the mean of its SUPERSAMPLE^2 samples
    (a box filter: four times faster than a Lanczos filter, and no ringing)."""
    return canvas.reduce(SUPERSAMPLE)


def _save(image: Image.Image, path: StrPath) -> None:
    with atomic_path(path) as tmp:
        # zlib's run-length strategy at level 1: a quarter of the default's time for the
        # overlay of a photograph, and no more bytes
        image.save(tmp, format="PNG", compress_level=1, compress_type=zlib.Z_RLE)


# --------------------------------------------------------------------------- overlay


def _read_picture(image_path: StrPath) -> Image.Image:
    """The picture in RGB, transparent parts composited on white; one over Pillow's
    decompression-bomb limit is refused before it is decoded."""
    try:
        opened = Image.open(image_path)
    except Image.DecompressionBombError as e:
        raise InputError("image.path", f"{image_path}: {e}") from None
    with opened as im:
        im.load()
        if im.mode in ("RGBA", "LA", "PA") or (im.mode == "P" and "transparency" in im.info):
            rgba = im.convert("RGBA")
            white = Image.new("RGBA", rgba.size, (255, 255, 255, 255))
            return Image.alpha_composite(white, rgba).convert("RGB")
        return im.convert("RGB")


def _point(value: Any, what: str) -> Point:
    try:
        x, y = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a pair (x, y) of numbers, got {value!r}") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise ValueError(f"{what} must be finite, got {value!r}")
    return (x, y)


def _overlay_header(pen: _Pen, layout: OverlayLayout, title: str | None) -> None:
    """The title and, in rows of ``legend_columns``, a legend of the mark kinds and the skeleton."""
    y = 8.0
    if title:
        pen.text((layout.width_px / 2, y + 2), title, 15, anchor="mt", bold=True)
        y += _TITLE_BAND_PX
    entries: list[tuple[dict[str, Any] | None, str]] = [(s, s["label"]) for s in MARK_STYLES.values()]
    entries.append((None, "posed skeleton"))
    columns = layout.legend_columns
    symbol, gap, spacing, size = 22.0, 6.0, 18.0, 11.0
    widths = [
        max(symbol + gap + pen.text_width(label, size) for _, label in entries[c::columns])
        for c in range(columns)
    ]
    left = (layout.width_px - sum(widths) - spacing * (columns - 1)) / 2
    for k, (style, label) in enumerate(entries):
        row, column = divmod(k, columns)
        x = left + sum(widths[:column]) + spacing * column
        cy = y + _LEGEND_ROW_PX * row + _LEGEND_ROW_PX / 2
        if style is None:
            pen.line([(x + 2, cy), (x + symbol - 2, cy)], SKELETON_COLOR, 3)
        else:
            pen.marker(style["marker"], (x + symbol / 2, cy), style["size"] * 0.8, style["color"], "white", 1)
        pen.text((x + symbol + gap, cy), label, size, anchor="lm")


def overlay_png(
    path: StrPath,
    *,
    width: int,
    height: int,
    image_path: StrPath | None = None,
    marks: Iterable[Mapping[str, Any]],
    bones_px: Iterable[tuple[Sequence[float], Sequence[float]]],
    title: str | None = None,
    label_marks: bool = True,
    body_px: Iterable[tuple[Sequence[float], Sequence[float], float]] = (),
) -> None:
    """Draws the marks and the projected posed skeleton over the picture, as a PNG.

    ``width``/``height``: the image size in pixels (the frame of every coordinate here).
    ``image_path``: the picture (any format Pillow reads; stretched to width x height if
    its size differs); a plain white canvas when ``None``. ``marks``: dicts
    ``{"joint": str, "xy": (x, y), "kind": "orient" | "target" | "via"}``.
    ``bones_px``: the projected skeleton as segments ``((x0, y0), (x1, y1))`` in image
    pixels. ``body_px``: the body's silhouette as capsules ``((x0, y0), (x1, y1), radius)``
    in image pixels, filled (their union, see-through) behind the skeleton.
    ``label_marks`` writes each mark's joint name beside it. The layout (output
    size and where the picture lies in it) is :func:`overlay_layout`'s.
    """
    if isinstance(width, bool) or isinstance(height, bool):
        raise TypeError("width and height must be integers")
    width, height = int(width), int(height)
    layout = overlay_layout(width, height, title=title)
    checked_marks = []
    for i, mark in enumerate(marks):
        kind = mark.get("kind")
        if kind not in MARK_STYLES:
            raise ValueError(f"marks[{i}].kind must be one of {sorted(MARK_STYLES)}, got {kind!r}")
        checked_marks.append((str(mark.get("joint", "")), _point(mark.get("xy"), f"marks[{i}].xy"), kind))
    segments = [
        (_point(a, f"bones_px[{i}][0]"), _point(b, f"bones_px[{i}][1]")) for i, (a, b) in enumerate(bones_px)
    ]
    capsules = []
    for i, (a, b, r) in enumerate(body_px):
        if not (math.isfinite(r) and r >= 0):
            raise ValueError(f"body_px[{i}] radius must be finite and not negative, got {r!r}")
        capsules.append((_point(a, f"body_px[{i}][0]"), _point(b, f"body_px[{i}][1]"), float(r)))
    picture = _read_picture(image_path) if image_path is not None else None

    size = (layout.width_px, layout.height_px)
    canvas = Image.new("RGB", (size[0] * SUPERSAMPLE, size[1] * SUPERSAMPLE), "white")
    pen = _Pen(canvas)
    image_area = (layout.width_px, layout.height_px - layout.top_px)
    if picture is not None:
        # resampled once to the output size; each pixel then repeated SUPERSAMPLE^2
        # times, which the final reduction averages back to exactly that pixel
        picture = picture.resize(image_area, Image.Resampling.LANCZOS)
        picture = picture.resize(
            (image_area[0] * SUPERSAMPLE, image_area[1] * SUPERSAMPLE), Image.Resampling.NEAREST
        )
        canvas.paste(picture, (0, layout.top_px * SUPERSAMPLE))
    else:  # a faint frame around the white canvas
        pen.draw.rectangle(
            (0, layout.top_px * SUPERSAMPLE, canvas.width - 1, canvas.height - 1),
            outline="#cccccc",
            width=SUPERSAMPLE,
        )
    out = layout.to_output
    if capsules:
        # Their union in a mask, then one see-through fill: overlaps are not darker.
        mask = Image.new("L", canvas.size, 0)
        body = _Pen(mask)
        for a, b, r in capsules:
            body.line([out(*a), out(*b)], 255, 2 * r * layout.scale_x)
        canvas.paste(BODY_COLOR, (0, 0), mask.point(lambda v: round(v * BODY_ALPHA)))
    for a, b in segments:  # a white edge first, so the bones read on a dark picture
        pen.line([out(*a), out(*b)], "white", 5.5)
    for a, b in segments:
        pen.line([out(*a), out(*b)], SKELETON_COLOR, 3.5)
    for end in {p for seg in segments for p in seg}:
        pen.marker("o", out(*end), 5, SKELETON_COLOR)
    for _, xy, kind in checked_marks:
        style = MARK_STYLES[kind]
        pen.marker(style["marker"], out(*xy), style["size"], style["color"], "white", 1.5)
    if label_marks:
        for joint, (x, y), kind in checked_marks:
            if not joint:
                continue
            right_edge = x > 0.8 * width  # keep labels near the right edge inside
            u, v = out(x, y)
            dx = MARK_STYLES[kind]["size"] / 2 + 2
            pen.text(
                (u - dx if right_edge else u + dx, v - 3),
                joint,
                10,
                anchor="rs" if right_edge else "ls",
                halo=1.5,
            )
    _overlay_header(pen, layout, title)
    _save(_reduced(canvas), path)


# --------------------------------------------------------------------------- views


def _side_colour(name: str | None) -> str:
    if name and name.startswith("Left"):
        return LEFT_COLOR
    if name and name.startswith("Right"):
        return RIGHT_COLOR
    return CENTRE_COLOR


def _paler(colour: str, amount: float) -> tuple[int, int, int]:
    """``colour`` mixed with ``amount`` (0 to 1) of white."""
    r, g, b = (int(colour[k : k + 2], 16) for k in (1, 3, 5))
    return tuple(round(c + (255 - c) * amount) for c in (r, g, b))  # type: ignore[return-value]


def _ticks(lo: float, hi: float) -> tuple[list[float], int]:
    """Round tick values in ``[lo, hi]``, 1, 2, 2.5 or 5 times a power of ten apart (about
    eight of them), and the decimals their labels need."""
    raw = (hi - lo) / 8
    power = 10 ** math.floor(math.log10(raw))
    step = next(m * power for m in (1, 2, 2.5, 5, 10) if m * power >= raw)
    decimals = max(0, -math.floor(math.log10(step) + 1e-9)) + (1 if round(step / power, 6) == 2.5 else 0)
    first = math.ceil(lo / step - 1e-9)
    return [k * step for k in range(first, math.floor(hi / step + 1e-9) + 1)], decimals


class _Box(NamedTuple):
    """A view's square plot area: ``size`` pixels wide from (``x0``, ``y0``), showing
    ``half`` metres either side of (``h_mid``, ``v_mid``); ``down``: the vertical axis
    points down."""

    x0: float
    y0: float
    size: float
    h_mid: float
    v_mid: float
    half: float
    down: bool

    def px(self, h: float, v: float) -> Point:
        """Output pixel of the world coordinates ``h`` (horizontal) and ``v`` (vertical)."""
        fh = (h - self.h_mid + self.half) / (2 * self.half)
        fv = (v - self.v_mid + self.half) / (2 * self.half)
        return (self.x0 + fh * self.size, self.y0 + (fv if self.down else 1 - fv) * self.size)


def _axes(pen: _Pen, box: _Box, title: str, hlabel: str, vlabel: str, floor_y: float | None) -> None:
    """A view's frame, grid, tick labels, title, axis labels and (at ``floor_y``) floor."""
    s = box.size
    for lo, hi, along_h in (
        (box.h_mid - box.half, box.h_mid + box.half, True),
        (box.v_mid - box.half, box.v_mid + box.half, False),
    ):
        ticks, decimals = _ticks(lo, hi)
        for value in ticks:  # the grid and its labels, at round values of each axis
            label = f"{round(value, decimals) + 0.0:.{decimals}f}"  # + 0.0: no "-0.00"
            if along_h:
                u, _ = box.px(value, box.v_mid)
                pen.line([(u, box.y0), (u, box.y0 + s)], "#e2e2e2", 1)
                pen.text((u, box.y0 + s + 5), label, 11, anchor="mt")
            else:
                _, w = box.px(box.h_mid, value)
                pen.line([(box.x0, w), (box.x0 + s, w)], "#e2e2e2", 1)
                pen.text((box.x0 - 5, w), label, 11, anchor="rm")
    pen.draw.rectangle(
        tuple(c * SUPERSAMPLE for c in (box.x0, box.y0, box.x0 + s, box.y0 + s)),
        outline="#333333",
        width=SUPERSAMPLE,
    )
    pen.text((box.x0 + s / 2, box.y0 - 8), title, 14, anchor="ms")
    pen.text((box.x0 + s / 2, box.y0 + s + 24), hlabel, 14, anchor="mt")
    pen.vertical_text((box.x0 - 58, box.y0 + s / 2), vlabel, 14)
    if floor_y is not None:
        _, w = box.px(box.h_mid, floor_y)
        pen.dashed((box.x0, w), (box.x0 + s, w), FLOOR_COLOR, 1.6)


def _views_legend(pen: _Pen, size: tuple[int, int], reference: bool) -> None:
    """The sides' colours, the floor line, the reference and what paleness means, centred
    at the bottom."""
    legend: list[tuple[str | None, str]] = [
        (LEFT_COLOR, "left"),
        (RIGHT_COLOR, "right"),
        (CENTRE_COLOR, "centre"),
        (None, "floor (lowest point)"),
    ]
    if reference:
        legend.append((REFERENCE_COLOR, "reference (dashed)"))
    note = "paler: farther from the viewer"
    widths = [34 + pen.text_width(label, 12) for _, label in legend]
    x = (size[0] - sum(widths) - pen.text_width(note, 12) - 24 * len(widths)) / 2
    y = size[1] - 22
    for (colour, label), width in zip(legend, widths, strict=True):
        if colour is None:
            pen.dashed((x, y), (x + 28, y), FLOOR_COLOR, 1.6, dash=5)
        elif colour == REFERENCE_COLOR:
            pen.dashed((x, y), (x + 28, y), colour, 3, dash=5)
        else:
            pen.line([(x, y), (x + 28, y)], colour, 3)
            pen.marker("o", (x + 14, y), 6, colour)
        pen.text((x + 34, y), label, 12, anchor="lm")
        x += width + 24
    pen.text((x, y), note, 12, fill="#555555", anchor="lm")


_VIEWS_SIZE = (1350, 520)
_PANEL_PX = 340  # each view is a square this wide, all at the same scale
_PANEL_TOP = 78
_PANEL_PITCH = _VIEWS_SIZE[0] / 3
_FARTHEST_PALENESS = 0.6  # how much white the farthest bones get: depth as paleness


def views_png(
    path: StrPath,
    *,
    positions: Any,
    parents: Sequence[int | None],
    names: Sequence[str] | None = None,
    title: str | None = None,
    reference: Any = None,
) -> None:
    """Draws the posed actor as a stick figure in three orthographic views, as a PNG.

    ``positions``: ``(n, 3)`` world positions in metres; ``parents``: each joint's parent
    index (``None`` or ``-1`` for a root); ``names``: joint names, used to colour the
    left side (names starting with ``"Left"``) and the right side (``"Right"``).

    Panels, all at the same scale with equal aspect: *front* (the camera's view, looking
    along -Z: X right, Y up), *side* (seen from the actor's right, -X, looking along +X:
    Z right, Y up) and *top* (seen from above, looking along -Y: X right, Z down, so
    the front is at the bottom). In each, bones nearer the viewer are drawn over farther
    ones and farther ones paler, so depth stays readable where limbs cross. A floor
    line marks the lowest point in the front and side views. ``reference``: another pose
    ``(n, 3)`` of the same joints, drawn dashed in ``REFERENCE_COLOR`` behind the actor.
    """
    pts = np.asarray(positions, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) == 0:
        raise ValueError(f"positions must be an (n, 3) array with n >= 1, got shape {pts.shape}")
    if not np.all(np.isfinite(pts)):
        raise ValueError("positions must be finite")
    n = len(pts)
    parent_list = list(parents)
    if len(parent_list) != n:
        raise ValueError(f"parents has {len(parent_list)} entries for {n} joints")
    if names is not None and len(names) != n:
        raise ValueError(f"names has {len(names)} entries for {n} joints")
    bones: list[tuple[int, int]] = []
    for i, p in enumerate(parent_list):
        if p is None or p == -1:
            continue
        if isinstance(p, bool) or not isinstance(p, (int, np.integer)) or not 0 <= p < n or p == i:
            raise ValueError(f"parents[{i}] must be None or a joint index other than {i}, got {p!r}")
        bones.append((int(p), i))
    colours = [_side_colour(names[i] if names is not None else None) for i in range(n)]
    ref = None if reference is None else np.asarray(reference, dtype=float)
    if ref is not None and (ref.shape != pts.shape or not np.all(np.isfinite(ref))):
        raise ValueError(f"reference must be finite and shaped like positions {pts.shape}, got {ref.shape}")
    both = pts if ref is None else np.concatenate([pts, ref])

    lo, hi = both.min(axis=0), both.max(axis=0)
    centre = (lo + hi) / 2
    half = max(float((hi - lo).max()) / 2 * 1.12, 0.05)
    floor_y = float(pts[:, 1].min())

    # (title, horizontal axis, vertical axis, vertical pointing down?, labels, depth
    # towards the viewer)
    panels = [
        ("front (looking along -Z)", 0, 1, False, "X (m)", "Y (m)", pts[:, 2]),
        ("side (from -X, looking along +X)", 2, 1, False, "Z (m)", "Y (m)", -pts[:, 0]),
        ("top (looking down along -Y)", 0, 2, True, "X (m)", "Z (m)", pts[:, 1]),
    ]
    size = _VIEWS_SIZE
    canvas = Image.new("RGB", (size[0] * SUPERSAMPLE, size[1] * SUPERSAMPLE), "white")
    pen = _Pen(canvas)
    if title:
        pen.text((size[0] / 2, 12), title, 17, anchor="mt", bold=True)
    for k, (name, h, v, down, hlabel, vlabel, near) in enumerate(panels):
        x0 = _PANEL_PITCH * k + (_PANEL_PITCH - _PANEL_PX) / 2 + 22
        box = _Box(x0, _PANEL_TOP, _PANEL_PX, centre[h], centre[v], half, down)
        _axes(pen, box, name, hlabel, vlabel, floor_y if v == 1 else None)
        if ref is not None:
            for p, c in bones:
                a, b = box.px(ref[p, h], ref[p, v]), box.px(ref[c, h], ref[c, v])
                pen.dashed(a, b, _paler(REFERENCE_COLOR, 0.2), 2.6, dash=5)
        # far to near: each bone, and each joint over the bones that meet there
        pale = np.minimum(1.0, 1.6 * (float(near.max()) - near) / (2 * half)) * _FARTHEST_PALENESS
        items = [(near[p] + near[c], 0, p, c) for p, c in bones] + [(2 * near[i], 1, i, i) for i in range(n)]
        for _, is_joint, a, b in sorted(items):
            if is_joint:
                pen.marker("o", box.px(pts[a, h], pts[a, v]), 5.5, _paler(colours[a], float(pale[a])))
            else:
                shade = _paler(colours[b], float(pale[a] + pale[b]) / 2)
                pen.line([box.px(pts[a, h], pts[a, v]), box.px(pts[b, h], pts[b, v])], shade, 3.2)
    _views_legend(pen, size, ref is not None)
    _save(_reduced(canvas), path)
