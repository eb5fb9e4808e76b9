"""Experiment 2 on the per-s-bot cluster: the CTRNN system, its agreement with the batched
engine, the phases, the post-evaluation command and the exported diagram."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from sbot_drake import params
from sbot_drake.cli import main
from sbot_drake.evolution import save_genotype
from sbot_drake.experiment2.cluster import ClusterCorridor
from sbot_drake.experiment2.engine import BatchedCorridor, TrialTask
from sbot_drake.experiment2.genotype import ENCODING, GRIPPER, LEFT_WHEEL, RIGHT_WHEEL, SPEAKER, CtrnnParameters
from sbot_drake.experiment2.phases import phases
from sbot_drake.kernels.ctrnn import NEURONS

N = NEURONS


def driving_network(turn=0.3) -> np.ndarray:
    """Wheels forward with a slight turn, loudspeaker on, gripper tries to connect."""
    bias = np.full(N, -3.0)
    bias[LEFT_WHEEL], bias[RIGHT_WHEEL] = 2.0, 2.0 - turn
    bias[SPEAKER] = bias[GRIPPER] = 3.0
    return CtrnnParameters(np.zeros((N, N)), np.full(N, 1.0), bias, 1.0).flat()


@pytest.fixture(scope="module")
def cluster():
    return ClusterCorridor("fast")


def test_cluster_agrees_with_the_batched_engine(cluster):
    engine = BatchedCorridor(scenes=1)
    for seed in (5, 6):
        batched = engine.run([TrialTask(driving_network(), seed, cycles=200, record=True)])[0]
        alone = cluster.run(driving_network(), seed, cycles=200)
        assert alone.x_gamma == batched.x_gamma
        np.testing.assert_array_equal(alone.x_i, batched.x_i)  # same placement from the seed
        # same sensors, network and servos; the traction read and turret timing differ
        assert np.abs(alone.trace["x"] - batched.trace["x"]).max() < 0.05
        assert np.abs(np.angle(np.exp(1j * (alone.trace["yaw"] - batched.trace["yaw"])))).max() < 0.05  # rad
        assert alone.fitness == pytest.approx(batched.fitness, abs=0.02)
        assert {"turret", "gripper_on", "grips", "speaker"} <= set(alone.trace) <= set(batched.trace)
        assert np.abs(alone.trace["turret"] - batched.trace["turret"]).max() < 0.05  # rad: locked on the chassis
        np.testing.assert_array_equal(alone.trace["gripper_on"], batched.trace["gripper_on"])
        assert alone.trace["wheels"].shape == batched.trace["wheels"].shape == (201, 3, 2)
        assert np.abs(alone.trace["wheels"][:20] - batched.trace["wheels"][:20]).max() < 0.1  # rad/s, before paths part


def test_fast_wheels_cluster_agrees_with_the_batched_engine_on_wheels():
    # The engine's fleet commands the wheels' motors in fast-wheels (fleet.WHEELS_DESIRED);
    # its s-bots drive as the cluster's do, and not as fast's, whose base servos give sideways.
    engine, cluster = BatchedCorridor(scenes=1, profile="fast-wheels"), ClusterCorridor("fast-wheels")
    fast = BatchedCorridor(scenes=1).run([TrialTask(driving_network(), 5, cycles=200, record=True)])[0]
    batched = engine.run([TrialTask(driving_network(), 5, cycles=200, record=True)])[0]
    alone = cluster.run(driving_network(), 5, cycles=200)
    np.testing.assert_array_equal(alone.x_i, batched.x_i)
    assert np.abs(alone.trace["x"] - batched.trace["x"]).max() < 0.05
    assert np.abs(np.angle(np.exp(1j * (alone.trace["yaw"] - batched.trace["yaw"])))).max() < 0.05  # rad
    moved = np.hypot(np.diff(batched.trace["x"], axis=0), np.diff(batched.trace["y"], axis=0)).sum(axis=0)
    assert (moved > 0.04).all()  # m: each drives until its strength runs out (hot area, Eq. 1-3)
    assert np.abs(fast.trace["x"] - batched.trace["x"]).max() > 0.01  # another model, other paths


def test_cluster_strength_stops_the_wheels(cluster):
    low = ((0.0, params.CORRIDOR_LENGTH, 0),)
    bias = np.full(N, -3.0)
    bias[LEFT_WHEEL] = bias[RIGHT_WHEEL] = 3.0
    outcome = cluster.run(CtrnnParameters(np.zeros((N, N)), np.full(N, 0.1), bias, 1.0).flat(), 3, cycles=80, zones=low)
    e, x = outcome.trace["e"][:, 0], outcome.trace["x"][:, 0]
    stop = int(np.argmax(e <= 0.01))
    assert 15 < stop < 30
    assert abs(x[-1] - x[stop + 3]) < 2e-3


def test_phases_on_a_hand_made_trace():
    T = 40
    x = np.tile(np.linspace(0.2, 3.0, T)[:, None], (1, 3)) + np.array([0.0, 0.05, 0.1])
    y = np.full((T, 3), 0.5) + np.array([0.0, 0.1, 0.2])
    gamma = (x < 1.5).astype(float)
    grips = np.full((T, 3), -1)
    grips[25:, 1] = 0
    grips[28:, 2] = 1
    speaker = np.zeros((T, 3), bool)
    speaker[20:, :] = True
    found = phases(dict(x=x, y=y, grips=grips, speaker=speaker, gamma=gamma))
    assert found == {"individual_phototaxis": True, "aggregation": True, "self_assembly": True, "collective_phototaxis": True}
    found = phases(dict(x=x, y=y, grips=np.full((T, 3), -1), speaker=speaker, gamma=gamma))
    assert not found["self_assembly"] and not found["collective_phototaxis"]


def test_disassembly_needs_the_second_high_area_reached_connected():
    from sbot_drake.experiment2.postevaluate import disassembly, disassembly_verdict

    zones = ((1.2, 1.6, 0), (1.6, 2.4, 1), (2.4, 4.0, 0))
    T = 10
    x = np.tile(np.linspace(1.3, 1.8, T)[:, None], (1, 3)) - np.array([0.0, 0.12, 0.24])
    grips = np.full((T, 3), -1)
    grips[:, 1] = 0  # robot 1 grips robot 0 (ahead) all along
    held = disassembly(dict(x=x, grips=grips), zones)
    assert held == {"reached": True, "disassembles": False, "first_release": None, "all_free": False}  # robot 0 there, gripped
    grips[8:, 1] = -1  # released at cycle 8, robot 1 at x = 1.64: in the high area
    assert disassembly(dict(x=x, grips=grips), zones) == {"reached": True, "disassembles": True, "first_release": 8,
                                                          "all_free": True}
    grips[:, 2] = 1  # robot 2 holds robot 1 throughout: one connection stays
    assert disassembly(dict(x=x, grips=grips), zones)["all_free"] is False
    grips[:, 2] = -1
    grips[:, 1] = -1
    grips[2:4, 1] = 0  # connected and released in the first low area only
    events = disassembly(dict(x=x, grips=grips), zones)
    assert events == {"reached": False, "disassembles": False, "first_release": None, "all_free": False}
    assert disassembly_verdict(events) == "not tested"
    assert disassembly_verdict({"reached": True, "disassembles": False}) == "no"
    assert disassembly_verdict({"reached": True, "disassembles": True}) == "yes"


def test_postevaluate_command(tmp_path, capsys):
    genotype = tmp_path / "g.json"
    save_genotype(genotype, ENCODING, ENCODING.encode(driving_network()), {"note": "hand-made"})
    out = tmp_path / "post"
    assert main(["postevaluate-ctrnn", str(genotype), "--out", str(out), "--trials", "3", "--no-replays"]) == 0
    results = json.loads((out / "results.json").read_text())
    assert results["profiles"]["fast"]["trials"] == 3
    assert (out / "fig13.png").stat().st_size > 1000 and (out / "fig15.png").stat().st_size > 1000
    assert len((out / "trials_fast.csv").read_text().splitlines()) == 4
    assert len((out / "fig15_trials.csv").read_text().splitlines()) == 4  # min(FIG15_TRIALS, --trials) seeds
    assert results["fig15"]["trials"]["n"] == 3 and "reached" in results["fig15"]
    assert {"trials", "cycles"} <= set(results["profiles"]["fast"]["swarmbot"])
    assert main(["postevaluate-ctrnn", str(genotype), "--out", str(out), "--trials", "3"]) == 2
    assert "exists" in capsys.readouterr().err
    assert main(["postevaluate-ctrnn", str(tmp_path / "none.json"), "--out", str(tmp_path / "x")]) == 2
    (tmp_path / "bad.json").write_text("{")
    assert main(["postevaluate-ctrnn", str(tmp_path / "bad.json"), "--out", str(tmp_path / "y")]) == 2
    assert "bad.json" in capsys.readouterr().err
    (tmp_path / "keys.json").write_text('{"bits": "0101"}')  # valid JSON, not a genotype file
    assert main(["postevaluate-ctrnn", str(tmp_path / "keys.json"), "--out", str(tmp_path / "w")]) == 2
    assert "missing keys" in capsys.readouterr().err
    assert not (tmp_path / "y").exists() and not (tmp_path / "w").exists()  # a bad input leaves no folder behind
    assert main(["postevaluate-ctrnn", str(genotype), "--out", str(tmp_path / "z"), "--profiles", "2d"]) == 2
    _check_regenerate_fig15_trials(out, capsys)


def _experiment_script(name: str):
    """An experiments/ script as a module (they are scripts, not a package)."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parent.parent / "experiments" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _check_regenerate_fig15_trials(post, capsys):
    """experiments/regenerate_fig15_trials.py on a fresh post-evaluation: nothing changes;
    a cell changed by hand is found and, with --write, put back; a folder without
    results.json is named and fails without touching anything."""
    script = _experiment_script("regenerate_fig15_trials")
    path = post / "fig15_trials.csv"
    made = path.read_text()
    capsys.readouterr()
    assert script.main([str(post)]) == 0
    assert "0 row(s) changed" in capsys.readouterr().out
    rows = made.splitlines()
    cells = rows[1].split(",")
    cells[-1] = "edited"  # the failure column
    path.write_text("\n".join([rows[0], ",".join(cells), *rows[2:]]) + "\n")
    assert script.main([str(post), "--write"]) == 0
    assert "1 row(s) changed" in capsys.readouterr().out
    assert path.read_text().splitlines() == made.splitlines()
    assert script.main([str(post.parent / "nowhere")]) == 2
    assert "nowhere: cannot regenerate" in capsys.readouterr().err


