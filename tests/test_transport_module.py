"""Pure-logic tests of the transport module (Tuci et al. 2006, Sec. 4.2.2, Algorithm II), of
the collective start rule (Sec. 4.4 proposal) and of `modular_step`'s dispatch.

No Drake simulation: `transport_step` / `modular_step` are driven directly with hand-built
`Percepts`, the returned `ModuleState` fed into the next call, t advancing by 0.1 s.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from sbot_drake import params
from sbot_drake.actuators.gripper import GripperStatus
from sbot_drake.controllers.assembly import NUM_WEIGHTS, Mode, ModuleState, Percepts
from sbot_drake.controllers.modular import modular_step
from sbot_drake.controllers.transport import sees_blue, stalled, target_direction, transport_step
from sbot_drake.scene import Colour
from sbot_drake.sensors.camera import Detection

DT = params.CONTROL_PERIOD
V = params.WHEEL_SPEED_LIMIT
HARD = params.HARD_ALIGNMENT_ANGLE
PROBE_START = params.PROBE_PERIOD  # the first probe instant (t = 0 is not one)


def light(bearing: float, rng: float = 2.0, index: int = -1) -> Detection:
    return Detection(rng, bearing, Colour.LIGHT, index)


def blue(bearing: float = 1.0, rng: float = 0.4, index: int = 3) -> Detection:
    return Detection(rng, bearing, Colour.BLUE, index)


def red(bearing: float = 0.5, rng: float = 0.3, index: int = 6) -> Detection:
    return Detection(rng, bearing, Colour.RED, index)


TREEL_STALL = (0.6 * params.STAGNATION_TRACTION_FORCE, 0.6 * params.STAGNATION_TRACTION_FORCE, 0.0)
TURRET_STALL = (0.0, 0.0, 1.2 * params.STAGNATION_TURRET_TORQUE)
FREE = (0.0, 0.0, 0.0)


def percepts(t: float = 10.0, detections=(), torques=FREE, turret_angle: float = 0.0) -> Percepts:
    return Percepts(t=t, features=(0, 0), proximity=np.zeros(params.PROXIMITY_COUNT),
                    gripper_status=GripperStatus.CONNECTED, barrier=True,
                    detections=tuple(detections), torques=np.array(torques, dtype=float),
                    turret_angle=turret_angle)


def connected(mode: Mode = Mode.TRANSPORT, **kwargs) -> ModuleState:
    """The state of an s-bot that connected at t = 1 s."""
    base = dict(mode=mode, connected_at=1.0, turret_command=0.0, alpha=0.0)
    base.update(kwargs)
    return ModuleState(**base)


def run(state: ModuleState, steps: int, start_step: int, rule: str = "paper", **kwargs):
    """`steps` calls of transport_step from control step `start_step`; the same percept kwargs
    each step (t = k * DT). Returns the actions and the final state."""
    actions = []
    for k in range(start_step, start_step + steps):
        action, state = transport_step(percepts(t=k * DT, **kwargs), state, rule)
        actions.append(action)
    return actions, state


def assert_moving_red(action):
    assert action.gripper_close and action.led == Colour.RED


# --- helpers of Algorithm II ------------------------------------------------------------------

def test_sees_blue():
    assert not sees_blue(percepts())
    assert not sees_blue(percepts(detections=[red(), light(0.0)]))
    assert sees_blue(percepts(detections=[red(), blue()]))


def test_stalled_thresholds():
    assert not stalled(percepts(torques=FREE))
    f, tau = params.STAGNATION_TRACTION_FORCE, params.STAGNATION_TURRET_TORQUE
    assert stalled(percepts(torques=(0.51 * f, 0.51 * f, 0)))  # the traction force is the sum
    assert stalled(percepts(torques=(1.01 * f, 0, 0)))
    assert stalled(percepts(torques=(0, 1.01 * f, 0)))
    assert stalled(percepts(torques=(-0.6 * f, -0.6 * f, 0)))  # pushing backwards counts too
    assert stalled(percepts(torques=(0, 0, 1.01 * tau)))
    assert stalled(percepts(torques=(0, 0, -1.01 * tau)))
    assert not stalled(percepts(torques=(0.5 * f, 0.5 * f, tau)))  # at the threshold: not above it
    assert not stalled(percepts(torques=(0.99 * f, -0.99 * f, 0.99 * tau)))  # turning on the spot: not stalled


# --- line 1, paper rule ---------------------------------------------------------------------

def test_line_1_paper_rule_waits_while_blue_is_seen():
    state = connected(Mode.WAITING, turret_command=0.8, stagnant_steps=3)
    actions, state = run(state, 20, 100, detections=[blue(), light(0.5)], torques=TREEL_STALL)
    for action in actions:
        assert action.lines == ("II.1",)
        assert action.left == 0.0 and action.right == 0.0
        assert action.led == Colour.RED and action.gripper_close
        assert action.turret_angle == 0.8  # held at the last command
    assert state.mode == Mode.WAITING
    assert state.stagnant_steps == 0 and state.recovery_steps == 0
    assert state.turret_command == 0.8


def test_line_1_paper_rule_ignores_probe_instants():
    state = connected(Mode.WAITING)
    step = round(PROBE_START / DT)
    actions, state = run(state, 3, step - 1, detections=[blue(), light(0.0)])
    assert all(a.lines == ("II.1",) for a in actions)
    assert state.mode == Mode.WAITING and state.probe_until == -1.0


def test_line_1_no_blue_starts_transport_and_moves():
    state = connected(Mode.WAITING)
    action, state = transport_step(percepts(detections=[red(), light(0.0)]), state, "paper")
    assert state.mode == Mode.TRANSPORT
    assert "II.1" not in action.lines and "II.3" in action.lines
    assert action.left == pytest.approx(V) and action.right == pytest.approx(V)
    assert_moving_red(action)
    # once transporting, a blue object in view no longer stops it (line 1 is before the loop)
    action, state = transport_step(percepts(t=10.1, detections=[blue(), light(0.0)]), state, "paper")
    assert state.mode == Mode.TRANSPORT and action.left == pytest.approx(V)


# --- line 3 and the turret command -------------------------------------------------------------

def test_line_3_target_is_nearest_light():
    detections = [red(bearing=2.0, rng=0.1), light(1.0, rng=3.0, index=-1), blue(bearing=-2.0, rng=0.2),
                  light(-0.4, rng=1.5, index=-2)]
    assert target_direction(percepts(detections=detections), last=2.5) == -0.4
    _, state = transport_step(percepts(detections=detections), connected(), "paper")
    assert state.alpha == -0.4


def test_line_3_without_light_keeps_alpha():
    assert target_direction(percepts(detections=[red(), blue()]), last=1.25) == 1.25
    action, state = transport_step(percepts(detections=[red()]), connected(alpha=0.3, turret_command=-0.3), "paper")
    assert state.alpha == 0.3
    assert action.turret_angle == pytest.approx(-0.3)


@pytest.mark.parametrize("alpha", [0.0, 0.5, -1.2, 3.0, -3.0])
def test_turret_command_is_minus_alpha(alpha):
    action, state = transport_step(percepts(detections=[light(alpha)]), connected(), "paper")
    assert action.turret_angle == pytest.approx(-alpha)
    assert state.turret_command == pytest.approx(-alpha)


def test_turret_command_unwraps_across_pi():
    """Light slightly behind: alpha flips between -pi+e and pi-e; the command moves by 2e,
    not by 2 pi."""
    e = 0.05
    state = connected(turret_command=math.pi - 0.1)
    action, state = transport_step(percepts(detections=[light(-(math.pi - e))]), state, "paper")
    assert action.turret_angle == pytest.approx(math.pi - e)
    action, state = transport_step(percepts(t=10.1, detections=[light(math.pi - e)]), state, "paper")
    assert action.turret_angle == pytest.approx(math.pi + e)  # = -(pi - e) + 2 pi
    assert abs(action.turret_angle - (math.pi - e)) < 0.2
    action, state = transport_step(percepts(t=10.2, detections=[light(-(math.pi - e))]), state, "paper")
    assert action.turret_angle == pytest.approx(math.pi - e)


def test_turret_command_stays_on_its_turn():
    """A command more than one turn away from 0 keeps its turn count (unwrapped)."""
    state = connected(turret_command=2 * math.pi + 0.1)
    action, _ = transport_step(percepts(detections=[light(-0.2)]), state, "paper")
    assert action.turret_angle == pytest.approx(2 * math.pi + 0.2)
    state = connected(turret_command=-2 * math.pi - 3.0)
    action, _ = transport_step(percepts(detections=[light(3.1)]), state, "paper")
    assert action.turret_angle == pytest.approx(-2 * math.pi - 3.1)


# --- lines 4 and 6: stagnation and recovery ----------------------------------------------------

@pytest.mark.parametrize("torques", [TREEL_STALL, TURRET_STALL, (0.0, -1.2 * params.STAGNATION_TRACTION_FORCE, 0.0)])
def test_lines_4_6_stagnation_triggers_recovery(torques):
    n, r = params.STAGNATION_STEPS, params.RECOVERY_STEPS
    state = connected()
    actions, state = run(state, n - 1, 100, detections=[light(0.0)], torques=torques)
    for a in actions:  # not yet stagnant: normal motion
        assert "II.6" not in a.lines and a.left == pytest.approx(V)
    assert state.stagnant_steps == n - 1
    # the n-th consecutive stalled step: recovery move starts (line 4 -> 6)
    action, state = transport_step(percepts(t=(100 + n - 1) * DT, detections=[light(0.0)], torques=torques), state)
    assert action.lines == ("II.3", "II.4", "II.6")
    assert action.left == action.right == params.RECOVERY_WHEEL_SPEED
    assert_moving_red(action)
    assert state.recovery_steps == r - 1 and state.stagnant_steps == 0
    # it lasts RECOVERY_STEPS steps in all, whatever the readings, then normal motion again
    actions, state = run(state, r - 1, 100 + n, detections=[light(0.0)], torques=FREE)
    for a in actions:
        assert a.lines == ("II.3", "II.6")
        assert a.left == a.right == params.RECOVERY_WHEEL_SPEED
    assert state.recovery_steps == 0
    # then it stands until the next beat of the trial clock (stalled at 10.4 s, backed off
    # by 10.9 s: resumes at 12.0 s with RECOVERY_BEAT = 2 s), so stalled s-bots resume together
    assert state.resume_at == pytest.approx(math.ceil((100 + n - 1 + r) * DT / params.RECOVERY_BEAT) * params.RECOVERY_BEAT)
    k = 100 + n - 1 + r
    while k * DT < state.resume_at - 1e-9:
        action, state = transport_step(percepts(t=k * DT, detections=[light(0.0)], torques=TREEL_STALL), state)
        assert action.lines == ("II.3", "II.6") and action.left == action.right == 0.0
        k += 1
    assert k * DT == pytest.approx(state.resume_at)
    action, state = transport_step(percepts(t=k * DT, detections=[light(0.0)]), state)
    assert action.lines == ("II.3", "II.4", "II.7", "II.11")
    assert action.left == pytest.approx(V) and action.right == pytest.approx(V)


def test_recovery_counts_steps_even_when_still_stalled():
    n, r = params.STAGNATION_STEPS, params.RECOVERY_STEPS
    actions, state = run(connected(), n + r, 100, detections=[light(0.0)], torques=TREEL_STALL)
    backs = [a.left == params.RECOVERY_WHEEL_SPEED for a in actions]
    assert backs == [False] * (n - 1) + [True] * r + [False]
    assert params.RECOVERY_WHEEL_SPEED == pytest.approx(-0.5 * V)


def test_interrupted_stall_never_recovers():
    n = params.STAGNATION_STEPS
    pattern = ([TREEL_STALL] * (n - 1) + [FREE]) * 3 + [TURRET_STALL] * (n - 1)
    state = connected()
    for k, torques in enumerate(pattern):
        action, state = transport_step(percepts(t=(100 + k) * DT, detections=[light(0.0)], torques=torques), state)
        assert "II.6" not in action.lines
        assert action.left == pytest.approx(V)
    assert state.stagnant_steps == n - 1


# --- lines 7-11: alignment ----------------------------------------------------------------

@pytest.mark.parametrize("alpha, turret_angle", [(1.0, 0.0), (0.0, 1.0), (2.5, 0.3), (-0.5, 2.0), (math.pi, 0.0)])
def test_line_9_hard_alignment_turns_left_towards_the_light(alpha, turret_angle):
    mismatch = math.remainder(alpha + turret_angle, 2 * math.pi)
    if mismatch <= -math.pi + 1e-12:
        mismatch += 2 * math.pi
    assert mismatch > HARD
    action, _ = transport_step(percepts(detections=[light(alpha)], turret_angle=turret_angle), connected())
    assert action.lines == ("II.3", "II.4", "II.7", "II.9")
    assert action.right > 0 > action.left  # on the spot, counter-clockwise
    assert action.right == pytest.approx(-action.left)
    assert action.right == pytest.approx(min(params.HARD_ALIGNMENT_GAIN * mismatch, V))
    assert_moving_red(action)


@pytest.mark.parametrize("alpha, turret_angle", [(-1.0, 0.0), (0.0, -1.0), (3.0, 1.0), (-2.0, -0.5)])
def test_line_9_hard_alignment_turns_right_towards_the_light(alpha, turret_angle):
    mismatch = math.remainder(alpha + turret_angle, 2 * math.pi)  # (3, 1) wraps to -2.28
    assert mismatch < -HARD
    action, _ = transport_step(percepts(detections=[light(alpha)], turret_angle=turret_angle), connected())
    assert "II.9" in action.lines
    assert action.left > 0 > action.right
    assert action.left == pytest.approx(min(params.HARD_ALIGNMENT_GAIN * -mismatch, V))


def test_line_9_hard_alignment_speed_saturates():
    action, _ = transport_step(percepts(detections=[light(2.5)]), connected())
    assert action.right == pytest.approx(V) and action.left == pytest.approx(-V)


@pytest.mark.parametrize("mismatch", [0.3, -0.3, 0.7, -0.7, HARD, -HARD])
def test_line_11_soft_alignment(mismatch):
    action, _ = transport_step(percepts(detections=[light(mismatch)]), connected())
    assert action.lines == ("II.3", "II.4", "II.7", "II.11")
    inner = V * (1 - abs(mismatch) / HARD)
    if mismatch > 0:  # light to the left: the right (outer) treel at full speed
        assert action.right == pytest.approx(V) and action.left == pytest.approx(inner, abs=1e-9)
    else:
        assert action.left == pytest.approx(V) and action.right == pytest.approx(inner, abs=1e-9)
    assert action.left >= -1e-12 and action.right >= -1e-12
    assert_moving_red(action)


def test_line_11_soft_alignment_uses_the_chassis_frame():
    """The light at bearing 0.6 in the turret frame, the turret at -0.4: 0.2 rad to the left."""
    action, _ = transport_step(percepts(detections=[light(0.6)], turret_angle=-0.4), connected())
    assert action.right == pytest.approx(V)
    assert action.left == pytest.approx(V * (1 - 0.2 / HARD))


def test_line_11_straight_ahead_full_speed():
    action, _ = transport_step(percepts(detections=[light(0.0)]), connected())
    assert action.left == pytest.approx(V) and action.right == pytest.approx(V)
    # no light in view: the last alpha (0) is kept and the s-bot keeps going straight
    action, _ = transport_step(percepts(detections=[]), connected(alpha=0.0))
    assert action.left == pytest.approx(V) and action.right == pytest.approx(V)


# --- line 15: lifespan --------------------------------------------------------------------

@pytest.mark.parametrize("mode", [Mode.WAITING, Mode.TRANSPORT])
@pytest.mark.parametrize("rule", ["paper", "collective"])
def test_line_15_lifespan_expires(mode, rule):
    state = connected(mode, turret_command=0.4)
    action, state = transport_step(percepts(t=params.LIFESPAN, detections=[light(1.0), blue()]), state, rule)
    assert action.lines == ("II.15",)
    assert action.left == 0.0 and action.right == 0.0
    assert action.gripper_close and action.led == Colour.RED
    assert action.turret_angle == 0.4
    assert state.mode == Mode.EXPIRED


def test_lifespan_not_reached_just_before():
    _, state = transport_step(percepts(t=params.LIFESPAN - DT, detections=[light(0.0)]), connected())
    assert state.mode == Mode.TRANSPORT


# --- collective start rule ----------------------------------------------------------------

def test_collective_waits_between_probes():
    state = connected(Mode.WAITING, turret_command=-0.2)
    actions, state = run(state, 30, 0, "collective", detections=[blue(), light(1.0)], torques=TREEL_STALL)
    for a in actions:  # t = 0 .. 2.9 s, t = 0 is no probe instant
        assert a.lines == ("II.1", "4.4-wait")
        assert a.left == 0.0 and a.right == 0.0
        assert a.turret_angle == -0.2 and a.gripper_close and a.led == Colour.RED
    assert state.mode == Mode.WAITING and state.probe_until == -1.0 and state.stagnant_steps == 0


def test_collective_probe_starts_at_probe_period():
    step = round(PROBE_START / DT)
    state = connected(Mode.WAITING)
    actions, state = run(state, 1, step - 1, "collective", detections=[blue(), light(0.0)])
    assert actions[0].lines == ("II.1", "4.4-wait")
    action, state = transport_step(percepts(t=step * DT, detections=[blue(), light(0.0)]), state, "collective")
    assert action.lines[:2] == ("II.1", "4.4-probe")
    assert action.lines[2:] == ("II.3", "II.4", "II.7", "II.11")
    assert action.left == pytest.approx(V) and action.right == pytest.approx(V)
    assert state.probe_until == pytest.approx(PROBE_START + params.PROBE_DURATION)
    assert state.mode == Mode.WAITING


def test_collective_probe_stalled_aborts_and_waits():
    n = params.STAGNATION_STEPS
    step = round(2 * PROBE_START / DT)  # the second probe instant (t = 40 s)
    state = connected(Mode.WAITING)
    actions, state = run(state, n, step, "collective", detections=[blue(), light(0.0)], torques=TREEL_STALL)
    for a in actions[:-1]:
        assert a.lines[:2] == ("II.1", "4.4-probe")
        assert a.left == pytest.approx(V)
    assert actions[-1].lines == ("II.1", "4.4-probe-stalled")
    assert actions[-1].left == 0.0 and actions[-1].right == 0.0
    assert actions[-1].gripper_close and actions[-1].led == Colour.RED
    assert state.mode == Mode.WAITING
    assert state.probe_until == -1.0
    assert state.stagnant_steps == 0 and state.recovery_steps == 0
    # back to waiting until the next probe instant, even with the motors free
    actions, state = run(state, 10, step + n, "collective", detections=[blue(), light(0.0)])
    assert all(a.lines == ("II.1", "4.4-wait") for a in actions)
    assert state.mode == Mode.WAITING
    # the next probe starts on time
    next_step = step + round(params.PROBE_PERIOD / DT)
    _, state = run(state, 1, next_step - 1, "collective", detections=[blue(), light(0.0)])
    action, state = transport_step(percepts(t=next_step * DT, detections=[blue(), light(0.0)]), state, "collective")
    assert action.lines[:2] == ("II.1", "4.4-probe")


def test_collective_probe_interrupted_stall_does_not_abort():
    n = params.STAGNATION_STEPS
    step = round(PROBE_START / DT)
    state = connected(Mode.WAITING)
    pattern = ([TREEL_STALL] * (n - 1) + [FREE]) * 2
    for k, torques in enumerate(pattern):
        action, state = transport_step(percepts(t=(step + k) * DT, detections=[blue(), light(0.0)], torques=torques),
                                       state, "collective")
        assert action.lines[:2] == ("II.1", "4.4-probe")
    assert state.probe_until > 0


def test_collective_probe_without_stall_commits_to_transport():
    step = round(PROBE_START / DT)
    probe_steps = round(params.PROBE_DURATION / DT)
    state = connected(Mode.WAITING)
    actions, state = run(state, probe_steps, step, "collective", detections=[blue(), light(0.3)])
    assert all(a.lines[:2] == ("II.1", "4.4-probe") for a in actions)
    assert state.mode == Mode.WAITING
    # t = PROBE_START + PROBE_DURATION: the probe pulled without stalling -> transport
    action, state = transport_step(percepts(t=(step + probe_steps) * DT, detections=[blue(), light(0.3)]),
                                   state, "collective")
    assert state.mode == Mode.TRANSPORT and state.probe_until == -1.0
    assert action.lines == ("II.3", "II.4", "II.7", "II.11")
    # committed: blue objects in view no longer matter
    actions, state = run(state, 20, step + probe_steps + 1, "collective", detections=[blue(), light(0.3)])
    assert state.mode == Mode.TRANSPORT
    assert all("II.1" not in a.lines and a.right == pytest.approx(V) for a in actions)


def test_collective_blue_vanishing_during_probe_starts_transport():
    step = round(PROBE_START / DT)
    _, state = run(connected(Mode.WAITING), 3, step, "collective", detections=[blue(), light(0.0)])
    assert state.probe_until > 0
    action, state = transport_step(percepts(t=(step + 3) * DT, detections=[light(0.0)]), state, "collective")
    assert state.mode == Mode.TRANSPORT and state.probe_until == -1.0
    assert action.lines == ("II.3", "II.4", "II.7", "II.11")


def _no_blue_script():
    """A varied sequence of percepts without blue: lights on both sides, lost light,
    turret angles, stalls long enough for a recovery, lifespan at the end."""
    n = params.STAGNATION_STEPS
    script = []
    script += [dict(detections=[light(0.2), red()])] * 3
    script += [dict(detections=[light(1.4)], turret_angle=0.2)] * 2
    script += [dict(detections=[])] * 2
    script += [dict(detections=[light(-2.0)], turret_angle=-0.3)] * 2
    script += [dict(detections=[light(0.0)], torques=TREEL_STALL)] * (n + 2)
    script += [dict(detections=[light(-0.1)], torques=TURRET_STALL)] * 2
    script += [dict(detections=[light(3.1)])] * 2 + [dict(detections=[light(-3.1)])] * 2
    return script


@pytest.mark.parametrize("start_step", [0, round(PROBE_START / DT) - 5, round(params.LIFESPAN / DT) - 10])
@pytest.mark.parametrize("mode", [Mode.WAITING, Mode.TRANSPORT])
def test_collective_without_blue_equals_paper(start_step, mode):
    """The script crosses a probe instant (t = 20 s) and, in one case, the lifespan."""
    paper = collective = connected(mode, alpha=0.5, turret_command=-0.5)
    for k, kwargs in enumerate(_no_blue_script()):
        p = percepts(t=(start_step + k) * DT, **kwargs)
        a_paper, paper = transport_step(p, paper, "paper")
        a_coll, collective = transport_step(p, collective, "collective")
        assert a_paper == a_coll, k
        assert paper == collective, k
    if start_step + len(_no_blue_script()) > round(params.LIFESPAN / DT):
        assert paper.mode == Mode.EXPIRED


# --- modular_step dispatch ---------------------------------------------------------------

CLOSE_AND_RUN = np.array([0, 0, 0, 0, 20.0] * 3)  # N5 = N6 = N7 = 1: full speed, close


def test_modular_disabled_never_moves_or_closes():
    state = ModuleState(mode=Mode.DISABLED)
    for k in range(20):
        p = Percepts(t=k * DT, features=(1, 1), gripper_status=GripperStatus.CONNECTED if k % 2 else GripperStatus.OPEN,
                     barrier=True, detections=(light(0.0),))
        action, state = modular_step(CLOSE_AND_RUN, p, state, "collective")
        assert action.left == 0.0 and action.right == 0.0
        assert action.led == Colour.BLUE
        assert not action.gripper_close
        assert action.lines == ("disabled",)
        assert state == ModuleState(mode=Mode.DISABLED)
    # also past the lifespan
    action, state = modular_step(CLOSE_AND_RUN, Percepts(t=params.LIFESPAN + 1), state)
    assert state.mode == Mode.DISABLED and action.led == Colour.BLUE and not action.gripper_close


def test_modular_dispatches_assembly_then_transport_then_expired():
    w = CLOSE_AND_RUN
    state = ModuleState()
    action, state = modular_step(w, Percepts(t=0.0, features=(1, 1), barrier=True), state)
    assert "I.8" in action.lines and state.grasping
    action, state = modular_step(w, Percepts(t=0.1, features=(1, 1), barrier=True,
                                             gripper_status=GripperStatus.CONNECTED), state)
    assert state.mode == Mode.WAITING and action.led == Colour.RED
    action, state = modular_step(w, percepts(t=0.2, detections=[blue(), light(0.0)]), state)
    assert action.lines == ("II.1",) and state.mode == Mode.WAITING
    action, state = modular_step(w, percepts(t=0.3, detections=[light(0.5)]), state)
    assert state.mode == Mode.TRANSPORT and "II.11" in action.lines
    assert action.turret_angle == pytest.approx(-0.5)
    action, state = modular_step(w, percepts(t=params.LIFESPAN, detections=[light(0.5)]), state)
    assert state.mode == Mode.EXPIRED and action.lines == ("II.15",)
    # expired after a connection: stands still, keeps the grip, ring red, turret held
    for k in range(5):
        action, after = modular_step(w, percepts(t=params.LIFESPAN + (k + 1) * DT, detections=[light(2.0)]), state)
        assert action.lines == ("expired",)
        assert action.left == 0.0 and action.right == 0.0
        assert action.gripper_close and action.led == Colour.RED
        assert action.turret_angle == pytest.approx(-0.5)
        assert after == state


def test_modular_expired_without_connection_is_open_and_blue():
    state = ModuleState(mode=Mode.EXPIRED)
    action, after = modular_step(np.zeros(NUM_WEIGHTS), Percepts(t=params.LIFESPAN + 1), state)
    assert (action.left, action.right, action.gripper_close, action.led) == (0.0, 0.0, False, Colour.BLUE)
    assert after == state


@pytest.mark.parametrize("rule", ["paper", "collective"])
def test_modular_passes_start_rule(rule):
    step = round(PROBE_START / DT)
    state = connected(Mode.WAITING)
    action, _ = modular_step(np.zeros(NUM_WEIGHTS), percepts(t=step * DT, detections=[blue(), light(0.0)]), state, rule)
    assert action.lines == (("II.1",) if rule == "paper" else ("II.1", "4.4-probe", "II.3", "II.4", "II.7", "II.11"))


def test_hold_rule_never_transports():
    # "hold" (used by the assembly evolution): connected s-bots stand still, blue or not.
    state = connected(Mode.WAITING, turret_command=0.4)
    for t in (1.0, params.PROBE_PERIOD, 50.0):
        action, state = transport_step(percepts(t=t, detections=[light(0.3)]), state, "hold")
        assert action.lines == ("hold",) and action.left == action.right == 0.0
        assert action.gripper_close and action.led == Colour.RED and action.turret_angle == 0.4
        assert state.mode == Mode.WAITING
