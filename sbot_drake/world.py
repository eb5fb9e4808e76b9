"""The physical world: one MultibodyPlant + SceneGraph holding the s-bots, the prey and the arena.

`add_world(builder, scenario)` parses the SDF models that `sbot_drake.models` writes from
params.py (generated in memory: the same text as the committed `models/sdf/` files, which a
test keeps equal), adds the drive, turret and prey-friction actuators (SAP's implicit PD actuators whose effort saturates: velocity servos
for the drives, springs towards a stick-slip anchor for the prey, see docs/CHOICES.md),
declares one weld constraint per (gripper, target ring) pair, and returns a `World` of
handles. Nothing here knows about sensors or controllers.

The planar profiles drive each chassis through prismatic x, y and revolute yaw joints whose
velocity servos are fed the treels' kinematics (actuators/drive.py); the 3d profile drives
two wheel joints and lets contact with the ground do the rest; `fast-wheels` puts the planar
base (x, y, yaw joints, no servos) on two driven wheels that touch a floor.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pydrake.geometry import AddContactMaterial, CollisionFilterDeclaration, GeometrySet, HalfSpace, ProximityProperties, Role
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig
from pydrake.multibody.tree import ModelInstanceIndex, PdControllerGains
from pydrake.symbolic import Variable, if_then_else
from pydrake.symbolic import max as sym_max
from pydrake.symbolic import min as sym_min
from pydrake.systems.primitives import SymbolicVectorSystem

from sbot_drake import params
from sbot_drake.arenas import Arena
from sbot_drake.models import (TREEL_ENDS, TREEL_SIDES, arena_sdf, axle_wheel_link, end_wheel_link, prey_sdf, sbot_sdf,
                               treel_wheel_links)
from sbot_drake.scenario import Scenario
from sbot_drake.signals import PREY  # noqa: F401 - the prey's key among weld targets, re-exported


@dataclass
class RobotHandles:
    """Indices into the plant for one s-bot."""

    name: str
    instance: ModelInstanceIndex
    chassis: object  # RigidBody
    turret: object
    jaw: object
    turret_joint: object  # RevoluteJoint with the turret motor (chassis -> turret_base)
    turret_release: object  # passive RevoluteJoint (turret_base -> turret), locked unless free
    jaw_joints: tuple  # (jaw_x, jaw_y, jaw_yaw)
    base_joints: tuple  # the planar base's (x, y, yaw) joints; 3d: () (a free body)
    drive_joints: tuple  # planar: the base's (x, y, yaw); wheels and 3d: (wheel_left, wheel_right)
    turret_actuator: object  # JointActuator
    drive_actuators: tuple
    floor_bodies: tuple  # the bodies that touch the floor: the wheels (wheels, 3d); planar: ()
    # Position of each joint's coordinate in this instance's state vector [q; v]:
    q_index: dict = field(default_factory=dict)


@dataclass
class World:
    scenario: Scenario
    arena: Arena
    plant: object
    scene_graph: object
    robots: list[RobotHandles]
    prey_instance: ModelInstanceIndex | None
    prey_body: object | None
    prey_joints: tuple  # planar: (x, y, yaw); 3d: () (free body)
    welds: dict  # (gripper robot index, target robot index or PREY) -> MultibodyConstraintId
    collision_geometries: dict  # robot index or PREY -> tuple of GeometryId

    @property
    def num_robots(self) -> int:
        return len(self.robots)

    @property
    def planar(self) -> bool:
        """The s-bots and the prey stand on planar bases (x, y, yaw joints): every profile
        but 3d."""
        return self.scenario.model_profile != "3d"

    @property
    def servo_drive(self) -> bool:
        """The s-bots are driven by their base's velocity servos (planar, fast), not by
        wheels (fast-wheels, 3d)."""
        return self.scenario.model_profile == "planar"

    def target_body(self, target):
        return self.prey_body if target == PREY else self.robots[target].turret


def _add_actuator(plant, joint, effort: float, kp: float, kd: float):
    actuator = plant.AddJointActuator(f"{joint.name()}_motor", joint, effort)
    actuator.set_controller_gains(PdControllerGains(p=kp, d=kd))
    return actuator


def _add_robot(plant, parser, index: int, profile: str) -> RobotHandles:
    name = f"sbot{index}"
    text = sbot_sdf(profile).replace('<model name="sbot">', f'<model name="{name}">', 1)
    (instance,) = parser.AddModelsFromString(text, "sdf")
    joint = lambda n: plant.GetJointByName(n, instance)  # noqa: E731
    turret_joint = joint("turret_joint")
    turret_actuator = _add_actuator(plant, turret_joint, params.TURRET_TORQUE_LIMIT, params.TURRET_KP, params.TURRET_KD)
    base_joints = (joint("x"), joint("y"), joint("yaw")) if profile != "3d" else ()
    if profile == "planar":
        floor_bodies = ()  # the planar s-bot has no floor: its base joints carry it
        drive_joints = base_joints
        drive_actuators = tuple(
            _add_actuator(plant, j, effort, 0.0, gain)
            for j, effort, gain in zip(
                drive_joints,
                (params.DRIVE_FORCE_LIMIT, params.DRIVE_FORCE_LIMIT, params.DRIVE_TORQUE_LIMIT),
                (params.DRIVE_VELOCITY_GAIN, params.DRIVE_VELOCITY_GAIN, params.DRIVE_YAW_GAIN),
            )
        )
    else:
        drive_joints = tuple(joint(f"{axle_wheel_link(side)}_joint") for side, _ in TREEL_SIDES)
        if profile == "wheels":
            floor_bodies = tuple(plant.GetBodyByName(axle_wheel_link(side), instance) for side, _ in TREEL_SIDES)
        else:
            floor_bodies = tuple(plant.GetBodyByName(link, instance) for link in treel_wheel_links())
            # A treel: each end wheel turns with its axle wheel at the same rim speed, as a
            # track's wheels do (q_end = (r / r_end) q_axle; SAP enforces a coupler constraint
            # like a weld, near-rigidly). Only the axle wheels have motors.
            for side, _ in TREEL_SIDES:
                for end, _ in TREEL_ENDS:
                    plant.AddCouplerConstraint(joint(f"{end_wheel_link(side, end)}_joint"),
                                               joint(f"{axle_wheel_link(side)}_joint"),
                                               params.WHEEL_RADIUS / params.END_WHEEL_RADIUS)
        # Per wheel: force K_v/2 (v_cmd - v) at the rim, so torque gain K_v/2 r^2 (N m s/rad).
        r = params.WHEEL_RADIUS
        drive_actuators = tuple(
            _add_actuator(plant, j, params.DRIVE_FORCE_LIMIT / 2 * r, 0.0, params.DRIVE_VELOCITY_GAIN / 2 * r * r)
            for j in drive_joints
        )
        for actuator in drive_actuators:  # the drive train's reflected inertia (none: params.py)
            actuator.set_default_rotor_inertia(params.DRIVE_ROTOR_INERTIA)
    return RobotHandles(
        name=name,
        instance=instance,
        chassis=plant.GetBodyByName("chassis", instance),
        turret=plant.GetBodyByName("turret", instance),
        jaw=plant.GetBodyByName("jaw", instance),
        turret_joint=turret_joint,
        turret_release=joint("turret_release"),
        jaw_joints=(joint("jaw_x"), joint("jaw_y"), joint("jaw_yaw")),
        base_joints=base_joints,
        drive_joints=drive_joints,
        turret_actuator=turret_actuator,
        drive_actuators=drive_actuators,
        floor_bodies=floor_bodies,
    )


def _add_prey(plant, parser, profile: str):
    """The prey on a planar base (x, y, yaw joints with friction actuators) in every profile
    but 3d, where it is a free body on feet."""
    (instance,) = parser.AddModelsFromString(prey_sdf("3d" if profile == "3d" else "planar"), "sdf")
    body = plant.GetBodyByName("prey", instance)
    if profile == "3d":
        return instance, body, ()
    joints = tuple(plant.GetJointByName(n, instance) for n in ("x", "y", "yaw"))
    # Coulomb friction with the floor: a spring (and damper) towards a stick-slip anchor,
    # saturated at mu m g (make_prey_anchor moves the anchor). Rotation: a uniform disc of
    # Coulomb friction, torque limit mu m g 2R/3, gains scaled by R^2.
    for j, effort in zip(joints, (params.PREY_FRICTION_FORCE, params.PREY_FRICTION_FORCE, params.PREY_YAW_FRICTION_TORQUE)):
        scale = 1.0 if j.name() != "yaw" else params.PREY_RADIUS**2
        _add_actuator(plant, j, effort, params.PREY_ANCHOR_STIFFNESS * scale, params.PREY_VELOCITY_GAIN * scale)
    return instance, body, joints


def make_prey_anchor(world: World) -> SymbolicVectorSystem:
    """Planar profiles: the set-point of the prey's friction actuators, a stick-slip anchor.

    Input: the prey's plant state [q; v] (x, y, yaw order, as its joints and actuators).
    Output: the desired state [q_d; 0] of its x, y, yaw actuators, where q_d is the anchor
    a, dragged along so that it never lies more than the stiction travel s from q:
    q_d = q - clip(q - a, s). The spring force kp (q_d - q) is then at most kp s = the
    friction force: below it the prey sticks (it yields by at most s elastically and comes
    back), at it the anchor slides along behind and the friction force stays mu m g against
    the motion (plus damping, clipped by the same effort limit). A discrete system of the
    plant's period keeps a in its state; its last state element is 0 in a fresh context, and
    then q_d = q, so every trial starts with the anchor wherever the prey was placed."""
    plant, instance = world.plant, world.prey_instance
    all_positions = np.arange(plant.num_positions(), dtype=float)
    positions = plant.GetPositionsFromArray(instance, all_positions)
    index = [int(np.flatnonzero(positions == j.position_start())[0]) for j in world.prey_joints]
    state = [Variable(f"prey_x{k}") for k in range(2 * len(index))]
    anchor = [Variable(f"anchor{k}") for k in range(len(index))]
    ready = Variable("ready")
    travel = (params.PREY_STICTION_TRAVEL, params.PREY_STICTION_TRAVEL, params.PREY_YAW_STICTION_TRAVEL)
    held = []
    for k, a, s in zip(index, anchor, travel):
        q = state[k]
        held.append(if_then_else(ready > 0.5, q - sym_max(-s, sym_min(s, q - a)), q))
    return SymbolicVectorSystem(
        state=anchor + [ready],
        input=state,
        dynamics=held + [1.0 + 0.0 * ready],
        output=held + [0.0] * len(index),
        time_period=world.scenario.time_step,
    )


def _add_ground(plant):
    """3d and fast-wheels only: the floor the wheels (and in 3d the prey's feet) rest on.
    Returns its id."""
    properties = ProximityProperties()
    AddContactMaterial(
        dissipation=params.CONTACT_DISSIPATION,
        point_stiffness=params.GROUND_STIFFNESS,
        # Drake combines two surfaces' mu as 2 mu_a mu_b / (mu_a + mu_b): the floor's 0.6
        # gives the prey (0.6) exactly 0.6 and the wheels (WHEEL_FRICTION_3D) 0.75.
        friction=CoulombFriction(params.PREY_FRICTION, params.PREY_FRICTION),
        properties=properties,
    )
    return plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform(), HalfSpace(), "ground", properties)


def add_world(builder, scenario: Scenario, sampled_outputs: bool = False) -> World:
    """Add plant and scene graph for `scenario` to `builder`; returns handles (plant finalized).

    `sampled_outputs`: the plant's output ports report the results of its last step
    (MultibodyPlantConfig.use_sampled_output_ports). The batched engine of Experiment 2
    reads the turret joints' reaction forces (traction) that way, at no extra solve."""
    profile = scenario.model_profile
    # The scenario's plant settings (scenario.profile_plant_config unless the file gives
    # others). Unsampled output ports by default: sampled ones make the plant's step an
    # unrestricted update, after which the Simulator asks every leaf for witness functions
    # (~0.9 us per Python system per plant step, experiments/idle_python_systems.py);
    # unsampled, the outputs the sensors read at 10 Hz are computed when evaluated.
    config = MultibodyPlantConfig(**{f.name: getattr(scenario.plant(), f.name) for f in MultibodyPlantConfig.__fields__})
    if sampled_outputs:
        config.use_sampled_output_ports = True
    plant, scene_graph = AddMultibodyPlant(config, builder)
    parser = Parser(plant)
    arena = scenario.arena_model()
    parser.AddModelsFromString(arena_sdf(arena), "sdf")
    robots = [_add_robot(plant, parser, i, profile) for i in range(scenario.num_robots)]
    prey_instance = prey_body = None
    prey_joints = ()
    if scenario.prey is not None:
        prey_instance, prey_body, prey_joints = _add_prey(plant, parser, profile)
    ground = _add_ground(plant) if profile in ("3d", "wheels") else None

    # One weld per (gripper, target) pair, declared before Finalize (SAP needs it so) and
    # switched off in every new context; the jaw frame coincides with the target body's
    # frame once the jaw joints are set to the relative pose (actuators/gripper.py).
    welds = {}
    targets = list(range(len(robots))) + ([PREY] if prey_body is not None else [])
    for i, robot in enumerate(robots):
        for target in targets:
            if target == i:
                continue
            body = prey_body if target == PREY else robots[target].turret
            welds[(i, target)] = plant.AddWeldConstraint(robot.jaw, RigidTransform(), body, RigidTransform())
    plant.Finalize()

    # Where each single-dof joint's coordinate sits in its instance's q (and v) vector.
    all_positions = np.arange(plant.num_positions(), dtype=float)
    for robot in robots:
        positions = plant.GetPositionsFromArray(robot.instance, all_positions)
        for j in plant.GetJointIndices(robot.instance):
            joint = plant.get_joint(j)
            if joint.num_positions() == 1:
                robot.q_index[joint.name()] = int(np.flatnonzero(positions == joint.position_start())[0])

    collision_geometries = {}
    for i, robot in enumerate(robots):
        collision_geometries[i] = tuple(plant.GetCollisionGeometriesForBody(robot.turret))
    if prey_body is not None:
        collision_geometries[PREY] = tuple(plant.GetCollisionGeometriesForBody(prey_body))
    manager = scene_graph.collision_filter_manager()
    for robot in robots:  # an s-bot's own parts never collide with each other
        parts = [g for b in plant.GetBodyIndices(robot.instance) for g in plant.GetCollisionGeometriesForBody(plant.get_body(b))]
        manager.Apply(CollisionFilterDeclaration().ExcludeWithin(GeometrySet(parts)))
    if ground is not None:
        # The rings' spheres stand for vertical cylinders and dip below the floor; only
        # wheels and the prey's feet touch it (the prey's cylinder would touch it
        # at one point of its rim and rock: docs/CHOICES.md, "3d profile").
        inspector = scene_graph.model_inspector()
        rings = [g for i in range(len(robots)) for g in collision_geometries[i]]
        if prey_body is not None:  # the planar prey slides on its base: none of it touches the floor
            rings += [g for g in collision_geometries[PREY] if profile != "3d" or inspector.GetName(g).endswith("::body")]
        manager.Apply(CollisionFilterDeclaration().ExcludeBetween(GeometrySet(ground), GeometrySet(rings)))
        # The running gear (the treels' wheels) touches the floor and nothing else: other
        # bodies meet an s-bot at its ring, as in the planar model.
        gear = [g for robot in robots for body in robot.floor_bodies for g in plant.GetCollisionGeometriesForBody(body)]
        others = [g for g in inspector.GetAllGeometryIds(Role.kProximity) if g != ground and g not in gear]
        manager.Apply(CollisionFilterDeclaration().ExcludeWithin(GeometrySet(gear)).ExcludeBetween(GeometrySet(gear), GeometrySet(others)))
    return World(scenario, arena, plant, scene_graph, robots, prey_instance, prey_body, prey_joints, welds, collision_geometries)


def prepare_context(world: World, root_context) -> None:
    """Make a fresh context simulable: every weld off (Drake declares them active), the jaw
    joints and turret bearings locked (actuators/gripper.py, actuators/turret.py)."""
    plant = world.plant
    plant_context = plant.GetMyMutableContextFromRoot(root_context)
    for constraint in world.welds.values():
        plant.SetConstraintActiveStatus(plant_context, constraint, False)
    for robot in world.robots:
        for joint in robot.jaw_joints + (robot.turret_release,):
            joint.Lock(plant_context)


def place_bodies(world: World, root_context, poses: np.ndarray) -> None:
    """Put robot i at poses[i] = (x, y, yaw) (m, m, rad), turret aligned, and the prey where
    the scenario says."""
    plant = world.plant
    plant_context = plant.GetMyMutableContextFromRoot(root_context)
    for robot, (x, y, yaw) in zip(world.robots, poses):
        if world.planar:
            robot.base_joints[0].set_translation(plant_context, x)
            robot.base_joints[1].set_translation(plant_context, y)
            robot.base_joints[2].set_angle(plant_context, yaw)
        else:
            X = RigidTransform(RotationMatrix.MakeZRotation(yaw), [x, y, 0.0005])
            plant.SetFreeBodyPose(plant_context, robot.chassis, X)
    prey = world.scenario.prey
    if prey is not None:
        if world.planar:
            world.prey_joints[0].set_translation(plant_context, prey.x)
            world.prey_joints[1].set_translation(plant_context, prey.y)
        else:
            plant.SetFreeBodyPose(plant_context, world.prey_body, RigidTransform([prey.x, prey.y, 0.0005]))
