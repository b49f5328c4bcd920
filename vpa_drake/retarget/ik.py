"""Optimisation retargeter (the ground truth): per-frame Drake InverseKinematics on the G1, solved by SNOPT.

Per frame: scaled keypoint-position costs for the 14 keypoints, bone-direction costs for the 8 limb bones,
pelvis/chest orientation costs, foot heading (and flatness in stance) costs (all as one residual vector
with slack variables, vpa_drake/retarget/residuals.py), a small cost on the change from the previous
frame; hard joint limits (box constraints), every sole sphere above z = 0, and stance feet pinned in xy
where they landed. Warm-started from the previous frame; then the waist and arms are
smoothed in time (the legs and root stay as solved, so the foot constraints hold exactly).
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field
from functools import lru_cache

import numpy as np
from pydrake.autodiffutils import ExtractGradient, ExtractValue, InitializeAutoDiff
from pydrake.math import RotationMatrix
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.multibody.plant import MultibodyPlant
from pydrake.solvers import SnoptSolver, SolverOptions
from scipy.ndimage import gaussian_filter1d
from tqdm import tqdm

from vpa_drake import robot
from vpa_drake.pose.motion import HumanMotion
from vpa_drake.retarget.feet import SIDES, FootMetrics, foot_metrics, sole_spheres
from vpa_drake.retarget.motion import RobotMotion
from vpa_drake.retarget.residuals import Residuals, Term, body_id
from vpa_drake.retarget.targets import LIMBS, TargetConfig, Targets, make_targets, resample
from vpa_drake.sim.plant import parse_g1, qpos_to_drake_order

# Human body frame -> G1 body whose orientation follows it.
ORIENTED_BODIES = {"pelvis": "pelvis", "chest": "torso_link"}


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
        stance_tolerance_m: Half-width of the box pinning a stance sole centre's xy.
        optimality_tolerance: SNOPT major optimality tolerance (1e-3 is ~5x faster than 1e-6, same poses to <1 mm).
        feasibility_tolerance: SNOPT major feasibility tolerance (constraints hold to this).
        smoothing_sigma_s: Gaussian smoothing of the solved waist and arm joints (s); 0 = none.
        targets: How targets and stance are derived from the human motion.
    """

    fps: float | None = robot.CONTROL_RATE_HZ
    position_weight: float = 100.0
    pelvis_weight: float = 200.0
    direction_weight: float = 5.0
    orientation_weight: float = 5.0
    foot_heading_weight: float = 1.0
    foot_flat_weight: float = 5.0
    temporal_weight: float = 0.05
    stance_tolerance_m: float = 2.5e-4
    optimality_tolerance: float = 1e-3
    feasibility_tolerance: float = 1e-6
    smoothing_sigma_s: float = 0.02
    targets: TargetConfig = field(default_factory=TargetConfig)


