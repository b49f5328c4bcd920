"""Robot descriptions as data: one `RobotSpec` per humanoid (spec.py), looked up by name.

Adding a robot: write its module here (a RobotSpec), register it in ROBOTS, write its model with
tools/make_robot_model.py; README.md ("How to add a third robot") lists the files in order.
"""

from __future__ import annotations

from vpa_drake.errors import InputError
from vpa_drake.robots.g1 import G1
from vpa_drake.robots.h1 import H1
from vpa_drake.robots.spec import RobotSpec

# Short name (the CLI's --robot) -> spec.
ROBOTS: dict[str, RobotSpec] = {"g1": G1, "h1": H1}


def get_robot(name: str) -> RobotSpec:
    """The spec of a robot by its short name ("h1") or model name ("h1_19dof")."""
    for key, spec in ROBOTS.items():
        if name in (key, spec.name):
            return spec
    raise InputError(f"unknown robot {name!r}; expected one of {sorted(ROBOTS)}")


__all__ = ["G1", "H1", "ROBOTS", "RobotSpec", "get_robot"]
