"""Pose accuracy metrics, and `vpa eval-pose` on the shared Human3.6M frames."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from vpa_drake.cli import main as vpa
from vpa_drake.pose.evaluation import H36M_TO_HUMAN, depth_order, joint_errors, person_bone_cv
from vpa_drake.pose.methods import blend_world_landmarks, procrustes_align
from vpa_drake.pose.motion import JOINT_INDEX, HumanMotion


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


def test_bone_length_variation_is_one_persons() -> None:
    """A track that goes from one person to a taller one elsewhere (a gap, then 3 m away): the variation is each
    person's, not the 10 % between their bones, which the whole clip's would be."""
    from vpa_drake.actions import make_action

    human = make_action("pipe_carry", seed=1, real=False)
    n, cut = human.num_frames, human.num_frames // 2
    taller = np.arange(n) >= cut
    hips = human.joint("hips")[:, None]
    joints = np.where(taller[:, None, None], hips + 1.1 * (human.joints - hips) + [3.0, 0.0, 0.0], human.joints)
    confidence = human.confidence.copy()
    confidence[cut - 3 : cut] = 0.0  # the gap where the tracker lost the first person
    two = HumanMotion(joints, human.fps, confidence)
    lengths = human.bone_lengths()
    own = (lengths.std(0) / lengths.mean(0)).mean()
    assert two.person_spans() == [(0, cut - 3), (cut, n)]
    assert person_bone_cv(two).mean() < 2 * own + 1e-3
    whole = two.bone_lengths()
    assert (whole.std(0) / whole.mean(0)).mean() > 0.04  # what one stretch for both would say


def test_blend_aligns_world_landmarks_before_averaging() -> None:
    rng = np.random.default_rng(1)
    lifted = rng.normal(0, 0.3, (2, 21, 3))
    lifted -= lifted[:, JOINT_INDEX["hips"] : JOINT_INDEX["hips"] + 1]
    angle = 1.1
    rotation = np.array([[1, 0, 0], [0, np.cos(angle), -np.sin(angle)], [0, np.sin(angle), np.cos(angle)]])
    world = 0.8 * lifted @ rotation.T  # the same pose, turned and shrunk: the blend is the lifted pose
    np.testing.assert_allclose(blend_world_landmarks(lifted, world), lifted, atol=1e-9)
    other = world.copy()
    other[:, JOINT_INDEX["left_hand"]] += 0.2
    moved = blend_world_landmarks(lifted, other) - lifted
    assert 0.05 < np.linalg.norm(moved[:, JOINT_INDEX["left_hand"]], axis=-1).max() < 0.2  # about half of 0.2 / 0.8
    np.testing.assert_allclose(moved[:, JOINT_INDEX["neck"]], 0.0, atol=0.05)  # torso stays the lifter's


def test_eval_pose_h36m_table_and_json(shared_data: Path, tmp_path: Path) -> None:
    out = tmp_path / "eval.json"
    code = vpa(["eval-pose", "--h36m", str(shared_data / "images" / "h36m"), "--videos", "", "-o", str(out)])
    assert code == 0
    report = json.loads(out.read_text())
    methods = report["h36m"]["methods"]
    assert set(methods) == {"mediapipe", "lifted", "blend"}
    for result in methods.values():
        assert set(result["per_joint_pa_mpjpe_mm"]) == set(H36M_TO_HUMAN.values())
        assert 0 < result["pa_mpjpe_mm"] <= result["mpjpe_mm"] < 500
        assert len(result["per_frame_pa_mpjpe_mm"]) == len(report["h36m"]["frames"]) == 4
        order = result["limb_depth_order"]
        assert 0 < order["bones"] <= 32 and 0.0 <= order["agreement"] <= 1.0
        # The aligned skeletons behind the figure reproduce the reported error.
        aligned, truth = np.asarray(result["pa_aligned_joints_m"]), np.asarray(report["h36m"]["truth_joints_m"])
        assert abs(1000 * np.linalg.norm(aligned - truth, axis=-1).mean() - result["pa_mpjpe_mm"]) < 0.2
    figure = out.with_suffix(".png")
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and figure.stat().st_size > 20_000


def test_depth_order_counts_limbs_that_point_the_way_the_reference_does() -> None:
    names = list(H36M_TO_HUMAN.values())
    truth = np.zeros((1, len(names), 3))
    for side in ("left", "right"):  # every limb bone 10 cm deeper at its lower end
        for depth, joint in enumerate(("arm", "forearm", "hand")):
            truth[0, names.index(f"{side}_{joint}"), 2] = 0.1 * depth
        for depth, joint in enumerate(("up_leg", "leg", "foot")):
            truth[0, names.index(f"{side}_{joint}"), 2] = 0.1 * depth
    bones = [f"{s}_{a}->{s}_{b}" for s in ("left", "right") for a, b in (("arm", "forearm"), ("forearm", "hand"))]
    bones += [f"{s}_{a}->{s}_{b}" for s in ("left", "right") for a, b in (("up_leg", "leg"), ("leg", "foot"))]
    assert depth_order(truth, truth) == {"agreement": 1.0, "bones": 8, "per_bone": dict.fromkeys(bones, 1.0)}
    flipped = truth.copy()
    flipped[0, names.index("left_hand"), 2] = 0.0  # the left forearm now points towards the camera
    order = depth_order(flipped, truth)
    assert order["agreement"] == 0.875 and order["per_bone"]["left_forearm->left_hand"] == 0.0
    shallow = truth.copy()
    shallow[..., 2] *= 0.5  # 5 cm apart: below the threshold, nothing counted
    assert depth_order(truth, shallow) == {"agreement": None, "bones": 0, "per_bone": dict.fromkeys(order["per_bone"])}
