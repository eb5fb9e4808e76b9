"""The batched engine: K independent corridor scenes in one diagram, one fleet system for
all their s-bots, trials streamed through the scenes until a list of trials is done.

Diagram: per scene s its own MultibodyPlant + SceneGraph (`scene{s}/plant`, the corridor,
its walls, its three s-bots, fast profile (or fast-wheels, given as `profile`), sampled
output ports), one `fleet/ctrnn`
(experiment2/fleet.py) computing every robot in one compiled call, and one C++
demultiplexer feeding the fleet's set-points to every s-bot's servos. Because every scene
has its own plant, a trial's result does not depend on which other trials share the batch
or which slot it runs in: it is bit-identical to the same trial run alone (K = 1; tested).

Each control cycle the engine (1) ends the trials that reached their cycle count or
diverged and refills their scenes with the next trials, (2) copies the fleet's weld
requests into the plants (constraint status, jaw pose, collision filters:
actuators/gripper.Welds) and its turret modes into the bearings' locks, and (3) advances
the simulator half a period past the next control instant, so that every call handles
exactly one cycle's events whatever the floating-point rounding of k * 0.1.

A trial that diverges (state not finite, a body faster than params.MAX_SPEED, penetration
deeper than params.max_penetration, checked every cycle for the first two and every 10
cycles and at the end for the last) ends with status "diverged", fitness 0 and the reason;
if the solver fails, the trials in flight are rerun one at a time to find the culprit.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Demultiplexer

from sbot_drake import params
from sbot_drake.actuators.gripper import Welds
from sbot_drake.experiment2 import corridor
from sbot_drake.experiment2.fitness import phototaxis, trial_fitness
from sbot_drake.experiment2.fleet import CtrnnFleet, neutral_genotype
from sbot_drake.experiment2.genotype import GRIPPER
from sbot_drake.kernels.gripper import NO_TARGET, largest_swarmbot
from sbot_drake.task_stream import TaskStream
from sbot_drake.world import add_world, place_bodies, prepare_context

PENETRATION_CHECK_CYCLES = 10
# Bumped whenever a change to the engine, the fleet's kernels or the s-bot model changes
# trial results: a run's checkpoints were made with one version and resume only with it.
#   1: first version (runs of 2026-12).
#   2: the turret motor re-aligns the short way after a release (kernels/turret.py); version 1
#      unwound every turn the turret had made while free (15 of the 100 fresh trials of
#      GA run 1's generation-184 network differ; Fig. 15's releases diverged).
ENGINE_VERSION = 2
# Known changes that would alter results, left for the next version (each restarts every
# run, so they wait to be made together):
#   - when two s-bots close on each other at the same instant, the lower-indexed one keeps
#     its connection (experiment2/fleet.py's "no mutual grip", as in actuators/gripper.
#     refuse_mutual_grips): a bias by index, where a fair rule would draw from the seed;
#   - the planar drive resists a sideways slip no more than a forward one, where treels hold
#     by Coulomb friction: the transfer gap to `3d` (docs/CHOICES.md, "How the planar model
#     drives"; docs/EXPERIMENT2_NOTES.md, sections 7 and 8). The `fast-wheels` profile holds
#     sideways as 3d does at fast's step, and this engine runs it (BatchedCorridor's
#     `profile`), at about 1.4x fast's CPU time per trial; `evolve-ctrnn --profile
#     fast-wheels` evolves in it (a line of runs of its own; fast's runs keep their meaning).


@dataclass(frozen=True)
class TrialTask:
    """One trial: the network (225 parameters), the seed (placement, x_Gamma, noise),
    cycles to run, temperature areas [(x_from, x_to, T)] (None: the seed's corridor: high,
    then low from x_Gamma), whether to keep a per-cycle trace, a label for the caller, and
    optionally fixed start poses (tests, post-evaluations)."""

    genotype: np.ndarray
    seed: int
    cycles: int = corridor.CYCLES
    zones: tuple | None = None
    record: bool = False
    label: object = None
    poses: np.ndarray | None = None  # (N, 3) start poses [x, y, yaw] (m, rad) instead of the seed's


@dataclass
class TrialOutcome:
    """The result of one trial: Eq. 4's fitness and its factors, positions along the
    corridor (m), status ('ok' or 'diverged') and, if asked, a trace per cycle k = 0..C:
    x, y (m), yaw (chassis heading, rad, unwrapped), turret (turret angle on the chassis,
    rad) and e at cycle k; grips (gripped robot or -1) and free (turret) in force
    during the cycle before; speaker, gripper_on (the gripper neuron's rate above 0.5: it
    tries to connect), wheels (left, right commanded speeds, rad/s), inputs (N1..N10) and
    rates (firing rates) decided at cycle k; gamma the temperature at cycle k."""

    seed: int
    label: object
    fitness: float
    d: np.ndarray
    e: np.ndarray
    c: int
    x_i: np.ndarray
    x_f: np.ndarray
    x_gamma: float
    status: str = "ok"
    failure: str = ""
    trace: dict = field(default_factory=dict)

    def summary(self) -> dict:
        return {"seed": self.seed, "fitness": self.fitness, "d": self.d.tolist(), "e": self.e.tolist(), "c": self.c,
                "x_i": self.x_i.tolist(), "x_f": self.x_f.tolist(), "x_gamma": self.x_gamma, "status": self.status,
                "failure": self.failure}


class _Slot:
    """What one scene is running: its task, setup and trace."""

    def __init__(self, index: int, task: TrialTask, setup: corridor.TrialSetup):
        self.index, self.task, self.setup = index, task, setup
        self.trace = {key: [] for key in ("x", "y", "yaw", "turret", "e", "grips", "free", "speaker", "gripper_on", "wheels",
                                           "gamma", "inputs", "rates")} if task.record else None


class BatchedCorridor:
    """K corridor scenes in one diagram (module docstring); `run(tasks)` -> outcomes in order.
    `profile`: fast (the evolution's, the default) or fast-wheels (its s-bots on wheels)."""

    def __init__(self, scenes: int = 16, robots: int = corridor.ROBOTS, profile: str = corridor.PROFILE):
        if scenes < 1:
            raise ValueError(f"scenes must be >= 1, not {scenes}")
        if profile not in corridor.EVOLUTION_PROFILES:
            raise ValueError(f"profile {profile!r}: the batched engine runs {', '.join(corridor.EVOLUTION_PROFILES)}")
        self.K, self.n = scenes, robots
        scenario = corridor.corridor_scenario(profile, robots=robots)
        builder = DiagramBuilder()
        self.worlds = []
        for s in range(scenes):
            world = add_world(builder, scenario, sampled_outputs=True)
            world.plant.set_name(f"scene{s}/plant")
            world.scene_graph.set_name(f"scene{s}/scene_graph")
            self.worlds.append(world)
        self.fleet = builder.AddSystem(CtrnnFleet(self.worlds, robots))
        self.fleet.set_name("fleet/ctrnn")
        for s, world in enumerate(self.worlds):
            plant = world.plant
            builder.Connect(plant.get_state_output_port(), self.fleet.GetInputPort(f"scene{s}_state"))
            builder.Connect(plant.get_reaction_forces_output_port(), self.fleet.GetInputPort(f"scene{s}_reaction_forces"))
        width = self.fleet.desired_size
        demux = builder.AddSystem(Demultiplexer(scenes * robots * width, width))
        demux.set_name("fleet/setpoints")
        builder.Connect(self.fleet.GetOutputPort("desired_state"), demux.get_input_port(0))
        for s, world in enumerate(self.worlds):
            for i, robot in enumerate(world.robots):
                builder.Connect(demux.get_output_port(s * robots + i), world.plant.get_desired_state_input_port(robot.instance))
        self.diagram = builder.Build()
        self.diagram.set_name(f"batched_corridor_{scenes}")
        self.context = self.diagram.CreateDefaultContext()
        self._idle = corridor.draw_trial(0, robots)
        for world in self.worlds:
            prepare_context(world, self.context)
            place_bodies(world, self.context, self._idle.poses)
        self.template = self.context.Clone()
        self._plant_templates = [w.plant.GetMyContextFromRoot(self.template) for w in self.worlds]
        self.fleet_context = self.fleet.GetMyMutableContextFromRoot(self.context)
        self.simulator = Simulator(self.diagram, self.context)
        self.welds = [Welds(world) for world in self.worlds]
        self._applied = np.full(scenes * robots, NO_TARGET, dtype=np.int64)
        self._free = np.zeros(scenes * robots, dtype=bool)
        self.cycles_run = 0  # scene-cycles simulated (for throughput figures)

    # --- scenes ------------------------------------------------------------------------
    def _release_all(self, s: int) -> None:
        n = self.n
        for i in range(n):
            r = s * n + i
            if self._applied[r] != NO_TARGET:
                self.welds[s].release(self.context, i, int(self._applied[r]) - s * n)
                self._applied[r] = NO_TARGET

    def _load(self, s: int, task: TrialTask | None) -> _Slot | None:
        """Reset scene s and start `task` in it (None: park it, idle)."""
        self._release_all(s)
        world = self.worlds[s]
        plant_context = world.plant.GetMyMutableContextFromRoot(self.context)
        plant_context.SetStateAndParametersFrom(self._plant_templates[s])
        self._free[s * self.n:(s + 1) * self.n] = False
        if task is None:
            place_bodies(world, self.context, self._idle.poses)
            self.fleet.set_scene(self.fleet_context, s, neutral_genotype(), 0, False, ())
            return None
        setup = corridor.draw_trial(task.seed, self.n)
        if task.poses is not None:
            setup = corridor.TrialSetup(setup.seed, np.asarray(task.poses, dtype=float).reshape(self.n, 3), setup.x_gamma)
        place_bodies(world, self.context, setup.poses)
        areas = setup.zones() if task.zones is None else task.zones
        zones = [(a, b, -1.0, params.CORRIDOR_WIDTH + 1.0, t) for a, b, t in areas]
        genotype = np.asarray(task.genotype, dtype=float)
        if genotype.shape != (len(neutral_genotype()),):
            raise ValueError(f"a trial's network needs {len(neutral_genotype())} parameters, not {genotype.size}")
        self.fleet.set_scene(self.fleet_context, s, genotype, task.seed, True, zones)
        return _Slot(s, task, setup)

    def _apply(self, cycle, active: list) -> None:
        """Welds and turret modes of the active scenes as the fleet requests them (robots in
        scene-major order, each robot's release before its new connection)."""
        n = self.n
        rows = np.zeros(self.K * n, dtype=bool)
        for slot in active:
            rows[slot.index * n:(slot.index + 1) * n] = True
        requested = cycle.grips_next
        for r in np.flatnonzero(rows & (requested != self._applied)).tolist():
            s, i = divmod(r, n)
            if self._applied[r] != NO_TARGET:
                self.welds[s].release(self.context, i, int(self._applied[r]) - s * n)
            if requested[r] != NO_TARGET:
                self.welds[s].connect(self.context, i, int(requested[r]) - s * n)
            self._applied[r] = requested[r]
        for r in np.flatnonzero(rows & (cycle.free != self._free)).tolist():
            s, i = divmod(r, n)
            plant_context = self.worlds[s].plant.GetMyMutableContextFromRoot(self.context)
            joint = self.worlds[s].robots[i].turret_release
            joint.Unlock(plant_context) if cycle.free[r] else joint.Lock(plant_context)
            self._free[r] = cycle.free[r]

    def _unsound_robots(self, cycle) -> np.ndarray | None:
        """(R,) why each robot's state is unsound ('' if sound): not finite, or too fast;
        None when every robot is sound (the usual case, checked without building strings)."""
        finite = np.isfinite(cycle.pose).all(axis=1) & np.isfinite(cycle.velocity_xy).all(axis=1)
        speed = np.hypot(cycle.velocity_xy[:, 0], cycle.velocity_xy[:, 1])
        fast = finite & (speed > params.MAX_SPEED)
        if finite.all() and not fast.any():
            return None
        reasons = np.full(len(speed), "", dtype=object)
        for r in np.flatnonzero(fast):
            reasons[r] = f"sbot{r % self.n} moves at {speed[r]:.2f} m/s > {params.MAX_SPEED} m/s"
        reasons[~finite] = "state is not finite"
        return reasons

    def _divergence(self, slot: _Slot, unsound, step: int, final: bool) -> str:
        n, s = self.n, slot.index
        bad = [] if unsound is None else [reason for reason in unsound[s * n:(s + 1) * n] if reason]
        if bad:
            return f"{bad[0]} at cycle {step}"
        if final or step % PENETRATION_CHECK_CYCLES == 0:
            plant = self.worlds[s].plant
            query = plant.get_geometry_query_input_port().Eval(plant.GetMyContextFromRoot(self.context))
            depths = [pair.depth for pair in query.ComputePointPairPenetration()]
            limit = params.max_penetration(plant.time_step())
            if depths and max(depths) > limit:
                return f"penetration {max(depths) * 1000:.1f} mm > {limit * 1000:.0f} mm at cycle {step}"
        return ""

    def _finish(self, slot: _Slot, cycle, failure: str) -> TrialOutcome:
        n, s = self.n, slot.index
        rows = slice(s * n, (s + 1) * n)
        state = self.fleet.read_state(self.fleet_context)
        x_i = slot.setup.poses[:, 0].copy()
        x_f = cycle.pose[rows, 0].copy()
        e = state["e"][rows].copy()
        d = phototaxis(x_i, x_f, slot.setup.x_gamma, corridor.X_M)
        c = int(largest_swarmbot(self._applied, s * n, n))
        fitness = 0.0 if failure else trial_fitness(d, e, c)
        trace = {}
        if slot.trace is not None:
            trace = {key: np.array(values) for key, values in slot.trace.items()}
        return TrialOutcome(slot.task.seed, slot.task.label, fitness, d, e, c, x_i, x_f, slot.setup.x_gamma,
                            "diverged" if failure else "ok", failure, trace)

    def _record(self, slot: _Slot, cycle, state) -> None:
        n, s = self.n, slot.index
        rows = slice(s * n, (s + 1) * n)
        trace = slot.trace
        trace["x"].append(cycle.pose[rows, 0].copy())
        trace["y"].append(cycle.pose[rows, 1].copy())
        trace["yaw"].append(cycle.pose[rows, 2].copy())
        trace["turret"].append(cycle.pose[rows, 3] + cycle.pose[rows, 4])
        trace["e"].append(state["e"][rows].copy())
        applied = self._applied[rows]
        trace["grips"].append(np.where(applied == NO_TARGET, NO_TARGET, applied - s * n))
        trace["free"].append(self._free[rows].copy())
        trace["speaker"].append(cycle.speaker_next[rows].copy())
        trace["gripper_on"].append(cycle.rates[rows, GRIPPER] > 0.5)
        trace["wheels"].append(cycle.wheels[rows].copy())
        trace["gamma"].append(cycle.gamma[rows].copy())
        trace["inputs"].append(cycle.inputs[rows].copy())
        trace["rates"].append(cycle.rates[rows].copy())

    # --- running -----------------------------------------------------------------------
    def run(self, tasks: list[TrialTask], progress=None) -> list[TrialOutcome]:
        """Run every task; outcomes in task order. `progress(done, total)` after each trial."""
        stream = TaskStream(tasks, self.K, progress)
        self.context.SetTimeStateAndParametersFrom(self.template)
        for welds in self.welds:
            welds.reset()
        self._applied[:] = NO_TARGET
        self._free[:] = False
        slots: list[_Slot | None] = [self._load(s, stream.next_task(s)) for s in range(self.K)]
        self.simulator.Initialize()
        period = params.CONTROL_PERIOD
        j = 0
        while any(slot is not None for slot in slots):
            cycle = self.fleet.cycle(self.fleet_context)
            state = self.fleet.read_state(self.fleet_context)  # once per cycle, and again after refills (below)
            pending = range(self.K)
            while pending:
                # A scene refilled at this instant starts its trial here: its cycle 0 is
                # checked and recorded like any first trial's (then its own cycle is read).
                refilled = []
                unsound = self._unsound_robots(cycle)
                for s in pending:
                    slot = slots[s]
                    if slot is None:
                        continue
                    step = int(state["steps"][s])
                    final = step >= slot.task.cycles
                    failure = self._divergence(slot, unsound, step, final)
                    if slot.trace is not None and not failure:
                        self._record(slot, cycle, state)
                    if final or failure:
                        stream.finish(s, self._finish(slot, cycle, failure))
                        slots[s] = self._load(s, stream.next_task(s))
                        refilled.append(s)
                if refilled:
                    cycle = self.fleet.cycle(self.fleet_context)
                    state = self.fleet.read_state(self.fleet_context)
                pending = refilled
            active = [slot for slot in slots if slot is not None]
            if not active:
                break
            self._apply(cycle, active)
            try:
                self.simulator.AdvanceTo((j + 0.5) * period)
            except RuntimeError as error:
                return self._after_solver_failure(stream, str(error))
            j += 1
            self.cycles_run += len(active)
        return stream.outcomes

    def _after_solver_failure(self, stream: TaskStream, message: str) -> list[TrialOutcome]:
        """The solver failed: the sole trial in flight ends "diverged" (fitness 0); with
        several, each is rerun alone to find which."""
        s = stream.sole_trial()
        if s is None:
            return stream.rerun_alone(self.run)
        task = stream.task_of(s)
        setup = corridor.draw_trial(task.seed, self.n)
        nan = np.full(self.n, math.nan)
        stream.finish(s, TrialOutcome(task.seed, task.label, 0.0, nan, nan, 0, setup.poses[:, 0], nan, setup.x_gamma,
                                      "diverged", f"solver failed: {message.splitlines()[0] if message else ''}"))
        return stream.outcomes
