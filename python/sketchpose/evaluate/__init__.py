"""Evaluations against ground truth: ``mocap`` poses real motion-capture frames."""

from .metrics import pa_mpjpe, procrustes
from .mocap import MARK_SETS, MocapConfig, Sample, run_mocap

__all__ = ["MARK_SETS", "MocapConfig", "Sample", "pa_mpjpe", "procrustes", "run_mocap"]
