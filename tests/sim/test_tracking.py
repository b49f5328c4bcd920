"""Tracking a RobotMotion in a real Drake diagram: the verdict can pass and can fail."""

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from vpa_drake import robot
from vpa_drake.evaluation import LOSS_OF_BALANCE
from vpa_drake.retarget import RobotMotion
from vpa_drake.sim import stand
from vpa_drake.sim.motion_source import ReferencePDController, RobotMotionSource, sample_frame
from vpa_drake.sim.plant import AddG1
from vpa_drake.sim.scenario import Scenario
from vpa_drake.sim.tracking import run_drake_tracking


@pytest.fixture(scope="module")
def standing_motion() -> RobotMotion:
    return stand.standing_motion(Scenario(duration_s=3.0, drop_height_m=0.0))


def test_plain_pd_on_the_reference_falls_and_is_reported_as_loss_of_balance(standing_motion):
    result, log = run_drake_tracking(
        standing_motion, lambda g1: ReferencePDController(), Scenario(record_meshcat=False)
    )
    assert result["fell"] and not result["success"]
    assert result["failure_mode"] == LOSS_OF_BALANCE
    assert 0.3 < result["fell_at_s"] < 3.0
    assert log.times[-1] < standing_motion.duration_s  # stopped shortly after the fall


def test_balancing_controller_passes_with_small_error_and_records(standing_motion, tmp_path):
    result, _ = run_drake_tracking(
        standing_motion, stand.make_stand_controller, Scenario(), html_path=tmp_path / "run.html"
    )
    assert result["success"] and result["failure_mode"] is None
    assert result["mpjpe_mm"] < 40.0
    assert result["min_support_margin_m"] > 0.0
    assert result["peak_contact_force_n"] > 300.0  # the robot's weight, about 348 N, and the landing
    assert result["foot_slip_m"] < 0.02
    assert (tmp_path / "run.html").stat().st_size > 100_000


def test_motion_source_interpolates_and_holds_the_last_frame(standing_motion):
    qpos = np.tile(robot.default_qpos(), (3, 1))
    qpos[:, 0] = [0.0, 0.1, 0.2]
    motion = RobotMotion.from_qpos(qpos, fps=10.0)
    assert sample_frame(motion, 0.05)[0][0] == pytest.approx(0.05)
    assert sample_frame(motion, 5.0)[0][0] == pytest.approx(0.2)
    source = RobotMotionSource(motion)
    assert {source.get_output_port(i).get_name() for i in range(source.num_output_ports())} == {
        "reference_qpos",
        "reference_qvel",
        "reference_keypoints",
    }


def test_a_hard_push_topples_the_standing_robot(standing_motion):
    from vpa_drake.sim.scenario import Push

    pushed = Scenario(record_meshcat=False, push=Push(start_s=1.0, duration_s=0.1, force_n=150.0))
    result, _ = run_drake_tracking(standing_motion, stand.make_stand_controller, pushed)
    assert result["fell"] and result["fell_at_s"] > 1.0


def test_hand_payload_adds_its_weight_to_the_feet():
    plain, loaded = (AddG1(DiagramBuilder(), Scenario(hand_payload_kg=kg)) for kg in (0.0, 2.0))
    masses = [g.plant.CalcTotalMass(g.plant.CreateDefaultContext()) for g in (plain, loaded)]
    assert masses[1] - masses[0] == pytest.approx(2.0)