def test_cluster_vs_engine_script(tmp_path, capsys):
    genotype = tmp_path / "g.json"
    save_genotype(genotype, ENCODING, ENCODING.encode(driving_network()), {"note": "hand-made"})
    script = _experiment_script("cluster_vs_engine")
    assert script.main([str(genotype), "--trials", "1", "--cycles", "40"]) == 0
    out = capsys.readouterr().out
    assert "success agrees in 1/1 trials" in out and "engine: mean F" in out and "cluster: mean F" in out
    with pytest.raises(SystemExit) as stopped:
        script.main([str(tmp_path / "none.json")])
    err = capsys.readouterr().err
    assert stopped.value.code == 2 and err.startswith("cluster_vs_engine: ") and "none.json" in err


def test_scripts_read_their_network_before_running_anything(tmp_path, monkeypatch, capsys):
    """A network file a script cannot use ends it with status 2 and a message naming the
    file, before any of its (minutes of) runs."""
    broken = tmp_path / "broken.json"
    broken.write_text('{"format": "not a genotype"')
    monkeypatch.syspath_prepend(str(Path(__file__).resolve().parent.parent / "experiments"))  # fast_wheels' sibling import
    for name, argv in (("wall_pivot", ["--network", str(broken)]), ("swarmbot_pull", [str(broken)]),
                       ("fast_wheels", ["--network", str(broken)]), ("transfer_trajectories", [str(broken)])):
        script = _experiment_script(name)
        monkeypatch.setattr("sys.argv", [name, *argv])
        with pytest.raises(SystemExit) as stopped:
            script.main()
        captured = capsys.readouterr()
        assert stopped.value.code == 2 and captured.out == "", name
        assert captured.err.startswith(f"{name}: ") and "broken.json" in captured.err, (name, captured.err)


