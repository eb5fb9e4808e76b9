"""Feature extraction (N1, N2) of Appendix A.1: every case the prose describes."""
import math

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import DiagramBuilder

from sbot_drake.params import FEATURE_COLLISION_DISTANCE, FEATURE_RED_FIELD
from sbot_drake.scene import Colour
from sbot_drake.sensors.scene_sensor import make_scene
from sbot_drake.sensors.camera import Camera, Detection, detect
from sbot_drake.sensors.features import FeatureExtraction, extract_features


def red(range_, degrees):
    return Detection(range_, math.radians(degrees), Colour.RED, 1)


def blue(range_, degrees):
    return Detection(range_, math.radians(degrees), Colour.BLUE, 2)


@pytest.mark.parametrize(
    "detections, expected",
    [
        ([], (0, 0)),  # (a) no object
        ([Detection(0.4, 0.0, Colour.GREEN, 1), Detection(3.0, 0.0, Colour.LIGHT, -1)], (0, 0)),  # (a)
        ([blue(0.4, 0), blue(0.6, 30)], (0, 0)),  # (b) only blue objects
        ([blue(0.3, 40), red(0.5, 0)], (0, 0)),  # (c) a blue one nearer, in the red's direction (beta <= 45)
        ([blue(0.2, 44), red(0.5, -40)], (0, 0)),  # (c) beta 84 deg, but nearer than D = 0.25 m and ahead
        ([blue(0.3, 44), red(0.5, -40)], (0, 1)),  # ... beyond D it does not matter: red to the right
        ([blue(0.2, 120), red(0.5, 0)], (1, 1)),  # near but beside/behind: no collision risk ahead
        ([blue(0.3, 60), red(0.5, 0)], (1, 1)),  # nearer but aside (beta 60) and beyond D: ignored
        ([blue(0.3, 10), red(0.5, 40)], (0, 0)),  # beta 30 deg: hides the red
        ([red(0.5, 30)], (1, 0)),  # red to the left
        ([red(0.5, -30)], (0, 1)),  # red to the right
        ([red(0.5, 5)], (1, 1)),  # red ahead
        ([red(0.5, -10)], (1, 1)),  # on the far cone's edge
        ([red(0.5, 20), blue(0.7, 0)], (1, 0)),  # blue farther than the red: Fig. 17 rules
        ([red(0.2, 20)], (1, 1)),  # red near (< D) with 20 deg offset: ahead
        ([red(0.2, -29)], (1, 1)),
        ([red(0.2, 35)], (1, 0)),  # near but beyond 30 deg: left
        ([red(0.3, 60)], (0, 0)),  # red outside +-45 deg is ignored ...
        ([red(0.3, -60), blue(0.4, 0)], (0, 0)),  # ... so only blue remains
        ([red(0.3, 60), red(0.5, -20)], (0, 1)),  # ... and the nearest red IN the field counts
        ([red(0.3, 60), blue(0.4, 0), red(0.5, 0)], (0, 0)),  # blue nearer than the field's red
        ([blue(0.3, 175), red(0.5, -40)], (0, 1)),  # beta wraps: 215 deg = -145 deg, aside
    ],
)
def test_rules(detections, expected):
    assert extract_features(detections) == expected


def test_collision_distance_switches_the_ahead_cone():
    just_inside = FEATURE_COLLISION_DISTANCE - 1e-3
    assert extract_features([red(just_inside, 20)]) == (1, 1)
    assert extract_features([red(FEATURE_COLLISION_DISTANCE, 20)]) == (1, 0)


def test_field_edge_is_included():
    assert extract_features([Detection(0.5, FEATURE_RED_FIELD, Colour.RED, 1)]) == (1, 0)


def test_from_camera_detections():
    # The red prey 0.6 m ahead-left at 30 deg of the turret; a blue s-bot behind, farther.
    scene = make_scene(
        [[0, 0], [-0.8, 0]], led=Colour.BLUE,
        prey_xy=0.6 * np.array([math.cos(math.radians(30)), math.sin(math.radians(30))]), prey_radius=0.1,
    )
    assert extract_features(detect(scene, 0)) == (1, 0)


def test_feature_extraction_system():
    system = FeatureExtraction(3)
    assert system.get_name() == "sbot3/features"
    context = system.CreateDefaultContext()
    system.get_input_port().FixValue(context, AbstractValue.Make([red(0.5, -30)]))
    np.testing.assert_array_equal(system.GetOutputPort("features").Eval(context), [0, 1])


def test_camera_feeds_feature_extraction_in_a_diagram():
    builder = DiagramBuilder()
    camera = builder.AddSystem(Camera(0))
    features = builder.AddSystem(FeatureExtraction(0))
    builder.Connect(camera.GetOutputPort("detections"), features.get_input_port())
    builder.ExportInput(camera.get_input_port(), "scene")
    builder.ExportOutput(features.GetOutputPort("features"), "features")
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    scene = make_scene([[0, 0]], prey_xy=np.array([0.5, 0.0]), prey_radius=0.1)  # red prey ahead
    diagram.get_input_port().FixValue(context, scene)
    np.testing.assert_array_equal(diagram.get_output_port().Eval(context), [1, 1])


def test_blue_angle_edge():
    from sbot_drake.params import FEATURE_BLUE_ANGLE

    edge = math.degrees(FEATURE_BLUE_ANGLE)
    assert extract_features([blue(0.3, edge - 0.5), red(0.5, 0)]) == (0, 0)
    assert extract_features([blue(0.3, edge + 0.5), red(0.5, 0)]) == (1, 1)
