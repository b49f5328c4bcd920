"""Construction action suite: catalogue parsing, the eight evaluated actions' plausibility, API and CLI."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from vpa_drake.actions import catalogue, checks, make_action, suite, trials
from vpa_drake.actions.catalogue import read_catalogue
from vpa_drake.cli import main
from vpa_drake.errors import InputError
from vpa_drake.pose.motion import HumanMotion

SHARED = Path(__file__).resolve().parents[2] / "../shared/data"
EIGHT = (
    "flagger_signaling",
    "wheelbarrow_pushing",
    "over_shoulder_carry",
    "steel_rod_carry",
    "concrete_block_carry",
    "wheelbarrow_dragging",
    "wood_panel_carry",
    "pipe_carry",
)
CATALOGUE_YAML = Path(__file__).resolve().parents[2] / "vpa_drake/actions/catalogue.yaml"


def test_catalogue_has_the_papers_30_actions():
    cat = catalogue()
    assert len(cat.actions) == 30
    assert cat.suite("eight") == EIGHT
    for name, action in cat.actions.items():
        assert action.description and action.body_parts, name
        assert action.posture in cat.postures
        assert (action.recording is not None) or action.source == "parametric", name
    assert all(cat.actions[n].evaluated and cat.actions[n].source == "parametric" for n in EIGHT)
    assert sum(a.evaluated for a in cat.actions.values()) == 8
    assert sum(a.recording is not None for a in cat.actions.values()) >= 5


def test_unknown_catalogue_key_is_a_clear_error(tmp_path):
    raw = yaml.safe_load(CATALOGUE_YAML.read_text())
    raw["actions"][3]["speed"] = 2.0
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(raw))
    with pytest.raises(InputError, match=r"actions\[3\].*unknown key.*speed"):
        read_catalogue(bad)
    raw["actions"][3].pop("speed")
    raw["postures"]["free"]["load"]["hand"] = [0.0, 1.0]
    bad.write_text(yaml.safe_dump(raw))
    with pytest.raises(InputError, match="expected 3 values"):
        read_catalogue(bad)
    raw["postures"]["free"]["load"]["hand"] = [0.0, 1.0, 0.0]
    raw["actions"][3].pop("name")
    bad.write_text(yaml.safe_dump(raw))
    with pytest.raises(InputError, match=r"actions\[3\]: missing required key\(s\) \['name'\]"):
        read_catalogue(bad)


@pytest.mark.parametrize("seed", [0, 7])
@pytest.mark.parametrize("name", EIGHT)
def test_eight_are_plausible_without_shared_data(name, seed):
    motion = make_action(name, seed, real=False)
    assert isinstance(motion, HumanMotion)
    assert 5.0 <= motion.duration_s <= 10.0
    assert checks.bone_length_drift(motion) < 0.02
    assert checks.lowest_foot_z(motion) > -0.01
    slides = checks.foot_slides(motion)
    assert slides and max(slides) < 0.02
    assert checks.speed_violations(motion) == {}
    # The whole body stays on or above the ground and upright.
    assert motion.joints[:, :, 2].min() > -0.01
    assert np.all(motion.joint("head")[:, 2] > motion.joint("hips")[:, 2])


def test_walks_move_at_walking_speed_and_dragging_goes_backwards():
    for name in EIGHT:
        motion = make_action(name, 0, real=False)
        speed = (motion.joint("hips")[-1, 0] - motion.joint("hips")[0, 0]) / motion.duration_s
        lower = catalogue().action(name).lower.mode
        expected = {"walk": (0.7, 1.8), "walk_backward": (-1.2, -0.4), "stand": (-0.05, 0.05)}[lower]
        assert expected[0] < speed < expected[1], (name, speed)


def test_checks_detect_a_sliding_foot():
    motion = make_action("pipe_carry", 0, real=False)
    joints = motion.joints.copy()
    joints[:, 19, 0] += np.linspace(0.0, 0.5, motion.num_frames)  # right ankle drifts 0.5 m forward
    joints[:, 20, 0] += np.linspace(0.0, 0.5, motion.num_frames)
    slid = HumanMotion(joints, motion.fps, motion.confidence)
    assert max(checks.foot_slides(slid)) > 0.02
    assert checks.bone_length_drift(slid) > 0.02


def test_seeds_differ_and_repeat():
    a, b = make_action("steel_rod_carry", 1), make_action("steel_rod_carry", 1)
    assert np.array_equal(a.joints, b.joints)
    c = make_action("steel_rod_carry", 2)
    assert a.joints.shape != c.joints.shape or not np.allclose(a.joints, c.joints)
    grid = trials("concrete_block_carry", subjects=5, reps=3, seed=0)
    assert len(grid) == 15
    heights = {s: float(np.ptp(m.joints[0, :, 2])) for (s, r), m in grid.items() if r == 0}
    assert len({round(h, 3) for h in heights.values()}) == 5
    firsts = [m.joints[0] for m in grid.values()]
    assert all(not np.allclose(firsts[0], f) for f in firsts[1:])


def test_suite_and_unknown_names():
    motions = suite("eight", seed=3)
    assert tuple(motions) == EIGHT
    with pytest.raises(InputError, match="unknown action 'carry_piano'"):
        make_action("carry_piano")
    with pytest.raises(InputError, match="unknown suite"):
        suite("nine")
    with pytest.raises(InputError, match="no recording"):
        make_action("flagger_signaling", real=True, data_dir=SHARED)


def test_cli_make_writes_motion_and_preview(tmp_path, capsys):
    out, png = tmp_path / "pipe.npz", tmp_path / "pipe.png"
    assert main(["actions", "make", "pipe_carry", "--seed", "4", "-o", str(out), "--preview", str(png)]) == 0
    loaded = HumanMotion.load(out)
    assert np.allclose(loaded.joints, make_action("pipe_carry", 4).joints)
    assert png.stat().st_size > 5000
    assert main(["actions", "make", "nope", "-o", str(tmp_path / "x.npz")]) == 2
    assert main(["actions", "make", "pipe_carry", "-o", str(tmp_path / "x.txt")]) == 2
    assert not list(tmp_path.glob("x*"))
    assert main(["actions", "list"]) == 0
    assert "wheelbarrow_dragging" in capsys.readouterr().out


@pytest.fixture
def shared() -> Path:
    if not (SHARED / "mocap").is_dir():
        pytest.skip(f"shared data not present at {SHARED.resolve()}")
    return SHARED


def test_real_recordings_compose(shared):
    block = make_action("concrete_block_carry", 0, real=True, data_dir=shared)
    assert "recorded lower body" in block.source
    assert checks.bone_length_drift(block) < 0.05  # recorded legs carry the mocap's own length noise
    box = make_action("box_lifting", 0, data_dir=shared)  # default source: the OMOMO recording
    assert "sub3_largebox_003" in box.source and box.num_frames > 100
    stand_in = make_action("box_lifting", 0)  # no data folder given: parametric stand-in
    assert "parametric" in stand_in.source
