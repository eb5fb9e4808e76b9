"""Typed scenario files: the experiment description, kept apart from code.

A scenario is YAML loaded with Drake's `yaml_load_typed` into the dataclasses below, so an
unknown field or a wrong type is an error that names it. `load_scenario` then checks what
a schema cannot (ranges, names, overlapping robots) and raises `ScenarioError` with the
offending field or robot. Angles in scenario files are in degrees, lengths in metres,
times in seconds.

Example (see experiments/scenarios/demo.yaml):

    profile: planar
    duration: 20
    arena: transport
    prey: {x: 0.0, y: 0.0}
    robots:
      - {x: -0.4, y: 0.0, yaw_deg: 0,
         controller: {schedule: [{t: 0, left: 6.5, right: 6.5}]}}
    random_robots:
      - {count: 3, x_min: -1, x_max: 1, y_min: -1, y_max: 1}
"""
import dataclasses
import math
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import List, Optional, Union

import numpy as np
from pydrake.common.yaml import yaml_load_data, yaml_load_typed
from pydrake.multibody.plant import MultibodyPlantConfig

from sbot_drake import params
from sbot_drake.arenas import ARENAS, Arena, LightSource, Wall, Zone
from sbot_drake.scene import Colour
from sbot_drake.signals import START_RULES

PROFILES = {
    # name: (plant time step in s, base model)
    "planar": (0.01, "planar"),
    "fast": (0.1, "planar"),
    # fast's step, its planar base on two wheels whose friction holds it sideways (models.py;
    # docs/CHOICES.md, "How the planar model drives"): a check of transfer, and an evolution
    # profile of its own (evolve-ctrnn --profile fast-wheels)
    "fast-wheels": (0.1, "wheels"),
    "3d": (0.01, "3d"),
}


NOISE_GENERATORS = ("philox", "counter")


SAP_APPROXIMATIONS = ("sap", "similar", "lagged")  # weld constraints need a SAP-family solver


def profile_plant_config(profile: str) -> MultibodyPlantConfig:
    """A profile's plant settings: its time step, SAP with the lagged approximation (welds
    need SAP), point contact, unsampled output ports (docs/CHOICES.md, simulation settings);
    3d: a lower stiction tolerance (params.STICTION_TOLERANCE_3D)."""
    time_step, model = PROFILES[profile]
    config = MultibodyPlantConfig(time_step=time_step, discrete_contact_approximation="lagged", contact_model="point",
                                  use_sampled_output_ports=False)
    if model == "3d":  # Drake's default (1e-4 m/s) in the planar profiles
        config.stiction_tolerance = params.STICTION_TOLERANCE_3D
    return config


class ScenarioError(ValueError):
    """A scenario that cannot be simulated; the message names the field or robot."""


@dataclass
class ScheduleStep:
    """From time `t` (s) on, until the next step: wheel speeds (rad/s, clipped to
    +-6.5), turret angle relative to the chassis (deg) or a free turret, gripper
    'open' or 'close', LED colour, loudspeaker."""

    t: float = 0.0
    left: float = 0.0
    right: float = 0.0
    turret_deg: float = 0.0
    turret_free: bool = False
    gripper: str = "open"
    led: str = "blue"
    speaker: bool = False


@dataclass
class Scripted:
    """A scripted controller (demos, tests): plays `schedule`. The default: in a scenario
    file an untagged `controller: {schedule: [...]}` is this one."""

    schedule: List[ScheduleStep] = field(default_factory=lambda: [ScheduleStep()])


@dataclass
class Modular:
    """Experiment 1's assembly + transport controller (`!Modular`): the perceptron's 15
    `weights` (empty: the evolved weights shipped in sbot_drake/data) and the transport
    module's `start_rule` ('paper', 'collective' or 'hold', controllers/transport.py)."""

    weights: List[float] = field(default_factory=list)
    start_rule: str = "paper"


@dataclass
class Ctrnn:
    """Experiment 2's evolved network (`!Ctrnn`), read from `genotype`: a genotype or
    parameters file, or a run folder (its best); a path relative to the working folder.
    Empty: a network that stands still (for a caller that sets the "ctrnn" parameter)."""

    genotype: str = ""


# Which controller drives a robot: a typed union dispatched on type (controllers/__init__.py),
# written in scenario files with a YAML tag, e.g. `controller: !Modular {start_rule: paper}`.
ControllerSpec = Union[Scripted, Modular, Ctrnn]
CONTROLLER_TAGS = {spec.__name__: spec for spec in typing.get_args(ControllerSpec)}


