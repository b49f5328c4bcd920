"""Policy inference per call in the Drake policy system: onnxruntime (.onnx) vs torch (TorchScript .pt).

One closed-loop Drake run of a clip with the ONNX policy in `StudentPolicySystem` (its default single-threaded
onnxruntime session); half-way between control updates, the observation the system computes (`observe`) is run
through the policies of two StudentPolicySystems, the ONNX one and a TorchScript one (torch at 1 thread, as
the system sets it), in alternating order, each call timed alone; the first 5 steps are warm-up. Prints the
median time per call of each, their ratio, and the largest output difference. Usage:

    python bench/bench_policy_inference.py [--onnx models/policy/student.onnx] [--torchscript models/policy/student.pt]
        [--motion models/motions/eight/pipe_carry.npz] [--seconds 4]
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
import torch
from pydrake.systems.analysis import Simulator

from vpa_drake import robot
from vpa_drake.paths import models_dir
from vpa_drake.retarget import RobotMotion
from vpa_drake.sim.plant import set_robot_state
from vpa_drake.sim.policy_system import StudentPolicySystem
from vpa_drake.sim.scenario import Scenario
from vpa_drake.sim.tracking import build_tracking_diagram

WARMUP = 5


def timed(policy, x: torch.Tensor) -> tuple[float, np.ndarray]:
    """(seconds, output) of one policy call."""
    start = time.perf_counter()
    y = policy(x)
    return time.perf_counter() - start, y.numpy()


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--onnx", default=str(models_dir() / "policy/student.onnx"))
    parser.add_argument("--torchscript", default=str(models_dir() / "policy/student.pt"))
    parser.add_argument("--motion", default=str(models_dir() / "motions/eight/pipe_carry.npz"))
    parser.add_argument("--seconds", type=float, default=4.0)
    args = parser.parse_args()

    motion = RobotMotion.load(args.motion)
    systems: list[StudentPolicySystem] = []

    def make(g1) -> StudentPolicySystem:
        systems.append(StudentPolicySystem(args.onnx, g1.plant, g1.model))
        return systems[-1]

    built = build_tracking_diagram(motion, make, Scenario(record_meshcat=False))
    onnx_system = systems[0]
    torch_system = StudentPolicySystem(args.torchscript, built.g1.plant, built.g1.model)
    simulator = Simulator(built.diagram)
    context = simulator.get_mutable_context()
    set_robot_state(
        built.g1.plant,
        built.g1.plant.GetMyMutableContextFromRoot(context),
        built.g1.model,
        motion.qpos[0],
        motion.qvel[0],
    )
    simulator.Initialize()
    policy_context = onnx_system.GetMyContextFromRoot(context)
    seconds = {"onnxruntime": [], "torchscript": []}
    largest = 0.0
    steps = int(min(args.seconds, motion.duration_s) / robot.CONTROL_PERIOD_S)
    for step in range(steps):
        simulator.AdvanceTo((step + 0.5) * robot.CONTROL_PERIOD_S)
        groups, _, _ = onnx_system.observe(policy_context)
        x = torch.as_tensor(np.concatenate([groups[g] for g in onnx_system.policy.input_groups]), dtype=torch.float32)[
            None
        ]
        order = [("onnxruntime", onnx_system), ("torchscript", torch_system)]
        outputs = {}
        for name, system in order if step % 2 == 0 else order[::-1]:
            dt, outputs[name] = timed(system.policy, x)
            if step >= WARMUP:
                seconds[name].append(dt)
        largest = max(largest, float(np.abs(outputs["onnxruntime"] - outputs["torchscript"]).max()))
    median_us = {k: 1e6 * float(np.median(v)) for k, v in seconds.items()}
    print(
        json.dumps(
            {
                "calls": len(seconds["onnxruntime"]),
                "median_us_per_call": median_us,
                "onnxruntime_over_torchscript": median_us["onnxruntime"] / median_us["torchscript"],
                "max_abs_output_difference": largest,
            },
            indent=1,
        )
    )


if __name__ == "__main__":
    main()
