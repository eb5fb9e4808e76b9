"""Scenario files (scenario.py): a valid file parses into the typed schema; every invalid one
raises ScenarioError naming the source, the field and, for robots, which one.
"""
import math
import textwrap

import numpy as np
import pytest

from sbot_drake import params
from sbot_drake.scenario import ScenarioError, draw_placement, load_scenario, parse_scenario

ONE_ROBOT = "robots:\n  - {x: 0, y: 0}\n"


def parse(text: str):
    return parse_scenario(textwrap.dedent(text), "test.yaml")


def test_documented_example_parses():
    # The example of scenario.py's docstring, verbatim.
    from sbot_drake import scenario as module

    example = module.__doc__.split("Example (see experiments/scenarios/demo.yaml):")[1]
    scenario = parse(example)
    assert scenario.profile == "planar" and scenario.duration == 20.0 and scenario.arena == "transport"
    assert scenario.time_step == 0.01 and scenario.model_profile == "planar"
    assert (scenario.prey.x, scenario.prey.y, scenario.prey.colour) == (0.0, 0.0, "red")
    assert scenario.num_robots == 4
    assert scenario.robots[0].controller.schedule[0].left == 6.5
    assert len(scenario.controllers()) == 4
    assert scenario.noise is True and scenario.seed == 0  # defaults


def test_every_field_of_a_full_scenario():
    scenario = parse("""
        profile: fast
        duration: 60
        seed: 7
        noise: false
        arena: corridor
        robots:
          - {x: 0.3, y: 0.5, yaw_deg: 90, controller: {schedule: [
              {t: 0, left: 1, right: -1, turret_deg: 45, turret_free: true, gripper: close, led: red, speaker: true},
              {t: 2.5, gripper: open, led: green}]}}
        walls:
          - {x0: 2, y0: 0, x1: 2, y1: 0.5}
        lights:
          - {x: 1, y: 1, intensity: 0.5}
        zones:
          - {x_min: 3, x_max: 4, y_min: 0, y_max: 1, temperature: 0}
    """)
    assert scenario.time_step == 0.1 and scenario.model_profile == "planar"
    step0, step1 = scenario.robots[0].controller.schedule
    assert (step0.turret_deg, step0.turret_free, step0.gripper, step0.led, step0.speaker) == (45, True, "close", "red", True)
    assert (step1.t, step1.gripper, step1.left) == (2.5, "open", 0.0)
    arena = scenario.arena_model()
    assert len(arena.walls) == 5 and arena.walls[-1].x0 == 2  # corridor's 4 + one
    assert len(arena.lights) == 2 and arena.lights[-1].intensity == 0.5
    assert arena.zones[-1].temperature == 0


def _error(name: str, text: str, *words: str):
    """A bad scenario `text` and the words its error message must contain."""
    return pytest.param(text, words, id=name)


