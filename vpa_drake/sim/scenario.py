"""Scenario: everything a Drake (or MuJoCo) run is made of, loaded from `systems/*.yaml`.

The YAML loads into the `Scenario` dataclass with `vpa_drake.config.load_typed` (the loader of every recipe), so
an unknown key or a wrong type is an error at load time that names the key, not a surprise deep in a run.
"""

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

from vpa_drake import robot
from vpa_drake.config import load_typed
from vpa_drake.errors import InputError
from vpa_drake.paths import systems_dir
from vpa_drake.validation import MAX_CLIP_S, MAX_SEED, check_number


@dataclass
class MujocoPhysics:
    """MuJoCo's physics settings; the control period is `vpa_drake.robot.CONTROL_PERIOD_S`."""

    # Physics time step (s). Substeps per control step are derived: control period / time_step.
    time_step: float = 0.005
    # Time constant of every contact (s, MuJoCo's solref[0], damping ratio 1). MuJoCo's default 0.02 lets the
    # standing G1's sole spheres sink 1.8 mm and a loaded toe several more, so swing feet scuff the floor and
    # stances merge where Drake's stiff point contact sees a lifted foot (issue #23); 0.01 sinks them 0.5 mm.
    # MuJoCo clamps it to at least 2 time steps, so a smaller value is refused rather than silently changed.
    contact_time_constant_s: float = 0.01

    def __post_init__(self) -> None:
        check_number(self.time_step, "mujoco.time_step", 0.0, robot.CONTROL_PERIOD_S, lo_open=True)
        ratio = robot.CONTROL_PERIOD_S / self.time_step
        if abs(ratio - round(ratio)) > 1e-9:
            raise InputError(
                f"mujoco.time_step: {self.time_step} s does not divide the control period {robot.CONTROL_PERIOD_S} s"
            )
        check_number(self.contact_time_constant_s, "mujoco.contact_time_constant_s", 2 * self.time_step - 1e-12, 1.0)


@dataclass
class Push:
    """A horizontal push on the pelvis (zero force: no push)."""

    # When the push starts (s) and how long it lasts (s).
    start_s: float = 2.0
    duration_s: float = 0.1
    # Force magnitude (N) and its heading in the world xy plane (deg, 0 = +x, 90 = +y).
    force_n: float = 0.0
    direction_deg: float = 0.0


@dataclass
class Scenario:
    """One simulation scenario (time step, contact, gains, duration, seed, outputs)."""

    # Discrete MultibodyPlant time step (s); Drake runs SAP at this step.
    time_step: float = 0.002
    # "point" (foot spheres, point contact) or "hydroelastic_feet" (compliant box feet on a rigid ground).
    contact_model: str = "point"
    # Coulomb friction coefficient of every contact (robot and ground alike, both simulators).
    friction: float = 1.0
    # Hydroelastic modulus of the feet (Pa), used when contact_model is "hydroelastic_feet".
    foot_hydroelastic_modulus: float = 5.0e6
    # Payload carried in the hands (kg), split evenly between the two wrists (the paper caps carried loads at 2 kg).
    hand_payload_kg: float = 0.0
    # An optional push on the pelvis during the run.
    push: Push = field(default_factory=Push)
    # Multipliers on the paper's PD gains from vpa_drake.robot (1.0 = the paper's).
    kp_scale: float = 1.0
    kd_scale: float = 1.0
    # Simulated duration (s).
    duration_s: float = 10.0
    # The robot starts this far above its standing height (m): a small drop onto the feet.
    drop_height_m: float = 0.01
    # One seed drives all randomness (diagram random context, perturbations).
    random_seed: int = 0
    # Where outputs go (metrics.json, meshcat.html); the CLI's --output overrides it.
    output_dir: str = "out/stand"
    # Record the run in Meshcat and save it as a standalone HTML file.
    record_meshcat: bool = True
    # Frame rate of the Meshcat recording (Hz).
    recording_fps: float = 30.0
    mujoco: MujocoPhysics = field(default_factory=MujocoPhysics)

    def __post_init__(self) -> None:
        contact_models = ("point", "hydroelastic_feet")
        if self.contact_model not in contact_models:
            raise InputError(f"scenario: contact_model must be one of {contact_models}, got {self.contact_model!r}")
        for name, (lo, hi, lo_open) in SCENARIO_BOUNDS.items():
            part, _, field_name = name.rpartition(".")
            owner = getattr(self, part) if part else self
            check_number(
                getattr(owner, field_name), f"scenario: {name}", lo, hi, lo_open=lo_open, integer=name == "random_seed"
            )
        for name in ("record_meshcat",):
            if not isinstance(getattr(self, name), bool):
                raise InputError(f"scenario: {name} must be true or false, got {getattr(self, name)!r}")
        if not isinstance(self.mujoco, MujocoPhysics):
            raise InputError("scenario: mujoco must be a mapping of MuJoCo settings")
        dataclasses.replace(self.mujoco)  # its own checks, also after dataclasses.replace


# Every number of a scenario: (low, high, low excluded). Finite always; the bounds keep every count and rate a
# file sets from hanging a run (a 1e9 fps recording) or from giving nonsense a verdict (a 1e9 m drop).
SCENARIO_BOUNDS: dict[str, tuple[float, float, bool]] = {
    "time_step": (0.0, 0.1, True),
    "friction": (0.0, 10.0, True),
    "foot_hydroelastic_modulus": (0.0, 1e12, True),
    "hand_payload_kg": (0.0, 50.0, False),
    "push.start_s": (0.0, MAX_CLIP_S, False),
    "push.duration_s": (0.0, MAX_CLIP_S, False),
    "push.force_n": (0.0, 1e5, False),
    "push.direction_deg": (-360.0, 360.0, False),
    "kp_scale": (0.0, 10.0, True),
    "kd_scale": (0.0, 10.0, True),
    "duration_s": (0.0, MAX_CLIP_S, True),
    "drop_height_m": (0.0, 1.0, False),
    "random_seed": (0, MAX_SEED, False),
    "recording_fps": (0.0, 240.0, True),
}


def load_scenario(path: "str | Path | None" = None, **overrides) -> Scenario:
    """Load a scenario YAML (default: systems/stand.yaml) into `Scenario` (vpa_drake.config: keys, types, finite
    numbers; tags, aliases and oversized files refused), then apply keyword overrides."""
    path = Path(path) if path is not None else systems_dir() / "stand.yaml"
    if not path.is_file():
        raise InputError(f"scenario file not found: {path}")
    scenario = load_typed(Scenario, path)
    try:
        return dataclasses.replace(scenario, **{k: v for k, v in overrides.items() if v is not None})
    except InputError as err:
        raise InputError(f"{path}: {err}") from None
