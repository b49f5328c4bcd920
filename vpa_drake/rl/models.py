"""The paper's teacher actor and student as rsl_rl models (subclasses of rsl_rl's MLPModel).

Both normalise their concatenated input groups (rsl_rl's EmpiricalNormalization), encode part of it, and feed
[encodings, current proprioception, motion targets] to a 3 x 256 ELU head (rsl_rl's MLP).

- Teacher: short-history encoder over the last 4 proprioception frames (per frame FC 128 ELU -> FC 16 ELU,
  concat 64 -> FC 16 ELU) and privileged encoder (FC 64 ELU -> d_z).
- Student: 10-frame history encoder (per frame FC -> 30 ELU, Conv1D 20 ch k4 s2 ELU, Conv1D 10 ch k2 s1 ELU,
  FC -> d_z ELU); no privileged input.
"""

from __future__ import annotations

import copy

import torch
from rsl_rl.models import MLPModel
from tensordict import TensorDict
from torch import nn

from vpa_drake import robot
from vpa_drake.errors import InputError
from vpa_drake.rl import obs as O


class ShortHistoryEncoder(nn.Module):
    """Teacher's encoder of the last `frames` proprioception frames -> 16."""

    def __init__(self, frame_dim: int, frames: int = O.TEACHER_HISTORY) -> None:
        super().__init__()
        self.frames = frames
        self.per_frame = nn.Sequential(nn.Linear(frame_dim, 128), nn.ELU(), nn.Linear(128, 16), nn.ELU())
        self.merge = nn.Sequential(nn.Linear(16 * frames, 16), nn.ELU())

    def forward(self, history: torch.Tensor) -> torch.Tensor:
        """history (N, H, d) with H >= frames, oldest first."""
        return self.merge(self.per_frame(history[:, -self.frames :]).flatten(1))


