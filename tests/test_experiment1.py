"""Experiment 1 in the physics: assembly, hand-over, transport to the target, the Sec. 4.4
weakness and the collective rule, start placements, metrics, determinism across workers.

The trials here use HAND_WEIGHTS, a hand-made perceptron (red left: turn left; red right:
turn right; red ahead: forward and grip; nothing: turn on the spot), so they test the
modules and the physics independently of the evolved weights.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from sbot_drake import params
from sbot_drake.controllers.assembly import Mode
from sbot_drake.experiment1.metrics import measure
from sbot_drake.experiment1.runner import TransportConfig, run_trials
from sbot_drake.experiment1.setup import start_points, stop_in_target_zone, transport_scenario
from sbot_drake.scenario import draw_placement
from sbot_drake.trial import TrialRunner
from conftest import GRIP_GAP, scenario

# [w1, w2, w3, w4, bias] for N5 (left wheel), N6 (right wheel), N7 (grip)
HAND_WEIGHTS = [-2, 4, 0, 0, 1, 4, -2, 0, 0, -0.5, 3, 3, 0, 0, -4]
WEIGHTS_YAML = "[" + ", ".join(str(w) for w in HAND_WEIGHTS) + "]"


def _modes(runner) -> list[Mode]:
    return [s.controller.module_state(s.controller.GetMyContextFromRoot(runner.context)).mode for s in runner.simulation.sbots]


def _ring(count: int, prey_x: float, first_deg: float = 0.0, step_deg: float = None, rule: str = "paper",
          extra: str = "") -> str:
    """YAML: `count` s-bots around a prey at (prey_x, 0), each facing it GRIP_GAP from its ring."""
    step_deg = 360.0 / count if step_deg is None else step_deg
    distance = params.PREY_RADIUS + params.SBOT_RADIUS + GRIP_GAP
    robots = []
    for k in range(count):
        a = math.radians(first_deg + k * step_deg)
        robots.append(f"  - {{x: {prey_x + distance * math.cos(a):.4f}, y: {distance * math.sin(a):.4f}, "
                      f"yaw_deg: {math.degrees(a) + 180:.2f}, controller: !Modular {{start_rule: {rule}, weights: {WEIGHTS_YAML}}}}}")
    return (f"profile: planar\nduration: 30\narena: transport\nnoise: true\nprey: {{x: {prey_x}, y: 0}}\n"
            f"robots:\n" + "\n".join(robots) + "\n" + extra)


def test_start_points_match_fig_6a_choice():
    points = start_points()
    assert points.shape == (16, 2)
    assert np.allclose(np.linalg.norm(points, axis=1), params.START_RADIUS, atol=1e-4)
    gaps = np.linalg.norm(points - np.roll(points, 1, axis=0), axis=1) - 2 * params.SBOT_RADIUS
    assert gaps.min() > 0.05  # neighbours do not touch


def test_six_of_sixteen_drawn_without_replacement_in_four_orientations():
    sc = transport_scenario(weights=HAND_WEIGHTS)
    seen_points, seen_yaws = set(), set()
    for seed in range(40):
        poses = draw_placement(sc, np.random.default_rng(seed)).poses
        keys = {(round(x, 6), round(y, 6)) for x, y, _ in poses}
        assert len(keys) == 6  # without replacement
        seen_points |= keys
        seen_yaws |= {round(math.degrees(yaw)) % 360 for yaw in poses[:, 2]}
    assert len(seen_points) == 16 and seen_yaws == {0, 90, 180, 270}


def test_six_assemble_and_transport_the_prey_into_the_target_zone():
    # The prey 0.2 m short of the target zone; six s-bots around it grip at once, turn
    # their rings red, see no blue one, align to the beacon and pull it into the zone.
    prey_x = params.BEACON_DISTANCE - params.TARGET_ZONE_RADIUS - 0.2
    runner = TrialRunner(scenario(_ring(6, prey_x)))
    record = runner.run(seed=4, stop=stop_in_target_zone)
    assert record.ok, record.failure
    metrics = measure(record, 0)
    assert metrics.connected == 6 and metrics.prey_connections + metrics.sbot_connections == 6
    assert metrics.success and metrics.success_time < 20.0
    assert metrics.assembly_time < 5.0
    assert 3.0 < metrics.transport_speed < 100 * params.MAX_LINEAR_SPEED
    assert (record.commands[-1, :, 5] == 1).all()  # every ring red (Colour.RED)


def test_a_blue_s_bot_in_view_blocks_the_transport_with_the_paper_rule():
    # Sec. 4.4: five connected s-bots and a broken one (never moves, ring blue) in view:
    # with the paper's rule nobody pulls; with the collective rule the first probe (t = 20 s)
    # finds that five can move the prey, and they do.
    broken = f"  - {{x: 0.0, y: 0.45, controller: !Modular {{weights: {WEIGHTS_YAML}}}}}\ndisabled_robots: [5]\n"
    moved = {}
    for rule in ("paper", "collective"):
        text = _ring(5, 0.0, first_deg=-90, step_deg=45, rule=rule) + broken
        runner = TrialRunner(scenario(text.replace("duration: 30", "duration: 26")))
        record = runner.run(seed=2)
        assert record.ok, record.failure
        modes = _modes(runner)
        assert modes[5] == Mode.DISABLED
        moved[rule] = float(np.linalg.norm(record.prey[-1, :2] - record.prey[0, :2]))
        at_probe = int(round(params.PROBE_PERIOD / params.CONTROL_PERIOD))
        assert np.linalg.norm(record.prey[at_probe - 5, :2] - record.prey[0, :2]) < 0.01  # still before the probe
        if rule == "paper":  # those that see the broken one wait; the others (the prey hides it) pull in vain
            assert Mode.WAITING in modes[:5]
    assert moved["paper"] < 0.01
    assert moved["collective"] > 0.15


def test_three_connected_cannot_move_it_and_the_collective_probe_gives_up():
    # Three connected s-bots, two of which see a blue one: their probe at t = 20 s stalls
    # (stagnation: three cannot move the prey) and they go back to waiting; the prey stays.
    broken = f"  - {{x: 0.0, y: 0.45, controller: !Modular {{weights: {WEIGHTS_YAML}}}}}\ndisabled_robots: [3]\n"
    text = _ring(3, 0.0, first_deg=-90, step_deg=90, rule="collective") + broken
    runner = TrialRunner(scenario(text.replace("duration: 30", "duration: 25")))
    record = runner.run(seed=2)
    assert record.ok, record.failure
    assert np.linalg.norm(record.prey[-1, :2] - record.prey[0, :2]) < 0.01
    assert _modes(runner)[1:3] == [Mode.WAITING, Mode.WAITING]
    probe = int(round(params.PROBE_PERIOD / params.CONTROL_PERIOD))
    wheels = np.abs(record.commands[:, 1:3, :2]).max(axis=(1, 2))  # robots 1 and 2
    assert wheels[probe - 10:probe].max() == 0 and wheels[probe:probe + 5].max() > 1.0  # they tried ...
    assert wheels[-10:].max() == 0  # ... and gave up


def test_runs_are_identical_with_one_or_two_workers():
    config = TransportConfig(trials=2, seed=7, workers=1, duration=6.0, profile="fast", weights=tuple(HAND_WEIGHTS))
    one = run_trials(config)
    two = run_trials(TransportConfig(**{**config.__dict__, "workers": 2}))
    def comparable(result):  # NaN != NaN: compare their text
        return {k: repr(v) for k, v in result.metrics.row().items() if k != "wall_s"}

    assert [comparable(r) for r in one] == [comparable(r) for r in two]
    for a, b in zip(one, two):
        np.testing.assert_array_equal(a.prey_path, b.prey_path)
        assert a.events == b.events


def test_same_seed_same_trial_and_different_seeds_differ():
    runner = TrialRunner(transport_scenario(weights=HAND_WEIGHTS, profile="fast", duration=8.0))
    a, b, c = runner.run(seed=3), runner.run(seed=3), runner.run(seed=4)
    np.testing.assert_array_equal(a.poses, b.poses)
    assert a.events == b.events
    assert not np.array_equal(a.poses[0], c.poses[0])


def test_weights_parameter_changes_behaviour_without_rebuilding():
    runner = TrialRunner(transport_scenario(weights=HAND_WEIGHTS, profile="fast", duration=3.0))
    first = runner.run(seed=1)
    runner.set_controller_parameter("weights", np.zeros(15))  # every output sigma(0) = 0.5: stand still
    still = runner.run(seed=1)
    assert np.abs(still.poses[-1, :, :2] - still.poses[0, :, :2]).max() < 1e-3
    assert np.abs(first.poses[-1, :, :2] - first.poses[0, :, :2]).max() > 0.05
    with pytest.raises(ValueError, match="15"):
        runner.set_controller_parameter("weights", np.zeros(3))
    with pytest.raises(ValueError, match="no controller"):
        runner.set_controller_parameter("gains", np.zeros(15))


def test_committed_transport_scenario_file_is_the_experiment():
    # One definition: the file is what setup.py writes from transport_scenario().
    from pathlib import Path

    from sbot_drake.experiment1.setup import scenario_file_text
    from sbot_drake.scenario import load_scenario

    path = Path(__file__).resolve().parent.parent / "experiments" / "scenarios" / "transport.yaml"
    assert path.read_text() == scenario_file_text()
    committed, built = load_scenario(path), transport_scenario()
    assert committed.random_robots == built.random_robots and committed.prey == built.prey


def test_committed_results_are_what_the_command_produces():
    # Every trial of the committed 30-trial run (README), rerun here with the command's own
    # runner: the same seeds give exactly the same outcomes.
    import json
    from pathlib import Path

    committed = json.loads((Path(__file__).resolve().parent.parent / "experiments" / "results" / "transport" / "paper"
                            / "trials.json").read_text())
    config = TransportConfig(**{**committed["config"], "disabled": tuple(committed["config"]["disabled"]),
                                "weights": tuple(committed["config"]["weights"]), "workers": 2})
    assert config.seeds() == committed["seeds"]
    results = run_trials(config)
    assert len(results) == len(committed["trials"]) == 30
    for row, result in zip(committed["trials"], results):
        ours = result.metrics.row()
        for key in ("success", "connected", "sbot_connections", "prey_connections", "status", "missed_grasps",
                    "assembly_time", "success_time", "transport_speed"):
            assert ours[key] == row[key], (row["trial"], key)


def test_connected_counts_only_s_bots_chained_to_the_prey():
    from sbot_drake.actuators.gripper import GripperStatus
    from sbot_drake.experiment1.metrics import chained_to_prey

    C, O = GripperStatus.CONNECTED, GripperStatus.OPEN
    # 4 s-bots, prey = 4: 0 grips the prey, 1 grips 0, 2 grips 3 (free), 3 open
    rows = np.array([[C, 4], [C, 0], [C, 3], [O, -1]], dtype=float)
    np.testing.assert_array_equal(chained_to_prey(rows), [True, True, False, False])
    rows[3] = [C, 1]  # now 3 grips 1: 2 and 3 join the chain
    np.testing.assert_array_equal(chained_to_prey(rows), [True, True, True, True])
    assert chained_to_prey(np.stack([rows, rows]))[1].all()  # works over time steps too


def test_model_properties_are_measured_in_the_physics():
    from sbot_drake.experiment1 import report
    from sbot_drake.experiment1.calibration import expected, model_properties

    p = model_properties("planar")
    assert p["star_speed"] == pytest.approx(expected(4), rel=0.1)  # no formation loss in this model
    assert p["line6_speed"] == pytest.approx(expected(6), rel=0.05)  # the K_v calibration
    assert p["line3_displacement"] < 0.002  # three cannot move it
    table = report.model_table(p["star_speed"], p["line6_speed"], p["line3_displacement"], "planar")
    assert f"{100 * p['star_speed']:.2f} cm/s" in table and "by construction" in table


def test_a_robot_gripping_a_free_s_bot_is_not_connected():
    # In the physics: sbot0 grips the prey, sbot1 grips sbot0 (a chain: both connected);
    # sbot2 grips sbot3, far from the prey (a free pair: neither connected).
    from conftest import GRIP_DISTANCE, run_script

    prey_gap = params.PREY_RADIUS + params.SBOT_RADIUS + GRIP_GAP
    close = "{schedule: [{t: 0, gripper: close, led: red}]}"
    runner, record = run_script(f"""
        profile: planar
        duration: 1
        noise: false
        prey: {{x: 0, y: 0}}
        robots:
          - {{x: {-prey_gap}, y: 0, controller: {close}}}
          - {{x: {-prey_gap - GRIP_DISTANCE}, y: 0, controller: {close}}}
          - {{x: 1.0, y: 1.0, controller: {close}}}
          - {{x: {1.0 + GRIP_DISTANCE}, y: 1.0}}
    """)
    assert sorted(record.final_edges) == [(0, 4), (1, 0), (2, 3)]  # all three grippers closed on a ring
    metrics = measure(record, 0)
    assert metrics.connected == 2 and metrics.prey_connections == 1 and metrics.sbot_connections == 2
