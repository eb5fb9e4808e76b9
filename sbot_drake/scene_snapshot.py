"""The `world/scene` system: the plant's state and the robots' LED and loudspeaker
commands, turned into one `Scene` that every sensor reads.

Poses come straight from the generalized positions (one vector, numpy indexing), not from
per-body transforms: planar robots' x, y, yaw joints; in 3d the chassis' floating-base
quaternion and position. The quaternion is normalised before use: Drake's discrete plant
steps it as q + dt N(q) v and never renormalises it (Drake issue #14800; it normalises
only where it uses it), so the state's norm grows (1.00 -> 1.40 in 30 s of spinning on
the spot), and the unit-quaternion formula read from the raw state was off by up to 27 deg.
The trial runner also renormalises the state at every control step (trial.py). A turret's
yaw is the chassis' yaw plus its two joint angles (motor and free bearing), exact in the
planar profiles and off by less than the chassis' tilt (< 0.1 deg measured) in 3d.

Numeric parameters (set per trial by the trial runner): the noise seed and whether noise is
on; the temperature zones (the arena's by default). Noise for all sensors of all robots is drawn once per control step, on first use
(`scene.draw_noise`), keyed by (seed, step), so it does not depend on evaluation order.
"""
from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem

from sbot_drake import params
from sbot_drake.controllers.base import NUM_COMMANDS, Command
from sbot_drake.scene import Colour, Light, Scene, TemperatureZone
from sbot_drake.kernels.vision import wrap_angles

SEED, NOISE_ON = 0, 1  # indices into the numeric parameter
MIN_ZONE_CAPACITY = 4  # temperature zones a trial may set (Fig. 14's corridor needs 3)


class SceneReader:
    """Turns one world's plant state and its robots' commands into a `Scene`: the
    computation of `SceneSnapshot`, callable without a system (the batched Experiment 1
    engine builds every scene's snapshot with it, so both see the same numbers)."""

    def __init__(self, world):
        self._planar = world.planar
        robots = world.robots
        self._turret_q = np.array([[r.turret_joint.position_start(), r.turret_release.position_start()] for r in robots], dtype=int).reshape(-1, 2)
        if self._planar:
            self._base_q = np.array([[j.position_start() for j in r.base_joints] for r in robots], dtype=int).reshape(-1, 3)
        else:  # floating base: q = [qw, qx, qy, qz, x, y, z]
            self._base_q = np.array([r.chassis.floating_positions_start() for r in robots], dtype=int)[:, None] + np.arange(7)
        self._prey_q = None
        if world.prey_body is not None:
            if self._planar:
                self._prey_q = np.array([j.position_start() for j in world.prey_joints[:2]], dtype=int)
            else:
                self._prey_q = world.prey_body.floating_positions_start() + np.array([4, 5])
        arena = world.arena
        prey = world.scenario.prey
        self.static = dict(
            robot_radius=params.SBOT_RADIUS,
            prey_radius=params.PREY_RADIUS,
            prey_colour=Colour.parse(prey.colour) if prey is not None else Colour.RED,
            # Sensors see the faces of the walls' boxes, the geometry Drake collides with.
            walls=np.array([face for w in arena.walls for face in w.faces()], dtype=float).reshape(-1, 4),
            lights=tuple(Light(np.array([l.x, l.y]), l.intensity) for l in arena.lights),
            default_temperature=arena.default_temperature,
            counter_noise=world.scenario.noise_generator == "counter",
        )

    @property
    def num_robots(self) -> int:
        return len(self._turret_q)

    def empty(self) -> Scene:
        n = self.num_robots
        return Scene(0.0, 0, np.zeros((n, 2)), np.zeros(n), np.zeros(n), np.zeros(n, int), np.zeros(n, bool), **self.static)

    def scene(self, q: np.ndarray, commands: np.ndarray, time: float, noise_seed: int, noise_on: bool, zones: tuple) -> Scene:
        """The Scene at `time` (s) from the plant's state `q` (its positions first), the
        robots' commands (N x NUM_COMMANDS: LED and loudspeaker), the noise seed and switch
        and the temperature zones."""
        base = q[self._base_q]
        if self._planar:
            xy, chassis_yaw = base[:, :2], base[:, 2]
        else:
            quaternion = base[:, :4] / np.linalg.norm(base[:, :4], axis=1, keepdims=True)
            w, x, y, z = quaternion.T
            xy = base[:, 4:6]
            chassis_yaw = np.arctan2(2 * (x * y + w * z), 1 - 2 * (y * y + z * z))  # R[1,0], R[0,0] of a unit quaternion
        turret_yaw = wrap_angles(chassis_yaw + q[self._turret_q].sum(axis=1))
        chassis_yaw = wrap_angles(chassis_yaw)
        return Scene(
            time=time,
            step=int(round(time / params.CONTROL_PERIOD)),
            robot_xy=xy,
            chassis_yaw=chassis_yaw,
            turret_yaw=turret_yaw,
            led=commands[:, Command.LED].astype(int),
            speaker=commands[:, Command.SPEAKER] > 0.5,
            prey_xy=None if self._prey_q is None else q[self._prey_q].copy(),
            noise_enabled=noise_on,
            noise_seed=noise_seed,
            zones=zones,
            **self.static,
        )


