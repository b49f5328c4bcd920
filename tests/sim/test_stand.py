"""The stand scenario in both simulators, the scenario loader, and `vpa stand`."""

import json

import pytest

from vpa_drake.cli import main
from vpa_drake.errors import InputError
from vpa_drake.rl.stand_mujoco import run_stand_mujoco
from vpa_drake.robots import G1, H1
from vpa_drake.sim.scenario import load_scenario
from vpa_drake.sim.stand import run_stand_drake


def sag_tolerance_m(spec) -> float:
    """How far the pelvis may sink while standing: 3 cm for the G1, the same fraction of the standing height for
    another robot (the H1's pelvis stands 1.32 times as high: 4 cm)."""
    return 0.03 * spec.default_base_height / G1.default_base_height


def assert_stood(metrics: dict, spec) -> None:
    assert not metrics["fell"]
    assert metrics["pelvis_height_start_m"] - metrics["pelvis_height_min_m"] < sag_tolerance_m(spec)
    assert abs(metrics["pelvis_height_final_m"] - metrics["pelvis_height_start_m"]) < sag_tolerance_m(spec)


@pytest.mark.parametrize(
    ("spec", "contact_model"),
    [(G1, "point"), (G1, "hydroelastic_feet"), (H1, "point")],
    ids=["g1-point", "g1-hydroelastic_feet", "h1-point"],
)
def test_drake_stands_ten_seconds(tmp_path, spec, contact_model):
    metrics = run_stand_drake(load_scenario(contact_model=contact_model, record_meshcat=False), tmp_path, spec)
    assert_stood(metrics, spec)
    assert metrics["duration_s"] == pytest.approx(10.0) and metrics["robot"] == spec.name
    assert json.loads((tmp_path / "metrics.json").read_text()) == metrics


@pytest.mark.parametrize("spec", [G1, H1], ids=["g1", "h1"])
def test_mujoco_stands_ten_seconds(tmp_path, spec):
    assert_stood(run_stand_mujoco(load_scenario(), tmp_path, spec), spec)


@pytest.mark.parametrize("spec", [G1, H1], ids=["g1", "h1"])
def test_weak_gains_fall_and_are_reported(tmp_path, spec):
    """The check can fail: with a tenth of the robot's stiffness it collapses."""
    metrics = run_stand_mujoco(load_scenario(kp_scale=0.1, kd_scale=0.1, duration_s=3.0), tmp_path, spec)
    assert metrics["fell"] and metrics["fell_at_s"] < 3.0


def test_h1_under_the_pelvis_tilt_law_falls(tmp_path):
    """Why the H1 balances its centre of mass (vpa_drake/balance.py): with the G1's pelvis-tilt law it falls."""
    import dataclasses

    metrics = run_stand_mujoco(load_scenario(duration_s=4.0), tmp_path, dataclasses.replace(H1, balance_lean="pelvis"))
    assert metrics["fell"]


def test_unknown_scenario_key_names_the_key(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("time_step: 0.002\ncontact_modle: point\n")
    with pytest.raises(InputError, match="contact_modle"):
        load_scenario(bad)


def test_bad_contact_model_is_refused(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("contact_model: soft\n")
    with pytest.raises(InputError, match="contact_model"):
        load_scenario(bad)


@pytest.mark.parametrize("robot", ["g1", "h1"])
def test_cli_stand_writes_metrics_and_meshcat_html(tmp_path, robot):
    assert main(["stand", "--robot", robot, "--simulator", "drake", "--duration", "1", "--output", str(tmp_path)]) == 0
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert {"fell", "pelvis_height_min_m", "pelvis_height_final_m", "realtime_factor", "simulator"} <= set(metrics)
    assert not metrics["fell"] and metrics["robot"].startswith(robot)
    html = (tmp_path / "meshcat.html").read_text()
    assert html.startswith("<!DOCTYPE html>") or "<html" in html[:200]
    assert len(html) > 100_000  # self-contained: the viewer and the recording are inline


def test_meshcat_recording_renders_in_chromium(tmp_path):
    """The saved HTML is self-contained and shows the robot (needs Debian's chromium; skipped without it)."""
    import shutil

    import matplotlib.image

    from vpa_drake.sim.meshcat_io import screenshot_html

    if shutil.which("chromium") is None:
        pytest.skip("chromium not installed")
    assert main(["stand", "--duration", "0.5", "--output", str(tmp_path)]) == 0
    screenshot_html(tmp_path / "meshcat.html", tmp_path / "shot.png")
    image = matplotlib.image.imread(tmp_path / "shot.png")[..., :3]
    centre = image[200:500, 300:600]  # where the default camera puts the robot
    assert centre.std() > 0.05  # WebGL drew the scene: a failed page is uniform
