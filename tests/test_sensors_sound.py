"""Directional microphones: loudness with distance, direction, whose speakers are heard."""
import math

import numpy as np
from pydrake.common.value import AbstractValue

from sbot_drake.params import SOUND_COUNT, SOUND_DIRECTIONS, SOUND_RANGE
from sbot_drake.sensors.scene_sensor import make_scene
from sbot_drake.sensors.sound import SoundSensors, sound


def at(angle, distance):
    return distance * np.array([math.cos(angle), math.sin(angle)])


def expected(distance, angle_in_chassis):
    loudness = max(0.0, 1 - distance / SOUND_RANGE)
    return np.array([loudness * (1 + math.cos(angle_in_chassis - m)) / 2 for m in SOUND_DIRECTIONS])


def test_source_ahead():
    scene = make_scene([[0, 0], [0.5, 0]], speaker=[False, True])
    reading = sound(scene, 0)
    np.testing.assert_allclose(reading, [2 / 3, 1 / 6, 1 / 6])  # 2/3 loud; cos 120 deg = -1/2
    assert reading.argmax() == 0


def test_source_behind_left_is_loudest_on_the_back_left_mic():
    scene = make_scene([[0, 0], at(math.radians(150), 0.6)], speaker=[False, True])
    reading = sound(scene, 0)
    np.testing.assert_allclose(reading, expected(0.6, math.radians(150)))
    assert SOUND_DIRECTIONS[1] > 0 and reading.argmax() == 1


def test_microphones_follow_the_chassis_not_the_turret():
    # Chassis turned 90 deg left, turret straight: a source along +y is ahead of the chassis.
    scene = make_scene([[0, 0], [0, 0.9]], chassis_yaw=math.pi / 2, turret_yaw=0.0, speaker=[False, True])
    np.testing.assert_allclose(sound(scene, 0), expected(0.9, 0.0))


def test_own_speaker_is_not_heard_and_silent_ones_neither():
    scene = make_scene([[0, 0], [0.3, 0]], speaker=[True, False])
    np.testing.assert_array_equal(sound(scene, 0), np.zeros(SOUND_COUNT))


def test_out_of_range_and_clipping():
    far = make_scene([[0, 0], [SOUND_RANGE + 0.1, 0]], speaker=True)
    np.testing.assert_array_equal(sound(far, 0), np.zeros(SOUND_COUNT))
    crowd = make_scene([[0, 0], [0.2, 0], [0.15, 0.15], [0.15, -0.15]], speaker=True)
    assert sound(crowd, 0)[0] == 1.0  # three near sources ahead sum past 1


def test_sound_system():
    system = SoundSensors(0)
    assert system.get_name() == "sbot0/sound"
    context = system.CreateDefaultContext()
    system.get_input_port().FixValue(context, AbstractValue.Make(make_scene([[0, 0], [0.5, 0]], speaker=True)))
    np.testing.assert_allclose(system.GetOutputPort("sound").Eval(context), [2 / 3, 1 / 6, 1 / 6])
