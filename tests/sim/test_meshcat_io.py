"""The process's one Meshcat server: reused, localhost only, emptied before each recording."""

from pydrake.geometry import Rgba, Sphere

from vpa_drake.sim.meshcat_io import make_meshcat


def test_meshcat_is_reused_and_starts_empty():
    first = make_meshcat()
    first.SetObject("human/left_from_last_run", Sphere(0.1), Rgba(1, 0, 0, 1))
    assert first.HasPath("human/left_from_last_run")
    second = make_meshcat()
    assert second is first  # one server per process
    assert not second.HasPath("human/left_from_last_run")  # the next recording does not show the last run's objects
    assert second.web_url().startswith(("http://localhost", "http://127.0.0.1"))
