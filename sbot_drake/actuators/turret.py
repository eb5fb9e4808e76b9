"""Turret modes: motorised (holds the commanded angle on the chassis) or free.

The turret motor (a PD servo on `turret_joint`) holds the commanded angle relative to the
chassis (0 keeps it aligned; the transport module steers by commanding other angles, which
turns the chassis under a turret held by the structure). Freeing the turret (Exp. 2: "when
connected, the turret can rotate freely") unlocks the passive bearing `turret_release`
between the motor and the turret (joint damping TURRET_FREE_DAMPING); motorising it again
locks the bearing where it stands, and the drive subtracts the bearing's angle from the
motor's set-point so that "angle 0" still means aligned. The mode is the `Turret` system's
state; the lock status is context data, changed between control steps by `TurretLocks`.
(pydrake 1.51 cannot change PD gains per context.)
"""
from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from sbot_drake.forced import update_together
from sbot_drake.signals import NUM_COMMANDS, Command


class Turret(LeafSystem):
    """`sbot{i}/turret`: input "commands" (the robot's controller); output "free" (1: the
    turret turns freely, 0: motorised). Its mode is discrete state set by its own update, a
    forced event the trial runner triggers at each control instant after the controllers
    decided; `TurretLocks` copies the mode into the bearing's lock."""

    def __init__(self, robot_index: int):
        super().__init__()
        self.robot_index = robot_index
        self._commands = self.DeclareVectorInputPort("commands", NUM_COMMANDS)
        self._free = self.DeclareDiscreteState(1)
        self.DeclareStateOutputPort("free", self._free)
        self.DeclareForcedUnrestrictedUpdateEvent(self._Update)

    def decide(self, root_context) -> None:
        update_together([self], root_context)

    def free(self, root_context) -> bool:
        return bool(self.GetMyContextFromRoot(root_context).get_discrete_state(self._free).value()[0] > 0.5)

    def _Update(self, context, state):
        free = self._commands.Eval(context)[Command.TURRET_FREE] > 0.5
        state.get_mutable_discrete_state(self._free).SetFromVector([float(free)])


class TurretLocks:
    """Copies the turret systems' modes into the bearings' locks (owned by the trial runner)."""

    def __init__(self, world, turrets: list[Turret]):
        self.world = world
        self.turrets = turrets
        self._free = np.zeros(len(turrets), dtype=bool)  # mode applied in the current context

    def reset(self) -> None:
        """The template context has every turret motorised (bearing locked)."""
        self._free[:] = False

    def decide_and_copy(self, root_context, commands: np.ndarray) -> None:
        """Run the updates of the turrets whose commanded mode differs from their own (the
        others' would change nothing; `commands`: this instant's, N x NUM_COMMANDS) and
        lock or unlock the bearings that changed."""
        asked = commands[:, Command.TURRET_FREE] > 0.5
        update_together([t for t, a, f in zip(self.turrets, asked, self._free) if a != f], root_context)
        free = np.array([turret.free(root_context) for turret in self.turrets], dtype=bool)
        changed = np.flatnonzero(free != self._free)
        if len(changed) == 0:
            return
        plant_context = self.world.plant.GetMyMutableContextFromRoot(root_context)
        for i in changed:
            joint = self.world.robots[i].turret_release
            joint.Unlock(plant_context) if free[i] else joint.Lock(plant_context)
        self._free[:] = free
