"""``sequence.swap``: a detector's left/right slips renamed back, nothing else touched."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from support.sequence_clip import clip_marks

from sketchpose.sequence import MarkedFrames, SequenceOptions, parse_marks, solve_sequence
from sketchpose.sequence.marks import marks_of
from sketchpose.sequence.swap import mirror_names, mirrored_request, unswap

CLIP = Path(__file__).resolve().parents[2] / "testdata" / "rigs" / "cmu_jumping_jacks_excerpt_30fps.bvh"


@pytest.fixture(scope="module")
def clip():
    c = clip_marks(CLIP, 40)
    return c, parse_marks([json.dumps(line) for line in c.lines])


def slipped(marked: MarkedFrames, names: dict[str, str], frames: set[int]) -> MarkedFrames:
    requests = [mirrored_request(r, names) if t in frames else r for t, r in enumerate(marked.requests)]
    return MarkedFrames(marked.header, requests, marked.interpolated)


def same_marks(a: MarkedFrames, b: MarkedFrames) -> bool:
    return all(
        marks_of(x).keys() == marks_of(y).keys()
        and np.allclose(
            [marks_of(x)[k] for k in marks_of(x)], [marks_of(y)[k] for k in marks_of(x)], atol=1e-9
        )
        for x, y in zip(a.requests, b.requests, strict=True)
    )


def test_the_mirror_names_pair_each_side_with_the_other(clip) -> None:
    c, _ = clip
    names = mirror_names(c.actor)
    assert names and all(names[names[n]] == n and names[n] != n for n in names)
    roles = c.actor.roles
    assert all(roles[n][2:] == roles[m][2:] and roles[n][:2] != roles[m][:2] for n, m in names.items())


def test_slipped_frames_are_renamed_back_and_only_they(clip) -> None:
    c, marked = clip
    frames = {5, 6, 7, 8, 20}
    fixed, swapped = unswap(c.actor, slipped(marked, mirror_names(c.actor), frames))
    assert {t for t, s in enumerate(swapped) if s} == frames
    assert same_marks(fixed, marked)


def test_clean_marks_and_a_sequence_seen_from_behind_keep_their_labels(clip) -> None:
    c, marked = clip
    same, swapped = unswap(c.actor, marked)
    assert same is marked and not any(swapped)
    behind = slipped(marked, mirror_names(c.actor), set(range(len(marked))))
    kept, swapped = unswap(c.actor, behind)
    assert kept is behind and not any(swapped)


def test_frames_between_keyframes_are_interpolated_from_the_renamed_marks() -> None:
    c = clip_marks(CLIP, 21, keyframe_every=4)
    marked = parse_marks([json.dumps(line) for line in c.lines])
    assert marked.interpolated[5] and not marked.interpolated[4] and not marked.interpolated[8]
    fixed, swapped = unswap(c.actor, slipped(marked, mirror_names(c.actor), {8}))
    assert swapped[8] and sum(swapped) == 1
    assert same_marks(fixed, marked)  # frame 5 lies between 4 and 8 as it did


def test_a_sequence_with_slips_is_posed_as_without_them(clip) -> None:
    c, marked = clip
    frames = {10, 11, 12}
    options = SequenceOptions(workers=1)
    clean = solve_sequence(c.actor, marked, options)
    fixed = solve_sequence(c.actor, slipped(marked, mirror_names(c.actor), frames), options)
    assert [f.swapped for f in fixed.frames] == [t in frames for t in range(len(marked))]
    for a, b in zip(clean.frames, fixed.frames, strict=True):
        np.testing.assert_allclose(a.positions, b.positions, atol=1e-6)
    kept = solve_sequence(
        c.actor, slipped(marked, mirror_names(c.actor), frames), SequenceOptions(workers=1, unswap=False)
    )
    moved = max(np.abs(kept.frames[t].positions - clean.frames[t].positions).max() for t in frames)
    assert moved > 0.05  # without the renaming the slipped frames are posed otherwise
