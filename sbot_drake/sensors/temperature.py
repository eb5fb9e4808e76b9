"""Binary temperature sensor (Exp. 2): 1 in a high temperature area, 0 in a low one.

The temperature at the robot's centre is that of the last `scene.zones` entry containing it,
or `scene.default_temperature` outside every zone. Noise [choice]: the paper adds noise to
every sensor; here the binary value gets the same additive uniform noise as the others,
reading = clip(T + NOISE_FRACTION * u, 0, 1) (`base.add_noise`), a real value near 0 or 1
that never flips the reading's meaning (a threshold at 0.5 recovers T exactly).
"""
from __future__ import annotations

import numpy as np

from sbot_drake.scene import Scene
from sbot_drake.sensors.base import SceneSensor, add_noise


def temperature(scene: Scene, i: int) -> np.ndarray:
    """(1,) reading in [0, 1] of robot `i`'s temperature sensor (see module docstring)."""
    value = float(scene.default_temperature)
    for zone in scene.zones:
        if zone.contains(scene.robot_xy[i])[0]:
            value = float(zone.temperature)
    return add_noise(np.array([value]), scene.noise_for(i, "temperature"))


class TemperatureSensor(SceneSensor):
    """Temperature sensor of s-bot `robot_index`: input "scene", output "temperature" (1)."""

    def __init__(self, robot_index: int):
        super().__init__(robot_index, "temperature")
        self.DeclareSceneVectorOutput("temperature", 1, temperature)
