"""The omnidirectional camera: which coloured rings and light beacons an s-bot sees, and where.

The camera sits on the turret's axis (the robot's centre) and sees all around. It reports
one `Detection` per visible body:

- coloured rings (any colour but OFF) of the other s-bots and of the prey, up to
  `max_range` (`params.CAMERA_RANGE`), the range measured centre to centre;
- light beacons (`scene.lights`) at any range (a bright bulb is seen across the arena).

Occlusion: nearer round bodies of ANY colour (an s-bot with its LEDs off still hides what
is behind it) and walls hide farther rings. A light beacon is hidden by walls only: the
bulb stands higher (BEACON_HEIGHT 0.30 m) than the s-bots and the prey (0.10 and 0.12 m),
so the camera sees it over them [choice] (Sec. 4.2.2: the transport module steers by the
beacon while s-bots and the prey crowd around it). A ring is split into `CAMERA_OCCLUSION_RAYS`
slices of equal width as seen from the camera and one ray is cast through the middle of
each slice (perpendicular offsets (2k + 1)/n - 1 of the radius); the ring is visible if at
least one ray reaches it before any other body or wall. A light is a point: one ray.

Noise (when on): one uniform draw per robot and control step for range and one for bearing,
shared by all its detections (so the list's length and order do not depend on the noise):
range += NOISE_FRACTION * max_range * u_r (m), bearing += NOISE_FRACTION * pi * u_b (rad).
Visibility and the range limit are decided on the true geometry.

Bearings are in the turret frame (the camera's heading is the turret yaw), wrapped to
(-pi, pi], positive to the left (counter-clockwise).

All robots' views are computed together, once per scene, by the compiled kernel
(kernels/vision.camera; `detect_all`, kept in `Scene.memo`); `detect` and each robot's
`Camera` system take one robot's list.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import BasicVector, Context

from sbot_drake.kernels import vision
from sbot_drake.params import CAMERA_RANGE
from sbot_drake.scene import Colour, Scene
from sbot_drake.sensors.scene_sensor import SceneSensor, robot_indices


@dataclass(frozen=True)
class Detection:
    """One body seen by the camera.

    Attributes:
        range: distance from the camera to the body's centre (m).
        bearing: direction of the body's centre in the turret frame (rad, (-pi, pi], + left).
        colour: colour of the ring, or `Colour.LIGHT` for a beacon.
        index: row in `Scene.circles()` (robot index, N for the prey), or -1 - k for light k.
    """

    range: float
    bearing: float
    colour: Colour
    index: int


_COLOURS = {int(colour): colour for colour in Colour}


def detect(scene: Scene, i: int, max_range: float = CAMERA_RANGE) -> list[Detection]:
    """What robot `i`'s camera sees in `scene`, nearest first (see module docstring).

    Every robot's view is computed at once by the first call on a scene (`detect_all`,
    memoised in the scene); later calls take their robot's list.
    """
    return list(scene.memo(("camera", max_range), lambda: detect_all(scene, max_range))[i])


def detection_arrays(scene: Scene, max_range: float = CAMERA_RANGE, robots: np.ndarray | None = None):
    """The views of `robots` (indices; default all) as arrays, from the compiled kernel
    (kernels/vision.camera): ranges (m), bearings (rad), codes (`Colour`), indices
    (n, K + L) and counts (n,); row r's first counts[r] columns hold its detections,
    nearest first."""
    robots = robot_indices(scene, robots)
    centres, radii, colours = scene.circles()
    light_xy = np.array([light.xy for light in scene.lights], dtype=float).reshape(-1, 2)
    n, width = len(robots), len(centres) + len(light_xy)
    ranges, bearings = np.zeros((n, width)), np.zeros((n, width))
    codes, indices = np.zeros((n, width), dtype=np.int64), np.zeros((n, width), dtype=np.int64)
    counts = np.zeros(n, dtype=np.int64)
    vision.camera(
        np.ascontiguousarray(scene.robot_xy[robots], dtype=float),
        np.ascontiguousarray(scene.turret_yaw[robots], dtype=float),
        robots.astype(np.int64), np.ascontiguousarray(centres, dtype=float), np.asarray(radii, dtype=float),
        np.asarray(colours, dtype=np.int64), light_xy, np.ascontiguousarray(scene.walls, dtype=float).reshape(-1, 4),
        float(max_range), np.ascontiguousarray(scene.noise_block("camera_range")[robots, 0]),
        np.ascontiguousarray(scene.noise_block("camera_bearing")[robots, 0]),
        ranges, bearings, codes, indices, counts,
    )
    return ranges, bearings, codes, indices, counts


def detect_all(
    scene: Scene, max_range: float = CAMERA_RANGE, robots: np.ndarray | None = None
) -> list[list[Detection]]:
    """What the cameras of `robots` (indices; default all) see: one list per robot, nearest
    first (`detection_arrays` as `Detection` lists). `detect_all(scene, r, [i])[0]` equals
    `detect(scene, i, r)`: the same computation with one observer."""
    ranges, bearings, codes, indices, counts = detection_arrays(scene, max_range, robots)
    return [
        [Detection(r, b, _COLOURS[c], k) for r, b, c, k in zip(
            ranges[row, :n].tolist(), bearings[row, :n].tolist(), codes[row, :n].tolist(), indices[row, :n].tolist())]
        for row, n in enumerate(counts.tolist())
    ]


_NEAREST_COLOURS = (Colour.RED, Colour.BLUE, Colour.LIGHT)


def nearest(detections: list[Detection]) -> np.ndarray:
    """[range, bearing] of the nearest RED, BLUE and LIGHT detection (6 values, m and rad).

    A colour that is not seen gives range -1 and bearing 0. `detections` must be sorted by
    range, as `detect` returns them.
    """
    values = np.tile([-1.0, 0.0], len(_NEAREST_COLOURS))
    for slot, colour in enumerate(_NEAREST_COLOURS):
        first = next((d for d in detections if d.colour == colour), None)
        if first is not None:
            values[2 * slot : 2 * slot + 2] = first.range, first.bearing
    return values


class Camera(SceneSensor):
    """Camera of s-bot `robot_index`.

    Input "scene" (abstract `Scene`). Outputs "detections" (abstract list of `Detection`,
    nearest first) and "nearest" (6: range m and bearing rad of the nearest red, blue and
    light detection; -1 and 0 when absent), for logging.
    """

    def __init__(self, robot_index: int, max_range: float = CAMERA_RANGE):
        super().__init__(robot_index, "camera")
        self._detections_port = self.DeclareSceneAbstractOutput(
            "detections", [], lambda scene, i: detect(scene, i, max_range)
        )
        self.DeclareVectorOutputPort(
            "nearest", 2 * len(_NEAREST_COLOURS), self._CalcNearest,
            prerequisites_of_calc={self._scene_ticket},
        )

    def _CalcNearest(self, context: Context, output: BasicVector):
        output.SetFromVector(nearest(self._detections_port.Eval(context)))
