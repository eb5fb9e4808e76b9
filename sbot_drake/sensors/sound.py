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
from sbot_drake.sensors.base import SceneSensor, add_noise, memo_row, robot_indices

_MIC_ANGLES = np.asarray(SOUND_DIRECTIONS)  # rad, chassis frame


def sound(scene: Scene, i: int) -> np.ndarray:
    """(SOUND_COUNT,) readings in [0, 1] of robot `i`'s microphones (see module docstring).

    A read-only row of `sound_all`, computed for every robot by the first call on a scene.
    """
    return memo_row(scene, "sound", sound_all, i)


def sound_all(scene: Scene, robots: np.ndarray | None = None) -> np.ndarray:
    """(n, SOUND_COUNT) readings of the microphones of `robots` (indices; default all)."""
    robots = robot_indices(scene, robots)
    sources = np.flatnonzero(scene.speaker)
    offsets = scene.robot_xy[sources][None, :, :] - scene.robot_xy[robots, None, :]  # (n, S, 2)
    loudness = np.maximum(0.0, 1.0 - np.hypot(offsets[..., 0], offsets[..., 1]) / SOUND_RANGE)
    loudness[sources == robots[:, None]] = 0.0  # a robot does not hear its own loudspeaker
    direction = np.arctan2(offsets[..., 1], offsets[..., 0])
    axes = scene.chassis_yaw[robots, None] + _MIC_ANGLES  # (n, SOUND_COUNT)
    pattern = 0.5 * (1.0 + np.cos(direction[:, None, :] - axes[:, :, None]))  # (n, SOUND_COUNT, S)
    return add_noise((pattern @ loudness[:, :, None])[:, :, 0], scene.noise_block("sound")[robots])


class SoundSensors(SceneSensor):
    """Microphones of s-bot `robot_index`: input "scene", output "sound" (SOUND_COUNT, [0, 1])."""

    def __init__(self, robot_index: int):
        super().__init__(robot_index, "sound")
        self.DeclareSceneVectorOutput("sound", SOUND_COUNT, sound)
