"""Policy files: a TorchScript module plus JSON metadata; loading refuses metadata that differs from robot.py.

`<name>.pt` maps one flat observation (the groups in `input_groups` order, see obs.layout()) to the policy
output; joint targets = reference joint positions + action_scale * output. `<name>.json` beside it records
joint order, gains, default pose, action scale, observation layout and control period.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import torch

from vpa_drake import robot
from vpa_drake.errors import InputError
from vpa_drake.fileio import atomic_path, write_json_atomic
from vpa_drake.rl import obs as O

FORMAT = "vpa-drake-policy/1"


def metadata(kind: str, input_groups: tuple[str, ...], action_scale: float, training: dict) -> dict:
    """The metadata of a policy file (checked against robot.py on load)."""
    return {
        "format": FORMAT,
        "kind": kind,
        "robot": robot.ROBOT_NAME,
        "joint_names": list(robot.JOINT_NAMES),
        "kp": [robot.KP[n] for n in robot.JOINT_NAMES],
        "kd": [robot.KD[n] for n in robot.JOINT_NAMES],
        "default_pose": robot.as_vector(robot.DEFAULT_POSE).tolist(),
        "action_scale": action_scale,
        "action": "joint target = reference joint position (next control step) + action_scale * output",
        "control_period_s": robot.CONTROL_PERIOD_S,
        "input_groups": list(input_groups),
        "input_sizes": [O.group_size(g) for g in input_groups],
        "observation_layout": O.layout(),
        "training": training,
    }


def export_policy(module: torch.nn.Module, meta: dict, path: str | Path) -> None:
    """Write `path` (TorchScript) and `path.json` (metadata), atomically."""
    path = Path(path)
    scripted = torch.jit.script(module.cpu().eval())
    with atomic_path(path) as tmp:
        scripted.save(str(tmp))
    write_json_atomic(path.with_suffix(".json"), meta)


@dataclass
class Policy:
    """A loaded policy: call it on the flat observation (N, sum(input_sizes)) -> outputs (N, 23)."""

    module: torch.jit.ScriptModule
    meta: dict

    @property
    def action_scale(self) -> float:
        """Output scale of the residual joint targets."""
        return float(self.meta["action_scale"])

    @property
    def input_groups(self) -> tuple[str, ...]:
        """Observation groups the policy reads, in input order."""
        return tuple(self.meta["input_groups"])

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        with torch.inference_mode():
            return self.module(x)


def _check(meta: dict, path: Path) -> None:
    """Raise InputError naming the first mismatch between policy metadata and robot.py."""
    expected = metadata(meta.get("kind", ""), tuple(meta.get("input_groups", ())), meta.get("action_scale", 0.0), {})
    if meta.get("format") != FORMAT:
        raise InputError(f"{path}: not a {FORMAT} policy (format {meta.get('format')!r})")
    if meta.get("joint_names") != expected["joint_names"]:
        raise InputError(f"{path}: joint order differs from robot.JOINT_NAMES: {meta.get('joint_names')}")
    for key in ("robot", "kp", "kd", "default_pose", "control_period_s", "input_sizes", "observation_layout"):
        if meta.get(key) != expected[key]:
            raise InputError(f"{path}: metadata {key!r} does not match this robot/observation definition")


def load_policy(path: str | Path) -> Policy:
    """Load a policy file and its metadata; refuse one made for another joint order, gains or layout."""
    path = Path(path)
    meta_path = path.with_suffix(".json")
    if not path.is_file() or not meta_path.is_file():
        raise InputError(f"policy file or its metadata missing: {path}, {meta_path}")
    try:
        meta = json.loads(meta_path.read_text())
    except json.JSONDecodeError as err:
        raise InputError(f"{meta_path}: invalid JSON ({err})") from err
    _check(meta, path)
    return Policy(torch.jit.load(str(path), map_location="cpu"), meta)
