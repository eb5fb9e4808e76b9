"""world/scene (scene_snapshot.py) in a real diagram: poses, walls as the boxes Drake collides
with, and the corridor's light bulb seen from everywhere."""
import math

import numpy as np
import pytest

from conftest import scenario
from sbot_drake import params
from sbot_drake.scene import Colour
from sbot_drake.trial import TrialRunner
from sbot_drake.world import place_bodies


@pytest.fixture(scope="module")
def corridor_runner():
    runner = TrialRunner(scenario("""
        arena: corridor
        noise: false
        robots:
          - {x: 0.5, y: 0.5}
    """), record=("proximity", "light", "camera_nearest"))  # builds these sensors (the scripted s-bot reads none)
    runner.reset(0)
    return runner


def _sensor(runner, role, port):
    system = runner.simulation.sbots[0].sensors[role]
    return system.GetOutputPort(port).Eval(system.GetMyContextFromRoot(runner.context))


def test_scene_poses_follow_the_plant(corridor_runner):
    place_bodies(corridor_runner.world, corridor_runner.context, np.array([[1.2, 0.3, 2.0]]))
    scene = corridor_runner.scene()
    assert scene.robot_xy[0] == pytest.approx([1.2, 0.3])
    assert scene.chassis_yaw[0] == pytest.approx(2.0)
    assert scene.turret_yaw[0] == pytest.approx(2.0)


def test_infrared_sees_the_wall_face_not_its_centre_line(corridor_runner):
    # The bottom wall's box spans y in [-0.01, 0.01]: a body touching its face (centre at
    # y = 0.01 + R), gripper towards it, reads 1 on the front sensor; 5 cm off the face it
    # reads (1 - 0.05 / 0.15)^2 = 0.444.
    for gap, expected in ((0.0, 1.0), (0.05, (1 - 0.05 / params.PROXIMITY_RANGE) ** 2)):
        y = params.WALL_THICKNESS / 2 + params.SBOT_RADIUS + gap
        place_bodies(corridor_runner.world, corridor_runner.context, np.array([[2.0, y, -math.pi / 2]]))
        assert _sensor(corridor_runner, "proximity", "proximity")[0] == pytest.approx(expected, abs=1e-9)


def test_the_corridor_light_is_seen_from_everywhere_in_the_corridor(corridor_runner):
    r = params.SBOT_RADIUS + params.WALL_THICKNESS / 2
    for x in np.linspace(r, params.CORRIDOR_LENGTH - r - 0.02, 25):
        for y in np.linspace(r, params.CORRIDOR_WIDTH - r, 5):
            for yaw in (0.0, 2.0):
                place_bodies(corridor_runner.world, corridor_runner.context, np.array([[x, y, yaw]]))
                detections = _sensor(corridor_runner, "camera", "detections")
                assert any(d.colour == Colour.LIGHT for d in detections), (x, y, yaw)
