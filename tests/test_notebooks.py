"""Every notebook in notebooks/ executes (nbclient) on short outputs made here, and shows at least one plot."""

import shutil
from pathlib import Path

import nbformat
import numpy as np
import pytest
from nbclient import NotebookClient

from vpa_drake.actions import make_action
from vpa_drake.fileio import write_json_atomic
from vpa_drake.paths import models_dir
from vpa_drake.retarget.evaluate import mpjpe_groups
from vpa_drake.retarget.motion import RobotMotion
from vpa_drake.retarget.targets import make_targets
from vpa_drake.sim.verify import verify

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
VERIFY_NOTEBOOKS = ("contact_and_cop", "slip_and_air_time", "mujoco_vs_drake")
ACTION = "flagger_signaling"


@pytest.fixture(scope="module")
def verify_dir(tmp_path_factory) -> Path:
    """`vpa verify` of the zero policy (falls within ~1 s) on one action, in both simulators."""
    from sim.test_policy_system import ZeroPolicy, write_policy  # tests/ is on sys.path (rootdir import)

    root = tmp_path_factory.mktemp("notebooks")
    policy = write_policy(root / "zero.onnx", module=ZeroPolicy())
    verify(policy, simulators=("drake", "mujoco"), output_dir=root / "verify", actions=[ACTION], record=False)
    return root / "verify"


def execute(name: str, monkeypatch, **env: str) -> list[dict]:
    """Run notebooks/<name>.ipynb with `env` set (the kernel inherits it); its code cells' outputs."""
    for key, value in env.items():
        monkeypatch.setenv(key, value)
    nb = nbformat.read(NOTEBOOKS / f"{name}.ipynb", as_version=4)
    NotebookClient(nb, timeout=120, kernel_name="python3", resources={"metadata": {"path": str(NOTEBOOKS)}}).execute()
    return [o for cell in nb.cells if cell.cell_type == "code" for o in cell.outputs]


def images(outputs: list[dict]) -> int:
    return sum("image/png" in o.get("data", {}) for o in outputs)


def text(outputs: list[dict]) -> str:
    return "".join(o.get("text", "") for o in outputs)


def test_every_notebook_is_tested():
    assert {p.stem for p in NOTEBOOKS.glob("*.ipynb")} == {*VERIFY_NOTEBOOKS, "retarget_quality"}


@pytest.mark.parametrize("name", VERIFY_NOTEBOOKS)
def test_verify_notebook_runs_and_plots(name, verify_dir, monkeypatch):
    outputs = execute(name, monkeypatch, VPA_OUTPUT_DIR=str(verify_dir), VPA_ACTION=ACTION)
    assert images(outputs) >= 1
    assert f"{ACTION}: fail" in text(outputs)  # the zero policy falls, and the notebook read that report


def test_mujoco_vs_drake_says_so_when_the_mujoco_log_is_absent(verify_dir, tmp_path, monkeypatch):
    for name in ("report.json", f"{ACTION}_drake_log.npz"):
        shutil.copy(verify_dir / name, tmp_path / name)
    outputs = execute("mujoco_vs_drake", monkeypatch, VPA_OUTPUT_DIR=str(tmp_path), VPA_ACTION=ACTION)
    assert "no MuJoCo log" in text(outputs) and images(outputs) >= 1


def test_retarget_quality_runs_on_a_motion_pair_and_an_eval_report(tmp_path, monkeypatch):
    human = make_action("pipe_carry", seed=0)
    motion = RobotMotion.load(models_dir() / "motions/eight/pipe_carry.npz")
    human.save(tmp_path / "human.npz")
    motion.save(tmp_path / "robot.npz")
    targets = make_targets(human.resample(motion.fps)).keypoints
    n = min(len(targets), motion.num_frames)
    groups = mpjpe_groups(motion.keypoints[:n], targets[:n])  # the eval-retarget report's fields, real values
    write_json_atomic(tmp_path / "eval.json", {"mpjpe_world_mm": groups, "mpjpe_canonical_mm": groups})
    outputs = execute(
        "retarget_quality",
        monkeypatch,
        VPA_HUMAN_MOTION=str(tmp_path / "human.npz"),
        VPA_ROBOT_MOTION=str(tmp_path / "robot.npz"),
        VPA_RETARGET_REPORT=str(tmp_path / "eval.json"),
    )
    assert images(outputs) >= 2  # per-group figure and the eval report's
    overall = float(text(outputs).split("overall mean keypoint error ")[1].split(" mm")[0])
    assert overall == pytest.approx(groups["overall"], abs=0.05) and np.isfinite(overall)
