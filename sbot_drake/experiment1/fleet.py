"""The fleet controller of Experiment 1's batched engine: one LeafSystem deciding, at each
control instant, for every s-bot of every scene what the per-s-bot cluster decides with
ten systems per robot: sensors, the modular controller (Algorithms I and II), gripper and
turret.

Per scene s and control instant t_k (its own trial clock, k = the scene's step), one
forced unrestricted update (triggered by the engine through forced.update_together, as the
trial runner triggers the cluster's, for the scenes `set_deciding` names) does, in the
cluster's order:
  1. the scene snapshot from the plant state at t_k and the LED colours of the commands in
     force (scene_snapshot.SceneReader, noise drawn from (trial seed, k));
  2. for the robots that need them, once per scene, the camera (kernels/vision.camera),
     the A.1 feature extraction (kernels/vision.features), the IR ring
     (kernels/vision.proximity), the light barrier, the turret encoder and, per robot
     whose Algorithm II reads them (transport.reads_torques), the motor readings from the
     plant's net actuation (sensors/torque.torque_readings);
  3. per robot `modular_step` (Algorithm I or II on its ModuleState), the commands;
  4. per robot the gripper's decision on the new commands (next_gripper_state; no two
     s-bots grip each other: refuse_mutual_grips) and the turret's mode (free when
     commanded free).
The weld, lock and collision-filter changes the new gripper and turret states ask for are
context data that only code outside the diagram may change: the engine copies them.

State (robot index r = s N + i first): "commands" (R x 7, the output port, through a C++
demultiplexer into each s-bot's C++ drive, actuators/drive.py), "module" (R x STATE_SIZE),
"gripper" (R x 2 [status, target]), "free" (R), "steps" (S). Numeric parameters:
"weights" (S x 15: each scene's perceptron) and "trials" (S x 3: noise seed, noise on,
deciding at the next forced update).

The same functions as the cluster's systems compute every number, in the same order, so a
trial gives the same record here as in `trial.TrialRunner` (tested, bit for bit).
"""
from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from sbot_drake import params
from sbot_drake.actuators.gripper import idle_grippers, light_barrier, next_gripper_state, refuse_mutual_grips
from sbot_drake.controllers.assembly import NUM_WEIGHTS, STATE_SIZE, Mode, ModuleState, Percepts
from sbot_drake.controllers.base import make_commands
from sbot_drake.controllers.modular import action_commands, modular_step
from sbot_drake.controllers.transport import reads_torques
from sbot_drake.kernels import vision
from sbot_drake.scene import Colour, TemperatureZone
from sbot_drake.scene_snapshot import SceneReader
from sbot_drake.sensors.camera import Detection, detection_arrays
from sbot_drake.sensors.proximity import proximity_all
from sbot_drake.sensors.torque import torque_readings, turret_angle
from sbot_drake.signals import NO_TARGET, NUM_COMMANDS, Command, GripperStatus

SEED, NOISE_ON, DECIDING = 0, 1, 2  # columns of the "trials" parameter
_COLOURS = {int(colour): colour for colour in Colour}


