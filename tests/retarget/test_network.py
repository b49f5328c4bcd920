"""The network: FK head matches MuJoCo, joint limits always hold, checkpoints and outputs round-trip exactly, the
limb stage aligns the limbs, the evaluation's per-clip breakdown."""

from dataclasses import asdict

import numpy as np
import pytest
import torch

from vpa_drake import robot
from vpa_drake.errors import InputError
from vpa_drake.kinematics import keypoints_from_qpos
from vpa_drake.paths import models_dir
from vpa_drake.pose.motion import HumanMotion
from vpa_drake.retarget import RobotMotion
from vpa_drake.retarget.evaluate import ClipResult, per_clip
from vpa_drake.retarget.features import canonical_human, yaw_rotation
from vpa_drake.retarget.limb_stage import LIMB_STAGE, LimbStageConfig, limb_chains
from vpa_drake.retarget.network import (
    DEFAULT_WEIGHTS,
    NetConfig,
    NetRetargeter,
    RetargetNet,
    _tilt_matrix_torch,
    load_net,
    save_checkpoint,
    with_limb_stage,
)
from vpa_drake.retarget.torch_fk import RobotForwardKinematics
from vpa_drake.robots import G1, H1

LO = robot.POSITION_LOWER
HI = robot.POSITION_UPPER


def small_net() -> RetargetNet:
    torch.manual_seed(0)
    return RetargetNet(NetConfig(hidden=16, layers=2, latent_dim=8))


@pytest.mark.parametrize("spec", [G1, H1], ids=["g1", "h1"])
def test_torch_fk_matches_mujoco(spec):
    joints = np.random.default_rng(0).uniform(spec.position_lower, spec.position_upper, (8, spec.num_joints))
    qpos = np.zeros((8, 7 + spec.num_joints))
    qpos[:, 3] = 1.0
    qpos[:, 7:] = joints
    ours = RobotForwardKinematics(spec)(torch.tensor(joints, dtype=torch.float32)).numpy()
    assert np.abs(ours - keypoints_from_qpos(qpos, spec)).max() < 1e-5


def test_joint_limits_hold_for_any_latent():
    net = small_net()
    with torch.no_grad():
        for layer in net.D_r:
            if isinstance(layer, torch.nn.Linear):
                layer.weight.mul_(50.0)  # saturate the outputs
        joints, _, _ = net.decode(torch.randn(256, 8) * 10)
    assert (joints.numpy() >= LO - 1e-6).all() and (joints.numpy() <= HI + 1e-6).all()
    assert (joints.numpy() > LO + 0.9 * (HI - LO)).any()  # really saturated, still inside


def test_the_saturation_penalty_pulls_an_output_stuck_at_its_limit_back_into_tanh_s_range():
    """An output held far past tanh's knee (the first H1 network's left elbow) gets almost no gradient from the joint
    loss; the penalty is zero inside +-SATURATION_BOUND and, beyond it, its gradient moves the output back."""
    net = small_net()
    z = torch.randn(64, 8)
    assert net.decode_with_saturation(z)[3].item() == 0.0  # a fresh net: inside the bound
    elbow = G1.joint_index["left_elbow_joint"]
    with torch.no_grad():
        net.D_r[-1].bias[elbow] = 6.0  # the elbow at its upper limit for every input
    joints, _, _, excess = net.decode_with_saturation(z)
    target = torch.full((64,), -0.45)  # the IK's angle
    joint_loss = ((joints[:, elbow] - target) ** 2).mean()
    (grad_joint,) = torch.autograd.grad(joint_loss, net.D_r[-1].bias, retain_graph=True)
    (grad_penalty,) = torch.autograd.grad(excess, net.D_r[-1].bias)
    assert abs(grad_joint[elbow]) < 0.05 < grad_penalty[elbow]  # gradient descent lowers the bias


def test_checkpoint_round_trip_is_exact(tmp_path):
    net = small_net()
    save_checkpoint(tmp_path / "n.pt", net, {"split_test": ["a"]})
    loaded, payload = load_net(tmp_path / "n.pt")
    bones = torch.randn(5, 20, 3)
    assert payload["split_test"] == ["a"]
    assert all(torch.equal(a, b) for a, b in zip(net.eval()(bones), loaded(bones), strict=False))


def test_bad_checkpoint_is_a_clear_error(tmp_path):
    (tmp_path / "bad.pt").write_bytes(b"not a checkpoint")
    with pytest.raises(InputError):
        load_net(tmp_path / "bad.pt")
    with pytest.raises(InputError, match="no retargeting network"):
        load_net(tmp_path / "missing.pt")


