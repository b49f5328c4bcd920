"""Construction action suite: the paper's action catalogue as human motions.

Public API: `make_action(name, seed=0) -> HumanMotion`, `suite(name="eight", seed=0) -> dict`,
`trials(name, subjects=5, reps=3, seed=0)`, `catalogue()` (the parsed `catalogue.yaml`).
"""

from vpa_drake.actions.catalogue import catalogue
from vpa_drake.actions.generate import make_action, suite, trials

__all__ = ["catalogue", "make_action", "suite", "trials"]
