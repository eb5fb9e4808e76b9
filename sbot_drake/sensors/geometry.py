"""Planar ray casting shared by the camera (occlusion) and the IR proximity sensors.

Rays are vectorised: R rays from one origin (2,) with unit directions (R, 2) are cast at
once against K circles or M segments, and each ray's FIRST hit is returned. Both users cast
from a robot's centre: the camera sits there, and an IR ray from the turret's edge is the
same ray from SBOT_RADIUS on. Frames: world frame, yaw counter-clockwise from +x; metres,
radians.
"""
from __future__ import annotations

import numpy as np


def wrap_angle(angle: np.ndarray | float) -> np.ndarray | float:
    """Angle(s) in rad wrapped to (-pi, pi]."""
    return angle - 2.0 * np.pi * np.ceil((angle - np.pi) / (2.0 * np.pi))


def unit_vectors(angles: np.ndarray) -> np.ndarray:
    """(R, 2) unit vectors pointing along yaw angles (R,) in rad."""
    return np.stack([np.cos(angles), np.sin(angles)], axis=-1)


def first_circle_hit(
    origin: np.ndarray, directions: np.ndarray, centres: np.ndarray, radii: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Where rays from one origin first enter one of the circles.

    Args:
        origin: (2,) origin shared by all rays (m).
        directions: (R, 2) unit directions.
        centres, radii: (K, 2) and (K,) circles (m).

    Returns:
        distance (R,) along each ray to the first circle it enters (m; inf if it hits none),
        and index (R,) of that circle (-1: none). An origin inside a circle (bodies that
        interpenetrate) hits that circle at 0 whichever way the rays point.
    """
    num_rays = len(directions)
    if len(centres) == 0:
        return np.full(num_rays, np.inf), np.full(num_rays, -1)
    to_centre = centres - origin  # (K, 2)
    beyond = np.einsum("kj,kj->k", to_centre, to_centre) - radii * radii  # |w|^2 - r^2
    inside = np.flatnonzero(beyond <= 0.0)
    if len(inside):
        return np.zeros(num_rays), np.full(num_rays, inside[0])
    along = directions @ to_centre.T  # (R, K): w . u
    discriminant = along * along - beyond
    # Only the few ray/circle pairs that meet, in front of the origin, need a square root.
    hits = np.flatnonzero((discriminant >= 0.0) & (along >= 0.0))
    entry = np.full(along.size, np.inf)
    entry[hits] = along.ravel()[hits] - np.sqrt(discriminant.ravel()[hits])
    entry = entry.reshape(along.shape)
    index = entry.argmin(axis=1)
    distance = entry[np.arange(num_rays), index]
    return distance, np.where(distance < np.inf, index, -1)


def first_segment_hit(
    origin: np.ndarray, directions: np.ndarray, segments: np.ndarray
) -> np.ndarray:
    """(R,) distance (m) along each ray from `origin` (2,) to the first segment it crosses.

    `directions` (R, 2) unit vectors; `segments` (M, 4) rows [x0, y0, x1, y1] (m). inf where
    a ray crosses none; a ray parallel to a segment misses it.
    """
    if len(segments) == 0:
        return np.full(len(directions), np.inf)
    start = segments[:, :2] - origin  # (M, 2)
    normal = (segments[:, 2:] - segments[:, :2]) @ _PERP  # perp(edge), (M, 2)
    # origin + t u meets start + s edge at t = cross(start, edge) / cross(u, edge) and
    # s = cross(start, u) / cross(u, edge), with cross(a, b) = a . perp(b). Layout (M, R):
    # the final reduction over the few segments runs along the first axis.
    denominator = normal @ directions.T  # cross(u, edge)
    with np.errstate(divide="ignore", invalid="ignore"):  # parallel rays: inf or nan, a miss
        t = np.einsum("mj,mj->m", start, normal)[:, None] / denominator
        s = (start @ _PERP) @ directions.T / -denominator
    hit = (t >= 0.0) & (s >= 0.0) & (s <= 1.0)
    return np.where(hit, t, np.inf).min(axis=0)


_PERP = np.array([[0.0, -1.0], [1.0, 0.0]])  # v @ _PERP = perp(v) = (v_y, -v_x)
