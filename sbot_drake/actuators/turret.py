"""Turret modes: motorised (holds the commanded angle on the chassis) or free.

The turret motor (a PD servo on `turret_joint`) holds the commanded angle relative to the
chassis (0 keeps it aligned; the transport module steers by commanding other angles, which
turns the chassis under a turret held by the structure). Freeing the turret (Exp. 2: "when
connected, the turret can rotate freely") unlocks the passive bearing `turret_release`
between the motor and the turret (joint damping TURRET_FREE_DAMPING); motorising it again
locks the bearing where it stands, and the drive subtracts the bearing's angle from the
motor's set-point so that "angle 0" still means aligned. Lock status is context data,
changed between control steps. (pydrake 1.51 cannot change PD gains per context.)
"""
from __future__ import annotations

import numpy as np

from sbot_drake.controllers.base import Command


class TurretActuation:
    """Switches turret modes between control steps (owned by the trial runner)."""

    def __init__(self, world):
        self.world = world
        self._free = np.zeros(world.num_robots, dtype=bool)  # mode in the current context

    def reset(self) -> None:
        """The template context has every turret motorised (bearing locked)."""
        self._free[:] = False

    def step(self, root_context, commands: np.ndarray) -> None:
        plant = self.world.plant
        free = commands[:, Command.TURRET_FREE] > 0.5
        changed = np.flatnonzero(free != self._free)
        if len(changed) == 0:
            return
        plant_context = plant.GetMyMutableContextFromRoot(root_context)
        for i in changed:
            joint = self.world.robots[i].turret_release
            joint.Unlock(plant_context) if free[i] else joint.Lock(plant_context)
        self._free[:] = free
