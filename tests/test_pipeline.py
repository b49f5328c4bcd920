"""`vpa run` and `vpa demo` end to end on real inputs (a zero policy keeps the Drake runs short)."""

import json
from pathlib import Path

import numpy as np
import pytest
from sim.test_policy_system import ZeroPolicy, write_policy

from vpa_drake.actions import make_action
from vpa_drake.cli import main
from vpa_drake.paths import models_dir
from vpa_drake.pose.camera import FOOT_JOINTS
from vpa_drake.pose.motion import JOINT_INDEX, HumanMotion
from vpa_drake.pose.video import MAX_SUNKEN_FOOT_M
from vpa_drake.retarget import RobotMotion
from vpa_drake.robots import H1

FEET = [JOINT_INDEX[n] for n in FOOT_JOINTS]


@pytest.fixture(scope="module")
def zero_policy(tmp_path_factory) -> str:
    return write_policy(tmp_path_factory.mktemp("policy") / "zero.onnx", module=ZeroPolicy())


def assert_complete_run(out: Path, name: str) -> dict:
    report = json.loads((out / "report.json").read_text())
    for suffix in ("_human_motion.npz", "_robot_motion.npz", "_drake.html", "_drake_log.npz", "_plots.png"):
        assert (out / f"{name}{suffix}").is_file(), suffix
    assert (out / "report.md").read_text().startswith("# Verification report")
    return report


def test_run_on_a_generated_human_motion_without_shared_data(zero_policy, tmp_path):
    source = tmp_path / "pipe_carry.npz"
    make_action("pipe_carry", seed=1, real=False).save(source)
    assert main(["run", str(source), "--policy", zero_policy, "--output", str(tmp_path / "out")]) == 1  # verdict fail
    report = assert_complete_run(tmp_path / "out", "pipe_carry")
    assert report["actions"]["pipe_carry"]["verdict"] == "fail"  # a zero policy cannot carry a pipe


@pytest.mark.parametrize(
    "relative",
    [
        "mocap/bvh/131_01.bvh",
        "mocap/c3d/MAC_Walk1.c3d",
        "mocap/omomo/sub3_largebox_003.npz",
        "video/walk_side_whitebg.mp4",
        "video/sports2d_walk_jump.mp4",
        "video/pose2sim_single_person/videos/cam01.mp4",
    ],
)
def test_run_on_shared_mocap_and_videos(zero_policy, shared_data, tmp_path, relative):
    path = shared_data / relative
    rc = main(["run", str(path), "--policy", zero_policy, "--output", str(tmp_path)])
    report = json.loads((tmp_path / "report.json").read_text())
    assert rc == (0 if report["summary"]["passed"] == report["summary"]["actions"] else 1)
    names = report["actions"]
    assert all(n == path.stem or n.startswith(f"{path.stem}_part") for n in names)  # stretches with a person
    for name in names:
        assert_complete_run(tmp_path, name)
        if path.suffix == ".mp4":  # every stretch of a video stands on its own ground
            feet = HumanMotion.load(tmp_path / f"{name}_human_motion.npz").joints[:, FEET, 2].min(axis=1)
            assert abs(np.median(feet)) < 0.05 and feet.min() > -MAX_SUNKEN_FOOT_M
    if path.name == "sports2d_walk_jump.mp4":  # the track leaves the jumper on the box for the walker on the grass
        assert len(names) == 2  # the walker's stretch is verified too, not sunk 2 m under the box top and dropped


def test_run_on_a_corrupt_video_fails_clearly_and_writes_no_report(zero_policy, tmp_path, capsys):
    bad = tmp_path / "broken.mp4"
    bad.write_bytes(b"\x00\x01 not a video" * 100)
    assert main(["run", str(bad), "--policy", zero_policy, "--output", str(tmp_path / "out")]) == 2
    assert "broken.mp4" in capsys.readouterr().err
    assert not (tmp_path / "out" / "report.json").exists()


def test_run_with_a_missing_policy_is_a_clear_error(tmp_path, capsys):
    source = tmp_path / "flag.npz"
    make_action("flagger_signaling", real=False).save(source)
    assert main(["run", str(source), "--policy", str(tmp_path / "none.pt"), "--output", str(tmp_path / "o")]) == 2
    assert "none.pt" in capsys.readouterr().err


def test_demo_runs_the_eight_actions(zero_policy, tmp_path):
    assert main(["demo", "--policy", zero_policy, "--output", str(tmp_path)]) == 1  # no action passes
    report = json.loads((tmp_path / "report.json").read_text())
    assert len(report["actions"]) == 8 and report["summary"]["passed"] == 0


def _with_unseen_frames(human, unseen: slice):
    """The motion with frames `unseen` held and marked as showing no person, as the video reader leaves them."""
    joints, conf = human.joints.copy(), human.confidence.copy()
    joints[unseen] = joints[unseen.start - 1 if unseen.start else unseen.stop]
    conf[unseen] = 0.0
    return type(human)(joints, human.fps, conf, human.source)


