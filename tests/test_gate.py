"""The verification gate: each check fails for the right reason in a real Drake run, and the YAML is typed."""

import json
import shutil

import numpy as np
import pytest

from vpa_drake import robot
from vpa_drake.errors import InputError
from vpa_drake.evaluation import RunLog, evaluate_run
from vpa_drake.gate import FOOT_SKATING, SELF_COLLISION, STOMPING, TORQUE_SATURATION, Gate, load_gate
from vpa_drake.retarget.motion import RobotMotion
from vpa_drake.sim.scenario import Scenario
from vpa_drake.sim.verify import run_drake

CLIP_S = 2.5


def standing_clip(seconds: float = CLIP_S) -> RobotMotion:
    """The G1 standing in its default pose (the TorchScript student of conftest.py holds it)."""
    qpos = np.tile(robot.default_qpos(), (int(seconds * robot.CONTROL_RATE_HZ), 1))
    return RobotMotion.from_qpos(qpos, robot.CONTROL_RATE_HZ, source="standing")


def test_the_standing_clip_passes_every_check(torchscript_student):
    evaluation, _ = run_drake(torchscript_student, standing_clip(), Scenario(record_meshcat=False), None)
    assert evaluation["success"], evaluation["gate_failures"]
    assert all(row["passed"] for row in evaluation["gate_checks"])


def test_a_reference_that_skates_fails_as_foot_skating(torchscript_student):
    """The whole standing robot glides at 0.4 m/s on a floor of friction 0.1: to follow it the feet must slide."""
    motion = standing_clip()
    qpos = motion.qpos.copy()
    t = np.arange(len(qpos)) / motion.fps
    qpos[:, 0] += 0.4 * np.clip(t - 0.5, 0.0, None)
    glide = RobotMotion.from_qpos(qpos, motion.fps, source="gliding")
    evaluation, _ = run_drake(torchscript_student, glide, Scenario(record_meshcat=False, friction=0.1), None)
    assert FOOT_SKATING in evaluation["gate_failures"]
    assert evaluation["stance_slip_mm_p95"] > Gate().max_stance_slip_mm_p95
    assert not evaluation["fell"]


def test_a_drop_from_30_cm_fails_as_stomping(torchscript_student):
    motion = standing_clip(1.5)
    qpos = motion.qpos.copy()
    qpos[0, 2] += 0.3  # the run starts from the first frame: 30 cm above the ground
    evaluation, _ = run_drake(
        torchscript_student,
        RobotMotion.from_qpos(qpos, motion.fps, source="drop"),
        Scenario(record_meshcat=False),
        None,
    )
    assert STOMPING in evaluation["gate_failures"]
    assert evaluation["touchdown_peak_body_weights_max"] > Gate().max_touchdown_peak_body_weights_p99


def test_a_policy_whose_output_is_scaled_up_fails_as_torque_saturation(torchscript_student, tmp_path):
    policy = tmp_path / "loud.pt"  # TorchScript: its metadata is the .json alone (an ONNX file carries its own)
    shutil.copy(torchscript_student, policy)
    meta = json.loads(torchscript_student.with_suffix(".json").read_text())
    meta["action_scale"] *= 8.0
    policy.with_suffix(".json").write_text(json.dumps(meta))
    evaluation, _ = run_drake(policy, standing_clip(1.0), Scenario(record_meshcat=False), None)
    assert TORQUE_SATURATION in evaluation["gate_failures"]


def test_an_arm_driven_into_the_torso_fails_as_self_collision(torchscript_student):
    motion = standing_clip()
    qpos = motion.qpos.copy()
    qpos[:, robot.QPOS_JOINTS.start + robot.JOINT_INDEX["left_shoulder_roll_joint"]] = -1.2  # inward, through the trunk
    evaluation, log = run_drake(
        torchscript_student,
        RobotMotion.from_qpos(qpos, motion.fps, source="arm in"),
        Scenario(record_meshcat=False),
        None,
    )
    assert SELF_COLLISION in evaluation["gate_failures"]
    assert log.self_collision_m.max() > Gate().self_collision_depth_m


def test_a_stricter_gate_changes_the_verdict_of_the_same_log(torchscript_student):
    evaluation, log = run_drake(torchscript_student, standing_clip(1.0), Scenario(record_meshcat=False), None)
    strict = evaluate_run(log, Gate(max_mpjpe_mm=0.1))
    assert evaluation["success"] and strict["gate_failures"] == ["poor tracking"]


def test_gate_yaml_is_typed_and_a_typo_names_the_key(tmp_path):
    assert load_gate() == Gate()  # systems/verify.yaml holds the defaults
    typo = tmp_path / "typo.yaml"
    typo.write_text("max_stance_slip_mm_p59: 30\n")
    with pytest.raises(InputError, match="max_stance_slip_mm_p59"):
        load_gate(typo)
    wrong = tmp_path / "wrong.yaml"
    wrong.write_text("max_mpjpe_mm: lots\n")
    with pytest.raises(InputError, match="max_mpjpe_mm"):
        load_gate(wrong)
    negative = tmp_path / "negative.yaml"
    negative.write_text("max_self_collision_s: -1\n")
    with pytest.raises(InputError, match="max_self_collision_s"):
        load_gate(negative)


def test_an_old_log_without_the_new_arrays_is_judged_on_what_it_has(torchscript_student, tmp_path):
    evaluation, log = run_drake(torchscript_student, standing_clip(1.0), Scenario(record_meshcat=False), None)
    kept = (
        "times",
        "keypoints",
        "reference_keypoints",
        "pelvis_z",
        "pelvis_quat_wxyz",
        "foot_force_n",
        "support_margin_m",
        "foot_velocity",
        "wall_time_s",
    )
    np.savez(tmp_path / "old.npz", **{k: np.asarray(getattr(log, k)) for k in kept})
    old = evaluate_run(RunLog.load(tmp_path / "old.npz"))
    assert old["stance_slip_mm_p95"] is None and old["torque_saturation_fraction"] is None
    skipped = [row["figure"] for row in old["gate_checks"] if row["passed"] is None]
    assert "stance_slip_mm_p95" in skipped and "mpjpe_mm" not in skipped
