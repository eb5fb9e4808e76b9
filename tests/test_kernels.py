"""The compiled kernels on their own: sensor scaling and noise bounds, the gripper's
acceptance zone, swarm-bot sizes, the counter-based noise."""
from __future__ import annotations

import math

import numpy as np
import pytest

from sbot_drake import params
from sbot_drake.kernels import modular, vision
from sbot_drake.kernels.gripper import NO_TARGET, connected, grasp_target, largest_swarmbot
from sbot_drake.kernels.noise import draw_counter_noise, fill_draws
from sbot_drake.kernels.sensors import light_front_back, sound, temperature, traction4

NOISE = params.NOISE_FRACTION


def test_traction4_directions_and_saturation():
    sat = params.TRACTION_SATURATION
    force = np.array([[sat / 2, 0.0], [0.0, -sat / 4], [-2 * sat, 0.0], [sat / 2 * math.cos(math.pi / 4), sat / 2 * math.sin(math.pi / 4)]])
    out = np.empty((4, 4))
    traction4(force, np.zeros((4, 2)), out)
    np.testing.assert_allclose(out[0], [0.5, 0, 0, 0], atol=1e-12)  # pulled from the front
    np.testing.assert_allclose(out[1], [0, 0.25, 0, 0], atol=1e-12)  # from the right
    np.testing.assert_allclose(out[2], [0, 0, 1, 0], atol=1e-12)  # from behind, saturated
    np.testing.assert_allclose(out[3], [0.5 * math.cos(math.pi / 4), 0, 0, 0.5 * math.cos(math.pi / 4)], atol=1e-12)
    assert np.all(out >= 0) and np.all(out <= 1)


def test_light_front_back_inverse_square_and_noise_bounds():
    # a bulb 2 m ahead of the chassis: the front sensor reads 1 / 2^2, the back one 0
    light_xy = np.array([[[2.5, 0.5]]])
    intensity = np.array([[1.0]])
    xy = np.array([[0.5, 0.5]])
    out = np.empty((1, 2))
    light_front_back(xy, np.zeros(1), np.array([0.3]), light_xy, intensity, 1, np.zeros((1, 8)), out)
    # the turret is turned 0.3 rad: the sensor nearest the chassis front points 0.3 - 2pi/8 * 0 ... index 0 at 0.3 rad
    assert out[0, 0] == pytest.approx(math.cos(0.3) / 4)
    assert out[0, 1] == 0.0
    for draw in (-1.0, 1.0):
        noisy = np.empty((1, 2))
        light_front_back(xy, np.zeros(1), np.array([0.3]), light_xy, intensity, 1, np.full((1, 8), draw), noisy)
        assert abs(noisy[0, 0] - out[0, 0]) == pytest.approx(NOISE)  # 5% of the saturation (1)
        assert 0 <= noisy[0, 1] <= NOISE


def test_sound_hears_only_others_in_the_same_scene():
    # scene 0: robots 0, 1; scene 1: robots 2, 3 at the same places; only robot 1 and 2 sound
    xy = np.array([[0.0, 0.0], [0.75, 0.0], [0.0, 0.0], [0.75, 0.0]])
    speaker = np.array([False, True, True, False])
    out = np.empty((4, 3))
    sound(xy, np.zeros(4), speaker, 2, np.zeros((4, 3)), out)
    loud = 1 - 0.75 / params.SOUND_RANGE
    mic_angles = np.array(params.SOUND_DIRECTIONS)
    np.testing.assert_allclose(out[0], loud * 0.5 * (1 + np.cos(0 - mic_angles)))  # hears robot 1 ahead
    np.testing.assert_allclose(out[1], 0)  # its own loudspeaker is not heard
    np.testing.assert_allclose(out[3], loud * 0.5 * (1 + np.cos(math.pi - mic_angles)))
    np.testing.assert_allclose(out[2], 0)


def test_temperature_zones_and_noise():
    zones = np.array([[[2.0, 4.0, 0.0, 1.0, 0.0], [np.inf, -np.inf, 0, 0, 0]]])
    xy = np.array([[1.0, 0.5], [2.5, 0.5]])
    clean, out = np.empty(2), np.empty(2)
    temperature(xy, np.repeat(zones, 1, axis=0), np.ones(1), 2, np.array([-1.0, 1.0]), clean, out)
    np.testing.assert_array_equal(clean, [1.0, 0.0])
    np.testing.assert_allclose(out, [1 - NOISE, NOISE])


