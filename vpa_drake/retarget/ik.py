"""Optimisation retargeter (the ground truth): per-frame inverse kinematics of a robot (a RobotSpec; the G1 by
default), solved by Newton SQP.

Per frame: scaled keypoint-position costs for the 14 keypoints, bone-direction costs for the 8 limb bones,
pelvis/chest orientation costs, foot heading (and flatness in stance) costs (all as one residual vector,
vpa_drake/retarget/residuals.py), a small cost on the change from the previous
frame; hard joint limits (box constraints), every sole sphere above z = 0, and stance feet pinned in xy
where they landed. Warm-started from the previous frame; then the waist and arms are
smoothed in time (the legs and root stay as solved, so the foot constraints hold exactly).

Two solvers of the same problem (IKConfig.solver): "newton" (default; vpa_drake/retarget/newton.py) linearises
the residual and the foot constraints at each iterate, takes the exact Hessian of the Lagrangian, and solves the
small QP exactly with numpy (vpa_drake/retarget/qp.py), stepping on the configuration manifold: 1-3 QPs a frame at
120 fps;
"snopt" solves it as one Drake InverseKinematics program with SNOPT (the residual as r(q) - s = 0 on slack
variables s), the reference: its per-solve overhead, ~3 ms, is most of a frame's time; Newton is 4-7x
faster at the same optima (BENCHMARKS.md, Retargeting).
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field

import numpy as np
from pydrake.autodiffutils import ExtractValue, InitializeAutoDiff
from pydrake.math import RotationMatrix
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.multibody.plant import MultibodyPlant
from pydrake.solvers import SnoptSolver, SolverOptions
from tqdm import tqdm

from vpa_drake.errors import InputError
from vpa_drake.pose.motion import HumanMotion
from vpa_drake.retarget.clearance import keep_arms_clear
from vpa_drake.retarget.feet import SIDES, FootMetrics, foot_metrics, sole_spheres
from vpa_drake.retarget.motion import RobotMotion, smooth_in_time
from vpa_drake.retarget.newton import solve_newton
from vpa_drake.retarget.residuals import Residuals, TermLayout, body_id
from vpa_drake.retarget.targets import TargetConfig, Targets, make_targets
from vpa_drake.robots import G1, RobotSpec
from vpa_drake.robots.spec import (
    LIMB_BONES,
    QPOS_ROOT_POS,
    QPOS_ROOT_QUAT,
)
from vpa_drake.sim.plant import parse_robot, qpos_to_drake_order

# Bumped when the retargeter's output changes for the same config (a library rebuilt by another version redoes its
# clips).
IK_VERSION = 4  # 3: the arm clearance (retarget/clearance.py); 4: the spec's posture weights (the H1's shoulder yaw)
# How an IK RobotMotion's `source` begins (`is_current_ik`).
IK_SOURCE = f"ik {IK_VERSION} retarget"


def is_current_ik(motion: RobotMotion) -> bool:
    """Whether `motion` was solved by this version of the IK: a cached ground truth from another is stale."""
    return motion.source.startswith(IK_SOURCE)


SOLVERS = ("newton", "snopt")


@dataclass(frozen=True)
class IKConfig:
    """Weights, tolerances and rates of the IK retargeter (costs: position in m^2, angles as 1 - cos).

    Attributes:
        fps: Solve rate; the human motion is resampled to it first (50 = the control rate). None = the clip's.
        position_weight: Keypoint position cost weight (per keypoint, m^-2).
        pelvis_weight: Extra position weight on the pelvis (the root trajectory).
        direction_weight: Limb bone-direction cost weight.
        orientation_weight: Pelvis and chest orientation cost weight.
        foot_heading_weight: Foot forward-direction (yaw) cost weight.
        foot_flat_weight: Stance foot sole-parallel-to-ground cost weight.
        temporal_weight: Cost on the squared change of the configuration from the previous frame.
        ankle_temporal_weight: The same cost on the ankle joints: a swinging foot has no target but its heading,
            and with the light cost alone its ankle could jump from one limit to the other in a frame (70 rad/s).
        stance_tolerance_m: Half-width of the box pinning a stance sole centre's xy.
        solver: One of SOLVERS: "newton" (default, SQP with numpy QPs) or "snopt" (Drake InverseKinematics).
        step_tolerance: The Newton iteration stops after an accepted, lightly damped step with no coordinate
            above this (m or rad): it converges quadratically, so the error left is of the order of its square.
        max_iterations: Newton iterations (rejected steps included) before a frame counts as failed.
        gauss_newton_iterations: Iterations that take the Gauss-Newton Hessian where Newton's is indefinite
            (from a far start it picks SNOPT's minimum); later ones take Newton's, shifted to definite.
        optimality_tolerance: SNOPT major optimality tolerance (1e-3 is ~5x faster than 1e-6, same poses to <1 mm).
        feasibility_tolerance: The foot constraints hold to this (m): SNOPT's major feasibility tolerance, and
            Newton's acceptance of its last iterate (summed over the rows).
        smoothing_sigma_s: Gaussian smoothing of the solved waist and arm joints (s); 0 = none.
        targets: How targets and stance are derived from the human motion.
    """

    fps: float | None = G1.control_rate_hz
    position_weight: float = 100.0
    pelvis_weight: float = 200.0
    direction_weight: float = 5.0
    orientation_weight: float = 5.0
    foot_heading_weight: float = 1.0
    foot_flat_weight: float = 5.0
    temporal_weight: float = 0.05
    ankle_temporal_weight: float = 1.0
    first_frame_scale: float = 20.0
    stance_tolerance_m: float = 2.5e-4
    solver: str = "newton"
    step_tolerance: float = 1e-3
    max_iterations: int = 30
    gauss_newton_iterations: int = 5
    optimality_tolerance: float = 1e-3
    feasibility_tolerance: float = 1e-4
    smoothing_sigma_s: float = 0.02
    targets: TargetConfig = field(default_factory=TargetConfig)


@dataclass(frozen=True)
class IKReport:
    """What a retargeting run did.

    Attributes:
        frames: Frames solved.
        fps: Solve rate.
        failed_frames: Indices whose solve failed (filled by interpolation from solved neighbours).
        solve_ms_per_frame: Mean solve time per frame (ms).
        scale: Robot / human leg length.
        feet: Ground clearance and stance slide of the output.
    """

    frames: int
    fps: float
    failed_frames: tuple[int, ...]
    solve_ms_per_frame: float
    scale: float
    feet: FootMetrics

    def to_dict(self) -> dict:
        """JSON-ready form."""
        out = asdict(self)
        out["failed_frames"] = list(self.failed_frames)
        out["num_failed"] = len(self.failed_frames)
        return out


class IKRetargeter:
    """Per-frame IK of a robot (rest geometry from a kinematics-only MultibodyPlant parsed from its model file).

    Every frame's problem has the same structure: only the tracking targets (read by the residual), the
    temporal cost's centre and the stance pins' bounds change. Configurations are qpos (spec.qpos_names order).
    """

    def __init__(self, config: IKConfig = IKConfig(), spec: RobotSpec = G1):
        if config.solver not in SOLVERS:
            raise InputError(f"unknown IK solver {config.solver!r}; expected one of {SOLVERS}")
        self.config = config
        self.spec = spec
        plant = MultibodyPlant(0.0)
        model = parse_robot(plant, spec)
        plant.Finalize()
        self.plant = plant
        self._context = plant.CreateDefaultContext()
        self._perm = qpos_to_drake_order(plant, model, spec)  # drake_q = qpos[perm]
        spheres = sole_spheres(spec)
        layout, self._num_tracking = self._layout(model, spheres)
        self._residuals = Residuals(layout, spec)
        self._targets = np.zeros((len(layout.bodies), 3))  # this frame's; the foot points' stay 0
        self._sqrt_weights = np.ones(len(layout.bodies))
        tracking = 3 * self._num_tracking
        sphere_terms = self._num_tracking + np.arange(len(self._targets) - self._num_tracking - 2)
        soles = sphere_terms[-1] + 1 + np.arange(2)
        # residual rows used: tracking, sole sphere heights, stance sole centres' xy
        self._rows = np.concatenate([np.arange(tracking), 3 * sphere_terms + 2, (3 * soles[:, None] + [0, 1]).ravel()])
        self._foot_lower = np.concatenate([np.full(len(sphere_terms), spheres.radius), np.full(4, -np.inf)])
        self._foot_upper = np.full(len(sphere_terms) + 4, np.inf)
        self._solve = {"newton": self._solve_newton, "snopt": self._solve_snopt}[config.solver]
        ankles = [spec.qpos_joints.start + spec.joint_index[n] for n in spec.ankle_joints]
        self._temporal_weights = np.full(len(spec.qpos_names), config.temporal_weight)  # per qpos coordinate
        self._temporal_weights[ankles] = config.ankle_temporal_weight
        self._posture_weights = np.zeros(len(spec.qpos_names))  # per qpos coordinate, toward the default pose
        self._posture_weights[spec.qpos_joints] = spec.as_vector(spec.ik_posture_weights)
        self._posture_pull = self._posture_weights * spec.default_qpos() if self._posture_weights.any() else None
        self._frame_weights = self._temporal_weights  # this frame's (solve_frame sets them)
        if config.solver == "snopt":
            self._build_program()

    def _layout(self, model, spheres) -> tuple[TermLayout, int]:
        """The residual's terms and how many of them track: keypoint positions, limb directions, pelvis/chest
        orientation axes, foot forward and up axes; then the points the foot constraints hold: every sole
        sphere centre (left, right), each sole's centre. The rest pose (zero joints) fixes the body axes."""
        plant, context, spec = self.plant, self._context, self.spec
        rest_qpos = np.zeros(len(spec.qpos_names))
        rest_qpos[3] = 1.0
        plant.SetPositions(context, rest_qpos[self._perm])
        rest_pose = {b.name(): b.EvalPoseInWorld(context) for b in map(plant.get_body, plant.GetBodyIndices(model))}
        rest_kp = {n: rest_pose[b].translation() for n, b in spec.keypoint_bodies.items()}

        def in_body(name: str, v) -> np.ndarray:
            u = rest_pose[name].rotation().inverse().multiply(np.asarray(v, float))
            return u / np.linalg.norm(u)

        feet = [spec.foot_bodies[s] for s in SIDES]
        directions = [
            (spec.limb_bodies[child], in_body(spec.limb_bodies[child], rest_kp[child] - rest_kp[parent]))
            for child, parent in LIMB_BONES.items()
        ]
        directions += [(b, in_body(b, np.eye(3)[i])) for b in spec.oriented_bodies.values() for i in range(3)]
        directions += [(b, in_body(b, axis)) for b in feet for axis in ([1.0, 0, 0], [0, 0, 1.0])]
        points = [(b, np.zeros(3)) for b in spec.keypoint_bodies.values()]
        foot_points = [(b, c) for b, s in zip(feet, SIDES, strict=False) for c in spheres.centres[s]]
        foot_points += [(b, spheres.centres[s].mean(axis=0)) for b, s in zip(feet, SIDES, strict=False)]
        terms = points + directions + foot_points
        rotational = [False] * len(points) + [True] * len(directions) + [False] * len(foot_points)
        layout = TermLayout(
            np.array([body_id(b, spec) for b, _ in terms]), np.array([a for _, a in terms]), np.array(rotational)
        )
        return layout, len(points) + len(directions)

    def frame_terms(self, targets: Targets, t: int) -> tuple[np.ndarray, np.ndarray]:
        """Frame t's tracking-term targets (m, 3) and square-root weights (m,), in the order of `_layout`."""
        c = self.config
        stance = targets.stance[t].astype(float)
        orient = [_rotation(targets.frames[name][t]).matrix().T for name in self.spec.oriented_bodies]
        feet = [v for k in range(2) for v in (targets.foot_forward[t, k], np.array([0.0, 0.0, 1.0]))]
        goal = np.concatenate([targets.keypoints[t], targets.bone_dirs[t], *orient, feet])
        nk, nl = targets.keypoints.shape[1], targets.bone_dirs.shape[1]
        weights = np.concatenate(
            [
                np.sqrt(2 * (c.position_weight + np.eye(nk)[0] * c.pelvis_weight)),
                np.full(nl, np.sqrt(c.direction_weight)),
                np.full(3 * len(self.spec.oriented_bodies), np.sqrt(c.orientation_weight / 2)),
                np.sqrt(
                    [
                        c.foot_heading_weight,
                        c.foot_flat_weight * stance[0],  # flat: stance feet only
                        c.foot_heading_weight,
                        c.foot_flat_weight * stance[1],
                    ]
                ),
            ]
        )
        return goal, weights

    def _build_program(self) -> None:
        """The reusable SNOPT program: joint limits and unit quaternion (InverseKinematics), one constraint
        [r(q) - s = 0; sole sphere heights >= radius; stance sole centres' xy in their pin boxes], the cost
        1/2 |s|^2 on the slack s and the temporal cost. The foot rows are in the residual callback too: one
        MuJoCo FK per evaluation instead of one Drake Jacobian per point."""
        ik = InverseKinematics(self.plant, with_joint_limits=True)
        prog = ik.get_mutable_prog()
        n, tracking = len(self._perm), 3 * self._num_tracking
        self._q = ik.q()
        self._slack = prog.NewContinuousVariables(tracking, "s")
        binding = prog.AddConstraint(
            self._constraint,
            np.concatenate([np.zeros(tracking), self._foot_lower]),
            np.concatenate([np.zeros(tracking), self._foot_upper]),
            np.concatenate([self._q, self._slack]),
            description="tracking and feet",
        )
        self._feet = binding.evaluator()
        q_pattern = self._residuals.pattern()[self._rows][:, self._perm]
        self._feet.SetGradientSparsityPattern(
            [(int(i), int(j)) for i, j in zip(*np.nonzero(q_pattern), strict=False)]
            + [(i, n + i) for i in range(tracking)]
        )
        self._grad = np.zeros((len(self._rows), n + tracking))  # d(rows)/d(q, s): -I in s, the q block per call
        self._grad[:tracking, n:] = -np.eye(tracking)
        prog.AddQuadraticCost(np.eye(tracking), np.zeros(tracking), self._slack, is_convex=True)
        self._temporal = prog.AddQuadraticCost(np.eye(n), np.zeros(n), self._q, is_convex=True).evaluator()
        self._prog = prog
        self._snopt = SnoptSolver()
        self._options = SolverOptions()
        for name, value in (
            ("Major optimality tolerance", self.config.optimality_tolerance),
            ("Major feasibility tolerance", self.config.feasibility_tolerance),
            ("Verify level", -1),
        ):  # -1: no finite-difference gradient check
            self._options.SetOption(self._snopt.id(), name, value)

    def _residual(self, qpos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """This frame's rows (tracking, sphere heights, sole xy) at qpos and their Jacobian (qpos order)."""
        values, jac = self._residuals.evaluate(qpos, self._targets, self._sqrt_weights)
        return values[self._rows], jac[self._rows]

    def _constraint(self, x: np.ndarray) -> np.ndarray:
        """SNOPT's constraint rows at x = (Drake q, s); for AutoDiffXd input with the exact gradient (SNOPT seeds
        x with the identity)."""
        n, m = len(self._perm), len(self._slack)
        if x.dtype != object:
            values = self._residual(self.from_drake(x[:n]))[0]
            values[:m] -= x[n:]
            return values
        if x[0].derivatives().shape != (len(x),):
            raise ValueError("IK constraint: expected x seeded with the identity gradient")
        value = ExtractValue(x).ravel()
        values, jac = self._residual(self.from_drake(value[:n]))
        self._grad[:, :n] = jac[:, self._perm]
        values[:m] -= value[n:]
        return InitializeAutoDiff(values, self._grad).ravel()

    def _solve_snopt(
        self, guess: np.ndarray, start: np.ndarray, lower: np.ndarray, upper: np.ndarray
    ) -> tuple[np.ndarray, bool]:
        """One SNOPT solve of the program (qpos in and out)."""
        w, q_guess = self.to_drake(self._frame_weights), self.to_drake(guess)
        # (q - g)' W (q - g) = 1/2 q'(2W)q - 2(Wg)'q + g'Wg
        self._temporal.UpdateCoefficients(2 * np.diag(w), -2 * w * q_guess, q_guess @ (w * q_guess))
        zeros = np.zeros(len(self._slack))
        self._feet.set_bounds(np.concatenate([zeros, lower]), np.concatenate([zeros, upper]))
        initial = np.concatenate([self.to_drake(start), self._residual(start)[0][: len(self._slack)]])
        result = self._snopt.Solve(self._prog, initial, self._options)
        return self.from_drake(result.GetSolution(self._q)), bool(result.is_success())

    def _solve_newton(
        self, guess: np.ndarray, start: np.ndarray, lower: np.ndarray, upper: np.ndarray
    ) -> tuple[np.ndarray, bool]:
        """One Newton SQP solve of this frame's problem (vpa_drake/retarget/newton.py; qpos in and out)."""
        return solve_newton(
            self._residuals,
            targets=self._targets,
            sqrt_weights=self._sqrt_weights,
            rows=self._rows,
            tracking=3 * self._num_tracking,
            temporal_weights=self._frame_weights,
            guess=guess,
            start=start,
            lower=lower,
            upper=upper,
            config=self.config,
        )

    def to_drake(self, qpos: np.ndarray) -> np.ndarray:
        """A qpos (7 + J,) in spec.qpos_names order -> Drake's position order."""
        return qpos[self._perm]

    def from_drake(self, q: np.ndarray) -> np.ndarray:
        """Drake's positions -> qpos (7 + J,) in spec.qpos_names order."""
        out = np.empty_like(q)
        out[self._perm] = q
        return out

    def solve_frame(
        self,
        targets: Targets,
        t: int,
        q_guess: np.ndarray,
        pins: dict[int, np.ndarray],
        start: np.ndarray | None = None,
    ) -> tuple[np.ndarray, bool]:
        """Solve frame `t` near `q_guess` (qpos; the temporal cost's centre), starting from `start` (default
        `q_guess`); `pins`: foot index -> sole-centre xy held in stance. The spec's posture weights draw their
        joints toward the default pose: with the temporal cost one quadratic, centred between the two."""
        c = self.config
        m = self._num_tracking
        self._targets[:m], self._sqrt_weights[:m] = self.frame_terms(targets, t)
        temporal = self._temporal_weights * (c.first_frame_scale if t == 0 else 1.0)
        self._frame_weights = temporal + self._posture_weights
        centre = q_guess
        if self._posture_pull is not None:
            centre = (temporal * q_guess + self._posture_pull) / self._frame_weights
        if start is None:
            start = q_guess
        lower, upper = self._foot_lower.copy(), self._foot_upper.copy()
        for k, xy in pins.items():
            rows = slice(len(lower) - 4 + 2 * k, len(lower) - 2 + 2 * k)
            lower[rows], upper[rows] = xy - c.stance_tolerance_m, xy + c.stance_tolerance_m
        return self._solve(centre, start, lower, upper)

    def sole_xy(self, qpos: np.ndarray, k: int) -> np.ndarray:
        """World xy of foot k's sole centre at qpos."""
        values = self._residual(qpos)[0]
        return values[len(values) - 4 + 2 * k : len(values) - 2 + 2 * k]

    def initial_guess(self, targets: Targets) -> np.ndarray:
        """Default pose at the first frame's pelvis target and heading (qpos)."""
        qpos = self.spec.default_qpos()
        qpos[QPOS_ROOT_POS] = targets.keypoints[0, 0]
        forward = targets.frames["pelvis"][0][:, 0]
        yaw = np.arctan2(forward[1], forward[0])
        qpos[QPOS_ROOT_QUAT] = [np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)]
        return qpos

    def retarget(self, motion: HumanMotion, *, progress: bool = False) -> tuple[RobotMotion, IKReport]:
        """Retarget a whole motion (resampled to config.fps first), its arms kept off the body (retarget/clearance.py);
        failed frames are listed in the report."""
        c = self.config
        if c.fps is not None:
            motion = motion.resample(c.fps)
        targets = make_targets(motion, c.targets, self.spec)
        T = motion.num_frames
        q = self.initial_guess(targets)
        solved = np.empty((T, len(q)))
        ok = np.zeros(T, dtype=bool)
        anchors: dict[int, np.ndarray] = {}
        start = time.perf_counter()
        for t in tqdm(range(T), desc="IK retarget", unit="frame", disable=not progress):
            for k in range(2):
                if not targets.stance[t, k]:
                    anchors.pop(k, None)
            guess = q
            # constant-velocity start from the last two solved frames: fewer iterations, same optimum
            q_start = 2 * q - solved[t - 2] if t >= 2 and ok[t - 2 : t].all() else q
            q, ok[t] = self.solve_frame(targets, t, guess, anchors, q_start)
            if not ok[t]:  # one retry from a fresh guess before calling the frame failed
                q, ok[t] = self.solve_frame(targets, t, self.initial_guess(targets) if t == 0 else guess, {})
            for k in range(2):
                if targets.stance[t, k] and k not in anchors and ok[t]:
                    anchors[k] = self.sole_xy(q, k)
            solved[t] = q
            if not ok[t]:
                q = guess
        ms = (time.perf_counter() - start) / T * 1e3
        qpos = _fill_failed(solved, ok)
        qpos = _smooth(qpos, c.smoothing_sigma_s * motion.fps, self.spec)
        failed = tuple(int(i) for i in np.flatnonzero(~ok))
        note = f" ({len(failed)} failed frames interpolated)" if failed else ""
        out = RobotMotion.from_qpos(qpos, motion.fps, source=f"{IK_SOURCE} of {motion.source}{note}", robot=self.spec)
        out = keep_arms_clear(out)
        report = IKReport(T, motion.fps, failed, ms, targets.scale, foot_metrics(out.qpos, targets.stance, self.spec))
        return out, report


def _rotation(matrix: np.ndarray) -> RotationMatrix:
    """The nearest rotation to a (numerically) orthonormal 3x3 matrix."""
    u, _, vt = np.linalg.svd(matrix)
    return RotationMatrix(u @ vt)


def _fill_failed(qpos: np.ndarray, ok: np.ndarray) -> np.ndarray:
    """Replace failed frames by linear interpolation between solved ones (all failed: returned as is)."""
    if ok.all() or not ok.any():
        return qpos
    t = np.arange(len(qpos))
    out = qpos.copy()
    for j in range(qpos.shape[1]):
        out[~ok, j] = np.interp(t[~ok], t[ok], qpos[ok, j])
    return out


def _smooth(qpos: np.ndarray, sigma_frames: float, spec: RobotSpec) -> np.ndarray:
    """Gaussian smoothing in time of the waist and arm joints (a convex combination: limits still hold).

    The root and the legs stay as solved, so stance pins and ground clearance hold exactly.
    """
    out = qpos.copy()
    cols = [spec.qpos_joints.start + i for i, n in enumerate(spec.joint_names) if n not in spec.leg_joints]
    out[:, cols] = smooth_in_time(qpos[:, cols], sigma_frames)
    return out


def retarget_ik(motion: HumanMotion, config: IKConfig = IKConfig(), *, progress: bool = False, spec: RobotSpec = G1):
    """Convenience: `IKRetargeter(config, spec).retarget(motion)` -> (RobotMotion, IKReport)."""
    return IKRetargeter(config, spec).retarget(motion, progress=progress)