def test_arrival_times_from_a_trace():
    from sbot_drake.experiment2.engine import TrialOutcome

    script = _experiment_script("arrival_times")
    wall_y = params.SBOT_RADIUS + 0.01  # pressed into the side wall at y = 0
    x = np.array([[0.5, 0.5, 0.5], [2.0, 1.0, 3.7], [3.7, 2.6, 3.8], [3.8, 3.7, 3.9], [3.8, 3.7, 3.9]])
    y = np.array([[0.5, 0.5, wall_y], [0.5, 0.5, wall_y], [0.5, 0.5, 0.5], [0.5, 0.5, 0.5], [0.5, 0.5, 0.5]])
    gamma = (x < 2.5).astype(float)  # x_Gamma 2.5: cold from there
    grips = np.full((5, 3), -1)
    grips[3:] = [1, 2, -1]  # all three joined from cycle 3
    outcome = TrialOutcome(1, None, 0.0, np.zeros(3), np.ones(3), 3, x[0], x[-1], 2.5,
                           trace=dict(x=x, y=y, gamma=gamma, grips=grips))
    assert script.timing(outcome, at=2) == {"cold": 2, "end": 3, "join": 3, "wall": 2, "s600": False, "sC": True}
    assert script.timing(outcome, at=3)["s600"] is True
    outcome.status = "diverged"  # as the post-evaluation's success: never
    assert script.timing(outcome, at=3)["s600"] is False and script.timing(outcome)["sC"] is False
    outcome.trace = {}
    assert script.timing(outcome)["join"] is None


