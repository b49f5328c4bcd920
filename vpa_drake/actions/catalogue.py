"""The action catalogue (`catalogue.yaml`) as typed dataclasses; an unknown key or bad value is an InputError."""

from __future__ import annotations

import dataclasses
import types
import typing
from dataclasses import dataclass
from functools import lru_cache
from importlib.resources import files
from pathlib import Path
from typing import Any

import yaml

from vpa_drake.actions.upper import Posture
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


def _convert(tp: Any, value: Any, where: str) -> Any:
    """Convert a YAML value to the annotated type `tp`, or raise InputError naming `where`."""
    if dataclasses.is_dataclass(tp):
        return build(tp, value, where)
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        return _convert(next(a for a in args if a is not type(None)), value, where)
    if origin is tuple:
        if not isinstance(value, list):
            raise InputError(f"{where}: expected a list, got {value!r}")
        if args[-1] is not Ellipsis and len(value) != len(args):
            raise InputError(f"{where}: expected {len(args)} values, got {len(value)}")
        return tuple(_convert(args[0], v, f"{where}[{i}]") for i, v in enumerate(value))
    if origin is dict:
        if not isinstance(value, dict):
            raise InputError(f"{where}: expected a mapping, got {value!r}")
        return {str(k): _convert(args[1], v, f"{where}.{k}") for k, v in value.items()}
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise InputError(f"{where}: expected a number, got {value!r}")
        return float(value)
    if not isinstance(value, tp):
        raise InputError(f"{where}: expected {tp.__name__}, got {value!r}")
    return value


def build(cls: type, raw: Any, where: str) -> Any:
    """Build dataclass `cls` from a YAML mapping, rejecting unknown keys and missing required ones."""
    if not isinstance(raw, dict):
        raise InputError(f"{where}: expected a mapping, got {raw!r}")
    hints = typing.get_type_hints(cls)
    names = [f.name for f in dataclasses.fields(cls)]
    unknown = sorted(set(raw) - set(names))
    if unknown:
        raise InputError(f"{where}: unknown key(s) {unknown}; allowed keys: {names}")
    required = [f.name for f in dataclasses.fields(cls)
                if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING]
    missing = [n for n in required if n not in raw]
    if missing:
        raise InputError(f"{where}: missing required key(s) {missing}")
    return cls(**{k: _convert(hints[k], v, f"{where}.{k}") for k, v in raw.items()})


def parse_catalogue(raw: Any, where: str) -> Catalogue:
    """Build a Catalogue from the parsed YAML document and check its cross references."""
    if not isinstance(raw, dict):
        raise InputError(f"{where}: expected a mapping at the top level")
    entries = raw.get("actions")
    if not isinstance(entries, list):
        raise InputError(f"{where}: 'actions' must be a list")
    actions = [build(Action, e, f"{where}: actions[{i}]") for i, e in enumerate(entries)]
    doc = dict(raw, actions={a.name: a for a in actions})
    if len(doc["actions"]) != len(actions):
        raise InputError(f"{where}: duplicate action names")
    hints = typing.get_type_hints(Catalogue)
    unknown = sorted(set(doc) - set(hints))
    if unknown:
        raise InputError(f"{where}: unknown top-level key(s) {unknown}; allowed: {sorted(hints)}")
    cat = Catalogue(
        fps=_convert(float, doc.get("fps"), f"{where}: fps"),
        postures=_convert(hints["postures"], doc.get("postures"), f"{where}: postures"),
        actions=doc["actions"],
        suites=_convert(hints["suites"], doc.get("suites", {}), f"{where}: suites"),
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
