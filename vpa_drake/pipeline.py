"""The main job end to end: video or mocap -> HumanMotion -> G1 RobotMotion (network) -> policy in Drake.

`run_pipeline` does it for one input file, `run_demo` for the construction suite's eight actions (embedded:
no shared data, no download). Each writes its intermediate motions, report.json / report.md, Meshcat
recordings with the human skeleton beside the robot, and plots. For another robot (`run_pipeline(robot=H1)`) the
motion is retargeted to it and shown in Meshcat; tracking it is not part of this version (policies, the env and
the verification diagram are the G1's), and the run says so.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
from rich.console import Console

from vpa_drake.errors import InputError
from vpa_drake.evaluation import RunLog
from vpa_drake.gate import Gate
from vpa_drake.paths import models_dir
from vpa_drake.plots import write_run_plots
from vpa_drake.pose.motion import HumanMotion
from vpa_drake.retarget.motion import RobotMotion
from vpa_drake.robots import G1, RobotSpec
from vpa_drake.validation import check_simulated_clip, safe_name

DEFAULT_POLICY = "policy/student.onnx"  # under models/


def resolve_policy(policy: str | Path | None) -> Path:
    """The policy file to verify (default: the committed student); a missing one is an error before any work."""
    path = Path(policy) if policy is not None else models_dir() / DEFAULT_POLICY
    if not path.is_file():
        raise InputError(f"policy not found: {path} (train one with `vpa train student`, or pass --policy)")
    return path


def skeleton_decorator(humans: dict[str, HumanMotion]):
    """A `decorate(name, meshcat)` hook drawing each action's human (robot-scaled, beside it) in its recording."""
    from vpa_drake.retarget.targets import make_targets
    from vpa_drake.sim.skeleton import SKELETON_OFFSET_M, animate_skeleton

    def decorate(name: str, meshcat) -> None:
        human = humans[name]
        scale = make_targets(human).scale
        joints = scale * human.joints.astype(np.float64) + SKELETON_OFFSET_M
        animate_skeleton(meshcat, joints, np.arange(human.num_frames) / human.fps)

    return decorate


RETARGETERS = {"network": "network + limb stage", "ik": "Drake IK, the ground truth"}


def default_retargeter(robot: RobotSpec) -> str:
    """The network where the robot has committed weights (the G1), else Drake IK (the H1: no network yet)."""
    return "network" if (models_dir() / robot.retarget_weights).is_file() else "ik"


def _retarget_function(kind: str, robot: RobotSpec = G1) -> Callable[[HumanMotion], RobotMotion]:
    """HumanMotion -> the robot's RobotMotion at 50 fps by the `RETARGETERS` kind."""
    if kind == "ik":
        from vpa_drake.retarget.ik import IKConfig, IKRetargeter

        ik = IKRetargeter(IKConfig(fps=50.0), robot)
        return lambda human: ik.retarget(human)[0]
    if kind != "network":
        raise InputError(f"unknown retargeter {kind!r}; choose one of {sorted(RETARGETERS)}")
    from vpa_drake.retarget.network import load_retargeter

    return load_retargeter(limb_stage=True, robot=robot).retarget  # the network's most accurate form