def test_joining_chances_from_a_trace():
    script = _experiment_script("joining_chances")
    r = params.SBOT_RADIUS
    near, far = 3.7 + 2 * r + 0.01, 3.7 + 2 * r + 0.05  # s-bot 1's ring 1 cm / 5 cm beyond s-bot 0's teeth
    x = np.array([[1.0, 3.7, 3.9], [3.7, far, 3.9], [3.7, near, 3.9], [3.7, near, 3.9], [3.7, near, 3.9]])
    y = np.tile([0.5, 0.5, 0.15], (5, 1))
    yaw = np.tile([0.0, np.pi / 2, np.pi / 2], (5, 1))  # s-bot 0 faces s-bot 1; the others face +y
    grips = np.full((5, 3), -1)
    grips[3] = [1, -1, -1]  # connected at cycle 3, released at 4
    on = np.tile([True, False, False], (5, 1))
    trace = dict(x=x, y=y, yaw=yaw, turret=np.zeros((5, 3)), grips=grips, gripper_on=on)
    assert script.window(trace) == (1, 5)  # all three at the far end from cycle 1, never joined
    trace["wheels"] = np.full((5, 3, 2), -6.5)
    lines = script.describe(trace, 1, 5, every=2)
    assert len(lines) == 2 and lines[1].startswith("  cycle 3: 0 (3.700, 0.500) chassis 0 gripper 0 wheels -6.5 -6.5 grips 1")
    assert "gaps mm 0-1 10.0 " in lines[1]
    counts = script.chances(trace, 1, 5)
    assert {k: counts[k] for k in ("wait", "free", "on", "chance", "taken", "releases")} == \
        {"wait": 4, "free": 11, "on": 3, "chance": 2, "taken": 2, "releases": 1}
    trace["turret"] = np.tile([np.radians(40), 0, 0], (5, 1))  # beyond GRIPPER_MAX_MISALIGNMENT: no chance
    assert script.chances(trace, 1, 5)["chance"] == 0
    trace["turret"] = np.zeros((5, 3))
    grips[2, 1] = 0  # s-bot 1 holds s-bot 0 at cycle 2: no mutual grip, so no chance then
    counts = script.chances(trace, 1, 5)
    assert (counts["chance"], counts["free"], counts["releases"]) == (1, 10, 2)
    grips[2, 1] = -1
    grips[4] = [1, 2, -1]  # all three joined at cycle 4
    assert script.window(trace) == (1, 4)
    trace["x"] = np.where(np.arange(3) == 0, 1.0, x)  # s-bot 0 never gets there
    assert script.window(trace) is None


