"""The action catalogue (`catalogue.yaml`) as typed dataclasses; an unknown key or bad value is an InputError."""

from __future__ import annotations

import typing
from dataclasses import dataclass
from functools import lru_cache
from importlib.resources import files
from pathlib import Path
from typing import Any

import yaml

from vpa_drake.actions.upper import Posture
from vpa_drake.config import from_data, value_of
from vpa_drake.errors import InputError

SOURCES = ("parametric", "recording")
LOAD_SIDES = ("random", "left", "right", "both")
RECORDING_USES = ("whole", "lower")


@dataclass(frozen=True)
class LowerSpec:
    """Lower body of an action: gait mode, pace range (x natural cadence), excursion scale, task cycle."""

    mode: str = "walk"
    pace: tuple[float, float] = (0.9, 1.1)
    amplitude: float = 1.0
    cycle_hz: float = 0.0
    squat_depth: float = 0.0


@dataclass(frozen=True)
class Recording:
    """A real recording under the shared data folder: the whole clip, or its lower body under the posture."""

    file: str
    use: str = "whole"
    start_s: float = 0.0
    end_s: float | None = None

    def __post_init__(self) -> None:
        if self.use not in RECORDING_USES:
            raise InputError(f"recording use {self.use!r} unknown; expected one of {RECORDING_USES}")


@dataclass(frozen=True)
class Action:
    """One catalogue entry."""

    name: str
    description: str
    body_parts: tuple[str, ...]
    lower: LowerSpec
    posture: str
    source: str = "parametric"
    evaluated: bool = False
    load_side: str = "random"
    duration_s: tuple[float, float] = (6.0, 9.0)
    recording: Recording | None = None

    def __post_init__(self) -> None:
        if self.source not in SOURCES:
            raise InputError(f"action {self.name}: source {self.source!r} unknown; expected one of {SOURCES}")
        if self.source == "recording" and self.recording is None:
            raise InputError(f"action {self.name}: source is 'recording' but no recording is given")
        if self.load_side not in LOAD_SIDES:
            raise InputError(f"action {self.name}: load_side {self.load_side!r} unknown; expected {LOAD_SIDES}")
        lo, hi = self.duration_s
        if not 0 < lo <= hi:
            raise InputError(f"action {self.name}: duration_s must be 0 < min <= max, got {self.duration_s}")


@dataclass(frozen=True)
class Catalogue:
    """All actions, the postures they use, and named suites."""

    fps: float
    postures: dict[str, Posture]
    actions: dict[str, Action]
    suites: dict[str, tuple[str, ...]]

    def action(self, name: str) -> Action:
        """The entry called `name`; InputError listing the known names otherwise."""
        if name not in self.actions:
            raise InputError(f"unknown action {name!r}; known actions: {', '.join(self.actions)}")
        return self.actions[name]

    def suite(self, name: str) -> tuple[str, ...]:
        """Action names of a named suite."""
        if name not in self.suites:
            raise InputError(f"unknown suite {name!r}; known suites: {', '.join(self.suites)}")
        return self.suites[name]


def parse_catalogue(raw: Any, where: str) -> Catalogue:
    """Build a Catalogue from the parsed YAML document and check its cross references."""
    if not isinstance(raw, dict):
        raise InputError(f"{where}: expected a mapping at the top level")
    entries = raw.get("actions")
    if not isinstance(entries, list):
        raise InputError(f"{where}: 'actions' must be a list")
    actions = [from_data(Action, e, f"{where}: actions[{i}]") for i, e in enumerate(entries)]
    doc = dict(raw, actions={a.name: a for a in actions})
    if len(doc["actions"]) != len(actions):
        raise InputError(f"{where}: duplicate action names")
    hints = typing.get_type_hints(Catalogue)
    unknown = sorted(set(doc) - set(hints))
    if unknown:
        raise InputError(f"{where}: unknown top-level key(s) {unknown}; allowed: {sorted(hints)}")
    cat = Catalogue(
        fps=value_of(float, doc.get("fps"), f"{where}: fps"),
        postures=value_of(hints["postures"], doc.get("postures"), f"{where}: postures"),
        actions=doc["actions"],
        suites=value_of(hints["suites"], doc.get("suites", {}), f"{where}: suites"),
    )
    for a in actions:
        if a.posture not in cat.postures:
            raise InputError(f"{where}: action {a.name} uses unknown posture {a.posture!r}")
    for suite, names in cat.suites.items():
        for n in names:
            if n not in cat.actions:
                raise InputError(f"{where}: suite {suite} lists unknown action {n!r}")
    return cat


def read_catalogue(path: str | Path) -> Catalogue:
    """Load a catalogue YAML file (safe_load)."""
    try:
        raw = yaml.safe_load(Path(path).read_text())
    except (OSError, yaml.YAMLError) as err:
        raise InputError(f"{path}: cannot read catalogue ({err})") from err
    return parse_catalogue(raw, str(path))


@lru_cache(maxsize=1)
def catalogue() -> Catalogue:
    """The packaged catalogue."""
    return read_catalogue(Path(str(files("vpa_drake.actions").joinpath("catalogue.yaml"))))