class HistoryEncoder(nn.Module):
    """Student's 1-D convolutional encoder of a 10-frame proprioception history -> d_z."""

    def __init__(self, frame_dim: int, latent_dim: int, frames: int = O.STUDENT_HISTORY) -> None:
        super().__init__()
        self.per_frame = nn.Sequential(nn.Linear(frame_dim, 30), nn.ELU())
        self.conv = nn.Sequential(nn.Conv1d(30, 20, 4, stride=2), nn.ELU(), nn.Conv1d(20, 10, 2, stride=1), nn.ELU())
        length = ((frames - 4) // 2 + 1) - 1
        self.out = nn.Sequential(nn.Linear(10 * length, latent_dim), nn.ELU())

    def forward(self, history: torch.Tensor) -> torch.Tensor:
        """history (N, 10, d), oldest first."""
        x = self.per_frame(history).transpose(1, 2)
        return self.out(self.conv(x).flatten(1))


class Latent(nn.Module):
    """Normalise the concatenated groups, split them, encode: -> [encodings..., proprioception, targets].

    Input column order is the model's group order (TEACHER_GROUPS or STUDENT_GROUPS).
    """

    def __init__(
        self, normalizer: nn.Module, sizes: list[int], history: nn.Module, privileged: nn.Module | None
    ) -> None:
        super().__init__()
        self.normalizer = normalizer
        self.sizes = sizes
        self.history = history
        self.privileged = privileged if privileged is not None else nn.Identity()
        self.has_privileged = privileged is not None
        self.frame_dim = O.GROUP_SIZES["proprioception"]

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """x (N, sum(sizes)) -> latent."""
        parts = torch.split(self.normalizer(x), self.sizes, dim=-1)
        z = [self.history(parts[0].reshape(x.shape[0], -1, self.frame_dim))]
        if self.has_privileged:
            z.append(self.privileged(parts[1]))
        return torch.cat(z + [parts[-2], parts[-1]], dim=-1)


class _EncodedModel(MLPModel):
    """MLPModel whose latent is `Latent` (encoders) instead of the raw concatenation."""

    groups: tuple[str, ...] = ()

    def __init__(
        self,
        obs,
        obs_groups,
        obs_set,
        output_dim,
        latent_dim: int = 32,
        hidden_dims=(256, 256, 256),
        activation: str = "elu",
        obs_normalization: bool = True,
        distribution_cfg: dict | None = None,
    ) -> None:
        if tuple(obs_groups[obs_set]) != self.groups:
            raise ValueError(f"{type(self).__name__} needs obs_groups[{obs_set!r}] = {list(self.groups)}")
        self._latent_width = self.head_width(latent_dim)
        super().__init__(
            obs, obs_groups, obs_set, output_dim, hidden_dims, activation, obs_normalization, distribution_cfg
        )
        sizes = [obs[g].shape[-1] for g in self.groups]
        self.latent = Latent(self.obs_normalizer, sizes, *self._encoders(latent_dim))

    @classmethod
    def head_width(cls, latent_dim: int) -> int:
        """Width of the head's input: [encodings, current proprioception, motion targets]."""
        return cls._encoding_width(latent_dim) + O.GROUP_SIZES["proprioception"] + O.GROUP_SIZES["targets"]

    @staticmethod
    def _encoding_width(latent_dim: int) -> int:
        raise NotImplementedError

    def _encoders(self, latent_dim: int) -> tuple[nn.Module, nn.Module | None]:
        raise NotImplementedError

    def _get_latent_dim(self) -> int:
        return self._latent_width

    def get_latent(self, obs, masks=None, hidden_state=None) -> torch.Tensor:
        return self.latent(torch.cat([obs[g] for g in self.obs_groups], dim=-1))

    def export_module(self) -> ExportedPolicy:
        """The deterministic policy as a separate module: flat observation (group order) -> action."""
        return ExportedPolicy(self)


class TeacherActor(_EncodedModel):
    """The teacher: history, privileged, proprioception, targets -> 23 action means (+ learned per-DoF std)."""

    groups = O.TEACHER_GROUPS

    @staticmethod
    def _encoding_width(latent_dim: int) -> int:
        return 16 + latent_dim

    def _encoders(self, latent_dim: int) -> tuple[nn.Module, nn.Module | None]:
        d = O.GROUP_SIZES["privileged"]
        return (
            ShortHistoryEncoder(O.GROUP_SIZES["proprioception"]),
            nn.Sequential(nn.Linear(d, 64), nn.ELU(), nn.Linear(64, latent_dim)),
        )


class Student(_EncodedModel):
    """The student: 10-frame history, proprioception, targets (never privileged) -> 23 actions."""

    groups = O.STUDENT_GROUPS

    @staticmethod
    def _encoding_width(latent_dim: int) -> int:
        return latent_dim

    def _encoders(self, latent_dim: int) -> tuple[nn.Module, nn.Module | None]:
        return HistoryEncoder(O.GROUP_SIZES["proprioception"], latent_dim), None


class ExportedPolicy(nn.Module):
    """latent -> head -> deterministic output, on one flat observation tensor (what a policy file holds)."""

    def __init__(self, model: _EncodedModel) -> None:
        super().__init__()
        self.latent = copy.deepcopy(model.latent)
        self.mlp = copy.deepcopy(model.mlp)
        self.out = (
            model.distribution.as_deterministic_output_module() if model.distribution is not None else nn.Identity()
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """x (N, obs_dim) -> actions (N, 23)."""
        return self.out(self.mlp(self.latent(x)))


MODELS = {"teacher": TeacherActor, "student": Student}


def exported_policy(kind: str, state: dict[str, torch.Tensor], source) -> ExportedPolicy:
    """An ExportedPolicy of `kind` holding `state` (an ExportedPolicy's state dict, e.g. from an older file).

    The encoder width d_z is read from the head's input width; a state of another shape is an InputError
    naming `source`.
    """
    if kind not in MODELS:
        raise InputError(f"{source}: unknown policy kind {kind!r} ({' or '.join(MODELS)})")
    model_class = MODELS[kind]
    head_width = state["mlp.0.weight"].shape[1] if "mlp.0.weight" in state else 0
    obs = TensorDict({g: torch.zeros(1, O.group_size(g)) for g in model_class.groups}, batch_size=[1])
    model = model_class(
        obs,
        {"policy": list(model_class.groups)},
        "policy",
        robot.NUM_JOINTS,
        latent_dim=max(head_width - model_class.head_width(0), 1),
    )
    module = model.export_module()
    try:
        module.load_state_dict(state, strict=True)
    except RuntimeError as err:
        raise InputError(f"{source}: weights do not fit the {kind} architecture of rl/models.py") from err
    return module.eval()
