"""A scripted controller: commands from a time schedule in the scenario file (demos, tests)."""
from __future__ import annotations

import bisect
import math

import numpy as np

from sbot_drake.controllers.base import Controller, make_commands
from sbot_drake.scene import Colour


class ScriptedController(Controller):
    """Plays `schedule` (a list of scenario.ScheduleStep): each step holds from its `t` (s)
    until the next one's."""

    def __init__(self, robot_index: int, schedule):
        self._times = [step.t for step in schedule]
        self._commands = [
            make_commands(
                left=step.left,
                right=step.right,
                turret_angle=math.radians(step.turret_deg),
                turret_free=step.turret_free,
                gripper_close=step.gripper == "close",
                led=Colour.parse(step.led),
                speaker=step.speaker,
            )
            for step in schedule
        ]
        super().__init__(robot_index, self._commands[0] if self._times[0] <= 0 else None, inputs=())

    def commands_at(self, t: float) -> np.ndarray:
        k = bisect.bisect_right(self._times, t + 1e-9) - 1
        return self._commands[k] if k >= 0 else make_commands()

    def compute(self, context, state) -> np.ndarray:
        return self.commands_at(self.control_time(context))