ERRORS = [
    _error("unknown-field", "robotz: []\n", "robotz"),
    _error("unknown-robot-field", "robots:\n  - {x: 0, y: 0, yawdeg: 3}\n", "yawdeg"),
    _error("unknown-step-field", "robots:\n  - {x: 0, controller: {schedule: [{t: 0, lft: 1}]}}\n", "lft"),
    _error("bool-expected", "noise: maybe\n" + ONE_ROBOT, "noise"),
    _error("int-expected", "random_robots:\n  - {count: 2.5}\n", "count"),
    _error("list-expected", "robots: {x: 0}\n", "robots"),
    _error("number-expected", "duration: abc\n" + ONE_ROBOT, "duration"),
    _error("robot-number-expected", "robots:\n  - {x: zero}\n", "robots[0].x"),
    _error("negative-count", "random_robots:\n  - {count: -1}\n" + ONE_ROBOT, "random_robots[0].count", "-1"),
    _error("empty-region", "random_robots:\n  - {count: 1, x_min: 1, x_max: 0}\n", "random_robots[0]", "empty region"),
    _error("overlapping-robots", "robots:\n  - {x: 0}\n  - {x: 0.1}\n", "robots[0]", "sbot1", "16.0 mm"),
    _error("overlapping-later-robots", "robots:\n  - {x: 5}\n  - {x: 0}\n  - {x: 0.1, y: 0.05}\n", "robots[1]", "sbot2"),
    _error("robot-overlaps-prey", "prey: {x: 0.1, y: 0}\n" + ONE_ROBOT, "robots[0]", "prey", "58.0 mm"),
    _error("unknown-profile", "profile: 2d\n" + ONE_ROBOT, "profile", "2d", "planar, fast, fast-wheels, 3d"),
    _error("unknown-arena", "arena: maze\n" + ONE_ROBOT, "arena", "maze", "corridor"),
    _error("unknown-controller", "robots:\n  - {x: 0}\n  - {x: 1, controller: !Neural {}}\n",
           "robots[1]", "!Neural", "!Scripted", "!Modular", "!Ctrnn"),
    _error("unknown-group-controller", "random_robots:\n  - {count: 2, controller: !Neural {}}\n",
           "random_robots[0]", "!Neural"),
    _error("genotype-for-another-controller", "robots:\n  - {x: 0, controller: !Modular {genotype: g.json}}\n",
           "robots[0]", "genotype", "Modular"),
    _error("old-kind-field", "robots:\n  - {x: 0, controller: {kind: modular}}\n", "robots[0]", "kind", "Scripted"),
    _error("missing-genotype-file", "robots:\n  - {x: 0, controller: !Ctrnn {genotype: no/such.json}}\n",
           "robots[0]", "genotype", "no/such.json"),
    _error("unknown-led-colour", "robots:\n  - {x: 0, controller: {schedule: [{t: 0, led: purple}]}}\n",
           "robots[0]", "schedule[0].led", "purple"),
    _error("unknown-prey-colour", "prey: {x: 1, colour: pink}\n" + ONE_ROBOT, "prey.colour", "pink"),
    _error("bad-gripper-word", "robots:\n  - {x: 0, controller: {schedule: [{t: 0}, {t: 1, gripper: grab}]}}\n",
           "robots[0]", "schedule[1].gripper", "grab"),
    _error("decreasing-times", "robots:\n  - {x: 0}\n  - {x: 1, controller: {schedule: [{t: 1}, {t: 0.5}]}}\n",
           "robots[1]", "schedule[1].t", "must not decrease"),
    _error("no-robot", "robots: []\n", "robots", "no s-bot"),
    _error("negative-duration", "duration: -1\n" + ONE_ROBOT, "duration", "positive"),
    _error("nan-duration", "duration: .nan\n" + ONE_ROBOT, "duration"),
    _error("negative-seed", "seed: -3\n" + ONE_ROBOT, "seed", "-3"),
    _error("bad-temperature", "zones:\n  - {temperature: 3}\n" + ONE_ROBOT, "zones[0].temperature"),
    _error("too-few-points", "random_robots:\n  - {count: 3, points: [{x: 1}, {x: 2}]}\n",
           "random_robots[0].count", "without replacement", "2 points"),
    _error("point-overlaps-prey", "prey: {x: 0, y: 0}\nrandom_robots:\n  - {count: 1, points: [{x: 1}, {x: 0.1}]}\n",
           "random_robots[0].points[1]", "prey"),
    _error("points-overlap", "random_robots:\n  - {count: 1, points: [{x: 1}, {x: 1.05}]}\n",
           "random_robots[0].points[0]", "points[1]"),
    _error("point-not-a-mapping", "random_robots:\n  - {count: 1, points: [[1, 2]]}\n", "points[0]", "mapping"),
    _error("unknown-start-rule", "robots:\n  - {x: 0, controller: !Modular {start_rule: vote}}\n",
           "robots[0]", "start_rule", "vote", "collective"),
    _error("wrong-weight-count", "robots:\n  - {x: 0, controller: !Modular {weights: [1, 2, 3]}}\n",
           "robots[0]", "weights", "15", "not 3"),
    _error("disabled-out-of-range", "disabled_robots: [2]\n" + ONE_ROBOT, "disabled_robots[0]", "no robot 2"),
]


@pytest.mark.parametrize("text, words", ERRORS)
def test_invalid_scenario_names_the_problem(text, words):
    with pytest.raises(ScenarioError) as error:
        parse_scenario(text, "bad.yaml")
    message = str(error.value)
    assert message.startswith("bad.yaml: ")
    for word in words:
        assert word in message, f"{word!r} not in {message!r}"


def test_load_scenario_names_a_missing_file(tmp_path):
    with pytest.raises(ScenarioError, match="nowhere.yaml: no such scenario file"):
        load_scenario(tmp_path / "nowhere.yaml")
    path = tmp_path / "ok.yaml"
    path.write_text(ONE_ROBOT)
    assert load_scenario(path).num_robots == 1
    path.write_text("profile: 2d\n" + ONE_ROBOT)
    with pytest.raises(ScenarioError, match="ok.yaml: profile"):
        load_scenario(path)


