"""The whole world's diagram: plant + scene snapshot + one cluster per s-bot + the
connection graph (world/connections).

`build_simulation(scenario)` is what the trial runner, the CLI and the benchmark use;
`build_bare_plant(scenario, times, commands)` is the same scene with no sensors and no
controllers, its drives replaying recorded commands: the baseline the benchmark compares
against.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from sbot_drake import params
from sbot_drake.actuators.drive import add_drive
from sbot_drake.actuators.gripper import ConnectionGraph
from sbot_drake.controllers.base import make_commands
from sbot_drake.sbot import SbotSystems, add_sbot
from sbot_drake.scenario import Scenario
from sbot_drake.scene_snapshot import SceneSnapshot
from sbot_drake.world import World, add_world, make_prey_anchor


@dataclass
class Simulation:
    scenario: Scenario
    diagram: object
    world: World
    scene: SceneSnapshot
    sbots: list[SbotSystems]
    connections: ConnectionGraph
    meshcat_visualizer: object = None


def fix_prey(builder, world: World, prefix: str = ""):
    """Planar profiles: the prey's friction actuators follow a stick-slip anchor fed by the
    prey's own state (world.make_prey_anchor, a C++ system, named
    {prefix}prey/friction_setpoint). Returns it (None without a planar prey)."""
    if world.prey_instance is None or not world.planar:
        return None
    anchor = builder.AddSystem(make_prey_anchor(world))
    anchor.set_name(f"{prefix}prey/friction_setpoint")  # the stick-slip anchor
    builder.Connect(world.plant.get_state_output_port(world.prey_instance), anchor.get_input_port(0))
    builder.Connect(anchor.get_output_port(0), world.plant.get_desired_state_input_port(world.prey_instance))
    return anchor


def build_simulation(scenario: Scenario, meshcat=None, extra_sensors=()) -> Simulation:
    """Build the diagram for `scenario`; with `meshcat`, also a MeshcatVisualizer for replays;
    `extra_sensors`: sensor roles to build in every cluster beyond what its controller reads."""
    builder = DiagramBuilder()
    world = add_world(builder, scenario)
    world.plant.set_name("plant")
    world.scene_graph.set_name("scene_graph")
    scene = builder.AddSystem(SceneSnapshot(world))
    scene.set_name("world/scene")
    builder.Connect(world.plant.get_state_output_port(), scene.GetInputPort("plant_state"))
    fix_prey(builder, world)
    sbots = []
    for i, spec in enumerate(scenario.controllers()):
        sbot = add_sbot(builder, world, i, spec, scene.GetOutputPort("scene"), disabled=i in scenario.disabled_robots,
                        extra_sensors=extra_sensors)
        builder.Connect(sbot.controller.GetOutputPort("commands"), scene.GetInputPort(f"{sbot.name}_commands"))
        sbots.append(sbot)
    connections = builder.AddSystem(ConnectionGraph([sbot.name for sbot in sbots]))
    connections.set_name("world/connections")
    for sbot in sbots:
        builder.Connect(sbot.gripper.GetOutputPort("gripper"), connections.GetInputPort(f"{sbot.name}_gripper"))
        if sbot.controller.HasInputPort("gripped"):
            builder.Connect(connections.GetOutputPort(f"{sbot.name}_gripped"), sbot.controller.GetInputPort("gripped"))
    visualizer = None
    if meshcat is not None:
        from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams, Role

        visualizer = MeshcatVisualizer.AddToBuilder(
            builder, world.scene_graph, meshcat, MeshcatVisualizerParams(role=Role.kIllustration, publish_period=0.05)
        )
    diagram = builder.Build()
    diagram.set_name(f"sbot_world_{scenario.num_robots}")
    return Simulation(scenario, diagram, world, scene, sbots, connections, visualizer)


def build_bare_plant(scenario: Scenario, times=None, commands=None):
    """The scene's plant with no sensors and no controllers: the baseline of the benchmark.

    With `times` (T,) and `commands` (T, N, NUM_COMMANDS), e.g. a TrialRecord's, each robot's
    drive replays its recorded commands from a C++ zero-order-hold source, so the bare plant
    does the same motion (row k of a record holds the commands decided for times[k], in force
    until times[k + 1]). Without them every robot is commanded full speed ahead.
    Gripper connections are the caller's to replay (actuators/gripper.Welds).
    Returns (diagram, world)."""
    builder = DiagramBuilder()
    world = add_world(builder, scenario)
    fix_prey(builder, world)
    for i, robot in enumerate(world.robots):
        if commands is None:
            full = params.WHEEL_SPEED_LIMIT
            source = ConstantVectorSource(make_commands(left=full, right=full))
        else:
            held = PiecewisePolynomial.ZeroOrderHold(np.append(times, times[-1] + 1.0), np.vstack([commands[:, i], commands[-1:, i]]).T)
            source = TrajectorySource(held)
        source = builder.AddSystem(source)
        add_drive(builder, world, robot, source.get_output_port(0))
    return builder.Build(), world
