"""Policy files: an ONNX model plus JSON metadata; loading refuses metadata that differs from robot.py.

The metadata's `robot` field names the robot the policy drives (a vpa_drake.robots spec name); a policy asked to
drive another robot (`load_policy(path, robot=H1)` with a G1 policy) is refused in one line. Policies exist for the
G1 alone so far: the observation layout (rl/obs.py) and the env are the G1's.

`<name>.onnx` maps one flat observation `obs` (N, sum(input_sizes)), the groups in `input_groups` order (see
obs.layout()), to the policy output `actions` (N, 23); joint targets = reference joint positions +
action_scale * output. `<name>.json` beside it records joint order, gains, default pose, action scale,
observation layout and control period; the model's `metadata_props` carry the same keys (each value
JSON-encoded), so a deployment stack that reads the .onnx alone has them too.

Older policies are TorchScript (`<name>.pt`, same JSON); they still load, and `convert_policy` (`vpa
export-onnx`) turns one into ONNX. TorchScript is deprecated in torch 2.13, so nothing writes it any more.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import onnx
import onnxruntime as ort
import torch
from onnxruntime.capi import onnxruntime_pybind11_state as ort_errors

from vpa_drake import robot
from vpa_drake.errors import InputError
from vpa_drake.fileio import atomic_path, write_json_atomic
from vpa_drake.rl import obs as O
from vpa_drake.robots import RobotSpec, get_robot
from vpa_drake.validation import MAX_ACTION_SCALE, check_input_file, check_number, load_json, short_error

FORMAT = "vpa-drake-policy/1"
INPUT_NAME, OUTPUT_NAME = "obs", "actions"  # the ONNX graph's input and output
_ORT_LOAD_ERRORS = (
    ort_errors.InvalidProtobuf,
    ort_errors.InvalidGraph,
    ort_errors.InvalidArgument,
    ort_errors.NoSuchFile,
    ort_errors.NotImplemented,
    ort_errors.Fail,
)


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
    """Write `path` (ONNX, `meta` in its metadata_props) and `path.json` (the same `meta`), atomically.

    The graph comes from torch.export (torch.onnx's dynamo exporter) with a dynamic batch dimension.
    """
    path = Path(path)
    if path.suffix != ".onnx":
        raise InputError(f"{path}: a policy is exported as .onnx")
    example = torch.zeros(2, sum(meta["input_sizes"]))  # batch 2: torch.export would specialise a batch of 1
    program = torch.onnx.export(
        module.cpu().eval(),
        (example,),
        dynamo=True,
        verbose=False,
        input_names=[INPUT_NAME],
        output_names=[OUTPUT_NAME],
        dynamic_shapes=({0: torch.export.Dim("batch")},),
    )
    _write(program.model_proto, meta, path)


def _write(model: onnx.ModelProto, meta: dict, path: Path) -> None:
    """`model` with `meta` as its metadata_props at `path`, and `meta` in `path.json`, each atomically."""
    del model.metadata_props[:]
    onnx.helper.set_model_props(model, {key: json.dumps(value) for key, value in meta.items()})
    with atomic_path(path) as tmp:
        tmp.write_bytes(model.SerializeToString())
    write_json_atomic(path.with_suffix(".json"), meta)


def relabel_policy(source: str | Path, target: str | Path, training: dict) -> dict:
    """Copy the policy `source` to `target` (.onnx, and its .json) with `training` as its metadata's training
    record (what made it: e.g. `vpa learn`'s base policy, clip and gate); every other key unchanged. Returns the
    new metadata."""
    source, target = Path(source), Path(target)
    if target.suffix != ".onnx":
        raise InputError(f"{target}: a policy is written as .onnx")
    meta = {**load_policy(source).meta, "training": training}
    _write(onnx.load(str(source)), meta, target)
    return meta


class Policy:
    """A loaded policy: call it on the flat observation (N, sum(input_sizes)) -> outputs (N, 23)."""

    def __init__(self, meta: dict) -> None:
        self.meta = meta

    @property
    def action_scale(self) -> float:
        """Output scale of the residual joint targets."""
        return float(self.meta["action_scale"])

    @property
    def input_groups(self) -> tuple[str, ...]:
        """Observation groups the policy reads, in input order."""
        return tuple(self.meta["input_groups"])

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        raise NotImplementedError


class OnnxPolicy(Policy):
    """An ONNX policy run by onnxruntime on the CPU."""

    def __init__(self, session: ort.InferenceSession, meta: dict) -> None:
        super().__init__(meta)
        self.session = session

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        obs = np.ascontiguousarray(x.detach().cpu().numpy(), dtype=np.float32)
        return torch.from_numpy(self.session.run([OUTPUT_NAME], {INPUT_NAME: obs})[0])


class TorchScriptPolicy(Policy):
    """An older TorchScript policy (read only: convert it with `convert_policy`)."""

    def __init__(self, module: torch.jit.ScriptModule, meta: dict) -> None:
        super().__init__(meta)
        self.module = module

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        with torch.inference_mode():
            return self.module(x)


MAX_POLICY_BYTES = 1 << 30


def policy_robot(meta: dict, path: Path) -> RobotSpec:
    """The robot a policy's metadata names (its `robot` field)."""
    try:
        return get_robot(str(meta.get("robot")))
    except InputError as err:
        raise InputError(f"{path}: {err}") from None


def _check(meta: dict, path: Path, robot: RobotSpec | None = None) -> None:
    """Raise InputError naming the first mismatch between policy metadata and robot.py (types checked first); a
    policy for another robot than `robot` (when given) is refused first, saying whose it is."""
    if not isinstance(meta, dict):
        raise InputError(f"{path}: policy metadata must be a JSON object, got {type(meta).__name__}")
    if meta.get("format") != FORMAT:
        raise InputError(f"{path}: not a {FORMAT} policy (format {meta.get('format')!r})")
    own = policy_robot(meta, path)
    if robot is not None and own is not robot:
        raise InputError(f"{path}: a policy for the {own.name} cannot drive the {robot.name}")
    if not isinstance(meta.get("kind"), str):
        raise InputError(f"{path}: metadata 'kind' must be text, got {meta.get('kind')!r}")
    groups = meta.get("input_groups")
    if not isinstance(groups, list) or not groups or any(g not in O.ALL_GROUPS for g in groups):
        raise InputError(f"{path}: metadata 'input_groups' must be a list of {list(O.ALL_GROUPS)}, got {groups!r}")
    check_number(meta.get("action_scale"), f"{path}: metadata 'action_scale'", 0.0, MAX_ACTION_SCALE, lo_open=True)
    expected = metadata(meta["kind"], tuple(groups), meta["action_scale"], {})
    if meta.get("joint_names") != expected["joint_names"]:
        raise InputError(f"{path}: joint order differs from robot.JOINT_NAMES: {meta.get('joint_names')}")
    for key in ("robot", "kp", "kd", "default_pose", "control_period_s", "input_sizes", "observation_layout"):
        if meta.get(key) != expected[key]:
            raise InputError(f"{path}: metadata {key!r} does not match this robot/observation definition")


def _load_onnx(path: Path, meta: dict, threads: int) -> OnnxPolicy:
    """An onnxruntime session on `path`; its metadata_props and shapes must agree with `meta` (the JSON)."""
    options = ort.SessionOptions()
    options.intra_op_num_threads = threads
    options.inter_op_num_threads = 1
    try:
        session = ort.InferenceSession(str(path), options, providers=["CPUExecutionProvider"])
    except _ORT_LOAD_ERRORS as err:
        raise InputError(f"{path}: not a readable ONNX model ({str(err).splitlines()[0]})") from err
    try:
        props = session.get_modelmeta().custom_metadata_map
    except UnicodeDecodeError:
        raise InputError(f"{path}: its metadata_props are not text (a damaged model)") from None
    for key in sorted(set(props) | set(meta)):
        try:
            same = key in props and key in meta and json.loads(props[key]) == meta[key]
        except json.JSONDecodeError:
            same = False
        if not same:
            raise InputError(f"{path}: metadata_props {key!r} disagrees with {path.with_suffix('.json').name}")
    inputs, outputs = session.get_inputs(), session.get_outputs()
    if (
        [i.name for i in inputs] != [INPUT_NAME]
        or inputs[0].shape[1:] != [sum(meta["input_sizes"])]
        or [o.name for o in outputs] != [OUTPUT_NAME]
        or outputs[0].shape[1:] != [robot.NUM_JOINTS]
    ):
        raise InputError(
            f"{path}: the graph is not {INPUT_NAME} (N, {sum(meta['input_sizes'])}) -> "
            f"{OUTPUT_NAME} (N, {robot.NUM_JOINTS})"
        )
    return OnnxPolicy(session, meta)


def _load_torchscript(path: Path, meta: dict, threads: int) -> TorchScriptPolicy:
    """A TorchScript policy (torch's global thread setting applies, not `threads`)."""
    try:
        module = torch.jit.load(str(path), map_location="cpu")
    except RuntimeError as err:
        raise InputError(f"{path}: not a readable TorchScript policy ({str(err).splitlines()[0]})") from err
    return TorchScriptPolicy(module, meta)


def _check_network(policy: Policy, path: Path) -> None:
    """The network takes the metadata's observation and gives 23 finite outputs (a teacher's network with a
    student's metadata does not)."""
    size = sum(policy.meta["input_sizes"])
    try:
        out = policy(torch.zeros(1, size))
    except Exception as err:  # noqa: BLE001 - TorchScript and onnxruntime raise their own error types
        raise InputError(
            f"{path}: the network does not take the metadata's {size} observation values "
            f"({short_error(err, last_line=True)})"
        ) from None
    if not isinstance(out, torch.Tensor) or tuple(out.shape) != (1, robot.NUM_JOINTS):
        shape = tuple(out.shape) if isinstance(out, torch.Tensor) else type(out).__name__
        raise InputError(f"{path}: the network gives {shape} per observation, not {robot.NUM_JOINTS} joint outputs")
    if not torch.isfinite(out).all():
        raise InputError(f"{path}: the network gives NaN or inf outputs on a zero observation")


_LOADERS = {".onnx": _load_onnx, ".pt": _load_torchscript}


def load_policy(path: str | Path, *, threads: int = 1, robot: RobotSpec | None = None) -> Policy:
    """Load a policy file (.onnx, or an older TorchScript .pt) and its metadata; refuse one made for another
    robot (`robot`, when given), joint order, gains or layout, and one whose network does not fit its metadata.

    `threads`: onnxruntime's intra-op threads; 1 by default, since the policy runs one observation at a time
    beside a simulator.
    """
    path = Path(path)
    if threads < 1:
        raise InputError(f"policy threads must be at least 1, not {threads}")
    if path.suffix not in _LOADERS:
        raise InputError(f"{path}: not a policy file (.onnx, or an older TorchScript .pt)")
    meta_path = path.with_suffix(".json")
    if not path.is_file() or not meta_path.is_file():
        raise InputError(f"policy file or its metadata missing: {path}, {meta_path}")
    meta = load_json(meta_path, "policy metadata")
    _check(meta, path, robot)
    check_input_file(path, "policy", MAX_POLICY_BYTES)
    policy = _LOADERS[path.suffix](path, meta, threads)
    _check_network(policy, path)
    return policy


def convert_policy(source: str | Path, target: str | Path) -> None:
    """Convert a TorchScript policy (`source`.pt) into ONNX (`target`.onnx, and `target`.json).

    The weights go into this project's policy module (rl.models), whose outputs must equal the TorchScript
    module's, and that module is exported as training exports it.
    """
    from vpa_drake.rl.models import exported_policy

    source = Path(source)
    if source.suffix != ".pt":
        raise InputError(f"{source}: convert a TorchScript .pt policy")
    legacy = load_policy(source)
    module = exported_policy(legacy.meta["kind"], legacy.module.state_dict(), source)
    probe = torch.randn(8, sum(legacy.meta["input_sizes"]), generator=torch.Generator().manual_seed(0))
    with torch.inference_mode():
        if not torch.equal(module(probe), legacy(probe)):
            raise InputError(f"{source}: its outputs differ from this project's {legacy.meta['kind']} module")
    export_policy(module, legacy.meta, target)
