"""Planar ray casting shared by the camera (occlusion) and the IR proximity sensors.

Rays are vectorised over every robot at once: R rays, ray r from origins[r] (2,) along the
unit direction directions[r] (2,), are cast together, and each ray's FIRST hit is returned.
Against circles each ray is tested only against its own candidate circles, given as
(ray, circle) index pairs, so that a caller can leave out the bodies that cannot matter (the
observer's own body, bodies out of range or out of the line of sight); against wall
segments every ray is tested against every segment. Both users cast from a robot's centre:
the camera sits there, and an IR ray from the turret's edge is the same ray from
SBOT_RADIUS on. Frames: world frame, yaw counter-clockwise from +x; metres, radians.
"""
from __future__ import annotations

import numpy as np


def wrap_angle(angle: np.ndarray | float) -> np.ndarray | float:
    """Angle(s) in rad wrapped to (-pi, pi]."""
    return angle - 2.0 * np.pi * np.ceil((angle - np.pi) / (2.0 * np.pi))


def unit_vectors(angles: np.ndarray) -> np.ndarray:
    """(..., 2) unit vectors pointing along yaw angles (...) in rad."""
    vectors = np.empty(np.shape(angles) + (2,))
    np.cos(angles, out=vectors[..., 0])
    np.sin(angles, out=vectors[..., 1])
    return vectors


def first_circle_hit(
    origins: np.ndarray,
    directions: np.ndarray,
    centres: np.ndarray,
    radii: np.ndarray,
    ray: np.ndarray,
    circle: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Where rays first enter one of their candidate circles.

    Args:
        origins, directions: (R, 2) ray origins (m) and unit directions.
        centres, radii: (K, 2) and (K,) circles (m).
        ray, circle: (P,) candidate pairs, in any order: ray ray[p] is tested against
            circle circle[p].

    Returns:
        distance (R,) along each ray to the first candidate circle it enters (m; inf if it
        hits none), and index (R,) of that circle (-1: none; the lowest index on a tie). A
        ray whose origin is inside one of its candidates (bodies that interpenetrate) hits
        the lowest-indexed such circle at 0, whichever way it points.
    """
    num_rays, num_circles = len(origins), len(centres)
    if len(ray) == 0:
        return np.full(num_rays, np.inf), np.full(num_rays, -1)
    # Per pair: w = centre - origin and u, by components.
    wx = centres[:, 0].take(circle) - origins[:, 0].take(ray)
    wy = centres[:, 1].take(circle) - origins[:, 1].take(ray)
    along = directions[:, 0].take(ray) * wx + directions[:, 1].take(ray) * wy  # w . u
    beyond = wx * wx + wy * wy - radii.take(circle) ** 2  # |w|^2 - r^2
    discriminant = along * along - beyond
    meets = (discriminant >= 0.0) & (along >= 0.0)  # in front of the origin
    entry = np.where(meets, along - np.sqrt(np.maximum(discriminant, 0.0)), np.inf)
    entry[beyond <= 0.0] = -np.inf  # inside: beats every entry; reported as distance 0
    distance = np.full(num_rays, np.inf)
    np.minimum.at(distance, ray, entry)
    first = (entry == distance.take(ray)) & (entry < np.inf)
    index = np.full(num_rays, num_circles)
    np.minimum.at(index, ray[first], circle[first])
    return np.where(distance == -np.inf, 0.0, distance), np.where(index < num_circles, index, -1)


def first_segment_hit(origins: np.ndarray, directions: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """(R,) distance (m) along each ray to the first segment it crosses.

    `origins` (R, 2) m and `directions` (R, 2) unit vectors of the rays; `segments` (M, 4)
    rows [x0, y0, x1, y1] (m). inf where a ray crosses none; a ray parallel to a segment
    misses it.
    """
    if len(segments) == 0:
        return np.full(len(origins), np.inf)
    x0, y0, x1, y1 = segments.T
    normal = np.stack([y1 - y0, x0 - x1], axis=1)  # perp(edge), (M, 2)
    # origin + t u meets start + s edge at t = cross(start, edge) / cross(u, edge) and
    # s = cross(start, u) / cross(u, edge), with cross(a, b) = a . perp(b) = a_x b_y - a_y b_x.
    # Layout (M, R): the final reduction over the few segments runs along the first axis.
    start_x = x0[:, None] - origins[:, 0]  # segment start - ray origin
    start_y = y0[:, None] - origins[:, 1]
    denominator = normal @ directions.T  # cross(u, edge)
    denominator[denominator == 0.0] = np.nan  # a parallel ray misses: nan fails every test
    t = (start_x * normal[:, :1] + start_y * normal[:, 1:]) / denominator
    s = (start_y * directions[:, 0] - start_x * directions[:, 1]) / -denominator
    hit = (t >= 0.0) & (s >= 0.0) & (s <= 1.0)
    return np.where(hit, t, np.inf).min(axis=0)
