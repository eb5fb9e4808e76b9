"""The assembly module (Tuci et al. 2006, Sec. 4.2.1, Algorithm I, Fig. 7).

Pure logic, no Drake: `assembly_step` is one pass of Algorithm I's loop, from what the
s-bot perceives (`Percepts`) and the module's memory (`ModuleState`) to an `Action`.
`sbot_drake.controllers.modular.ModularController` runs it at 10 Hz inside the diagram.

The perceptron (Fig. 7; its equations, Fig. 7b, are a picture missing from the text): four
inputs N1..N4 and a bias N_b = 1, three outputs through the logistic function,

    N_j = sigma(sum_i w_ij N_i + w_bj),  sigma(x) = 1 / (1 + e^-x),  j = 5, 6, 7,

with the 15 weights laid out output by output: w = [w_15, w_25, w_35, w_45, w_b5,
w_16, ..., w_b6, w_17, ..., w_b7]. N5, N6 in [0, 1] are scaled linearly to wheel speeds in
[-6.5, 6.5] rad/s; N7 in {0, 1} is the thresholded sigma (the paper tests N7 > 0.5).

Each step records the Algorithm I lines it executed (`Action.lines`), so tests can check
that every branch is reached.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field, replace

import numpy as np

from sbot_drake import params
from sbot_drake.kernels import modular as modular_kernels
from sbot_drake.signals import GripperStatus
from sbot_drake.scene import Colour
from sbot_drake.sensors.camera import Detection

NUM_WEIGHTS = 15  # 3 outputs x (4 inputs + bias)


class Mode(enum.IntEnum):
    ASSEMBLY = 0  # Algorithm I
    WAITING = 1  # Algorithm II line 1: connected, waiting until no blue object is seen
    TRANSPORT = 2  # Algorithm II lines 2-15
    EXPIRED = 3  # lifespan over: the s-bot stands still
    DISABLED = 4  # a broken s-bot (Sec. 4.4 variant): never moves, ring blue


@dataclass(frozen=True)
class Percepts:
    """What the modular controller reads at one control step.

    t: control time (s); features: (N1, N2) of Appendix A.1; proximity: 15 IR readings in
    [0, 1]; gripper_status: `GripperStatus`; barrier: the light barrier sees a ring between
    the teeth; detections: camera `Detection`s (bearings in the turret frame, rad);
    torques: [left treel (N), right treel (N), turret (N m)]; turret_angle: turret yaw
    relative to the chassis (rad).
    """

    t: float
    features: tuple[int, int] = (0, 0)
    proximity: np.ndarray = field(default_factory=lambda: np.zeros(params.PROXIMITY_COUNT))
    gripper_status: GripperStatus = GripperStatus.OPEN
    barrier: bool = False
    detections: tuple[Detection, ...] = ()
    torques: np.ndarray = field(default_factory=lambda: np.zeros(3))
    turret_angle: float = 0.0


@dataclass(frozen=True)
class ModuleState:
    """The modular controller's memory between control steps (kept in Drake discrete state).

    mode: `Mode`; grasping: the gripper was told to close at the previous step (Algorithm I
    line 8) and the outcome is checked now (line 10); stagnant_steps: consecutive steps
    with a stalled motor (Algorithm II line 4); recovery_steps: steps of the recovery
    move's back-off left (line 6); resume_at: when the recovery move ends and pulling
    resumes (s, the next beat of the trial clock after the back-off; -1 when none); turret_command: the last turret set-point (rad, unwrapped, so the motor
    never takes the long way round); alpha: the last target direction seen (rad, turret
    frame); connected_at: time of the connection (s, -1 before); probe_until: end of the
    current collective-rule probe (s, -1 when none); pulling_since: when Algorithm II's
    line 1 let it start transporting (s, -1 while it waits, or never did: Sec. 4.4's
    blocked s-bots).
    """

    mode: Mode = Mode.ASSEMBLY
    grasping: bool = False
    stagnant_steps: int = 0
    recovery_steps: int = 0
    resume_at: float = -1.0
    turret_command: float = 0.0
    alpha: float = math.pi
    connected_at: float = -1.0
    probe_until: float = -1.0
    pulling_since: float = -1.0

    def to_vector(self) -> np.ndarray:
        return np.array([int(self.mode), float(self.grasping), self.stagnant_steps, self.recovery_steps,
                         self.resume_at, self.turret_command, self.alpha, self.connected_at, self.probe_until,
                         self.pulling_since], dtype=float)

    @classmethod
    def from_vector(cls, v) -> "ModuleState":
        return cls(Mode(int(round(v[0]))), bool(v[1] > 0.5), int(round(v[2])), int(round(v[3])),
                   float(v[4]), float(v[5]), float(v[6]), float(v[7]), float(v[8]), float(v[9]))


STATE_SIZE = len(ModuleState().to_vector())


@dataclass(frozen=True)
class Action:
    """Commands of one step: wheel speeds (rad/s), turret set-point (rad), gripper, ring
    colour; `lines`: the labels of the algorithm lines executed (e.g. "I.8")."""

    left: float = 0.0
    right: float = 0.0
    turret_angle: float = 0.0
    gripper_close: bool = False
    led: Colour = Colour.BLUE
    lines: tuple[str, ...] = ()


def perceptron(weights: np.ndarray, inputs) -> np.ndarray:
    """(N5, N6, sigma_7) from the 15 `weights` and inputs (N1, N2, N3, N4) (Fig. 7), by the
    compiled kernel (kernels/modular.perceptron)."""
    out = np.empty((1, 3))
    modular_kernels.perceptron(np.asarray(weights, dtype=float).reshape(1, NUM_WEIGHTS),
                               np.asarray(inputs, dtype=float).reshape(1, 4), out)
    return out[0]


def wheel_speed(n: float) -> float:
    """Output neuron in [0, 1] -> wheel speed in [-6.5, 6.5] rad/s (linear, Sec. 4.2.1)."""
    return (2.0 * float(n) - 1.0) * params.WHEEL_SPEED_LIMIT


def sees_red(features) -> bool:
    """Grasping requirement (b): a red object is detected by the camera. The feature
    extraction reports one, (N1, N2) != (0, 0), when a red object in the +-45 deg field
    is the nearest coloured object that matters (so a blue s-bot between the teeth, which
    is nearer than D, blocks the grasp) [choice]."""
    return bool(features[0] or features[1])


def assembly_step(weights: np.ndarray, p: Percepts, s: ModuleState) -> tuple[Action, ModuleState]:
    """One pass of Algorithm I's loop (lines 3-17) for an unconnected s-bot.

    If the previous step closed the gripper, its outcome is checked first (lines 10-15): a
    connection hands the s-bot to the transport module (the returned state's mode is
    WAITING; the caller runs Algorithm II from the next step), a failure reopens the
    gripper and the assembly restarts. The ring is blue throughout (line 1).
    """
    lines = ["I.1"]  # activate color ring in blue (kept blue while assembling)
    if p.t >= params.LIFESPAN:  # line 19: until timeout reached
        return Action(led=Colour.BLUE, lines=("I.19",)), replace(s, mode=Mode.EXPIRED, grasping=False)
    if s.grasping:  # line 10: if (successfully connected)
        if p.gripper_status == GripperStatus.CONNECTED:
            # lines 11-12: activate color ring in red, activate transport module
            state = replace(s, mode=Mode.WAITING, grasping=False, connected_at=p.t, turret_command=0.0,
                            stagnant_steps=0, recovery_steps=0, resume_at=-1.0)
            return Action(gripper_close=True, led=Colour.RED, lines=("I.10", "I.11", "I.12")), state
        # line 14: open gripper; the assembly procedure restarts from the beginning
        return Action(gripper_close=False, led=Colour.BLUE, lines=("I.10", "I.14")), replace(s, grasping=False)
    n1, n2 = p.features  # line 3: (N1, N2) <- feature extraction(camera)
    n3 = float(p.proximity[params.PROXIMITY_FRONT_LEFT])  # line 4: (N3, N4) <- proximity
    n4 = float(p.proximity[params.PROXIMITY_FRONT_RIGHT])
    n5, n6, sigma7 = perceptron(weights, (n1, n2, n3, n4))  # line 5
    lines += ["I.3", "I.4", "I.5"]
    n7 = 1 if sigma7 > 0.5 else 0
    close = n7 > 0.5 and sees_red(p.features) and p.barrier  # line 6
    if close:
        lines.append("I.8")  # close gripper; the outcome is checked at the next step (line 10)
    lines.append("I.17")  # apply (N5, N6) to traction system
    action = Action(wheel_speed(n5), wheel_speed(n6), 0.0, close, Colour.BLUE, tuple(lines))
    return action, replace(s, grasping=close)
