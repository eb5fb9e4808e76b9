"""The transport module (Tuci et al. 2006, Sec. 4.2.2, Algorithm II), and the collective
start rule Sec. 4.4 proposes.

Pure logic, no Drake: `transport_step` is one control step of a connected s-bot.

Algorithm II, as implemented (line numbers of the paper's listing):
  1  wait until no blue objects are perceived (any blue ring the camera sees)
  2  repeat
  3    alpha <- target direction: the bearing of the light beacon in the camera (turret
       frame); when the beacon is not seen, the last bearing is kept
  4    if (stagnation): the traction system's force or the turret's torque above its
       threshold (STAGNATION_TRACTION_FORCE, STAGNATION_TURRET_TORQUE) for STAGNATION_STEPS steps
  6      execute recovery move: back off at RECOVERY_WHEEL_SPEED for RECOVERY_STEPS steps,
         then stand until the next beat of the trial clock (every RECOVERY_BEAT s), so
         that the s-bots of a structure that stalled resume pulling together
  7    else if (risk of stagnation): the chassis is more than HARD_ALIGNMENT_ANGLE off the
       target direction
  9      hard alignment (alpha): turn on the spot towards it
 11    else soft alignment (alpha) and forward motion: the outer treel at full speed, the
       inner one slowed in proportion to the mismatch
 15  until timeout reached (LIFESPAN)
Throughout, the turret motor is told to put the chassis on the target direction (turret
angle -alpha relative to the chassis): with the turret held by the gripper, this turns the
chassis under it ("by adjusting the orientation of the chassis with respect to the s-bot's
heading", Sec. 4.2.2), and the treels' alignment moves support it.

Start rules (line 1):
- "paper": wait while any blue object is seen. One unconnected s-bot in view blocks the
  transport for good (the weakness of Sec. 4.4).
- "collective" (our design of the collective decision Sec. 4.4 proposes: "start a
  collective action ... anytime a swarm-bot is capable of overcoming the difficulties
  regardless of the number of s-bots connected"): waiting s-bots also try a pull together
  every PROBE_PERIOD s of trial time (the shared clock synchronises them) for
  PROBE_DURATION s. The treels tell each s-bot whether the pull works: if none of its
  motors stalls during the probe the structure moves the prey, and it keeps transporting
  (no longer waiting for blue ones); if a motor stalls (stagnation), it stops and waits for
  the next probe. Without blue objects in view it behaves exactly as the paper's rule.
- "hold": connected s-bots never start transporting (they hold still, ring red). The
  assembly module's evolution uses it, so that its evaluation does not depend on the
  transport module.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from sbot_drake import params
from sbot_drake.controllers.assembly import Action, Mode, ModuleState, Percepts
from sbot_drake.scene import Colour
from sbot_drake.kernels import modular as modular_kernels
from sbot_drake.signals import START_RULES  # noqa: F401 - the rules' names live with the schema's


def sees_blue(p: Percepts) -> bool:
    """Algorithm II line 1: is any blue object (an unconnected s-bot) perceived?"""
    return any(d.colour == Colour.BLUE for d in p.detections)


def target_direction(p: Percepts, last: float) -> float:
    """Algorithm II line 3: bearing (rad, turret frame) of the nearest light beacon the
    camera sees, or `last` when none is seen."""
    lights = [d for d in p.detections if d.colour == Colour.LIGHT]
    return min(lights, key=lambda d: d.range).bearing if lights else last


def stalled(p: Percepts) -> bool:
    """One step's stagnation reading: the traction system's force |F_left + F_right| or the
    turret torque over threshold. (The sum, not each treel: turning loads the two treels
    in opposite senses, and a structure turning while it pulls is not stalled.)"""
    left, right, turret = np.asarray(p.torques, dtype=float)
    return abs(left + right) > params.STAGNATION_TRACTION_FORCE or abs(turret) > params.STAGNATION_TURRET_TORQUE


def _probe_starts(t: float) -> bool:
    """Collective rule: is the control instant t (s) the start of a probe window?"""
    step = int(round(t / params.CONTROL_PERIOD))
    period = int(round(params.PROBE_PERIOD / params.CONTROL_PERIOD))
    return step > 0 and step % period == 0


def transport_step(p: Percepts, s: ModuleState, start_rule: str = "paper") -> tuple[Action, ModuleState]:
    """One control step of Algorithm II for a connected s-bot (mode WAITING or TRANSPORT)."""
    if p.t >= params.LIFESPAN:  # line 15: until timeout reached
        return Action(turret_angle=s.turret_command, gripper_close=True, led=Colour.RED, lines=("II.15",)), replace(s, mode=Mode.EXPIRED)
    if s.mode == Mode.WAITING and start_rule == "hold":
        return _stand_still(s, ("hold",))
    if s.mode == Mode.WAITING:  # line 1: wait until no blue objects are perceived
        if not sees_blue(p):
            s = replace(s, mode=Mode.TRANSPORT, probe_until=-1.0, pulling_since=p.t)
        elif start_rule == "collective":
            if s.probe_until < 0 and _probe_starts(p.t):
                s = replace(s, probe_until=p.t + params.PROBE_DURATION, stagnant_steps=0, recovery_steps=0, resume_at=-1.0)
            if s.probe_until >= 0:
                if p.t >= s.probe_until:  # the probe pulled without stalling: commit
                    s = replace(s, mode=Mode.TRANSPORT, probe_until=-1.0, pulling_since=p.t)
                else:
                    action, state = _transport_move(p, s)
                    if "II.6" in action.lines:  # stagnation: the structure cannot move the prey
                        return (Action(turret_angle=state.turret_command, gripper_close=True, led=Colour.RED,
                                       lines=("II.1", "4.4-probe-stalled")),
                                replace(state, probe_until=-1.0, recovery_steps=0, stagnant_steps=0, resume_at=-1.0))
                    return replace(action, lines=("II.1", "4.4-probe") + action.lines), state
            if s.mode == Mode.WAITING:
                return _stand_still(s, ("II.1", "4.4-wait"))
        else:
            return _stand_still(s, ("II.1",))
    return _transport_move(p, s)


def reads_torques(s: ModuleState, start_rule: str = "paper") -> bool:
    """Whether `transport_step` reads the motor torques this step: only to detect
    stagnation (line 4) while pulling, or while probing under the collective rule. Reading
    them costs the plant a contact solve, so the callers skip them otherwise (the step's
    result does not depend on them then)."""
    return s.mode == Mode.TRANSPORT or (s.mode == Mode.WAITING and start_rule == "collective")


def _stand_still(s: ModuleState, lines: tuple[str, ...]) -> tuple[Action, ModuleState]:
    return Action(turret_angle=s.turret_command, gripper_close=True, led=Colour.RED, lines=lines), replace(s, stagnant_steps=0)


def _transport_move(p: Percepts, s: ModuleState) -> tuple[Action, ModuleState]:
    """Lines 3-13 of Algorithm II (the body of the repeat loop)."""
    alpha = target_direction(p, s.alpha)  # line 3
    # the chassis onto alpha (turret set-point), the target's bearing in the chassis frame
    # and the treels of lines 9 and 11 (kernels/modular.alignment)
    turret, mismatch, hard, left, right = modular_kernels.alignment(alpha, s.turret_command, p.turret_angle)
    stagnant = s.stagnant_steps + 1 if stalled(p) else 0
    s = replace(s, alpha=alpha, turret_command=turret, stagnant_steps=stagnant)
    red = dict(turret_angle=turret, gripper_close=True, led=Colour.RED)
    if s.recovery_steps > 0:  # line 6, continued: backing off
        back = params.RECOVERY_WHEEL_SPEED
        return Action(back, back, **red, lines=("II.3", "II.6")), replace(s, recovery_steps=s.recovery_steps - 1, stagnant_steps=0)
    if p.t < s.resume_at - 1e-9:  # line 6, continued: standing until the beat
        return Action(0.0, 0.0, **red, lines=("II.3", "II.6")), replace(s, stagnant_steps=0)
    if stagnant >= params.STAGNATION_STEPS:  # line 4: if (stagnation) -> line 6: recovery move
        back = params.RECOVERY_WHEEL_SPEED
        backed_off = p.t + params.RECOVERY_STEPS * params.CONTROL_PERIOD
        resume = math.ceil(backed_off / params.RECOVERY_BEAT - 1e-9) * params.RECOVERY_BEAT
        return (Action(back, back, **red, lines=("II.3", "II.4", "II.6")),
                replace(s, recovery_steps=params.RECOVERY_STEPS - 1, stagnant_steps=0, resume_at=resume))
    if hard:  # line 7: risk of stagnation -> line 9: hard alignment, turn on the spot
        return Action(left, right, **red, lines=("II.3", "II.4", "II.7", "II.9")), s
    # line 11: soft alignment and forward motion: outer treel at full speed
    return Action(left, right, **red, lines=("II.3", "II.4", "II.7", "II.11")), s
