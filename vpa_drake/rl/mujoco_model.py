"""A robot (the G1 by default) in MuJoCo: the same model file, gains and limits as Drake; physics step from config."""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np

from vpa_drake.paths import models_dir
from vpa_drake.robots import G1, RobotSpec
from vpa_drake.sim.scenario import MujocoPhysics


def control_substeps(physics: MujocoPhysics, spec: RobotSpec = G1) -> int:
    """Physics steps per control step (control period / time step, which must divide evenly)."""
    ratio = spec.control_period_s / physics.time_step
    substeps = int(round(ratio))
    if substeps < 1 or abs(ratio - substeps) > 1e-9:
        raise ValueError(
            f"time_step {physics.time_step} s does not divide the control period {spec.control_period_s} s"
        )
    return substeps


def load_model(
    physics: MujocoPhysics,
    *,
    friction: float = 1.0,
    kp_scale: float = 1.0,
    kd_scale: float = 1.0,
    edit: Callable[[mujoco.MjSpec], None] | None = None,
    spec: RobotSpec = G1,
) -> mujoco.MjModel:
    """Load the robot's scene (models/<robot>/scene.xml) with the configured time step, contact stiffness, friction
    and PD gain scales.

    `edit`, if given, changes the model spec before compiling (e.g. adds sensors for the RL env).
    """
    mj_spec = mujoco.MjSpec.from_file(str(models_dir() / spec.scene_file))
    if edit is not None:
        edit(mj_spec)
    model = mj_spec.compile()
    model.opt.timestep = physics.time_step
    model.geom_solref[:, 0] = physics.contact_time_constant_s  # a pair mixes its geoms' values: all alike
    control_substeps(physics, spec)
    model.geom_friction[:, 0] = friction  # MuJoCo takes the max of a pair: equal values mean `friction`
    check_joint_order(model, spec)
    for i, name in enumerate(spec.joint_names):
        kp, kd = spec.kp[name] * kp_scale, spec.kd[name] * kd_scale
        model.actuator_gainprm[i, 0] = kp
        model.actuator_biasprm[i, 1:3] = (-kp, -kd)
    return model


def joint_names(model: mujoco.MjModel) -> tuple[str, ...]:
    """Hinge joint names in qpos order (the free joint excluded)."""
    return tuple(
        mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j)
        for j in range(model.njnt)
        if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE
    )


def check_joint_order(model: mujoco.MjModel, spec: RobotSpec = G1) -> None:
    """Fail loudly if the model's joint or actuator order is not the spec's joint_names."""
    actuated = tuple(mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in model.actuator_trnid[:, 0])
    if joint_names(model) != spec.joint_names or actuated != spec.joint_names:
        raise RuntimeError(f"MuJoCo model joint/actuator order differs from the {spec.name} spec's joint_names")


def body_ids(model: mujoco.MjModel, names: tuple[str, ...] | list[str]) -> np.ndarray:
    """Body ids by name."""
    return np.array([mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, n) for n in names])