def verify_humans(
    humans: dict[str, HumanMotion],
    output_dir: Path,
    *,
    title: str,
    policy: Path,
    simulators: tuple[str, ...],
    console: Console,
    humans_saved: bool = False,
    retargeter: str = "network",
    gate: Gate | None = None,
) -> dict:
    """Retarget each human motion (`retargeter`: the network with its limb stage, or the IK ground truth), verify
    the policy on it; write the human (unless `humans_saved`: the caller wrote them already) and robot motions,
    report and plots."""
    from vpa_drake.sim.verify import verify_motions

    retarget = _retarget_function(retargeter)
    with console.status(f"retargeting ({RETARGETERS[retargeter]})"):
        robots: dict[str, RobotMotion] = {}
        for name, human in humans.items():
            if not humans_saved:
                human.save(output_dir / f"{name}_human_motion.npz")
            robots[name] = retarget(human)
            robots[name].save(output_dir / f"{name}_robot_motion.npz")
    console.print(f"[green]retargeted[/green] {len(robots)} motion(s) to the G1 at 50 fps ({RETARGETERS[retargeter]})")
    report = verify_motions(
        policy,
        robots,
        title=title,
        simulators=simulators,
        output_dir=output_dir,
        decorate=skeleton_decorator(humans),
        gate=gate,
    )
    for name in robots:
        write_run_plots(
            RunLog.load(output_dir / f"{name}_drake_log.npz"),
            output_dir / f"{name}_plots.png",
            title=f"{name} in Drake: {report['actions'][name]['verdict']}",
            evaluation=report["actions"][name]["drake"],
        )
    return report


def person_stretches(name: str, human: HumanMotion, console: Console) -> dict[str, HumanMotion]:
    """The stretches of `human` that show a person (>= 1 s) as `name_part1`, ...; just `name` when it all does."""
    spans = human.person_spans()
    if not spans:
        raise InputError(f"{human.source}: no stretch of at least 1 s shows a person; nothing to retarget")
    if spans == [(0, human.num_frames)]:
        return {name: human}
    shown = ", ".join(f"{a / human.fps:.2f}-{b / human.fps:.2f} s" for a, b in spans)
    console.print(
        f"a person is visible in {len(spans)} stretch(es) ({shown}); the frames outside them only "
        "hold a pose, so each stretch is retargeted and verified on its own"
    )
    return {f"{name}_part{k}": human.frames(a, b) for k, (a, b) in enumerate(spans, start=1)}


def verdict_line(report: dict) -> str:
    """One sentence per action: passes in Drake, or which checks failed (a fall or breakdown with its time)."""
    lines = []
    for name, r in report["actions"].items():
        d = r["drake"]
        figures = (
            f"MPJPE {d['mpjpe_mm']:.1f} mm, stance slip p95 {_fmt(d['stance_slip_mm_p95'], 0)} mm, "
            f"touchdown p99 {_fmt(d['touchdown_peak_body_weights_p99'], 2)} BW"
        )
        if r["verdict"] == "pass":
            lines.append(f"{name}: passes in Drake ({figures})")
        else:
            at = "" if r["at_s"] is None else f" at {r['at_s']:.2f} s"
            lines.append(f"{name}: FAILS in Drake: {', '.join(r['failures'])}{at} ({figures})")
    return "\n".join(lines)


def _fmt(value, digits: int) -> str:
    return "–" if value is None else f"{value:.{digits}f}"


def retarget_and_show(
    humans: dict[str, HumanMotion],
    output_dir: Path,
    *,
    robot: RobotSpec,
    retargeter: str,
    console: Console,
    humans_saved: bool = False,
) -> dict:
    """Retarget each human motion to `robot` and write its motion and a Meshcat preview (robot beside the human);
    no tracking (the path for robots without policies). Writes report.json; returns it."""
    from vpa_drake.fileio import write_json_atomic
    from vpa_drake.retarget.preview import write_preview

    retarget = _retarget_function(retargeter, robot)
    actions = {}
    with console.status(f"retargeting to the {robot.name} ({RETARGETERS[retargeter]})"):
        for name, human in humans.items():
            if not humans_saved:
                human.save(output_dir / f"{name}_human_motion.npz")
            motion = retarget(human)
            motion.save(output_dir / f"{name}_robot_motion.npz")
            write_preview(motion, human, output_dir / f"{name}_meshcat.html")
            actions[name] = {
                "robot_motion": f"{name}_robot_motion.npz",
                "meshcat_html": f"{name}_meshcat.html",
                "frames": motion.num_frames,
            }
    report = {"robot": robot.name, "retargeter": retargeter, "tracked": False, "actions": actions}
    write_json_atomic(output_dir / "report.json", report)
    console.print(
        f"[green]retargeted[/green] {len(actions)} motion(s) to the {robot.name} at 50 fps "
        f"({RETARGETERS[retargeter]}); Meshcat: " + ", ".join(a["meshcat_html"] for a in actions.values())
    )
    console.print(
        f"tracking on the {robot.name} is not part of this version (no policy drives it yet): "
        "its motion is retargeted and shown, not verified"
    )
    return report


