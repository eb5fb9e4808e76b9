"""Sensor kernels of Experiment 2 (Sec. 5.1.1), over arrays of robots (robot index first).

Robots are grouped in scenes: robot r belongs to scene r // robots_per_scene, and only
robots of the same scene see or hear each other. Every kernel takes the noise draws of its
channel, `noise` (R, k) uniform in [-1, 1] (zeros when noise is off; `scene.draw_noise`
gives them, keyed by (trial seed, control step)), and adds NOISE_FRACTION of the sensor's
saturation times the draw, clipping to the sensor's range before and after
(`noisy`). The formulas are those documented in sensors/light.py,
sensors/sound.py, sensors/temperature.py and sensors/traction.py, whose systems call these
kernels with one robot.

Units: positions in metres (world frame), angles in radians (counter-clockwise from +x),
forces in newtons; readings in [0, 1] (sensor units).
"""
from __future__ import annotations

import math

import numpy as np

from sbot_drake import params
from sbot_drake.kernels import kernel

LIGHT_SPACING = 2 * math.pi / params.LIGHT_COUNT  # rad between neighbouring light sensors
MIC_ANGLES = np.array(params.SOUND_DIRECTIONS)  # rad, chassis frame
TRACTION_DIRECTIONS = np.radians([0.0, -90.0, 180.0, 90.0])  # front, right, back, left
_NOISE = params.NOISE_FRACTION
_SBOT_RADIUS = params.SBOT_RADIUS
_SOUND_RANGE = params.SOUND_RANGE
_LIGHT_SATURATION = params.LIGHT_SATURATION
_LIGHT_COUNT = params.LIGHT_COUNT
_TRACTION_SATURATION = params.TRACTION_SATURATION


@kernel
def noisy(value, draw, saturation):
    """clip(clip(value, 0, s) + NOISE_FRACTION s draw, 0, s): the paper's noise, "uniformly
    distributed within the 5% of the sensors saturation value" (Sec. 5.1.1), for one
    reading with saturation s and one uniform draw in [-1, 1]. The reading is clipped to
    the sensor's range first and after, so noise never leaves the range."""
    clean = min(max(value, 0.0), saturation)
    return min(max(clean + _NOISE * saturation * draw, 0.0), saturation)


@kernel
def front_back_sensors(chassis_yaw, turret_yaw):
    """(front, back): indices of the turret's light sensors whose axes are nearest the
    chassis front and back (rad in; sensor k points along turret_yaw + 2 pi k / 8)."""
    front = int(np.rint((chassis_yaw - turret_yaw) / LIGHT_SPACING)) % _LIGHT_COUNT
    back = int(np.rint((chassis_yaw + math.pi - turret_yaw) / LIGHT_SPACING)) % _LIGHT_COUNT
    return front, back


@kernel
def light_reading(x, y, axis, light_xy, light_intensity):
    """Noise-free reading of one light sensor at (x, y) pointing along `axis`: the sum over
    lights of intensity max(0, cos(angle off the axis)) / d^2, d floored at the body radius."""
    total = 0.0
    for k in range(light_xy.shape[0]):
        dx, dy = light_xy[k, 0] - x, light_xy[k, 1] - y
        d = max(math.hypot(dx, dy), _SBOT_RADIUS)
        total += light_intensity[k] * max(0.0, math.cos(math.atan2(dy, dx) - axis)) / (d * d)
    return total


@kernel
def light_front_back(xy, chassis_yaw, turret_yaw, light_xy, light_intensity, robots_per_scene, noise, out):
    """N8, N9: the light readings at the chassis front and back (Sec. 5.1.1).

    xy (R, 2), chassis_yaw, turret_yaw (R,); light_xy (S, L, 2) and light_intensity (S, L)
    per scene; noise (R, LIGHT_COUNT) the light channel's draws (sensor k's draw is column
    k); out (R, 2) written."""
    for r in range(xy.shape[0]):
        s = r // robots_per_scene
        front, back = front_back_sensors(chassis_yaw[r], turret_yaw[r])
        for column, k in ((0, front), (1, back)):
            axis = turret_yaw[r] + LIGHT_SPACING * k
            value = light_reading(xy[r, 0], xy[r, 1], axis, light_xy[s], light_intensity[s])
            out[r, column] = noisy(value, noise[r, k], _LIGHT_SATURATION)


