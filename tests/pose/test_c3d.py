"""C3D reader: joint centres from the shared marker files, gaps, and clear errors for missing markers."""

import ezc3d
import numpy as np
import pytest

from vpa_drake.errors import InputError
from vpa_drake.pose.c3d import C3DConfig, fill_gaps
from vpa_drake.pose.motion import JOINT_INDEX
from vpa_drake.pose.readers import read_motion

from .test_bvh import assert_mocap_quality

SHARED_C3D = {"MAC_Walk1.c3d": 60.0, "MAC_Sample_Jump2.c3d": 120.0, "Vicon_sub_labels_fullbody_walk.c3d": 60.0}


def write_c3d(path, labels, points_mm: np.ndarray, rate: float = 100.0) -> None:
    """Write markers (T, M, 3) in mm with ezc3d."""
    c3d = ezc3d.c3d()
    c3d["parameters"]["POINT"]["RATE"]["value"] = [rate]
    c3d["parameters"]["POINT"]["LABELS"]["value"] = tuple(labels)
    c3d["parameters"]["POINT"]["UNITS"]["value"] = ["mm"]
    data = np.ones((4, len(labels), points_mm.shape[0]))
    data[:3] = points_mm.transpose(2, 1, 0)
    c3d["data"]["points"] = data
    c3d.write(str(path))


@pytest.mark.parametrize("name", sorted(SHARED_C3D))
def test_shared_c3d_converts(shared_data, name):
    motion = read_motion(shared_data / "mocap" / "c3d" / name)
    assert motion.fps == SHARED_C3D[name]
    assert "units=mm" in motion.source and "up=z" in motion.source
    assert_mocap_quality(motion)
    legs = [JOINT_INDEX[j] for j in ("left_up_leg", "left_leg", "left_foot", "right_leg", "right_foot")]
    assert motion.confidence[:, legs].mean() > 0.8


def test_vicon_gaps_and_missing_arms(shared_data):
    """Plug-in-Gait lower body, markers lost at the ends: trimmed to the seen span, arms/head at 0."""
    motion = read_motion(shared_data / "mocap" / "c3d" / "Vicon_sub_labels_fullbody_walk.c3d")
    assert motion.num_frames < 333 and "frames 48-225" in motion.source
    for joint in ("head", "left_forearm", "left_hand", "right_forearm", "right_hand"):
        assert (motion.confidence[:, JOINT_INDEX[joint]] == 0).all()
    hip_width = np.linalg.norm(motion.joint("left_up_leg") - motion.joint("right_up_leg"), axis=1)
    assert 0.12 < np.median(hip_width) < 0.25  # Harrington hip joint centres, not ASIS width


def test_medial_markers_used_when_present(shared_data):
    """Jump2 has medial knee markers: the knee centre is their midpoint, between the two markers."""
    path = shared_data / "mocap" / "c3d" / "MAC_Sample_Jump2.c3d"
    default = read_motion(path)
    c3d = ezc3d.c3d(str(path))
    labels = c3d["parameters"]["POINT"]["LABELS"]["value"]
    pts = c3d["data"]["points"][:3].transpose(2, 1, 0)
    knees = [i for i, lab in enumerate(labels) if lab == "RKNE"][:2]
    mid_mm = pts[:, knees].mean(axis=1)
    raw_to_out = default.joint("right_leg") - mid_mm / 1000.0  # constant shift (ground) only
    assert np.ptp(raw_to_out, axis=0).max() < 1e-4


def test_missing_markers_are_named(tmp_path):
    rng = np.random.default_rng(0)
    labels = ["LASI", "RASI", "SACR", "LKNE", "LANK"]
    path = tmp_path / "partial.c3d"
    write_c3d(path, labels, rng.normal(0, 100, (20, len(labels), 3)) + [0, 0, 900])
    with pytest.raises(InputError, match=r"left_toe_base \(missing LTOE\); right_leg \(missing RKNE\+RKNM or RKNE\)"):
        read_motion(path)


def test_subset_of_real_markers(shared_data, tmp_path):
    """A real marker set with the toe markers removed: the error names exactly those."""
    c3d = ezc3d.c3d(str(shared_data / "mocap" / "c3d" / "MAC_Walk1.c3d"))
    labels = list(c3d["parameters"]["POINT"]["LABELS"]["value"])
    keep = [i for i, lab in enumerate(labels[:25]) if lab not in ("R.TO", "L.TO")]
    pts = c3d["data"]["points"][:3].transpose(2, 1, 0)[:, keep]
    path = tmp_path / "no_toes.c3d"
    write_c3d(path, [labels[i] for i in keep], pts, rate=60.0)
    with pytest.raises(InputError, match=r"left_toe_base \(missing LTOE\); right_toe_base \(missing RTOE\)"):
        read_motion(path)
    # All 25 real markers, with a short (5 frames) and a long (30 frames) gap in LKNE written as zeros.
    pts = c3d["data"]["points"][:3].transpose(2, 1, 0)[:, :25].copy()
    lkne = labels.index("LKNE")
    truth = pts[:, lkne].copy()
    pts[50:55, lkne] = 0.0
    pts[100:130, lkne] = 0.0
    gappy = tmp_path / "gappy.c3d"
    write_c3d(gappy, labels[:25], pts, rate=60.0)
    motion = read_motion(gappy)
    assert motion.num_frames == 151
    knee_conf = motion.confidence[:, JOINT_INDEX["left_leg"]]
    assert (knee_conf[50:55] == 0.5).all() and (knee_conf[100:130] == 0).all() and (knee_conf[:50] == 1).all()
    # The short gap is bridged close to the real knee path (walking: within a few cm).
    pts[:, lkne] = truth
    write_c3d(tmp_path / "full.c3d", labels[:25], pts, rate=60.0)
    full = read_motion(tmp_path / "full.c3d")
    error = np.linalg.norm(motion.joint("left_leg")[50:55] - full.joint("left_leg")[50:55], axis=1)
    assert error.max() < 0.03


def test_fill_gaps_confidence():
    traj = np.tile(np.arange(12.0)[:, None], (1, 3))
    traj[2:4] = np.nan  # short interior gap
    traj[6:11] = np.nan  # long interior gap
    markers = fill_gaps({"M": traj}, max_gap=2)
    np.testing.assert_allclose(markers.positions["M"][:, 0], np.arange(12.0))
    np.testing.assert_array_equal(markers.confidence["M"], [1, 1, 0.5, 0.5, 1, 1, 0, 0, 0, 0, 0, 1])


def test_config_is_typed():
    assert C3DConfig().knee_width_m == pytest.approx(0.10)
