"""The limb stage after the retargeting network: each limb chain's four joints moved so its distal keypoints lie
along the human's bone directions at the robot's bone lengths (the IK's bone-direction rule).

Damped Gauss-Newton from the network's angles, inside the joint limits. Only the chains are recomputed: their
parent frames and the fixed offsets below them come from the network's one FK pass, the Jacobian is analytic
(d x / d q_j = axis_j x (x - joint_j) for a hinge), so a step costs a 4-joint forward pass per chain instead
of the full-body FK passes of a finite-difference Jacobian.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from vpa_drake.errors import InputError
from vpa_drake.pose.motion import HUMAN_BONES
from vpa_drake.retarget.torch_fk import RobotForwardKinematics, hinge_rotation, kinematic_tree
from vpa_drake.robots import G1, RobotSpec
from vpa_drake.robots.spec import KEYPOINT_NAMES, SIDES

# limb -> the three keypoints (root, middle, end) whose two bones its chain aligns.
LIMB_KEYPOINTS: dict[str, tuple[str, str, str]] = {
    "leg": ("hip", "knee", "ankle"),
    "arm": ("shoulder", "elbow", "wrist"),
}


def limb_chains(
    spec: RobotSpec = G1,
) -> dict[str, tuple[tuple[tuple[str, ...], tuple[tuple[str, str, tuple[str, str]], ...]], ...]]:
    """limb -> per side (the four joints it moves (spec.limb_chains), the two bones it aligns as (parent keypoint,
    child keypoint, human bone (spec.human_keypoints))). The chains share no joint and no aligned keypoint."""
    out = {}
    for limb, names in LIMB_KEYPOINTS.items():
        chains = []
        for side, joints in zip(SIDES, spec.limb_chains[limb], strict=False):
            kps = [f"{side}_{n}" for n in names]
            human = [spec.human_keypoints[k] for k in kps]
            chains.append((joints, tuple((kps[i], kps[i + 1], (human[i], human[i + 1])) for i in range(2))))
        out[limb] = tuple(chains)
    return out


@dataclass(frozen=True)
class LimbStageConfig:
    """The limb stage after D_r(E_h(.)) (inference only; training and the losses never see it).

    Off by default (`limbs=()`): the network alone meets the accuracy goal at ~2.6x the speed. `LIMB_STAGE`
    (legs and arms, 2 steps; chosen with the 5-fold CV on the training clips, BENCHMARKS.md) lowers the
    error further, most in the knees, ankles and wrists: `with_limb_stage(net)`, `vpa retarget --limb-stage`.

    Attributes:
        limbs: Keys of LIMB_KEYPOINTS to align; () = the raw network output.
        iterations: Damped Gauss-Newton steps.
        damping: Levenberg damping (m^2 per rad^2): keeps each step a small correction of the network's angles.
    """

    limbs: tuple[str, ...] = ()
    iterations: int = 2
    damping: float = 1e-4

    @classmethod
    def from_dict(cls, raw: dict) -> LimbStageConfig:
        """Rebuild from `asdict` output; fields of older checkpoints that no longer exist (fd_step_rad) are
        dropped, a missing `limbs` gets the default."""
        known = {k: v for k, v in raw.items() if k in cls.__dataclass_fields__}
        return cls(**known | {"limbs": tuple(known.get("limbs", cls.limbs))})


# Damping 1e-3 (was 1e-4): a straight arm leaves its shoulder yaw unconstrained by the two bones, and at 1e-4 the
# step swung it by up to 4.8 rad between neighbouring frames of unseen mocap; seen MPJPE unchanged (13.3 mm).
LIMB_STAGE = LimbStageConfig(limbs=("leg", "arm"), damping=1e-3)


class LimbStage(torch.nn.Module):
    """The stage's tables (non-persistent buffers: checkpoints hold only the network) and its forward pass."""

    def __init__(
        self,
        config: LimbStageConfig,
        fk: RobotForwardKinematics,
        joint_mid: torch.Tensor,
        joint_half: torch.Tensor,
        spec: RobotSpec = G1,
    ):
        """`joint_mid`, `joint_half` (J,): the joint limits as the network holds them (mid +- half)."""
        super().__init__()
        from vpa_drake.retarget.targets import robot_rest

        unknown = sorted(set(config.limbs) - set(LIMB_KEYPOINTS))
        if unknown:
            raise InputError(f"unknown limb-stage limbs {unknown}; expected some of {sorted(LIMB_KEYPOINTS)}")
        self.config = config
        all_chains = limb_chains(spec)
        chains = [chain for limb in config.limbs for chain in all_chains[limb]]
        tree = kinematic_tree(spec)
        body_of_joint = {j: b for b, j in enumerate(tree.joints) if j >= 0}
        joints = [[spec.joint_index[j] for j in names] for names, _ in chains]
        bodies = [[body_of_joint[j] for j in row] for row in joints]
        for row in bodies:
            if any(tree.parents[b] != a for a, b in zip(row[:-1], row[1:], strict=False)):
                raise ValueError(f"limb chain {[tree.names[b] for b in row]} is not a serial chain of bodies")
        # Keypoints the stage moves: those at or below a chain body; each hangs off its deepest chain body (slot).
        kp_index = {n: i for i, n in enumerate(KEYPOINT_NAMES)}
        moved = []
        for k, body in enumerate(fk.keypoints):
            while body >= 0 and not any(body in row for row in bodies):
                body = tree.parents[body]
            if body >= 0:
                c = next(i for i, row in enumerate(bodies) if body in row)
                moved.append((k, c, bodies[c].index(body)))
        slot_of = {k: (c, s) for k, c, s in moved}
        rest, bone_index = robot_rest(spec).keypoints, {b: i for i, b in enumerate(HUMAN_BONES)}
        child = [[kp_index[b] for _, b, _ in aligned] for _, aligned in chains]
        tables = {
            "joint_index": torch.tensor(joints),
            "parent": torch.tensor([tree.parents[row[0]] for row in bodies]),
            "root": torch.tensor([kp_index[aligned[0][0]] for _, aligned in chains]),
            "bone": torch.tensor([[bone_index[h] for _, _, h in aligned] for _, aligned in chains]),
            "length": torch.tensor(
                [[float(np.linalg.norm(rest[b] - rest[a])) for a, b, _ in aligned] for _, aligned in chains],
                dtype=torch.float32,
            ),
            "moved_kp": torch.tensor([k for k, _, _ in moved]),
            "moved_chain": torch.tensor([c for _, c, _ in moved]),
            "moved_slot": torch.tensor([s for _, _, s in moved]),
            # position in `moved` of each chain's two aligned keypoints, and the joint slots that move them
            "child_moved": torch.tensor([[[k for k, _, _ in moved].index(kp) for kp in row] for row in child]),
            "child_mask": torch.tensor(
                [[[float(s <= slot_of[kp][1]) for s in range(4)] for kp in row] for row in child]
            ),
        }
        bodies_t = torch.tensor(bodies)
        tables |= {name: getattr(fk, name)[bodies_t] for name in ("rest", "rest_k", "rest_k2", "offsets")}
        tables["axes"] = torch.tensor(tree.axes, dtype=torch.float32)[bodies_t]
        tables["bodies"] = bodies_t
        inside = joint_half * (1 - 1e-5)  # float32 limits rounded outwards must not be left
        tables["lo"] = (joint_mid - inside)[tables["joint_index"]]
        tables["hi"] = (joint_mid + inside)[tables["joint_index"]]
        for name, value in tables.items():
            self.register_buffer(name, value, persistent=False)

    def _chain_frames(self, q: torch.Tensor, rot: torch.Tensor, pos: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Chain joint angles (B, C, 4) from parent frames (B, C, 3, 3), (B, C, 3) -> body frames (B, C, 4, ...)."""
        sin, one_minus_cos = torch.sin(q)[..., None, None], 1.0 - torch.cos(q)[..., None, None]
        rots, poss = [], []
        for s in range(q.shape[-1]):
            pos = pos + (rot @ self.offsets[:, s, :, None])[..., 0]
            rot = rot @ hinge_rotation(
                self.rest[:, s], self.rest_k[:, s], self.rest_k2[:, s], sin[:, :, s], one_minus_cos[:, :, s]
            )
            rots.append(rot)
            poss.append(pos)
        return torch.stack(rots, dim=2), torch.stack(poss, dim=2)

    def forward(
        self,
        bones: torch.Tensor,
        joints: torch.Tensor,
        pelvis_rotation: torch.Tensor,
        rots: torch.Tensor,
        poss: torch.Tensor,
        keypoints: torch.Tensor,
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """Canonical bone directions (B, 20, 3), the network's joints (B, J), pelvis rotation (B, 3, 3), its FK
        frames (B, nbody, 3, 3), (B, nbody, 3) and keypoints (B, 14, 3) -> aligned joints and keypoints."""
        batch, chains = len(joints), len(self.joint_index)
        target = keypoints[:, self.root, None] + torch.cumsum(
            bones.reshape(batch, -1, 3)[:, self.bone] * self.length[:, :, None], dim=2
        )  # (B, C, 2, 3)
        all_rots = torch.cat([rots, pelvis_rotation[:, None]], dim=1)  # parent index -1: the pelvis
        all_poss = torch.cat([poss, torch.zeros_like(poss[:, :1])], dim=1)
        anchor_body = self.bodies[self.moved_chain, self.moved_slot]
        offset = (
            all_rots[:, anchor_body].transpose(-1, -2)
            @ (keypoints[:, self.moved_kp] - all_poss[:, anchor_body])[..., None]
        )[..., 0]  # (B, M, 3)
        q = joints[:, self.joint_index]
        damping = self.config.damping * torch.eye(q.shape[-1], dtype=joints.dtype)
        for step in range(self.config.iterations + 1):
            chain_rots, chain_poss = self._chain_frames(q, all_rots[:, self.parent], all_poss[:, self.parent])
            moved = (
                chain_poss[:, self.moved_chain, self.moved_slot]
                + (chain_rots[:, self.moved_chain, self.moved_slot] @ offset[..., None])[..., 0]
            )  # (B, M, 3)
            if step == self.config.iterations:
                break
            x = moved[:, self.child_moved]  # (B, C, 2, 3)
            axes = (chain_rots @ self.axes[..., None])[..., 0]  # (B, C, 4, 3) hinge axes in the pelvis frame
            jac = torch.linalg.cross(axes[:, :, None], x[:, :, :, None] - chain_poss[:, :, None], dim=-1)
            jac = (jac * self.child_mask[..., None]).permute(0, 1, 2, 4, 3).reshape(batch, chains, 6, -1)
            residual = (x - target).reshape(batch, chains, 6, 1)
            jt = jac.transpose(-1, -2)
            q = q - torch.linalg.solve(jt @ jac + damping, jt @ residual)[..., 0]
            q = torch.minimum(torch.maximum(q, self.lo), self.hi)
        joints, keypoints = joints.clone(), keypoints.clone()
        joints[:, self.joint_index] = q
        keypoints[:, self.moved_kp] = moved
        return joints, keypoints