def run_pipeline(
    input_path: str | Path,
    output_dir: str | Path,
    *,
    policy: str | Path | None = None,
    simulators: tuple[str, ...] = ("drake",),
    kind: str | None = None,
    fov_deg: float | None = None,
    retargeter: str | None = None,
    console: Console | None = None,
    gate: Gate | None = None,
    robot: RobotSpec = G1,
) -> dict:
    """Video / image / BVH / C3D / npz -> verified report in output_dir (another robot than the G1: retargeted and
    shown, `retarget_and_show`; a `policy` given for it must be that robot's)."""
    from vpa_drake.pose.readers import motion_kind, read_motion

    console = console or Console()
    input_path, output_dir = Path(input_path), Path(output_dir)
    retargeter = retargeter or default_retargeter(robot)
    if robot is G1:
        policy = resolve_policy(policy)
    elif policy is not None:
        from vpa_drake.rl.export import load_policy

        load_policy(resolve_policy(policy), robot=robot)  # a G1 policy is refused here, saying so
    if not input_path.exists():
        raise InputError(f"input not found: {input_path}")
    options = {"fov_deg": fov_deg} if fov_deg is not None and motion_kind(input_path, kind) == "video" else {}
    console.rule(f"vpa run {input_path.name}")
    console.print("[bold]1/3 pose[/bold]: human motion from the input")
    human = read_motion(input_path, kind=kind, **options)
    check_simulated_clip(human.duration_s, human.num_frames, str(input_path))
    name = safe_name(input_path.stem)
    human.save(output_dir / f"{name}_human_motion.npz")
    console.print(f"[green]pose[/green] {human.num_frames} frames at {human.fps:.1f} fps ({human.duration_s:.1f} s)")
    humans = person_stretches(name, human, console)
    if robot is not G1:
        console.print(f"[bold]2/3 retarget[/bold] to the {robot.name}")
        return retarget_and_show(
            humans, output_dir, robot=robot, retargeter=retargeter, console=console, humans_saved=list(humans) == [name]
        )
    console.print("[bold]2/3 retarget[/bold] and [bold]3/3 verify[/bold] in Drake")
    report = verify_humans(
        humans,
        output_dir,
        title=input_path.name,
        policy=policy,
        simulators=simulators,
        console=console,
        humans_saved=list(humans) == [name],
        retargeter=retargeter,
        gate=gate,
    )
    console.print(verdict_line(report))
    return report


def run_demo(
    output_dir: str | Path,
    *,
    policy: str | Path | None = None,
    simulators: tuple[str, ...] = ("drake",),
    seed: int = 0,
    console: Console | None = None,
    gate: Gate | None = None,
) -> dict:
    """The eight construction actions, generated here (no shared data), retargeted and verified in Drake."""
    from vpa_drake.actions import suite

    console = console or Console()
    output_dir = Path(output_dir)
    policy = resolve_policy(policy)
    console.rule("vpa demo: the eight construction actions")
    with console.status("generating the eight actions"):
        humans = suite("eight", seed=seed, real=False)
    console.print(f"[green]generated[/green] {len(humans)} human motions")
    report = verify_humans(
        humans,
        output_dir,
        title="demo: eight construction actions",
        policy=policy,
        simulators=simulators,
        console=console,
        gate=gate,
    )
    console.print(verdict_line(report))
    s = report["summary"]
    console.print(f"[bold]{s['passed']}/{s['actions']} actions pass in Drake[/bold]")
    return report
