"""What the sensors see: one snapshot of the world per control step.

The `Scene` is a plain-numpy picture of everything a sensor needs (robot poses, LED colours,
loudspeakers, the prey, walls, lights, temperature zones) taken from the MultibodyPlant's
state by `sbot_drake.scene_snapshot.SceneSnapshot`. Sensors are pure functions of a `Scene`, so
each can be tested against a hand calculation without building a plant.

Frames and units: world frame W with z up; positions in metres, angles in radians,
yaw measured counter-clockwise from +x.
"""
from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Any, Callable, Hashable

import numpy as np


class Colour(enum.IntEnum):
    """Colour shown by an LED ring (s-bots, prey) or emitted by a light beacon."""

    OFF = 0
    RED = 1
    GREEN = 2
    BLUE = 3
    LIGHT = 4  # a light beacon: white/yellow light the camera sees as the brightest blob

    @classmethod
    def parse(cls, name: str) -> "Colour":
        try:
            return cls[name.upper()]
        except KeyError:
            choices = ", ".join(c.name.lower() for c in cls if c is not cls.LIGHT)
            raise ValueError(f"unknown colour {name!r}; choose one of {choices}") from None


# Noise channels per robot, in the order they sit in `Scene.noise`. Each sensor owns a
# block of channels; `Scene.noise_for(i, name)` returns that robot's block of uniform
# draws in [-1, 1] (zeros when noise is off). Keeping the layout in one table means one
# random draw per control step for the whole world, whatever the number of sensors.
NOISE_CHANNELS: dict[str, int] = {
    "proximity": 15,
    "light": 8,
    "sound": 3,
    "temperature": 1,
    "traction": 2,
    "camera_range": 1,  # one draw per robot, shared by its detections (keeps sizes fixed)
    "camera_bearing": 1,
    "torques": 3,
}


def _noise_offsets() -> dict[str, slice]:
    offsets, start = {}, 0
    for name, count in NOISE_CHANNELS.items():
        offsets[name] = slice(start, start + count)
        start += count
    return offsets


NOISE_SLICES = _noise_offsets()
NOISE_WIDTH = sum(NOISE_CHANNELS.values())


def draw_noise(seed: int, step: int, num_robots: int) -> np.ndarray:
    """Uniform draws in [-1, 1] for every robot and channel at control step `step`.

    Counter-based (Philox keyed by the trial seed and the step index), so the values depend
    only on (seed, step), never on how many draws came before: a trial replayed from a
    reset context, or run in another worker process, sees the same noise.
    """
    generator = np.random.Generator(np.random.Philox(key=[int(seed) & (2**64 - 1), int(step)]))
    return generator.uniform(-1.0, 1.0, size=(num_robots, NOISE_WIDTH))


@dataclass(frozen=True)
class Light:
    """A light source: position (m, world), intensity at 1 m (sensor units), camera-visible."""

    xy: np.ndarray
    intensity: float


@dataclass(frozen=True)
class TemperatureZone:
    """Axis-aligned rectangle [x_min, x_max] x [y_min, y_max] (m) with temperature 1 (high) or 0 (low)."""

    x_min: float
    x_max: float
    y_min: float
    y_max: float
    temperature: int

    def contains(self, xy: np.ndarray) -> np.ndarray:
        xy = np.atleast_2d(xy)
        return (
            (xy[:, 0] >= self.x_min)
            & (xy[:, 0] < self.x_max)
            & (xy[:, 1] >= self.y_min)
            & (xy[:, 1] < self.y_max)
        )