class SceneSnapshot(LeafSystem):
    """Inputs: "plant_state" (plant), "sbot{i}_commands" (each controller). Output: "scene"."""

    def __init__(self, world):
        super().__init__()
        plant = world.plant
        arena = world.arena
        self.reader = SceneReader(world)
        self._state = self.DeclareVectorInputPort("plant_state", plant.num_multibody_states())
        self._commands = [
            self.DeclareVectorInputPort(f"{r.name}_commands", NUM_COMMANDS) for r in world.robots
        ]
        self.DeclareNumericParameter(BasicVector([float(world.scenario.seed), float(world.scenario.noise)]))
        # Temperature zones as a parameter too, so a trial can redraw them (Exp. 2's x_Gamma).
        self.zone_capacity = max(MIN_ZONE_CAPACITY, len(arena.zones))
        self._zones_parameter = self.DeclareNumericParameter(BasicVector(self.zone_vector(
            [(z.x_min, z.x_max, z.y_min, z.y_max, z.temperature) for z in arena.zones])))
        self._zones_cache = (None, ())
        self.DeclareAbstractOutputPort("scene", lambda: AbstractValue.Make(self.empty()), self._CalcScene)

    def zone_vector(self, zones) -> np.ndarray:
        """Zones [(x_min, x_max, y_min, y_max, T), ...] (m; T 1 high, 0 low) as the parameter's
        vector; unused rows are empty (x_min > x_max). ValueError beyond the capacity."""
        if len(zones) > self.zone_capacity:
            raise ValueError(f"at most {self.zone_capacity} temperature zones, not {len(zones)}")
        table = np.tile([np.inf, -np.inf, 0.0, 0.0, 0.0], (self.zone_capacity, 1))
        for k, zone in enumerate(zones):
            table[k] = zone
        return table.ravel()

    def set_zones(self, context, zones) -> None:
        """Replace the temperature zones in the system's own `context` (see zone_vector)."""
        context.get_mutable_numeric_parameter(self._zones_parameter).SetFromVector(self.zone_vector(zones))

    def _zones(self, context) -> tuple:
        vector = context.get_numeric_parameter(self._zones_parameter).value()
        key = vector.tobytes()
        if self._zones_cache[0] != key:
            rows = vector.reshape(-1, 5)
            self._zones_cache = (key, tuple(TemperatureZone(a, b, c, d, int(t)) for a, b, c, d, t in rows if a <= b))
        return self._zones_cache[1]

    def empty(self) -> Scene:
        return self.reader.empty()

    def set_noise(self, context, seed: int, enabled: bool) -> None:
        """Set the trial's noise seed and switch (in the system's own `context`)."""
        context.get_mutable_numeric_parameter(0).SetFromVector([float(seed), float(enabled)])

    def _CalcScene(self, context, output):
        commands = np.array([port.Eval(context) for port in self._commands]).reshape(-1, NUM_COMMANDS)
        parameter = context.get_numeric_parameter(0).value()
        output.set_value(self.reader.scene(self._state.Eval(context), commands, context.get_time(), int(parameter[SEED]),
                                           bool(parameter[NOISE_ON]), self._zones(context)))
