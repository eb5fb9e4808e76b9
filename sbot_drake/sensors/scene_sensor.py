"""What every scene sensor shares: the "scene" input port and vector outputs.

A sensor is a pure function `reading(scene, robot_index) -> np.ndarray`; `SceneSensor`
turns such functions into output ports of a pydrake LeafSystem, so each wrapper is a few
lines. Outputs depend only on the scene input (not on time), so Drake recomputes them only
when a new scene arrives. A sensor that computes all robots at once (`reading_all(scene)`,
one row per robot) serves each robot's system its row through `memo_row`.
"""
from __future__ import annotations

from typing import Callable

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import Context, LeafSystem

from sbot_drake.params import SBOT_RADIUS
from sbot_drake.scene import Colour, Scene

Reading = Callable[[Scene, int], np.ndarray]


def make_scene(
    robot_xy,
    turret_yaw=0.0,
    chassis_yaw=None,
    led=Colour.OFF,
    speaker=False,
    **fields,
) -> Scene:
    """A `Scene` of s-bots at `robot_xy` (N, 2) m, for tests and for the port's default value.

    `turret_yaw`, `chassis_yaw` (rad; default: the turret's), `led` and `speaker` are one
    value for all robots or one per robot; `fields` sets any other `Scene` attribute
    (prey_xy, walls, lights, zones, noise, ...). time and step are 0 unless given.
    """
    robot_xy = np.asarray(robot_xy, dtype=float).reshape(-1, 2)
    n = len(robot_xy)
    turret_yaw = np.broadcast_to(np.asarray(turret_yaw, dtype=float), n).copy()
    chassis = turret_yaw if chassis_yaw is None else np.asarray(chassis_yaw, dtype=float)
    fields.setdefault("time", 0.0)
    fields.setdefault("step", 0)
    fields.setdefault("robot_radius", SBOT_RADIUS)
    return Scene(
        robot_xy=robot_xy,
        chassis_yaw=np.broadcast_to(chassis, n).copy(),
        turret_yaw=turret_yaw,
        led=np.broadcast_to(np.asarray(led, dtype=int), n).copy(),
        speaker=np.broadcast_to(np.asarray(speaker, dtype=bool), n).copy(),
        **fields,
    )


def empty_scene() -> Scene:
    """A valid scene with no robots, no prey, no walls: the scene port's default value."""
    return make_scene(np.zeros((0, 2)))


def robot_indices(scene: Scene, robots) -> np.ndarray:
    """`robots` (indices, any sequence) as an index array; every robot of `scene` when None."""
    return np.arange(scene.num_robots) if robots is None else np.asarray(robots, dtype=int).reshape(-1)


def memo_row(scene: Scene, key: str, read_all: Callable[[Scene], np.ndarray], i: int) -> np.ndarray:
    """Robot `i`'s row of `read_all(scene)` (one row per robot), for per-robot systems.

    `read_all` runs once per scene (`Scene.memo` under `key`); every robot's system then
    takes its row. Rows are read-only views of the shared result.
    """

    def compute() -> np.ndarray:
        readings = read_all(scene)
        readings.setflags(write=False)
        return readings

    return scene.memo(key, compute)[i]


class SceneSensor(LeafSystem):
    """Base of the sensors of s-bot `robot_index`: declares the abstract "scene" input port."""

    def __init__(self, robot_index: int, name: str):
        super().__init__()
        self.robot_index = robot_index
        self.set_name(f"sbot{robot_index}/{name}")
        self._scene_port = self.DeclareAbstractInputPort("scene", AbstractValue.Make(empty_scene()))
        self._scene_ticket = self.input_port_ticket(self._scene_port.get_index())

    def scene(self, context: Context) -> Scene:
        """The scene on the input port."""
        return self._scene_port.Eval(context)

    def DeclareSceneVectorOutput(self, name: str, size: int, reading: Reading):
        """Declares vector output `name` (size `size`) = reading(scene, robot_index)."""

        def calc(context, output):
            output.SetFromVector(reading(self.scene(context), self.robot_index))

        return self.DeclareVectorOutputPort(
            name, size, calc, prerequisites_of_calc={self._scene_ticket}
        )

    def DeclareSceneAbstractOutput(
        self, name: str, model_value, reading: Callable[[Scene, int], object]
    ):
        """Declares abstract output `name` = reading(scene, robot_index), like `model_value`."""

        def calc(context, output):
            output.set_value(reading(self.scene(context), self.robot_index))

        return self.DeclareAbstractOutputPort(
            name,
            lambda: AbstractValue.Make(model_value),
            calc,
            prerequisites_of_calc={self._scene_ticket},
        )
