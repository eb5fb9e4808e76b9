"""The turret motor's set-point: the commanded angle on the chassis, reached the short way.

The turret is the motor (`turret_joint`, angle m) followed by the passive bearing
(`turret_release`, angle b) that is unlocked while the turret is free (actuators/turret.py).
The turret's angle on the chassis is m + b. When the motor holds a commanded angle c, any
m with m + b = c + 2 pi k puts the turret there; the set-point is the one nearest the
motor's current angle:

    m_d = c - b + 2 pi round((m + b - c) / (2 pi))

so that the motor never turns more than half a turn (|m_d - m| <= pi). Without the rounding
a turret that turned freely through many revolutions while connected (b of tens of rad)
would be unwound all the way at the motor's full torque on release, spinning the s-bot
off the floor (found in the Fig. 15 post-evaluation: it flagged those trials "diverged").
With b = 0 and |m - c| < pi (Experiment 1: the turret is never freed and the motor tracks
its commands) the rounding term is exactly 0 and m_d = c bit for bit.

actuators/drive.py evaluates the same formula symbolically (a C++ system); tests compare
the two.
"""
import math

from sbot_drake.kernels import kernel

TWO_PI = 2.0 * math.pi


@kernel
def motor_setpoint(command, motor, bearing):
    """m_d (rad): the motor angle nearest `motor` that puts the turret at `command` on the
    chassis, given the bearing's angle `bearing` (all rad, unwrapped)."""
    return command - bearing + TWO_PI * math.floor((motor + bearing - command) / TWO_PI + 0.5)