@dataclass
class Scene:
    """One snapshot of the world (see module docstring for frames and units).

    Attributes:
        time: simulated time (s).
        step: control-step index, round(time / control period).
        robot_xy: (N, 2) turret centres of the s-bots in W (m).
        chassis_yaw: (N,) chassis heading in W (rad).
        turret_yaw: (N,) turret heading in W (rad): the gripper points along it.
        led: (N,) `Colour` codes of the LED rings.
        speaker: (N,) loudspeaker on (True) or off.
        robot_radius: radius of an s-bot's ring seen by cameras and hit by IR (m).
        prey_xy: (2,) prey centre in W (m), or None when the world has no prey.
        prey_radius: radius of the prey's ring (m).
        prey_colour: `Colour` of the prey's ring.
        walls: (M, 4) wall segments [x0, y0, x1, y1] in W (m).
        lights: light sources.
        zones: temperature zones; later zones win where zones overlap.
        default_temperature: temperature outside every zone (1 high, 0 low).
        noise: (N, NOISE_WIDTH) uniform draws in [-1, 1]; zeros when noise is off. When None
            and `noise_seed` is set, drawn on first use with draw_noise(noise_seed, step, N),
            so a step at which no sensor is read costs no draw.
        noise_enabled: whether sensors add noise.
        noise_seed: the trial's seed for the lazy draw.
        counter_noise: draw with kernels.noise (a hash of seed, step, robot, channel;
            Experiment 2) instead of draw_noise's Philox generator (Experiment 1).

    Results derived from the scene (its `circles`, every robot's camera view, proximity,
    light and sound readings) are kept in a private memo (`memo`), so the per-robot sensor
    systems reading this scene compute each of them once, not once per robot.
    """

    time: float
    step: int
    robot_xy: np.ndarray
    chassis_yaw: np.ndarray
    turret_yaw: np.ndarray
    led: np.ndarray
    speaker: np.ndarray
    robot_radius: float
    prey_xy: np.ndarray | None = None
    prey_radius: float = 0.0
    prey_colour: Colour = Colour.RED
    walls: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))
    lights: tuple[Light, ...] = ()
    zones: tuple[TemperatureZone, ...] = ()
    default_temperature: int = 1
    noise: np.ndarray | None = None
    noise_enabled: bool = False
    noise_seed: int | None = None
    counter_noise: bool = False
    _memo: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    @property
    def num_robots(self) -> int:
        return len(self.robot_xy)

    def noise_block(self, channel: str) -> np.ndarray:
        """(N, k) uniform draws in [-1, 1] of every robot for sensor `channel`; zeros if noise is off."""
        block = NOISE_SLICES[channel]
        if self.noise_enabled and self.noise is None and self.noise_seed is not None:
            if self.counter_noise:
                from sbot_drake.kernels.noise import draw_counter_noise

                self.noise = draw_counter_noise(self.noise_seed, self.step, self.num_robots, NOISE_WIDTH)
            else:
                self.noise = draw_noise(self.noise_seed, self.step, self.num_robots)
        if not self.noise_enabled or self.noise is None:
            return np.zeros((self.num_robots, block.stop - block.start))
        return self.noise[:, block]

    def noise_for(self, robot: int, channel: str) -> np.ndarray:
        """Uniform draws in [-1, 1] of `robot` for sensor `channel`; zeros if noise is off."""
        return self.noise_block(channel)[robot]

    def memo(self, key: Hashable, compute: Callable[[], Any]) -> Any:
        """compute() on the first call with `key` on this scene; the same object afterwards.

        Lets a sensor compute all robots' readings once per scene, each robot's system
        taking its share. A scene is read-only once sensors have read it: the memo is never
        invalidated (`dataclasses.replace` gives a copy with an empty memo).
        """
        try:
            return self._memo[key]
        except KeyError:
            value = self._memo[key] = compute()
            return value

    def circles(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """All round bodies: centres (K, 2), radii (K,), colours (K,); shared, do not modify.

        Rows 0..N-1 are the s-bots in order, row N the prey when there is one.
        """
        return self.memo("circles", self._circles)

    def _circles(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        centres = self.robot_xy
        radii = np.full(self.num_robots, self.robot_radius)
        colours = np.asarray(self.led, dtype=int)
        if self.prey_xy is not None:
            centres = np.vstack([centres, self.prey_xy])
            radii = np.append(radii, self.prey_radius)
            colours = np.append(colours, int(self.prey_colour))
        return centres, radii, colours