@kernel
def sound(xy, chassis_yaw, speaker, robots_per_scene, noise, out):
    """N5-N7: the three directional microphones (sensors/sound.py's formula).

    Microphone m points along chassis_yaw + MIC_ANGLES[m]; it hears every other robot of
    its scene whose loudspeaker is on with loudness max(0, 1 - d / SOUND_RANGE) times the
    cardioid (1 + cos(angle off its axis)) / 2. xy (R, 2), chassis_yaw (R,), speaker (R,)
    bool; noise (R, 3); out (R, 3) written."""
    for r in range(xy.shape[0]):
        first = (r // robots_per_scene) * robots_per_scene
        for m in range(MIC_ANGLES.shape[0]):
            axis = chassis_yaw[r] + MIC_ANGLES[m]
            total = 0.0
            for q in range(first, first + robots_per_scene):
                if q == r or not speaker[q]:
                    continue
                dx, dy = xy[q, 0] - xy[r, 0], xy[q, 1] - xy[r, 1]
                loudness = max(0.0, 1.0 - math.hypot(dx, dy) / _SOUND_RANGE)
                total += loudness * 0.5 * (1.0 + math.cos(math.atan2(dy, dx) - axis))
            out[r, m] = noisy(total, noise[r, m], 1.0)


@kernel
def temperature(xy, zones, default_temperature, robots_per_scene, noise, clean, out):
    """N10: the binary temperature sensor (1 high, 0 low).

    zones (S, Z, 5): per scene rows [x_min, x_max, y_min, y_max, temperature], the last
    zone containing the robot wins (rows with x_min > x_max are unused);
    default_temperature (S,) outside every zone. clean (R,) gets the noise-free value
    (Gamma_s of Appendix A.2), out (R,) the noisy reading; noise (R,)."""
    for r in range(xy.shape[0]):
        s = r // robots_per_scene
        value = default_temperature[s]
        for z in range(zones.shape[1]):
            zone = zones[s, z]
            if zone[0] <= xy[r, 0] < zone[1] and zone[2] <= xy[r, 1] < zone[3]:
                value = zone[4]
        clean[r] = value
        out[r] = noisy(value, noise[r], 1.0)


@kernel
def traction4(force, noise, out):
    """N1-N4: the traction force encoded for the chassis directions front, right, back,
    left (Baldassarre et al. 2003): min(1, |f| / TRACTION_SATURATION) max(0, cos(angle -
    phi)). force (R, 2): the turret's pull on the chassis (N, chassis frame, noise-free);
    noise (R, 2): draws added to f_x, f_y (5% of the saturation); out (R, 4) written."""
    for r in range(force.shape[0]):
        fx = force[r, 0] + _NOISE * _TRACTION_SATURATION * noise[r, 0]
        fy = force[r, 1] + _NOISE * _TRACTION_SATURATION * noise[r, 1]
        intensity = math.hypot(fx, fy)
        angle = math.atan2(fy, fx) if intensity > 0 else 0.0
        scaled = min(1.0, intensity / _TRACTION_SATURATION)
        for k in range(4):
            out[r, k] = scaled * max(0.0, math.cos(angle - TRACTION_DIRECTIONS[k]))


@kernel
def light_all(xy, turret_yaw, light_xy, light_intensity, robots_per_scene, noise, out):
    """All LIGHT_COUNT light sensors: sensor k of robot r points along turret_yaw[r] + 2 pi
    k / 8; out (R, 8) written (arguments as for light_front_back)."""
    for r in range(xy.shape[0]):
        s = r // robots_per_scene
        for k in range(_LIGHT_COUNT):
            value = light_reading(xy[r, 0], xy[r, 1], turret_yaw[r] + LIGHT_SPACING * k, light_xy[s], light_intensity[s])
            out[r, k] = noisy(value, noise[r, k], _LIGHT_SATURATION)
