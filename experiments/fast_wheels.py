"""The `fast-wheels` profile against `fast` and `3d`: one s-bot's mechanics, and the bare
plant's cost in Experiment 2's batched setting (docs/CHOICES.md, "How the planar model
drives"; docs/EXPERIMENT2_NOTES.md, section 8).

    .venv/bin/python experiments/fast_wheels.py [--reps 3] [--cycles 200]

fast-wheels keeps fast's planar base (x, y, yaw joints) and time step (0.1 s) but drives it
through two wheels that reach a fixed depth into a floor, so that each carries W/2 and the
floor's Coulomb friction (mu W = 4.85 N in all) holds the s-bot sideways, as 3d's wheels do.

Printed, one s-bot, noise off, no controller (constant treel commands through actuators/drive.py):
1. from rest, treels at +6.5 rad/s: the speed after 1, 2, 3 control periods (m/s);
2. a horizontal force on the chassis, ramped at 1 N/s from 0 with the treels commanded
   at 0 rad/s, across the treels (sideways) and along them (forward): the chassis'
   velocity along the force when it reaches each value (m/s). The servo profiles resist
   both with the drive's slope, K_v = 33.6 N/(m/s), up to 3.88 N per world axis; 3d's
   wheels, like treels, hold sideways by friction up to mu W;
3. at full speed into a wall at 45 deg to its path: how far it turns and how fast it slides
   along the wall.
Then the bare plant's CPU time per robot-step: K = 16 corridor scenes, each its own plant
(the profile's world.add_world with sampled outputs, as the batched engine builds them),
3 s-bots per scene driving slow arcs (treels 2 and 3 rad/s, through actuators/drive.py), no
sensors or controllers;
each profile `reps` times, interleaved, the minimum kept; the ratio is to fast's in the
same run. Last, the whole batched engine (plants, fleet, welds): CPU seconds per 600-cycle
trial of `--network` on 16 fresh seeds in 16 scenes, the same way. This one depends on
what the network does in each profile (connections and contacts cost), the bare plants'
ratio does not.
"""
import argparse
import math
import time

import numpy as np
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from lighter_fast_model import SCENES, least_of_interleaved, plant_cost_us_per_robot_step  # experiments/, beside this script
from sbot_drake import params
from sbot_drake.actuators.drive import add_drive
from sbot_drake.experiment2 import corridor
from sbot_drake.experiment2.genotype import load_network_or_exit
from sbot_drake.experiment2.postevaluate import fresh_seeds
from sbot_drake.scenario import RobotSpec, Scenario, parse_scenario
from sbot_drake.signals import NUM_COMMANDS, Command
from sbot_drake.trial import TrialRunner
from sbot_drake.world import add_world, place_bodies, prepare_context

PROFILES = ("fast", "fast-wheels", "3d")
RAMP = 1.0  # N/s


def drive(builder, world, left: float, right: float, prefix: str = "") -> None:
    """Every s-bot of `world` driven at treel speeds `left`, `right` (rad/s), turret aligned,
    through the project's drive (actuators/drive.py: base servos or wheel motors); `prefix`
    keeps the systems' names unique among several worlds."""
    commands = np.zeros(NUM_COMMANDS)
    commands[Command.LEFT], commands[Command.RIGHT] = left, right
    for robot in world.robots:
        source = builder.AddSystem(ConstantVectorSource(commands))
        add_drive(builder, world, robot, source.get_output_port(), prefix)


def one_sbot(profile: str, left: float, right: float, seconds: float, force=None) -> np.ndarray:
    """(steps, 2) chassis velocity (world x, y; m/s) at every control period of `seconds`
    s, the s-bot at the origin heading +x; `force(t)` (N, world x, y) on its chassis."""
    builder = DiagramBuilder()
    world = add_world(builder, Scenario(profile=profile, duration=seconds, noise=False, arena="empty", robots=[RobotSpec()]))
    plant, robot = world.plant, world.robots[0]
    drive(builder, world, left, right)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    prepare_context(world, context)
    place_bodies(world, context, np.zeros((1, 3)))
    plant_context = plant.GetMyMutableContextFromRoot(context)
    simulator = Simulator(diagram, context)
    velocities = []
    for k in range(int(round(seconds / params.CONTROL_PERIOD))):
        if force is not None:
            push = ExternallyAppliedSpatialForce()
            push.body_index = robot.chassis.index()
            push.p_BoBq_B = [0.0, 0.0, params.CHASSIS_HEIGHT / 2]
            fx, fy = force(k * params.CONTROL_PERIOD)
            push.F_Bq_W = SpatialForce([0.0, 0.0, 0.0], [fx, fy, 0.0])
            plant.get_applied_spatial_force_input_port().FixValue(plant_context, [push])
        simulator.AdvanceTo((k + 1) * params.CONTROL_PERIOD)
        velocities.append(plant.EvalBodySpatialVelocityInWorld(plant_context, robot.chassis).translational()[:2])
    return np.array(velocities)


