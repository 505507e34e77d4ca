"""Marks without clicking: a person's joints found in a photo, or a drawn figure's.

``detect(image)`` runs MediaPipe's Pose Landmarker (the optional ``photo`` extra: ``pip
install 'sketchpose[photo]'``) on the CPU, from a model on this machine (nothing is
downloaded), and derives the actor's marks from its landmarks (``marks.py``; the offsets
are in ``docs/conventions.md``). ``detect(image, kind="drawing")`` finds them on a drawing
or a stick figure from its strokes' skeleton instead (``drawing/``, scikit-image).
"""

from __future__ import annotations

import dataclasses
import os
import sys
import types
from typing import TYPE_CHECKING, Any

import numpy.typing as npt

from ..errors import InputError
from .drawing import NoFigureError
from .image import MAX_PIXELS, read_rgb
from .marks import CONFIDENCE_THRESHOLD, Mark, Marks, Target, marks_from_landmarks, with_face_sites
from .model import INSTALL_HINT, MODEL_ENV, MissingExtraError

if TYPE_CHECKING:
    from ..actor import Actor

__all__ = [
    "CONFIDENCE_THRESHOLD",
    "DETECT_KINDS",
    "INSTALL_HINT",
    "MAX_PIXELS",
    "MODEL_ENV",
    "Mark",
    "Marks",
    "MissingExtraError",
    "NoFigureError",
    "NoPersonError",
    "Target",
    "detect",
    "with_face_sites",
]


DETECT_KINDS = ("photo", "drawing", "auto")
"""What ``detect`` is told the image is: a photo (MediaPipe), a drawing or stick figure
(its strokes' skeleton), or ``auto`` (for now the photo detector: it has not been measured
to tell the two apart)."""


class NoPersonError(InputError):
    """No person in the photo, or not the one ``--person`` asks for."""


def detect(
    image: str | os.PathLike[str] | npt.ArrayLike,
    *,
    kind: str = "photo",
    person: int | None = None,
    actor: Actor | None = None,
    model: str | os.PathLike[str] | None = None,
    threshold: float = CONFIDENCE_THRESHOLD,
) -> Marks:
    """The marks of one person in ``image`` (a path, or an ``(h, w[, 3|4])`` array).

    ``kind`` is ``"photo"``, ``"drawing"`` (no extra needed: ``drawing/``; raises
    ``NoFigureError`` when no figure is found or it is too small) or ``"auto"``
    (``DETECT_KINDS``).

    ``person`` picks one of several, 1 being the largest (the default); ``actor`` (the
    default actor unless given) supplies the proportions the marks are derived with;
    ``model`` is a ``.task`` bundle (else ``$SKETCHPOSE_POSE_MODEL``, else the packaged
    one). Raises ``InputError``: ``image`` for what is not an image or is too large,
    ``person`` when nobody (or not that person) is found, ``photo`` when the extra is
    missing.
    """
    from ..actor import Actor

    if kind not in DETECT_KINDS:
        raise InputError("kind", f"is one of {', '.join(DETECT_KINDS)}, got {kind!r}")
    if person is not None and person < 1:
        raise InputError("person", f"counts from 1 (the largest person), got {person}")
    rgb = read_rgb(image)
    if kind == "drawing":
        from .drawing import detect_drawing

        if person not in (None, 1):
            raise InputError("person", f"a drawing is read as one figure; got --person {person}")
        return detect_drawing(rgb, actor)
    from .landmarker import detect_people

    people = detect_people(rgb, model)
    h, w = rgb.shape[:2]
    if len(people) == 0:
        raise NoPersonError("image", "no person found in the photo")
    if person is not None and person > len(people):
        raise NoPersonError(
            "person",
            f"asks for person {person}, but {len(people)} {'was' if len(people) == 1 else 'were'} found",
        )
    k = person or 1
    marks = marks_from_landmarks(
        people.xy[k - 1], people.confidence[k - 1], w, h, actor or Actor.default(), threshold
    )
    notes = marks.notes
    if len(people) > 1 and person is None:
        notes = (
            f"{len(people)} people found: person 1, the largest, is marked (choose with --person K)",
            *notes,
        )
    return dataclasses.replace(marks, person=k, people=len(people), notes=notes)


class _CallableModule(types.ModuleType):
    """``sketchpose.detect`` is both this package and its function: importing the package
    binds the name ``detect`` on ``sketchpose`` to the module, so the module calls the
    function, and ``sp.detect(image)`` works whichever of the two the name holds."""

    def __call__(self, *args: Any, **kwargs: Any) -> Marks:
        return detect(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
