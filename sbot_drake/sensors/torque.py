"""Motor readings (Sec. 4.2.2): what the treels and the turret motor exert, and the turret's angle.

The transport module detects stagnation when these exceed a threshold. Read from the plant's
net actuation of the robot's PD actuators (ordered turret, then drive, as world.py adds them).

Output "torques": [left treel force (N), right treel force (N), turret torque (N m)].
- planar, fast: the base servos' world-frame force (u_x, u_y) and torque u_yaw are split into the
  two treels: F = u_x cos(yaw) + u_y sin(yaw) forward, F_l = F/2 - u_yaw/L, F_r = F/2 + u_yaw/L.
- 3d, fast-wheels: each wheel's torque divided by the wheel radius.
Noise: uniform within NOISE_FRACTION of each reading's saturation: DRIVE_FORCE_LIMIT / 2 per
treel (each treel's share of the drive's force limit), TURRET_TORQUE_LIMIT for the turret.

Output "turret_angle": the turret motor's encoder, the turret's yaw relative to the chassis
(rad, wrapped to (-pi, pi], + counter-clockwise), which the transport module needs to turn
camera bearings (turret frame) into chassis bearings. Noise-free [choice]: an encoder is
far more precise than 5% of a half turn.
"""
from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from sbot_drake import params
from sbot_drake.kernels.vision import wrap_angle

SATURATION = np.array([params.DRIVE_FORCE_LIMIT / 2, params.DRIVE_FORCE_LIMIT / 2, params.TURRET_TORQUE_LIMIT])


def torque_readings(u: np.ndarray, chassis_yaw: float, servo_drive: bool, noise: np.ndarray) -> np.ndarray:
    """[left treel (N), right treel (N), turret (N m)] from one robot's net actuation `u`
    (turret, then drive actuators: the base's servos if `servo_drive`, else the wheels'), its
    chassis yaw (rad) and its 3 noise draws in [-1, 1] (module docstring)."""
    if servo_drive:
        forward = u[1] * np.cos(chassis_yaw) + u[2] * np.sin(chassis_yaw)
        turn = u[3] / params.AXLE_TRACK
        left, right = forward / 2 - turn, forward / 2 + turn
    else:
        left, right = u[1] / params.WHEEL_RADIUS, u[2] / params.WHEEL_RADIUS
    return np.array([left, right, u[0]]) + params.NOISE_FRACTION * SATURATION * noise


def turret_angle(scene, i: int) -> float:
    """Robot i's turret encoder: turret yaw relative to the chassis (rad, wrapped)."""
    return wrap_angle(scene.turret_yaw[i] - scene.chassis_yaw[i])


class TorqueSensor(LeafSystem):
    """`sbot{i}/torques`: inputs "actuation" (plant net actuation of this robot), "scene"."""

    def __init__(self, robot_index: int, servo_drive: bool, num_actuators: int):
        super().__init__()
        self.robot_index = robot_index
        self._servo_drive = servo_drive
        self._actuation = self.DeclareVectorInputPort("actuation", num_actuators)
        self._scene = self.DeclareAbstractInputPort("scene", AbstractValue.Make(None))
        self.DeclareVectorOutputPort("torques", 3, self._Calc)
        self.DeclareVectorOutputPort("turret_angle", 1, self._CalcTurretAngle)

    def _CalcTurretAngle(self, context, output):
        output.SetFromVector([turret_angle(self._scene.Eval(context), self.robot_index)])

    def _Calc(self, context, output):
        scene = self._scene.Eval(context)
        i = self.robot_index
        output.SetFromVector(torque_readings(self._actuation.Eval(context), scene.chassis_yaw[i], self._servo_drive,
                                             scene.noise_for(i, "torques")))
