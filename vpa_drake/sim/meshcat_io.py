"""Meshcat on localhost, recorded runs, and standalone HTML recordings."""

from __future__ import annotations

import functools
import os

from pydrake.geometry import Meshcat, MeshcatParams, MeshcatVisualizer, MeshcatVisualizerParams, Role, SceneGraph
from pydrake.systems.framework import DiagramBuilder

from vpa_drake.fileio import write_text_atomic

# Default view: three-quarter front view of a standing G1 from 3 m.
CAMERA_POSITION = (2.2, -2.2, 1.4)
CAMERA_TARGET = (0.0, 0.0, 0.7)
# Headless Chromium: seconds before a render counts as hung, and how many tries.
RENDER_TIMEOUT_S = 60
RENDER_ATTEMPTS = 2


@functools.cache
def _server() -> Meshcat:
    return Meshcat(MeshcatParams(host="localhost"))


def make_meshcat() -> Meshcat:
    """The process's Meshcat server (localhost only), emptied and looking at the robot.

    One server per process, reused: `vpa verify` records many runs one after another, and a fresh server per
    run would open a port and a thread each time. Each recording starts from an empty scene.
    """
    meshcat = _server()
    meshcat.Delete()  # everything under /drake: the robot, the human skeleton, markers
    meshcat.DeleteRecording()
    meshcat.DeleteAddedControls()
    meshcat.SetCameraPose(CAMERA_POSITION, CAMERA_TARGET)
    return meshcat


def AddMeshcatRecording(
    builder: DiagramBuilder, scene_graph: SceneGraph, meshcat: Meshcat, *, fps: float
) -> MeshcatVisualizer:
    """Add an illustration visualizer that records at `fps`; call `save_recording` after the run."""
    params = MeshcatVisualizerParams(role=Role.kIllustration, publish_period=1.0 / fps)
    return MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat, params)


def AddScenarioRecording(builder: DiagramBuilder, scene_graph: SceneGraph, *, record: bool, fps: float):
    """(visualizer, meshcat) recording the run when `record`, else (None, None)."""
    if not record:
        return None, None
    meshcat = make_meshcat()
    return AddMeshcatRecording(builder, scene_graph, meshcat, fps=fps), meshcat


def start_recording(visualizer: MeshcatVisualizer) -> None:
    """Record frames without streaming them live (cheaper; the HTML replays them)."""
    visualizer.StartRecording(set_transforms_while_recording=False)


def save_recording(visualizer: MeshcatVisualizer, meshcat: Meshcat, path: str | os.PathLike) -> None:
    """Publish the recording and write Meshcat's self-contained HTML (opens offline in a browser)."""
    visualizer.StopRecording()
    visualizer.PublishRecording()
    write_text_atomic(path, meshcat.StaticHtml())


def screenshot_html(
    html: str | os.PathLike, png: str | os.PathLike, *, size: tuple[int, int] = (900, 700), after_ms: int = 8000
) -> None:
    """Render a saved Meshcat HTML to PNG with headless Chromium (Debian's `chromium`; software GL).

    `after_ms` of page time pass first: the recording plays meanwhile, so a shorter wait shows an earlier frame.
    Without `--run-all-compositor-stages-before-draw` Chromium's virtual-time budget hung on about one render in
    three here (measured); with it 20 of 20 finished in 3-13 s. A hung render is killed and tried once more.
    """
    import shutil
    import subprocess
    import tempfile
    from pathlib import Path

    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser is None:
        raise RuntimeError("screenshot_html needs Debian's chromium (apt-get install chromium)")
    for attempt in range(RENDER_ATTEMPTS):
        with tempfile.TemporaryDirectory() as profile:
            command = [
                browser,
                "--headless",
                "--no-sandbox",
                "--use-gl=swiftshader",
                "--enable-unsafe-swiftshader",
                "--disable-background-networking",
                "--disable-component-update",
                "--no-first-run",
                "--run-all-compositor-stages-before-draw",
                f"--user-data-dir={profile}",
                f"--window-size={size[0]},{size[1]}",
                f"--virtual-time-budget={after_ms}",
                f"--screenshot={Path(png).resolve()}",
                Path(html).resolve().as_uri(),
            ]
            try:
                subprocess.run(command, check=True, capture_output=True, timeout=RENDER_TIMEOUT_S)
                return
            except subprocess.TimeoutExpired:
                if attempt == RENDER_ATTEMPTS - 1:
                    raise RuntimeError(
                        f"chromium did not render {html} in {RENDER_ATTEMPTS} tries of {RENDER_TIMEOUT_S} s"
                    ) from None
