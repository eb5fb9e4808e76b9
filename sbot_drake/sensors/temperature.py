"""Binary temperature sensor (Exp. 2): 1 in a high temperature area, 0 in a low one.

The temperature at the robot's centre is that of the last `scene.zones` entry containing it,
or `scene.default_temperature` outside every zone. Noise [choice]: the paper adds noise to
every sensor; here the binary value gets the same additive uniform noise as the others,
reading = clip(T + NOISE_FRACTION * u, 0, 1) (`kernels/sensors.noisy`), a real value near 0 or 1
that never flips the reading's meaning (a threshold at 0.5 recovers T exactly).
"""
from __future__ import annotations

import numpy as np

from sbot_drake.kernels import sensors as kernels
from sbot_drake.scene import Scene
from sbot_drake.sensors.scene_sensor import SceneSensor


def temperature(scene: Scene, i: int) -> np.ndarray:
    """(1,) reading in [0, 1] of robot `i`'s temperature sensor (see module docstring),
    computed by the compiled kernel (kernels/sensors.temperature)."""
    zones = np.array([[z.x_min, z.x_max, z.y_min, z.y_max, z.temperature] for z in scene.zones], dtype=float).reshape(1, -1, 5)
    clean, out = np.empty(1), np.empty(1)
    kernels.temperature(np.ascontiguousarray(scene.robot_xy[i:i + 1], dtype=float), zones,
                        np.array([float(scene.default_temperature)]), 1,
                        np.ascontiguousarray(scene.noise_for(i, "temperature")), clean, out)
    return out


class TemperatureSensor(SceneSensor):
    """Temperature sensor of s-bot `robot_index`: input "scene", output "temperature" (1)."""

    def __init__(self, robot_index: int):
        super().__init__(robot_index, "temperature")
        self.DeclareSceneVectorOutput("temperature", 1, temperature)
