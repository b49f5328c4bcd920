"""`vpa pose INPUT -o OUT.npz`: video, images, BVH, C3D, named-joint npz or DeepMimic motion -> HumanMotion npz;
`vpa pose VIDEO VIDEO... --calibration FILE -o OUT.npz`: synchronized calibrated views, triangulated."""

from __future__ import annotations

import argparse

from vpa_drake.errors import InputError
from vpa_drake.pose.motion import HumanMotion
from vpa_drake.validation import FOV_DEG, FPS, check_output_file

# CLI flag (argparse dest) -> reader option, per input family. Flags of the other family are rejected.
MOCAP_FLAGS = {"units": "units", "up_axis": "up_axis", "skeleton": "skeleton", "fps": "fps"}
VIDEO_FLAGS = {"fov_deg": "fov_deg", "method": "method", "lifter": "lifter_path"}


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `pose` command."""
    p = subparsers.add_parser(
        "pose",
        help="human motion from video or mocap (BVH, C3D, npz, DeepMimic .txt) -> HumanMotion .npz",
        description="Convert a video, image folder, image, BVH, C3D, named-joint npz or DeepMimic motion (.txt) "
        "into the 21-joint "
        "HumanMotion format (metres, z-up, ground at z = 0). The type comes from the extension unless --kind. "
        "Several videos with --calibration are synchronized views of one recording: each joint is triangulated.",
    )
    p.add_argument("input", nargs="+", help="input file or image folder; or, with --calibration, one video per camera")
    p.add_argument(
        "--calibration",
        help="calibration of the cameras whose videos are the inputs, each named after its "
        "camera (cam01.mp4, ...): Qualisys .qca.txt or Pose2Sim / Anipose .toml",
    )
    p.add_argument("-o", "--output", required=True, help="output HumanMotion .npz")
    p.add_argument("--kind", help="input type: bvh, c3d, npz, deepmimic or video (default: from the extension)")
    mocap = p.add_argument_group("mocap options (bvh, c3d, npz, deepmimic)")
    mocap.add_argument("--units", help="source length unit: m, cm, mm, inch, cmu (default: from file or guessed)")
    mocap.add_argument("--up-axis", dest="up_axis", help="source up axis: x, y, z, -x, -y, -z (default: detected)")
    mocap.add_argument("--skeleton", help="source skeleton table in vpa_drake/pose/skeletons.py (default: detected)")
    mocap.add_argument("--fps", type=FPS, help="frame rate (default: from file, else the skeleton's default)")
    video = p.add_argument_group("video options")
    video.add_argument("--fov-deg", dest="fov_deg", type=FOV_DEG, help="camera horizontal field of view (default 60)")
    video.add_argument(
        "--method",
        help="3D method: blend (default: our lifter averaged with MediaPipe's 3D), lifted (our lifter alone) or "
        "mediapipe (baseline)",
    )
    video.add_argument(
        "--lifter",
        help="lifter checkpoint for blend and lifted, e.g. one fine-tuned by `vpa train-lifter --init "
        "--own` (default: the committed models/pose/lifter.pt)",
    )
    p.add_argument(
        "--preview",
        help="also write a preview: PNG of 3D stick figures (mocap) or overlay (video; on the last "
        "view with --calibration)",
    )
    p.add_argument("--no-progress", dest="progress", action="store_false", help="no progress bar")
    p.set_defaults(func=run_pose)


def run_pose(args: argparse.Namespace) -> int:
    """Read, write the npz (atomically), then the optional preview."""
    from vpa_drake.pose.readers import MOCAP_KINDS, motion_kind, read_motion

    inputs = (*args.input, args.calibration, args.lifter)
    check_output_file(args.output, inputs=inputs, suffixes=(".npz",))
    if args.preview:
        check_output_file(args.preview, inputs=(*inputs, args.output), suffixes=(".png", ".mp4"), what="preview")
    if args.calibration or len(args.input) > 1:
        motion = _read_views(args)
        kind = "video"
    else:
        kind = motion_kind(args.input[0], args.kind)
        flags, other = (MOCAP_FLAGS, VIDEO_FLAGS) if kind in MOCAP_KINDS else (VIDEO_FLAGS, MOCAP_FLAGS)
        wrong = [f"--{k.replace('_', '-')}" for k in other if getattr(args, k) is not None]
        if wrong:
            raise InputError(f"{args.input[0]}: {wrong} do not apply to {kind} input")
        options = {opt: getattr(args, k) for k, opt in flags.items() if getattr(args, k) is not None}
        motion = read_motion(args.input[0], kind=kind, progress=args.progress, **options)
    motion.save(args.output)
    if args.preview:
        if kind in MOCAP_KINDS:
            from vpa_drake.pose.preview import write_motion_preview

            write_motion_preview(motion, args.preview)
        else:
            from vpa_drake.pose.video import write_overlay_preview

            write_overlay_preview(args.input[-1], motion, args.preview)
    print(
        f"wrote {args.output}: {motion.num_frames} frames at {motion.fps:g} fps "
        f"({motion.duration_s:.1f} s) from {motion.source}"
    )
    return 0


def _read_views(args: argparse.Namespace) -> HumanMotion:
    """The triangulated motion of several calibrated videos (`multiview.read_views`), after checking the flags."""
    from vpa_drake.pose.multiview import read_views
    from vpa_drake.pose.readers import motion_kind

    if not args.calibration:
        raise InputError(
            f"{len(args.input)} inputs: several inputs are the views of one recording and need --calibration FILE"
        )
    wrong = [f"--{k.replace('_', '-')}" for k in ("kind", *MOCAP_FLAGS, *VIDEO_FLAGS) if getattr(args, k) is not None]
    if wrong:
        raise InputError(f"{wrong} do not apply to calibrated views (each joint is triangulated)")
    for path in args.input:
        if motion_kind(path) != "video":
            raise InputError(f"{path}: is {motion_kind(path)} input; only videos are views of a calibration")
    return read_views(args.input, args.calibration, progress=args.progress)
