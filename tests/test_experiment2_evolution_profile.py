"""`evolve-ctrnn --profile fast-wheels`: a run evolves, resumes, is screened, post-evaluated
and judged in the profile it was given, and in no other; runs from before the option are
`fast` runs."""
from __future__ import annotations

import csv
import json
import pickle

import numpy as np
import pytest

from sbot_drake.cli import main
from sbot_drake.evolution.checkpoint import load_checkpoint
from sbot_drake.experiment2.cluster import ClusterCorridor
from sbot_drake.experiment2.engine import BatchedCorridor, TrialTask
from sbot_drake.experiment2.evaluation import EvaluationSettings, make_evaluator
from sbot_drake.experiment2.genotype import load_network

SMALL = ["--generations", "2", "--population", "4", "--trials", "1", "--cycles", "30", "--backend", "serial",
         "--scenes", "2"]


def _evolve(out, *extra, method="ga", seed=3):
    parents = ["--parents", "2"] if method == "ga" else []
    return main(["evolve-ctrnn", "--method", method, "--seed", str(seed), *SMALL, *parents, "--out", str(out), *extra])


@pytest.mark.parametrize("method", ["ga", "cmaes"])
def test_a_run_evolves_in_its_profile_and_resumes_only_in_it(method, tmp_path, capsys):
    run = tmp_path / "run"
    assert _evolve(run, "--profile", "fast-wheels", method=method) == 0
    assert "cycles in fast-wheels" in capsys.readouterr().out
    assert json.loads((run / "run.json").read_text())["settings"]["profile"] == "fast-wheels"
    network, provenance = load_network(run)
    assert provenance["profile"] == "fast-wheels"
    fitness = (run / "fitness.csv").read_text()
    assert _evolve(tmp_path / "in_fast", method=method) == 0  # the same run in fast: other numbers
    assert (tmp_path / "in_fast" / "fitness.csv").read_text() != fitness
    if method == "ga":  # the checkpoint's scores are the fast-wheels engine's
        state = load_checkpoint(run / "checkpoint.json")
        settings = EvaluationSettings(run_seed=3, trials=1, cycles=30, scenes=2, profile="fast-wheels")
        with make_evaluator("serial", settings) as evaluator:
            again = evaluator.evaluate(state.population, state.generation).fitness
        np.testing.assert_array_equal(again, state.fitness)
    checkpoint = run / ("checkpoint.json" if method == "ga" else "checkpoint.pkl")
    before = checkpoint.read_bytes()
    capsys.readouterr()
    assert _evolve(run, "--resume", "--generations", "3", method=method) == 2  # asked fast, the default
    assert "profile: run has 'fast-wheels', asked 'fast'" in capsys.readouterr().err
    assert checkpoint.read_bytes() == before
    assert _evolve(tmp_path / "x", "--profile", "3d", method=method) == 2
    assert "not a profile evolution runs in" in capsys.readouterr().err and not (tmp_path / "x").exists()
    assert _evolve(run, "--resume", "--profile", "fast-wheels", "--generations", "3", method=method) == 0
    assert len((run / "fitness.csv").read_text().splitlines()) == 4


@pytest.mark.parametrize("method", ["ga", "cmaes"])
def test_a_run_file_without_a_profile_is_a_fast_run(method, tmp_path, capsys):
    # run.json and checkpoints of every run until 2026-12-18 have no "profile": those runs evolved in fast
    run = tmp_path / "run"
    assert _evolve(run, method=method) == 0
    path = run / "run.json"
    data = json.loads(path.read_text())
    del data["settings"]["profile"]
    path.write_text(json.dumps(data))
    if method == "cmaes":  # the committed CMA-ES checkpoints hold the settings too
        state = pickle.loads((run / "checkpoint.pkl").read_bytes())
        del state["settings"]["profile"]
        (run / "checkpoint.pkl").write_bytes(pickle.dumps(state))
    capsys.readouterr()
    assert _evolve(run, "--resume", "--profile", "fast-wheels", "--generations", "3", method=method) == 2
    assert "profile: run has 'fast', asked 'fast-wheels'" in capsys.readouterr().err
    assert _evolve(run, "--resume", "--generations", "3", method=method) == 0


