"""Experiment 2's controller in an s-bot's cluster: the evolved 14-neuron CTRNN (Sec. 5.1.2).

A 10 Hz discrete-state system, like every controller (controllers/base.py). Its numeric
parameter "ctrnn" holds the network's 225 numbers (kernels/ctrnn.py's layout, the genotype's
order; `experiment2.genotype.decode_genotype(bits).flat()`), so trials on one diagram can
run different networks. Discrete state: the 14 cell potentials y (0 at every trial start)
and the strength e (Appendix A.2, 1 at the start; an evaluation measure the network never
reads, kept here because it stops the wheels at e <= 0.01).

Each cycle, with the same compiled arithmetic as the batched engine (experiment2/fleet.py):
inputs N1-N4 traction4, N5-N7 sound, N8-N9 light front/back, N10 temperature; one Euler step
(kernels/ctrnn.ctrnn_step); wheels (2 z11 - 1) 6.5 and (2 z12 - 1) 6.5 rad/s (0 once e <= 0.01),
loudspeaker z13 > 0.5, gripper close z14 > 0.5 (the gripper connects to a ring in its
acceptance zone, actuators/gripper.py; otherwise it reopens at once, ready for the next
try), open otherwise (releasing any connection). The turret is free while the s-bot is
connected (it grips, or another s-bot's gripper holds it: the "gripped" input); otherwise
the motor holds it aligned. The LED ring shows red while gripping, blue otherwise (visual
only: Experiment 2 has no camera). Gamma for the strength is the temperature reading
rounded (noise stays below 0.5).

Difference from the batched engine, measured by tests/test_experiment2_cluster.py: here the
turret mode and Eq. 1's "assembled" follow the gripper state at the cycle's start, and the
plant's reaction forces are read unsampled (the force of the coming step's contact solve),
so trajectories agree closely but not bit for bit.
"""
from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector

from sbot_drake import params
from sbot_drake.signals import GripperStatus
from sbot_drake.controllers.base import Controller, make_commands
from sbot_drake.experiment2.fitness import INITIAL_STRENGTH, STRENGTH_EPSILON, strength_kernel
from sbot_drake.experiment2.genotype import GRIPPER, LEFT_WHEEL, RIGHT_WHEEL, SPEAKER
from sbot_drake.kernels.ctrnn import NEURONS, ctrnn_step, neutral_parameters, sigmoid
from sbot_drake.scene import Colour

INPUTS = ("traction4", "sound", "light_front_back", "temperature", "gripper", "gripped")


class CtrnnController(Controller):
    """The CTRNN controller of s-bot `robot_index`; `parameters`: the 225 numbers (default: a
    network that stands still). Outputs "commands" and "strength" (e)."""

    def __init__(self, robot_index: int, parameters=None):
        flat = neutral_parameters() if parameters is None else np.asarray(parameters, dtype=float).reshape(-1)
        if flat.size != neutral_parameters().size:
            raise ValueError(f"a CTRNN has {neutral_parameters().size} parameters, not {flat.size}")
        super().__init__(robot_index, make_commands(led=Colour.BLUE), inputs=INPUTS)
        self._y = self.DeclareDiscreteState(NEURONS)
        self._e = self.DeclareDiscreteState(BasicVector([INITIAL_STRENGTH]))
        self.DeclareStateOutputPort("strength", self._e)
        self.DeclareVectorParameter("ctrnn", flat)

    def inputs(self, context) -> np.ndarray:
        """N1..N10 in [0, 1]."""
        return np.concatenate([self.read(context, name) for name in ("traction4", "sound", "light_front_back", "temperature")])

    def compute(self, context, state) -> np.ndarray:
        flat = self.parameter(context, "ctrnn")
        stimulus = self.inputs(context)
        y = context.get_discrete_state(self._y).value()
        y_next = ctrnn_step(y, stimulus, flat, params.CONTROL_PERIOD)
        z = np.array([sigmoid(y_next[i] + flat[NEURONS * NEURONS + NEURONS + i]) for i in range(NEURONS)])
        gripper = self.read(context, "gripper")
        grips = int(gripper[0]) == GripperStatus.CONNECTED
        connected = grips or self.read(context, "gripped")[0] > 0
        gamma = 1.0 if stimulus[9] >= 0.5 else 0.0
        speaker = bool(z[SPEAKER] > 0.5)
        e = context.get_discrete_state(self._e).value()[0]
        state.get_mutable_discrete_state(self._y).SetFromVector(y_next)
        state.get_mutable_discrete_state(self._e).SetFromVector([strength_kernel(e, gamma, connected, speaker)])
        moving = e > STRENGTH_EPSILON
        left = (2 * z[LEFT_WHEEL] - 1) * params.WHEEL_SPEED_LIMIT if moving else 0.0
        right = (2 * z[RIGHT_WHEEL] - 1) * params.WHEEL_SPEED_LIMIT if moving else 0.0
        return make_commands(left=left, right=right, turret_free=connected, gripper_close=bool(z[GRIPPER] > 0.5),
                             led=Colour.RED if grips else Colour.BLUE, speaker=speaker)
