"""diagram.build_bare_plant: the benchmark's baseline does the trial's physics."""
import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from conftest import run_script
from sbot_drake.diagram import build_bare_plant
from sbot_drake.scenario import draw_placement
from sbot_drake.world import place_bodies, prepare_context


@pytest.mark.parametrize("profile", ["planar", "fast"])
def test_bare_plant_replaying_commands_ends_where_the_trial_ends(profile):
    runner, record = run_script(f"""
        profile: {profile}
        duration: 3
        noise: false
        robots:
          - {{x: 0, y: 0, controller: {{schedule: [{{t: 0, left: 6.5, right: 3}}, {{t: 1.2, left: -6.5, right: 6.5}}, {{t: 2.1, left: 5, right: 6.5}}]}}}}
          - {{x: 0.5, y: 0.5, yaw_deg: 90, controller: {{schedule: [{{t: 0.4, left: 6.5, right: 6.5}}]}}}}
    """)
    diagram, world = build_bare_plant(runner.scenario, record.times, record.commands)
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    prepare_context(world, context)
    place_bodies(world, context, draw_placement(runner.scenario, np.random.default_rng(record.seed)).poses)
    simulator.AdvanceTo(record.times[-1])
    plant_context = world.plant.GetMyContextFromRoot(context)
    for i, robot in enumerate(world.robots):
        xy = world.plant.EvalBodyPoseInWorld(plant_context, robot.chassis).translation()[:2]
        assert xy == pytest.approx(record.poses[-1, i, :2], abs=1e-3)