@pytest.mark.parametrize("method", ["ga", "cmaes"])
def test_resuming_many_runs_checks_even_a_finished_run_and_one_killed_in_generation_0(method, tmp_path, capsys):
    runs = tmp_path / "runs"
    assert _evolve(runs, "--runs", "2", method=method) == 0  # both finished (2 generations)
    capsys.readouterr()
    assert _evolve(runs, "--runs", "2", "--resume", "--profile", "fast-wheels", method=method) == 2
    assert "profile: run has 'fast', asked 'fast-wheels'" in capsys.readouterr().err
    killed = tmp_path / "killed"  # run.json written, no checkpoint yet: still its own run's settings
    assert _evolve(killed, method=method) == 0
    (killed / ("checkpoint.json" if method == "ga" else "checkpoint.pkl")).unlink()
    before = (killed / "run.json").read_text()
    assert _evolve(killed, "--resume", "--profile", "fast-wheels", method=method) == 2
    assert "cannot resume with other settings" in capsys.readouterr().err and (killed / "run.json").read_text() == before


class ClusterSpy:
    """ClusterCorridor, recording the profiles it is built in."""

    built = []
    original = ClusterCorridor

    def __new__(cls, profile="fast", *args, **kwargs):
        cls.built.append(profile)
        return cls.original(profile, *args, **kwargs)


def _fake_post(folder, genotype, profiles, evolved_in=None, generations_run=2):
    """A post-evaluation's results.json as postevaluate.py writes it (report-ctrnn reads files only)."""
    summary = {"trials": 100, "mean_fitness": 0.5, "fitness_se": 0.01, "success_rate": 0.5, "diverged": 0,
               "phases": {p: 0.5 for p in ("individual_phototaxis", "aggregation", "self_assembly",
                                             "collective_phototaxis")}, "all_phases": 0.1}
    results = {"genotype": str(genotype), "provenance": {"generation": 1, "generations_run": generations_run},
               "seed": 0, "engine_version": 2, "profiles": {name: summary for name in profiles}, "fig13": {}, "fig15": {}}
    if evolved_in:
        results["evolved_in"] = evolved_in
    folder.mkdir(parents=True)
    (folder / "results.json").write_text(json.dumps(results))


