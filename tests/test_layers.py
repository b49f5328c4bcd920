"""Layers: the simulator-neutral core imports neither simulator, training imports no Drake; every subpackage's
public names resolve."""

import importlib
import subprocess
import sys

import pytest

CORE = (
    "vpa_drake.robot",
    "vpa_drake.robots",
    "vpa_drake.contact",
    "vpa_drake.falls",
    "vpa_drake.feasibility",
    "vpa_drake.gate",
    "vpa_drake.evaluation",
    "vpa_drake.rotations",
    "vpa_drake.pose.motion",
    "vpa_drake.retarget.motion",
    "vpa_drake.library.split",
)
TRAINING = ("vpa_drake.rl.train", "vpa_drake.rl.track", "vpa_drake.rl.export", "vpa_drake.rl.stand_mujoco")
PACKAGES = (
    "vpa_drake.actions",
    "vpa_drake.library",
    "vpa_drake.pose",
    "vpa_drake.retarget",
    "vpa_drake.rl",
    "vpa_drake.robots",
    "vpa_drake.sim",
)


def loaded_simulators(module: str) -> set[str]:
    """Which of pydrake and mujoco a fresh interpreter has loaded after importing `module`."""
    code = f"import sys, {module}; print(' '.join(m for m in ('pydrake', 'mujoco') if m in sys.modules))"
    return set(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split())


@pytest.mark.parametrize("module", CORE)
def test_the_core_loads_no_simulator(module: str) -> None:
    assert loaded_simulators(module) == set()


@pytest.mark.parametrize("module", TRAINING)
def test_training_loads_no_drake(module: str) -> None:
    assert loaded_simulators(module) == {"mujoco"}


@pytest.mark.parametrize("package", PACKAGES)
def test_public_names_resolve(package: str) -> None:
    module = importlib.import_module(package)
    assert module.__all__, f"{package} declares no public API"
    for name in module.__all__:
        assert getattr(module, name) is not None