def test_placement_keeps_clear_of_robots_and_prey():
    # Ten random robots in a 0.8 m square around the prey and a listed robot: every pair of
    # bodies at least 10 mm apart (edge to edge); the same seed gives the same placement.
    scenario = parse("""
        prey: {x: 0, y: 0}
        robots:
          - {x: 0.3, y: 0, yaw_deg: 45}
        random_robots:
          - {count: 10, x_min: -0.4, x_max: 0.4, y_min: -0.4, y_max: 0.4}
    """)
    poses = draw_placement(scenario, np.random.default_rng(11)).poses
    assert poses.shape == (11, 3)
    assert poses[0] == pytest.approx([0.3, 0, math.radians(45)])
    assert np.array_equal(poses, draw_placement(scenario, np.random.default_rng(11)).poses)
    bodies = [(x, y, params.SBOT_RADIUS) for x, y, _ in poses] + [(0.0, 0.0, params.PREY_RADIUS)]
    for a in range(len(bodies)):
        for b in range(a + 1, len(bodies)):
            (xa, ya, ra), (xb, yb, rb) = bodies[a], bodies[b]
            assert math.hypot(xa - xb, ya - yb) - ra - rb >= 0.01 - 1e-12
    assert np.all(np.abs(poses[1:, :2]) <= 0.4) and np.all(np.abs(poses[:, 2]) <= math.pi)


def test_placement_that_cannot_fit_names_the_group():
    # Four robots cannot fit in a 0.15 m square (each needs a 0.126 m clear disc).
    scenario = parse("random_robots:\n  - {count: 4, x_min: 0, x_max: 0.15, y_min: 0, y_max: 0.15}\n")
    with pytest.raises(ScenarioError, match=r"random_robots\[0\]: no free place"):
        draw_placement(scenario, np.random.default_rng(0), max_tries=200)


def test_a_robot_inside_a_wall_is_a_scenario_error():
    # The corridor's bottom wall box reaches y = 0.01; a body at y = 0.05 overlaps it by
    # 0.058 - 0.04 = 18 mm.
    with pytest.raises(ScenarioError, match=r"robots\[0\] \(sbot0\) overlaps wall 0 by 18.0 mm"):
        parse_scenario("arena: corridor\nrobots:\n  - {x: 1.0, y: 0.05}\n")


def test_random_robots_keep_clear_of_walls():
    scenario = parse_scenario("arena: corridor\nrandom_robots:\n  - {count: 6, x_min: 0, x_max: 4, y_min: 0, y_max: 1}\n")
    walls = scenario.arena_model().walls
    for seed in range(5):
        poses = draw_placement(scenario, np.random.default_rng(seed)).poses
        assert min(w.distance(x, y) for x, y, _ in poses for w in walls) >= params.SBOT_RADIUS + 0.01


@pytest.mark.parametrize("text, field", [("seed: 9007199254740992", "seed"), ("duration: 0.04", "duration")])
def test_seed_and_duration_ranges(text, field):
    # Seeds must survive a float64 round trip (they key the noise through a numeric
    # parameter); a trial shorter than one control period would run no step.
    with pytest.raises(ScenarioError, match=field):
        parse_scenario(text + "\nrobots:\n  - {x: 0}\n")


def test_plant_config_overrides_only_the_fields_given():
    from sbot_drake.scenario import profile_plant_config

    base = parse_scenario(ONE_ROBOT)
    assert base.plant_config is None and base.time_step == 0.01 and base.plant().contact_model == "point"
    tuned = parse_scenario("profile: fast\nplant_config: {discrete_contact_approximation: similar}\n" + ONE_ROBOT)
    config = tuned.plant()
    assert config.discrete_contact_approximation == "similar"
    assert config.time_step == profile_plant_config("fast").time_step == 0.1 and config.contact_model == "point"
    assert parse_scenario("plant_config: {time_step: 0.005}\n" + ONE_ROBOT).time_step == 0.005
    with pytest.raises(ScenarioError, match="plant_config.discrete_contact_approximation.*weld"):
        parse_scenario("plant_config: {discrete_contact_approximation: tamsi}\n" + ONE_ROBOT)
    with pytest.raises(ScenarioError, match="time_stp"):
        parse_scenario("plant_config: {time_stp: 0.005}\n" + ONE_ROBOT)
