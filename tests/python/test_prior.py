"""The learned pose prior: its file, its split, and the core scoring poses as the file's
mixtures say (computed here from the covariances with SciPy, not from the core's factors)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from scipy.special import logsumexp
from scipy.stats import multivariate_normal

import sketchpose as sp
from sketchpose import _native
from sketchpose.actors import DEFAULT_ROLES
from sketchpose.actors.prior import PRIOR_PATH, limb_features, limb_priors
from sketchpose.rigs.roles import assign_roles

SHARED_BVH = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "bvh"


def _file() -> dict:
    return json.loads(PRIOR_PATH.read_text(encoding="utf-8"))


def test_the_mixtures_are_densities() -> None:
    for kind, m in _file()["mixtures"].items():
        w = np.asarray(m["weights"])
        assert np.all(w > 0) and w.sum() == pytest.approx(1.0), kind
        for cov in m["covariances"]:
            cov = np.asarray(cov)
            np.testing.assert_allclose(cov, cov.T, atol=1e-12)
            assert np.linalg.eigvalsh(cov).min() > 0, kind


def test_the_training_clips_and_the_held_out_ones_are_apart() -> None:
    provenance = _file()["provenance"]
    train, held = set(provenance["train_clips"]), set(provenance["held_out_clips"])
    assert train and held and not train & held
    if SHARED_BVH.is_dir():  # every shared clip is on one side
        shared = {f"{p.parent.name}/{p.name}" for p in SHARED_BVH.glob("*/*.bvh")}
        assert shared == train | held


def test_the_default_actors_roles_are_the_ones_its_names_give() -> None:
    actor = sp.Actor.default()
    named = {actor.names[i]: r for i, r in assign_roles(actor.names, actor.parents).items()}
    assert named == DEFAULT_ROLES


def test_an_actor_without_roles_has_no_prior() -> None:
    actor = sp.Actor.default()
    assert len(limb_priors(actor.names, actor.roles)) == 4
    assert limb_priors(actor.names, {}) == []


def _surprise(kind: str, f: np.ndarray) -> float:
    """The negative log density above the floor (the best component mean's), from the file."""
    m = _file()["mixtures"][kind]
    parts = list(zip(m["weights"], m["means"], m["covariances"], strict=True))

    def nll(x: np.ndarray) -> float:
        return -float(logsumexp([np.log(w) + multivariate_normal(mu, cov).logpdf(x) for w, mu, cov in parts]))

    floor = min(nll(np.asarray(mu)) for _, mu, _ in parts)
    return max(0.0, nll(f) - floor)


def test_the_core_scores_a_pose_as_the_files_mixtures_do() -> None:
    actor = sp.Actor.default()
    index = {r: actor.index(n) for n, r in actor.roles.items()}
    rest = np.array([j["rest_rotation"] for j in actor.joints])
    rng = np.random.default_rng(3)
    limbs = ["LeftHand", "RightHand", "LeftFoot", "RightFoot"]
    chains = [actor.chain(t) for t in limbs]
    for _ in range(5):
        local = rest.copy()
        for chain in chains:  # each limb joint turned at random, limits or not
            for name in chain:
                i = actor.index(name)
                local[i] = (
                    Rotation.from_quat(local[i]) * Rotation.from_rotvec(rng.normal(0, 0.6, 3))
                ).as_quat()
        positions, _ = actor.forward(local)
        expected = sum(_surprise(kind, f) for (kind, _), f in limb_features(positions, index).items())
        *_, prior_j = _native.plausibility(
            actor.skeleton,
            rest,
            local,
            np.array([0.0, 0.0, 0.0, 1.0]),
            np.zeros(3),
            [actor.index(t) for t in limbs],
        )
        assert prior_j == pytest.approx(_native.PRIOR_J_PER_NAT * expected, rel=1e-6, abs=1e-9)


def test_a_left_limb_and_its_mirror_image_score_alike() -> None:
    """The right limb, mirrored through the body's midplane, is read as the left one."""
    actor = sp.Actor.default()
    index = {r: actor.index(n) for n, r in actor.roles.items()}
    positions = actor.rest_positions()
    rng = np.random.default_rng(5)
    positions = positions + rng.normal(0, 0.05, positions.shape)
    mirrored = positions * [-1.0, 1.0, 1.0]
    swap = {
        r: index[("r" + r[1:]) if r.startswith("l_") else ("l" + r[1:]) if r.startswith("r_") else r]
        for r in index
    }
    f, g = limb_features(positions, index), limb_features(mirrored, swap)
    for kind in ("arm", "leg"):
        np.testing.assert_allclose(f[(kind, "l")], g[(kind, "r")], atol=1e-12)
