"""Fit the pose prior (``python/sketchpose/actors/pose_prior.json``) to motion capture.

Every other frame of the TRAINING clips (the folders in ``TRAIN``, under the data folder
given) is read with its rig's own roles, each limb's features taken as
``sketchpose.actors.prior.limb_features`` defines them (right limbs mirrored onto the
left), and a Gaussian mixture of ``--components`` full-covariance components is fitted
per kind of limb by expectation-maximisation (k-means++ start, seeded: the same data give
the same file). The clips in the other folders are held out: ``sketchpose eval mocap``
reports them apart.

No library fits it here: scikit-learn's ``GaussianMixture`` would, but it is a large
dependency for forty lines that run once, offline.

    .venv/bin/python scripts/fit_pose_prior.py ../shared/data/bvh -o python/sketchpose/actors/pose_prior.json
"""

from __future__ import annotations

import argparse
import datetime
import json
from pathlib import Path

import numpy as np

from sketchpose.actor import Actor
from sketchpose.actors.prior import LIMBS, limb_features, role_joints
from sketchpose.rigs import frame_placement

TRAIN = ("animated_drawings_fair1", "cmu_iclone_cc_rig")
"""The folders of the clips the prior is fitted on; every other clip is held out."""

REGULARISATION = 0.01
"""Added to each covariance's diagonal (a variance, per unit-vector coordinate): a
component on a nearly still limb would otherwise collapse, and a wider one gives poses
unlike any in the clips a gentler, smoother surprise."""


def _features(path: Path, step: int) -> dict[str, list[np.ndarray]]:
    actor = Actor.load(path)
    binding = actor.binding
    assert binding is not None
    joint_of = role_joints(actor.names, binding.roles)
    out: dict[str, list[np.ndarray]] = {k: [] for k in LIMBS}
    bvh = binding.rig.source
    for frame in range(1, len(bvh.motion), step):
        local, shift = frame_placement(binding, *bvh.frame(frame))
        positions, _ = actor.forward(local, None, shift)
        for (kind, _side), f in limb_features(positions, joint_of).items():
            out[kind].append(f)
    return out


def _log_gauss(x: np.ndarray, mean: np.ndarray, cov: np.ndarray) -> np.ndarray:
    lower = np.linalg.cholesky(cov)
    z = np.linalg.solve(lower, (x - mean).T)
    return -0.5 * (z**2).sum(0) - np.log(np.diag(lower)).sum() - 0.5 * len(mean) * np.log(2 * np.pi)


def fit_mixture(
    x: np.ndarray, k: int, iterations: int, seed: int, regularisation: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Weights ``(k,)``, means ``(k, d)`` and covariances ``(k, d, d)`` by EM."""
    rng = np.random.default_rng(seed)
    n, d = x.shape
    centres = [x[rng.integers(n)]]
    for _ in range(k - 1):  # k-means++: each next centre far from those chosen
        d2 = np.min([((x - c) ** 2).sum(1) for c in centres], axis=0)
        centres.append(x[rng.choice(n, p=d2 / d2.sum())])
    means = np.array(centres)
    covs = np.array([np.cov(x.T) + regularisation * np.eye(d)] * k)
    weights = np.full(k, 1.0 / k)
    for _ in range(iterations):
        log_r = np.stack([_log_gauss(x, means[j], covs[j]) + np.log(weights[j]) for j in range(k)], axis=1)
        log_r -= log_r.max(axis=1, keepdims=True)
        r = np.exp(log_r)
        r /= r.sum(axis=1, keepdims=True)
        nk = r.sum(axis=0) + 1e-12
        weights = nk / n
        means = (r.T @ x) / nk[:, None]
        for j in range(k):
            y = x - means[j]
            covs[j] = (r[:, j, None] * y).T @ y / nk[j] + regularisation * np.eye(d)
    return weights, means, covs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("data", type=Path, help="the folder of BVH clips (../shared/data/bvh)")
    parser.add_argument("-o", "--output", type=Path, required=True)
    parser.add_argument("--components", type=int, default=8)
    parser.add_argument("--iterations", type=int, default=200)
    parser.add_argument("--step", type=int, default=2, help="take every STEP-th frame")
    parser.add_argument(
        "--regularisation",
        type=float,
        default=REGULARISATION,
        help="added to each covariance's diagonal (default %(default)s)",
    )
    args = parser.parse_args()
    clips = sorted(args.data.glob("*/*.bvh"))
    train = [c for c in clips if c.parent.name in TRAIN]
    held_out = [c for c in clips if c.parent.name not in TRAIN]
    data: dict[str, list[np.ndarray]] = {k: [] for k in LIMBS}
    for clip in train:
        for kind, rows in _features(clip, args.step).items():
            data[kind].extend(rows)
    mixtures = {}
    for kind, rows in data.items():
        w, m, c = fit_mixture(np.array(rows), args.components, args.iterations, 0, args.regularisation)
        mixtures[kind] = {
            "samples": len(rows),
            "weights": w.tolist(),
            "means": m.tolist(),
            "covariances": c.tolist(),
        }
    out = {
        "format_version": 1,
        "description": "Gaussian mixtures over a limb's two bone directions in the torso frame "
        "(sketchpose.actors.prior.limb_features); right limbs mirrored onto the left.",
        "provenance": {
            "command": "scripts/fit_pose_prior.py ../shared/data/bvh "
            f"--components {args.components} --iterations {args.iterations} --step {args.step} "
            f"--regularisation {args.regularisation}",
            "fitted_on": datetime.date.today().isoformat(),
            "train_clips": [f"{c.parent.name}/{c.name}" for c in train],
            "held_out_clips": [f"{c.parent.name}/{c.name}" for c in held_out],
            "licences": "derived from the clips (../shared/data/LICENSES.md): the CMU motions "
            "(iClone retargets) under CMU's terms, no restriction: 'The data used in this project was "
            "obtained from mocap.cs.cmu.edu. The database was created with funding from NSF "
            "EIA-0196217.'; the AnimatedDrawings fair1 motions under the MIT licence (Meta Platforms)",
        },
        "mixtures": mixtures,
    }
    args.output.write_text(json.dumps(out, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {args.output}: " + ", ".join(f"{k} {v['samples']} samples" for k, v in mixtures.items()))


if __name__ == "__main__":
    main()
