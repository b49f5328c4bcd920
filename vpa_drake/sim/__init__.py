"""Verification in Drake: the robot's MultibodyPlant, the LeafSystems (motion source, policy, retargeter,
monitors), the tracking diagram, and the suites and reports of `vpa verify`.

Public API (imported on first use):
- `Scenario`, `load_scenario(path=None, **overrides)` (scenario.py): time step, contact, friction, pushes (typed YAML).
- `AddRobot(builder, scenario, spec=G1)` (plant.py): the robot on the ground with PD actuation.
- `StudentPolicySystem` (policy_system.py): an exported policy as a LeafSystem at its control rate.
- `build_tracking_diagram(motion, make_controller, scenario)`, `run_drake_tracking(motion, make_controller,
  scenario) -> (evaluation, RunLog)` (tracking.py): one clip tracked in Drake and judged.
- `verify_motions(policy_path, motions, title=..., output_dir=...)` (verify.py): a verdict per action in each
  simulator, report.json / report.md; `sim.verify.verify(policy_path, suite=..., output_dir=...)` runs a suite.
"""

from __future__ import annotations

from vpa_drake.lazy import lazy_exports

_EXPORTS = {
    "Scenario": "scenario",
    "load_scenario": "scenario",
    "AddRobot": "plant",
    "StudentPolicySystem": "policy_system",
    "build_tracking_diagram": "tracking",
    "run_drake_tracking": "tracking",
    "verify_motions": "verify",
}
__getattr__, __all__ = lazy_exports(__name__, _EXPORTS)
