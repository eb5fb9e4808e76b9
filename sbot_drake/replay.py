"""A self-contained HTML replay of one trial (Meshcat's StaticHtml: opens offline).

The MeshcatVisualizer in the trial's diagram records the bodies' poses (20 frames per
second); on top of that, every control step (0.1 s), `write_replay` animates what the SDF
visuals cannot show, as objects hung under each turret's frame in the visualizer's scene
tree, so they move with the turret exactly:

    /drake/visualizer/sbot{i}/turret/led_red, led_green, led_blue
        the LED ring, one cylinder per colour over the model's grey ring, the lit one
        visible ("visible" property keyframes; OFF shows the grey ring)
    /drake/visualizer/sbot{i}/turret/speaker
        a purple ball on top of the camera mast while the loudspeaker is on
    /drake/visualizer/sbot{i}/turret/connection
        a yellow bar, above the bodies, from the turret's centre to the centre of the body
        its gripper holds, shown while the gripper status is CONNECTED

Temperature zones are tinted floor patches (/drake/temperature_zones/zone{k}), the transport
arena's target zone a pale yellow disc (/drake/temperature_zones/target), and a legend
with the trial's seed, status and gripper events is written into the page.
"""
from __future__ import annotations

import html
import logging
import math
from pathlib import Path

import numpy as np
from pydrake.geometry import Box, Cylinder, Meshcat, Rgba, Sphere
from pydrake.math import RigidTransform, RollPitchYaw

from sbot_drake import params
from sbot_drake.actuators.gripper import GripperStatus
from sbot_drake.scenario import Scenario
from sbot_drake.scene import Colour
from sbot_drake.trial import TrialRecord, TrialRunner

VISUALIZER_ROOT = "/drake/visualizer"  # MeshcatVisualizerParams' default prefix
LED_COLOURS = {
    Colour.RED: Rgba(1.0, 0.1, 0.1, 1.0),
    Colour.GREEN: Rgba(0.1, 0.85, 0.2, 1.0),
    Colour.BLUE: Rgba(0.15, 0.35, 1.0, 1.0),
}
CONNECTION_RGBA = Rgba(1.0, 0.85, 0.0, 1.0)
SPEAKER_RGBA = Rgba(0.6, 0.2, 0.8, 0.9)
CONNECTION_HEIGHT = max(params.SBOT_HEIGHT, params.PREY_HEIGHT) + 0.01  # m, above every body
CONNECTION_WIDTH = 0.012  # m
SPEAKER_HEIGHT = params.SBOT_HEIGHT + 0.095  # m: just above the camera mast's top
ZONES_ROOT = "/drake/temperature_zones"
TARGET_RGBA = Rgba(1.0, 0.93, 0.55, 1.0)  # the transport arena's target zone
ZONE_RGBA = {0: Rgba(0.72, 0.82, 1.0, 1.0), 1: Rgba(1.0, 0.84, 0.68, 1.0)}  # low, high: opaque tints


def led_path(robot: int, colour: Colour) -> str:
    return f"{VISUALIZER_ROOT}/sbot{robot}/turret/led_{colour.name.lower()}"


def speaker_path(robot: int) -> str:
    return f"{VISUALIZER_ROOT}/sbot{robot}/turret/speaker"


def connection_path(robot: int) -> str:
    return f"{VISUALIZER_ROOT}/sbot{robot}/turret/connection"


class _Annotations:
    """The per-control-step animation of LEDs, loudspeakers and connections."""

    def __init__(self, meshcat: Meshcat):
        self.meshcat = meshcat
        self._shown: dict[str, bool] = {}  # path -> visibility last written

    def _show(self, path: str, visible: bool, t: float) -> None:
        if self._shown.get(path) != visible:
            self.meshcat.SetProperty(path, "visible", visible, t)
            self._shown[path] = visible

    def add_objects(self, num_robots: int) -> None:
        """Create the objects, hidden; called once the visualizer has (re)built its tree."""
        for i in range(num_robots):
            turret = f"{VISUALIZER_ROOT}/sbot{i}/turret"
            if not self.meshcat.HasPath(turret):
                raise RuntimeError(f"the visualizer has no frame {turret}; replay.py expects the default prefix")
            paths = []
            for colour, rgba in LED_COLOURS.items():
                path = led_path(i, colour)
                # A little wider and taller than the model's grey ring, so it covers it.
                self.meshcat.SetObject(path, Cylinder(0.83 * params.SBOT_RADIUS, 0.014), rgba)
                self.meshcat.SetTransform(path, RigidTransform([0, 0, params.LED_RING_HEIGHT]))
                paths.append(path)
            self.meshcat.SetObject(speaker_path(i), Sphere(0.015), SPEAKER_RGBA)
            self.meshcat.SetTransform(speaker_path(i), RigidTransform([0, 0, SPEAKER_HEIGHT]))
            # A unit-long bar along x; each step scales it to the gripped body's distance.
            self.meshcat.SetObject(connection_path(i), Box(1.0, CONNECTION_WIDTH, CONNECTION_WIDTH), CONNECTION_RGBA)
            for path in paths + [speaker_path(i), connection_path(i)]:
                self.meshcat.SetProperty(path, "visible", False)

    def record_step(self, runner: TrialRunner, step: int) -> None:
        """`TrialRunner.run`'s on_step: key this step's LEDs, speakers and connections."""
        if step == 0:
            self._shown.clear()
            self.add_objects(runner.world.num_robots)
        t = round(step * params.CONTROL_PERIOD, 9)  # the control instant, for the keyframes
        scene = runner.scene()
        statuses = runner.gripper.statuses(runner.context)
        centres, _, _ = scene.circles()
        for i in range(scene.num_robots):
            for colour in LED_COLOURS:
                self._show(led_path(i, colour), int(scene.led[i]) == colour, t)
            self._show(speaker_path(i), bool(scene.speaker[i]), t)
            status, target = int(statuses[i, 0]), int(statuses[i, 1])
            connected = status == GripperStatus.CONNECTED
            if connected:
                # The gripped body's centre in this turret's frame T (constant while welded).
                yaw = scene.turret_yaw[i]
                R_TW = np.array([[math.cos(yaw), math.sin(yaw)], [-math.sin(yaw), math.cos(yaw)]])
                p_TB = R_TW @ (centres[target] - scene.robot_xy[i])  # from p_TB_W, in the plane
                length = float(np.linalg.norm(p_TB))
                X_TC = RigidTransform(
                    RollPitchYaw(0, 0, math.atan2(p_TB[1], p_TB[0])), [p_TB[0] / 2, p_TB[1] / 2, CONNECTION_HEIGHT]
                )
                self.meshcat.SetTransform(connection_path(i), X_TC, t)
                self.meshcat.SetProperty(connection_path(i), "scale", [length, 1.0, 1.0], t)
            self._show(connection_path(i), connected, t)


