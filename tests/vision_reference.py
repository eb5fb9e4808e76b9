"""The numpy implementation of the camera and the IR proximity sensors that the compiled
kernels (sbot_drake/kernels/vision.py) replaced, kept as an independent reference for the
tests: the same rules written another way (all rays cast together, with a prefilter of
the bodies each sight line is tested against). numpy's SIMD hypot and arcsin round
differently from libm in the last bit, so the two agree to rounding, not bit for bit.
"""
import numpy as np

from sbot_drake.params import CAMERA_OCCLUSION_RAYS, CAMERA_RANGE, NOISE_FRACTION, PROXIMITY_COUNT, PROXIMITY_RANGE, SBOT_RADIUS
from sbot_drake.scene import Colour, Scene
from sbot_drake.sensors.camera import Detection
from sbot_drake.sensors.scene_sensor import robot_indices


def add_noise(reading, draws, saturation=1.0):
    clean = np.asarray(reading, dtype=float).clip(0.0, saturation)
    return (clean + NOISE_FRACTION * saturation * draws).clip(0.0, saturation)


def wrap_angle(angle):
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


# Perpendicular offsets, as fractions of the target's radius, of the rays through the middle
# of each of the CAMERA_OCCLUSION_RAYS equal-width slices of a ring's silhouette.
_SLICE_OFFSETS = (2 * np.arange(CAMERA_OCCLUSION_RAYS) + 1) / CAMERA_OCCLUSION_RAYS - 1
_COLOURS = {int(colour): colour for colour in Colour}
# Slack of the prefilter that picks, per sight line, the bodies its rays are cast against:
# far above the rounding of the exact ray test, far below any body's size.
_ANGLE_MARGIN = 1e-7  # rad
_DISTANCE_MARGIN = 1e-9  # m


def detect_all(
    scene: Scene, max_range: float = CAMERA_RANGE, robots: np.ndarray | None = None
) -> list[list[Detection]]:
    """What the cameras of `robots` (indices; default all) see: one list per robot, nearest first.

    All observers in one pass: every sight line (from an observer to a lit ring in range or
    to a light) gets CAMERA_OCCLUSION_RAYS rays (a light's all along its one direction), and
    all rays are cast together. A ray is tested only against the bodies that could hide its
    target or reach the ray first: those whose silhouette, seen by the observer, overlaps
    the target's and whose nearest point is no farther than the target's centre, and any
    body the observer is inside. Any other body is entered, if at all, beyond the target,
    so leaving it out changes nothing. `detect_all(scene, r, [i])[0]` equals
    `detect(scene, i, r)`: the same computation with one observer.
    """
    robots = robot_indices(scene, robots)
    centres, radii, colours = scene.circles()
    num_circles = len(centres)
    light_xy = np.array([light.xy for light in scene.lights], dtype=float).reshape(-1, 2)

    # Sight lines from every observer (rows) to every body, then to every light (columns).
    origins = scene.robot_xy[robots]  # (n, 2)
    offsets = np.vstack([centres, light_xy])[None, :, :] - origins[:, None, :]  # (n, K + L, 2)
    distances = np.hypot(offsets[..., 0], offsets[..., 1])
    directions = np.arctan2(offsets[..., 1], offsets[..., 0])
    apparent = np.zeros_like(distances)  # sin(angular half-width); a light is a point
    body_distances = distances[:, :num_circles]
    # An observer on a body's centre (its own, or one it is inside) sees it all around: 1.
    apparent[:, :num_circles] = np.minimum(
        np.divide(radii, body_distances, out=np.ones_like(body_distances), where=body_distances > 0.0), 1.0
    )
    half_width = np.arcsin(apparent)
    own = np.arange(num_circles) == robots[:, None]  # the camera does not see its body
    sights = np.ones(distances.shape, dtype=bool)  # every light, and the lit rings in range
    sights[:, :num_circles] = (colours != Colour.OFF) & (body_distances <= max_range) & ~own
    row, target = np.nonzero(sights)  # (P,) observer's row and sight line's column
    target_distance = distances[row, target][:, None]
    target_direction = directions[row, target][:, None]
    is_light = target >= num_circles

    # The bodies each sight line's rays are tested against (see the docstring): (P, K).
    nearest_point = (body_distances - radii)[row]  # m; <= 0 inside the body
    across = np.abs(directions[row, :num_circles] - target_direction)  # in [0, 2 pi)
    across = np.minimum(across, 2 * np.pi - across)  # angle between body and target (rad)
    candidate = ~own[row] & (
        (across <= half_width[row, target][:, None] + half_width[row, :num_circles] + _ANGLE_MARGIN)
        & (nearest_point <= target_distance + _DISTANCE_MARGIN)
        | (nearest_point <= _DISTANCE_MARGIN)
    )
    sight, body = np.nonzero(candidate)

    # Rays laid out (CAMERA_OCCLUSION_RAYS, P): ray s * P + p is slice s of sight line p.
    num_sights = len(target)
    slice_angles = target_direction.T + np.arcsin(_SLICE_OFFSETS[:, None] * apparent[row, target])
    ray_directions = unit_vectors(slice_angles).reshape(-1, 2)
    ray_origins = np.tile(origins[row], (CAMERA_OCCLUSION_RAYS, 1))
    ray = (np.arange(CAMERA_OCCLUSION_RAYS)[:, None] * num_sights + sight).ravel()
    body_distance, body_index = first_circle_hit(
        ray_origins, ray_directions, centres, radii, ray, np.tile(body, CAMERA_OCCLUSION_RAYS)
    )
    wall_distance = first_segment_hit(ray_origins, ray_directions, scene.walls)
    body_distance, body_index, wall_distance = (
        a.reshape(CAMERA_OCCLUSION_RAYS, num_sights) for a in (body_distance, body_index, wall_distance)
    )
    ring_ray_clear = (body_index == target) & (body_distance < wall_distance)
    # A light is hidden by walls only (it stands above the bodies); a light on a wall's face
    # is not hidden by that face (rounding must not decide it).
    light_ray_clear = wall_distance > target_distance.T - 1e-6
    seen = np.flatnonzero(np.where(is_light, light_ray_clear, ring_ray_clear).any(axis=0))

    row, target, robot = row[seen], target[seen], robots[row[seen]]
    ranges = distances[row, target] + NOISE_FRACTION * max_range * scene.noise_block("camera_range")[robot, 0]
    bearings = wrap_angle(
        directions[row, target] - scene.turret_yaw[robot]
        + NOISE_FRACTION * np.pi * scene.noise_block("camera_bearing")[robot, 0]
    )
    codes = np.where(is_light[seen], int(Colour.LIGHT), colours.take(target, mode="clip"))
    indices = np.where(is_light[seen], num_circles - 1 - target, target)  # light k: -1 - k
    order = np.lexsort((ranges, row))  # by observer, then range; ties keep rings first
    detections = [
        Detection(r, b, _COLOURS[c], k)
        for r, b, c, k in zip(
            ranges[order].tolist(), bearings[order].tolist(), codes[order].tolist(), indices[order].tolist()
        )
    ]
    bounds = np.cumsum(np.bincount(row, minlength=len(robots))).tolist()
    return [detections[a:b] for a, b in zip([0] + bounds[:-1], bounds)]