def test_grasp_target_acceptance_zone():
    r = params.SBOT_RADIUS
    gap = 0.01
    xy = np.array([[0.0, 0.0], [2 * r + gap, 0.0], [0.0, 2 * r + gap]])
    yaw = np.zeros(3)
    assert grasp_target(xy, yaw, 0, 0, 3, params.GRIPPER_MAX_MISALIGNMENT) == 1
    assert grasp_target(xy, np.array([math.pi / 2, 0, 0]), 0, 0, 3, params.GRIPPER_MAX_MISALIGNMENT) == 2
    assert grasp_target(xy, np.array([math.pi, 0, 0]), 0, 0, 3, params.GRIPPER_MAX_MISALIGNMENT) == NO_TARGET
    far = np.array([[0.0, 0.0], [2 * r + params.GRIPPER_BARRIER_MAX + 0.005, 0.0]])
    assert grasp_target(far, np.zeros(2), 0, 0, 2, params.GRIPPER_MAX_MISALIGNMENT) == NO_TARGET


def test_swarmbot_size_and_connected():
    grips = np.array([1, NO_TARGET, NO_TARGET, 5, 3, NO_TARGET])  # scene 0: 0->1; scene 1: 3->5, 4->3
    assert largest_swarmbot(grips, 0, 3) == 2
    assert largest_swarmbot(grips, 3, 3) == 3
    assert largest_swarmbot(np.full(3, NO_TARGET), 0, 3) == 1
    assert connected(grips, 1, 0, 3) and connected(grips, 0, 0, 3) and not connected(grips, 2, 0, 3)


def test_counter_noise_depends_only_on_seed_step_robot_channel():
    a = draw_counter_noise(7, 3, 3, 34)
    assert a.min() >= -1 and a.max() < 1 and a.std() > 0.4
    np.testing.assert_array_equal(a, draw_counter_noise(7, 3, 3, 34))
    assert not np.array_equal(a, draw_counter_noise(7, 4, 3, 34))
    # the same trial in scene slot 2 of a batch draws the same numbers
    out = np.empty((9, 34))
    fill_draws(np.array([1, 2, 7], dtype=np.uint64), np.array([0, 0, 3], dtype=np.uint64), 3, np.zeros(3, dtype=np.int64), out)
    np.testing.assert_array_equal(out[6:9], a)


# ---- Experiment 1's perception and modular controller (kernels/vision.py, kernels/modular.py)

def test_rays_first_circle_and_wall_hits():
    centres = np.array([[1.0, 0.0], [2.0, 0.0], [0.0, 0.0]])
    radii = np.array([0.25, 0.5, 0.058])
    # along +x from the origin, own body (row 2) left out: the nearer circle's edge at 0.75 m
    assert vision.first_circle_hit(0.0, 0.0, 1.0, 0.0, centres, radii, 2) == (0.75, 0)
    # pointing away: nothing
    assert vision.first_circle_hit(0.0, 0.0, -1.0, 0.0, centres, radii, 2) == (math.inf, -1)
    # inside circle 1 (and not skipping it): distance 0, whichever way
    assert vision.first_circle_hit(2.1, 0.0, 0.0, 1.0, centres, radii, -1) == (0.0, 1)
    walls = np.array([[3.0, -1.0, 3.0, 1.0], [0.5, 2.0, 0.5, 3.0]])
    assert vision.first_segment_hit(0.0, 0.0, 1.0, 0.0, walls) == pytest.approx(3.0)
    assert vision.first_segment_hit(0.0, 0.0, 0.0, 1.0, walls) == math.inf  # misses the second wall's span
    assert vision.first_segment_hit(3.0, 5.0, 0.0, 1.0, walls) == math.inf  # parallel to the first


