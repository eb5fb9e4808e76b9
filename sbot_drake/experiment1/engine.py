"""Experiment 1's batched engine: K independent arena scenes in one diagram, one fleet
system for all their s-bots, trials streamed through the scenes until a list is done.

Diagram: per scene s its own MultibodyPlant + SceneGraph (`scene{s}/plant`: the arena,
its s-bots and the prey, any profile), the prey's stick-slip anchor and one C++ drive per
s-bot (`scene{s}/sbot{i}/drive`), and one `fleet/modular` (experiment1/fleet.py) deciding
for every s-bot of every scene; a C++ demultiplexer hands each drive its commands. Every
scene has its own plant, so a trial's record does not depend on which other trials share
the batch or its slot; and the fleet computes what the per-s-bot cluster computes, with
the same functions in the same order, so a trial's record equals `trial.TrialRunner`'s
for the same scenario and seed, bit for bit (tested; the wall time aside).

Each control instant, as the trial runner does: the fleet decides for the scenes in flight
(its forced update, through forced.update_together); the engine records each scene's row, checks it
for divergence and for its stop condition, ends and refills the scenes whose trials are
over (a refilled scene decides at the same instant, so every trial starts at its own t = 0
with no idle step), copies the grippers' weld requests and the turrets' modes into the
plants (actuators/gripper.copy_requests; bearings' locks) and steps all plants one control
period, to the plants' step time exactly (trial.py explains why).

If the solver fails with several trials in flight, each is rerun alone in this engine to
find the one that failed, whose record ends "diverged" as the trial runner's would.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Demultiplexer

from sbot_drake import params
from sbot_drake.actuators.drive import add_drive
from sbot_drake.actuators.gripper import Welds, copy_requests, idle_grippers
from sbot_drake.controllers.assembly import NUM_WEIGHTS, ModuleState
from sbot_drake.controllers.weights import assembly_weights
from sbot_drake.diagram import fix_prey
from sbot_drake.experiment1.fleet import ModularFleet
from sbot_drake.forced import update_together
from sbot_drake.scenario import Modular, Scenario, check_duration, check_seed, draw_placement
from sbot_drake.signals import NO_TARGET, NUM_COMMANDS, GripperStatus
from sbot_drake.task_stream import TaskStream
from sbot_drake.trial import DivergenceCheck, TrialRecord, normalise_quaternions, prey_pose, quaternion_rows
from sbot_drake.world import add_world, place_bodies, prepare_context

IDLE_SEED = 0  # placement of a parked scene's robots (standing still)


@dataclass(frozen=True)
class ArenaTask:
    """One trial: its seed (placement and noise), the perceptron weights (15; None: the
    scenario's), duration (s; None: the scenario's) and a label for the caller."""

    seed: int
    weights: tuple | None = None
    duration: float | None = None
    label: object = None


@dataclass
class ArenaOutcome:
    """A finished trial: its record (trial.TrialRecord) and each s-bot's final module
    memory (controllers.assembly.ModuleState)."""

    label: object
    record: TrialRecord
    modules: list


class _Slot:
    """What one scene is running: the task and the record so far."""

    def __init__(self, index: int, task: ArenaTask, duration: float, started: float):
        self.index, self.task, self.duration, self.started = index, task, duration, started
        self.steps = int(round(duration / params.CONTROL_PERIOD))
        self.times, self.poses, self.prey, self.gripper, self.commands, self.events = [], [], [], [], [], []


def _modular_spec(scenario: Scenario) -> Modular:
    specs = scenario.controllers()
    if not specs or not all(isinstance(spec, Modular) for spec in specs) or len({(tuple(s.weights), s.start_rule) for s in specs}) != 1:
        raise ValueError("the batched Experiment 1 engine needs one modular controller spec shared by every s-bot "
                         "(experiment1.setup.transport_scenario)")
    return specs[0]


class BatchedArena:
    """K scenes of `scenario` (an Experiment 1 scenario: modular controllers on every s-bot)
    in one diagram; `run(tasks)` -> ArenaOutcomes in task order. `stop(scene)` (a Scene,
    after each recorded step) ends a trial early, as TrialRunner.run's `stop`."""

    def __init__(self, scenario: Scenario, scenes: int = 4, stop: Callable | None = None):
        if scenes < 1:
            raise ValueError(f"scenes must be >= 1, not {scenes}")
        spec = _modular_spec(scenario)
        self.scenario, self.K, self.stop = scenario, scenes, stop
        builder = DiagramBuilder()
        self.worlds, self.anchors = [], []
        for s in range(scenes):
            world = add_world(builder, scenario)
            world.plant.set_name(f"scene{s}/plant")
            world.scene_graph.set_name(f"scene{s}/scene_graph")
            self.worlds.append(world)
            self.anchors.append(fix_prey(builder, world, prefix=f"scene{s}/"))
        self.n = n = self.worlds[0].num_robots
        self._weights = assembly_weights(spec.weights)  # the scenario's: every task without its own
        self.fleet = builder.AddSystem(ModularFleet(self.worlds, self._weights, spec.start_rule,
                                                    scenario.disabled_robots))
        self.fleet.set_name("fleet/modular")
        demux = builder.AddSystem(Demultiplexer(scenes * n * NUM_COMMANDS, NUM_COMMANDS))
        demux.set_name("fleet/commands")
        builder.Connect(self.fleet.GetOutputPort("commands"), demux.get_input_port(0))
        for s, world in enumerate(self.worlds):
            plant = world.plant
            builder.Connect(plant.get_state_output_port(), self.fleet.GetInputPort(f"scene{s}_state"))
            for i, robot in enumerate(world.robots):
                builder.Connect(plant.get_net_actuation_output_port(robot.instance),
                                self.fleet.GetInputPort(f"scene{s}_{robot.name}_actuation"))
                add_drive(builder, world, robot, demux.get_output_port(s * n + i), prefix=f"scene{s}/")
        self.diagram = builder.Build()
        self.diagram.set_name(f"batched_arena_{scenes}")
        self.context = self.diagram.CreateDefaultContext()
        self._idle = draw_placement(scenario, np.random.default_rng(IDLE_SEED)).poses
        for world in self.worlds:
            prepare_context(world, self.context)
            place_bodies(world, self.context, self._idle)
        self.template = self.context.Clone()
        self.fleet_context = self.fleet.GetMyMutableContextFromRoot(self.context)
        self.simulator = Simulator(self.diagram, self.context)
        self.welds = [Welds(world) for world in self.worlds]
        self.divergence = [DivergenceCheck(world) for world in self.worlds]
        self._quaternions = quaternion_rows(self.worlds[0].plant)
        self._steps_per_control = int(round(params.CONTROL_PERIOD / scenario.time_step))
        self._applied = [[NO_TARGET] * n for _ in range(scenes)]
        self._free = np.zeros((scenes, n), dtype=bool)
        self.cycles_run = 0  # scene-cycles simulated (for throughput figures)

    # --- scenes ------------------------------------------------------------------------
    def _reset_scene(self, s: int) -> None:
        """Scene s back to the template: no welds, bearings locked, plant and anchor reset."""
        world = self.worlds[s]
        for i, target in enumerate(self._applied[s]):
            if target != NO_TARGET:
                self.welds[s].release(self.context, i, self.welds[s].target_key(target))
        self._applied[s] = [NO_TARGET] * self.n
        self._free[s] = False
        for system in [world.plant] + ([self.anchors[s]] if self.anchors[s] is not None else []):
            system.GetMyMutableContextFromRoot(self.context).SetStateAndParametersFrom(
                system.GetMyContextFromRoot(self.template))

    def _load(self, s: int, task: ArenaTask | None) -> _Slot | None:
        """Reset scene s and start `task` in it (None: park it, its robots standing still)."""
        self._reset_scene(s)
        if task is None:
            place_bodies(self.worlds[s], self.context, self._idle)
            self.fleet.set_scene(self.fleet_context, s, self._weights, IDLE_SEED, False)
            return None
        seed = int(task.seed)
        check_seed(seed, "seed")
        duration = self.scenario.duration if task.duration is None else float(task.duration)
        check_duration(duration, "duration")
        weights = self._weights if task.weights is None else np.asarray(task.weights, dtype=float).reshape(-1)
        if weights.size != NUM_WEIGHTS:
            raise ValueError(f"a trial's assembly perceptron needs {NUM_WEIGHTS} weights, not {weights.size}")
        place_bodies(self.worlds[s], self.context, draw_placement(self.scenario, np.random.default_rng(seed)).poses)
        self.fleet.set_scene(self.fleet_context, s, weights, seed, self.scenario.noise)
        return _Slot(s, task, duration, time.perf_counter())

    # --- one instant -------------------------------------------------------------------
    def _after_decision(self, slot: _Slot, state: dict, before: np.ndarray) -> str | None:
        """Record scene s's row; None if its trial goes on, else its status ('ok' or
        'diverged: reason')."""
        s, n = slot.index, self.n
        rows = slice(s * n, (s + 1) * n)
        world = self.worlds[s]
        plant_context = world.plant.GetMyContextFromRoot(self.context)
        k = int(state["steps"][s]) - 1
        commands = state["commands"][rows]
        scene = self.fleet.scene(self.fleet_context, s, commands, k)
        slot.times.append(round(k * params.CONTROL_PERIOD, 9))
        slot.poses.append(np.column_stack([scene.robot_xy, scene.chassis_yaw, scene.turret_yaw]))
        if scene.prey_xy is not None:
            slot.prey.append(prey_pose(world.plant, plant_context, world.prey_body))
        slot.gripper.append(before)
        slot.commands.append(commands.copy())
        failure = self.divergence[s](plant_context)
        if failure:
            return "diverged: " + failure
        if k == slot.steps or (self.stop is not None and self.stop(scene)):
            return "ok"
        return None

    def _apply(self, slot: _Slot, state: dict, before: np.ndarray) -> None:
        """Welds, releases and turret locks of scene s as its new state asks (events recorded)."""
        s, n = slot.index, self.n
        rows = slice(s * n, (s + 1) * n)
        after = state["gripper"][rows]
        commands = state["commands"][rows]
        active = np.flatnonzero(~idle_grippers(before, commands)).tolist()
        t = slot.times[-1]
        for i, kind, target in copy_requests(self.welds[s], self.context, self._applied[s], before, after, active):
            slot.events.append((t, i, kind, target))
        free = state["free"][rows]
        changed = np.flatnonzero(free != self._free[s])
        if len(changed):
            world = self.worlds[s]
            plant_context = world.plant.GetMyMutableContextFromRoot(self.context)
            for i in changed.tolist():
                joint = world.robots[i].turret_release
                joint.Unlock(plant_context) if free[i] else joint.Lock(plant_context)
            self._free[s] = free
        if len(self._quaternions):
            world = self.worlds[s]
            normalise_quaternions(world.plant, world.plant.GetMyMutableContextFromRoot(self.context), self._quaternions)

    def _finish(self, slot: _Slot, status: str, failure: str = "", final: np.ndarray | None = None) -> ArenaOutcome:
        """The slot's outcome; `final` (n, 2): the grippers at the end (default: the last row's)."""
        s, n = slot.index, self.n
        state = self.fleet.read_state(self.fleet_context)
        final = slot.gripper[-1] if final is None else final
        edges = [(i, int(target)) for i, (status_i, target) in enumerate(final) if status_i == GripperStatus.CONNECTED]
        T = len(slot.times)
        record = TrialRecord(
            seed=int(slot.task.seed), profile=self.scenario.profile, num_robots=n, times=np.array(slot.times),
            poses=np.array(slot.poses).reshape(T, n, 4), prey=np.array(slot.prey) if slot.prey else None,
            gripper=np.array(slot.gripper, dtype=float).reshape(T, n, 2),
            commands=np.array(slot.commands).reshape(T, n, NUM_COMMANDS), signals={}, events=list(slot.events),
            final_edges=edges, status=status, failure=failure, wall_s=time.perf_counter() - slot.started)
        modules = [ModuleState.from_vector(row) for row in state["module"][s * n:(s + 1) * n]]
        return ArenaOutcome(slot.task.label, record, modules)

    # --- running -----------------------------------------------------------------------
    def run(self, tasks: list[ArenaTask], progress=None) -> list[ArenaOutcome]:
        """Run every task; outcomes in task order. `progress(done, total)` after each trial."""
        stream = TaskStream(tasks, self.K, progress)
        self.context.SetTimeStateAndParametersFrom(self.template)
        for welds in self.welds:
            welds.reset()
        self._applied = [[NO_TARGET] * self.n for _ in range(self.K)]
        self._free[:] = False
        slots: list[_Slot | None] = [self._load(s, stream.next_task(s)) for s in range(self.K)]
        self.simulator.Initialize()
        j = 0
        while any(slot is not None for slot in slots):
            deciding = [s for s, slot in enumerate(slots) if slot is not None]
            decided = {}
            while deciding:
                n = self.n
                before_all = self.fleet.read_state(self.fleet_context)["gripper"].copy()
                self.fleet.set_deciding(self.fleet_context, deciding)
                update_together([self.fleet], self.context)
                state = self.fleet.read_state(self.fleet_context)
                refilled = []
                for s in deciding:
                    slot = slots[s]
                    before = before_all[s * n:(s + 1) * n]
                    status = self._after_decision(slot, state, before)
                    if status is None:
                        decided[s] = before
                        continue
                    failure = status.partition(": ")[2]
                    stream.finish(s, self._finish(slot, "diverged" if failure else "ok", failure))
                    slots[s] = self._load(s, stream.next_task(s))
                    if slots[s] is not None:
                        refilled.append(s)
                deciding = refilled
            if not decided:
                break
            state = self.fleet.read_state(self.fleet_context)
            for s, before in decided.items():
                self._apply(slots[s], state, before)
            try:
                self.simulator.AdvanceTo((j + 1) * self._steps_per_control * self.scenario.time_step)
            except RuntimeError as error:
                return self._after_solver_failure(stream, slots, str(error))
            j += 1
            self.cycles_run += len(decided)
        return stream.outcomes

    def _after_solver_failure(self, stream: TaskStream, slots: list, message: str) -> list[ArenaOutcome]:
        """The solver failed: the sole trial in flight ends "diverged"; with several, each is
        rerun alone to find which."""
        s = stream.sole_trial()
        if s is None:
            return stream.rerun_alone(self.run)
        slot = slots[s]
        failure = f"solver failed at t={slot.times[-1]:.2f} s: {message}"
        grippers = self.fleet.read_state(self.fleet_context)["gripper"][s * self.n:(s + 1) * self.n]
        stream.finish(s, self._finish(slot, "diverged", failure, grippers))
        return stream.outcomes
