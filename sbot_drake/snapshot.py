"""The `world/scene` system: the plant's body poses and the robots' LED and loudspeaker
commands, turned into one `Scene` that every sensor reads.

Numeric parameters (set per trial by the trial runner): the noise seed and whether noise is
on. Noise for all sensors of all robots is drawn once per control step, on first use
(`scene.draw_noise`), keyed by (seed, step), so it does not depend on evaluation order.
"""
from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import BasicVector, LeafSystem

from sbot_drake import params
from sbot_drake.controllers.base import NUM_COMMANDS, Command
from sbot_drake.scene import Colour, Light, Scene, TemperatureZone

SEED, NOISE_ON = 0, 1  # indices into the numeric parameter


def _yaw(X: RigidTransform) -> float:
    R = X.rotation().matrix()
    return float(np.arctan2(R[1, 0], R[0, 0]))


class SceneSnapshot(LeafSystem):
    """Inputs: "body_poses" (plant), "sbot{i}_commands" (each controller). Output: "scene"."""

    def __init__(self, world):
        super().__init__()
        self._turret = [int(r.turret.index()) for r in world.robots]
        self._chassis = [int(r.chassis.index()) for r in world.robots]
        self._prey = None if world.prey_body is None else int(world.prey_body.index())
        arena = world.arena
        prey = world.scenario.prey
        self._static = dict(
            robot_radius=params.SBOT_RADIUS,
            prey_radius=params.PREY_RADIUS,
            prey_colour=Colour.parse(prey.colour) if prey is not None else Colour.RED,
            walls=np.array([[w.x0, w.y0, w.x1, w.y1] for w in arena.walls], dtype=float).reshape(-1, 4),
            lights=tuple(Light(np.array([l.x, l.y]), l.intensity) for l in arena.lights),
            zones=tuple(TemperatureZone(z.x_min, z.x_max, z.y_min, z.y_max, z.temperature) for z in arena.zones),
            default_temperature=arena.default_temperature,
        )
        self._poses = self.DeclareAbstractInputPort("body_poses", AbstractValue.Make([RigidTransform()]))
        self._commands = [
            self.DeclareVectorInputPort(f"{r.name}_commands", NUM_COMMANDS) for r in world.robots
        ]
        self._parameter = self.DeclareNumericParameter(BasicVector([float(world.scenario.seed), float(world.scenario.noise)]))
        self.DeclareAbstractOutputPort("scene", lambda: AbstractValue.Make(self.empty()), self._CalcScene)

    def empty(self) -> Scene:
        n = len(self._turret)
        return Scene(0.0, 0, np.zeros((n, 2)), np.zeros(n), np.zeros(n), np.zeros(n, int), np.zeros(n, bool), **self._static)

    def set_noise(self, context, seed: int, enabled: bool) -> None:
        """Set the trial's noise seed and switch (in the system's own `context`)."""
        context.get_mutable_numeric_parameter(0).SetFromVector([float(seed), float(enabled)])

    def _CalcScene(self, context, output):
        poses = self._poses.Eval(context)
        turret_poses = [poses[b] for b in self._turret]
        xy = np.array([X.translation()[:2] for X in turret_poses]).reshape(-1, 2)
        turret_yaw = np.array([_yaw(X) for X in turret_poses])
        chassis_yaw = np.array([_yaw(poses[b]) for b in self._chassis])
        commands = np.array([port.Eval(context) for port in self._commands]).reshape(-1, NUM_COMMANDS)
        parameter = context.get_numeric_parameter(0).value()
        time = context.get_time()
        step = int(round(time / params.CONTROL_PERIOD))
        noise_on = bool(parameter[NOISE_ON])
        output.set_value(
            Scene(
                time=time,
                step=step,
                robot_xy=xy,
                chassis_yaw=chassis_yaw,
                turret_yaw=turret_yaw,
                led=commands[:, Command.LED].astype(int),
                speaker=commands[:, Command.SPEAKER] > 0.5,
                prey_xy=None if self._prey is None else poses[self._prey].translation()[:2].copy(),
                noise_enabled=noise_on,
                noise_seed=int(parameter[SEED]),
                **self._static,
            )
        )