def test_canonical_human_removes_heading_and_position(walk):
    joints = walk.joints[:10].astype(np.float64)
    turned = joints @ yaw_rotation(np.array([1.1]))[0].T + np.array([2.0, -1.0, 0.0])
    for a, b in zip(canonical_human(joints), canonical_human(turned), strict=False):
        assert np.allclose(a, b, atol=1e-5)


def test_network_output_round_trips_through_npz(tmp_path, walk):
    motion = NetRetargeter(small_net()).retarget(walk)
    motion.save(tmp_path / "r.npz")
    loaded = RobotMotion.load(tmp_path / "r.npz")
    assert all(np.array_equal(getattr(loaded, k), getattr(motion, k)) for k in ("qpos", "qvel", "keypoints"))
    j = motion.joint_positions
    assert (j >= LO - 1e-9).all() and (j <= HI + 1e-9).all()


def test_committed_weights_load_and_retarget(walk):
    path = models_dir() / DEFAULT_WEIGHTS
    if not path.is_file():
        pytest.skip("no committed network weights yet")
    motion = NetRetargeter(load_net(path)[0]).retarget(walk)
    assert motion.num_frames > 0 and np.isfinite(motion.qpos).all()


def test_a_clip_s_joints_are_smoothed_in_time_within_the_joint_limits(walk):
    """The network sees each frame alone: jitter in the human (1 cm per joint per frame) jumps its joints from frame
    to frame; the clip path smooths them (`SMOOTHING_SIGMA_S`)."""
    path = models_dir() / DEFAULT_WEIGHTS
    if not path.is_file():
        pytest.skip("no committed network weights yet")
    noise = np.random.default_rng(0).normal(0.0, 0.01, walk.joints.shape)
    jittery = HumanMotion(walk.joints + noise, walk.fps, walk.confidence, "jittery walk")
    net = NetRetargeter(with_limb_stage(load_net(path)[0]))
    per_frame = net.predict(canonical_human(jittery.joints)[0])[0]
    clip = net.retarget(jittery, fps=None).qpos[:, G1.qpos_joints]
    speed = [np.percentile(np.abs(np.diff(q, axis=0)).max(axis=1), 90) for q in (per_frame, clip)]
    assert speed[1] < 0.5 * speed[0], speed
    assert ((clip >= LO - 1e-9) & (clip <= HI + 1e-9)).all()


def _bone_residual_mm(bones: np.ndarray, keypoints: np.ndarray, limbs: tuple[str, ...]) -> float:
    """Mean distance (mm) of the limb stage's aligned keypoints from root + bone directions x G1 lengths."""
    from vpa_drake.pose.motion import HUMAN_BONES
    from vpa_drake.retarget.targets import robot_rest

    rest, kp, bone = robot_rest().keypoints, robot.KEYPOINT_NAMES.index, HUMAN_BONES.index
    errors = []
    for limb in limbs:
        for _, chain in limb_chains()[limb]:
            point = keypoints[:, kp(chain[0][0])]
            for a, b, human in chain:
                point = point + bones[:, bone(human)] * np.linalg.norm(rest[b] - rest[a])
                errors.append(np.linalg.norm(keypoints[:, kp(b)] - point, axis=-1))
    return float(np.mean(errors) * 1e3)


def test_limb_stage_aligns_the_limbs_within_joint_limits(walk):
    path = models_dir() / DEFAULT_WEIGHTS
    if not path.is_file():
        pytest.skip("no committed network weights yet")
    trained = with_limb_stage(load_net(path)[0])
    raw = with_limb_stage(trained, LimbStageConfig(limbs=()))
    bones = canonical_human(walk.joints)[0]
    j_raw, _, kp_raw = NetRetargeter(raw).predict(bones)
    j, _, kp = NetRetargeter(trained).predict(bones)
    limbs = LIMB_STAGE.limbs
    assert _bone_residual_mm(bones, kp, limbs) < 0.3 * _bone_residual_mm(bones, kp_raw, limbs)
    assert (j >= LO - 1e-9).all() and (j <= HI + 1e-9).all()
    moved = np.abs(j - j_raw).max(axis=0) > 1e-6
    chain_joints = {robot.JOINT_INDEX[n] for limb in limbs for joints, _ in limb_chains()[limb] for n in joints}
    assert moved.any() and {int(i) for i in np.flatnonzero(moved)} <= chain_joints  # waist, ankles, wrists: the net's


