"""Pose accuracy metrics, and `vpa eval-pose` on the shared Human3.6M frames."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from vpa_drake.cli import main as vpa
from vpa_drake.pose.evaluation import H36M_TO_HUMAN, joint_errors, procrustes_align


def test_procrustes_undoes_a_similarity_transform() -> None:
    rng = np.random.default_rng(0)
    target = rng.normal(0, 0.4, (13, 3))
    angle = 0.7
    rotation = np.array([[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]])
    moved = 1.3 * target @ rotation.T + np.array([0.2, -1.0, 3.0])
    np.testing.assert_allclose(procrustes_align(moved, target), target, atol=1e-9)
    assert joint_errors(moved[None], target[None], procrustes=False).mean() > 0.1


def test_root_aligned_error_ignores_translation_only() -> None:
    target = np.zeros((1, 3, 3))
    target[0, 1:, 0] = [0.5, 1.0]
    shifted = target + np.array([1.0, 2.0, 3.0])
    assert joint_errors(shifted, target, procrustes=False).max() < 1e-12
    bent = shifted.copy()
    bent[0, 2, 1] += 0.1
    np.testing.assert_allclose(joint_errors(bent, target, procrustes=False)[0], [0, 0, 0.1], atol=1e-12)


def test_eval_pose_h36m_table_and_json(shared_data: Path, tmp_path: Path) -> None:
    out = tmp_path / "eval.json"
    code = vpa(["eval-pose", "--h36m", str(shared_data / "images" / "h36m"), "--videos", "", "-o", str(out)])
    assert code == 0
    report = json.loads(out.read_text())
    methods = report["h36m"]["methods"]
    assert set(methods) == {"mediapipe", "lifted"}
    for result in methods.values():
        assert set(result["per_joint_pa_mpjpe_mm"]) == set(H36M_TO_HUMAN.values())
        assert 0 < result["pa_mpjpe_mm"] <= result["mpjpe_mm"] < 500
        assert len(result["per_frame_pa_mpjpe_mm"]) == len(report["h36m"]["frames"]) == 4
