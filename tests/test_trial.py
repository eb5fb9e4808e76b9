"""The trial runner (trial.py): reproducible trials on one diagram, placement from the seed,
divergence reported in the record, the noise switch, the record's shape and files.
"""
import json

import numpy as np
import pytest

from conftest import K_V, V_MAX, pulling_pairs, run_script, scenario, step
from sbot_drake import params
from sbot_drake.scenario import RobotSpec, Scenario
from sbot_drake.trial import TrialRunner

RANDOM_GROUP = """
    profile: planar
    duration: 2
    noise: true
    robots:
      - {x: 0, y: 0, controller: {schedule: [{t: 0, left: 6.5, right: 4}]}}
    random_robots:
      - {count: 3, x_min: -0.8, x_max: 0.8, y_min: -0.8, y_max: 0.8,
         controller: {schedule: [{t: 0, left: 5, right: 6.5}, {t: 1, left: -6.5, right: 6.5, gripper: close}]}}
"""
NOISE_BOUND = params.NOISE_FRACTION * params.TRACTION_SATURATION  # 0.05 * 7.77 = 0.39 N


def _same(a, b) -> bool:
    return (np.array_equal(a.poses, b.poses) and np.array_equal(a.gripper, b.gripper)
            and all(np.array_equal(a.signals[k], b.signals[k]) for k in a.signals) and a.events == b.events)


def test_same_seed_same_record_after_a_reset():
    runner = TrialRunner(scenario(RANDOM_GROUP), record=("traction", "torques"))
    first = runner.run(seed=1)
    again = runner.run(seed=1)
    other = runner.run(seed=2)
    third = runner.run(seed=1)
    assert first.ok and other.ok
    assert _same(first, again) and _same(first, third)
    assert not np.array_equal(first.poses, other.poses)


def test_seed_draws_the_random_placement():
    # Listed robots stay where the file puts them; the random group is drawn inside its
    # rectangle, 10 mm clear of every other body, differently for another seed.
    runner = TrialRunner(scenario(RANDOM_GROUP))
    placements = [runner.reset(seed) for seed in (3, 3, 4)]
    assert np.array_equal(placements[0], placements[1])
    assert not np.allclose(placements[0][1:], placements[2][1:])
    for placement in placements:
        assert placement[0] == pytest.approx([0, 0, 0])
        xy = placement[:, :2]
        assert np.all(np.abs(xy[1:]) <= 0.8)
        gaps = np.linalg.norm(xy[:, None] - xy[None], axis=2) + 10 * np.eye(len(xy))
        assert gaps.min() >= 2 * params.SBOT_RADIUS + 0.01
    record = runner.run(seed=4)
    assert np.allclose(record.poses[0, :, :2], placements[2][:, :2], atol=1e-9)
    assert np.allclose(record.poses[0, :, 2], placements[2][:, 2], atol=1e-9)


def test_scenario_seed_is_the_default():
    runner = TrialRunner(scenario(RANDOM_GROUP.replace("noise: true", "seed: 5\n    noise: true")))
    assert runner.scenario.seed == 5
    assert np.array_equal(runner.run().poses, runner.run(seed=5).poses)


# --- divergence ----------------------------------------------------------------------------
def test_overlapping_robots_are_reported_as_diverged():
    # parse_scenario refuses overlapping robots; a Scenario built in Python skips that
    # check. 50 mm apart, the rings (radius 58 mm) interpenetrate by 66 mm > 13 mm (1 cm
    # plus 2 v_max dt at dt = 0.01 s): the first check, before any step, flags it, and
    # nothing is raised.
    overlapping = Scenario(profile="planar", duration=1.0, noise=False, robots=[RobotSpec(0, 0), RobotSpec(0.05, 0)])
    record = TrialRunner(overlapping).run()
    assert record.status == "diverged" and not record.ok
    assert "penetration 66.0 mm > 13 mm" in record.failure
    assert len(record.times) == 1


