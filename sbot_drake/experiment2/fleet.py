"""The fleet controller of the batched engine: one LeafSystem computing, in one compiled
call, the sensors, CTRNN, gripper decisions, strength and drive set-points of every s-bot
of every scene.

Per control cycle k (at t_k, in one periodic unrestricted update that Drake handles at the
same instant as every plant's step, both reading the state at t_k):
  1. sensors from the plant states at t_k and the turret joints' reaction forces of the
     step that ended at t_k (sampled ports: no second solve), noise from (seed, k);
  2. CTRNN step y_k -> y_{k+1} (kernels/ctrnn.py), firing rates of the motor neurons;
  3. gripper: N14 > 0.5 connects to a ring in the acceptance zone (none: it stays open and
     ready), N14 <= 0.5 opens, releasing its connection;
  4. strength e_k -> e_{k+1} (Eq. 1-3) from Gamma_k, assembled at t_k and the loudspeaker;
  5. wheels N11, N12 -> [-6.5, 6.5] rad/s, zero while e_k <= epsilon; the turret motor holds
     the turret aligned unless the s-bot is connected (it grips or is gripped), then it is
     free; the drive's set-points for the plant's velocity servos (actuators/drive.py), or,
     in fast-wheels, for the wheels' motors.
The "cycle" output port holds the whole result (a `Cycle`); "desired_state" (R x 8; x 6 on
wheels) feeds,
through one C++ demultiplexer, every s-bot's servos (one Python port for all robots). The unrestricted update stores y, e, grips, loudspeakers and the cycle
counters from the same (cached) `Cycle`, and the engine copies the weld requests (grips)
into constraint status and turret locks between steps, the part Drake wants outside.

Per-scene numeric parameters: "genotypes" (S x 225, kernels/ctrnn.py's layout), "trials"
(S x 2: noise seed, noise on), "zones" (S x Z x 5: [x_min, x_max, y_min, y_max, T]).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.systems.framework import BasicVector, LeafSystem

from sbot_drake import params
from sbot_drake.experiment2.fitness import INITIAL_STRENGTH, STRENGTH_EPSILON, strength_kernel
from sbot_drake.experiment2.genotype import GRIPPER, LEFT_WHEEL, NUM_INPUTS, RIGHT_WHEEL, SPEAKER
from sbot_drake.kernels import kernel
from sbot_drake.kernels.ctrnn import NEURONS, NUM_PARAMETERS, ctrnn_step_rows, firing_rates, neutral_parameters
from sbot_drake.kernels.gripper import NO_TARGET, connected, grasp_target
from sbot_drake.kernels.noise import fill_draws
from sbot_drake.kernels.sensors import light_front_back, sound, temperature, traction4
from sbot_drake.kernels.turret import motor_setpoint
from sbot_drake.scene import NOISE_SLICES, NOISE_WIDTH

SERVO_DESIRED = 8  # desired-state size of one s-bot on base servos: q_d, v_d of (turret, x, y, yaw)
WHEELS_DESIRED = 6  # ... on wheels (fast-wheels): q_d, v_d of (turret, left wheel, right wheel)
MAX_ZONES = 4  # temperature zones per scene (Fig. 14 needs 3 boundaries)
_LIMIT = params.WHEEL_SPEED_LIMIT
_R, _TRACK = params.WHEEL_RADIUS, params.AXLE_TRACK
_MISALIGNMENT = params.GRIPPER_MAX_MISALIGNMENT
_LIGHT, _SOUND, _TEMP, _TRACTION = (NOISE_SLICES[c] for c in ("light", "sound", "temperature", "traction"))


def neutral_genotype() -> np.ndarray:
    """Parameters of a network that stands still: idle scenes (kernels/ctrnn.neutral_parameters)."""
    return neutral_parameters()


@kernel
def chassis_traction(joint_force, pose, out):
    """out (R, 2): the traction force on each chassis (N, chassis frame), from the turret
    joint's reaction force on turret_base (joint_force (R, 3), N, joint frame) turned by the
    motor angle pose[:, 3] (rad) and negated (the chassis is pulled the other way)."""
    for r in range(joint_force.shape[0]):
        c, s = math.cos(pose[r, 3]), math.sin(pose[r, 3])
        fx, fy = joint_force[r, 0], joint_force[r, 1]
        out[r, 0] = -(c * fx - s * fy)
        out[r, 1] = -(s * fx + c * fy)


@kernel
def fleet_kernel(pose, force, y, e, grips, speaker, steps, genotypes, seeds, noise_on, zones, light_xy, light_intensity,
                 n, dt, servo_drive, noise, inputs, y_next, rates, e_next, grips_next, speaker_next, wheels, free, desired,
                 gamma):
    """One cycle for R = S n robots (module docstring). In: pose (R, 5) [x, y, chassis yaw,
    turret motor angle, free bearing angle] (m, rad); force (R, 2) the turret's pull on the
    chassis (N, chassis frame); y (R, 14); e (R,); grips (R,) int (gripped robot, global
    index, or -1); speaker (R,) bool (on during the last cycle); steps (S,) int cycle
    index; genotypes (S, 225); seeds (S,) uint64; noise_on (S,) bool; zones (S, Z, 5);
    light_xy (S, L, 2), light_intensity (S, L); servo_drive: desired (R, 8) holds the base
    servos' set-points (fast), else (R, 6) the wheels' (fast-wheels). Out: everything after
    `dt`."""
    R = pose.shape[0]
    S = steps.shape[0]
    first = np.zeros(S, dtype=np.int64)
    fill_draws(seeds, steps.astype(np.uint64), n, first, noise)
    for r in range(R):
        if not noise_on[r // n]:
            noise[r, :] = 0.0
    xy = pose[:, 0:2]
    chassis = pose[:, 2]
    turret = pose[:, 2] + pose[:, 3] + pose[:, 4]
    traction4(force, noise[:, _TRACTION.start:_TRACTION.stop], inputs[:, 0:4])
    sound(xy, chassis, speaker, n, noise[:, _SOUND.start:_SOUND.stop], inputs[:, 4:7])
    light_front_back(xy, chassis, turret, light_xy, light_intensity, n, noise[:, _LIGHT.start:_LIGHT.stop], inputs[:, 7:9])
    default = np.ones(S)
    temperature(xy, zones, default, n, noise[:, _TEMP.start], gamma, inputs[:, 9])
    stimulus = np.zeros((R, y.shape[1]))
    stimulus[:, 0:inputs.shape[1]] = inputs
    rows = np.empty(R, dtype=np.int64)
    for r in range(R):
        rows[r] = r // n
    ctrnn_step_rows(y, stimulus, genotypes, rows, dt, y_next)
    firing_rates(y_next, genotypes, rows, rates)
    grips_next[:] = grips
    for r in range(R):
        s0 = (r // n) * n
        if rates[r, GRIPPER] > 0.5:
            if grips_next[r] == NO_TARGET:
                target = grasp_target(xy, turret, r, s0, n, _MISALIGNMENT)
                if target != NO_TARGET and grips_next[target] != r:  # no mutual grip
                    grips_next[r] = target
        else:
            grips_next[r] = NO_TARGET
    for r in range(R):
        s0 = (r // n) * n
        speaker_next[r] = rates[r, SPEAKER] > 0.5
        assembled = connected(grips, r, s0, n)
        e_next[r] = strength_kernel(e[r], gamma[r], assembled, speaker_next[r])
        free[r] = connected(grips_next, r, s0, n)
        if e[r] > STRENGTH_EPSILON:
            left = (2.0 * rates[r, LEFT_WHEEL] - 1.0) * _LIMIT
            right = (2.0 * rates[r, RIGHT_WHEEL] - 1.0) * _LIMIT
        else:
            left = right = 0.0
        wheels[r, 0] = left
        wheels[r, 1] = right
        speed = _R * (left + right) / 2
        omega = _R * (right - left) / _TRACK
        # turret motor: hold where it is when free, else aligned, the short way (kernels/turret.py)
        desired[r, 0] = pose[r, 3] if free[r] else motor_setpoint(0.0, pose[r, 3], pose[r, 4])
        if servo_drive:  # q_d, v_d of (turret, x, y, yaw)
            desired[r, 1] = desired[r, 2] = desired[r, 3] = desired[r, 4] = 0.0
            desired[r, 5] = speed * math.cos(chassis[r])
            desired[r, 6] = speed * math.sin(chassis[r])
            desired[r, 7] = omega
        else:  # q_d, v_d of (turret, left wheel, right wheel)
            desired[r, 1] = desired[r, 2] = desired[r, 3] = 0.0
            desired[r, 4] = left
            desired[r, 5] = right


@dataclass
class Cycle:
    """The fleet's result for one cycle (arrays over all robots, robot index first)."""

    inputs: np.ndarray  # (R, 10) N1..N10
    y_next: np.ndarray  # (R, 14)
    rates: np.ndarray  # (R, 14) firing rates after the step
    e_next: np.ndarray  # (R,)
    grips_next: np.ndarray  # (R,) int: gripped robot (global index) or -1
    speaker_next: np.ndarray  # (R,) bool
    wheels: np.ndarray  # (R, 2) rad/s
    free: np.ndarray  # (R,) bool: turret free
    desired: np.ndarray  # (R, 8) base servos' set-points, or (R, 6) the wheels' (CtrnnFleet.desired_size)
    gamma: np.ndarray  # (R,) noise-free temperature
    pose: np.ndarray  # (R, 5) as read
    velocity_xy: np.ndarray  # (R, 2) m/s


