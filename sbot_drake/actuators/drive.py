"""Differential treels drive: wheel-speed commands -> the plant's velocity servos.

The drive is a C++ `SymbolicVectorSystem`, so the per-plant-step work of turning the 10 Hz
commands into servo set-points stays out of Python. Its input is the controller's command
vector followed by the robot's plant state [q; v]; its output is the desired state
[q_d; v_d] of the robot's PD actuators, ordered as the plant orders them (turret first,
then the drive actuators, as world.py adds them).

Kinematics (treels as wheels of effective radius r, track L, speeds clipped to +-6.5 rad/s):
    v = r (w_l + w_r) / 2      forward speed (m/s)
    omega = r (w_r - w_l) / L  turning rate (rad/s)
- planar: the x, y servos get the world-frame velocity (v cos(yaw), v sin(yaw)) and the yaw
  servo omega; each saturates at the treels' force limit, so a robot pushing a wall stalls.
- 3d and fast-wheels: the wheel servos get w_l and w_r; contact with the floor does the rest.
The turret servo gets the commanded angle (relative to the chassis, less the angle of the
turret's free bearing, the short way: kernels/turret.py, whose formula this evaluates
symbolically) and zero velocity; while the turret is free, its own angle (so it only
damps, and the bearing turns).
"""
from __future__ import annotations

from pydrake.symbolic import Variable, cos, floor, if_then_else, max as sym_max, min as sym_min, sin
from pydrake.systems.primitives import Multiplexer, SymbolicVectorSystem

from sbot_drake import params
from sbot_drake.kernels.turret import TWO_PI
from sbot_drake.signals import NUM_COMMANDS, Command


def _clip(expression, limit: float):
    return sym_max(-limit, sym_min(limit, expression))


def make_drive(robot, servo_drive: bool, num_state: int) -> SymbolicVectorSystem:
    """Drive system for `robot` (world.RobotHandles) with a `num_state`-sized plant state input:
    set-points of the base's velocity servos (`servo_drive`) or of the wheels' motors."""
    commands = [Variable(f"cmd_{c.name.lower()}") for c in Command]
    state = [Variable(f"x{k}") for k in range(num_state)]
    limit = params.WHEEL_SPEED_LIMIT
    left = _clip(commands[Command.LEFT], limit)
    right = _clip(commands[Command.RIGHT], limit)
    # The motor's set-point, less the free bearing's angle, the short way (kernels/turret.py:
    # m_d = c - b + 2 pi round((m + b - c) / 2 pi)); while the turret is free the motor holds
    # where it stands instead of chasing the bearing.
    motor, bearing = state[robot.q_index["turret_joint"]], state[robot.q_index["turret_release"]]
    command = commands[Command.TURRET_ANGLE]
    turret_angle = if_then_else(
        commands[Command.TURRET_FREE] > 0.5,
        motor,
        command - bearing + TWO_PI * floor((motor + bearing - command) / TWO_PI + 0.5),
    )
    if servo_drive:
        r, track = params.WHEEL_RADIUS, params.AXLE_TRACK
        yaw = state[robot.q_index["yaw"]]
        speed = r * (left + right) / 2
        omega = r * (right - left) / track
        q_desired = [turret_angle, 0.0, 0.0, 0.0]
        v_desired = [0.0, speed * cos(yaw), speed * sin(yaw), omega]
    else:
        q_desired = [turret_angle, 0.0, 0.0]
        v_desired = [0.0, left, right]
    assert len(commands) == NUM_COMMANDS
    return SymbolicVectorSystem(input=commands + state, output=q_desired + v_desired)


def add_drive(builder, world, robot, commands_port, prefix: str = ""):
    """Wire `commands_port` -> {prefix}{name}/drive_mux (with the robot's plant state) ->
    {prefix}{name}/drive -> the plant's desired-state input of the robot. Returns the drive
    system. `prefix` keeps names unique when a diagram holds several worlds."""
    plant = world.plant
    state_port = plant.get_state_output_port(robot.instance)
    mux = builder.AddSystem(Multiplexer([commands_port.size(), state_port.size()]))
    mux.set_name(f"{prefix}{robot.name}/drive_mux")
    drive = builder.AddSystem(make_drive(robot, world.servo_drive, state_port.size()))
    drive.set_name(f"{prefix}{robot.name}/drive")
    builder.Connect(commands_port, mux.get_input_port(0))
    builder.Connect(state_port, mux.get_input_port(1))
    builder.Connect(mux.get_output_port(0), drive.get_input_port(0))
    builder.Connect(drive.get_output_port(0), plant.get_desired_state_input_port(robot.instance))
    return drive
