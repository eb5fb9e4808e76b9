"""Experiment 1's batched engine (experiment1/engine.py, fleet.py) against the per-s-bot
cluster's trial runner: the same records bit for bit, whatever shares the batch or slot."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import FailingSimulator

from sbot_drake.experiment1.engine import ArenaTask, BatchedArena
from sbot_drake.experiment1.setup import prey_in_target_zone, transport_scenario
from sbot_drake.scenario import Modular, load_scenario
from sbot_drake.trial import TrialRunner

ARRAYS = ("times", "poses", "prey", "gripper", "commands")


def _arrived(scene) -> bool:
    return prey_in_target_zone(scene.prey_xy)


def assert_same_record(expected, actual):
    for name in ARRAYS:
        a, b = getattr(expected, name), getattr(actual, name)
        assert a.shape == b.shape, name
        assert np.array_equal(a, b), f"{name} differs first at {np.argwhere(a != b)[0]}"
    assert expected.events == actual.events
    assert expected.final_edges == actual.final_edges
    assert (expected.status, expected.failure, expected.seed) == (actual.status, actual.failure, actual.seed)


def test_planar_transport_trials_equal_the_cluster_bit_for_bit():
    # Three trials on two scenes: the third refills the scene of whichever ends first
    # (trials end when the prey arrives, at different times), connections, Algorithm II's
    # motor readings (a second solve) and the prey's friction anchor all take part.
    scenario = transport_scenario(profile="planar", duration=30.0)
    seeds = [11, 12, 13]
    runner = TrialRunner(scenario)
    expected = [runner.run(seed=s, stop=lambda r, k: prey_in_target_zone(r.scene().prey_xy)) for s in seeds]
    assert any(r.events for r in expected) and any(len(r.times) < 301 for r in expected)
    assert len({len(r.times) for r in expected}) > 1  # they end at different instants
    engine = BatchedArena(scenario, scenes=2, stop=_arrived)
    outcomes = engine.run([ArenaTask(s, label=k) for k, s in enumerate(seeds)])
    assert [o.label for o in outcomes] == [0, 1, 2]
    for record, outcome in zip(expected, outcomes):
        assert_same_record(record, outcome.record)
    states = [s.controller.module_state(s.controller.GetMyContextFromRoot(runner.context)) for s in runner.simulation.sbots]
    assert outcomes[-1].modules == states  # the last trial's module memories, as the cluster ends it


def test_collective_rule_with_a_disabled_s_bot_equals_the_cluster():
    scenario = transport_scenario(start_rule="collective", disabled=(2,), profile="fast", duration=40.0)
    runner = TrialRunner(scenario)
    expected = runner.run(seed=5)
    outcome = BatchedArena(scenario, scenes=1).run([ArenaTask(5)])[0]
    assert_same_record(expected, outcome.record)
    assert any(kind == "connect" for _, _, kind, _ in expected.events)


def test_a_trial_does_not_depend_on_its_batch_or_slot():
    scenario = transport_scenario("hold", weights=np.zeros(15), profile="fast", duration=15.0, robots=4)
    rng = np.random.default_rng(3)
    weights = [tuple(rng.normal(0, 3, 15)) for _ in range(3)]
    tasks = [ArenaTask(100 + k, weights[k]) for k in range(3)]
    batched = BatchedArena(scenario, scenes=2).run(tasks)
    alone = BatchedArena(scenario, scenes=1).run([tasks[2]])[0]
    assert_same_record(alone.record, batched[2].record)
    # The weights are each scene's own: different genotypes, different trials.
    assert not np.array_equal(batched[0].record.poses, batched[1].record.poses)
    # And they are the cluster's: the same weights set as the controllers' parameter.
    runner = TrialRunner(scenario)
    runner.set_controller_parameter("weights", weights[2])
    assert_same_record(runner.run(seed=102), alone.record)


def test_scenarios_without_modular_controllers_are_refused():
    scenario = load_scenario(Path(__file__).resolve().parent.parent / "experiments" / "scenarios" / "demo.yaml")
    assert not all(isinstance(spec, Modular) for spec in scenario.controllers())
    with pytest.raises(ValueError, match="modular controller"):
        BatchedArena(scenario, scenes=1)
    with pytest.raises(ValueError, match="scenes"):
        BatchedArena(transport_scenario(), scenes=0)
    engine = BatchedArena(transport_scenario(profile="fast", duration=1.0), scenes=1)
    with pytest.raises(ValueError, match="15 weights, not 14"):
        engine.run([ArenaTask(1, tuple(np.zeros(14)))])
    with pytest.raises(ValueError, match="seed"):
        engine.run([ArenaTask(-1)])
    assert engine.run([ArenaTask(2)])[0].record.ok  # and the engine still works after refusing


def test_3d_trial_equals_the_cluster():
    # Free bodies on wheels: quaternions renormalised per scene at every control step.
    scenario = transport_scenario(profile="3d", duration=6.0)
    expected = TrialRunner(scenario).run(seed=11)
    outcome = BatchedArena(scenario, scenes=1).run([ArenaTask(11)])[0]
    assert_same_record(expected, outcome.record)


def test_a_solver_failure_reruns_the_trials_alone_and_names_the_one_that_failed(monkeypatch):
    scenario = transport_scenario("hold", weights=np.zeros(15), profile="fast", duration=2.0, robots=3)
    engine = BatchedArena(scenario, scenes=2)
    tasks = [ArenaTask(200 + k, label=k) for k in range(3)]
    expected = engine.run(tasks)
    # The solver fails once with two trials in flight and one pending: each in-flight trial
    # is rerun alone, the pending one after them, and all three records come out as before.
    real = engine.simulator
    monkeypatch.setattr(engine, "simulator", FailingSimulator(real, fail_at={4}))
    calls = []
    outcomes = engine.run(tasks, progress=lambda done, total: calls.append((done, total)))
    assert [o.label for o in outcomes] == [0, 1, 2]
    for before, after in zip(expected, outcomes):
        assert_same_record(before.record, after.record)
    assert calls[-1] == (3, 3)
    # With one trial left the failure is that trial's: its record ends "diverged" there.
    monkeypatch.setattr(engine, "simulator", FailingSimulator(real, fail_at={3}))
    alone = engine.run([tasks[1]])[0]
    assert (alone.record.status, alone.label) == ("diverged", 1)
    assert alone.record.failure.startswith("solver failed at t=0.20 s: solver failed (injected")
    assert len(alone.record.times) == 3