@dataclass
class RobotSpec:
    """One s-bot at (x, y) (m) with chassis heading `yaw_deg` (deg)."""

    x: float = 0.0
    y: float = 0.0
    yaw_deg: float = 0.0
    controller: ControllerSpec = field(default_factory=Scripted)


@dataclass
class PointSpec:
    """A position (m)."""

    x: float = 0.0
    y: float = 0.0


@dataclass
class RandomRobots:
    """`count` s-bots placed at random (from the trial seed), none overlapping another body.

    Positions: uniform in the rectangle [x_min, x_max] x [y_min, y_max], or, when `points`
    lists candidate positions [{x: .., y: ..}, ...] (m), drawn from them without replacement
    (Sec. 4.1: "uniformly sampling without replacement from a set of 16 specific starting
    points"). Headings: uniform, or drawn from `yaws_deg` (deg) when given ("chosen randomly
    from a set of 4 specific directions")."""

    count: int = 0
    x_min: float = -1.0
    x_max: float = 1.0
    y_min: float = -1.0
    y_max: float = 1.0
    points: List[PointSpec] = field(default_factory=list)
    yaws_deg: List[float] = field(default_factory=list)
    controller: ControllerSpec = field(default_factory=Scripted)


@dataclass
class PreySpec:
    x: float = 0.0
    y: float = 0.0
    colour: str = "red"


@dataclass
class WallSpec:
    x0: float = 0.0
    y0: float = 0.0
    x1: float = 1.0
    y1: float = 0.0


@dataclass
class LightSpec:
    x: float = 0.0
    y: float = 0.0
    intensity: float = params.BEACON_INTENSITY


@dataclass
class ZoneSpec:
    x_min: float = 0.0
    x_max: float = 1.0
    y_min: float = -10.0
    y_max: float = 10.0
    temperature: int = 0


@dataclass
class Scenario:
    """A world and how long to run it. `profile` is 'planar' (default; SAP, dt 0.01 s),
    'fast' (dt 0.1 s, for evolution), 'fast-wheels' (fast's planar bases driven by wheels
    on a floor) or '3d' (free-floating bases on wheels, dt 0.01 s)."""

    profile: str = "planar"
    duration: float = 10.0
    seed: int = 0
    noise: bool = True
    noise_generator: str = "philox"  # 'philox' (numpy, one generator per step: Experiment 1)
    #   or 'counter' (a hash of seed, step, robot and channel: Experiment 2's batched engine
    #   draws the same numbers; sbot_drake/kernels/noise.py)
    arena: str = "empty"
    prey: Optional[PreySpec] = None
    robots: List[RobotSpec] = field(default_factory=list)
    random_robots: List[RandomRobots] = field(default_factory=list)
    walls: List[WallSpec] = field(default_factory=list)
    lights: List[LightSpec] = field(default_factory=list)
    zones: List[ZoneSpec] = field(default_factory=list)
    disabled_robots: List[int] = field(default_factory=list)  # indices of broken s-bots:
    #   whatever their controller, they never move and keep a blue ring (Sec. 4.4 variant)
    plant_config: Optional[MultibodyPlantConfig] = None  # the plant's settings; None: the
    #   profile's (profile_plant_config). In a file, the fields given override the profile's.

    def plant(self) -> MultibodyPlantConfig:
        """The MultibodyPlantConfig the world is built with."""
        return self.plant_config if self.plant_config is not None else profile_plant_config(self.profile)

    @property
    def time_step(self) -> float:
        return self.plant().time_step

    @property
    def model_profile(self) -> str:
        return PROFILES[self.profile][1]

    @property
    def num_robots(self) -> int:
        return len(self.robots) + sum(group.count for group in self.random_robots)

    def controllers(self) -> list[ControllerSpec]:
        """Controller of every robot in index order: listed robots, then random groups
        (a disabled robot's spec is listed too; `disabled_robots` says it never moves)."""
        listed = [robot.controller for robot in self.robots]
        return listed + [g.controller for g in self.random_robots for _ in range(g.count)]

    def arena_model(self) -> Arena:
        """The named arena plus this scenario's extra walls, lights and zones."""
        base = ARENAS[self.arena]()
        return dataclasses.replace(
            base,
            walls=base.walls + tuple(Wall(w.x0, w.y0, w.x1, w.y1) for w in self.walls),
            lights=base.lights + tuple(LightSource(l.x, l.y, l.intensity) for l in self.lights),
            zones=base.zones + tuple(Zone(z.x_min, z.x_max, z.y_min, z.y_max, z.temperature) for z in self.zones),
        )


