"""What a lighter `fast` s-bot would save: the bare plant's cost per robot-step of four
s-bot models, in Experiment 2's batched setting (docs/CHOICES.md, "Simulation settings").

    .venv/bin/python experiments/lighter_fast_model.py [--reps 3] [--cycles 200]

K = 16 corridor scenes, each its own plant (the `fast` profile's settings with sampled
outputs: the batched engine's plants), 3 s-bots per scene driving slow arcs (x servo 0.05 m/s, yaw 0.5 rad/s),
no sensors or controllers. Models, all from sbot_drake/models.py's planar s-bot with joints
turned into fixed joints:
  v0  today's: x, y, yaw, turret motor, free bearing, the jaw's x, y, yaw (8 dofs, 4 locked)
  v1  the jaw welded to the turret (5 dofs, 1 locked): welds would need another placement
  v2  v1 with the free bearing fixed too (4 dofs): Exp. 2's free turret would be the motor
  v3  v2 with the turret fixed to the chassis (3 dofs): no turret at all
Each model is measured `reps` times, interleaved with the others, and the minimum CPU time
is kept (the machines are noisy); ratios are to v0 in the same run.
"""
import argparse
import re
import time

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.multibody.tree import PdControllerGains
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from sbot_drake import params
from sbot_drake.experiment2 import corridor
from sbot_drake.models import arena_sdf, sbot_sdf
from sbot_drake.scenario import profile_plant_config

SCENES = 16
FIXED = {0: (), 1: ("jaw_x", "jaw_y", "jaw_yaw"), 2: ("jaw_x", "jaw_y", "jaw_yaw", "turret_release"),
         3: ("jaw_x", "jaw_y", "jaw_yaw", "turret_release", "turret_joint")}


def model(variant: int) -> str:
    text = sbot_sdf("planar")
    for name in FIXED[variant]:
        text = re.sub(rf'<joint name="{name}" type="\w+"><parent>(\w+)</parent><child>(\w+)</child>.*?</joint>',
                      rf'<joint name="{name}" type="fixed"><parent>\1</parent><child>\2</child></joint>', text, flags=re.S)
    return text


def build(variant: int):
    builder = DiagramBuilder()
    arena = corridor.corridor_scenario().arena_model()
    scenes = []
    for s in range(SCENES):
        config = profile_plant_config("fast")
        config.use_sampled_output_ports = True  # as the batched engine's plants
        plant, scene_graph = AddMultibodyPlant(config, builder)
        plant.set_name(f"scene{s}/plant")
        scene_graph.set_name(f"scene{s}/scene_graph")
        parser = Parser(plant)
        parser.AddModelsFromString(arena_sdf(arena), "sdf")
        robots = []
        for i in range(corridor.ROBOTS):
            (instance,) = parser.AddModelsFromString(model(variant).replace('<model name="sbot">', f'<model name="sbot{i}">'), "sdf")
            if "turret_joint" not in FIXED[variant]:
                motor = plant.AddJointActuator(f"turret_motor{i}", plant.GetJointByName("turret_joint", instance), params.TURRET_TORQUE_LIMIT)
                motor.set_controller_gains(PdControllerGains(p=params.TURRET_KP, d=params.TURRET_KD))
            for axis, effort, gain in (("x", params.DRIVE_FORCE_LIMIT, params.DRIVE_VELOCITY_GAIN),
                                       ("y", params.DRIVE_FORCE_LIMIT, params.DRIVE_VELOCITY_GAIN),
                                       ("yaw", params.DRIVE_TORQUE_LIMIT, params.DRIVE_YAW_GAIN)):
                servo = plant.AddJointActuator(f"{axis}_servo{i}", plant.GetJointByName(axis, instance), effort)
                servo.set_controller_gains(PdControllerGains(p=0.0, d=gain))
            robots.append(instance)
        welds = [plant.AddWeldConstraint(plant.GetBodyByName("jaw", robots[i]), RigidTransform(),
                                         plant.GetBodyByName("turret", robots[j]), RigidTransform())
                 for i in range(len(robots)) for j in range(len(robots)) if i != j]
        plant.Finalize()
        for instance in robots:
            n = plant.num_actuated_dofs(instance)
            desired = np.zeros(2 * n)
            desired[n + n - 3] = 0.05  # x velocity
            desired[n + n - 1] = 0.5  # yaw rate
            source = builder.AddSystem(ConstantVectorSource(desired))
            builder.Connect(source.get_output_port(0), plant.get_desired_state_input_port(instance))
        scenes.append((plant, robots, welds))
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    poses = corridor.draw_trial(3).poses
    for plant, robots, welds in scenes:
        plant_context = plant.GetMyMutableContextFromRoot(context)
        for weld in welds:
            plant.SetConstraintActiveStatus(plant_context, weld, False)
        for instance, (x, y, yaw) in zip(robots, poses):
            plant.GetJointByName("x", instance).set_translation(plant_context, x)
            plant.GetJointByName("y", instance).set_translation(plant_context, y)
            plant.GetJointByName("yaw", instance).set_angle(plant_context, yaw)
            for name in ("turret_release", "jaw_x", "jaw_y", "jaw_yaw"):
                joint = plant.GetJointByName(name, instance)
                if joint.num_positions() == 1:
                    joint.Lock(plant_context)
    return diagram, context


def cost_us_per_robot_step(variant: int, cycles: int) -> float:
    return plant_cost_us_per_robot_step(*build(variant), cycles)


def plant_cost_us_per_robot_step(diagram, context, cycles: int) -> float:
    """CPU microseconds per robot and control step of `diagram` (SCENES corridor scenes of
    corridor.ROBOTS s-bots) over `cycles` control steps, after a warm-up of 0.55 s."""
    simulator = Simulator(diagram, context)
    simulator.Initialize()
    simulator.AdvanceTo(0.55)  # warm up
    cpu = time.process_time()
    for j in range(cycles):
        simulator.AdvanceTo((j + 6.5) * 0.1)
    return (time.process_time() - cpu) / (cycles * SCENES * corridor.ROBOTS) * 1e6


def least_of_interleaved(keys, reps: int, measure, describe) -> dict:
    """{key: the least of `reps` measurements}, each round measuring every key in turn (the
    machines are noisy: interleaving spreads the noise, the minimum drops it); prints
    "rep R " + describe(key, value) for every measurement."""
    best = {key: np.inf for key in keys}
    for rep in range(reps):
        for key in keys:
            value = measure(key)
            best[key] = min(best[key], value)
            print(f"rep {rep} {describe(key, value)}", flush=True)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reps", type=int, default=3)
    parser.add_argument("--cycles", type=int, default=200)
    args = parser.parse_args()
    best = least_of_interleaved(FIXED, args.reps, lambda v: cost_us_per_robot_step(v, args.cycles),
                                lambda v, cost: f"v{v}: {cost:.1f} us per robot-step")
    for v in FIXED:
        trial_s = 0.1 / (best[v] * corridor.ROBOTS * 1e-6)
        print(f"v{v}: {best[v]:.1f} us per robot-step (min of {args.reps}), {best[v] / best[0]:.2f}x v0's; "
              f"bare plants {trial_s:.0f} trial-s per CPU-s")


if __name__ == "__main__":
    main()