def test_person_spans_skip_frames_without_a_person():
    human = make_action("pipe_carry", seed=1, real=False)
    fps, n = human.fps, human.num_frames
    assert human.person_spans() == [(0, n)]
    late = _with_unseen_frames(human, slice(0, int(1.5 * fps)))
    assert late.person_spans() == [(int(1.5 * fps), n)]
    gap = _with_unseen_frames(human, slice(int(1.5 * fps), int(3.0 * fps)))
    assert gap.person_spans() == [(0, int(1.5 * fps)), (int(3.0 * fps), n)]
    short = _with_unseen_frames(human, slice(int(1.5 * fps), int(1.5 * fps) + 3))  # bridged, as interpolated
    assert short.person_spans() == [(0, n)]
    assert gap.person_spans(min_s=2.0) == [(int(3.0 * fps), n)]  # the 1.5 s stretch is too short
    back = int(1.5 * fps) + 3
    elsewhere = type(human)(
        short.joints + (np.arange(n) >= back)[:, None, None] * [3.0, 0.0, 0.0], fps, short.confidence
    )
    assert elsewhere.person_spans() == [(0, int(1.5 * fps)), (back, n)]  # 3 m in 0.13 s: another person


def test_run_verifies_only_the_stretches_that_show_a_person(zero_policy, tmp_path):
    human = make_action("pipe_carry", seed=1, real=False)
    source = tmp_path / "gap.npz"
    _with_unseen_frames(human, slice(int(1.5 * human.fps), int(3.0 * human.fps))).save(source)
    assert main(["run", str(source), "--policy", zero_policy, "--output", str(tmp_path / "out")]) == 1
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert sorted(report["actions"]) == ["gap_part1", "gap_part2"] and report["summary"]["passed"] < 2
    assert_complete_run(tmp_path / "out", "gap_part1")


def test_run_with_the_ik_retargeter_verifies_the_ik_reference(zero_policy, tmp_path):
    from vpa_drake.retarget.ik import IKConfig, retarget_ik
    from vpa_drake.retarget.motion import RobotMotion

    source = tmp_path / "carry.npz"
    human = make_action("pipe_carry", seed=2, real=False)
    human.save(source)
    out = tmp_path / "out"
    rc = main(["run", str(source), "--policy", zero_policy, "--output", str(out), "--retargeter", "ik"])
    assert rc == (0 if json.loads((out / "report.json").read_text())["summary"]["passed"] == 1 else 1)
    assert_complete_run(out, "carry")
    robot = RobotMotion.load(out / "carry_robot_motion.npz")
    expected, _ = retarget_ik(HumanMotion.load(source), IKConfig(fps=50.0))
    assert robot.fps == 50.0
    np.testing.assert_allclose(robot.qpos, expected.qpos, atol=1e-6)


def test_run_offers_every_retargeter_the_pipeline_knows(capsys):
    import re

    from vpa_drake.cli import build_parser
    from vpa_drake.pipeline import RETARGETERS

    parser = build_parser()
    for kind in RETARGETERS:
        assert parser.parse_args(["run", "in.mp4", "--output", "out", "--retargeter", kind]).retargeter == kind
    with pytest.raises(SystemExit):
        parser.parse_args(["run", "in.mp4", "--output", "out", "--retargeter", "bogus"])
    offered = re.search(r"choose from (.*)\)", capsys.readouterr().err).group(1)
    assert set(re.findall(r"'(\w+)'", offered)) == set(RETARGETERS)


def test_run_on_the_h1_retargets_and_shows_it_and_says_it_is_not_tracked(tmp_path, capsys):
    source = tmp_path / "wood_panel_carry.npz"
    human = make_action("wood_panel_carry", seed=1, real=False)
    human.frames(0, 60).save(source)
    out = tmp_path / "out"
    assert main(["run", str(source), "--robot", "h1", "--output", str(out)]) == 0  # by IK: no H1 network yet
    report = json.loads((out / "report.json").read_text())
    assert report["robot"] == "h1_19dof" and report["tracked"] is False and report["retargeter"] == "ik"
    motion = RobotMotion.load(out / "wood_panel_carry_robot_motion.npz", H1)
    assert motion.num_frames > 0
    assert (out / "wood_panel_carry_meshcat.html").stat().st_size > 100_000
    said = capsys.readouterr().out
    assert "tracking on the h1_19dof is not part of this version" in said


def test_run_on_the_h1_with_a_g1_policy_is_refused_saying_so(tmp_path, capsys):
    source = tmp_path / "pipe_carry.npz"
    make_action("pipe_carry", seed=1, real=False).save(source)
    policy = str(models_dir() / "policy/student.onnx")
    assert main(["run", str(source), "--robot", "h1", "--policy", policy, "--output", str(tmp_path / "o")]) == 2
    assert "a policy for the g1_23dof cannot drive the h1_19dof" in capsys.readouterr().err
    assert not (tmp_path / "o" / "report.json").exists()


def test_run_on_the_h1_by_a_network_it_does_not_have_is_refused_before_any_work(tmp_path, capsys):
    source = tmp_path / "pipe_carry.npz"
    make_action("pipe_carry", seed=1, real=False).frames(0, 30).save(source)
    out = tmp_path / "o"
    assert main(["run", str(source), "--robot", "h1", "--retargeter", "network", "--output", str(out)]) == 2
    assert "no retargeting network checkpoint for the h1_19dof" in capsys.readouterr().err
    assert not out.exists()