@pytest.mark.parametrize("corrupt, reason", [
    (lambda v: np.full_like(v, np.nan), "not finite"),
    (lambda v: v + 10.0, "moves at"),  # every velocity + 10 (m/s, rad/s): > MAX_SPEED 2 m/s
])
def test_a_corrupted_state_is_reported_as_diverged(corrupt, reason):
    # At step 5 (t = 0.5 s) on_step overwrites the plant's velocities; the runner
    # checks right after on_step, so the record ends there, with the reason.
    runner = TrialRunner(scenario("""
        profile: planar
        duration: 2
        noise: false
        robots:
          - {x: 0, y: 0, controller: {schedule: [{t: 0, left: 6.5, right: 6.5}]}}
    """))

    def on_step(runner, k):
        if k == 5:  # the plant's discrete state is [q; v] (SetVelocities would refuse a NaN)
            state = runner.plant.GetMyMutableContextFromRoot(runner.context).get_mutable_discrete_state_vector()
            x = state.CopyToVector()
            x[runner.plant.num_positions():] = corrupt(x[runner.plant.num_positions():])
            state.SetFromVector(x)

    record = runner.run(on_step=on_step)
    assert record.status == "diverged"
    assert reason in record.failure
    assert len(record.times) == 6 and record.poses.shape == (6, 1, 4)
    clean = runner.run()  # the next trial starts from the template: sound again
    assert clean.ok and len(clean.times) == step(2.0) + 1


# --- noise ----------------------------------------------------------------------------------
def _pull_with(noise: bool):
    return run_script(pulling_pairs([90.0], duration=2.0, noise=noise), record=("traction",))[1]


def test_noise_off_reads_the_hand_calculation():
    # Noise off: the gripped robot (yaw 90 deg) reads exactly the pull K_v v_max / 2 =
    # 2.52 N from its left (fx = 0, fy = 2.52 N); the puller, standing still before the
    # pull starts, reads exactly 0.
    traction = _pull_with(noise=False).signals["traction"]
    assert traction[-1, 1, :2] == pytest.approx([0.0, K_V * V_MAX / 2], abs=0.01)
    assert np.all(traction[: step(0.5), :, :3] == 0.0)


def test_noise_on_is_bounded_by_five_percent_of_saturation():
    # Noise on: uniform within +-5% of the saturation (7.77 N) on fx and fy, i.e. +-0.39 N
    # around the noise-free value, different at every step and for both robots.
    clean = _pull_with(noise=False).signals["traction"][:, :, :2]
    noisy = _pull_with(noise=True).signals["traction"][:, :, :2]
    error = noisy - clean
    assert np.abs(error).max() <= NOISE_BOUND + 1e-9
    assert np.abs(error).max() > 0.8 * NOISE_BOUND  # 2 x 2 x 21 uniform draws reach near the bound
    assert len(np.unique(np.round(error, 12))) == error.size


# --- the record ------------------------------------------------------------------------------
def test_record_shape_duration_and_stop():
    runner = TrialRunner(scenario(pulling_pairs([90.0], duration=1.0)), record=("traction", "torques"))
    record = runner.run()
    n = step(1.0) + 1
    assert record.times == pytest.approx(np.arange(n) * params.CONTROL_PERIOD)
    assert record.poses.shape == (n, 2, 4) and record.gripper.shape == (n, 2, 2)
    assert record.signals["traction"].shape == (n, 2, 4) and record.signals["torques"].shape == (n, 2, 3)
    assert record.prey is None
    assert len(runner.run(duration=0.5).times) == step(0.5) + 1
    assert len(runner.run(stop=lambda runner, k: k == 3).times) == 4


def test_unknown_signal_is_refused():
    with pytest.raises(ValueError, match="cannot record tracton"):
        TrialRunner(scenario(pulling_pairs([90.0])), record=("tracton",))


def test_save_writes_arrays_tables_and_summary(tmp_path):
    _, record = run_script(pulling_pairs([90.0], duration=1.0, release_at=0.6), record=("traction",))
    paths = record.save(tmp_path)
    assert [p.name for p in paths] == ["trial.npz", "poses.csv", "events.csv", "summary.json"]
    arrays = np.load(tmp_path / "trial.npz")
    assert np.array_equal(arrays["poses"], record.poses)
    assert np.array_equal(arrays["signal_traction"], record.signals["traction"])
    assert len((tmp_path / "poses.csv").read_text().splitlines()) == 1 + len(record.times) * 2
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["status"] == "ok" and summary["robots"] == 2
    assert [e["event"] for e in summary["events"]] == ["connect", "release"]


def test_penetration_bound_allows_one_step_of_closing_travel():
    # Two s-bots closing at full speed overlap by up to 2 v_max dt before contact acts.
    assert params.max_penetration(0.01) == pytest.approx(0.013)
    assert params.max_penetration(0.1) == pytest.approx(0.040)
