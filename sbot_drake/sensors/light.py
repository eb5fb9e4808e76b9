"""Light sensors around the turret.

`LIGHT_COUNT` sensors evenly spaced around the turret: sensor k's axis points along
turret_yaw + 2 pi k / LIGHT_COUNT. Reading of sensor k (sensor units):
    sum over lights of intensity * max(0, cos(angle between the axis and the light)) / d^2,
with d (m) the distance from the robot's centre to the light, floored at SBOT_RADIUS; the
cosine law gives each sensor a half-plane of view [choice], and the intensity
falls quadratically with distance [paper Sec. 5.1.1]. The sum is clipped to
[0, LIGHT_SATURATION], noise within NOISE_FRACTION of the saturation is added and the
result clipped again (`kernels/sensors.noisy`). The arithmetic is the compiled kernel's
(kernels/sensors.py), the same the batched engine of Experiment 2 calls. Lights are not occluded (the bulbs of Exp. 2 are
"perceived from anywhere within the corridor").

Exp. 2 uses two of these sensors, "those light sensors which at any time happen to be at a
specific orientation with respect to the chassis" (Sec. 5.1.1): `front_back` returns the
readings of the sensors whose axes are at that moment closest to the chassis front and back.
"""
from __future__ import annotations

import numpy as np

from sbot_drake.kernels import sensors as kernels
from sbot_drake.params import LIGHT_COUNT
from sbot_drake.scene import Scene
from sbot_drake.sensors.scene_sensor import SceneSensor, memo_row, robot_indices


def light(scene: Scene, i: int) -> np.ndarray:
    """(LIGHT_COUNT,) readings in [0, LIGHT_SATURATION] of robot `i`'s light sensors.

    A read-only row of `light_all`, computed for every robot by the first call on a scene.
    """
    return memo_row(scene, "light", light_all, i)


def light_all(scene: Scene, robots: np.ndarray | None = None) -> np.ndarray:
    """(n, LIGHT_COUNT) readings of the light sensors of `robots` (indices; default all),
    computed by the compiled kernel (kernels/sensors.light_all) for the whole scene."""
    robots = robot_indices(scene, robots)
    n = scene.num_robots
    out = np.zeros((n, LIGHT_COUNT))
    if n:
        light_xy = np.array([source.xy for source in scene.lights], dtype=float).reshape(1, -1, 2)
        intensity = np.array([source.intensity for source in scene.lights], dtype=float).reshape(1, -1)
        kernels.light_all(np.ascontiguousarray(scene.robot_xy, dtype=float), np.asarray(scene.turret_yaw, dtype=float),
                          light_xy, intensity, n, np.ascontiguousarray(scene.noise_block("light")), out)
    return out[robots]


def front_back_indices(chassis_yaw: float, turret_yaw: float) -> tuple[int, int]:
    """(front, back): the light sensors whose axes are nearest the chassis front and back.

    `chassis_yaw` and `turret_yaw` in rad, world frame.
    """
    return kernels.front_back_sensors(float(chassis_yaw), float(turret_yaw))


def front_back(scene: Scene, i: int) -> np.ndarray:
    """(2,) readings of robot `i`'s light sensors nearest to its chassis front and back."""
    return light(scene, i)[list(front_back_indices(scene.chassis_yaw[i], scene.turret_yaw[i]))]


class LightSensors(SceneSensor):
    """Light sensors of s-bot `robot_index`.

    Input "scene"; outputs "light" (LIGHT_COUNT, turret order) and "front_back" (2: the
    sensors nearest the chassis front and back), sensor units in [0, LIGHT_SATURATION].
    """

    def __init__(self, robot_index: int):
        super().__init__(robot_index, "light")
        self.DeclareSceneVectorOutput("light", LIGHT_COUNT, light)
        self.DeclareSceneVectorOutput("front_back", 2, front_back)