def _type_error(data, schema, where: str) -> Optional[str]:
    """Path and complaint of the first value in `data` that does not fit `schema`, or None.

    Drake's loader reports some type errors without the field ("could not convert string
    to float"); this walk finds the field so the message can name it.
    """
    if typing.get_origin(schema) is typing.Union and type(None) not in typing.get_args(schema):
        # a tagged union of dataclasses (controller specs): the YAML tag picks the member
        members = {member.__name__: member for member in typing.get_args(schema)}
        if isinstance(data, dict):
            tag = str(data.get("_tag", "")).lstrip("!")
            if tag and tag not in members:
                return (f"{where}: unknown controller !{tag}; choose one of "
                        f"{', '.join('!' + name for name in members)} (untagged: {next(iter(members))})")
            schema = members[tag] if tag else next(iter(members.values()))
            data = {k: v for k, v in data.items() if k != "_tag"}
    if typing.get_origin(schema) is typing.Union:  # Optional[T]
        if data is None:
            return None
        schema = next(a for a in typing.get_args(schema) if a is not type(None))
    if dataclasses.is_dataclass(schema):
        if not isinstance(data, dict):
            return f"{where or 'scenario'}: expected a mapping, not {data!r}"
        hints = typing.get_type_hints(schema)
        unknown = sorted(set(data) - set(hints) - {"_tag"})
        if unknown:
            return f"{where or 'scenario'}: unknown field {unknown[0]!r} ({schema.__name__} has {', '.join(hints)})"
        for name, value in data.items():
            if name in hints:
                problem = _type_error(value, hints[name], f"{where}.{name}" if where else name)
                if problem:
                    return problem
        return None
    if typing.get_origin(schema) is list:
        if not isinstance(data, list):
            return f"{where}: expected a list, not {data!r}"
        (item,) = typing.get_args(schema)
        for k, value in enumerate(data):
            problem = _type_error(value, item, f"{where}[{k}]")
            if problem:
                return problem
        return None
    if schema in (int, float) and (isinstance(data, bool) or not isinstance(data, (int, float))):
        return f"{where}: expected a number, not {data!r}"
    if schema is str and not isinstance(data, str):
        return f"{where}: expected a string, not {data!r} (quote words YAML reads as booleans, e.g. 'off')"
    return None


def parse_scenario(text: str, source: str = "<string>") -> Scenario:
    """Parse and validate scenario YAML text; raises ScenarioError naming the problem."""
    try:
        data = yaml_load_data(text)
    except Exception as error:
        raise ScenarioError(f"{source}: not valid YAML: {error}") from None
    problem = _type_error(data, Scenario, "") if data is not None else None
    if problem:
        raise ScenarioError(f"{source}: {problem}")
    defaults = Scenario()
    if isinstance(data, dict) and data.get("plant_config") is not None:
        # the fields a file gives override its profile's settings, not Drake's defaults
        profile = data.get("profile", defaults.profile)
        if profile not in PROFILES:
            raise ScenarioError(f"{source}: profile: unknown profile {profile!r}; choose one of {', '.join(PROFILES)}")
        defaults = Scenario(profile=profile, plant_config=profile_plant_config(profile))
    try:
        scenario = yaml_load_typed(schema=Scenario, data=text, defaults=defaults)
    except Exception as error:  # e.g. an unknown field: Drake's message names it
        raise ScenarioError(f"{source}: {error}") from None
    validate(scenario, source)
    return scenario


def load_scenario(path: str | Path) -> Scenario:
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(f"{path}: no such scenario file")
    return parse_scenario(path.read_text(), str(path))


def wall_push(profile: str, yaw_deg: float, duration: float, wall_y: float = 0.3,
              time_step: Optional[float] = None) -> Scenario:
    """One s-bot at the origin, heading yaw_deg (deg; 90 faces the wall), both wheels at full
    speed (WHEEL_SPEED_LIMIT) for `duration` s towards a wall along y = wall_y (m, from x = -1
    to 3 m), without noise: how an s-bot turns and slides while pressed into a wall
    (tests/test_profiles.py, experiments/wall_pivot.py and transfer_trajectories.py). With
    `time_step` (s), the profile's plant at that step instead of its own."""
    speed = params.WHEEL_SPEED_LIMIT
    step = "" if time_step is None else f"plant_config: {{time_step: {time_step!r}}}\n"
    label = f"<wall push, {profile}, {yaw_deg} deg" + ("" if time_step is None else f", dt {time_step} s") + ">"
    return parse_scenario(f"""
profile: {profile}
{step}duration: {duration}
noise: false
walls: [{{x0: -1, y0: {wall_y}, x1: 3, y1: {wall_y}}}]
robots:
  - {{x: 0, y: 0, yaw_deg: {yaw_deg}, controller: {{schedule: [{{t: 0, left: {speed}, right: {speed}}}]}}}}
""", label)