def mechanics(profile: str) -> None:
    speed = np.hypot(*one_sbot(profile, 6.5, 6.5, 0.3).T)
    print(f"{profile}: from rest at full speed, after 1, 2, 3 periods: {speed[0]:.4f}, {speed[1]:.4f}, "
          f"{speed[2]:.4f} m/s (top speed {params.MAX_LINEAR_SPEED:.4f})")
    for name, axis in (("sideways", 1), ("forward", 0)):
        direction = np.eye(2)[axis]
        v = one_sbot(profile, 0.0, 0.0, 8.0, force=lambda t: RAMP * t * direction)[:, axis]
        # the force during period k is RAMP k dt: the velocity at its end, for each value
        forces = (1.0, 2.0, 3.0, 3.5, 4.0, 4.5, 5.0, 6.0)
        print(f"  {name} force " + ", ".join(f"{f:.1f} N: {v[int(round(f / RAMP / params.CONTROL_PERIOD))]:.4f}"
                                            for f in forces) + " m/s")


def oblique_wall(profile: str) -> str:
    """One s-bot driving at full speed (+x) into a wall at 45 deg to its path (the wall's
    normal at 45 deg, 0.3 m from the start), 4 s, noise off: its heading (deg) at 1, 2, 3,
    4 s and its speed along the wall over the last second (m/s, + towards +y)."""
    normal = math.radians(45.0)
    centre = 0.3 * np.array([math.cos(normal), math.sin(normal)])
    along = np.array([-math.sin(normal), math.cos(normal)])
    a, b = centre - along, centre + along
    text = (f"profile: {profile}\nduration: 4\nnoise: false\nwalls: [{{x0: {a[0]}, y0: {a[1]}, x1: {b[0]}, y1: {b[1]}}}]\n"
            "robots:\n  - {x: 0, y: 0, yaw_deg: 0, controller: {schedule: [{t: 0, left: 6.5, right: 6.5}]}}\n")
    poses = []

    def on_step(runner, k):
        plant = runner.plant
        X = plant.EvalBodyPoseInWorld(plant.GetMyContextFromRoot(runner.context), runner.world.robots[0].chassis)
        R = X.rotation().matrix()
        poses.append((X.translation()[0], X.translation()[1], math.degrees(math.atan2(R[1, 0], R[0, 0]))))

    TrialRunner(parse_scenario(text, "<oblique wall>")).run(on_step=on_step)
    P = np.array(poses)  # control steps 0..40
    slide = (P[40, :2] - P[30, :2]) @ along / 1.0
    return (f"{profile}: into a wall at 45 deg to its path: heading at 1, 2, 3, 4 s " +
            ", ".join(f"{P[k, 2]:+.1f}" for k in (10, 20, 30, 40)) + f" deg; along the wall {slide:+.4f} m/s "
            "over the last second")


def batched_plants(profile: str):
    builder = DiagramBuilder()
    scenario = corridor.corridor_scenario(profile)
    worlds = []
    for s in range(SCENES):
        world = add_world(builder, scenario, sampled_outputs=True)
        world.plant.set_name(f"scene{s}/plant")
        world.scene_graph.set_name(f"scene{s}/scene_graph")
        drive(builder, world, 2.0, 3.0, f"scene{s}/")
        worlds.append(world)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    for world in worlds:
        prepare_context(world, context)
        place_bodies(world, context, corridor.draw_trial(3).poses)
    return diagram, context


def cost_us_per_robot_step(profile: str, cycles: int) -> float:
    return plant_cost_us_per_robot_step(*batched_plants(profile), cycles)


def engine_cpu_s_per_trial(profile: str, network, seeds) -> float:
    """CPU seconds per 600-cycle trial of the batched engine in `profile`, one trial per
    scene (a generation's work, without the pool)."""
    from sbot_drake.experiment2.engine import BatchedCorridor, TrialTask

    BatchedCorridor(1, profile=profile).run([TrialTask(network, int(seeds[0]), cycles=5)])  # compiled kernels loaded
    engine = BatchedCorridor(len(seeds), profile=profile)
    tasks = [TrialTask(network, int(s)) for s in seeds]
    cpu = time.process_time()
    engine.run(tasks)
    return (time.process_time() - cpu) / len(seeds)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reps", type=int, default=3)
    parser.add_argument("--cycles", type=int, default=200)
    parser.add_argument("--network", default="experiments/ctrnn/post/run1_gen249_transfer/network.json",
                        help="the network the engine's timing runs (default: GA run 1's generation-242 network)")
    args = parser.parse_args()
    network, _ = load_network_or_exit(args.network, "fast_wheels")  # before minutes of runs
    for profile in PROFILES:
        mechanics(profile)
    for profile in PROFILES:
        print(oblique_wall(profile))
    timed = ("fast", "fast-wheels")
    best = least_of_interleaved(timed, args.reps, lambda p: cost_us_per_robot_step(p, args.cycles),
                                lambda p, cost: f"{p}: {cost:.1f} us per robot-step")
    for profile in timed:
        print(f"{profile}: {best[profile]:.1f} us per robot-step (min of {args.reps}), "
              f"{best[profile] / best['fast']:.2f}x fast's")
    seeds = fresh_seeds(0, SCENES)
    trial = least_of_interleaved(timed, args.reps, lambda p: engine_cpu_s_per_trial(p, network, seeds),
                                 lambda p, cost: f"{p}: the engine, {cost:.3f} CPU s per trial")
    for profile in timed:
        print(f"{profile}: the engine, {trial[profile]:.3f} CPU s per trial of {args.network}'s network (min of "
              f"{args.reps}, {SCENES} trials in {SCENES} scenes), {trial[profile] / trial['fast']:.2f}x fast's")


if __name__ == "__main__":
    main()
