"""ONNX policies: the converter from TorchScript (parity on a real MuJoCo rollout), metadata, refusals."""

import json

import onnx
import pytest
import torch

from vpa_drake import robot
from vpa_drake.cli import main
from vpa_drake.errors import InputError
from vpa_drake.paths import models_dir
from vpa_drake.retarget import RobotMotion
from vpa_drake.rl import obs as O
from vpa_drake.rl.export import Policy, export_policy, load_policy, metadata
from vpa_drake.rl.track import rollout_policy

PARITY = 1e-5  # max |ONNX - torch| over every output of every recorded observation


class RecordingPolicy(Policy):
    """Runs `inner` and keeps every observation batch it is given."""

    def __init__(self, inner: Policy) -> None:
        super().__init__(inner.meta)
        self.inner = inner
        self.observations: list[torch.Tensor] = []

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        self.observations.append(x.clone())
        return self.inner(x)


def load_torchscript(path) -> Policy:
    """An older .pt policy; torch 2.13 flags torch.jit.load as deprecated, which is why the files are ONNX now."""
    with pytest.warns(DeprecationWarning, match="torch.jit.load"):
        return load_policy(path)


def recorded_observations(policy: Policy, seconds: float = 2.0) -> torch.Tensor:
    """The observations `policy` sees tracking the first `seconds` of pipe_carry in MuJoCo (N, obs)."""
    clip = RobotMotion.load(models_dir() / "motions/eight/pipe_carry.npz")
    n = int(seconds * clip.fps)
    short = RobotMotion(clip.qpos[:n], clip.qvel[:n], clip.keypoints[:n], clip.fps, clip.source)
    recorder = RecordingPolicy(policy)
    evaluation, extras = rollout_policy(recorder, short)
    assert not extras["terminated"], extras["termination"]  # a real rollout, not a fall's first frames
    return torch.cat(recorder.observations)


def test_export_onnx_command_converts_a_torchscript_policy_with_its_metadata(torchscript_student, tmp_path, capsys):
    source = torchscript_student
    target = tmp_path / "student.onnx"
    with pytest.warns(DeprecationWarning, match="torch.jit.load"):
        assert main(["export-onnx", "--policy", str(source), "-o", str(target)]) == 0
    meta = json.loads(source.with_suffix(".json").read_text())
    assert json.loads(target.with_suffix(".json").read_text()) == meta
    props = {p.key: json.loads(p.value) for p in onnx.load(target).metadata_props}
    assert props == meta
    onnx_policy = load_policy(target)
    obs = recorded_observations(onnx_policy)
    assert obs.shape == (99, sum(meta["input_sizes"]))  # 100 frames: 99 control steps
    expected = load_torchscript(source)(obs)
    assert expected.abs().max() > 0.1  # outputs of a trained policy, not all near zero
    assert (onnx_policy(obs) - expected).abs().max() <= PARITY
    assert (onnx_policy(obs[-1:]) - expected[-1:]).abs().max() <= PARITY  # one at a time, as Drake runs it

    assert main(["export-onnx", "--policy", str(target), "-o", str(tmp_path / "again.onnx")]) == 2
    assert "convert a TorchScript .pt policy" in capsys.readouterr().err


def write_linear(path) -> str:
    groups = O.STUDENT_GROUPS
    export_policy(
        torch.nn.Linear(sum(O.group_size(g) for g in groups), robot.NUM_JOINTS),
        metadata("student", groups, 0.25, {}),
        path,
    )
    return str(path)


def test_onnx_metadata_props_must_agree_with_the_json(tmp_path):
    path = write_linear(tmp_path / "p.onnx")
    meta = json.loads((tmp_path / "p.json").read_text())
    meta["action_scale"] = 0.5  # robot.py does not fix it: only the model's own copy can disagree
    (tmp_path / "p.json").write_text(json.dumps(meta))
    with pytest.raises(InputError, match=r"p.onnx: metadata_props 'action_scale' disagrees with p.json"):
        load_policy(path)


def test_bad_policy_files_are_refused_in_one_line(tmp_path):
    path = write_linear(tmp_path / "p.onnx")
    (tmp_path / "junk.onnx").write_bytes(b"not a model")
    (tmp_path / "junk.json").write_text((tmp_path / "p.json").read_text())
    with pytest.raises(InputError, match="junk.onnx: not a readable ONNX model") as err:
        load_policy(tmp_path / "junk.onnx")
    assert "\n" not in str(err.value)
    (tmp_path / "p.txt").write_text("")
    with pytest.raises(InputError, match="not a policy file"):
        load_policy(tmp_path / "p.txt")
    with pytest.raises(InputError, match=r"exported as \.onnx"):
        write_linear(tmp_path / "q.pt")
    with pytest.raises(InputError, match="threads"):
        load_policy(path, threads=0)
    model = onnx.load(path)  # a graph with another input name than the one every caller feeds
    model.graph.input[0].name = "x"
    for node in model.graph.node:
        node.input[:] = ["x" if name == "obs" else name for name in node.input]
    onnx.save(model, tmp_path / "renamed.onnx")
    (tmp_path / "renamed.json").write_text((tmp_path / "p.json").read_text())
    with pytest.raises(InputError, match=r"renamed.onnx: the graph is not obs \(N, 900\) -> actions \(N, 23\)"):
        load_policy(tmp_path / "renamed.onnx")


def test_a_g1_policy_is_refused_on_the_h1_in_one_line(tmp_path):
    from vpa_drake.robots import G1, H1

    path = write_linear(tmp_path / "p.onnx")
    assert load_policy(path, robot=G1).meta["robot"] == "g1_23dof"
    with pytest.raises(InputError, match="p.onnx: a policy for the g1_23dof cannot drive the h1_19dof") as err:
        load_policy(path, robot=H1)
    assert "\n" not in str(err.value)
    meta = json.loads((tmp_path / "p.json").read_text())
    (tmp_path / "p.json").write_text(json.dumps(meta | {"robot": "atlas"}))
    with pytest.raises(InputError, match="unknown robot 'atlas'"):
        load_policy(path)


def test_onnxruntime_session_is_single_threaded_unless_asked(tmp_path):
    path = write_linear(tmp_path / "p.onnx")
    options = load_policy(path).session.get_session_options()
    assert (options.intra_op_num_threads, options.inter_op_num_threads) == (1, 1)
    assert load_policy(path, threads=2).session.get_session_options().intra_op_num_threads == 2


def test_a_relabelled_policy_keeps_its_graph_and_metadata_but_its_training_record(tmp_path):
    from vpa_drake.rl.export import relabel_policy

    source = load_policy(models_dir() / "policy/student.onnx")
    meta = relabel_policy(models_dir() / "policy/student.onnx", tmp_path / "adapted.onnx", {"made_by": "a test"})
    copy = load_policy(tmp_path / "adapted.onnx")  # metadata_props and the JSON agree, or this refuses it
    assert copy.meta == meta and meta["training"] == {"made_by": "a test"}
    assert {k: v for k, v in meta.items() if k != "training"} == {
        k: v for k, v in source.meta.items() if k != "training"
    }
    x = torch.randn(4, sum(meta["input_sizes"]), generator=torch.Generator().manual_seed(0))
    assert torch.equal(copy(x), source(x))
    with pytest.raises(InputError, match=".onnx"):
        relabel_policy(models_dir() / "policy/student.onnx", tmp_path / "adapted.pt", {})
