"""Gripper kernels: the light barrier's acceptance zone and the swarm-bots welds make.

The geometry is that of actuators/gripper.light_barrier (its docstring): a ring whose edge
crosses the gripper's axis between GRIPPER_BARRIER_MIN and GRIPPER_BARRIER_MAX beyond the
s-bot's edge, with its centre within `max_misalignment` of the axis, is between the teeth.
Positions in metres, angles in radians.
"""
from __future__ import annotations

import math

import numpy as np

from sbot_drake import params
from sbot_drake.kernels import kernel

NO_TARGET = -1
_BARRIER_MIN = params.GRIPPER_BARRIER_MIN
_BARRIER_MAX = params.GRIPPER_BARRIER_MAX
_RADIUS = params.SBOT_RADIUS


@kernel
def grasp_target(xy, turret_yaw, r, first, count, max_misalignment):
    """The robot (index in first..first+count-1, not r) whose ring is between robot r's
    teeth, the nearest if several, or NO_TARGET. All rings have radius SBOT_RADIUS."""
    hx, hy = math.cos(turret_yaw[r]), math.sin(turret_yaw[r])
    best, best_gap = NO_TARGET, math.inf
    for q in range(first, first + count):
        if q == r:
            continue
        ox, oy = xy[q, 0] - xy[r, 0], xy[q, 1] - xy[r, 1]
        along = ox * hx + oy * hy
        lateral = ox * hy - oy * hx
        reach = _RADIUS * _RADIUS - lateral * lateral
        if reach < 0:
            continue
        gap = along - math.sqrt(reach) - _RADIUS
        if gap < _BARRIER_MIN or gap > _BARRIER_MAX:
            continue
        if abs(math.atan2(lateral, along)) > max_misalignment:
            continue
        if gap < best_gap:
            best, best_gap = q, gap
    return best


@kernel
def largest_swarmbot(grips, first, count):
    """c of Eq. 4: the size of the largest group of robots first..first+count-1 joined by
    grips (grips[r] = gripped robot's index or NO_TARGET), 1 if none is connected."""
    label = np.arange(count)
    for _ in range(count):  # relax until every edge joins equal labels (count <= a few)
        for k in range(count):
            target = grips[first + k]
            if target != NO_TARGET:
                t = target - first
                low = min(label[k], label[t])
                label[k] = low
                label[t] = low
    best = 1
    for k in range(count):
        size = 0
        for m in range(count):
            if label[m] == label[k]:
                size += 1
        best = max(best, size)
    return best


@kernel
def connected(grips, r, first, count):
    """Whether robot r is part of a swarm-bot: it grips another or another grips it."""
    if grips[r] != NO_TARGET:
        return True
    for q in range(first, first + count):
        if grips[q] == r:
            return True
    return False
