"""Typed configuration of the tracking env, PPO teacher and DAgger student, loaded from YAML.

`load_config(path)` reads YAML with `yaml.safe_load` into these dataclasses; an unknown key or a wrong
nested type is an `InputError` naming the key.
"""

from __future__ import annotations

import dataclasses
import re
import typing
from dataclasses import dataclass, field
from pathlib import Path

from vpa_drake.config import from_data, load_recipe
from vpa_drake.errors import InputError
from vpa_drake.sim.scenario import MujocoPhysics
from vpa_drake.validation import check_config_bounds

# Physics backends of the env (vpa_drake/rl/backend.py: make_backend).
Backend = typing.Literal["mujoco", "warp"]
# Where torch or MuJoCo Warp computes: the CPU, the current GPU or GPU N.
DEVICE = re.compile(r"cpu|cuda(:\d+)?")


@dataclass
class Randomization:
    """Domain randomisation, re-drawn at every episode reset (uniform ranges, low/high)."""

    enabled: bool = True
    friction: tuple[float, float] = (0.4, 1.2)
    link_mass_scale: tuple[float, float] = (0.9, 1.1)
    kp_scale: tuple[float, float] = (0.9, 1.1)
    kd_scale: tuple[float, float] = (0.9, 1.1)
    # Motor strength: each actuator's effort limit scaled by this.
    motor_strength: tuple[float, float] = (0.9, 1.1)
    # A payload in the hands (kg), split between the two palms (construction loads; the paper's carries are 2 kg).
    hand_payload_kg: tuple[float, float] = (0.0, 5.0)
    # Action latency (s): a new joint target takes effect this long into the control period (in physics steps).
    latency_s: tuple[float, float] = (0.0, 0.02)
    # Observation noise: multiplier of the per-term noise of the proprioception (obs.PROPRIO_NOISE); 0 = none.
    obs_noise: float = 1.0
    # Pushes: each env is pushed on average once per `push_interval_s`, by a random root velocity change.
    push_interval_s: float = 8.0
    push_velocity_mps: float = 0.5


@dataclass
class Sampling:
    """Where episodes start: a clip and a time, weighted toward where the policy recently failed (BeyondMimic's
    adaptive sampling), over bins of `bin_s` seconds of every clip."""

    adaptive: bool = True
    bin_s: float = 1.0
    # Share of starts drawn uniformly over all clip time, whatever the failures.
    uniform_share: float = 0.2
    # Failure counts decay by this factor every control step (0.9995: a half-life of about 28 s of env time).
    decay: float = 0.9995
    # A failure in a bin also raises the weight of the bins before it (the cause precedes the fall), by these.
    lookback_weights: tuple[float, ...] = (1.0, 0.5, 0.25)


@dataclass
class RewardWeights:
    """Weights of the reward terms (the paper's Table 1, plus ExBody2-style regularisation)."""

    dof_tracking: float = 5.0
    keypoint_tracking: float = 3.9
    root_lin_vel: float = 6.0
    root_vel_direction: float = 6.0
    body_rotation: float = 20.0
    upper_body_coherence: float = 2.0
    feet_air_time: float = -0.81
    feet_slip: float = -0.002
    feet_impact: float = -1.0
    feet_landing: float = -1.0
    action_rate: float = -0.1
    torque: float = -1.0e-5
    torque_limit: float = -1.0
    joint_limit: float = -10.0
    self_collision: float = -100.0
    termination: float = -200.0


@dataclass
class RewardScales:
    """Tolerances of the exponential tracking kernels exp(-err^2 / sigma^2)."""

    dof_sigma_rad: float = 0.15
    keypoint_sigma_m: float = 0.15
    root_lin_vel_sigma_mps: float = 0.5
    body_rotation_sigma_rad: float = 0.4
    upper_body_sigma_m: float = 0.1
    # Below this reference speed (m/s) the velocity direction is undefined and its reward is full.
    direction_min_speed_mps: float = 0.1
    # A foot's peak normal force above this many body weights in a control step pays the impact penalty (walking
    # loads a foot with 1.1-1.5; the verification gate allows 3 at the 99th percentile).
    impact_threshold_body_weights: float = 2.0
    # Feet whose ankle is within this of its flat-foot height (m) pay the landing-speed penalty.
    landing_height_m: float = 0.03
    # Torques above this fraction of an actuator's effort limit pay the torque-limit penalty.
    torque_limit_fraction: float = 0.9
    # Arms deeper than this in the trunk (m) pay the self-collision penalty (the primitive geometry of an arm resting
    # on the body overlaps it by a few mm; the verification gate allows 10).
    self_collision_tolerance_m: float = 0.005
    # Joints outside this fraction of their range (centred) pay the joint-limit penalty.
    soft_joint_limit: float = 0.95


@dataclass
class Terminations:
    """Named failures (not time-outs)."""

    pelvis_height_error_m: float = 0.25
    orientation_error_rad: float = 0.8
    keypoint_deviation_m: float = 0.5