def test_joining_chances_script_changes_the_model_for_itself_alone(tmp_path, capsys):
    genotype = tmp_path / "g.json"
    save_genotype(genotype, ENCODING, ENCODING.encode(driving_network()), {"note": "hand-made"})
    script = _experiment_script("joining_chances")
    friction = params.CONTACT_FRICTION
    assert script.main([str(genotype), "--trials", "1", "--cycles", "30", "--profiles", "fast",
                        "--contact-friction", "0"]) == 0
    out = capsys.readouterr().out
    assert "params.CONTACT_FRICTION = 0" in out and "no trial brings all three to the far end" in out
    assert params.CONTACT_FRICTION == friction
    for wrong in (["--contact-friction", "0", "--workers", "2"], ["--end-wheel-mu", "-1"], ["--trials", "0"]):
        with pytest.raises(SystemExit):
            script.main([str(genotype), *wrong])
    with pytest.raises(SystemExit) as stopped:
        script.main([str(tmp_path / "none.json")])
    assert stopped.value.code == 2 and "none.json" in capsys.readouterr().err


def test_arrival_times_script_checks_the_post_evaluation(tmp_path, capsys):
    from sbot_drake.experiment2.postevaluate import fresh_seeds

    genotype = tmp_path / "g.json"
    save_genotype(genotype, ENCODING, ENCODING.encode(driving_network()), {"note": "hand-made"})
    script = _experiment_script("arrival_times")
    trials = tmp_path / "trials_fast.csv"
    trials.write_text(f"seed,success\n{fresh_seeds(0, 1)[0]},1\n")  # 40 cycles cannot succeed: a mismatch
    assert script.main([str(genotype), "--trials", "1", "--cycles", "40", "--at", "20", "--profiles", "fast",
                        "--check", f"fast={trials}"]) == 1
    out = capsys.readouterr().out
    assert "MISMATCH" in out and "success 0/1 at 20 cycles, 0/1 at 40" in out
    assert script.main([str(genotype), "--profiles", "fast", "--check", f"fast={tmp_path / 'none.csv'}"]) == 2
    assert "none.csv" in capsys.readouterr().err
    with pytest.raises(SystemExit):  # another plant step is set in this process alone
        script.main([str(genotype), "--time-step", "0.005", "--workers", "2"])
    from sbot_drake.scenario import PROFILES

    own = dict(PROFILES)
    with script.plant_step("3d", 0.005), script.plant_step("fast", 0.005):
        assert PROFILES["3d"] == (0.005, own["3d"][1]) and PROFILES["fast"] == own["fast"]
    assert PROFILES == own


def test_cluster_post_evaluation_is_the_same_with_two_workers():
    from sbot_drake.experiment2.postevaluate import fresh_trials

    network, seeds = driving_network(), [11, 12, 13]
    one = fresh_trials(network, seeds, "planar", workers=1, log=lambda *_: None)
    two = fresh_trials(network, seeds, "planar", workers=2, log=lambda *_: None)
    assert [o.fitness for o in one] == [o.fitness for o in two] and one[0].fitness > 0
    np.testing.assert_array_equal(one[2].trace["x"], two[2].trace["x"])


def test_ctrnn_cluster_diagram_is_committed():
    """The export itself is compared in test_diagram_export; here: what it must show."""
    from pathlib import Path

    text = (Path(__file__).resolve().parent.parent / "diagrams" / "experiment2" / "sbot0.dot").read_text()
    for system in ("sbot0/controller", "sbot0/traction", "sbot0/light", "sbot0/sound", "sbot0/temperature", "sbot0/gripper"):
        assert system in text
    assert "sbot0/camera" not in text  # built only for controllers that read it
    for port in ("traction4", "light_front_back", "gripped", "strength"):
        assert port in text
