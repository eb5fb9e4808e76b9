"""The values the parts of an s-bot pass each other, in one low-level module.

Controllers, actuators, the world and the scenario schema all read these; this module
imports nothing else of the package, so none of them has to import another to agree on a
layout (no import cycles).

- `Command`: the layout of a controller's command vector (see controllers/base.py).
- `GripperStatus`, `NO_TARGET`: a gripper's state and "holds nothing" (actuators/gripper.py).
- `PREY`: the key of the prey among the welds' targets (world.py).
- `START_RULES`: the transport module's start rules a scenario may name (scenario.py,
  controllers/transport.py).
"""
from __future__ import annotations

import enum


class Command(enum.IntEnum):
    """Indices into a controller's command vector: wheel speeds (rad/s), turret angle on the
    chassis (rad), turret free (1) or motorised (0), gripper close (1) or open (0), LED
    colour (scene.Colour code), loudspeaker on (1) or off (0)."""

    LEFT = 0
    RIGHT = 1
    TURRET_ANGLE = 2
    TURRET_FREE = 3
    GRIPPER_CLOSE = 4
    LED = 5
    SPEAKER = 6


NUM_COMMANDS = len(Command)


class GripperStatus(enum.IntEnum):
    OPEN = 0
    CONNECTED = 1
    CLOSED_EMPTY = 2


NO_TARGET = -1
PREY = "prey"  # target key of the prey in World.welds

START_RULES = ("paper", "collective", "hold")  # controllers/transport.py
