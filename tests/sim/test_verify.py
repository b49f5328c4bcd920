"""`vpa verify` and its sweep on real Drake runs (a zero policy: every action must be reported as failing)."""

import json

import pytest

from vpa_drake.cli import main
from vpa_drake.errors import InputError
from vpa_drake.sim.scenario import Scenario
from vpa_drake.sim.sweep import AXES, SweepAxis, sweep
from vpa_drake.sim.verify import verify

from .test_policy_system import ZeroPolicy, write_policy


@pytest.fixture(scope="module")
def zero_policy(tmp_path_factory) -> str:
    return write_policy(tmp_path_factory.mktemp("policy") / "zero.onnx", module=ZeroPolicy())


def test_verify_reports_falls_and_round_trips_through_json(zero_policy, tmp_path):
    report = verify(zero_policy, simulators=("drake",), output_dir=tmp_path, actions=["flagger_signaling"])
    entry = report["actions"]["flagger_signaling"]
    assert entry["verdict"] == "fail" and entry["failure"] in ("loss of balance", "unstable recovery")
    assert json.loads((tmp_path / "report.json").read_text()) == json.loads(json.dumps(report))
    assert "flagger_signaling" in (tmp_path / "report.md").read_text()
    assert (tmp_path / "flagger_signaling_drake.html").stat().st_size > 100_000
    assert (tmp_path / "flagger_signaling_drake_log.npz").exists()


def test_verify_refuses_unknown_actions_and_simulators(zero_policy, tmp_path):
    with pytest.raises(InputError, match="not in suite"):
        verify(zero_policy, simulators=("drake",), output_dir=tmp_path, actions=["juggling"])
    assert main(["verify", "--policy", zero_policy, "--simulators", "gazebo", "--output", str(tmp_path)]) == 2
    assert not (tmp_path / "report.json").exists()


def test_sweep_axis_sets_nested_fields():
    push = next(a for a in AXES if a.name == "push_force")
    assert push.apply(Scenario(), 120.0).push.force_n == 120.0
    assert SweepAxis("f", "friction", "", (0.5,)).apply(Scenario(), 0.5).friction == 0.5


def test_sweep_finds_the_first_failing_value(zero_policy, tmp_path):
    axes = (SweepAxis("friction", "friction", "", (1.0, 0.5)),)
    report = sweep(zero_policy, output_dir=tmp_path, actions=["flagger_signaling"], axes=axes)
    cell = report["actions"]["flagger_signaling"]["friction"]
    assert cell["fails_at"] == 1.0 and len(cell["runs"]) == 1  # fails at once; harder values are skipped
    assert "flagger_signaling" in (tmp_path / "sweep.md").read_text()
