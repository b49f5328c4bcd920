"""Shared fixtures: the real external data beside the repo (../shared/data), skipped where absent; a TorchScript
policy."""

from pathlib import Path

import pytest

SHARED_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"


@pytest.fixture(scope="session")
def shared_data() -> Path:
    """Path of ../shared/data; skips the test where it is absent (a fresh user machine)."""
    if not SHARED_DATA.is_dir():
        pytest.skip(f"real test data not found at {SHARED_DATA}")
    return SHARED_DATA


@pytest.fixture(scope="session")
def torchscript_student() -> Path:
    """A trained student as TorchScript (.pt + .json; stage s7, the committed student until 2026-12-22): the
    format `vpa export-onnx` converts, and a policy whose network can carry state, which ONNX files cannot."""
    return Path(__file__).resolve().parent / "data" / "torchscript_student.pt"
