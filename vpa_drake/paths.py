"""Where installed data lives: models/ and systems/ install as vpa_drake.models / vpa_drake.systems."""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path


def models_dir() -> Path:
    """The models/ folder (robot descriptions, trained weights)."""
    return Path(str(files("vpa_drake.models")))


def systems_dir() -> Path:
    """The systems/ folder (Drake scenario YAML files)."""
    return Path(str(files("vpa_drake.systems")))