def _check_controller(spec: ControllerSpec, where: str, source: str) -> None:
    if isinstance(spec, Modular):
        if spec.start_rule not in START_RULES:
            raise ScenarioError(f"{source}: {where}.controller.start_rule: unknown rule {spec.start_rule!r}; choose one of {', '.join(START_RULES)}")
        if spec.weights and len(spec.weights) != 15:
            raise ScenarioError(f"{source}: {where}.controller.weights: the assembly perceptron needs 15 weights, not {len(spec.weights)}")
        return
    if isinstance(spec, Ctrnn):
        if spec.genotype:
            from sbot_drake.experiment2.genotype import load_network  # a file reader; no controller

            try:
                load_network(spec.genotype)
            except (OSError, ValueError) as error:  # GenotypeError, CheckpointError
                raise ScenarioError(f"{source}: {where}.controller.genotype: {error}") from None
        return
    for k, step in enumerate(spec.schedule):
        here = f"{where}.controller.schedule[{k}]"
        if step.gripper not in ("open", "close"):
            raise ScenarioError(f"{source}: {here}.gripper: must be 'open' or 'close', not {step.gripper!r}")
        try:
            Colour.parse(step.led)
        except ValueError as error:
            raise ScenarioError(f"{source}: {here}.led: {error}") from None
        if k and step.t < spec.schedule[k - 1].t:
            raise ScenarioError(f"{source}: {here}.t: schedule times must not decrease")


MAX_SEED = 2**53  # seeds travel through a float64 numeric parameter (scene_snapshot.py)


def check_seed(seed: int, where: str) -> None:
    """Raise ScenarioError unless 0 <= seed < 2^53."""
    if not 0 <= seed < MAX_SEED:
        raise ScenarioError(f"{where}: must be an integer in [0, 2^53), not {seed}")


def check_duration(duration: float, where: str) -> None:
    """Raise ScenarioError unless the duration (s) is finite and at least one control period."""
    if not (math.isfinite(duration) and duration >= params.CONTROL_PERIOD):
        raise ScenarioError(f"{where}: must be a positive number of seconds, at least one control period ({params.CONTROL_PERIOD} s), not {duration:g}")


def validate(scenario: Scenario, source: str = "<string>") -> None:
    """Checks a schema cannot express. Raises ScenarioError naming the field or robot."""
    if scenario.profile not in PROFILES:
        raise ScenarioError(f"{source}: profile: unknown profile {scenario.profile!r}; choose one of {', '.join(PROFILES)}")
    config = scenario.plant()
    if config.discrete_contact_approximation not in SAP_APPROXIMATIONS:
        raise ScenarioError(f"{source}: plant_config.discrete_contact_approximation: {config.discrete_contact_approximation!r} "
                            f"cannot hold weld constraints; choose one of {', '.join(SAP_APPROXIMATIONS)}")
    if not config.time_step > 0:
        raise ScenarioError(f"{source}: plant_config.time_step: must be a positive time step (s), not {config.time_step}")
    if scenario.noise_generator not in NOISE_GENERATORS:
        raise ScenarioError(f"{source}: noise_generator: unknown generator {scenario.noise_generator!r}; choose one of {', '.join(NOISE_GENERATORS)}")
    if scenario.arena not in ARENAS:
        raise ScenarioError(f"{source}: arena: unknown arena {scenario.arena!r}; choose one of {', '.join(ARENAS)}")
    check_duration(scenario.duration, f"{source}: duration")
    check_seed(scenario.seed, f"{source}: seed")
    if scenario.prey is not None:
        try:
            Colour.parse(scenario.prey.colour)
        except ValueError as error:
            raise ScenarioError(f"{source}: prey.colour: {error}") from None
    for k, group in enumerate(scenario.random_robots):
        where = f"random_robots[{k}]"
        if group.count < 0:
            raise ScenarioError(f"{source}: {where}.count: must be >= 0, not {group.count}")
        if group.x_max <= group.x_min or group.y_max <= group.y_min:
            raise ScenarioError(f"{source}: {where}: empty region (x_min < x_max and y_min < y_max needed)")
        if group.points and group.count > len(group.points):
            raise ScenarioError(f"{source}: {where}.count: {group.count} robots cannot be drawn without replacement from {len(group.points)} points")
        if group.points:
            starts = [RobotSpec(x=p.x, y=p.y) for p in group.points]
            labels = [f"{where}.points[{n}]" for n in range(len(starts))]
            _check_overlaps(starts, scenario.prey, scenario.arena_model().walls, source, labels)
        _check_controller(group.controller, where, source)
    for k, robot in enumerate(scenario.robots):
        _check_controller(robot.controller, f"robots[{k}] (sbot{k})", source)
    for k, zone in enumerate(scenario.zones):
        if zone.temperature not in (0, 1):
            raise ScenarioError(f"{source}: zones[{k}].temperature: must be 0 (low) or 1 (high)")
    if scenario.num_robots == 0:
        raise ScenarioError(f"{source}: robots: the scenario places no s-bot")
    for k, index in enumerate(scenario.disabled_robots):
        if not 0 <= index < scenario.num_robots:
            raise ScenarioError(f"{source}: disabled_robots[{k}]: no robot {index} (the scenario has {scenario.num_robots})")
    _check_overlaps(scenario.robots, scenario.prey, scenario.arena_model().walls, source)