def _add_zones(meshcat: Meshcat, scenario: Scenario) -> None:
    """Temperature zones as tinted floor patches: blue low (0), orange high (1); the
    transport arena's target zone as a yellow disc around the beacon."""
    arena = scenario.arena_model()
    if "target_xy" in arena.extra:
        x, y = arena.extra["target_xy"]
        meshcat.SetObject(f"{ZONES_ROOT}/target", Cylinder(arena.extra["target_radius"], 0.002), TARGET_RGBA)
        meshcat.SetTransform(f"{ZONES_ROOT}/target", RigidTransform([x, y, 0.001]))
    for k, zone in enumerate(arena.zones):
        path = f"{ZONES_ROOT}/zone{k}"
        size = (zone.x_max - zone.x_min, zone.y_max - zone.y_min, 0.002)
        meshcat.SetObject(path, Box(*size), ZONE_RGBA[zone.temperature])
        meshcat.SetTransform(path, RigidTransform([(zone.x_min + zone.x_max) / 2, (zone.y_min + zone.y_max) / 2, 0.001]))


def _aim_camera(meshcat: Meshcat, trial: TrialRecord) -> None:
    """Look down at 45 deg from the south-west on the region the bodies move through."""
    xy = trial.poses[:, :, :2].reshape(-1, 2)
    if trial.prey is not None:
        xy = np.vstack([xy, trial.prey[:, :2]])
    low, high = xy.min(axis=0), xy.max(axis=0)
    cx, cy = (low + high) / 2
    distance = max(1.0, 0.9 * float(np.linalg.norm(high - low)))  # m
    meshcat.SetCameraPose([cx - 0.5 * distance, cy - 0.5 * distance, 0.7 * distance], [cx, cy, 0.0])


def _legend(scenario: Scenario, record: TrialRecord, title: str) -> str:
    n = record.num_robots
    events = "".join(
        f"<li>{t:.1f} s: sbot{i} {kind}" + ("" if target < 0 else f" {'prey' if target == n else f'sbot{target}'}") + "</li>"
        for t, i, kind, target in record.events
    )
    status = record.status if record.ok else f"{record.status}: {record.failure}"
    return (
        '<div id="sbot-drake-legend" style="position:fixed;top:8px;left:8px;max-height:90vh;overflow:auto;'
        'background:rgba(255,255,255,0.85);font:12px sans-serif;padding:6px 10px;border-radius:4px">'
        f"<b>{html.escape(title)}</b><br/>profile {scenario.profile}, {n} s-bots, seed {record.seed}, "
        f"{record.times[-1]:.1f} s simulated, {html.escape(status)}<br/>"
        "LED ring: red / green / blue (grey: off); purple ball: loudspeaker on; "
        "yellow bar: gripper connected to the body it points at; tinted floor: low (blue) or high (orange) "
        "temperature zone; pale yellow disc: target zone"
        f"<ul style='margin:4px 0;padding-left:16px'>{events}</ul></div>"
    )


def write_replay(
    scenario: Scenario,
    html_path: str | Path,
    seed: int | None = None,
    duration: float | None = None,
    record: tuple[str, ...] = (),
    title: str = "sbot-drake replay",
    progress=None,
    stop=None,
) -> TrialRecord:
    """Run one trial of `scenario` (seed and duration in s default to the scenario's) with a
    Meshcat recording and write it to `html_path` as one offline HTML file. Returns the
    trial's record (with the sensor outputs named in `record`), so a caller can save it too.
    `progress(t, duration)` and `stop(runner, step)` are passed on to `TrialRunner.run`."""
    drake_log = logging.getLogger("drake")
    level = drake_log.level
    drake_log.setLevel(logging.WARNING)  # the local server's "listening at" notice
    try:
        meshcat = Meshcat()
    finally:
        drake_log.setLevel(level)
    runner = TrialRunner(scenario, record=record, meshcat=meshcat)
    visualizer = runner.simulation.meshcat_visualizer
    annotations = _Annotations(meshcat)
    visualizer.StartRecording(set_transforms_while_recording=False)
    trial = runner.run(seed=seed, duration=duration, on_step=annotations.record_step, progress=progress, stop=stop)
    visualizer.StopRecording()
    visualizer.PublishRecording()
    _add_zones(meshcat, scenario)
    _aim_camera(meshcat, trial)
    page = meshcat.StaticHtml().replace("</body>", _legend(scenario, trial, title) + "\n</body>", 1)
    path = Path(html_path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(page)
    return trial
