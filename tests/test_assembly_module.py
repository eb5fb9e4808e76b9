"""Pure-logic tests of the assembly module (Tuci et al. 2006, Sec. 4.2.1, Algorithm I).

No Drake simulation: `assembly_step` is driven directly with hand-built `Percepts`, the
returned `ModuleState` fed into the next call, t advancing by CONTROL_PERIOD (0.1 s).
Each Algorithm I line is checked through `Action.lines` and the commands it produces.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from sbot_drake import params
from sbot_drake.actuators.gripper import GripperStatus
from sbot_drake.controllers.assembly import (
    NUM_WEIGHTS,
    STATE_SIZE,
    Action,
    Mode,
    ModuleState,
    Percepts,
    assembly_step,
    perceptron,
    sees_red,
    wheel_speed,
)
from sbot_drake.controllers.modular import modular_step
from sbot_drake.scene import Colour

DT = params.CONTROL_PERIOD
BIG = 20.0  # a weight that saturates the logistic function: sigma(20) = 1 - 2e-9
N3 = params.PROXIMITY_FRONT_LEFT
N4 = params.PROXIMITY_FRONT_RIGHT


def sigma(x: float) -> float:
    return 1.0 / (1.0 + math.exp(-x))


def weights(w5=(0, 0, 0, 0, 0), w6=(0, 0, 0, 0, 0), w7=(0, 0, 0, 0, 0)) -> np.ndarray:
    """The 15 weights, output by output: [w_1j, w_2j, w_3j, w_4j, w_bj] for j = 5, 6, 7."""
    return np.array([*w5, *w6, *w7], dtype=float)


# N7 always above 0.5 (bias only): the perceptron always asks to close the gripper.
CLOSE_ALWAYS = weights(w7=(0, 0, 0, 0, BIG))
CLOSE_NEVER = weights(w7=(0, 0, 0, 0, -BIG))


def prox(**readings) -> np.ndarray:
    """15 proximity readings, zero except the given indices (keys 'i<k>')."""
    p = np.zeros(params.PROXIMITY_COUNT)
    for key, value in readings.items():
        p[int(key[1:])] = value
    return p


def percepts(t: float = 0.0, features=(0, 0), proximity=None, status=GripperStatus.OPEN,
             barrier: bool = False) -> Percepts:
    return Percepts(t=t, features=tuple(features),
                    proximity=np.zeros(params.PROXIMITY_COUNT) if proximity is None else proximity,
                    gripper_status=status, barrier=barrier)


GRASPABLE = dict(features=(1, 1), barrier=True)  # a red ring straight ahead, between the teeth


# --- perceptron and wheel speeds ------------------------------------------------------------

def test_perceptron_shape_and_zero_weights():
    out = perceptron(np.zeros(NUM_WEIGHTS), (1, 0, 0.3, 0.7))
    assert NUM_WEIGHTS == 15
    assert out.shape == (3,)
    np.testing.assert_allclose(out, [0.5, 0.5, 0.5])


@pytest.mark.parametrize("j", range(3))
@pytest.mark.parametrize("i", range(5))
def test_perceptron_weight_layout(i, j):
    """Weight 5 j + i connects input i (4 = bias) to output j only."""
    w = np.zeros(NUM_WEIGHTS)
    w[5 * j + i] = 2.0
    inputs = np.array([0.0, 0.0, 0.0, 0.0])
    if i < 4:
        inputs[i] = 1.0
    expected = np.full(3, 0.5)
    expected[j] = sigma(2.0)
    np.testing.assert_allclose(perceptron(w, inputs), expected)
    if i < 4:  # the weight is multiplied by its input: input 0 -> output 0.5
        np.testing.assert_allclose(perceptron(w, np.zeros(4)), np.full(3, 0.5))


def test_perceptron_hand_computed():
    w = weights(w5=(1.0, -2.0, 0.5, 3.0, -1.0), w6=(0.0, 4.0, -1.0, 0.0, 0.5), w7=(-3.0, 0.0, 0.0, 2.0, 0.25))
    n1, n2, n3, n4 = 1.0, 1.0, 0.4, 0.2
    expected = [
        sigma(1.0 * n1 - 2.0 * n2 + 0.5 * n3 + 3.0 * n4 - 1.0),  # -1.2
        sigma(4.0 * n2 - 1.0 * n3 + 0.5),  # 4.1
        sigma(-3.0 * n1 + 2.0 * n4 + 0.25),  # -2.35
    ]
    np.testing.assert_allclose(perceptron(w, (n1, n2, n3, n4)), expected)
    np.testing.assert_allclose(expected, [sigma(-1.2), sigma(4.1), sigma(-2.35)])


def test_perceptron_bias_only():
    w = weights(w5=(0, 0, 0, 0, math.log(3.0)), w6=(0, 0, 0, 0, -math.log(3.0)), w7=(0, 0, 0, 0, 0))
    for inputs in [(0, 0, 0, 0), (1, 1, 1, 1), (1, 0, 0.5, 0.2)]:
        np.testing.assert_allclose(perceptron(w, inputs), [0.75, 0.25, 0.5])


def test_perceptron_accepts_matrix_shaped_weights():
    w = np.arange(NUM_WEIGHTS, dtype=float) / 10 - 0.7
    np.testing.assert_allclose(perceptron(w.reshape(3, 5), (1, 0, 0.2, 0.1)), perceptron(w, (1, 0, 0.2, 0.1)))


def test_wheel_speed_endpoints_and_linearity():
    assert wheel_speed(0.0) == pytest.approx(-6.5)
    assert wheel_speed(0.5) == pytest.approx(0.0)
    assert wheel_speed(1.0) == pytest.approx(6.5)
    assert wheel_speed(0.75) == pytest.approx(3.25)
    assert params.WHEEL_SPEED_LIMIT == 6.5


def test_sees_red():
    assert not sees_red((0, 0))
    assert sees_red((1, 0))
    assert sees_red((0, 1))
    assert sees_red((1, 1))


# --- Algorithm I, line by line ----------------------------------------------------------------

def test_line_1_ring_blue_and_lines_of_a_plain_step():
    action, state = assembly_step(CLOSE_NEVER, percepts(), ModuleState())
    assert action.led == Colour.BLUE
    assert action.lines == ("I.1", "I.3", "I.4", "I.5", "I.17")
    assert not action.gripper_close
    assert action.turret_angle == 0.0
    assert state.mode == Mode.ASSEMBLY and not state.grasping


def test_line_3_features_are_n1_n2():
    w = weights(w5=(BIG, 0, 0, 0, -BIG / 2), w6=(0, BIG, 0, 0, -BIG / 2))
    for features in [(0, 0), (1, 0), (0, 1), (1, 1)]:
        action, _ = assembly_step(w, percepts(features=features), ModuleState())
        assert action.left == pytest.approx(6.5 if features[0] else -6.5, abs=1e-3)
        assert action.right == pytest.approx(6.5 if features[1] else -6.5, abs=1e-3)


def test_line_4_n3_is_front_left_proximity():
    """Only w_35 is set: N5 (left wheel) follows proximity[1], N6 stays 0.5."""
    assert N3 == 1
    w = weights(w5=(0, 0, 4.0, 0, 0))
    quiet, _ = assembly_step(w, percepts(), ModuleState())
    near, _ = assembly_step(w, percepts(proximity=prox(i1=0.5)), ModuleState())
    assert quiet.left == pytest.approx(0.0) and quiet.right == pytest.approx(0.0)
    assert near.left == pytest.approx(wheel_speed(sigma(4.0 * 0.5)))
    assert near.right == pytest.approx(0.0)


def test_line_4_n4_is_front_right_proximity():
    """Only w_46 is set: N6 (right wheel) follows proximity[14], N5 stays 0.5."""
    assert N4 == 14
    w = weights(w6=(0, 0, 0, 4.0, 0))
    near, _ = assembly_step(w, percepts(proximity=prox(i14=0.25)), ModuleState())
    assert near.left == pytest.approx(0.0)
    assert near.right == pytest.approx(wheel_speed(sigma(4.0 * 0.25)))


def test_line_4_other_proximity_sensors_are_ignored():
    w = weights(w5=(1, -1, 4.0, 2.0, 0.3), w6=(-1, 1, -2.0, 4.0, -0.3), w7=(0, 0, 3.0, 3.0, -1.0))
    base = np.zeros(params.PROXIMITY_COUNT)
    base[N3], base[N4] = 0.3, 0.6
    reference, _ = assembly_step(w, percepts(proximity=base), ModuleState())
    others = [k for k in range(params.PROXIMITY_COUNT) if k not in (N3, N4)]
    for k in others:
        p = base.copy()
        p[k] = 1.0
        action, _ = assembly_step(w, percepts(proximity=p), ModuleState())
        assert action == reference, f"proximity[{k}] changed the output"
    p = base.copy()
    p[others] = 1.0
    assert assembly_step(w, percepts(proximity=p), ModuleState())[0] == reference


def test_lines_5_to_8_close_when_n7_red_and_barrier():
    action, state = assembly_step(CLOSE_ALWAYS, percepts(**GRASPABLE), ModuleState())
    assert action.gripper_close
    assert action.lines == ("I.1", "I.3", "I.4", "I.5", "I.8", "I.17")
    assert action.led == Colour.BLUE
    assert state.grasping  # line 8: the outcome is checked at the next step
    assert state.mode == Mode.ASSEMBLY


@pytest.mark.parametrize("case", ["n7_low", "no_red", "no_barrier"])
def test_line_6_each_condition_false_prevents_closing(case):
    w = CLOSE_NEVER if case == "n7_low" else CLOSE_ALWAYS
    features = (0, 0) if case == "no_red" else (1, 1)
    barrier = case != "no_barrier"
    action, state = assembly_step(w, percepts(features=features, barrier=barrier), ModuleState())
    assert not action.gripper_close
    assert "I.8" not in action.lines
    assert not state.grasping


def test_line_6_n7_threshold_is_strict():
    """sigma_7 = 0.5 exactly (all weights 0) is not above 0.5: no grasp."""
    action, state = assembly_step(np.zeros(NUM_WEIGHTS), percepts(**GRASPABLE), ModuleState())
    assert not action.gripper_close and not state.grasping


def test_line_6_n7_from_inputs():
    """N7 driven by N1 (a red object to the left) rather than by the bias."""
    w = weights(w7=(BIG, 0, 0, 0, -BIG / 2))
    assert assembly_step(w, percepts(features=(1, 0), barrier=True), ModuleState())[0].gripper_close
    assert not assembly_step(w, percepts(features=(0, 1), barrier=True), ModuleState())[0].gripper_close


def test_lines_10_to_12_connection_hands_over_to_transport():
    _, state = assembly_step(CLOSE_ALWAYS, percepts(t=4.0, **GRASPABLE), ModuleState(turret_command=0.7))
    assert state.grasping
    t = 4.0 + DT
    action, state = assembly_step(CLOSE_ALWAYS, percepts(t=t, status=GripperStatus.CONNECTED, **GRASPABLE), state)
    assert action.lines == ("I.10", "I.11", "I.12")
    assert action.led == Colour.RED
    assert action.gripper_close  # kept closed
    assert action.left == 0.0 and action.right == 0.0
    assert state.mode == Mode.WAITING
    assert state.connected_at == pytest.approx(t)
    assert not state.grasping
    assert state.turret_command == 0.0
    assert state.stagnant_steps == 0 and state.recovery_steps == 0


@pytest.mark.parametrize("status", [GripperStatus.CLOSED_EMPTY, GripperStatus.OPEN])
def test_line_14_failed_grasp_reopens_and_restarts(status):
    w = weights(w5=(0, 0, 0, 0, 1.0), w6=(0, 0, 0, 0, -1.0), w7=(0, 0, 0, 0, BIG))
    _, state = assembly_step(w, percepts(t=1.0, **GRASPABLE), ModuleState())
    assert state.grasping
    action, state = assembly_step(w, percepts(t=1.1, status=status, **GRASPABLE), state)
    assert action.lines == ("I.10", "I.14")
    assert not action.gripper_close  # line 14: open gripper
    assert action.led == Colour.BLUE
    assert not state.grasping
    assert state.mode == Mode.ASSEMBLY
    assert state.connected_at == -1.0
    # the next step restarts the procedure: the perceptron runs again (lines 3-5, 17)
    action, state = assembly_step(w, percepts(t=1.2, features=(1, 0)), state)
    assert action.lines == ("I.1", "I.3", "I.4", "I.5", "I.17")
    assert action.left == pytest.approx(wheel_speed(sigma(1.0)))
    assert action.right == pytest.approx(wheel_speed(sigma(-1.0)))
    assert not state.grasping


def test_line_17_wheels_are_scaled_n5_n6():
    w = weights(w5=(0.5, -1.0, 2.0, 0.0, 0.2), w6=(-0.7, 0.3, 0.0, 1.5, -0.4), w7=(0, 0, 0, 0, -BIG))
    inputs = (1, 0, 0.2, 0.9)
    p = percepts(features=inputs[:2], proximity=prox(i1=inputs[2], i14=inputs[3]))
    n5, n6, _ = perceptron(w, inputs)
    action, _ = assembly_step(w, p, ModuleState())
    assert action.left == pytest.approx((2 * n5 - 1) * 6.5)
    assert action.right == pytest.approx((2 * n6 - 1) * 6.5)
    assert action.lines[-1] == "I.17"


def test_line_17_wheels_saturate_at_the_limit():
    w = weights(w5=(0, 0, 0, 0, BIG), w6=(0, 0, 0, 0, -BIG))
    action, _ = assembly_step(w, percepts(), ModuleState())
    assert action.left == pytest.approx(6.5, abs=1e-6)
    assert action.right == pytest.approx(-6.5, abs=1e-6)


@pytest.mark.parametrize("t", [params.LIFESPAN, params.LIFESPAN + 5.0])
def test_line_19_lifespan_expires(t):
    assert params.LIFESPAN == 300.0
    w = weights(w5=(0, 0, 0, 0, BIG), w6=(0, 0, 0, 0, BIG), w7=(0, 0, 0, 0, BIG))
    action, state = assembly_step(w, percepts(t=t, **GRASPABLE), ModuleState(grasping=True))
    assert action.lines == ("I.19",)
    assert action.left == 0.0 and action.right == 0.0
    assert not action.gripper_close
    assert action.led == Colour.BLUE
    assert state.mode == Mode.EXPIRED and not state.grasping
    # the expired, never connected s-bot stands still with an open gripper and a blue ring
    action, after = modular_step(w, percepts(t=t + DT, **GRASPABLE), state)
    assert (action.left, action.right, action.gripper_close, action.led) == (0.0, 0.0, False, Colour.BLUE)
    assert after.mode == Mode.EXPIRED


def test_just_before_lifespan_still_runs():
    w = weights(w5=(0, 0, 0, 0, BIG), w6=(0, 0, 0, 0, BIG))
    action, state = assembly_step(w, percepts(t=params.LIFESPAN - DT), ModuleState())
    assert "I.19" not in action.lines and state.mode == Mode.ASSEMBLY
    assert action.left == pytest.approx(6.5, abs=1e-6)


def test_multi_step_sequence_fail_then_connect():
    """Approach, grasp, fail, retry, connect: the whole loop through modular_step."""
    w = weights(w5=(0, 0, 0, 0, BIG), w6=(0, 0, 0, 0, BIG), w7=(0, 0, 0, 0, BIG))
    script = [  # (percept kwargs, expected lines' marker)
        (dict(), "I.17"),
        (dict(features=(1, 1)), "I.17"),
        (dict(features=(1, 1), barrier=True), "I.8"),
        (dict(features=(1, 1), barrier=True, status=GripperStatus.CLOSED_EMPTY), "I.14"),
        (dict(features=(1, 1), barrier=True), "I.8"),
        (dict(features=(1, 1), barrier=True, status=GripperStatus.CONNECTED), "I.12"),
    ]
    state = ModuleState()
    for k, (kwargs, marker) in enumerate(script):
        action, state = modular_step(w, percepts(t=k * DT, **kwargs), state)
        assert marker in action.lines, (k, action.lines)
    assert state.mode == Mode.WAITING
    assert state.connected_at == pytest.approx(5 * DT)


# --- ModuleState --------------------------------------------------------------------------

def test_module_state_defaults():
    s = ModuleState()
    assert s.mode == Mode.ASSEMBLY and not s.grasping
    assert s.connected_at == -1.0 and s.probe_until == -1.0
    assert STATE_SIZE == 10 == len(s.to_vector())


@pytest.mark.parametrize("state", [
    ModuleState(),
    ModuleState(Mode.WAITING, True, 3, 2, -7.25, 1.5, 12.3, 40.0),
    ModuleState(mode=Mode.TRANSPORT, turret_command=2 * math.pi + 0.1, alpha=-3.0, connected_at=0.0),
    ModuleState(mode=Mode.EXPIRED, connected_at=99.9),
    ModuleState(mode=Mode.DISABLED),
])
def test_module_state_vector_round_trip(state):
    v = state.to_vector()
    assert v.dtype == float and v.shape == (STATE_SIZE,)
    back = ModuleState.from_vector(v)
    assert back == state
    assert isinstance(back.mode, Mode) and isinstance(back.grasping, bool)
    assert isinstance(back.stagnant_steps, int) and isinstance(back.recovery_steps, int)


def test_module_state_from_slightly_perturbed_vector():
    v = ModuleState(Mode.TRANSPORT, True, 4, 1).to_vector() + np.array([0.2, -0.3, 0.1, -0.2, 0, 0, 0, 0, 0, 0])
    assert ModuleState.from_vector(v) == ModuleState(Mode.TRANSPORT, True, 4, 1)


def test_action_defaults():
    a = Action()
    assert (a.left, a.right, a.turret_angle, a.gripper_close, a.led, a.lines) == (0.0, 0.0, 0.0, False, Colour.BLUE, ())
