"""Directional sound sensors (Exp. 2): three microphones on the chassis.

Microphone m points along chassis_yaw + SOUND_DIRECTIONS[m] (front, back-left, back-right).
Reading of microphone m, in [0, 1]:
    sum over the OTHER robots whose loudspeaker is on of
        max(0, 1 - d / SOUND_RANGE) * (1 + cos(angle between the mic axis and the source)) / 2,
with d (m) the centre-to-centre distance [choice]: the tone's loudness falls linearly to 0 at
SOUND_RANGE and a cardioid pattern makes each microphone directional. The sum is clipped to
[0, 1], noise within NOISE_FRACTION of the saturation (1) is added and the result clipped
again (`base.add_noise`). A robot does not hear its own loudspeaker.
"""
from __future__ import annotations

import numpy as np

from sbot_drake.params import SOUND_COUNT, SOUND_DIRECTIONS, SOUND_RANGE
from sbot_drake.scene import Scene
from sbot_drake.sensors.base import SceneSensor, add_noise

_MIC_ANGLES = np.asarray(SOUND_DIRECTIONS)  # rad, chassis frame


def sound(scene: Scene, i: int) -> np.ndarray:
    """(SOUND_COUNT,) readings in [0, 1] of robot `i`'s microphones (see module docstring)."""
    sources = np.asarray(scene.speaker, dtype=bool).copy()
    sources[i] = False
    offsets = scene.robot_xy[sources] - scene.robot_xy[i]  # (S, 2)
    loudness = np.maximum(0.0, 1.0 - np.hypot(offsets[:, 0], offsets[:, 1]) / SOUND_RANGE)
    direction = np.arctan2(offsets[:, 1], offsets[:, 0])
    axes = scene.chassis_yaw[i] + _MIC_ANGLES  # (SOUND_COUNT,)
    pattern = 0.5 * (1.0 + np.cos(direction[None, :] - axes[:, None]))  # (SOUND_COUNT, S)
    return add_noise(pattern @ loudness, scene.noise_for(i, "sound"))


class SoundSensors(SceneSensor):
    """Microphones of s-bot `robot_index`: input "scene", output "sound" (SOUND_COUNT, [0, 1])."""

    def __init__(self, robot_index: int):
        super().__init__(robot_index, "sound")
        self.DeclareSceneVectorOutput("sound", SOUND_COUNT, sound)