def test_a_fast_wheels_run_is_screened_post_evaluated_and_judged_in_fast_wheels(tmp_path, capsys, monkeypatch):
    from sbot_drake.experiment2 import cluster
    from sbot_drake.experiment2.postevaluate import FIG14_ZONES, FIG15_CYCLES, fresh_seeds
    from sbot_drake.experiment2.selection import screening_seeds, select

    runs = tmp_path / "wheels"
    assert _evolve(runs / "run3", "--profile", "fast-wheels") == 0
    pick, rows = select(runs / "run3", trials=2, backend="serial", workers=1, log=lambda line: None)
    chosen = next(r for r in rows if r.get("chosen"))
    wheels, fast = BatchedCorridor(scenes=2, profile="fast-wheels"), BatchedCorridor(scenes=2)
    tasks = [TrialTask(pick.parameters, s) for s in screening_seeds(0, 2)]
    assert chosen["screen_mean"] == np.mean([o.fitness for o in wheels.run(tasks)])  # screened in fast-wheels,
    assert chosen["screen_mean"] != np.mean([o.fitness for o in fast.run(tasks)])  # which is not fast
    assert pick.provenance["profile"] == "fast-wheels" and pick.provenance["selected_by"].endswith("in fast-wheels")

    post = tmp_path / "post" / "run3"
    monkeypatch.setattr(cluster, "ClusterCorridor", ClusterSpy)
    ClusterSpy.built.clear()
    assert main(["postevaluate-ctrnn", str(runs / "run3"), "--select", "2", "--out", str(post), "--trials", "2",
                 "--no-replays"]) == 0
    assert ClusterSpy.built == ["fast-wheels"]  # Fig. 13 and 15
    results = json.loads((post / "results.json").read_text())
    assert results["evolved_in"] == "fast-wheels" and list(results["profiles"]) == ["fast-wheels"]
    assert results["fig15"]["trials"]["profile"] == "fast-wheels"
    with open(post / "trials_fast-wheels.csv", newline="") as stream:
        table = list(csv.DictReader(stream))
    seeds = fresh_seeds(0, 2)
    fresh = wheels.run([TrialTask(pick.parameters, s) for s in seeds])  # the engine, as evolution's
    assert [row["fitness"] for row in table] == [f"{o.fitness:.6f}" for o in fresh]
    with open(post / "fig15_trials.csv", newline="") as stream:
        fig15 = list(csv.DictReader(stream))
    corridor14 = wheels.run([TrialTask(pick.parameters, s, cycles=FIG15_CYCLES, zones=FIG14_ZONES) for s in seeds])
    assert [row["x_f"] for row in fig15] == [" ".join(f"{v:.3f}" for v in o.x_f) for o in corridor14]

    # the report: a fast run beside it, and post-evaluations that are not this run's verdict
    assert _evolve(tmp_path / "fast" / "run3") == 0
    _fake_post(tmp_path / "post_fast" / "run3", tmp_path / "fast" / "run3", ["fast"])
    _fake_post(tmp_path / "post" / "run3_in_fast", runs / "run3", ["fast"], evolved_in="fast-wheels")  # transfer
    _fake_post(tmp_path / "post" / "run3_other", runs / "run3", ["fast-wheels"])  # evolved in fast: not this run's
    assert main(["report-ctrnn", str(runs), str(tmp_path / "fast"), "--post", str(tmp_path / "post"),
                 "--post", str(tmp_path / "post_fast"), "--out", str(tmp_path / "report")]) == 0
    data = json.loads((tmp_path / "report" / "report.json").read_text())
    wheels_run, fast_run = data["runs"]
    assert wheels_run["profile"] == "fast-wheels" and wheels_run["post"]["folder"] == str(post)
    assert wheels_run["verdict"].startswith("provisional:") and wheels_run["verdict"].endswith("on 2 of 100 trials")
    assert fast_run["profile"] == "fast" and fast_run["verdict"] == "successful"
    assert [t["folder"] for t in data["transfer_post_evaluations"]] == [str(tmp_path / "post" / "run3_in_fast")]
    assert [o["folder"] for o in data["other_post_evaluations"]] == [str(tmp_path / "post" / "run3_other")]
    assert data["ga_vs_cmaes"] == []
    text = (tmp_path / "report" / "report.md").read_text()
    assert "| ga | 3 | fast-wheels | 2 / 2 |" in text and "- ga in fast-wheels: 1 run(s)" in text
    assert "- ga in fast: 1 run(s)" in text and "successful 1 of 1 decided" in text
    assert "| runs x generations | 10 x 1000 | run 3: 2 (GA) |" in text  # the fast run only
    assert "| successful runs | 2 of 10 | 1 of 1 decided; run 3: successful |" in text
    assert "| ga 3 (evolved in fast-wheels) | " in text
    assert "(ga run 3: successful)" in text  # Fig. 12's successful run: the fast one


def test_the_engine_and_a_network_file_name_only_evolution_profiles():
    from sbot_drake.experiment2.corridor import network_profile

    with pytest.raises(ValueError, match="the batched engine runs fast, fast-wheels"):
        BatchedCorridor(scenes=1, profile="3d")
    assert network_profile({}) == "fast"  # files from before runs had a profile
    assert network_profile({"profile": "fast-wheels"}) == "fast-wheels"
    with pytest.raises(ValueError, match="'planar': no evolution runs in it"):
        network_profile({"profile": "planar"})


def test_post_evaluating_a_network_of_no_evolution_profile_is_refused(tmp_path, capsys):
    from sbot_drake.experiment2.cmaes import save_parameters

    network = tmp_path / "network.json"
    save_parameters(network, np.zeros(225), {"profile": "planar"})
    assert main(["postevaluate-ctrnn", str(network), "--out", str(tmp_path / "post"), "--trials", "1"]) == 2
    assert "'planar': no evolution runs in it" in capsys.readouterr().err and not (tmp_path / "post").exists()
