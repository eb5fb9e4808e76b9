"""The batched engine of Experiment 2 in the physics: batched equals alone, the gripper
connects and releases from the network's output, turret modes, strength stops the wheels."""
from __future__ import annotations

import csv

import numpy as np
import pytest
from conftest import FailingSimulator

from sbot_drake import params
from sbot_drake.experiment2.engine import BatchedCorridor, TrialTask
from sbot_drake.experiment2.genotype import ENCODING, GRIPPER, LEFT_WHEEL, RIGHT_WHEEL, SPEAKER, CtrnnParameters, decode_genotype
from sbot_drake.experiment2.postevaluate import _write_trials
from sbot_drake.kernels.ctrnn import NEURONS

N = NEURONS
GAP = 0.010  # m between a gripper's body edge and the ring in front of it


def network(bias=None, weights=None, tau=0.1, gain=1.0) -> np.ndarray:
    b = np.zeros(N) if bias is None else np.asarray(bias, float)
    w = np.zeros((N, N)) if weights is None else weights
    return CtrnnParameters(w, np.full(N, tau), b, gain).flat()


@pytest.fixture(scope="module")
def engine():
    return BatchedCorridor(scenes=3)


def test_batched_trials_equal_trials_alone(engine):
    rng = np.random.default_rng(11)
    tasks = [TrialTask(decode_genotype(ENCODING.random(rng)).flat(), seed=40 + k, cycles=60 + 10 * k, record=True)
             for k in range(5)]
    together = engine.run(tasks)  # 5 trials through 3 slots: refills, different slots
    alone = BatchedCorridor(scenes=1)
    for task, outcome in zip(tasks, together):
        single = alone.run([task])[0]
        assert single.fitness == outcome.fitness
        np.testing.assert_array_equal(single.x_f, outcome.x_f)
        np.testing.assert_array_equal(single.e, outcome.e)
        assert outcome.status == "ok"
        # the trace too, from the placement (cycle 0) to the last cycle, in a refilled slot as in a first one
        assert len(outcome.trace["x"]) == task.cycles + 1
        np.testing.assert_array_equal(outcome.trace["x"][0], outcome.x_i)
        assert set(outcome.trace) == set(single.trace)
        for key, values in single.trace.items():
            np.testing.assert_array_equal(values, outcome.trace[key], err_msg=key)


def test_gripper_connects_and_releases_from_the_network(engine):
    # robot 0 faces robot 1's ring 10 mm ahead; its gripper neuron inhibits itself and
    # alternates: open at cycle 0, close (connect) at 1, open (release) at 2, ...
    bias = np.full(N, -2.0)
    bias[GRIPPER] = 2.0
    w = np.zeros((N, N))
    w[GRIPPER, GRIPPER] = -6.0
    d = 2 * params.SBOT_RADIUS + GAP
    poses = [[1.0, 0.5, 0.0], [1.0 + d, 0.5, 0.0], [0.3, 0.2, 0.0]]
    task = TrialTask(network(bias, w), seed=1, cycles=6, zones=(), record=True, poses=np.array(poses))
    outcome = engine.run([task])[0]
    grips = outcome.trace["grips"]  # welds in force during the cycle before
    assert grips[1, 0] == -1 and grips[2, 0] == 1 and grips[3, 0] == -1 and grips[4, 0] == 1
    free = outcome.trace["free"]
    assert free[2, 0] and free[2, 1] and not free[2, 2]  # gripper and gripped turn freely
    assert not free[3, 0]


def test_connected_pair_moves_as_one_and_counts_as_swarmbot(engine):
    bias = np.full(N, -3.0)
    bias[GRIPPER] = 3.0  # always tries to connect
    bias[LEFT_WHEEL] = bias[RIGHT_WHEEL] = 0.0  # wheels at 0 rad/s
    d = 2 * params.SBOT_RADIUS + GAP
    poses = [[1.0, 0.5, 0.0], [1.0 + d, 0.5, 0.0], [0.3, 0.2, np.pi]]
    outcome = engine.run([TrialTask(network(bias), seed=2, cycles=20, zones=(), record=True, poses=np.array(poses))])[0]
    assert outcome.c == 2 and outcome.status == "ok"
    gap = np.hypot(outcome.trace["x"][-1, 0] - outcome.trace["x"][-1, 1], outcome.trace["y"][-1, 0] - outcome.trace["y"][-1, 1])
    assert gap == pytest.approx(d, abs=2e-3)  # held by the weld


def test_turret_free_while_connected_locked_otherwise(engine):
    # robot 0 grips robot 1 and turns on the spot: with its turret free the chassis turns
    # under the held turret (the turret's angle on the chassis changes, the pair stays
    # joined); robot 2 turns unconnected: its turret stays aligned with the chassis.
    bias = np.full(N, -3.0)
    bias[GRIPPER] = 3.0
    bias[LEFT_WHEEL], bias[RIGHT_WHEEL] = -2.0, 2.0
    d = 2 * params.SBOT_RADIUS + GAP
    poses = [[1.0, 0.5, 0.0], [1.0 + d, 0.5, 0.0], [0.3, 0.5, 0.0]]
    outcome = engine.run([TrialTask(network(bias), seed=5, cycles=30, zones=(), record=True, poses=np.array(poses))])[0]
    yaw, turret, free = outcome.trace["yaw"], outcome.trace["turret"], outcome.trace["free"]
    assert free[5:, 0].all() and free[5:, 1].all() and not free[:, 2].any()
    assert abs(turret[-1, 0] - turret[2, 0]) > 0.5  # the chassis turned under the held turret
    assert abs(yaw[-1, 2] - yaw[0, 2]) > 0.5 and abs(turret[-1, 2]) < 0.05  # aligned while turning
    assert outcome.c == 2


