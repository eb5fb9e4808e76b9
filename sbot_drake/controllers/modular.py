"""The modular controller of Experiment 1 (Sec. 4.2): assembly module, then transport module.

`ModularController` is the 10 Hz Drake system of one s-bot. Its discrete state holds the
modules' memory (`assembly.ModuleState`); the 15 perceptron weights are a numeric
parameter ("weights"), so an evolution can evaluate many genotypes on one diagram by
changing a context parameter (`TrialRunner.set_controller_parameter`).

Hand-over: an unconnected s-bot runs Algorithm I (`assembly_step`); once its gripper holds
a red object it turns its ring red and runs Algorithm II (`transport_step`) from the next
control step on. A `disabled` s-bot (Sec. 4.4 variant) never moves and keeps a blue ring.
"""
from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector

from sbot_drake.signals import GripperStatus
from sbot_drake.controllers.assembly import (
    NUM_WEIGHTS,
    Action,
    Mode,
    ModuleState,
    Percepts,
    assembly_step,
)
from sbot_drake.controllers.base import Controller, make_commands
from sbot_drake.controllers.transport import START_RULES, reads_torques, transport_step
from sbot_drake.scene import Colour


# What Algorithms I and II read (percepts below).
INPUTS = ("gripper", "features", "proximity", "detections", "torques", "turret_angle")


def modular_step(weights, p: Percepts, s: ModuleState, start_rule: str = "paper") -> tuple[Action, ModuleState]:
    """One control step of the modular controller, whichever module is in charge."""
    if s.mode == Mode.ASSEMBLY:
        return assembly_step(weights, p, s)
    if s.mode in (Mode.WAITING, Mode.TRANSPORT):
        return transport_step(p, s, start_rule)
    if s.mode == Mode.DISABLED:
        return Action(led=Colour.BLUE, lines=("disabled",)), s
    led = Colour.RED if s.connected_at >= 0 else Colour.BLUE  # EXPIRED: stand still
    return Action(turret_angle=s.turret_command, gripper_close=s.connected_at >= 0, led=led, lines=("expired",)), s


def action_commands(action: Action) -> np.ndarray:
    """The command vector (controllers.base.Command) of one step's `Action`."""
    return make_commands(left=action.left, right=action.right, turret_angle=action.turret_angle,
                         gripper_close=action.gripper_close, led=action.led)


class ModularController(Controller):
    """Experiment 1's controller of s-bot `robot_index`.

    weights: the perceptron's 15 weights (default of the "weights" parameter);
    start_rule: "paper" or "collective" (see controllers.transport); disabled: the s-bot
    never moves (mode DISABLED from the start).
    Extra discrete state "module" (ModuleState vector); output "commands" as every controller.
    """

    def __init__(self, robot_index: int, weights, start_rule: str = "paper", disabled: bool = False):
        weights = np.asarray(weights, dtype=float).reshape(-1)
        if weights.size != NUM_WEIGHTS:
            raise ValueError(f"the assembly perceptron needs {NUM_WEIGHTS} weights, not {weights.size}")
        if start_rule not in START_RULES:
            raise ValueError(f"unknown start rule {start_rule!r}; choose one of {', '.join(START_RULES)}")
        self.start_rule = start_rule
        self._initial = ModuleState(mode=Mode.DISABLED if disabled else Mode.ASSEMBLY)
        super().__init__(robot_index, make_commands(led=Colour.BLUE), inputs=INPUTS)
        self._module_state = self.DeclareDiscreteState(BasicVector(self._initial.to_vector()))
        self.DeclareVectorParameter("weights", weights)

    def module_state(self, context) -> ModuleState:
        """The modules' memory in this controller's `context`."""
        return ModuleState.from_vector(context.get_discrete_state(self._module_state).value())

    def percepts(self, context, state: ModuleState) -> Percepts:
        """What the module in charge reads (the others' inputs are left at their defaults,
        so unused sensors are not evaluated): Algorithm I the features, proximity and
        gripper; Algorithm II the camera, the turret encoder and, when it reads them
        (transport.reads_torques), the motor torques."""
        t = self.control_time(context)
        mode = state.mode
        if mode == Mode.ASSEMBLY:
            gripper = self.read(context, "gripper")
            return Percepts(
                t=t,
                features=tuple(int(round(x)) for x in self.read(context, "features")),
                proximity=self.read(context, "proximity"),
                gripper_status=GripperStatus(int(gripper[0])),
                barrier=bool(gripper[2] > 0.5),
            )
        if mode in (Mode.WAITING, Mode.TRANSPORT):
            return Percepts(
                t=t,
                detections=tuple(self.read(context, "detections")),
                torques=self.read(context, "torques") if reads_torques(state, self.start_rule) else np.zeros(3),
                turret_angle=float(self.read(context, "turret_angle")[0]),
            )
        return Percepts(t=t)

    def compute(self, context, state) -> np.ndarray:
        current = self.module_state(context)
        percepts = self.percepts(context, current)
        action, new = modular_step(self.parameter(context, "weights"), percepts, current, self.start_rule)
        state.get_mutable_discrete_state(self._module_state).SetFromVector(new.to_vector())
        return action_commands(action)

