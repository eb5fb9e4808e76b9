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

All robots' views are computed together, once per scene (`detect_all`, kept in
`Scene.memo`); `detect` and each robot's `Camera` system take one robot's list.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import BasicVector, Context

from sbot_drake.params import CAMERA_OCCLUSION_RAYS, CAMERA_RANGE, NOISE_FRACTION
from sbot_drake.scene import Colour, Scene
from sbot_drake.sensors.scene_sensor import SceneSensor, robot_indices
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
_COLOURS = {int(colour): colour for colour in Colour}
# Slack of the prefilter that picks, per sight line, the bodies its rays are cast against:
# far above the rounding of the exact ray test, far below any body's size.
_ANGLE_MARGIN = 1e-7  # rad
_DISTANCE_MARGIN = 1e-9  # m


def detect(scene: Scene, i: int, max_range: float = CAMERA_RANGE) -> list[Detection]:
    """What robot `i`'s camera sees in `scene`, nearest first (see module docstring).

    Every robot's view is computed at once by the first call on a scene (`detect_all`,
    memoised in the scene); later calls take their robot's list.
    """
    return list(scene.memo(("camera", max_range), lambda: detect_all(scene, max_range))[i])


def detect_all(
    scene: Scene, max_range: float = CAMERA_RANGE, robots: np.ndarray | None = None
) -> list[list[Detection]]:
    """What the cameras of `robots` (indices; default all) see: one list per robot, nearest first.

    All observers in one pass: every sight line (from an observer to a lit ring in range or
    to a light) gets CAMERA_OCCLUSION_RAYS rays (a light's all along its one direction), and
    all rays are cast together. A ray is tested only against the bodies that could hide its
    target or reach the ray first: those whose silhouette, seen by the observer, overlaps
    the target's and whose nearest point is no farther than the target's centre, and any
    body the observer is inside. Any other body is entered, if at all, beyond the target,
    so leaving it out changes nothing. `detect_all(scene, r, [i])[0]` equals
    `detect(scene, i, r)`: the same computation with one observer.
    """
    robots = robot_indices(scene, robots)
    centres, radii, colours = scene.circles()
    num_circles = len(centres)
    light_xy = np.array([light.xy for light in scene.lights], dtype=float).reshape(-1, 2)

    # Sight lines from every observer (rows) to every body, then to every light (columns).
    origins = scene.robot_xy[robots]  # (n, 2)
    offsets = np.vstack([centres, light_xy])[None, :, :] - origins[:, None, :]  # (n, K + L, 2)
    distances = np.hypot(offsets[..., 0], offsets[..., 1])
    directions = np.arctan2(offsets[..., 1], offsets[..., 0])
    apparent = np.zeros_like(distances)  # sin(angular half-width); a light is a point
    body_distances = distances[:, :num_circles]
    # An observer on a body's centre (its own, or one it is inside) sees it all around: 1.
    apparent[:, :num_circles] = np.minimum(
        np.divide(radii, body_distances, out=np.ones_like(body_distances), where=body_distances > 0.0), 1.0
    )
    half_width = np.arcsin(apparent)
    own = np.arange(num_circles) == robots[:, None]  # the camera does not see its body
    sights = np.ones(distances.shape, dtype=bool)  # every light, and the lit rings in range
    sights[:, :num_circles] = (colours != Colour.OFF) & (body_distances <= max_range) & ~own
    row, target = np.nonzero(sights)  # (P,) observer's row and sight line's column
    target_distance = distances[row, target][:, None]
    target_direction = directions[row, target][:, None]
    is_light = target >= num_circles

    # The bodies each sight line's rays are tested against (see the docstring): (P, K).
    nearest_point = (body_distances - radii)[row]  # m; <= 0 inside the body
    across = np.abs(directions[row, :num_circles] - target_direction)  # in [0, 2 pi)
    across = np.minimum(across, 2 * np.pi - across)  # angle between body and target (rad)
    candidate = ~own[row] & (
        (across <= half_width[row, target][:, None] + half_width[row, :num_circles] + _ANGLE_MARGIN)
        & (nearest_point <= target_distance + _DISTANCE_MARGIN)
        | (nearest_point <= _DISTANCE_MARGIN)
    )
    sight, body = np.nonzero(candidate)

    # Rays laid out (CAMERA_OCCLUSION_RAYS, P): ray s * P + p is slice s of sight line p.
    num_sights = len(target)
    slice_angles = target_direction.T + np.arcsin(_SLICE_OFFSETS[:, None] * apparent[row, target])
    ray_directions = unit_vectors(slice_angles).reshape(-1, 2)
    ray_origins = np.tile(origins[row], (CAMERA_OCCLUSION_RAYS, 1))
    ray = (np.arange(CAMERA_OCCLUSION_RAYS)[:, None] * num_sights + sight).ravel()
    body_distance, body_index = first_circle_hit(
        ray_origins, ray_directions, centres, radii, ray, np.tile(body, CAMERA_OCCLUSION_RAYS)
    )
    wall_distance = first_segment_hit(ray_origins, ray_directions, scene.walls)
    body_distance, body_index, wall_distance = (
        a.reshape(CAMERA_OCCLUSION_RAYS, num_sights) for a in (body_distance, body_index, wall_distance)
    )
    ring_ray_clear = (body_index == target) & (body_distance < wall_distance)
    # A light is hidden by walls only (it stands above the bodies); a light on a wall's face
    # is not hidden by that face (rounding must not decide it).
    light_ray_clear = wall_distance > target_distance.T - 1e-6
    seen = np.flatnonzero(np.where(is_light, light_ray_clear, ring_ray_clear).any(axis=0))

    row, target, robot = row[seen], target[seen], robots[row[seen]]
    ranges = distances[row, target] + NOISE_FRACTION * max_range * scene.noise_block("camera_range")[robot, 0]
    bearings = wrap_angle(
        directions[row, target] - scene.turret_yaw[robot]
        + NOISE_FRACTION * np.pi * scene.noise_block("camera_bearing")[robot, 0]
    )
    codes = np.where(is_light[seen], int(Colour.LIGHT), colours.take(target, mode="clip"))
    indices = np.where(is_light[seen], num_circles - 1 - target, target)  # light k: -1 - k
    order = np.lexsort((ranges, row))  # by observer, then range; ties keep rings first
    detections = [
        Detection(r, b, _COLOURS[c], k)
        for r, b, c, k in zip(
            ranges[order].tolist(), bearings[order].tolist(), codes[order].tolist(), indices[order].tolist()
        )
    ]
    bounds = np.cumsum(np.bincount(row, minlength=len(robots))).tolist()
    return [detections[a:b] for a, b in zip([0] + bounds[:-1], bounds)]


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