def test_proximity_response_curve_and_noise_bounds():
    # a wall 5 cm in front of sensor 0 (the turret points +x): (1 - d / range)^2
    walls = np.array([[params.SBOT_RADIUS + 0.05, -1.0, params.SBOT_RADIUS + 0.05, 1.0]])
    xy, own = np.zeros((1, 2)), np.zeros(1, dtype=np.int64)
    out = np.empty((1, params.PROXIMITY_COUNT))
    vision.proximity(xy, np.zeros(1), own, xy.copy(), np.array([params.SBOT_RADIUS]), walls,
                     np.zeros((1, params.PROXIMITY_COUNT)), out)
    assert out[0, 0] == pytest.approx((1 - 0.05 / params.PROXIMITY_RANGE) ** 2)
    assert out[0, params.PROXIMITY_COUNT // 2] == 0.0  # looking away from the wall
    for draw in (-1.0, 1.0):
        vision.proximity(xy, np.zeros(1), own, xy.copy(), np.array([params.SBOT_RADIUS]), walls,
                         np.full((1, params.PROXIMITY_COUNT), draw), out)
        assert np.all((0.0 <= out) & (out <= 1.0))
        assert out[0, 0] == pytest.approx((1 - 0.05 / params.PROXIMITY_RANGE) ** 2 + NOISE * draw)


def test_camera_occlusion_order_and_lights():
    from sbot_drake.scene import Colour

    # observer 0 at the origin; a blue s-bot at 0.3 m hides a red one right behind it at
    # 0.6 m; a green one at 0.4 m to the left is seen; a light beyond a wall is hidden,
    # another is seen
    r = params.SBOT_RADIUS
    centres = np.array([[0.0, 0.0], [0.3, 0.0], [0.6, 0.0], [0.0, 0.4]])
    colours = np.array([int(Colour.BLUE), int(Colour.BLUE), int(Colour.RED), int(Colour.GREEN)])
    lights = np.array([[-2.0, 0.0], [0.0, -2.0]])
    walls = np.array([[-1.0, -0.5, -1.0, 0.5]])
    out = [np.zeros((1, 6)), np.zeros((1, 6)), np.zeros((1, 6), dtype=np.int64), np.zeros((1, 6), dtype=np.int64),
           np.zeros(1, dtype=np.int64)]
    vision.camera(centres[:1].copy(), np.array([0.5]), np.zeros(1, dtype=np.int64), centres, np.full(4, r), colours,
                  lights, walls, params.CAMERA_RANGE, np.zeros(1), np.zeros(1), *out)
    ranges, bearings, codes, indices, counts = out
    assert counts[0] == 3
    assert indices[0, :3].tolist() == [1, 3, -2]  # nearest first; light 1 is index -1 - 1
    assert codes[0, :3].tolist() == [int(Colour.BLUE), int(Colour.GREEN), int(Colour.LIGHT)]
    np.testing.assert_allclose(ranges[0, :3], [0.3, 0.4, 2.0])
    np.testing.assert_allclose(bearings[0, :3], [-0.5, math.pi / 2 - 0.5, -math.pi / 2 - 0.5])  # turret frame


def test_features_rules_on_arrays():
    from sbot_drake.scene import Colour

    red, blue = int(Colour.RED), int(Colour.BLUE)
    # rows: red ahead far; red to the left; red to the right; nothing; blue nearer in the red's direction
    ranges = np.array([[0.5, 0], [0.5, 0], [0.5, 0], [0, 0], [0.3, 0.5]], dtype=float)
    bearings = np.array([[0.05, 0], [0.3, 0], [-0.3, 0], [0, 0], [0.1, 0.0]], dtype=float)
    codes = np.array([[red, 0], [red, 0], [red, 0], [0, 0], [blue, red]], dtype=np.int64)
    counts = np.array([1, 1, 1, 0, 2], dtype=np.int64)
    out = np.empty((5, 2), dtype=np.int64)
    vision.features(ranges, bearings, codes, counts, out)
    assert out.tolist() == [[1, 1], [1, 0], [0, 1], [0, 0], [0, 0]]


def test_perceptron_and_alignment_kernels():
    weights = np.zeros((2, 15))
    weights[1, 4], weights[1, 5], weights[1, 13] = math.log(3.0), 1.0, -1.0  # bias of N5; w_16; w_47
    inputs = np.array([[1, 1, 0.5, 0.5], [1, 0, 0.0, 1.0]], dtype=float)
    out = np.empty((2, 3))
    modular.perceptron(weights, inputs, out)
    np.testing.assert_allclose(out, [[0.5, 0.5, 0.5], [0.75, 1 / (1 + math.exp(-1)), 1 / (1 + math.e)]])
    v = params.WHEEL_SPEED_LIMIT
    # target straight ahead of the chassis: full speed on both treels, chassis kept on it
    assert modular.alignment(0.2, -0.2, -0.2) == pytest.approx((-0.2, 0.0, False, v, v))
    # far to the left: hard alignment, turning left (right treel forward)
    turret, mismatch, hard, left, right = modular.alignment(2.0, 0.0, 0.0)
    assert hard and mismatch == pytest.approx(2.0) and right > 0 > left and turret == pytest.approx(-2.0)
