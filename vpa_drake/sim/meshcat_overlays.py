"""What a recording shows beside the robot: a camera that follows it, and each foot's contact (load and slip).

Added to a Meshcat recording after the run, from the run's log (`RunLog`), so they cost nothing during simulation:
- the view follows the pelvis as the robot walks (a walking carry leaves a fixed view after about 3 s): the scene
  (everything under /drake) is shifted back by the pelvis' horizontal travel, so the robot stays in the camera's
  three-quarter view and the floor and the grid pass under it (Meshcat's camera keeps looking at a fixed target, so
  moving the camera alone would turn the view away);
- under each foot a disc that is green while the foot is loaded (`contact.loaded`) and red while it is loaded and
  slipping, with a bar above the sole whose height is the foot's normal force (0.25 m per body weight), so a slide
  or a stomp is seen, not only read in the report.
"""

from __future__ import annotations

import numpy as np
from pydrake.geometry import Cylinder, Meshcat, Rgba
from pydrake.math import RigidTransform

from vpa_drake import robot
from vpa_drake.contact import SIDES, loaded, lowest_point_motion
from vpa_drake.evaluation import RunLog
from vpa_drake.feasibility import sample_dt, sole_sphere_centres

# A loaded foot whose ground-contact point moves faster than this (m/s) is drawn as slipping.
SLIP_SPEED_MPS = 0.05
# Height of the force bar per body weight (m).
FORCE_BAR_M_PER_BODY_WEIGHT = 0.25
LOADED_COLOUR = Rgba(0.2, 0.75, 0.3, 0.9)
SLIPPING_COLOUR = Rgba(0.9, 0.15, 0.1, 0.95)
FORCE_COLOUR = Rgba(0.95, 0.6, 0.1, 0.8)


def follow_camera(meshcat: Meshcat, times: np.ndarray, pelvis_xy: np.ndarray) -> None:
    """Keep the pelvis (xy, (T, 2)) where it started in the view over the recording, by shifting the scene back."""
    origin = np.asarray(pelvis_xy[0], float)
    for t, xy in zip(times, np.asarray(pelvis_xy, float), strict=False):
        meshcat.SetTransform("/drake", RigidTransform(np.append(origin - xy, 0.0)), time_in_recording=float(t))


def animate_foot_contact(meshcat: Meshcat, log: RunLog, *, prefix: str = "contact") -> None:
    """Per foot: a green disc while loaded, red while loaded and slipping, and a bar of the normal force."""
    if log.foot_pos is None or log.foot_quat_wxyz is None:
        return
    weight = log.body_weight_n if log.body_weight_n is not None else robot.BODY_WEIGHT_N
    dt = sample_dt(log.times)
    stance = loaded(log.foot_force_n, weight, float(np.median(dt)))
    centres = sole_sphere_centres(log.foot_pos, log.foot_quat_wxyz)
    _, moves = lowest_point_motion(centres)
    speed = np.linalg.norm(moves, axis=-1) / np.maximum(dt, 1e-9)[:, None]
    soles = centres.mean(axis=2)
    for k, side in enumerate(SIDES):
        disc, slip, bar = (f"{prefix}/{side}_{name}" for name in ("loaded", "slipping", "force"))
        meshcat.SetObject(disc, Cylinder(0.07, 0.004), LOADED_COLOUR)
        meshcat.SetObject(slip, Cylinder(0.075, 0.005), SLIPPING_COLOUR)
        meshcat.SetObject(bar, Cylinder(0.012, FORCE_BAR_M_PER_BODY_WEIGHT), FORCE_COLOUR)
        for i, t in enumerate(log.times):
            t = float(t)
            on_ground = np.array([soles[i, k, 0], soles[i, k, 1], 0.003])
            sliding = bool(stance[i, k] and speed[i, k] > SLIP_SPEED_MPS)
            meshcat.SetTransform(disc, RigidTransform(on_ground), time_in_recording=t)
            meshcat.SetTransform(slip, RigidTransform(on_ground), time_in_recording=t)
            meshcat.SetProperty(disc, "visible", bool(stance[i, k]) and not sliding, time_in_recording=t)
            meshcat.SetProperty(slip, "visible", sliding, time_in_recording=t)
            height = max(float(log.foot_force_n[i, k]) / weight, 1e-3)
            meshcat.SetTransform(
                bar,
                RigidTransform(soles[i, k] + [0.0, 0.0, 0.5 * height * FORCE_BAR_M_PER_BODY_WEIGHT]),
                time_in_recording=t,
            )
            meshcat.SetProperty(bar, "scale", [1.0, 1.0, height], time_in_recording=t)
