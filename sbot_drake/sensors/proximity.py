"""Infrared proximity sensors around the turret.

`PROXIMITY_COUNT` sensors evenly spaced around the turret: sensor k looks along
turret_yaw + 2 pi k / PROXIMITY_COUNT, so sensor 0 looks where the gripper points, 1 is the
front-left one (N3 of the assembly module) and PROXIMITY_COUNT - 1 the front-right one (N4).
Each sensor is one ray from the turret's edge (radius SBOT_RADIUS) out to PROXIMITY_RANGE
that hits the other s-bots' and the prey's circles and the walls.

Response curve [choice]: reading = (1 - d / PROXIMITY_RANGE)^2 in [0, 1] for the nearest hit
at distance d (m) from the sensor, 0 when nothing is within range: 1 on contact, falling
quadratically, like the reflected IR intensity an s-bot measures. Noise: + NOISE_FRACTION
times the saturation (1) times a uniform draw, clipped to [0, 1] (`scene_sensor.add_noise`).

All robots' readings are computed together, once per scene (`proximity_all`).
"""
from __future__ import annotations

import numpy as np

from sbot_drake.params import PROXIMITY_COUNT, PROXIMITY_RANGE, SBOT_RADIUS
from sbot_drake.scene import Scene
from sbot_drake.sensors.scene_sensor import SceneSensor, add_noise, memo_row, robot_indices
from sbot_drake.sensors.geometry import first_circle_hit, first_segment_hit, unit_vectors

_SENSOR_ANGLES = 2 * np.pi * np.arange(PROXIMITY_COUNT) / PROXIMITY_COUNT  # rad, turret frame


def proximity(scene: Scene, i: int) -> np.ndarray:
    """(PROXIMITY_COUNT,) readings in [0, 1] of robot `i`'s IR sensors (see module docstring).

    A read-only row of `proximity_all`, computed for every robot by the first call on a scene.
    """
    return memo_row(scene, "proximity", proximity_all, i)


def proximity_all(scene: Scene, robots: np.ndarray | None = None) -> np.ndarray:
    """(n, PROXIMITY_COUNT) readings of the IR sensors of `robots` (indices; default all)."""
    robots = robot_indices(scene, robots)
    count = PROXIMITY_COUNT
    origins = scene.robot_xy[robots]  # (n, 2)
    centres, radii, _ = scene.circles()
    offsets = centres[None, :, :] - origins[:, None, :]  # (n, K, 2)
    gaps = np.hypot(offsets[..., 0], offsets[..., 1]) - radii - SBOT_RADIUS  # edge to edge (m)
    # Each sensor's ray is tested against the bodies within range, not the robot's own.
    row, body = np.nonzero((gaps < PROXIMITY_RANGE) & (np.arange(len(centres)) != robots[:, None]))
    ray_origins = np.repeat(origins, count, axis=0)  # ray row * count + k: sensor k of the row
    ray_directions = unit_vectors(scene.turret_yaw[robots, None] + _SENSOR_ANGLES).reshape(-1, 2)
    ray = (row[:, None] * count + np.arange(count)).ravel()
    body_distance, _ = first_circle_hit(ray_origins, ray_directions, centres, radii, ray, np.repeat(body, count))
    # Cast from the centre: the sensor's ray is the same ray from SBOT_RADIUS on.
    wall_distance = first_segment_hit(ray_origins, ray_directions, scene.walls)
    from_sensor = (np.minimum(body_distance, wall_distance) - SBOT_RADIUS).reshape(-1, count)
    reading = np.clip(1.0 - from_sensor / PROXIMITY_RANGE, 0.0, 1.0) ** 2
    return add_noise(reading, scene.noise_block("proximity")[robots])


class Proximity(SceneSensor):
    """IR sensors of s-bot `robot_index`: input "scene", output "proximity" (PROXIMITY_COUNT)."""

    def __init__(self, robot_index: int):
        super().__init__(robot_index, "proximity")
        self.DeclareSceneVectorOutput("proximity", PROXIMITY_COUNT, proximity)
