"""The committed split of the motion library: whole source groups held out of every learned stage.

`models/library/split.yaml` names the held-out groups (vpa_drake/library/sources.py gives each source its group).
A clip derived from a source (a mirrored or time-scaled copy) has the source's split.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from vpa_drake.config import load_typed
from vpa_drake.errors import InputError
from vpa_drake.paths import models_dir

TRAIN, HELDOUT = "train", "heldout"
SPLIT_FILE = "library/split.yaml"  # under models/


@dataclass(frozen=True)
class Split:
    """Held-out source groups (the rest is train)."""

    heldout_groups: tuple[str, ...] = ()

    def of(self, group: str) -> str:
        """ "heldout" or "train" for a source group."""
        return HELDOUT if group in self.heldout_groups else TRAIN


def load_split(path: str | Path | None = None) -> Split:
    """The committed split (default models/library/split.yaml)."""
    return load_typed(Split, models_dir() / SPLIT_FILE if path is None else path)


def refuse_heldout(paths: list[Path], where: str, split: Split | None = None) -> None:
    """An InputError naming every file in `paths` whose source the split holds out: no learned stage trains on
    one. Generated clips (the catalogue's) belong to no held-out group."""
    from vpa_drake.library.sources import shared_group

    split = load_split() if split is None else split
    held = [f"{p} ({shared_group(p)})" for p in paths if split.of(shared_group(p)) == HELDOUT]
    if held:
        raise InputError(f"{where}: held out by {SPLIT_FILE} (no learned stage trains on it): {', '.join(held)}")
