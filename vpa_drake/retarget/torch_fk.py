"""Differentiable, batched forward kinematics of a robot in torch (the network's joint-angle -> keypoint head).

The kinematic tree (body offsets, rest rotations, hinge axes) is read from the robot's MJCF through MuJoCo, so it
always matches `models/<robot>/`. The pelvis sits at the origin; a pelvis rotation can be given.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import mujoco
import numpy as np
import torch

from vpa_drake.paths import models_dir
from vpa_drake.robots import G1, RobotSpec


@dataclass(frozen=True)
class KinematicTree:
    """Bodies below the pelvis in topological order: parent index (into this list, -1 = pelvis), offset in the
    parent frame (3,), rest rotation (3, 3), hinge axis (3,) and joint index into spec.joint_names (-1 = fixed)."""

    names: tuple[str, ...]
    parents: tuple[int, ...]
    offsets: np.ndarray
    rotations: np.ndarray
    axes: np.ndarray
    joints: tuple[int, ...]


@cache
def kinematic_tree(spec: RobotSpec = G1) -> KinematicTree:
    """The robot's tree from its MJCF."""
    model = mujoco.MjModel.from_xml_path(str(models_dir() / spec.model_file))
    name = lambda b: mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b)  # noqa: E731
    pelvis = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, spec.root_body)
    order = [b for b in range(model.nbody) if b > pelvis]
    index = {pelvis: -1} | {b: i for i, b in enumerate(order)}
    rotations, axes, joints = [], [], []
    for b in order:
        mat = np.zeros(9)
        mujoco.mju_quat2Mat(mat, model.body_quat[b])
        rotations.append(mat.reshape(3, 3))
        if model.body_jntnum[b]:
            j = model.body_jntadr[b]
            axes.append(model.jnt_axis[j].copy())
            joints.append(spec.joint_index[mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j)])
        else:
            axes.append(np.zeros(3))
            joints.append(-1)
    return KinematicTree(
        names=tuple(name(b) for b in order),
        parents=tuple(index[model.body_parentid[b]] for b in order),
        offsets=model.body_pos[order].copy(),
        rotations=np.array(rotations),
        axes=np.array(axes),
        joints=tuple(joints),
    )


def _cross_matrix(axis: np.ndarray) -> np.ndarray:
    x, y, z = axis
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def hinge_rotation(
    rest: torch.Tensor, rest_k: torch.Tensor, rest_k2: torch.Tensor, sin: torch.Tensor, one_minus_cos: torch.Tensor
) -> torch.Tensor:
    """A body's local rotation at joint angle q: rest @ (I + sin(q) K + (1 - cos(q)) K^2) (Rodrigues, K = the
    axis cross matrix), from the precomputed rest, rest @ K and rest @ K^2."""
    return rest + sin * rest_k + one_minus_cos * rest_k2


class RobotForwardKinematics(torch.nn.Module):
    """joints (B, J) [, pelvis rotation (B, 3, 3)] -> keypoints (B, 14, 3) relative to the pelvis origin."""

    def __init__(self, spec: RobotSpec = G1) -> None:
        super().__init__()
        tree = kinematic_tree(spec)
        self.parents = tree.parents
        self.joints = tree.joints
        # Local rotation of body i: rest @ (I + sin(q) K + (1 - cos(q)) K^2) (Rodrigues; K = axis cross matrix),
        # stored as rest, rest @ K and rest @ K^2 so a forward pass is three broadcast terms per body.
        k = np.array([_cross_matrix(a) for a in tree.axes])
        for name, value in (
            ("offsets", tree.offsets),
            ("rest", tree.rotations),
            ("rest_k", tree.rotations @ k),
            ("rest_k2", tree.rotations @ k @ k),
        ):
            self.register_buffer(name, torch.tensor(value, dtype=torch.float32))
        position = {n: i for i, n in enumerate(tree.names)}
        self.keypoints = [-1 if b == spec.root_body else position[b] for b in spec.keypoint_bodies.values()]

    def frames(
        self, joints: torch.Tensor, pelvis_rotation: torch.Tensor | None = None
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """World rotations (B, nbody, 3, 3) and origins (B, nbody, 3) of the bodies below the pelvis
        (`kinematic_tree()` order); the pelvis is at the origin with `pelvis_rotation` (default identity)."""
        rots, poss = self._chain(joints, pelvis_rotation)
        return torch.stack(rots, dim=1), torch.stack(poss, dim=1)

    def _chain(
        self, joints: torch.Tensor, pelvis_rotation: torch.Tensor | None
    ) -> tuple[list[torch.Tensor], list[torch.Tensor]]:
        """Per body, its world rotation (B, 3, 3) and origin (B, 3), root to leaves."""
        batch = joints.shape[0]
        root_r = (
            pelvis_rotation if pelvis_rotation is not None else torch.eye(3, dtype=joints.dtype).expand(batch, 3, 3)
        )
        root_p = torch.zeros(batch, 3, dtype=joints.dtype)
        sin, one_minus_cos = torch.sin(joints)[:, :, None, None], 1.0 - torch.cos(joints)[:, :, None, None]
        rots, poss = [], []
        for i, (parent, joint) in enumerate(zip(self.parents, self.joints, strict=False)):
            pr, pp = (root_r, root_p) if parent < 0 else (rots[parent], poss[parent])
            local = (
                self.rest[i]
                if joint < 0
                else hinge_rotation(
                    self.rest[i], self.rest_k[i], self.rest_k2[i], sin[:, joint], one_minus_cos[:, joint]
                )
            )
            rots.append(pr @ local)
            poss.append(pp + pr @ self.offsets[i])
        return rots, poss

    def keypoints_of(self, positions: torch.Tensor) -> torch.Tensor:
        """Body origins (B, nbody, 3) from `frames` -> keypoints (B, 14, 3) (the pelvis keypoint is the origin)."""
        padded = torch.cat([positions, torch.zeros_like(positions[:, :1])], dim=1)  # index -1: the pelvis
        return padded[:, self.keypoints]

    def forward(self, joints: torch.Tensor, pelvis_rotation: torch.Tensor | None = None) -> torch.Tensor:
        return self.keypoints_of(torch.stack(self._chain(joints, pelvis_rotation)[1], dim=1))  # no rotations stacked