def _check_overlaps(robots: list[RobotSpec], prey: Optional[PreySpec], walls, source: str,
                    labels: Optional[list[str]] = None) -> None:
    """Raise ScenarioError if two bodies, or a body and a wall, overlap. `labels` name the
    robots in the message (default "robots[k] (sbotk)")."""
    labels = labels or [f"robots[{k}] (sbot{k})" for k in range(len(robots))]
    bodies = [(label, r.x, r.y, params.SBOT_RADIUS) for label, r in zip(labels, robots)]
    if prey is not None:
        bodies.append(("prey", prey.x, prey.y, params.PREY_RADIUS))
    for name, x, y, radius in bodies:
        for k, wall in enumerate(walls):
            gap = wall.distance(x, y) - radius
            if gap < 0:
                raise ScenarioError(f"{source}: {name} overlaps wall {k} by {-gap * 1000:.1f} mm")
    for a in range(len(bodies)):
        for b in range(a + 1, len(bodies)):
            name_a, xa, ya, ra = bodies[a]
            name_b, xb, yb, rb = bodies[b]
            gap = math.hypot(xa - xb, ya - yb) - ra - rb
            if gap < 0:
                raise ScenarioError(f"{source}: {name_a} overlaps {name_b} by {-gap * 1000:.1f} mm")


@dataclass(frozen=True)
class Placement:
    """Initial pose of each robot: (N, 3) rows of x (m), y (m), yaw (rad)."""

    poses: np.ndarray


def draw_placement(scenario: Scenario, rng: np.random.Generator, max_tries: int = 1000) -> Placement:
    """Listed robots where the file puts them; random groups drawn without overlapping each
    other, the prey or a wall (1 cm clearance)."""
    walls = scenario.arena_model().walls
    poses = [(r.x, r.y, math.radians(r.yaw_deg)) for r in scenario.robots]
    occupied = [(r.x, r.y, params.SBOT_RADIUS) for r in scenario.robots]
    if scenario.prey is not None:
        occupied.append((scenario.prey.x, scenario.prey.y, params.PREY_RADIUS))
    for k, group in enumerate(scenario.random_robots):
        if group.points:
            chosen = rng.choice(len(group.points), size=group.count, replace=False)
            for n in chosen:
                x, y = group.points[int(n)].x, group.points[int(n)].y
                if any(math.hypot(x - ox, y - oy) < params.SBOT_RADIUS + r for ox, oy, r in occupied):
                    raise ScenarioError(f"random_robots[{k}].points[{int(n)}]: overlaps another robot or the prey")
                poses.append((x, y, _draw_yaw(group, rng)))
                occupied.append((x, y, params.SBOT_RADIUS))
            continue
        for n in range(group.count):
            for _ in range(max_tries):
                x = rng.uniform(group.x_min, group.x_max)
                y = rng.uniform(group.y_min, group.y_max)
                clear = params.SBOT_RADIUS + 0.01
                if all(math.hypot(x - ox, y - oy) >= clear + r for ox, oy, r in occupied) and all(
                    wall.distance(x, y) >= clear for wall in walls
                ):
                    break
            else:
                raise ScenarioError(f"random_robots[{k}]: no free place for robot {n} of {group.count} after {max_tries} tries")
            poses.append((x, y, _draw_yaw(group, rng)))
            occupied.append((x, y, params.SBOT_RADIUS))
    return Placement(np.array(poses, dtype=float).reshape(-1, 3))


def _draw_yaw(group: RandomRobots, rng: np.random.Generator) -> float:
    """A heading (rad): one of `group.yaws_deg`, or uniform when the list is empty."""
    if group.yaws_deg:
        return math.radians(group.yaws_deg[int(rng.integers(len(group.yaws_deg)))])
    return rng.uniform(-math.pi, math.pi)
