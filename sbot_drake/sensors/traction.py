"""Traction sensor (Sec. 3): the force the turret exerts on the chassis, in the chassis frame.

Read from the plant's joint reaction forces at the turret motor's joint (chassis ->
turret_base): Drake reports F_CJc_Jc, the force on the child (the turret side) from the
chassis at the joint frame, expressed in the child's frame. The traction is its opposite
(the turret's force on the chassis), rotated by the motor's angle into the chassis frame: it points towards where the pull comes from.
Only the horizontal components count (the vertical one is the turret's weight).

Outputs:
- "traction": [f_x, f_y] (N, chassis frame: x forward, y left), intensity |f| (N), angle
  atan2(f_y, f_x) (rad, 0 = front, positive to the left).
- "traction4": the 4-direction encoding of Experiment 2 (Sec. 5.1.1; Baldassarre et al.
  2003): for the chassis directions front, right, back, left (phi = 0, -90, 180, 90 deg),
  min(1, |f| / TRACTION_SATURATION) * max(0, cos(angle - phi)), each in [0, 1].
Noise: uniform within NOISE_FRACTION * TRACTION_SATURATION on f_x and f_y.
"""
from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.systems.framework import LeafSystem

from sbot_drake import params
from sbot_drake.kernels import sensors as kernels



def encode_traction(force_xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(traction [fx, fy, intensity, angle], traction4) from a chassis-frame force (N);
    traction4 by the compiled kernel (kernels/sensors.traction4) the batched engine calls."""
    fx, fy = force_xy
    intensity = float(np.hypot(fx, fy))
    angle = float(np.arctan2(fy, fx)) if intensity > 0 else 0.0
    four = np.empty((1, 4))
    kernels.traction4(np.array([[fx, fy]], dtype=float), np.zeros((1, 2)), four)
    return np.array([fx, fy, intensity, angle]), four[0]


class TractionSensor(LeafSystem):
    """`sbot{i}/traction`: inputs "reaction_forces" (plant), "robot_state" (the robot's
    plant state [q; v]), "scene" (for noise); outputs above."""

    def __init__(self, robot, num_state: int):
        super().__init__()
        self.robot_index = int(robot.name.removeprefix("sbot"))
        self._joint = int(robot.turret_joint.index())
        self._angle = robot.q_index["turret_joint"]
        self._forces = self.DeclareAbstractInputPort("reaction_forces", AbstractValue.Make([SpatialForce()]))
        self._state = self.DeclareVectorInputPort("robot_state", num_state)
        self._scene = self.DeclareAbstractInputPort("scene", AbstractValue.Make(None))
        self.DeclareVectorOutputPort("traction", 4, lambda c, o: o.SetFromVector(self.encoded(c)[0]))
        self.DeclareVectorOutputPort("traction4", 4, lambda c, o: o.SetFromVector(self.encoded(c)[1]))

    def chassis_force(self, context) -> np.ndarray:
        """Noise-free traction force in the chassis frame (N)."""
        f_turret = -self._forces.Eval(context)[self._joint].translational()[:2]
        angle = self._state.Eval(context)[self._angle]  # the motor joint's angle on the chassis
        c, s = np.cos(angle), np.sin(angle)
        return np.array([c * f_turret[0] - s * f_turret[1], s * f_turret[0] + c * f_turret[1]])

    def encoded(self, context) -> tuple[np.ndarray, np.ndarray]:
        """(traction, traction4) with noise."""
        noise = self._scene.Eval(context).noise_for(self.robot_index, "traction")
        force = self.chassis_force(context) + params.NOISE_FRACTION * params.TRACTION_SATURATION * noise
        return encode_traction(force)
