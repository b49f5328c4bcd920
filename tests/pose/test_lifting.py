"""The 2D->3D lifter: shapes, single-frame use, training signal, bone lengths, the committed weights."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch

from vpa_drake.errors import InputError
from vpa_drake.pose.camera import PinholeCamera
from vpa_drake.pose.lifter_clips import TrainingPoses
from vpa_drake.pose.lifter_training import mpjpe_loss
from vpa_drake.pose.lifter_views import KeypointNoiseConfig, VirtualCameraConfig, sample_batch
from vpa_drake.pose.lifting import (
    LIFTER_INPUT_JOINTS,
    MIRROR_JOINTS,
    LifterConfig,
    TemporalLifter,
    enforce_bone_lengths,
    lift_sequence,
    load_lifter,
    mid_hips,
)
from vpa_drake.pose.motion import HUMAN_BONES, HUMAN_JOINTS, JOINT_INDEX, HumanMotion

# A standing adult (metres, z up, facing -y), for a synthetic walking clip.
STANDING = {
    "hips": (0, 0, 0.95), "spine": (0, 0, 1.1), "thorax": (0, 0, 1.3), "neck": (0, 0, 1.5), "head": (0, 0, 1.62),
    "left_shoulder": (0.07, 0, 1.45), "left_arm": (0.18, 0, 1.42), "left_forearm": (0.2, 0, 1.14),
    "left_hand": (0.21, 0, 0.88), "right_shoulder": (-0.07, 0, 1.45), "right_arm": (-0.18, 0, 1.42),
    "right_forearm": (-0.2, 0, 1.14), "right_hand": (-0.21, 0, 0.88), "left_up_leg": (0.09, 0, 0.92),
    "left_leg": (0.1, 0, 0.5), "left_foot": (0.1, 0, 0.08), "left_toe_base": (0.1, -0.14, 0.02),
    "right_up_leg": (-0.09, 0, 0.92), "right_leg": (-0.1, 0, 0.5), "right_foot": (-0.1, 0, 0.08),
    "right_toe_base": (-0.1, -0.14, 0.02),
}  # fmt: skip
SWING = {"left_forearm": 1, "left_hand": 2, "right_forearm": -1, "right_hand": -2, "left_leg": -1,
         "left_foot": -2, "left_toe_base": -2, "right_leg": 1, "right_foot": 2, "right_toe_base": 2}  # fmt: skip


def synthetic_clip(frames: int = 60) -> np.ndarray:
    """Joints (T, 21, 3) of arms and legs swinging while walking along -y."""
    base = np.array([STANDING[n] for n in HUMAN_JOINTS], dtype=np.float64)
    phase = np.sin(np.linspace(0, 4 * np.pi, frames))
    clip = np.repeat(base[None], frames, axis=0)
    for name, amount in SWING.items():
        clip[:, JOINT_INDEX[name], 1] += 0.12 * amount * phase
    clip[:, :, 1] -= np.linspace(0, 2.0, frames)[:, None]
    return clip


def test_forward_shapes_and_receptive_field() -> None:
    torch.manual_seed(1)
    config = LifterConfig(channels=32)
    model = TemporalLifter(config).eval()
    assert config.receptive_field == 27
    windows = torch.randn(2, 27, len(LIFTER_INPUT_JOINTS), 2)
    with torch.no_grad():
        out = model(windows)
        assert out.shape == (2, len(HUMAN_JOINTS), 3)
        for frame in (0, 13, 26):  # the estimate sees the whole window, first and last frames included
            moved = windows.clone()
            moved[:, frame] += 0.5
            assert (model(moved) - out).abs().max() > 1e-4
    with pytest.raises(ValueError, match="windows of 27 frames"):
        model(torch.zeros(2, 31, len(LIFTER_INPUT_JOINTS), 2))


def test_single_frame_and_sequence_lifting_are_relative_to_the_mid_hips() -> None:
    model = TemporalLifter(LifterConfig(channels=32)).eval()
    camera = PinholeCamera.from_fov(640, 480, 60.0)
    points = synthetic_clip(5) + np.array([0.0, 4.0, 0.0])
    camera_frame = np.stack([points[..., 0], -points[..., 2] + 1.0, points[..., 1]], axis=-1)
    pixels = camera.project(camera_frame)
    for track in (pixels[:1], pixels):
        lifted = lift_sequence(model, track, camera)
        assert lifted.shape == (len(track), len(HUMAN_JOINTS), 3)
        np.testing.assert_allclose(lifted[:, JOINT_INDEX["hips"]], 0.0, atol=1e-6)
        hip_joints = lifted[:, [JOINT_INDEX["left_up_leg"], JOINT_INDEX["right_up_leg"]]]
        np.testing.assert_allclose(hip_joints.mean(axis=1), 0.0, atol=1e-6)  # the hips are their midpoint
        assert np.abs(hip_joints).max() > 1e-3


def test_mid_hips_moves_only_the_hips_to_the_hip_joints_midpoint() -> None:
    clip = synthetic_clip(4)
    clip[:, JOINT_INDEX["hips"], 2] += 0.1  # a CMU-style root, above the hip joints
    moved = mid_hips(clip)
    expected = 0.5 * (clip[:, JOINT_INDEX["left_up_leg"]] + clip[:, JOINT_INDEX["right_up_leg"]])
    np.testing.assert_allclose(moved[:, JOINT_INDEX["hips"]], expected)
    others = [i for i, n in enumerate(HUMAN_JOINTS) if n != "hips"]
    np.testing.assert_array_equal(moved[:, others], clip[:, others])
    assert clip[0, JOINT_INDEX["hips"], 2] - moved[0, JOINT_INDEX["hips"], 2] > 0.09  # the input is left as it was


def test_windows_are_sampled_at_the_lifters_frame_rate() -> None:
    torch.manual_seed(3)
    model = TemporalLifter(LifterConfig(channels=32, fps=30.0)).eval()
    camera = PinholeCamera.from_fov(640, 480, 60.0)
    points = synthetic_clip(40) + np.array([0.0, 4.0, 0.0])
    pixels = camera.project(np.stack([points[..., 0], -points[..., 2] + 1.0, points[..., 1]], axis=-1))
    doubled = np.empty((2 * len(pixels) - 1, *pixels.shape[1:]))
    doubled[::2], doubled[1::2] = pixels, 0.5 * (pixels[1:] + pixels[:-1])  # the same motion filmed at 60 fps
    at_30 = lift_sequence(model, pixels, camera, fps=30.0)
    np.testing.assert_allclose(lift_sequence(model, doubled, camera, fps=60.0)[::2], at_30, atol=1e-5)
    assert np.abs(lift_sequence(model, doubled, camera, fps=30.0)[::2] - at_30).max() > 1e-3


def test_flip_averaged_lifting_is_mirror_equivariant() -> None:
    torch.manual_seed(2)
    model = TemporalLifter(LifterConfig(channels=32)).eval()
    camera = PinholeCamera.from_fov(640, 480, 60.0)
    points = synthetic_clip(9) + np.array([0.3, 4.0, 0.0])
    camera_frame = np.stack([points[..., 0], -points[..., 2] + 1.0, points[..., 1]], axis=-1)
    mirrored = camera_frame[:, list(MIRROR_JOINTS)] * np.array([-1.0, 1.0, 1.0])
    direct = lift_sequence(model, camera.project(camera_frame), camera)
    of_mirror = lift_sequence(model, camera.project(mirrored), camera)
    np.testing.assert_allclose(of_mirror, direct[:, list(MIRROR_JOINTS)] * np.array([-1.0, 1.0, 1.0]), atol=1e-5)
    assert np.abs(lift_sequence(model, camera.project(camera_frame), camera, flip=False) - direct).max() > 1e-4


def test_loss_decreases_on_a_tiny_batch() -> None:
    torch.manual_seed(0)
    rng = np.random.default_rng(0)
    config = LifterConfig(channels=64, dropout=0.0)
    poses = TrainingPoses([synthetic_clip()], np.ones(1))
    inputs, targets = sample_batch(poses, 16, config.receptive_field, VirtualCameraConfig(), KeypointNoiseConfig(), rng)
    assert inputs.shape == (16, 27, len(LIFTER_INPUT_JOINTS), 2) and targets.shape == (16, len(HUMAN_JOINTS), 3)
    model = TemporalLifter(config)
    optimizer = torch.optim.Adam(model.parameters(), lr=1e-3)
    x, y = torch.from_numpy(inputs), torch.from_numpy(targets)
    losses = []
    for _ in range(40):
        loss = mpjpe_loss(model(x), y)
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        losses.append(loss.item())
    assert losses[-1] < 0.5 * losses[0]


def test_enforced_bone_lengths_are_constant_and_symmetric() -> None:
    rng = np.random.default_rng(1)
    clip = synthetic_clip(30)
    noisy = clip + rng.normal(0, 0.02, clip.shape)
    fixed = enforce_bone_lengths(noisy, np.ones(len(noisy)))
    lengths = HumanMotion(fixed, 30.0, np.ones(fixed.shape[:2])).bone_lengths()
    assert np.all(lengths.std(axis=0) < 1e-6)
    left = HUMAN_BONES.index(("left_arm", "left_forearm"))
    right = HUMAN_BONES.index(("right_arm", "right_forearm"))
    assert lengths[0, left] == pytest.approx(lengths[0, right])
    np.testing.assert_allclose(fixed[:, JOINT_INDEX["hips"]], noisy[:, JOINT_INDEX["hips"]])


def test_committed_weights_load() -> None:
    model = load_lifter()
    assert model.config.receptive_field == 27
    assert not model.training


def test_checkpoints_written_with_the_visibility_option_load_only_without_it(tmp_path) -> None:
    """Lifters trained while `--visibility-input` existed say `visibility_input: False` (the same network): they load;
    one that takes visibility is refused by name."""
    from vpa_drake.pose.lifting import save_lifter

    torch.manual_seed(0)
    model = TemporalLifter(LifterConfig(channels=16)).eval()
    save_lifter(model, tmp_path / "plain.pt", {})
    checkpoint = torch.load(tmp_path / "plain.pt", weights_only=True)
    for flag in (False, True):
        torch.save(
            {**checkpoint, "config": {**checkpoint["config"], "visibility_input": flag}}, tmp_path / f"{flag}.pt"
        )
    loaded = load_lifter(tmp_path / "False.pt")
    assert loaded.config == model.config
    for name, value in model.state_dict().items():
        torch.testing.assert_close(loaded.state_dict()[name], value)
    with pytest.raises(InputError, match="True.pt: the lifter takes joint visibility as input"):
        load_lifter(tmp_path / "True.pt")


def test_training_checkpoints_and_resumes(tmp_path) -> None:
    from dataclasses import replace

    from tests.pose.test_deepmimic import frame_row, write_motion
    from vpa_drake.pose.lifter_clips import PoseMixConfig
    from vpa_drake.pose.lifter_training import TrainLifterConfig, train_lifter

    mocap, more = tmp_path / "mocap", tmp_path / "more"  # the second: a DeepMimic clip, and one too short
    mocap.mkdir(), more.mkdir()
    HumanMotion(synthetic_clip(90), 30.0, np.ones((90, len(HUMAN_JOINTS)))).save(mocap / "walk.npz")
    write_motion(more / "stand.txt", [frame_row()] * 60)
    HumanMotion(synthetic_clip(10), 30.0, np.ones((10, len(HUMAN_JOINTS)))).save(more / "short.npz")
    config = TrainLifterConfig(
        mocap_dirs=(mocap, more),
        out=tmp_path / "lifter.pt",
        log_dir=tmp_path / "log",
        steps=4,
        batch_size=8,
        checkpoint_every=2,
        lifter=LifterConfig(channels=16),
        mix=PoseMixConfig(synthetic_fraction=0.0, action_fraction=0.0),
    )
    summary = train_lifter(config, progress=False)
    assert summary["resumed_at_step"] == 0 and np.isfinite(summary["held_out_mpjpe_mm"])
    assert [Path(c).name for c in summary["clips"][:2]] == ["walk.npz", "stand.txt"]
    assert any("short.npz: 10 frames at 30 fps, shorter than a window (27)" in line for line in summary["skipped"])
    state = torch.load(tmp_path / "log" / "latest.pt", weights_only=True)
    assert state["step"] == 4
    trained = load_lifter(tmp_path / "lifter.pt")
    for name, value in trained.state_dict().items():
        torch.testing.assert_close(value, state["model"][name])
    # An interrupted run (state rewound to step 2) continues from there; a different length is refused.
    schedule = {**state["schedule"], "last_epoch": 2, "_step_count": 3}
    torch.save({**state, "step": 2, "schedule": schedule}, tmp_path / "log" / "latest.pt")
    assert train_lifter(config, progress=False, resume=True)["resumed_at_step"] == 2
    with pytest.raises(InputError, match="4-step run"):
        train_lifter(replace(config, steps=6), progress=False, resume=True)


def test_combined_lifters_average_their_members(tmp_path) -> None:
    from vpa_drake.pose.lifter_clips import PoseMixConfig
    from vpa_drake.pose.lifter_ensembles import combine_lifters
    from vpa_drake.pose.lifter_training import TrainLifterConfig, train_lifter
    from vpa_drake.pose.lifting import LifterEnsemble

    HumanMotion(synthetic_clip(90), 30.0, np.ones((90, len(HUMAN_JOINTS)))).save(tmp_path / "walk.npz")
    paths = []
    for seed in (0, 1):
        paths.append(tmp_path / f"lifter{seed}.pt")
        train_lifter(TrainLifterConfig(
            mocap_dirs=(tmp_path,), out=paths[-1], log_dir=tmp_path / f"log{seed}", steps=3, batch_size=8, seed=seed,
            lifter=LifterConfig(channels=16), mix=PoseMixConfig(synthetic_fraction=0.0, action_fraction=0.0),
        ), progress=False)  # fmt: skip
    scores = combine_lifters(paths, tmp_path / "ensemble.pt", (tmp_path,))
    assert set(scores) == {str(p) for p in paths} | {"ensemble"}
    ensemble = load_lifter(tmp_path / "ensemble.pt")
    assert isinstance(ensemble, LifterEnsemble) and len(ensemble.members) == 2 and not ensemble.training
    members = [load_lifter(p) for p in paths]
    camera = PinholeCamera.from_fov(640, 480, 60.0)
    points = synthetic_clip(12) + np.array([0.0, 4.0, 0.0])
    pixels = camera.project(np.stack([points[..., 0], -points[..., 2] + 1.0, points[..., 1]], axis=-1))
    mean = 0.5 * (lift_sequence(members[0], pixels, camera) + lift_sequence(members[1], pixels, camera))
    np.testing.assert_allclose(lift_sequence(ensemble, pixels, camera), mean, atol=1e-5)
    with pytest.raises(InputError, match="at least two"):
        combine_lifters(paths[:1], tmp_path / "one.pt", (tmp_path,))


def test_whole_clips_held_out_by_name(tmp_path) -> None:
    from dataclasses import replace

    from vpa_drake.pose.lifter_clips import PoseMixConfig, training_poses
    from vpa_drake.pose.lifter_training import TrainLifterConfig, train_lifter

    for name, frames in (("walk.npz", 90), ("jog_fast.npz", 60)):
        HumanMotion(synthetic_clip(frames), 30.0, np.ones((frames, len(HUMAN_JOINTS)))).save(tmp_path / name)
    config = TrainLifterConfig(
        mocap_dirs=(tmp_path,),
        out=tmp_path / "lifter.pt",
        log_dir=tmp_path / "log",
        steps=2,
        batch_size=8,
        lifter=LifterConfig(channels=16),
        mix=PoseMixConfig(synthetic_fraction=0.0, action_fraction=0.0),
        held_out_clips=("jog*",),
    )
    poses, held, used, _ = training_poses(config, np.random.default_rng(0))
    assert [len(c) for c in held["clips"]] == [60] and [len(c) for c in poses.clips] == [81]  # jog: never trained on
    assert [u for u in used if u.endswith("(held out)")] == [f"{tmp_path / 'jog_fast.npz'} (held out)"]
    summary = train_lifter(config, progress=False)
    assert np.isfinite(summary["held_out_clips_mpjpe_mm"]) and np.isfinite(summary["held_out_mpjpe_mm"])
    with pytest.raises(InputError, match="'run\\*' matches none of the 2 mocap clips"):
        training_poses(replace(config, held_out_clips=("run*",)), np.random.default_rng(0))
    with pytest.raises(InputError, match="leave no mocap clip to train on"):
        training_poses(replace(config, held_out_clips=("*.npz",)), np.random.default_rng(0))


def test_train_and_combine_commands_hold_clips_out(tmp_path, capsys) -> None:
    """`vpa train-lifter --hold-out` and `vpa combine-lifters --hold-out` from the command line; a pattern that matches
    no clip is a one-line error with nothing written."""
    from vpa_drake.cli import main
    from vpa_drake.pose.lifting import read_checkpoint

    for name, frames in (("walk.npz", 90), ("jog_fast.npz", 60)):
        HumanMotion(synthetic_clip(frames), 30.0, np.ones((frames, len(HUMAN_JOINTS)))).save(tmp_path / name)
    hold = ["--hold-out", "jog*"]
    for seed in (0, 1):
        args = [
            "train-lifter",
            "--mocap",
            str(tmp_path),
            "--steps",
            "2",
            "--batch-size",
            "8",
            "--seed",
            str(seed),
            "-o",
            str(tmp_path / f"l{seed}.pt"),
            "--log-dir",
            str(tmp_path / f"log{seed}"),
            "--no-progress",
        ]
        assert main(args + hold) == 0 and "held-out clips" in capsys.readouterr().out
    assert read_checkpoint(tmp_path / "l0.pt")["meta"]["config"]["held_out_clips"] == "('jog*',)"
    combine = [
        "combine-lifters",
        str(tmp_path / "l0.pt"),
        str(tmp_path / "l1.pt"),
        "--mocap",
        str(tmp_path),
        "-o",
        str(tmp_path / "e.pt"),
    ]
    assert main(combine + hold) == 0 and "ensemble: held-out mocap" in capsys.readouterr().out
    assert main(combine + ["--hold-out", "run*", "-o", str(tmp_path / "bad.pt")]) == 2
    assert "'run*' matches none of the 2 mocap clips" in capsys.readouterr().err and not (tmp_path / "bad.pt").exists()


def test_fine_tuning_starts_from_a_lifter_and_mixes_in_own_recordings(tmp_path, capsys) -> None:
    from dataclasses import replace

    from vpa_drake.cli import main
    from vpa_drake.pose.lifter_clips import PoseMixConfig, training_poses
    from vpa_drake.pose.lifter_ensembles import combine_lifters
    from vpa_drake.pose.lifter_training import TrainLifterConfig, train_lifter
    from vpa_drake.pose.lifting import LifterEnsemble

    mocap, own = tmp_path / "mocap", tmp_path / "own"
    mocap.mkdir(), own.mkdir()
    HumanMotion(synthetic_clip(90), 30.0, np.ones((90, len(HUMAN_JOINTS)))).save(mocap / "walk.npz")
    HumanMotion(synthetic_clip(300) * 0.9, 30.0, np.ones((300, len(HUMAN_JOINTS)))).save(own / "site.npz")
    base = TrainLifterConfig(
        mocap_dirs=(mocap,), out=tmp_path / "l0.pt", log_dir=tmp_path / "log0", steps=2, batch_size=8,
        lifter=LifterConfig(channels=16), mix=PoseMixConfig(synthetic_fraction=0.0, action_fraction=0.0),
    )  # fmt: skip
    train_lifter(base, progress=False)
    train_lifter(replace(base, out=tmp_path / "l1.pt", log_dir=tmp_path / "log1", seed=1), progress=False)
    tuned = replace(
        base, own_dirs=(own,), mix=replace(base.mix, own_fraction=0.4), init=tmp_path / "l0.pt", lifter=LifterConfig()
    )
    # The own clip gets its share of the clip draws (all of them but the mocap's: no actions here), its tail held out.
    poses, held, used, _ = training_poses(replace(tuned, lifter=LifterConfig(channels=16)), np.random.default_rng(0))
    assert poses.weights[-1] == pytest.approx(0.4) and [len(c) for c in held["own"]] == [43]
    assert used[1] == f"{own / 'site.npz'} (own)"
    # One network: its shape comes from the checkpoint (not `lifter`), its weights move from there.
    summary = train_lifter(replace(tuned, out=tmp_path / "t.pt", log_dir=tmp_path / "logt"), progress=False)
    assert summary["initialized_from"] == str(tmp_path / "l0.pt") and np.isfinite(summary["held_out_own_mpjpe_mm"])
    start, done = load_lifter(tmp_path / "l0.pt"), load_lifter(tmp_path / "t.pt")
    assert done.config == start.config and done.config.channels == 16
    assert any(
        not torch.equal(a, b) for a, b in zip(start.state_dict().values(), done.state_dict().values(), strict=False)
    )
    # An ensemble is fine-tuned member by member and stays an ensemble.
    combine_lifters([tmp_path / "l0.pt", tmp_path / "l1.pt"], tmp_path / "e.pt", (mocap,))
    args = [
        "train-lifter",
        "--mocap",
        str(mocap),
        "--init",
        str(tmp_path / "e.pt"),
        "--own",
        str(own),
        "--steps",
        "2",
        "--batch-size",
        "8",
        "--learning-rate",
        "1e-4",
        "-o",
        str(tmp_path / "te.pt"),
        "--log-dir",
        str(tmp_path / "loge"),
        "--no-progress",
    ]
    assert main(args) == 0 and "own recordings' tails" in capsys.readouterr().out
    ensemble = load_lifter(tmp_path / "te.pt")
    assert isinstance(ensemble, LifterEnsemble) and len(ensemble.members) == 2
    # Clear errors, nothing written: a missing start, an own folder with nothing usable, a mix with no mocap left.
    missing = [
        "train-lifter",
        "--mocap",
        str(mocap),
        "--init",
        str(tmp_path / "none.pt"),
        "--steps",
        "2",
        "-o",
        str(tmp_path / "x.pt"),
        "--log-dir",
        str(tmp_path / "logx"),
        "--no-progress",
    ]
    assert main(missing) == 2
    assert "none.pt: lifter weights not found" in capsys.readouterr().err
    (tmp_path / "empty").mkdir()
    with pytest.raises(InputError, match="empty: no readable mocap clips"):
        train_lifter(replace(tuned, own_dirs=(tmp_path / "empty",), out=tmp_path / "x.pt"), progress=False)
    with pytest.raises(InputError, match="leave no real mocap"):
        no_mocap = replace(tuned.mix, own_fraction=0.5, synthetic_fraction=0.5)
        training_poses(replace(tuned, mix=no_mocap, lifter=LifterConfig(channels=16)), np.random.default_rng(0))
    too_much = [
        "--own-fraction",
        "1.5",
        "-o",
        str(tmp_path / "x.pt"),
        "--log-dir",
        str(tmp_path / "logx"),
        "--no-progress",
    ]
    assert main(args[:-5] + too_much) == 2
    assert "--own-fraction: must be within [0, 1], got 1.5" in capsys.readouterr().err
    assert not (tmp_path / "x.pt").exists()


def test_missing_mocap_folders_are_named(tmp_path, capsys) -> None:
    """A mistyped --mocap or --own folder is an error naming it (not a run on less data than asked for)."""
    from vpa_drake.cli import main
    from vpa_drake.pose.lifter_clips import load_clips

    HumanMotion(synthetic_clip(90), 30.0, np.ones((90, len(HUMAN_JOINTS)))).save(tmp_path / "walk.npz")
    with pytest.raises(InputError, match="mocap folder\\(s\\) not found: .*mocapp"):
        load_clips((tmp_path, tmp_path / "mocapp"), 30.0, 27)
    args = [
        "train-lifter",
        "--mocap",
        str(tmp_path),
        "--steps",
        "2",
        "-o",
        str(tmp_path / "x.pt"),
        "--log-dir",
        str(tmp_path / "log"),
        "--no-progress",
    ]
    assert main(args + ["--own", str(tmp_path / "mine")]) == 2
    assert f"not found: {tmp_path / 'mine'}" in capsys.readouterr().err and not (tmp_path / "x.pt").exists()
    with pytest.raises(InputError, match="no mocap folder: no readable mocap clips"):
        load_clips((), 30.0, 27)
