"""Trials: build the diagram once, reset a context per trial, run, record, check for divergence.

pydrake never frees a diagram that holds Python systems (docs/DRAKE_NOTES.md), so a
`TrialRunner` builds one and reuses it: each trial copies a prepared template context
(welds off, jaw joints and turret bearings locked) with SetTimeStateAndParametersFrom,
places the robots from the trial's seed, and steps the simulator one control period
(0.1 s) at a time, to each control instant t_k exactly as Drake computes the plant's
periodic step times (n * dt, so the step at t_k is still to come: Drake handles an event at
an AdvanceTo's boundary at the start of the next call, whatever the rounding of k * 0.1 and
n * dt). There, in
order, the controllers decide (their forced updates), a record row is taken, the grippers
and turrets decide (theirs), and their weld and lock requests are copied into the plant
(Drake wants constraint status and joint locks changed between AdvanceTo() calls); the
next AdvanceTo then steps the plant from t_k with the new commands. The simulator handles
no controller events: one AdvanceTo per control period, no early firing.

A trial whose state turns NaN, whose bodies penetrate deeper than `params.max_penetration`
(1 cm plus the travel of one plant step) or move
faster than MAX_SPEED, or whose solver fails, ends with status "diverged" and the reason;
the record up to that point is kept, and the caller decides what to do (nothing crashes).
"""
from __future__ import annotations

import csv
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np
from pydrake.systems.analysis import Simulator

from sbot_drake import params
from sbot_drake.actuators.gripper import GripperPhysics
from sbot_drake.actuators.turret import TurretLocks
from sbot_drake.controllers.base import NUM_COMMANDS, Command, decide_together
from sbot_drake.diagram import Simulation, build_simulation
from sbot_drake.sbot import SENSOR_PORTS
from sbot_drake.scenario import Scenario, check_duration, check_seed, draw_placement
from sbot_drake.world import place_bodies, prepare_context

# Sensor outputs a trial can record: name -> (sensor role in SbotSystems.sensors, port):
# the vector outputs the controllers read, plus the camera's nearest-object summary.
RECORDABLE = {name: source for name, source in SENSOR_PORTS.items() if name != "detections"}
RECORDABLE["camera_nearest"] = ("camera", "nearest")


