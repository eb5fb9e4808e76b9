"""Ray-casting kernels of Experiment 1's perception (Sec. 4.2, Appendix A.1), over arrays
of robots (robot index first): the omnidirectional camera with occlusion, the IR proximity
ring and the feature extraction (N1, N2).

The formulas and rules are those documented in sensors/camera.py, sensors/proximity.py
and sensors/features.py, whose systems call these kernels for a whole scene (their
per-robot systems then take their rows).

Geometry is planar in the world frame W: positions in metres, yaws in radians
counter-clockwise from +x. Round bodies (s-bots, the prey) are circles (centre (K, 2),
radius (K,)); walls are segments [x0, y0, x1, y1] (M, 4). Every ray is cast from a robot's
centre (the camera sits there; an IR ray from the turret's edge is the same ray from
SBOT_RADIUS on) and reports its FIRST hit.
"""
from __future__ import annotations

import math

import numpy as np

from sbot_drake import params
from sbot_drake.kernels import kernel
from sbot_drake.kernels.sensors import noisy
from sbot_drake.scene import Colour

# Camera: perpendicular offsets, as fractions of the target's radius, of the rays through
# the middle of each of the CAMERA_OCCLUSION_RAYS equal-width slices of a ring's silhouette.
SLICE_OFFSETS = (2 * np.arange(params.CAMERA_OCCLUSION_RAYS) + 1) / params.CAMERA_OCCLUSION_RAYS - 1
# IR sensor k looks along turret_yaw + 2 pi k / PROXIMITY_COUNT (rad, turret frame).
PROXIMITY_ANGLES = 2 * np.pi * np.arange(params.PROXIMITY_COUNT) / params.PROXIMITY_COUNT
# A light on a wall's face is not hidden by that face (rounding must not decide it), m.
LIGHT_WALL_SLACK = 1e-6

_OFF, _RED, _BLUE, _LIGHT = int(Colour.OFF), int(Colour.RED), int(Colour.BLUE), int(Colour.LIGHT)
_NOISE = params.NOISE_FRACTION
_SBOT_RADIUS = params.SBOT_RADIUS
_PROXIMITY_RANGE = params.PROXIMITY_RANGE
_RED_FIELD = params.FEATURE_RED_FIELD
_BLUE_ANGLE = params.FEATURE_BLUE_ANGLE
_AHEAD_NEAR = params.FEATURE_AHEAD_NEAR
_AHEAD_FAR = params.FEATURE_AHEAD_FAR
_COLLISION_DISTANCE = params.FEATURE_COLLISION_DISTANCE


@kernel
def wrap_angle(angle):
    """An angle (rad) wrapped to (-pi, pi]."""
    return angle - 2.0 * math.pi * math.ceil((angle - math.pi) / (2.0 * math.pi))


@kernel
def wrap_angles(angles):
    """A copy of the 1-D array `angles` (rad), each wrapped to (-pi, pi]."""
    out = np.empty_like(angles)
    for k in range(angles.shape[0]):
        out[k] = wrap_angle(angles[k])
    return out


@kernel
def first_circle_hit(ox, oy, ux, uy, centres, radii, skip):
    """(distance, index): where the ray from (ox, oy) along the unit vector (ux, uy) first
    enters one of the circles, circle `skip` (the caster's own body; -1: none) left out.

    distance in m (inf and index -1 when it meets none; the lowest index on a tie). A ray
    whose origin is inside circles (bodies that interpenetrate) hits the lowest-indexed of
    them at 0, whichever way it points."""
    best = math.inf
    index = -1
    for c in range(centres.shape[0]):
        if c == skip:
            continue
        wx = centres[c, 0] - ox
        wy = centres[c, 1] - oy
        along = ux * wx + uy * wy  # w . u
        beyond = wx * wx + wy * wy - radii[c] * radii[c]  # |w|^2 - r^2
        if beyond <= 0.0:
            entry = -math.inf  # inside: beats every entry
        else:
            discriminant = along * along - beyond
            if discriminant < 0.0 or along < 0.0:
                continue
            entry = along - math.sqrt(discriminant)
        if entry < best:
            best = entry
            index = c
    if best == -math.inf:
        best = 0.0
    return best, index