class CtrnnFleet(LeafSystem):
    """`fleet/ctrnn`: inputs "scene{s}_state" and "scene{s}_reaction_forces" of every scene's
    plant; outputs "cycle" (a Cycle) and "desired_state"; see the module docstring."""

    def __init__(self, worlds, robots_per_scene: int):
        super().__init__()
        self.scenes = len(worlds)
        self.n = robots_per_scene
        R = self.scenes * self.n
        self.robots = R
        world = worlds[0]
        if not world.planar:
            raise ValueError(f"the fleet needs s-bots on planar bases, not the {world.scenario.profile} profile's")
        self.servo_drive = world.servo_drive
        self.desired_size = SERVO_DESIRED if self.servo_drive else WHEELS_DESIRED  # per s-bot
        plant = world.plant
        nq = plant.num_positions()
        # Where each robot's coordinates sit in its plant's state vector [q; v] (the same
        # in every scene: the plants are built alike).
        self._pose_index = np.array([[r.base_joints[0].position_start(), r.base_joints[1].position_start(),
                                      r.base_joints[2].position_start(), r.turret_joint.position_start(),
                                      r.turret_release.position_start()] for r in world.robots], dtype=np.int64)
        self._velocity_index = np.array([[nq + r.base_joints[0].velocity_start(), nq + r.base_joints[1].velocity_start()]
                                         for r in world.robots], dtype=np.int64)
        self._turret_joints = [int(r.turret_joint.index()) for r in world.robots]
        lights = world.arena.lights
        self._light_xy = np.array([[[l.x, l.y] for l in lights]] * self.scenes, dtype=float).reshape(self.scenes, len(lights), 2)
        self._light_intensity = np.array([[l.intensity for l in lights]] * self.scenes, dtype=float).reshape(self.scenes, len(lights))
        nx = plant.num_multibody_states()
        self._states = [self.DeclareVectorInputPort(f"scene{s}_state", nx) for s in range(self.scenes)]
        self._forces = [self.DeclareAbstractInputPort(f"scene{s}_reaction_forces", AbstractValue.Make([SpatialForce()]))
                        for s in range(self.scenes)]
        self.genotypes = self.DeclareNumericParameter(BasicVector(np.tile(neutral_genotype(), self.scenes)))
        self.trials = self.DeclareNumericParameter(BasicVector(np.zeros(2 * self.scenes)))
        no_zones = np.tile([np.inf, -np.inf, 0.0, 0.0, 0.0], self.scenes * MAX_ZONES)
        self.zones = self.DeclareNumericParameter(BasicVector(no_zones))
        self.y = self.DeclareDiscreteState(R * NEURONS)
        self.e = self.DeclareDiscreteState(BasicVector(np.full(R, INITIAL_STRENGTH)))
        self.grips = self.DeclareDiscreteState(BasicVector(np.full(R, float(NO_TARGET))))
        self.speaker = self.DeclareDiscreteState(R)
        self.steps = self.DeclareDiscreteState(self.scenes)
        # The cycle depends on the inputs, the fleet's state and its parameters, not on time:
        # the engine reads it between control instants and the update reuses it.
        prerequisites = {self.input_port_ticket(port.get_index()) for port in self._states + self._forces}
        prerequisites |= {self.xd_ticket(), self.all_parameters_ticket()}
        self._cycle = self.DeclareAbstractOutputPort("cycle", lambda: AbstractValue.Make(self._empty()), self._CalcCycle,
                                                     prerequisites_of_calc=prerequisites)
        self.DeclareVectorOutputPort("desired_state", R * self.desired_size, self._CalcDesired,
                                     prerequisites_of_calc={self._cycle.cache_entry().ticket()})
        self.DeclarePeriodicUnrestrictedUpdateEvent(params.CONTROL_PERIOD, 0.0, self._Update)

    def _empty(self) -> Cycle:
        R = self.robots
        return Cycle(np.zeros((R, NUM_INPUTS)), np.zeros((R, NEURONS)), np.zeros((R, NEURONS)), np.zeros(R),
                     np.zeros(R, np.int64), np.zeros(R, bool), np.zeros((R, 2)), np.zeros(R, bool),
                     np.zeros((R, self.desired_size)), np.zeros(R), np.zeros((R, 5)), np.zeros((R, 2)))

    # --- per-scene context data, set by the engine -------------------------------------
    def set_scene(self, context, s: int, genotype_flat, seed: int, noise_on: bool, zones) -> None:
        """Start a trial in scene s (this system's `context`): its network parameters,
        noise seed, zones [(x_min, x_max, y_min, y_max, T), ...]; potentials 0, strength 1,
        grippers open, loudspeakers off, cycle 0."""
        n = self.n
        rows = slice(s * n, (s + 1) * n)
        self._set_slice(context.get_mutable_numeric_parameter(self.genotypes), slice(s * NUM_PARAMETERS, (s + 1) * NUM_PARAMETERS), genotype_flat)
        self._set_slice(context.get_mutable_numeric_parameter(self.trials), slice(2 * s, 2 * s + 2), [float(seed), float(noise_on)])
        table = np.tile([np.inf, -np.inf, 0.0, 0.0, 0.0], (MAX_ZONES, 1))
        if len(zones) > MAX_ZONES:
            raise ValueError(f"at most {MAX_ZONES} temperature zones per scene, not {len(zones)}")
        for k, zone in enumerate(zones):
            table[k] = zone
        self._set_slice(context.get_mutable_numeric_parameter(self.zones), slice(s * MAX_ZONES * 5, (s + 1) * MAX_ZONES * 5), table.ravel())
        state = context.get_mutable_discrete_state()
        self._set_slice(state.get_mutable_vector(self.y), slice(s * n * NEURONS, (s + 1) * n * NEURONS), 0.0)
        self._set_slice(state.get_mutable_vector(self.e), rows, INITIAL_STRENGTH)
        self._set_slice(state.get_mutable_vector(self.grips), rows, float(NO_TARGET))
        self._set_slice(state.get_mutable_vector(self.speaker), rows, 0.0)
        self._set_slice(state.get_mutable_vector(self.steps), slice(s, s + 1), 0.0)

    @staticmethod
    def _set_slice(vector, where: slice, values) -> None:
        value = vector.get_value().copy()
        value[where] = values
        vector.set_value(value)

    def read_state(self, context) -> dict:
        """The fleet's state: y (R, 14), e (R,), grips (R,) int, speaker (R,) bool, steps (S,) int."""
        state = context.get_discrete_state()
        return dict(y=state.get_vector(self.y).value().reshape(-1, NEURONS), e=state.get_vector(self.e).value().copy(),
                    grips=state.get_vector(self.grips).value().astype(np.int64),
                    speaker=state.get_vector(self.speaker).value() > 0.5,
                    steps=state.get_vector(self.steps).value().astype(np.int64))

    # --- callbacks ------------------------------------------------------------------
    def _CalcCycle(self, context, output):
        S, n, R = self.scenes, self.n, self.robots
        states = np.array([port.Eval(context) for port in self._states])  # (S, nx)
        pose = states[:, self._pose_index].reshape(R, 5)
        velocity = states[:, self._velocity_index].reshape(R, 2)
        joint_force = np.empty((R, 3))
        for s, port in enumerate(self._forces):
            forces = port.Eval(context)
            for i, joint in enumerate(self._turret_joints):
                joint_force[s * n + i] = forces[joint].translational()  # on turret_base from the chassis, joint frame
        force = np.empty((R, 2))
        chassis_traction(joint_force, pose, force)
        state = self.read_state(context)
        trials = context.get_numeric_parameter(self.trials).value().reshape(S, 2)
        genotypes = context.get_numeric_parameter(self.genotypes).value().reshape(S, NUM_PARAMETERS)
        zones = context.get_numeric_parameter(self.zones).value().reshape(S, MAX_ZONES, 5)
        cycle = self._empty()
        cycle.pose, cycle.velocity_xy = pose, velocity
        noise = np.empty((R, NOISE_WIDTH))
        fleet_kernel(pose, force, np.ascontiguousarray(state["y"]), state["e"], state["grips"], state["speaker"], state["steps"],
                     np.ascontiguousarray(genotypes), trials[:, 0].astype(np.uint64), trials[:, 1] > 0.5, np.ascontiguousarray(zones),
                     self._light_xy, self._light_intensity, n, params.CONTROL_PERIOD, self.servo_drive, noise,
                     cycle.inputs, cycle.y_next,
                     cycle.rates, cycle.e_next, cycle.grips_next, cycle.speaker_next, cycle.wheels, cycle.free,
                     cycle.desired, cycle.gamma)
        output.set_value(cycle)

    def cycle(self, context) -> Cycle:
        return self._cycle.Eval(context)

    def _CalcDesired(self, context, output):
        output.SetFromVector(self._cycle.Eval(context).desired.reshape(-1))

    def _Update(self, context, state):
        cycle = self._cycle.Eval(context)
        steps = context.get_discrete_state(self.steps).value()
        state.get_mutable_discrete_state(self.y).SetFromVector(cycle.y_next.reshape(-1))
        state.get_mutable_discrete_state(self.e).SetFromVector(cycle.e_next)
        state.get_mutable_discrete_state(self.grips).SetFromVector(cycle.grips_next.astype(float))
        state.get_mutable_discrete_state(self.speaker).SetFromVector(cycle.speaker_next.astype(float))
        state.get_mutable_discrete_state(self.steps).SetFromVector(steps + 1.0)