_SENSOR_ANGLES = 2 * np.pi * np.arange(PROXIMITY_COUNT) / PROXIMITY_COUNT  # rad, turret frame


def proximity_all(scene: Scene, robots: np.ndarray | None = None) -> np.ndarray:
    """(n, PROXIMITY_COUNT) readings of the IR sensors of `robots` (indices; default all)."""
    robots = robot_indices(scene, robots)
    count = PROXIMITY_COUNT
    origins = scene.robot_xy[robots]  # (n, 2)
    centres, radii, _ = scene.circles()
    offsets = centres[None, :, :] - origins[:, None, :]  # (n, K, 2)
    gaps = np.hypot(offsets[..., 0], offsets[..., 1]) - radii - SBOT_RADIUS  # edge to edge (m)
    # Each sensor's ray is tested against the bodies within range, not the robot's own.
    row, body = np.nonzero((gaps < PROXIMITY_RANGE) & (np.arange(len(centres)) != robots[:, None]))
    ray_origins = np.repeat(origins, count, axis=0)  # ray row * count + k: sensor k of the row
    ray_directions = unit_vectors(scene.turret_yaw[robots, None] + _SENSOR_ANGLES).reshape(-1, 2)
    ray = (row[:, None] * count + np.arange(count)).ravel()
    body_distance, _ = first_circle_hit(ray_origins, ray_directions, centres, radii, ray, np.repeat(body, count))
    # Cast from the centre: the sensor's ray is the same ray from SBOT_RADIUS on.
    wall_distance = first_segment_hit(ray_origins, ray_directions, scene.walls)
    from_sensor = (np.minimum(body_distance, wall_distance) - SBOT_RADIUS).reshape(-1, count)
    reading = np.clip(1.0 - from_sensor / PROXIMITY_RANGE, 0.0, 1.0) ** 2
    return add_noise(reading, scene.noise_block("proximity")[robots])