@dataclass(frozen=True)
class IKReport:
    """What a retargeting run did.

    Attributes:
        frames: Frames solved.
        fps: Solve rate.
        failed_frames: Indices whose solve failed (filled by interpolation from solved neighbours).
        solve_ms_per_frame: Mean SNOPT time per frame (ms), program building included.
        scale: G1 / human leg length.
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
    """Per-frame Drake IK of the G1 (a kinematics-only MultibodyPlant parsed from models/g1)."""

    def __init__(self, config: IKConfig = IKConfig()):
        self.config = config
        plant = MultibodyPlant(0.0)
        model = parse_g1(plant)
        plant.Finalize()
        self.plant = plant
        self._context = plant.CreateDefaultContext()
        self._perm = qpos_to_drake_order(plant, model)  # drake_q = qpos[perm]
        self._foot_frames = [plant.GetBodyByName(robot.FOOT_BODIES[s], model).body_frame() for s in SIDES]
        # Rest geometry (zero joints, root at the origin) fixes the body-frame axes the tracking terms turn.
        rest_qpos = np.zeros(len(robot.QPOS_NAMES))
        rest_qpos[3] = 1.0
        plant.SetPositions(self._context, rest_qpos[self._perm])
        bodies = map(plant.get_body, plant.GetBodyIndices(model))
        rest_pose = {b.name(): b.EvalPoseInWorld(self._context) for b in bodies}
        rest_kp = {n: rest_pose[b].translation() for n, b in robot.KEYPOINT_BODIES.items()}
        in_body = lambda name, v: rest_pose[name].rotation().inverse().multiply(v)  # noqa: E731
        self._keypoint_ids = [body_id(b) for b in robot.KEYPOINT_BODIES.values()]
        self._limb_axes = []  # (body, unit bone vector in that body's frame)
        for child, (parent, _, _, name) in LIMBS.items():
            v = in_body(name, rest_kp[child] - rest_kp[parent])
            self._limb_axes.append((body_id(name), v / np.linalg.norm(v)))
        self._oriented_axes = {k: (body_id(b), rest_pose[b].rotation().inverse().matrix())
                               for k, b in ORIENTED_BODIES.items()}
        self._foot_axes = [(body_id(b), in_body(b, [1.0, 0, 0]), in_body(b, [0, 0, 1.0]))
                           for b in (robot.FOOT_BODIES[s] for s in SIDES)]
        self._residuals = Residuals()
        spheres = sole_spheres()
        self._spheres = [spheres.centres[s] for s in SIDES]
        self._sole_centres = [c.mean(axis=0) for c in self._spheres]
        self._radius = spheres.radius
        self._solver = SnoptSolver()
        self._options = SolverOptions()
        self._options.SetOption(self._solver.id(), "Major optimality tolerance", config.optimality_tolerance)
        self._options.SetOption(self._solver.id(), "Major feasibility tolerance", config.feasibility_tolerance)
        self._options.SetOption(self._solver.id(), "Verify level", -1)  # no finite-difference gradient check

    def to_drake(self, qpos: np.ndarray) -> np.ndarray:
        """A qpos (30,) in robot.QPOS_NAMES order -> Drake's position order."""
        return qpos[self._perm]

    def from_drake(self, q: np.ndarray) -> np.ndarray:
        """Drake's positions -> qpos (30,) in robot.QPOS_NAMES order."""
        out = np.empty_like(q)
        out[self._perm] = q
        return out

    def terms(self, targets: Targets, t: int) -> list[Term]:
        """The tracking terms of frame t (positions, limb directions, body orientations, feet)."""
        c = self.config
        weights = [c.position_weight + (c.pelvis_weight if k == 0 else 0.0) for k in range(len(self._keypoint_ids))]
        out = [Term(b, None, targets.keypoints[t, k], np.sqrt(2 * w))
               for k, (b, w) in enumerate(zip(self._keypoint_ids, weights))]
        out += [Term(b, axis, d, np.sqrt(c.direction_weight))
                for (b, axis), d in zip(self._limb_axes, targets.bone_dirs[t])]
        for name, (b, rest) in self._oriented_axes.items():
            target = _rotation(targets.frames[name][t]).matrix()
            out += [Term(b, rest[:, i], target[:, i], np.sqrt(c.orientation_weight / 2)) for i in range(3)]
        for k, (b, forward, up) in enumerate(self._foot_axes):
            out.append(Term(b, forward, targets.foot_forward[t, k], np.sqrt(c.foot_heading_weight)))
            flat = np.sqrt(c.foot_flat_weight) * float(targets.stance[t, k])  # stance feet only
            out.append(Term(b, up, np.array([0.0, 0.0, 1.0]), flat))
        return out

    @staticmethod
    @lru_cache(maxsize=4)
    def _tracking_pattern(rows: int, n: int) -> list[tuple[int, int]]:
        """Non-zeros of d(r(q) - s)/d(q, s): dense in q, the identity in s."""
        return [(i, j) for i in range(rows) for j in range(n)] + [(i, n + i) for i in range(rows)]

    def _residual(self, q: np.ndarray, terms: list[Term]) -> tuple[np.ndarray, np.ndarray]:
        """Residuals and their Jacobian with respect to Drake's q."""
        values, jac = self._residuals.evaluate(self.from_drake(q), terms)
        return values, jac[:, self._perm]

    def solve_frame(
        self, targets: Targets, t: int, q_guess: np.ndarray, pins: dict[int, np.ndarray]
    ) -> tuple[np.ndarray, bool]:
        """Solve frame `t` from `q_guess` (Drake order); `pins`: foot index -> sole-centre xy held in stance."""
        c = self.config
        W = self.plant.world_frame()
        ik = InverseKinematics(self.plant, with_joint_limits=True)
        prog = ik.get_mutable_prog()
        terms = self.terms(targets, t)
        n = len(q_guess)
        slack = prog.NewContinuousVariables(3 * len(terms), "s")

        def tracking(x: np.ndarray) -> np.ndarray:
            if x.dtype != object:
                return self._residual(x[:n], terms)[0] - x[n:]
            value, dx = ExtractValue(x).ravel(), ExtractGradient(x)
            r, jac = self._residual(value[:n], terms)
            grad = np.hstack([jac, -np.eye(len(r))])
            if dx.shape != (grad.shape[1],) * 2 or not np.array_equal(dx, np.eye(len(dx))):
                grad = grad @ dx  # SNOPT seeds x with the identity: skip the product (slow BLAS under load)
            return InitializeAutoDiff(r - value[n:], grad).ravel()

        zeros = np.zeros(len(slack))
        binding = prog.AddConstraint(tracking, zeros, zeros, np.concatenate([ik.q(), slack]), description="tracking")
        binding.evaluator().SetGradientSparsityPattern(self._tracking_pattern(len(slack), n))
        for i in range(0, len(slack), 3):  # small bindings: Drake differentiates each cost over its own variables
            prog.AddQuadraticCost(np.eye(3), np.zeros(3), slack[i:i + 3], is_convex=True)
        for k, frame in enumerate(self._foot_frames):
            for centre in self._spheres[k]:
                ik.AddPositionConstraint(frame, centre, W, np.array([-np.inf, -np.inf, self._radius]),
                                         np.full(3, np.inf))
            if k in pins:
                tol = np.array([c.stance_tolerance_m, c.stance_tolerance_m, np.inf])
                xyz = np.array([*pins[k], 0.0])
                ik.AddPositionConstraint(frame, self._sole_centres[k], W, xyz - tol, xyz + tol)
        prog.AddQuadraticErrorCost(c.temporal_weight * np.eye(n), q_guess, ik.q())
        guess = np.concatenate([q_guess, self._residual(q_guess, terms)[0]])
        result = self._solver.Solve(prog, guess, self._options)
        return result.GetSolution(ik.q()), bool(result.is_success())

    def sole_xy(self, q: np.ndarray, k: int) -> np.ndarray:
        """World xy of foot k's sole centre at Drake configuration q."""
        self.plant.SetPositions(self._context, q)
        return self._foot_frames[k].CalcPoseInWorld(self._context).multiply(self._sole_centres[k])[:2]

    def initial_guess(self, targets: Targets) -> np.ndarray:
        """Default pose at the first frame's pelvis target and heading (Drake order)."""
        qpos = robot.default_qpos()
        qpos[robot.QPOS_ROOT_POS] = targets.keypoints[0, 0]
        forward = targets.frames["pelvis"][0][:, 0]
        yaw = np.arctan2(forward[1], forward[0])
        qpos[robot.QPOS_ROOT_QUAT] = [np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)]
        return self.to_drake(qpos)

    def retarget(self, motion: HumanMotion, *, progress: bool = False) -> tuple[RobotMotion, IKReport]:
        """Retarget a whole motion (resampled to config.fps first); failed frames are listed in the report."""
        c = self.config
        if c.fps is not None:
            motion = resample(motion, c.fps)
        targets = make_targets(motion, c.targets)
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
            q, ok[t] = self.solve_frame(targets, t, guess, anchors)
            if not ok[t]:  # one retry from a fresh guess before calling the frame failed
                q, ok[t] = self.solve_frame(targets, t, self.initial_guess(targets) if t == 0 else guess, {})
            for k in range(2):
                if targets.stance[t, k] and k not in anchors and ok[t]:
                    anchors[k] = self.sole_xy(q, k)
            solved[t] = q
            if not ok[t]:
                q = guess
        ms = (time.perf_counter() - start) / T * 1e3
        qpos = np.array([self.from_drake(s) for s in solved])
        qpos = _fill_failed(qpos, ok)
        qpos = _smooth(qpos, c.smoothing_sigma_s * motion.fps)
        failed = tuple(int(i) for i in np.flatnonzero(~ok))
        note = f" ({len(failed)} failed frames interpolated)" if failed else ""
        out = RobotMotion.from_qpos(qpos, motion.fps, source=f"ik retarget of {motion.source}{note}")
        report = IKReport(T, motion.fps, failed, ms, targets.scale, foot_metrics(out.qpos, targets.stance))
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


def _smooth(qpos: np.ndarray, sigma_frames: float) -> np.ndarray:
    """Gaussian smoothing in time of the waist and arm joints (a convex combination: limits still hold).

    The root and the legs stay as solved, so stance pins and ground clearance hold exactly.
    """
    if sigma_frames <= 0 or len(qpos) < 3:
        return qpos
    out = qpos.copy()
    cols = [robot.QPOS_JOINTS.start + robot.JOINT_INDEX[n] for n in robot.JOINT_NAMES if n.split("_")[1] not in
            ("hip", "knee", "ankle")]
    out[:, cols] = gaussian_filter1d(qpos[:, cols], sigma_frames, axis=0, mode="nearest")
    return out


def retarget_ik(motion: HumanMotion, config: IKConfig = IKConfig(), *, progress: bool = False):
    """Convenience: `IKRetargeter(config).retarget(motion)` -> (RobotMotion, IKReport)."""
    return IKRetargeter(config).retarget(motion, progress=progress)
