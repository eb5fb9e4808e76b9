"""One s-bot's cluster of Drake systems and its wiring into the world's diagram.

Per robot `sbot{i}` (names as they appear in the Graphviz export):
    sbot{i}/camera, /features, /proximity, /light, /sound, /temperature, /traction,
    /torques: sensors (sbot_drake.sensors)
    sbot{i}/controller: the 10 Hz controller (sbot_drake.controllers)
    sbot{i}/gripper, /turret: what the gripper and turret do with the commands (weld and
        lock requests; actuators/gripper.py, actuators/turret.py)
    sbot{i}/drive_mux, /drive: commands + plant state -> the PD servos' set-points
The sensors read the shared `world/scene` snapshot; the controller reads the sensors it
declares (controllers.base.Controller's `inputs`), and only those (and the ones a trial
records) are built and wired.
"""
from __future__ import annotations

from dataclasses import dataclass

from sbot_drake.actuators.drive import add_drive
from sbot_drake.actuators.gripper import Gripper
from sbot_drake.actuators.turret import Turret
from sbot_drake.controllers import make_controller
from sbot_drake.sensors.camera import Camera
from sbot_drake.sensors.features import FeatureExtraction
from sbot_drake.sensors.light import LightSensors
from sbot_drake.sensors.proximity import Proximity
from sbot_drake.sensors.sound import SoundSensors
from sbot_drake.sensors.temperature import TemperatureSensor
from sbot_drake.sensors.torque import TorqueSensor
from sbot_drake.sensors.traction import TractionSensor


# Controller input (controllers.base.SENSOR_INPUTS) -> (sensor role, output port) feeding it;
# the "gripper" input comes from the gripper system.
SENSOR_PORTS = {
    "traction": ("traction", "traction"),
    "traction4": ("traction", "traction4"),
    "detections": ("camera", "detections"),
    "features": ("features", "features"),
    "proximity": ("proximity", "proximity"),
    "light": ("light", "light"),
    "light_front_back": ("light", "front_back"),
    "sound": ("sound", "sound"),
    "temperature": ("temperature", "temperature"),
    "torques": ("torques", "torques"),
    "turret_angle": ("torques", "turret_angle"),
}


@dataclass
class SbotSystems:
    """The systems of one s-bot's cluster, by role."""

    name: str
    controller: object
    gripper: Gripper
    turret: Turret
    sensors: dict  # role -> system
    drive: object


# How each sensor role's system is built (robot index, robot handles, world), in the order
# they are added, and the roles a role reads from.
SENSOR_FACTORIES = {
    "camera": lambda i, robot, world: Camera(i),
    "features": lambda i, robot, world: FeatureExtraction(i),
    "proximity": lambda i, robot, world: Proximity(i),
    "light": lambda i, robot, world: LightSensors(i),
    "sound": lambda i, robot, world: SoundSensors(i),
    "temperature": lambda i, robot, world: TemperatureSensor(i),
    "traction": lambda i, robot, world: TractionSensor(robot, world.plant.get_state_output_port(robot.instance).size()),
    "torques": lambda i, robot, world: TorqueSensor(i, world.servo_drive, world.plant.num_actuators(robot.instance)),
}
SENSOR_NEEDS = {"features": ("camera",)}


def sensor_roles(controller, extra=()) -> set[str]:
    """The sensor roles to build: those whose outputs `controller` reads, `extra` ones (to
    record), and what those read from."""
    roles = {role for port, (role, _) in SENSOR_PORTS.items() if controller.HasInputPort(port)} | set(extra)
    for role in list(roles):
        roles.update(SENSOR_NEEDS.get(role, ()))
    return roles


def add_sbot(builder, world, i: int, controller_spec, scene_port, disabled: bool = False, extra_sensors=()) -> SbotSystems:
    """Add robot i's cluster to `builder`, wired to the plant and to `scene_port`: its
    controller (a `disabled` robot never moves: controllers.make_controller), the sensors the
    controller reads plus `extra_sensors` (roles, e.g. to record), gripper, turret, drive."""
    plant = world.plant
    robot = world.robots[i]
    name = robot.name

    def named(system, role):
        system.set_name(f"{name}/{role}")
        return builder.AddSystem(system)

    controller = make_controller(i, controller_spec, disabled)
    roles = sensor_roles(controller, extra_sensors)
    sensors = {role: named(factory(i, robot, world), role) for role, factory in SENSOR_FACTORIES.items() if role in roles}
    gripper = named(Gripper(i), "gripper")
    for system in list(sensors.values()) + [gripper]:
        if system.HasInputPort("scene"):
            builder.Connect(scene_port, system.GetInputPort("scene"))
    if "features" in sensors:
        builder.Connect(sensors["camera"].GetOutputPort("detections"), sensors["features"].GetInputPort("detections"))
    if "traction" in sensors:
        builder.Connect(plant.get_reaction_forces_output_port(), sensors["traction"].GetInputPort("reaction_forces"))
        builder.Connect(plant.get_state_output_port(robot.instance), sensors["traction"].GetInputPort("robot_state"))
    if "torques" in sensors:
        builder.Connect(plant.get_net_actuation_output_port(robot.instance), sensors["torques"].GetInputPort("actuation"))

    controller = named(controller, "controller")
    for port_name, (role, port) in SENSOR_PORTS.items():
        if controller.HasInputPort(port_name):  # only what the controller reads
            builder.Connect(sensors[role].GetOutputPort(port), controller.GetInputPort(port_name))
    if controller.HasInputPort("gripper"):
        builder.Connect(gripper.GetOutputPort("gripper"), controller.GetInputPort("gripper"))

    turret = named(Turret(i), "turret")
    for system in (gripper, turret):
        builder.Connect(controller.GetOutputPort("commands"), system.GetInputPort("commands"))
    drive = add_drive(builder, world, robot, controller.GetOutputPort("commands"))
    return SbotSystems(name, controller, gripper, turret, sensors, drive)
