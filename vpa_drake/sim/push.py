"""`PushSystem`: a timed horizontal push on the pelvis, for robustness sweeps."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import Context, DiagramBuilder, LeafSystem

from vpa_drake.sim.plant import G1Handles
from vpa_drake.sim.scenario import Push


class PushSystem(LeafSystem):
    """Output port `spatial_forces`: the scenario's push on the pelvis origin while it lasts, else nothing."""

    def __init__(self, g1: G1Handles, push: Push):
        super().__init__()
        self._body = g1.plant.GetBodyByName("pelvis", g1.model).index()
        self._push = push
        heading = np.deg2rad(push.direction_deg)
        self._force = push.force_n * np.array([np.cos(heading), np.sin(heading), 0.0])
        self.DeclareAbstractOutputPort(
            "spatial_forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]), self._calc
        )

    def _calc(self, context: Context, output) -> None:
        t = context.get_time()
        active = self._push.start_s <= t < self._push.start_s + self._push.duration_s
        forces = []
        if active:
            applied = ExternallyAppliedSpatialForce()
            applied.body_index = self._body
            applied.p_BoBq_B = np.zeros(3)
            applied.F_Bq_W = SpatialForce(tau=np.zeros(3), f=self._force)
            forces.append(applied)
        output.set_value(forces)


def AddPush(builder: DiagramBuilder, g1: G1Handles, push: Push) -> PushSystem | None:
    """Add the push (if it has a force) into the plant's applied spatial force input."""
    if push.force_n <= 0:
        return None
    system = builder.AddNamedSystem("push", PushSystem(g1, push))
    builder.Connect(system.GetOutputPort("spatial_forces"), g1.plant.get_applied_spatial_force_input_port())
    return system