def test_limb_stage_config_round_trips_and_rejects_unknown_limbs():
    config = NetConfig(limb_stage=LimbStageConfig(limbs=("leg",), iterations=3))
    assert NetConfig.from_dict(asdict(config)) == config
    old = asdict(NetConfig())
    del old["limb_stage"]  # a checkpoint saved before the stage existed gets the default stage
    assert NetConfig.from_dict(old).limb_stage == LimbStageConfig()
    with pytest.raises(InputError, match="unknown limb-stage limbs"):
        RetargetNet(NetConfig(hidden=8, layers=1, limb_stage=LimbStageConfig(limbs=("tail",))))


def test_per_clip_breakdown_names_the_clip_that_carries_the_error(walk):
    motion = NetRetargeter(small_net()).retarget(walk)
    shifted = motion.qpos.copy()
    shifted[:, 0] += 0.05  # 50 mm off in x, same canonical pose
    results = {
        "good": ClipResult(motion, motion, walk, 1.0, 1.0),
        "off": ClipResult(RobotMotion.from_qpos(shifted, motion.fps), motion, walk, 1.0, 1.0),
    }
    rows = per_clip(results)
    assert rows["good"]["mpjpe_world_mm"]["overall"] == pytest.approx(0.0, abs=1e-9)
    assert rows["off"]["mpjpe_world_mm"]["overall"] == pytest.approx(50.0, abs=1e-3)
    assert rows["off"]["mpjpe_canonical_mm"]["overall"] == pytest.approx(0.0, abs=1e-3)
    assert rows["off"]["frames"] == motion.num_frames


def test_limb_stage_keypoints_are_the_full_forward_kinematics_of_its_joints(walk):
    """The stage recomputes only its chains; its keypoints must equal a full-body FK of the joints it returns."""
    net = RetargetNet(NetConfig(hidden=16, layers=2, limb_stage=LIMB_STAGE)).eval()
    bones = torch.as_tensor(canonical_human(walk.joints)[0][:64], dtype=torch.float32)
    with torch.no_grad():
        joints, tilt, keypoints = net.infer(bones)
        raw_joints, _, _ = net(bones)
        full = net.fk(joints, _tilt_matrix_torch(tilt))
    assert (joints - raw_joints).abs().max() > 1e-3  # the stage moved the limbs of this untrained network
    assert (keypoints - full).norm(dim=-1).max() < 1e-5


def test_the_g1_limb_chains_are_the_stages_chains():
    chains = limb_chains(G1)
    assert chains["leg"][0] == (
        ("left_hip_pitch_joint", "left_hip_roll_joint", "left_hip_yaw_joint", "left_knee_joint"),
        (
            ("left_hip", "left_knee", ("left_up_leg", "left_leg")),
            ("left_knee", "left_ankle", ("left_leg", "left_foot")),
        ),
    )
    assert chains["arm"][1][1][1] == ("right_elbow", "right_wrist", ("right_forearm", "right_hand"))


def test_an_h1_network_has_the_h1_head_and_its_checkpoint_says_so(tmp_path):
    torch.manual_seed(0)
    net = RetargetNet(NetConfig(hidden=16, layers=2, latent_dim=8, limb_stage=LIMB_STAGE), H1)
    with torch.no_grad():
        joints, _, keypoints = net.infer(torch.randn(4, 20, 3))
    assert joints.shape == (4, 19) and keypoints.shape == (4, 14, 3)
    assert (joints.numpy() >= H1.position_lower - 1e-6).all() and (joints.numpy() <= H1.position_upper + 1e-6).all()
    save_checkpoint(tmp_path / "h1.pt", net)
    loaded, payload = load_net(tmp_path / "h1.pt")
    assert loaded.spec is H1 and payload["robot"] == "h1_19dof"
    with pytest.raises(InputError, match="network for the h1_19dof, not the g1_23dof"):
        load_net(tmp_path / "h1.pt", robot=G1)


def test_the_report_shows_a_skating_retarget_s_stance_drift(walk):
    from vpa_drake.retarget.evaluate import stance_drift_summary
    from vpa_drake.retarget.ik import IKConfig, IKRetargeter

    truth = IKRetargeter(IKConfig(fps=None)).retarget(walk)[0]
    skating = truth.qpos.copy()
    skating[:, 0] += np.linspace(0.0, 0.05, len(skating))  # the whole robot slides 50 mm over the clip
    rows = per_clip({"skate": ClipResult(RobotMotion.from_qpos(skating, truth.fps), truth, walk, 1.0, 1.0)})
    drift = rows["skate"]["stance_drift_mm_p95"]
    assert drift["ik"] < 10.0 < drift["net"] and drift["net"] > drift["ik"] + 20.0
    assert stance_drift_summary([truth])["stances"] > 0
