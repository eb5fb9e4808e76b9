"""Directional sound sensors (Exp. 2): three microphones on the chassis.

Microphone m points along chassis_yaw + SOUND_DIRECTIONS[m] (front, back-left, back-right).
Reading of microphone m, in [0, 1]:
    sum over the OTHER robots whose loudspeaker is on of
        max(0, 1 - d / SOUND_RANGE) * (1 + cos(angle between the mic axis and the source)) / 2,
with d (m) the centre-to-centre distance [choice]: the tone's loudness falls linearly to 0 at
SOUND_RANGE and a cardioid pattern makes each microphone directional. The sum is clipped to
[0, 1], noise within NOISE_FRACTION of the saturation (1) is added and the result clipped
again (`kernels/sensors.noisy`). A robot does not hear its own loudspeaker. The arithmetic is the
compiled kernel's (kernels/sensors.py), the same the batched engine of Experiment 2 calls.
"""
from __future__ import annotations

import numpy as np

from sbot_drake.kernels import sensors as kernels
from sbot_drake.params import SOUND_COUNT
from sbot_drake.scene import Scene
from sbot_drake.sensors.scene_sensor import SceneSensor, memo_row, robot_indices


def sound(scene: Scene, i: int) -> np.ndarray:
    """(SOUND_COUNT,) readings in [0, 1] of robot `i`'s microphones (see module docstring).

    A read-only row of `sound_all`, computed for every robot by the first call on a scene.
    """
    return memo_row(scene, "sound", sound_all, i)


def sound_all(scene: Scene, robots: np.ndarray | None = None) -> np.ndarray:
    """(n, SOUND_COUNT) readings of the microphones of `robots` (indices; default all),
    computed by the compiled kernel (kernels/sensors.sound) for the whole scene."""
    robots = robot_indices(scene, robots)
    n = scene.num_robots
    out = np.zeros((n, SOUND_COUNT))
    if n:
        kernels.sound(np.ascontiguousarray(scene.robot_xy, dtype=float), np.asarray(scene.chassis_yaw, dtype=float),
                      np.asarray(scene.speaker, dtype=bool), n, np.ascontiguousarray(scene.noise_block("sound")), out)
    return out[robots]


class SoundSensors(SceneSensor):
    """Microphones of s-bot `robot_index`: input "scene", output "sound" (SOUND_COUNT, [0, 1])."""

    def __init__(self, robot_index: int):
        super().__init__(robot_index, "sound")
        self.DeclareSceneVectorOutput("sound", SOUND_COUNT, sound)
