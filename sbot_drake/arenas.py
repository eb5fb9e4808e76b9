"""The arenas of the paper's two experiments: walls, light sources and temperature zones.

Coordinates are metres in the world frame. The arenas are data; `sbot_drake.models` turns
their walls into SDF (committed under `models/sdf/`) and `sbot_drake.world` adds them to
the plant, so the geometry the sensors reason about and the geometry Drake collides with
come from the same numbers.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from sbot_drake import params


@dataclass(frozen=True)
class Wall:
    """A straight wall from (x0, y0) to (x1, y1) (m): a box `params.WALL_THICKNESS` thick
    centred on that line and reaching half a thickness past each end (so walls meeting at a
    corner close it)."""

    x0: float
    y0: float
    x1: float
    y1: float

    def box(self) -> tuple[float, float, float, float]:
        """(centre x, centre y, length, yaw) of the wall's box (m, m, m, rad)."""
        dx, dy = self.x1 - self.x0, self.y1 - self.y0
        return (self.x0 + self.x1) / 2, (self.y0 + self.y1) / 2, math.hypot(dx, dy) + params.WALL_THICKNESS, math.atan2(dy, dx)

    def faces(self) -> list[tuple[float, float, float, float]]:
        """The box's four vertical faces as segments (x0, y0, x1, y1) in the plane (m)."""
        cx, cy, length, yaw = self.box()
        u = (math.cos(yaw) * length / 2, math.sin(yaw) * length / 2)
        n = (-math.sin(yaw) * params.WALL_THICKNESS / 2, math.cos(yaw) * params.WALL_THICKNESS / 2)
        corners = [(cx + su * u[0] + sn * n[0], cy + su * u[1] + sn * n[1]) for su, sn in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
        return [(*corners[k], *corners[(k + 1) % 4]) for k in range(4)]

    def distance(self, x: float, y: float) -> float:
        """Distance (m) from (x, y) to the wall's box; 0 inside it."""
        cx, cy, length, yaw = self.box()
        along = (x - cx) * math.cos(yaw) + (y - cy) * math.sin(yaw)
        across = -(x - cx) * math.sin(yaw) + (y - cy) * math.cos(yaw)
        return math.hypot(max(0.0, abs(along) - length / 2), max(0.0, abs(across) - params.WALL_THICKNESS / 2))


@dataclass(frozen=True)
class LightSource:
    """A light beacon at (x, y) (m) with `intensity` in sensor units at 1 m."""

    x: float
    y: float
    intensity: float = params.BEACON_INTENSITY


@dataclass(frozen=True)
class Zone:
    """Temperature zone [x_min, x_max] x [y_min, y_max] (m); temperature 1 high, 0 low."""

    x_min: float
    x_max: float
    y_min: float
    y_max: float
    temperature: int


@dataclass(frozen=True)
class Arena:
    name: str
    walls: tuple[Wall, ...] = ()
    lights: tuple[LightSource, ...] = ()
    zones: tuple[Zone, ...] = ()
    ground_size: tuple[float, float] = (4.0, 4.0)  # m, for the ground's visual
    ground_centre: tuple[float, float] = (0.0, 0.0)
    default_temperature: int = 1
    extra: dict = field(default_factory=dict)


def _box(x_min: float, y_min: float, x_max: float, y_max: float) -> tuple[Wall, ...]:
    return (
        Wall(x_min, y_min, x_max, y_min),
        Wall(x_max, y_min, x_max, y_max),
        Wall(x_max, y_max, x_min, y_max),
        Wall(x_min, y_max, x_min, y_min),
    )


def transport_arena() -> Arena:
    """Experiment 1 (Sec. 4.1, Fig. 5c): prey at the origin, beacon 2.25 m away along +x.

    Open floor, no walls (the paper's arena walls are far from the action); the target zone
    is the circle of radius `params.TARGET_ZONE_RADIUS` around the beacon.
    """
    size = params.TRANSPORT_ARENA_SIZE
    return Arena(
        name="transport_arena",
        lights=(LightSource(params.BEACON_DISTANCE, 0.0),),
        ground_size=(size, size),
        ground_centre=(params.BEACON_DISTANCE / 2, 0.0),
        extra={"target_xy": (params.BEACON_DISTANCE, 0.0), "target_radius": params.TARGET_ZONE_RADIUS},
    )


def corridor_arena() -> Arena:
    """Experiment 2 (Sec. 5.1.1, Fig. 10): a 4 m x 1 m corridor, origin at its bottom-left
    corner (footnote 6), the wall lines on its edges, light bulbs at the far end (1 cm in
    front of the end wall's inner face, so the wall does not hide them), high temperature
    everywhere until the scenario adds a low-temperature zone (x_Gamma is drawn per trial by
    the experiment).
    """
    length, width = params.CORRIDOR_LENGTH, params.CORRIDOR_WIDTH
    return Arena(
        name="corridor",
        walls=_box(0.0, 0.0, length, width),
        lights=(LightSource(length - params.WALL_THICKNESS / 2 - 0.01, width / 2, params.CORRIDOR_LIGHT_INTENSITY),),
        ground_size=(length, width),
        ground_centre=(length / 2, width / 2),
        default_temperature=1,
    )


def empty_arena(size: float = 4.0) -> Arena:
    """A bare floor of `size` x `size` metres centred on the origin."""
    return Arena(name="empty", ground_size=(size, size))


ARENAS = {"transport": transport_arena, "corridor": corridor_arena, "empty": empty_arena}
