"""Infrared proximity sensors around the turret.

`PROXIMITY_COUNT` sensors evenly spaced around the turret: sensor k looks along
turret_yaw + 2 pi k / PROXIMITY_COUNT, so sensor 0 looks where the gripper points, 1 is the
front-left one (N3 of the assembly module) and PROXIMITY_COUNT - 1 the front-right one (N4).
Each sensor is one ray from the turret's edge (radius SBOT_RADIUS) out to PROXIMITY_RANGE
that hits the other s-bots' and the prey's circles and the walls.

Response curve [choice]: reading = (1 - d / PROXIMITY_RANGE)^2 in [0, 1] for the nearest hit
at distance d (m) from the sensor, 0 when nothing is within range: 1 on contact, falling
quadratically, like the reflected IR intensity an s-bot measures. Noise: + NOISE_FRACTION
times the saturation (1) times a uniform draw, clipped to [0, 1] (`kernels/sensors.noisy`).

All robots' readings are computed together, once per scene, by the compiled kernel
(kernels/vision.proximity; `proximity_all`).
"""
from __future__ import annotations

import numpy as np

from sbot_drake.kernels import vision
from sbot_drake.params import PROXIMITY_COUNT
from sbot_drake.scene import Scene
from sbot_drake.sensors.scene_sensor import SceneSensor, memo_row, robot_indices


def proximity(scene: Scene, i: int) -> np.ndarray:
    """(PROXIMITY_COUNT,) readings in [0, 1] of robot `i`'s IR sensors (see module docstring).

    A read-only row of `proximity_all`, computed for every robot by the first call on a scene.
    """
    return memo_row(scene, "proximity", proximity_all, i)


def proximity_all(scene: Scene, robots: np.ndarray | None = None) -> np.ndarray:
    """(n, PROXIMITY_COUNT) readings of the IR sensors of `robots` (indices; default all),
    computed by the compiled kernel (kernels/vision.proximity)."""
    robots = robot_indices(scene, robots)
    centres, radii, _ = scene.circles()
    out = np.zeros((len(robots), PROXIMITY_COUNT))
    vision.proximity(
        np.ascontiguousarray(scene.robot_xy[robots], dtype=float),
        np.ascontiguousarray(scene.turret_yaw[robots], dtype=float), robots.astype(np.int64),
        np.ascontiguousarray(centres, dtype=float), np.asarray(radii, dtype=float),
        np.ascontiguousarray(scene.walls, dtype=float).reshape(-1, 4),
        np.ascontiguousarray(scene.noise_block("proximity")[robots]), out,
    )
    return out


class Proximity(SceneSensor):
    """IR sensors of s-bot `robot_index`: input "scene", output "proximity" (PROXIMITY_COUNT)."""

    def __init__(self, robot_index: int):
        super().__init__(robot_index, "proximity")
        self.DeclareSceneVectorOutput("proximity", PROXIMITY_COUNT, proximity)