@kernel
def first_segment_hit(ox, oy, ux, uy, walls):
    """Distance (m) along the ray from (ox, oy) along (ux, uy) to the first wall segment it
    crosses; inf when it crosses none (a ray parallel to a segment misses it)."""
    best = math.inf
    for m in range(walls.shape[0]):
        x0, y0, x1, y1 = walls[m, 0], walls[m, 1], walls[m, 2], walls[m, 3]
        # origin + t u meets start + s edge: t = cross(start, edge) / cross(u, edge),
        # s = cross(start, u) / cross(u, edge), cross(a, b) = a_x b_y - a_y b_x.
        nx, ny = y1 - y0, x0 - x1  # perp(edge)
        denominator = nx * ux + ny * uy
        if denominator == 0.0:
            continue
        sx, sy = x0 - ox, y0 - oy
        t = (sx * nx + sy * ny) / denominator
        s = (sy * ux - sx * uy) / -denominator
        if t >= 0.0 and 0.0 <= s <= 1.0 and t < best:
            best = t
    return best


@kernel
def proximity(xy, turret_yaw, own, centres, radii, walls, noise, out):
    """IR proximity readings (sensors/proximity.py): reading = (1 - d / PROXIMITY_RANGE)^2
    clipped to [0, 1], d (m) from the sensor (SBOT_RADIUS from the centre) to the nearest
    body or wall along its ray, plus 5% uniform noise.

    xy (n, 2) m and turret_yaw (n,) rad of the observing robots; own (n,) each one's row in
    `centres` (its body is not seen); centres (K, 2), radii (K,), walls (M, 4); noise (n,
    PROXIMITY_COUNT) draws in [-1, 1]; out (n, PROXIMITY_COUNT) written."""
    for r in range(xy.shape[0]):
        for k in range(PROXIMITY_ANGLES.shape[0]):
            angle = turret_yaw[r] + PROXIMITY_ANGLES[k]
            ux, uy = math.cos(angle), math.sin(angle)
            body, _ = first_circle_hit(xy[r, 0], xy[r, 1], ux, uy, centres, radii, own[r])
            wall = first_segment_hit(xy[r, 0], xy[r, 1], ux, uy, walls)
            from_sensor = min(body, wall) - _SBOT_RADIUS
            closeness = min(max(1.0 - from_sensor / _PROXIMITY_RANGE, 0.0), 1.0)
            out[r, k] = noisy(closeness * closeness, noise[r, k], 1.0)


@kernel
def _ring_visible(ox, oy, direction, apparent, target, centres, radii, walls, own):
    """Whether at least one of a ring's slice rays reaches ring `target` before any other
    body or wall (sensors/camera.py's occlusion rule)."""
    for s in range(SLICE_OFFSETS.shape[0]):
        angle = direction + math.asin(SLICE_OFFSETS[s] * apparent)
        ux, uy = math.cos(angle), math.sin(angle)
        body_distance, body = first_circle_hit(ox, oy, ux, uy, centres, radii, own)
        if body == target and body_distance < first_segment_hit(ox, oy, ux, uy, walls):
            return True
    return False


