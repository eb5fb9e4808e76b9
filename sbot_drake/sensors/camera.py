"""The omnidirectional camera: which coloured rings and light beacons an s-bot sees, and where.

The camera sits on the turret's axis (the robot's centre) and sees all around. It reports
one `Detection` per visible body:

- coloured rings (any colour but OFF) of the other s-bots and of the prey, up to
  `max_range` (`params.CAMERA_RANGE`), the range measured centre to centre;
- light beacons (`scene.lights`) at any range (a bright bulb is seen across the arena).

Occlusion: nearer round bodies of ANY colour (an s-bot with its LEDs off still hides what
is behind it) and walls hide farther ones. A ring is split into `CAMERA_OCCLUSION_RAYS`
slices of equal width as seen from the camera and one ray is cast through the middle of
each slice (perpendicular offsets (2k + 1)/n - 1 of the radius); the ring is visible if at
least one ray reaches it before any other body or wall. A light is a point: one ray.

Noise (when on): one uniform draw per robot and control step for range and one for bearing,
shared by all its detections (so the list's length and order do not depend on the noise):
range += NOISE_FRACTION * max_range * u_r (m), bearing += NOISE_FRACTION * pi * u_b (rad).
Visibility and the range limit are decided on the true geometry.

Bearings are in the turret frame (the camera's heading is the turret yaw), wrapped to
(-pi, pi], positive to the left (counter-clockwise).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import BasicVector, Context

from sbot_drake.params import CAMERA_OCCLUSION_RAYS, CAMERA_RANGE, NOISE_FRACTION
from sbot_drake.scene import Colour, Scene
from sbot_drake.sensors.base import SceneSensor
from sbot_drake.sensors.geometry import (
    first_circle_hit,
    first_segment_hit,
    unit_vectors,
    wrap_angle,
)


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


# Perpendicular offsets, as fractions of the target's radius, of the rays through the middle
# of each of the CAMERA_OCCLUSION_RAYS equal-width slices of a ring's silhouette.
_SLICE_OFFSETS = (2 * np.arange(CAMERA_OCCLUSION_RAYS) + 1) / CAMERA_OCCLUSION_RAYS - 1


def detect(scene: Scene, i: int, max_range: float = CAMERA_RANGE) -> list[Detection]:
    """What robot `i`'s camera sees in `scene`, nearest first (see module docstring)."""
    centres, radii, colours = scene.circles()
    others = np.flatnonzero(np.arange(len(centres)) != i)  # the camera does not see its body
    centres, radii, colours = centres[others], radii[others], colours[others]
    origin = scene.robot_xy[i]
    offsets = centres - origin
    distances = np.hypot(offsets[:, 0], offsets[:, 1])
    directions = np.arctan2(offsets[:, 1], offsets[:, 0])
    targets = np.flatnonzero((colours != Colour.OFF) & (distances <= max_range))

    light_xy = np.array([light.xy for light in scene.lights], dtype=float).reshape(-1, 2)
    light_offsets = light_xy - origin
    light_distances = np.hypot(light_offsets[:, 0], light_offsets[:, 1])
    light_directions = np.arctan2(light_offsets[:, 1], light_offsets[:, 0])

    # CAMERA_OCCLUSION_RAYS rays through the slices of each ring target, then one per light.
    apparent = np.minimum(radii[targets] / distances[targets], 1.0)  # sin(angular half-width)
    slice_angles = directions[targets, None] + np.arcsin(_SLICE_OFFSETS * apparent[:, None])
    ray_directions = unit_vectors(np.concatenate([slice_angles.ravel(), light_directions]))
    body_distance, body_index = first_circle_hit(origin, ray_directions, centres, radii)
    wall_distance = first_segment_hit(origin, ray_directions, scene.walls)

    rings = slice(0, slice_angles.size)
    lights = slice(slice_angles.size, None)
    ring_ray_clear = (body_index[rings] == np.repeat(targets, CAMERA_OCCLUSION_RAYS)) & (
        body_distance[rings] < wall_distance[rings]
    )
    seen = targets[ring_ray_clear.reshape(-1, CAMERA_OCCLUSION_RAYS).any(axis=1)]
    seen_lights = np.flatnonzero(
        (body_distance[lights] > light_distances) & (wall_distance[lights] > light_distances)
    )

    ranges = np.concatenate([distances[seen], light_distances[seen_lights]])
    bearings = np.concatenate([directions[seen], light_directions[seen_lights]])
    ranges += NOISE_FRACTION * max_range * scene.noise_for(i, "camera_range")[0]
    bearings = wrap_angle(
        bearings - scene.turret_yaw[i]
        + NOISE_FRACTION * np.pi * scene.noise_for(i, "camera_bearing")[0]
    )
    found = [(Colour(c), k) for c, k in zip(colours[seen].tolist(), others[seen].tolist())]
    found += [(Colour.LIGHT, -1 - k) for k in seen_lights.tolist()]
    return sorted(
        (Detection(r, b, c, k) for r, b, (c, k) in zip(ranges.tolist(), bearings.tolist(), found)),
        key=lambda d: d.range,
    )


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
