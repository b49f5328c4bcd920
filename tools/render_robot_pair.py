"""Render one frame of an action on two robots side by side, each beside the human skeleton it follows (a PNG).

The README's G1 / H1 picture (the paper's Fig. 13 pairing): both robots retargeted by Drake IK from the same human
motion, drawn by MuJoCo's offscreen renderer (needs EGL: `MUJOCO_GL=egl`).

    MUJOCO_GL=egl python tools/render_robot_pair.py wood_panel_carry docs/h1_g1_wood_panel_carry.png
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import mujoco
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from vpa_drake.actions import make_action  # noqa: E402
from vpa_drake.paths import models_dir  # noqa: E402
from vpa_drake.pose.motion import HUMAN_BONES, JOINT_INDEX  # noqa: E402
from vpa_drake.retarget.ik import IKConfig, IKRetargeter  # noqa: E402
from vpa_drake.robots import get_robot  # noqa: E402

SKELETON_OFFSET = np.array([0.0, 0.9, 0.0])  # the human is drawn this far to the robot's left (m)


def _add_capsule(scene: mujoco.MjvScene, a: np.ndarray, b: np.ndarray, radius: float, rgba) -> None:
    """One capsule from a to b into the scene's extra geoms."""
    if scene.ngeom >= scene.maxgeom:
        return
    geom = scene.geoms[scene.ngeom]
    mujoco.mjv_initGeom(
        geom, mujoco.mjtGeom.mjGEOM_CAPSULE, np.zeros(3), np.zeros(3), np.zeros(9), np.asarray(rgba, dtype=np.float32)
    )
    mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_CAPSULE, radius, a, b)
    scene.ngeom += 1


def render(robot_name: str, qpos: np.ndarray, human: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """(H, W, 3) uint8: the robot at `qpos` on the floor, the human joints (21, 3; m, world) beside it."""
    spec = get_robot(robot_name)
    model = mujoco.MjModel.from_xml_path(str(models_dir() / spec.scene_file))
    model.vis.global_.offwidth, model.vis.global_.offheight = size
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    camera = mujoco.MjvCamera()
    camera.lookat[:] = qpos[:3] + SKELETON_OFFSET / 2 + [0.0, 0.0, -0.15]
    camera.distance, camera.azimuth, camera.elevation = 3.4, 160.0, -12.0
    with mujoco.Renderer(model, size[1], size[0]) as renderer:
        renderer.update_scene(data, camera)
        for parent, child in HUMAN_BONES:
            _add_capsule(
                renderer.scene,
                human[JOINT_INDEX[parent]] + SKELETON_OFFSET,
                human[JOINT_INDEX[child]] + SKELETON_OFFSET,
                0.02,
                (0.95, 0.55, 0.1, 1.0),
            )
        return renderer.render()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("action", help="an action of vpa_drake.actions (e.g. wood_panel_carry)")
    parser.add_argument("output", type=Path, help="PNG to write")
    parser.add_argument("--robots", default="h1,g1", help="two robots, left and right in the picture")
    parser.add_argument("--time", type=float, default=None, help="the frame's time (s); default mid-clip")
    args = parser.parse_args(argv)
    import matplotlib.image

    human = make_action(args.action, seed=0, real=False)
    t = human.duration_s / 2 if args.time is None else args.time
    images = []
    for name in args.robots.split(","):
        spec = get_robot(name)
        motion, _ = IKRetargeter(IKConfig(fps=50.0), spec).retarget(human)
        frame = min(int(round(t * motion.fps)), motion.num_frames - 1)
        joints = human.joints[min(int(round(t * human.fps)), human.num_frames - 1)]
        joints = joints + np.append(motion.qpos[frame, :2] - joints[JOINT_INDEX["hips"], :2], 0.0)  # over the root
        images.append(render(name, motion.qpos[frame], joints, (640, 560)))
    matplotlib.image.imsave(args.output, np.concatenate(images, axis=1))
    print(f"wrote {args.output}: {args.action} at {t:.2f} s on the {' and the '.join(args.robots.split(','))}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