@dataclass
class EnvConfig:
    """The vector tracking env."""

    # RobotMotion files or peer G1 reference files (glob patterns; "models/..." = installed models folder).
    motions: list[str] = field(default_factory=lambda: ["models/motions/eight/*.npz"])
    # A motion library folder (`vpa library build`) whose train split (clips that pass its checks) joins `motions`;
    # "" = none. Its held-out split is never loaded for training.
    library: str = ""
    # Clip groups with a set share of the episode starts: glob pattern (as in `motions`, loaded beside them) -> the
    # share of starts drawn from its clips (by length and failures within the group, as `sampling` says). The other
    # clips (`motions`, `library`) share what is left. {} = every clip by its length. `vpa learn` gives the clip it
    # learns one share and the eight actions another, so the replay of what the policy knew is not drowned.
    shares: dict[str, float] = field(default_factory=dict)
    num_envs: int = 256
    # Time-out: an episode ends after this long even if the clip goes on (s).
    episode_length_s: float = 10.0
    # Joint target = reference joint position (next control step) + action_scale * policy output.
    action_scale: float = 0.25
    action_clip: float = 10.0
    # Threads of the MuJoCo rollout pool.
    nthread: int = 2
    # Physics backend: "mujoco" (C MuJoCo, `nthread` rollout threads) or "warp" (MuJoCo Warp, one batch of worlds on
    # `device`; needs `pip install -e .[gpu]`). Both fill the same state, so observations and rewards are the same.
    backend: Backend = "mujoco"
    # Where the "warp" backend steps: "cuda" ("cuda:N") or "cpu". The "mujoco" backend runs on the CPU only.
    device: str = "cpu"
    physics: MujocoPhysics = field(default_factory=MujocoPhysics)
    randomization: Randomization = field(default_factory=Randomization)
    sampling: Sampling = field(default_factory=Sampling)
    reward_weights: RewardWeights = field(default_factory=RewardWeights)
    reward_scales: RewardScales = field(default_factory=RewardScales)
    terminations: Terminations = field(default_factory=Terminations)

    def __post_init__(self) -> None:
        for pattern, share in self.shares.items():
            if isinstance(share, bool) or not isinstance(share, (int, float)) or not 0 < share <= 1:
                raise InputError(f"env.shares[{pattern!r}]: a share is a number in (0, 1], got {share!r}")
        if sum(self.shares.values()) > 1 + 1e-9:
            raise InputError(f"env.shares: the shares add up to {sum(self.shares.values()):g}, more than 1")
        if self.backend not in typing.get_args(Backend):
            raise InputError(f"backend: must be one of {list(typing.get_args(Backend))}, got {self.backend!r}")
        if not DEVICE.fullmatch(self.device):
            raise InputError(f"device: {self.device!r} is not cpu, cuda or cuda:N")
        if self.device != "cpu" and self.backend != "warp":
            raise InputError(f"device: {self.device!r} needs backend warp (the mujoco backend runs on the CPU)")


@dataclass
class PPOConfig:
    """rsl_rl PPO settings (the paper's: gamma 0.998, lambda 0.95, clip 0.2, fixed lr 1e-4)."""

    num_steps_per_env: int = 24
    num_learning_epochs: int = 3
    num_mini_batches: int = 4
    clip_param: float = 0.2
    gamma: float = 0.998
    lam: float = 0.95
    learning_rate: float = 1.0e-4
    schedule: str = "fixed"
    desired_kl: float = 0.01
    entropy_coef: float = 0.005
    value_loss_coef: float = 1.0
    max_grad_norm: float = 1.0
    init_noise_std: float = 0.6


@dataclass
class DistillConfig:
    """DAgger distillation: the student acts, the teacher labels, loss ||a_s - a_t||^2."""

    teacher_checkpoint: str = "runs/teacher/latest.pt"
    # A student checkpoint whose student network (not its teacher, optimizer or env) starts a new distillation,
    # e.g. after the teacher was fine-tuned; "" starts from random weights. Ignored by --resume.
    student_init: str = ""
    num_steps_per_env: int = 24
    num_learning_epochs: int = 2
    gradient_length: int = 12
    learning_rate: float = 1.0e-3
    max_grad_norm: float = 1.0


@dataclass
class ModelConfig:
    """Network sizes (the paper's); d_z is the privileged / history latent width."""

    latent_dim: int = 32


@dataclass
class TrainConfig:
    """One training run (teacher or student)."""

    env: EnvConfig = field(default_factory=EnvConfig)
    ppo: PPOConfig = field(default_factory=PPOConfig)
    distill: DistillConfig = field(default_factory=DistillConfig)
    model: ModelConfig = field(default_factory=ModelConfig)
    seed: int = 0
    # torch threads for policy inference and the update (the physics has its own, env.nthread; the two never
    # run at once). 2 on this 2-core machine: +22 % training samples/s over 1 (bench/bench_rl_env.py).
    torch_threads: int = 2
    # Iterations to run in this invocation (a resumed run continues up to this total).
    max_iterations: int = 100000
    # Checkpoint (latest.pt, overwritten) every this many seconds of wall time.
    checkpoint_every_s: float = 180.0
    # TensorBoard logs and checkpoints go here (relative to the current directory).
    run_dir: str = "runs/teacher"
    # Where the policy acts and learns: "cpu" or "cuda" (under torchrun: each process's own GPU, cuda:LOCAL_RANK).
    device: str = "cpu"

    def __post_init__(self) -> None:
        if not DEVICE.fullmatch(self.device):
            raise InputError(f"device: {self.device!r} is not cpu, cuda or cuda:N")


def from_dict(cls: type, data: dict, where: str) -> typing.Any:
    """Build dataclass `cls` from a dict (vpa_drake.config: every key and type checked, numbers finite), then
    its counts and rates within `validation.CONFIG_BOUNDS`; a problem is an InputError naming the key."""
    config = from_data(cls, data, where)
    check_config_bounds(config, where)
    return config


def load_config(path: str | Path) -> TrainConfig:
    """Read a training YAML into TrainConfig (missing keys take the defaults). A file may name a `base` recipe
    (a path relative to itself) that it refines: its keys replace the base's, mappings merged key by key."""
    return load_recipe(TrainConfig, path)


def to_dict(config: typing.Any) -> dict:
    """A dataclass config as plain dicts/lists (for checkpoints and logs)."""
    return dataclasses.asdict(config)
