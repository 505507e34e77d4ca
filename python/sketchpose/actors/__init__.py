"""Bundled actors and the anthropometric tables they are built from."""

from sketchpose.actors.default import DEFAULT_MASS_KG, DEFAULT_ROLES, DEFAULT_STATURE_M, default_joints
from sketchpose.actors.prior import limb_priors

__all__ = ["DEFAULT_MASS_KG", "DEFAULT_ROLES", "DEFAULT_STATURE_M", "default_joints", "limb_priors"]
