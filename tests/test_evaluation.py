"""Simulator-independent evaluation: MPJPE, groups, failure modes."""

import numpy as np
import pytest

from vpa_drake import robot
from vpa_drake.evaluation import (
    LOSS_OF_BALANCE,
    TRACKING_BREAKDOWN,
    UNSTABLE_RECOVERY,
    failure_mode,
    recoveries,
    tracking_metrics,
)


def test_identical_keypoints_have_zero_error_and_offsets_show_per_group():
    ref = np.random.default_rng(0).normal(size=(5, 14, 3))
    assert tracking_metrics(ref, ref)["mpjpe_mm"] == 0.0
    moved = ref.copy()
    moved[:, robot.KEYPOINT_NAMES.index("left_wrist"), 0] += 0.1
    metrics = tracking_metrics(moved, ref)
    assert metrics["mpjpe_by_group_mm"]["hand"] == pytest.approx(50.0)  # 100 mm on one of two wrists
    assert metrics["mpjpe_by_group_mm"]["foot"] == 0.0
    assert metrics["mpjpe_mm"] == pytest.approx(100.0 / 14)


def test_root_relative_error_ignores_a_global_shift():
    ref = np.random.default_rng(1).normal(size=(4, 14, 3))
    metrics = tracking_metrics(ref + [0.3, 0.0, 0.0], ref)
    assert metrics["mpjpe_mm"] == pytest.approx(300.0)
    assert metrics["mpjpe_root_relative_mm"] == pytest.approx(0.0, abs=1e-9)


def test_wrong_keypoint_count_is_refused():
    with pytest.raises(ValueError, match="14"):
        tracking_metrics(np.zeros((3, 13, 3)), np.zeros((3, 13, 3)))


def test_failure_modes():
    times = np.arange(10) * 0.1
    steady_then_fall = np.array([0.05, 0.06, 0.08, 0.1, 0.2, 0.3, 0.6, 0.8, 0.9, 0.9])
    recovered_then_fall = np.array([0.05, 0.3, 0.2, 0.1, 0.2, 0.3, 0.6, 0.8, 0.9, 0.9])
    assert recoveries(steady_then_fall) == 0 and recoveries(recovered_then_fall) == 1
    assert failure_mode(times, None, None, steady_then_fall) is None
    assert failure_mode(times, 7, 6, steady_then_fall) == LOSS_OF_BALANCE  # the breakdown was the fall starting
    assert failure_mode(times, 7, 6, recovered_then_fall) == UNSTABLE_RECOVERY
    assert failure_mode(times, None, 6, steady_then_fall) == TRACKING_BREAKDOWN


def test_run_log_round_trips_through_npz(tmp_path):
    from vpa_drake.evaluation import RunLog

    rng = np.random.default_rng(2)
    log = RunLog(
        times=np.arange(4) * 0.02,
        keypoints=rng.normal(size=(4, 14, 3)),
        reference_keypoints=rng.normal(size=(4, 14, 3)),
        pelvis_z=np.full(4, 0.78),
        pelvis_quat_wxyz=np.tile([1.0, 0, 0, 0], (4, 1)),
        foot_force_n=rng.uniform(size=(4, 2)),
        support_margin_m=np.array([0.05, np.nan, 0.02, 0.01]),
        foot_velocity=rng.normal(size=(4, 2, 3)),
        wall_time_s=0.5,
    )
    log.save(tmp_path / "log.npz")
    loaded = RunLog.load(tmp_path / "log.npz")
    for name in ("times", "keypoints", "foot_force_n", "foot_velocity"):
        assert np.array_equal(getattr(loaded, name), getattr(log, name))
    assert np.array_equal(loaded.support_margin_m, log.support_margin_m, equal_nan=True)
    assert loaded.wall_time_s == 0.5