@dataclass
class TrialRecord:
    """What one trial produced. Arrays are indexed [control step, robot, ...].

    times (s); poses [x (m), y (m), chassis yaw (rad), turret yaw (rad)]; prey [x, y, yaw];
    gripper [status, target]; commands (see controllers.base.Command); signals: recorded
    sensor outputs by name; events: (time, robot, 'connect'|'release'|'miss', target).
    """

    seed: int
    profile: str
    num_robots: int
    times: np.ndarray
    poses: np.ndarray
    prey: np.ndarray | None
    gripper: np.ndarray
    commands: np.ndarray
    signals: dict
    events: list
    final_edges: list
    status: str = "ok"
    failure: str = ""
    wall_s: float = 0.0
    extra: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def summary(self) -> dict:
        return {
            "seed": self.seed,
            "profile": self.profile,
            "robots": self.num_robots,
            "sim_s": float(self.times[-1]) if len(self.times) else 0.0,
            "wall_s": self.wall_s,
            "status": self.status,
            "failure": self.failure,
            "connections": [{"gripper": a, "target": "prey" if b == self.num_robots else b} for a, b in self.final_edges],
            "events": [{"t": t, "robot": i, "event": kind, "target": target} for t, i, kind, target in self.events],
            "signals": sorted(self.signals),
            **self.extra,
        }

    def save(self, out_dir: str | Path) -> list[Path]:
        """Write trial.npz (all arrays), poses.csv, events.csv and summary.json into out_dir."""
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        arrays = dict(times=self.times, poses=self.poses, gripper=self.gripper, commands=self.commands)
        if self.prey is not None:
            arrays["prey"] = self.prey
        arrays.update({f"signal_{k}": v for k, v in self.signals.items()})
        np.savez_compressed(out / "trial.npz", **arrays)
        with open(out / "poses.csv", "w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(["t", "robot", "x", "y", "chassis_yaw", "turret_yaw", "gripper_status", "gripper_target",
                             "led", "speaker", "left_cmd", "right_cmd"])
            for k, t in enumerate(self.times):
                for i in range(self.num_robots):
                    x, y, yaw, tyaw = self.poses[k, i]
                    c = self.commands[k, i]
                    writer.writerow([f"{t:.2f}", i, f"{x:.5f}", f"{y:.5f}", f"{yaw:.5f}", f"{tyaw:.5f}",
                                     int(self.gripper[k, i, 0]), int(self.gripper[k, i, 1]), int(c[Command.LED]),
                                     int(c[Command.SPEAKER]), f"{c[Command.LEFT]:.4f}", f"{c[Command.RIGHT]:.4f}"])
        with open(out / "events.csv", "w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(["t", "robot", "event", "target"])
            writer.writerows([[f"{t:.2f}", i, kind, target] for t, i, kind, target in self.events])
        (out / "summary.json").write_text(json.dumps(self.summary(), indent=2))
        return [out / n for n in ("trial.npz", "poses.csv", "events.csv", "summary.json")]


def quaternion_rows(plant) -> np.ndarray:
    """(M, 4) indices into the plant's q of the free bodies' quaternions (3d: chassis, prey)."""
    return np.array([b.floating_positions_start() + np.arange(4) for b in
                     (plant.get_body(i) for i in plant.GetFloatingBaseBodies()) if b.has_quaternion_dofs()],
                    dtype=int).reshape(-1, 4)


def normalise_quaternions(plant, plant_context, rows: np.ndarray) -> None:
    """Rescale the quaternions at `rows` (quaternion_rows) of the state to unit length (3d;
    planar has none). Drake's discrete plant steps them as q + dt N(q) v without
    renormalising (Drake issue #14800), so their norm grows with every turn: 1.00 -> 1.40
    in 30 s of spinning on the spot at 3 rad/s. The pose they stand for is unchanged."""
    if not len(rows):
        return
    q = plant.GetPositions(plant_context)
    quaternions = q[rows]
    q[rows] = quaternions / np.linalg.norm(quaternions, axis=1, keepdims=True)
    plant.SetPositions(plant_context, q)


class DivergenceCheck:
    """Whether one world's state is still sound: finite, no robot or prey faster than
    params.MAX_SPEED, no penetration deeper than params.max_penetration. Calling it with
    the plant's context returns '' if sound, else why not."""

    def __init__(self, world):
        self.world = world
        self.plant = world.plant
        self.limit = params.max_penetration(world.scenario.time_step)
        self._translation_v = self._translational_velocity_indices()

    def _translational_velocity_indices(self) -> np.ndarray:
        """(M, 2) indices into the plant's v of each robot's and the prey's x, y velocity."""
        world = self.world
        if world.planar:
            joints = [r.base_joints[:2] for r in world.robots] + ([world.prey_joints[:2]] if world.prey_joints else [])
            rows = [[j.velocity_start() for j in pair] for pair in joints]
        else:
            bodies = [r.chassis for r in world.robots] + ([world.prey_body] if world.prey_body is not None else [])
            rows = [[b.floating_velocities_start_in_v() + 3, b.floating_velocities_start_in_v() + 4] for b in bodies]
        return np.array(rows, dtype=int).reshape(-1, 2)

    def __call__(self, plant_context) -> str:
        plant = self.plant
        state = plant.GetPositionsAndVelocities(plant_context)
        if not np.all(np.isfinite(state)):
            return "state is not finite (NaN or inf)"
        v = state[plant.num_positions():]
        speeds = np.hypot(v[self._translation_v[:, 0]], v[self._translation_v[:, 1]])
        if len(speeds) and speeds.max() > params.MAX_SPEED:
            k = int(np.argmax(speeds))
            who = self.world.robots[k].name if k < self.world.num_robots else "prey"
            return f"{who} moves at {speeds[k]:.2f} m/s > {params.MAX_SPEED} m/s"
        # From the current geometry: the plant's contact-results output would cost a
        # discrete solve (unsampled) or lag a step and miss overlapping starts (sampled).
        query = plant.get_geometry_query_input_port().Eval(plant_context)
        depths = [pair.depth for pair in query.ComputePointPairPenetration()]
        if depths and max(depths) > self.limit:
            return f"penetration {max(depths) * 1000:.1f} mm > {self.limit * 1000:.0f} mm"
        return ""


class TrialRunner:
    """Runs trials of one scenario on one diagram, built once."""

    def __init__(self, scenario: Scenario, record: tuple[str, ...] = (), meshcat=None):
        unknown = [name for name in record if name not in RECORDABLE]
        if unknown:
            raise ValueError(f"cannot record {', '.join(unknown)}; choose from {', '.join(RECORDABLE)}")
        self.scenario = scenario
        self.record = tuple(record)
        self.simulation: Simulation = build_simulation(scenario, meshcat, {RECORDABLE[name][0] for name in self.record})
        world = self.simulation.world
        self.world = world
        self.plant = world.plant
        self.context = self.simulation.diagram.CreateDefaultContext()
        prepare_context(world, self.context)
        self.template = self.context.Clone()
        self.simulator = Simulator(self.simulation.diagram, self.context)
        self.gripper = GripperPhysics(world, [s.gripper for s in self.simulation.sbots])
        self.turret = TurretLocks(world, [s.turret for s in self.simulation.sbots])
        self.divergence = DivergenceCheck(world)
        self._quaternion_q = quaternion_rows(self.plant)

    def set_controller_parameter(self, name: str, value, robots=None) -> None:
        """Set controller parameter `name` (e.g. the assembly "weights") of `robots` (indices;
        default every robot whose controller has it) for all later trials. Raises ValueError
        if no chosen controller has such a parameter or the size is wrong."""
        value = np.asarray(value, dtype=float).reshape(-1)
        chosen = range(self.world.num_robots) if robots is None else robots
        targets = [self.simulation.sbots[i].controller for i in chosen]
        targets = [c for c in targets if name in getattr(c, "parameters", {})]
        if not targets:
            raise ValueError(f"no controller of robots {list(chosen)} has a parameter {name!r}")
        for controller in targets:
            for root in (self.template, self.context):
                vector = controller.GetMyMutableContextFromRoot(root).get_mutable_numeric_parameter(controller.parameters[name])
                if vector.size() != value.size:
                    raise ValueError(f"parameter {name!r} has {vector.size()} values, not {value.size}")
                vector.SetFromVector(value)

    @property
    def _steps_per_control(self) -> int:
        return int(round(params.CONTROL_PERIOD / self.scenario.time_step))

    def _plant_step_time(self, n: int) -> float:
        """The time of the plant's n-th periodic step, as Drake computes it (offset 0 + n dt)."""
        return n * self.scenario.time_step

    def set_zones(self, zones) -> None:
        """Temperature zones [(x_min, x_max, y_min, y_max, T), ...] (m; T 1 high, 0 low) for all
        later trials, replacing the scenario's (Exp. 2 redraws x_Gamma per trial)."""
        scene = self.simulation.scene
        for root in (self.template, self.context):
            scene.set_zones(scene.GetMyMutableContextFromRoot(root), zones)

    def reset(self, seed: int) -> np.ndarray:
        """Fresh context for a trial with `seed`; returns the placement (N x 3)."""
        self.context.SetTimeStateAndParametersFrom(self.template)
        self.gripper.reset()
        self.turret.reset()
        placement = draw_placement(self.scenario, np.random.default_rng(seed)).poses
        place_bodies(self.world, self.context, placement)
        scene_context = self.simulation.scene.GetMyMutableContextFromRoot(self.context)
        self.simulation.scene.set_noise(scene_context, seed, self.scenario.noise)
        return placement

    def normalise_quaternions(self) -> None:
        """Rescale the free bodies' quaternions to unit length (module function of that name)."""
        normalise_quaternions(self.plant, self.plant.GetMyMutableContextFromRoot(self.context), self._quaternion_q)

    # --- reading ------------------------------------------------------------------------
    def commands(self) -> np.ndarray:
        rows = [s.controller.GetOutputPort("commands").Eval(s.controller.GetMyContextFromRoot(self.context))
                for s in self.simulation.sbots]
        return np.array(rows).reshape(-1, NUM_COMMANDS)

    def scene(self):
        scene = self.simulation.scene
        return scene.GetOutputPort("scene").Eval(scene.GetMyContextFromRoot(self.context))

    def signal(self, name: str) -> np.ndarray:
        role, port = RECORDABLE[name]
        values = []
        for sbot in self.simulation.sbots:
            system = sbot.sensors[role]
            values.append(system.GetOutputPort(port).Eval(system.GetMyContextFromRoot(self.context)))
        return np.array(values)

    def connection_edges(self) -> list[tuple[int, int]]:
        """The world/connections output now: (gripper robot, target) pairs (N = prey)."""
        system = self.simulation.connections
        return list(system.GetOutputPort("edges").Eval(system.GetMyContextFromRoot(self.context)))

    def check_divergence(self) -> str:
        """'' if the state is sound, else why not (DivergenceCheck)."""
        return self.divergence(self.plant.GetMyContextFromRoot(self.context))

    # --- running ------------------------------------------------------------------------
    def run(
        self,
        seed: int | None = None,
        duration: float | None = None,
        stop: Callable[["TrialRunner", int], bool] | None = None,
        progress: Callable[[float, float], None] | None = None,
        on_step: Callable[["TrialRunner", int], None] | None = None,
    ) -> TrialRecord:
        """One trial: reset with `seed` (default: the scenario's), run `duration` s (default:
        the scenario's) or until `stop(runner, step)` is true. `on_step` is called after
        each recorded step (replays use it); `progress(t, duration)` now and then."""
        seed = self.scenario.seed if seed is None else int(seed)
        duration = self.scenario.duration if duration is None else float(duration)
        check_duration(duration, "duration")
        check_seed(seed, "seed")
        started = time.perf_counter()
        self.reset(seed)
        self.simulator.Initialize()
        steps = int(round(duration / params.CONTROL_PERIOD))
        n = self.world.num_robots
        times, poses, prey, grip, commands = [], [], [], [], []
        signals = {name: [] for name in self.record}
        events = []
        status, failure = "ok", ""
        for k in range(steps + 1):
            t = round(k * params.CONTROL_PERIOD, 9)
            # decide at t_k, before the plant's step at t_k, all at once
            decide_together([sbot.controller for sbot in self.simulation.sbots], self.context)
            scene = self.scene()
            command = self.commands()
            times.append(t)
            poses.append(np.column_stack([scene.robot_xy, scene.chassis_yaw, scene.turret_yaw]))
            if scene.prey_xy is not None:
                prey.append(self._prey_pose())
            grip.append(self.gripper.statuses(self.context))
            commands.append(command)
            for name in self.record:
                signals[name].append(self.signal(name))
            if on_step is not None:
                on_step(self, k)
            failure = self.check_divergence()
            if failure:
                status = "diverged"
                break
            if k == steps or (stop is not None and stop(self, k)):
                break
            events += [(t, i, kind, target) for i, kind, target in self.gripper.decide_and_copy(self.context, command)]
            self.turret.decide_and_copy(self.context, command)
            self.normalise_quaternions()
            try:
                self.simulator.AdvanceTo(self._plant_step_time((k + 1) * self._steps_per_control))
            except RuntimeError as error:
                status, failure = "diverged", f"solver failed at t={t:.2f} s: {error}"
                break
            if progress is not None and k % 50 == 0:
                progress(t, duration)
        record = TrialRecord(
            seed=seed,
            profile=self.scenario.profile,
            num_robots=n,
            times=np.array(times),
            poses=np.array(poses).reshape(len(times), n, 4),
            prey=np.array(prey) if prey else None,
            gripper=np.array(grip, dtype=float).reshape(len(times), n, 2),
            commands=np.array(commands).reshape(len(times), n, NUM_COMMANDS),
            signals={name: np.array(v) for name, v in signals.items()},
            events=events,
            final_edges=self.connection_edges(),
            status=status,
            failure=failure,
            wall_s=time.perf_counter() - started,
        )
        return record

    def _prey_pose(self) -> np.ndarray:
        return prey_pose(self.plant, self.plant.GetMyContextFromRoot(self.context), self.world.prey_body)


def prey_pose(plant, plant_context, body) -> np.ndarray:
    """[x (m), y (m), yaw (rad)] of the prey `body` in the world."""
    X = plant.EvalBodyPoseInWorld(plant_context, body)
    R = X.rotation().matrix()
    return np.array([X.translation()[0], X.translation()[1], math.atan2(R[1, 0], R[0, 0])])