def test_turret_realigns_the_short_way_after_a_release(engine):
    # robot 0 grips robot 1 and turns on the spot for about 2.5 s (its chassis turns some
    # 5 rad under the held turret), then a slow timer neuron (N1, tau 10 s, driven by N2)
    # opens the gripper: the motor re-aligns the turret the short way (to -2 pi), it does not
    # unwind the 5 rad (version 1 did, and after longer connections spun s-bots off the floor)
    timer, drive = 0, 1
    bias = np.full(N, -3.0)
    bias[drive], bias[GRIPPER] = 6.0, 2.0
    bias[LEFT_WHEEL], bias[RIGHT_WHEEL] = -2.0, 2.0
    w = np.zeros((N, N))
    w[drive, timer] = w[timer, timer] = 6.0
    w[timer, GRIPPER] = -12.0
    tau = np.full(N, 0.1)
    tau[timer] = 10.0
    d = 2 * params.SBOT_RADIUS + GAP
    poses = [[1.0, 0.5, 0.0], [1.0 + d, 0.5, 0.0], [0.3, 0.5, 0.0]]
    parameters = CtrnnParameters(w, tau, bias, 1.0).flat()
    outcome = engine.run([TrialTask(parameters, seed=5, cycles=60, zones=(), record=True, poses=np.array(poses))])[0]
    held = np.flatnonzero(outcome.trace["grips"][:, 0] == 1)
    assert outcome.status == "ok" and 15 < len(held) < 40 and held[-1] < 45
    turret = outcome.trace["turret"][:, 0]  # angle on the chassis (rad, unwrapped)
    at_release = turret[held[-1]]
    assert abs(at_release) > np.pi  # turned more than half a turn while free
    assert turret[-1] == pytest.approx(-2 * np.pi, abs=0.05)  # aligned again, the near way
    assert np.abs(np.diff(turret[held[-1]:])).sum() < np.pi


def test_strength_exhausted_stops_the_wheels(engine):
    bias = np.full(N, -3.0)
    bias[LEFT_WHEEL] = bias[RIGHT_WHEEL] = 3.0  # full speed ahead, loudspeaker off
    poses = [[0.3, 0.2, 0.0], [0.3, 0.5, 0.0], [0.3, 0.8, 0.0]]
    low = ((0.0, 4.0, 0),)  # the whole corridor is cold: Eq. 3 drains e
    outcome = engine.run([TrialTask(network(bias), seed=3, cycles=60, zones=low, record=True, poses=np.array(poses))])[0]
    e, x = outcome.trace["e"][:, 0], outcome.trace["x"][:, 0]
    stop = int(np.argmax(e <= 0.01))
    assert 15 < stop < 30  # 0.8^k < 0.01
    assert x[stop + 3] - x[1] > 0.1  # it moved while it could
    assert abs(x[-1] - x[stop + 3]) < 1e-3  # and not after


def test_loudspeaker_heard_by_the_others(engine):
    bias = np.full(N, -3.0)
    bias[SPEAKER] = 3.0
    poses = [[0.3, 0.5, 0.0], [0.6, 0.5, 0.0], [0.3, 0.2, 0.0]]
    outcome = engine.run([TrialTask(network(bias), seed=4, cycles=3, zones=(), record=True, poses=np.array(poses))])[0]
    inputs = outcome.trace["inputs"]
    assert inputs[0, 0, 4:7].max() <= params.NOISE_FRACTION  # nothing sounded before cycle 0
    assert inputs[2, 0, 4] > 0.5  # robot 0's front microphone hears robot 1 ahead


def test_a_solver_failure_reruns_the_trials_alone_and_names_the_one_that_failed(engine, monkeypatch, tmp_path):
    rng = np.random.default_rng(12)
    tasks = [TrialTask(decode_genotype(ENCODING.random(rng)).flat(), seed=60 + k, cycles=20, label=k) for k in range(4)]
    expected = engine.run(tasks)
    # The solver fails once with three trials in flight and one pending: each in-flight
    # trial is rerun alone and the pending one after them, and all four come out as before.
    real = engine.simulator
    monkeypatch.setattr(engine, "simulator", FailingSimulator(real, fail_at={5}))
    calls = []
    outcomes = engine.run(tasks, progress=lambda done, total: calls.append((done, total)))
    assert [o.label for o in outcomes] == [0, 1, 2, 3]
    for before, after in zip(expected, outcomes):
        assert (after.status, after.fitness) == ("ok", before.fitness)
        np.testing.assert_array_equal(after.x_f, before.x_f)
    assert calls[-1] == (4, 4)
    # With one trial left the failure is that trial's: it ends diverged with fitness 0.
    monkeypatch.setattr(engine, "simulator", FailingSimulator(real, fail_at={3}))
    alone = engine.run([tasks[1]])[0]
    assert (alone.status, alone.fitness, alone.label) == ("diverged", 0.0, 1)
    assert alone.failure.startswith("solver failed: solver failed (injected")
    # post-evaluation's trials CSV names the failure, so a diverged fresh trial can be looked into
    path = tmp_path / "trials.csv"
    _write_trials([alone], path)
    with open(path, newline="") as stream:
        (row,) = csv.DictReader(stream)
    assert (row["status"], row["failure"]) == ("diverged", alone.failure)
