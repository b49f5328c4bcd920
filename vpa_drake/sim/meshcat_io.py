"""Meshcat on localhost, recorded runs, and standalone HTML recordings."""

from __future__ import annotations

import os

from pydrake.geometry import Meshcat, MeshcatParams, MeshcatVisualizer, MeshcatVisualizerParams, Role, SceneGraph
from pydrake.systems.framework import DiagramBuilder

from vpa_drake.fileio import write_text_atomic


def make_meshcat() -> Meshcat:
    """A Meshcat server that listens on localhost only."""
    return Meshcat(MeshcatParams(host="localhost"))


def AddMeshcatRecording(
    builder: DiagramBuilder, scene_graph: SceneGraph, meshcat: Meshcat, *, fps: float
) -> MeshcatVisualizer:
    """Add an illustration visualizer that records at `fps`; call `save_recording` after the run."""
    params = MeshcatVisualizerParams(role=Role.kIllustration, publish_period=1.0 / fps)
    return MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat, params)


def start_recording(visualizer: MeshcatVisualizer) -> None:
    """Record frames without streaming them live (cheaper; the HTML replays them)."""
    visualizer.StartRecording(set_transforms_while_recording=False)


def save_recording(visualizer: MeshcatVisualizer, meshcat: Meshcat, path: str | os.PathLike) -> None:
    """Publish the recording and write Meshcat's self-contained HTML (opens offline in a browser)."""
    visualizer.StopRecording()
    visualizer.PublishRecording()
    write_text_atomic(path, meshcat.StaticHtml())