@kernel
def camera(xy, turret_yaw, own, centres, radii, colours, light_xy, walls, max_range,
           range_noise, bearing_noise, ranges, bearings, codes, indices, counts):
    """What each observer's omnidirectional camera sees (sensors/camera.py), nearest first.

    Observers: xy (n, 2) m, turret_yaw (n,) rad, own (n,) their rows in `centres`. Bodies:
    centres (K, 2) m, radii (K,) m, colours (K,) `Colour` codes. light_xy (L, 2) m; walls
    (M, 4) m; max_range (m) for rings; range_noise, bearing_noise (n,) draws in [-1, 1].
    Written, per observer r, in its first counts[r] columns of the (n, K + L) outputs:
    ranges (m, centre to centre, + 5% of max_range noise), bearings (rad, turret frame,
    (-pi, pi], + 5% of pi noise), codes (`Colour`; LIGHT for a light), indices (row in
    `centres`, or -1 - k for light k). Sorted by noisy range, stable: on a tie rings come
    before lights and lower rows before higher ones.
    """
    num_circles = centres.shape[0]
    for r in range(xy.shape[0]):
        ox, oy = xy[r, 0], xy[r, 1]
        n = 0
        for target in range(num_circles + light_xy.shape[0]):
            if target < num_circles:
                if target == own[r] or colours[target] == _OFF:
                    continue
                dx, dy = centres[target, 0] - ox, centres[target, 1] - oy
            else:
                dx, dy = light_xy[target - num_circles, 0] - ox, light_xy[target - num_circles, 1] - oy
            distance = math.hypot(dx, dy)
            direction = math.atan2(dy, dx)
            if target < num_circles:
                if distance > max_range:
                    continue
                # sin of the angular half-width; an observer on the centre sees it all around
                apparent = min(radii[target] / distance, 1.0) if distance > 0.0 else 1.0
                if not _ring_visible(ox, oy, direction, apparent, target, centres, radii, walls, own[r]):
                    continue
                code, index = colours[target], target
            else:  # a light is a point above the bodies: hidden by walls only
                if not first_segment_hit(ox, oy, math.cos(direction), math.sin(direction), walls) > distance - LIGHT_WALL_SLACK:
                    continue
                code, index = _LIGHT, num_circles - 1 - target
            noisy_range = distance + _NOISE * max_range * range_noise[r]
            bearing = wrap_angle(direction - turret_yaw[r] + _NOISE * math.pi * bearing_noise[r])
            slot = n  # insertion sort by range, stable
            while slot > 0 and ranges[r, slot - 1] > noisy_range:
                ranges[r, slot] = ranges[r, slot - 1]
                bearings[r, slot] = bearings[r, slot - 1]
                codes[r, slot] = codes[r, slot - 1]
                indices[r, slot] = indices[r, slot - 1]
                slot -= 1
            ranges[r, slot], bearings[r, slot], codes[r, slot], indices[r, slot] = noisy_range, bearing, code, index
            n += 1
        counts[r] = n


@kernel
def blue_matters(blue_range, blue_bearing, red_bearing):
    """Rule 1(c) of the feature extraction for a blue object nearer than the red one: it is
    within FEATURE_BLUE_ANGLE of the red object's direction (|beta|), or near (d_b < D) and
    in the field ahead (|bearing| <= FEATURE_RED_FIELD). Ranges m, bearings rad."""
    near_ahead = blue_range < _COLLISION_DISTANCE and abs(blue_bearing) <= _RED_FIELD
    return near_ahead or abs(wrap_angle(blue_bearing - red_bearing)) <= _BLUE_ANGLE


@kernel
def features(ranges, bearings, codes, counts, out):
    """(N1, N2) of Appendix A.1 (rules in sensors/features.py) for each observer.

    ranges (m), bearings (rad), codes (`Colour`): (n, D) detections, the first counts[r] of
    row r valid, in any order; out (n, 2) written with 0 or 1."""
    for r in range(ranges.shape[0]):
        red = -1  # the nearest red object in the field (the first one on a tie)
        for d in range(counts[r]):
            if codes[r, d] == _RED and abs(bearings[r, d]) <= _RED_FIELD:
                if red < 0 or ranges[r, d] < ranges[r, red]:
                    red = d
        n1, n2 = 0, 0
        if red >= 0:
            hidden = False
            for d in range(counts[r]):
                if codes[r, d] == _BLUE and ranges[r, d] < ranges[r, red] and blue_matters(
                        ranges[r, d], bearings[r, d], bearings[r, red]):
                    hidden = True
                    break
            if not hidden:
                ahead = _AHEAD_NEAR if ranges[r, red] < _COLLISION_DISTANCE else _AHEAD_FAR
                if abs(bearings[r, red]) <= ahead:
                    n1, n2 = 1, 1
                elif bearings[r, red] > 0.0:
                    n1 = 1
                else:
                    n2 = 1
        out[r, 0] = n1
        out[r, 1] = n2
