"""Infrared proximity sensors around the turret.

`PROXIMITY_COUNT` sensors evenly spaced around the turret: sensor k looks along
turret_yaw + 2 pi k / PROXIMITY_COUNT, so sensor 0 looks where the gripper points, 1 is the
front-left one (N3 of the assembly module) and PROXIMITY_COUNT - 1 the front-right one (N4).
Each sensor is one ray from the turret's edge (radius SBOT_RADIUS) out to PROXIMITY_RANGE
that hits the other s-bots' and the prey's circles and the walls.

Response curve [choice]: reading = (1 - d / PROXIMITY_RANGE)^2 in [0, 1] for the nearest hit
at distance d (m) from the sensor, 0 when nothing is within range: 1 on contact, falling
quadratically, like the reflected IR intensity an s-bot measures. Noise: + NOISE_FRACTION
times the saturation (1) times a uniform draw, clipped to [0, 1] (`base.add_noise`).
"""
from __future__ import annotations

import numpy as np

from sbot_drake.params import PROXIMITY_COUNT, PROXIMITY_RANGE, SBOT_RADIUS
from sbot_drake.scene import Scene
from sbot_drake.sensors.base import SceneSensor, add_noise
from sbot_drake.sensors.geometry import first_circle_hit, first_segment_hit, unit_vectors

_SENSOR_ANGLES = 2 * np.pi * np.arange(PROXIMITY_COUNT) / PROXIMITY_COUNT  # rad, turret frame


def proximity(scene: Scene, i: int) -> np.ndarray:
    """(PROXIMITY_COUNT,) readings in [0, 1] of robot `i`'s IR sensors (see module docstring)."""
    directions = unit_vectors(scene.turret_yaw[i] + _SENSOR_ANGLES)
    origin = scene.robot_xy[i]
    centres, radii, _ = scene.circles()
    gaps = np.hypot(*(centres - origin).T) - radii - SBOT_RADIUS  # edge to edge (m)
    near = np.flatnonzero(gaps < PROXIMITY_RANGE)
    near = near[near != i]  # a robot does not sense itself
    body, _ = first_circle_hit(origin, directions, centres[near], radii[near])
    # Cast from the centre: the sensor's ray is the same ray from SBOT_RADIUS on.
    from_sensor = np.minimum(body, first_segment_hit(origin, directions, scene.walls)) - SBOT_RADIUS
    reading = np.clip(1.0 - from_sensor / PROXIMITY_RANGE, 0.0, 1.0) ** 2
    return add_noise(reading, scene.noise_for(i, "proximity"))


class Proximity(SceneSensor):
    """IR sensors of s-bot `robot_index`: input "scene", output "proximity" (PROXIMITY_COUNT)."""

    def __init__(self, robot_index: int):
        super().__init__(robot_index, "proximity")
        self.DeclareSceneVectorOutput("proximity", PROXIMITY_COUNT, proximity)
