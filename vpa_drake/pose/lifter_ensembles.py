"""Lifter ensembles: independently trained lifters of one shape averaged into one checkpoint, every member and
the ensemble scored on the same held-out batches."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vpa_drake.errors import InputError
from vpa_drake.pose.lifter_clips import training_poses
from vpa_drake.pose.lifter_training import TrainLifterConfig, held_out_mm, validation_batches
from vpa_drake.pose.lifting import LifterEnsemble, lifter_from_checkpoint, read_checkpoint, save_lifter


def combine_lifters(
    paths: list[Path], out: Path, mocap_dirs: tuple[Path, ...], seed: int = 0, held_out_clips: tuple[str, ...] = ()
) -> dict:
    """Average independently trained lifters into one ensemble checkpoint; score every member and the
    ensemble on the same held-out batches (`validation_batches` of `seed`, `held_out_clips` held out as the members
    were trained). Returns those scores (mm)."""
    checkpoints = [read_checkpoint(p) for p in paths]
    members = [lifter_from_checkpoint(c, str(p)) for c, p in zip(checkpoints, paths, strict=False)]
    if any(isinstance(m, LifterEnsemble) for m in members) or len(members) < 2:
        raise InputError("combine at least two single lifters (not ensembles)")
    ensemble = LifterEnsemble(members)
    config = TrainLifterConfig(mocap_dirs=mocap_dirs, seed=seed, lifter=ensemble.config, held_out_clips=held_out_clips)
    poses, held, _, _ = training_poses(config, np.random.default_rng(seed))
    batches = validation_batches(config, poses, held)
    scores = {str(p): held_out_mm(m, batches) for p, m in zip(paths, members, strict=False)}
    scores["ensemble"] = held_out_mm(ensemble, batches)
    save_lifter(ensemble, out, {"members": [c["meta"] for c in checkpoints], "held_out_mpjpe_mm": scores})
    return scores