class ModularFleet(LeafSystem):
    """`fleet/modular`: inputs "scene{s}_state" (plant state) and "scene{s}_sbot{i}_actuation"
    (net actuation of each s-bot); output "commands"; see the module docstring.

    `weights` (15,): every scene's default perceptron; `start_rule`, `disabled` (robot
    indices): as the scenario's modular controllers."""

    def __init__(self, worlds, weights, start_rule: str, disabled=()):
        super().__init__()
        self.worlds = worlds
        self.scenes, self.n = len(worlds), worlds[0].num_robots
        S, n = self.scenes, self.n
        R = self.robots = S * n
        self.start_rule = start_rule
        self.servo_drive = worlds[0].servo_drive
        self.readers = [SceneReader(world) for world in worlds]
        arena = worlds[0].arena
        self._zones = tuple(TemperatureZone(z.x_min, z.x_max, z.y_min, z.y_max, int(z.temperature)) for z in arena.zones)
        self.disabled = np.zeros(n, dtype=bool)
        self.disabled[list(disabled)] = True
        self._initial_module = np.array([ModuleState(mode=Mode.DISABLED if d else Mode.ASSEMBLY).to_vector()
                                         for d in self.disabled])
        self._initial_commands = make_commands(led=Colour.BLUE)
        nx = worlds[0].plant.num_multibody_states()
        self._states = [self.DeclareVectorInputPort(f"scene{s}_state", nx) for s in range(S)]
        self._actuation = [[self.DeclareVectorInputPort(f"scene{s}_{robot.name}_actuation",
                                                        world.plant.num_actuators(robot.instance))
                            for robot in world.robots] for s, world in enumerate(worlds)]
        weights = np.asarray(weights, dtype=float).reshape(-1)
        if weights.size != NUM_WEIGHTS:
            raise ValueError(f"the assembly perceptron needs {NUM_WEIGHTS} weights, not {weights.size}")
        self.weights = self.DeclareNumericParameter(BasicVector(np.tile(weights, S)))
        self.trials = self.DeclareNumericParameter(BasicVector(np.zeros(3 * S)))
        self.commands = self.DeclareDiscreteState(BasicVector(np.tile(self._initial_commands, R)))
        self.module = self.DeclareDiscreteState(BasicVector(np.tile(self._initial_module.reshape(-1), S)))
        self.gripper = self.DeclareDiscreteState(BasicVector(np.tile([float(GripperStatus.OPEN), float(NO_TARGET)], R)))
        self.free = self.DeclareDiscreteState(R)
        self.steps = self.DeclareDiscreteState(S)
        self.DeclareStateOutputPort("commands", self.commands)
        self.DeclareForcedUnrestrictedUpdateEvent(self._Decide)

    # --- per-scene context data, set by the engine -------------------------------------
    def set_scene(self, context, s: int, weights, seed: int, noise_on: bool) -> None:
        """Start a trial in scene s (this system's `context`): its perceptron weights (15)
        and noise; modules, grippers, turrets and commands as a fresh cluster's, step 0."""
        n = self.n
        _set(context.get_mutable_numeric_parameter(self.weights), slice(s * NUM_WEIGHTS, (s + 1) * NUM_WEIGHTS), weights)
        _set(context.get_mutable_numeric_parameter(self.trials), slice(3 * s, 3 * s + 2), [float(seed), float(noise_on)])
        state = context.get_mutable_discrete_state()
        _set(state.get_mutable_vector(self.commands), slice(s * n * NUM_COMMANDS, (s + 1) * n * NUM_COMMANDS),
             np.tile(self._initial_commands, n))
        _set(state.get_mutable_vector(self.module), slice(s * n * STATE_SIZE, (s + 1) * n * STATE_SIZE),
             self._initial_module.reshape(-1))
        _set(state.get_mutable_vector(self.gripper), slice(2 * s * n, 2 * (s + 1) * n),
             np.tile([float(GripperStatus.OPEN), float(NO_TARGET)], n))
        _set(state.get_mutable_vector(self.free), slice(s * n, (s + 1) * n), 0.0)
        _set(state.get_mutable_vector(self.steps), slice(s, s + 1), 0.0)

    def set_deciding(self, context, scenes) -> None:
        """The scenes the next forced update decides for (the others keep their state)."""
        trials = context.get_numeric_parameter(self.trials).value().reshape(self.scenes, 3).copy()
        trials[:, DECIDING] = 0.0
        trials[list(scenes), DECIDING] = 1.0
        context.get_mutable_numeric_parameter(self.trials).SetFromVector(trials.reshape(-1))

    def read_state(self, context) -> dict:
        """commands (R, 7), module (R, STATE_SIZE), gripper (R, 2), free (R,) bool, steps (S,) int."""
        state = context.get_discrete_state()
        return dict(commands=state.get_vector(self.commands).value().reshape(-1, NUM_COMMANDS),
                    module=state.get_vector(self.module).value().reshape(-1, STATE_SIZE),
                    gripper=state.get_vector(self.gripper).value().reshape(-1, 2),
                    free=state.get_vector(self.free).value() > 0.5,
                    steps=state.get_vector(self.steps).value().astype(np.int64))

    def scene(self, context, s: int, commands: np.ndarray, step: int):
        """Scene s's snapshot at its control step `step` with the robots' `commands` (n, 7)."""
        trials = context.get_numeric_parameter(self.trials).value()
        q = self._states[s].Eval(context)
        return self.readers[s].scene(q, commands, step * params.CONTROL_PERIOD, int(trials[3 * s + SEED]),
                                     bool(trials[3 * s + NOISE_ON]), self._zones)

    # --- the decision ------------------------------------------------------------------
    def _Decide(self, context, state):
        n = self.n
        old = self.read_state(context)
        commands, module = old["commands"].copy(), old["module"].copy()
        gripper, free, steps = old["gripper"].copy(), old["free"].astype(float), old["steps"].astype(float)
        trials = context.get_numeric_parameter(self.trials).value().reshape(self.scenes, 3)
        weights = context.get_numeric_parameter(self.weights).value().reshape(self.scenes, NUM_WEIGHTS)
        for s in np.flatnonzero(trials[:, DECIDING] > 0.5).tolist():
            rows = slice(s * n, (s + 1) * n)
            step = int(old["steps"][s])
            new_commands, new_module, scene = self._decide_scene(context, s, step, old["commands"][rows],
                                                                 old["module"][rows], old["gripper"][rows], weights[s])
            commands[rows], module[rows] = new_commands, new_module
            # The grippers and turrets decide on the new commands, in the same scene: the
            # light barrier reads only the geometry, not the LED colours that changed.
            idle = idle_grippers(old["gripper"][rows], new_commands)
            for i in np.flatnonzero(~idle).tolist():
                status, target = old["gripper"][s * n + i]
                close = new_commands[i, Command.GRIPPER_CLOSE] > 0.5
                gripper[s * n + i] = next_gripper_state(GripperStatus(int(status)), int(target), close, scene, i)
            refuse_mutual_grips(old["gripper"][rows], gripper[rows], np.flatnonzero(~idle).tolist())
            free[rows] = new_commands[:, Command.TURRET_FREE] > 0.5
            steps[s] = step + 1
        state.get_mutable_discrete_state(self.commands).SetFromVector(commands.reshape(-1))
        state.get_mutable_discrete_state(self.module).SetFromVector(module.reshape(-1))
        state.get_mutable_discrete_state(self.gripper).SetFromVector(gripper.reshape(-1))
        state.get_mutable_discrete_state(self.free).SetFromVector(free)
        state.get_mutable_discrete_state(self.steps).SetFromVector(steps)

    def _decide_scene(self, context, s, step, commands, module, gripper, weights):
        """Algorithms I/II for the n robots of scene s at its step `step`: (commands,
        module, the scene they decided in)."""
        scene = self.scene(context, s, commands, step)
        t = step * params.CONTROL_PERIOD
        states = [ModuleState.from_vector(row) for row in module]
        assembling = [i for i, m in enumerate(states) if m.mode == Mode.ASSEMBLY]
        transporting = [i for i, m in enumerate(states) if m.mode in (Mode.WAITING, Mode.TRANSPORT)]
        features = proximity = None
        camera = None
        if assembling or transporting:
            camera = detection_arrays(scene)
        if assembling:
            ranges, bearings, codes, _, counts = camera
            features = np.zeros((self.n, 2), dtype=np.int64)
            vision.features(ranges, bearings, codes, counts, features)
            proximity = proximity_all(scene)
        new_commands = np.empty_like(commands)
        new_module = np.empty_like(module)
        for i, current in enumerate(states):
            if current.mode == Mode.ASSEMBLY:
                percepts = Percepts(t=t, features=(int(features[i, 0]), int(features[i, 1])), proximity=proximity[i],
                                    gripper_status=GripperStatus(int(gripper[i, 0])),
                                    barrier=light_barrier(scene, i) != NO_TARGET)
            elif current.mode in (Mode.WAITING, Mode.TRANSPORT):
                torques = np.zeros(3)
                if reads_torques(current, self.start_rule):
                    torques = torque_readings(self._actuation[s][i].Eval(context), scene.chassis_yaw[i], self.servo_drive,
                                              scene.noise_for(i, "torques"))
                percepts = Percepts(t=t, detections=_detections(camera, i), torques=torques,
                                    turret_angle=turret_angle(scene, i))
            else:
                percepts = Percepts(t=t)
            action, new = modular_step(weights, percepts, current, self.start_rule)
            new_commands[i] = action_commands(action)
            new_module[i] = new.to_vector()
        return new_commands, new_module, scene


def _detections(camera, i: int) -> tuple[Detection, ...]:
    """Robot i's camera view as the Camera system gives it (Detection tuple, nearest first)."""
    ranges, bearings, codes, indices, counts = camera
    k = int(counts[i])
    return tuple(Detection(r, b, _COLOURS[c], j) for r, b, c, j in zip(
        ranges[i, :k].tolist(), bearings[i, :k].tolist(), codes[i, :k].tolist(), indices[i, :k].tolist()))


def _set(vector, where: slice, values) -> None:
    value = vector.get_value().copy()
    value[where] = values
    vector.set_value(value)
