"""Camera: range, bearing and colour against hand calculations; occlusion; range limit."""
import math

import numpy as np
import pytest
from pydrake.common.value import AbstractValue

from sbot_drake.params import CAMERA_RANGE, SBOT_RADIUS
from sbot_drake.scene import Colour, Light
from sbot_drake.sensors.scene_sensor import make_scene
from sbot_drake.sensors.camera import Camera, Detection, detect, nearest

R, B, OFF = Colour.RED, Colour.BLUE, Colour.OFF


def test_range_bearing_colour_and_order():
    # Observer 0 at the origin, turret turned 0.3 rad left; a blue s-bot 0.5 m along +x, an
    # unlit one 0.5 m along -x (not reported), the red prey 0.6 m along +y.
    scene = make_scene(
        [[0, 0], [0.5, 0], [-0.5, 0]], turret_yaw=0.3, led=[B, B, OFF],
        prey_xy=np.array([0.0, 0.6]), prey_radius=0.1,
    )
    assert detect(scene, 0) == [
        Detection(pytest.approx(0.5), pytest.approx(-0.3), B, 1),
        Detection(pytest.approx(0.6), pytest.approx(math.pi / 2 - 0.3), R, 3),
    ]


def test_bearing_wraps_to_minus_pi_pi():
    scene = make_scene([[0, 0], [-0.5, -0.01]], turret_yaw=1.0, led=B)
    (seen,) = detect(scene, 0)
    expected = math.atan2(-0.01, -0.5) - 1.0 + 2 * math.pi  # -3.12 - 1 wraps to +2.16
    assert seen.bearing == pytest.approx(expected)
    assert -math.pi < seen.bearing <= math.pi


def test_unlit_robot_hides_a_robot_behind_it():
    # The OFF s-bot at 0.3 m spans asin(0.058 / 0.3) = 11.1 deg each side; the blue one at
    # 0.6 m on the same line spans 5.5 deg: wholly hidden.
    scene = make_scene([[0, 0], [0.3, 0], [0.6, 0]], led=[B, OFF, B])
    assert detect(scene, 0) == []


def test_partly_hidden_robot_is_seen():
    # Blue s-bot at (0.6, 0.1): centre at 9.46 deg, behind the occluder's 11.1 deg, but its
    # outer slice ray at 9.46 + asin(0.8 * 0.058 / 0.608) = 13.8 deg passes.
    occluder_half_width = math.degrees(math.asin(SBOT_RADIUS / 0.3))
    assert math.degrees(math.atan2(0.1, 0.6)) < occluder_half_width
    scene = make_scene([[0, 0], [0.3, 0], [0.6, 0.1]], led=[B, OFF, B])
    assert [d.index for d in detect(scene, 0)] == [2]


def test_wall_hides_rings_and_lights():
    lights = (Light(np.array([2.0, 1.0]), 1.0),)
    open_scene = make_scene([[0, 0], [0.6, 0]], led=B, lights=lights)
    assert [d.colour for d in detect(open_scene, 0)] == [B, Colour.LIGHT]
    # A wall across x = 0.3 between the observer and both.
    walled = make_scene([[0, 0], [0.6, 0]], led=B, lights=lights, walls=np.array([[0.3, -1.0, 0.3, 1.0]]))
    assert detect(walled, 0) == []


def test_wall_beside_the_line_of_sight_does_not_hide():
    beside = np.array([[0.3, 0.1, 0.3, 0.5], [0.0, -0.2, 1.0, -0.2]])  # short wall; parallel wall
    scene = make_scene([[0, 0], [0.6, 0]], led=B, walls=beside)
    assert [d.index for d in detect(scene, 0)] == [1]


def test_bodies_do_not_hide_a_light():
    # The beacon stands above the s-bots and the prey: seen over an unlit s-bot and the prey.
    scene = make_scene([[0, 0], [0.5, 0]], lights=(Light(np.array([3.0, 0.0]), 1.0),), prey_xy=np.array([1.0, 0.0]),
                       prey_radius=0.1)
    assert detect(scene, 0)[-1] == Detection(pytest.approx(3.0), pytest.approx(0.0), Colour.LIGHT, -1)


def test_light_is_seen_at_any_range():
    scene = make_scene([[0, 0]], turret_yaw=math.pi / 2, lights=(Light(np.array([5.0, 0.0]), 1.0),))
    assert detect(scene, 0) == [Detection(pytest.approx(5.0), pytest.approx(-math.pi / 2), Colour.LIGHT, -1)]


def test_rings_beyond_max_range_are_not_seen():
    scene = make_scene([[0, 0], [CAMERA_RANGE + 0.05, 0]], led=R)
    assert detect(scene, 0) == []
    assert [d.index for d in detect(scene, 0, max_range=CAMERA_RANGE + 0.1)] == [1]


def test_robot_does_not_see_itself():
    scene = make_scene([[0, 0], [0.4, 0]], led=R)
    assert [d.index for d in detect(scene, 1)] == [0]


def test_nearest_fills_absent_colours_with_minus_one():
    detections = [Detection(0.3, 0.1, B, 1), Detection(0.4, -0.2, B, 2), Detection(2.0, 1.0, Colour.LIGHT, -1)]
    np.testing.assert_allclose(nearest(detections), [-1, 0, 0.3, 0.1, 2.0, 1.0])


def test_camera_system_outputs():
    camera = Camera(0)
    assert camera.get_name() == "sbot0/camera"
    context = camera.CreateDefaultContext()
    scene = make_scene([[0, 0], [0.5, 0]], led=[B, R])
    camera.get_input_port().FixValue(context, AbstractValue.Make(scene))
    detections = camera.GetOutputPort("detections").Eval(context)
    assert [d.index for d in detections] == [1]
    np.testing.assert_allclose(camera.GetOutputPort("nearest").Eval(context), [0.5, 0, -1, 0, -1, 0], atol=1e-12)
