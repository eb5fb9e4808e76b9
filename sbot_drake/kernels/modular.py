"""Kernels of Experiment 1's modular controller (Sec. 4.2): the assembly module's
perceptron (Fig. 7) and the transport module's alignment arithmetic (Algorithm II lines
3-11), over arrays of robots (robot index first).

The decisions around them (Algorithm I's grasp test and hand-over, Algorithm II's waiting,
stagnation counting and recovery) are branches on one s-bot's memory and stay in
controllers/assembly.py and controllers/transport.py, which call these kernels.
"""
from __future__ import annotations

import math

from sbot_drake import params
from sbot_drake.kernels import kernel
from sbot_drake.kernels.vision import wrap_angle

_WHEEL_SPEED_LIMIT = params.WHEEL_SPEED_LIMIT
_HARD_ALIGNMENT_ANGLE = params.HARD_ALIGNMENT_ANGLE
_HARD_ALIGNMENT_GAIN = params.HARD_ALIGNMENT_GAIN


@kernel
def perceptron(weights, inputs, out):
    """The assembly perceptron (Fig. 7), one row per robot:
    out[r, j] = sigma(sum_i w_ij N_i + w_bj) for j = 5, 6, 7 (columns 0, 1, 2), N_b = 1.

    weights (R, 15) laid out output by output [w_15, w_25, w_35, w_45, w_b5, w_16, ...];
    inputs (R, 4): N1, N2 in {0, 1}, N3, N4 in [0, 1]; out (R, 3) in (0, 1) written."""
    for r in range(weights.shape[0]):
        for j in range(3):
            activation = weights[r, 5 * j + 4]  # the bias weight times N_b = 1
            for i in range(4):
                activation += weights[r, 5 * j + i] * inputs[r, i]
            out[r, j] = 1.0 / (1.0 + math.exp(-activation))


@kernel
def alignment(alpha, turret_command, turret_angle):
    """Algorithm II lines 3-11 for one s-bot: where to turn the turret and the treels.

    alpha: target direction (rad, turret frame); turret_command: the last turret set-point
    (rad, unwrapped); turret_angle: the turret's yaw relative to the chassis (rad).
    Returns (turret set-point (rad): the chassis onto alpha by the short way; mismatch:
    the target's bearing in the chassis frame (rad); hard: True for line 9's hard
    alignment; left, right: treel speeds (rad/s) of line 9's turn on the spot or line 11's
    soft alignment, the outer treel at full speed)."""
    turret = turret_command + wrap_angle(-alpha - turret_command)
    mismatch = wrap_angle(alpha + turret_angle)
    v = _WHEEL_SPEED_LIMIT
    if abs(mismatch) > _HARD_ALIGNMENT_ANGLE:
        spin = min(max(_HARD_ALIGNMENT_GAIN * mismatch, -v), v)
        return turret, mismatch, True, -spin, spin
    inner = v * (1.0 - abs(mismatch) / _HARD_ALIGNMENT_ANGLE)
    if mismatch > 0.0:
        return turret, mismatch, False, inner, v
    return turret, mismatch, False, v, inner
