"""The controller interface: a discrete-time system at 10 Hz, one per s-bot.

Every controller has the same input ports (the robot's sensors, wired by `sbot_drake.sbot`)
and one output, "commands", held in discrete state and updated every
`params.CONTROL_PERIOD` seconds, so the plant never calls back into Python between control
steps. A controller evaluates only the inputs it reads, so unused sensors cost nothing.

Commands (see `Command` for indices): left and right wheel speeds (rad/s; the drive clips
them to +-6.5), turret angle relative to the chassis (rad), turret free (1) or motorised (0),
gripper close (1) or open (0), LED colour (`Colour` code), loudspeaker on (1) or off (0).
"""
from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem

from sbot_drake import params
from sbot_drake.scene import Colour
from sbot_drake.forced import update_together
from sbot_drake.signals import NUM_COMMANDS, Command  # noqa: F401 - the layout, re-exported



# Sensor inputs of every controller: name -> vector size, or None for an abstract value.
SENSOR_INPUTS: dict[str, int | None] = {
    "traction": 4,  # fx, fy (N, chassis frame), intensity (N), angle (rad, chassis frame)
    "traction4": 4,  # Exp. 2 encoding: front, right, back, left in [0, 1]
    "detections": None,  # list of camera Detection
    "features": 2,  # N1, N2 of Appendix A.1
    "proximity": params.PROXIMITY_COUNT,  # [0, 1]
    "light": params.LIGHT_COUNT,  # [0, 1]
    "light_front_back": 2,  # [0, 1], w.r.t. the chassis
    "sound": params.SOUND_COUNT,  # [0, 1]
    "temperature": 1,  # 1 high, 0 low
    "gripper": 3,  # status (GripperStatus), target (robot index, N = prey, -1 none), barrier (0/1)
    "torques": 3,  # left treel force (N), right treel force (N), turret torque (N m)
    "turret_angle": 1,  # turret yaw relative to the chassis (rad)
    "gripped": 1,  # how many other s-bots' grippers hold this one's ring (world/connections)
}


def make_commands(left=0.0, right=0.0, turret_angle=0.0, turret_free=False, gripper_close=False,
                  led=Colour.BLUE, speaker=False) -> np.ndarray:
    """A command vector from named values."""
    return np.array([left, right, turret_angle, float(turret_free), float(gripper_close), float(int(led)), float(speaker)])


class Controller(LeafSystem):
    """Base class: subclasses implement `compute(context, state) -> commands vector`.

    Timing: the update is a forced event that the trial runner triggers (`decide`) at every
    control instant t_k = k * 0.1 s, before the plant's step at t_k, in the order
    controllers, then grippers and turrets (actuators/gripper.py, turret.py). The simulator
    itself only steps the plant, one AdvanceTo per control period, to the plant's step time
    n * dt of t_k exactly (Drake leaves an event at the boundary for the next call), so the
    controller reads the state at t_k and its commands drive the plant from t_k on, in every
    profile, with no float-rounding race between k * 0.1 and n * dt. The sensors' plant
    outputs read at t_k (reaction forces, net actuation) come from the same contact solve the
    step then uses. `control_time` gives t_k.

    `inputs`: the names of SENSOR_INPUTS the controller reads; only those become input
    ports, and the s-bot's cluster wires only those (sbot.py).

    Subclasses may declare more discrete state (e.g. neuron potentials) in their
    `__init__`, after calling this one, and update it in `compute` through `state` (the
    mutable State: `state.get_mutable_discrete_state(index)`); the commands are written
    after `compute` returns.
    """

    def __init__(self, robot_index: int, initial_commands: np.ndarray | None = None, inputs=tuple(SENSOR_INPUTS)):
        super().__init__()
        self.robot_index = robot_index
        self._inputs = {}
        self.parameters: dict[str, int] = {}  # name -> numeric parameter index
        unknown = sorted(set(inputs) - set(SENSOR_INPUTS))
        if unknown:
            raise ValueError(f"unknown controller inputs {unknown}; choose from {', '.join(SENSOR_INPUTS)}")
        for name, size in SENSOR_INPUTS.items():
            if name not in inputs:
                continue
            if size is None:
                self._inputs[name] = self.DeclareAbstractInputPort(name, AbstractValue.Make([]))
            else:
                self._inputs[name] = self.DeclareVectorInputPort(name, size)
        initial = make_commands() if initial_commands is None else initial_commands
        self._commands_state = self.DeclareDiscreteState(BasicVector(initial))
        self.DeclareStateOutputPort("commands", self._commands_state)
        self.DeclareForcedUnrestrictedUpdateEvent(self._Update)

    def decide(self, root_context) -> None:
        """Run this control instant's update alone (see `decide_together` for a team)."""
        decide_together([self], root_context)

    def DeclareVectorParameter(self, name: str, default) -> int:
        """A named numeric parameter (e.g. evolved weights): context data, so trials on one
        diagram can differ in it (`TrialRunner.set_controller_parameter`)."""
        index = self.DeclareNumericParameter(BasicVector(np.asarray(default, dtype=float)))
        self.parameters[name] = index
        return index

    def parameter(self, context, name: str) -> np.ndarray:
        """The value of parameter `name` in this controller's `context`."""
        return context.get_numeric_parameter(self.parameters[name]).get_value()

    @staticmethod
    def control_time(context) -> float:
        """The control instant t_k (s) this update decides for."""
        return round(context.get_time() / params.CONTROL_PERIOD) * params.CONTROL_PERIOD

    def read(self, context, name: str):
        """The current value of sensor input `name` (numpy array or abstract value)."""
        return self._inputs[name].Eval(context)

    def _Update(self, context, state):
        commands = np.asarray(self.compute(context, state), dtype=float)
        state.get_mutable_discrete_state(self._commands_state).SetFromVector(commands)

    def compute(self, context, state) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError


def decide_together(controllers, root_context) -> None:
    """Run the control instant's update of every controller as simultaneous events would:
    each reads the state before any of them writes (one s-bot's new LED colour must not be
    seen by another s-bot until the next instant; forced.update_together)."""
    update_together(controllers, root_context)
