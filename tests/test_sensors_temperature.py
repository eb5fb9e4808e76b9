"""Binary temperature sensor: zones, overlaps, default outside every zone."""
import numpy as np
import pytest
from pydrake.common.value import AbstractValue

from sbot_drake.scene import TemperatureZone
from sbot_drake.sensors.scene_sensor import make_scene
from sbot_drake.sensors.temperature import TemperatureSensor, temperature

# A corridor x in [0, 4): low temperature from x = 2 on, and a high island in it at [3, 3.5).
ZONES = (TemperatureZone(2.0, 4.0, -0.5, 0.5, 0), TemperatureZone(3.0, 3.5, -0.5, 0.5, 1))


@pytest.mark.parametrize(
    "x, expected",
    [(1.0, 1.0), (2.0, 0.0), (2.5, 0.0), (3.2, 1.0), (3.5, 0.0), (4.5, 1.0)],
)
def test_zones_overlap_last_wins(x, expected):
    scene = make_scene([[x, 0.0]], zones=ZONES)
    np.testing.assert_array_equal(temperature(scene, 0), [expected])


def test_default_temperature_outside_zones():
    scene = make_scene([[0.0, 0.0], [2.5, 0.0]], zones=ZONES, default_temperature=0)
    assert temperature(scene, 0)[0] == 0.0
    assert temperature(scene, 1)[0] == 0.0


def test_temperature_system():
    system = TemperatureSensor(1)
    assert system.get_name() == "sbot1/temperature"
    context = system.CreateDefaultContext()
    system.get_input_port().FixValue(context, AbstractValue.Make(make_scene([[0, 0], [3.2, 0]], zones=ZONES)))
    np.testing.assert_array_equal(system.GetOutputPort("temperature").Eval(context), [1.0])
