"""Batch sensors: all robots at once equals one robot at a time, computed once per scene.

The per-robot reference is the same code with a single observer (`robots=[i]`), on a copy of
the scene with an empty memo. Scenes are random (fixed seeds), packed like the benchmark's
0.35 m grid, with a touching and an interpenetrating pair, the prey, walls and two lights.
"""
import dataclasses
import math

import numpy as np
import pytest

from sbot_drake.params import CAMERA_RANGE, PREY_RADIUS, SBOT_RADIUS
from sbot_drake.scene import Light
from sbot_drake.sensors import camera
from sbot_drake.sensors.scene_sensor import make_scene
from sbot_drake.sensors.camera import detect, detect_all
from sbot_drake.sensors.light import front_back, front_back_indices, light, light_all
from sbot_drake.sensors.proximity import proximity, proximity_all
from sbot_drake.sensors.sound import sound, sound_all

import vision_reference

SEEDS = (0, 1, 2)
SIZES = (1, 6, 48)


def random_scene(seed: int, num_robots: int, noise: bool):
    rng = np.random.default_rng(seed)
    half = 0.175 * math.sqrt(num_robots) + 0.3  # m: about one robot per 0.35 m square
    xy = rng.uniform(-half, half, (num_robots, 2))
    if num_robots >= 2:
        xy[1] = xy[0] + [2 * SBOT_RADIUS, 0.0]  # touching
    if num_robots >= 4:
        xy[3] = xy[2] + [0.0, 1.5 * SBOT_RADIUS]  # 1.5 cm interpenetration
    return make_scene(
        xy,
        turret_yaw=rng.uniform(-math.pi, math.pi, num_robots),
        chassis_yaw=rng.uniform(-math.pi, math.pi, num_robots),
        led=rng.integers(0, 4, num_robots),  # OFF, RED, GREEN, BLUE
        speaker=rng.random(num_robots) < 0.5,
        prey_xy=rng.uniform(-half, half, 2),
        prey_radius=PREY_RADIUS,
        walls=np.vstack([rng.uniform(-half, half, (3, 4)), [[-half, half + 0.1, half, half + 0.1]]]),
        lights=(Light(np.array([2 * half, 0.3]), 2.0), Light(rng.uniform(-half, half, 2), 0.5)),
        step=seed,
        noise_seed=seed,
        noise_enabled=noise,
    )


CASES = [(seed, n, noise) for seed in SEEDS for n in SIZES for noise in (False, True)]


def fresh(scene):
    """The same scene with an empty memo (nothing computed yet)."""
    return dataclasses.replace(scene)


@pytest.mark.parametrize("seed, num_robots, noise", CASES)
def test_camera_batch_equals_one_observer(seed, num_robots, noise):
    scene = random_scene(seed, num_robots, noise)
    for i in range(num_robots):
        assert detect(scene, i) == detect_all(fresh(scene), CAMERA_RANGE, [i])[0]
    near = CAMERA_RANGE / 2
    assert detect(scene, 0, near) == detect_all(fresh(scene), near, [0])[0]
    if num_robots > 1:
        assert sum(len(detect(scene, i)) for i in range(num_robots)) > num_robots  # rings, not only lights


@pytest.mark.parametrize("seed, num_robots, noise", CASES)
def test_compiled_camera_and_proximity_agree_with_the_numpy_reference(seed, num_robots, noise):
    """The kernels against the numpy implementation they replaced (tests/vision_reference.py):
    the same detections in the same order, ranges and bearings equal to rounding."""
    scene = random_scene(seed, num_robots, noise)
    for near in (CAMERA_RANGE, CAMERA_RANGE / 2):
        compiled, reference = detect_all(fresh(scene), near), vision_reference.detect_all(fresh(scene), near)
        for ours, theirs in zip(compiled, reference, strict=True):
            assert [(d.colour, d.index) for d in ours] == [(d.colour, d.index) for d in theirs]
            np.testing.assert_allclose([(d.range, d.bearing) for d in ours], [(d.range, d.bearing) for d in theirs],
                                       rtol=0, atol=1e-12)
    np.testing.assert_allclose(proximity_all(fresh(scene)), vision_reference.proximity_all(fresh(scene)),
                               rtol=0, atol=1e-12)


@pytest.mark.parametrize("seed, num_robots, noise", CASES)
@pytest.mark.parametrize(
    "reading, reading_all", [(proximity, proximity_all), (light, light_all), (sound, sound_all)]
)
def test_vector_sensors_batch_equals_one_robot(seed, num_robots, noise, reading, reading_all):
    scene = random_scene(seed, num_robots, noise)
    batch = np.array([reading(scene, i) for i in range(num_robots)])
    single = np.array([reading_all(fresh(scene), [i])[0] for i in range(num_robots)])
    np.testing.assert_array_equal(batch, single)
    np.testing.assert_array_equal(batch, reading_all(fresh(scene)))
    assert np.count_nonzero(batch) > 0 or (num_robots == 1 and reading is sound)  # alone: silence


@pytest.mark.parametrize("seed, num_robots, noise", CASES)
def test_front_back_takes_the_light_rows(seed, num_robots, noise):
    scene = random_scene(seed, num_robots, noise)
    for i in range(num_robots):
        front, back = front_back_indices(scene.chassis_yaw[i], scene.turret_yaw[i])
        np.testing.assert_array_equal(front_back(scene, i), light_all(fresh(scene), [i])[0][[front, back]])


def test_noise_block_holds_every_robots_noise_for():
    scene = random_scene(0, 6, noise=True)
    for channel in ("proximity", "camera_range", "sound"):
        block = scene.noise_block(channel)
        assert block.shape[0] == 6 and np.any(block != 0)
        for i in range(6):
            np.testing.assert_array_equal(block[i], scene.noise_for(i, channel))
    quiet = random_scene(0, 6, noise=False)
    np.testing.assert_array_equal(quiet.noise_block("light"), np.zeros((6, 8)))


def test_each_batch_runs_once_per_scene(monkeypatch):
    calls = []

    def counted(scene, *args):
        calls.append(scene)
        return detect_all(scene, *args)

    monkeypatch.setattr(camera, "detect_all", counted)
    scene = random_scene(1, 6, noise=True)
    views = [detect(scene, i) for i in range(6)] + [detect(scene, i) for i in range(6)]
    assert len(calls) == 1 and views[:6] == views[6:]
    detect(scene, 0, CAMERA_RANGE / 2)  # another range is another result
    detect(fresh(scene), 0)  # a copy starts with an empty memo
    assert len(calls) == 3


def test_memo_and_shared_rows():
    scene = random_scene(2, 6, noise=False)
    computed = []
    assert scene.memo("answer", lambda: computed.append(1) or 42) == 42
    assert scene.memo("answer", lambda: computed.append(1) or 0) == 42 and computed == [1]
    row = proximity(scene, 0)
    with pytest.raises(ValueError):
        row[0] = 1.0  # rows are shared by all robots' systems: read-only
    detections = detect(scene, 0)
    detections.clear()  # the caller's own list: the memo keeps its copy
    assert detect(scene, 0) == detect_all(fresh(scene), CAMERA_RANGE, [0])[0]
